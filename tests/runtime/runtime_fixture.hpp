#pragma once
// A SERS runtime in virtual time on the product's law (ResolvedRateLaw): one VirtualClock
// drives the loop and the simulated servos, so every run is deterministic and no test depends
// on the host's speed.

#include "simple_rate_law.hpp"

#include "vgt/config.hpp"
#include "vgt/hardware/sim_backend.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vgt::test {

class RuntimeFixture : public ::testing::Test {
 protected:
  void build(SimBackendOptions simOptions = {}, RuntimeConfig config = {}) {
    runtime.reset();  // it refers to the backend and the law: it goes first
    law.reset();
    sim.reset();
    manipulator = loadManipulator("sers-8dof");
    clock = std::make_unique<VirtualClock>();
    sim = std::make_unique<SimBackend>(*manipulator, *clock, simOptions);
    if (useFake)
      law = std::make_unique<SimpleRateLaw>(*manipulator);
    else
      law = std::make_unique<ResolvedRateLaw>(*manipulator);
    runtime = std::make_unique<Runtime>(*manipulator, *sim, *law, *clock, config);
    const Result<> connected = runtime->connect();
    ASSERT_TRUE(connected) << connected.error();
  }
  void SetUp() override { build(); }

  double period() const { return runtime->config().period; }
  int cyclesFor(double seconds) const { return static_cast<int>(std::ceil(seconds / period())); }

  // One cycle, plus the checks every test wants: nothing outside the limits was commanded.
  void step(int n = 1) {
    for (int i = 0; i < n; ++i) {
      runtime->step();
      const JointVector cmd = sim->lastCommand();
      for (int j = 0; j < manipulator->realDof(); ++j) {
        ASSERT_GE(cmd[j], manipulator->realMin()[j])
            << manipulator->realNames()[static_cast<std::size_t>(j)];
        ASSERT_LE(cmd[j], manipulator->realMax()[j])
            << manipulator->realNames()[static_cast<std::size_t>(j)];
      }
    }
  }
  // Step until `pred` holds; returns the number of cycles taken, or -1.
  int stepUntil(const std::function<bool()>& pred, int maxCycles) {
    for (int i = 1; i <= maxCycles; ++i) {
      step();
      if (pred()) return i;
    }
    return -1;
  }
  void connectAndEnable() {
    ASSERT_GT(stepUntil([&] { return runtime->snapshot().connected; }, 10), 0);
    runtime->enable();
    step();
    ASSERT_EQ(runtime->snapshot().mode, Mode::Enabled);
  }
  std::vector<Event> events() {
    std::vector<Event> out;
    runtime->pollEvents(out);
    all.insert(all.end(), out.begin(), out.end());
    return out;
  }
  bool sawEvent(EventKind kind, const std::string& text) {
    events();
    for (const auto& e : all)
      if (e.kind == kind && std::string(e.message()).find(text) != std::string::npos) return true;
    return false;
  }
  Mode mode() { return runtime->snapshot().mode; }
  // The measured position as the runtime may command it: the encoder may read a hair outside
  // a limit that the joint sits on (theta2 starts on its minimum), never commanded as such.
  JointVector clampToLimits(JointVector l) const {
    for (int j = 0; j < l.size(); ++j)
      l[j] = std::clamp(l[j], manipulator->realMin()[j], manipulator->realMax()[j]);
    return l;
  }

  std::unique_ptr<Manipulator> manipulator;
  std::unique_ptr<VirtualClock> clock;
  std::unique_ptr<SimBackend> sim;
  std::unique_ptr<ControlLaw> law;
  bool useFake = false;  // the test fake SimpleRateLaw instead of ResolvedRateLaw
  std::unique_ptr<Runtime> runtime;
  std::vector<Event> all;
};

// How close a move to a joint-space target ends: the resolved-rate controller reports
// TargetReached once every virtual joint is within 1e-6 (rad or in) of the target, at rest.
inline constexpr double kJointTargetTolerance = 1e-6;

inline double maxAbsDiff(const JointVector& a, const JointVector& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

}  // namespace vgt::test
