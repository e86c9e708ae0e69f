// vgt-sim jog --clearance against a sphere, a box and a capsule put in the path of a batten:
// every recorded step of the CSV is taken back through `vgt-sim real-to-virtual`, whose nodes
// and members are measured here with the test's own distances (tests/controller/
// independent_distance.hpp), not the program's.
#include "../controller/independent_distance.hpp"

#include "run_command.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace {

using RunResult = vgt::test::CommandResult;

RunResult run(const std::string& args) {
  const std::string cmd = std::string(VGT_SIM_PATH) + " " + args + " 2>&1";
  return vgt::test::runCommand(cmd);
}

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "vgt_clearance_" + std::to_string(::getpid()) + "_" + name;
}

// The real joints (display units) of every CSV row.
std::vector<std::vector<double>> realRows(const std::string& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<int> columns;
  {
    std::stringstream h(line);
    std::string cell;
    for (int k = 0; std::getline(h, cell, ','); ++k)
      if (cell.rfind("L.", 0) == 0) columns.push_back(k);
  }
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream r(line);
    std::string cell;
    std::vector<double> all;
    while (std::getline(r, cell, ',')) all.push_back(std::stod(cell));
    std::vector<double> real;
    for (int c : columns) real.push_back(all[static_cast<std::size_t>(c)]);
    rows.push_back(real);
  }
  return rows;
}

struct Member {
  Eigen::Vector3d a, b;
  std::string joint;
};

// The truss at real joints L, as vgt-sim prints it.
std::vector<Member> trussAt(const std::vector<double>& real) {
  std::string list;
  for (double v : real) list += (list.empty() ? "" : ",") + std::to_string(v);
  const RunResult r = run("real-to-virtual --real " + list);
  EXPECT_EQ(r.exitCode, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const auto& nodes = j.at("nodes");
  std::vector<Member> out;
  for (const auto& m : nodes.at("members")) {
    const auto& a = nodes.at("positions")[m.at("a").get<std::size_t>()];
    const auto& b = nodes.at("positions")[m.at("b").get<std::size_t>()];
    out.push_back({Eigen::Vector3d(a[0], a[1], a[2]), Eigen::Vector3d(b[0], b[1], b[2]),
                   m.value("joint", "")});
  }
  return out;
}

enum class Shape { Sphere, Box, Capsule };

struct Cell {
  Shape shape;
  Eigen::Vector3d centre;
  double radius = 1.5;                              // sphere, capsule
  Eigen::Vector3d half{1.5, 1.5, 1.0};              // box, axis-aligned
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();  // capsule, 3 in either side

  double distance(const Member& m) const {
    switch (shape) {
      case Shape::Sphere:
        return vgt::independent::segmentMinimum(m.a, m.b, [&](const Eigen::Vector3d& x) {
          return vgt::independent::pointSphere(x, centre, radius);
        });
      case Shape::Box:
        return vgt::independent::segmentMinimum(m.a, m.b, [&](const Eigen::Vector3d& x) {
          return vgt::independent::pointBox(x, centre, Eigen::Matrix3d::Identity(), half);
        });
      case Shape::Capsule:
        break;
    }
    return vgt::independent::segmentMinimum(m.a, m.b, [&](const Eigen::Vector3d& x) {
      return vgt::independent::pointCapsule(x, centre - 3.0 * axis, centre + 3.0 * axis, radius);
    });
  }
  double nearest(const std::vector<Member>& truss) const {
    double d = 1e300;
    for (const Member& m : truss) d = std::min(d, distance(m));
    return d;
  }
  // A far drum first, so that the obstacle's name is checked, then this one as "pipe".
  std::string file() const {
    std::ostringstream f;
    f << R"({"format": "vgt-obstacles", "version": 1, "obstacles": [)"
      << R"({"type": "sphere", "name": "drum", "centre": [-200, -200, 300], "radius": 5}, )";
    const Eigen::Vector3d c = centre;
    if (shape == Shape::Sphere)
      f << R"({"type": "sphere", "name": "pipe", "centre": [)" << c.x() << ", " << c.y() << ", "
        << c.z() << "], \"radius\": " << radius << "}";
    if (shape == Shape::Box)
      f << R"({"type": "box", "name": "pipe", "centre": [)" << c.x() << ", " << c.y() << ", "
        << c.z() << "], \"half_extents\": [" << half.x() << ", " << half.y() << ", " << half.z()
        << "]}";
    if (shape == Shape::Capsule) {
      const Eigen::Vector3d a = c - 3.0 * axis, b = c + 3.0 * axis;
      f << R"({"type": "capsule", "name": "pipe", "a": [)" << a.x() << ", " << a.y() << ", "
        << a.z() << "], \"b\": [" << b.x() << ", " << b.y() << ", " << b.z()
        << "], \"radius\": " << radius << "}";
    }
    f << "]}";
    return f.str();
  }
};

constexpr double kClearance = 2.0;
const char* kJog = "jog --rate 0,0,3,0,0,0 --dt 0.05";

// Where batten L21 passes in a jog with no obstacles: the first recorded step at which an
// obstacle of the shape centred on its midpoint leaves the truss at the start 1 in beyond
// the clearance.
Cell placeOnThePath(Shape shape) {
  const std::string csv = tempPath("free.csv");
  const RunResult r = run(std::string(kJog) + " --duration 8 --csv " + csv);
  EXPECT_EQ(r.exitCode, 0) << r.out;
  const auto rows = realRows(csv);
  std::remove(csv.c_str());
  const std::vector<Member> start = trussAt(rows.front());
  Cell c{shape, Eigen::Vector3d::Zero()};
  if (shape != Shape::Sphere) c.radius = 1.0;
  for (std::size_t k = 1; k < rows.size(); k += 2) {
    for (const Member& m : trussAt(rows[k]))
      if (m.joint == "L21") c.centre = 0.5 * (m.a + m.b);
    if (c.nearest(start) >= kClearance + 1.0) return c;
  }
  ADD_FAILURE() << "no place on the path";
  return c;
}

struct Jog {
  std::string out;  // the JSON report as printed
  std::vector<std::vector<double>> rows;
};

Jog jogInto(const Cell& c, const std::string& limits, double duration) {
  const std::string cell = tempPath("cell.json"), csv = tempPath("run.csv");
  std::ofstream(cell) << c.file();
  const RunResult r = run(std::string(kJog) + " --until-stop --duration " +
                          std::to_string(duration) + " --limits " + limits + " --clearance " +
                          std::to_string(kClearance) + " --obstacles " + cell + " --csv " + csv);
  std::remove(cell.c_str());
  EXPECT_EQ(r.exitCode, 0) << r.out;
  Jog j;
  j.out = r.out;
  j.rows = realRows(csv);
  std::remove(csv.c_str());
  // Every recorded step keeps the clearance (tolerance: the CSV's printed digits, 1e-5).
  for (std::size_t k = 0; k < j.rows.size(); ++k)
    EXPECT_GE(c.nearest(trussAt(j.rows[k])), kClearance - 1e-4) << limits << " row " << k;
  return j;
}

const char* name(Shape s) {
  return s == Shape::Sphere ? "sphere" : s == Shape::Box ? "box" : "capsule";
}

}  // namespace

// One test per shape, so that ctest runs the three (nine runs of vgt-sim) side by side.
class VgtSimClearance : public ::testing::TestWithParam<Shape> {};

TEST_P(VgtSimClearance, StopReportsTheMemberAndObstacleScaleAndSnsKeepTheClearance) {
  const Shape shape = GetParam();
  const Cell c = placeOnThePath(shape);
  const Jog stop = jogInto(c, "stop", 5.0);
  const auto report = nlohmann::json::parse(stop.out, nullptr, false);
  ASSERT_TRUE(report.is_object()) << stop.out;
  EXPECT_EQ(report.at("stop_reason"), "clearance");
  EXPECT_EQ(report.at("clearance"), kClearance);
  const auto& named = report.at("clearance_stop");
  ASSERT_TRUE(named.is_object()) << stop.out;
  EXPECT_EQ(named.at("obstacle"), "pipe");
  // The member named is one of the first module's, within one step's approach of the
  // clearance where it stopped, by the test's distance.
  const std::string member = named.at("member");
  EXPECT_EQ(member.rfind("module 1 ", 0), 0u) << member;
  const std::vector<Member> last = trussAt(stop.rows.back());
  EXPECT_LT(c.nearest(last), kClearance + 0.3);
  const auto& smallest = report.at("smallest_clearance");
  EXPECT_NEAR(smallest.at("distance").get<double>(), c.nearest(last), 1e-3);
  EXPECT_EQ(smallest.at("obstacle"), "pipe");

  const Jog scale = jogInto(c, "scale", 10.0);
  EXPECT_EQ(nlohmann::json::parse(scale.out).at("stop_reason"), "clearance");
  // sns goes on along the obstacle: {P} rises farther than with stop.
  const Jog sns = jogInto(c, "sns", 5.0);
  EXPECT_GT(nlohmann::json::parse(sns.out).at("travel").get<double>(),
            report.at("travel").get<double>() + 1.0);
}

INSTANTIATE_TEST_SUITE_P(EachShape, VgtSimClearance,
                         ::testing::Values(Shape::Sphere, Shape::Box, Shape::Capsule),
                         [](const ::testing::TestParamInfo<Shape>& i) { return name(i.param); });

TEST(VgtSimClearanceOption, BadClearanceIsRefusedNamingTheOption) {
  const RunResult r = run("jog --rate 0,0,1,0,0,0 --duration 0.1 --clearance -1");
  EXPECT_EQ(r.exitCode, 2) << r.out;
  EXPECT_NE(r.out.find("bad value for --clearance"), std::string::npos) << r.out;
}
