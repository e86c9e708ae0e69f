// `vgt-sim jog` through vgt::Runtime: see jog_runtime.hpp.
#include "jog_runtime.hpp"

#include "cli.hpp"
#include "jog_report.hpp"
#include "jog_trace.hpp"

#include "vgt/controller/obstacle_file.hpp"
#include "vgt/recording/session_recorder.hpp"
#include "vgt/runtime/backend_registry.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string_view>
#include <thread>

namespace vgt::cli {

namespace {
// ---- the run through vgt::Runtime ------------------------------------------------------------

// Sits between the runtime and the resolved-rate law and measures the jog the way the
// virtual-time run does: t_end counts the steps that moved (a blocked step takes no time),
// travel sums the path of {P}. Once the run is over (the first stop with --until-stop, or the
// duration's number of steps) it holds, so that the motion ends on that very cycle and not
// whenever this program's thread gets to react. It runs on the control thread and allocates
// nothing; state() may be read from any thread, the rest only after the runtime's thread has
// been joined. With a trace it hands the rows of the virtual-time run's CSV to the ring.
class JogMeter final : public ControlLaw {
 public:
  enum class State : std::uint8_t { Running, Stopped, StepsSpent };

  JogMeter(ResolvedRateLaw& law, long maxSteps, bool untilStop, TraceRing* trace)
      : law_(law), maxSteps_(maxSteps), untilStop_(untilStop), trace_(trace) {}

  const char* name() const override { return law_.name(); }
  void reset(const JointVector& phi) override { law_.reset(phi); }
  ControlResult held() const override { return law_.held(); }
  ControlResult step(const ControlCommand& c, double dt, JointVector& phi,
                     JointVector& real) override {
    if (c.kind != ControlCommand::Kind::CartesianJog ||
        state_.load(std::memory_order_relaxed) != State::Running)
      return law_.step(hold_, dt, phi, real);
    const StepResult& s = law_.controller().state();
    const Eigen::Vector3d before = s.pose.translation();
    if (trace_ && steps_ == 0) trace_->push(0.0, s.phi, s.real, before);
    const ControlResult r = law_.step(c, dt, phi, real);
    const bool stop = s.status.code != StepCode::Ok;
    if (s.moved || !stop) {
      ++moved_;
      travel_ += (s.pose.translation() - before).norm();
      if (trace_)
        trace_->push(static_cast<double>(moved_) * dt, s.phi, s.real, s.pose.translation());
    }
    if (stop) {
      lastStop_ = s;
      stopped_ = true;
    }
    if (stop && untilStop_)
      state_.store(State::Stopped, std::memory_order_release);
    else if (++steps_ >= maxSteps_)
      state_.store(State::StepsSpent, std::memory_order_release);
    return r;
  }

  State state() const { return state_.load(std::memory_order_acquire); }
  long movedSteps() const { return moved_; }
  double travel() const { return travel_; }
  // The last step that stopped (a limit, a singularity), if any.
  const StepResult* lastStop() const { return stopped_ ? &lastStop_ : nullptr; }

 private:
  ResolvedRateLaw& law_;
  const ControlCommand hold_{};
  long maxSteps_, steps_ = 0, moved_ = 0;
  bool untilStop_, stopped_ = false;
  TraceRing* trace_;
  double travel_ = 0.0;
  StepResult lastStop_;
  std::atomic<State> state_{State::Running};
};

bool startsWith(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

nlohmann::json loopJson(const LoopStatistics& st) {
  return {{"period_ms", st.nominalPeriod * 1e3},
          {"cycles", st.cycles},
          {"overruns", st.overruns},
          {"period_p50_ms", st.periodP50 * 1e3},
          {"period_p99_ms", st.periodP99 * 1e3},
          {"period_max_ms", st.periodMax * 1e3},
          {"cycle_p50_ms", st.execP50 * 1e3},
          {"cycle_p99_ms", st.execP99 * 1e3},
          {"cycle_max_ms", st.execMax * 1e3},
          {"dropped_events", st.droppedEvents}};
}

// Waits up to `seconds` of wall time for pred(), polling every millisecond or two.
template <typename Pred>
bool waitFor(Pred pred, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace

int runThroughRuntime(const JogOptions& o, const Manipulator& m, const ControllerSettings& settings,
                      const Twist& command) {
  // A bus backend configures and enables its drives before the first feedback counts; the
  // CAN backend bounds that itself (SDO and enable timeouts) and reports why it failed.
  constexpr double kConnectTimeout = 10.0;
  // The jog is refreshed as a held button is (the GUI: every 40 to 50 ms), well inside the
  // runtime's 150 ms deadman.
  constexpr auto kRefresh = std::chrono::milliseconds(20);
  // The actuators have settled when their measurement has not changed for this many cycles.
  constexpr int kSettledCycles = 10;
  constexpr double kSettleTimeout = 3.0;  // s
  // Rows between the control thread and this one, which drains them every kRefresh: room for
  // seconds of rows at the shortest period.
  constexpr std::size_t kTraceRows = 8192;

  // The trace file is created before anything moves: a bad --csv is refused up front.
  std::optional<JogTrace> trace;
  std::optional<TraceRing> ring;
  if (!o.csvPath.empty()) {
    trace.emplace(m, o.csvPath);
    if (!trace->ok()) {
      std::cerr << "vgt-sim jog: bad value for --csv: " << trace->error() << "\n";
      return 2;
    }
    ring.emplace(m, kTraceRows);
  }
  BackendOptions options;
  options.configDescription = o.config;
  // The CAN backend's own settings (core/can/src/can_registration.cpp).
  if (!o.canPlugin.empty()) options.parameters["plugin"] = o.canPlugin;
  if (!o.canInterface.empty()) options.parameters["interface"] = o.canInterface;
  if (o.canBitrate > 0) options.parameters["bitrate"] = std::to_string(o.canBitrate);
  options.period = o.dt;

  SteadyClock clock;
  // Declared before the runtime, which refers to it and disconnects it when destroyed.
  Result<std::unique_ptr<Backend>> made = createBackend(o.backend, m, clock, options);
  if (!made) {
    std::cerr << "vgt-sim jog: --backend " << o.backend << ": " << made.error() << "\n";
    return 1;
  }
  std::unique_ptr<Backend> backend = std::move(made.value());
  ResolvedRateLaw law(m, settings);
  JogMeter meter(law, o.maxSteps, o.untilStop, ring ? &*ring : nullptr);
  RuntimeConfig rc;
  rc.period = o.dt;
  rc.model = settings.model;
  rc.connectTimeout = kConnectTimeout;
  Runtime rt(m, *backend, meter, clock, rc);
  // The final check keeps the clearance too, whatever the law does.
  if (!settings.obstacles.empty())
    rt.setCell(ObstacleSet{settings.obstacles, {}}, settings.clearance);
  const auto fail = [&](const std::string& why) {
    std::cerr << "vgt-sim jog: --backend " << o.backend << ": " << why << "\n";
    rt.stop();
    return 1;
  };
  // The recording starts before the connection, so that it holds every cycle of the run.
  if (!o.mcapPath.empty()) {
    RecordingOptions ro;
    ro.path = o.mcapPath;
    ro.sizeCap = 0;  // one file, as named
    if (!settings.obstacles.empty())
      ro.cell = writeObstacleSet(ObstacleSet{settings.obstacles, {}});
    ro.settings =
        nlohmann::json{{"program", "vgt-sim jog"}, {"frame", o.frame}, {"rate", o.rate},
                       {"limits", o.limits},       {"model", o.model}, {"clearance", o.clearance}}
            .dump();
    if (const Result<std::string> started = rt.startRecording(ro); !started) {
      std::cerr << "vgt-sim jog: bad value for --mcap: " << started.error() << "\n";
      return 2;
    }
  }
  if (const Result<> connected = rt.connect(); !connected) return fail(connected.error());
  if (const Result<> started = rt.start(); !started) return fail(started.error());

  RuntimeSnapshot s;
  const auto modeIs = [&](std::initializer_list<Mode> modes) {
    rt.snapshot(s);
    return std::find(modes.begin(), modes.end(), s.mode) != modes.end();
  };
  if (!waitFor([&] { return modeIs({Mode::Fault}) || s.connected; }, kConnectTimeout + 1.0) ||
      s.mode == Mode::Fault)
    return fail(s.mode == Mode::Fault ? std::string(s.faultText) : "no feedback from the backend");
  rt.enable();
  if (!waitFor(
          [&] {
            return modeIs({Mode::Enabled, Mode::Fault});
          },
          2.0) ||
      s.mode != Mode::Enabled)
    return fail(s.mode == Mode::Fault ? std::string(s.faultText) : "enable was not acknowledged");

  // Hold the button until the runtime says the jog is over, or the metered steps run out.
  const ControlFrame frame = o.frame == "tool" ? ControlFrame::tool() : ControlFrame::base();
  std::vector<Event> events;
  events.reserve(1024);
  std::string fault, stopEvent;
  int deadmanReleases = 0;
  double jogStart = std::numeric_limits<double>::quiet_NaN(), jogEnd = jogStart;
  const auto wallLimit =
      std::chrono::steady_clock::now() +
      std::chrono::duration<double>(2.0 * static_cast<double>(o.maxSteps) * o.dt + 10.0);
  for (;;) {
    // A refused or released jog is pressed again by the next refresh; the meter only counts
    // cycles that jogged, so a cycle lost to a late refresh does not change the result.
    rt.jogCartesian(command, frame);
    std::this_thread::sleep_for(kRefresh);
    if (ring) ring->drainInto(*trace);
    events.clear();
    rt.pollEvents(events);
    for (const Event& e : events) {
      const std::string_view text = e.message();
      if (e.kind == EventKind::ModeChange && text == "mode Enabled -> Jogging" &&
          std::isnan(jogStart))
        jogStart = e.time;
      if (e.kind == EventKind::Deadman && startsWith(text, "jog stopped")) ++deadmanReleases;
      if (e.kind == EventKind::Fault && e.severity == Severity::Error && fault.empty())
        fault = std::string(text);
      // The runtime's own end of the jog: a limit (with --until-stop), or a step that failed.
      const bool limit = e.kind == EventKind::LimitReached && o.untilStop;
      const bool failed = e.kind == EventKind::Refused && startsWith(text, "jog stopped");
      if ((limit || failed) && stopEvent.empty()) {
        stopEvent = std::string(text);
        jogEnd = e.time;
      }
    }
    // A stop (State::Stopped) ends the run with the runtime's event, which follows within the
    // cycle; spent steps end it here: the duration, or --until-stop's ten minutes.
    if (!fault.empty() || !stopEvent.empty()) break;
    if (meter.state() == JogMeter::State::StepsSpent) {
      jogEnd = clock.now();
      break;
    }
    if (std::chrono::steady_clock::now() > wallLimit) {
      fault = "the jog did not end within its wall-time allowance";
      break;
    }
  }
  if (std::isnan(jogEnd)) jogEnd = clock.now();

  // Let go, and wait for the actuators to settle before reading where they are.
  double settleTime = 0.0;
  if (fault.empty()) {
    rt.stopMotion();
    waitFor([&] { return !modeIs({Mode::Jogging}); }, 1.0);
    const double t0 = clock.now();
    JointVector last;
    std::uint64_t lastCycle = 0;
    int same = 0;
    waitFor(
        [&] {
          rt.snapshot(s);
          if (s.mode == Mode::Fault) return true;
          if (s.cycle != lastCycle) {
            same = s.realMeasured.size() == last.size() && s.realMeasured == last ? same + 1 : 0;
            last = s.realMeasured;
            lastCycle = s.cycle;
          }
          return same >= kSettledCycles;
        },
        kSettleTimeout);
    settleTime = clock.now() - t0;
    if (s.mode == Mode::Fault) fault = s.faultText;
  }
  rt.snapshot(s);
  const RuntimeSnapshot end = s;
  if (fault.empty()) {
    rt.disable();
    waitFor([&] { return modeIs({Mode::Disabled, Mode::Fault}); }, 1.0);
  }
  rt.stop();
  // The loop's thread is joined: the meter and the controller may be read from here on.
  std::string recordingError;
  if (!o.mcapPath.empty())
    if (const Result<> stopped = rt.stopRecording(); !stopped) recordingError = stopped.error();
  std::string traceError;
  if (ring) {
    ring->drainInto(*trace);
    if (ring->dropped() > 0)
      traceError = std::to_string(ring->dropped()) +
                   " rows were lost (this program fell behind the control thread); " + o.csvPath +
                   " is left as it was";
    else if (!trace->commit())
      traceError = trace->error();
  }

  const ResolvedRateController& ctl = law.controller();
  JogOutcome outcome;
  outcome.movedSteps = meter.movedSteps();
  outcome.travel = meter.travel();
  outcome.stopReason = o.haveDuration ? "duration" : "timeout";
  if (!fault.empty())
    outcome.stopReason = "fault";
  else if (!stopEvent.empty() && meter.lastStop())
    outcome.stopReason = toString(meter.lastStop()->status.code);
  if (meter.lastStop()) outcome.limit = ctl.limitLabel(*meter.lastStop());

  nlohmann::json out = jogReport(o, m, outcome, ctl.state());
  // What the actuators report once settled, and what was last sent to them.
  out["real"] = realByName(m, end.realMeasured);
  out["real_commanded"] = realByName(m, end.realCommanded);
  out["backend"] = o.backend;
  out["realtime"] = true;
  // Wall time from the first jogging cycle to the runtime's stop event; t_end is control time.
  out["wall_t_end"] =
      std::isnan(jogStart) ? nlohmann::json(nullptr) : nlohmann::json(jogEnd - jogStart);
  out["settle_time"] = settleTime;
  out["deadman_releases"] = deadmanReleases;
  out["loop"] = loopJson(rt.statistics());
  if (!fault.empty()) out["fault"] = fault;
  std::cout << out.dump(2) << "\n";
  if (!fault.empty()) {
    std::cerr << "vgt-sim jog: --backend " << o.backend << ": " << fault << "\n";
    return 1;
  }
  if (!traceError.empty()) {
    std::cerr << "vgt-sim jog: --csv: " << traceError << "\n";
    return 1;
  }
  if (!recordingError.empty()) {
    std::cerr << "vgt-sim jog: --mcap: " << recordingError << "\n";
    return 1;
  }
  return 0;
}

}  // namespace vgt::cli
