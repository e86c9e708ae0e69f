#pragma once
// The names of an enum's values, as one table in declaration order. Each table sits next to a
// static_assert that its size is the enum's count, so that a value added at the end cannot go
// without a name (what a switch's -Wswitch gives, without writing the switch out again for
// every enum).

#include <array>
#include <cstddef>
#include <string_view>

namespace vgt::detail {

// `names[value]`, or "?" for a value outside the table (a corrupted one).
template <class Enum, class Name, std::size_t N>
constexpr Name nameOf(Enum value, const std::array<Name, N>& names) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? names[i] : Name("?");
}

// The count of an enum whose values run 0, 1, ... up to `last`.
template <class Enum>
constexpr std::size_t countUpTo(Enum last) {
  return static_cast<std::size_t>(last) + 1;
}

}  // namespace vgt::detail
