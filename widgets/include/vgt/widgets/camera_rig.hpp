#pragma once
// The 3D view's camera as plain math: an orbit camera around a target with z up (the base
// frame {B} of the manipulators has z vertical), preset views, fit-to-bounds, mouse orbit,
// pan and zoom, and the projection of a point to pixels. The Qt3D camera is set from it, and
// the tests use project() to find {P} in a rendered image, so the two must agree: the matrices
// are QMatrix4x4::perspective and lookAt, exactly what Qt3DRender::QCamera uses.

#include <QMatrix4x4>
#include <QPointF>
#include <QVector3D>

#include <optional>

namespace vgt::gui {

enum class ViewPreset { Iso, Top, Side, Front };

class CameraRig {
 public:
  QVector3D target{0, 0, 0};
  float distance = 300.0f;
  float azimuth = -50.0f;   // deg, about z, from +x
  float elevation = 25.0f;  // deg, above the x-y plane
  float fovY = 40.0f;       // deg, vertical
  float aspect = 16.0f / 9.0f;

  QVector3D position() const;
  QVector3D up() const;
  float nearPlane() const { return std::max(0.5f, distance * 0.01f); }
  float farPlane() const { return distance * 20.0f + 1000.0f; }
  QMatrix4x4 view() const;
  QMatrix4x4 projection() const;

  // Preset direction only; keeps target and distance.
  void setPreset(ViewPreset p);
  // Centre on the box and move back until its bounding sphere fits both fields of view.
  void fit(const QVector3D& min, const QVector3D& max, float margin = 1.08f);

  // Mouse gestures, in pixels of a viewport of the given height.
  void orbit(float dxPixels, float dyPixels);
  void pan(float dxPixels, float dyPixels, float viewportHeight);
  void zoom(float wheelSteps);  // positive: closer

  // Pixel coordinates (origin top-left) of a point, or nothing if it is behind the camera.
  std::optional<QPointF> project(const QVector3D& p, int width, int height) const;
};

const char* toString(ViewPreset p);

}  // namespace vgt::gui
