#include "vgt/can/can_config.hpp"

#include "json_reader.hpp"
#include "vgt/config.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

namespace vgt::can {

namespace {
constexpr double kInt32Lo = std::numeric_limits<std::int32_t>::min(),
                 kInt32Hi = std::numeric_limits<std::int32_t>::max();
std::int32_t toInt32(double c) {
  if (std::isnan(c)) return 0;
  return static_cast<std::int32_t>(std::clamp(c, kInt32Lo, kInt32Hi));
}
}  // namespace

std::int32_t AxisConfig::measuredCounts(double position) const {
  return toInt32(std::round((position - offset) * countsPerUnit * direction));
}

AxisConfig::CountRange AxisConfig::countLimits() const {
  // In counts the limits may swap (direction -1). ceil/floor put both ends inside the range;
  // the millionth of a count absorbs the rounding of the multiplication itself, so that a
  // limit that is a whole count (1 deg at 10000 counts/deg) is that count.
  constexpr double kRoundoff = 1e-6;
  const double a = (minPosition - offset) * countsPerUnit * direction;
  const double b = (maxPosition - offset) * countsPerUnit * direction;
  return {toInt32(std::ceil(std::min(a, b) - kRoundoff)),
          toInt32(std::floor(std::max(a, b) + kRoundoff))};
}

std::int32_t AxisConfig::toCounts(double position) const {
  const CountRange r = countLimits();
  // NaN holds the innermost count at the lower limit rather than leaving the range.
  const double c =
      std::isnan(position) ? r.lo : std::round((position - offset) * countsPerUnit * direction);
  return static_cast<std::int32_t>(
      std::clamp(c, static_cast<double>(r.lo), static_cast<double>(r.hi)));
}

double AxisConfig::fromCounts(std::int32_t counts) const {
  return offset + direction * static_cast<double>(counts) / countsPerUnit;
}

const AxisConfig* CanConfig::axisOfNode(int nodeId) const {
  for (const auto& a : axes)
    if (a.nodeId == nodeId) return &a;
  return nullptr;
}

namespace {

using nlohmann::json;

using detail::JsonReader;
std::string fmt(double d) {
  return JsonReader::fmt(d);
}

// The core loader's reader (file, JSON pointer, reason), with defaults for absent fields:
// every timing and scaling field of hardware.can is optional.
struct Reader : detail::JsonReader {
  using JsonReader::JsonReader;
  using JsonReader::number;
  using JsonReader::positive;
  using JsonReader::string;

  double number(const json& obj, const std::string& path, const char* key, double fallback) const {
    if (!obj.contains(key)) return fallback;
    const json& v = obj.at(key);
    if (!v.is_number())
      fail(path + "/" + key, std::string("expected a number, found ") + v.type_name());
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path + "/" + key, "expected a finite number");
    return d;
  }
  double positive(const json& obj, const std::string& path, const char* key,
                  double fallback) const {
    const double d = number(obj, path, key, fallback);
    if (!(d > 0.0)) fail(path + "/" + key, "must be positive, found " + fmt(d));
    return d;
  }
  // In (0, hi]: positive, finite and physically plausible.
  double bounded(const json& obj, const std::string& path, const char* key, double fallback,
                 double hi, const char* unit) const {
    const double d = positive(obj, path, key, fallback);
    if (d > hi)
      fail(path + "/" + key, "must be in (0, " + fmt(hi) + "] " + unit + ", found " + fmt(d));
    return d;
  }
  int integer(const json& obj, const std::string& path, const char* key, int fallback, int lo,
              int hi) const {
    if (!obj.contains(key)) return fallback;
    const json& v = obj.at(key);
    if (!v.is_number_integer())
      fail(path + "/" + key, std::string("expected an integer, found ") + v.type_name());
    const auto i = v.get<long long>();
    if (i < lo || i > hi) {
      fail(path + "/" + key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                 "], found " + std::to_string(i));
    }
    return static_cast<int>(i);
  }
  std::string string(const json& obj, const std::string& path, const char* key,
                     const std::string& fallback, bool required = false) const {
    if (!obj.contains(key)) {
      if (required) fail(path + "/" + key, "required field is missing");
      return fallback;
    }
    const json& v = obj.at(key);
    if (!v.is_string())
      fail(path + "/" + key, std::string("expected a string, found ") + v.type_name());
    return v.get<std::string>();
  }
};

// Fill the limits and check that the joint's whole range fits the drive's 32-bit counts.
void finishAxis(const Reader& r, const std::string& path, const Manipulator& m, AxisConfig& a) {
  a.minPosition = m.realMin()[a.jointIndex];
  a.maxPosition = m.realMax()[a.jointIndex];
  for (double p : {a.minPosition, a.maxPosition}) {
    const double c = std::abs((p - a.offset) * a.countsPerUnit);
    if (c > 2.0e9)
      r.fail(path + "/counts_per_unit", "joint " + a.joint + " at its limit would need " + fmt(c) +
                                            " counts, beyond the drive's 32-bit position");
  }
  // A count coarser than the limit tolerance would put the nearest count to a limit outside it.
  const double maxCount = a.angle ? kMaxCountAngle : kMaxCountLength;
  if (a.countSize() > maxCount * (1.0 + 1e-12)) {
    const double shown = a.angle ? radToDeg(a.countSize()) : a.countSize();
    r.fail(path + "/counts_per_unit", "one count is " + fmt(shown) + (a.angle ? " deg" : " in") +
                                          ", coarser than the " +
                                          (a.angle ? "0.01 deg" : "0.001 in") + " the limits need");
  }
  const AxisConfig::CountRange cr = a.countLimits();
  if (cr.lo > cr.hi)
    r.fail(path + "/counts_per_unit", "no whole count lies inside the limits of joint " + a.joint);
  // The 0x6065 window is a u32 count: the window must be a few counts and far from overflow.
  const double window = a.followingError * a.countsPerUnit;
  if (window < 2.0 || window > 1.0e9) {
    r.fail(path + "/following_error", "is " + fmt(window) + " counts; must be in [2, 1e9] counts");
  }
}

void checkTiming(const Reader& r, const std::string& path, const CanConfig& c) {
  const double periodMs = 1000.0 / c.controlRateHz;
  if (c.heartbeatTimeoutMs < 2.0 * periodMs) {
    r.fail(path + "/heartbeat_timeout_ms", "must be at least two control periods (" +
                                               fmt(2.0 * periodMs) + " ms), found " +
                                               std::to_string(c.heartbeatTimeoutMs));
  }
  if (c.heartbeatTimeoutMs <= c.heartbeatProducerMs) {
    r.fail(path + "/heartbeat_timeout_ms", "must exceed heartbeat_producer_ms (" +
                                               std::to_string(c.heartbeatProducerMs) +
                                               "), or every heartbeat would be late");
  }
}

}  // namespace

CanConfig defaultCanConfig(const Manipulator& m) {
  CanConfig c;
  const Reader r("default CAN configuration");
  for (int k = 0; k < m.realDof(); ++k) {
    AxisConfig a;
    a.joint = m.realNames()[static_cast<std::size_t>(k)];
    a.jointIndex = k;
    a.nodeId = k + 1;
    const bool angle = m.realIsAngle(k);
    a.angle = angle;
    a.countsPerUnit = angle ? 10000.0 * 180.0 / std::numbers::pi : 10000.0;
    a.followingError = angle ? degToRad(2.0) : 0.25;
    a.maxVelocity = angle ? kServoAngleRateLimit : kServoLengthRateLimit;
    finishAxis(r, "", m, a);
    c.axes.push_back(a);
  }
  if (m.realDof() > 127) r.fail("", "more than 127 real joints do not fit one CANopen network");
  return c;
}

CanConfig parseCanConfig(const std::string& text, const std::string& source, const Manipulator& m) {
  const Reader r(source);
  const json doc = r.parse(text);
  r.object(doc, "");
  if (!doc.contains("hardware"))
    r.fail("/hardware", "required field is missing (no hardware section)");
  const json& hw = r.object(doc.at("hardware"), "/hardware");
  if (!hw.contains("can")) r.fail("/hardware/can", "required field is missing (no CAN section)");
  const std::string p = "/hardware/can";
  const json& s = r.object(hw.at("can"), p);
  r.onlyKeys(
      s, p,
      {"plugin", "interface", "bitrate", "set_bitrate", "control_rate_hz", "heartbeat_producer_ms",
       "heartbeat_timeout_ms", "sdo_timeout_ms", "feedback_missing_cycles",
       "following_error_cycles", "enable_timeout_ms", "realtime_priority", "nodes"});
  CanConfig c;
  c.plugin = r.string(s, p, "plugin", c.plugin);
  c.interface = r.string(s, p, "interface", c.interface);
  c.bitrate = r.integer(s, p, "bitrate", c.bitrate, 10000, 1000000);
  if (s.contains("set_bitrate")) {
    if (!s.at("set_bitrate").is_boolean())
      r.fail(p + "/set_bitrate",
             std::string("expected a boolean, found ") + s.at("set_bitrate").type_name());
    c.setBitrate = s.at("set_bitrate").get<bool>();
  }
  c.controlRateHz = r.positive(s, p, "control_rate_hz", c.controlRateHz);
  // Below 10 Hz a SYNC period is longer than every supervision window.
  if (c.controlRateHz < 10.0)
    r.fail(p + "/control_rate_hz", "must be at least 10 Hz, found " + fmt(c.controlRateHz));
  // The SYNC timer has millisecond-class resolution; above 1 kHz it cannot keep the period.
  if (c.controlRateHz > 1000.0)
    r.fail(p + "/control_rate_hz", "must not exceed 1000 Hz, found " + fmt(c.controlRateHz));
  c.heartbeatProducerMs = r.integer(s, p, "heartbeat_producer_ms", c.heartbeatProducerMs, 1, 1000);
  c.heartbeatTimeoutMs = r.integer(s, p, "heartbeat_timeout_ms", c.heartbeatTimeoutMs, 2, 5000);
  c.sdoTimeoutMs = r.integer(s, p, "sdo_timeout_ms", c.sdoTimeoutMs, 1, 5000);
  c.feedbackMissingCycles =
      r.integer(s, p, "feedback_missing_cycles", c.feedbackMissingCycles, 1, 100);
  c.followingErrorCycles =
      r.integer(s, p, "following_error_cycles", c.followingErrorCycles, 1, 100);
  c.enableTimeoutMs = r.integer(s, p, "enable_timeout_ms", c.enableTimeoutMs, 10, 60000);
  c.realtimePriority = r.integer(s, p, "realtime_priority", c.realtimePriority, 0, 99);
  checkTiming(r, p, c);

  if (!s.contains("nodes")) r.fail(p + "/nodes", "required field is missing");
  const json& nodes = s.at("nodes");
  if (!nodes.is_array())
    r.fail(p + "/nodes", std::string("expected an array, found ") + nodes.type_name());
  std::vector<AxisConfig> byJoint(static_cast<std::size_t>(m.realDof()));
  std::set<int> ids;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::string np = p + "/nodes/" + std::to_string(i);
    const json& n = r.object(nodes[i], np);
    r.onlyKeys(n, np,
               {"joint", "node_id", "counts_per_unit", "direction", "offset", "following_error",
                "max_velocity", "time_constant_ms"});
    AxisConfig a;
    a.joint = r.string(n, np, "joint", "", true);
    a.jointIndex = m.realIndex(a.joint);
    if (a.jointIndex < 0) {
      std::string names;
      for (const auto& nm : m.realNames()) names += (names.empty() ? "" : ", ") + nm;
      r.fail(np + "/joint",
             "no real joint '" + a.joint + "' in " + m.name() + " (real joints: " + names + ")");
    }
    if (byJoint[static_cast<std::size_t>(a.jointIndex)].jointIndex >= 0) {
      r.fail(np + "/joint", "joint " + a.joint + " already has a node");
    }
    if (!n.contains("node_id")) r.fail(np + "/node_id", "required field is missing");
    a.nodeId = r.integer(n, np, "node_id", 0, 1, 127);
    if (!ids.insert(a.nodeId).second)
      r.fail(np + "/node_id", "node id " + std::to_string(a.nodeId) + " is used twice");
    const bool angle = m.realIsAngle(a.jointIndex);
    a.angle = angle;
    // The description is in inches and degrees; the core works in inches and radians.
    const double toCore = angle ? degToRad(1.0) : 1.0;
    a.countsPerUnit = r.positive(n, np, "counts_per_unit", 10000.0) / toCore;
    a.direction = r.integer(n, np, "direction", 1, -1, 1);
    if (a.direction == 0) r.fail(np + "/direction", "must be 1 or -1, found 0");
    a.offset = r.number(n, np, "offset", 0.0) * toCore;
    a.followingError = r.bounded(n, np, "following_error", angle ? 2.0 : 0.25, angle ? 45.0 : 10.0,
                                 angle ? "deg" : "in") *
                       toCore;
    // The description is in in/s or deg/s; the defaults are the sim backend's servo.
    a.maxVelocity = n.contains("max_velocity")
                        ? r.bounded(n, np, "max_velocity", 0.0, angle ? 720.0 : 100.0,
                                    angle ? "deg/s" : "in/s") *
                              toCore
                        : (angle ? kServoAngleRateLimit : kServoLengthRateLimit);
    a.timeConstant =
        r.bounded(n, np, "time_constant_ms", kServoTimeConstant * 1000.0, 10000.0, "ms") / 1000.0;
    finishAxis(r, np, m, a);
    byJoint[static_cast<std::size_t>(a.jointIndex)] = a;
  }
  for (int k = 0; k < m.realDof(); ++k) {
    if (byJoint[static_cast<std::size_t>(k)].jointIndex < 0) {
      r.fail(p + "/nodes", "real joint " + m.realNames()[static_cast<std::size_t>(k)] +
                               " has no node (every real joint needs one)");
    }
  }
  c.axes = std::move(byJoint);
  return c;
}

CanConfig loadCanConfig(const std::string& nameOrPath, const Manipulator& m) {
  std::string text = builtinConfigText(nameOrPath);
  std::string source = "built-in config '" + nameOrPath + "'";
  if (text.empty()) {
    text = detail::readTextFile(nameOrPath);
    source = nameOrPath;
  }
  // A description without a CAN section runs on the documented defaults.
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_object() && !(doc.contains("hardware") && doc.at("hardware").is_object() &&
                           doc.at("hardware").contains("can"))) {
    return defaultCanConfig(m);
  }
  return parseCanConfig(text, source, m);
}

}  // namespace vgt::can
