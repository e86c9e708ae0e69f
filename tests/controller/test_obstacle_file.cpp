// Obstacle files for the null-space obstacle objective: what they describe, checked through
// distances computed by hand, and the errors for bad files.
#include "vgt/controller/controller.hpp"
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
  const auto obstacles = parseObstacles(
      file(R"({"type": "sphere", "name": "tank", "centre": [10, 0, 5], "radius": 2},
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
  EXPECT_EQ(errorOf(file(R"({"type": "sphere", "centre": [0, 0, 0]})")), "/obstacles/0/radius: required field is missing");
  EXPECT_EQ(errorOf(file(R"({"type": "sphere", "radius": 1})")), "/obstacles/0/centre: required field is missing");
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
  const auto obstacles = loadObstacles(VGT_SOURCE_DIR "/resources/configs/obstacles/sers-cell.json");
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
