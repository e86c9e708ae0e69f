// Snapshots, events and commands across threads; the threaded loop's smoke test; recording.
// Run under ThreadSanitizer by the tsan preset.
#include "runtime_fixture.hpp"

#include "vgt/atomic_file.hpp"
#include "vgt/recording/session_recording.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include <pthread.h>
#include <sched.h>

using namespace vgt;
using vgt::test::RuntimeFixture;

namespace {

TEST(TripleBuffer, ReaderNeverSeesATornValue) {
  struct Item {
    std::uint64_t a = 0;
    std::array<std::uint64_t, 64> copy{};
  };
  TripleBuffer<Item> tb;
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> reads{0};
  std::atomic<bool> failed{false};  // the reader saw a torn or older value: stop the writer
  std::uint64_t written = 0;
  // The writer goes on until the reader has raced it 1000 times: on a busy machine 200000
  // publishes can be over before the reader thread first runs, and then nothing was tested.
  std::thread writer([&] {
    for (std::uint64_t i = 1;
         !failed.load() && (i <= 200000 || reads.load(std::memory_order_relaxed) < 1000); ++i) {
      Item& it = tb.back();
      it.a = i;
      it.copy.fill(i);
      tb.publish();
      written = i;
    }
    done = true;
  });
  std::uint64_t last = 0;
  while (!done.load() && !failed.load()) {
    const Item& it = tb.read();
    for (auto v : it.copy)
      if (v != it.a) {
        ADD_FAILURE() << "torn: " << v << " in an item of " << it.a;
        failed = true;
        break;
      }
    if (it.a < last) {  // never older than what was seen before
      ADD_FAILURE() << "read " << it.a << " after " << last;
      failed = true;
    }
    last = it.a;
    reads.fetch_add(1, std::memory_order_relaxed);
  }
  writer.join();
  if (failed) return;
  EXPECT_EQ(tb.read().a, written);
  EXPECT_GE(reads.load(), 1000U);
}

TEST(SpscRing, DropsWhenFullAndCounts) {
  SpscRing<int, 4> r;
  for (int i = 0; i < 6; ++i) r.push(i);
  EXPECT_EQ(r.dropped(), 2U);
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(r.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(r.pop(v));
}

// A GUI thread reads snapshots and sends jogs while the loop is stepped in virtual time. Each
// snapshot must be one whole cycle: its time matches its cycle number, and its pose is the
// forward kinematics of its own Phi, bit for bit.
TEST_F(RuntimeFixture, SnapshotsAreConsistentUnderConcurrency) {
  connectAndEnable();
  std::atomic<bool> done{false};
  std::atomic<int> bad{0}, reads{0};
  std::thread gui([&] {
    std::uint64_t lastCycle = 0;
    std::vector<Event> ev;
    const Twist rate = (Twist() << 0.5, 0.0, 1.0, 0.0, 0.0, 0.02).finished();
    while (!done.load()) {
      runtime->jogCartesian(rate, {});
      const RuntimeSnapshot s = runtime->snapshot();
      const Pose p = manipulator->chain(VirtualModel::Exact).forward(s.phi);
      if (!(p.matrix() == s.pose.matrix())) ++bad;
      if (std::llround(s.time / 0.004) != static_cast<long long>(s.cycle)) ++bad;
      if (s.cycle < lastCycle) ++bad;
      lastCycle = s.cycle;
      runtime->pollEvents(ev);
      ++reads;
    }
  });
  // The loop side: many cycles, with the GUI racing it. Virtual time, so the GUI's jog stamps
  // are always fresh and the loop keeps jogging. A Release step takes a few microseconds, so
  // 3000 of them can be over before the GUI thread first runs: start racing only once it
  // reads, and go on until it has read a good number of times.
  while (reads.load() == 0) std::this_thread::yield();
  for (int i = 0; i < 3000 || (reads.load() < 200 && i < 200000); ++i) runtime->step();
  done = true;
  gui.join();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_GE(reads.load(), 200);
  EXPECT_EQ(sim->refusedCommands(), 0);
}

// Poll `pred` every 5 ms, for 2 s at most.
template <class Pred>
bool waitFor(Pred pred) {
  for (int i = 0; i < 400 && !pred(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return pred();
}

// A SERS runtime on the steady clock with the control law `Law` (start it with startEnabled).
template <class Law>
struct Threaded {
  explicit Threaded(RuntimeConfig config = {}) : rt(*m, sim, law, clock, config) {}
  std::unique_ptr<Manipulator> m = loadManipulator("sers-8dof");
  SteadyClock clock;
  SimBackend sim{*m, clock};
  Law law{*m};
  Runtime rt;
};

// Connect, start the loop thread, enable: the threaded runtime ready to jog.
void startEnabled(Runtime& rt) {
  const Result<> connected = rt.connect();
  ASSERT_TRUE(connected) << connected.error();
  const Result<> started = rt.start();
  ASSERT_TRUE(started) << started.error();
  ASSERT_TRUE(waitFor([&] { return rt.snapshot().connected; }));
  rt.enable();
  ASSERT_TRUE(waitFor([&] { return rt.snapshot().mode == Mode::Enabled; }));
}

TEST(ThreadedRuntime, LoopRunsAndAnswersCommands) {
  Threaded<ResolvedRateLaw> t;
  Runtime& rt = t.rt;
  SimBackend& sim = t.sim;
  ASSERT_NO_FATAL_FAILURE(startEnabled(rt));
  const double l0 = rt.snapshot().realCommanded[2];
  // Jog from two threads at once (a key and a button), reading snapshots from a third.
  std::atomic<bool> done{false};
  std::thread reader([&] {
    std::vector<Event> ev;
    while (!done.load()) {
      (void)rt.snapshot();
      rt.pollEvents(ev);
      (void)rt.statistics();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  std::thread jogger([&] {
    for (int i = 0; i < 20; ++i) {
      rt.jogReal(2, 1.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  for (int i = 0; i < 20; ++i) {
    rt.deadman();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  jogger.join();
  // Released: it stops by itself.
  EXPECT_TRUE(waitFor([&] { return rt.snapshot().mode == Mode::Enabled; }));
  EXPECT_GT(rt.snapshot().realCommanded[2], l0);
  rt.emergencyStop();
  EXPECT_TRUE(waitFor([&] { return rt.snapshot().mode == Mode::Fault; }));
  done = true;
  reader.join();
  rt.stop();
  const LoopStatistics st = rt.statistics();
  EXPECT_GT(st.cycles, 10U);
  EXPECT_GT(st.periodP50, 0.0);
  EXPECT_GE(st.periodMax, st.periodP99);
  EXPECT_GE(st.periodP99, st.periodP50);
  EXPECT_EQ(sim.refusedCommands(), 0);
  std::printf(
      "threaded loop: %llu cycles, period p50 %.3f ms, p99 %.3f ms, max %.3f ms, overruns %llu, "
      "cycle p50 %.1f us, p99 %.1f us, max %.1f us\n",
      static_cast<unsigned long long>(st.cycles), st.periodP50 * 1e3, st.periodP99 * 1e3,
      st.periodMax * 1e3, static_cast<unsigned long long>(st.overruns), st.execP50 * 1e6,
      st.execP99 * 1e6, st.execMax * 1e6);
}

// The console changes the limit mode and the null space from its UI thread while the loop runs
// (under TSan this is the test that the hand-over is race-free).
TEST(ThreadedRuntime, SettingsRequestedWhileTheLoopRuns) {
  Threaded<ResolvedRateLaw> t;
  Runtime& rt = t.rt;
  ResolvedRateLaw& law = t.law;
  ASSERT_NO_FATAL_FAILURE(startEnabled(rt));
  ControllerSettings s;
  const Obstacle farSphere = SphereObstacle{Eigen::Vector3d(0, 200, 0), 5.0};
  for (int i = 0; i < 40; ++i) {
    s.limits.mode = i % 2 ? LimitMode::Stop : LimitMode::Scale;
    s.nullspace.ones = i % 3 ? 0.0 : 0.05;
    // One element at a time: GCC 12 at -O3 reports a false -Wstringop-overflow inside
    // std::variant for vector::assign(n, value).
    s.obstacles.clear();
    for (int k = 0; k < i % 4; ++k) s.obstacles.push_back(farSphere);
    ASSERT_TRUE(law.requestSettings(s));
    rt.jogCartesian((Twist() << 0, 0, 1.0, 0, 0, 0).finished(), {});
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  rt.stopMotion();
  ASSERT_TRUE(waitFor([&] { return rt.snapshot().mode == Mode::Enabled; }));
  rt.stop();
  // With the loop stopped the controller may be read: it holds the last request.
  EXPECT_EQ(law.controller().settings().limits.mode, LimitMode::Stop);
  EXPECT_EQ(law.controller().settings().obstacles.size(), 3U);
  EXPECT_EQ(t.sim.refusedCommands(), 0);
}

// Whether this process may run a thread SCHED_FIFO, found out on a thread of its own.
bool fifoAllowed() {
  bool ok = false;
  std::thread probe([&] {
    sched_param sp{};
    sp.sched_priority = 1;
    ok = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  });
  probe.join();
  return ok;
}

TEST(ThreadedRuntime, RealTimePriorityIsTakenOrRefusedWithAReason) {
  RuntimeConfig c;
  c.realtimePriority = 3;
  Threaded<ResolvedRateLaw> t(c);
  Runtime& rt = t.rt;
  const Result<> connected = rt.connect();
  ASSERT_TRUE(connected) << connected.error();
  const Result<> started = rt.start();
  ASSERT_TRUE(started) << started.error();
  std::vector<Event> ev;
  std::string seen;
  waitFor([&] {
    rt.pollEvents(ev);
    for (const auto& e : ev)
      if (std::string(e.message()).find("real-time priority 3") != std::string::npos)
        seen = e.message();
    return !seen.empty();
  });
  rt.stop();
  if (fifoAllowed())
    EXPECT_NE(seen.find("control loop at real-time priority 3"), std::string::npos) << seen;
  else
    EXPECT_NE(seen.find("refused"), std::string::npos) << seen;
}

TEST(ThreadedRuntime, VirtualClockRuntimeCannotBeStarted) {
  auto m = loadManipulator("sers-8dof");
  VirtualClock clock;
  SimBackend sim(*m, clock);
  ResolvedRateLaw law(*m);
  Runtime rt(*m, sim, law, clock);
  const Result<> started = rt.start();
  EXPECT_FALSE(started);
  EXPECT_FALSE(started.error().empty());
}

TEST_F(RuntimeFixture, RecordsEveryCycleToMcap) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("vgt-record-" + std::to_string(::getpid()) + ".mcap");
  std::filesystem::remove(path);
  const Result<> recording = runtime->startRecording(path.string());
  ASSERT_TRUE(recording) << recording.error();
  std::vector<std::uint64_t> cycles;
  for (int i = 0; i < 300; ++i) {
    if (i == 5) runtime->enable();
    if (i > 10 && i % 10 == 0) runtime->jogReal(2, 1.0);
    step();
    cycles.push_back(runtime->snapshot().cycle);
  }
  ASSERT_TRUE(runtime->stopRecording());
  step(20);  // not recorded
  const Result<SessionRecording> r = SessionRecording::open(path.string());
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->cycleCount(), cycles.size());
  EXPECT_EQ(r->stateAt(r->startTime())->cycle, cycles.front());
  EXPECT_EQ(r->stateAt(r->endTime())->cycle, cycles.back());
  EXPECT_EQ(runtime->statistics().droppedRecords, 0U);
  std::filesystem::remove(path);
}

TEST_F(RuntimeFixture, ARecordingNeverReplacesAnExistingFile) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("vgt-record-existing-" + std::to_string(::getpid()) + ".mcap");
  { std::ofstream(path) << "an earlier recording\n"; }
  const Result<> started = runtime->startRecording(path.string());
  EXPECT_FALSE(started);
  EXPECT_NE(started.error().find(path.string()), std::string::npos) << started.error();
  step(10);  // the loop runs on, unrecorded
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "an earlier recording");
  std::filesystem::remove(path);
}

}  // namespace
