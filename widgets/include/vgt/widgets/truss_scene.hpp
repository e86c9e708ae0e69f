#pragma once
// What the 3D view draws, as plain data: a list of cylinders, spheres and boxes with colours,
// built from a manipulator and a ConsoleState. It knows nothing about Qt3D, so it is tested
// without rendering, and both the Qt3D view and the 2D fallback (QPainter) draw the same list.

#include "vgt/controller/settings.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"

#include <QColor>
#include <QQuaternion>
#include <QVector3D>

#include <limits>
#include <memory>
#include <vector>

namespace vgt::gui {

// Margin to the nearest limit as a fraction of the range; green above `amber`, amber above
// `red`, red below (and outside the range).
enum class MarginBand { Green, Amber, Red };
struct MarginThresholds {
  double amber = 0.15;
  double red = 0.05;
};
double marginFraction(double value, double min, double max);
MarginBand marginBand(double value, double min, double max, MarginThresholds t = {});
QColor bandColor(MarginBand band);

// A member's clearance to the cell against the minimum clearance `c`: green (normal) at 2c
// and beyond, amber under 2c, red under c (and inside an obstacle).
MarginBand clearanceBand(double distance, double minimum);

// Fixed colours, shared by the views and by the screenshot tests that look for them.
namespace palette {
inline const QColor rigid{150, 150, 155};
inline const QColor nodeOffset{90, 90, 95};
inline const QColor node{60, 60, 66};
inline const QColor staticSection{120, 125, 135};
inline const QColor baseJoint{40, 70, 140};
inline const QColor pedestal{85, 90, 100};
inline const QColor tool{230, 0, 230};  // the {P} marker; the tests find it in the image
inline const QColor ghost{70, 160, 255};
inline const QColor path{255, 200, 0};
inline const QColor waypoint{0, 200, 220};
// Violet: apart from the amber and red of the proximity colours that members near it take.
inline const QColor obstacle{120, 90, 220};
inline const QColor grid{95, 100, 112};
inline const QColor axisX{220, 40, 40};
inline const QColor axisY{40, 180, 40};
inline const QColor axisZ{40, 80, 230};
inline const QColor background{42, 46, 54};
inline const QColor actuatorGreen{40, 200, 60};
inline const QColor actuatorAmber{255, 165, 0};
inline const QColor actuatorRed{235, 30, 30};
}  // namespace palette

enum class SceneRole {
  Rigid,
  NodeOffset,
  Actuator,
  StaticSection,
  BaseJoint,
  Pedestal,
  Node,
  Tool,
  Ghost,
  GhostAxis,
  FrameAxis,
  Path,
  Waypoint,
  Obstacle,
  Grid,
};

struct SceneCylinder {
  QVector3D a, b;
  float radius = 1.0f;
  QColor color;
  float alpha = 1.0f;
  SceneRole role = SceneRole::Rigid;
  int realIndex = -1;  // actuators: the real joint
  int member = -1;     // truss members: the index into TrussGeometry::members
  // Truss members: the distance to the nearest obstacle (infinity without a cell), and its band.
  double clearance = std::numeric_limits<double>::infinity();
  MarginBand clearanceBand = MarginBand::Green;
};

struct SceneSphere {
  QVector3D center;
  float radius = 1.0f;
  QColor color;
  float alpha = 1.0f;
  SceneRole role = SceneRole::Node;
};

struct SceneBox {
  QVector3D center, size;  // size: the edge lengths along the box's own axes
  QColor color;
  float alpha = 1.0f;
  SceneRole role = SceneRole::Obstacle;
  QQuaternion rotation;  // of the box's axes in {B} (identity: aligned with {B})
};

struct SceneContent {
  std::vector<SceneCylinder> cylinders;
  std::vector<SceneSphere> spheres;
  std::vector<SceneBox> boxes;
  QVector3D boundsMin, boundsMax;  // of the truss itself (for "fit")
  QVector3D tool;                  // {P}'s origin
  bool fromMeasured = false;       // false: measured lengths could not be assembled, Phi used
};

struct SceneOptions {
  bool ghost = true;   // the virtual serial model
  bool frames = true;  // {B}, {P}, {F}
  bool path = true;    // the path of {P}
  bool waypoints = true;
  bool obstacles = true;  // the cell (drawn; members take their proximity colours regardless)
  bool grid = true;
};

// The path of {P}: a decimated trail of recent positions.
class PathTrail {
 public:
  explicit PathTrail(double minStep = 0.25, std::size_t maxPoints = 1500)
      : minStep_(minStep), max_(maxPoints) {}
  void add(const Eigen::Vector3d& p);
  void clear() { points_.clear(); }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }

 private:
  double minStep_;
  std::size_t max_;
  std::vector<Eigen::Vector3d> points_;
};

class TrussScene {
 public:
  explicit TrussScene(std::shared_ptr<const Manipulator> manipulator);

  const Manipulator& manipulator() const { return *manip_; }
  SceneOptions options;
  MarginThresholds thresholds;

  // Sizes follow the manipulator's size, so every config looks the same.
  double extent() const { return extent_; }
  double floorZ() const { return floorZ_; }
  double gridSpacing() const { return gridSpacing_; }

  SceneContent build(const ConsoleState& state, const std::vector<Eigen::Vector3d>& path,
                     const std::vector<Pose>& waypoints) const;

 private:
  void addTriad(SceneContent& c, const Pose& pose, double length) const;
  static void addObstacle(SceneContent& c, const Obstacle& obstacle);

  std::shared_ptr<const Manipulator> manip_;
  double extent_ = 100.0;
  double floorZ_ = -24.0;
  double gridSpacing_ = 12.0;
  QVector3D gridMin_, gridMax_;
};

inline QVector3D toQt(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

}  // namespace vgt::gui
