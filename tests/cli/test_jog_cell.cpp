// `vgt-sim jog` with the cell a manipulator description names: used when no --obstacles is
// given, overridden by --obstacles, and a bad one named with its file and field.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif
#include "jog.hpp"

#include "vgt/config.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

int jog(std::vector<std::string> args, std::string* out, std::string* err) {
  args.insert(args.begin(), "jog");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int rc = vgt::cli::runJog(static_cast<int>(argv.size()), argv.data());
  *out = testing::internal::GetCapturedStdout();
  *err = testing::internal::GetCapturedStderr();
  return rc;
}

const char* const kExample = VGT_SOURCE_DIR "/resources/configs/obstacles/sers-cell.json";

}  // namespace

TEST(JogCell, TheDescriptionsCellIsUsedWithoutObstaclesAndOverriddenByThem) {
  const fs::path dir = fs::temp_directory_path() / ("vgt-jog-cell-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "cells");
  fs::copy_file(kExample, dir / "cells" / "cell.json");
  auto desc = nlohmann::json::parse(vgt::builtinConfigText("sers-8dof"));
  desc["cell"] = "cells/cell.json";
  std::ofstream(dir / "arm.json") << desc.dump();
  const std::string arm = (dir / "arm.json").string();
  const std::vector<std::string> motion = {"--model",    "exact", "--rate",      "0,3,3,0,0,0",
                                           "--duration", "2",     "--nullspace", "obstacles:1"};
  std::string out, err;
  std::vector<std::string> a = motion;
  a.insert(a.end(), {"--config", arm});
  ASSERT_EQ(jog(a, &out, &err), 0) << err;
  const auto fromDescription = nlohmann::json::parse(out);
  a = motion;
  a.insert(a.end(), {"--obstacles", kExample});
  ASSERT_EQ(jog(a, &out, &err), 0) << err;
  const auto fromOption = nlohmann::json::parse(out);
  ASSERT_TRUE(fromDescription.contains("obstacle_distance_min")) << fromDescription.dump();
  EXPECT_DOUBLE_EQ(fromDescription.at("obstacle_distance_min").get<double>(),
                   fromOption.at("obstacle_distance_min").get<double>());

  // --obstacles wins: one far sphere instead of the description's cell.
  std::ofstream(dir / "far.json")
      << R"({"format": "vgt-obstacles", "version": 1, "obstacles": [{"type": "sphere", "centre": [0, 0, 500], "radius": 1}]})";
  a = motion;
  a.insert(a.end(), {"--config", arm, "--obstacles", (dir / "far.json").string()});
  ASSERT_EQ(jog(a, &out, &err), 0) << err;
  EXPECT_GT(nlohmann::json::parse(out).at("obstacle_distance_min").get<double>(), 300.0);

  // A bad cell: its file, the field and the reason.
  std::ofstream(dir / "cells" / "cell.json")
      << R"({"format": "vgt-obstacles", "version": 1, "obstacles": [{"type": "cube"}]})";
  a = motion;
  a.insert(a.end(), {"--config", arm});
  EXPECT_EQ(jog(a, &out, &err), 2);
  EXPECT_NE(err.find((dir / "cells" / "cell.json").string() + ": /obstacles/0/type"),
            std::string::npos)
      << err;
  fs::remove_all(dir);
}
