#pragma once
// The faults the drive emulator can inject, and when: each waits until its node (or every node)
// is Operation enabled, then takes effect a given time later.

#include <chrono>
#include <cstdint>
#include <functional>
#include <vector>

namespace vgt::can::emulator {

using Clock = std::chrono::steady_clock;

inline constexpr Clock::time_point kNever = Clock::time_point::max();

// `t` plus `seconds`; a negative duration lasts for ever.
Clock::time_point after(Clock::time_point t, double seconds);

enum class InjectionKind { HeartbeatLoss, DriveFault, Emcy, Stuck, BusSilence };

struct Injection {
  InjectionKind kind = InjectionKind::HeartbeatLoss;
  int node = 0;  // 0: every node
  double afterS = 0.0, durationS = -1.0;
  std::uint16_t code = 0;
  bool emcy = true;
  bool armed = false;
  Clock::time_point at{};
};

// What is injected into one node now.
struct NodeConditions {
  Clock::time_point heartbeatLostUntil{}, stuckUntil{};
  double dropFraction = 0.0;  // of its TPDOs
  int lateMs = 0;             // delay of its TPDOs
};

class FaultSchedule {
 public:
  void add(Injection i);
  void clear() { pending_.clear(); }
  // Arms every injection whose node is enabled (`enabled(0)`: every node), and hands each one
  // that is due to `apply`, once.
  void takeDue(Clock::time_point now, const std::function<bool(int node)>& enabled,
               const std::function<void(const Injection&)>& apply);

 private:
  std::vector<Injection> pending_;
};

}  // namespace vgt::can::emulator
