#include "urdf.hpp"

#include "cli.hpp"

#include "vgt/atomic_file.hpp"
#include "vgt/config.hpp"
#include "vgt/urdf_export.hpp"

#include <iostream>
#include <string>

namespace vgt::cli {

const char* const kUrdfUsage =
    "usage: vgt-sim urdf [--config NAME|FILE] [--model exact|paper] [--output FILE]\n"
    "The manipulator's virtual serial chain as a URDF robot description: one joint per\n"
    "virtual joint (named after it), mimic joints for the linear couplings, the rigid members\n"
    "of the real truss as visuals. Metres and radians. What URDF cannot express is listed in\n"
    "the file's header comment (docs/urdf.md). Default config sers-8dof, model exact; without\n"
    "--output the URDF goes to stdout.";

int runUrdf(int argc, char** argv) {
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "-h" || arg == "--help") {
      std::cout << kUrdfUsage << "\n";
      return 0;
    }
  }
  const Options opts(argc, argv, {"config", "model", "output"}, {});
  const auto m = loadManipulator(opts.get("config", "sers-8dof"));
  const VirtualModel model = parseModel(opts.get("model", "exact"));
  const std::string text = exportUrdf(*m, model);
  if (!opts.has("output")) {
    std::cout << text;
    return 0;
  }
  if (const Result<> saved = saveFileAtomically(opts.get("output"), text); !saved) {
    std::cerr << "vgt-sim urdf: " << saved.error() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace vgt::cli
