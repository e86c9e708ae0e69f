#include "vgt/dds/ros_topics.hpp"

#include "recording/session_codec.hpp"
#include "units.hpp"

#include "geometry_msgs.h"
#include "sensor_msgs.h"
#include "vgt_msgs.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <string_view>
#include <vector>

namespace vgt::dds {
namespace {

// The display-rate stream: only the newest sample matters, a lost one is replaced by the next
// within a frame, and a reader that cannot keep up must never slow the writer.
Result<Entity> stateWriter(dds_entity_t participant, Entity& topic,
                           const dds_topic_descriptor_t* desc, const std::string& name) {
  topic = Entity(dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr));
  if (!topic) return fail("DDS topic " + name + ": " + errorText(topic.get()));
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  Entity w(dds_create_writer(participant, topic.get(), qos, nullptr));
  dds_delete_qos(qos);
  if (!w) return fail("DDS writer " + name + ": " + errorText(w.get()));
  return w;
}

void copyText(char* out, std::size_t size, std::string_view s) {
  const std::size_t n = std::min(size - 1, s.size());
  std::memcpy(out, s.data(), n);
  out[n] = '\0';
}

builtin_interfaces_msg_dds__Time_ rosTime(std::int64_t ns) {
  // ROS 2's Time: seconds and a non-negative nanosecond part, also before the epoch.
  std::int64_t sec = ns / 1000000000;
  std::int64_t nsec = ns % 1000000000;
  if (nsec < 0) {
    nsec += 1000000000;
    --sec;
  }
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(nsec)};
}

}  // namespace

std::string rosName(const std::string& name) {
  std::string out;
  out.reserve(name.size() + 1);
  for (const char c : name) {
    if (c >= 'A' && c <= 'Z')
      out += static_cast<char>(c - 'A' + 'a');
    else if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')
      out += c;
    else
      out += '_';
  }
  if (!out.empty() && out[0] >= '0' && out[0] <= '9') out.insert(out.begin(), '_');
  return out;
}

// One JointState sample whose sequences point into storage owned here, sized once.
struct JointStateSample {
  std::vector<std::string> names;
  std::vector<char*> namePointers;
  std::vector<double> position;
  std::vector<double> scale;  // model unit -> SI, per joint
  std::array<char, 2> frame{};
  sensor_msgs_msg_dds__JointState_ msg{};

  void build(const std::vector<std::string>& jointNames, const std::vector<bool>& isAngle) {
    names = jointNames;
    namePointers.resize(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) namePointers[i] = names[i].data();
    position.assign(names.size(), 0.0);
    scale.resize(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) scale[i] = isAngle[i] ? 1.0 : kMetresPerInch;
    frame = {};
    msg = {};
    msg.header.frame_id = frame.data();
    const auto n = static_cast<std::uint32_t>(names.size());
    msg.name = {n, n, namePointers.data(), false};
    msg.position = {n, n, position.data(), false};
    // velocity and effort stay empty, as ROS 2 allows: the runtime's snapshot has neither.
  }
  void fill(const JointVector& v, const builtin_interfaces_msg_dds__Time_& stamp) {
    for (std::size_t i = 0; i < position.size(); ++i)
      position[i] = v[static_cast<Eigen::Index>(i)] * scale[i];
    msg.header.stamp = stamp;
  }
};

struct RosTopicPublisher::Impl {
  const Manipulator* manipulator = nullptr;
  std::string prefix;  // "rt/<ns>/"
  Entity realTopic, virtualTopic, poseTopic, statusTopic;
  Entity realWriter, virtualWriter, poseWriter, statusWriter;
  JointStateSample real, virt;
  std::array<char, 2> baseFrame{};
  geometry_msgs_msg_dds__PoseStamped_ pose{};
  vgt_msg_dds__Status_ status{};
  std::array<char, 32> mode{}, faultKind{}, backendState{};
  std::array<char, sizeof(RuntimeSnapshot::faultText)> faultText{};
};

RosTopicPublisher::RosTopicPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RosTopicPublisher::~RosTopicPublisher() = default;

Result<std::unique_ptr<RosTopicPublisher>> RosTopicPublisher::create(
    const Participant& participant, const Manipulator& manipulator,
    const RosTopicOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->manipulator = &manipulator;
  std::string ns = options.ns.empty() ? rosName(manipulator.name()) : options.ns;
  while (!ns.empty() && ns.front() == '/') ns.erase(ns.begin());
  while (!ns.empty() && ns.back() == '/') ns.pop_back();
  impl->prefix = ns.empty() ? "rt/" : "rt/" + ns + "/";

  struct StateTopic {
    Entity& topic;
    Entity& writer;
    const dds_topic_descriptor_t* type;
    const char* name;
  };
  const StateTopic topics[] = {
      {impl->realTopic, impl->realWriter, &sensor_msgs_msg_dds__JointState__desc, kRealJointsTopic},
      {impl->virtualTopic, impl->virtualWriter, &sensor_msgs_msg_dds__JointState__desc,
       kVirtualJointsTopic},
      {impl->poseTopic, impl->poseWriter, &geometry_msgs_msg_dds__PoseStamped__desc, kPoseTopic},
      {impl->statusTopic, impl->statusWriter, &vgt_msg_dds__Status__desc, kStatusTopic}};
  for (const StateTopic& t : topics) {
    Result<Entity> w = stateWriter(participant.handle(), t.topic, t.type, impl->prefix + t.name);
    if (!w) return fail(w.error());
    t.writer = std::move(w).value();
  }

  std::vector<bool> realAngle, virtualAngle;
  for (int i = 0; i < manipulator.realDof(); ++i) realAngle.push_back(manipulator.realIsAngle(i));
  for (int i = 0; i < manipulator.virtualDof(); ++i)
    virtualAngle.push_back(manipulator.virtualIsAngle(i));
  impl->real.build(manipulator.realNames(), realAngle);
  impl->virt.build(manipulator.virtualNames(), virtualAngle);
  copyText(impl->real.frame.data(), impl->real.frame.size(), kBaseFrame);
  copyText(impl->virt.frame.data(), impl->virt.frame.size(), kBaseFrame);
  copyText(impl->baseFrame.data(), impl->baseFrame.size(), kBaseFrame);
  impl->pose.header.frame_id = impl->baseFrame.data();
  impl->status.mode = impl->mode.data();
  impl->status.fault_kind = impl->faultKind.data();
  impl->status.fault_text = impl->faultText.data();
  impl->status.backend_state = impl->backendState.data();
  return std::unique_ptr<RosTopicPublisher>(new RosTopicPublisher(std::move(impl)));
}

Result<> RosTopicPublisher::publish(const RuntimeSnapshot& s) {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  return publish(s, std::chrono::duration_cast<std::chrono::nanoseconds>(now).count());
}

Result<> RosTopicPublisher::publish(const RuntimeSnapshot& s, std::int64_t stampNs) {
  Impl& d = *impl_;
  const Manipulator& m = *d.manipulator;
  if (s.realMeasured.size() != m.realDof() || s.phi.size() != m.virtualDof())
    return fail("ROS 2 topics: a snapshot of " + std::to_string(s.realMeasured.size()) +
                " real and " + std::to_string(s.phi.size()) + " virtual joints for " + m.name() +
                " (" + std::to_string(m.realDof()) + " and " + std::to_string(m.virtualDof()) +
                ")");
  const builtin_interfaces_msg_dds__Time_ stamp = rosTime(stampNs);

  d.real.fill(s.realMeasured, stamp);
  d.virt.fill(s.phi, stamp);

  const Eigen::Quaterniond q(s.pose.rotation());
  const Eigen::Vector3d t = s.pose.translation() * kMetresPerInch;
  d.pose.header.stamp = stamp;
  d.pose.pose.position = {t.x(), t.y(), t.z()};
  d.pose.pose.orientation = {q.x(), q.y(), q.z(), q.w()};

  vgt_msg_dds__Status_& st = d.status;
  st.stamp = stamp;
  st.cycle = s.cycle;
  st.time = s.time;
  copyText(d.mode.data(), d.mode.size(), toString(s.mode));
  copyText(d.faultKind.data(), d.faultKind.size(), toString(s.fault));
  copyText(d.faultText.data(), d.faultText.size(), s.faultText);
  copyText(d.backendState.data(), d.backendState.size(),
           recording::backendStateName(s.backendState));
  st.estop = s.estop;
  st.connected = s.connected;
  st.paused = s.paused;
  st.jog_active = s.jogActive;
  st.sigma_min = s.sigmaMin;
  st.condition_number = s.conditionNumber;
  st.singular = s.singular;
  st.unfollowable.linear = {s.unfollowable[0] * kMetresPerInch, s.unfollowable[1] * kMetresPerInch,
                            s.unfollowable[2] * kMetresPerInch};
  st.unfollowable.angular = {s.unfollowable[3], s.unfollowable[4], s.unfollowable[5]};
  st.limit_joint = s.limitJoint;
  st.limit_at_max = s.limitAtMax;
  st.clearance = s.clearance * kMetresPerInch;
  st.clearance_member = s.clearanceMember;
  st.clearance_obstacle = s.clearanceObstacle;
  st.binding_member = s.bindingMember;
  st.binding_obstacle = s.bindingObstacle;
  st.speed_override = s.speedOverride;
  st.recovery_joint = s.recoveryJoint;
  st.recoverable_joint = s.recoverableJoint;
  st.program_index = s.programIndex;
  st.program_size = s.programSize;
  st.dwelling = s.dwelling;
  st.overruns = s.overruns;

  const std::array<std::pair<dds_entity_t, const void*>, 4> writes{{
      {d.realWriter.get(), &d.real.msg},
      {d.virtualWriter.get(), &d.virt.msg},
      {d.poseWriter.get(), &d.pose},
      {d.statusWriter.get(), &d.status},
  }};
  static constexpr std::array<const char*, 4> kNames{kRealJointsTopic, kVirtualJointsTopic,
                                                     kPoseTopic, kStatusTopic};
  for (std::size_t i = 0; i < writes.size(); ++i) {
    const dds_return_t rc = dds_write(writes[i].first, writes[i].second);
    if (rc < 0) return fail("DDS write on " + d.prefix + kNames[i] + ": " + errorText(rc));
  }
  return {};
}

std::string RosTopicPublisher::topicName(const char* name) const {
  return impl_->prefix + name;
}

dds_entity_t RosTopicPublisher::writer(const char* name) const {
  const std::string_view n(name);
  if (n == kRealJointsTopic) return impl_->realWriter.get();
  if (n == kVirtualJointsTopic) return impl_->virtualWriter.get();
  if (n == kPoseTopic) return impl_->poseWriter.get();
  if (n == kStatusTopic) return impl_->statusWriter.get();
  return 0;
}

}  // namespace vgt::dds
