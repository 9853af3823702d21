// The mforge-qtable reader and writer: write -> read is exact, and malformed files name the place.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "mforge/rltrain/qtable_file.hpp"
#include "mforge/support/json.hpp"

namespace mforge::rltrain {
namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("mforge_qtable_file_" + name)).string();
}

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

sim::QTable sampleTable() {
  sim::QTable t;
  t.robot = "r1";
  t.learner = 0;
  t.states = 4;
  t.actions = 2;
  t.triggers = {"Detect"};
  t.assemblages = {"Wander", "MoveToward"};
  t.alpha = 0.09;
  t.epsilon = 0.1 / 3.0;  // not a short decimal: the round trip must still be exact
  t.gamma = 0.8;
  t.runs = 3;
  t.q = {1.0 / 3.0, 2.5, -7.25e-9, 1e300, 0.1, 0.2, 0.30000000000000004, 42};
  return t;
}

TEST(QTableFile, WriteThenReadIsExact) {
  std::string path = tempPath("roundtrip.json");
  std::string text = qTableFileJson({sampleTable()}, "m.cdl");
  writeText(path, text);
  auto back = readQTableFile(path);
  ASSERT_TRUE(back.ok()) << back.error().str();
  ASSERT_EQ(back->size(), 1u);
  const sim::QTable& t = (*back)[0];
  EXPECT_EQ(t.robot, "r1");
  EXPECT_EQ(t.states, 4);
  EXPECT_EQ(t.actions, 2);
  EXPECT_EQ(t.epsilon, sampleTable().epsilon);
  EXPECT_EQ(t.runs, 3);
  EXPECT_EQ(t.q, sampleTable().q);
  EXPECT_EQ(qTableFileJson(*back, "m.cdl"), text);  // same tables, same bytes
  std::remove(path.c_str());
}

TEST(QTableFile, MissingFileIsAnEmptySet) {
  auto none = readQTableFile(tempPath("does_not_exist.json"));
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

TEST(QTableFile, MalformedFilesNameThePlace) {
  std::string path = tempPath("bad.json");
  writeText(path, "{\n \"format\": \"mforge-qtable\",\n \"version\": 1,\n \"tables\": [ }\n");
  auto syntax = readQTableFile(path);
  ASSERT_FALSE(syntax.ok());
  EXPECT_EQ(syntax.error().where.line, 4);

  std::string text = qTableFileJson({sampleTable()}, "m.cdl");
  text.replace(text.find("\"states\": 4"), 11, "\"states\": 5");  // rows no longer match
  writeText(path, text);
  auto shape = readQTableFile(path);
  ASSERT_FALSE(shape.ok());
  EXPECT_NE(shape.error().message.find("tables[0].q"), std::string::npos) << shape.error().message;
  // The error points at the "q" value (its opening bracket), not at 1:1.
  EXPECT_EQ(shape.error().where, locationOfOffset(text, text.find('[', text.find("\"q\"")), path));

  std::string nan_text = qTableFileJson({sampleTable()}, "m.cdl");
  const std::size_t q = nan_text.find('[', nan_text.find("\"q\""));
  const std::size_t first = nan_text.find_first_of("-0123456789", q);
  nan_text.replace(first, nan_text.find_first_of(",]", first) - first, "\"x\"");  // Q(0, 0) is not a number
  writeText(path, nan_text);
  auto value = readQTableFile(path);
  ASSERT_FALSE(value.ok());
  EXPECT_NE(value.error().message.find("tables[0].q[0][0]"), std::string::npos) << value.error().message;
  EXPECT_EQ(value.error().where, locationOfOffset(nan_text, first, path));

  writeText(path, "{\"format\": \"mforge-qtable\", \"version\": 1, \"tables\": [{\"robot\": \"r\", \"learner\": 0, "
                  "\"states\": 1048576, \"actions\": 2, \"q\": []}]}");
  auto huge = readQTableFile(path);
  ASSERT_FALSE(huge.ok());  // refused before allocating 2^21 entries
  std::remove(path.c_str());
}

// Fuzzing found a "format" that is not a string escaping as an nlohmann type_error (exit 4).
TEST(QTableFile, WrongTypedFormatIsBadInput) {
  std::string path = tempPath("format.json");
  for (const char* text : {"{\"format\": 5}", "{\"format\": [\"mforge-qtable\"], \"version\": 1, \"tables\": []}",
                           "{\"format\": null}"}) {
    writeText(path, text);
    Expected<std::vector<sim::QTable>> r = std::vector<sim::QTable>{};
    EXPECT_NO_THROW(r = readQTableFile(path)) << text;
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_EQ(r.error().code, ErrorCode::kBadInput);
    EXPECT_EQ(r.error().where.str(), path + ":1:1");
    EXPECT_NE(r.error().message.find("not an mforge Q-table"), std::string::npos) << r.error().message;
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace mforge::rltrain
