// vgt-sim: the command-line tool for studying truss manipulators without the console.
// Angles are degrees and lengths inches on the command line and in the JSON it prints.

#include "cli.hpp"
#include "export.hpp"
#include "jog.hpp"
#include "urdf.hpp"

#include "vgt/config.hpp"
#include "vgt/version.hpp"

// The CAN backend (Qt SerialBus) exists only in builds with Qt (VGT_BUILD_GUI); without it,
// `jog --backend can` says that this build has no CAN support.
#ifdef VGT_SIM_HAS_CAN
#include "vgt/can/can_backend.hpp"

#include <QLoggingCategory>
#endif

#include <iostream>

namespace {

constexpr const char* kUsage = R"(Usage: vgt-sim <command> [options]

Commands:
  real-to-virtual --real L,...      module forward kinematics: real joints -> virtual joints
  virtual-to-real --virtual P,...   module inverse kinematics: virtual joints -> real joints
  jog [options]                     run the resolved-rate controller headless (vgt-sim jog --help)
  export FILE.mcap --csv DIR        a session recording as one CSV per channel (vgt-sim export --help)
  urdf [--output FILE]              the virtual serial chain as URDF (vgt-sim urdf --help)
  configs                           list the built-in manipulator descriptions

Common options:
  --config NAME|FILE   manipulator description (default sers-8dof); built-in: sers-8dof,
                       sers-6dof, planar-12dof, hyper-30dof
  --model exact|paper  virtual serial model for the pose (default exact)
  --help               this text
  --version            the program version

Real joints are in the order of the description (SERS: theta1,theta2,L11,L21,L31,L12,L22,L32);
virtual joints likewise (SERS: theta1,theta2,alpha1,beta1,r1,alpha2,beta2,r2).
Angles in degrees, lengths in inches. Output: JSON on stdout.
)";

int convert(int argc, char** argv, bool fromReal) {
  using namespace vgt;
  const std::string input = fromReal ? "real" : "virtual";
  const cli::Options opts(argc, argv, {input, "config", "model"}, {});
  if (!opts.has(input)) throw cli::UsageError("missing --" + input);
  const auto m = loadManipulator(opts.get("config", "sers-8dof"));
  const VirtualModel model = cli::parseModel(opts.get("model", "exact"));
  JointVector phi, real;
  KinematicsResult st;
  if (fromReal) {
    real = cli::realFromDisplay(*m, opts.list(input), "--real");
    st = m->realToVirtual(real, phi);
  } else {
    phi = cli::virtualFromDisplay(*m, opts.list(input), "--virtual");
    st = m->virtualToReal(phi, real);
  }
  if (!st.ok()) {
    std::cerr << "vgt-sim: --" << input << ": "
              << m->elements()[static_cast<std::size_t>(st.element)]->name() << ": "
              << toString(st.status) << "\n";
    return 3;
  }
  std::cout << cli::describeConfiguration(*m, model, phi, real).dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "vgt-sim: missing command (try vgt-sim --help)\n";
    return 2;
  }
  const std::string command = argv[1];
#ifdef VGT_SIM_HAS_CAN
  vgt::can::registerCanBackend();
  // The virtualcan plugin reports every server start and client connection at info level;
  // on a command line whose stderr carries one line per error, that is noise.
  QLoggingCategory::setFilterRules("qt.canbus.plugins.virtualcan.info=false");
#endif
  try {
    if (command == "--help" || command == "-h" || command == "help") {
      std::cout << kUsage;
      return 0;
    }
    if (command == "--version") {
      std::cout << "vgt-sim " << vgt::kVersion << "\n";
      return 0;
    }
    if (command == "real-to-virtual") return convert(argc - 1, argv + 1, true);
    if (command == "virtual-to-real") return convert(argc - 1, argv + 1, false);
    if (command == "configs") {
      for (const auto& n : vgt::builtinConfigNames()) std::cout << n << "\n";
      return 0;
    }
    if (command == "jog") return vgt::cli::runJog(argc - 1, argv + 1);
    if (command == "export") return vgt::cli::runExport(argc - 1, argv + 1);
    if (command == "urdf") return vgt::cli::runUrdf(argc - 1, argv + 1);
    std::cerr << "vgt-sim: unknown command '" << command << "' (try vgt-sim --help)\n";
    return 2;
  } catch (const vgt::cli::UsageError& e) {
    std::cerr << "vgt-sim: " << e.what() << "\n";
    return 2;
  } catch (const vgt::ConfigError& e) {
    std::cerr << "vgt-sim: " << e.what() << "\n";
    return 4;
  } catch (const std::exception& e) {
    std::cerr << "vgt-sim: " << e.what() << "\n";
    return 1;
  }
}
