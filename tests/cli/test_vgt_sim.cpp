// Runs the vgt-sim program as a user would and checks what it prints against the paper's
// Sec. 4.1 numbers and the spec's straight-module formula, not against the library.
#include "run_command.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

namespace {

using RunResult = vgt::test::CommandResult;

RunResult run(const std::string& args, bool mergeStderr = false) {
  const std::string cmd =
      std::string(VGT_SIM_PATH) + " " + args + (mergeStderr ? " 2>&1" : " 2>/dev/null");
  return vgt::test::runCommand(cmd);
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
  for (int k = 0; k < 8; ++k)
    EXPECT_NEAR(jb.at("real")[static_cast<std::size_t>(k)].get<double>(), expected[k], 1e-9) << k;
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
      {"real-to-virtual --real 0,1,45,45,45,34.62,34.62,34.62 --config /nonexistent.json",
       "/nonexistent.json"},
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
  const std::string jog =
      "jog --rate 0,0,6.5,0,0,0 --duration 1 --limits stop --model paper --dt 0.01";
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
    EXPECT_NEAR(jr.at("real_commanded").at(joint).get<double>(), value.get<double>(), 1e-9)
        << joint;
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
  // A count of cycles (how an overrun is counted: tests/runtime/test_loop_statistics.cpp).
  ASSERT_TRUE(loop.at("overruns").is_number_unsigned()) << loop.dump();
  EXPECT_LE(loop.at("overruns").get<int>(), loop.at("cycles").get<int>());
  // The virtual-time run keeps its fields, and only those.
  EXPECT_FALSE(jv.contains("backend"));
  EXPECT_FALSE(jv.contains("loop"));
}

namespace {

// The command under `timeout`: a hang shows as exit code 124, never as a stuck test.
RunResult runBounded(const std::string& args, int seconds = 30) {
  return run("--help >/dev/null; timeout " + std::to_string(seconds) + " " +
                 std::string(VGT_SIM_PATH) + " " + args,
             true);
}

std::string tempPath(const std::string& name) {
  return "/tmp/vgt_cli_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace

TEST(VgtSimJog, OptionsOutsideTheirRangesFailInBoundedTime) {
  struct Case {
    const char* args;
    const char* says;
  };
  const Case cases[] = {
      // A period this short would need 6e9 steps for --until-stop's ten minutes: a hang.
      {"jog --dt 1e-7 --until-stop --rate 0,0,1,0,0,0",
       "bad value for --dt: must be in [0.0001, 1] s, found 1e-07"},
      // Zero steps, and yet exit 0.
      {"jog --dt 1e-300 --duration 1 --rate 0,0,1,0,0,0", "bad value for --dt"},
      {"jog --dt 0.0001 --duration 3000 --rate 0,0,1,0,0,0", "is 3e+07 steps, more than 1000000"},
      {"jog --duration 1e9 --rate 0,0,1,0,0,0", "bad value for --duration: must be in (0, 3600] s"},
      {"jog --duration abc --rate 0,0,1,0,0,0", "'abc' is not a number"},
      {"jog --duration 1,2 --rate 0,0,1,0,0,0", "expected one number"},
      {"jog --duration 1 --rate 0,0,1,0,0,0,", "needs a comma-separated list of numbers"},
      // Reported a travel of 0 and exit 0.
      {"jog --rate 0,0,1e155,0,0,0 --duration 1",
       "the linear rate 1e+155 in/s exceeds the speed limit of 12 in/s"},
      {"jog --rate 0,0,0,0,0,45 --duration 1",
       "the angular rate 45 deg/s exceeds the speed limit of 30 deg/s"},
      {"jog --rate 0,0,nan,0,0,0 --duration 1", "'nan' is not a number"},
      // Accepted and jogged from L11 = 60 in, beyond its 55.5 in maximum.
      {"jog --real 0,1,60,45,45,34.62,34.62,34.62 --duration 0.1 --rate 0,0,1,0,0,0",
       "bad value for --real: L11 = 60, outside its limits [39, 55.5]"},
      {"jog --virtual 0,1,0,0,29,0,0,20.72 --duration 0.1 --rate 0,0,1,0,0,0",
       "bad value for --virtual: it needs L11 = 37.2"},
      {"jog --nullspace ones:-5 --duration 0.1", "the gain must be in [0, 1000], found -5"},
      {"jog --nullspace limits:1e9 --duration 0.1", "the gain must be in [0, 1000]"},
      {"jog --csv /nonexistent-dir/run.csv --duration 0.1",
       "bad value for --csv: /nonexistent-dir/run.csv: cannot create"},
      {"jog --config /dev/zero --duration 0.1", "not a regular file (a character device)"},
  };
  for (const auto& c : cases) {
    const RunResult r = runBounded(c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args << " -> " << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << " -> " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.args << " -> " << r.out;
  }
}

TEST(VgtSimJog, TheLimitsThemselvesAreAccepted) {
  // At the edges of the ranges the run happens: the checks refuse only what is outside.
  EXPECT_EQ(runBounded("jog --rate 0,0,12,0,0,0 --duration 0.05").exitCode, 0);
  EXPECT_EQ(runBounded("jog --rate 0,0,0,0,0,30 --duration 0.05").exitCode, 0);
  EXPECT_EQ(
      runBounded("jog --real 0,1,55.5,45,45,34.62,34.62,34.62 --duration 0.05 --rate 0,0,-1,0,0,0")
          .exitCode,
      0);
  // A duration shorter than one step runs one step, not none.
  const RunResult r = runBounded("jog --dt 0.01 --duration 0.001 --rate 0,0,1,0,0,0");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NEAR(nlohmann::json::parse(r.out.substr(r.out.find('{'))).at("t_end").get<double>(), 0.01,
              1e-12);
}

TEST(VgtSimJog, AFifoAsADescriptionIsRefusedNotWaitedFor) {
  const std::string fifo = tempPath("fifo.json");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const RunResult r = runBounded("jog --config " + fifo + " --duration 0.1", 10);
  ::unlink(fifo.c_str());
  EXPECT_EQ(r.exitCode, 2) << r.out;
  EXPECT_NE(r.out.find(fifo + ": /: not a regular file (a FIFO)"), std::string::npos) << r.out;
}

TEST(VgtSimJog, AnObstacleHoldingTheStartIsNamed) {
  // Where the batten L11 runs at the start, from the program's own description of the truss.
  const RunResult d = run("real-to-virtual --real 0,1,45,45,45,34.62,34.62,34.62");
  ASSERT_EQ(d.exitCode, 0);
  const auto j = nlohmann::json::parse(d.out);
  const auto& nodes = j.at("nodes");
  std::array<double, 3> mid{};
  bool found = false;
  for (const auto& mem : nodes.at("members")) {
    if (mem.value("joint", "") != "L11") continue;
    const auto& a = nodes.at("positions")[mem.at("a").get<std::size_t>()];
    const auto& b = nodes.at("positions")[mem.at("b").get<std::size_t>()];
    for (int k = 0; k < 3; ++k)
      mid[static_cast<std::size_t>(k)] = 0.5 * (a[k].get<double>() + b[k].get<double>());
    found = true;
  }
  ASSERT_TRUE(found);
  const std::string cell = tempPath("cell.json");
  {
    std::ofstream f(cell);
    f << R"({"format": "vgt-obstacles", "version": 1, "obstacles": [{"type": "sphere", "name": "drum", "centre": [)"
      << mid[0] << ", " << mid[1] << ", " << mid[2] << R"(], "radius": 0.5}]})";
  }
  const RunResult r =
      runBounded("jog --rate 0,3,0,0,0,0 --duration 1 --nullspace obstacles:5 --obstacles " + cell);
  std::remove(cell.c_str());
  EXPECT_EQ(r.exitCode, 2) << r.out;
  EXPECT_NE(r.out.find("bad value for --obstacles: obstacle 'drum' holds L11 at the start"),
            std::string::npos)
      << r.out;
}

TEST(VgtSimJog, TheCsvReplacesTheOldRecordingOnlyWhenTheRunIsDone) {
  const std::string csv = tempPath("run.csv");
  { std::ofstream(csv) << "old recording\n"; }
  const RunResult r = runBounded("jog --rate 0,0,1,0,0,0 --duration 0.1 --csv " + csv);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t[s],phi.", 0), 0u) << header;
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 11);  // t = 0 and ten steps of 0.01 s
  std::remove(csv.c_str());
  // No temporary file of it is left in /tmp.
  const RunResult ls = run("--help >/dev/null; ls -a /tmp | grep -c '^\\.vgt_cli_" +
                           std::to_string(::getpid()) + "_run.csv.tmp-'");
  EXPECT_EQ(ls.out, "0\n");
}

namespace {

struct Csv {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const {
    const auto it = std::find(columns.begin(), columns.end(), name);
    EXPECT_NE(it, columns.end()) << name;
    return static_cast<std::size_t>(it - columns.begin());
  }
};

Csv readCsv(const std::string& path) {
  Csv c;
  std::ifstream in(path);
  std::string line, cell;
  std::getline(in, line);
  std::stringstream header(line);
  while (std::getline(header, cell, ',')) c.columns.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::vector<double> v;
    while (std::getline(row, cell, ',')) v.push_back(std::stod(cell));
    c.rows.push_back(v);
  }
  return c;
}

}  // namespace

// The two runs write one CSV format: every column named with its unit, the same columns, and
// for the same jog on the simulated backend the same rows. The values are checked against the
// command itself: a +z jog in {B} at 6.5 in/s moves {P} by 0.065 in per 0.01 s step, and the
// start is the description's (theta2 = 1 deg, L11 = 45 in, as real-to-virtual reports it).
TEST(VgtSimJog, BothRunsWriteTheSameCsvWithUnitsInItsHeader) {
  const std::string jog = "jog --rate 0,0,6.5,0,0,0 --duration 0.5 --limits stop --model paper";
  const std::string virtualCsv = tempPath("virtual.csv"), realtimeCsv = tempPath("realtime.csv");
  const RunResult v = runBounded(jog + " --csv " + virtualCsv);
  const RunResult r = runBounded(jog + " --realtime --backend sim --csv " + realtimeCsv);
  ASSERT_EQ(v.exitCode, 0) << v.out;
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const Csv a = readCsv(virtualCsv), b = readCsv(realtimeCsv);
  std::remove(virtualCsv.c_str());
  std::remove(realtimeCsv.c_str());

  const std::vector<std::string> expected = {
      "t[s]",          "phi.theta1[deg]", "phi.theta2[deg]", "phi.alpha1[deg]", "phi.beta1[deg]",
      "phi.r1[in]",    "phi.alpha2[deg]", "phi.beta2[deg]",  "phi.r2[in]",      "L.theta1[deg]",
      "L.theta2[deg]", "L.L11[in]",       "L.L21[in]",       "L.L31[in]",       "L.L12[in]",
      "L.L22[in]",     "L.L32[in]",       "P.x[in]",         "P.y[in]",         "P.z[in]"};
  EXPECT_EQ(a.columns, expected);
  EXPECT_EQ(b.columns, expected);
  ASSERT_EQ(a.rows.size(), 51u);  // t = 0 and fifty steps of 0.01 s
  ASSERT_EQ(b.rows.size(), a.rows.size());

  const std::size_t t = a.column("t[s]"), z = a.column("P.z[in]"), x = a.column("P.x[in]");
  EXPECT_NEAR(a.rows[0][a.column("L.theta2[deg]")], 1.0, 1e-9);
  EXPECT_NEAR(a.rows[0][a.column("L.L11[in]")], 45.0, 1e-9);
  for (std::size_t k = 1; k < a.rows.size(); ++k) {
    EXPECT_NEAR(a.rows[k][t], 0.01 * static_cast<double>(k), 1e-9) << k;
    EXPECT_NEAR(a.rows[k][z] - a.rows[k - 1][z], 0.065, 1e-3) << k;
    EXPECT_NEAR(a.rows[k][x], a.rows[0][x], 1e-3) << k;
  }
  // The JSON's end is the last row, in the same units.
  const auto jv = nlohmann::json::parse(v.out.substr(v.out.find('{')));
  EXPECT_NEAR(a.rows.back()[z], jv.at("pose").at("z").get<double>(), 1e-6);
  EXPECT_NEAR(a.rows.back()[a.column("L.theta2[deg]")], jv.at("real").at("theta2").get<double>(),
              1e-6);
  for (std::size_t k = 0; k < a.rows.size(); ++k)
    for (std::size_t c = 0; c < a.columns.size(); ++c)
      EXPECT_NEAR(b.rows[k][c], a.rows[k][c], 1e-6) << a.columns[c] << " row " << k;
}
