// A session recording as the MCAP project's reference reader (@mcap/core) sees it: its
// channels, schemas, message counts and values, against the runtime's own snapshots.
#include "session_fixture.hpp"

#include "mcap_reference/reference_reader.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <set>

namespace vgt::test {
namespace {

using nlohmann::json;

class SessionReference : public SessionFixture {};

TEST_F(SessionReference, TheReferenceReaderSeesEveryChannelSchemaAndCycle) {
  VGT_REQUIRE_MCAP_REFERENCE();
  RecordingOptions o;
  o.path = file("reference.mcap");
  o.chunkSize = 16 * 1024;
  ASSERT_TRUE(runtime->startRecording(o));
  for (int i = 0; i < 10 && !runtime->snapshot().connected; ++i) step();
  runtime->enable();
  for (int i = 0; i < 300; ++i) {
    runtime->jogCartesian((Twist() << 0, 0.2, 0.4, 0, 0, 0.05).finished(), ControlFrame::base());
    step();
  }
  runtime->emergencyStop();
  step(5);
  ASSERT_TRUE(runtime->stopRecording());

  const auto summary = mcap::reference::summarize(o.path, {.messages = true});
  ASSERT_TRUE(summary.ok()) << summary.error();
  const json& s = *summary;
  EXPECT_TRUE(s["complete"].get<bool>());
  std::map<int, std::string> schemaNames;
  for (const json& schema : s["schemas"]) {
    EXPECT_EQ(schema["encoding"], "jsonschema");
    EXPECT_TRUE(json::accept(schema["data"].get<std::string>())) << schema["name"];
    schemaNames[schema["id"].get<int>()] = schema["name"].get<std::string>();
  }
  std::map<std::string, std::string> topicSchema;
  std::map<std::string, int> topicId;
  for (const json& c : s["channels"]) {
    EXPECT_EQ(c["messageEncoding"], "json");
    topicSchema[c["topic"].get<std::string>()] = schemaNames[c["schemaId"].get<int>()];
    topicId[c["topic"].get<std::string>()] = c["id"].get<int>();
  }
  EXPECT_EQ(topicSchema, (std::map<std::string, std::string>{{"/vgt/joints", "vgt.Joints"},
                                                             {"/vgt/pose", "foxglove.PoseInFrame"},
                                                             {"/vgt/status", "vgt.Status"},
                                                             {"/vgt/commands", "vgt.Command"},
                                                             {"/vgt/events", "vgt.Event"},
                                                             {"/vgt/loop", "vgt.LoopStatistics"}}));
  const json& counts = s["messageCounts"];
  for (const char* topic : {"/vgt/joints", "/vgt/pose", "/vgt/status"})
    EXPECT_EQ(counts[std::to_string(topicId[topic])].get<std::size_t>(), states.size()) << topic;
  EXPECT_EQ(counts[std::to_string(topicId["/vgt/events"])].get<std::size_t>(), events.size());
  std::set<std::string> attachments;
  for (const json& a : s["attachments"]) attachments.insert(a["name"].get<std::string>());
  EXPECT_TRUE(attachments.count("manipulator.json"));
  EXPECT_TRUE(attachments.count("settings.json"));
  ASSERT_EQ(s["metadata"].size(), 1U);
  EXPECT_EQ(s["metadata"][0]["name"], "vgt");
  EXPECT_EQ(s["metadata"][0]["metadata"]["manipulator"], "sers-8dof");

  // The values, message by message, against the snapshots the test took.
  std::size_t joints = 0, poses = 0;
  for (const json& m : s["messages"]) {
    const json& d = m["data"];
    if (m["channelId"] == topicId["/vgt/joints"]) {
      ASSERT_LT(joints, states.size());
      const RuntimeSnapshot& st = states[joints++];
      EXPECT_EQ(d["cycle"].get<std::uint64_t>(), st.cycle);
      EXPECT_EQ(std::stoull(m["logTime"].get<std::string>()),
                static_cast<std::uint64_t>(std::llround(st.time * 1e9)));
      ASSERT_EQ(d["phi"].size(), static_cast<std::size_t>(st.phi.size()));
      for (int i = 0; i < st.phi.size(); ++i)
        EXPECT_EQ(d["phi"][static_cast<std::size_t>(i)].get<double>(), st.phi[i]);
      for (int i = 0; i < st.realCommanded.size(); ++i)
        EXPECT_EQ(d["real_commanded"][static_cast<std::size_t>(i)].get<double>(),
                  st.realCommanded[i]);
    } else if (m["channelId"] == topicId["/vgt/pose"]) {
      ASSERT_LT(poses, states.size());
      const RuntimeSnapshot& st = states[poses++];
      const json& p = d["pose"]["position"];
      EXPECT_EQ(p["x"].get<double>(), st.pose.translation().x());
      EXPECT_EQ(p["z"].get<double>(), st.pose.translation().z());
      const json& q = d["pose"]["orientation"];
      const Eigen::Quaterniond rq(q["w"].get<double>(), q["x"].get<double>(), q["y"].get<double>(),
                                  q["z"].get<double>());
      EXPECT_NEAR(rq.norm(), 1.0, 1e-12);
      EXPECT_LT((rq.toRotationMatrix() - st.pose.linear()).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
  EXPECT_EQ(joints, states.size());
  EXPECT_EQ(poses, states.size());
}

}  // namespace
}  // namespace vgt::test
