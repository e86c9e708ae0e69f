// vgt-drive-sim's command line: every number is read whole and range-checked before any drive
// starts, so a bad option is one line on stderr and exit 2, in bounded time, and never opens
// the bus. (The drives themselves are tested in tests/can.)
#include "run_command.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace {

using RunResult = vgt::test::CommandResult;

// Under `timeout`: a program that started its drives instead of refusing the option would run
// until killed (exit 124).
RunResult run(const std::string& args) {
  const std::string cmd = "timeout 10 " + std::string(VGT_DRIVE_SIM_PATH) +
                          " --can-interface vgt-cli-test " + args + " 2>&1";
  return vgt::test::runCommand(cmd);
}

}  // namespace

TEST(VgtDriveSim, NumbersThatDoNotParseOrLieOutsideTheirRangeAreRefused) {
  struct Case {
    const char* args;
    const char* says;
  };
  const Case cases[] = {
      // All three were accepted: NaN passed the limit check, "abc" read as 0.
      {"--config sers-6dof --start nan,45,45,34.62,34.62,34.62", "--start: 'nan' is not a number"},
      {"--duration abc", "--duration: 'abc' is not a time in seconds"},
      {"--bitrate abc", "--bitrate: 'abc' is not a whole number in [10000, 1000000]"},
      {"--config sers-6dof --start 60,45,45,34.62,34.62,34.62",
       "--start: L11 = 60 is outside its limits [39, 55.5]"},
      {"--config sers-6dof --start 45,45,45,34.62,34.62", "--start: expected 6 values"},
      {"--config sers-6dof --start 45,45,45,34.62,34.62,3x", "--start: '3x' is not a number"},
      {"--duration 0", "--duration: must be in (0, 86400] s"},
      {"--duration inf", "--duration: 'inf' is not a time in seconds"},
      {"--duration 1e12", "--duration: must be in (0, 86400] s"},
      {"--bitrate 5e5", "--bitrate: '5e5' is not a whole number"},
      {"--bitrate 2000000", "--bitrate: '2000000' is not a whole number in [10000, 1000000]"},
      {"--realtime 100", "--realtime: '100' is not a whole number in [0, 99]"},
      {"--status 0", "--status: must be in [0.05, 3600] s"},
      {"--status x", "--status: 'x' is not a time in seconds"},
      {"--drive-fault 2@nan", "--drive-fault: 'nan' is not a time in seconds"},
      {"--drive-fault 200@1", "--drive-fault: '200' is not a whole number in [0, 127]"},
      {"--emcy 2@1:0x10000", "--emcy: '0x10000' is not a whole number in [0, 65535]"},
      {"--emcy 2@1:-1", "--emcy: '-1' is not a whole number in [0, 65535]"},
      {"--heartbeat-loss 3@5+1e9", "--heartbeat-loss: 1e9 s is outside [0, 86400] s"},
      {"--drop all:1.5", "--drop: 1.5 is outside [0, 1] (a fraction)"},
      {"--late 1:1e9", "--late: 1e9 is outside [0, 10000] ms"},
      {"--late 1:x", "--late: 'x' is not a number"},
      {"--bus-silence -1", "--bus-silence: -1 s is outside [0, 86400] s"},
  };
  for (const auto& c : cases) {
    const RunResult r = run(c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args << " -> " << r.out;
    EXPECT_NE(r.out.find(std::string("vgt-drive-sim: ") + c.says), std::string::npos)
        << c.args << " -> " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.args << " -> " << r.out;
  }
}

TEST(VgtDriveSim, ValuesInsideTheirRangesAreAccepted) {
  // --bus-load exits after the checks, before the bus: the accepted side of each range, with no
  // drives started.
  const RunResult r =
      run("--config sers-6dof --bus-load --start 39,55.5,45,34.62,34.62,34.62 --duration 86400 "
          "--bitrate 1000000 --realtime 0 "
          "--status 0.05 --drive-fault 2@0:0xFFFF --heartbeat-loss all@1.5+2 --drop all:1 --late "
          "3:10000 --bus-silence 0+0.5");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("Bus load of sers-6dof"), std::string::npos) << r.out;
}
