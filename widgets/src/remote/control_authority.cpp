#include "vgt/widgets/remote/control_authority.hpp"

namespace vgt::remote {

ControlAuthority::Decision ControlAuthority::take(const std::string& console,
                                                  const std::string& name, bool motionRunning) {
  if (holds(console)) return {true, {}};
  if (motionRunning)
    return {false, "a motion runs" +
                       (holder_.empty() ? std::string() : " (control: " + view_.holderName + ")")};
  Decision d{true, holder_.empty() ? name + " takes control"
                                   : name + " takes control from " + view_.holderName};
  holder_ = console;
  view_ = {console, name, false};
  holderLost_ = false;
  return d;
}

void ControlAuthority::release(const std::string& console) {
  if (!holds(console)) return;
  holder_.clear();
  view_ = {};
}

bool ControlAuthority::setExternalInput(const std::string& console, bool on) {
  if (!holds(console)) return false;
  view_.externalInput = on;
  return true;
}

void ControlAuthority::heard(const std::string& console, double now) {
  heard_[console] = now;
  if (holds(console)) holderLost_ = false;
}

bool ControlAuthority::lostHolder(double now, double timeout) {
  if (holder_.empty() || holderLost_) return false;
  if (now - lastHeard(holder_) <= timeout) return false;
  holderLost_ = true;
  return true;
}

double ControlAuthority::lastHeard(const std::string& console) const {
  const auto it = heard_.find(console);
  return it == heard_.end() ? -1e300 : it->second;
}

}  // namespace vgt::remote
