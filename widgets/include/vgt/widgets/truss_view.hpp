#pragma once
// The live 3D truss view: the view bar, the camera and the scene, drawn by one of the renderers
// of truss_renderer.hpp. It picks Qt3D when the platform can render it and its shaders load,
// and otherwise (the `offscreen` platform of the widget tests, a machine without OpenGL) the
// painter fallback, so that screenshots and tests see the truss either way; the info line says
// which, and why the fallback. It only reads snapshots handed to it by setState(); it never
// talks to the runtime.

#include "vgt/widgets/camera_rig.hpp"
#include "vgt/widgets/truss_renderer.hpp"
#include "vgt/widgets/truss_scene.hpp"

#include <QImage>
#include <QWidget>

#include <functional>
#include <memory>

class QLabel;

namespace vgt::gui {

class TrussView : public QWidget, public TrussInput {
  Q_OBJECT
 public:
  enum class Renderer { Auto, Qt3D, Painter };
  TrussView(std::shared_ptr<const Manipulator> manipulator, Renderer renderer = Renderer::Auto,
            QWidget* parent = nullptr);
  ~TrussView() override;

  bool uses3D() const { return renderer_->is3D(); }
  const TrussRenderer& renderer() const { return *renderer_; }
  // Why Qt3D was asked for and is not used (its shaders did not load); empty otherwise.
  const QString& fallbackReason() const { return fallbackReason_; }
  TrussScene& scene() { return scene_; }
  CameraRig& camera() { return rig_; }
  const SceneContent& content() const { return content_; }
  const PathTrail& path() const { return path_; }
  // The size of the drawing area in pixels (what project() and captures refer to).
  QSize viewportSize() const;

  void setState(const ConsoleState& state);
  void setWaypoints(std::vector<Pose> waypoints);
  void clearPath() {
    path_.clear();
    rebuild();
  }
  void setPreset(ViewPreset p);
  void fit();
  // Where {P} is on screen now (pixels in the drawing area).
  std::optional<QPointF> projectedTool() const;

  // Grab the next rendered frame; `done` gets a null image on failure.
  void capture(std::function<void(const QImage&)> done);
  // Frames rendered per second over the last second (3D only; 0 otherwise).
  double framesPerSecond() const;

  // Mouse handling shared by both renderers.
  void handleMousePress(QPoint pos, Qt::MouseButtons buttons) override;
  void handleMouseMove(QPoint pos, Qt::MouseButtons buttons, Qt::KeyboardModifiers mods) override;
  void handleWheel(double steps) override;

 signals:
  void cameraChanged();

 protected:
  void resizeEvent(QResizeEvent* e) override;
  bool eventFilter(QObject* o, QEvent* e) override;

 private:
  void rebuild();
  void applyCamera();

  std::shared_ptr<const Manipulator> manip_;
  TrussScene scene_;
  CameraRig rig_;
  ConsoleState state_;
  std::uint64_t lastSequence_ = ~0ull;
  std::vector<Pose> waypoints_;
  PathTrail path_;
  SceneContent content_;
  QPoint lastMouse_;
  bool fitted_ = false;
  bool autoFit_ = true;  // re-fit on resize until the operator moves the camera

  std::unique_ptr<TrussRenderer> renderer_;
  QString fallbackReason_;
  QWidget* drawArea_ = nullptr;
  QLabel* info_ = nullptr;
};

}  // namespace vgt::gui
