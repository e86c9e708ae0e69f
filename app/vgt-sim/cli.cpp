#include "cli.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace vgt::cli {

Options::Options(int argc, char** argv, const std::vector<std::string>& valued,
                 const std::vector<std::string>& flags) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + arg + "'");
    std::string name = arg.substr(2), value;
    bool inlineValue = false;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      inlineValue = true;
    }
    const bool isFlag = std::find(flags.begin(), flags.end(), name) != flags.end();
    const bool isValued = std::find(valued.begin(), valued.end(), name) != valued.end();
    if (!isFlag && !isValued) throw UsageError("unknown option '--" + name + "'");
    if (isFlag) {
      if (inlineValue) throw UsageError("bad value for --" + name + ": it takes no value");
      values_[name] = "";
      continue;
    }
    if (!inlineValue) {
      if (i + 1 >= argc) throw UsageError("missing value for --" + name);
      value = argv[++i];
    }
    values_[name] = value;
  }
}

std::string Options::get(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

double Options::number(const std::string& name, double fallback) const {
  if (!has(name)) return fallback;
  const auto v = parseList(get(name), "--" + name);
  if (v.size() != 1)
    throw UsageError("bad value for --" + name + ": expected one number, found '" + get(name) +
                     "'");
  return v[0];
}

std::vector<double> Options::list(const std::string& name) const {
  return parseList(get(name), "--" + name);
}

std::vector<double> parseList(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v)) {
      throw UsageError("bad value for " + what + ": '" + item + "' is not a number");
    }
    out.push_back(v);
  }
  // getline drops an empty last item: "1,2," would read as "1,2".
  if (out.empty() || text.back() == ',')
    throw UsageError("bad value for " + what + ": it needs a comma-separated list of numbers");
  return out;
}

VirtualModel parseModel(const std::string& text) {
  if (text == "exact") return VirtualModel::Exact;
  if (text == "paper") return VirtualModel::Paper;
  throw UsageError("bad value for --model: '" + text + "' (exact or paper)");
}

namespace {

JointVector fromDisplay(int count, const std::vector<double>& values, const std::string& what,
                        const std::vector<bool>& isAngle) {
  if (static_cast<int>(values.size()) != count) {
    throw UsageError("bad value for " + what + ": expected " + std::to_string(count) +
                     " values, found " + std::to_string(values.size()));
  }
  JointVector v(count);
  for (int k = 0; k < count; ++k)
    v[k] = isAngle[static_cast<std::size_t>(k)] ? degToRad(values[static_cast<std::size_t>(k)])
                                                : values[static_cast<std::size_t>(k)];
  return v;
}

}  // namespace

JointVector realFromDisplay(const Manipulator& m, const std::vector<double>& values,
                            const std::string& what) {
  std::vector<bool> angle;
  for (int k = 0; k < m.realDof(); ++k) angle.push_back(m.realIsAngle(k));
  return fromDisplay(m.realDof(), values, what, angle);
}

JointVector virtualFromDisplay(const Manipulator& m, const std::vector<double>& values,
                               const std::string& what) {
  std::vector<bool> angle;
  for (int k = 0; k < m.virtualDof(); ++k) angle.push_back(m.virtualIsAngle(k));
  return fromDisplay(m.virtualDof(), values, what, angle);
}

namespace {

double toDisplay(bool isAngle, double v) {
  return isAngle ? radToDeg(v) : v;
}

}  // namespace

nlohmann::ordered_json realToDisplay(const Manipulator& m, const JointVector& real) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (int k = 0; k < m.realDof(); ++k) a.push_back(toDisplay(m.realIsAngle(k), real[k]));
  return a;
}

nlohmann::ordered_json virtualToDisplay(const Manipulator& m, const JointVector& phi) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (int k = 0; k < m.virtualDof(); ++k) a.push_back(toDisplay(m.virtualIsAngle(k), phi[k]));
  return a;
}

nlohmann::json realByName(const Manipulator& m, const JointVector& real) {
  nlohmann::json j = nlohmann::json::object();
  // A vector shorter than the manipulator (no reading yet) names what it has.
  for (int k = 0; k < std::min(m.realDof(), static_cast<int>(real.size())); ++k)
    j[m.realNames()[static_cast<std::size_t>(k)]] = toDisplay(m.realIsAngle(k), real[k]);
  return j;
}

nlohmann::json virtualByName(const Manipulator& m, const JointVector& phi) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < std::min(m.virtualDof(), static_cast<int>(phi.size())); ++k)
    j[m.virtualNames()[static_cast<std::size_t>(k)]] = toDisplay(m.virtualIsAngle(k), phi[k]);
  return j;
}

nlohmann::ordered_json poseToJson(const Pose& pose) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int i = 0; i < 4; ++i) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (int j = 0; j < 4; ++j) row.push_back(pose.matrix()(i, j));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::ordered_json describeConfiguration(const Manipulator& m, VirtualModel model,
                                             const JointVector& phi, const JointVector& real) {
  nlohmann::ordered_json out;
  out["virtual"] = virtualToDisplay(m, phi);
  out["real"] = realToDisplay(m, real);
  out["pose"] = poseToJson(m.chain(model).forward(phi));

  const TrussGeometry g = m.geometry(phi);
  nlohmann::ordered_json positions = nlohmann::ordered_json::array(),
                         members = nlohmann::ordered_json::array();
  for (const auto& p : g.nodes) positions.push_back({p.x(), p.y(), p.z()});
  for (const auto& mem : g.members) {
    nlohmann::ordered_json j = {{"a", mem.a},
                                {"b", mem.b},
                                {"kind", mem.kind == MemberKind::Actuator ? "actuator"
                                         : mem.kind == MemberKind::Node   ? "node"
                                                                          : "rigid"}};
    if (mem.realIndex >= 0) j["joint"] = m.realNames()[static_cast<std::size_t>(mem.realIndex)];
    members.push_back(j);
  }
  out["nodes"] = {{"frame", "B"}, {"positions", positions}, {"members", members}};
  out["units"] = {{"length", "in"},
                  {"angle", "deg"},
                  {"pose", "4x4 homogeneous transform of {P} in {B}, inches"}};
  out["names"] = {{"virtual", m.virtualNames()}, {"real", m.realNames()}};
  out["config"] = m.name();
  out["model"] = model == VirtualModel::Exact ? "exact" : "paper";

  nlohmann::ordered_json violations = nlohmann::ordered_json::array();
  for (int k = 0; k < m.realDof(); ++k) {
    const double eps = 1e-9;
    if (real[k] < m.realMin()[k] - eps)
      violations.push_back(m.realNames()[static_cast<std::size_t>(k)] + " min");
    if (real[k] > m.realMax()[k] + eps)
      violations.push_back(m.realNames()[static_cast<std::size_t>(k)] + " max");
  }
  out["within_limits"] = violations.empty();
  out["limit_violations"] = violations;
  return out;
}

}  // namespace vgt::cli
