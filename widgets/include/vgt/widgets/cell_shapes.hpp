#pragma once
// The numbers of an obstacle as the cell editor shows them, in {B}, inches and degrees:
// a sphere's centre and radius; a box's centre, roll-pitch-yaw and half extents; a capsule's
// end points a and b and radius. Reading them back gives the same obstacle.

#include "vgt/controller/settings.hpp"

#include <array>

namespace vgt::gui {

enum class ShapeKind { Sphere = 0, Box = 1, Capsule = 2 };
inline constexpr int kMaxShapeValues = 9;

struct ShapeField {
  const char* label;  // "centre x (in)"
  double min, max;    // what the editor accepts
};

ShapeKind shapeKind(const Obstacle& o);
const char* shapeName(ShapeKind k);  // "sphere", "box", "capsule", the file's words
int shapeValueCount(ShapeKind k);
const ShapeField& shapeField(ShapeKind k, int i);

using ShapeValues = std::array<double, kMaxShapeValues>;
ShapeValues shapeValues(const Obstacle& o);
Obstacle shapeFromValues(ShapeKind k, const ShapeValues& v);
// A new obstacle of that kind, of a size a person can see, centred at `centre`.
Obstacle defaultShape(ShapeKind k, const Eigen::Vector3d& centre);

}  // namespace vgt::gui
