// Command-to-bus latency of distributed operation over loopback (docs/performance.md,
// "Distributed operation"). The runtime's side runs here: a threaded RuntimeConsole over a
// backend that wraps the simulated one and stamps every command it hands the bus with
// CLOCK_REALTIME, and a ConsoleService on a thread of its own. The console is another process
// (vgt_remote_pinger) that reverses a real joint's jog every 100 ms. A second reader of the
// commands topic here takes each reversal's DDS source timestamp (the writer's CLOCK_REALTIME,
// the same clock on one host). The latency of a reversal is the stamp of the first bus command
// that moves the joint the new way minus that source timestamp.
//
// In the same run, the baseline: the same reversals posted to the RuntimeConsole directly (no
// DDS), stamped just before the call, so that the DDS share shows.
#include "child_process.hpp"
#include "command_tap_backend.hpp"
#include "vgt_console.h"

#include "vgt/config.hpp"
#include "vgt/dds/participant.hpp"
#include "vgt/runtime/backend_registry.hpp"
#include "vgt/widgets/remote/console_service.hpp"
#include "vgt/widgets/remote/console_wire.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace {

using namespace vgt;

constexpr int kJoint = 0;        // SERS's first base revolute joint
constexpr double kRate = 0.5;    // unit jog rate: 0.05 rad/s at the console's maximum
constexpr int kReversals = 250;  // each way
constexpr auto kTick = std::chrono::milliseconds(20);  // the jog's refresh, as a held button
constexpr int kTicksPerReversal = 5;                   // 100 ms

std::int64_t realtimeNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// What the loop hands the bus: when, and L of the jogged joint. Written by the loop thread
// only, into storage allocated before it runs; read after the writes it needs were published.
class BusLog {
 public:
  BusLog() : t_(kCapacity), l_(kCapacity) {}
  void add(std::int64_t t, double l) {
    const std::size_t i = n_.load(std::memory_order_relaxed);
    if (i >= kCapacity) return;
    t_[i] = t;
    l_[i] = l;
    n_.store(i + 1, std::memory_order_release);
  }
  std::size_t size() const { return n_.load(std::memory_order_acquire); }
  std::int64_t time(std::size_t i) const { return t_[i]; }
  double position(std::size_t i) const { return l_[i]; }

 private:
  static constexpr std::size_t kCapacity = std::size_t{1} << 18;  // 17 min at 250 Hz
  std::vector<std::int64_t> t_;
  std::vector<double> l_;
  std::atomic<std::size_t> n_{0};
};

BusLog& busLog() {
  static BusLog log;
  return log;
}

struct Reversal {
  std::int64_t time;  // CLOCK_REALTIME, ns: the command's source timestamp, or its post
  double sign;        // the new direction
};

// For each reversal, the first bus command after it whose step goes the new way: its
// latency in s. A reversal the bus never followed before the next one is left out.
std::vector<double> latencies(const std::vector<Reversal>& reversals, const BusLog& bus,
                              std::size_t from) {
  std::vector<double> out;
  std::size_t i = std::max<std::size_t>(from, 1);
  const std::size_t n = bus.size();
  for (std::size_t r = 0; r < reversals.size(); ++r) {
    const std::int64_t end =
        r + 1 < reversals.size() ? reversals[r + 1].time : std::numeric_limits<std::int64_t>::max();
    while (i < n && bus.time(i) <= reversals[r].time) ++i;
    std::size_t k = i;
    while (k < n && bus.time(k) < end &&
           (bus.position(k) - bus.position(k - 1)) * reversals[r].sign <= 0.0)
      ++k;
    if (k < n && bus.time(k) < end)
      out.push_back(static_cast<double>(bus.time(k) - reversals[r].time) * 1e-9);
    i = k;
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// The reversals a console sent, from a reader of the commands topic: the first JOG_REAL of
// the joint with the other sign, at its source timestamp; and when it arrived here.
class CommandWatch {
 public:
  CommandWatch(const dds::Participant& p, const std::string& runtime) {
    auto topic = remote::makeTopic(p.handle(), remote::Stream::Commands,
                                   remote::topicName(runtime, remote::kCommandsTopic));
    if (!topic) return;
    topic_ = std::move(*topic);
    auto reader = remote::makeReader(p.handle(), topic_.get(), remote::Stream::Commands,
                                     kDefaultDeadmanTimeout);
    if (!reader) return;
    reader_ = std::move(*reader);
    waitset_ = dds::Entity(dds_create_waitset(p.handle()));
    condition_ = dds::Entity(dds_create_readcondition(reader_.get(), DDS_ANY_STATE));
    dds_waitset_attach(waitset_.get(), condition_.get(), 0);
    thread_ = std::thread([this] { watch(); });
  }
  ~CommandWatch() { finish(); }
  CommandWatch(const CommandWatch&) = delete;
  CommandWatch& operator=(const CommandWatch&) = delete;
  bool ok() const { return thread_.joinable(); }
  void finish() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  // After finish().
  const std::vector<Reversal>& reversals() const { return reversals_; }
  const std::vector<double>& transit() const { return transit_; }

 private:
  void watch() {
    void* samples[32] = {};
    dds_sample_info_t infos[32];
    double last = 0.0;
    while (!stop_.load()) {
      dds_waitset_wait(waitset_.get(), nullptr, 0, DDS_MSECS(50));
      const dds_return_t n = dds_take(reader_.get(), samples, infos, 32, 32);
      if (n <= 0) continue;
      const std::int64_t now = realtimeNs();
      for (dds_return_t k = 0; k < n; ++k) {
        if (!infos[k].valid_data) continue;
        const auto* c = static_cast<const vgt_console_Command*>(samples[k]);
        if (c->kind != vgt_console_JOG_REAL || c->index != kJoint) continue;
        const double v = c->values[0];
        if (last != 0.0 && v * last < 0.0) {
          reversals_.push_back({infos[k].source_timestamp, v > 0.0 ? 1.0 : -1.0});
          transit_.push_back(static_cast<double>(now - infos[k].source_timestamp) * 1e-9);
        }
        if (v != 0.0) last = v;
      }
      dds_return_loan(reader_.get(), samples, n);
    }
  }

  dds::Entity topic_, reader_, waitset_, condition_;
  std::vector<Reversal> reversals_;
  std::vector<double> transit_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void setLatencyCounters(benchmark::State& state, const std::string& prefix,
                        const std::vector<double>& l) {
  state.counters[prefix + "_n"] = static_cast<double>(l.size());
  state.counters[prefix + "_p50_ms"] = quantile(l, 0.5) * 1e3;
  state.counters[prefix + "_p99_ms"] = quantile(l, 0.99) * 1e3;
  state.counters[prefix + "_max_ms"] =
      l.empty() ? 0.0 : *std::max_element(l.begin(), l.end()) * 1e3;
}

void BM_CommandToBusLatency(benchmark::State& state) {
  setenv("CYCLONEDDS_URI", dds::loopbackConfig().c_str(), 1);
  const auto domain = static_cast<dds_domainid_t>(1 + getpid() % 200);
  const std::string name = "bench_" + std::to_string(getpid());
  registerBackend("bench-stamped",
                  [](const Manipulator& m, const Clock& clock,
                     const BackendOptions& o) -> Result<std::unique_ptr<Backend>> {
                    auto inner = createBackend("sim", m, clock, o);
                    if (!inner) return fail(inner.error());
                    // Every command stamped on its way to the bus.
                    return std::unique_ptr<Backend>(std::make_unique<bench::CommandTapBackend>(
                        std::move(*inner), [](const JointVector& commanded) {
                          busLog().add(realtimeNs(), commanded[kJoint]);
                        }));
                  });
  std::shared_ptr<const Manipulator> m = loadManipulator("sers-8dof");
  gui::RuntimeConsole::Options ro;
  ro.backend = "bench-stamped";
  ro.backendOptions.configDescription = "sers-8dof";
  ro.runtime.realtimePriority = 20;  // vgt-runtime's default; counter fifo: whether it got it
  auto made = gui::RuntimeConsole::create(m, ro);
  auto participant = dds::Participant::create(domain);
  if (!made || !participant) {
    state.SkipWithError(made ? participant.error().c_str() : made.error().c_str());
    return;
  }
  gui::RuntimeConsole& console = **made;
  remote::ServiceOptions so;
  so.name = name;
  so.descriptionJson = builtinConfigText("sers-8dof");
  so.rosTopics = false;
  auto service = remote::ConsoleService::create(*participant, console, so);
  if (!service) {
    state.SkipWithError(service.error().c_str());
    return;
  }
  CommandWatch commands(*participant, name);
  if (!commands.ok()) {
    state.SkipWithError("no reader of the commands topic");
    return;
  }
  console.connect();
  // Connected, and whether the loop got its real-time priority (the event says).
  gui::ConsoleState first;
  for (int i = 0; i < 500 && !first.connected; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    console.snapshot(first);
  }
  const bool fifo = std::any_of(first.events.begin(), first.events.end(), [](const auto& e) {
    return e.text.find("(SCHED_FIFO)") != std::string::npos;
  });
  const auto dir =
      std::filesystem::temp_directory_path() / ("vgt-bench-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);

  // The posts and the pinger's commands are put off by a random part of a period, so that they
  // fall at every phase of the control cycle.
  const double period = console.options().runtime.period;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> phase(0.0, 1.0);
  for (auto _ : state) {
    // Over DDS: the pinger runs until it has made its reversals.
    const std::size_t remoteFrom = busLog().size();
    std::atomic<bool> stop{false};
    std::thread serve([&] { (*service)->run(stop); });
    int rc = -1;
    {
      vgt::test::ChildProcess pinger(
          {VGT_REMOTE_PINGER, name, std::to_string(domain), std::to_string(kReversals),
           std::to_string(kJoint), std::to_string(kRate), std::to_string(period)},
          (dir / "pinger.log").string());
      for (int i = 0; i < 12000 && pinger.running(); ++i)  // at most 2 min
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      rc = pinger.stop();
    }
    stop.store(true);
    serve.join();
    commands.finish();
    const std::string log = readFile(dir / "pinger.log");
    if (rc != 0) {
      state.SkipWithError(("the pinger failed: " + log).c_str());
      break;
    }
    const std::vector<double> remote = latencies(commands.reversals(), busLog(), remoteFrom);

    // Directly: this thread is now the console's only caller.
    gui::ConsoleState s;
    console.snapshot(s);
    if (s.mode == Mode::Disabled) console.enable(true);
    // The jog running before the first reversal, as the pinger starts.
    for (int i = 0; i < 250 && s.mode != Mode::Jogging; ++i) {
      console.jogReal(kJoint, kRate);
      std::this_thread::sleep_for(kTick);
      console.snapshot(s);
    }
    std::vector<Reversal> posted;
    posted.reserve(kReversals);
    const std::size_t directFrom = busLog().size();
    double sign = 1.0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int tick = 1; tick <= kTicksPerReversal * (kReversals + 1); ++tick) {
      if (tick % kTicksPerReversal == 0 && tick <= kTicksPerReversal * kReversals) {
        sign = -sign;
        posted.push_back({realtimeNs(), sign});
      }
      console.jogReal(kJoint, sign * kRate);
      console.snapshot(s);
      std::this_thread::sleep_until(t0 + kTick * tick +
                                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(phase(rng) * period)));
    }
    console.stopMotion();
    const std::vector<double> direct = latencies(posted, busLog(), directFrom);
    state.counters["dds_reversals"] = static_cast<double>(commands.reversals().size());
    setLatencyCounters(state, "dds", remote);
    setLatencyCounters(state, "direct", direct);
    const std::vector<double>& transit = commands.transit();
    state.counters["transit_p50_ms"] = quantile(transit, 0.5) * 1e3;
    state.counters["transit_p99_ms"] = quantile(transit, 0.99) * 1e3;
    // The pinger's "states COUNT SECONDS GAP_P50 GAP_P99 GAP_MAX".
    std::istringstream line(log.substr(std::min(log.find("states "), log.size())));
    std::string word;
    double count = 0, seconds = 0, p50 = 0, p99 = 0, gapMax = 0;
    line >> word >> count >> seconds >> p50 >> p99 >> gapMax;
    state.counters["states_per_s"] = seconds > 0.0 ? (count - 1.0) / seconds : 0.0;
    state.counters["state_gap_p99_ms"] = p99 * 1e3;
    state.counters["state_gap_max_ms"] = gapMax * 1e3;
    state.counters["period_ms"] = s.loop.nominalPeriod * 1e3;
    state.counters["period_p99_ms"] = s.loop.periodP99 * 1e3;
    state.counters["overruns"] = static_cast<double>(s.loop.overruns);
    state.counters["fifo"] = fifo ? 1.0 : 0.0;
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_CommandToBusLatency)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
