// Stand-alone `jog` runner: the same code as `vgt-sim jog` (app/vgt-sim/jog.cpp), usable
// before or without the vgt-sim dispatcher. `vgt-jog --rate ...` == `vgt-sim jog --rate ...`.
#include "jog.hpp"

#include <vector>

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  static char jog[] = "jog";
  args[0] = jog;
  return vgt::cli::runJog(argc, args.data());
}
