#include "vgt/widgets/remote/console_wire.hpp"

#include "vgt/controller/obstacle_file.hpp"
#include "vgt/runtime/program.hpp"

#include "vgt_console.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace vgt::remote {
namespace {

void writePose(const Pose& p, double (&out)[7]) {
  const Eigen::Quaterniond q(p.linear());
  const Eigen::Vector3d t = p.translation();
  out[0] = t.x();
  out[1] = t.y();
  out[2] = t.z();
  out[3] = q.w();
  out[4] = q.x();
  out[5] = q.y();
  out[6] = q.z();
}

// A pose from the wire: finite values and a quaternion of unit length (within 1e-6), else
// the reason.
Result<Pose> readPose(const double (&in)[7], const char* field) {
  for (const double v : in)
    if (!std::isfinite(v)) return fail(std::string(field) + ": not a finite number");
  Eigen::Quaterniond q(in[3], in[4], in[5], in[6]);
  if (std::abs(q.norm() - 1.0) > 1e-6)
    return fail(std::string(field) + ": the rotation is not a unit quaternion");
  Pose p = Pose::Identity();
  p.linear() = q.normalized().toRotationMatrix();
  p.translation() = Eigen::Vector3d(in[0], in[1], in[2]);
  return p;
}

void writeFrame(const ControlFrame& f, vgt_console_Frame& out) {
  out.kind = static_cast<std::uint8_t>(f.kind);
  writePose(f.pose, out.pose);
}

Result<ControlFrame> readFrame(const vgt_console_Frame& in, const char* field) {
  if (in.kind > static_cast<std::uint8_t>(ControlFrame::Kind::User))
    return fail(std::string(field) + ".kind: " + std::to_string(in.kind) + " is not a frame");
  Result<Pose> pose = readPose(in.pose, field);
  if (!pose) return fail(pose.error());
  ControlFrame f;
  f.kind = static_cast<ControlFrame::Kind>(in.kind);
  f.pose = *pose;
  return f;
}

template <class Seq>
void point(Seq& seq, std::vector<double>& storage, const JointVector& v) {
  storage.assign(v.data(), v.data() + v.size());
  seq._buffer = storage.data();
  seq._length = seq._maximum = static_cast<std::uint32_t>(storage.size());
  seq._release = false;
}

Result<> readJoints(const dds_sequence_double& seq, int expected, const char* field,
                    JointVector& out) {
  if (static_cast<int>(seq._length) != expected)
    return fail(std::string(field) + ": " + std::to_string(seq._length) +
                " values, the manipulator has " + std::to_string(expected));
  out.resize(expected);
  for (int i = 0; i < expected; ++i) out[i] = seq._buffer[i];
  return {};
}

const char* text(const char* s) {
  return s ? s : "";
}

constexpr std::array<const char*, 27> kCommandNames = {"heartbeat",       "take_control",
                                                       "release_control", "set_external_input",
                                                       "enable",          "estop",
                                                       "acknowledge",     "reset",
                                                       "permit_recovery", "set_speed_override",
                                                       "set_jog_frame",   "set_limit_mode",
                                                       "set_null_space",  "set_cell",
                                                       "set_clearance",   "jog_cartesian",
                                                       "jog_virtual",     "jog_real",
                                                       "step_cartesian",  "step_virtual",
                                                       "step_real",       "move_to",
                                                       "play_program",    "refresh_hold",
                                                       "stop_motion",     "hold_lost",
                                                       "note_warning"};
static_assert(kCommandNames.size() == vgt_console_NOTE_WARNING + 1);

}  // namespace

// ---- state ----

struct StateMessage::Impl {
  vgt_console_State msg{};
  std::array<std::vector<double>, 7> joints;
  std::vector<std::uint64_t> unacknowledged;
  std::string cellText;
  std::uint64_t cellRevision = 0;
  ConsoleState s;  // the strings the message points into
  AuthorityView a;
};

StateMessage::StateMessage() : d_(std::make_unique<Impl>()) {}
StateMessage::~StateMessage() = default;

const vgt_console_State& StateMessage::fill(const ConsoleState& in,
                                            const AuthorityView& authority) {
  Impl& d = *d_;
  d.s = in;
  d.s.events.clear();
  d.a = authority;
  const ConsoleState& s = d.s;
  vgt_console_State& m = d.msg;
  m.serial = s.sequence;
  m.time = s.time;
  m.manipulator = const_cast<char*>(s.manipulator.c_str());
  m.backend = const_cast<char*>(s.backend.c_str());
  m.backend_state = const_cast<char*>(s.backendState.c_str());
  m.backend_message = const_cast<char*>(s.backendMessage.c_str());
  m.connected = s.connected;
  m.connect_error = const_cast<char*>(s.connectError.c_str());
  m.mode = static_cast<std::uint8_t>(s.mode);
  m.estop_latched = s.estopLatched;
  m.fault_reason = const_cast<char*>(s.faultReason.c_str());
  m.stop_reason = const_cast<char*>(s.stopReason.c_str());
  m.recoverable_joint = s.recoverableJoint;
  m.recovery_joint = s.recoveryJoint;
  m.recoverable_name = const_cast<char*>(s.recoverableName.c_str());
  m.recovery_name = const_cast<char*>(s.recoveryName.c_str());
  point(m.phi, d.joints[0], s.phi);
  point(m.phi_min, d.joints[1], s.phiMin);
  point(m.phi_max, d.joints[2], s.phiMax);
  point(m.real_commanded, d.joints[3], s.realCommanded);
  point(m.real_measured, d.joints[4], s.realMeasured);
  point(m.real_min, d.joints[5], s.realMin);
  point(m.real_max, d.joints[6], s.realMax);
  writePose(s.toolInBase, m.tool_in_base);
  writeFrame(s.frame, m.frame);
  m.frame_name = const_cast<char*>(s.frameName.c_str());
  writePose(s.frameInBase, m.frame_in_base);
  m.sigma_min = s.sigmaMin;
  m.condition_number = s.conditionNumber;
  m.paper_discrepancy = s.paperDiscrepancy;
  for (int i = 0; i < 6; ++i) m.unfollowed[i] = s.unfollowed[i];
  m.task_mask = s.taskMask;
  m.speed_override = s.speedOverride;
  m.limit_mode = static_cast<std::uint8_t>(s.limitMode);
  m.null_space = static_cast<std::uint8_t>(s.nullSpace);
  m.null_space_gain = s.nullSpaceGain;
  m.program_index = s.programIndex;
  m.loop = {s.loop.nominalPeriod, s.loop.cycles,        s.loop.overruns,      s.loop.periodP50,
            s.loop.periodP99,     s.loop.periodMax,     s.loop.execP50,       s.loop.execP99,
            s.loop.execMax,       s.loop.droppedEvents, s.loop.droppedRecords};
  m.deadman_timeout = s.deadmanTimeout;
  d.unacknowledged.clear();
  for (const ConsoleEvent& e : in.events)
    if (!e.acknowledged) d.unacknowledged.push_back(e.id);
  m.unacknowledged._buffer = d.unacknowledged.data();
  m.unacknowledged._length = m.unacknowledged._maximum =
      static_cast<std::uint32_t>(d.unacknowledged.size());
  m.unacknowledged._release = false;
  // The revision tells a reader when to parse the document again (50 times a second would
  // cost the console's UI thread more than writing it costs here).
  std::string cellText = s.cell.obstacles.empty() ? std::string() : writeObstacleSet(s.cell);
  if (cellText != d.cellText || d.cellRevision == 0) {
    d.cellText = std::move(cellText);
    ++d.cellRevision;
  }
  m.cell_revision = d.cellRevision;
  m.cell = const_cast<char*>(d.cellText.c_str());
  m.cell_source = const_cast<char*>(s.cellSource.c_str());
  m.clearance = s.clearance;
  m.nearest_distance = s.nearest.distance;
  m.nearest_member = s.nearest.member;
  m.nearest_obstacle = s.nearest.obstacle;
  m.nearest_member_name = const_cast<char*>(s.nearestMember.c_str());
  m.nearest_obstacle_name = const_cast<char*>(s.nearestObstacle.c_str());
  m.holder = const_cast<char*>(d.a.holder.c_str());
  m.holder_name = const_cast<char*>(d.a.holderName.c_str());
  m.external_input = d.a.externalInput;
  return m;
}

Result<> readState(const vgt_console_State& m, const Manipulator& manipulator, ConsoleState& out,
                   AuthorityView& authority, std::uint64_t& cellRevision) {
  const int nv = manipulator.virtualDof();
  const int nr = manipulator.realDof();
  ConsoleState s;
  s.events = std::move(out.events);
  s.sequence = m.serial;
  s.time = m.time;
  s.manipulator = text(m.manipulator);
  s.backend = text(m.backend);
  s.backendState = text(m.backend_state);
  s.backendMessage = text(m.backend_message);
  s.connected = m.connected;
  s.connectError = text(m.connect_error);
  if (m.mode > static_cast<std::uint8_t>(Mode::Fault))
    return fail("mode: " + std::to_string(m.mode) + " is not a mode");
  s.mode = static_cast<Mode>(m.mode);
  s.estopLatched = m.estop_latched;
  s.faultReason = text(m.fault_reason);
  s.stopReason = text(m.stop_reason);
  s.recoverableJoint = m.recoverable_joint;
  s.recoveryJoint = m.recovery_joint;
  s.recoverableName = text(m.recoverable_name);
  s.recoveryName = text(m.recovery_name);
  for (const auto& [seq, n, field, v] :
       {std::tuple{&m.phi, nv, "phi", &s.phi}, std::tuple{&m.phi_min, nv, "phi_min", &s.phiMin},
        std::tuple{&m.phi_max, nv, "phi_max", &s.phiMax},
        std::tuple{&m.real_commanded, nr, "real_commanded", &s.realCommanded},
        std::tuple{&m.real_measured, nr, "real_measured", &s.realMeasured},
        std::tuple{&m.real_min, nr, "real_min", &s.realMin},
        std::tuple{&m.real_max, nr, "real_max", &s.realMax}}) {
    if (Result<> r = readJoints(*seq, n, field, *v); !r) return r;
  }
  Result<Pose> tool = readPose(m.tool_in_base, "tool_in_base");
  if (!tool) return fail(tool.error());
  s.toolInBase = *tool;
  Result<ControlFrame> frame = readFrame(m.frame, "frame");
  if (!frame) return fail(frame.error());
  s.frame = *frame;
  s.frameName = text(m.frame_name);
  Result<Pose> frameInBase = readPose(m.frame_in_base, "frame_in_base");
  if (!frameInBase) return fail(frameInBase.error());
  s.frameInBase = *frameInBase;
  s.sigmaMin = m.sigma_min;
  s.conditionNumber = m.condition_number;
  s.paperDiscrepancy = m.paper_discrepancy;
  for (int i = 0; i < 6; ++i) s.unfollowed[i] = m.unfollowed[i];
  s.taskMask = m.task_mask;
  s.speedOverride = m.speed_override;
  if (m.limit_mode > static_cast<std::uint8_t>(LimitMode::Sns))
    return fail("limit_mode: " + std::to_string(m.limit_mode) + " is not a limit mode");
  s.limitMode = static_cast<LimitMode>(m.limit_mode);
  if (m.null_space > static_cast<std::uint8_t>(gui::NullSpaceObjective::Obstacles))
    return fail("null_space: " + std::to_string(m.null_space) + " is not an objective");
  s.nullSpace = static_cast<gui::NullSpaceObjective>(m.null_space);
  s.nullSpaceGain = m.null_space_gain;
  s.programIndex = m.program_index;
  const vgt_console_LoopStatistics& l = m.loop;
  s.loop = {l.nominal_period, l.cycles,         l.overruns,       l.period_p50,
            l.period_p99,     l.period_max,     l.exec_p50,       l.exec_p99,
            l.exec_max,       l.dropped_events, l.dropped_records};
  s.deadmanTimeout = m.deadman_timeout;
  std::vector<std::uint64_t> unacked(m.unacknowledged._buffer,
                                     m.unacknowledged._buffer + m.unacknowledged._length);
  for (gui::ConsoleEvent& e : s.events)
    e.acknowledged = std::find(unacked.begin(), unacked.end(), e.id) == unacked.end();
  if (m.cell_revision != cellRevision) {
    const std::string cellText = text(m.cell);
    try {
      s.cell = cellText.empty() ? ObstacleSet{} : parseObstacleSet(cellText, "the runtime's cell");
    } catch (const std::exception& e) {
      return fail(std::string("cell: ") + e.what());
    }
    cellRevision = m.cell_revision;
  } else {
    s.cell = std::move(out.cell);
  }
  s.cellSource = text(m.cell_source);
  s.clearance = m.clearance;
  s.nearest.distance = m.nearest_distance;
  s.nearest.member = m.nearest_member;
  s.nearest.obstacle = m.nearest_obstacle;
  s.nearestMember = text(m.nearest_member_name);
  s.nearestObstacle = text(m.nearest_obstacle_name);
  authority.holder = text(m.holder);
  authority.holderName = text(m.holder_name);
  authority.externalInput = m.external_input;
  out = std::move(s);
  return {};
}

gui::ConsoleEvent readEvent(const vgt_console_Event& m) {
  gui::ConsoleEvent e;
  e.id = m.id;
  e.time = m.time;
  e.severity = m.severity <= static_cast<std::uint8_t>(Severity::Error)
                   ? static_cast<Severity>(m.severity)
                   : Severity::Error;
  e.kind = m.kind <= static_cast<std::uint8_t>(EventKind::Recording)
               ? static_cast<EventKind>(m.kind)
               : EventKind::Connection;
  e.text = text(m.text);
  e.acknowledged = e.severity != Severity::Error;
  return e;
}

// ---- commands ----

struct CommandMessage::Impl {
  std::string console, operatorName, text, text2;
  std::vector<double> joints;
  std::uint64_t serial = 0;
  vgt_console_Command msg{};
};

CommandMessage::CommandMessage(std::string console, std::string operatorName)
    : d_(std::make_unique<Impl>()) {
  d_->console = std::move(console);
  d_->operatorName = std::move(operatorName);
}
CommandMessage::~CommandMessage() = default;

vgt_console_Command& CommandMessage::next(int kind) {
  Impl& d = *d_;
  d.text.clear();
  d.text2.clear();
  d.joints.clear();
  d.msg = {};
  d.msg.console = d.console.data();
  d.msg.operator_name = d.operatorName.data();
  d.msg.serial = ++d.serial;
  d.msg.kind = static_cast<vgt_console_CommandKind>(kind);
  d.msg.index = -1;
  d.msg.text = d.text.data();
  d.msg.text2 = d.text2.data();
  writeFrame(ControlFrame{}, d.msg.frame);
  writeFrame(ControlFrame{}, d.msg.target.frame);
  writePose(Pose::Identity(), d.msg.target.pose);
  return d.msg;
}

const vgt_console_Command& CommandMessage::current() const {
  return d_->msg;
}

void CommandMessage::setText(const std::string& t) {
  d_->text = t;
  d_->msg.text = d_->text.data();
}
void CommandMessage::setText2(const std::string& t) {
  d_->text2 = t;
  d_->msg.text2 = d_->text2.data();
}
void CommandMessage::setFrame(const ControlFrame& f) {
  writeFrame(f, d_->msg.frame);
}
void CommandMessage::setTarget(const MoveTarget& t) {
  vgt_console_MoveTarget& m = d_->msg.target;
  m.kind = static_cast<std::uint8_t>(t.kind);
  d_->joints.assign(t.joints.data(), t.joints.data() + t.joints.size());
  m.joints._buffer = d_->joints.data();
  m.joints._length = m.joints._maximum = static_cast<std::uint32_t>(d_->joints.size());
  m.joints._release = false;
  writePose(t.pose, m.pose);
  writeFrame(t.frame, m.frame);
  m.speed = t.speed;
}

const char* commandName(int kind) {
  return kind >= 0 && kind < static_cast<int>(kCommandNames.size()) ? kCommandNames[kind]
                                                                    : "unknown";
}

bool allowedWithoutControl(int kind) {
  return kind == vgt_console_HEARTBEAT || kind == vgt_console_TAKE_CONTROL ||
         kind == vgt_console_RELEASE_CONTROL || kind == vgt_console_ESTOP;
}

bool isMotion(int kind) {
  switch (kind) {
    case vgt_console_JOG_CARTESIAN:
    case vgt_console_JOG_VIRTUAL:
    case vgt_console_JOG_REAL:
    case vgt_console_STEP_CARTESIAN:
    case vgt_console_STEP_VIRTUAL:
    case vgt_console_STEP_REAL:
    case vgt_console_MOVE_TO:
    case vgt_console_PLAY_PROGRAM:
    case vgt_console_REFRESH_HOLD:
      return true;
    default:
      return false;
  }
}

Result<> dispatch(const vgt_console_Command& c, const Manipulator& manipulator,
                  gui::ConsoleCommands& to) {
  const double v0 = c.values[0];
  switch (c.kind) {
    case vgt_console_HEARTBEAT:
    case vgt_console_TAKE_CONTROL:
    case vgt_console_RELEASE_CONTROL:
    case vgt_console_SET_EXTERNAL_INPUT:
      return {};  // the service's own
    case vgt_console_ENABLE:
      to.enable(c.flag);
      return {};
    case vgt_console_ESTOP:
      to.estop();
      return {};
    case vgt_console_ACKNOWLEDGE:
      to.acknowledge(c.event_id);
      return {};
    case vgt_console_RESET:
      to.reset();
      return {};
    case vgt_console_PERMIT_RECOVERY:
      to.permitRecovery(c.index);
      return {};
    case vgt_console_SET_SPEED_OVERRIDE:
      to.setSpeedOverride(v0);
      return {};
    case vgt_console_SET_JOG_FRAME: {
      Result<ControlFrame> f = readFrame(c.frame, "frame");
      if (!f) return fail(f.error());
      to.setJogFrame(*f, text(c.text));
      return {};
    }
    case vgt_console_SET_LIMIT_MODE:
      if (c.index < 0 || c.index > static_cast<int>(LimitMode::Sns))
        return fail("index: " + std::to_string(c.index) + " is not a limit mode");
      to.setLimitMode(static_cast<LimitMode>(c.index));
      return {};
    case vgt_console_SET_NULL_SPACE:
      if (c.index < 0 || c.index > static_cast<int>(gui::NullSpaceObjective::Obstacles))
        return fail("index: " + std::to_string(c.index) + " is not a null-space objective");
      to.setNullSpace(static_cast<gui::NullSpaceObjective>(c.index), v0);
      return {};
    case vgt_console_SET_CELL: {
      const std::string t = text(c.text);
      ObstacleSet cell;
      try {
        if (!t.empty()) cell = parseObstacleSet(t, "the cell sent by the console");
      } catch (const std::exception& e) {
        return fail(std::string("text: ") + e.what());
      }
      to.setCell(std::move(cell), text(c.text2));
      return {};
    }
    case vgt_console_SET_CLEARANCE:
      to.setClearance(v0);
      return {};
    case vgt_console_JOG_CARTESIAN: {
      Twist t;
      for (int i = 0; i < 6; ++i) t[i] = c.values[i];
      to.jogCartesian(t);
      return {};
    }
    case vgt_console_JOG_VIRTUAL:
      to.jogVirtual(c.index, v0);
      return {};
    case vgt_console_JOG_REAL:
      to.jogReal(c.index, v0);
      return {};
    case vgt_console_STEP_CARTESIAN:
      to.stepCartesian(c.index, v0);
      return {};
    case vgt_console_STEP_VIRTUAL:
      to.stepVirtual(c.index, v0);
      return {};
    case vgt_console_STEP_REAL:
      to.stepReal(c.index, v0);
      return {};
    case vgt_console_MOVE_TO: {
      const vgt_console_MoveTarget& m = c.target;
      if (m.kind > static_cast<std::uint8_t>(MoveTarget::Kind::Cartesian))
        return fail("target.kind: " + std::to_string(m.kind) + " is not a target");
      MoveTarget t;
      t.kind = static_cast<MoveTarget::Kind>(m.kind);
      if (m.joints._length > static_cast<std::uint32_t>(kMaxJoints))
        return fail("target.joints: " + std::to_string(m.joints._length) + " values");
      t.joints.resize(static_cast<int>(m.joints._length));
      for (std::uint32_t i = 0; i < m.joints._length; ++i)
        t.joints[static_cast<int>(i)] = m.joints._buffer[i];
      Result<Pose> pose = readPose(m.pose, "target.pose");
      if (!pose) return fail(pose.error());
      t.pose = *pose;
      Result<ControlFrame> f = readFrame(m.frame, "target.frame");
      if (!f) return fail(f.error());
      t.frame = *f;
      t.speed = m.speed;
      to.moveTo(t);
      return {};
    }
    case vgt_console_PLAY_PROGRAM: {
      std::shared_ptr<const Program> p;
      try {
        p = std::make_shared<const Program>(
            parseProgram(text(c.text), "the program sent by the console", manipulator));
      } catch (const std::exception& e) {
        return fail(std::string("text: ") + e.what());
      }
      to.playProgram(std::move(p), c.index, c.flag);
      return {};
    }
    case vgt_console_REFRESH_HOLD:
      to.refreshHold();
      return {};
    case vgt_console_STOP_MOTION:
      to.stopMotion();
      return {};
    case vgt_console_HOLD_LOST:
      to.holdLost(text(c.text));
      return {};
    case vgt_console_NOTE_WARNING:
      to.noteWarning(text(c.text));
      return {};
  }
  return fail("kind: " + std::to_string(static_cast<int>(c.kind)) + " is not a command");
}

}  // namespace vgt::remote
