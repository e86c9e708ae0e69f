// The pieces without a bus: SDO and CiA 402 coding, the hardware.can schema, the bus load.

#include "vgt/can/bus_load.hpp"
#include "vgt/can/can_config.hpp"
#include "vgt/can/canopen.hpp"
#include "vgt/can/cia402_axis.hpp"
#include "vgt/config.hpp"
#include "vgt/hardware/sim_backend.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace vgt;
using namespace vgt::can;

TEST(CanOpenCoding, ExpeditedSdoFramesFollowCia301) {
  // Download of one byte (mode 8) to 0x6060:00: ccs 1, n = 3, e = s = 1 -> 0x2F.
  const auto d = sdo::downloadRequest(0x6060, 0, 8, 1);
  EXPECT_EQ(d, (sdo::Frame{0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0}));
  EXPECT_EQ(sdo::downloadRequest(0x1017, 0, 20, 2)[0], 0x2B);
  EXPECT_EQ(sdo::downloadRequest(0x607A, 0, 0x12345678, 4),
            (sdo::Frame{0x23, 0x7A, 0x60, 0, 0x78, 0x56, 0x34, 0x12}));
  EXPECT_EQ(sdo::uploadRequest(0x1000, 0), (sdo::Frame{0x40, 0x00, 0x10, 0, 0, 0, 0, 0}));
  EXPECT_EQ(sdo::uploadResponse(0x1000, 0, 0x00020192, 4)[0], 0x43);
  EXPECT_EQ(sdo::downloadResponse(0x6060, 0)[0], 0x60);
  const auto a = sdo::abort(0x6064, 0, sdo::kAbortReadOnly);
  EXPECT_EQ(a, (sdo::Frame{0x80, 0x64, 0x60, 0, 0x02, 0x00, 0x01, 0x06}));
  // And back.
  auto m = sdo::decode(d.data(), 8, false);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, sdo::Message::Kind::DownloadRequest);
  EXPECT_EQ(m->index, 0x6060);
  EXPECT_EQ(m->size, 1);
  EXPECT_EQ(m->value, 8u);
  m = sdo::decode(a.data(), 8, true);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, sdo::Message::Kind::Abort);
  EXPECT_EQ(m->value, sdo::kAbortReadOnly);
  const auto up = sdo::uploadResponse(0x6041, 0, 0x0237, 2);
  m = sdo::decode(up.data(), 8, true);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, sdo::Message::Kind::UploadResponse);
  EXPECT_EQ(m->size, 2);
  EXPECT_EQ(m->value, 0x0237u);
  EXPECT_FALSE(sdo::decode(up.data(), 7, true)) << "an SDO is always 8 bytes";
  // Segmented download initiate (e = 0) is not supported: reported as such.
  const std::uint8_t seg[8] = {0x21, 0x00, 0x10, 0, 10, 0, 0, 0};
  EXPECT_EQ(sdo::decode(seg, 8, false)->kind, sdo::Message::Kind::Unsupported);
  EXPECT_NE(sdo::abortText(sdo::kAbortNoObject).find("does not exist"), std::string::npos);
}

TEST(CanOpenCoding, Cia402StatuswordAndControlword) {
  EXPECT_EQ(decodeStatusword(0x0250), DriveState::SwitchOnDisabled);
  EXPECT_EQ(decodeStatusword(0x0231), DriveState::ReadyToSwitchOn);
  EXPECT_EQ(decodeStatusword(0x0233), DriveState::SwitchedOn);
  EXPECT_EQ(decodeStatusword(0x1237), DriveState::OperationEnabled);
  EXPECT_EQ(decodeStatusword(0x0217), DriveState::QuickStopActive);
  EXPECT_EQ(decodeStatusword(0x0218), DriveState::Fault);
  EXPECT_EQ(decodeStatusword(0x021F), DriveState::FaultReactionActive);
  for (DriveState s :
       {DriveState::SwitchOnDisabled, DriveState::ReadyToSwitchOn, DriveState::SwitchedOn,
        DriveState::OperationEnabled, DriveState::QuickStopActive, DriveState::Fault})
    EXPECT_EQ(decodeStatusword(statusBits(s)), s) << driveStateName(s);
  EXPECT_EQ(decodeControlword(cw::kShutdown), DriveCommand::Shutdown);
  EXPECT_EQ(decodeControlword(cw::kSwitchOn), DriveCommand::SwitchOn);
  EXPECT_EQ(decodeControlword(cw::kEnableOperation), DriveCommand::EnableOperation);
  EXPECT_EQ(decodeControlword(cw::kQuickStop), DriveCommand::QuickStop);
  EXPECT_EQ(decodeControlword(cw::kDisableVoltage), DriveCommand::DisableVoltage);
  // The master's way to Operation enabled: fault reset as an edge, then 6, 7, 15.
  Cia402Axis axis;
  const auto towardsEnabled = [&axis](DriveState s) {
    axis.update(statusBits(s));
    return axis.controlword(Cia402Axis::Goal::Enable, true);
  };
  EXPECT_EQ(towardsEnabled(DriveState::Fault), cw::kFaultReset);
  EXPECT_EQ(towardsEnabled(DriveState::Fault), cw::kDisableVoltage);
  EXPECT_EQ(towardsEnabled(DriveState::Fault), cw::kFaultReset);
  EXPECT_EQ(towardsEnabled(DriveState::SwitchOnDisabled), cw::kShutdown);
  EXPECT_EQ(towardsEnabled(DriveState::ReadyToSwitchOn), cw::kSwitchOn);
  EXPECT_EQ(towardsEnabled(DriveState::SwitchedOn), cw::kEnableOperation);
  EXPECT_EQ(towardsEnabled(DriveState::QuickStopActive), cw::kDisableVoltage);
  // Without a validated target reference, never further than Switch on; holding and operating
  // are quick stop and enable operation whatever the state.
  axis.update(statusBits(DriveState::SwitchedOn));
  EXPECT_EQ(axis.controlword(Cia402Axis::Goal::Enable, false), cw::kSwitchOn);
  EXPECT_EQ(axis.controlword(Cia402Axis::Goal::Hold, true), cw::kQuickStop);
  EXPECT_EQ(axis.controlword(Cia402Axis::Goal::Operate, false), cw::kEnableOperation);
}

TEST(CanBusLoad, WorstCaseFrameSizesAndLoad) {
  EXPECT_EQ(frameBits(0), 55);   // SYNC
  EXPECT_EQ(frameBits(1), 65);   // heartbeat
  EXPECT_EQ(frameBits(6), 115);  // our PDOs
  EXPECT_EQ(frameBits(8), 135);  // the classic worst case of a full frame
  const BusLoad b = busLoad(6, 250.0, 500000, 20);
  EXPECT_DOUBLE_EQ(b.bitsPerCycle, 55 + 12 * 115);
  EXPECT_NEAR(b.load, (1435.0 * 250 + 6 * 65 * 50) / 500000.0, 1e-12);
  EXPECT_NEAR(busLoad(6, b.maxRateHz, 500000, 20).load, 1.0, 1e-9);
}

namespace {
std::string withCan(const std::string& canJson) {
  std::string text = builtinConfigText("sers-6dof");
  const auto brace = text.rfind('}');
  return text.substr(0, brace) + ",\n\"hardware\": {\"can\": " + canJson + "}\n}";
}
std::string errorOf(const std::string& canJson) {
  const auto m = loadManipulator("sers-6dof");
  try {
    parseCanConfig(withCan(canJson), "test.json", *m);
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "test.json");
    return e.path() + ": " + e.reason();
  }
  return "no error";
}
const char* kNodes =
    R"("nodes": [{"joint": "L11", "node_id": 11, "counts_per_unit": 2000, "direction": -1, "offset": 30},
                 {"joint": "L21", "node_id": 12}, {"joint": "L31", "node_id": 13},
                 {"joint": "L12", "node_id": 21}, {"joint": "L22", "node_id": 22}, {"joint": "L32", "node_id": 23}])";
}  // namespace

TEST(CanConfigSchema, ReadsTheHardwareSectionAndItsUnits) {
  const auto m = loadManipulator("sers-6dof");
  const CanConfig c = parseCanConfig(
      withCan(std::string(R"({"interface": "can1", "bitrate": 1000000, "control_rate_hz": 500, )") +
              kNodes + "}"),
      "test.json", *m);
  EXPECT_EQ(c.interface, "can1");
  EXPECT_EQ(c.bitrate, 1000000);
  EXPECT_DOUBLE_EQ(c.controlRateHz, 500.0);
  ASSERT_EQ(c.axes.size(), 6u);
  const AxisConfig& a = c.axes[static_cast<std::size_t>(m->realIndex("L11"))];
  EXPECT_EQ(a.nodeId, 11);
  EXPECT_EQ(a.direction, -1);
  // 45 in = 30 in + (-1) * counts / 2000  ->  counts = -30000.
  EXPECT_EQ(a.toCounts(45.0), -30000);
  EXPECT_DOUBLE_EQ(a.fromCounts(-30000), 45.0);
  EXPECT_DOUBLE_EQ(a.minPosition, m->realMin()[a.jointIndex]);
}

TEST(CanConfigSchema, ErrorsNameThePathAndTheReason) {
  EXPECT_EQ(errorOf(R"({"nodes": [], "bogus": 1})"),
            "/hardware/can/bogus: unknown field (expected one of: bitrate, control_rate_hz, "
            "enable_timeout_ms, feedback_missing_cycles, following_error_cycles, "
            "heartbeat_producer_ms, heartbeat_timeout_ms, interface, nodes, plugin, "
            "realtime_priority, sdo_timeout_ms, set_bitrate)");
  EXPECT_EQ(errorOf(R"({"nodes": [{"joint": "L99", "node_id": 1}]})").substr(0, 30),
            "/hardware/can/nodes/0/joint: n");
  EXPECT_EQ(
      errorOf(R"({"nodes": [{"joint": "L11", "node_id": 1}, {"joint": "L21", "node_id": 1}]})"),
      "/hardware/can/nodes/1/node_id: node id 1 is used twice");
  EXPECT_EQ(errorOf(R"({"nodes": [{"joint": "L11", "node_id": 128}]})"),
            "/hardware/can/nodes/0/node_id: must be in [1, 127], found 128");
  EXPECT_EQ(errorOf(R"({"nodes": [{"joint": "L11", "node_id": 1, "direction": 0}]})"),
            "/hardware/can/nodes/0/direction: must be 1 or -1, found 0");
  EXPECT_EQ(errorOf(R"({"nodes": [{"joint": "L11", "node_id": 1}]})"),
            "/hardware/can/nodes: real joint L21 has no node (every real joint needs one)");
  EXPECT_EQ(errorOf(R"({"heartbeat_producer_ms": 100, "heartbeat_timeout_ms": 50, "nodes": []})")
                .substr(0, 35),
            "/hardware/can/heartbeat_timeout_ms:");
  EXPECT_EQ(errorOf(R"({"control_rate_hz": 2000, "nodes": []})"),
            "/hardware/can/control_rate_hz: must not exceed 1000 Hz, found 2000");
}

TEST(CanConfigSchema, TheExampleInResourcesParses) {
  const std::string path =
      std::string(VGT_SOURCE_DIR) + "/resources/configs/hardware/sers-6dof-can.json";
  const auto m = loadManipulatorFile(path);
  const CanConfig c = loadCanConfig(path, *m);
  EXPECT_EQ(c.axes.size(), 6u);
  EXPECT_EQ(c.axes[0].nodeId, 1);
}

TEST(CanConfigSchema, ADescriptionWithoutTheSectionGetsTheDefaults) {
  const auto m = loadManipulator("sers-8dof");
  const CanConfig c = loadCanConfig("sers-8dof", *m);
  ASSERT_EQ(static_cast<int>(c.axes.size()), m->realDof());
  for (int k = 0; k < m->realDof(); ++k)
    EXPECT_EQ(c.axes[static_cast<std::size_t>(k)].nodeId, k + 1);
}

TEST(CanConfigSchema, EmulatedDrivesMoveLikeTheSimBackendUnlessTold) {
  // vgt-drive-sim's servo is the sim backend's class (vgt::ActuatorServo). Without
  // max_velocity or time_constant_ms its parameters are the sim backend's as well, so that
  // --backend can and --backend sim differ only by the bus.
  const SimBackendOptions sim;
  const auto m8 = loadManipulator("sers-8dof");
  const auto m6 = loadManipulator("sers-6dof");
  const CanConfig defaults = defaultCanConfig(*m8);
  const CanConfig parsed =
      parseCanConfig(withCan(std::string("{") + kNodes + "}"), "test.json", *m6);
  for (const CanConfig* c : {&defaults, &parsed}) {
    for (const AxisConfig& a : c->axes) {
      EXPECT_EQ(a.maxVelocity, a.angle ? sim.angleRateLimit : sim.lengthRateLimit) << a.joint;
      EXPECT_EQ(a.timeConstant, sim.timeConstant) << a.joint;
    }
  }
  // Given, they are read in the description's units (in/s, deg/s, ms).
  const CanConfig slow = parseCanConfig(
      withCan(
          R"({"nodes": [{"joint": "L11", "node_id": 1, "max_velocity": 2, "time_constant_ms": 50},
                 {"joint": "L21", "node_id": 2}, {"joint": "L31", "node_id": 3},
                 {"joint": "L12", "node_id": 4}, {"joint": "L22", "node_id": 5}, {"joint": "L32", "node_id": 6}]})"),
      "test.json", *m6);
  EXPECT_DOUBLE_EQ(slow.axes[0].maxVelocity, 2.0);
  EXPECT_DOUBLE_EQ(slow.axes[0].timeConstant, 0.05);
}
