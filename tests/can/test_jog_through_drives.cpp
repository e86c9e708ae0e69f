// The paper's Sec. 4.1 jog (SERS, +z at 6.5 in/s in {B}, stop at the first limit) run as a
// user runs it: vgt-drive-sim on a bus of its own, `vgt-sim jog --backend can` through it in
// real time, and the same jog in virtual time (`--backend sim`, the default) for reference.
//
// Tolerances, and why:
// - Both runs step the same law on the same Phi, the runtime's at the nominal period whatever
//   the host's timing. They differ only where they start: the CAN run from module FK of the
//   drives' encoder counts (10000 per inch or degree), the sim run from the description's
//   start, which lies on that count grid (45, 34.62 in, 0 and 1 deg), so up to rounding. A
//   rounding-sized difference can move the stopping step by one: t_end within one period
//   --dt, and everything else is compared on the sim run's trace at the earlier t_end, with
//   one step's change (the largest in the trace) allowed on top if the two t_end differ.
// - Measured real joints: each drive settles on its target's whole count (half a count of
//   quantization) and the jog waits until no count changes for 10 cycles (100 ms, five lag
//   time constants), so at most about one count of lag is left: 2 counts in all.
// - The commanded real joints and the path of {P} come from the law alone: 1e-6 (the trace
//   is written with 10 significant digits) and 1e-4 in over the 546 steps of travel.

#include "can_test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace vgt;
using namespace vgt::can::test;

#if defined(VGT_DRIVE_SIM) && defined(VGT_SIM_PATH)

namespace {

const QStringList kPaperJog{"jog",           "--frame",      "base",     "--rate",
                            "0,0,6.5,0,0,0", "--until-stop", "--limits", "stop",
                            "--model",       "paper",        "--dt",     "0.01"};
constexpr double kDt = 0.01;
constexpr double kCount = 1e-4;  // in (or deg) per encoder count, defaultCanConfig

// vgt-sim with these arguments; its JSON (stdout), or a failure naming what went wrong.
::testing::AssertionResult runVgtSim(const QStringList& args, nlohmann::json& out, double seconds) {
  ChildProgram p;
  p.process.setProcessChannelMode(QProcess::SeparateChannels);
  if (!p.start(VGT_SIM_PATH, args)) return ::testing::AssertionFailure() << "vgt-sim did not start";
  const bool ended = p.process.waitForFinished(static_cast<int>(seconds * 1000.0));
  const std::string stdoutText = p.process.readAllStandardOutput().toStdString();
  const std::string stderrText = p.process.readAllStandardError().toStdString();
  if (!ended)
    return ::testing::AssertionFailure() << "vgt-sim did not end within " << seconds << " s\n"
                                         << stderrText;
  if (p.process.exitCode() != 0)
    return ::testing::AssertionFailure() << "vgt-sim exit code " << p.process.exitCode() << "\n"
                                         << stderrText << stdoutText;
  try {
    out = nlohmann::json::parse(stdoutText);
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "not JSON: " << e.what() << "\n" << stdoutText;
  }
  return ::testing::AssertionSuccess();
}

// The virtual-time run's trace (--csv): one row per step, t then the named columns.
struct Trace {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  // A column by its name without the unit ("P.x" finds "P.x[in]").
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i].substr(0, columns[i].find('[')) == name) return static_cast<int>(i);
    return -1;
  }
};

Trace readTrace(const std::string& path) {
  Trace t;
  std::ifstream in(path);
  std::string line, cell;
  std::getline(in, line);
  std::stringstream header(line);
  while (std::getline(header, cell, ',')) t.columns.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::vector<double> v;
    while (std::getline(row, cell, ',')) v.push_back(std::stod(cell));
    t.rows.push_back(v);
  }
  return t;
}

// The drives' own positions as vgt-drive-sim's --status reports them: the last value printed
// for each joint (display units).
std::map<std::string, double> lastStatus(const std::string& output) {
  std::map<std::string, double> pos;
  std::stringstream in(output);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("node ", 0) != 0) continue;
    std::stringstream f(line);
    std::string word, id, joint;
    f >> word >> id >> joint;
    std::string last;
    for (std::string w; f >> w;) last = w;
    try {
      pos[joint] = std::stod(last);
    } catch (const std::exception&) {
    }
  }
  return pos;
}

// sers-8dof with a hardware.can section of the defaults' nodes and the cross-process window
// (an idle 2-core machine once went the default 3 cycles without the drives' replies): the one
// description both programs and both runs read. Its path, or empty with `why`.
std::string writeDescriptionWithWideWindow(std::string& why) {
  std::ifstream in(VGT_SOURCE_DIR "/resources/configs/sers-8dof.json");
  nlohmann::json d = nlohmann::json::parse(in, nullptr, false);
  if (d.is_discarded()) {
    why = "resources/configs/sers-8dof.json is not JSON";
    return {};
  }
  const auto m = loadManipulator("sers-8dof");
  nlohmann::json nodes = nlohmann::json::array();
  for (const auto& a : can::defaultCanConfig(*m).axes)
    nodes.push_back({{"joint", a.joint}, {"node_id", a.nodeId}});
  d["hardware"]["can"] = {{"plugin", "virtualcan"},
                          {"feedback_missing_cycles", kCrossProcessFeedbackMissingCycles},
                          {"nodes", nodes}};
  const auto path = std::filesystem::temp_directory_path() /
                    ("vgt-jog-sers-8dof-" + std::to_string(::getpid()) + ".json");
  std::ofstream out(path);
  out << d.dump(2);
  if (!out.flush()) {
    why = "cannot write " + path.string();
    return {};
  }
  return path.string();
}

}  // namespace

TEST(JogThroughDrives, PaperJogOverCanEndsWhereTheSimBackendEnds) {
  std::string why;
  const std::string description = writeDescriptionWithWideWindow(why);
  ASSERT_FALSE(description.empty()) << why;
  struct RemovedAtTheEnd {
    std::string path;
    ~RemovedAtTheEnd() {
      std::error_code ignored;
      std::filesystem::remove(path, ignored);
    }
  } removed{description};
  const QStringList jog = QStringList(kPaperJog)
                          << "--config" << QString::fromStdString(description);
  // The reference: virtual time, with its trace.
  const auto csv = std::filesystem::temp_directory_path() /
                   ("vgt-jog-ref-" + std::to_string(::getpid()) + ".csv");
  nlohmann::json sim;
  ASSERT_TRUE(
      runVgtSim(QStringList(jog) << "--csv" << QString::fromStdString(csv.string()), sim, 60.0));
  const Trace trace = readTrace(csv.string());
  std::filesystem::remove(csv);
  ASSERT_GT(trace.rows.size(), 10u);

  DriveSim drives;
  ASSERT_TRUE(drives.start(description, {"--status", "0.25", "--duration", "90"})) << drives.output;
  nlohmann::json can;
  ASSERT_TRUE(runVgtSim(QStringList(jog)
                            << "--backend"
                            << "can"
                            << "--can-plugin"
                            << "virtualcan"
                            << "--can-interface" << QString::fromStdString(drives.interface),
                        can, 60.0))
      << drives.output;
  // A status report or two after the master has let go.
  drives.waitForOutput("not every drive is Operation enabled", 2.0);
  drives.readFor(0.6);
  drives.kill();
  EXPECT_NE(drives.output.find("all drives Operation enabled"), std::string::npos) << drives.output;

  // The same end.
  EXPECT_EQ(can.at("backend"), "can");
  EXPECT_EQ(can.at("stop_reason"), sim.at("stop_reason"));
  EXPECT_EQ(can.at("stop_reason"), "joint_limit");
  EXPECT_EQ(can.at("limit"), sim.at("limit"));
  const double tCan = can.at("t_end").get<double>(), tSim = sim.at("t_end").get<double>();
  EXPECT_NEAR(tCan, tSim, kDt + 1e-9);
  // It ran on the wall clock: a jog of t_end cannot have taken less than t_end.
  EXPECT_GE(can.at("wall_t_end").get<double>(), tCan - 2 * kDt);

  // Everything else on the sim run's trace at the earlier t_end.
  ASSERT_EQ(trace.column("t"), 0);
  const auto col = [&](const std::string& name) {
    const int c = trace.column(name);
    EXPECT_GE(c, 0) << name;
    return static_cast<std::size_t>(std::max(c, 0));
  };
  const std::size_t px = col("P.x"), py = col("P.y"), pz = col("P.z");
  const double tAt = std::min(tCan, tSim);
  const bool sameStep = std::abs(tCan - tSim) < kDt / 2;
  std::size_t at = 0;
  double travel = 0.0, travelStep = 0.0;
  for (std::size_t k = 1; k < trace.rows.size(); ++k) {
    const auto& a = trace.rows[k - 1];
    const auto& b = trace.rows[k];
    const double d = std::hypot(b[px] - a[px], b[py] - a[py], b[pz] - a[pz]);
    travelStep = std::max(travelStep, d);
    if (b[0] > tAt + kDt / 2) continue;
    travel += d;
    at = k;
  }
  const auto& ref = trace.rows[at];
  ASSERT_NEAR(ref[0], tAt, 1e-6);
  // The largest change of a column from one step to the next: what one step more may add.
  const auto stepOf = [&](std::size_t c) {
    double m = 0.0;
    for (std::size_t k = 1; k < trace.rows.size(); ++k)
      m = std::max(m, std::abs(trace.rows[k][c] - trace.rows[k - 1][c]));
    return sameStep ? 0.0 : m;
  };
  EXPECT_NEAR(can.at("travel").get<double>(), travel, 1e-4 + (sameStep ? 0.0 : travelStep));
  EXPECT_NEAR(can.at("pose").at("z").get<double>(), ref[pz], 1e-6 + stepOf(pz));
  const std::map<std::string, double> status = lastStatus(drives.output);
  for (const auto& [joint, value] : can.at("real").items()) {
    const std::size_t c = col("L." + joint);
    EXPECT_NEAR(value.get<double>(), ref[c], 2 * kCount + stepOf(c)) << joint << " measured";
    EXPECT_NEAR(can.at("real_commanded").at(joint).get<double>(), ref[c], 1e-6 + stepOf(c))
        << joint << " commanded";
    // What the master read back is what the drives say they are at, to the count that the lag
    // may still have moved after the master stopped reading (their display: 4 digits).
    ASSERT_TRUE(status.count(joint)) << joint << "\n" << drives.output;
    EXPECT_NEAR(status.at(joint), value.get<double>(), 1.5 * kCount)
        << joint << " in vgt-drive-sim";
  }
  std::printf(
      "paper jog: sim t_end %.2f s travel %.4f in, %s; can t_end %.2f s travel %.4f in, %s, wall "
      "%.3f s, "
      "%d overruns, period p99 %.2f ms\n",
      tSim, sim.at("travel").get<double>(), sim.at("limit").get<std::string>().c_str(), tCan,
      can.at("travel").get<double>(), can.at("limit").get<std::string>().c_str(),
      can.at("wall_t_end").get<double>(), can.at("loop").at("overruns").get<int>(),
      can.at("loop").at("period_p99_ms").get<double>());
}

#endif
