// The backend against the real vgt-drive-sim program (a separate process that hosts the
// virtualcan server), as a user would run them together.

#include "can_test_support.hpp"

#include "vgt/can/bus_thread.hpp"

#include <gtest/gtest.h>

#include <QLoggingCategory>
#include <QProcess>

#include "vgt/version.hpp"

#include <thread>

using namespace vgt;
using namespace vgt::can;
using namespace vgt::can::test;

#ifdef VGT_DRIVE_SIM

namespace {

// These tests are about the program: that its drives answer a master in another process, take
// its command-line faults, and that their going away is seen (the window: can_test_support.hpp).

CanConfig configFor(const Manipulator& m, const std::string& interface) {
  CanConfig c = defaultCanConfig(m);
  c.plugin = "virtualcan";
  c.interface = interface;
  c.realtimePriority = 10;
  c.feedbackMissingCycles = kCrossProcessFeedbackMissingCycles;
  return c;
}

}  // namespace

TEST(DriveSimProcess, BackendJogsThroughTheProgramAndSeesTheBusGo) {
  DriveSim sim;
  ASSERT_TRUE(sim.start("sers-6dof")) << sim.output;
  const auto m = loadManipulator("sers-6dof");
  CanBackend backend(configFor(*m, sim.interface));
  std::string err;
  const Result<> connected = backend.connect();
  ASSERT_TRUE(connected) << connected.error();
  ASSERT_TRUE(becomesReady(backend, 5000, err)) << err << "\n" << sim.output;
  JointVector start;
  BackendStatus s;
  ASSERT_TRUE(backend.readMeasured(start, s));
  EXPECT_TRUE(start.isApprox(*m->startReal, 1e-4));
  const auto r = runLoop(backend, 1.0, 0.004, [&](double t, const JointVector&) {
    JointVector c = start;
    c[1] += 0.5 * std::min(t, 0.6);
    return c;
  });
  ASSERT_FALSE(r.faulted) << r.status.message;
  EXPECT_NEAR(r.lastMeasured[1], start[1] + 0.3, 1e-3);
  // The drives vanish (the program dies, and its virtualcan server with it): a bus error.
  sim.kill();
  EXPECT_TRUE(waitForFault(backend, s, 2000));
  EXPECT_EQ(s.fault, BackendFault::BusError) << s.message;
  EXPECT_FALSE(s.message.empty());
}

TEST(DriveSimProcess, CommandLineFaultInjectionReachesTheBackend) {
  DriveSim sim;
  ASSERT_TRUE(sim.start("sers-6dof", {"--drive-fault", "2@0.3:0x3210"})) << sim.output;
  const auto m = loadManipulator("sers-6dof");
  CanBackend backend(configFor(*m, sim.interface));
  std::string err;
  const Result<> connected = backend.connect();
  ASSERT_TRUE(connected) << connected.error();
  ASSERT_TRUE(becomesReady(backend, 5000, err)) << err;
  const auto r =
      runLoop(backend, 2.0, 0.004, [](double, const JointVector& measured) { return measured; });
  ASSERT_TRUE(r.faulted);
  ASSERT_EQ(r.status.fault, BackendFault::Emergency) << r.status.message;
  EXPECT_EQ(r.status.faultJoint, 1);
  EXPECT_NE(r.status.message.find("0x3210"), std::string::npos) << r.status.message;
}

TEST(DriveSimProcess, HelpAndVersion) {
  ensureQtApplication();
  QProcess p;
  p.start(VGT_DRIVE_SIM, {"--version"});
  ASSERT_TRUE(p.waitForFinished(5000));
  EXPECT_NE(p.readAllStandardOutput().toStdString().find(vgt::kVersion), std::string::npos);
  p.start(VGT_DRIVE_SIM, {"--help"});
  ASSERT_TRUE(p.waitForFinished(5000));
  const std::string help = p.readAllStandardOutput().toStdString();
  for (const char* opt : {"--heartbeat-loss", "--drive-fault", "--drop", "--late", "--bus-silence",
                          "--can-interface", "--can-plugin"})
    EXPECT_NE(help.find(opt), std::string::npos) << opt;
  p.start(VGT_DRIVE_SIM, {"--heartbeat-loss", "x@1"});
  ASSERT_TRUE(p.waitForFinished(5000));
  EXPECT_NE(p.exitCode(), 0);
}

#endif
