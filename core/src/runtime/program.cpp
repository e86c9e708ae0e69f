#include "vgt/runtime/program.hpp"

#include "../json_reader.hpp"
#include "vgt/atomic_file.hpp"
#include "vgt/input_file.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

namespace vgt {

ProgramError::ProgramError(std::string file, std::string path, std::string reason)
    : std::runtime_error(file + ": " + (path.empty() ? std::string("/") : path) + ": " + reason),
      file_(std::move(file)),
      path_(std::move(path)),
      reason_(std::move(reason)) {}

MoveTarget Program::target(std::size_t i) const {
  const Waypoint& w = waypoints.at(i);
  MoveTarget t;
  t.kind = w.target;
  t.speed = w.speed;
  if (w.target == MoveTarget::Kind::Virtual && w.virtualJoints) t.joints = *w.virtualJoints;
  if (w.target == MoveTarget::Kind::Real && w.realJoints) t.joints = *w.realJoints;
  if (w.target == MoveTarget::Kind::Cartesian && w.pose) t.pose = *w.pose;
  return t;
}

namespace {
using nlohmann::json;

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

class Reader {
 public:
  Reader(std::string source, const Manipulator& m) : src_(std::move(source)), manipulator_(m) {}
  [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
    throw ProgramError(src_, path, reason);
  }
  const json& member(const json& o, const std::string& path, const char* key) const {
    if (!o.contains(key)) fail(path + "/" + key, "required field is missing");
    return o.at(key);
  }
  double number(const json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, std::string("expected a number, found ") + v.type_name());
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path, "expected a finite number");
    return d;
  }
  std::string string(const json& o, const std::string& path, const char* key) const {
    const json& v = member(o, path, key);
    if (!v.is_string())
      fail(path + "/" + key, std::string("expected a string, found ") + v.type_name());
    return v.get<std::string>();
  }
  void onlyKeys(const json& o, const std::string& path,
                std::initializer_list<const char*> keys) const {
    for (auto it = o.begin(); it != o.end(); ++it) {
      bool ok = false;
      for (const char* k : keys) ok = ok || it.key() == k;
      if (!ok) fail(path + "/" + it.key(), "unknown field");
    }
  }
  // A joint vector in file units (degrees for angles), returned in core units.
  JointVector joints(const json& v, const std::string& path, bool real) const {
    const int n = real ? manipulator_.realDof() : manipulator_.virtualDof();
    if (!v.is_array()) fail(path, std::string("expected an array, found ") + v.type_name());
    if (static_cast<int>(v.size()) != n)
      fail(path, "expected " + std::to_string(n) + (real ? " real" : " virtual") + " joints for " +
                     manipulator_.name() + ", found " + std::to_string(v.size()));
    JointVector q(n);
    for (int i = 0; i < n; ++i) {
      const double d = number(v[static_cast<std::size_t>(i)], path + "/" + std::to_string(i));
      const bool angle = real ? manipulator_.realIsAngle(i) : manipulator_.virtualIsAngle(i);
      q[i] = angle ? degToRad(d) : d;
    }
    return q;
  }
  Eigen::Vector3d vec3(const json& o, const std::string& path, const char* key, double bound,
                       const char* unit) const {
    const json& v = member(o, path, key);
    const std::string p = path + "/" + key;
    if (!v.is_array() || v.size() != 3) fail(p, "expected an array of 3 numbers");
    Eigen::Vector3d out;
    for (int k = 0; k < 3; ++k) {
      out[k] = number(v[static_cast<std::size_t>(k)], p + "/" + std::to_string(k));
      if (std::abs(out[k]) > bound)
        fail(p + "/" + std::to_string(k), "must lie in [" + fmt(-bound) + ", " + fmt(bound) + "] " +
                                              unit + ", found " + fmt(out[k]));
    }
    return out;
  }
  // Phi and L of one waypoint must describe the same configuration: the move goes to one of
  // them, the console shows the other.
  void checkAgree(const JointVector& needed, const JointVector& given,
                  const std::string& path) const {
    for (int j = 0; j < manipulator_.realDof(); ++j) {
      const bool a = manipulator_.realIsAngle(j);
      const double diff = std::abs(needed[j] - given[j]);
      const double tol = a ? degToRad(kWaypointJointTolerance) : kWaypointJointTolerance;
      if (!(diff <= tol)) {
        auto u = [&](double x) { return fmt(a ? radToDeg(x) : x); };
        fail(path, "the virtual joints need " +
                       manipulator_.realNames()[static_cast<std::size_t>(j)] + " = " +
                       u(needed[j]) + ", but the real joints give " + u(given[j]) + " (tolerance " +
                       fmt(kWaypointJointTolerance) + (a ? " deg)" : " in)"));
      }
    }
  }
  void checkReal(const JointVector& l, const std::string& path, const char* what) const {
    for (int j = 0; j < manipulator_.realDof(); ++j) {
      if (l[j] < manipulator_.realMin()[j] - 1e-9 || l[j] > manipulator_.realMax()[j] + 1e-9) {
        const bool a = manipulator_.realIsAngle(j);
        auto u = [&](double x) { return fmt(a ? radToDeg(x) : x); };
        fail(path, std::string(what) + " " + manipulator_.realNames()[static_cast<std::size_t>(j)] +
                       " = " + u(l[j]) + " is outside its limits [" + u(manipulator_.realMin()[j]) +
                       ", " + u(manipulator_.realMax()[j]) + "]");
      }
    }
  }

 private:
  std::string src_;
  const Manipulator& manipulator_;
};

json jointsJson(const Manipulator& m, const JointVector& q, bool real) {
  json a = json::array();
  for (int i = 0; i < q.size(); ++i)
    a.push_back((real ? m.realIsAngle(i) : m.virtualIsAngle(i)) ? radToDeg(q[i]) : q[i]);
  return a;
}

const char* targetName(MoveTarget::Kind k) {
  switch (k) {
    case MoveTarget::Kind::Virtual:
      return "virtual";
    case MoveTarget::Kind::Real:
      return "real";
    case MoveTarget::Kind::Cartesian:
      return "pose";
  }
  return "virtual";
}
}  // namespace

namespace {
Program parseProgramDocument(const std::string& text, const std::string& source,
                             const Manipulator& m) {
  Reader r(source, m);
  const detail::JsonReader jr(source);
  const json doc = jr.parse(text);
  if (!doc.is_object()) r.fail("", "expected a JSON object");
  r.onlyKeys(doc, "", {"format", "version", "name", "manipulator", "units", "waypoints"});
  if (r.string(doc, "", "format") != "vgt-program") r.fail("/format", "expected \"vgt-program\"");
  jr.version(doc, kProgramFormatVersion, "this build reads version ");
  Program p;
  p.name = doc.contains("name") ? r.string(doc, "", "name") : std::string();
  p.manipulator = r.string(doc, "", "manipulator");
  if (p.manipulator != m.name())
    r.fail("/manipulator",
           "taught on \"" + p.manipulator + "\", but the manipulator is \"" + m.name() + "\"");
  if (doc.contains("units")) {
    const json& u = doc["units"];
    if (!u.is_object()) r.fail("/units", "expected an object");
    r.onlyKeys(u, "/units", {"length", "angle"});
    if (u.contains("length") && r.string(u, "/units", "length") != "in")
      r.fail("/units/length", "only \"in\" is supported");
    if (u.contains("angle") && r.string(u, "/units", "angle") != "deg")
      r.fail("/units/angle", "only \"deg\" is supported");
  }
  const json& wps = r.member(doc, "", "waypoints");
  if (!wps.is_array())
    r.fail("/waypoints", std::string("expected an array, found ") + wps.type_name());
  JointVector real;
  for (std::size_t i = 0; i < wps.size(); ++i) {
    const std::string path = "/waypoints/" + std::to_string(i);
    const json& w = wps[i];
    if (!w.is_object()) r.fail(path, "expected an object");
    r.onlyKeys(w, path, {"name", "virtual", "phi", "real", "pose", "target", "speed", "dwell"});
    Waypoint wp;
    wp.name = w.contains("name") ? r.string(w, path, "name") : "P" + std::to_string(i + 1);
    // "phi" is what the console's own files called Phi before the console and the runtime
    // shared this format; such files are version 1 too, so they load as they are.
    if (w.contains("virtual") && w.contains("phi"))
      r.fail(path + "/phi", "\"phi\" is the old name of \"virtual\"; give one of them, not both");
    const char* phiKey = w.contains("phi") ? "phi" : "virtual";
    if (w.contains(phiKey)) {
      const std::string where = path + "/" + phiKey;
      wp.virtualJoints = r.joints(w[phiKey], where, false);
      if (m.virtualToReal(*wp.virtualJoints, real) != KinematicsStatus::Ok)
        r.fail(where, "module inverse kinematics has no solution for these virtual joints");
      r.checkReal(real, where, "it needs");
    }
    if (w.contains("real")) {
      wp.realJoints = r.joints(w["real"], path + "/real", true);
      r.checkReal(*wp.realJoints, path + "/real", "");
      if (wp.virtualJoints) r.checkAgree(real, *wp.realJoints, path + "/real");
    }
    if (w.contains("pose")) {
      const json& pj = w["pose"];
      if (!pj.is_object()) r.fail(path + "/pose", "expected an object with xyz and rpy");
      r.onlyKeys(pj, path + "/pose", {"xyz", "rpy"});
      const Eigen::Vector3d xyz = r.vec3(pj, path + "/pose", "xyz", kMaxLength, "in");
      const Eigen::Vector3d rpy = r.vec3(pj, path + "/pose", "rpy", kMaxAngleDeg, "deg");
      Pose t = Pose::Identity();
      t.translate(xyz);
      t.rotate(Eigen::AngleAxisd(degToRad(rpy.z()), Eigen::Vector3d::UnitZ()) *
               Eigen::AngleAxisd(degToRad(rpy.y()), Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(degToRad(rpy.x()), Eigen::Vector3d::UnitX()));
      wp.pose = t;
    }
    if (w.contains("target")) {
      const std::string t = r.string(w, path, "target");
      if (t == "virtual")
        wp.target = MoveTarget::Kind::Virtual;
      else if (t == "real")
        wp.target = MoveTarget::Kind::Real;
      else if (t == "pose")
        wp.target = MoveTarget::Kind::Cartesian;
      else
        r.fail(path + "/target", "expected \"virtual\", \"real\" or \"pose\", found \"" + t + "\"");
      const bool present = (wp.target == MoveTarget::Kind::Virtual && wp.virtualJoints) ||
                           (wp.target == MoveTarget::Kind::Real && wp.realJoints) ||
                           (wp.target == MoveTarget::Kind::Cartesian && wp.pose);
      if (!present) r.fail(path + "/target", "the waypoint has no \"" + t + "\" to go to");
    } else if (wp.virtualJoints) {
      wp.target = MoveTarget::Kind::Virtual;
    } else if (wp.realJoints) {
      wp.target = MoveTarget::Kind::Real;
    } else if (wp.pose) {
      wp.target = MoveTarget::Kind::Cartesian;
    } else {
      r.fail(path, "a waypoint needs at least one of \"virtual\", \"real\" or \"pose\"");
    }
    if (w.contains("speed")) {
      wp.speed = r.number(w["speed"], path + "/speed");
      if (!(wp.speed >= kMinWaypointSpeed && wp.speed <= 1.0))
        r.fail(path + "/speed", "must lie in (0, 1], at least " + fmt(kMinWaypointSpeed) +
                                    ", found " + fmt(wp.speed));
    }
    if (w.contains("dwell")) {
      wp.dwell = r.number(w["dwell"], path + "/dwell");
      if (wp.dwell < 0.0) r.fail(path + "/dwell", "must not be negative, found " + fmt(wp.dwell));
      if (wp.dwell > kMaxDwell)
        r.fail(path + "/dwell", "must not exceed " + fmt(kMaxDwell) + " s, found " + fmt(wp.dwell));
    }
    p.waypoints.push_back(std::move(wp));
  }
  return p;
}

}  // namespace

Program parseProgram(const std::string& text, const std::string& source, const Manipulator& m) {
  try {
    return parseProgramDocument(text, source, m);
  } catch (const ConfigError& e) {
    // The core's JSON reader reports syntax, number overflow and version errors.
    throw ProgramError(e.file(), e.path(),
                       (e.path().empty() ? "not valid JSON: " : "") + e.reason());
  }
}

Program loadProgramFile(const std::string& path, const Manipulator& m) {
  const InputFile f = readInputFile(path);
  if (!f.ok()) throw ProgramError(path, "", f.error);
  return parseProgram(f.text, path, m);
}

std::string serializeProgram(const Program& p, const Manipulator& m) {
  json doc;
  doc["format"] = "vgt-program";
  doc["version"] = kProgramFormatVersion;
  doc["name"] = p.name;
  doc["manipulator"] = m.name();
  doc["units"] = {{"length", "in"}, {"angle", "deg"}};
  json wps = json::array();
  for (const Waypoint& w : p.waypoints) {
    json j;
    j["name"] = w.name;
    if (w.virtualJoints) j["virtual"] = jointsJson(m, *w.virtualJoints, false);
    if (w.realJoints) j["real"] = jointsJson(m, *w.realJoints, true);
    if (w.pose) {
      const Eigen::Vector3d rpy = rpyFromRotation(w.pose->linear());
      const Eigen::Vector3d t = w.pose->translation();
      j["pose"] = {{"xyz", {t.x(), t.y(), t.z()}},
                   {"rpy", {radToDeg(rpy[0]), radToDeg(rpy[1]), radToDeg(rpy[2])}}};
    }
    j["target"] = targetName(w.target);
    j["speed"] = w.speed;
    j["dwell"] = w.dwell;
    wps.push_back(std::move(j));
  }
  doc["waypoints"] = std::move(wps);
  return doc.dump(2) + "\n";
}

Result<> saveProgramFile(const Program& p, const Manipulator& m, const std::string& path) {
  // Validate by a round trip first: never write a file this build would refuse to load.
  // (A NaN would be written as null by the serializer and fail here.)
  const std::string text = serializeProgram(p, m);
  try {
    parseProgram(text, path, m);
  } catch (const ProgramError& e) {
    return vgt::fail(e.what());
  }
  return saveFileAtomically(path, text);
}

Waypoint teachWaypoint(std::string name, const Manipulator& m, const JointVector& phi,
                       const JointVector& real, VirtualModel model) {
  Waypoint w;
  w.name = std::move(name);
  w.virtualJoints = phi;
  w.realJoints = real;
  w.pose = m.chain(model).forward(phi);
  w.target = MoveTarget::Kind::Virtual;
  return w;
}

}  // namespace vgt
