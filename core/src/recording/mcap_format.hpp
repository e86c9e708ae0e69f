#pragma once
// The MCAP record layout (https://mcap.dev/spec), shared by McapWriter and McapReader: the
// opcodes, the CRC32, little-endian serialisation into a byte string and a bounds-checked
// cursor that parses record contents. Private to the core.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace vgt::mcap::format {

inline constexpr std::array<char, 8> kMagic = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};
// Every record starts with its opcode (1 byte) and the length of its content (uint64).
inline constexpr std::size_t kRecordPrefix = 9;
// Footer content: summary_start, summary_offset_start, summary_crc.
inline constexpr std::size_t kFooterContent = 8 + 8 + 4;
inline constexpr std::size_t kFooterRecord = kRecordPrefix + kFooterContent;

enum class Op : std::uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Attachment = 0x09,
  AttachmentIndex = 0x0A,
  Statistics = 0x0B,
  Metadata = 0x0C,
  MetadataIndex = 0x0D,
  SummaryOffset = 0x0E,
  DataEnd = 0x0F,
};

// The record's name for error messages ("record 0x42" for one this file does not know).
std::string opName(std::uint8_t op);

// The zlib/IEEE CRC32 (reflected polynomial 0xEDB88320), computed incrementally.
class Crc32 {
 public:
  void update(const void* data, std::size_t size);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  std::uint32_t value() const { return ~state_; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};
std::uint32_t crc32(std::string_view bytes);

// Appends little-endian fields to a byte string.
class Out {
 public:
  explicit Out(std::string& bytes) : b_(bytes) {}
  Out& u8(std::uint8_t v);
  Out& u16(std::uint16_t v);
  Out& u32(std::uint32_t v);
  Out& u64(std::uint64_t v);
  Out& raw(std::string_view v);
  Out& str(std::string_view v);  // uint32 length + bytes
  Out& map(const std::map<std::string, std::string>& m);
  Out& map(const std::map<std::uint16_t, std::uint64_t>& m);
  // Opcode and content length, for a content whose length is known before it is written.
  Out& prefix(Op op, std::uint64_t contentLength);
  std::size_t size() const { return b_.size(); }

 private:
  std::string& b_;
};

// Reads little-endian fields from a record's content. Every read checks the bytes left; the
// first that runs past the end records why (naming the field) and fails every later read.
class In {
 public:
  explicit In(std::string_view bytes) : b_(bytes) {}
  bool u8(const char* field, std::uint8_t& v);
  bool u16(const char* field, std::uint16_t& v);
  bool u32(const char* field, std::uint32_t& v);
  bool u64(const char* field, std::uint64_t& v);
  bool raw(const char* field, std::size_t size, std::string_view& v);
  bool str(const char* field, std::string& v);           // uint32 length + bytes
  bool bytes64(const char* field, std::string_view& v);  // uint64 length + bytes
  bool map(const char* field, std::map<std::string, std::string>& m);
  bool map(const char* field, std::map<std::uint16_t, std::uint64_t>& m);
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return b_.size() - pos_; }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  bool need(const char* field, std::uint64_t size);
  std::string_view b_;
  std::size_t pos_ = 0;
  std::string error_;
};

}  // namespace vgt::mcap::format
