// parseJsonDocument: syntax errors and out-of-range numbers are kBadInput at file:line:col.
#include <gtest/gtest.h>

#include "mforge/support/json.hpp"

namespace mforge {
namespace {

TEST(ParseJsonDocument, ValidTextParses) {
  auto j = parseJsonDocument("{\"a\": [1, 2.5]}", "ok.json");
  ASSERT_TRUE(j.ok());
  EXPECT_EQ((*j)["a"][1].get<double>(), 2.5);
}

TEST(ParseJsonDocument, SyntaxErrorsNameLineAndColumn) {
  auto j = parseJsonDocument("{\n  \"a\": [1,\n  }\n", "bad.json");
  ASSERT_FALSE(j.ok());
  EXPECT_EQ(j.error().code, ErrorCode::kBadInput);
  EXPECT_EQ(j.error().where.file, "bad.json");
  EXPECT_EQ(j.error().where.line, 3);
  EXPECT_EQ(j.error().where.col, 3);
  EXPECT_EQ(j.error().message.find("[json.exception"), std::string::npos) << j.error().message;
}

TEST(ParseJsonDocument, NumberOverflowIsBadInputAtTheNumber) {
  // nlohmann throws out_of_range (not parse_error) for this: it must not escape.
  auto j = parseJsonDocument("{\"a\": 1,\n \"b\": 1e99999}", "big.json");
  ASSERT_FALSE(j.ok());
  EXPECT_EQ(j.error().code, ErrorCode::kBadInput);
  EXPECT_EQ(j.error().where.line, 2);
  EXPECT_EQ(j.error().where.col, 7);
  EXPECT_NE(j.error().message.find("1e99999"), std::string::npos) << j.error().message;
}

TEST(ParseJsonDocument, OffsetsPastTheEndClampToTheEnd) {
  SourceLocation at = locationOfOffset("ab\nc", 99, "f");
  EXPECT_EQ(at.line, 2);
  EXPECT_EQ(at.col, 2);
}

}  // namespace
}  // namespace mforge
