// What the session recording adds to the control cycle: Runtime cycles of the sim backend and
// the resolved-rate law, jogging, with and without a recording, in the same binary and run.
// The cycles are paced at 250 Hz of wall time (the product's rate), so that the writer thread
// works beside the loop as it does in the console; each cycle's own time (Runtime::step) is
// measured with steady_clock, and its median and 99th percentile are reported as counters
// (cycle_p50_us, cycle_p99_us). The benchmark's thread is the loop, at the console's
// real-time priority where allowed. docs/performance.md, "Recording", has the method and figures.
#include "vgt/config.hpp"
#include "vgt/hardware/sim_backend.hpp"
#include "vgt/recording/session_recorder.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

namespace {

using namespace vgt;
using Steady = std::chrono::steady_clock;

void cycleBench(benchmark::State& state, bool record, bool sync) {
  // The loop thread's scheduling as the console gives it (SCHED_FIFO 20, its default) when
  // the host allows it; the counter fifo says which it was.
  sched_param sp{};
  sp.sched_priority = 20;
  const bool fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  const auto m = loadManipulator("sers-8dof");
  VirtualClock clock;
  SimBackend sim(*m, clock);
  ResolvedRateLaw law(*m);
  RuntimeConfig config;  // 250 Hz
  Runtime rt(*m, sim, law, clock, config);
  if (!rt.connect()) {
    state.SkipWithError("connect failed");
    return;
  }
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("vgt-bench-" + std::to_string(::getpid()) + ".mcap"))
                               .string();
  std::filesystem::remove(path);
  RecordingOptions ro;
  ro.path = path;
  ro.syncChunks = sync;
  if (record && !rt.startRecording(ro)) {
    state.SkipWithError("recording failed to start");
    return;
  }
  for (int i = 0; i < 10; ++i) rt.step();
  rt.enable();
  for (int i = 0; i < 5; ++i) rt.step();
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(state.max_iterations));
  const auto period = std::chrono::nanoseconds(std::llround(config.period * 1e9));
  auto next = Steady::now();
  long k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    // Up and down along z of {B}, well inside the workspace; the deadman held.
    const double vz = (k++ / 250) % 2 == 0 ? 0.5 : -0.5;
    rt.jogCartesian((Twist() << 0, 0, vz, 0, 0, 0).finished(), ControlFrame::base());
    next += period;
    std::this_thread::sleep_until(next);
    state.ResumeTiming();
    const auto t0 = Steady::now();
    rt.step();
    us.push_back(std::chrono::duration<double, std::micro>(Steady::now() - t0).count());
  }
  if (record) (void)rt.stopRecording();
  std::filesystem::remove(path);
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) {
    return us[std::min(us.size() - 1,
                       static_cast<std::size_t>(q * static_cast<double>(us.size())))];
  };
  state.counters["cycle_p50_us"] = at(0.50);
  state.counters["cycle_p99_us"] = at(0.99);
  state.counters["dropped"] = static_cast<double>(rt.statistics().droppedRecords);
  state.counters["fifo"] = fifo ? 1.0 : 0.0;
  sp.sched_priority = 0;
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  if (rt.snapshot().mode != Mode::Jogging && rt.snapshot().mode != Mode::Enabled)
    state.SkipWithError("the runtime left jogging (a fault?)");
}

}  // namespace

BENCHMARK_CAPTURE(cycleBench, without_recording, false, false)
    ->Iterations(1500)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(cycleBench, with_recording, true, true)
    ->Iterations(1500)
    ->Unit(benchmark::kMicrosecond);
// The same without fdatasync after each chunk: how much of the difference is the disk's.
BENCHMARK_CAPTURE(cycleBench, with_recording_nosync, true, false)
    ->Iterations(1500)
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
