#pragma once
// The runtime's ControlLaw on top of the resolved-rate controller
// (vgt/controller/resolved_rate_controller.hpp): DLS, null-space objectives, stop/scale/sns
// limit handling, drift correction and trapezoidal position control. This is the law the
// console, vgt-sim and the runtime's tests run.
//
// The adapter only translates: the speed override (ControlCommand::scale, clamped by the
// runtime) into the rates and the move profile, the controller's StepResult into a
// ControlResult. A Hold does not step the controller at all (no null-space self-motion while
// the operator is not commanding), and cancels any target so that a paused move re-plans from
// where it stopped.

#include "vgt/controller/resolved_rate_controller.hpp"
#include "vgt/result.hpp"
#include "vgt/runtime/control_law.hpp"

#include <atomic>
#include <mutex>
#include <string>

namespace vgt {

class ResolvedRateLaw final : public ControlLaw {
 public:
  explicit ResolvedRateLaw(const Manipulator& manipulator, const ControllerSettings& settings = {});

  const char* name() const override { return "resolved-rate"; }
  void reset(const JointVector& phi) override;
  ControlResult step(const ControlCommand& command, double dt, JointVector& phi,
                     JointVector& real) override;
  ControlResult held() const override;

  // Direct access: only between cycles of a stepped runtime, or with the runtime stopped (the
  // controller is not thread-safe).
  ResolvedRateController& controller() { return controller_; }

  // From any thread, while the loop runs (the console's limit-mode and null-space controls):
  // the settings take effect at the start of a later step(). The caller copies them in under
  // a mutex the loop only ever try-locks, so the loop never waits; the copy into the
  // controller reuses its storage and allocates only when the obstacle list grows.
  // Refuses more than kMaxObstacles obstacles, with the reason.
  Result<> requestSettings(const ControllerSettings& settings);

 private:
  ControlResult translate(const StepResult& r) const;

  void applyRequestedSettings();

  const Manipulator& manipulator_;
  ResolvedRateController controller_;
  JointVector phiTarget_;
  std::mutex requestMutex_;
  ControllerSettings requested_;
  std::atomic<bool> requestPending_{false};
};

}  // namespace vgt
