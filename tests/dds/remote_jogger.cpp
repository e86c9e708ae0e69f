// A console in a process of its own, for the tests that kill it or cut its link: it connects to
// runtime argv[1] on domain argv[2], takes control, enables, and jogs real joint 0 at unit rate
// argv[3], refreshing the jog as a held button does, until it is killed. It says "jogging" on
// stdout once the runtime reports the jog.
#include "vgt/widgets/remote/remote_console.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: vgt_remote_jogger RUNTIME DOMAIN RATE\n");
    return 2;
  }
  vgt::remote::RemoteOptions o;
  o.runtime = argv[1];
  o.domain = static_cast<dds_domainid_t>(std::atoi(argv[2]));
  o.operatorName = "jogger";
  o.connectTimeout = 20.0;
  auto console = vgt::remote::RemoteConsole::connect(o);
  if (!console) {
    std::fprintf(stderr, "vgt_remote_jogger: %s\n", console.error().c_str());
    return 1;
  }
  vgt::remote::RemoteConsole& c = **console;
  const double rate = std::atof(argv[3]);
  vgt::gui::ConsoleState s;
  bool said = false;
  for (int tick = 0;; ++tick) {
    c.snapshot(s);
    if (!s.inControl) {
      if (tick % 10 == 0) c.takeControl();
    } else if (s.mode == vgt::Mode::Disabled && s.connected) {
      if (tick % 10 == 0) c.enable(true);
    } else if (s.mode == vgt::Mode::Enabled || s.mode == vgt::Mode::Jogging) {
      c.jogReal(0, rate);
      if (s.mode == vgt::Mode::Jogging && !said) {
        std::printf("jogging\n");
        std::fflush(stdout);
        said = true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}
