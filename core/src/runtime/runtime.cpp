#include "vgt/runtime/runtime.hpp"

#include "cycle_recorder.hpp"
#include "loop_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include <pthread.h>
#include <sched.h>

namespace vgt {

std::string_view toString(Mode m) {
  switch (m) {
    case Mode::Disabled:
      return "Disabled";
    case Mode::Enabled:
      return "Enabled";
    case Mode::Jogging:
      return "Jogging";
    case Mode::MovingToTarget:
      return "MovingToTarget";
    case Mode::PlayingProgram:
      return "PlayingProgram";
    case Mode::Fault:
      return "Fault";
  }
  return "?";
}

std::string_view toString(Severity s) {
  switch (s) {
    case Severity::Info:
      return "info";
    case Severity::Warning:
      return "warning";
    case Severity::Error:
      return "error";
  }
  return "?";
}

std::string_view toString(EventKind k) {
  switch (k) {
    case EventKind::ModeChange:
      return "mode";
    case EventKind::LimitReached:
      return "limit";
    case EventKind::Singularity:
      return "singularity";
    case EventKind::Fault:
      return "fault";
    case EventKind::Deadman:
      return "deadman";
    case EventKind::Program:
      return "program";
    case EventKind::Connection:
      return "connection";
    case EventKind::Refused:
      return "refused";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------

Runtime::Runtime(const Manipulator& manipulator, Backend& backend, ControlLaw& law,
                 const Clock& clock, RuntimeConfig config)
    : m_(manipulator),
      backend_(backend),
      law_(law),
      clock_(clock),
      virtualClock_(dynamic_cast<VirtualClock*>(const_cast<Clock*>(&clock))),
      config_(config),
      periodNs_(static_cast<std::int64_t>(std::llround(config.period * 1e9))),
      supervisor_(manipulator, backend, config_) {
  periodHist_ = std::make_unique<Histogram>(8 * periodNs_);
  execHist_ = std::make_unique<Histogram>(8 * periodNs_);
  recorder_ = std::make_unique<Recorder>(m_, virtualClock_ != nullptr);
  phi_ = m_.neutralVirtual();
  m_.virtualToReal(phi_, realCmd_);
  measured_ = reading_ = syncReal_ = realCmd_;
  supervisor_.arm(realCmd_);
  status_.message.reserve(256);
  RuntimeSnapshot s;
  s.phi = phi_;
  s.realCommanded = s.realMeasured = realCmd_;
  snapshots_.initialize(s);
}

Runtime::~Runtime() {
  stop();
  recorder_->stop();
  backend_.disconnect();
}

bool Runtime::connect(std::string* error) {
  if (!backend_.connect(error)) return false;
  connecting_ = true;
  connected_ = false;
  connectNs_ = clock_.nowNs();
  return true;
}

bool Runtime::start(std::string* error) {
  if (virtualClock_) {
    if (error) *error = "a runtime on a virtual clock is stepped, not started";
    return false;
  }
  if (thread_.joinable()) return true;
  stopThread_.store(false);
  thread_ = std::thread([this] { threadMain(); });
  return true;
}

void Runtime::stop() {
  if (!thread_.joinable()) return;
  stopThread_.store(true);
  thread_.join();
}

void Runtime::step(int cycles) {
  // Same cycle() as the thread; only the source of time differs. Never both at once.
  if (thread_.joinable()) return;
  for (int i = 0; i < cycles; ++i) {
    if (virtualClock_) virtualClock_->advanceNs(periodNs_);
    cycle();
  }
}

void Runtime::threadMain() {
  using namespace std::chrono;
  if (config_.realtimePriority > 0) {
    // Set by the loop thread on itself, so that the event comes from the ring's one producer.
    sched_param sp{};
    sp.sched_priority = config_.realtimePriority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0)
      event(Severity::Info, EventKind::Connection,
            "control loop at real-time priority %d (SCHED_FIFO)", sp.sched_priority);
    else
      event(Severity::Warning, EventKind::Connection,
            "real-time priority %d refused (%s): the loop runs with ordinary scheduling",
            sp.sched_priority, std::strerror(rc));
  }
  const nanoseconds period(periodNs_);
  // Absolute deadlines on a fixed grid: sleeping "period minus work" would accumulate drift.
  auto next = steady_clock::now();
  while (!stopThread_.load(std::memory_order_acquire)) {
    cycle();
    next += period;
    const auto now = steady_clock::now();
    if (now > next) {
      // Late: skip the ticks already missed rather than running a burst of catch-up cycles,
      // which would hand the drives a string of stale set-points.
      overruns_.fetch_add(1, std::memory_order_relaxed);
      next += period * ((now - next) / period + 1);
    }
    std::this_thread::sleep_until(next);
  }
}

// ---- commands ---------------------------------------------------------------------------------

void Runtime::post(Request r) {
  std::shared_ptr<const Program> drop[kRequests + 2];
  {
    std::lock_guard lock(inMutex_);
    // Programs the loop let go of are freed here, on the caller's thread, never in the loop.
    for (std::size_t i = 0; i < retired_.size(); ++i) drop[i] = std::move(retired_[i]);
    if (requestCount_ < kRequests) {
      requests_[requestCount_++] = std::move(r);
      return;
    }
    // Only a caller posting faster than the loop runs gets here. A Stop or Disable is never
    // dropped: it takes the last slot, whose request (one that would start or resume
    // something, or another stop) it supersedes; a Stop behind a Disable adds nothing. Any
    // other request is dropped, counted, and reported by the loop.
    Request& last = requests_[kRequests - 1];
    const bool stopping = r.type == RequestType::Stop || r.type == RequestType::Disable;
    if (stopping && !(r.type == RequestType::Stop && last.type == RequestType::Disable)) {
      if (last.type != RequestType::Stop && last.type != RequestType::Disable) ++droppedRequests_;
      drop[kRequests + 1] = std::move(last.program);
      last = std::move(r);
    } else if (!stopping) {
      ++droppedRequests_;
      drop[kRequests + 1] = std::move(r.program);
    }
  }
}

void Runtime::refuse(const char* text) {
  Request r;
  r.type = RequestType::Refused;
  std::snprintf(r.text, sizeof r.text, "%s", text);
  post(std::move(r));
}

void Runtime::postJog(const ControlCommand& jog) {
  char why[120];
  if (!supervisor_.checkJog(jog, why, sizeof why)) {
    refuse(why);  // and the deadman is not refreshed: the jog held so far runs out
    return;
  }
  {
    std::lock_guard lock(inMutex_);
    jogMailbox_ = jog;
    ++jogSerial_;
  }
  deadman();
}

void Runtime::enable() {
  post({RequestType::Enable, {}, nullptr, 0, false});
}
void Runtime::disable() {
  post({RequestType::Disable, {}, nullptr, 0, false});
}
void Runtime::emergencyStop() {
  estopPresses_.fetch_add(1, std::memory_order_acq_rel);
}
void Runtime::resetFault() {
  post({RequestType::Reset, {}, nullptr, 0, false});
}
void Runtime::stopMotion() {
  post({RequestType::Stop, {}, nullptr, 0, false});
}
void Runtime::permitRecovery(int joint) {
  Request r;
  r.type = RequestType::Recover;
  r.joint = joint;
  post(std::move(r));
}

void Runtime::jogCartesian(const Twist& rate, const ControlFrame& frame) {
  ControlCommand c;
  c.kind = ControlCommand::Kind::CartesianJog;
  c.twist = rate;
  c.frame = frame;
  postJog(c);
}
void Runtime::jogVirtual(int joint, double rate) {
  ControlCommand c;
  c.kind = ControlCommand::Kind::VirtualJog;
  c.joint = joint;
  c.jointRate = rate;
  postJog(c);
}
void Runtime::jogReal(int joint, double rate) {
  ControlCommand c;
  c.kind = ControlCommand::Kind::RealJog;
  c.joint = joint;
  c.jointRate = rate;
  postJog(c);
}

void Runtime::deadman() {
  deadmanNs_.store(clock_.nowNs(), std::memory_order_release);
}

void Runtime::moveTo(const MoveTarget& target) {
  char why[120];
  if (!supervisor_.checkMoveTarget(target, why, sizeof why)) {
    refuse(why);
    return;
  }
  deadman();
  post({RequestType::MoveTo, target, nullptr, 0, false});
}

void Runtime::playProgram(std::shared_ptr<const Program> program, std::size_t first,
                          bool singleStep) {
  deadman();
  post({RequestType::Play, {}, std::move(program), first, singleStep});
}

void Runtime::setSpeedOverride(double f) {
  char why[120];
  if (!supervisor_.checkSpeedOverride(f, why, sizeof why)) {
    refuse(why);
    return;
  }
  speedOverride_.store(std::clamp(f, 0.01, 1.0), std::memory_order_relaxed);
}

bool Runtime::startRecording(const std::string& path, std::string* error) {
  return recorder_->start(path, error);
}
bool Runtime::stopRecording(std::string* error) {
  return recorder_->stop(error);
}

// ---- outputs ----------------------------------------------------------------------------------

RuntimeSnapshot Runtime::snapshot() const {
  RuntimeSnapshot s;
  snapshot(s);
  return s;
}

void Runtime::snapshot(RuntimeSnapshot& out) const {
  std::lock_guard lock(readMutex_);
  out = snapshots_.read();
}

std::size_t Runtime::pollEvents(std::vector<Event>& out) {
  std::lock_guard lock(eventReadMutex_);
  std::size_t n = 0;
  Event e;
  while (events_.pop(e)) {
    out.push_back(e);
    ++n;
  }
  return n;
}

LoopStatistics Runtime::statistics() const {
  LoopStatistics s;
  s.nominalPeriod = static_cast<double>(periodNs_) * 1e-9;
  s.cycles = cycles_.load(std::memory_order_relaxed);
  s.overruns = overruns_.load(std::memory_order_relaxed);
  s.periodP50 = periodHist_->quantile(0.50);
  s.periodP99 = periodHist_->quantile(0.99);
  s.periodMax = periodHist_->max();
  s.execP50 = execHist_->quantile(0.50);
  s.execP99 = execHist_->quantile(0.99);
  s.execMax = execHist_->max();
  s.droppedEvents = events_.dropped();
  s.droppedRecords = recorder_->dropped();
  return s;
}

// ---- the loop -----------------------------------------------------------------------------------

void Runtime::event(Severity s, EventKind k, const char* fmt, ...) {
  Event e;
  e.time = clock_.now();
  e.cycle = cycle_;
  e.severity = s;
  e.kind = k;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(e.text, sizeof e.text, fmt, ap);
  va_end(ap);
  events_.push(e);
}

void Runtime::setMode(Mode m) {
  if (m == mode_) return;
  event(Severity::Info, EventKind::ModeChange, "mode %.*s -> %.*s",
        static_cast<int>(toString(mode_).size()), toString(mode_).data(),
        static_cast<int>(toString(m).size()), toString(m).data());
  mode_ = m;
}

void Runtime::retire(std::shared_ptr<const Program>& p) {
  if (!p) return;
  for (auto& slot : retiredLocal_) {
    if (!slot) {
      slot = std::move(p);
      return;
    }
  }
  p.reset();  // only if every slot is taken, which needs 17 programs posted within one cycle
}

void Runtime::intake() {
  // try_lock: a caller holding the mailbox delays its own command by one cycle, never the loop.
  std::unique_lock lock(inMutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  for (std::size_t i = 0; i < requestCount_; ++i)
    pending_[pendingCount_++] = std::move(requests_[i]);
  requestCount_ = 0;
  if (droppedRequests_ != droppedSeen_) {
    event(Severity::Warning, EventKind::Refused,
          "%llu request(s) dropped: posted faster than the loop runs",
          static_cast<unsigned long long>(droppedRequests_ - droppedSeen_));
    droppedSeen_ = droppedRequests_;
  }
  if (jogSerial_ != jogSeen_) {
    const bool same = jog_.kind == jogMailbox_.kind && jog_.joint == jogMailbox_.joint &&
                      jog_.frame.kind == jogMailbox_.frame.kind;
    jogFresh_ = jogFresh_ || !same;
    jog_ = jogMailbox_;
    jogSeen_ = jogSerial_;
  }
  for (std::size_t i = 0; i < retiredLocal_.size(); ++i) {
    if (!retiredLocal_[i]) continue;
    for (auto& slot : retired_) {
      if (!slot) {
        slot = std::move(retiredLocal_[i]);
        break;
      }
    }
  }
}

void Runtime::enterFault(FaultKind kind, const char* text) {
  enablePending_ = false;
  if (mode_ == Mode::Fault) return;  // the first reason is the one the operator needs
  backend_.quickStop();
  fault_ = kind;
  std::snprintf(faultText_, sizeof faultText_, "%s", text);
  event(Severity::Error, EventKind::Fault, "%s", text);
  setMode(Mode::Fault);
  commandsActive_ = false;
  jog_.kind = ControlCommand::Kind::Hold;
  retire(program_);
  dwelling_ = paused_ = false;
}

bool Runtime::resync(const char* why) {
  // Phi from the measured lengths by module FK (the paper's Sec. 4.1 start), and the first
  // command is the measured position itself: whatever the model says, nothing jumps.
  // A joint under a recovery permission starts where it stands: clamping it would be the jump.
  syncReal_ = measured_;
  for (int j = 0; j < m_.realDof(); ++j)
    if (j != supervisor_.recoveryJoint())
      syncReal_[j] = std::clamp(syncReal_[j], m_.realMin()[j], m_.realMax()[j]);
  const int failed = m_.realToVirtual(syncReal_, phi_, &phi_).element;
  if (failed != -1) {
    char text[160];
    std::snprintf(
        text, sizeof text, "%s: module FK failed for %s: the measured lengths cannot be assembled",
        why, failed >= 0 ? m_.elements()[static_cast<std::size_t>(failed)]->name().c_str() : "?");
    enterFault(FaultKind::Kinematics, text);
    return false;
  }
  law_.reset(phi_);
  realCmd_ = syncReal_;
  supervisor_.arm(syncReal_);
  synced_ = true;  // this cycle sends syncReal_ itself, not the law's IK(FK(L))
  return true;
}

void Runtime::finishMotion(const char* why) {
  if (why) event(Severity::Info, EventKind::Program, "%s", why);
  jog_.kind = ControlCommand::Kind::Hold;
  retire(program_);
  paused_ = dwelling_ = false;
  if (mode_ != Mode::Fault && mode_ != Mode::Disabled) setMode(Mode::Enabled);
}

void Runtime::beginWaypoint() {
  moveTarget_ = program_->target(waypoint_);
  moveFresh_ = true;
  dwelling_ = false;
  // A program is checked when it is loaded; its targets go through the same input check as
  // moveTo() all the same, since a program may be built in memory.
  char why[120];
  if (!supervisor_.checkMoveTarget(moveTarget_, why, sizeof why)) {
    event(Severity::Warning, EventKind::Refused, "program stopped at waypoint %zu: %s",
          waypoint_ + 1, why);
    finishMotion(nullptr);
    return;
  }
  event(Severity::Info, EventKind::Program, "waypoint %zu/%zu \"%s\"", waypoint_ + 1,
        program_->waypoints.size(), program_->waypoints[waypoint_].name.c_str());
}

void Runtime::handle(Request& r) {
  const bool motionAllowed = mode_ == Mode::Enabled || mode_ == Mode::Jogging;
  switch (r.type) {
    case RequestType::Enable:
      if (mode_ == Mode::Fault) {
        event(Severity::Warning, EventKind::Refused, "enable refused: %s; reset the fault first",
              faultText_);
      } else if (!connected_) {
        event(Severity::Warning, EventKind::Refused,
              "enable refused: no feedback from the backend yet");
      } else if (mode_ == Mode::Disabled && !enablePending_) {
        // Completed by finishEnable(), in this cycle if the backend is Ready.
        enablePending_ = true;
        enableSinceNs_ = clock_.nowNs();
      }
      break;
    case RequestType::Disable:
      enablePending_ = false;
      if (mode_ != Mode::Fault) {
        jog_.kind = ControlCommand::Kind::Hold;
        retire(program_);
        commandsActive_ = false;
        setMode(Mode::Disabled);
      }
      break;
    case RequestType::Reset:
      if (mode_ != Mode::Fault) break;
      if (estopLatched_ &&
          (estopCycle_ == cycle_ || estopPresses_.load(std::memory_order_acquire) != estopSeen_)) {
        // An E-stop latched in this very cycle (or pressed since its start) is not cleared by
        // a reset that happens to be handled in the same cycle: the operator resets it later.
        event(Severity::Warning, EventKind::Refused,
              "reset refused: E-stop pressed in this cycle; reset again");
        break;
      }
      if (sampleRefused_[0]) {
        // The fault's cause is still there in this cycle's sample.
        event(Severity::Warning, EventKind::Refused, "reset refused: %s", sampleRefused_);
        break;
      }
      {
        // The backend's reset runs with no lock of ours held; its error text is the only
        // allocation on this path, and this path is not a normal cycle.
        std::string err;
        if (!backend_.resetFault(&err)) {
          event(Severity::Error, EventKind::Fault, "reset failed: %s", err.c_str());
          break;
        }
      }
      // A bus backend that faulted while connecting on a drive outside its limits enables it
      // under the recovery permission at this reset: the connection is waited for again.
      if (!connected_ && supervisor_.recoveryJoint() >= 0) {
        connecting_ = true;
        connectNs_ = clock_.nowNs();
      }
      estopLatched_ = false;
      fault_ = FaultKind::None;
      faultText_[0] = '\0';
      supervisor_.afterReset();
      event(Severity::Info, EventKind::Fault, "fault reset; enable to move");
      setMode(Mode::Disabled);
      break;
    case RequestType::Stop:
      if (mode_ == Mode::Jogging || mode_ == Mode::MovingToTarget || mode_ == Mode::PlayingProgram)
        finishMotion("motion stopped by the operator");
      // The operator let go: a jog refused while it was held is over now, not only once its
      // deadman runs out, so that the next press (say, right after enable) is a new jog.
      jog_.kind = ControlCommand::Kind::Hold;
      jogRefusedReported_ = recoveryRefusedReported_ = false;
      break;
    case RequestType::Recover:
      handleRecover(r.joint);
      break;
    case RequestType::MoveTo:
      if (recoveryRefuses(nullptr)) break;
      if (!motionAllowed) {
        event(Severity::Warning, EventKind::Refused, "move refused in mode %s",
              toString(mode_).data());
        break;
      }
      moveTarget_ = r.target;
      moveFresh_ = true;
      paused_ = false;
      jog_.kind = ControlCommand::Kind::Hold;
      setMode(Mode::MovingToTarget);
      break;
    case RequestType::Refused:
      event(Severity::Warning, EventKind::Refused, "%s", r.text);
      break;
    case RequestType::Play:
      if (recoveryRefuses(nullptr)) {
        retire(r.program);
        break;
      }
      if (!motionAllowed) {
        event(Severity::Warning, EventKind::Refused, "program refused in mode %s",
              toString(mode_).data());
        retire(r.program);
        break;
      }
      if (!r.program || r.first >= r.program->waypoints.size()) {
        event(Severity::Warning, EventKind::Refused, "program refused: no waypoint to play");
        retire(r.program);
        break;
      }
      retire(program_);
      program_ = std::move(r.program);
      waypoint_ = r.first;
      singleStep_ = r.singleStep;
      paused_ = false;
      jog_.kind = ControlCommand::Kind::Hold;
      setMode(Mode::PlayingProgram);
      beginWaypoint();
      break;
  }
  retire(r.program);
}

void Runtime::detectFaults() {
  if (mode_ == Mode::Fault) return;
  SafetyFinding f;
  if (!supervisor_.supervise(status_, commandsActive_ && haveFeedback_, measured_, f))
    enterFault(f.kind, f.text);
}

void Runtime::finishEnable(bool fresh, std::int64_t nowNs) {
  if (!enablePending_) return;
  if (mode_ != Mode::Disabled) {
    enablePending_ = false;
    return;
  }
  // The first command is the position measured in this cycle, by a backend that is Ready:
  // neither a stale sample nor one from a backend still enabling its drives.
  if (fresh && status_.state == BackendState::Ready) {
    enablePending_ = false;
    if (resync("enable")) {
      commandsActive_ = true;
      setMode(Mode::Enabled);
    }
  } else if (nowNs - enableSinceNs_ > static_cast<std::int64_t>(config_.connectTimeout * 1e9)) {
    enablePending_ = false;
    const char* state = status_.state == BackendState::Disconnected ? "disconnected"
                        : status_.state == BackendState::Connecting ? "connecting"
                        : status_.state == BackendState::Fault
                            ? "in fault"
                            : "ready but sent no new measurement";
    event(Severity::Warning, EventKind::Refused,
          "enable refused: the backend was not ready within %.1f s (%s)", config_.connectTimeout,
          state);
  }
}

void Runtime::sendCommand() {
  SafetyFinding f;
  if (!supervisor_.send(realCmd_, f)) enterFault(f.kind, f.text);
}

void Runtime::cycle() {
  const auto wallStart = std::chrono::steady_clock::now();
  const std::int64_t now = clock_.nowNs();
  ++cycle_;

  // 1. Feedback, into a scratch sample: measured_ only ever holds a sample that passed.
  const bool got = backend_.readMeasured(reading_, status_);
  if (got) haveReading_ = reading_.size() == m_.realDof();

  // 2. E-stop first: it must not wait behind anything else. Latched with the cycle it was
  // seen in, so that no reset handled in this same cycle can clear it.
  const std::uint64_t presses = estopPresses_.load(std::memory_order_acquire);
  if (presses != estopSeen_) {
    estopSeen_ = presses;
    estopLatched_ = true;
    estopCycle_ = cycle_;
    enterFault(FaultKind::EStop, "E-stop pressed");
  }

  // Every sample is checked, in every mode: a NaN or a position outside the limits is a
  // fault, never a command (nor the end of the following-error check).
  bool fresh = false;
  sampleRefused_[0] = '\0';
  if (got) {
    SafetyFinding f;
    if (!supervisor_.checkMeasurement(reading_, f)) {
      std::snprintf(sampleRefused_, sizeof sampleRefused_, "%s", f.text);
      enterFault(f.kind, f.text);
    } else {
      measured_ = reading_;
      if (status_.feedbackSequence != lastSequence_) {
        lastSequence_ = status_.feedbackSequence;
        fresh = haveFeedback_ = true;
      }
    }
  }
  if (connected_) supervisor_.noteFeedback(fresh);
  checkRecoveryDone(fresh);

  // 3. Commands from the callers.
  intake();

  // 4. Connection: the first feedback gives Phi.
  if (connecting_ && !connected_) {
    if (fresh && status_.state == BackendState::Ready) {
      connecting_ = false;
      if (resync("connect")) {
        connected_ = true;
        event(Severity::Info, EventKind::Connection,
              "%s backend connected; Phi computed from the measured lengths",
              backend_.name().c_str());
      }
    } else if (status_.state == BackendState::Fault) {
      // A bus backend that fails while it configures its drives (a node that does not answer,
      // a drive that will not enable) says why; waiting for the timeout would hide the reason.
      connecting_ = false;
      char text[160];
      std::snprintf(text, sizeof text, "connect failed: %s",
                    status_.message.empty() ? "(no reason given)" : status_.message.c_str());
      enterFault(FaultKind::Backend, text);
    } else if (now - connectNs_ > static_cast<std::int64_t>(config_.connectTimeout * 1e9)) {
      connecting_ = false;
      char text[160];
      std::snprintf(text, sizeof text, "no feedback from the backend within %.1f s of connecting",
                    config_.connectTimeout);
      enterFault(FaultKind::ConnectTimeout, text);
    }
  }

  // 5. Faults.
  if (connected_) detectFaults();

  // 6. Requests, in the order given.
  for (std::size_t i = 0; i < pendingCount_; ++i) handle(pending_[i]);
  pendingCount_ = 0;
  finishEnable(fresh, now);

  // 7. What to do this cycle.
  const std::int64_t deadmanAge = now - deadmanNs_.load(std::memory_order_acquire);
  const bool held = deadmanAge <= static_cast<std::int64_t>(config_.deadmanTimeout * 1e9);
  command_.kind = ControlCommand::Kind::Hold;
  command_.fresh = false;
  command_.scale = speedOverride_.load(std::memory_order_relaxed);

  bool jogWanted = jog_.kind != ControlCommand::Kind::Hold && held;
  if (!held) recoveryRefusedReported_ = false;
  // During a recovery only its joint's jog toward the range moves; any other jog is refused
  // (once per press) and, if it replaced a recovery jog that was running, ends it.
  if (jogWanted && recoveryRefuses(&jog_)) {
    jogWanted = false;
    if (mode_ == Mode::Jogging) {
      jog_.kind = ControlCommand::Kind::Hold;
      finishMotion(nullptr);
    }
  }
  // A jog refused once (in Fault, Disabled, during a move) stays refused until it is let go:
  // a button still held through a reset and enable must not start moving by itself.
  if (jogWanted && mode_ == Mode::Enabled && !jogRefusedReported_) {
    setMode(Mode::Jogging);
    jogFresh_ = true;
    jogRefusedReported_ = false;
  } else if (jogWanted && mode_ != Mode::Jogging && !jogRefusedReported_) {
    if (mode_ == Mode::Fault)
      event(Severity::Warning, EventKind::Refused, "jog refused: %s; reset the fault first",
            faultText_);
    else
      event(Severity::Warning, EventKind::Refused, "jog refused in mode %s",
            toString(mode_).data());
    jogRefusedReported_ = true;
  }
  if (!jogWanted && jog_.kind != ControlCommand::Kind::Hold && mode_ != Mode::Jogging) {
    jog_.kind = ControlCommand::Kind::Hold;  // a refused jog is consumed once it expires
    jogRefusedReported_ = false;
  }

  switch (mode_) {
    case Mode::Jogging:
      if (!held || jog_.kind == ControlCommand::Kind::Hold) {
        if (!held) event(Severity::Info, EventKind::Deadman, "jog stopped: deadman released");
        jog_.kind = ControlCommand::Kind::Hold;
        jogRefusedReported_ = false;
        setMode(Mode::Enabled);
      } else {
        const double scale = command_.scale;
        command_ = jog_;
        command_.scale = scale;
        command_.fresh = jogFresh_;
        jogFresh_ = false;
      }
      break;
    case Mode::MovingToTarget:
    case Mode::PlayingProgram:
      if (!held) {
        if (!paused_) event(Severity::Info, EventKind::Deadman, "paused: deadman released");
        paused_ = true;
      } else if (paused_) {
        event(Severity::Info, EventKind::Deadman, "resumed");
        paused_ = false;
        moveFresh_ = true;  // the law re-plans from where it stopped
      }
      if (!paused_ && dwelling_) {
        dwellLeft_ -= config_.period;
        if (dwellLeft_ <= 0.0) {
          dwelling_ = false;
          if (++waypoint_ >= program_->waypoints.size()) {
            finishMotion("program finished");
          } else if (singleStep_) {
            finishMotion("step done");
          } else {
            beginWaypoint();
          }
        }
      }
      if (!paused_ && !dwelling_ &&
          (mode_ == Mode::MovingToTarget || mode_ == Mode::PlayingProgram)) {
        command_.kind = ControlCommand::Kind::MoveTo;
        command_.target = moveTarget_;
        command_.fresh = moveFresh_;
        moveFresh_ = false;
      }
      break;
    default:
      break;
  }

  // 8. The control law, and what came of it.
  const bool active = mode_ == Mode::Enabled || mode_ == Mode::Jogging ||
                      mode_ == Mode::MovingToTarget || mode_ == Mode::PlayingProgram;
  if (active && commandsActive_ && synced_) {
    synced_ = false;
    sendCommand();
  } else if (active && commandsActive_ && supervisor_.recoveryJoint() >= 0) {
    // The laws keep every joint inside its limits, so they cannot drive one back from
    // outside: the recovery moves that one joint itself, and holds the others.
    if (stepRecoveryJog()) sendCommand();
  } else if (active && commandsActive_) {
    result_ = law_.step(command_, config_.period, phi_, realCmd_);
    const StepStatus& out = result_.status;
    if (out.code == StepCode::JointLimit) {
      if (limitJoint_ != out.joint || limitAtMax_ != out.atMax) {
        const int j = out.joint;
        const bool a = j >= 0 && m_.realIsAngle(j);
        const double lim = j < 0 ? 0.0 : (out.atMax ? m_.realMax()[j] : m_.realMin()[j]);
        event(Severity::Warning, EventKind::LimitReached, "limit reached: %s %s (%.3f %s)",
              j >= 0 ? m_.realNames()[static_cast<std::size_t>(j)].c_str() : "?",
              out.atMax ? "max" : "min", a ? radToDeg(lim) : lim, a ? "deg" : "in");
      }
      limitJoint_ = out.joint;
      limitAtMax_ = out.atMax;
    } else if (out.code != StepCode::Held) {
      limitJoint_ = -1;
    }
    const bool singular = result_.damped;
    if (singular != singular_)
      event(singular ? Severity::Warning : Severity::Info, EventKind::Singularity,
            singular ? "near a singularity: sigma_min %.4f, damping on"
                     : "left the singularity (sigma_min %.4f)",
            result_.sigmaMin);
    singular_ = singular;
    if (mode_ == Mode::MovingToTarget || mode_ == Mode::PlayingProgram) {
      if (out.failed()) {
        event(Severity::Warning, EventKind::Program, "move aborted: %s", out.reason());
        finishMotion(nullptr);
      } else if (out.code == StepCode::TargetReached) {
        if (mode_ == Mode::MovingToTarget) {
          finishMotion("target reached");
        } else {
          dwelling_ = true;
          dwellLeft_ = program_->waypoints[waypoint_].dwell;
        }
      }
    } else if (mode_ == Mode::Jogging && out.failed() && out.code != StepCode::JointLimit) {
      event(Severity::Warning, EventKind::Refused, "jog stopped: %s", out.reason());
      finishMotion(nullptr);
    }
    // 9. The last check, then out.
    sendCommand();
  }

  publish(now);
  const auto wallEnd = std::chrono::steady_clock::now();
  if (lastCycleNs_ >= 0) periodHist_->add(now - lastCycleNs_);
  lastCycleNs_ = now;
  const auto exec =
      std::chrono::duration_cast<std::chrono::nanoseconds>(wallEnd - wallStart).count();
  execHist_->add(exec);
  // In virtual time nobody waits, but a cycle longer than the period would overrun for real.
  if (virtualClock_ && exec > periodNs_) overruns_.fetch_add(1, std::memory_order_relaxed);
  // The fault is about the loop's own work not fitting the period, in either mode; a late
  // wake-up by the host's scheduler is an overrun in the statistics, not this fault.
  supervisor_.noteCycleEnd(exec > periodNs_);
  cycles_.fetch_add(1, std::memory_order_relaxed);
}

void Runtime::publish(std::int64_t nowNs) {
  RuntimeSnapshot& s = snapshots_.back();
  s.cycle = cycle_;
  s.time = static_cast<double>(nowNs) * 1e-9;
  s.mode = mode_;
  s.fault = fault_;
  std::memcpy(s.faultText, faultText_, sizeof faultText_);
  s.estop = estopLatched_;
  s.connected = connected_;
  s.backendState = status_.state;
  s.paused = paused_;
  s.jogActive = mode_ == Mode::Jogging;
  s.phi = phi_;
  s.realCommanded = supervisor_.lastSent();
  s.realMeasured = measured_;
  s.pose = m_.chain(config_.model).forward(phi_);
  s.sigmaMin = result_.sigmaMin;
  s.conditionNumber = result_.conditionNumber;
  s.singular = singular_;
  s.limitJoint = limitJoint_;
  s.limitAtMax = limitAtMax_;
  s.unfollowable = result_.unfollowable;
  s.speedOverride = speedOverride_.load(std::memory_order_relaxed);
  s.recoveryJoint = supervisor_.recoveryJoint();
  s.recoverableJoint = recoverableJoint();
  s.programIndex = program_ ? static_cast<int>(waypoint_) : -1;
  s.programSize = program_ ? static_cast<int>(program_->waypoints.size()) : 0;
  s.dwelling = dwelling_;
  s.overruns = overruns_.load(std::memory_order_relaxed);
  snapshots_.publish();
  recorder_->push(s.time, cycle_, mode_, phi_, supervisor_.lastSent(), measured_,
                  s.pose.translation());
}

}  // namespace vgt
