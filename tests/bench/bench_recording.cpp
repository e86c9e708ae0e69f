// What the session recording adds to the control cycle: Runtime cycles of the sim backend and
// the resolved-rate law, jogging, with and without a recording, in the same binary and run.
// The cycles are paced at 250 Hz of wall time (the product's rate), so that the writer thread
// works beside the loop as it does in the console; each cycle's own time (Runtime::step) is
// measured with steady_clock, and its median and 99th percentile are reported as counters
// (cycle_p50_us, cycle_p99_us); interleavedBench runs both conditions in one run, in
// alternating blocks. The benchmark's thread is the loop, at the console's real-time priority
// where allowed. docs/performance.md, "Recording", has the method and figures.
#include "command_tap_backend.hpp"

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

// Quantile q of v (sorted in place); 0 for none.
double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// The loop of both benchmarks: the SERS on the simulated backend and the resolved-rate law, in
// virtual time, on this thread at the console's scheduling (SCHED_FIFO 20, its default) where
// the host allows it; fifo says which it was. Ordinary scheduling again at the end.
struct BenchLoop {
  bool fifo = setFifo(20);
  std::unique_ptr<const Manipulator> manipulator = loadManipulator("sers-8dof");
  VirtualClock clock;
  SimBackend sim{*manipulator, clock};
  // When the command reaches the backend: the control cycle's latency, which the recording's
  // hand-off follows.
  Steady::time_point commandAt;
  bench::CommandTapBackend backend{sim, [this](const JointVector&) { commandAt = Steady::now(); }};
  ResolvedRateLaw law{*manipulator};
  RuntimeConfig config;  // 250 Hz
  Runtime rt{*manipulator, backend, law, clock, config};
  std::string path = (std::filesystem::temp_directory_path() /
                      ("vgt-bench-" + std::to_string(::getpid()) + ".mcap"))
                         .string();
  std::chrono::nanoseconds period{std::llround(config.period * 1e9)};
  Steady::time_point next;  // the next tick
  // Connected, enabled and a few cycles run; else the benchmark is skipped, and false.
  bool start(benchmark::State& state) {
    if (!rt.connect()) {
      state.SkipWithError("connect failed");
      return false;
    }
    for (int i = 0; i < 10; ++i) rt.step();
    rt.enable();
    for (int i = 0; i < 5; ++i) rt.step();
    next = Steady::now();
    return true;
  }
  // The last cycle's: from the start of its step to its command, from its tick to the start,
  // and from the start of the cycle before (0 for a block's first).
  double commandUs = 0, wakeUs = 0, periodUs = 0;
  Steady::time_point lastStart;
  // Cycle k: its jog and the wait for the next tick untimed, then the timed step; its us.
  double pacedCycle(benchmark::State& state, long k) {
    state.PauseTiming();
    // Up and down along z of {B}, well inside the workspace; the deadman held.
    const double vz = (k / 250) % 2 == 0 ? 0.5 : -0.5;
    rt.jogCartesian((Twist() << 0, 0, vz, 0, 0, 0).finished(), ControlFrame::base());
    next += period;
    std::this_thread::sleep_until(next);
    state.ResumeTiming();
    commandAt = {};
    const auto t0 = Steady::now();
    rt.step();
    const auto t1 = Steady::now();
    if (commandAt == Steady::time_point{}) state.SkipWithError("a cycle sent no command");
    commandUs = std::chrono::duration<double, std::micro>(commandAt - t0).count();
    wakeUs = std::chrono::duration<double, std::micro>(t0 - next).count();
    periodUs = lastStart == Steady::time_point{}
                   ? 0.0
                   : std::chrono::duration<double, std::micro>(t0 - lastStart).count();
    lastStart = t0;
    return std::chrono::duration<double, std::micro>(t1 - t0).count();
  }
  // The counters both report, and a skip if the run did not stay jogging.
  void finish(benchmark::State& state) {
    state.counters["dropped"] = static_cast<double>(rt.statistics().droppedRecords);
    state.counters["fifo"] = fifo ? 1.0 : 0.0;
    if (rt.snapshot().mode != Mode::Jogging && rt.snapshot().mode != Mode::Enabled)
      state.SkipWithError("the runtime left jogging (a fault?)");
  }
  ~BenchLoop() {
    std::filesystem::remove(path);
    (void)setFifo(0);
  }
  static bool setFifo(int priority) {
    sched_param sp{};
    sp.sched_priority = priority;
    return pthread_setschedparam(pthread_self(), priority > 0 ? SCHED_FIFO : SCHED_OTHER, &sp) == 0;
  }
};

void cycleBench(benchmark::State& state, bool record, bool sync) {
  BenchLoop loop;
  if (!loop.start(state)) return;
  Runtime& rt = loop.rt;
  std::filesystem::remove(loop.path);
  RecordingOptions ro;
  ro.path = loop.path;
  ro.syncChunks = sync;
  if (record && !rt.startRecording(ro)) {
    state.SkipWithError("recording failed to start");
    return;
  }
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(state.max_iterations));
  long k = 0;
  for (auto _ : state) us.push_back(loop.pacedCycle(state, k++));
  if (record) (void)rt.stopRecording();
  state.counters["cycle_p50_us"] = quantile(us, 0.50);
  state.counters["cycle_p99_us"] = quantile(us, 0.99);
  loop.finish(state);
}

// The counters of per-block samples, odd blocks recorded: each condition's pooled p50 and p99
// (with_*, without_*), their ratio, and the median over the recorded blocks of a block's p99
// divided by the mean p99 of the two unrecorded blocks beside it (paired_p99_ratio).
void reportConditions(benchmark::State& state, std::vector<std::vector<double>>& blocks,
                      const std::string& prefix) {
  std::vector<double> with, without, blockP99(blocks.size(), 0.0), paired;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    if (blocks[b].empty()) continue;
    std::vector<double>& pool = b % 2 == 1 ? with : without;
    pool.insert(pool.end(), blocks[b].begin(), blocks[b].end());
    blockP99[b] = quantile(blocks[b], 0.99);
  }
  for (std::size_t b = 1; b + 1 < blocks.size(); b += 2)
    if (blockP99[b - 1] > 0 && blockP99[b + 1] > 0)
      paired.push_back(blockP99[b] / (0.5 * (blockP99[b - 1] + blockP99[b + 1])));
  const double p99Without = quantile(without, 0.99), p99With = quantile(with, 0.99);
  const auto counter = [&](const char* name) -> benchmark::Counter& {
    std::string key = prefix;
    key += name;
    return state.counters[key];
  };
  counter("without_p50_us") = quantile(without, 0.50);
  counter("with_p50_us") = quantile(with, 0.50);
  counter("without_p99_us") = p99Without;
  counter("with_p99_us") = p99With;
  counter("p99_ratio") = p99With / p99Without;
  counter("paired_p99_ratio") = quantile(paired, 0.5);
}

// Both conditions in one run, in alternating blocks of `block` cycles (2 s at 250 Hz): the
// recording is started before a "with" block and stopped after it, outside the timed cycles,
// so that the host's drift (other work, the hypervisor) falls on both alike; separate runs of
// the variants above differ by more than the recording does. The paired ratio is moved less by a
// burst of host noise in one block than the pooled one is. Five measures of each cycle: its
// step (*), its command's latency from the step's start (command_*), its wake-up's lateness
// after the tick (wake_*), the two together, the command's latency from the tick
// (tick_to_command_*), and its period, from the start of the cycle before (period_*).
void interleavedBench(benchmark::State& state) {
  BenchLoop loop;
  if (!loop.start(state)) return;
  Runtime& rt = loop.rt;
  const long block = state.range(0);
  const auto blocks = static_cast<std::size_t>(state.max_iterations / block + 1);
  // Per measure (its counters' prefix), per block, the cycles' us.
  enum { kStep, kCommand, kWake, kTickToCommand, kPeriod, kMeasures };
  const char* const prefixes[kMeasures] = {"", "command_", "wake_", "tick_to_command_", "period_"};
  std::vector<std::vector<double>> us[kMeasures];
  for (auto& m : us) {
    m.resize(blocks);
    for (auto& b : m) b.reserve(static_cast<std::size_t>(block));
  }
  long k = 0;
  for (auto _ : state) {
    if (k % block == 0) {
      state.PauseTiming();
      if ((k / block) % 2 == 1) {
        std::filesystem::remove(loop.path);
        RecordingOptions ro;
        ro.path = loop.path;
        if (!rt.startRecording(ro)) state.SkipWithError("recording failed to start");
      } else {
        (void)rt.stopRecording();
      }
      loop.next = Steady::now();
      loop.lastStart = {};  // a period across the switch is not the loop's
      state.ResumeTiming();
    }
    const auto b = static_cast<std::size_t>(k / block);
    us[kStep][b].push_back(loop.pacedCycle(state, k));
    us[kCommand][b].push_back(loop.commandUs);
    us[kWake][b].push_back(loop.wakeUs);
    us[kTickToCommand][b].push_back(loop.wakeUs + loop.commandUs);
    if (loop.periodUs > 0) us[kPeriod][b].push_back(loop.periodUs);
    ++k;
  }
  (void)rt.stopRecording();
  for (int m = 0; m < kMeasures; ++m) reportConditions(state, us[m], prefixes[m]);
  loop.finish(state);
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

// 30 blocks of 2 s, 15 with and 15 without: a minute.
BENCHMARK(interleavedBench)->Arg(500)->Iterations(15000)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
