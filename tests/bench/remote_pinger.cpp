// The console of the remote latency bench (bench_remote_latency.cpp), in a process of its own:
// it connects to runtime argv[1] on domain argv[2], takes control, enables, and jogs real
// joint argv[4] at unit rate ±argv[5], refreshed every 20 ms as a held button is, reversing its
// direction every 100 ms, argv[3] times. Each refresh is put off by a random part of the
// runtime's period argv[6], so that the reversals fall at every phase of the control cycle
// (the 20 ms grid is a multiple of the 4 ms period and would otherwise hit one phase only).
// Meanwhile a reader of the state topic of its own (the console protocol's QoS) notes when each
// state arrives. At the end it prints
//   states COUNT SECONDS GAP_P50 GAP_P99 GAP_MAX
// (SECONDS from the first state to the last, gaps in s)
// and exits 0; 1 when it cannot connect or the runtime never jogs.
#include "remote_console_driver.hpp"
#include "vgt_console.h"

#include "vgt/dds/participant.hpp"
#include "vgt/widgets/remote/console_wire.hpp"
#include "vgt/widgets/remote/remote_console.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

using SteadyClock = std::chrono::steady_clock;

// Arrival times of the states, from a thread that waits on the reader.
class StateWatch {
 public:
  StateWatch(const std::string& runtime, dds_domainid_t domain) {
    auto participant = vgt::dds::Participant::create(domain);
    if (!participant) return;
    participant_ = std::make_unique<vgt::dds::Participant>(std::move(*participant));
    auto topic = vgt::remote::makeTopic(participant_->handle(), vgt::remote::Stream::State,
                                        vgt::remote::topicName(runtime, vgt::remote::kStateTopic));
    if (!topic) return;
    topic_ = std::move(*topic);
    auto reader = vgt::remote::makeReader(participant_->handle(), topic_.get(),
                                          vgt::remote::Stream::State, 0.15);
    if (!reader) return;
    reader_ = std::move(*reader);
    arrivals_.reserve(1 << 16);
    thread_ = std::thread([this] { watch(); });
  }
  ~StateWatch() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  StateWatch(const StateWatch&) = delete;
  StateWatch& operator=(const StateWatch&) = delete;

  void start() { counting_.store(true); }
  // Stops counting; the arrivals since start().
  std::vector<double> finish() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
    return arrivals_;
  }

 private:
  void watch() {
    const dds_entity_t ws = dds_create_waitset(participant_->handle());
    const dds_entity_t rc = dds_create_readcondition(reader_.get(), DDS_ANY_STATE);
    dds_waitset_attach(ws, rc, 0);
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const auto t0 = SteadyClock::now();
    while (!stop_.load()) {
      dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(50));
      const dds_return_t n = dds_take(reader_.get(), samples, infos, 16, 16);
      if (n <= 0) continue;
      const double t = std::chrono::duration<double>(SteadyClock::now() - t0).count();
      for (dds_return_t i = 0; i < n; ++i)
        if (infos[i].valid_data && counting_.load()) arrivals_.push_back(t);
      dds_return_loan(reader_.get(), samples, n);
    }
    dds_delete(rc);
    dds_delete(ws);
  }

  std::unique_ptr<vgt::dds::Participant> participant_;
  vgt::dds::Entity topic_, reader_;
  std::vector<double> arrivals_;
  std::atomic<bool> stop_{false}, counting_{false};
  std::thread thread_;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 7) {
    std::fprintf(stderr, "usage: vgt_remote_pinger RUNTIME DOMAIN REVERSALS JOINT RATE PERIOD\n");
    return 2;
  }
  const char* runtime = argv[1];
  const int reversals = std::atoi(argv[3]);
  const int joint = std::atoi(argv[4]);
  const double rate = std::atof(argv[5]);
  const auto period = std::chrono::duration<double>(std::atof(argv[6]));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> phase(0.0, 1.0);
  StateWatch watch(runtime, static_cast<dds_domainid_t>(std::atoi(argv[2])));
  auto console = vgt::remote::test::connectTo("vgt_remote_pinger", runtime, argv[2], "pinger");
  if (!console) return 1;
  vgt::remote::RemoteConsole& c = *console;
  vgt::gui::ConsoleState s;
  // Control, the machine enabled, full speed, and the jog running.
  if (!vgt::remote::test::startJog(c, s, joint, rate, true, std::chrono::seconds(30))) {
    std::fprintf(stderr, "vgt_remote_pinger: the runtime did not jog (mode %s)\n",
                 vgt::gui::modeLabel(s.mode));
    return 1;
  }
  watch.start();
  const auto t0 = SteadyClock::now();
  double sign = 1.0;
  for (int tick = 1; tick <= 5 * reversals + 5; ++tick) {
    if (tick % 5 == 0 && tick <= 5 * reversals) sign = -sign;
    c.jogReal(joint, sign * rate);
    c.snapshot(s);
    std::this_thread::sleep_until(
        t0 + std::chrono::milliseconds(20 * tick) +
        std::chrono::duration_cast<SteadyClock::duration>(phase(rng) * period));
  }
  c.stopMotion();
  c.snapshot(s);
  const std::vector<double> arrivals = watch.finish();
  const double seconds = arrivals.size() > 1 ? arrivals.back() - arrivals.front() : 0.0;
  std::vector<double> gaps;
  for (std::size_t i = 1; i < arrivals.size(); ++i) gaps.push_back(arrivals[i] - arrivals[i - 1]);
  std::printf("states %zu %.6f %.6f %.6f %.6f\n", arrivals.size(), seconds, quantile(gaps, 0.5),
              quantile(gaps, 0.99),
              gaps.empty() ? 0.0 : *std::max_element(gaps.begin(), gaps.end()));
  std::fflush(stdout);
  // The stop reaches the runtime before this console's participant goes.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return 0;
}
