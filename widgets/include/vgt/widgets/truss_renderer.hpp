#pragma once
// The renderers of the truss view behind one interface: TrussView hands a renderer the scene
// and the camera and asks it for frames; the renderer owns its drawing area. Two of them:
// Qt3D (lit meshes, on platforms that can render OpenGL) and the painter fallback (a flat
// QPainter projection of the same scene through the same CameraRig, for the `offscreen`
// platform and machines without OpenGL).

#include "vgt/result.hpp"
#include "vgt/widgets/camera_rig.hpp"
#include "vgt/widgets/truss_scene.hpp"

#include <QByteArray>
#include <QImage>
#include <QPoint>
#include <QString>

#include <functional>
#include <memory>

class QWidget;

namespace vgt::gui {

// Where a renderer's drawing area sends the operator's mouse gestures (TrussView), so that
// both renderers move the camera the same way.
class TrussInput {
 public:
  virtual ~TrussInput() = default;
  virtual void handleMousePress(QPoint pos, Qt::MouseButtons buttons) = 0;
  virtual void handleMouseMove(QPoint pos, Qt::MouseButtons buttons,
                               Qt::KeyboardModifiers mods) = 0;
  virtual void handleWheel(double steps) = 0;
};

class TrussRenderer {
 public:
  virtual ~TrussRenderer() = default;

  // For people: "Qt3D", "2D fallback renderer".
  virtual QString name() const = 0;
  virtual bool is3D() const = 0;
  // The drawing area, a child of the parent the renderer was made with (which owns it).
  virtual QWidget* widget() const = 0;

  virtual void setScene(const SceneContent& content) = 0;
  // The rig's aspect is the drawing area's.
  virtual void setCamera(const CameraRig& rig) = 0;
  // Grab the next rendered frame; `done` gets a null image on failure.
  virtual void capture(std::function<void(const QImage&)> done) = 0;
  // Frames rendered per second over the last second (0 when the renderer does not count).
  virtual double framesPerSecond() const = 0;
};

std::unique_ptr<TrussRenderer> makePainterRenderer(QWidget* parent, TrussInput& input);
// Fails, with the reason, when its shaders cannot be loaded.
Result<std::unique_ptr<TrussRenderer>> makeQt3DRenderer(QWidget* parent, TrussInput& input);

// The source of a shader compiled into the library (widgets/resources/shaders/<file>), or why
// it cannot be read.
Result<QByteArray> loadShader(const QString& file);

// True when Qt3D can render on this platform (not `offscreen`/`minimal`).
bool qt3dUsable();

}  // namespace vgt::gui
