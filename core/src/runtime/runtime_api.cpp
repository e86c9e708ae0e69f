// The runtime's side that callers run on their own threads: connecting and starting, the
// commands (checked by the SafetySupervisor, then posted into the mailbox) and the outputs
// (snapshot, events, statistics). The loop is runtime.cpp.
#include "enum_names.hpp"
#include "vgt/recording/session_recorder.hpp"
#include "vgt/runtime/runtime.hpp"

#include <algorithm>
#include <cstdio>

namespace vgt {

constexpr std::array<std::string_view, 3> kSeverityNames{"info", "warning", "error"};
static_assert(kSeverityNames.size() == detail::countUpTo(Severity::Error));

std::string_view toString(Severity s) {
  return detail::nameOf(s, kSeverityNames);
}

constexpr std::array<std::string_view, 9> kEventKindNames{"mode",       "limit",   "singularity",
                                                          "fault",      "deadman", "program",
                                                          "connection", "refused", "recording"};
static_assert(kEventKindNames.size() == detail::countUpTo(EventKind::Recording));

std::string_view toString(EventKind k) {
  return detail::nameOf(k, kEventKindNames);
}

Result<> Runtime::connect() {
  if (Result<> r = backend_.connect(); !r) return r;
  connecting_ = true;
  connected_ = false;
  connectNs_ = clock_.nowNs();
  return {};
}

Result<> Runtime::start() {
  if (virtualClock_) return fail("a runtime on a virtual clock is stepped, not started");
  if (thread_.joinable()) return {};
  stopThread_.store(false);
  thread_ = std::thread([this] { threadMain(); });
  return {};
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

// ---- commands ---------------------------------------------------------------------------------

namespace {

ControlCommand jointJog(ControlCommand::Kind kind, int joint, double rate) {
  ControlCommand c;
  c.kind = kind;
  c.joint = joint;
  c.jointRate = rate;
  return c;
}

}  // namespace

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

void Runtime::setCell(const ObstacleSet& cell, double clearance) {
  std::unique_ptr<ClearanceGuard> guard;
  if (!cell.obstacles.empty())
    guard = std::make_unique<ClearanceGuard>(manipulator_, cell, clearance);
  {
    std::lock_guard lock(inMutex_);
    std::swap(cellMailbox_, guard);
    cellPending_ = true;
  }
  // `guard` now holds the previous mailbox (a guard the loop swapped out, or one never
  // taken): freed here, on the caller's thread.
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
  postJog(jointJog(ControlCommand::Kind::VirtualJog, joint, rate));
}
void Runtime::jogReal(int joint, double rate) {
  postJog(jointJog(ControlCommand::Kind::RealJog, joint, rate));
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
  speedOverride_.store(std::clamp(f, kMinSpeedOverride, kMaxSpeedOverride),
                       std::memory_order_relaxed);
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
  LoopStatistics s = loop_.read();
  s.droppedEvents = events_.dropped();
  s.droppedRecords = recorder_->dropped();
  return s;
}

}  // namespace vgt
