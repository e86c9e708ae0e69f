#pragma once
// Reading manipulator descriptions (docs/config-format.md). A bad description is reported
// with the file, the JSON path of the offending field and the reason.

#include "vgt/manipulator.hpp"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace vgt {

inline constexpr int kConfigFormatVersion = 1;

// Plausible magnitudes of the values of a description or an obstacle file: a number outside
// them is a typo or garbage, not a manipulator. 10 000 in is 254 m, beyond any cell; an angle
// (a joint limit, a DH angle, a roll-pitch-yaw) lies within one turn either way.
inline constexpr double kMaxLength = 10000.0;  // in: lengths, offsets, positions, sizes
inline constexpr double kMaxAngleDeg = 360.0;  // deg

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, std::string path, std::string reason);
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }  // JSON pointer, e.g. /chain/3/L_MIN
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, path_, reason_;
};

// Parse a description from text; `source` names it in errors.
std::unique_ptr<Manipulator> parseManipulator(const std::string& text, const std::string& source);
// Read a description from a file.
std::unique_ptr<Manipulator> loadManipulatorFile(const std::string& path);
// A built-in name (see builtinConfigNames()) or else a file path.
std::unique_ptr<Manipulator> loadManipulator(const std::string& nameOrPath);

std::vector<std::string> builtinConfigNames();
// The JSON text of a built-in description, or empty if there is none of that name.
std::string builtinConfigText(const std::string& name);
// The text of a built-in cell (resources/configs/obstacles, embedded like the descriptions),
// by its path relative to resources/configs ("obstacles/sers-cell.json"); empty if none.
std::string builtinCellText(const std::string& relativePath);

}  // namespace vgt
