// `vgt-sim urdf` end to end: every built-in description exports and check_urdf (liburdfdom's
// own checker) accepts the file; bad input is refused with a message and a non-zero exit.
#include "run_command.hpp"

#include "vgt/config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

using vgt::test::runCommand;

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("vgt_urdf_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(UrdfCli, EveryBuiltinConfigPassesCheckUrdf) {
  for (const auto& config : vgt::builtinConfigNames()) {
    for (const std::string model : {"exact", "paper"}) {
      const std::string file = tempPath(config + "_" + model + ".urdf");
      const auto written = runCommand(std::string(VGT_SIM_PATH) + " urdf --config " + config +
                                      " --model " + model + " --output " + file + " 2>&1");
      ASSERT_EQ(written.exitCode, 0) << config << ": " << written.out;
      const auto checked = runCommand(std::string(VGT_CHECK_URDF_PATH) + " " + file + " 2>&1");
      EXPECT_EQ(checked.exitCode, 0) << config << " " << model << ": " << checked.out;
      EXPECT_NE(checked.out.find("Successfully Parsed XML"), std::string::npos) << checked.out;
      std::filesystem::remove(file);
    }
  }
}

TEST(UrdfCli, CheckUrdfRejectsABrokenFile) {
  // The checker itself can fail: a chain with its tool joint's parent link removed.
  const std::string file = tempPath("broken.urdf");
  ASSERT_EQ(
      runCommand(std::string(VGT_SIM_PATH) + " urdf --config sers-6dof --output " + file).exitCode,
      0);
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("<parent link=\"module2\"/>");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 24, "<parent link=\"nowhere\"/>");
  std::ofstream(file) << text;
  EXPECT_NE(runCommand(std::string(VGT_CHECK_URDF_PATH) + " " + file + " 2>&1").exitCode, 0);
  std::filesystem::remove(file);
}

TEST(UrdfCli, StdoutWithoutOutputOption) {
  const auto r = runCommand(std::string(VGT_SIM_PATH) + " urdf --config planar-12dof");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_EQ(r.out.rfind("<?xml", 0), 0U);
}

TEST(UrdfCli, UnknownConfigIsAClearError) {
  const auto r = runCommand(std::string(VGT_SIM_PATH) + " urdf --config no-such-arm 2>&1");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("no-such-arm"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("<robot"), std::string::npos);
}

TEST(UrdfCli, UnknownOptionAndBadModelAreUsageErrors) {
  auto r = runCommand(std::string(VGT_SIM_PATH) + " urdf --bogus 1 2>&1");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.out.find("--bogus"), std::string::npos) << r.out;
  r = runCommand(std::string(VGT_SIM_PATH) + " urdf --model wrong 2>&1");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.out.find("--model"), std::string::npos) << r.out;
}

TEST(UrdfCli, UnwritableOutputNamesTheFile) {
  const auto r =
      runCommand(std::string(VGT_SIM_PATH) + " urdf --output /nonexistent-dir/x.urdf 2>&1");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("/nonexistent-dir"), std::string::npos) << r.out;
}

}  // namespace
