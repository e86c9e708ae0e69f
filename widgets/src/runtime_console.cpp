#include "vgt/widgets/runtime_console.hpp"

#include "vgt/hardware/sim_backend.hpp"
#include "vgt/runtime/clock.hpp"
#include "vgt/runtime/program.hpp"
#include "vgt/runtime/runtime.hpp"
#include "vgt/runtime/simple_rate_law.hpp"
#if __has_include("vgt/runtime/resolved_rate_law.hpp")
#include "vgt/runtime/resolved_rate_law.hpp"
#define VGT_HAVE_RESOLVED_RATE_LAW 1
#endif
#include "vgt/widgets/sim_console.hpp"

#include <algorithm>
#include <mutex>

namespace vgt::gui {

struct RuntimeConsole::Impl {
  std::shared_ptr<const Manipulator> m;
  Options o;
  std::unique_ptr<Clock> clock;
  VirtualClock* vclock = nullptr;
  std::unique_ptr<SimBackend> backend;
  std::unique_ptr<ControlLaw> law;
  std::unique_ptr<Runtime> runtime;

  // Console-side state, touched by the UI thread only (commands and snapshot() both run
  // there); the mutex only guards against a second UI-side caller.
  std::mutex mutex;
  JogFrame frame;
  std::vector<ConsoleEvent> events;
  std::uint64_t nextId = 1;
  std::vector<Event> polled;
  std::vector<Obstacle> obstacles;
  LimitMode limitMode = LimitMode::Stop;
  NullSpaceObjective nullSpace = NullSpaceObjective::None;
  double nullSpaceGain = 0.0;
  Twist lastUnit = Twist::Zero();
  int stepKey = -1;  // the incremental jog being held, to refresh rather than restart it
  std::string stopReason;
  double rangesAt = -1.0;
  JointVector phiMin, phiMax;
  std::uint64_t sequence = 0;
#ifdef VGT_HAVE_RESOLVED_RATE_LAW
  ResolvedRateLaw* resolved = nullptr;
  bool settingsDirty = false;
  // The controller is not thread-safe: settings are applied between cycles of a stepped
  // runtime (advance()). With the loop on its own thread they are refused with a reason.
  void applySettings() {
    if (!resolved || !settingsDirty) return;
    ControllerSettings cs = resolved->controller().settings();
    cs.limits.mode = limitMode == LimitMode::Stop ? vgt::LimitMode::Stop
                     : limitMode == LimitMode::Scale ? vgt::LimitMode::Scale : vgt::LimitMode::Sns;
    cs.nullspace.ones = nullSpace == NullSpaceObjective::Ones ? nullSpaceGain : 0.0;
    cs.nullspace.limits = nullSpace == NullSpaceObjective::Limits ? nullSpaceGain : 0.0;
    cs.nullspace.manipulability = nullSpace == NullSpaceObjective::Manipulability ? nullSpaceGain : 0.0;
    cs.nullspace.obstacles = nullSpace == NullSpaceObjective::Obstacles ? nullSpaceGain : 0.0;
    resolved->controller().setSettings(cs);
    settingsDirty = false;
  }
#endif

  CommandFrame commandFrame(const Pose& tool) const {
    CommandFrame f;
    switch (frame.kind) {
      case JogFrame::Kind::Base: f.kind = FrameKind::Base; break;
      case JogFrame::Kind::Tool: f.kind = FrameKind::Tool; break;
      case JogFrame::Kind::User: f.kind = FrameKind::User; f.userInBase = frame.userInBase; break;
    }
    (void)tool;
    return f;
  }
  void note(Severity s, std::string text, double t) {
    ConsoleEvent e;
    e.id = nextId++;
    e.time = t;
    e.severity = s;
    e.text = std::move(text);
    e.acknowledged = s != Severity::Fault;
    events.push_back(std::move(e));
    if (events.size() > 200) events.erase(events.begin());
  }
};

RuntimeConsole::RuntimeConsole(std::shared_ptr<const Manipulator> manipulator, Options options) : d_(std::make_unique<Impl>()) {
  d_->m = std::move(manipulator);
  d_->o = options;
  if (options.virtualTime) {
    auto vc = std::make_unique<VirtualClock>();
    d_->vclock = vc.get();
    d_->clock = std::move(vc);
  } else {
    d_->clock = std::make_unique<SteadyClock>();
  }
  d_->backend = std::make_unique<SimBackend>(*d_->m, *d_->clock);
#ifdef VGT_HAVE_RESOLVED_RATE_LAW
  auto law = std::make_unique<ResolvedRateLaw>(*d_->m);
  d_->resolved = law.get();
  d_->law = std::move(law);
#else
  d_->law = std::make_unique<SimpleRateLaw>(*d_->m);
#endif
  d_->runtime = std::make_unique<Runtime>(*d_->m, *d_->backend, *d_->law, *d_->clock);
  runtime_ = d_->runtime.get();
}

RuntimeConsole::~RuntimeConsole() {
  if (d_->runtime) d_->runtime->stop();
}

bool RuntimeConsole::connect(std::string* error) {
  if (!d_->runtime->connect(error)) return false;
  if (!d_->o.virtualTime) return d_->runtime->start(error);
  return true;
}

void RuntimeConsole::advance(double seconds) {
#ifdef VGT_HAVE_RESOLVED_RATE_LAW
  {
    std::lock_guard lock(d_->mutex);
    d_->applySettings();
  }
#endif
  const double period = d_->runtime->config().period;
  d_->runtime->step(static_cast<int>(std::lround(seconds / period)));
}

bool RuntimeConsole::snapshot(ConsoleState& s) {
  std::lock_guard lock(d_->mutex);
  const Manipulator& m = *d_->m;
  RuntimeSnapshot r;
  d_->runtime->snapshot(r);
  d_->polled.clear();
  d_->runtime->pollEvents(d_->polled);
  for (const Event& e : d_->polled) {
    const Severity sev = e.severity == vgt::Severity::Error ? Severity::Fault
                         : e.severity == vgt::Severity::Warning ? Severity::Warning : Severity::Info;
    d_->note(sev, std::string(e.message()), e.time);
    if (e.kind == EventKind::Deadman) d_->stopReason = "deadman released";
  }
  s.sequence = ++d_->sequence;
  s.time = r.time;
  s.manipulator = m.name();
  s.backend = d_->backend->name();
  s.backendState = r.connected ? "connected" : "connecting";
  s.backendMessage = std::string("runtime, law: ") + d_->runtime->lawName();
  switch (r.mode) {
    case Mode::Disabled: s.mode = ConsoleMode::Disabled; break;
    case Mode::Enabled: s.mode = ConsoleMode::Enabled; break;
    case Mode::Jogging: s.mode = ConsoleMode::Jogging; break;
    case Mode::MovingToTarget: s.mode = ConsoleMode::Moving; break;
    case Mode::PlayingProgram: s.mode = ConsoleMode::Playing; break;
    case Mode::Fault: s.mode = ConsoleMode::Fault; break;
  }
  s.estopLatched = r.estop;
  s.faultReason = r.mode == Mode::Fault ? std::string(r.faultText) : std::string();
  if (r.limitJoint >= 0) d_->stopReason = m.realNames()[static_cast<std::size_t>(r.limitJoint)] + (r.limitAtMax ? " max" : " min");
  s.stopReason = d_->stopReason;
  s.phi = r.phi;
  s.realCommanded = r.realCommanded;
  s.realMeasured = r.realMeasured;
  s.realMin = m.realMin();
  s.realMax = m.realMax();
  s.toolInBase = r.pose;
  s.frame = d_->frame;
  s.frameInBase = d_->frame.kind == JogFrame::Kind::Base ? Pose::Identity()
                  : d_->frame.kind == JogFrame::Kind::Tool ? r.pose : d_->frame.userInBase;
  s.sigmaMin = r.sigmaMin;
  s.conditionNumber = r.conditionNumber;
  if (r.phi.size() == m.virtualDof())
    s.paperDiscrepancy = (m.chain(VirtualModel::Paper).forward(r.phi).translation() - r.pose.translation()).norm();
  s.unfollowed = r.unfollowable;
  s.taskMask = m.task().mask;
  s.speedOverride = r.speedOverride;
  s.limitMode = d_->limitMode;
  s.nullSpace = d_->nullSpace;
  s.nullSpaceGain = d_->nullSpaceGain;
  s.programIndex = r.programIndex;
  const LoopStatistics st = d_->runtime->statistics();
  s.loop.nominalPeriod = st.nominalPeriod;
  s.loop.p50 = st.periodP50;
  s.loop.p99 = st.periodP99;
  s.loop.max = st.periodMax;
  s.loop.cycles = st.cycles;
  s.loop.overruns = st.overruns;
  // The allowed ranges cost a few hundred module IK calls: 10 Hz is enough for a readout.
  if (r.phi.size() == m.virtualDof() && (d_->rangesAt < 0 || r.time - d_->rangesAt >= 0.1 || r.time < d_->rangesAt)) {
    allowedVirtualRanges(m, r.phi, d_->phiMin, d_->phiMax);
    d_->rangesAt = r.time;
  }
  s.phiMin = d_->phiMin;
  s.phiMax = d_->phiMax;
  s.events = d_->events;
  s.obstacles = d_->obstacles;
  return true;
}

void RuntimeConsole::enable(bool on) { on ? d_->runtime->enable() : d_->runtime->disable(); }
void RuntimeConsole::estop() { d_->runtime->emergencyStop(); }

void RuntimeConsole::acknowledge(std::uint64_t id) {
  std::lock_guard lock(d_->mutex);
  for (auto& e : d_->events)
    if (id == 0 || e.id == id) e.acknowledged = true;
}

void RuntimeConsole::reset() {
  std::lock_guard lock(d_->mutex);
  for (const auto& e : d_->events)
    if (!e.acknowledged) {
      d_->note(Severity::Warning, "reset refused: acknowledge every fault first", d_->clock->now());
      return;
    }
  d_->runtime->resetFault();
}

void RuntimeConsole::setSpeedOverride(double f) { d_->runtime->setSpeedOverride(f); }

void RuntimeConsole::setJogFrame(const JogFrame& frame) {
  std::lock_guard lock(d_->mutex);
  d_->runtime->stopMotion();
  d_->frame = frame;
}

void RuntimeConsole::setLimitMode(LimitMode mode) {
  std::lock_guard lock(d_->mutex);
  d_->limitMode = mode;
  settingsChanged();
}

void RuntimeConsole::setNullSpace(NullSpaceObjective o, double gain) {
  std::lock_guard lock(d_->mutex);
  d_->nullSpace = o;
  d_->nullSpaceGain = gain;
  settingsChanged();
}

void RuntimeConsole::settingsChanged() {
#ifdef VGT_HAVE_RESOLVED_RATE_LAW
  d_->settingsDirty = true;
  if (!d_->o.virtualTime)
    d_->note(Severity::Warning, "limit mode and null space cannot be changed while the runtime's loop runs (the "
             "controller is not thread-safe); they apply at the next start", d_->clock->now());
#else
  d_->note(Severity::Info, "limit modes other than stop and null-space objectives need the resolved-rate law", d_->clock->now());
#endif
}

void RuntimeConsole::setObstacles(std::vector<Obstacle> obstacles) {
  std::lock_guard lock(d_->mutex);
  d_->obstacles = std::move(obstacles);
}

void RuntimeConsole::jogCartesian(const Twist& unit) {
  Twist rate;
  rate.head<3>() = unit.head<3>().cwiseMax(-1.0).cwiseMin(1.0) * d_->o.maxLinear;
  rate.tail<3>() = unit.tail<3>().cwiseMax(-1.0).cwiseMin(1.0) * d_->o.maxAngular;
  d_->stopReason.clear();
  d_->runtime->jogCartesian(rate, d_->commandFrame(Pose::Identity()));
}

void RuntimeConsole::jogVirtual(int joint, double unit) {
  if (joint < 0 || joint >= d_->m->virtualDof()) return;
  const double max = d_->m->virtualIsAngle(joint) ? d_->o.maxJointAngular : d_->o.maxJointLinear;
  d_->runtime->jogVirtual(joint, std::clamp(unit, -1.0, 1.0) * max);
}

void RuntimeConsole::jogReal(int joint, double unit) {
  if (joint < 0 || joint >= d_->m->realDof()) return;
  const double max = d_->m->realIsAngle(joint) ? d_->o.maxJointAngular : d_->o.maxJointLinear;
  d_->runtime->jogReal(joint, std::clamp(unit, -1.0, 1.0) * max);
}

// Incremental jogs are moves to a target computed once, on the first call of a hold; the
// following calls of the same hold only refresh the deadman.
void RuntimeConsole::stepCartesian(int c, double delta) {
  if (c < 0 || c > 5) return;
  const int key = 1000 + c;
  if (d_->stepKey == key) {
    d_->runtime->deadman();
    return;
  }
  d_->stepKey = key;
  const RuntimeSnapshot r = d_->runtime->snapshot();
  const Pose f = d_->frame.kind == JogFrame::Kind::Base ? Pose::Identity()
                 : d_->frame.kind == JogFrame::Kind::Tool ? r.pose : d_->frame.userInBase;
  MoveTarget t;
  t.kind = MoveTarget::Kind::Cartesian;
  t.frame.kind = FrameKind::Base;
  t.pose = r.pose;
  const Eigen::Vector3d axis = f.linear().col(c % 3);
  if (c < 3) t.pose.translation() += delta * axis;
  else t.pose.linear() = Eigen::AngleAxisd(delta, axis).toRotationMatrix() * r.pose.linear();
  d_->runtime->moveTo(t);
}

void RuntimeConsole::stepVirtual(int joint, double delta) {
  const int key = 2000 + joint;
  if (d_->stepKey == key) {
    d_->runtime->deadman();
    return;
  }
  d_->stepKey = key;
  MoveTarget t;
  t.kind = MoveTarget::Kind::Virtual;
  t.joints = d_->runtime->snapshot().phi;
  t.joints[joint] += delta;
  d_->runtime->moveTo(t);
}

void RuntimeConsole::stepReal(int joint, double delta) {
  const int key = 3000 + joint;
  if (d_->stepKey == key) {
    d_->runtime->deadman();
    return;
  }
  d_->stepKey = key;
  MoveTarget t;
  t.kind = MoveTarget::Kind::Real;
  t.joints = d_->runtime->snapshot().realCommanded;
  t.joints[joint] += delta;
  d_->runtime->moveTo(t);
}

void RuntimeConsole::moveTo(const MotionTarget& target) {
  MoveTarget t;
  t.kind = MoveTarget::Kind::Virtual;
  t.joints = target.phi;
  t.speed = std::clamp(target.speed, 0.01, 1.0);
  d_->stopReason.clear();
  d_->runtime->moveTo(t);
}

void RuntimeConsole::playProgram(const std::vector<ProgramStep>& steps, int from, bool single) {
  auto p = std::make_shared<vgt::Program>();
  p->manipulator = d_->m->name();
  int i = 0;
  for (const auto& st : steps) {
    vgt::Waypoint w;
    w.name = "P" + std::to_string(++i);
    w.virtualJoints = st.target.phi;
    w.target = MoveTarget::Kind::Virtual;
    w.speed = std::clamp(st.target.speed, 0.01, 1.0);
    w.dwell = st.dwell;
    p->waypoints.push_back(std::move(w));
  }
  d_->runtime->playProgram(std::move(p), static_cast<std::size_t>(std::max(0, from)), single);
}

void RuntimeConsole::refreshHold() { d_->runtime->deadman(); }

void RuntimeConsole::stopMotion() {
  d_->stepKey = -1;
  d_->runtime->stopMotion();
}

}  // namespace vgt::gui
