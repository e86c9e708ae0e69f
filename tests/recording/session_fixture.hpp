#pragma once
// A SERS runtime in virtual time on the product's law, recording: the test captures the
// runtime's own snapshot after every cycle and its events as pollEvents() gives them, to check
// the recording against.
#include "vgt/config.hpp"
#include "vgt/hardware/sim_backend.hpp"
#include "vgt/recording/session_recorder.hpp"
#include "vgt/recording/session_recording.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

namespace vgt::test {

class SessionFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = std::filesystem::temp_directory_path() /
          ("vgt-session-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    manipulator = loadManipulator("sers-8dof");
    clock = std::make_unique<VirtualClock>();
    sim = std::make_unique<SimBackend>(*manipulator, *clock);
    law = std::make_unique<ResolvedRateLaw>(*manipulator);
    runtime = std::make_unique<Runtime>(*manipulator, *sim, *law, *clock, config);
    const Result<> connected = runtime->connect();
    ASSERT_TRUE(connected) << connected.error();
  }
  void TearDown() override {
    runtime.reset();
    if (!std::getenv("VGT_KEEP_TEST_FILES")) std::filesystem::remove_all(dir);
  }

  // One cycle; its published state and its events are kept.
  void step(int n = 1) {
    for (int i = 0; i < n; ++i) {
      runtime->step();
      states.push_back(runtime->snapshot());
      runtime->pollEvents(events);
    }
  }
  std::string file(const std::string& name) const { return (dir / name).string(); }

  RuntimeConfig config;
  std::filesystem::path dir;
  std::unique_ptr<Manipulator> manipulator;
  std::unique_ptr<VirtualClock> clock;
  std::unique_ptr<SimBackend> sim;
  std::unique_ptr<ControlLaw> law;
  std::unique_ptr<Runtime> runtime;
  std::vector<RuntimeSnapshot> states;
  std::vector<Event> events;
};

// Every field of two snapshots, named in the failure.
inline void expectSameState(const RuntimeSnapshot& a, const RuntimeSnapshot& b) {
  SCOPED_TRACE("cycle " + std::to_string(a.cycle));
  EXPECT_EQ(a.cycle, b.cycle);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.fault, b.fault);
  EXPECT_STREQ(a.faultText, b.faultText);
  EXPECT_EQ(a.estop, b.estop);
  EXPECT_EQ(a.connected, b.connected);
  EXPECT_EQ(a.backendState, b.backendState);
  EXPECT_EQ(a.paused, b.paused);
  EXPECT_EQ(a.jogActive, b.jogActive);
  EXPECT_EQ(a.phi, b.phi);
  EXPECT_EQ(a.realCommanded, b.realCommanded);
  EXPECT_EQ(a.realMeasured, b.realMeasured);
  EXPECT_EQ(a.pose.translation(), b.pose.translation());
  EXPECT_LT((a.pose.linear() - b.pose.linear()).cwiseAbs().maxCoeff(), 1e-14);
  if (std::isnan(a.sigmaMin))
    EXPECT_TRUE(std::isnan(b.sigmaMin));
  else
    EXPECT_EQ(a.sigmaMin, b.sigmaMin);
  if (std::isnan(a.conditionNumber))
    EXPECT_TRUE(std::isnan(b.conditionNumber));
  else
    EXPECT_EQ(a.conditionNumber, b.conditionNumber);
  EXPECT_EQ(a.singular, b.singular);
  EXPECT_EQ(a.limitJoint, b.limitJoint);
  EXPECT_EQ(a.limitAtMax, b.limitAtMax);
  EXPECT_EQ(a.unfollowable, b.unfollowable);
  EXPECT_EQ(a.clearance, b.clearance);
  EXPECT_EQ(a.clearanceMember, b.clearanceMember);
  EXPECT_EQ(a.clearanceObstacle, b.clearanceObstacle);
  EXPECT_EQ(a.bindingMember, b.bindingMember);
  EXPECT_EQ(a.bindingObstacle, b.bindingObstacle);
  EXPECT_EQ(a.speedOverride, b.speedOverride);
  EXPECT_EQ(a.recoveryJoint, b.recoveryJoint);
  EXPECT_EQ(a.recoverableJoint, b.recoverableJoint);
  EXPECT_EQ(a.programIndex, b.programIndex);
  EXPECT_EQ(a.programSize, b.programSize);
  EXPECT_EQ(a.dwelling, b.dwelling);
  EXPECT_EQ(a.overruns, b.overruns);
}

}  // namespace vgt::test
