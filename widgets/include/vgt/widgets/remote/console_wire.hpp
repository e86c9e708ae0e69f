#pragma once
// The console protocol on DDS (core/dds/idl/vgt_console.idl; docs/distributed.md, "Consoles
// over DDS"), in one place for both ends, vgt-runtime's ConsoleService and a console's
// RemoteConsole, so that the two cannot drift apart: the topics' names and QoS, and
// ConsoleState and ConsoleCommands to and from their messages.

#include "vgt/dds/participant.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/result.hpp"
#include "vgt/widgets/console_model.hpp"

#include <cstdint>
#include <memory>
#include <string>

struct vgt_console_State;
struct vgt_console_Command;
struct vgt_console_Event;

namespace vgt::remote {

using gui::ConsoleEvent;
using gui::ConsoleState;

// The topics of runtime `name`: "vgt/<name>/<topic>".
std::string topicName(const std::string& runtime, const char* topic);
inline constexpr const char* kCommandsTopic = "commands";
inline constexpr const char* kStateTopic = "state";
inline constexpr const char* kEventsTopic = "events";
inline constexpr const char* kDescriptionTopic = "description";

// The events a late joiner receives: as many as the console's event list keeps.
inline constexpr int kEventHistory = 200;
// The state's rate: the console's display rate.
inline constexpr double kStatePeriod = 0.02;  // s
// A console sends a heartbeat this often; the runtime holds the jog of a console it has not
// heard for a deadman timeout (at the default 150 ms, five heartbeats).
inline constexpr double kHeartbeatPeriod = 0.03;  // s
// A console that has had no state for this long shows "link lost".
inline constexpr double kLinkTimeout = 0.5;  // s

// QoS for what each stream is. Commands: reliable, with a deadline of the deadman (a console
// that goes silent for longer misses it, and its jog has expired). State: best effort, keep
// last 1 (only the newest matters; a slow reader never slows the runtime). Events and the
// description: reliable and transient-local, so that a late joiner gets the recent history.
enum class Stream { Commands, State, Events, Description };
// A QoS owned by the caller (dds_delete_qos).
dds_qos_t* makeQos(Stream stream, double deadman);

// A topic and its writer or reader, on `participant`.
Result<dds::Entity> makeTopic(dds_entity_t participant, Stream stream, const std::string& name);
Result<dds::Entity> makeWriter(dds_entity_t participant, dds_entity_t topic, Stream stream,
                               double deadman);
Result<dds::Entity> makeReader(dds_entity_t participant, dds_entity_t topic, Stream stream,
                               double deadman);

// A runtime's four streams as one side holds them: each topic, and this side's writer or
// reader of it.
struct ConsoleEndpoints {
  dds::Entity commandsTopic, stateTopic, eventsTopic, descriptionTopic;
  dds::Entity commands, state, events, description;
};
// The runtime reads the commands and writes the rest; a console the other way round.
enum class Side { Runtime, Console };
// Every stream's topic (named for `runtime`) and `side`'s writer or reader into `out`; fails
// naming the topic.
Result<> makeEndpoints(dds_entity_t participant, const std::string& runtime, double deadman,
                       Side side, ConsoleEndpoints& out);

// Who holds control of the runtime, as the state carries it.
struct AuthorityView {
  std::string holder;      // console id; empty: nobody
  std::string holderName;  // user@host
  bool externalInput = false;
};

// A State message filled from a ConsoleState; the message points into storage held here, so
// it is valid until the next fill(). The events are not in it (their own topic); the error
// events not yet acknowledged are.
class StateMessage {
 public:
  StateMessage();
  ~StateMessage();
  StateMessage(const StateMessage&) = delete;
  StateMessage& operator=(const StateMessage&) = delete;
  const vgt_console_State& fill(const ConsoleState& s, const AuthorityView& authority);

 private:
  struct Impl;
  std::unique_ptr<Impl> d_;
};

// A received State into `out` (every field but `events`, whose acknowledged flags follow the
// message's list) and the authority. The cell is parsed again only when its revision changes:
// `cellRevision` is the caller's memory of the last one. Fails, with the reason, on a message
// that does not fit (a cell that does not parse, sizes that differ from the manipulator's).
Result<> readState(const vgt_console_State& m, const Manipulator& manipulator, ConsoleState& out,
                   AuthorityView& authority, std::uint64_t& cellRevision);

ConsoleEvent readEvent(const vgt_console_Event& m);

// One command, by what a console sent and who it is from.
class CommandMessage {
 public:
  CommandMessage(std::string console, std::string operatorName);
  ~CommandMessage();
  CommandMessage(const CommandMessage&) = delete;
  CommandMessage& operator=(const CommandMessage&) = delete;
  // A blank command of `kind` (a vgt_console_CommandKind) with the next serial number; the
  // caller sets its fields and writes it before the next call.
  vgt_console_Command& next(int kind);
  const vgt_console_Command& current() const;
  // Text fields: held here until the next call of next().
  void setText(const std::string& text);
  void setText2(const std::string& text);
  void setFrame(const ControlFrame& frame);
  void setTarget(const MoveTarget& target);

 private:
  struct Impl;
  std::unique_ptr<Impl> d_;
};

// The name of a command kind ("jog_cartesian"), for the event log.
const char* commandName(int kind);
// Whether a command may come from a console that does not hold control: E-stop always, and the
// authority's own requests and heartbeats.
bool allowedWithoutControl(int kind);
// Whether a command starts or refreshes a motion (jogs, steps, moves, programs, a hold's
// refresh).
bool isMotion(int kind);
// Carry out a received command on `to`. A command whose fields do not fit (a program or a cell
// that does not parse, an unknown kind) fails, naming the field and the reason, and does
// nothing.
Result<> dispatch(const vgt_console_Command& c, const Manipulator& manipulator,
                  gui::ConsoleCommands& to);

}  // namespace vgt::remote
