#include "vgt/widgets/cell_shapes.hpp"

#include "vgt/config.hpp"
#include "vgt/elements/serial_joint.hpp"
#include "vgt/types.hpp"

namespace vgt::gui {

namespace {

// The limits of the file format (kMaxLength, kMaxAngleDeg), so that what the editor accepts
// the file accepts; sizes strictly positive.
constexpr double kL = kMaxLength;
constexpr double kA = kMaxAngleDeg;
constexpr double kSmall = 0.01;

const ShapeField kSphere[] = {{"centre x (in)", -kL, kL},
                              {"centre y (in)", -kL, kL},
                              {"centre z (in)", -kL, kL},
                              {"radius (in)", kSmall, kL}};
const ShapeField kBox[] = {{"centre x (in)", -kL, kL},         {"centre y (in)", -kL, kL},
                           {"centre z (in)", -kL, kL},         {"roll (deg)", -kA, kA},
                           {"pitch (deg)", -kA, kA},           {"yaw (deg)", -kA, kA},
                           {"half extent x (in)", kSmall, kL}, {"half extent y (in)", kSmall, kL},
                           {"half extent z (in)", kSmall, kL}};
const ShapeField kCapsule[] = {
    {"a x (in)", -kL, kL}, {"a y (in)", -kL, kL}, {"a z (in)", -kL, kL},      {"b x (in)", -kL, kL},
    {"b y (in)", -kL, kL}, {"b z (in)", -kL, kL}, {"radius (in)", kSmall, kL}};

}  // namespace

ShapeKind shapeKind(const Obstacle& o) {
  return static_cast<ShapeKind>(o.index());
}

const char* shapeName(ShapeKind k) {
  static const char* const names[] = {"sphere", "box", "capsule"};
  return names[static_cast<int>(k)];
}

int shapeValueCount(ShapeKind k) {
  static const int counts[] = {4, 9, 7};
  return counts[static_cast<int>(k)];
}

const ShapeField& shapeField(ShapeKind k, int i) {
  switch (k) {
    case ShapeKind::Sphere:
      return kSphere[i];
    case ShapeKind::Box:
      return kBox[i];
    case ShapeKind::Capsule:
      break;
  }
  return kCapsule[i];
}

ShapeValues shapeValues(const Obstacle& o) {
  ShapeValues v{};
  if (const auto* s = std::get_if<SphereObstacle>(&o)) {
    v = {s->centre.x(), s->centre.y(), s->centre.z(), s->radius};
  } else if (const auto* b = std::get_if<BoxObstacle>(&o)) {
    const Eigen::Vector3d c = b->pose.translation(), rpy = rpyFromRotation(b->pose.linear());
    v = {c.x(),
         c.y(),
         c.z(),
         radToDeg(rpy.x()),
         radToDeg(rpy.y()),
         radToDeg(rpy.z()),
         b->halfExtents.x(),
         b->halfExtents.y(),
         b->halfExtents.z()};
  } else {
    const auto& c = std::get<CapsuleObstacle>(o);
    v = {c.a.x(), c.a.y(), c.a.z(), c.b.x(), c.b.y(), c.b.z(), c.radius};
  }
  return v;
}

Obstacle shapeFromValues(ShapeKind k, const ShapeValues& v) {
  switch (k) {
    case ShapeKind::Sphere:
      return SphereObstacle{{v[0], v[1], v[2]}, v[3]};
    case ShapeKind::Box: {
      BoxObstacle b;
      b.pose =
          xyzRpyTransform({v[0], v[1], v[2]}, {degToRad(v[3]), degToRad(v[4]), degToRad(v[5])});
      b.halfExtents = {v[6], v[7], v[8]};
      return b;
    }
    case ShapeKind::Capsule:
      break;
  }
  return CapsuleObstacle{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, v[6]};
}

Obstacle defaultShape(ShapeKind k, const Eigen::Vector3d& c) {
  switch (k) {
    case ShapeKind::Sphere:
      return SphereObstacle{c, 4.0};
    case ShapeKind::Box: {
      BoxObstacle b;
      b.pose.translation() = c;
      b.halfExtents = {6.0, 6.0, 6.0};
      return b;
    }
    case ShapeKind::Capsule:
      break;
  }
  return CapsuleObstacle{c - Eigen::Vector3d(0, 20, 0), c + Eigen::Vector3d(0, 20, 0), 3.0};
}

}  // namespace vgt::gui
