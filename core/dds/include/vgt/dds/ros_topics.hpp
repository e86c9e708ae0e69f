#pragma once
// The runtime's state on ROS 2 topics, under ROS 2's DDS conventions (topic "rt/<ns>/<name>",
// type "<pkg>::msg::dds_::<Type>_", the types of ROS 2's IDL), so that `ros2 topic echo`, RViz
// and rosbag2 on the same domain see the machine without a bridge. docs/distributed.md.
//
// Units are ROS 2's (REP 103): metres and radians. The model's inches become metres here: the
// prismatic real joints, the translation of {P}.
//
// Threads. publish() is meant for a thread of its own at the display rate (30-60 Hz), fed with a
// copied snapshot (Runtime::snapshot(out)), never the control loop: the samples' sequences are
// allocated once, in create(), but Cyclone serialises each write into buffers of its own.

#include "vgt/dds/participant.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/result.hpp"
#include "vgt/runtime/runtime.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace vgt::dds {

struct RosTopicOptions {
  // The ROS 2 namespace, without slashes at either end ("vgt" gives rt/vgt/joint_states).
  // Empty: the manipulator's name made a ROS 2 name (lower case, [a-z0-9_], "sers-8dof" gives
  // "sers_8dof").
  std::string ns;
};

// The topics' names relative to the namespace, and their ROS 2 types.
inline constexpr const char* kRealJointsTopic = "joint_states";  // sensor_msgs/JointState
inline constexpr const char* kVirtualJointsTopic =
    "virtual_joint_states";                            // sensor_msgs/JointState
inline constexpr const char* kPoseTopic = "pose";      // geometry_msgs/PoseStamped
inline constexpr const char* kStatusTopic = "status";  // vgt/Status
// The frame the pose is given in: {B}, as in the session recording.
inline constexpr const char* kBaseFrame = "B";

// `name` as a ROS 2 name token: lower case, anything outside [a-z0-9_] an underscore, a leading
// digit prefixed with an underscore; empty stays empty.
std::string rosName(const std::string& name);

class RosTopicPublisher {
 public:
  // The four writers on `participant`, and every sample's buffers sized for `manipulator`.
  // Both must outlive the publisher.
  static Result<std::unique_ptr<RosTopicPublisher>> create(const Participant& participant,
                                                           const Manipulator& manipulator,
                                                           const RosTopicOptions& options = {});
  ~RosTopicPublisher();
  RosTopicPublisher(const RosTopicPublisher&) = delete;
  RosTopicPublisher& operator=(const RosTopicPublisher&) = delete;

  // One sample on each topic, stamped `stampNs` (ns since the Unix epoch, as ROS 2's time), or
  // now on the system clock. The real joints are the measured ones (RuntimeSnapshot::
  // realMeasured). Fails, naming the topic, if a write fails; a snapshot of another size than
  // the manipulator's is refused.
  Result<> publish(const RuntimeSnapshot& s);
  Result<> publish(const RuntimeSnapshot& s, std::int64_t stampNs);

  // "rt/<ns>/<name>" for one of the k*Topic names.
  std::string topicName(const char* name) const;
  // The writer of one of the k*Topic names, or 0: for reading back QoS and matches.
  dds_entity_t writer(const char* name) const;

 private:
  struct Impl;
  explicit RosTopicPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vgt::dds
