#include "fault_injection.hpp"

namespace vgt::can::emulator {

Clock::time_point after(Clock::time_point t, double seconds) {
  if (seconds < 0.0) return kNever;
  return t + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

void FaultSchedule::add(Injection i) {
  if (i.kind == InjectionKind::BusSilence) i.node = 0;
  pending_.push_back(i);
}

void FaultSchedule::takeDue(Clock::time_point now, const std::function<bool(int node)>& enabled,
                            const std::function<void(const Injection&)>& apply) {
  for (auto it = pending_.begin(); it != pending_.end();) {
    Injection& i = *it;
    if (!i.armed && enabled(i.node)) {
      i.armed = true;
      i.at = after(now, i.afterS);
    }
    if (i.armed && now >= i.at) {
      const Injection due = i;
      it = pending_.erase(it);
      apply(due);
    } else {
      ++it;
    }
  }
}

}  // namespace vgt::can::emulator
