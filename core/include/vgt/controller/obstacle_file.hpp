#pragma once
// Obstacle sets for the null-space obstacle objective (docs/config-format.md, "Obstacle
// files"): spheres, boxes and capsules in {B}, in inches and degrees. A bad file raises
// vgt::ConfigError naming the file, the JSON pointer and the reason; a file of more than
// kMaxObstacles obstacles is refused.
#include "vgt/config.hpp"
#include "vgt/controller/settings.hpp"

#include <string>
#include <vector>

namespace vgt {

inline constexpr int kObstacleFormatVersion = 1;

// The obstacles of a file with the names a person gave them ("name", or else "obstacle N",
// counted from 1), index for index.
struct ObstacleSet {
  std::vector<Obstacle> obstacles;
  std::vector<std::string> names;
};

ObstacleSet parseObstacleSet(const std::string& text, const std::string& source);
ObstacleSet loadObstacleSet(const std::string& path);
// The shapes alone.
std::vector<Obstacle> parseObstacles(const std::string& text, const std::string& source);
std::vector<Obstacle> loadObstacles(const std::string& path);

}  // namespace vgt
