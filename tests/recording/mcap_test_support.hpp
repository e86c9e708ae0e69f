#pragma once
// What the MCAP tests share: a scratch directory per test, whole-file reads and writes, and a
// sample file whose layout the test knows from the specification (not from the writer): the
// byte where each chunk record ends, so that a cut can be judged without the code under test.
#include "vgt/recording/mcap.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace vgt::mcap::test {

namespace fs = std::filesystem;

class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("vgt-mcap-" + std::to_string(::getpid()) + "-" +
                                        info->test_suite_name() + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~ScratchDir() { fs::remove_all(dir_); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

inline std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A message as the test wrote it.
struct Sent {
  std::uint16_t channelId = 0;
  std::uint32_t sequence = 0;
  std::uint64_t logTime = 0, publishTime = 0;
  std::string data;
};

inline bool operator==(const Sent& s, const Message& m) {
  return s.channelId == m.channelId && s.sequence == m.sequence && s.logTime == m.logTime &&
         s.publishTime == m.publishTime && s.data == m.data;
}

// Sizes from the specification: a record is opcode (1) + length (8) + content; a message's
// content is channel id (2), sequence (4), log and publish time (8 + 8) and the data; a chunk
// with compression "" has start, end, uncompressed size, CRC, the empty string and the
// records' uint64 length (8 + 8 + 8 + 4 + 4 + 8) before its records.
inline std::uint64_t messageRecordSize(const std::string& data) {
  return 9 + 2 + 4 + 8 + 8 + data.size();
}
inline constexpr std::uint64_t kChunkOverhead = 9 + 8 + 8 + 8 + 4 + 4 + 8;

// A file of several chunks written through explicit flushes, and where each chunk ends.
struct SampleFile {
  std::vector<Sent> sent;
  std::vector<std::uint64_t> chunkEnds;        // byte just past each chunk record
  std::vector<std::size_t> messagesUpToChunk;  // messages in chunks 0..i
  std::uint64_t channelsEnd = 0;               // byte past the last channel record
  std::uint16_t schemaId = 0, jointsId = 0, eventsId = 0;
};

inline std::string jsonMessage(int i, int pad) {
  return R"({"cycle":)" + std::to_string(i) + R"(,"L":[0.1,0.2,0.3],"note":")" +
         std::string(static_cast<std::size_t>(pad), 'x') + R"("})";
}

// Writes `chunks` chunks of `perChunk` messages each, alternating two channels, with an
// attachment and a metadata record between the first two chunks.
inline SampleFile writeSample(const std::string& path, int chunks, int perChunk,
                              McapWriter::Options options = {}) {
  SampleFile f;
  McapWriter w;
  options.chunkSize = 1 << 30;  // chunks end at the explicit flushes only
  options.syncChunks = false;
  EXPECT_TRUE(w.open(path, options).ok());
  f.schemaId = *w.addSchema("vgt.Joints", "jsonschema", R"({"type":"object"})");
  f.jointsId = *w.addChannel(f.schemaId, "/vgt/joints", "json", {{"rate_hz", "250"}});
  f.eventsId = *w.addChannel(f.schemaId, "/vgt/events", "json");
  f.channelsEnd = w.bytes();
  std::uint32_t seq[3] = {0, 0, 0};
  std::uint64_t t = 1'000'000'000;
  for (int c = 0; c < chunks; ++c) {
    const std::uint64_t start = w.bytes();
    std::uint64_t records = 0;
    for (int i = 0; i < perChunk; ++i) {
      const std::uint16_t ch = (i % 3 == 2) ? f.eventsId : f.jointsId;
      Sent s{ch, seq[ch]++, t, t + 7, jsonMessage(c * perChunk + i, (i * 7) % 23)};
      t += 4'000'000;
      EXPECT_TRUE(w.write(s.channelId, s.logTime, s.publishTime, s.data).ok());
      records += messageRecordSize(s.data);
      f.sent.push_back(std::move(s));
    }
    EXPECT_TRUE(w.flush().ok());
    f.chunkEnds.push_back(start + kChunkOverhead + records);
    f.messagesUpToChunk.push_back(f.sent.size());
    if (c == 0) {
      EXPECT_TRUE(w.attach({5, 6, "cell.json", "application/json", R"({"cell":1})"}).ok());
      EXPECT_TRUE(w.addMetadata({"settings", {{"rate", "250"}, {"mode", "sim"}}}).ok());
    }
  }
  EXPECT_TRUE(w.close().ok());
  return f;
}

}  // namespace vgt::mcap::test
