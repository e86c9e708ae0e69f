// Result, the error contract of every operation that does I/O or may be refused.
#include "vgt/result.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <variant>

namespace {

vgt::Result<int> parsePositive(int x) {
  if (x <= 0) return vgt::fail("x: " + std::to_string(x) + " is not positive");
  return x;
}

vgt::Result<> check(bool ok) {
  if (!ok) return vgt::fail("refused");
  return {};
}

TEST(Result, CarriesTheValueOrTheMessage) {
  const auto good = parsePositive(7);
  ASSERT_TRUE(good.ok());
  EXPECT_TRUE(static_cast<bool>(good));
  EXPECT_EQ(*good, 7);
  EXPECT_TRUE(good.error().empty());

  const auto bad = parsePositive(-2);
  EXPECT_FALSE(bad.ok());
  EXPECT_FALSE(static_cast<bool>(bad));
  EXPECT_EQ(bad.error(), "x: -2 is not positive");
  EXPECT_THROW((void)bad.value(), std::bad_variant_access);
}

TEST(Result, VoidResultsSayOnlyWhetherAndWhy) {
  EXPECT_TRUE(check(true).ok());
  EXPECT_TRUE(check(true).error().empty());
  EXPECT_FALSE(check(false).ok());
  EXPECT_EQ(check(false).error(), "refused");
}

TEST(Result, MovesOutMoveOnlyValues) {
  auto make = []() -> vgt::Result<std::unique_ptr<int>> { return std::make_unique<int>(5); };
  std::unique_ptr<int> p = make().value();
  ASSERT_TRUE(p);
  EXPECT_EQ(*p, 5);
}

}  // namespace
