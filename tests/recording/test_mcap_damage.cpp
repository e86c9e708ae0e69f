// Damaged MCAP files: a file cut at every byte reads up to its last complete chunk (judged
// from the chunk ends the specification gives, not from the reader); corrupted CRCs and
// lengths are errors that name the file, the byte and the reason.
#include "mcap_test_support.hpp"

#include <cstring>

using namespace vgt::mcap;
using namespace vgt::mcap::test;

namespace {

std::vector<Message> readAll(const McapReader& r) {
  std::vector<Message> out;
  const auto res = r.readMessages([&](const Message& m) {
    out.push_back(m);
    return true;
  });
  EXPECT_TRUE(res.ok()) << res.error();
  return out;
}

void putU32(std::string& bytes, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    bytes[at + static_cast<std::size_t>(i)] = static_cast<char>(v >> (8 * i));
}
void putU64(std::string& bytes, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    bytes[at + static_cast<std::size_t>(i)] = static_cast<char>(v >> (8 * i));
}

TEST(McapCut, EveryByteReadsUpToTheLastCompleteChunk) {
  const ScratchDir dir;
  const std::string whole = dir.path("whole.mcap");
  const SampleFile f = writeSample(whole, 4, 5);
  const std::string bytes = readBytes(whole);
  ASSERT_GT(bytes.size(), f.chunkEnds.back());
  const std::string cut = dir.path("cut.mcap");
  for (std::size_t n = 0; n <= bytes.size(); ++n) {
    SCOPED_TRACE("cut at byte " + std::to_string(n) + " of " + std::to_string(bytes.size()));
    ::unlink(cut.c_str());
    writeBytes(cut, bytes.substr(0, n));
    McapReader r;
    const auto opened = r.open(cut);
    ASSERT_TRUE(opened.ok()) << opened.error();
    EXPECT_EQ(r.truncated(), n != bytes.size());
    std::size_t complete = 0;
    for (std::size_t c = 0; c < f.chunkEnds.size(); ++c)
      if (f.chunkEnds[c] <= n) complete = f.messagesUpToChunk[c];
    const std::vector<Message> got = readAll(r);
    ASSERT_EQ(got.size(), complete);
    for (std::size_t i = 0; i < complete; ++i) ASSERT_TRUE(f.sent[i] == got[i]) << "message " << i;
    EXPECT_EQ(r.statistics().messageCount, complete);
    if (n >= f.channelsEnd) {
      EXPECT_EQ(r.channels().size(), 2u);
      ASSERT_NE(r.channel("/vgt/joints"), nullptr);
      EXPECT_EQ(r.channel("/vgt/joints")->metadata.at("rate_hz"), "250");
    } else {
      EXPECT_LT(r.channels().size(), 2u);
    }
    // The attachment follows the first chunk: present once the second chunk is complete.
    if (n >= f.chunkEnds[1]) {
      ASSERT_NE(r.attachment("cell.json"), nullptr);
      EXPECT_EQ(r.attachment("cell.json")->data, R"({"cell":1})");
      ASSERT_EQ(r.metadata().size(), 1u);
      EXPECT_EQ(r.metadata()[0].entries.at("mode"), "sim");
    }
    if (n < f.chunkEnds[0]) {
      EXPECT_TRUE(r.attachments().empty());
    }
  }
}

TEST(McapCut, NotAnMcapFileIsRefused) {
  const ScratchDir dir;
  const std::string file = dir.path("text.mcap");
  writeBytes(file, "hello, this is not a recording");
  McapReader r;
  const auto opened = r.open(file);
  ASSERT_FALSE(opened.ok());
  EXPECT_NE(opened.error().find(file), std::string::npos) << opened.error();
  EXPECT_NE(opened.error().find("byte 0"), std::string::npos) << opened.error();
  EXPECT_NE(opened.error().find("not an MCAP file"), std::string::npos) << opened.error();
  EXPECT_FALSE(r.open(dir.path("missing.mcap")).ok());
}

class McapCorrupt : public ::testing::Test {
 protected:
  void SetUp() override {
    f = writeSample(whole, 3, 4);
    bytes = readBytes(whole);
  }
  // Writes `damaged` and returns the reader's error, from open() or else from readMessages().
  std::string errorOf(const std::string& damaged) {
    writeBytes(file, damaged);
    McapReader r;
    const auto opened = r.open(file);
    if (!opened.ok()) return opened.error();
    const auto read = r.readMessages([](const Message&) { return true; });
    return read.error();
  }
  void expectError(const std::string& error, std::uint64_t offset, const std::string& reason) {
    EXPECT_NE(error.find(file + ": "), std::string::npos) << error;
    EXPECT_NE(error.find("byte " + std::to_string(offset)), std::string::npos) << error;
    EXPECT_NE(error.find(reason), std::string::npos) << error;
  }
  ScratchDir dir;
  std::string whole = dir.path("whole.mcap");
  std::string file = dir.path("damaged.mcap");
  SampleFile f;
  std::string bytes;
};

// A byte of the second chunk's messages changed: its CRC no longer matches, in a complete
// file (found when the chunk is read) and in a cut one (found by the scan).
TEST_F(McapCorrupt, ChunkCrcMismatchNamesTheChunk) {
  // The second chunk's last message: its data (a JSON text) ends where the chunk record does.
  std::string damaged = bytes;
  const std::size_t inData = f.chunkEnds[1] - 3;
  damaged[inData] = static_cast<char>(damaged[inData] ^ 0x20);
  const std::string complete = errorOf(damaged);
  EXPECT_NE(complete.find("CRC mismatch"), std::string::npos) << complete;
  EXPECT_NE(complete.find(file), std::string::npos) << complete;
  // The chunk record's offset is where its messages begin minus the chunk's own fields.
  std::uint64_t records = 0;
  for (std::size_t i = f.messagesUpToChunk[0]; i < f.messagesUpToChunk[1]; ++i)
    records += messageRecordSize(f.sent[i].data);
  const std::uint64_t chunkStart = f.chunkEnds[1] - records - kChunkOverhead;
  expectError(complete, chunkStart, "chunk");
  const std::string cut = errorOf(damaged.substr(0, f.chunkEnds[2]));
  expectError(cut, chunkStart, "CRC mismatch");
}

TEST_F(McapCorrupt, SummaryCrcMismatchNamesTheSummary) {
  std::string damaged = bytes;
  // The last byte before the footer belongs to the summary offsets, which the CRC covers.
  const std::size_t footer = bytes.size() - 8 - 29;
  damaged[footer - 1] = static_cast<char>(damaged[footer - 1] ^ 0x01);
  std::uint64_t summaryStart = 0;
  std::memcpy(&summaryStart, bytes.data() + footer + 9, 8);  // little-endian on this machine
  expectError(errorOf(damaged), summaryStart, "summary at byte");
  expectError(errorOf(damaged), summaryStart, "CRC mismatch");
}

TEST_F(McapCorrupt, AttachmentCrcMismatchNamesTheAttachment) {
  std::string damaged = bytes;
  const std::size_t at = damaged.find(R"({"cell":1})");
  ASSERT_NE(at, std::string::npos);
  damaged[at + 2] = 'C';
  // The attachment record starts 9 + 8 + 8 + (4 + 9) + (4 + 16) + 8 bytes before its data.
  const std::uint64_t record = at - (9 + 8 + 8 + 4 + 9 + 4 + 16 + 8);
  const std::string e = errorOf(damaged);
  expectError(e, record, "attachment 'cell.json'");
  expectError(e, record, "CRC mismatch");
}

TEST_F(McapCorrupt, DataSectionCrcMismatchIsFoundByTheScan) {
  // With the footer gone the scan reads up to the data end record and checks its CRC: a byte
  // of the first message index (not covered by any other CRC) changed.
  std::string damaged = bytes.substr(0, bytes.size() - 8);
  const std::size_t inIndex = f.chunkEnds[0] + 9 + 2;  // the message index's array length
  damaged[inIndex] = static_cast<char>(damaged[inIndex] ^ 0x01);
  const std::string e = errorOf(damaged);
  EXPECT_NE(e.find("data section CRC mismatch"), std::string::npos) << e;
  EXPECT_NE(e.find(file), std::string::npos) << e;
}

TEST_F(McapCorrupt, LengthsPastTheRecordAreErrorsNotAllocations) {
  // The header's profile length set to 4 GiB - 1: the header lies whole in the file, so it is
  // malformed (not cut), and the reader says which field.
  std::string damaged = bytes;
  putU32(damaged, 8 + 9, 0xFFFFFFFFu);
  std::string e = errorOf(damaged);
  expectError(e, 8, "field 'profile' needs 4294967295 bytes");

  // The footer's summary start beyond the file.
  damaged = bytes;
  const std::size_t footer = bytes.size() - 8 - 29;
  putU64(damaged, footer + 9, UINT64_MAX - 4);
  e = errorOf(damaged);
  expectError(e, footer, "summary_start");

  // A chunk index pointing past the summary start: found by locating the second chunk's
  // offset in the chunk index records.
  damaged = bytes;
  std::uint64_t records = 0;
  for (std::size_t i = f.messagesUpToChunk[0]; i < f.messagesUpToChunk[1]; ++i)
    records += messageRecordSize(f.sent[i].data);
  const std::uint64_t chunkStart = f.chunkEnds[1] - records - kChunkOverhead;
  std::string needle(8, '\0');
  putU64(needle, 0, chunkStart);
  const std::size_t inIndex = damaged.rfind(needle);
  ASSERT_NE(inIndex, std::string::npos);
  ASSERT_GT(inIndex, f.chunkEnds.back());
  putU64(damaged, inIndex + 8, UINT64_MAX / 2);  // chunk_length
  // The summary CRC would catch this first: clear it, as a writer that stores none would.
  putU32(damaged, footer + 9 + 16, 0);
  e = errorOf(damaged);
  expectError(e, chunkStart, "lies outside the data section");

  // A message inside a chunk whose length runs past the chunk's records, CRC cleared: the
  // chunk is whole, so this is an error naming the message's byte, not a cut.
  damaged = bytes.substr(0, f.chunkEnds[0]);
  const std::uint64_t firstMessage = f.channelsEnd + kChunkOverhead;  // the first chunk's
  putU32(damaged, firstMessage - kChunkOverhead + 9 + 24, 0);  // the chunk's uncompressed_crc
  putU64(damaged, firstMessage + 1, 1'000'000);
  e = errorOf(damaged);
  expectError(e, firstMessage, "field 'record' needs 1000000 bytes");
}

}  // namespace
