#include "vgt/atomic_file.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/types.hpp"

#include <nlohmann/json.hpp>

#include <type_traits>

namespace vgt {

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json obstacleJson(const Obstacle& obstacle, const std::string& name) {
  json o = json::object();
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, SphereObstacle>) {
          o["type"] = "sphere";
          o["name"] = name;
          o["centre"] = vec(s.centre);
          o["radius"] = s.radius;
        } else if constexpr (std::is_same_v<T, BoxObstacle>) {
          Eigen::Vector3d rpy = rpyFromRotation(s.pose.linear());
          for (int k = 0; k < 3; ++k) rpy[k] = radToDeg(rpy[k]);
          o["type"] = "box";
          o["name"] = name;
          o["centre"] = vec(s.pose.translation());
          o["rpy"] = vec(rpy);
          o["half_extents"] = vec(s.halfExtents);
        } else {
          o["type"] = "capsule";
          o["name"] = name;
          o["a"] = vec(s.a);
          o["b"] = vec(s.b);
          o["radius"] = s.radius;
        }
      },
      obstacle);
  return o;
}

}  // namespace

std::string writeObstacleSet(const ObstacleSet& set) {
  json doc = json::object();
  doc["format"] = "vgt-obstacles";
  doc["version"] = kObstacleFormatVersion;
  if (!set.description.empty()) doc["description"] = set.description;
  doc["units"] = {{"length", "in"}, {"angle", "deg"}};
  json list = json::array();
  for (std::size_t i = 0; i < set.obstacles.size(); ++i)
    list.push_back(obstacleJson(set.obstacles[i], i < set.names.size() && !set.names[i].empty()
                                                      ? set.names[i]
                                                      : "obstacle " + std::to_string(i + 1)));
  doc["obstacles"] = std::move(list);
  // One obstacle a line keeps the file readable and its diffs small.
  std::string out = "{\n";
  bool first = true;
  for (const char* key : {"format", "version", "description", "units"}) {
    if (!doc.contains(key)) continue;
    out += std::string(first ? "" : ",\n") + "  \"" + key + "\": " + doc[key].dump();
    first = false;
  }
  out += ",\n  \"obstacles\": [";
  for (std::size_t i = 0; i < doc["obstacles"].size(); ++i)
    out += std::string(i == 0 ? "\n" : ",\n") + "    " + doc["obstacles"][i].dump();
  out += doc["obstacles"].empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

Result<> saveObstacleSet(const std::string& path, const ObstacleSet& set) {
  return saveFileAtomically(path, writeObstacleSet(set));
}

}  // namespace vgt
