#include "vgt/config.hpp"

#include "vgt/elements/double_octahedral_module.hpp"
#include "vgt/elements/planar_truss_module.hpp"
#include "vgt/elements/serial_joint.hpp"

#include "json_reader.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace vgt {

// Defined in the generated builtin_configs.cpp.
namespace builtin {
struct Entry {
  const char* name;
  const char* text;
};
extern const Entry kEntries[];
extern const int kEntryCount;
extern const Entry kCells[];
extern const int kCellCount;
}  // namespace builtin

ConfigError::ConfigError(std::string file, std::string path, std::string reason)
    : std::runtime_error(file + ": " + (path.empty() ? std::string("/") : path) + ": " + reason),
      file_(std::move(file)),
      path_(std::move(path)),
      reason_(std::move(reason)) {}

namespace {

using nlohmann::json;
using Reader = detail::JsonReader;

struct Limits {
  double min, max;
};

Limits readLimits(const Reader& r, const json& obj, const std::string& path, const char* key,
                  bool angle) {
  const std::string p = path + "/" + key;
  const json& l = r.object(r.member(obj, path, key), p);
  r.onlyKeys(l, p, {"min", "max"});
  const double bound = angle ? kMaxAngleDeg : kMaxLength;
  const char* unit = angle ? "deg" : "in";
  double lo = r.inRange(l, p, "min", -bound, bound, unit),
         hi = r.inRange(l, p, "max", -bound, bound, unit);
  if (lo > hi)
    r.fail(p, "limits are inverted: min " + Reader::fmt(lo) + " > max " + Reader::fmt(hi));
  if (lo == hi) r.fail(p, "the range is empty: min = max = " + Reader::fmt(lo) + " (min < max)");
  if (angle) {
    lo = degToRad(lo);
    hi = degToRad(hi);
  }
  return {lo, hi};
}

DhRow readDh(const Reader& r, const json& obj, const std::string& path) {
  const std::string p = path + "/dh";
  const json& dh = r.object(r.member(obj, path, "dh"), p);
  r.onlyKeys(dh, p, {"alpha", "a", "theta", "d"});
  DhRow row;
  const auto value = [&](const char* key, double bound, const char* unit) {
    return dh.contains(key) ? r.inRange(dh, p, key, -bound, bound, unit) : 0.0;
  };
  row.alpha = degToRad(value("alpha", kMaxAngleDeg, "deg"));
  row.a = value("a", kMaxLength, "in");
  row.theta = degToRad(value("theta", kMaxAngleDeg, "deg"));
  row.d = value("d", kMaxLength, "in");
  return row;
}

Pose readPlacement(const Reader& r, const json& obj, const std::string& path) {
  if (obj.contains("dh")) {
    if (obj.contains("xyz") || obj.contains("rpy"))
      r.fail(path, "give either dh or xyz/rpy, not both");
    return dhTransform(readDh(r, obj, path));
  }
  Eigen::Vector3d rpy = r.vector3(obj, path, "rpy", kMaxAngleDeg, "deg");
  for (int k = 0; k < 3; ++k) rpy[k] = degToRad(rpy[k]);
  return xyzRpyTransform(r.vector3(obj, path, "xyz", kMaxLength, "in"), rpy);
}

void checkDoubleOctahedral(const Reader& r, const std::string& path,
                           const DoubleOctahedralModule& m) {
  const auto& p = m.params();
  if (p.L <= 0.5 * p.L0) {
    r.fail(path + "/L", "longerons of " + Reader::fmt(p.L) +
                            " cannot reach the mid node over a base side of " + Reader::fmt(p.L0) +
                            " (need L > L0/2)");
  }
  for (const char* key : {"L_MIN", "L_MAX"}) {
    const double batten = std::string(key) == "L_MIN" ? p.Lmin : p.Lmax;
    const double rr = m.straightExtension(batten);
    double phi[3] = {0.0, 0.0, rr}, real[3];
    if (!std::isfinite(rr) || rr <= p.S / 2.0 ||
        m.inverseKinematics(phi, real, nullptr) != KinematicsStatus::Ok) {
      r.fail(path + "/" + key, "a straight module with battens of " + Reader::fmt(batten) +
                                   " cannot be assembled with L0 = " + Reader::fmt(p.L0) +
                                   ", L = " + Reader::fmt(p.L) + ", S = " + Reader::fmt(p.S));
    }
  }
}

void checkPlanar(const Reader& r, const std::string& path, const PlanarTrussParams& p) {
  // A straight module has L1 = L2 = x and the diagonal sqrt(x^2 + L0^2); some x must fit.
  const double xmax = p.Lmax * p.Lmax - p.L0 * p.L0;
  if (xmax <= 0.0 || std::sqrt(xmax) < p.Lmin) {
    r.fail(path + "/L_MAX",
           "no straight configuration fits the limits: the diagonal sqrt(x^2 + L0^2) exceeds L_MAX "
           "= " +
               Reader::fmt(p.Lmax) + " for every x >= L_MIN = " + Reader::fmt(p.Lmin));
  }
}

TaskSelection readTask(const Reader& r, const json& tool, const std::string& path) {
  if (!tool.contains("controlled")) return TaskSelection{0x3F};
  const std::string p = path + "/controlled";
  const json& list = r.array(tool.at("controlled"), p);
  static const char* names[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  TaskSelection t{0};
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string ip = p + "/" + std::to_string(i);
    if (!list[i].is_string())
      r.fail(ip, std::string("expected a string, found ") + list[i].type_name());
    const std::string s = list[i].get<std::string>();
    int k = 0;
    while (k < 6 && s != names[k]) ++k;
    if (k == 6) r.fail(ip, "unknown component '" + s + "' (expected vx, vy, vz, wx, wy or wz)");
    if (t.mask & (1U << k)) r.fail(ip, "component '" + s + "' is listed twice");
    t.mask |= 1U << k;
  }
  if (t.mask == 0) r.fail(p, "at least one component must be controlled");
  return t;
}

}  // namespace

std::unique_ptr<Manipulator> parseManipulator(const std::string& text, const std::string& source) {
  Reader r(source);
  const json doc = r.parse(text);
  r.object(doc, "");
  r.onlyKeys(doc, "",
             {"format", "version", "name", "description", "units", "chain", "tool", "start",
              "hardware", "cell"});
  if (r.string(doc, "", "format") != "vgt-manipulator")
    r.fail("/format", "expected \"vgt-manipulator\"");
  r.version(doc, kConfigFormatVersion);
  const std::string name = r.string(doc, "", "name");
  r.inchesAndDegrees(doc);

  const json& chain = r.array(r.member(doc, "", "chain"), "/chain");
  if (chain.empty()) r.fail("/chain", "the chain has no elements");
  std::vector<std::unique_ptr<ChainElement>> elements;
  std::set<std::string> names;
  int moduleNumber = 0;
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const std::string p = "/chain/" + std::to_string(i);
    const json& e = r.object(chain[i], p);
    const std::string type = r.string(e, p, "type");
    const std::string ename =
        e.contains("name") ? r.string(e, p, "name") : type + std::to_string(i + 1);
    if (!names.insert(ename).second) r.fail(p + "/name", "duplicate element name '" + ename + "'");
    if (type == "revolute" || type == "prismatic") {
      r.onlyKeys(e, p, {"type", "name", "dh", "limits"});
      const bool revolute = type == "revolute";
      const Limits l = readLimits(r, e, p, "limits", revolute);
      elements.push_back(std::make_unique<SerialJoint>(
          ename, revolute ? SerialJoint::Kind::Revolute : SerialJoint::Kind::Prismatic,
          readDh(r, e, p), JointLimits{l.min, l.max}));
    } else if (type == "static") {
      r.onlyKeys(e, p, {"type", "name", "dh", "xyz", "rpy"});
      elements.push_back(std::make_unique<StaticLink>(ename, readPlacement(r, e, p)));
    } else if (type == "double_octahedral") {
      r.onlyKeys(e, p, {"type", "name", "L0", "S", "L", "L_MIN", "L_MAX"});
      DoubleOctahedralParams dp;
      dp.L0 = r.length(e, p, "L0");
      dp.S = r.nonNegative(e, p, "S");
      if (dp.S > kMaxLength)
        r.fail(p + "/S",
               "must not exceed " + Reader::fmt(kMaxLength) + " in, found " + Reader::fmt(dp.S));
      dp.L = r.length(e, p, "L");
      dp.Lmin = r.length(e, p, "L_MIN");
      dp.Lmax = r.length(e, p, "L_MAX");
      if (!(dp.Lmin < dp.Lmax))
        r.fail(p + "/L_MIN", "limits are inverted or empty: L_MIN " + Reader::fmt(dp.Lmin) +
                                 " >= L_MAX " + Reader::fmt(dp.Lmax));
      auto m = std::make_unique<DoubleOctahedralModule>(ename, ++moduleNumber, dp);
      checkDoubleOctahedral(r, p, *m);
      elements.push_back(std::move(m));
    } else if (type == "planar_truss") {
      r.onlyKeys(e, p, {"type", "name", "L0", "L_MIN", "L_MAX"});
      PlanarTrussParams pp;
      pp.L0 = r.length(e, p, "L0");
      pp.Lmin = r.length(e, p, "L_MIN");
      pp.Lmax = r.length(e, p, "L_MAX");
      if (!(pp.Lmin < pp.Lmax))
        r.fail(p + "/L_MIN", "limits are inverted or empty: L_MIN " + Reader::fmt(pp.Lmin) +
                                 " >= L_MAX " + Reader::fmt(pp.Lmax));
      checkPlanar(r, p, pp);
      elements.push_back(std::make_unique<PlanarTrussModule>(ename, ++moduleNumber, pp));
    } else {
      r.fail(p + "/type",
             "unknown element type '" + type +
                 "' (expected revolute, prismatic, static, double_octahedral or planar_truss)");
    }
  }

  Pose tool = Pose::Identity();
  TaskSelection task{0x3F};
  if (doc.contains("tool")) {
    const json& t = r.object(doc.at("tool"), "/tool");
    r.onlyKeys(t, "/tool", {"xyz", "rpy", "dh", "controlled"});
    tool = readPlacement(r, t, "/tool");
    task = readTask(r, t, "/tool");
  }

  std::unique_ptr<Manipulator> m;
  try {
    m = std::make_unique<Manipulator>(name, std::move(elements), tool, task);
  } catch (const std::length_error& e) {
    r.fail("/chain", e.what());
  }
  m->source = text;
  if (doc.contains("description")) m->description = r.string(doc, "", "description");
  if (task.count() > m->virtualDof()) {
    r.fail("/tool/controlled", "controls " + std::to_string(task.count()) +
                                   " components with only " + std::to_string(m->virtualDof()) +
                                   " virtual joints");
  }

  if (doc.contains("start")) {
    const json& s = r.object(doc.at("start"), "/start");
    r.onlyKeys(s, "/start", {"real"});
    const json& list = r.array(r.member(s, "/start", "real"), "/start/real");
    if (static_cast<int>(list.size()) != m->realDof()) {
      r.fail("/start/real", "expected " + std::to_string(m->realDof()) +
                                " values (one per real joint), found " +
                                std::to_string(list.size()));
    }
    JointVector real(m->realDof());
    for (int k = 0; k < m->realDof(); ++k) {
      const std::string p = "/start/real/" + std::to_string(k);
      double v = r.number(list[static_cast<std::size_t>(k)], p);
      const double shown = v;
      if (m->realIsAngle(k)) v = degToRad(v);
      const double eps = 1e-9;
      if (v < m->realMin()[k] - eps || v > m->realMax()[k] + eps) {
        const double lo = m->realIsAngle(k) ? radToDeg(m->realMin()[k]) : m->realMin()[k];
        const double hi = m->realIsAngle(k) ? radToDeg(m->realMax()[k]) : m->realMax()[k];
        r.fail(p, m->realNames()[static_cast<std::size_t>(k)] + " = " + Reader::fmt(shown) +
                      " is outside its limits [" + Reader::fmt(lo) + ", " + Reader::fmt(hi) + "]");
      }
      real[k] = v;
    }
    JointVector phi;
    const int failed = m->realToVirtual(real, phi).element;
    if (failed != -1) {
      r.fail("/start/real", "element '" + m->elements()[static_cast<std::size_t>(failed)]->name() +
                                "' cannot be assembled at these lengths");
    }
    m->startReal = real;
  }
  if (doc.contains("cell")) {
    m->cell = r.string(doc, "", "cell");
    if (m->cell.empty()) r.fail("/cell", "expected the path of a vgt-obstacles file, found \"\"");
  }
  return m;
}

std::unique_ptr<Manipulator> loadManipulatorFile(const std::string& path) {
  auto m = parseManipulator(detail::readTextFile(path), path);
  // A description and its cell travel together: a relative cell is next to the description.
  if (!m->cell.empty() && m->cell.front() != '/') {
    const auto slash = path.rfind('/');
    if (slash != std::string::npos) m->cell = path.substr(0, slash + 1) + m->cell;
  }
  return m;
}

std::vector<std::string> builtinConfigNames() {
  std::vector<std::string> names;
  for (int i = 0; i < builtin::kEntryCount; ++i) names.emplace_back(builtin::kEntries[i].name);
  return names;
}

std::string builtinConfigText(const std::string& name) {
  for (int i = 0; i < builtin::kEntryCount; ++i)
    if (name == builtin::kEntries[i].name) return builtin::kEntries[i].text;
  return {};
}

std::string builtinCellText(const std::string& relativePath) {
  for (int i = 0; i < builtin::kCellCount; ++i)
    if (relativePath == builtin::kCells[i].name) return builtin::kCells[i].text;
  return {};
}

std::unique_ptr<Manipulator> loadManipulator(const std::string& nameOrPath) {
  const std::string text = builtinConfigText(nameOrPath);
  if (text.empty()) return loadManipulatorFile(nameOrPath);
  auto m = parseManipulator(text, "built-in config '" + nameOrPath + "'");
  m->cellBuiltin = !m->cell.empty();
  return m;
}

}  // namespace vgt
