#include "vgt/widgets/runtime_console.hpp"

#include "vgt/controller/obstacle_file.hpp"
#include "vgt/runtime/clock.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/widgets/console_state_from_snapshot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <numbers>
#include <thread>
#include <utility>

namespace vgt::gui {

namespace {

// For the operator's notes in the recording (Runtime::noteOperator): a string inside JSON
// quotes, and a number (JSON has no NaN or infinity).
std::string jsonText(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out;
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

}  // namespace

void allowedVirtualRanges(const Manipulator& m, const JointVector& phi, JointVector& phiMin,
                          JointVector& phiMax) {
  const int n = m.virtualDof();
  phiMin.resize(n);
  phiMax.resize(n);
  for (std::size_t e = 0; e < m.elements().size(); ++e) {
    const auto& el = *m.elements()[e];
    const ElementSlice& sl = m.slice(static_cast<int>(e));
    std::array<double, 16> q{}, r{};
    if (el.virtualCount() > 16 || el.realCount() > 16) continue;
    auto ok = [&](int k, double value) {
      for (int i = 0; i < el.virtualCount(); ++i)
        q[static_cast<std::size_t>(i)] = phi[sl.virtualOffset + i];
      q[static_cast<std::size_t>(k)] = value;
      if (el.inverseKinematics(q.data(), r.data(), nullptr) != KinematicsStatus::Ok) return false;
      for (int i = 0; i < el.realCount(); ++i) {
        const JointLimits l = el.realLimits(i);
        if (r[static_cast<std::size_t>(i)] < l.min - 1e-9 ||
            r[static_cast<std::size_t>(i)] > l.max + 1e-9)
          return false;
      }
      return true;
    };
    for (int k = 0; k < el.virtualCount(); ++k) {
      const double x0 = phi[sl.virtualOffset + k];
      const double span = el.virtualIsAngle(k) ? 2.0 * std::numbers::pi : 200.0;
      for (int dir = -1; dir <= 1; dir += 2) {
        // Walk out in growing steps to the first infeasible value, then bisect the boundary.
        double good = x0, bad = x0 + dir * span;
        if (ok(k, x0)) {
          double step = span / 512.0;
          double x = x0;
          bool found = false;
          while (std::abs(x - x0) < span) {
            x += dir * step;
            if (!ok(k, x)) {
              bad = x;
              found = true;
              break;
            }
            good = x;
            step *= 1.5;
          }
          if (found)
            for (int it = 0; it < 30; ++it) {
              const double mid = 0.5 * (good + bad);
              (ok(k, mid) ? good : bad) = mid;
            }
        }
        (dir < 0 ? phiMin : phiMax)[sl.virtualOffset + k] = good;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------

struct RuntimeConsole::Impl {
  std::shared_ptr<const Manipulator> m;
  Options o;
  // Declared in the order they depend on each other: the runtime goes first on destruction.
  std::unique_ptr<Clock> clock;
  VirtualClock* vclock = nullptr;
  std::unique_ptr<Backend> backend;
  std::unique_ptr<ResolvedRateLaw> law;
  std::unique_ptr<Runtime> runtime;
  std::thread connector;
  std::mutex connectMutex;
  std::string connectError;

  // Console-side state. Everything below is touched by the UI thread only.
  ControlFrame frame;
  std::string frameName = "base";
  std::vector<ConsoleEvent> events;
  std::uint64_t nextId = 1;
  std::vector<Event> polled;
  ObstacleSet cell;
  std::string cellSource;
  double clearance = kDefaultClearance;
  LimitMode limitMode = LimitMode::Stop;
  NullSpaceObjective nullSpace = NullSpaceObjective::None;
  double nullSpaceGain = 0.0;
  int stepKey = -1;  // the incremental jog being held, to refresh rather than restart it
  std::string stopReason;
  Mode lastMode = Mode::Disabled;  // as of the last snapshot
  double rangesAt = -1.0;
  JointVector phiMin, phiMax;
  std::uint64_t sequence = 0;

  ControllerSettings settings() const {
    ControllerSettings cs = o.controller;
    cs.limits.mode = limitMode;
    cs.nullspace.ones = nullSpace == NullSpaceObjective::Ones ? nullSpaceGain : 0.0;
    cs.nullspace.limits = nullSpace == NullSpaceObjective::Limits ? nullSpaceGain : 0.0;
    cs.nullspace.manipulability =
        nullSpace == NullSpaceObjective::Manipulability ? nullSpaceGain : 0.0;
    cs.nullspace.obstacles = nullSpace == NullSpaceObjective::Obstacles ? nullSpaceGain : 0.0;
    cs.obstacles = cell.obstacles;
    cs.clearance = clearance;
    return cs;
  }
  // The loop picks the settings up between two cycles; nothing here waits for it.
  // A refused request (more obstacles than the cap) keeps the settings the law runs with.
  Result<> settingsChanged() { return law->requestSettings(settings()); }

  // A jog call is both the press and each refresh of a held button: only a press (the
  // runtime is not jogging yet) starts a new motion with no reason to have stopped.
  void jogPressed() {
    if (lastMode != Mode::Jogging) stopReason.clear();
  }
  // An incremental joint jog: a move to the present Phi or L with one joint moved by
  // `delta`, planned on the first call of a hold; later calls of the same hold refresh it.
  void stepJoint(MoveTarget::Kind kind, int key, int joint, double delta) {
    if (stepKey == key) {
      runtime->deadman();
      return;
    }
    stepKey = key;
    const RuntimeSnapshot r = runtime->snapshot();
    MoveTarget t;
    t.kind = kind;
    t.joints = kind == MoveTarget::Kind::Virtual ? r.phi : r.realCommanded;
    t.joints[joint] += delta;
    stopReason.clear();
    runtime->moveTo(t);
  }
  // The one place where a unit jog rate becomes a rate in the core's units (the runtime then
  // applies the speed override).
  static double scaled(double unitRate, double maxRate) {
    return std::clamp(unitRate, -1.0, 1.0) * maxRate;
  }
  double jointMax(bool angle) const { return angle ? o.maxJointAngular : o.maxJointLinear; }
  void note(Severity s, EventKind k, std::string text, double t) {
    ConsoleEvent e;
    e.id = nextId++;
    e.time = t;
    e.severity = s;
    e.kind = k;
    e.text = std::move(text);
    e.acknowledged = s != Severity::Error;  // a fault stays until the operator has seen it
    events.push_back(std::move(e));
    if (events.size() > 200) events.erase(events.begin());
  }
  // Why the last motion ended, in the words the views show ("target reached", "L32 min"),
  // from the runtime's events: the snapshot says what the loop does, the events say why.
  void noteStop(const Event& e, const RuntimeSnapshot& r) {
    const std::string_view t = e.message();
    switch (e.kind) {
      case EventKind::Deadman:
        if (t.find("deadman released") != std::string_view::npos) stopReason = "deadman released";
        break;
      case EventKind::LimitReached:
        if (r.limitJoint >= 0)
          stopReason = m->realNames()[static_cast<std::size_t>(r.limitJoint)] +
                       (r.limitAtMax ? " max" : " min");
        else
          stopReason = std::string(t);
        break;
      case EventKind::Program:
        if (t == "target reached" || t == "step done" || t == "program finished" ||
            t.starts_with("move aborted"))
          stopReason = std::string(t);
        else if (t == "motion stopped by the operator" && stopReason.empty())
          stopReason = "released";  // a limit or a fault that stopped it first stays the reason
        break;
      case EventKind::Fault:
        if (e.severity == Severity::Error) stopReason = std::string(t);
        break;
      default:
        break;
    }
  }
};

Result<std::unique_ptr<RuntimeConsole>> RuntimeConsole::create(
    std::shared_ptr<const Manipulator> manipulator, Options options) {
  auto d = std::make_unique<Impl>();
  d->m = std::move(manipulator);
  d->o = std::move(options);
  if (d->o.virtualTime) {
    auto vc = std::make_unique<VirtualClock>();
    d->vclock = vc.get();
    d->clock = std::move(vc);
  } else {
    d->clock = std::make_unique<SteadyClock>();
  }
  BackendOptions bo = d->o.backendOptions;
  bo.period = d->o.runtime.period;
  if (bo.configDescription.empty()) bo.configDescription = d->m->name();
  Result<std::unique_ptr<Backend>> made = createBackend(d->o.backend, *d->m, *d->clock, bo);
  if (!made)
    return fail(made.error().empty() ? "backend \"" + d->o.backend + "\" cannot be created"
                                     : made.error());
  d->backend = std::move(made.value());
  d->law = std::make_unique<ResolvedRateLaw>(*d->m);
  // Before the loop exists the controller may be set directly.
  d->law->controller().setSettings(d->settings());
  d->runtime = std::make_unique<Runtime>(*d->m, *d->backend, *d->law, *d->clock, d->o.runtime);
  return std::unique_ptr<RuntimeConsole>(new RuntimeConsole(std::move(d)));
}

RuntimeConsole::RuntimeConsole(std::unique_ptr<Impl> impl) : d_(std::move(impl)) {}

RuntimeConsole::~RuntimeConsole() {
  if (d_->connector.joinable()) d_->connector.join();
  d_->runtime->stop();
}

Runtime& RuntimeConsole::runtime() {
  return *d_->runtime;
}
Backend& RuntimeConsole::backend() {
  return *d_->backend;
}
ResolvedRateLaw& RuntimeConsole::law() {
  return *d_->law;
}
const RuntimeConsole::Options& RuntimeConsole::options() const {
  return d_->o;
}

void RuntimeConsole::connect() {
  if (d_->connector.joinable()) return;
  auto attempt = [d = d_.get()] {
    Result<> ok = d->runtime->connect();
    if (ok && !d->o.virtualTime) ok = d->runtime->start();
    const std::string& err = ok.error();
    if (!ok) {
      std::lock_guard lock(d->connectMutex);
      d->connectError = err.empty() ? "the backend did not connect (no reason given)" : err;
    }
  };
  if (d_->o.virtualTime)
    attempt();
  else
    d_->connector = std::thread(attempt);
}

void RuntimeConsole::advance(double seconds) {
  if (!d_->o.virtualTime) return;
  d_->runtime->step(static_cast<int>(std::lround(seconds / d_->runtime->config().period)));
}

bool RuntimeConsole::snapshot(ConsoleState& s) {
  const Manipulator& m = *d_->m;
  // Events first, then the snapshot: the snapshot is then at least as new as every event.
  d_->polled.clear();
  d_->runtime->pollEvents(d_->polled);
  RuntimeSnapshot r;
  d_->runtime->snapshot(r);
  d_->lastMode = r.mode;
  for (const Event& e : d_->polled) {
    d_->note(e.severity, e.kind, std::string(e.message()), e.time);
    d_->noteStop(e, r);
  }
  {
    std::lock_guard lock(d_->connectMutex);
    s.connectError = d_->connectError;
  }
  fillFromSnapshot(m, r, d_->cell, d_->clearance, d_->frame, s);
  // A fault before the first feedback (timeout, the backend gave up): it will not connect.
  if (s.connectError.empty() && r.mode == Mode::Fault && !r.connected) s.connectError = r.faultText;
  s.sequence = ++d_->sequence;
  s.backend = d_->backend->name();
  s.backendState = !s.connectError.empty()                 ? "failed"
                   : r.backendState == BackendState::Fault ? "fault"
                   : r.connected                           ? "connected"
                                                           : "connecting";
  s.backendMessage = std::string("runtime, law: ") + d_->runtime->lawName();
  s.stopReason = d_->stopReason;
  s.frameName = d_->frameName;
  s.limitMode = d_->limitMode;
  s.nullSpace = d_->nullSpace;
  s.nullSpaceGain = d_->nullSpaceGain;
  s.loop = d_->runtime->statistics();
  s.deadmanTimeout = d_->runtime->config().deadmanTimeout;
  // The allowed ranges cost a few hundred module IK calls: 10 Hz is enough for a readout.
  if (r.phi.size() == m.virtualDof() &&
      (d_->rangesAt < 0 || r.time - d_->rangesAt >= 0.1 || r.time < d_->rangesAt)) {
    allowedVirtualRanges(m, r.phi, d_->phiMin, d_->phiMax);
    d_->rangesAt = r.time;
  }
  s.phiMin = d_->phiMin;
  s.phiMax = d_->phiMax;
  s.events = d_->events;
  s.cellSource = d_->cellSource;
  return true;
}

void RuntimeConsole::enable(bool on) {
  on ? d_->runtime->enable() : d_->runtime->disable();
}
void RuntimeConsole::estop() {
  d_->runtime->emergencyStop();
}

void RuntimeConsole::acknowledge(std::uint64_t id) {
  for (auto& e : d_->events)
    if (id == 0 || e.id == id) e.acknowledged = true;
  d_->runtime->noteOperator("acknowledge", id == 0 ? std::string(R"({"event": "all"})")
                                                   : R"({"event": )" + std::to_string(id) + "}");
}

void RuntimeConsole::reset() {
  for (const auto& e : d_->events)
    if (!e.acknowledged) {
      d_->note(Severity::Warning, EventKind::Refused,
               "reset refused: acknowledge every fault first", d_->clock->now());
      return;
    }
  d_->runtime->resetFault();
}

void RuntimeConsole::permitRecovery(int joint) {
  d_->runtime->permitRecovery(joint);
}

void RuntimeConsole::setSpeedOverride(double f) {
  d_->runtime->setSpeedOverride(f);
}

void RuntimeConsole::setJogFrame(const ControlFrame& frame, const std::string& name) {
  // A jog in the old frame must not go on in the new one.
  stopMotion();
  d_->frame = frame;
  d_->frameName = name;
  d_->runtime->noteOperator("jog_frame", R"({"frame": ")" + jsonText(name) + "\"}");
}

void RuntimeConsole::setLimitMode(LimitMode mode) {
  d_->limitMode = mode;
  (void)d_->settingsChanged();
  constexpr std::array<const char*, 3> kNames{"stop", "scale", "sns"};
  const auto i = static_cast<std::size_t>(mode);
  d_->runtime->noteOperator(
      "limit_mode", std::string(R"({"mode": ")") + (i < kNames.size() ? kNames[i] : "?") + "\"}");
}

void RuntimeConsole::setNullSpace(NullSpaceObjective o, double gain) {
  d_->nullSpace = o;
  d_->nullSpaceGain = gain;
  (void)d_->settingsChanged();
  d_->runtime->noteOperator("null_space", R"({"objective": ")" + jsonText(toString(o)) +
                                              R"(", "gain": )" + jsonNumber(gain) + "}");
}

void RuntimeConsole::setCell(ObstacleSet cell, const std::string& source) {
  cell.names.resize(cell.obstacles.size());
  for (std::size_t k = 0; k < cell.names.size(); ++k)
    if (cell.names[k].empty()) cell.names[k] = "obstacle " + std::to_string(k + 1);
  ObstacleSet previous = std::exchange(d_->cell, std::move(cell));
  if (Result<> r = d_->settingsChanged(); !r) {
    d_->cell = std::move(previous);
    d_->note(Severity::Warning, EventKind::Refused, "cell refused: " + r.error(), d_->clock->now());
    return;
  }
  d_->cellSource = source;
  // The runtime's final check keeps the clearance even if the law did not.
  d_->runtime->setCell(d_->cell, d_->clearance);
  // The whole cell, so that a replay draws and measures against the cell set at this time.
  d_->runtime->noteOperator("set_cell", R"({"source": ")" + jsonText(source) +
                                            R"(", "obstacles": )" +
                                            std::to_string(d_->cell.obstacles.size()) +
                                            R"(, "cell": )" + writeObstacleSet(d_->cell) + "}");
}

void RuntimeConsole::setClearance(double inches) {
  if (!(inches >= 0.0) || !std::isfinite(inches)) {
    d_->note(Severity::Warning, EventKind::Refused,
             "clearance refused: it must be a finite distance of 0 in or more", d_->clock->now());
    return;
  }
  d_->clearance = inches;
  (void)d_->settingsChanged();
  d_->runtime->setCell(d_->cell, d_->clearance);
  d_->runtime->noteOperator("clearance", R"({"clearance": )" + jsonNumber(inches) + "}");
}

void RuntimeConsole::jogCartesian(const Twist& unit) {
  Twist rate;
  for (int c = 0; c < 6; ++c)
    rate[c] = Impl::scaled(unit[c], c < 3 ? d_->o.maxLinear : d_->o.maxAngular);
  d_->jogPressed();
  d_->runtime->jogCartesian(rate, d_->frame);
}

void RuntimeConsole::jogVirtual(int joint, double unit) {
  if (joint < 0 || joint >= d_->m->virtualDof()) return;
  d_->jogPressed();
  d_->runtime->jogVirtual(joint, Impl::scaled(unit, d_->jointMax(d_->m->virtualIsAngle(joint))));
}

void RuntimeConsole::jogReal(int joint, double unit) {
  if (joint < 0 || joint >= d_->m->realDof()) return;
  d_->jogPressed();
  d_->runtime->jogReal(joint, Impl::scaled(unit, d_->jointMax(d_->m->realIsAngle(joint))));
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
  const Pose f = frameInBase(d_->frame, r.pose);
  MoveTarget t;
  t.kind = MoveTarget::Kind::Cartesian;
  t.frame.kind = ControlFrame::Kind::Base;
  t.pose = r.pose;
  const Eigen::Vector3d axis = f.linear().col(c % 3);
  if (c < 3)
    t.pose.translation() += delta * axis;
  else
    t.pose.linear() = Eigen::AngleAxisd(delta, axis).toRotationMatrix() * r.pose.linear();
  d_->stopReason.clear();
  d_->runtime->moveTo(t);
}

void RuntimeConsole::stepVirtual(int joint, double delta) {
  if (joint < 0 || joint >= d_->m->virtualDof()) return;
  d_->stepJoint(MoveTarget::Kind::Virtual, 2000 + joint, joint, delta);
}

void RuntimeConsole::stepReal(int joint, double delta) {
  if (joint < 0 || joint >= d_->m->realDof()) return;
  d_->stepJoint(MoveTarget::Kind::Real, 3000 + joint, joint, delta);
}

void RuntimeConsole::moveTo(const MoveTarget& target) {
  MoveTarget t = target;
  t.speed = std::clamp(target.speed, 0.01, 1.0);
  d_->stopReason.clear();
  d_->runtime->moveTo(t);
}

void RuntimeConsole::playProgram(std::shared_ptr<const Program> program, int from, bool single) {
  if (!program || program->waypoints.empty()) return;
  d_->stopReason.clear();
  d_->runtime->playProgram(std::move(program), static_cast<std::size_t>(std::max(0, from)), single);
}

void RuntimeConsole::refreshHold() {
  d_->runtime->deadman();
}

void RuntimeConsole::stopMotion() {
  d_->stepKey = -1;
  d_->runtime->stopMotion();
}

void RuntimeConsole::noteWarning(const std::string& text) {
  d_->note(Severity::Warning, EventKind::Refused, text, d_->clock->now());
}

void RuntimeConsole::noteInfo(const std::string& text) {
  d_->note(Severity::Info, EventKind::Recording, text, d_->clock->now());
}

void RuntimeConsole::holdLost(const std::string& why) {
  stopMotion();
  d_->note(Severity::Warning, EventKind::Deadman, why, d_->clock->now());
  d_->stopReason = why;  // the runtime's "stopped by the operator" then leaves it standing
}

}  // namespace vgt::gui
