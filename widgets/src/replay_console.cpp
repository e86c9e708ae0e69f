#include "vgt/widgets/replay_console.hpp"

#include "vgt/widgets/console_state_from_snapshot.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include <algorithm>
#include <utility>

namespace vgt::gui {

namespace {
// The event log shows at most this many of the recorded events before the position, the
// latest ones (as the live console keeps its latest).
constexpr std::size_t kShownEvents = 1000;
}  // namespace

ReplayConsole::ReplayConsole(std::unique_ptr<ReplaySource> source,
                             std::shared_ptr<const Manipulator> m, ObstacleSet cell,
                             double clearance)
    : source_(std::move(source)),
      m_(std::move(m)),
      cell_(std::move(cell)),
      clock_(source_->startTime(), source_->endTime(), source_->period()) {
  ReplaySettings initial;
  initial.clearance = clearance;
  settings_ = ReplaySettingsTrack(source_->commands(), initial);
  cell_.names.resize(cell_.obstacles.size());
  for (std::size_t k = 0; k < cell_.names.size(); ++k)
    if (cell_.names[k].empty()) cell_.names[k] = "obstacle " + std::to_string(k + 1);
}

ReplayConsole::~ReplayConsole() = default;

bool ReplayConsole::snapshot(ConsoleState& out) {
  if (!built_ || clock_.position() != shownAt_) rebuild(state_);
  out = state_;
  out.inControl = false;  // a recording commands nothing: the views say so by being read-only
  return true;
}

bool ReplayConsole::stateAt(double time, ConsoleState& s) const {
  if (!(time >= clock_.start() && time <= clock_.end())) return false;  // nothing recorded then
  const Result<RuntimeSnapshot> r = source_->stateAt(time);
  if (!r) return false;
  fillRecorded(r.value(), settings_.at(time), s);
  return true;
}

void ReplayConsole::fillRecorded(const RuntimeSnapshot& rs, const ReplaySettings& set,
                                 ConsoleState& s) const {
  fillFromSnapshot(*m_, rs, set.cell ? *set.cell : cell_, set.clearance, set.frame, s);
  s.cellSource = set.cell ? set.cellSource : std::string();
  if (rs.phi.size() == m_->virtualDof()) allowedVirtualRanges(*m_, rs.phi, s.phiMin, s.phiMax);
}

void ReplayConsole::rebuild(ConsoleState& s) {
  const double at = clock_.position();
  shownAt_ = at;
  built_ = true;
  const ReplaySettings& set = settings_.at(at);
  Result<RuntimeSnapshot> r = source_->stateAt(at);
  if (r) {
    readError_.clear();
    const RuntimeSnapshot& rs = r.value();
    cycle_ = rs.cycle;
    fillRecorded(rs, set, s);
  } else {
    // The last state read stays on show; the status bar says why it does not follow.
    readError_ = r.error();
  }
  s.sequence = ++sequence_;
  s.backend = source_->backend();
  s.backendState = readError_.empty() ? "replay" : "replay: unreadable";
  s.backendMessage = readError_.empty() ? "replay of " + source_->name() : readError_;
  s.connectError.clear();
  s.frameName = set.frameName;
  s.limitMode = set.limitMode;
  s.nullSpace = set.nullSpace;
  s.nullSpaceGain = set.nullSpaceGain;
  s.stopReason.clear();
  s.loop = source_->loopAt(at);

  const std::vector<Event>& all = source_->events();
  const auto upTo = std::upper_bound(all.begin(), all.end(), at,
                                     [](double t, const Event& e) { return t < e.time; });
  const auto first = upTo - all.begin() > static_cast<std::ptrdiff_t>(kShownEvents)
                         ? upTo - static_cast<std::ptrdiff_t>(kShownEvents)
                         : all.begin();
  s.events.clear();
  if (source_->truncated()) {
    ConsoleEvent e;
    e.id = all.size() + 2;
    e.time = clock_.start();
    e.severity = Severity::Warning;
    e.kind = EventKind::Recording;
    e.text = kReplayTruncated;
    e.acknowledged = true;
    s.events.push_back(std::move(e));
  }
  for (auto it = first; it != upTo; ++it) {
    ConsoleEvent e;
    // Ids by position in the recording: the same event keeps its id wherever one scrubs to.
    e.id = static_cast<std::uint64_t>(it - all.begin()) + 1;
    e.time = it->time;
    e.severity = it->severity;
    e.kind = it->kind;
    e.text = std::string(it->message());
    e.acknowledged = true;  // nothing to acknowledge in a recording
    s.events.push_back(std::move(e));
  }
  if (refused_) {
    ConsoleEvent e;
    e.id = all.size() + 1;
    e.time = refusedAt_;
    e.severity = Severity::Warning;
    e.kind = EventKind::Refused;
    e.text = kReplayRefusal;
    e.acknowledged = true;
    s.events.push_back(std::move(e));
  }
}

void ReplayConsole::refuse() {
  if (refused_) return;
  refused_ = true;
  refusedAt_ = clock_.position();
  built_ = false;  // the next snapshot shows the note
}

void ReplayConsole::forgetRefusals() {
  if (!std::exchange(refused_, false)) return;
  built_ = false;
}

void ReplayConsole::enable(bool) {
  refuse();
}
void ReplayConsole::estop() {
  refuse();
}
void ReplayConsole::acknowledge(std::uint64_t) {
  refuse();
}
void ReplayConsole::reset() {
  refuse();
}
void ReplayConsole::permitRecovery(int) {
  refuse();
}
void ReplayConsole::setSpeedOverride(double) {
  refuse();
}
void ReplayConsole::setJogFrame(const ControlFrame&, const std::string&) {
  refuse();
}
void ReplayConsole::setLimitMode(LimitMode) {
  refuse();
}
void ReplayConsole::setNullSpace(NullSpaceObjective, double) {
  refuse();
}
void ReplayConsole::setCell(ObstacleSet, const std::string&) {
  refuse();
}
void ReplayConsole::setClearance(double) {
  refuse();
}
void ReplayConsole::jogCartesian(const Twist&) {
  refuse();
}
void ReplayConsole::jogVirtual(int, double) {
  refuse();
}
void ReplayConsole::jogReal(int, double) {
  refuse();
}
void ReplayConsole::stepCartesian(int, double) {
  refuse();
}
void ReplayConsole::stepVirtual(int, double) {
  refuse();
}
void ReplayConsole::stepReal(int, double) {
  refuse();
}
void ReplayConsole::moveTo(const MoveTarget&) {
  refuse();
}
void ReplayConsole::playProgram(std::shared_ptr<const Program>, int, bool) {
  refuse();
}
void ReplayConsole::refreshHold() {
  refuse();
}
// Releasing a control, or a window that closes, asks for nothing: there is no motion to stop.
void ReplayConsole::stopMotion() {}
void ReplayConsole::holdLost(const std::string&) {}
void ReplayConsole::noteWarning(const std::string&) {
  refuse();
}

}  // namespace vgt::gui
