// libFuzzer harness of the obstacle file parser (vgt::parseObstacleSet).
#include "fuzz_support.hpp"

#include "vgt/controller/obstacle_file.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vgt;
  const std::string text(reinterpret_cast<const char*>(data), size);
  ObstacleSet set;
  try {
    set = parseObstacleSet(text, fuzz::kSource);
  } catch (const ConfigError& e) {
    fuzz::checkRefusal(e);
    return 0;
  } catch (const std::exception& e) {
    fuzz::finding("undocumented exception", e.what());
  }
  fuzz::check(set.obstacles.size() <= kMaxObstacles, "more obstacles than the cap");
  fuzz::check(set.names.size() == set.obstacles.size(), "a name per obstacle");
  // Every obstacle gives a finite distance: the controller's objective can use it.
  for (const Obstacle& o : set.obstacles) {
    const double d =
        distanceToObstacle(o, Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::Vector3d(-4.0, 5.0, 6.0));
    fuzz::check(std::isfinite(d), "an obstacle with a non-finite distance");
  }
  // What the cell editor would save reads back: the same count and names.
  try {
    const ObstacleSet back = parseObstacleSet(writeObstacleSet(set), fuzz::kSource);
    fuzz::check(back.obstacles.size() == set.obstacles.size() && back.names == set.names,
                "a written set reads back different");
  } catch (const std::exception& e) {
    fuzz::finding("a written set does not read back", e.what());
  }
  return 0;
}
