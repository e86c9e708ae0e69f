#pragma once
// The runtime's ControlLaw on top of the resolved-rate controller of issue 3
// (vgt/controller/resolved_rate_controller.hpp): DLS, null-space objectives, stop/scale/sns
// limit handling, drift correction and trapezoidal position control. This is the law the
// console and vgt-sim use; SimpleRateLaw stays for builds and tests without the controller.
//
// The adapter only translates: CommandFrame <-> ControlFrame, the speed override into the
// rates and the move profile, StopReason into ControlOutcome. A Hold does not step the
// controller at all (no null-space self-motion while the operator is not commanding), and
// cancels any target so that a paused move re-plans from where it stopped.

#include "vgt/controller/resolved_rate_controller.hpp"
#include "vgt/runtime/control_law.hpp"

namespace vgt {

class ResolvedRateLaw final : public ControlLaw {
 public:
  explicit ResolvedRateLaw(const Manipulator& manipulator, ControllerSettings settings = {});

  const char* name() const override { return "resolved-rate"; }
  void reset(const JointVector& phi) override;
  ControlResult step(const ControlCommand& command, double dt, JointVector& phi, JointVector& real) override;

  // For the settings panel. Change settings only between cycles of a stepped runtime, or
  // through a runtime that is stopped: the controller is not thread-safe.
  ResolvedRateController& controller() { return controller_; }

 private:
  static ControlFrame toControlFrame(const CommandFrame& f);
  ControlResult translate(const StepResult& r, bool targetMove) const;

  const Manipulator& m_;
  ResolvedRateController controller_;
  JointVector phiTarget_;
};

}  // namespace vgt
