#pragma once
// Which console may command the runtime (docs/distributed.md, "Control authority"): exactly one
// at a time holds control, by an explicit take; the others observe. Plain logic, no DDS: the
// service (console_service.hpp) asks it about every command it receives.

#include "vgt/widgets/remote/console_wire.hpp"

#include <map>
#include <string>

namespace vgt::remote {

class ControlAuthority {
 public:
  struct Decision {
    bool granted = false;
    std::string why;  // for the event log: the hand-over, or the refusal's reason
  };

  // `console` asks for control. Granted when nobody holds it, when it holds it already, or as a
  // hand-over from an idle holder; refused while a motion runs (`motionRunning`), whoever holds
  // control, so that nobody takes a moving machine from under its operator.
  Decision take(const std::string& console, const std::string& name, bool motionRunning);
  // Gives control up; a console that does not hold it changes nothing.
  void release(const std::string& console);
  bool holds(const std::string& console) const { return !holder_.empty() && holder_ == console; }
  // External (ROS 2) jog input, which only the holder may switch on; a hand-over switches it off.
  bool setExternalInput(const std::string& console, bool on);

  // The consoles' liveliness: every command is a sign of life. lostHolder() is true once for
  // each silence of the holder longer than `timeout` (its link or its process is gone).
  void heard(const std::string& console, double now);
  bool lostHolder(double now, double timeout);
  double lastHeard(const std::string& console) const;

  const AuthorityView& view() const { return view_; }

 private:
  std::string holder_;
  AuthorityView view_;
  std::map<std::string, double> heard_;
  bool holderLost_ = false;
};

}  // namespace vgt::remote
