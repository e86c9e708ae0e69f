// `vgt-sim jog --mcap FILE` records a headless run as the console does, read here by the MCAP
// project's reference reader (channels, schema names, message counts, the cycle numbers in
// order); `vgt-sim export FILE --csv DIR` gives one CSV per channel with a row per message.
#include "mcap_reference/reference_reader.hpp"

#include "run_command.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace {

using nlohmann::json;

using SimRun = vgt::test::CommandResult;

SimRun run(const std::string& args) {
  const std::string cmd = std::string(VGT_SIM_PATH) + " " + args + " 2>&1";
  return vgt::test::runCommand(cmd);
}

std::size_t lines(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

class VgtSimRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = std::filesystem::temp_directory_path() / ("vgt-sim-mcap-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  void TearDown() override { std::filesystem::remove_all(dir); }
  std::filesystem::path dir;
};

TEST_F(VgtSimRecording, AJogRecordsEveryChannelAsTheReferenceReaderSeesIt) {
  VGT_REQUIRE_MCAP_REFERENCE();
  const std::string file = (dir / "jog.mcap").string();
  const SimRun jog = run("jog --rate 0,0,1,0,0,0 --duration 0.5 --dt 0.004 --mcap " + file);
  ASSERT_EQ(jog.exitCode, 0) << jog.out;
  const auto summary = vgt::mcap::reference::summarize(file, {.messages = true});
  ASSERT_TRUE(summary.ok()) << summary.error();
  const json& s = *summary;
  EXPECT_TRUE(s["complete"].get<bool>());
  std::map<int, std::string> schemas;
  for (const json& x : s["schemas"]) schemas[x["id"].get<int>()] = x["name"].get<std::string>();
  std::map<std::string, std::string> channels;
  std::map<std::string, int> ids;
  for (const json& c : s["channels"]) {
    channels[c["topic"].get<std::string>()] = schemas[c["schemaId"].get<int>()];
    ids[c["topic"].get<std::string>()] = c["id"].get<int>();
  }
  EXPECT_EQ(channels, (std::map<std::string, std::string>{{"/vgt/joints", "vgt.Joints"},
                                                          {"/vgt/pose", "foxglove.PoseInFrame"},
                                                          {"/vgt/status", "vgt.Status"},
                                                          {"/vgt/commands", "vgt.Command"},
                                                          {"/vgt/events", "vgt.Event"},
                                                          {"/vgt/loop", "vgt.LoopStatistics"}}));
  const json& counts = s["messageCounts"];
  const auto count = [&](const char* topic) {
    const std::string id = std::to_string(ids[topic]);
    return counts.contains(id) ? counts[id].get<std::size_t>() : 0U;
  };
  // At least the half second of jogging at 250 Hz, and one message per cycle on each channel.
  EXPECT_GE(count("/vgt/joints"), 125U);
  EXPECT_EQ(count("/vgt/pose"), count("/vgt/joints"));
  EXPECT_EQ(count("/vgt/status"), count("/vgt/joints"));
  EXPECT_GE(count("/vgt/loop"), 1U);
  EXPECT_GE(count("/vgt/events"), 2U);  // connected, enabled, jogging, ...
  // The cycles in order, none missing, and the jog among the commands.
  std::uint64_t next = 0;
  bool jogged = false;
  for (const json& m : s["messages"]) {
    if (m["channelId"] == ids["/vgt/joints"]) {
      const auto cycle = m["data"]["cycle"].get<std::uint64_t>();
      if (next != 0) {
        EXPECT_EQ(cycle, next);
      }
      next = cycle + 1;
    } else if (m["channelId"] == ids["/vgt/commands"]) {
      if (m["data"]["kind"] == "jog_cartesian") {
        jogged = true;
        EXPECT_EQ(m["data"]["twist"][2].get<double>(), 1.0);  // 1 in/s along z of {B}
      }
    }
  }
  EXPECT_TRUE(jogged);

  // The export: a CSV per channel, a header and a row per message.
  const std::string csv = (dir / "csv").string();
  const SimRun exported = run("export " + file + " --csv " + csv);
  ASSERT_EQ(exported.exitCode, 0) << exported.out;
  EXPECT_EQ(lines(csv + "/joints.csv"), count("/vgt/joints") + 1);
  EXPECT_EQ(lines(csv + "/status.csv"), count("/vgt/status") + 1);
  EXPECT_EQ(lines(csv + "/events.csv"), count("/vgt/events") + 1);
  std::ifstream joints(csv + "/joints.csv");
  std::string header;
  std::getline(joints, header);
  EXPECT_NE(header.find("phi.theta1"), std::string::npos) << header;
  EXPECT_NE(header.find("real_measured.L32"), std::string::npos) << header;
}

TEST_F(VgtSimRecording, BadFilesAreRefusedNamingTheFileAndTheReason) {
  const std::string existing = (dir / "old.mcap").string();
  { std::ofstream(existing) << "an earlier file\n"; }
  const SimRun again = run("jog --rate 0,0,1,0,0,0 --duration 0.1 --mcap " + existing);
  EXPECT_EQ(again.exitCode, 2) << again.out;
  EXPECT_NE(again.out.find(existing), std::string::npos) << again.out;
  std::ifstream in(existing);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "an earlier file");  // never overwritten

  const SimRun notMcap = run("export " + existing + " --csv " + (dir / "out").string());
  EXPECT_EQ(notMcap.exitCode, 1) << notMcap.out;
  EXPECT_NE(notMcap.out.find(existing), std::string::npos) << notMcap.out;
  const SimRun missing = run("export " + (dir / "none.mcap").string() + " --csv " + dir.string());
  EXPECT_EQ(missing.exitCode, 1) << missing.out;
  EXPECT_NE(missing.out.find("none.mcap"), std::string::npos) << missing.out;
  const SimRun usage = run("export " + existing);
  EXPECT_EQ(usage.exitCode, 2) << usage.out;
  EXPECT_NE(usage.out.find("--csv"), std::string::npos) << usage.out;
}

}  // namespace
