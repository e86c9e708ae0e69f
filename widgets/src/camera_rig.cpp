#include "vgt/widgets/camera_rig.hpp"

#include <QtMath>

#include <algorithm>
#include <cmath>

namespace vgt::gui {

const char* toString(ViewPreset p) {
  switch (p) {
    case ViewPreset::Iso:
      return "iso";
    case ViewPreset::Top:
      return "top";
    case ViewPreset::Side:
      return "side";
    case ViewPreset::Front:
      return "front";
  }
  return "?";
}

namespace {
QVector3D direction(float azDeg, float elDeg) {
  const float az = qDegreesToRadians(azDeg), el = qDegreesToRadians(elDeg);
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}
}  // namespace

QVector3D CameraRig::position() const {
  return target + distance * direction(azimuth, elevation);
}

// Always orthogonal to the viewing direction, so the top view (elevation 90) is well defined:
// then "up" on screen is -x.. rotated by the azimuth, which keeps +x pointing right at az -90.
QVector3D CameraRig::up() const {
  const float az = qDegreesToRadians(azimuth), el = qDegreesToRadians(elevation);
  return {-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az), std::cos(el)};
}

QMatrix4x4 CameraRig::view() const {
  QMatrix4x4 m;
  m.lookAt(position(), target, up());
  return m;
}

QMatrix4x4 CameraRig::projection() const {
  QMatrix4x4 m;
  m.perspective(fovY, aspect, nearPlane(), farPlane());
  return m;
}

void CameraRig::setPreset(ViewPreset p) {
  switch (p) {
    case ViewPreset::Iso:
      azimuth = -50.0f;
      elevation = 25.0f;
      break;
    case ViewPreset::Top:
      azimuth = -90.0f;
      elevation = 90.0f;
      break;
    case ViewPreset::Side:
      azimuth = -90.0f;
      elevation = 0.0f;
      break;  // looking along +y
    case ViewPreset::Front:
      azimuth = 0.0f;
      elevation = 0.0f;
      break;  // looking along -x
  }
}

void CameraRig::fit(const QVector3D& min, const QVector3D& max, float margin) {
  target = 0.5f * (min + max);
  const float radius = std::max(1.0f, 0.5f * (max - min).length());
  const float halfY = qDegreesToRadians(fovY) * 0.5f;
  const float halfX = std::atan(std::tan(halfY) * aspect);
  distance = margin * radius / std::sin(std::min(halfX, halfY));
  // The bounding sphere wastes most of the screen on a long, thin truss; tighten on the
  // projected corners instead (a few fixed-point steps: perspective is not linear in depth).
  for (int it = 0; it < 4; ++it) {
    const QMatrix4x4 pv = projection() * view();
    float worst = 0.0f;
    for (int k = 0; k < 8; ++k) {
      const QVector3D c(k & 1 ? max.x() : min.x(), k & 2 ? max.y() : min.y(),
                        k & 4 ? max.z() : min.z());
      const QVector4D q = pv * QVector4D(c, 1.0f);
      if (q.w() <= 1e-6f) return;  // a corner behind the camera: keep the sphere fit
      worst = std::max({worst, std::abs(q.x() / q.w()), std::abs(q.y() / q.w())});
    }
    if (worst <= 0.0f) return;
    distance = std::max(radius * 0.5f, distance * (0.25f + 0.75f * worst * margin / 1.0f));
  }
}

void CameraRig::orbit(float dx, float dy) {
  azimuth -= dx * 0.3f;
  elevation = std::clamp(elevation + dy * 0.3f, -89.0f, 90.0f);
}

void CameraRig::pan(float dx, float dy, float viewportHeight) {
  // One pixel at the target's depth, so the point under the cursor follows it.
  const float perPixel =
      2.0f * distance * std::tan(qDegreesToRadians(fovY) * 0.5f) / std::max(1.0f, viewportHeight);
  const QVector3D fwd = (target - position()).normalized();
  const QVector3D right = QVector3D::crossProduct(fwd, up()).normalized();
  target += (-dx * right + dy * up()) * perPixel;
}

void CameraRig::zoom(float steps) {
  distance = std::clamp(distance * std::pow(0.88f, steps), 1.0f, 1e6f);
}

std::optional<QPointF> CameraRig::project(const QVector3D& p, int width, int height) const {
  const QVector4D clip = projection() * view() * QVector4D(p, 1.0f);
  if (clip.w() <= 1e-6f) return std::nullopt;
  const double x = static_cast<double>(clip.x() / clip.w()),
               y = static_cast<double>(clip.y() / clip.w());
  return QPointF((x + 1.0) * 0.5 * width, (1.0 - y) * 0.5 * height);
}

}  // namespace vgt::gui
