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
  o.canPlugin = "virtualcan";
  o.canInterface = "can3";
  o.canBitrate = 1000000;
  o.period = 0.01;
  std::string err;
  auto b = createBackend("can", *m, clock, o, &err);
  ASSERT_TRUE(b) << err;
  const auto* can = dynamic_cast<const CanBackend*>(b.get());
  ASSERT_NE(can, nullptr);
  EXPECT_EQ(can->config().plugin, "virtualcan");
  EXPECT_EQ(can->config().interface, "can3");
  EXPECT_EQ(can->config().bitrate, 1000000);
  EXPECT_DOUBLE_EQ(can->config().controlRateHz, 100.0);
  o.configDescription = "/nonexistent/robot.json";
  EXPECT_FALSE(createBackend("can", *m, clock, o, &err));
  EXPECT_NE(err.find("/nonexistent/robot.json"), std::string::npos) << err;
}
