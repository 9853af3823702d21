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


// locationOfJsonPath: the readers' error paths resolve to where the value starts.
SourceLocation locate(std::string_view text, std::string_view path) { return locationOfJsonPath(text, path, "f.json"); }

TEST(LocationOfJsonPath, MembersAndElementsResolveToTheirValue) {
  const std::string text =
      "{\n"
      "  \"format\": \"x\",\n"
      "  \"tables\": [\n"
      "    {\"q\": [[1, 2], [3, \"no\"]]},\n"
      "    {\"robot\": \"r\", \"q\": []}\n"
      "  ]\n"
      "}\n";
  EXPECT_EQ(locate(text, "format"), (SourceLocation{"f.json", 2, 13}));
  EXPECT_EQ(locate(text, "tables"), (SourceLocation{"f.json", 3, 13}));
  EXPECT_EQ(locate(text, "tables[0]"), (SourceLocation{"f.json", 4, 5}));
  EXPECT_EQ(locate(text, "tables[0].q[1]"), (SourceLocation{"f.json", 4, 20}));
  EXPECT_EQ(locate(text, "tables[0].q[1][1]"), (SourceLocation{"f.json", 4, 24}));
  EXPECT_EQ(locate(text, "tables[1].robot"), (SourceLocation{"f.json", 5, 15}));
  // Every located byte is where the value's text starts.
  for (const char* p : {"tables[0].q[1][1]", "tables[1].robot", "format"}) {
    SourceLocation at = locate(text, p);
    std::size_t offset = 0;
    for (int line = 1; line < at.line; ++line) offset = text.find('\n', offset) + 1;
    EXPECT_EQ(text[offset + static_cast<std::size_t>(at.col - 1)], '"') << p;
  }
}

TEST(LocationOfJsonPath, TheRootAndPathsThatLeaveTheDocumentStopAtTheDeepestValue) {
  const std::string text = "  {\"a\": {\"b\": [10, 20]},\n \"c\": 5}";
  EXPECT_EQ(locate(text, ""), (SourceLocation{"f.json", 1, 3}));
  EXPECT_EQ(locate(text, "(root)"), (SourceLocation{"f.json", 1, 3}));
  EXPECT_EQ(locate(text, "a.missing"), (SourceLocation{"f.json", 1, 9}));   // the object lacking it
  EXPECT_EQ(locate(text, "a.b[7]"), (SourceLocation{"f.json", 1, 15}));     // index past the end
  EXPECT_EQ(locate(text, "c.d"), (SourceLocation{"f.json", 2, 7}));         // not an object
  EXPECT_EQ(locate(text, "c[0]"), (SourceLocation{"f.json", 2, 7}));        // not an array
  EXPECT_EQ(locate(text, "a.b[x]"), (SourceLocation{"f.json", 1, 15}));     // not an index
}

TEST(LocationOfJsonPath, StringsWithBracketsAndRepeatedMembers) {
  // Brackets and quotes inside strings do not count; the last of two equal keys is nlohmann's value.
  const std::string text = "{\"k\": \"]}\\\"[{\", \"k\": [\"[\", {\"z\": 1}], \"w\": 2}";
  auto j = parseJsonDocument(text, "f.json");
  ASSERT_TRUE(j.ok());
  ASSERT_TRUE((*j)["k"].is_array());
  EXPECT_EQ(locate(text, "k"), (SourceLocation{"f.json", 1, 22}));
  EXPECT_EQ(locate(text, "k[1].z"), (SourceLocation{"f.json", 1, 34}));
  EXPECT_EQ(locate(text, "w"), (SourceLocation{"f.json", 1, 44}));
}

TEST(LocationOfJsonPath, GarbageAndDeepNestingAreSafe) {
  EXPECT_EQ(locate("", "a[3].b"), (SourceLocation{"f.json", 1, 1}));
  EXPECT_EQ(locate("{\"a\": [1, ", "a[5]"), (SourceLocation{"f.json", 1, 7}));
  EXPECT_EQ(locate("{\"a\"", "a"), (SourceLocation{"f.json", 1, 1}));
  std::string deep(200000, '[');
  EXPECT_EQ(locate("{\"a\": 1, \"b\": " + deep, "c"), (SourceLocation{"f.json", 1, 1}));
  EXPECT_EQ(locate(deep, "[0][0][0]"), (SourceLocation{"f.json", 1, 4}));
}

}  // namespace
}  // namespace mforge
