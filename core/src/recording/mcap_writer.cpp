// McapWriter: streams an MCAP file (layout in vgt/recording/mcap.hpp and docs/recording.md).
#include "recording/mcap_format.hpp"
#include "vgt/recording/mcap.hpp"

#include <cerrno>
#include <cstring>
#include <optional>
#include <utility>

#include <fcntl.h>
#include <unistd.h>

namespace vgt::mcap {

using format::Op;
using format::Out;

namespace {

struct ChunkIndexEntry {
  std::uint64_t startTime = 0, endTime = 0, offset = 0, length = 0;
  std::map<std::uint16_t, std::uint64_t> messageIndexOffsets;
  std::uint64_t messageIndexLength = 0, recordsSize = 0;
};

struct AttachmentIndexEntry {
  std::uint64_t offset = 0, length = 0, logTime = 0, createTime = 0, dataSize = 0;
  std::string name, mediaType;
};

struct MetadataIndexEntry {
  std::uint64_t offset = 0, length = 0;
  std::string name;
};

}  // namespace

struct McapWriter::Impl {
  int fd = -1;
  std::string path;
  Options options;
  std::optional<std::string> error;  // the first failure; every later call returns it
  std::uint64_t offset = 0;          // bytes in the file
  format::Crc32 dataCrc;             // of every byte from the start up to the data end record

  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<std::uint32_t> sequences;  // per channel, indexed by id - 1
  Statistics stats;

  // The open chunk: its records and, per channel, (log time, offset in the records).
  std::string chunk;
  std::uint64_t chunkStart = 0, chunkEnd = 0;
  bool chunkHasMessages = false;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunkIndex;

  std::vector<ChunkIndexEntry> chunkIndexes;
  std::vector<AttachmentIndexEntry> attachmentIndexes;
  std::vector<MetadataIndexEntry> metadataIndexes;

  Result<> failed() const { return fail(*error); }

  Result<> setError(std::string reason) {
    if (!error) error = path + ": " + std::move(reason);
    return failed();
  }

  // Appends `bytes` to the file; `crc` false for the records after the data section.
  Result<> writeAll(std::string_view bytes, bool crc = true) {
    if (error) return failed();
    if (crc) dataCrc.update(bytes);
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
      const ssize_t n = ::write(fd, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int err = n < 0 ? errno : EIO;
        return setError("write at byte " + std::to_string(offset) +
                        " failed: " + std::strerror(err));
      }
      p += n;
      left -= static_cast<std::size_t>(n);
      offset += static_cast<std::uint64_t>(n);
    }
    return {};
  }

  Result<> sync() {
    if (error) return failed();
    if (::fdatasync(fd) != 0)
      return setError("fdatasync at byte " + std::to_string(offset) +
                      " failed: " + std::strerror(errno));
    return {};
  }

  Result<> flushChunk() {
    if (error) return failed();
    if (chunk.empty()) return {};
    // Chunk record: start, end, uncompressed size, CRC, compression "", records.
    std::string head;
    const std::uint64_t content = 8 + 8 + 8 + 4 + 4 + 8 + chunk.size();
    Out(head)
        .prefix(Op::Chunk, content)
        .u64(chunkHasMessages ? chunkStart : 0)
        .u64(chunkHasMessages ? chunkEnd : 0)
        .u64(chunk.size())
        .u32(format::crc32(chunk))
        .str("")
        .u64(chunk.size());
    ChunkIndexEntry entry;
    entry.startTime = chunkHasMessages ? chunkStart : 0;
    entry.endTime = chunkHasMessages ? chunkEnd : 0;
    entry.offset = offset;
    entry.length = head.size() + chunk.size();
    entry.recordsSize = chunk.size();
    std::string indexes;
    for (const auto& [channelId, entries] : chunkIndex) {
      entry.messageIndexOffsets[channelId] = entry.offset + entry.length + indexes.size();
      Out o(indexes);
      o.prefix(Op::MessageIndex, 2 + 4 + entries.size() * 16)
          .u16(channelId)
          .u32(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [time, at] : entries) o.u64(time).u64(at);
    }
    entry.messageIndexLength = indexes.size();
    if (auto r = writeAll(head); !r) return r;
    if (auto r = writeAll(chunk); !r) return r;
    if (auto r = writeAll(indexes); !r) return r;
    chunkIndexes.push_back(std::move(entry));
    ++stats.chunkCount;
    chunk.clear();
    chunkIndex.clear();
    chunkHasMessages = false;
    return options.syncChunks ? sync() : Result<>{};
  }

  Result<> close() {
    if (fd < 0) return error ? failed() : Result<>{};
    Result<> r = finish();
    if (::close(fd) != 0 && r.ok())
      r = setError(std::string("close failed: ") + std::strerror(errno));
    fd = -1;
    return r;
  }

  // The data end record, the summary section, the summary offsets, the footer and the magic.
  Result<> finish() {
    if (auto r = flushChunk(); !r) return r;
    std::string dataEnd;
    Out(dataEnd).prefix(Op::DataEnd, 4).u32(dataCrc.value());
    if (auto r = writeAll(dataEnd, false); !r) return r;

    const std::uint64_t summaryStart = offset;
    std::string summary;
    std::vector<std::pair<Op, std::pair<std::uint64_t, std::uint64_t>>> groups;
    auto group = [&](Op op, auto&& writeRecords) {
      const std::size_t begin = summary.size();
      writeRecords();
      if (summary.size() > begin)
        groups.push_back({op, {summaryStart + begin, summary.size() - begin}});
    };
    group(Op::Schema, [&] {
      for (const Schema& s : schemas) appendSchema(summary, s);
    });
    group(Op::Channel, [&] {
      for (const Channel& c : channels) appendChannel(summary, c);
    });
    group(Op::Statistics, [&] {
      std::string s;
      Out(s)
          .u64(stats.messageCount)
          .u16(stats.schemaCount)
          .u32(stats.channelCount)
          .u32(stats.attachmentCount)
          .u32(stats.metadataCount)
          .u32(stats.chunkCount)
          .u64(stats.messageStartTime)
          .u64(stats.messageEndTime)
          .map(stats.channelMessageCounts);
      Out(summary).prefix(Op::Statistics, s.size()).raw(s);
    });
    group(Op::ChunkIndex, [&] {
      for (const ChunkIndexEntry& c : chunkIndexes) {
        std::string s;
        Out(s)
            .u64(c.startTime)
            .u64(c.endTime)
            .u64(c.offset)
            .u64(c.length)
            .map(c.messageIndexOffsets)
            .u64(c.messageIndexLength)
            .str("")
            .u64(c.recordsSize)
            .u64(c.recordsSize);
        Out(summary).prefix(Op::ChunkIndex, s.size()).raw(s);
      }
    });
    group(Op::AttachmentIndex, [&] {
      for (const AttachmentIndexEntry& a : attachmentIndexes) {
        std::string s;
        Out(s)
            .u64(a.offset)
            .u64(a.length)
            .u64(a.logTime)
            .u64(a.createTime)
            .u64(a.dataSize)
            .str(a.name)
            .str(a.mediaType);
        Out(summary).prefix(Op::AttachmentIndex, s.size()).raw(s);
      }
    });
    group(Op::MetadataIndex, [&] {
      for (const MetadataIndexEntry& m : metadataIndexes) {
        std::string s;
        Out(s).u64(m.offset).u64(m.length).str(m.name);
        Out(summary).prefix(Op::MetadataIndex, s.size()).raw(s);
      }
    });
    const std::uint64_t summaryOffsetStart = summaryStart + summary.size();
    for (const auto& [op, range] : groups)
      Out(summary)
          .prefix(Op::SummaryOffset, 1 + 8 + 8)
          .u8(static_cast<std::uint8_t>(op))
          .u64(range.first)
          .u64(range.second);
    // The summary CRC covers the summary, the summary offsets and the footer up to the CRC.
    Out(summary)
        .prefix(Op::Footer, format::kFooterContent)
        .u64(summaryStart)
        .u64(summaryOffsetStart);
    Out(summary).u32(format::crc32(summary)).raw({format::kMagic.data(), format::kMagic.size()});
    if (auto r = writeAll(summary, false); !r) return r;
    return sync();
  }

  static void appendSchema(std::string& out, const Schema& s) {
    Out(out)
        .prefix(Op::Schema, 2 + 4 + s.name.size() + 4 + s.encoding.size() + 4 + s.data.size())
        .u16(s.id)
        .str(s.name)
        .str(s.encoding)
        .str(s.data);
  }

  static void appendChannel(std::string& out, const Channel& c) {
    std::string s;
    Out(s).u16(c.id).u16(c.schemaId).str(c.topic).str(c.messageEncoding).map(c.metadata);
    Out(out).prefix(Op::Channel, s.size()).raw(s);
  }
};

McapWriter::McapWriter() : d_(std::make_unique<Impl>()) {}

McapWriter::~McapWriter() {
  (void)d_->close();
}

Result<> McapWriter::open(const std::string& path, Options options) {
  if (d_->fd >= 0)
    return fail(path + ": cannot open: the writer already has " + d_->path + " open");
  if (options.chunkSize == 0) options.chunkSize = 1;
  *d_ = Impl{};
  d_->path = path;
  d_->options = std::move(options);
  d_->fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (d_->fd < 0) {
    const int err = errno;
    return d_->setError(std::string("cannot create the file: ") + std::strerror(err) +
                        (err == EEXIST ? " (an MCAP file is never overwritten)" : ""));
  }
  std::string head(format::kMagic.data(), format::kMagic.size());
  Out(head)
      .prefix(Op::Header, 4 + d_->options.profile.size() + 4 + d_->options.library.size())
      .str(d_->options.profile)
      .str(d_->options.library);
  return d_->writeAll(head);
}

bool McapWriter::isOpen() const {
  return d_->fd >= 0;
}

namespace {
Error notOpen(const char* what) {
  return fail(std::string("MCAP writer: ") + what + ": no file is open");
}
}  // namespace

Result<std::uint16_t> McapWriter::addSchema(const std::string& name, const std::string& encoding,
                                            const std::string& data) {
  if (d_->fd < 0) return notOpen("addSchema");
  if (d_->error) return fail(*d_->error);
  if (d_->schemas.size() >= 0xFFFF)
    return fail(d_->path + ": schema '" + name + "': too many schemas");
  Schema s{static_cast<std::uint16_t>(d_->schemas.size() + 1), name, encoding, data};
  std::string rec;
  Impl::appendSchema(rec, s);
  if (auto r = d_->writeAll(rec); !r) return fail(r.error());
  d_->schemas.push_back(std::move(s));
  d_->stats.schemaCount = static_cast<std::uint16_t>(d_->schemas.size());
  return d_->schemas.back().id;
}

Result<std::uint16_t> McapWriter::addChannel(std::uint16_t schemaId, const std::string& topic,
                                             const std::string& messageEncoding,
                                             const std::map<std::string, std::string>& metadata) {
  if (d_->fd < 0) return notOpen("addChannel");
  if (d_->error) return fail(*d_->error);
  if (schemaId > d_->schemas.size())
    return fail(d_->path + ": channel '" + topic + "': no schema with id " +
                std::to_string(schemaId));
  if (d_->channels.size() >= 0xFFFF)
    return fail(d_->path + ": channel '" + topic + "': too many channels");
  Channel c{static_cast<std::uint16_t>(d_->channels.size() + 1), schemaId, topic, messageEncoding,
            metadata};
  std::string rec;
  Impl::appendChannel(rec, c);
  if (auto r = d_->writeAll(rec); !r) return fail(r.error());
  d_->channels.push_back(std::move(c));
  d_->sequences.push_back(0);
  d_->stats.channelCount = static_cast<std::uint32_t>(d_->channels.size());
  return d_->channels.back().id;
}

Result<> McapWriter::write(std::uint16_t channelId, std::uint64_t logTime,
                           std::uint64_t publishTime, std::string_view data) {
  Impl& d = *d_;
  if (d.fd < 0) return notOpen("write");
  if (d.error) return d.failed();
  if (channelId == 0 || channelId > d.channels.size())
    return fail(d.path + ": message: no channel with id " + std::to_string(channelId));
  const std::uint64_t at = d.chunk.size();
  const std::uint32_t sequence = d.sequences[channelId - 1]++;
  Out(d.chunk)
      .prefix(Op::Message, 2 + 4 + 8 + 8 + data.size())
      .u16(channelId)
      .u32(sequence)
      .u64(logTime)
      .u64(publishTime)
      .raw(data);
  d.chunkIndex[channelId].emplace_back(logTime, at);
  if (!d.chunkHasMessages) {
    d.chunkStart = d.chunkEnd = logTime;
    d.chunkHasMessages = true;
  } else {
    d.chunkStart = std::min(d.chunkStart, logTime);
    d.chunkEnd = std::max(d.chunkEnd, logTime);
  }
  Statistics& s = d.stats;
  s.messageStartTime = s.messageCount == 0 ? logTime : std::min(s.messageStartTime, logTime);
  s.messageEndTime = s.messageCount == 0 ? logTime : std::max(s.messageEndTime, logTime);
  ++s.messageCount;
  ++s.channelMessageCounts[channelId];
  if (d.chunk.size() >= d.options.chunkSize) return d.flushChunk();
  return {};
}

Result<> McapWriter::attach(const Attachment& a) {
  Impl& d = *d_;
  if (d.fd < 0) return notOpen("attach");
  if (d.error) return d.failed();
  std::string s;
  Out(s)
      .u64(a.logTime)
      .u64(a.createTime)
      .str(a.name)
      .str(a.mediaType)
      .u64(a.data.size())
      .raw(a.data);
  Out(s).u32(format::crc32(s));
  std::string rec;
  Out(rec).prefix(Op::Attachment, s.size()).raw(s);
  AttachmentIndexEntry entry{d.offset,      rec.size(), a.logTime,  a.createTime,
                             a.data.size(), a.name,     a.mediaType};
  if (auto r = d.writeAll(rec); !r) return r;
  d.attachmentIndexes.push_back(std::move(entry));
  ++d.stats.attachmentCount;
  return {};
}

Result<> McapWriter::addMetadata(const Metadata& m) {
  Impl& d = *d_;
  if (d.fd < 0) return notOpen("addMetadata");
  if (d.error) return d.failed();
  std::string s;
  Out(s).str(m.name).map(m.entries);
  std::string rec;
  Out(rec).prefix(Op::Metadata, s.size()).raw(s);
  MetadataIndexEntry entry{d.offset, rec.size(), m.name};
  if (auto r = d.writeAll(rec); !r) return r;
  d.metadataIndexes.push_back(std::move(entry));
  ++d.stats.metadataCount;
  return {};
}

Result<> McapWriter::flush() {
  if (d_->fd < 0) return notOpen("flush");
  return d_->flushChunk();
}

Result<> McapWriter::close() {
  return d_->close();
}

std::uint64_t McapWriter::bytes() const {
  return d_->offset + d_->chunk.size();
}

const Statistics& McapWriter::statistics() const {
  return d_->stats;
}

}  // namespace vgt::mcap
