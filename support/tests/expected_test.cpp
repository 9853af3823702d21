#include <gtest/gtest.h>

#include "mforge/support/error.hpp"

namespace mforge {
namespace {

Expected<int> parsePositive(int v) {
  if (v <= 0) return badInput({"x.txt", 3, 7}, "not positive");
  return v;
}

TEST(Expected, CarriesValueOrError) {
  auto good = parsePositive(4);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 4);
  auto bad = parsePositive(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().str(), "x.txt:3:7: error: not positive");
}

TEST(SourceLocation, OmitsUnknownParts) {
  EXPECT_EQ((SourceLocation{"f", 0, 0}.str()), "f");
  EXPECT_EQ((SourceLocation{"f", 2, 0}.str()), "f:2");
  EXPECT_EQ((Error{ErrorCode::kIo, "gone", {}}.str()), "error: gone");
}

}  // namespace
}  // namespace mforge
