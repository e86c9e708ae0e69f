// Obstacle files for the null-space obstacle objective: what they describe, checked through
// distances computed by hand, and the errors for bad files.
#include "vgt/controller/controller.hpp"
#include "vgt/controller/obstacle_check.hpp"
#include "vgt/controller/obstacle_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

using namespace vgt;

namespace {

std::string file(const std::string& obstacles) {
  return R"({"format": "vgt-obstacles", "version": 1, "units": {"length": "in", "angle": "deg"}, "obstacles": [)" +
         obstacles + "]}";
}

// The ConfigError's JSON pointer and reason, or "no error".
std::string errorOf(const std::string& text) {
  try {
    parseObstacles(text, "obstacles.json");
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "obstacles.json");
    return e.path() + ": " + e.reason();
  }
  return "no error";
}

}  // namespace

TEST(ObstacleFile, DescribesSpheresBoxesAndCapsulesInBase) {
  const auto obstacles =
      parseObstacles(file(R"({"type": "sphere", "name": "tank", "centre": [10, 0, 5], "radius": 2},
              {"type": "box", "centre": [0, 20, 0], "rpy": [0, 0, 90], "half_extents": [4, 1, 1]},
              {"type": "capsule", "a": [0, 0, 30], "b": [10, 0, 30], "radius": 1.5})"),
                     "obstacles.json");
  ASSERT_EQ(obstacles.size(), 3u);
  // Sphere: |p - c| - r.
  EXPECT_NEAR(distanceToObstacle(obstacles[0], Eigen::Vector3d(10, 0, 12)), 7.0 - 2.0, 1e-12);
  // Box turned 90 deg about z: its 4-inch half extent now lies along y of {B}.
  EXPECT_NEAR(distanceToObstacle(obstacles[1], Eigen::Vector3d(0, 20 + 4 + 3, 0)), 3.0, 1e-9);
  EXPECT_NEAR(distanceToObstacle(obstacles[1], Eigen::Vector3d(1 + 3, 20, 0)), 3.0, 1e-9);
  // Capsule: distance to the segment minus the radius.
  EXPECT_NEAR(distanceToObstacle(obstacles[2], Eigen::Vector3d(5, 0, 34)), 4.0 - 1.5, 1e-12);
  EXPECT_NEAR(distanceToObstacle(obstacles[2], Eigen::Vector3d(13, 0, 34)), 5.0 - 1.5, 1e-12);
}

TEST(ObstacleFile, BadFilesNameTheFieldAndTheReason) {
  EXPECT_EQ(errorOf(file(R"({"type": "sphere", "centre": [0, 0, 0]})")),
            "/obstacles/0/radius: required field is missing");
  EXPECT_EQ(errorOf(file(R"({"type": "sphere", "radius": 1})")),
            "/obstacles/0/centre: required field is missing");
  EXPECT_EQ(errorOf(file(R"({"type": "sphere", "centre": [0, 0, 0], "radius": -1})")),
            "/obstacles/0/radius: must be positive, found -1");
  EXPECT_EQ(errorOf(file(R"({"type": "cone", "centre": [0, 0, 0]})")),
            "/obstacles/0/type: unknown obstacle type \"cone\" (expected sphere, box or capsule)");
  EXPECT_EQ(errorOf(file(R"({"type": "box", "centre": [0, 0, 0], "half_extents": [1, 0, 1]})")),
            "/obstacles/0/half_extents/1: must be positive");
  EXPECT_EQ(errorOf(file(R"({"type": "capsule", "a": [0, 0], "b": [1, 0, 0], "radius": 1})")),
            "/obstacles/0/a: expected 3 numbers, found 2");
  EXPECT_EQ(errorOf(R"({"format": "vgt-manipulator", "version": 1, "obstacles": []})"),
            "/format: expected \"vgt-obstacles\"");
  const std::string syntax = errorOf("{\"format\": \"vgt-obstacles\",\n \"version\": 1,, }");
  EXPECT_NE(syntax.find("JSON syntax error at line 2"), std::string::npos) << syntax;
  try {
    loadObstacles("/nonexistent/obstacles.json");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/obstacles.json");
    EXPECT_EQ(e.reason(), "cannot open: No such file or directory");
  }
}

TEST(ObstacleFile, TheShippedExampleLoadsAndClearsTheStartPose) {
  const auto obstacles =
      loadObstacles(VGT_SOURCE_DIR "/resources/configs/obstacles/sers-cell.json");
  ASSERT_EQ(obstacles.size(), 3u);
  // Every real truss member of SERS at the Sec. 4.1 start is clear of the example cell, and
  // within reach of it, so that the objective has something to do.
  const auto m = loadManipulator("sers-8dof");
  ControllerSettings s;
  s.obstacles = obstacles;
  ResolvedRateController c(*m, s);
  const double d = c.obstacleDistance();
  EXPECT_GT(d, 0.0);
  EXPECT_LT(d, 40.0);
}

TEST(ObstacleFile, RefusesMoreThanTheCap) {
  auto many = [](std::size_t n) {
    std::string list;
    for (std::size_t i = 0; i < n; ++i)
      list += std::string(i ? "," : "") + R"({"type": "sphere", "centre": [)" + std::to_string(i) +
              R"(, 0, 0], "radius": 1})";
    return file(list);
  };
  EXPECT_EQ(parseObstacles(many(kMaxObstacles), "obstacles.json").size(), kMaxObstacles);
  EXPECT_EQ(errorOf(many(kMaxObstacles + 1)),
            "/obstacles: " + std::to_string(kMaxObstacles + 1) + " obstacles, more than the " +
                std::to_string(kMaxObstacles) + " the controller can check every cycle");
}

TEST(ObstacleFile, ValuesOfAPlausibleMagnitudeOverflowAndVersion) {
  EXPECT_EQ(errorOf(file(R"({"type": "sphere", "centre": [0, 0, 0], "radius": 1e308})")),
            "/obstacles/0/radius: must not exceed 10000 in, found 1e+308");
  EXPECT_EQ(errorOf(file(R"({"type": "sphere", "centre": [0, -1e300, 0], "radius": 1})")),
            "/obstacles/0/centre/1: must lie in [-10000, 10000] in, found -1e+300");
  EXPECT_EQ(
      errorOf(file(
          R"({"type": "box", "centre": [0, 0, 0], "rpy": [0, 1e4, 0], "half_extents": [1, 1, 1]})")),
      "/obstacles/0/rpy/1: must lie in [-360, 360] deg, found 10000");
  EXPECT_EQ(errorOf(file(R"({"type": "capsule", "a": [0, 0, 0], "b": [1, 0, 1e999], "radius": 1})"))
                .rfind("/obstacles/0/b/2: number out of range", 0),
            0u);
  EXPECT_EQ(errorOf(R"({"format": "vgt-obstacles", "version": 4294967297, "obstacles": []})"),
            "/version: unsupported version 4294967297 (this program reads version 1)");
}

TEST(ObstacleFile, NamesAreKept) {
  const ObstacleSet set = parseObstacleSet(
      file(R"({"type": "sphere", "name": "tank", "centre": [10, 0, 5], "radius": 2},
              {"type": "capsule", "a": [0, 0, 30], "b": [10, 0, 30], "radius": 1.5})"),
      "obstacles.json");
  ASSERT_EQ(set.names.size(), 2u);
  EXPECT_EQ(set.names[0], "tank");
  EXPECT_EQ(set.names[1], "obstacle 2");
}

TEST(ObstacleFile, AnObstacleHoldingTheStartIsNamed) {
  const auto m = loadManipulator("sers-8dof");
  JointVector phi;
  ASSERT_EQ(m->realToVirtual(*m->startReal, phi), KinematicsStatus::Ok);
  const TrussGeometry g = m->geometry(phi);
  // The batten L11: a sphere of radius 0.5 around its middle holds it; one 3 in beyond the
  // tip of the tool holds nothing.
  const TrussMember* l11 = nullptr;
  for (const auto& mem : g.members)
    if (mem.kind == MemberKind::Actuator &&
        m->realNames()[static_cast<std::size_t>(mem.realIndex)] == "L11")
      l11 = &mem;
  ASSERT_NE(l11, nullptr);
  const Eigen::Vector3d mid =
      0.5 * (g.nodes[static_cast<std::size_t>(l11->a)] + g.nodes[static_cast<std::size_t>(l11->b)]);
  ObstacleSet set;
  set.obstacles = {SphereObstacle{Eigen::Vector3d(0, 0, -500), 1.0}, SphereObstacle{mid, 0.5}};
  set.names = {"far", "tank"};
  const auto contacts = obstaclesHoldingTruss(*m, phi, set);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0].obstacle, 1u);
  EXPECT_EQ(contacts[0].obstacleName, "tank");
  EXPECT_LE(contacts[0].distance, -0.5 + 1e-9);  // the member runs through the centre
  // The batten through the centre is the deepest member; others may cross the sphere too.
  EXPECT_EQ(contacts[0].member, "L11");
  EXPECT_EQ(describeContacts(contacts).rfind("obstacle 'tank' holds L11 at the start", 0), 0u)
      << describeContacts(contacts);
  // The shipped example cell holds nothing at the start.
  EXPECT_TRUE(
      obstaclesHoldingTruss(
          *m, phi, loadObstacleSet(VGT_SOURCE_DIR "/resources/configs/obstacles/sers-cell.json"))
          .empty());
}
