#pragma once
// The last check before a position target leaves the CAN master: every 0x607A value in an RPDO
// or an SDO write goes through admit() or rebase() first. The invariant it keeps, per axis:
//   - the target, in counts, is inside the joint's limits (AxisConfig::countLimits), or inside
//     a recovery envelope that only shrinks towards them;
//   - it differs from the previous target by at most maxVelocity * SYNC period + 1 count.
// The one exception to the step bound is rebase(): a new reference taken from a validated
// measured position, allowed only while the drive cannot be following its target (nothing
// sent yet, or the last controlword sent was not "enable operation").

#include "vgt/can/can_config.hpp"
#include "vgt/result.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace vgt::can {

class TargetGuard {
 public:
  void configure(const std::vector<AxisConfig>& axes, double periodSeconds);

  // May `counts` go out with `controlword` on axis k? On yes it becomes the previous target;
  // on no, the error says why and nothing changes (the caller holds last(k)).
  Result<> admit(std::size_t k, std::uint16_t controlword, std::int32_t counts);
  // A new reference from the measured position. With `recovery`, a position outside the limits
  // is accepted and becomes the edge of an envelope that admit() lets shrink, never grow.
  Result<> rebase(std::size_t k, std::int32_t counts, bool recovery);

  bool hasLast(std::size_t k) const { return axes_[k].haveLast; }
  std::int32_t last(std::size_t k) const { return axes_[k].last; }
  std::int32_t maxStep(std::size_t k) const { return axes_[k].maxStep; }
  // True while axis k is outside its limits under a recovery permission.
  bool recovering(std::size_t k) const {
    return axes_[k].lo < axes_[k].limLo || axes_[k].hi > axes_[k].limHi;
  }
  // The counts admit() accepts now on axis k, ignoring the step bound.
  std::int32_t lowest(std::size_t k) const { return axes_[k].lo; }
  std::int32_t highest(std::size_t k) const { return axes_[k].hi; }

 private:
  struct Axis {
    std::int32_t limLo = 0, limHi = 0;  // the limits in counts
    std::int32_t lo = 0, hi = 0;        // what is admitted now (the limits, or a recovery envelope)
    std::int32_t maxStep = 1;
    std::int32_t last = 0;
    bool haveLast = false;
    std::uint16_t lastControlword = 0;
    const AxisConfig* config = nullptr;
  };
  std::vector<Axis> axes_;
};

}  // namespace vgt::can
