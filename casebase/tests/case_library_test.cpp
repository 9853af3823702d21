// Case libraries: the .cases reader and writer (round trip, the shipped file, malformed input with exact
// positions), the JSON format, and the runtime conversion.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <filesystem>
#include <string>

#include "mforge/casebase/case_library.hpp"
#include "mforge/support/files.hpp"
#include "mforge/support/json.hpp"
#include "mutation.hpp"

namespace mforge::casebase {
namespace {

namespace rt = mforge::runtime;

const std::string kShippedCases =
    std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/mars_demos/cbr_behavioral_select.cases";

// A two-case library with non-default values everywhere.
CaseLibrary sample() {
  CaseLibrary lib;
  lib.modifiable = false;
  for (int id : {3, 8}) {
    Case c = defaultCase(id, 4);
    c.name = fmt::format("C{}", id);
    c.goal_distance.value = 12.5 + id;
    for (std::size_t j = 0; j < c.regions.size(); ++j) {
      c.regions[j].density.value = 0.125 * static_cast<double>(j + 1);
      c.regions[j].distance.value = 1.5 + static_cast<double>(j);
    }
    c.short_term.value = 0.75;
    c.long_term.value = 0.25;
    c.case_time.value = 2.0;
    c.outputs[rt::kCbrNoiseGain].value = 0.5;
    c.outputs[rt::kCbrNoiseGain].has_adaptation = true;
    c.outputs[rt::kCbrNoiseGain].adaptation = -0.125;
    c.outputs[rt::kCbrNoisePersistence].value = 17;
    c.success = -0.25;
    c.heur_thresh = 0.375;
    c.improvement = 2.0;
    lib.cases.push_back(c);
  }
  return lib;
}

// The writer's text with its (1-based) line `line` replaced.
std::string withLine(const std::string& text, int line, const std::string& replacement) {
  std::string out;
  int n = 1;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    out += n == line ? replacement : text.substr(pos, end - pos);
    if (end < text.size()) out += '\n';
    pos = end + 1;
    ++n;
  }
  return out;
}

TEST(CasesText, WriteReadRoundTripIsEqual) {
  CaseLibrary lib = sample();
  auto text = writeCasesText(lib);
  ASSERT_TRUE(text) << text.error().str();
  auto back = readCasesText(*text, "mem.cases");
  ASSERT_TRUE(back) << back.error().str();
  // Adaptation is always present in the text format.
  for (Case& c : lib.cases)
    for (Output& o : c.outputs) o.has_adaptation = true;
  EXPECT_EQ(*back, lib);
  // read -> write -> read: identical text and library.
  auto again = writeCasesText(*back);
  ASSERT_TRUE(again);
  EXPECT_EQ(*again, *text);
}

TEST(CasesText, ShippedLibraryLoadsAndRoundTrips) {
  if (!std::filesystem::exists(kShippedCases)) GTEST_SKIP() << "no " << kShippedCases;
  auto lib = readCaseLibraryFile(kShippedCases);
  ASSERT_TRUE(lib) << lib.error().str();
  ASSERT_EQ(lib->cases.size(), 7u);  // the file's first line
  EXPECT_TRUE(lib->modifiable);
  EXPECT_EQ(lib->numRegions(), 4);
  const Case& first = lib->cases.front();
  EXPECT_EQ(first.id, 1);
  EXPECT_EQ(first.name, "DEFAULT*1");
  EXPECT_DOUBLE_EQ(first.goal_distance.value, 55.900089);
  EXPECT_DOUBLE_EQ(first.regions[0].density.value, 0.098933);
  EXPECT_DOUBLE_EQ(first.long_term.value, 0.251187);
  EXPECT_DOUBLE_EQ(first.outputs[rt::kCbrObstacleGain].value, 3.0);  // above the 2.0 bound, as shipped
  EXPECT_EQ(first.outputs[rt::kCbrNoisePersistence].value, 50.0);
  EXPECT_FALSE(first.outputs[rt::kCbrObstacleGain].adapt);
  EXPECT_DOUBLE_EQ(first.heur_thresh, 0.469662);
  for (std::size_t i = 0; i < lib->cases.size(); ++i) EXPECT_EQ(lib->cases[i].id, static_cast<int>(i) + 1);
  // read -> write -> read is equal, and the written text is the shipped text (modulo its line endings).
  auto text = writeCasesText(*lib);
  ASSERT_TRUE(text);
  auto back = readCasesText(*text, "again.cases");
  ASSERT_TRUE(back) << back.error().str();
  EXPECT_EQ(*back, *lib);
  auto shipped = readFile(kShippedCases);
  ASSERT_TRUE(shipped);
  EXPECT_EQ(*text, *shipped);
}

struct Malformed {
  int line;               // the line of the writer's output to replace (1-based)
  std::string replacement;
  int want_line, want_col;
  std::string want_text;  // part of the message
};

TEST(CasesText, MalformedInputNamesLineAndColumn) {
  auto text = writeCasesText(sample());
  ASSERT_TRUE(text);
  // Line numbers in the writer's layout: 1 count, 2 modifiable, 3 CaseType, 4 Case ID, 5 CaseName,
  // 6 feature size, 7-12 Goal_Distance (7 name, 8 value), 13-18 Region_Density, ..., 79 output size,
  // 80 first StringID, 81 its value type, 82 value, 83 adapt, 84 "Adaptation:", 85 value.
  const Malformed cases[] = {
      {1, "x", 1, 1, "not a whole number"},
      {2, "1 - modifiable libary", 2, 3, "expected '- modifiable library'"},
      {4, "  abc - Case ID", 4, 3, "'abc' is not a whole number"},
      {6, "13 - Features Vector Size", 6, 1, "4 + 2N"},
      {7, "Goal_Distanse - Name", 7, 1, "expected feature 'Goal_Distance'"},
      {8, "1.2.3 - Value", 8, 1, "'1.2.3' is not a finite number"},
      {8, "nan - Value", 8, 1, "not a finite number"},
      {12, "7 - Feature ID", 12, 1, "must have ID 0"},
      {79, "9 - Output Vector Size", 79, 1, "has 8 outputs"},
      {80, "Bogus_Gain - StringID", 80, 1, "unknown case output 'Bogus_Gain'"},
      {81, "2 - Value Type", 81, 1, "value type 0"},
      {84, "Adaption:", 84, 1, "expected 'Adaptation:'"},
      {85, "0.5", 85, 4, "expected '- Value' after '0.5'"},
  };
  for (const Malformed& m : cases) {
    auto r = readCasesText(withLine(*text, m.line, m.replacement), "bad.cases");
    ASSERT_FALSE(r) << "line " << m.line << " '" << m.replacement << "' was accepted";
    EXPECT_EQ(r.error().where.file, "bad.cases");
    EXPECT_EQ(r.error().where.line, m.want_line) << r.error().str();
    EXPECT_EQ(r.error().where.col, m.want_col) << r.error().str();
    EXPECT_NE(r.error().message.find(m.want_text), std::string::npos) << r.error().str();
  }
}

TEST(CasesText, CountMismatchAndDuplicateIdsAreErrors) {
  auto text = writeCasesText(sample());
  ASSERT_TRUE(text);
  // Claims 3 cases, holds 2: the error is at the end of the file.
  auto short_file = readCasesText(withLine(*text, 1, "3"), "short.cases");
  ASSERT_FALSE(short_file);
  EXPECT_NE(short_file.error().message.find("unexpected end of file"), std::string::npos);
  // Claims 1 case, holds 2: the error is at the second case's first line.
  auto long_file = readCasesText(withLine(*text, 1, "1"), "long.cases");
  ASSERT_FALSE(long_file);
  EXPECT_EQ(long_file.error().where.line, 132);
  EXPECT_NE(long_file.error().message.find("after the last case"), std::string::npos);
  // The second case (line 133 = its Case ID) reuses ID 3.
  auto dup = readCasesText(withLine(*text, 133, "3 - Case ID"), "dup.cases");
  ASSERT_FALSE(dup);
  EXPECT_EQ(dup.error().where.line, 133);
  EXPECT_EQ(dup.error().where.col, 1);
  EXPECT_NE(dup.error().message.find("used twice"), std::string::npos);
}

// Byte flips, deletions and truncations of a library in both formats: the readers return a library
// or an error with a position, never crash (run under ASan/UBSan with -DMFORGE_SANITIZE=ON).
TEST(CaseLibrary, MutatedInputNeverCrashes) {
  auto text = writeCasesText(sample());
  ASSERT_TRUE(text);
  const std::string sources[] = {*text, writeCasesJson(sample())};
  const char alphabet[] = "0123456789.-+e \n\t{}[]\",:*xAdaptation";
  mforge::testing::Mutator mutate(2024);
  int errors = 0, accepted = 0;
  for (int src = 0; src < 2; ++src) {
    for (int iter = 0; iter < 400; ++iter) {
      const std::string m = mutate(sources[src], 3, alphabet);
      auto r = src == 0 ? readCasesText(m, "m.cases") : readCasesJson(m, "m.json");
      if (r) {
        ++accepted;
        EXPECT_TRUE(validate(*r));
      } else {
        ++errors;
        EXPECT_GE(r.error().where.line, 1) << r.error().str();
        EXPECT_GE(r.error().where.col, 1) << r.error().str();
      }
    }
  }
  EXPECT_GT(errors, 400);
  EXPECT_GT(accepted, 0);  // some mutations only change a value
}

TEST(CasesJson, RoundTripIsEqualAndDeterministic) {
  CaseLibrary lib = sample();
  lib.cases[1].regions[2].density.prob = 0.5;  // a non-default degree survives
  std::string text = writeCasesJson(lib);
  auto back = readCasesJson(text, "lib.json");
  ASSERT_TRUE(back) << back.error().str();
  EXPECT_EQ(*back, lib);
  EXPECT_EQ(writeCasesJson(*back), text);
}

TEST(CasesJson, ShippedLibraryConvertsBothWays) {
  if (!std::filesystem::exists(kShippedCases)) GTEST_SKIP() << "no " << kShippedCases;
  auto lib = readCaseLibraryFile(kShippedCases);
  ASSERT_TRUE(lib);
  auto json = readCasesJson(writeCasesJson(*lib), "x.json");
  ASSERT_TRUE(json) << json.error().str();
  EXPECT_EQ(*json, *lib);
}

TEST(CasesJson, ErrorsNameThePlace) {
  auto syntax = readCasesJson("{\n  \"format\": \"mforge-cases\",\n  \"version\": 1,,\n}", "s.json");
  ASSERT_FALSE(syntax);
  EXPECT_EQ(syntax.error().where.line, 3);
  EXPECT_NE(syntax.error().message.find("invalid JSON"), std::string::npos);
  auto format = readCasesJson(R"({"format": "other", "version": 1, "cases": []})", "f.json");
  ASSERT_FALSE(format);
  EXPECT_NE(format.error().message.find("mforge-cases"), std::string::npos);
  auto version = readCasesJson(R"({"format": "mforge-cases", "version": 2, "cases": []})", "v.json");
  ASSERT_FALSE(version);
  EXPECT_NE(version.error().message.find("version 2"), std::string::npos);
  std::string text = writeCasesJson(sample());
  auto pos = text.find("\"Noise_Gain\"");
  ASSERT_NE(pos, std::string::npos);
  std::string bad = text;
  bad.replace(pos, 12, "\"Noise_Gian\"");
  auto unknown = readCasesJson(bad, "u.json");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("cases[0].outputs.Noise_Gian"), std::string::npos) << unknown.error().str();
  // Content errors point at the value they are about: here the misspelt output's value.
  EXPECT_EQ(unknown.error().where, locationOfOffset(bad, bad.find_first_not_of(" :", pos + 12), "u.json"));
  // A consistency error found after reading (a repeated ID) points at the case that repeats it.
  CaseLibrary twice = sample();
  ASSERT_GE(twice.cases.size(), 2u);
  twice.cases[1].id = twice.cases[0].id;
  const std::string twice_text = writeCasesJson(twice);
  auto repeated = readCasesJson(twice_text, "t.json");
  ASSERT_FALSE(repeated);
  EXPECT_NE(repeated.error().message.find("used twice"), std::string::npos) << repeated.error().str();
  const SourceLocation at = repeated.error().where;
  EXPECT_EQ(at, locationOfJsonPath(twice_text, "cases[1]", "t.json"));
  EXPECT_GT(at.line, locationOfJsonPath(twice_text, "cases[0]", "t.json").line);
  std::size_t offset = 0;
  for (int line = 1; line < at.line; ++line) offset = twice_text.find('\n', offset) + 1;
  EXPECT_EQ(twice_text[offset + static_cast<std::size_t>(at.col - 1)], '{');
}

TEST(CaseLibrary, RuntimeConversionKeepsWhatTheRobotUses) {
  CaseLibrary lib = sample();
  lib.cases[1].uses = 7;
  lib.cases[1].activation = 1.5;
  std::vector<rt::CbrCase> rc = toRuntimeCases(lib);
  ASSERT_EQ(rc.size(), 2u);
  EXPECT_EQ(rc[1].uses, 7);
  EXPECT_EQ(rc[1].activation, 1.5);
  EXPECT_EQ(rc[1].id, 8);
  EXPECT_EQ(rc[1].features.spatial.num_regions, 4);
  EXPECT_DOUBLE_EQ(rc[1].features.spatial.density[3], 0.5);
  EXPECT_DOUBLE_EQ(rc[1].features.spatial.distance[2], 3.5);
  EXPECT_DOUBLE_EQ(rc[0].out[rt::kCbrNoisePersistence], 17.0);
  EXPECT_TRUE(rc[0].has_adaptation);
  EXPECT_DOUBLE_EQ(rc[0].adaptation[rt::kCbrNoiseGain], -0.125);
  CaseLibrary back = fromRuntimeCases(rc, false);
  ASSERT_EQ(back.cases.size(), 2u);
  EXPECT_EQ(back.cases[1].regions, lib.cases[1].regions);
  EXPECT_EQ(back.cases[0].outputs[rt::kCbrNoiseGain].value, 0.5);
  EXPECT_EQ(back.cases[1].uses, 7);  // the training statistics survive a robot's run
  EXPECT_EQ(back.cases[1].activation, 1.5);
  EXPECT_EQ(back.cases[0].uses, lib.cases[0].uses);
}

TEST(CaseLibrary, ValidateRejectsInconsistentLibraries) {
  CaseLibrary lib = sample();
  lib.cases[1].regions.pop_back();
  EXPECT_FALSE(validate(lib));
  lib = sample();
  lib.cases[1].id = lib.cases[0].id;
  EXPECT_FALSE(validate(lib));
  lib = sample();
  lib.cases[0].name = "two words";
  EXPECT_FALSE(validate(lib));
  lib = sample();
  lib.cases[0].outputs[rt::kCbrNoisePersistence].value = 2.5;
  EXPECT_FALSE(validate(lib));
  EXPECT_TRUE(validate(sample()));
}

}  // namespace
}  // namespace mforge::casebase
