// A console in a process of its own, for the tests that kill it or cut its link: it connects to
// runtime argv[1] on domain argv[2], takes control, enables, and jogs real joint 0 at unit rate
// argv[3], refreshing the jog as a held button does, until it is killed. It says "jogging" on
// stdout once the runtime reports the jog.
#include "remote_console_driver.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: vgt_remote_jogger RUNTIME DOMAIN RATE\n");
    return 2;
  }
  auto console = vgt::remote::test::connectTo("vgt_remote_jogger", argv[1], argv[2], "jogger");
  if (!console) return 1;
  vgt::remote::RemoteConsole& c = *console;
  const double rate = std::atof(argv[3]);
  vgt::gui::ConsoleState s;
  // As a held button: whatever happens to control or the mode, take it again and jog on.
  for (bool said = false;;) {
    if (vgt::remote::test::startJog(c, s, 0, rate, false, std::chrono::seconds(1)) && !said) {
      std::printf("jogging\n");
      std::fflush(stdout);
      said = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}
