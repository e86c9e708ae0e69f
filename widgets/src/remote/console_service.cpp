#include "vgt/widgets/remote/console_service.hpp"

#include "units.hpp"
#include "vgt/dds/ros_topics.hpp"

#include "geometry_msgs.h"
#include "vgt_console.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>

namespace vgt::remote {
namespace {

double steadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool motionRunning(Mode m) {
  return m == Mode::Jogging || m == Mode::MovingToTarget || m == Mode::PlayingProgram;
}

}  // namespace

struct ConsoleService::Impl {
  gui::RuntimeConsole& console;
  const Manipulator& manipulator;
  ServiceOptions options;
  ConsoleEndpoints streams;
  dds::Entity waitset, readCondition;
  dds::Entity twistTopic, twists, twistCondition;
  std::unique_ptr<dds::RosTopicPublisher> ros;
  ControlAuthority authority;
  StateMessage stateMessage;
  gui::ConsoleState snapshot;
  RuntimeSnapshot runtimeSnapshot;
  std::uint64_t lastEventId = 0;
  double nextState = 0.0;
  ServiceStatistics stats;
  // When each console's refusal was last logged: a held jog button repeats its command at the
  // refresh rate, and one line a second says as much as fifty.
  std::map<std::string, double> refusalLogged;

  Impl(gui::RuntimeConsole& c, ServiceOptions o)
      : console(c), manipulator(c.runtime().manipulator()), options(std::move(o)) {}

  void handle(const vgt_console_Command& c, double now);
  void refuse(const std::string& console, const std::string& who, const std::string& why,
              double now);
  void publish(double now);
  void handleTwist(const geometry_msgs_msg_dds__TwistStamped_& t, double now);
};

Result<std::unique_ptr<ConsoleService>> ConsoleService::create(const dds::Participant& participant,
                                                               gui::RuntimeConsole& console,
                                                               ServiceOptions options) {
  auto d = std::make_unique<Impl>(console, std::move(options));
  const dds_entity_t p = participant.handle();
  const double deadman = console.options().runtime.deadmanTimeout;
  const std::string& name = d->options.name;
  if (Result<> made = makeEndpoints(p, name, deadman, Side::Runtime, d->streams); !made)
    return fail(made.error());
  // ROS 2 publishers are reliable or best effort; a best-effort reader matches both.
  const std::string twistName = "rt/" + dds::rosName(name) + "/" + kExternalTwistTopic;
  d->twistTopic = dds::Entity(dds_create_topic(p, &geometry_msgs_msg_dds__TwistStamped__desc,
                                               twistName.c_str(), nullptr, nullptr));
  if (!d->twistTopic)
    return fail("DDS topic " + twistName + ": " + dds::errorText(d->twistTopic.get()));
  {
    dds_qos_t* q = makeQos(Stream::State, deadman);
    d->twists = dds::Entity(dds_create_reader(p, d->twistTopic.get(), q, nullptr));
    dds_delete_qos(q);
  }
  if (!d->twists) return fail("DDS reader " + twistName + ": " + dds::errorText(d->twists.get()));
  d->waitset = dds::Entity(dds_create_waitset(p));
  d->readCondition =
      dds::Entity(dds_create_readcondition(d->streams.commands.get(), DDS_ANY_STATE));
  d->twistCondition = dds::Entity(dds_create_readcondition(d->twists.get(), DDS_ANY_STATE));
  if (!d->waitset || !d->readCondition || !d->twistCondition ||
      dds_waitset_attach(d->waitset.get(), d->readCondition.get(), 0) < 0 ||
      dds_waitset_attach(d->waitset.get(), d->twistCondition.get(), 1) < 0)
    return fail("DDS waitset on " + topicName(name, kCommandsTopic));
  if (d->options.rosTopics) {
    dds::RosTopicOptions ro;
    ro.ns = dds::rosName(name);
    auto ros = dds::RosTopicPublisher::create(participant, d->manipulator, ro);
    if (!ros) return fail(ros.error());
    d->ros = std::move(*ros);
  }
  vgt_console_Description desc{};
  std::string descName = name;
  desc.name = descName.data();
  desc.json = d->options.descriptionJson.data();
  std::string backend = console.options().backend;
  desc.backend = backend.data();
  if (const dds_return_t rc = dds_write(d->streams.description.get(), &desc); rc < 0)
    return fail(topicName(name, kDescriptionTopic) + ": " + dds::errorText(rc));
  return std::unique_ptr<ConsoleService>(new ConsoleService(std::move(d)));
}

ConsoleService::ConsoleService(std::unique_ptr<Impl> impl) : d_(std::move(impl)) {}
ConsoleService::~ConsoleService() = default;

const AuthorityView& ConsoleService::authority() const {
  return d_->authority.view();
}

ServiceStatistics ConsoleService::statistics() const {
  ServiceStatistics s = d_->stats;
  dds_requested_deadline_missed_status_t st{};
  if (dds_get_requested_deadline_missed_status(d_->streams.commands.get(), &st) == DDS_RETCODE_OK)
    s.deadlineMissed = st.total_count;
  return s;
}

void ConsoleService::Impl::refuse(const std::string& id, const std::string& who,
                                  const std::string& why, double now) {
  ++stats.refused;
  double& last = refusalLogged[id];
  if (now - last < 1.0) return;
  last = now;
  console.noteWarning("refused from " + who + ": " + why);
}

void ConsoleService::Impl::handle(const vgt_console_Command& c, double now) {
  ++stats.commands;
  const std::string id = c.console ? c.console : "";
  const std::string who = c.operator_name && *c.operator_name ? c.operator_name : id;
  authority.heard(id, now);
  const int kind = c.kind;
  switch (kind) {
    case vgt_console_HEARTBEAT:
      return;
    case vgt_console_TAKE_CONTROL: {
      const bool had = authority.holds(id);
      const ControlAuthority::Decision d = authority.take(id, who, motionRunning(snapshot.mode));
      if (!d.granted)
        console.noteWarning("take control refused to " + who + ": " + d.why);
      else if (!had)
        console.noteInfo(d.why);
      return;
    }
    case vgt_console_RELEASE_CONTROL:
      if (authority.holds(id)) {
        authority.release(id);
        console.noteInfo(who + " releases control");
      }
      return;
    case vgt_console_SET_EXTERNAL_INPUT:
      if (!authority.setExternalInput(id, c.flag))
        refuse(id, who, "external input: " + authority.view().holderName + " holds control", now);
      else
        console.noteInfo(std::string("external input ") + (c.flag ? "on" : "off") + " (" + who +
                         ")");
      return;
    case vgt_console_ESTOP:
      // From every console, whoever holds control.
      console.estop();
      console.noteInfo("E-stop from " + who);
      return;
    default:
      break;
  }
  if (!authority.holds(id)) {
    refuse(id, who,
           std::string(commandName(kind)) + ": " +
               (authority.view().holder.empty() ? std::string("nobody holds control")
                                                : authority.view().holderName + " holds control"),
           now);
    return;
  }
  if (Result<> r = dispatch(c, manipulator, console); !r)
    refuse(id, who, std::string(commandName(kind)) + ": " + r.error(), now);
}

void ConsoleService::Impl::handleTwist(const geometry_msgs_msg_dds__TwistStamped_& t, double now) {
  const auto refused = [&](const std::string& why) {
    ++stats.externalRefused;
    double& last = refusalLogged[" external: " + why];
    if (now - last < 1.0) return;
    last = now;
    console.noteWarning("external twist refused: " + why);
  };
  if (!authority.view().externalInput) return refused("external input is off");
  const std::string frame = t.header.frame_id ? t.header.frame_id : "";
  // {F} by the console's name for it, or {B} and {P} by theirs.
  const bool sameFrame = frame == snapshot.frameName ||
                         (frame == "B" && snapshot.frame.kind == ControlFrame::Kind::Base) ||
                         (frame == "P" && snapshot.frame.kind == ControlFrame::Kind::Tool);
  if (!sameFrame)
    return refused("frame_id \"" + frame + "\" is not the jog frame {F} (" + snapshot.frameName +
                   ")");
  const gui::RuntimeConsole::Options& o = console.options();
  Twist unit;
  unit << t.twist.linear.x / kMetresPerInch / o.maxLinear,
      t.twist.linear.y / kMetresPerInch / o.maxLinear,
      t.twist.linear.z / kMetresPerInch / o.maxLinear, t.twist.angular.x / o.maxAngular,
      t.twist.angular.y / o.maxAngular, t.twist.angular.z / o.maxAngular;
  if (!unit.allFinite()) return refused("a value is not a finite number");
  // Faster than the console's own jog allows: scaled down whole, so its direction is kept.
  const double largest = unit.cwiseAbs().maxCoeff();
  if (largest > 1.0) unit /= largest;
  ++stats.externalTwists;
  console.jogCartesian(unit);
}

void ConsoleService::Impl::publish(double now) {
  if (!console.snapshot(snapshot)) return;  // busy now: the next pass
  nextState = now + options.statePeriod;
  if (dds_write(streams.state.get(), &stateMessage.fill(snapshot, authority.view())) >= 0)
    ++stats.statesPublished;
  for (const gui::ConsoleEvent& e : snapshot.events) {
    if (e.id <= lastEventId) continue;
    vgt_console_Event m{};
    m.id = e.id;
    m.time = e.time;
    m.severity = static_cast<std::uint8_t>(e.severity);
    m.kind = static_cast<std::uint8_t>(e.kind);
    m.text = const_cast<char*>(e.text.c_str());
    if (dds_write(streams.events.get(), &m) >= 0) ++stats.eventsPublished;
    lastEventId = e.id;
  }
  if (ros) {
    console.runtime().snapshot(runtimeSnapshot);
    (void)ros->publish(runtimeSnapshot);
  }
}

void ConsoleService::spinOnce(double maxWait) {
  Impl& d = *d_;
  double now = steadyNow();
  const double wait = std::clamp(std::min(maxWait, d.nextState - now), 0.0, maxWait);
  dds_attach_t triggered = 0;
  dds_waitset_wait(d.waitset.get(), &triggered, 1, static_cast<dds_duration_t>(wait * 1e9));
  std::array<void*, 32> samples{};
  std::array<dds_sample_info_t, 32> infos{};
  for (;;) {
    samples.fill(nullptr);
    const dds_return_t n = dds_take(d.streams.commands.get(), samples.data(), infos.data(),
                                    samples.size(), static_cast<std::uint32_t>(samples.size()));
    if (n <= 0) break;
    now = steadyNow();
    for (dds_return_t i = 0; i < n; ++i)
      if (infos[static_cast<std::size_t>(i)].valid_data)
        d.handle(*static_cast<const vgt_console_Command*>(samples[static_cast<std::size_t>(i)]),
                 now);
    dds_return_loan(d.streams.commands.get(), samples.data(), n);
  }
  for (;;) {
    samples.fill(nullptr);
    const dds_return_t n = dds_take(d.twists.get(), samples.data(), infos.data(), samples.size(),
                                    static_cast<std::uint32_t>(samples.size()));
    if (n <= 0) break;
    now = steadyNow();
    // Only the newest twist counts: the older ones of a burst were already superseded.
    for (dds_return_t i = n - 1; i >= 0; --i)
      if (infos[static_cast<std::size_t>(i)].valid_data) {
        d.handleTwist(*static_cast<const geometry_msgs_msg_dds__TwistStamped_*>(
                          samples[static_cast<std::size_t>(i)]),
                      now);
        break;
      }
    dds_return_loan(d.twists.get(), samples.data(), n);
  }
  now = steadyNow();
  const double deadman = d.console.options().runtime.deadmanTimeout;
  if (d.authority.lostHolder(now, deadman)) {
    // Nobody watches the external input any more: it goes off with the holder's link.
    d.authority.setExternalInput(d.authority.view().holder, false);
    d.console.holdLost("link lost to " + d.authority.view().holderName + ": nothing heard for " +
                       std::to_string(static_cast<int>(deadman * 1000)) + " ms");
  }
  if (now >= d.nextState) d.publish(now);
}

void ConsoleService::run(const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed)) spinOnce(d_->options.statePeriod);
}

}  // namespace vgt::remote
