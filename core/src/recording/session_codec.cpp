// The JSON messages of a session recording, both ways (session_codec.hpp). Numbers are in the
// core's units (in, rad, s); a value JSON cannot hold (NaN, infinity) is written as null and
// read back as NaN, or as infinity where the field's "none" is infinity (the clearance).
#include "session_codec.hpp"

#include "enum_names.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace vgt::recording {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Text that is not UTF-8 (an event text cut inside a character) is written with U+FFFD
// rather than failing the message.
std::string text(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

// The per-cycle messages are written by hand, not through json objects: they are most of
// what the writer thread does, and it shares the machine with the loop (docs/performance.md,
// "Recording"). Numbers in the shortest form that reads back exactly (std::to_chars).
class Out {
 public:
  explicit Out(std::size_t reserve) { s_.reserve(reserve); }
  Out& raw(std::string_view t) {
    s_ += t;
    return *this;
  }
  Out& key(std::string_view k) {  // `k` with its leading ',' or '{'
    s_ += k;
    return *this;
  }
  Out& num(double v) {
    if (!std::isfinite(v)) return raw("null");
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, v);
    s_.append(b, r.ptr);
    // JSON readers take 1e+20 and 3 as numbers; an integral double stays a double for nlohmann
    // only with a fraction or an exponent.
    if (std::string_view(b, static_cast<std::size_t>(r.ptr - b)).find_first_of(".eEn") ==
        std::string_view::npos)
      s_ += ".0";
    return *this;
  }
  Out& integer(long long v) {
    char b[24];
    const auto r = std::to_chars(b, b + sizeof b, v);
    s_.append(b, r.ptr);
    return *this;
  }
  Out& boolean(bool v) { return raw(v ? "true" : "false"); }
  Out& str(std::string_view t) {
    const bool plain = std::all_of(t.begin(), t.end(), [](char c) {
      const auto u = static_cast<unsigned char>(c);
      return u >= 0x20 && u < 0x80 && c != '"' && c != '\\';
    });
    if (plain) {
      s_ += '"';
      s_ += t;
      s_ += '"';
    } else {
      s_ += text(json(std::string(t)));
    }
    return *this;
  }
  Out& vec(const JointVector& v) {
    s_ += '[';
    for (int i = 0; i < v.size(); ++i) {
      if (i) s_ += ',';
      num(v[i]);
    }
    s_ += ']';
    return *this;
  }
  Out& twist(const Twist& t) {
    s_ += '[';
    for (int i = 0; i < 6; ++i) {
      if (i) s_ += ',';
      num(t[i]);
    }
    s_ += ']';
    return *this;
  }
  std::string take() { return std::move(s_); }

 private:
  std::string s_;
};

json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json vector(const JointVector& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(number(v[i]));
  return a;
}

json twist(const Twist& t) {
  json a = json::array();
  for (int i = 0; i < 6; ++i) a.push_back(number(t[i]));
  return a;
}

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

// Reading: a missing or mistyped field names itself.
const json& field(const json& j, const char* name) {
  if (!j.is_object()) throw std::runtime_error("expected a JSON object");
  const auto it = j.find(name);
  if (it == j.end()) throw std::runtime_error(std::string("missing field \"") + name + "\"");
  return *it;
}

double toNumber(const json& v, const char* name, double none = kNaN) {
  if (v.is_null()) return none;
  if (!v.is_number())
    throw std::runtime_error(std::string("field \"") + name + "\": expected a number");
  return v.get<double>();
}

double num(const json& j, const char* name, double none = kNaN) {
  return toNumber(field(j, name), name, none);
}

std::int64_t integer(const json& j, const char* name) {
  const json& v = field(j, name);
  if (!v.is_number_integer())
    throw std::runtime_error(std::string("field \"") + name + "\": expected an integer");
  return v.get<std::int64_t>();
}

bool boolean(const json& j, const char* name) {
  const json& v = field(j, name);
  if (!v.is_boolean())
    throw std::runtime_error(std::string("field \"") + name + "\": expected true or false");
  return v.get<bool>();
}

std::string text(const json& j, const char* name) {
  const json& v = field(j, name);
  if (!v.is_string())
    throw std::runtime_error(std::string("field \"") + name + "\": expected a string");
  return v.get<std::string>();
}

void joints(const json& j, const char* name, JointVector& out) {
  const json& a = field(j, name);
  if (!a.is_array() || a.size() > static_cast<std::size_t>(kMaxJoints))
    throw std::runtime_error(std::string("field \"") + name + "\": expected an array of joints");
  out.resize(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i)
    out[static_cast<Eigen::Index>(i)] = toNumber(a[i], name);
}

template <class E>
E enumValue(const json& j, const char* name, int count) {
  const std::string s = text(j, name);
  for (int i = 0; i < count; ++i)
    if (toString(static_cast<E>(i)) == s) return static_cast<E>(i);
  throw std::runtime_error(std::string("field \"") + name + "\": unknown value \"" + s + "\"");
}

void copyText(char* out, std::size_t n, const std::string& s) {
  std::snprintf(out, n, "%s", s.c_str());
}

constexpr std::array<std::string_view, 4> kBackendStateNames{"disconnected", "connecting", "ready",
                                                             "fault"};

std::string_view frameName(ControlFrame::Kind k) {
  switch (k) {
    case ControlFrame::Kind::Base:
      return "base";
    case ControlFrame::Kind::Tool:
      return "tool";
    case ControlFrame::Kind::User:
      return "user";
  }
  return "?";
}

json poseJson(const Pose& p) {
  const Eigen::Quaterniond q(p.rotation());
  return {{"position",
           {{"x", p.translation().x()}, {"y", p.translation().y()}, {"z", p.translation().z()}}},
          {"orientation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
}

const char* twistNames[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};

// "jog_cartesian in tool: vz 0.25 wx -0.1"
std::string jogSummary(const CommandRecord& c, const Manipulator& m) {
  std::string s(toString(c.kind));
  char part[96];
  if (c.kind == CommandRecord::Kind::JogCartesian) {
    s += " in ";
    s += frameName(c.jog.frame.kind);
    s += ":";
    bool any = false;
    for (int i = 0; i < 6; ++i) {
      if (c.jog.twist[i] == 0.0) continue;
      std::snprintf(part, sizeof part, " %s %.6g", twistNames[i], c.jog.twist[i]);
      s += part;
      any = true;
    }
    if (!any) s += " zero";
    return s;
  }
  const auto& names = c.kind == CommandRecord::Kind::JogVirtual ? m.virtualNames() : m.realNames();
  const int j = c.jog.joint;
  const std::string name = j >= 0 && j < static_cast<int>(names.size())
                               ? names[static_cast<std::size_t>(j)]
                               : std::to_string(j);
  std::snprintf(part, sizeof part, " %s: %.6g", name.c_str(), c.jog.jointRate);
  return s + part;
}

}  // namespace

std::string_view backendStateName(BackendState s) {
  return detail::nameOf(s, kBackendStateNames);
}

std::string encodeJoints(const CycleRecord& r) {
  const RuntimeSnapshot& s = r.state;
  Out o(64 + 24 * static_cast<std::size_t>(s.phi.size() + 2 * s.realMeasured.size()));
  o.key(R"({"cycle":)").integer(static_cast<long long>(s.cycle));
  o.key(R"(,"time":)").num(s.time);
  o.key(R"(,"phi":)").vec(s.phi);
  o.key(R"(,"real_commanded":)").vec(s.realCommanded);
  o.key(R"(,"real_measured":)").vec(s.realMeasured);
  return o.raw("}").take();
}

std::string encodePose(const CycleRecord& r) {
  const RuntimeSnapshot& s = r.state;
  const Eigen::Quaterniond q(s.pose.rotation());
  const auto& p = s.pose.translation();
  Out o(256);
  o.key(R"({"timestamp":{"sec":)").integer(r.timeNs / 1000000000);
  o.key(R"(,"nsec":)").integer(r.timeNs % 1000000000);
  o.key(R"(},"frame_id":"B","pose":{"position":{"x":)").num(p.x());
  o.key(R"(,"y":)").num(p.y());
  o.key(R"(,"z":)").num(p.z());
  o.key(R"(},"orientation":{"x":)").num(q.x());
  o.key(R"(,"y":)").num(q.y());
  o.key(R"(,"z":)").num(q.z());
  o.key(R"(,"w":)").num(q.w());
  o.key(R"(}},"cycle":)").integer(static_cast<long long>(s.cycle));
  return o.raw("}").take();
}

std::string encodeStatus(const CycleRecord& r) {
  const RuntimeSnapshot& s = r.state;
  Out o(768);
  o.key(R"({"cycle":)").integer(static_cast<long long>(s.cycle));
  o.key(R"(,"time":)").num(s.time);
  o.key(R"(,"mode":)").str(toString(s.mode));
  o.key(R"(,"fault":{"kind":)").str(toString(s.fault));
  o.key(R"(,"text":)").str(s.faultText);
  o.key(R"(},"estop":)").boolean(s.estop);
  o.key(R"(,"connected":)").boolean(s.connected);
  o.key(R"(,"backend_state":)").str(backendStateName(s.backendState));
  o.key(R"(,"paused":)").boolean(s.paused);
  o.key(R"(,"jog_active":)").boolean(s.jogActive);
  o.key(R"(,"sigma_min":)").num(s.sigmaMin);
  o.key(R"(,"condition_number":)").num(s.conditionNumber);
  o.key(R"(,"singular":)").boolean(s.singular);
  o.key(R"(,"unfollowable":)").twist(s.unfollowable);
  o.key(R"(,"limit":{"joint":)").integer(s.limitJoint);
  o.key(R"(,"at_max":)").boolean(s.limitAtMax);
  o.key(R"(},"clearance":{"distance":)").num(s.clearance);
  o.key(R"(,"member":)").integer(s.clearanceMember);
  o.key(R"(,"obstacle":)").integer(s.clearanceObstacle);
  o.key(R"(,"binding_member":)").integer(s.bindingMember);
  o.key(R"(,"binding_obstacle":)").integer(s.bindingObstacle);
  o.key(R"(},"speed_override":)").num(s.speedOverride);
  o.key(R"(,"recovery_joint":)").integer(s.recoveryJoint);
  o.key(R"(,"recoverable_joint":)").integer(s.recoverableJoint);
  o.key(R"(,"program":{"index":)").integer(s.programIndex);
  o.key(R"(,"size":)").integer(s.programSize);
  o.key(R"(,"dwelling":)").boolean(s.dwelling);
  o.key(R"(},"overruns":)").integer(static_cast<long long>(s.overruns));
  o.key(R"(,"cycle_period":)").num(r.period);
  o.key(R"(,"cycle_work":)").num(r.work);
  return o.raw("}").take();
}

std::string encodeEvent(const Event& e) {
  const json j{{"time", e.time},
               {"cycle", e.cycle},
               {"severity", toString(e.severity)},
               {"kind", toString(e.kind)},
               {"text", e.text}};
  return text(j);
}

std::string encodeCommand(const CommandRecord& c, const Manipulator& m) {
  using K = CommandRecord::Kind;
  json j{{"time", seconds(c.timeNs)}, {"cycle", c.cycle}, {"kind", toString(c.kind)}};
  std::string summary(toString(c.kind));
  char part[160];
  switch (c.kind) {
    case K::JogCartesian:
      j["frame"] = frameName(c.jog.frame.kind);
      if (c.jog.frame.kind == ControlFrame::Kind::User)
        j["frame_pose"] = poseJson(c.jog.frame.pose);
      j["twist"] = twist(c.jog.twist);
      summary = jogSummary(c, m);
      break;
    case K::JogVirtual:
    case K::JogReal:
      j["joint"] = c.jog.joint;
      j["rate"] = number(c.jog.jointRate);
      summary = jogSummary(c, m);
      break;
    case K::MoveTo: {
      const MoveTarget& t = c.target;
      const char* kind = t.kind == MoveTarget::Kind::Virtual ? "virtual"
                         : t.kind == MoveTarget::Kind::Real  ? "real"
                                                             : "cartesian";
      j["target"] = {{"kind", kind}, {"speed", t.speed}};
      if (t.kind == MoveTarget::Kind::Cartesian) {
        j["target"]["pose"] = poseJson(t.pose);
        j["target"]["frame"] = frameName(t.frame.kind);
        const auto& p = t.pose.translation();
        std::snprintf(part, sizeof part, " cartesian to (%.4g, %.4g, %.4g) in %s", p.x(), p.y(),
                      p.z(), std::string(frameName(t.frame.kind)).c_str());
      } else {
        j["target"]["joints"] = vector(t.joints);
        std::snprintf(part, sizeof part, " %s joints, speed %.3g", kind, t.speed);
      }
      summary += part;
      break;
    }
    case K::PlayProgram:
      j["program"] = {{"name", c.program},
                      {"first", c.first},
                      {"waypoints", c.size},
                      {"single_step", c.singleStep}};
      std::snprintf(part, sizeof part, " \"%s\" from waypoint %zu%s", c.program, c.first + 1,
                    c.singleStep ? ", single step" : "");
      summary += part;
      break;
    case K::SpeedOverride:
      j["fraction"] = c.value;
      std::snprintf(part, sizeof part, " %.0f %%", c.value * 100.0);
      summary += part;
      break;
    case K::Recover:
      j["joint"] = c.joint;
      if (c.joint >= 0 && c.joint < m.realDof())
        summary += " " + m.realNames()[static_cast<std::size_t>(c.joint)];
      break;
    case K::Cell:
      j["obstacles"] = c.obstacles;
      j["clearance"] = c.value;
      std::snprintf(part, sizeof part, ": %zu obstacle(s), clearance %.3g in", c.obstacles,
                    c.value);
      summary += c.obstacles ? part : ": none (check off)";
      break;
    case K::Enable:
    case K::Disable:
    case K::Reset:
    case K::Stop:
    case K::EStop:
      break;
  }
  j["summary"] = summary;
  return text(j);
}

std::string encodeNote(std::int64_t timeNs, std::uint64_t cycle, const std::string& kind,
                       const std::string& fields) {
  json j = json::object();
  if (!fields.empty()) {
    json f = json::parse(fields, nullptr, false);
    if (f.is_object())
      j = std::move(f);
    else
      j["text"] = fields;
  }
  std::string summary = kind;
  for (const auto& [k, v] : j.items()) {
    if (v.is_structured()) continue;  // a whole cell: the message has it, the summary its count
    summary += " " + k + " " + (v.is_string() ? v.get<std::string>() : text(v));
  }
  j["time"] = seconds(timeNs);
  j["cycle"] = cycle;
  j["kind"] = kind;
  j["summary"] = summary;
  return text(j);
}

std::string encodeLoop(const LoopStatistics& s, std::int64_t timeNs, std::uint64_t cycle) {
  const json j{{"time", seconds(timeNs)},
               {"cycle", cycle},
               {"nominal_period", s.nominalPeriod},
               {"cycles", s.cycles},
               {"overruns", s.overruns},
               {"period_p50", s.periodP50},
               {"period_p99", s.periodP99},
               {"period_max", s.periodMax},
               {"exec_p50", s.execP50},
               {"exec_p99", s.execP99},
               {"exec_max", s.execMax},
               {"dropped_events", s.droppedEvents},
               {"dropped_records", s.droppedRecords}};
  return text(j);
}

std::string encodeRuntimeConfig(const RuntimeConfig& c) {
  const json j{{"period", c.period},
               {"deadman_timeout", c.deadmanTimeout},
               {"following_error_length", c.followingErrorLength},
               {"following_error_angle", c.followingErrorAngle},
               {"following_error_cycles", c.followingErrorCycles},
               {"feedback_missing_cycles", c.feedbackMissingCycles},
               {"connect_timeout", c.connectTimeout},
               {"max_real_length_rate", c.maxRealLengthRate},
               {"max_real_angle_rate", c.maxRealAngleRate},
               {"measurement_tolerance_length", c.measurementToleranceLength},
               {"measurement_tolerance_angle", c.measurementToleranceAngle},
               {"recovery_margin_length", c.recoveryMarginLength},
               {"recovery_margin_angle", c.recoveryMarginAngle},
               {"recovery_length_rate", c.recoveryLengthRate},
               {"recovery_angle_rate", c.recoveryAngleRate},
               {"overrun_fault_cycles", c.overrunFaultCycles},
               {"max_jog_linear_rate", c.maxJogLinearRate},
               {"max_jog_angular_rate", c.maxJogAngularRate},
               {"model", c.model == VirtualModel::Exact ? "exact" : "paper"},
               {"realtime_priority", c.realtimePriority}};
  return text(j);
}

// ---- reading ------------------------------------------------------------------------------

void decodeJoints(const json& j, RuntimeSnapshot& s) {
  s.cycle = static_cast<std::uint64_t>(integer(j, "cycle"));
  s.time = num(j, "time");
  joints(j, "phi", s.phi);
  joints(j, "real_commanded", s.realCommanded);
  joints(j, "real_measured", s.realMeasured);
}

void decodePose(const json& j, RuntimeSnapshot& s) {
  const json& pose = field(j, "pose");
  const json& p = field(pose, "position");
  const json& o = field(pose, "orientation");
  Eigen::Quaterniond q(num(o, "w"), num(o, "x"), num(o, "y"), num(o, "z"));
  if (!(q.norm() > 0.5)) throw std::runtime_error("field \"orientation\": not a unit quaternion");
  q.normalize();
  s.pose = Pose::Identity();
  s.pose.linear() = q.toRotationMatrix();
  s.pose.translation() = Eigen::Vector3d(num(p, "x"), num(p, "y"), num(p, "z"));
}

void decodeStatus(const json& j, RuntimeSnapshot& s) {
  s.cycle = static_cast<std::uint64_t>(integer(j, "cycle"));
  s.time = num(j, "time");
  s.mode = enumValue<Mode>(j, "mode", kModeCount);
  const json& f = field(j, "fault");
  s.fault = enumValue<FaultKind>(f, "kind", detail::countUpTo(FaultKind::Overrun));
  copyText(s.faultText, sizeof s.faultText, text(f, "text"));
  s.estop = boolean(j, "estop");
  s.connected = boolean(j, "connected");
  const std::string state = text(j, "backend_state");
  s.backendState = BackendState::Disconnected;
  bool known = false;
  for (std::size_t i = 0; i < kBackendStateNames.size(); ++i) {
    if (kBackendStateNames[i] == state) {
      s.backendState = static_cast<BackendState>(i);
      known = true;
    }
  }
  if (!known) throw std::runtime_error("field \"backend_state\": unknown value \"" + state + "\"");
  s.paused = boolean(j, "paused");
  s.jogActive = boolean(j, "jog_active");
  s.sigmaMin = num(j, "sigma_min");
  s.conditionNumber = num(j, "condition_number");
  s.singular = boolean(j, "singular");
  const json& u = field(j, "unfollowable");
  if (!u.is_array() || u.size() != 6)
    throw std::runtime_error("field \"unfollowable\": expected 6 numbers");
  for (int i = 0; i < 6; ++i)
    s.unfollowable[i] = toNumber(u[static_cast<std::size_t>(i)], "unfollowable");
  const json& limit = field(j, "limit");
  s.limitJoint = static_cast<int>(integer(limit, "joint"));
  s.limitAtMax = boolean(limit, "at_max");
  const json& c = field(j, "clearance");
  s.clearance = num(c, "distance", kInf);
  s.clearanceMember = static_cast<int>(integer(c, "member"));
  s.clearanceObstacle = static_cast<int>(integer(c, "obstacle"));
  s.bindingMember = static_cast<int>(integer(c, "binding_member"));
  s.bindingObstacle = static_cast<int>(integer(c, "binding_obstacle"));
  s.speedOverride = num(j, "speed_override");
  s.recoveryJoint = static_cast<int>(integer(j, "recovery_joint"));
  s.recoverableJoint = static_cast<int>(integer(j, "recoverable_joint"));
  const json& p = field(j, "program");
  s.programIndex = static_cast<int>(integer(p, "index"));
  s.programSize = static_cast<int>(integer(p, "size"));
  s.dwelling = boolean(p, "dwelling");
  s.overruns = static_cast<std::uint64_t>(integer(j, "overruns"));
}

Event decodeEvent(const json& j) {
  Event e;
  e.time = num(j, "time");
  e.cycle = static_cast<std::uint64_t>(integer(j, "cycle"));
  e.severity = enumValue<Severity>(j, "severity", detail::countUpTo(Severity::Error));
  e.kind = enumValue<EventKind>(j, "kind", detail::countUpTo(EventKind::Recording));
  copyText(e.text, sizeof e.text, text(j, "text"));
  return e;
}

RecordedCommand decodeCommand(const json& j, const std::string& raw) {
  RecordedCommand c;
  c.time = num(j, "time");
  c.cycle = static_cast<std::uint64_t>(integer(j, "cycle"));
  c.kind = text(j, "kind");
  c.summary = text(j, "summary");
  c.json = raw;
  return c;
}

LoopStatistics decodeLoop(const json& j) {
  LoopStatistics s;
  s.nominalPeriod = num(j, "nominal_period");
  s.cycles = static_cast<std::uint64_t>(integer(j, "cycles"));
  s.overruns = static_cast<std::uint64_t>(integer(j, "overruns"));
  s.periodP50 = num(j, "period_p50");
  s.periodP99 = num(j, "period_p99");
  s.periodMax = num(j, "period_max");
  s.execP50 = num(j, "exec_p50");
  s.execP99 = num(j, "exec_p99");
  s.execMax = num(j, "exec_max");
  s.droppedEvents = static_cast<std::uint64_t>(integer(j, "dropped_events"));
  s.droppedRecords = static_cast<std::uint64_t>(integer(j, "dropped_records"));
  return s;
}

}  // namespace vgt::recording
