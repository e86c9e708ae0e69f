// The requests callers posted (enable, disable, reset, stop, moves, programs), handled by the
// loop in the order given; each mode change goes through the transition table.
#include "vgt/runtime/runtime.hpp"

namespace vgt {

void Runtime::handle(Request& r) {
  switch (r.type) {
    case RequestType::Enable: {
      // Completed by finishEnable(), in this cycle if the backend is Ready.
      const Transition t = check(ModeEvent::Enable);
      if (t.kind == Transition::Kind::Refuse) break;
      if (!connected_) {
        event(Severity::Warning, EventKind::Refused,
              "enable refused: no feedback from the backend yet");
      } else if (t.kind == Transition::Kind::Go && !enablePending_) {
        enablePending_ = true;
        enableSinceNs_ = clock_.nowNs();
      }
      break;
    }
    case RequestType::Disable: {
      enablePending_ = false;
      const Mode before = mode_;
      if (!apply(ModeEvent::Disable) && before != Mode::Disabled) break;  // Fault stays
      jog_.kind = ControlCommand::Kind::Hold;
      retire(player_.end());
      commandsActive_ = false;
      break;
    }
    case RequestType::Reset:
      handleReset();
      break;
    case RequestType::Stop:
      if (transition(mode_, ModeEvent::MotionEnded).kind == Transition::Kind::Go)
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
      if (recoveryRefuses(nullptr) || !apply(ModeEvent::MoveTo)) break;
      retire(player_.end());
      player_.move(r.target);
      jog_.kind = ControlCommand::Kind::Hold;
      break;
    case RequestType::Refused:
      event(Severity::Warning, EventKind::Refused, "%s", r.text);
      break;
    case RequestType::Play:
      if (recoveryRefuses(nullptr) || check(ModeEvent::Play).kind == Transition::Kind::Refuse)
        break;
      if (!r.program || r.first >= r.program->waypoints.size()) {
        event(Severity::Warning, EventKind::Refused, "program refused: no waypoint to play");
        break;
      }
      retire(player_.end());
      player_.play(r.program, r.first, r.singleStep);
      jog_.kind = ControlCommand::Kind::Hold;
      apply(ModeEvent::Play);
      beginWaypoint();
      break;
  }
  retire(std::move(r.program));
}

void Runtime::handleReset() {
  if (transition(mode_, ModeEvent::Reset).kind != Transition::Kind::Go) return;
  if (estopLatched_ &&
      (estopCycle_ == cycle_ || estopPresses_.load(std::memory_order_acquire) != estopSeen_)) {
    // An E-stop latched in this very cycle (or pressed since its start) is not cleared by a
    // reset that happens to be handled in the same cycle: the operator resets it later.
    event(Severity::Warning, EventKind::Refused,
          "reset refused: E-stop pressed in this cycle; reset again");
    return;
  }
  if (sampleRefused_[0]) {
    // The fault's cause is still there in this cycle's sample.
    event(Severity::Warning, EventKind::Refused, "reset refused: %s", sampleRefused_);
    return;
  }
  // The backend's reset runs with no lock of ours held; its error text is the only
  // allocation on this path, and this path is not a normal cycle.
  if (const Result<> reset = backend_.resetFault(); !reset) {
    event(Severity::Error, EventKind::Fault, "reset failed: %s", reset.error().c_str());
    return;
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
  apply(ModeEvent::Reset);
}

void Runtime::finishEnable(bool fresh, std::int64_t nowNs) {
  if (!enablePending_) return;
  if (transition(mode_, ModeEvent::Enable).kind != Transition::Kind::Go) {
    enablePending_ = false;
    return;
  }
  // The first command is the position measured in this cycle, by a backend that is Ready:
  // neither a stale sample nor one from a backend still enabling its drives.
  if (fresh && status_.state == BackendState::Ready) {
    enablePending_ = false;
    if (resync("enable")) {
      commandsActive_ = true;
      apply(ModeEvent::Enable);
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

}  // namespace vgt
