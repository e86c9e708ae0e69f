// The control loop: cycle() and its steps, the requests, the fault reactions and the mode
// changes (through the transition table, mode_machine.hpp). The callers' side is
// runtime_api.cpp; recovery is runtime_recovery.cpp.
#include "vgt/runtime/runtime.hpp"

#include "vgt/recording/session_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include <pthread.h>
#include <sched.h>

namespace vgt {

Runtime::Runtime(const Manipulator& manipulator, Backend& backend, ControlLaw& law,
                 const Clock& clock, RuntimeConfig config)
    : manipulator_(manipulator),
      backend_(backend),
      law_(law),
      clock_(clock),
      virtualClock_(dynamic_cast<VirtualClock*>(const_cast<Clock*>(&clock))),
      config_(config),
      periodNs_(static_cast<std::int64_t>(std::llround(config.period * 1e9))),
      loop_(periodNs_, virtualClock_ != nullptr),
      supervisor_(manipulator, backend, config_) {
  SessionRecorder::Context context;
  context.manipulator = &manipulator_;
  context.config = config_;
  context.backend = backend_.name();
  context.law = law_.name();
  context.statistics = [this] { return statistics(); };
  context.waitWhenFull = virtualClock_ != nullptr;
  recorder_ = std::make_unique<SessionRecorder>(std::move(context));
  phi_ = manipulator_.neutralVirtual();
  manipulator_.virtualToReal(phi_, realCmd_);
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
  (void)recorder_->stop();
  backend_.disconnect();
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
      loop_.noteLateWakeUp();
      next += period * ((now - next) / period + 1);
    }
    std::this_thread::sleep_until(next);
  }
}

// ---- the cycle --------------------------------------------------------------------------------

void Runtime::cycle() {
  const auto wallStart = std::chrono::steady_clock::now();
  const std::int64_t now = clock_.nowNs();
  ++cycle_;
  // 1. Feedback, into a scratch sample: measured_ only ever holds a sample that passed.
  const bool got = readFeedback();
  // 2. E-stop first: it must not wait behind anything else.
  latchEStop();
  // 3. Every sample is checked, in every mode.
  const bool fresh = checkSample(got);
  // 4. Commands from the callers.
  intake();
  // 5. Connection: the first feedback gives Phi.
  advanceConnection(fresh, now);
  // 6. Faults.
  if (connected_) detectFaults();
  // 7. Requests, in the order given.
  for (std::size_t i = 0; i < pendingCount_; ++i) handle(pending_[i]);
  pendingCount_ = 0;
  finishEnable(fresh, now);
  // 8. What to do this cycle: the deadman, the jog, the move or program.
  const bool held = now - deadmanNs_.load(std::memory_order_acquire) <=
                    static_cast<std::int64_t>(config_.deadmanTimeout * 1e9);
  arbitrateJog(held);
  planCommand(held);
  // 9. The control law (or the re-synced or recovery command), the last check, then out.
  runLaw();
  // 10. The snapshot, the recording and the loop statistics. The overrun fault is about the
  // loop's own work not fitting the period; a late wake-up by the host's scheduler is an
  // overrun in the statistics only.
  publish(now);
  const auto work = std::chrono::duration_cast<std::chrono::nanoseconds>(
                        std::chrono::steady_clock::now() - wallStart)
                        .count();
  supervisor_.noteCycleEnd(loop_.endCycle(now, work));
  // 11. The recording gets this cycle with its timing, and the runtime says if it cannot.
  recordCycle(now, work);
  watchRecording(now);
}

bool Runtime::readFeedback() {
  const bool got = backend_.readMeasured(reading_, status_);
  if (got) haveReading_ = reading_.size() == manipulator_.realDof();
  return got;
}

void Runtime::latchEStop() {
  // Latched with the cycle it was seen in, so that no reset handled in this same cycle can
  // clear it.
  const std::uint64_t presses = estopPresses_.load(std::memory_order_acquire);
  if (presses == estopSeen_) return;
  estopSeen_ = presses;
  estopLatched_ = true;
  estopCycle_ = cycle_;
  CommandRecord c;
  c.kind = CommandRecord::Kind::EStop;
  recordCommand(c);
  enterFault(FaultKind::EStop, "E-stop pressed");
}

bool Runtime::checkSample(bool got) {
  // A NaN or a position outside the limits is a fault, never a command (nor the end of the
  // following-error check).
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
  return fresh;
}

void Runtime::intake() {
  // try_lock: a caller holding the mailbox delays its own command by one cycle, never the loop.
  std::unique_lock lock(inMutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  for (std::size_t i = 0; i < requestCount_; ++i) {
    recordRequest(requests_[i]);
    pending_[pendingCount_++] = std::move(requests_[i]);
  }
  requestCount_ = 0;
  if (cellPending_) {  // a pointer swap: the old guard goes back to be freed by the caller
    supervisor_.swapClearanceGuard(cellMailbox_);
    cellPending_ = false;
    CommandRecord c;
    c.kind = CommandRecord::Kind::Cell;
    if (const ClearanceGuard* g = supervisor_.clearanceGuard()) {
      c.obstacles = g->obstacleCount();
      c.value = g->clearance();
    }
    recordCommand(c);
  }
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
    recordJog(jogMailbox_);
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

void Runtime::advanceConnection(bool fresh, std::int64_t now) {
  if (!connecting_ || connected_) return;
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

void Runtime::detectFaults() {
  if (mode_ == Mode::Fault) return;
  SafetyFinding f;
  if (!supervisor_.supervise(status_, commandsActive_ && haveFeedback_, measured_, f))
    enterFault(f.kind, f.text);
}

// ---- this cycle's command -----------------------------------------------------------------------

void Runtime::arbitrateJog(bool held) {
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
  if (jogWanted && mode_ != Mode::Jogging && !jogRefusedReported_) {
    if (apply(ModeEvent::Jog))
      jogFresh_ = true;
    else
      jogRefusedReported_ = true;
  }
  if (!jogWanted && jog_.kind != ControlCommand::Kind::Hold && mode_ != Mode::Jogging) {
    jog_.kind = ControlCommand::Kind::Hold;  // a refused jog is consumed once it expires
    jogRefusedReported_ = false;
  }
}

void Runtime::planCommand(bool held) {
  command_.kind = ControlCommand::Kind::Hold;
  command_.fresh = false;
  command_.scale = speedOverride_.load(std::memory_order_relaxed);
  if (mode_ == Mode::Jogging) {
    if (!held || jog_.kind == ControlCommand::Kind::Hold) {
      if (!held) event(Severity::Info, EventKind::Deadman, "jog stopped: deadman released");
      jog_.kind = ControlCommand::Kind::Hold;
      jogRefusedReported_ = false;
      apply(ModeEvent::MotionEnded);
    } else {
      const double scale = command_.scale;
      command_ = jog_;
      command_.scale = scale;
      command_.fresh = jogFresh_;
      jogFresh_ = false;
    }
    return;
  }
  if (mode_ != Mode::MovingToTarget && mode_ != Mode::PlayingProgram) return;
  switch (player_.hold(held)) {
    case ProgramPlayer::Pause::Paused:
      event(Severity::Info, EventKind::Deadman, "paused: deadman released");
      break;
    case ProgramPlayer::Pause::Resumed:
      event(Severity::Info, EventKind::Deadman, "resumed");
      break;
    case ProgramPlayer::Pause::Unchanged:
      break;
  }
  switch (player_.dwell(config_.period)) {
    case ProgramPlayer::Progress::Finished:
      finishMotion("program finished");
      return;
    case ProgramPlayer::Progress::StepDone:
      finishMotion("step done");
      return;
    case ProgramPlayer::Progress::NextWaypoint:
      beginWaypoint();
      break;
    case ProgramPlayer::Progress::Moving:
      break;
  }
  if (mode_ == Mode::MovingToTarget || mode_ == Mode::PlayingProgram) player_.command(command_);
}

void Runtime::runLaw() {
  if (!sendsCommands(mode_) || !commandsActive_) return;
  if (synced_) {
    synced_ = false;
    sendCommand();
  } else if (supervisor_.recoveryJoint() >= 0) {
    // The laws keep every joint inside its limits, so they cannot drive one back from
    // outside: the recovery moves that one joint itself, and holds the others.
    if (stepRecoveryJog()) sendCommand();
  } else {
    result_ = law_.step(command_, config_.period, phi_, realCmd_);
    reportStep();
    sendCommand();
  }
}

void Runtime::reportStep() {
  const StepStatus& out = result_.status;
  if (out.code == StepCode::JointLimit) {
    if (limitJoint_ != out.joint || limitAtMax_ != out.atMax) {
      const int j = out.joint;
      const bool a = j >= 0 && manipulator_.realIsAngle(j);
      const double lim =
          j < 0 ? 0.0 : (out.atMax ? manipulator_.realMax()[j] : manipulator_.realMin()[j]);
      event(Severity::Warning, EventKind::LimitReached, "limit reached: %s %s (%.3f %s)",
            j >= 0 ? manipulator_.realNames()[static_cast<std::size_t>(j)].c_str() : "?",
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
    } else if (out.code == StepCode::TargetReached &&
               player_.arrived() == ProgramPlayer::Progress::Finished) {
      finishMotion("target reached");
    }
  } else if (mode_ == Mode::Jogging && out.failed() && out.code == StepCode::Clearance) {
    // Indices as Manipulator::geometry orders the members and the cell its obstacles.
    event(Severity::Warning, EventKind::Refused, "jog stopped: %s (member %d, obstacle %d)",
          out.reason(), out.member, out.obstacle);
    finishMotion(nullptr);
  } else if (mode_ == Mode::Jogging && out.failed() && out.code != StepCode::JointLimit) {
    event(Severity::Warning, EventKind::Refused, "jog stopped: %s", out.reason());
    finishMotion(nullptr);
  }
}

void Runtime::sendCommand() {
  SafetyFinding f;
  if (!supervisor_.send(realCmd_, f)) enterFault(f.kind, f.text);
}

bool Runtime::resync(const char* why) {
  // Phi from the measured lengths by module FK (the paper's Sec. 4.1 start), and the first
  // command is the measured position itself: whatever the model says, nothing jumps.
  // A joint under a recovery permission starts where it stands: clamping it would be the jump.
  syncReal_ = measured_;
  for (int j = 0; j < manipulator_.realDof(); ++j)
    if (j != supervisor_.recoveryJoint())
      syncReal_[j] = std::clamp(syncReal_[j], manipulator_.realMin()[j], manipulator_.realMax()[j]);
  const int failed = manipulator_.realToVirtual(syncReal_, phi_, &phi_).element;
  if (failed != -1) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "%s: module FK failed for %s: the measured lengths cannot be assembled", why,
                  failed >= 0
                      ? manipulator_.elements()[static_cast<std::size_t>(failed)]->name().c_str()
                      : "?");
    enterFault(FaultKind::Kinematics, text);
    return false;
  }
  law_.reset(phi_);
  result_ = law_.held();  // the singularity metrics of this Phi before the first step
  realCmd_ = syncReal_;
  supervisor_.arm(syncReal_);
  synced_ = true;  // this cycle sends syncReal_ itself, not the law's IK(FK(L))
  return true;
}

// ---- modes ------------------------------------------------------------------------------------

Transition Runtime::check(ModeEvent e) {
  const Transition t = transition(mode_, e);
  if (t.kind != Transition::Kind::Refuse) return t;
  const std::string_view what = toString(e), mode = toString(mode_);
  const int w = static_cast<int>(what.size()), n = static_cast<int>(mode.size());
  if (mode_ == Mode::Fault && (e == ModeEvent::Enable || e == ModeEvent::Jog))
    event(Severity::Warning, EventKind::Refused, "%.*s refused: %s; reset the fault first", w,
          what.data(), faultText_);
  else if (e == ModeEvent::Recover)
    event(Severity::Warning, EventKind::Refused,
          "recovery refused in mode %.*s: only in Fault or Disabled", n, mode.data());
  else
    event(Severity::Warning, EventKind::Refused, "%.*s refused in mode %.*s", w, what.data(), n,
          mode.data());
  return t;
}

bool Runtime::apply(ModeEvent e) {
  const Transition t = check(e);
  if (t.kind != Transition::Kind::Go) return false;
  setMode(t.to);
  return true;
}

void Runtime::setMode(Mode m) {
  if (m == mode_) return;
  event(Severity::Info, EventKind::ModeChange, "mode %.*s -> %.*s",
        static_cast<int>(toString(mode_).size()), toString(mode_).data(),
        static_cast<int>(toString(m).size()), toString(m).data());
  mode_ = m;
}

void Runtime::enterFault(FaultKind kind, const char* text) {
  enablePending_ = false;
  // Already in Fault: the first reason is the one the operator needs.
  if (transition(mode_, ModeEvent::Fault).kind != Transition::Kind::Go) return;
  backend_.quickStop();
  fault_ = kind;
  std::snprintf(faultText_, sizeof faultText_, "%s", text);
  event(Severity::Error, EventKind::Fault, "%s", text);
  apply(ModeEvent::Fault);
  commandsActive_ = false;
  jog_.kind = ControlCommand::Kind::Hold;
  retire(player_.end());
}

void Runtime::finishMotion(const char* why) {
  if (why) event(Severity::Info, EventKind::Program, "%s", why);
  jog_.kind = ControlCommand::Kind::Hold;
  retire(player_.end());
  apply(ModeEvent::MotionEnded);
}

void Runtime::beginWaypoint() {
  // A program is checked when it is loaded; its targets go through the same input check as
  // moveTo() all the same, since a program may be built in memory.
  const std::size_t i = player_.waypoint();
  char why[120];
  if (!supervisor_.checkMoveTarget(player_.target(), why, sizeof why)) {
    event(Severity::Warning, EventKind::Refused, "program stopped at waypoint %zu: %s", i + 1, why);
    finishMotion(nullptr);
    return;
  }
  const Program& p = *player_.program();
  event(Severity::Info, EventKind::Program, "waypoint %zu/%zu \"%s\"", i + 1, p.waypoints.size(),
        p.waypoints[i].name.c_str());
}

// ---- outputs ----------------------------------------------------------------------------------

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
  recorder_->pushEvent(e);
}

void Runtime::retire(std::shared_ptr<const Program> p) {
  if (!p) return;
  for (auto& slot : retiredLocal_) {
    if (!slot) {
      slot = std::move(p);
      return;
    }
  }
  // Only if every slot is taken, which needs 17 programs posted within one cycle: freed here.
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
  s.paused = player_.paused();
  s.jogActive = mode_ == Mode::Jogging;
  s.phi = phi_;
  s.realCommanded = supervisor_.lastSent();
  s.realMeasured = measured_;
  s.pose = manipulator_.chain(config_.model).forward(phi_);
  s.sigmaMin = result_.sigmaMin;
  s.conditionNumber = result_.conditionNumber;
  s.singular = singular_;
  s.limitJoint = limitJoint_;
  s.limitAtMax = limitAtMax_;
  s.unfollowable = result_.unfollowable;
  if (const ClearanceGuard* g = supervisor_.clearanceGuard()) {
    s.clearance = g->nearest().distance;
    s.clearanceMember = g->nearest().member;
    s.clearanceObstacle = g->nearest().obstacle;
  } else {
    s.clearance = std::numeric_limits<double>::infinity();
    s.clearanceMember = s.clearanceObstacle = -1;
  }
  s.bindingMember = result_.status.member;
  s.bindingObstacle = result_.status.obstacle;
  s.speedOverride = speedOverride_.load(std::memory_order_relaxed);
  s.recoveryJoint = supervisor_.recoveryJoint();
  s.recoverableJoint = recoverableJoint();
  const Program* program = player_.program();
  s.programIndex = program ? static_cast<int>(player_.waypoint()) : -1;
  s.programSize = program ? static_cast<int>(program->waypoints.size()) : 0;
  s.dwelling = player_.dwelling();
  s.overruns = loop_.overruns();
  if (s.speedOverride != recordedOverride_) {
    recordedOverride_ = s.speedOverride;
    CommandRecord c;
    c.kind = CommandRecord::Kind::SpeedOverride;
    c.value = s.speedOverride;
    recordCommand(c);
  }
  // The slot is filled now and handed over at the cycle's end, with the cycle's timing.
  recordSlot_ = recorder_->beginCycle();
  if (recordSlot_) {
    recordSlot_->state = s;
    recordSlot_->timeNs = nowNs;
  }
  snapshots_.publish();
}

}  // namespace vgt
