#pragma once
// The SDO configuration sequence of one drive (CiA 301 / CiA 402): device type, heartbeat,
// cyclic synchronous position, interpolation period, following-error window (the axis's units
// in counts), quick stop option, the RPDO1 and TPDO1 mappings, then the read of the statusword
// and the measured position. It queues the transfers on the SdoClient and judges each answer;
// what the measured position becomes (the hold target, through TargetGuard) is the master's.

#include "vgt/can/can_config.hpp"
#include "vgt/can/sdo_client.hpp"
#include "vgt/result.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace vgt::can {

class DriveConfigurator {
 public:
  using Time = SdoClient::Time;

  struct Step {
    bool upload;
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
    int size;
  };
  // The value a step read (0 for a write), or why the step failed, for the operator.
  using Answer = std::function<void(const Step& step, Result<std::uint32_t> value)>;

  DriveConfigurator(const CanConfig& config, SdoClient& sdo) : cfg_(config), sdo_(sdo) {}

  // The sequence of `axis`, in order.
  std::vector<Step> sequence(const AxisConfig& axis) const;
  // A new configuration of every drive: what is still queued is dropped (the transfer on the
  // wire finishes), and answers to the earlier run no longer count.
  void restart();
  // Queues the sequence of `axis`; `answer` gets each step's outcome of this run.
  void configure(const AxisConfig& axis, Answer answer, Time now);
  // After the sequence: the hold target into 0x607A (the master has passed it through
  // TargetGuard). `done` gets the outcome if this run is still current.
  void writeTarget(int node, std::int32_t counts, std::function<void(Result<>)> done, Time now);

 private:
  Result<std::uint32_t> judge(const Step& s, int node, bool ok, std::uint32_t value,
                              std::uint32_t abortCode) const;

  const CanConfig& cfg_;
  SdoClient& sdo_;
  int generation_ = 0;
};

}  // namespace vgt::can
