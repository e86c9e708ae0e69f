#pragma once
// vgt-runtime's side of the console protocol (console_wire.hpp): a ConsoleBackend (the
// in-process RuntimeConsole) served on a DDS domain to consoles in other processes or on other
// machines. It reads their commands, lets through only the holder's (and anyone's E-stop,
// control_authority.hpp), and publishes the console state at the display rate, every event
// once (reliable, transient-local: a late joiner gets the history), the description the
// runtime runs, and the ROS 2 topics. docs/distributed.md.
//
// Threads: one, the caller's (run() or spinOnce()), never the control loop's. It waits on the
// command reader with a timeout no longer than the next state is due, so that a command reaches
// the runtime's mailbox as soon as it arrives.

#include "vgt/dds/participant.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/result.hpp"
#include "vgt/runtime/runtime.hpp"
#include "vgt/widgets/console_model.hpp"
#include "vgt/widgets/remote/control_authority.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

namespace vgt::remote {

// External jog input from ROS 2 nodes, in the manner of MoveIt Servo: geometry_msgs/TwistStamped
// on "rt/<ns>/delta_twist_cmds" (ROS 2: /<ns>/delta_twist_cmds), in m/s and rad/s. Carried out
// only while the console that holds control has switched external input on, in the jog frame
// {F} that console has chosen (header.frame_id must name it), as a Cartesian jog under the same
// deadman, override and limits; a holder whose link is lost switches it off.
inline constexpr const char* kExternalTwistTopic = "delta_twist_cmds";

struct ServiceOptions {
  std::string name;             // the runtime's name on the domain ("vgt/<name>/...")
  std::string descriptionJson;  // the manipulator description's text, for the consoles
  double statePeriod = kStatePeriod;
  bool rosTopics = true;  // also the ROS 2 topics (ros_topics.hpp), under namespace `name`
};

struct ServiceStatistics {
  std::uint64_t commands = 0;        // received
  std::uint64_t refused = 0;         // from a console without control, or malformed
  std::uint64_t deadlineMissed = 0;  // the commands reader's requested-deadline-missed count
  std::uint64_t statesPublished = 0;
  std::uint64_t eventsPublished = 0;
  std::uint64_t externalTwists = 0;   // TwistStamped jogs carried out
  std::uint64_t externalRefused = 0;  // TwistStamped samples refused (input off, frame, values)
};

class ConsoleService {
 public:
  // `console` must outlive the service. Fails, naming the entity, when DDS refuses one.
  static Result<std::unique_ptr<ConsoleService>> create(const dds::Participant& participant,
                                                        gui::RuntimeConsole& console,
                                                        ServiceOptions options);
  ~ConsoleService();
  ConsoleService(const ConsoleService&) = delete;
  ConsoleService& operator=(const ConsoleService&) = delete;

  // One pass: wait up to `maxWait` seconds for commands, carry them out, hold the motion of a
  // holder that went silent, and publish what is due.
  void spinOnce(double maxWait);
  // spinOnce until `stop` is set.
  void run(const std::atomic<bool>& stop);

  const AuthorityView& authority() const;
  ServiceStatistics statistics() const;

 private:
  struct Impl;
  explicit ConsoleService(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> d_;
};

}  // namespace vgt::remote
