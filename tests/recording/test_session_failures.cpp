// What happens when recording cannot keep up or cannot write: a writer that falls behind the
// threaded loop is reported by a warning event (never silently) and then stops the recording;
// a write error (a file size limit, as a full disk) stops the recording with a warning naming
// the file; the loop goes on in both. Rotation at a size cap splits a session into files that
// together hold every cycle. File names and the default directory.
#include "session_fixture.hpp"

#include "vgt/runtime/clock.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <thread>

#include <sys/resource.h>

namespace vgt::test {
namespace {

std::atomic<bool> gStall{false};

void stallWriter() {
  while (gStall.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

bool sawEvent(const std::vector<Event>& events, EventKind kind, const std::string& text) {
  for (const Event& e : events)
    if (e.kind == kind && std::string(e.message()).find(text) != std::string::npos) return true;
  return false;
}

TEST(SessionRecorderThreaded, AWriterBehindTheLoopIsReportedThenStopsTheRecordingNotTheLoop) {
  auto m = loadManipulator("sers-8dof");
  SteadyClock clock;
  SimBackend sim(*m, clock);
  ResolvedRateLaw law(*m);
  RuntimeConfig config;
  config.period = 0.0005;         // fills the ring in about half a second
  config.overrunFaultCycles = 0;  // a slow host (ThreadSanitizer) must not fault the loop
  config.feedbackMissingCycles = 1000000;
  Runtime rt(*m, sim, law, clock, config);
  ASSERT_TRUE(rt.connect());
  const auto dir =
      std::filesystem::temp_directory_path() / ("vgt-session-behind-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "behind.mcap").string();
  ASSERT_TRUE(rt.startRecording(path));
  ASSERT_TRUE(rt.start());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  vgt::detail::setRecorderWriterHook(stallWriter);
  gStall = true;
  std::vector<Event> events;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!sawEvent(events, EventKind::Recording, "recording stopped") &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    rt.pollEvents(events);
  }
  const std::uint64_t cyclesAtStop = rt.snapshot().cycle;
  gStall = false;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  rt.pollEvents(events);
  EXPECT_GT(rt.snapshot().cycle, cyclesAtStop);  // the loop went on
  rt.stop();
  vgt::detail::setRecorderWriterHook(nullptr);
  EXPECT_TRUE(sawEvent(events, EventKind::Recording, "records dropped, writer behind"));
  EXPECT_TRUE(sawEvent(events, EventKind::Recording, "recording stopped: the writer fell behind"));
  EXPECT_TRUE(sawEvent(events, EventKind::Recording, path));
  EXPECT_GT(rt.statistics().droppedRecords, 0U);
  EXPECT_FALSE(rt.recording());
  const Result<> stopped = rt.stopRecording();
  EXPECT_FALSE(stopped);
  EXPECT_NE(stopped.error().find(path), std::string::npos) << stopped.error();
  // What was written before is a recording: its cycles follow each other without a hole.
  const Result<SessionRecording> r = SessionRecording::open(path);
  ASSERT_TRUE(r) << r.error();
  ASSERT_GT(r->cycleCount(), 0U);
  EXPECT_EQ(r->stateAt(r->endTime())->cycle - r->stateAt(r->startTime())->cycle + 1,
            r->cycleCount());
  std::filesystem::remove_all(dir);
}

class SessionFailures : public SessionFixture {};

TEST_F(SessionFailures, AWriteErrorWarnsNamingTheFileAndStopsTheRecordingNotTheLoop) {
  // A file size limit makes write() fail with EFBIG, as a full disk fails with ENOSPC.
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  RecordingOptions o;
  o.path = file("limited.mcap");
  o.chunkSize = 4096;
  ASSERT_TRUE(runtime->startRecording(o));
  for (int i = 0; i < 10 && !runtime->snapshot().connected; ++i) step();
  runtime->enable();
  step(20);
  rlimit limited = old;
  limited.rlim_cur = 64 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limited), 0);
  bool warned = false;
  for (int i = 0; i < 5000 && !warned; ++i) {
    runtime->jogCartesian((Twist() << 0, 0, 0.2, 0, 0, 0).finished(), ControlFrame::base());
    step();
    // The writer is another thread: give it time to find the error.
    if (i % 100 == 99) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    warned = sawEvent(events, EventKind::Recording, "recording stopped");
  }
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old), 0);
  ASSERT_TRUE(warned);
  EXPECT_TRUE(sawEvent(events, EventKind::Recording, o.path));
  EXPECT_FALSE(runtime->recording());
  const std::uint64_t before = runtime->snapshot().cycle;
  step(50);
  EXPECT_EQ(runtime->snapshot().cycle, before + 50);  // the loop goes on, and still jogs
  EXPECT_EQ(runtime->snapshot().mode, Mode::Enabled);
  const Result<> stopped = runtime->stopRecording();
  EXPECT_FALSE(stopped);
  EXPECT_NE(stopped.error().find(o.path), std::string::npos) << stopped.error();
  // The file holds what was written before the error, up to its last complete chunk.
  const Result<SessionRecording> r = SessionRecording::open(o.path);
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->truncated());
  EXPECT_GT(r->cycleCount(), 0U);
  expectSameState(states.front(), *r->stateAt(states.front().time));
}

TEST_F(SessionFailures, RotationAtASmallCapGivesFilesThatTogetherHoldEveryCycle) {
  RecordingOptions o;
  o.directory = file("rotated");
  o.sizeCap = 96 * 1024;
  o.chunkSize = 16 * 1024;
  const Result<std::string> started = runtime->startRecording(o);
  ASSERT_TRUE(started) << started.error();
  for (int i = 0; i < 10 && !runtime->snapshot().connected; ++i) step();
  runtime->enable();
  for (int i = 0; i < 1500; ++i) {
    runtime->jogReal(2, i < 700 ? 0.5 : -0.5);
    step();
  }
  ASSERT_TRUE(runtime->stopRecording());
  const std::vector<std::string> files = runtime->recordingFiles();
  ASSERT_GE(files.size(), 3U);
  EXPECT_EQ(files.front(), *started);
  std::uint64_t next = states.front().cycle, total = 0;
  for (std::size_t k = 0; k < files.size(); ++k) {
    SCOPED_TRACE(files[k]);
    if (k > 0) {
      EXPECT_EQ(files[k], recordingPartPath(files[0], static_cast<int>(k + 1)));
    }
    EXPECT_LT(std::filesystem::file_size(files[k]), o.sizeCap + 2 * o.chunkSize + 64 * 1024);
    const Result<SessionRecording> r = SessionRecording::open(files[k]);
    ASSERT_TRUE(r) << r.error();
    EXPECT_FALSE(r->truncated());
    EXPECT_EQ(r->manipulatorName(), "sers-8dof");  // each part replays on its own
    EXPECT_FALSE(r->manipulatorDescription().empty());
    const RuntimeSnapshot first = *r->stateAt(r->startTime());
    EXPECT_EQ(first.cycle, next);
    const RuntimeSnapshot last = *r->stateAt(r->endTime());
    EXPECT_EQ(last.cycle - first.cycle + 1, r->cycleCount());
    next = last.cycle + 1;
    total += r->cycleCount();
  }
  EXPECT_EQ(total, states.size());
  EXPECT_EQ(next, states.back().cycle + 1);
}

TEST_F(SessionFailures, ARecordingIntoADirectoryThatCannotBeMadeFailsNamingIt) {
  { std::ofstream(file("plain")) << "a file, not a directory\n"; }
  RecordingOptions o;
  o.directory = file("plain") + "/recordings";
  const Result<std::string> started = runtime->startRecording(o);
  ASSERT_FALSE(started);
  EXPECT_NE(started.error().find(o.directory), std::string::npos) << started.error();
  step(5);
  EXPECT_FALSE(runtime->recording());
}

TEST(SessionFiles, NamedByTheUtcStartAndTheManipulatorWithPartsBeforeTheExtension) {
  // 2026-12-23 14:30:05 UTC.
  const std::time_t t = 1798036205;
  EXPECT_EQ(recordingFileName("sers-8dof", t), "2026-12-23T14-30-05Z_sers-8dof.mcap");
  EXPECT_EQ(recordingFileName("sers-8dof", t, 2), "2026-12-23T14-30-05Z_sers-8dof_2.mcap");
  EXPECT_EQ(recordingFileName("my cell/arm", t), "2026-12-23T14-30-05Z_my-cell-arm.mcap");
  EXPECT_EQ(recordingPartPath("/a.b/run.mcap", 3), "/a.b/run_3.mcap");
  EXPECT_EQ(recordingPartPath("/a.b/run", 2), "/a.b/run_2");
  EXPECT_EQ(recordingPartPath("/a.b/run.mcap", 1), "/a.b/run.mcap");
}

TEST(SessionFiles, TheDefaultDirectoryFollowsXdgStateHomeElseHome) {
  const char* oldState = std::getenv("XDG_STATE_HOME");
  const std::string savedState = oldState ? oldState : "";
  const char* oldHome = std::getenv("HOME");
  const std::string savedHome = oldHome ? oldHome : "";
  ::setenv("XDG_STATE_HOME", "/var/state", 1);
  EXPECT_EQ(defaultRecordingDirectory(), "/var/state/vgt/recordings");
  ::unsetenv("XDG_STATE_HOME");
  ::setenv("HOME", "/home/op", 1);
  EXPECT_EQ(defaultRecordingDirectory(), "/home/op/.local/state/vgt/recordings");
  if (oldState) ::setenv("XDG_STATE_HOME", savedState.c_str(), 1);
  if (oldHome) ::setenv("HOME", savedHome.c_str(), 1);
}

}  // namespace
}  // namespace vgt::test
