#pragma once
// What the consoles in processes of their own (remote_jogger.cpp, and the latency bench's
// remote_pinger.cpp) do first: connect to a runtime by its name and domain, take control,
// enable, and jog a real joint until the runtime reports the jog.
#include "vgt/widgets/remote/remote_console.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

namespace vgt::remote::test {

// Connected as `operatorName` to runtime `runtime` on `domain` (argv text), or nullptr with the
// reason on stderr, prefixed by `program`.
inline std::unique_ptr<RemoteConsole> connectTo(const char* program, const char* runtime,
                                                const char* domain, const char* operatorName) {
  RemoteOptions o;
  o.runtime = runtime;
  o.domain = static_cast<dds_domainid_t>(std::atoi(domain));
  o.operatorName = operatorName;
  o.connectTimeout = 20.0;
  auto console = RemoteConsole::connect(o);
  if (!console) {
    std::fprintf(stderr, "%s: %s\n", program, console.error().c_str());
    return nullptr;
  }
  return std::move(*console);
}

// Takes control, enables (at full speed if `fullSpeed`) and jogs real joint `joint` at `rate`,
// refreshed every 20 ms as a held button is, until the runtime reports Jogging or `timeout`
// passes; true when it jogs. `s` holds the last state read.
inline bool startJog(RemoteConsole& c, gui::ConsoleState& s, int joint, double rate, bool fullSpeed,
                     std::chrono::seconds timeout) {
  const auto giveUp = std::chrono::steady_clock::now() + timeout;
  bool speedSet = !fullSpeed;
  for (int tick = 0; std::chrono::steady_clock::now() < giveUp; ++tick) {
    c.snapshot(s);
    if (!s.inControl) {
      if (tick % 10 == 0) c.takeControl();
    } else if (s.mode == Mode::Disabled && s.connected) {
      if (tick % 10 == 0) c.enable(true);
    } else if (!speedSet) {
      c.setSpeedOverride(1.0);
      speedSet = true;
    } else if (s.mode == Mode::Enabled || s.mode == Mode::Jogging) {
      c.jogReal(joint, rate);
      if (s.mode == Mode::Jogging) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace vgt::remote::test
