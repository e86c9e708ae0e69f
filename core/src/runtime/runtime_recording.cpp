// The runtime's side of the session recording (vgt/recording/session_recorder.hpp): what the
// loop hands the recorder (each cycle, each operator command it picks up) and how it reports a
// recording that falls behind or fails; and the callers' API to start, stop and annotate it.
#include "vgt/recording/session_recorder.hpp"
#include "vgt/runtime/runtime.hpp"

#include <cstdio>

namespace vgt {

// ---- the loop's side --------------------------------------------------------------------------

void Runtime::recordCycle(std::int64_t nowNs, std::int64_t workNs) {
  if (recordSlot_) {
    recordSlot_->period = lastCycleNs_ < 0 ? 0.0 : static_cast<double>(nowNs - lastCycleNs_) * 1e-9;
    recordSlot_->work = static_cast<double>(workNs) * 1e-9;
    recorder_->commitCycle();
    recordSlot_ = nullptr;
  }
  lastCycleNs_ = nowNs;
}

void Runtime::recordCommand(CommandRecord& c) {
  c.timeNs = clock_.nowNs();
  c.cycle = cycle_;
  recorder_->pushCommand(c);
}

void Runtime::recordRequest(const Request& r) {
  using K = CommandRecord::Kind;
  CommandRecord c;
  switch (r.type) {
    case RequestType::Enable:
      c.kind = K::Enable;
      break;
    case RequestType::Disable:
      c.kind = K::Disable;
      break;
    case RequestType::Reset:
      c.kind = K::Reset;
      break;
    case RequestType::Stop:
      c.kind = K::Stop;
      break;
    case RequestType::MoveTo:
      c.kind = K::MoveTo;
      c.target = r.target;
      break;
    case RequestType::Play:
      c.kind = K::PlayProgram;
      if (r.program) {
        std::snprintf(c.program, sizeof c.program, "%s", r.program->name.c_str());
        c.size = r.program->waypoints.size();
      }
      c.first = r.first;
      c.singleStep = r.singleStep;
      break;
    case RequestType::Recover:
      c.kind = K::Recover;
      c.joint = r.joint;
      break;
    case RequestType::Refused:  // an input refused on the caller's side: an event says so
      return;
  }
  recordCommand(c);
}

void Runtime::recordJog(const ControlCommand& jog) {
  // A held button repeats its jog at the console's rate: recorded is each new jog, not each
  // repetition. New: another kind, joint, frame or rate, or a jog after the last one ended.
  const bool same = jog_.kind != ControlCommand::Kind::Hold && jog.kind == recordedJog_.kind &&
                    jog.joint == recordedJog_.joint && jog.frame.kind == recordedJog_.frame.kind &&
                    jog.frame.pose.isApprox(recordedJog_.frame.pose, 0.0) &&
                    jog.twist == recordedJog_.twist && jog.jointRate == recordedJog_.jointRate;
  if (same) return;
  recordedJog_ = jog;
  CommandRecord c;
  c.kind = jog.kind == ControlCommand::Kind::CartesianJog ? CommandRecord::Kind::JogCartesian
           : jog.kind == ControlCommand::Kind::VirtualJog ? CommandRecord::Kind::JogVirtual
                                                          : CommandRecord::Kind::JogReal;
  c.jog = jog;
  recordCommand(c);
}

void Runtime::watchRecording(std::int64_t nowNs) {
  const std::uint32_t session = recorder_->session();
  if (session != recordingSeen_) {  // a new recording: nothing reported of it yet
    recordingSeen_ = session;
    dropsReported_ = 0;
    recordingFailureReported_ = false;
  }
  if (recordingFailureReported_) return;
  if (const char* why = recorder_->failure()) {
    event(Severity::Warning, EventKind::Recording, "recording stopped: %s", why);
    recordingFailureReported_ = true;
    return;
  }
  const std::uint64_t dropped = recorder_->dropped();
  if (dropped == dropsReported_) return;
  if (dropsReported_ == 0) {
    event(Severity::Warning, EventKind::Recording,
          "recording: %llu records dropped, writer behind (%s)",
          static_cast<unsigned long long>(dropped), recorder_->currentFile());
    firstDropNs_ = nowNs;
    dropsReported_ = dropped;
  } else if (nowNs - firstDropNs_ >= 1000000000) {
    // Still dropping a second after the warning: the file would have holes, so it ends here.
    event(Severity::Warning, EventKind::Recording,
          "recording stopped: the writer fell behind (%llu records dropped); %s ends here",
          static_cast<unsigned long long>(dropped), recorder_->currentFile());
    recorder_->abandon();
    dropsReported_ = dropped;
    recordingFailureReported_ = true;
  }
}

// ---- the callers' side ------------------------------------------------------------------------

Result<std::string> Runtime::startRecording(const RecordingOptions& options) {
  return recorder_->start(options);
}

Result<> Runtime::startRecording(const std::string& mcapPath) {
  RecordingOptions o;
  o.path = mcapPath;
  o.sizeCap = 0;
  const Result<std::string> r = recorder_->start(o);
  if (!r) return fail(r.error());
  return {};
}

Result<> Runtime::stopRecording() {
  return recorder_->stop();
}

bool Runtime::recording() const {
  return recorder_->recording();
}

std::vector<std::string> Runtime::recordingFiles() const {
  return recorder_->files();
}

void Runtime::noteOperator(const std::string& kind, const std::string& fields) {
  recorder_->noteOperator(clock_.nowNs(), kind, fields);
}

}  // namespace vgt
