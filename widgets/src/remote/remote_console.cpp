#include "vgt/widgets/remote/remote_console.hpp"

#include "vgt/config.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/runtime/program.hpp"

#include "vgt_console.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <random>
#include <thread>

namespace vgt::remote {
namespace {

double steadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string hostName() {
  std::array<char, 256> h{};
  if (gethostname(h.data(), h.size() - 1) != 0) return "localhost";
  return h.data();
}

std::string defaultConsoleId() {
  std::random_device rd;
  return hostName() + "/" + std::to_string(getpid()) + "/" + std::to_string(rd() % 100000);
}

std::string defaultOperator() {
  const char* user = std::getenv("USER");
  return std::string(user && *user ? user : "operator") + "@" + hostName();
}

}  // namespace

struct RemoteConsole::Impl {
  RemoteOptions options;
  dds::Participant participant;
  ConsoleEndpoints streams;
  std::shared_ptr<const Manipulator> manipulator;
  CommandMessage message;
  gui::ConsoleState latest;
  AuthorityView authority;
  std::uint64_t cellRevision = 0;
  double lastState = -1.0;  // steady time of the last state; <0: none yet
  double lastSent = -1e300;
  double connectedAt = 0.0;
  bool haveState = false;

  Impl(RemoteOptions o, dds::Participant p)
      : options(std::move(o)),
        participant(std::move(p)),
        message(options.console, options.operatorName) {}

  vgt_console_Command& next(int kind) { return message.next(kind); }
  // The command being built; a failed write (no runtime matched yet) is what the link state
  // shows, not an error of the command.
  void write() {
    lastSent = steadyNow();
    (void)dds_write(streams.commands.get(), &message.current());
  }
  void simple(int kind) {
    next(kind);
    write();
  }
  void indexed(int kind, int index, double value) {
    vgt_console_Command& c = next(kind);
    c.index = index;
    c.values[0] = value;
    write();
  }
  void takeEvents();
  bool takeState();
};

Result<std::unique_ptr<RemoteConsole>> RemoteConsole::connect(const RemoteOptions& given) {
  RemoteOptions o = given;
  if (o.runtime.empty()) return fail("no runtime name given");
  if (o.console.empty()) o.console = defaultConsoleId();
  if (o.operatorName.empty()) o.operatorName = defaultOperator();
  Result<dds::Participant> p = dds::Participant::create(o.domain, o.configXml);
  if (!p) return fail(p.error());
  auto d = std::make_unique<Impl>(o, std::move(*p));
  const dds_entity_t pp = d->participant.handle();
  // The deadman is the runtime's; a console that knows none yet asks for the default's
  // deadline, which the runtime's reader then checks against its own.
  if (Result<> made =
          makeEndpoints(pp, o.runtime, kDefaultDeadmanTimeout, Side::Console, d->streams);
      !made)
    return fail(made.error());
  // The description arrives as a late joiner's history (transient-local).
  const double until = steadyNow() + o.connectTimeout;
  std::string json, backend;
  while (steadyNow() < until && json.empty()) {
    void* sample = nullptr;
    dds_sample_info_t info{};
    const dds_return_t n = dds_take(d->streams.description.get(), &sample, &info, 1, 1);
    if (n > 0) {
      if (info.valid_data) {
        const auto* desc = static_cast<const vgt_console_Description*>(sample);
        json = desc->json ? desc->json : "";
        backend = desc->backend ? desc->backend : "";
      }
      dds_return_loan(d->streams.description.get(), &sample, n);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  if (json.empty())
    return fail("no vgt-runtime named \"" + o.runtime + "\" answered on DDS domain " +
                std::to_string(o.domain == DDS_DOMAIN_DEFAULT ? 0 : o.domain) + " within " +
                std::to_string(static_cast<int>(o.connectTimeout)) +
                " s (is it running, on this domain, reachable from this network?)");
  try {
    d->manipulator = parseManipulator(json, "the description of runtime " + o.runtime);
  } catch (const ConfigError& e) {
    return fail("the runtime's description does not load: " + e.path() + ": " + e.reason());
  } catch (const std::exception& e) {
    return fail(std::string("the runtime's description does not load: ") + e.what());
  }
  d->latest.manipulator = d->manipulator->name();
  d->latest.backend = "remote " + o.runtime + (backend.empty() ? "" : " (" + backend + ")");
  d->latest.backendState = "connecting";
  d->connectedAt = steadyNow();
  return std::unique_ptr<RemoteConsole>(new RemoteConsole(std::move(d)));
}

RemoteConsole::RemoteConsole(std::unique_ptr<Impl> impl) : d_(std::move(impl)) {}
RemoteConsole::~RemoteConsole() {
  // A console that closes gives control up at once rather than after the deadman.
  if (d_->authority.holder == d_->options.console) releaseControl();
}

std::shared_ptr<const Manipulator> RemoteConsole::manipulator() const {
  return d_->manipulator;
}
const std::string& RemoteConsole::consoleId() const {
  return d_->options.console;
}
const std::string& RemoteConsole::runtimeName() const {
  return d_->options.runtime;
}
AuthorityView RemoteConsole::authority() const {
  return d_->authority;
}
bool RemoteConsole::holdsControl() const {
  return d_->authority.holder == d_->options.console && !linkLost();
}
bool RemoteConsole::linkLost() const {
  const double now = steadyNow();
  return d_->lastState < 0.0 ? now - d_->connectedAt > kLinkTimeout
                             : now - d_->lastState > kLinkTimeout;
}

void RemoteConsole::Impl::takeEvents() {
  std::array<void*, 32> samples{};
  std::array<dds_sample_info_t, 32> infos{};
  for (;;) {
    samples.fill(nullptr);
    const dds_return_t n = dds_take(streams.events.get(), samples.data(), infos.data(),
                                    samples.size(), static_cast<std::uint32_t>(samples.size()));
    if (n <= 0) return;
    for (dds_return_t i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!infos[k].valid_data) continue;
      gui::ConsoleEvent e = readEvent(*static_cast<const vgt_console_Event*>(samples[k]));
      std::vector<gui::ConsoleEvent>& list = latest.events;
      // In id order, each once: a late joiner's history and the live stream may overlap.
      const auto at =
          std::lower_bound(list.begin(), list.end(), e.id,
                           [](const gui::ConsoleEvent& a, std::uint64_t id) { return a.id < id; });
      if (at != list.end() && at->id == e.id) continue;
      list.insert(at, std::move(e));
      if (list.size() > static_cast<std::size_t>(kEventHistory)) list.erase(list.begin());
    }
    dds_return_loan(streams.events.get(), samples.data(), n);
  }
}

bool RemoteConsole::Impl::takeState() {
  void* sample = nullptr;
  dds_sample_info_t info{};
  bool got = false;
  // Keep last 1: at most one waits; the loop also drains what arrived since the take began.
  for (;;) {
    sample = nullptr;
    const dds_return_t n = dds_take(streams.state.get(), &sample, &info, 1, 1);
    if (n <= 0) break;
    if (info.valid_data) {
      Result<> r = readState(*static_cast<const vgt_console_State*>(sample), *manipulator, latest,
                             authority, cellRevision);
      if (r) {
        got = true;
      } else {
        latest.backendMessage = "a state from the runtime was refused: " + r.error();
      }
    }
    dds_return_loan(streams.state.get(), &sample, n);
  }
  return got;
}

bool RemoteConsole::snapshot(gui::ConsoleState& out) {
  Impl& d = *d_;
  const double now = steadyNow();
  if (now - d.lastSent >= kHeartbeatPeriod) d.simple(vgt_console_HEARTBEAT);
  d.takeEvents();
  if (d.takeState()) {
    d.lastState = now;
    d.haveState = true;
  }
  out = d.latest;
  out.shared = true;
  out.backend = d.options.runtime + " (" + d.latest.backend + ")";
  out.inControl = d.authority.holder == d.options.console;
  out.controlHolder = d.authority.holderName;
  out.externalInput = d.authority.externalInput;
  if (linkLost()) {
    out.connected = false;
    out.inControl = false;
    out.backendState = "link lost";
    out.backendMessage =
        d.haveState ? "no state from runtime " + d.options.runtime + " for " +
                          std::to_string(static_cast<int>((now - d.lastState) * 1000)) + " ms"
                    : "no state from runtime " + d.options.runtime + " yet";
  }
  return true;
}

void RemoteConsole::takeControl() {
  d_->simple(vgt_console_TAKE_CONTROL);
}
void RemoteConsole::releaseControl() {
  d_->simple(vgt_console_RELEASE_CONTROL);
}
void RemoteConsole::setExternalInput(bool on) {
  vgt_console_Command& c = d_->next(vgt_console_SET_EXTERNAL_INPUT);
  c.flag = on;
  d_->write();
}
void RemoteConsole::enable(bool on) {
  vgt_console_Command& c = d_->next(vgt_console_ENABLE);
  c.flag = on;
  d_->write();
}
void RemoteConsole::estop() {
  d_->simple(vgt_console_ESTOP);
}
void RemoteConsole::acknowledge(std::uint64_t eventId) {
  vgt_console_Command& c = d_->next(vgt_console_ACKNOWLEDGE);
  c.event_id = eventId;
  d_->write();
}
void RemoteConsole::reset() {
  d_->simple(vgt_console_RESET);
}
void RemoteConsole::permitRecovery(int realJoint) {
  d_->indexed(vgt_console_PERMIT_RECOVERY, realJoint, 0.0);
}
void RemoteConsole::setSpeedOverride(double fraction) {
  d_->indexed(vgt_console_SET_SPEED_OVERRIDE, -1, fraction);
}
void RemoteConsole::setJogFrame(const ControlFrame& frame, const std::string& name) {
  d_->next(vgt_console_SET_JOG_FRAME);
  d_->message.setFrame(frame);
  d_->message.setText(name);
  d_->write();
}
void RemoteConsole::setLimitMode(LimitMode mode) {
  d_->indexed(vgt_console_SET_LIMIT_MODE, static_cast<int>(mode), 0.0);
}
void RemoteConsole::setNullSpace(gui::NullSpaceObjective objective, double gain) {
  d_->indexed(vgt_console_SET_NULL_SPACE, static_cast<int>(objective), gain);
}
void RemoteConsole::setCell(ObstacleSet cell, const std::string& source) {
  d_->next(vgt_console_SET_CELL);
  d_->message.setText(cell.obstacles.empty() ? std::string() : writeObstacleSet(cell));
  d_->message.setText2(source);
  d_->write();
}
void RemoteConsole::setClearance(double inches) {
  d_->indexed(vgt_console_SET_CLEARANCE, -1, inches);
}
void RemoteConsole::jogCartesian(const Twist& unitRate) {
  vgt_console_Command& c = d_->next(vgt_console_JOG_CARTESIAN);
  for (int i = 0; i < 6; ++i) c.values[i] = unitRate[i];
  d_->write();
}
void RemoteConsole::jogVirtual(int joint, double unitRate) {
  d_->indexed(vgt_console_JOG_VIRTUAL, joint, unitRate);
}
void RemoteConsole::jogReal(int joint, double unitRate) {
  d_->indexed(vgt_console_JOG_REAL, joint, unitRate);
}
void RemoteConsole::stepCartesian(int component, double delta) {
  d_->indexed(vgt_console_STEP_CARTESIAN, component, delta);
}
void RemoteConsole::stepVirtual(int joint, double delta) {
  d_->indexed(vgt_console_STEP_VIRTUAL, joint, delta);
}
void RemoteConsole::stepReal(int joint, double delta) {
  d_->indexed(vgt_console_STEP_REAL, joint, delta);
}
void RemoteConsole::moveTo(const MoveTarget& target) {
  d_->next(vgt_console_MOVE_TO);
  d_->message.setTarget(target);
  d_->write();
}
void RemoteConsole::playProgram(std::shared_ptr<const Program> program, int fromIndex,
                                bool singleStep) {
  if (!program) return;
  vgt_console_Command& c = d_->next(vgt_console_PLAY_PROGRAM);
  c.index = fromIndex;
  c.flag = singleStep;
  d_->message.setText(serializeProgram(*program, *d_->manipulator));
  d_->write();
}
void RemoteConsole::refreshHold() {
  d_->simple(vgt_console_REFRESH_HOLD);
}
void RemoteConsole::stopMotion() {
  d_->simple(vgt_console_STOP_MOTION);
}
void RemoteConsole::holdLost(const std::string& why) {
  d_->next(vgt_console_HOLD_LOST);
  d_->message.setText(why);
  d_->write();
}
void RemoteConsole::noteWarning(const std::string& text) {
  d_->next(vgt_console_NOTE_WARNING);
  d_->message.setText(text);
  d_->write();
}

}  // namespace vgt::remote
