#include "vgt/controller/obstacle_file.hpp"

#include "../json_reader.hpp"
#include "vgt/elements/serial_joint.hpp"

namespace vgt {

ObstacleSet parseObstacleSet(const std::string& text, const std::string& source) {
  using detail::json;
  const detail::JsonReader r(source);
  const json doc = r.parse(text);
  r.object(doc, "");
  r.onlyKeys(doc, "", {"format", "version", "description", "units", "obstacles"});
  if (r.string(doc, "", "format") != "vgt-obstacles")
    r.fail("/format", "expected \"vgt-obstacles\"");
  r.version(doc, kObstacleFormatVersion);
  r.inchesAndDegrees(doc);
  const json& list = r.array(r.member(doc, "", "obstacles"), "/obstacles");
  if (list.size() > kMaxObstacles)
    r.fail("/obstacles", std::to_string(list.size()) + " obstacles, more than the " +
                             std::to_string(kMaxObstacles) +
                             " the controller can check every cycle");
  ObstacleSet out;
  if (doc.contains("description")) out.description = r.string(doc, "", "description");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = "/obstacles/" + std::to_string(i);
    const json& o = r.object(list[i], p);
    const std::string type = r.string(o, p, "type");
    auto point = [&](const char* key) {
      r.member(o, p, key);  // required: a missing centre is an error, not the origin
      return r.vector3(o, p, key, kMaxLength, "in");
    };
    if (type == "sphere") {
      r.onlyKeys(o, p, {"type", "name", "centre", "radius"});
      out.obstacles.push_back(SphereObstacle{point("centre"), r.length(o, p, "radius")});
    } else if (type == "box") {
      r.onlyKeys(o, p, {"type", "name", "centre", "rpy", "half_extents"});
      Eigen::Vector3d rpy = r.vector3(o, p, "rpy", kMaxAngleDeg, "deg");
      for (int k = 0; k < 3; ++k) rpy[k] = degToRad(rpy[k]);
      BoxObstacle b;
      b.pose = xyzRpyTransform(point("centre"), rpy);
      b.halfExtents = point("half_extents");
      for (int k = 0; k < 3; ++k)
        if (!(b.halfExtents[k] > 0.0))
          r.fail(p + "/half_extents/" + std::to_string(k), "must be positive");
      out.obstacles.push_back(b);
    } else if (type == "capsule") {
      r.onlyKeys(o, p, {"type", "name", "a", "b", "radius"});
      out.obstacles.push_back(CapsuleObstacle{point("a"), point("b"), r.length(o, p, "radius")});
    } else {
      r.fail(p + "/type",
             "unknown obstacle type \"" + type + "\" (expected sphere, box or capsule)");
    }
    // An empty name would say nothing in a message: it gets the default too.
    std::string name = o.contains("name") ? r.string(o, p, "name") : std::string();
    out.names.push_back(name.empty() ? "obstacle " + std::to_string(i + 1) : std::move(name));
  }
  return out;
}

ObstacleSet loadObstacleSet(const std::string& path) {
  return parseObstacleSet(detail::readTextFile(path), path);
}

std::optional<ObstacleSet> loadManipulatorCell(const Manipulator& m) {
  if (m.cell.empty()) return std::nullopt;
  if (!m.cellBuiltin) return loadObstacleSet(m.cell);
  const std::string text = builtinCellText(m.cell);
  const std::string source = "built-in cell '" + m.cell + "'";
  if (text.empty())
    throw ConfigError("built-in config '" + m.name() + "'", "/cell",
                      "there is no built-in cell \"" + m.cell + "\"");
  return parseObstacleSet(text, source);
}

std::vector<Obstacle> parseObstacles(const std::string& text, const std::string& source) {
  return parseObstacleSet(text, source).obstacles;
}

std::vector<Obstacle> loadObstacles(const std::string& path) {
  return loadObstacleSet(path).obstacles;
}

}  // namespace vgt
