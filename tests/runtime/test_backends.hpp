#pragma once
// Test backends around SimBackend: one that corrupts what the runtime reads (NaN, values
// outside the limits, noise, a backend that is not Ready) and records every command the
// runtime writes, with the measurement the runtime was given in the same cycle, so that a
// test can check each command against an independent statement of the invariant.

#include "vgt/hardware/sim_backend.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/runtime/runtime_config.hpp"

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

namespace vgt::test {

class CorruptingBackend final : public Backend {
 public:
  explicit CorruptingBackend(SimBackend& sim) : sim_(sim) {}

  std::string name() const override { return "corrupting-sim"; }
  Result<> connect() override { return sim_.connect(); }
  void disconnect() override { sim_.disconnect(); }
  bool readMeasured(JointVector& measured, BackendStatus& status) override {
    ++reads;
    const bool got = sim_.readMeasured(measured, status);
    if (got && corrupt) corrupt(measured);
    if (notReady > 0) {
      --notReady;
      if (status.state == BackendState::Ready) status.state = BackendState::Connecting;
    }
    lastGot = got;
    lastRead = measured;
    lastState = status.state;
    return got;
  }
  void writeCommand(const JointVector& commanded) override {
    ++writes;
    if (onWrite) onWrite(commanded);
    sim_.writeCommand(commanded);
  }
  void quickStop() override {
    ++quickStops;
    sim_.quickStop();
  }
  Result<> resetFault() override { return sim_.resetFault(); }
  Result<> permitRecovery(int joint) override { return sim_.permitRecovery(joint); }

  // Applied to every sample before the runtime sees it; empty: none.
  std::function<void(JointVector&)> corrupt;
  // Called with every command, before it reaches the simulated drives.
  std::function<void(const JointVector&)> onWrite;
  int notReady = 0;  // the next this many reads report Connecting instead of Ready
  std::uint64_t reads = 0, writes = 0, quickStops = 0;
  bool lastGot = false;
  JointVector lastRead;
  BackendState lastState = BackendState::Disconnected;

 private:
  SimBackend& sim_;
};

// The invariant, stated independently of the runtime's code: finite, inside [min, max], and
// no further from the previous command than the speed limit times the period (plus 1e-9).
// Returns an empty string, or what is wrong.
inline std::string invariantViolation(const Manipulator& m, const RuntimeConfig& c,
                                      const JointVector& cmd, const JointVector* previous) {
  if (cmd.size() != m.realDof()) return "wrong size";
  for (int j = 0; j < m.realDof(); ++j) {
    const std::string name = m.realNames()[static_cast<std::size_t>(j)];
    if (!std::isfinite(cmd[j])) return name + " not finite";
    if (cmd[j] < m.realMin()[j] || cmd[j] > m.realMax()[j])
      return name + " = " + std::to_string(cmd[j]) + " outside its limits";
    if (previous) {
      const double rate = m.realIsAngle(j) ? c.maxRealAngleRate : c.maxRealLengthRate;
      if (std::abs(cmd[j] - (*previous)[j]) > rate * c.period + 1e-9)
        return name + " jumps from " + std::to_string((*previous)[j]) + " to " +
               std::to_string(cmd[j]);
    }
  }
  return {};
}

}  // namespace vgt::test
