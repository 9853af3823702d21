// `mforge run` with the CBR behavioural selector: MissionLab's sample_cbr_behavioral_select demo with its
// world and case library completes and enters every state of its FSAs; runs are reproducible; the case
// library is chosen by --cases (either format) or MissionLab's file name beside the mission; bad or
// missing libraries are exit 3 with file:line:col.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "mforge/casebase/case_library.hpp"

namespace {

using mforge::testing::readText;
using mforge::testing::runMforge;

const std::string kDemos = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/mars_demos";
const std::string kMission = kDemos + "/sample_cbr_behavioral_select.cdl";
const std::string kWorld = kDemos + "/sample_cbr_behavioral_select.ovl";
const std::string kCases = kDemos + "/cbr_behavioral_select.cases";

std::string tmp(const std::string& name) { return ::testing::TempDir() + "/run_cbr_" + name; }

void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

bool haveDemo() { return std::filesystem::exists(kMission) && std::filesystem::exists(kCases); }

nlohmann::json runJson(const std::string& extra, int& code) {
  auto r = runMforge("run " + kMission + " --world " + kWorld + " --json " + extra);
  code = r.code;
  return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
}

TEST(RunCbr, DemoCompletesAndVisitsEveryState) {
  if (!haveDemo()) GTEST_SKIP() << "no MissionLab demos under " << kDemos;
  for (int seed : {1, 2, 3}) {
    int code = 0;
    auto j = runJson("--cases " + kCases + " --seed " + std::to_string(seed) + " --max-steps 5000", code);
    ASSERT_EQ(code, 0) << "seed " << seed;
    EXPECT_TRUE(j["completed"].get<bool>()) << "seed " << seed;
    EXPECT_EQ(j["states_total"].get<int>(), 5);  // wheels: Start, State1, State2; camera: Start, State1
    EXPECT_EQ(j["states_visited"].get<int>(), j["states_total"].get<int>()) << "seed " << seed;
    EXPECT_LT(j["steps"].get<int>(), 5000);
    EXPECT_GT(j["distance"].get<double>(), 56.0 - 1.0);  // at least the way from (15, 30) to within 1 m of (71, 30)
    EXPECT_EQ(j["robots"][0]["safe_stops"].get<int>(), 0);
  }
}

TEST(RunCbr, SameSeedSameLogAndOtherSeedsDiffer) {
  if (!haveDemo()) GTEST_SKIP() << "no MissionLab demos under " << kDemos;
  std::string a = tmp("a.jsonl"), b = tmp("b.jsonl"), c = tmp("c.jsonl");
  std::string base = "run " + kMission + " --world " + kWorld + " --cases " + kCases + " --log ";
  ASSERT_EQ(runMforge(base + a + " --seed 4").code, 0);
  ASSERT_EQ(runMforge(base + b + " --seed 4").code, 0);
  ASSERT_EQ(runMforge(base + c + " --seed 5").code, 0);
  EXPECT_EQ(readText(a), readText(b));
  EXPECT_NE(readText(a), readText(c));
}

// The run log carries the CBR selector's case and the outputs it posted (docs/formats/runlog.md):
// always a case of the library, with outputs within MissionLab's bounds and its safety rule.
TEST(RunCbr, LogHasTheAppliedCaseAndItsOutputs) {
  if (!haveDemo()) GTEST_SKIP() << "no MissionLab demos under " << kDemos;
  auto lib = mforge::casebase::readCaseLibraryFile(kCases);
  ASSERT_TRUE(lib) << lib.error().str();
  std::set<int> ids;
  for (const auto& c : lib->cases) ids.insert(c.id);
  std::string log = tmp("params.jsonl");
  ASSERT_EQ(runMforge("run " + kMission + " --world " + kWorld + " --cases " + kCases + " --seed 3 --log " + log).code, 0);
  std::istringstream lines(readText(log));
  std::string line;
  int with_case = 0, steps = 0;
  std::set<int> used;
  while (std::getline(lines, line)) {
    auto rec = nlohmann::json::parse(line);
    if (rec["type"] != "step") continue;
    ++steps;
    if (!rec.contains("cbr")) continue;
    ++with_case;
    const int id = rec["cbr"]["case"];
    EXPECT_EQ(ids.count(id), 1u) << id;
    used.insert(id);
    const auto& out = rec["cbr"]["outputs"];
    ASSERT_EQ(out.size(), 8u);
    EXPECT_TRUE(out[0] >= 0.1 && out[0] <= 1.5) << out;   // MoveToGoal_Gain
    EXPECT_TRUE(out[2] >= 5.0 && out[2] <= 50.0) << out;  // Noise_Persistence
    EXPECT_GE(out[3].get<double>(), out[0].get<double>() + out[1].get<double>() - 1e-9) << out;  // the safety rule
  }
  EXPECT_GT(with_case, steps / 2);
  EXPECT_GE(used.size(), 1u);
}

TEST(RunCbr, LibraryFromJsonOrBesideTheMission) {
  if (!haveDemo()) GTEST_SKIP() << "no MissionLab demos under " << kDemos;
  // MissionLab's controller opens cbr_behavioral_select.cases itself: the same run without --cases.
  std::string with = tmp("with.jsonl"), without = tmp("without.jsonl");
  ASSERT_EQ(runMforge("run " + kMission + " --world " + kWorld + " --cases " + kCases + " --seed 2 --log " + with).code, 0);
  ASSERT_EQ(runMforge("run " + kMission + " --world " + kWorld + " --seed 2 --log " + without).code, 0);
  EXPECT_EQ(readText(with), readText(without));
  // The same library converted to mforge JSON gives the same run.
  auto lib = mforge::casebase::readCaseLibraryFile(kCases);
  ASSERT_TRUE(lib) << lib.error().str();
  std::string json = tmp("lib.json"), from_json = tmp("from_json.jsonl");
  spit(json, mforge::casebase::writeCasesJson(*lib));
  ASSERT_EQ(runMforge("run " + kMission + " --world " + kWorld + " --cases " + json + " --seed 2 --log " + from_json).code, 0);
  EXPECT_EQ(readText(from_json), readText(with));  // the log header names the mission and world, not the library
  std::string mission = tmp("mission.cdl");
  spit(mission, readText(kMission));  // a copy with no library beside it
  auto missing = runMforge("run " + mission + " --world " + kWorld, true);
  EXPECT_EQ(missing.code, 3);
  EXPECT_NE(missing.out.find("CBRGetCase"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("case library"), std::string::npos) << missing.out;
}

TEST(RunCbr, BadLibrariesAreExitThreeWithPosition) {
  if (!haveDemo()) GTEST_SKIP() << "no MissionLab demos under " << kDemos;
  std::string text = readText(kCases);
  // Line 8 is the first case's goal distance value.
  std::size_t line8 = 0;
  for (int n = 1; n < 8; ++n) line8 = text.find('\n', line8) + 1;
  std::string bad = text;
  bad.replace(line8, text.find('\n', line8) - line8, "55.9x - Value");
  std::string path = tmp("bad.cases");
  spit(path, bad);
  auto r = runMforge("run " + kMission + " --world " + kWorld + " --cases " + path, true);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find(path + ":8:1: error: '55.9x' is not a finite number"), std::string::npos) << r.out;
  std::string json = tmp("bad.json");
  spit(json, "{\"format\": \"mforge-cases\", \"version\": 1, \"cases\": [}");
  auto j = runMforge("run " + kMission + " --world " + kWorld + " --cases " + json, true);
  EXPECT_EQ(j.code, 3);
  EXPECT_NE(j.out.find(json + ":1:"), std::string::npos) << j.out;
  auto none = runMforge("run " + kMission + " --world " + kWorld + " --cases " + tmp("does_not_exist.cases"), true);
  EXPECT_EQ(none.code, 3);
}

}  // namespace
