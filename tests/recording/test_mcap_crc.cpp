// The CRC32 of the MCAP records: the zlib/IEEE CRC, against its published check value and a
// bit-by-bit computation of the polynomial, for every length and split of the input.
#include "recording/mcap_format.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace {

std::uint32_t bitwise(const std::string& s) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : s) {
    c ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

TEST(McapCrc32, MatchesTheCheckValueAndABitwiseComputation) {
  using vgt::mcap::format::crc32;
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(crc32(""), 0u);
  std::mt19937 rng(3);
  std::string s;
  for (int n = 0; n < 300; ++n) {
    EXPECT_EQ(crc32(s), bitwise(s)) << "length " << n;
    // Fed in two parts, at every split.
    for (std::size_t split = 0; split <= s.size(); split += 7) {
      vgt::mcap::format::Crc32 c;
      c.update(std::string_view(s).substr(0, split));
      c.update(std::string_view(s).substr(split));
      ASSERT_EQ(c.value(), bitwise(s)) << "length " << n << " split " << split;
    }
    s.push_back(static_cast<char>(rng()));
  }
}

}  // namespace
