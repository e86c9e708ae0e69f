// McapReader: opens an MCAP file through its summary, or by a scan when the summary is missing
// (a cut file), and reads its messages chunk by chunk.
#include "recording/mcap_format.hpp"
#include "vgt/recording/mcap.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>
#include <queue>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace vgt::mcap {

using format::In;
using format::Op;

namespace {

std::string hex32(std::uint32_t v) {
  static const char digits[] = "0123456789abcdef";
  std::string s = "0x";
  for (int i = 7; i >= 0; --i) s += digits[(v >> (4 * i)) & 0xF];
  return s;
}

// One record read from the file: its opcode, where it starts and its content.
struct Record {
  std::uint8_t op = 0;
  std::uint64_t offset = 0;
  std::string content;
};

// A chunk's time range and its records (a view into the chunk record's content).
struct ChunkBody {
  std::uint64_t startTime = 0, endTime = 0;
  std::string_view records;
};

struct Pending {
  Message message;
  std::uint64_t chunkOffset = 0, recordOffset = 0;
};
struct LaterFirst {
  bool operator()(const Pending& a, const Pending& b) const {
    if (a.message.logTime != b.message.logTime) return a.message.logTime > b.message.logTime;
    if (a.chunkOffset != b.chunkOffset) return a.chunkOffset > b.chunkOffset;
    return a.recordOffset > b.recordOffset;
  }
};

}  // namespace

struct McapReader::Impl {
  int fd = -1;
  std::string path;
  std::uint64_t size = 0;
  bool truncated = false;
  std::string profile, library;
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<Attachment> attachments;
  std::vector<Metadata> metadata;
  Statistics stats;
  std::vector<ChunkInfo> chunks;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (fd >= 0) ::close(fd);
  }

  Error at(std::uint64_t offset, const std::string& what, const std::string& reason) const {
    return fail(path + ": " + what + " at byte " + std::to_string(offset) + ": " + reason);
  }

  Result<> readAt(std::uint64_t offset, std::size_t n, char* out) const {
    std::size_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd, out + done, n - done, static_cast<off_t>(offset + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0)
        return at(offset + done, "read", r < 0 ? std::strerror(errno) : "unexpected end of file");
      done += static_cast<std::size_t>(r);
    }
    return {};
  }

  // The record at `offset`, whose whole length must lie before `end` (checked before any
  // allocation, so a corrupt length never allocates more than the file holds).
  Result<Record> readRecord(std::uint64_t offset, std::uint64_t end) const {
    if (offset > end || end - offset < format::kRecordPrefix)
      return at(offset, "record", "its opcode and length run past byte " + std::to_string(end));
    char prefix[format::kRecordPrefix];
    if (auto r = readAt(offset, sizeof prefix, prefix); !r) return fail(r.error());
    In in({prefix, sizeof prefix});
    Record rec;
    rec.offset = offset;
    std::uint64_t length = 0;
    (void)in.u8("opcode", rec.op);
    (void)in.u64("length", length);
    if (length > end - offset - format::kRecordPrefix)
      return at(offset, format::opName(rec.op),
                "length " + std::to_string(length) + " runs past byte " + std::to_string(end));
    rec.content.resize(static_cast<std::size_t>(length));
    if (auto r = readAt(offset + format::kRecordPrefix, rec.content.size(), rec.content.data()); !r)
      return fail(r.error());
    return rec;
  }

  Error malformed(const Record& rec, const In& in) const {
    return at(rec.offset, format::opName(rec.op), in.error());
  }

  // --- record contents --------------------------------------------------------------------

  Result<> addSchema(const Record& rec) {
    In in(rec.content);
    Schema s;
    std::uint32_t n = 0;
    std::string_view data;
    if (!in.u16("id", s.id) || !in.str("name", s.name) || !in.str("encoding", s.encoding) ||
        !in.u32("data", n) || !in.raw("data", n, data))
      return malformed(rec, in);
    s.data.assign(data);
    if (s.id == 0) return {};  // "no schema": ignored, as the specification says
    if (std::none_of(schemas.begin(), schemas.end(), [&](const Schema& o) { return o.id == s.id; }))
      schemas.push_back(std::move(s));
    return {};
  }

  Result<> addChannel(const Record& rec) {
    In in(rec.content);
    Channel c;
    if (!in.u16("id", c.id) || !in.u16("schema_id", c.schemaId) || !in.str("topic", c.topic) ||
        !in.str("message_encoding", c.messageEncoding) || !in.map("metadata", c.metadata))
      return malformed(rec, in);
    if (std::none_of(channels.begin(), channels.end(),
                     [&](const Channel& o) { return o.id == c.id; }))
      channels.push_back(std::move(c));
    return {};
  }

  Result<> addAttachment(const Record& rec) {
    In in(rec.content);
    Attachment a;
    std::string_view data;
    std::uint32_t crc = 0;
    if (!in.u64("log_time", a.logTime) || !in.u64("create_time", a.createTime) ||
        !in.str("name", a.name) || !in.str("media_type", a.mediaType) || !in.bytes64("data", data))
      return malformed(rec, in);
    const std::size_t covered = in.pos();
    if (!in.u32("crc", crc)) return malformed(rec, in);
    if (crc != 0) {
      const std::uint32_t computed =
          format::crc32(std::string_view(rec.content).substr(0, covered));
      if (computed != crc)
        return at(rec.offset, "attachment '" + a.name + "'",
                  "CRC mismatch (stored " + hex32(crc) + ", computed " + hex32(computed) + ")");
    }
    a.data.assign(data);
    attachments.push_back(std::move(a));
    return {};
  }

  Result<> addMetadata(const Record& rec) {
    In in(rec.content);
    Metadata m;
    if (!in.str("name", m.name) || !in.map("metadata", m.entries)) return malformed(rec, in);
    metadata.push_back(std::move(m));
    return {};
  }

  // The chunk's header fields and its records, CRC checked.
  Result<ChunkBody> chunkBody(const Record& rec) const {
    In in(rec.content);
    ChunkBody body;
    std::uint64_t uncompressedSize = 0;
    std::uint32_t crc = 0;
    std::string compression;
    if (!in.u64("message_start_time", body.startTime) ||
        !in.u64("message_end_time", body.endTime) ||
        !in.u64("uncompressed_size", uncompressedSize) || !in.u32("uncompressed_crc", crc) ||
        !in.str("compression", compression) || !in.bytes64("records", body.records))
      return malformed(rec, in);
    if (!compression.empty())
      return at(rec.offset, "chunk", "compression '" + compression + "' is not supported");
    if (uncompressedSize != body.records.size())
      return at(rec.offset, "chunk",
                "uncompressed_size " + std::to_string(uncompressedSize) + " differs from the " +
                    std::to_string(body.records.size()) + " bytes of its records");
    if (crc != 0) {
      const std::uint32_t computed = format::crc32(body.records);
      if (computed != crc)
        return at(rec.offset, "chunk",
                  "CRC mismatch (stored " + hex32(crc) + ", computed " + hex32(computed) + ")");
    }
    return body;
  }

  // Walks a chunk's records: schemas and channels are added when `learn`, each message goes
  // to `onMessage` (with its offset in the records).
  template <class OnMessage>
  Result<> walkChunk(const Record& rec, const ChunkBody& body, bool learn, OnMessage&& onMessage) {
    const std::uint64_t base =
        rec.offset + format::kRecordPrefix + (rec.content.size() - body.records.size());
    In in(body.records);
    while (in.left() > 0) {
      const std::uint64_t rel = in.pos();
      Record inner;
      std::uint64_t length = 0;
      std::string_view content;
      if (!in.u8("opcode", inner.op) || !in.u64("length", length) ||
          !in.raw("record", static_cast<std::size_t>(length), content))
        return at(base + rel, "record in the chunk at byte " + std::to_string(rec.offset),
                  in.error());
      inner.offset = base + rel;
      if (inner.op == static_cast<std::uint8_t>(Op::Message)) {
        In m(content);
        Message msg;
        if (!m.u16("channel_id", msg.channelId) || !m.u32("sequence", msg.sequence) ||
            !m.u64("log_time", msg.logTime) || !m.u64("publish_time", msg.publishTime))
          return at(inner.offset, "message", m.error());
        if (!onMessage(msg, content.substr(m.pos()), rel)) return {};
      } else if (learn && inner.op == static_cast<std::uint8_t>(Op::Schema)) {
        inner.content.assign(content);
        if (auto r = addSchema(inner); !r) return r;
      } else if (learn && inner.op == static_cast<std::uint8_t>(Op::Channel)) {
        inner.content.assign(content);
        if (auto r = addChannel(inner); !r) return r;
      }
    }
    return {};
  }

  // --- opening ----------------------------------------------------------------------------

  Result<> readHeader() {
    auto rec = readRecord(format::kMagic.size(), size);
    if (!rec) return fail(rec.error());
    if (rec->op != static_cast<std::uint8_t>(Op::Header))
      return at(rec->offset, "header", "the first record is a " + format::opName(rec->op));
    In in(rec->content);
    if (!in.str("profile", profile) || !in.str("library", library)) return malformed(*rec, in);
    return {};
  }

  struct Footer {
    std::uint64_t offset = 0, summaryStart = 0, summaryOffsetStart = 0;
    std::uint32_t crc = 0;
  };

  // The footer when the file ends with one and the trailing magic; none for a cut file.
  std::optional<Footer> footer() const {
    const std::uint64_t tail = format::kFooterRecord + format::kMagic.size();
    if (size < format::kMagic.size() + tail) return std::nullopt;
    std::string bytes(tail, '\0');
    if (!readAt(size - tail, bytes.size(), bytes.data())) return std::nullopt;
    if (bytes.compare(format::kFooterRecord, format::kMagic.size(), format::kMagic.data(),
                      format::kMagic.size()) != 0)
      return std::nullopt;
    In in(bytes);
    std::uint8_t op = 0;
    std::uint64_t length = 0;
    Footer f;
    f.offset = size - tail;
    if (!in.u8("opcode", op) || op != static_cast<std::uint8_t>(Op::Footer) ||
        !in.u64("length", length) || length != format::kFooterContent ||
        !in.u64("summary_start", f.summaryStart) ||
        !in.u64("summary_offset_start", f.summaryOffsetStart) || !in.u32("summary_crc", f.crc))
      return std::nullopt;
    return f;
  }

  Result<> openSummary(const Footer& f) {
    const std::uint64_t dataStart = format::kMagic.size();
    if (f.summaryStart < dataStart || f.summaryStart > f.offset)
      return at(
          f.offset, "footer",
          "summary_start " + std::to_string(f.summaryStart) + " lies outside the file's records");
    const std::uint64_t summaryEnd = f.summaryOffsetStart != 0 ? f.summaryOffsetStart : f.offset;
    if (summaryEnd < f.summaryStart || summaryEnd > f.offset)
      return at(f.offset, "footer",
                "summary_offset_start " + std::to_string(f.summaryOffsetStart) +
                    " lies outside the summary");
    // Summary, summary offsets and the footer up to its CRC field (bounded by the file size).
    std::string covered(
        static_cast<std::size_t>(f.offset + format::kFooterRecord - 4 - f.summaryStart), '\0');
    if (auto r = readAt(f.summaryStart, covered.size(), covered.data()); !r) return r;
    if (f.crc != 0) {
      const std::uint32_t computed = format::crc32(covered);
      if (computed != f.crc)
        return at(f.summaryStart, "summary",
                  "CRC mismatch (stored " + hex32(f.crc) + ", computed " + hex32(computed) + ")");
    }
    std::vector<std::pair<std::uint64_t, std::uint64_t>> attachmentAt, metadataAt;
    std::uint64_t pos = f.summaryStart;
    while (pos < summaryEnd) {
      auto rec = readRecord(pos, summaryEnd);
      if (!rec) return fail(rec.error());
      pos += format::kRecordPrefix + rec->content.size();
      In in(rec->content);
      switch (static_cast<Op>(rec->op)) {
        case Op::Schema:
          if (auto r = addSchema(*rec); !r) return r;
          break;
        case Op::Channel:
          if (auto r = addChannel(*rec); !r) return r;
          break;
        case Op::Statistics:
          if (!in.u64("message_count", stats.messageCount) ||
              !in.u16("schema_count", stats.schemaCount) ||
              !in.u32("channel_count", stats.channelCount) ||
              !in.u32("attachment_count", stats.attachmentCount) ||
              !in.u32("metadata_count", stats.metadataCount) ||
              !in.u32("chunk_count", stats.chunkCount) ||
              !in.u64("message_start_time", stats.messageStartTime) ||
              !in.u64("message_end_time", stats.messageEndTime) ||
              !in.map("channel_message_counts", stats.channelMessageCounts))
            return malformed(*rec, in);
          break;
        case Op::ChunkIndex: {
          ChunkInfo c;
          if (!in.u64("message_start_time", c.startTime) ||
              !in.u64("message_end_time", c.endTime) || !in.u64("chunk_start_offset", c.offset) ||
              !in.u64("chunk_length", c.length))
            return malformed(*rec, in);
          if (c.offset < dataStart || c.length < format::kRecordPrefix ||
              c.offset > f.summaryStart || c.length > f.summaryStart - c.offset)
            return at(rec->offset, "chunk index",
                      "chunk at byte " + std::to_string(c.offset) + " of length " +
                          std::to_string(c.length) + " lies outside the data section");
          chunks.push_back(c);
          break;
        }
        case Op::AttachmentIndex:
        case Op::MetadataIndex: {
          std::uint64_t offset = 0, length = 0;
          if (!in.u64("offset", offset) || !in.u64("length", length)) return malformed(*rec, in);
          if (offset < dataStart || offset > f.summaryStart || length > f.summaryStart - offset)
            return at(rec->offset, format::opName(rec->op),
                      "record at byte " + std::to_string(offset) + " of length " +
                          std::to_string(length) + " lies outside the data section");
          (rec->op == static_cast<std::uint8_t>(Op::AttachmentIndex) ? attachmentAt : metadataAt)
              .emplace_back(offset, length);
          break;
        }
        default:
          break;  // records this reader does not use
      }
    }
    auto readIndexed = [&](std::uint64_t offset, std::uint64_t length, Op op) -> Result<> {
      auto rec = readRecord(offset, offset + length);
      if (!rec) return fail(rec.error());
      if (rec->op != static_cast<std::uint8_t>(op) ||
          format::kRecordPrefix + rec->content.size() != length)
        return at(offset, format::opName(static_cast<std::uint8_t>(op)),
                  "the index points at a " + format::opName(rec->op) + " of another length");
      return op == Op::Attachment ? addAttachment(*rec) : addMetadata(*rec);
    };
    for (const auto& [offset, length] : attachmentAt)
      if (auto r = readIndexed(offset, length, Op::Attachment); !r) return r;
    for (const auto& [offset, length] : metadataAt)
      if (auto r = readIndexed(offset, length, Op::Metadata); !r) return r;
    std::sort(chunks.begin(), chunks.end(),
              [](const ChunkInfo& a, const ChunkInfo& b) { return a.offset < b.offset; });
    return {};
  }

  // Record by record from the start: every complete record is taken, the scan stops at the data
  // end record or where the file ends inside a record.
  Result<> scan(bool complete) {
    truncated = !complete;
    format::Crc32 dataCrc;
    dataCrc.update(format::kMagic.data(), format::kMagic.size());
    std::uint64_t pos = format::kMagic.size();
    stats = Statistics{};
    while (pos < size) {
      auto rec = readRecord(pos, size);
      if (!rec) {
        if (complete) return fail(rec.error());
        return {};  // the cut: the last record is incomplete
      }
      const std::uint64_t next = pos + format::kRecordPrefix + rec->content.size();
      switch (static_cast<Op>(rec->op)) {
        case Op::DataEnd: {
          In in(rec->content);
          std::uint32_t crc = 0;
          if (!in.u32("data_section_crc", crc)) return malformed(*rec, in);
          if (crc != 0 && crc != dataCrc.value())
            return at(pos, "data end",
                      "data section CRC mismatch (stored " + hex32(crc) + ", computed " +
                          hex32(dataCrc.value()) + ")");
          stats.schemaCount = static_cast<std::uint16_t>(schemas.size());
          stats.channelCount = static_cast<std::uint32_t>(channels.size());
          return {};
        }
        case Op::Footer:
          return {};
        case Op::Header:
          break;
        case Op::Schema:
          if (auto r = addSchema(*rec); !r) return r;
          break;
        case Op::Channel:
          if (auto r = addChannel(*rec); !r) return r;
          break;
        case Op::Attachment:
          if (auto r = addAttachment(*rec); !r) return r;
          ++stats.attachmentCount;
          break;
        case Op::Metadata:
          if (auto r = addMetadata(*rec); !r) return r;
          ++stats.metadataCount;
          break;
        case Op::Chunk: {
          auto body = chunkBody(*rec);
          if (!body) return fail(body.error());
          auto counted =
              walkChunk(*rec, *body, true, [&](const Message& m, std::string_view, std::uint64_t) {
                Statistics& s = stats;
                s.messageStartTime =
                    s.messageCount == 0 ? m.logTime : std::min(s.messageStartTime, m.logTime);
                s.messageEndTime = std::max(s.messageEndTime, m.logTime);
                ++s.messageCount;
                ++s.channelMessageCounts[m.channelId];
                return true;
              });
          if (!counted) return counted;
          chunks.push_back({body->startTime, body->endTime, pos, next - pos});
          ++stats.chunkCount;
          break;
        }
        default:
          break;  // message indexes, records outside this reader's use
      }
      std::string prefix;
      format::Out(prefix).prefix(static_cast<Op>(rec->op), rec->content.size());
      dataCrc.update(prefix);
      dataCrc.update(rec->content);
      stats.schemaCount = static_cast<std::uint16_t>(schemas.size());
      stats.channelCount = static_cast<std::uint32_t>(channels.size());
      pos = next;
    }
    truncated = true;  // no data end record
    return {};
  }

  Result<> open(const std::string& p) {
    path = p;
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return fail(path + ": cannot open: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) return fail(path + ": cannot stat: " + std::strerror(errno));
    size = static_cast<std::uint64_t>(st.st_size);
    // A file cut before the end of its magic (a power loss right after it was created) holds
    // nothing yet, and is not refused.
    char magic[format::kMagic.size()];
    const std::size_t head = static_cast<std::size_t>(std::min<std::uint64_t>(size, sizeof magic));
    if (auto r = readAt(0, head, magic); !r) return r;
    if (std::memcmp(magic, format::kMagic.data(), head) != 0)
      return at(0, "magic", "not an MCAP file");
    if (head < sizeof magic) {
      truncated = true;
      return {};
    }
    // A file cut inside its header holds nothing yet; a whole header that is not one is an error.
    if (!readRecord(format::kMagic.size(), size)) {
      truncated = true;
      return {};
    }
    if (auto r = readHeader(); !r) return r;
    const std::optional<Footer> f = footer();
    if (f && f->summaryStart != 0) return openSummary(*f);
    return scan(f.has_value());
  }
};

McapReader::McapReader() : d_(std::make_unique<Impl>()) {}
McapReader::~McapReader() = default;
McapReader::McapReader(McapReader&&) noexcept = default;
McapReader& McapReader::operator=(McapReader&&) noexcept = default;

Result<> McapReader::open(const std::string& path) {
  d_ = std::make_unique<Impl>();
  return d_->open(path);
}

bool McapReader::truncated() const {
  return d_->truncated;
}
std::string McapReader::profile() const {
  return d_->profile;
}
std::string McapReader::library() const {
  return d_->library;
}
const std::vector<Schema>& McapReader::schemas() const {
  return d_->schemas;
}
const std::vector<Channel>& McapReader::channels() const {
  return d_->channels;
}
const Channel* McapReader::channel(std::string_view topic) const {
  for (const Channel& c : d_->channels)
    if (c.topic == topic) return &c;
  return nullptr;
}
const std::vector<Attachment>& McapReader::attachments() const {
  return d_->attachments;
}
const Attachment* McapReader::attachment(std::string_view name) const {
  for (const Attachment& a : d_->attachments)
    if (a.name == name) return &a;
  return nullptr;
}
const std::vector<Metadata>& McapReader::metadata() const {
  return d_->metadata;
}
const Statistics& McapReader::statistics() const {
  return d_->stats;
}
const std::vector<ChunkInfo>& McapReader::chunks() const {
  return d_->chunks;
}

Result<> McapReader::readMessages(std::uint64_t startTime, std::uint64_t endTime,
                                  const std::vector<std::uint16_t>& channels,
                                  const std::function<bool(const Message&)>& callback) const {
  Impl& d = *d_;
  if (d.fd < 0) return fail("MCAP reader: readMessages: no file is open");
  std::vector<ChunkInfo> todo;
  for (const ChunkInfo& c : d.chunks)
    if (c.startTime < endTime && c.endTime >= startTime) todo.push_back(c);
  std::stable_sort(todo.begin(), todo.end(), [](const ChunkInfo& a, const ChunkInfo& b) {
    return a.startTime != b.startTime ? a.startTime < b.startTime : a.offset < b.offset;
  });
  std::vector<std::uint16_t> wanted = channels;
  std::sort(wanted.begin(), wanted.end());
  // Chunks may overlap in time: a message is delivered once no chunk still unread can hold an
  // earlier one (chunks are loaded in order of their start time).
  std::priority_queue<Pending, std::vector<Pending>, LaterFirst> pending;
  std::size_t next = 0;
  for (;;) {
    while (next < todo.size() &&
           (pending.empty() || todo[next].startTime <= pending.top().message.logTime)) {
      const ChunkInfo& c = todo[next++];
      auto rec = d.readRecord(c.offset, c.offset + c.length);
      if (!rec) return fail(rec.error());
      if (rec->op != static_cast<std::uint8_t>(Op::Chunk))
        return d.at(c.offset, "chunk", "the chunk index points at a " + format::opName(rec->op));
      auto body = d.chunkBody(*rec);
      if (!body) return fail(body.error());
      // The order above rests on each chunk's time range: a message outside it (a damaged or
      // forged file) is refused rather than delivered out of order.
      bool outsideRange = false;
      auto walked = d.walkChunk(
          *rec, *body, false, [&](const Message& m, std::string_view data, std::uint64_t at) {
            if (m.logTime < c.startTime || m.logTime > c.endTime) {
              outsideRange = true;
              return false;
            }
            if (m.logTime < startTime || m.logTime >= endTime) return true;
            if (!wanted.empty() && !std::binary_search(wanted.begin(), wanted.end(), m.channelId))
              return true;
            Pending p{m, c.offset, at};
            p.message.data.assign(data);
            pending.push(std::move(p));
            return true;
          });
      if (!walked) return walked;
      if (outsideRange)
        return d.at(c.offset, "chunk",
                    "a message's log time lies outside the chunk's time range [" +
                        std::to_string(c.startTime) + ", " + std::to_string(c.endTime) + "]");
    }
    if (pending.empty()) return {};
    Message m = pending.top().message;
    pending.pop();
    if (!callback(m)) return {};
  }
}

}  // namespace vgt::mcap
