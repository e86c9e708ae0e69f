#include "vgt/can/drive_configurator.hpp"

#include "vgt/can/canopen.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

namespace vgt::can {

std::vector<DriveConfigurator::Step> DriveConfigurator::sequence(const AxisConfig& axis) const {
  const int periodMs = std::max(1, static_cast<int>(std::lround(1000.0 / cfg_.controlRateHz)));
  const std::uint32_t rpdo = cobRpdo1(axis.nodeId), tpdo = cobTpdo1(axis.nodeId);
  // The parser bounds the window to [2, 1e9] counts: no overflow here.
  const auto window =
      static_cast<std::uint32_t>(std::lround(axis.followingError * axis.countsPerUnit));
  return {
      {true, od::kDeviceType, 0, 0, 4},
      {false, od::kProducerHeartbeat, 0, static_cast<std::uint32_t>(cfg_.heartbeatProducerMs), 2},
      {false, od::kModesOfOperation, 0, static_cast<std::uint8_t>(od::kModeCyclicSyncPosition), 1},
      {false, od::kInterpolationPeriod, 1, static_cast<std::uint32_t>(std::min(periodMs, 255)), 1},
      {false, od::kInterpolationPeriod, 2, static_cast<std::uint8_t>(-3), 1},
      {false, od::kFollowingErrorWindow, 0, window, 4},
      {false, od::kQuickStopOption, 0, 6, 2},  // slow down on the quick stop ramp and stay there
      // PDOs stay disabled while their mapping is rewritten.
      {false, od::kRpdo1Comm, 1, od::kCobIdInvalid | rpdo, 4},
      {false, od::kRpdo1Comm, 2, 1, 1},  // synchronous: applied at the next SYNC
      {false, od::kRpdo1Map, 0, 0, 1},
      {false, od::kRpdo1Map, 1, od::mapEntry(od::kControlword, 0, 16), 4},
      {false, od::kRpdo1Map, 2, od::mapEntry(od::kTargetPosition, 0, 32), 4},
      {false, od::kRpdo1Map, 0, 2, 1},
      {false, od::kRpdo1Comm, 1, rpdo, 4},
      {false, od::kTpdo1Comm, 1, od::kCobIdInvalid | tpdo, 4},
      {false, od::kTpdo1Comm, 2, 1, 1},  // on every SYNC
      {false, od::kTpdo1Map, 0, 0, 1},
      {false, od::kTpdo1Map, 1, od::mapEntry(od::kStatusword, 0, 16), 4},
      {false, od::kTpdo1Map, 2, od::mapEntry(od::kPositionActual, 0, 32), 4},
      {false, od::kTpdo1Map, 0, 2, 1},
      {false, od::kTpdo1Comm, 1, tpdo, 4},
      {true, od::kStatusword, 0, 0, 2},
      {true, od::kPositionActual, 0, 0, 4},
  };
}

void DriveConfigurator::restart() {
  ++generation_;
  for (const auto& a : cfg_.axes) sdo_.dropQueued(a.nodeId);
}

void DriveConfigurator::configure(const AxisConfig& axis, Answer answer, Time now) {
  const int gen = generation_;
  const int node = axis.nodeId;
  auto shared = std::make_shared<Answer>(std::move(answer));
  for (const Step& s : sequence(axis)) {
    sdo_.request(
        node, s.upload, s.index, s.sub, s.value, s.size,
        [this, shared, s, gen, node](bool ok, std::uint32_t v, std::uint32_t code) {
          if (gen == generation_) (*shared)(s, judge(s, node, ok, v, code));
        },
        now);
  }
}

Result<std::uint32_t> DriveConfigurator::judge(const Step& s, int node, bool ok, std::uint32_t v,
                                               std::uint32_t code) const {
  const std::string what = std::string(s.upload ? "read of " : "write of ") + hex(s.index, 4);
  if (!ok) {
    if (code == sdo::kAbortTimeout)
      return fail(what + ": no answer within " + std::to_string(cfg_.sdoTimeoutMs) +
                  " ms (is the drive powered, on this bus, with node id " + std::to_string(node) +
                  "?)");
    return fail(what + " aborted: " + sdo::abortText(code));
  }
  if (s.index == od::kDeviceType && (v & 0xFFFF) != 402)
    return fail("device type " + hex(v, 8) + " is not a CiA 402 drive");
  return v;
}

void DriveConfigurator::writeTarget(int node, std::int32_t counts,
                                    std::function<void(Result<>)> done, Time now) {
  const int gen = generation_;
  sdo_.request(
      node, false, od::kTargetPosition, 0, static_cast<std::uint32_t>(counts), 4,
      [this, gen, done = std::move(done)](bool ok, std::uint32_t, std::uint32_t code) {
        if (gen != generation_) return;
        if (!ok) {
          done(fail("write of 0x607A:00 aborted: " + sdo::abortText(code)));
          return;
        }
        done({});
      },
      now);
}

}  // namespace vgt::can
