#include "replay_fixture.hpp"

#include "vgt/hardware/sim_backend.hpp"
#include "vgt/recording/session_recorder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace vgt::gui::test {

Result<RuntimeSnapshot> KeptRecording::stateAt(double time) const {
  ++reads;
  if (cycles.empty()) return fail(file + ": no cycles");
  auto it = std::upper_bound(cycles.begin(), cycles.end(), time,
                             [](double t, const RuntimeSnapshot& s) { return t < s.time; });
  return it == cycles.begin() ? cycles.front() : *(it - 1);
}

LoopStatistics KeptRecording::loopAt(double) const {
  return {};
}

RecordedRun recordRun(double jogSeconds, double afterSeconds, const std::string& mcapPath) {
  RecordedRun run;
  auto rc = virtualConsole();
  if (!rc) return run;
  auto* sim = dynamic_cast<SimBackend*>(&rc->backend());
  EXPECT_NE(sim, nullptr);
  const double period = rc->options().runtime.period;
  run.recording.controlPeriod = period;
  std::uint64_t lastId = 0;
  ConsoleState cs;
  auto keep = [&] {
    run.recording.cycles.push_back(rc->runtime().snapshot());
    rc->snapshot(cs);
    for (const ConsoleEvent& e : cs.events) {
      if (e.id <= lastId) continue;
      lastId = e.id;
      Event ev;
      ev.time = e.time;
      ev.severity = e.severity;
      ev.kind = e.kind;
      std::strncpy(ev.text, e.text.c_str(), sizeof ev.text - 1);
      run.recording.log.push_back(ev);
      if (e.severity == Severity::Error && run.faultTime < 0) run.faultTime = e.time;
    }
    run.live.push_back(cs);
  };
  rc->snapshot(cs);
  run.eventsBefore = cs.events.size();
  if (!mcapPath.empty()) {
    // Small chunks, so that even this short run has several (a cut file keeps some).
    RecordingOptions ro;
    ro.path = mcapPath;
    ro.chunkSize = std::size_t{16} << 10;
    ro.syncChunks = false;
    const Result<std::string> started = rc->runtime().startRecording(ro);
    EXPECT_TRUE(started) << started.error();
  }
  rc->setSpeedOverride(1.0);
  rc->enable(true);
  const int jogCycles = static_cast<int>(std::lround(jogSeconds / period));
  const int afterCycles = static_cast<int>(std::lround(afterSeconds / period));
  for (int i = 0; i < jogCycles + afterCycles; ++i) {
    // The console's own settings, which the recording keeps among the operator's commands.
    if (i == 2) rc->setLimitMode(LimitMode::Sns);
    if (i == 3) rc->setNullSpace(NullSpaceObjective::Ones, 0.5);
    if (i == 4) rc->setJogFrame(ControlFrame::user(Pose::Identity()), "user1");
    if (i == 5) rc->setClearance(3.0);
    // A cell loaded during the session, far from the truss: a sphere and a box.
    if (i == 6) {
      BoxObstacle box;
      box.pose.translation() = Eigen::Vector3d(-400, 250, 30);
      box.pose.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      box.halfExtents = Eigen::Vector3d(20, 10, 5);
      rc->setCell({{SphereObstacle{Eigen::Vector3d(600, -300, 40), 25.0}, box}, {"tank", ""}},
                  "mid-session.json");
    }
    if (i >= 10 && i < jogCycles && i % 5 == 0)
      rc->jogCartesian((Twist() << 0, 0, 1.0, 0, 0, 0).finished());
    if (i == jogCycles && sim) sim->injectDriveFault(rc->runtime().manipulator().realIndex("L22"));
    rc->advance(period);
    keep();
  }
  if (!mcapPath.empty()) {
    const Result<> stopped = rc->runtime().stopRecording();
    EXPECT_TRUE(stopped) << stopped.error();
  }
  return run;
}

}  // namespace vgt::gui::test
