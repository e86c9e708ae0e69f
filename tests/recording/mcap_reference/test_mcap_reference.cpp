// Files written by McapWriter, read by the MCAP project's reference reader (@mcap/core): its
// indexed reader (footer, summary, chunk indexes, every CRC) sees exactly the schemas,
// channels, messages, attachments, metadata and statistics that were written, and its
// streaming reader recovers from a cut file the messages of the chunks complete before the cut.
#include "mcap_test_support.hpp"
#include "reference_reader.hpp"

using namespace vgt::mcap;
using namespace vgt::mcap::test;
using nlohmann::json;

namespace {

TEST(McapReference, ReadsEverythingThatWasWritten) {
  VGT_REQUIRE_MCAP_REFERENCE();
  const ScratchDir dir;
  const std::string file = dir.path("reference.mcap");
  McapWriter w;
  McapWriter::Options o;
  o.profile = "x-vgt";
  o.library = "vgt-test";
  o.chunkSize = 2000;
  ASSERT_TRUE(w.open(file, o).ok());
  const auto joints = *w.addSchema("vgt.Joints", "jsonschema", R"({"type":"object"})");
  const auto event = *w.addSchema("vgt.Event", "jsonschema", R"({"type":"object","title":"e"})");
  const std::map<std::string, std::string> meta{{"rate_hz", "250"}, {"frame", "{B}"}};
  const auto measured = *w.addChannel(joints, "/vgt/joints/measured", "json", meta);
  const auto commanded = *w.addChannel(joints, "/vgt/joints/commanded", "json");
  const auto events = *w.addChannel(event, "/vgt/events", "json");
  const auto unused = *w.addChannel(event, "/vgt/faults", "json");
  ASSERT_TRUE(w.attach({1, 2, "manipulator.json", "application/json", R"({"name":"sers"})"}).ok());
  std::vector<Sent> sent;
  std::uint32_t seq[5] = {};
  for (int i = 0; i < 300; ++i) {
    const std::uint16_t ch = i % 10 == 9 ? events : (i % 2 ? commanded : measured);
    const std::uint64_t t =
        1'700'000'000'000'000'000ull + static_cast<std::uint64_t>(i) * 4'000'000;
    const json data = {{"cycle", i}, {"L", {0.25 * i, -1.5, 3.0}}, {"text", "é{}\"\\"}};
    Sent s{ch, seq[ch]++, t, t + 1, data.dump()};
    ASSERT_TRUE(w.write(s.channelId, s.logTime, s.publishTime, s.data).ok());
    sent.push_back(s);
    if (i == 150) {
      ASSERT_TRUE(w.addMetadata({"settings", {{"backend", "sim"}}}).ok());
    }
  }
  ASSERT_TRUE(w.attach({3, 0, "cell.json", "application/json", R"({"cell":[]})"}).ok());
  ASSERT_TRUE(w.close().ok());

  const auto summary = reference::summarize(file, {.messages = true});
  ASSERT_TRUE(summary.ok()) << summary.error();
  const json& s = *summary;
  EXPECT_EQ(s["reader"], "indexed");
  EXPECT_TRUE(s["complete"].get<bool>());
  EXPECT_TRUE(s["dataSectionCrcChecked"].get<bool>());
  EXPECT_EQ(s["profile"], "x-vgt");
  EXPECT_EQ(s["library"], "vgt-test");
  const json schemas = json::array({{{"id", joints},
                                     {"name", "vgt.Joints"},
                                     {"encoding", "jsonschema"},
                                     {"data", R"({"type":"object"})"}},
                                    {{"id", event},
                                     {"name", "vgt.Event"},
                                     {"encoding", "jsonschema"},
                                     {"data", R"({"type":"object","title":"e"})"}}});
  EXPECT_EQ(s["schemas"], schemas);
  const json channels = json::array({
      {{"id", measured},
       {"topic", "/vgt/joints/measured"},
       {"schemaId", joints},
       {"messageEncoding", "json"},
       {"metadata", meta}},
      {{"id", commanded},
       {"topic", "/vgt/joints/commanded"},
       {"schemaId", joints},
       {"messageEncoding", "json"},
       {"metadata", json::object()}},
      {{"id", events},
       {"topic", "/vgt/events"},
       {"schemaId", event},
       {"messageEncoding", "json"},
       {"metadata", json::object()}},
      {{"id", unused},
       {"topic", "/vgt/faults"},
       {"schemaId", event},
       {"messageEncoding", "json"},
       {"metadata", json::object()}},
  });
  EXPECT_EQ(s["channels"], channels);

  std::map<std::string, int> counts;
  for (const Sent& m : sent) ++counts[std::to_string(m.channelId)];
  EXPECT_EQ(s["messageCounts"], json(counts));
  EXPECT_EQ(s["messageCount"], sent.size());
  ASSERT_EQ(s["messages"].size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    const json& m = s["messages"][i];
    ASSERT_EQ(m["channelId"], sent[i].channelId) << i;
    EXPECT_EQ(m["sequence"], sent[i].sequence) << i;
    EXPECT_EQ(m["logTime"], std::to_string(sent[i].logTime)) << i;
    EXPECT_EQ(m["publishTime"], std::to_string(sent[i].publishTime)) << i;
    EXPECT_EQ(m["data"], json::parse(sent[i].data)) << i;
  }
  const json attachments = json::array({{{"name", "manipulator.json"},
                                         {"mediaType", "application/json"},
                                         {"size", 15},
                                         {"logTime", "1"},
                                         {"createTime", "2"},
                                         {"data", R"({"name":"sers"})"}},
                                        {{"name", "cell.json"},
                                         {"mediaType", "application/json"},
                                         {"size", 11},
                                         {"logTime", "3"},
                                         {"createTime", "0"},
                                         {"data", R"({"cell":[]})"}}});
  EXPECT_EQ(s["attachments"], attachments);
  EXPECT_EQ(s["metadata"],
            json::array({{{"name", "settings"}, {"metadata", {{"backend", "sim"}}}}}));

  const json& st = s["statistics"];
  EXPECT_EQ(st["messageCount"], std::to_string(sent.size()));
  EXPECT_EQ(st["schemaCount"], 2);
  EXPECT_EQ(st["channelCount"], 4);
  EXPECT_EQ(st["attachmentCount"], 2);
  EXPECT_EQ(st["metadataCount"], 1);
  EXPECT_EQ(st["chunkCount"], s["chunkCount"]);
  EXPECT_GT(s["chunkCount"].get<int>(), 10);
  EXPECT_EQ(st["messageStartTime"], std::to_string(sent.front().logTime));
  EXPECT_EQ(st["messageEndTime"], std::to_string(sent.back().logTime));
  std::map<std::string, std::string> perChannel;
  for (const auto& [k, v] : counts) perChannel[k] = std::to_string(v);
  EXPECT_EQ(st["channelMessageCounts"], json(perChannel));

  // The streaming reader, over the same complete file, sees the same records.
  const auto streamed = reference::summarize(file, {.messages = true, .stream = true});
  ASSERT_TRUE(streamed.ok()) << streamed.error();
  EXPECT_TRUE((*streamed)["complete"].get<bool>());
  EXPECT_EQ((*streamed)["messages"], s["messages"]);
  EXPECT_EQ((*streamed)["channels"], s["channels"]);
  EXPECT_EQ((*streamed)["attachments"], s["attachments"]);
}

// Cuts inside each chunk, at each chunk's end and inside the summary: the streaming reader and
// McapReader both recover exactly the messages of the chunks complete before the cut.
TEST(McapReference, ACutFileReadsUpToTheLastCompleteChunk) {
  VGT_REQUIRE_MCAP_REFERENCE();
  const ScratchDir dir;
  const std::string whole = dir.path("whole.mcap");
  const SampleFile f = writeSample(whole, 4, 6);
  const std::string bytes = readBytes(whole);
  std::vector<std::size_t> cuts;
  std::uint64_t previous = f.channelsEnd;
  for (const std::uint64_t end : f.chunkEnds) {
    cuts.push_back((previous + end) / 2);
    cuts.push_back(end - 1);
    cuts.push_back(end);
    previous = end;
  }
  cuts.push_back(bytes.size() - 30);
  cuts.push_back(bytes.size() - 1);
  for (const std::size_t n : cuts) {
    SCOPED_TRACE("cut at byte " + std::to_string(n));
    const std::string cut = dir.path("cut-" + std::to_string(n) + ".mcap");
    writeBytes(cut, bytes.substr(0, n));
    std::size_t expected = 0;
    for (std::size_t c = 0; c < f.chunkEnds.size(); ++c)
      if (f.chunkEnds[c] <= n) expected = f.messagesUpToChunk[c];
    const auto summary = reference::summarize(cut, {.messages = true});
    ASSERT_TRUE(summary.ok()) << summary.error();
    EXPECT_EQ((*summary)["reader"], "stream");
    EXPECT_FALSE((*summary)["complete"].get<bool>());
    ASSERT_EQ((*summary)["messages"].size(), expected);
    for (std::size_t i = 0; i < expected; ++i)
      EXPECT_EQ((*summary)["messages"][i]["data"], json::parse(f.sent[i].data));
    McapReader r;
    ASSERT_TRUE(r.open(cut).ok());
    EXPECT_EQ(r.statistics().messageCount, expected);
    EXPECT_EQ((*summary)["channels"].size(), r.channels().size());
    EXPECT_EQ((*summary)["attachments"].size(), r.attachments().size());
  }
}

}  // namespace
