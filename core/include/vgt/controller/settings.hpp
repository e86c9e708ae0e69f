#pragma once
// Settings of the resolved-rate controller: which virtual model, how the
// pseudoinverse is damped, how real limits are handled, which null-space objectives run, the
// obstacles they avoid, drift correction and the speed and acceleration limits.
//
// Units are the core's: inches and radians (seconds for time). Settings are copied into the
// controller by ResolvedRateController::setSettings(); nothing here is read by reference
// during a step, so a GUI may edit its own copy freely.

#include "vgt/types.hpp"

#include <variant>
#include <vector>

namespace vgt {

// How the pseudoinverse of the task Jacobian is formed.
enum class DampingMode {
  // Damped least squares J^T (J J^T + lambda^2 I)^-1 with lambda = 0 while sigma_min is above
  // `sigmaThreshold` and lambda^2 = (1 - (sigma_min/threshold)^2) maxDamping^2 below it
  // (Maciejewski/Nakamura): exact away from singularities, bounded near them.
  Adaptive,
  // The paper's undamped Moore-Penrose pseudoinverse J^T (J J^T)^-1 (Eq. 3), for reproducing
  // its figures. A step at an exactly singular J stops with StepCode::Singular.
  Paper,
};

struct DampingSettings {
  DampingMode mode = DampingMode::Adaptive;
  double sigmaThreshold = 0.05;  // singular value (mixed in and rad units) where damping starts
  double maxDamping = 0.05;      // lambda at sigma_min = 0
};

// What happens when a commanded motion would take a real joint (theta_i or a batten L_ki)
// beyond realMin()/realMax().
enum class LimitMode {
  Stop,   // the paper: the jog stops as soon as any real limit would be crossed
  Scale,  // slow down inside the margins, stop exactly at the limit
  Sns,    // saturation in the null space (Flacco, Lee, De Luca 2012): hold a joint at its
          // limit, let the remaining redundancy carry the task, scale the task only if it
          // must; stop only when no redundancy is left
};

struct LimitSettings {
  LimitMode mode = LimitMode::Sns;
  // Scale mode: width of the slow-down band next to each limit, as a fraction of the
  // joint's range (cob_twist_controller starts at 10 %).
  double scaleMargin = 0.10;
  // Scale mode: the slowest speed factor inside the band, so that the limit is reached in
  // finite time instead of approached asymptotically.
  double minScale = 0.05;
  // Scale mode: width of the slow-down band above the minimum clearance
  // (ControllerSettings::clearance), in inches: a member approaching an obstacle slows down
  // in proportion to its distance above the clearance inside the band (down to minScale) and
  // stops on the clearance. Sns builds its clearance rows for the members inside it.
  double clearanceBand = 2.0;
};

// Null-space objectives (Eq. 3's z), combinable: z is the sum of the enabled terms. A gain of
// zero switches a term off. Each term is projected with z - J+ (J z).
struct NullspaceSettings {
  double ones = 0.0;            // (a) z = k * (1, ..., 1) (Eq. 8), self-motion
  double limits = 0.0;          // (b) joint-limit avoidance on the real limits through dL/dPhi
  double manipulability = 0.0;  // (c) gradient of log sqrt(det(J J^T)) of the task Jacobian
  double obstacles = 0.0;       // (d) repulsion of every real truss member from the obstacles
  // (d): members closer than this to an obstacle's surface are pushed away (cob uses 0.1 m).
  double obstacleInfluence = 4.0;  // in
};

// Obstacles, all in {B}. The obstacle objective costs every cycle in proportion to their count;
// this cap keeps the controller step well inside the 4 ms period (docs/safety.md gives the
// measured step time at the cap). Files and the runtime refuse more.
inline constexpr std::size_t kMaxObstacles = 512;
struct SphereObstacle {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 1.0;
};
struct BoxObstacle {
  Pose pose = Pose::Identity();  // the box's centre and axes in {B}
  Eigen::Vector3d halfExtents = Eigen::Vector3d::Ones();
};
struct CapsuleObstacle {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // segment end points
  Eigen::Vector3d b = Eigen::Vector3d::UnitX();
  double radius = 1.0;
};
using Obstacle = std::variant<SphereObstacle, BoxObstacle, CapsuleObstacle>;

// Speed and acceleration limits. Cartesian jog rates and position-control profiles are
// clamped to the Cartesian ones; every real actuator's rate is clamped to the real ones (the
// whole step is scaled uniformly, so the direction of motion is kept).
struct MotionLimits {
  double linearSpeed = 12.0;                 // in/s of {P}'s origin
  double angularSpeed = degToRad(30.0);      // rad/s of {P}
  double linearAccel = 24.0;                 // in/s^2 (position control; jog ramps)
  double angularAccel = degToRad(60.0);      // rad/s^2
  double realLinearSpeed = 6.0;              // in/s of a batten or prismatic joint
  double realAngularSpeed = degToRad(30.0);  // rad/s of a revolute joint
  // When true, Cartesian and joint jog commands are ramped at linearAccel/angularAccel
  // (smooth start and stop of a held button). Off by default so that the paper's run starts
  // at its full 6.5 in/s as in Sec. 4.1.
  bool rampJogs = false;
};

// The hard minimum clearance between every real truss member and every obstacle, in inches:
// no limit mode commands a configuration closer than this (docs/safety.md).
inline constexpr double kDefaultClearance = 2.0;

struct ControllerSettings {
  VirtualModel model = VirtualModel::Exact;
  DampingSettings damping;
  LimitSettings limits;
  NullspaceSettings nullspace;
  std::vector<Obstacle> obstacles;
  double clearance = kDefaultClearance;  // in, the hard minimum member-obstacle distance
  // Cartesian drift correction: the commanded rate gets + driftGain * (X_ref - X) in the
  // controlled rows, with X_ref integrated from the commanded rate, so that jogging one axis
  // holds the others. 1/s; 0 switches it off (the paper's open-loop integration).
  double driftGain = 5.0;
  MotionLimits motion;

  // The settings of the paper's Sec. 4.1 run: Table 1 model, undamped pseudoinverse, stop at
  // the first limit, no null-space motion, open-loop integration.
  static ControllerSettings paper();
};

// Distance from a point to an obstacle's surface (negative inside).
double distanceToObstacle(const Obstacle& obstacle, const Eigen::Vector3d& point);
// Distance from a segment [p, q] to an obstacle's surface (negative when they intersect, as
// far as the penetration is known) and the point of the segment that is closest.
double distanceToObstacle(const Obstacle& obstacle, const Eigen::Vector3d& p,
                          const Eigen::Vector3d& q, Eigen::Vector3d* closestOnSegment = nullptr);

}  // namespace vgt
