// Runs the vgt-sim program as a user would and checks what it prints against the paper's
// Sec. 4.1 numbers and the spec's straight-module formula, not against the library.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

namespace {

struct RunResult {
  int exitCode;
  std::string out;
};

RunResult run(const std::string& args, bool mergeStderr = false) {
  const std::string cmd = std::string(VGT_SIM_PATH) + " " + args + (mergeStderr ? " 2>&1" : " 2>/dev/null");
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (p && std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

double straightR(double L0, double S, double L, double batten) {
  const double rb = L0 / std::sqrt(3.0), rm = batten / std::sqrt(3.0);
  return S / 2.0 + std::sqrt(L * L - (rb * rb + rm * rm - rb * rm));
}

}  // namespace

TEST(VgtSim, RealToVirtualReproducesSection41) {
  const RunResult r = run("real-to-virtual --real 0,1,45,45,45,34.62,34.62,34.62");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const auto& v = j.at("virtual");
  ASSERT_EQ(v.size(), 8U);
  EXPECT_NEAR(v[0].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(v[1].get<double>(), 1.0, 1e-12);  // degrees on the way out, as on the way in
  EXPECT_NEAR(v[4].get<double>(), 26.64, 0.005);
  EXPECT_NEAR(v[7].get<double>(), 20.72, 0.005);
  EXPECT_NEAR(v[4].get<double>(), straightR(36.0, 4.75, 34.0, 45.0), 1e-9);
  EXPECT_NEAR(v[7].get<double>(), straightR(27.7, 3.70, 26.3, 34.62), 1e-9);
  // A straight truss pitched up by theta2 = 1 deg: {P} lies on the line at 1 deg from x_B, at
  // the summed length H1 + 2 r1 + H2 + 2 r2.
  const auto& pose = j.at("pose");
  const double length = 64.0 + 2 * v[4].get<double>() + 60.0 + 2 * v[7].get<double>();
  const double t2 = 1.0 * M_PI / 180.0;
  EXPECT_NEAR(pose[0][3].get<double>(), length * std::cos(t2), 1e-9);
  EXPECT_NEAR(pose[1][3].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(pose[2][3].get<double>(), length * std::sin(t2), 1e-9);
  EXPECT_EQ(pose[3][3].get<double>(), 1.0);
  EXPECT_EQ(j.at("units").at("angle"), "deg");
  EXPECT_EQ(j.at("units").at("length"), "in");
  EXPECT_TRUE(j.at("within_limits").get<bool>());
  // Two modules of 21 members, the static section and the base: at least 42 members.
  EXPECT_GE(j.at("nodes").at("members").size(), 42U);
}

TEST(VgtSim, VirtualToRealInvertsRealToVirtual) {
  const RunResult a = run("real-to-virtual --real 20,30,41,50,47,31,36,33.5");
  ASSERT_EQ(a.exitCode, 0);
  const auto ja = nlohmann::json::parse(a.out);
  std::string virt;
  for (const auto& x : ja.at("virtual")) {
    if (!virt.empty()) virt += ',';
    virt += nlohmann::json(x.get<double>()).dump();
  }
  const RunResult b = run("virtual-to-real --virtual " + virt);
  ASSERT_EQ(b.exitCode, 0);
  const auto jb = nlohmann::json::parse(b.out);
  const double expected[8] = {20, 30, 41, 50, 47, 31, 36, 33.5};
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(jb.at("real")[static_cast<std::size_t>(k)].get<double>(), expected[k], 1e-9) << k;
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(ja.at("pose")[i][c].get<double>(), jb.at("pose")[i][c].get<double>(), 1e-9);
}

TEST(VgtSim, PaperAndExactModelsDifferWhenBent) {
  const RunResult e = run("real-to-virtual --real 0,1,39.5,55,47,30,39,34 --model exact");
  const RunResult p = run("real-to-virtual --real 0,1,39.5,55,47,30,39,34 --model paper");
  ASSERT_EQ(e.exitCode, 0);
  ASSERT_EQ(p.exitCode, 0);
  const auto je = nlohmann::json::parse(e.out), jp = nlohmann::json::parse(p.out);
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double d = je.at("pose")[i][3].get<double>() - jp.at("pose")[i][3].get<double>();
    d2 += d * d;
  }
  EXPECT_GT(std::sqrt(d2), 1e-3);
  EXPECT_EQ(je.at("virtual"), jp.at("virtual"));  // the model changes the pose, not Phi
}

TEST(VgtSim, BadArgumentsFailWithOneLineNamingThem) {
  struct Case {
    const char* args;
    const char* mentions;
  };
  const Case cases[] = {
      {"real-to-virtual --real 0,1,45", "--real"},
      {"real-to-virtual --real 0,1,45,4x5,45,34.62,34.62,34.62", "4x5"},
      {"real-to-virtual --real 0,1,45,45,45,34.62,34.62,34.62 --bogus", "--bogus"},
      {"real-to-virtual", "--real"},
      {"real-to-virtual --real 0,1,45,45,45,34.62,34.62,34.62 --model fancy", "--model"},
      {"real-to-virtual --real 0,1,45,45,45,34.62,34.62,34.62 --config /nonexistent.json", "/nonexistent.json"},
      {"real-to-virtual --real 0,1,45,45,200,34.62,34.62,34.62", "module1"},
      {"frobnicate", "frobnicate"},
  };
  for (const auto& c : cases) {
    const RunResult r = run(c.args, true);
    EXPECT_NE(r.exitCode, 0) << c.args;
    EXPECT_NE(r.out.find(c.mentions), std::string::npos) << c.args << " -> " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.args << " -> " << r.out;
  }
}

TEST(VgtSim, HelpAndVersion) {
  const RunResult h = run("--help");
  EXPECT_EQ(h.exitCode, 0);
  EXPECT_NE(h.out.find("real-to-virtual"), std::string::npos);
  const RunResult v = run("--version");
  EXPECT_EQ(v.exitCode, 0);
  EXPECT_EQ(v.out.rfind("vgt-sim ", 0), 0U);
}

// The same jog in virtual time and through the runtime's control thread on the simulated
// backend (--realtime): the law is stepped at the nominal period either way, so the control
// time, the path and the commands agree; the real joints are read back from the servos, to
// within the sim backend's encoder count (0.0005 in, 0.001 deg, docs/runtime.md) and a count
// of lag left when the readings stop changing.
TEST(VgtSim, RealtimeJogThroughTheRuntimeMatchesVirtualTime) {
  const std::string jog = "jog --rate 0,0,6.5,0,0,0 --duration 1 --limits stop --model paper --dt 0.01";
  const RunResult v = run(jog);
  const RunResult r = run(jog + " --realtime --backend sim");
  ASSERT_EQ(v.exitCode, 0) << v.out;
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto jv = nlohmann::json::parse(v.out), jr = nlohmann::json::parse(r.out);
  EXPECT_EQ(jr.at("backend"), "sim");
  EXPECT_EQ(jr.at("stop_reason"), "duration");
  EXPECT_NEAR(jr.at("t_end").get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(jr.at("travel").get<double>(), jv.at("travel").get<double>(), 1e-9);
  for (const auto& [joint, value] : jv.at("real").items()) {
    const double count = joint.rfind("theta", 0) == 0 ? 0.001 : 0.0005;
    EXPECT_NEAR(jr.at("real").at(joint).get<double>(), value.get<double>(), 2 * count) << joint;
    EXPECT_NEAR(jr.at("real_commanded").at(joint).get<double>(), value.get<double>(), 1e-9) << joint;
  }
  // It ran on the wall clock, and says how the loop kept its period.
  EXPECT_GE(jr.at("wall_t_end").get<double>(), 1.0 - 0.02);
  const auto& loop = jr.at("loop");
  EXPECT_DOUBLE_EQ(loop.at("period_ms").get<double>(), 10.0);
  EXPECT_GE(loop.at("cycles").get<int>(), 100);
  EXPECT_GE(loop.at("period_p50_ms").get<double>(), 9.0);  // never faster than the period
  EXPECT_GE(loop.at("period_p99_ms").get<double>(), loop.at("period_p50_ms").get<double>());
  EXPECT_GE(loop.at("period_max_ms").get<double>(), loop.at("period_p99_ms").get<double>());
  EXPECT_GE(loop.at("cycle_max_ms").get<double>(), loop.at("cycle_p50_ms").get<double>());
  EXPECT_GE(loop.at("overruns").get<int>(), 0);
  // The virtual-time run keeps its fields, and only those.
  EXPECT_FALSE(jv.contains("backend"));
  EXPECT_FALSE(jv.contains("loop"));
}
