#pragma once
// The runtime's view of a controller: a small interface so that the runtime does not depend
// on one controller's API. A ControlLaw owns the virtual joints Phi between cycles; each cycle
// the runtime hands it one command and the period and gets back the new Phi and the commanded
// real joints L. The product's implementation is the adapter to the resolved-rate controller
// (runtime/resolved_rate_law.hpp).
//
// Contract, relied on by the runtime's safety checks:
// - step() never allocates and never blocks;
// - the L it returns lies within the manipulator's real limits, or the law returns
//   a failed() status and leaves Phi and L where they were;
// - after reset(phi), a Hold step returns L = module IK of phi (no motion).

#include "vgt/frame.hpp"
#include "vgt/step_status.hpp"
#include "vgt/types.hpp"

#include <cstdint>
#include <limits>

namespace vgt {

// Where a move goes. Values are in the core's units (rad, in).
struct MoveTarget {
  enum class Kind : std::uint8_t { Virtual, Real, Cartesian };  // Cartesian: a pose of {P}
  Kind kind = Kind::Virtual;
  JointVector joints;            // Phi (Virtual) or L (Real)
  Pose pose = Pose::Identity();  // pose of {P} in {F} (Cartesian)
  ControlFrame frame;            // for Cartesian
  double speed = 1.0;            // fraction of the law's maximum speed, (0, 1]
};

struct ControlCommand {
  enum class Kind : std::uint8_t {
    Hold,          // stay where Phi is
    CartesianJog,  // twist (v, w) of {P} expressed in `frame`
    VirtualJog,    // rate of virtual joint `joint`
    RealJog,       // rate of real joint `joint`, the module's other actuators held
    MoveTo,        // position control towards `target`
  };
  Kind kind = Kind::Hold;
  Twist twist = Twist::Zero();
  ControlFrame frame;
  int joint = -1;
  double jointRate = 0.0;
  MoveTarget target;
  // The speed override, in [kMinSpeedOverride, kMaxSpeedOverride] (runtime_config.hpp: the
  // runtime clamps it), by which the law scales every rate and speed.
  double scale = 1.0;
  // True on the first cycle of a new command (a new jog, a new target): lets the law restart
  // its profiles.
  bool fresh = false;
};

struct ControlResult {
  StepStatus status;      // Held for a Hold command
  bool damped = false;    // moved with damping on, near a singularity
  double sigmaMin = 0.0;  // smallest singular value of the task Jacobian (NaN if unknown)
  double conditionNumber = 0.0;
  // Part of a Cartesian command the task cannot follow, in {F} (zero if none).
  Twist unfollowable = Twist::Zero();
};

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  virtual const char* name() const = 0;
  // Take Phi as the present configuration (after connect, enable or a fault reset). The next
  // Hold returns L = IK(phi).
  virtual void reset(const JointVector& phi) = 0;
  // One control cycle. `phi` and `real` receive the new virtual and commanded real joints.
  virtual ControlResult step(const ControlCommand& command, double dt, JointVector& phi,
                             JointVector& real) = 0;
  // What a Hold step would report now, without stepping: after reset(phi), the metrics of
  // that Phi, so that the singularity readout is true before the first control cycle. A law
  // that does not know them reports NaN.
  virtual ControlResult held() const {
    ControlResult r;
    r.status.code = StepCode::Held;
    r.sigmaMin = r.conditionNumber = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
};

}  // namespace vgt
