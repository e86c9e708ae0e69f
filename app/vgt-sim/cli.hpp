#pragma once
// Small helpers shared by the vgt-sim subcommands: the one option parser (one-line errors of
// the form "bad value for --name: reason"), unit
// conversion at the boundary (degrees and inches outside, radians and inches inside) and JSON
// output of a configuration.

#include "vgt/manipulator.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vgt::cli {

// A bad command line; the message names the argument and says why.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Options of the form --name value, --name=value or --flag after the subcommand name; a later
// occurrence of an option replaces an earlier one.
class Options {
 public:
  // `flags` take no value; every other option in `valued` takes one.
  Options(int argc, char** argv, const std::vector<std::string>& valued,
          const std::vector<std::string>& flags);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string get(const std::string& name, const std::string& fallback = {}) const;
  double number(const std::string& name, double fallback) const;
  std::vector<double> list(const std::string& name) const;

 private:
  std::map<std::string, std::string> values_;
};

// "1,2.5,-3" -> {1, 2.5, -3}; `what` names the option in errors.
std::vector<double> parseList(const std::string& text, const std::string& what);

VirtualModel parseModel(const std::string& text);

// Joint vectors between display units (degrees for angles) and core units (radians).
JointVector realFromDisplay(const Manipulator& m, const std::vector<double>& values,
                            const std::string& what);
JointVector virtualFromDisplay(const Manipulator& m, const std::vector<double>& values,
                               const std::string& what);
nlohmann::ordered_json realToDisplay(const Manipulator& m, const JointVector& real);
nlohmann::ordered_json virtualToDisplay(const Manipulator& m, const JointVector& phi);
nlohmann::ordered_json poseToJson(const Pose& pose);
// The same in display units, as {name: value} (the JSON of `jog`).
nlohmann::json realByName(const Manipulator& m, const JointVector& real);
nlohmann::json virtualByName(const Manipulator& m, const JointVector& phi);

// The full description of a configuration: virtual, real, pose of {P} in {B}, nodes, units.
nlohmann::ordered_json describeConfiguration(const Manipulator& m, VirtualModel model,
                                             const JointVector& phi, const JointVector& real);

}  // namespace vgt::cli
