#pragma once
// Obstacle sets for the null-space obstacle objective (docs/config-format.md, "Obstacle
// files"): spheres, boxes and capsules in {B}, in inches and degrees. A bad file raises
// vgt::ConfigError naming the file, the JSON pointer and the reason; a file of more than
// kMaxObstacles obstacles is refused.
#include "vgt/config.hpp"
#include "vgt/controller/settings.hpp"
#include "vgt/result.hpp"

#include <optional>
#include <string>
#include <vector>

namespace vgt {

inline constexpr int kObstacleFormatVersion = 1;

// The obstacles of a file with the names a person gave them ("name", or else "obstacle N",
// counted from 1), index for index.
struct ObstacleSet {
  std::vector<Obstacle> obstacles;
  std::vector<std::string> names;
  std::string description = {};  // the file's "description", kept when saved again
};

ObstacleSet parseObstacleSet(const std::string& text, const std::string& source);
ObstacleSet loadObstacleSet(const std::string& path);
// The shapes alone.
std::vector<Obstacle> parseObstacles(const std::string& text, const std::string& source);
std::vector<Obstacle> loadObstacles(const std::string& path);

// The set as a vgt-obstacles file (version kObstacleFormatVersion, inches and degrees, a box's
// orientation as rpy), which parseObstacleSet reads back to the same shapes and names. An
// empty name is written as the one the reader would give it ("obstacle N").
std::string writeObstacleSet(const ObstacleSet& set);
// writeObstacleSet saved through saveFileAtomically: on failure the old file is untouched and
// the error names the file and the reason.
Result<> saveObstacleSet(const std::string& path, const ObstacleSet& set);

// The cell a manipulator description names (Manipulator::cell), read from its file or, for a
// built-in description, from the built-in cells; nothing when it names none. A missing or bad
// cell raises ConfigError naming the cell's file, the field and the reason.
std::optional<ObstacleSet> loadManipulatorCell(const Manipulator& manipulator);

}  // namespace vgt
