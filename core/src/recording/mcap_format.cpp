#include "recording/mcap_format.hpp"

namespace vgt::mcap::format {

namespace {

// Slicing by 8: table k gives the CRC of a byte followed by k zero bytes, so that eight bytes
// are folded in per step (about four times the speed of one table, for chunks of megabytes).
using CrcTables = std::array<std::array<std::uint32_t, 256>, 8>;
constexpr CrcTables makeCrcTables() {
  CrcTables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (std::size_t k = 1; k < 8; ++k)
    for (std::size_t i = 0; i < 256; ++i) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFFu];
  return t;
}
constexpr CrcTables kCrc = makeCrcTables();

}  // namespace

std::string opName(std::uint8_t op) {
  switch (static_cast<Op>(op)) {
    case Op::Header:
      return "header";
    case Op::Footer:
      return "footer";
    case Op::Schema:
      return "schema";
    case Op::Channel:
      return "channel";
    case Op::Message:
      return "message";
    case Op::Chunk:
      return "chunk";
    case Op::MessageIndex:
      return "message index";
    case Op::ChunkIndex:
      return "chunk index";
    case Op::Attachment:
      return "attachment";
    case Op::AttachmentIndex:
      return "attachment index";
    case Op::Statistics:
      return "statistics";
    case Op::Metadata:
      return "metadata";
    case Op::MetadataIndex:
      return "metadata index";
    case Op::SummaryOffset:
      return "summary offset";
    case Op::DataEnd:
      return "data end";
  }
  static const char digits[] = "0123456789abcdef";
  return std::string("record 0x") + digits[op >> 4] + digits[op & 0xF];
}

void Crc32::update(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = state_;
  for (; size >= 8; size -= 8, p += 8) {
    const std::uint32_t lo = c ^ (std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 |
                                  std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24);
    c = kCrc[7][lo & 0xFFu] ^ kCrc[6][(lo >> 8) & 0xFFu] ^ kCrc[5][(lo >> 16) & 0xFFu] ^
        kCrc[4][lo >> 24] ^ kCrc[3][p[4]] ^ kCrc[2][p[5]] ^ kCrc[1][p[6]] ^ kCrc[0][p[7]];
  }
  for (; size > 0; --size, ++p) c = kCrc[0][(c ^ *p) & 0xFFu] ^ (c >> 8);
  state_ = c;
}

std::uint32_t crc32(std::string_view bytes) {
  Crc32 c;
  c.update(bytes);
  return c.value();
}

Out& Out::u8(std::uint8_t v) {
  b_.push_back(static_cast<char>(v));
  return *this;
}
Out& Out::u16(std::uint16_t v) {
  for (int i = 0; i < 2; ++i) b_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  return *this;
}
Out& Out::u32(std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  return *this;
}
Out& Out::u64(std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  return *this;
}
Out& Out::raw(std::string_view v) {
  b_.append(v);
  return *this;
}
Out& Out::str(std::string_view v) {
  return u32(static_cast<std::uint32_t>(v.size())).raw(v);
}
Out& Out::map(const std::map<std::string, std::string>& m) {
  std::uint64_t len = 0;
  for (const auto& [k, v] : m) len += 8 + k.size() + v.size();
  u32(static_cast<std::uint32_t>(len));
  for (const auto& [k, v] : m) str(k).str(v);
  return *this;
}
Out& Out::map(const std::map<std::uint16_t, std::uint64_t>& m) {
  u32(static_cast<std::uint32_t>(m.size() * 10));
  for (const auto& [k, v] : m) u16(k).u64(v);
  return *this;
}
Out& Out::prefix(Op op, std::uint64_t contentLength) {
  return u8(static_cast<std::uint8_t>(op)).u64(contentLength);
}

bool In::need(const char* field, std::uint64_t size) {
  if (!error_.empty()) return false;
  if (size <= left()) return true;
  error_ = std::string("field '") + field + "' needs " + std::to_string(size) + " bytes, " +
           std::to_string(left()) + " left in the record";
  return false;
}

namespace {
template <class T>
T littleEndian(const char* p) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    v |= static_cast<T>(static_cast<T>(static_cast<unsigned char>(p[i])) << (8 * i));
  return v;
}
}  // namespace

bool In::u8(const char* field, std::uint8_t& v) {
  if (!need(field, 1)) return false;
  v = static_cast<std::uint8_t>(b_[pos_]);
  pos_ += 1;
  return true;
}
bool In::u16(const char* field, std::uint16_t& v) {
  if (!need(field, 2)) return false;
  v = littleEndian<std::uint16_t>(b_.data() + pos_);
  pos_ += 2;
  return true;
}
bool In::u32(const char* field, std::uint32_t& v) {
  if (!need(field, 4)) return false;
  v = littleEndian<std::uint32_t>(b_.data() + pos_);
  pos_ += 4;
  return true;
}
bool In::u64(const char* field, std::uint64_t& v) {
  if (!need(field, 8)) return false;
  v = littleEndian<std::uint64_t>(b_.data() + pos_);
  pos_ += 8;
  return true;
}
bool In::raw(const char* field, std::size_t size, std::string_view& v) {
  if (!need(field, size)) return false;
  v = b_.substr(pos_, size);
  pos_ += size;
  return true;
}
bool In::str(const char* field, std::string& v) {
  std::uint32_t n = 0;
  std::string_view s;
  if (!u32(field, n) || !raw(field, n, s)) return false;
  v.assign(s);
  return true;
}
bool In::bytes64(const char* field, std::string_view& v) {
  std::uint64_t n = 0;
  if (!u64(field, n) || !need(field, n)) return false;
  return raw(field, static_cast<std::size_t>(n), v);
}
bool In::map(const char* field, std::map<std::string, std::string>& m) {
  std::uint32_t n = 0;
  std::string_view bytes;
  if (!u32(field, n) || !raw(field, n, bytes)) return false;
  In entries(bytes);
  while (entries.left() > 0) {
    std::string k, v;
    if (!entries.str(field, k) || !entries.str(field, v)) {
      error_ = entries.error();
      return false;
    }
    m[std::move(k)] = std::move(v);
  }
  return true;
}
bool In::map(const char* field, std::map<std::uint16_t, std::uint64_t>& m) {
  std::uint32_t n = 0;
  std::string_view bytes;
  if (!u32(field, n) || !raw(field, n, bytes)) return false;
  In entries(bytes);
  while (entries.left() > 0) {
    std::uint16_t k = 0;
    std::uint64_t v = 0;
    if (!entries.u16(field, k) || !entries.u64(field, v)) {
      error_ = entries.error();
      return false;
    }
    m[k] = v;
  }
  return true;
}

}  // namespace vgt::mcap::format
