// `vgt-sim jog` (app/vgt-sim/jog.cpp): argument errors and the JSON of a short run.
// GCC 12 at -O3 reports a false -Wnull-dereference inside std::string for the vectors of
// strings built here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif
#include "jog.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace {

int run(std::vector<std::string> args, std::string* out = nullptr, std::string* err = nullptr) {
  args.insert(args.begin(), "jog");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int rc = vgt::cli::runJog(static_cast<int>(argv.size()), argv.data());
  const std::string o = testing::internal::GetCapturedStdout(),
                    e = testing::internal::GetCapturedStderr();
  if (out) *out = o;
  if (err) *err = e;
  return rc;
}

}  // namespace

TEST(JogCli, BadArgumentsFailWithOneLineNamingThem) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--rate", "0,0,x,0,0,0", "--until-stop"}, "--rate"},
      {{"--rate", "0,0,1", "--until-stop"}, "--rate"},
      {{"--frame", "world", "--until-stop"}, "--frame"},
      {{"--limits", "soft", "--until-stop"}, "--limits"},
      {{"--model", "fast", "--until-stop"}, "--model"},
      {{"--dt", "-1", "--until-stop"}, "--dt"},
      {{"--nullspace", "wiggle:1", "--until-stop"}, "--nullspace"},
      {{"--real", "1,2,3", "--until-stop"}, "--real"},
      {{"--config", "no-such-arm", "--until-stop"}, "--config"},
      {{"--bogus"}, "--bogus"},
      {{"--rate", "0,0,1,0,0,0"}, "--until-stop"},
      {{"--backend", "warp", "--until-stop"}, "--backend"},
      {{"--can-plugin", "virtualcan", "--until-stop"}, "--can-plugin"},
      {{"--can-bitrate", "fast", "--until-stop"}, "--can-bitrate"},
      {{"--realtime", "--real", "0,1,45,45,45,34.62,34.62,34.62", "--until-stop"}, "--real"},
      {{"--realtime", "--dt", "0.5", "--until-stop"}, "--dt"},
  };
  for (const auto& [args, name] : cases) {
    std::string out, err;
    EXPECT_NE(run(args, &out, &err), 0) << name;
    EXPECT_NE(err.find(name), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
}

TEST(JogCli, PaperRunPrintsTheFigures) {
  std::string out;
  ASSERT_EQ(run({"--frame", "base", "--rate", "0,0,6.5,0,0,0", "--until-stop", "--limits", "stop",
                 "--model", "paper", "--dt", "0.01"},
                &out),
            0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("stop_reason"), "joint_limit");
  EXPECT_TRUE(j.at("limit").is_string());
  EXPECT_GT(j.at("t_end").get<double>(), 0.0);
  // travel is the path length of {P}: at 6.5 in/s, about 6.5 t_end.
  EXPECT_NEAR(j.at("travel").get<double>(), 6.5 * j.at("t_end").get<double>(),
              0.05 * j.at("travel").get<double>());
  EXPECT_EQ(j.at("virtual").size(), 8u);
  EXPECT_EQ(j.at("real").size(), 8u);
  EXPECT_TRUE(j.at("pose").contains("z"));
  // theta2 is printed in degrees and starts at the paper's 1 deg: it cannot be below.
  EXPECT_GE(j.at("real").at("theta2").get<double>(), 1.0 - 1e-9);
}

TEST(JogCli, DurationRunWithNullspace) {
  std::string out;
  ASSERT_EQ(run({"--rate", "0,0,0,0,0,0", "--duration", "0.5", "--limits", "sns", "--nullspace",
                 "limits:1,ones:0.1"},
                &out),
            0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("stop_reason"), "duration");
  EXPECT_NEAR(j.at("t_end").get<double>(), 0.5, 1e-9);
}

// This program has no CAN backend registered, as vgt-sim built without Qt (VGT_BUILD_GUI=OFF).
TEST(JogCli, BackendCanWithoutCanSupportSaysSo) {
  std::string out, err;
  EXPECT_EQ(run({"--rate", "0,0,6.5,0,0,0", "--until-stop", "--backend", "can"}, &out, &err), 2);
  EXPECT_NE(err.find("--backend"), std::string::npos) << err;
  EXPECT_NE(err.find("no CAN support"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_TRUE(out.empty()) << out;
}

// The obstacle objective from a file: jogging +y takes SERS's tip module towards the valve of
// the example cell; with the objective on, the redundancy keeps the truss farther from it,
// while the tool follows the same straight line.
TEST(JogCli, ObstacleObjectiveKeepsTheTrussAway) {
  const std::string cell = VGT_SOURCE_DIR "/resources/configs/obstacles/sers-cell.json";
  auto jog = [&](const std::string& nullspace) {
    std::string out, err;
    EXPECT_EQ(run({"--rate", "0,3,0,0,0,0", "--duration", "6", "--limits", "sns", "--nullspace",
                   nullspace, "--obstacles", cell},
                  &out, &err),
              0)
        << err;
    return nlohmann::json::parse(out);
  };
  const auto without = jog("limits:0.1");
  const auto with = jog("limits:0.1,obstacles:5");
  // Both run the whole 6 s at 3 in/s: 18 in of straight travel.
  EXPECT_NEAR(without.at("travel").get<double>(), 18.0, 1e-3);
  EXPECT_NEAR(with.at("travel").get<double>(), 18.0, 1e-3);
  for (const char* axis : {"x", "y", "z"})
    EXPECT_NEAR(with.at("pose").at(axis).get<double>(), without.at("pose").at(axis).get<double>(),
                1e-3)
        << axis;
  const double dWithout = without.at("obstacle_distance_min").get<double>();
  const double dWith = with.at("obstacle_distance_min").get<double>();
  EXPECT_GT(dWithout, 0.0);
  EXPECT_GT(dWith, dWithout + 0.5);
  // Without --obstacles the objective has nothing to avoid: refused, not ignored.
  std::string out, err;
  EXPECT_EQ(
      run({"--rate", "0,3,0,0,0,0", "--duration", "1", "--nullspace", "obstacles:5"}, &out, &err),
      2);
  EXPECT_NE(err.find("--obstacles"), std::string::npos) << err;
}
