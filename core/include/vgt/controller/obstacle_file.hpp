#pragma once
// Obstacle sets for the null-space obstacle objective (docs/config-format.md, "Obstacle
// files"): spheres, boxes and capsules in {B}, in inches and degrees. A bad file raises
// vgt::ConfigError naming the file, the JSON pointer and the reason.
#include "vgt/config.hpp"
#include "vgt/controller/settings.hpp"

#include <string>
#include <vector>

namespace vgt {

inline constexpr int kObstacleFormatVersion = 1;

std::vector<Obstacle> parseObstacles(const std::string& text, const std::string& source);
std::vector<Obstacle> loadObstacles(const std::string& path);

}  // namespace vgt
