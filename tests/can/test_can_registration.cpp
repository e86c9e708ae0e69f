// `--backend can` through the backend registry (vgt/runtime/backend_registry.hpp).

#include "vgt/can/can_backend.hpp"
#include "vgt/config.hpp"
#include "vgt/runtime/backend_registry.hpp"

#include <gtest/gtest.h>

using namespace vgt;
using namespace vgt::can;

TEST(CanSafety, RegisteredFactorySyncsAtTheRuntimePeriod) {
  // `--backend can` goes through the registry: the bus settings of the command line win over
  // the description's, and the SYNC runs at the runtime's period (here 100 Hz, where the
  // description would say 250), since a SYNC at another rate would drop or repeat set-points.
  registerCanBackend();
  const auto m = loadManipulator("sers-6dof");
  SteadyClock clock;
  BackendOptions o;
  o.configDescription = "sers-6dof";
  o.parameters["plugin"] = "virtualcan";
  o.parameters["interface"] = "can3";
  o.parameters["bitrate"] = "1000000";
  o.period = 0.01;
  auto b = createBackend("can", *m, clock, o);
  ASSERT_TRUE(b) << b.error();
  const auto* can = dynamic_cast<const CanBackend*>(b.value().get());
  ASSERT_NE(can, nullptr);
  EXPECT_EQ(can->config().plugin, "virtualcan");
  EXPECT_EQ(can->config().interface, "can3");
  EXPECT_EQ(can->config().bitrate, 1000000);
  EXPECT_DOUBLE_EQ(can->config().controlRateHz, 100.0);
  // A bitrate that is not a number is refused with the setting's name, before anything opens.
  o.parameters["bitrate"] = "1M";
  const auto badRate = createBackend("can", *m, clock, o);
  EXPECT_FALSE(badRate);
  EXPECT_NE(badRate.error().find("bitrate \"1M\""), std::string::npos) << badRate.error();
  o.parameters.erase("bitrate");
  o.configDescription = "/nonexistent/robot.json";
  const auto missing = createBackend("can", *m, clock, o);
  EXPECT_FALSE(missing);
  EXPECT_NE(missing.error().find("/nonexistent/robot.json"), std::string::npos) << missing.error();
}
