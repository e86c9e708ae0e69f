// McapWriter and McapReader round trips: what was written is what is read, through the summary
// of a complete file; time ranges and channel filters against a brute-force filter of what was
// sent; many chunks; and the writer's refusals.
#include "mcap_test_support.hpp"

#include <algorithm>
#include <csignal>
#include <memory>

#include <sys/resource.h>

using namespace vgt::mcap;
using namespace vgt::mcap::test;

namespace {

std::vector<Message> readAll(const McapReader& r, std::uint64_t start = 0,
                             std::uint64_t end = UINT64_MAX,
                             const std::vector<std::uint16_t>& channels = {}) {
  std::vector<Message> out;
  const auto res = r.readMessages(start, end, channels, [&](const Message& m) {
    out.push_back(m);
    return true;
  });
  EXPECT_TRUE(res.ok()) << res.error();
  return out;
}

TEST(McapRoundTrip, EverythingWrittenIsRead) {
  const ScratchDir dir;
  const std::string file = dir.path("session.mcap");
  McapWriter w;
  McapWriter::Options o;
  o.profile = "x-vgt";
  o.library = "vgt-test";
  ASSERT_TRUE(w.open(file, o).ok());
  EXPECT_TRUE(w.isOpen());
  const auto s1 = w.addSchema("vgt.Joints", "jsonschema", R"({"type":"object"})");
  const auto s2 = w.addSchema("vgt.Event", "jsonschema", R"({"type":"string"})");
  ASSERT_TRUE(s1.ok() && s2.ok());
  EXPECT_EQ(*s1, 1);
  EXPECT_EQ(*s2, 2);
  const auto c1 = w.addChannel(*s1, "/vgt/joints", "json", {{"frame", "{B}"}, {"rate", "250"}});
  const auto c2 = w.addChannel(*s2, "/vgt/events", "json");
  const auto c3 = w.addChannel(0, "/vgt/raw", "json");
  ASSERT_TRUE(c1.ok() && c2.ok() && c3.ok());
  const Attachment manipulator{11, 12, "manipulator.json", "application/json",
                               std::string(R"({"name":"sers"})") + std::string(1, '\0') + "bin"};
  ASSERT_TRUE(w.attach(manipulator).ok());
  const Metadata settings{"settings", {{"rate_hz", "250"}, {"backend", "sim"}}};
  ASSERT_TRUE(w.addMetadata(settings).ok());
  std::vector<Sent> sent;
  std::uint32_t seq[4] = {};
  for (int i = 0; i < 40; ++i) {
    const std::uint16_t ch = i % 5 == 0 ? *c2 : (i % 7 == 0 ? *c3 : *c1);
    Sent s{ch, seq[ch]++, 100 + static_cast<std::uint64_t>(i) * 10,
           5 + static_cast<std::uint64_t>(i), jsonMessage(i, i % 4)};
    ASSERT_TRUE(w.write(s.channelId, s.logTime, s.publishTime, s.data).ok());
    sent.push_back(s);
  }
  const Metadata cell{"cell", {{"file", "cell.json"}}};
  ASSERT_TRUE(w.addMetadata(cell).ok());
  ASSERT_TRUE(w.close().ok());
  EXPECT_FALSE(w.isOpen());

  McapReader r;
  const auto opened = r.open(file);
  ASSERT_TRUE(opened.ok()) << opened.error();
  EXPECT_FALSE(r.truncated());
  EXPECT_EQ(r.profile(), "x-vgt");
  EXPECT_EQ(r.library(), "vgt-test");
  ASSERT_EQ(r.schemas().size(), 2u);
  EXPECT_EQ(r.schemas()[0].name, "vgt.Joints");
  EXPECT_EQ(r.schemas()[1].data, R"({"type":"string"})");
  ASSERT_EQ(r.channels().size(), 3u);
  const Channel* joints = r.channel("/vgt/joints");
  ASSERT_NE(joints, nullptr);
  EXPECT_EQ(joints->schemaId, *s1);
  EXPECT_EQ(joints->messageEncoding, "json");
  EXPECT_EQ(joints->metadata,
            (std::map<std::string, std::string>{{"frame", "{B}"}, {"rate", "250"}}));
  EXPECT_EQ(r.channel("/vgt/raw")->schemaId, 0);
  EXPECT_EQ(r.channel("/nope"), nullptr);
  ASSERT_EQ(r.attachments().size(), 1u);
  const Attachment* a = r.attachment("manipulator.json");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->data, manipulator.data);
  EXPECT_EQ(a->mediaType, manipulator.mediaType);
  EXPECT_EQ(a->logTime, 11u);
  EXPECT_EQ(a->createTime, 12u);
  ASSERT_EQ(r.metadata().size(), 2u);
  EXPECT_EQ(r.metadata()[0].name, "settings");
  EXPECT_EQ(r.metadata()[0].entries, settings.entries);
  EXPECT_EQ(r.metadata()[1].entries, cell.entries);

  const std::vector<Message> got = readAll(r);
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) EXPECT_TRUE(sent[i] == got[i]) << "message " << i;

  // Statistics against a count of what was sent.
  const Statistics& st = r.statistics();
  EXPECT_EQ(st.messageCount, sent.size());
  EXPECT_EQ(st.schemaCount, 2);
  EXPECT_EQ(st.channelCount, 3u);
  EXPECT_EQ(st.attachmentCount, 1u);
  EXPECT_EQ(st.metadataCount, 2u);
  EXPECT_EQ(st.chunkCount, 1u);
  EXPECT_EQ(st.messageStartTime, 100u);
  EXPECT_EQ(st.messageEndTime, 100u + 39u * 10u);
  std::map<std::uint16_t, std::uint64_t> counts;
  for (const Sent& s : sent) ++counts[s.channelId];
  EXPECT_EQ(st.channelMessageCounts, counts);
  EXPECT_EQ(r.chunks().size(), 1u);
}

TEST(McapRoundTrip, TimeRangesAndChannelFiltersMatchABruteForceFilter) {
  const ScratchDir dir;
  const std::string file = dir.path("filter.mcap");
  McapWriter w;
  McapWriter::Options o;
  o.chunkSize = 700;  // a few messages per chunk
  ASSERT_TRUE(w.open(file, o).ok());
  const auto schema = *w.addSchema("s", "jsonschema", "{}");
  std::vector<std::uint16_t> ids;
  for (int c = 0; c < 4; ++c)
    ids.push_back(*w.addChannel(schema, "/c" + std::to_string(c), "json"));
  // Channel 3 logs 30 ms late, so chunks overlap in time; ties between channels are common.
  std::mt19937 rng(7);
  std::vector<Sent> sent;
  std::vector<std::uint32_t> seq(5, 0);
  std::uint64_t t = 1000;
  for (int i = 0; i < 600; ++i) {
    t += rng() % 3;  // 0, 1 or 2 ns apart: many ties
    const std::uint16_t ch = ids[rng() % ids.size()];
    const std::uint64_t logTime = ch == ids[3] ? (t > 30 ? t - 30 : 0) : t;
    Sent s{ch, seq[ch]++, logTime, logTime, jsonMessage(i, static_cast<int>(rng() % 40))};
    ASSERT_TRUE(w.write(s.channelId, s.logTime, s.publishTime, s.data).ok());
    sent.push_back(s);
  }
  ASSERT_TRUE(w.close().ok());
  McapReader r;
  ASSERT_TRUE(r.open(file).ok());
  ASSERT_GT(r.chunks().size(), 10u);

  const std::uint64_t last = t;
  const std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges = {
      {0, UINT64_MAX},  {1000, 1001},           {1100, 1400}, {1200, 1200},
      {last, last + 1}, {last + 1, UINT64_MAX}, {0, 990},     {1050, 1700}};
  const std::vector<std::vector<std::uint16_t>> filters = {
      {}, {ids[0]}, {ids[3]}, {ids[1], ids[3]}, {ids[2], ids[0], ids[1]}, {99}};
  for (const auto& [start, end] : ranges) {
    for (const auto& filter : filters) {
      std::vector<Sent> expected;
      for (const Sent& s : sent)
        if (s.logTime >= start && s.logTime < end &&
            (filter.empty() ||
             std::find(filter.begin(), filter.end(), s.channelId) != filter.end()))
          expected.push_back(s);
      std::stable_sort(expected.begin(), expected.end(),
                       [](const Sent& a, const Sent& b) { return a.logTime < b.logTime; });
      const std::vector<Message> got = readAll(r, start, end, filter);
      ASSERT_EQ(got.size(), expected.size()) << "range [" << start << ", " << end << ")";
      for (std::size_t i = 0; i < got.size(); ++i)
        ASSERT_TRUE(expected[i] == got[i])
            << "range [" << start << ", " << end << ") message " << i;
    }
  }
  // Stopping early delivers exactly as many as asked for.
  int n = 0;
  ASSERT_TRUE(r.readMessages([&](const Message&) { return ++n < 5; }).ok());
  EXPECT_EQ(n, 5);
}

TEST(McapRoundTrip, ManyChunksAreIndexedAndReadInOrder) {
  const ScratchDir dir;
  const std::string file = dir.path("many.mcap");
  McapWriter w;
  McapWriter::Options o;
  o.chunkSize = 512;
  o.syncChunks = false;
  ASSERT_TRUE(w.open(file, o).ok());
  const auto ch = *w.addChannel(0, "/vgt/joints", "json");
  const int count = 5000;
  for (int i = 0; i < count; ++i)
    ASSERT_TRUE(w.write(ch, static_cast<std::uint64_t>(i) * 4'000'000, 0, jsonMessage(i, 10)).ok());
  const std::uint32_t chunksWritten = w.statistics().chunkCount;
  ASSERT_TRUE(w.close().ok());
  EXPECT_EQ(w.statistics().chunkCount, chunksWritten + 1);  // the last, partly filled one
  McapReader r;
  ASSERT_TRUE(r.open(file).ok());
  EXPECT_GT(r.chunks().size(), 500u);
  EXPECT_EQ(r.chunks().size(), r.statistics().chunkCount);
  std::uint64_t previousEnd = 0;
  for (const ChunkInfo& c : r.chunks()) {
    EXPECT_GE(c.offset, previousEnd);
    EXPECT_LE(c.startTime, c.endTime);
    previousEnd = c.offset + c.length;
  }
  int i = 0;
  ASSERT_TRUE(r.readMessages([&](const Message& m) {
                 EXPECT_EQ(m.logTime, static_cast<std::uint64_t>(i) * 4'000'000);
                 EXPECT_EQ(m.sequence, static_cast<std::uint32_t>(i));
                 EXPECT_EQ(m.data, jsonMessage(i, 10));
                 ++i;
                 return true;
               }).ok());
  EXPECT_EQ(i, count);
  // A range in the middle reads only the messages inside it.
  std::vector<Message> mid = readAll(r, 1000ull * 4'000'000, 1010ull * 4'000'000);
  ASSERT_EQ(mid.size(), 10u);
  EXPECT_EQ(mid.front().sequence, 1000u);
}

TEST(McapWriter, RefusesAnExistingFileAndLeavesItAlone) {
  const ScratchDir dir;
  const std::string file = dir.path("exists.mcap");
  writeBytes(file, "precious");
  McapWriter w;
  const auto r = w.open(file);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find(file), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("exists"), std::string::npos) << r.error();
  EXPECT_FALSE(w.isOpen());
  EXPECT_EQ(readBytes(file), "precious");
  EXPECT_FALSE(w.write(1, 0, 0, "{}").ok());
}

TEST(McapWriter, RefusesUnknownChannelsAndSchemas) {
  const ScratchDir dir;
  McapWriter w;
  ASSERT_TRUE(w.open(dir.path("ids.mcap")).ok());
  EXPECT_FALSE(w.addChannel(3, "/x", "json").ok());
  EXPECT_FALSE(w.write(1, 0, 0, "{}").ok());
  const auto ch = w.addChannel(0, "/x", "json");
  ASSERT_TRUE(ch.ok());
  EXPECT_TRUE(w.write(*ch, 0, 0, "{}").ok());
  EXPECT_TRUE(w.close().ok());
}

// A file that cannot grow (the process's file size limit, with SIGXFSZ ignored so that write()
// fails with EFBIG instead of killing the process): the first failure names the file and the
// byte, every later call repeats it, and close() reports it and releases the descriptor.
TEST(McapWriter, AWriteFailurePropagates) {
  const ScratchDir dir;
  const std::string file = dir.path("full.mcap");
  // Restored however the test ends, so that a failure here does not limit the next tests.
  struct SizeLimit {
    struct rlimit saved {};
    void (*previous)(int) = SIG_DFL;
    bool set = false;
    explicit SizeLimit(rlim_t bytes) {
      if (::getrlimit(RLIMIT_FSIZE, &saved) != 0) return;
      previous = std::signal(SIGXFSZ, SIG_IGN);
      struct rlimit small = saved;
      small.rlim_cur = bytes;
      set = ::setrlimit(RLIMIT_FSIZE, &small) == 0;
    }
    ~SizeLimit() {
      ::setrlimit(RLIMIT_FSIZE, &saved);
      std::signal(SIGXFSZ, previous);
    }
  };
  auto limit = std::make_unique<SizeLimit>(4096);
  ASSERT_TRUE(limit->set);
  std::string firstError;
  {
    McapWriter w;
    McapWriter::Options o;
    o.chunkSize = 1000;
    ASSERT_TRUE(w.open(file, o).ok());
    const auto ch = *w.addChannel(0, "/vgt/joints", "json");
    for (int i = 0; i < 1000 && firstError.empty(); ++i) {
      const auto r = w.write(ch, static_cast<std::uint64_t>(i), 0, jsonMessage(i, 50));
      if (!r.ok()) firstError = r.error();
    }
    ASSERT_FALSE(firstError.empty()) << "the size limit never stopped the writer";
    EXPECT_EQ(w.write(ch, 5000, 0, "{}").error(), firstError);
    EXPECT_EQ(w.flush().error(), firstError);
    EXPECT_EQ(w.attach({0, 0, "a", "text/plain", "x"}).error(), firstError);
    const auto closed = w.close();
    EXPECT_EQ(closed.error(), firstError);
    EXPECT_FALSE(w.isOpen());
  }
  limit.reset();
  EXPECT_NE(firstError.find(file), std::string::npos) << firstError;
  EXPECT_NE(firstError.find("write at byte"), std::string::npos) << firstError;
  EXPECT_NE(firstError.find("File too large"), std::string::npos) << firstError;
  // What reached the file before the failure still reads as a cut file.
  McapReader r;
  const auto opened = r.open(file);
  ASSERT_TRUE(opened.ok()) << opened.error();
  EXPECT_TRUE(r.truncated());
  EXPECT_GT(r.statistics().messageCount, 0u);
}

}  // namespace
