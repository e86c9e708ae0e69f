#pragma once
// MCAP files (https://mcap.dev/spec), written and read by the project from the published
// specification: the robotics log format that Foxglove and PlotJuggler read. Plain C++20, no
// Qt, no third-party MCAP library. docs/recording.md describes what the project puts in them.
//
// Writing. McapWriter streams a file as it goes: the header, then the data section as chunks
// (uncompressed: compression ""), each followed by its message indexes; close() ends it with
// the data end record, the summary section (schemas, channels, statistics, chunk, attachment
// and metadata indexes), the summary offsets and the footer. A file cut at any byte (a power
// loss) therefore holds every chunk written before the cut whole, and McapReader recovers
// them. The writer never overwrites: open() creates a new file and fails if one exists.
//
// Reading. McapReader::open() reads the footer and the summary section when the file is
// complete, so opening a one-hour file reads only its summary; messages are then read chunk by
// chunk, by time, through the chunk indexes. A file without a valid summary (cut, or never
// closed) is scanned record by record from the start instead, up to the last complete chunk,
// and reports truncated(). The CRCs are checked where their records are read: the summary's
// on opening, a chunk's or an attachment's when it is read, the data section's only by a scan
// (checking it on the fast path would read the whole file). A record that lies outside the
// file or whose lengths disagree is an error naming the file, the offset and the reason,
// never a crash.

#include "vgt/result.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace vgt::mcap {

struct Schema {
  std::uint16_t id = 0;  // from 1; 0 is "no schema"
  std::string name;      // e.g. "vgt.Joints"
  std::string encoding;  // "jsonschema"
  std::string data;      // the schema itself
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schemaId = 0;
  std::string topic;            // e.g. "/vgt/joints"
  std::string messageEncoding;  // "json"
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channelId = 0;
  std::uint32_t sequence = 0;
  std::uint64_t logTime = 0;      // ns
  std::uint64_t publishTime = 0;  // ns
  std::string data;
};

struct Attachment {
  std::uint64_t logTime = 0, createTime = 0;  // ns
  std::string name;                           // e.g. "manipulator.json"
  std::string mediaType;                      // e.g. "application/json"
  std::string data;
};

struct Metadata {
  std::string name;
  std::map<std::string, std::string> entries;
};

struct Statistics {
  std::uint64_t messageCount = 0;
  std::uint16_t schemaCount = 0;
  std::uint32_t channelCount = 0, attachmentCount = 0, metadataCount = 0, chunkCount = 0;
  std::uint64_t messageStartTime = 0, messageEndTime = 0;
  std::map<std::uint16_t, std::uint64_t> channelMessageCounts;
};

class McapWriter {
 public:
  struct Options {
    std::string profile;              // the header's profile ("" or a custom one)
    std::string library = "vgt";      // the header's library field
    std::size_t chunkSize = 1 << 20;  // a chunk is closed once its records reach this size
    bool syncChunks = true;           // fdatasync after each chunk, so a power loss keeps it
  };

  McapWriter();
  ~McapWriter();  // closes the file if still open (errors then go unreported: call close())
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Creates `path` (never replacing an existing file) and writes the magic and the header.
  Result<> open(const std::string& path, Options options);
  Result<> open(const std::string& path) { return open(path, Options{}); }
  bool isOpen() const;

  // Schemas and channels are written into the data section where they are added (and again
  // into the summary at close()), so a truncated file still knows them. Ids count from 1.
  Result<std::uint16_t> addSchema(const std::string& name, const std::string& encoding,
                                  const std::string& data);
  Result<std::uint16_t> addChannel(std::uint16_t schemaId, const std::string& topic,
                                   const std::string& messageEncoding,
                                   const std::map<std::string, std::string>& metadata = {});
  // Buffered into the open chunk; a full chunk goes to the file. Log times should not
  // decrease within a channel (the indexes assume it). The sequence is counted per channel.
  Result<> write(std::uint16_t channelId, std::uint64_t logTime, std::uint64_t publishTime,
                 std::string_view data);
  // Written at once, outside chunks, and indexed in the summary.
  Result<> attach(const Attachment& attachment);
  Result<> addMetadata(const Metadata& metadata);
  // The open chunk to the file now (a recorder calls it on a timer, so that a cut loses at
  // most that much).
  Result<> flush();
  // Ends the file (see above). After a failed write every later call fails with the first
  // error, and close() still closes the descriptor.
  Result<> close();

  // Bytes in the file so far, including the open chunk's (for a size cap).
  std::uint64_t bytes() const;
  const Statistics& statistics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> d_;
};

struct ChunkInfo {
  std::uint64_t startTime = 0, endTime = 0;  // message log times, ns
  std::uint64_t offset = 0, length = 0;      // of the chunk record in the file
};

class McapReader {
 public:
  McapReader();
  ~McapReader();
  McapReader(McapReader&&) noexcept;
  McapReader& operator=(McapReader&&) noexcept;

  // Errors name the file, the byte offset and the reason ("not an MCAP file", "chunk at 1234:
  // CRC mismatch").
  Result<> open(const std::string& path);

  // The file ended before its footer (or its summary is unusable): what is listed here is what
  // the scan recovered, up to the last complete chunk.
  bool truncated() const;
  std::string profile() const;
  std::string library() const;
  const std::vector<Schema>& schemas() const;
  const std::vector<Channel>& channels() const;
  const Channel* channel(std::string_view topic) const;  // nullptr if absent
  const std::vector<Attachment>& attachments() const;
  const Attachment* attachment(std::string_view name) const;  // nullptr if absent
  const std::vector<Metadata>& metadata() const;
  // From the file's statistics record when complete, counted by the scan when truncated.
  const Statistics& statistics() const;
  const std::vector<ChunkInfo>& chunks() const;

  // Messages with startTime <= logTime < endTime, in log-time order (ties: file order),
  // reading only the chunks whose time range overlaps. `channels` empty: every channel.
  // The callback returns false to stop early.
  Result<> readMessages(std::uint64_t startTime, std::uint64_t endTime,
                        const std::vector<std::uint16_t>& channels,
                        const std::function<bool(const Message&)>& callback) const;
  Result<> readMessages(const std::function<bool(const Message&)>& callback) const {
    return readMessages(0, UINT64_MAX, {}, callback);
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> d_;
};

}  // namespace vgt::mcap
