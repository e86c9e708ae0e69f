#pragma once
// Runs a shell command line as a user would and returns its exit code and what it printed on
// stdout (and on stderr where the command line redirects it): the programs' command-line tests
// (tests/cli, tests/recording) build their command lines on it.
#include <array>
#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace vgt::test {

struct CommandResult {
  int exitCode;  // -1 when the command did not exit normally
  std::string out;
};

inline CommandResult runCommand(const std::string& commandLine) {
  FILE* p = popen(commandLine.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (p && std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace vgt::test
