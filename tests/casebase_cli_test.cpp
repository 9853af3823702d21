// `mforge casebase train | show | import | export | eval` end to end: a GoTo run on a small generated field logged with
// its obstacles, a library trained from the log (deterministically), shown as a table and SVG, and
// evaluated with GoTo_CBR on a field and on generated fields; bad logs and options are exit 3 / 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace {

using mforge::testing::readText;
using mforge::testing::runMforge;

std::string tmp(const std::string& name) { return ::testing::TempDir() + "/casebase_cli_" + name; }
const std::string kGoto = std::string(MFORGE_SOURCE_DIR) + "/bench/missions/goto.cdl";

// A 100 x 100 m field with goto.cdl's start (5, 50) and goal (95, 50) kept clear, and a GoTo run
// across it logged with its obstacles (10 m sensor range); in files named after the first test that
// asks, since ctest runs the tests as parallel processes that must not rewrite each other's files.
struct Logged {
  std::string prefix = std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_";
  std::string field = tmp(prefix + "field.ovl");
  std::string log = tmp(prefix + "run.jsonl");
  bool ok = false;
  Logged() {
    ok = runMforge("sim field --density 0.1 --size 100x100 --seed 7 --start 5,50 --goal 95,50 -o " + field).code == 0 &&
         runMforge("run " + kGoto + " --world " + field + " --max-steps 1500 --sensor-range 10 --log " + log +
                   " --log-obstacles").code == 0;
  }
};

const Logged& logged() {
  static Logged l;
  return l;
}

TEST(CasebaseCli, TrainShowEval) {
  const Logged& l = logged();
  ASSERT_TRUE(l.ok);
  std::string cases = tmp("cases.json"), again = tmp("again.json"), svg = tmp("cases.svg");
  auto t = runMforge("casebase train " + l.log + " -o " + cases + " --json");
  ASSERT_EQ(t.code, 0) << t.out;
  auto tj = nlohmann::json::parse(t.out);
  EXPECT_GT(tj["records"].get<long>(), 100);
  EXPECT_GE(tj["cases"].get<int>(), 1);
  EXPECT_LE(tj["cases"].get<int>(), 10);
  ASSERT_EQ(runMforge("casebase train " + l.log + " -o " + again).code, 0);
  EXPECT_EQ(readText(cases), readText(again));  // deterministic

  auto s = runMforge("casebase show " + cases + " --svg " + svg);
  ASSERT_EQ(s.code, 0);
  EXPECT_NE(s.out.find("success"), std::string::npos);
  std::string picture = readText(svg);
  EXPECT_EQ(picture.rfind("<svg", 0), 0u);
  auto sj = nlohmann::json::parse(runMforge("casebase show " + cases + " --json").out);
  ASSERT_EQ(sj["cases"].size(), tj["cases"].get<std::size_t>());
  EXPECT_EQ(sj["cases"][0]["traversability"].size(), 4u);
  // One glyph (group) per case.
  std::size_t groups = 0;
  for (std::size_t p = picture.find("<g>"); p != std::string::npos; p = picture.find("<g>", p + 1)) ++groups;
  EXPECT_EQ(groups, sj["cases"].size());

  auto e = runMforge("casebase eval " + cases + " --world " + l.field + " --runs 2 --max-steps 3000 --json");
  ASSERT_EQ(e.code, 0) << e.out;
  auto ej = nlohmann::json::parse(e.out);
  EXPECT_EQ(ej["runs"].get<int>(), 2);
  EXPECT_EQ(ej["per_run"].size(), 2u);
  int solved = 0;
  for (const auto& r : ej["per_run"]) {
    solved += r["completed"].get<bool>();
    EXPECT_GT(r["distance"].get<double>(), 0.0);
  }
  EXPECT_EQ(ej["solved"].get<int>(), solved);
  auto g = runMforge("casebase eval " + cases + " --density 0.05 --size 60x60 --runs 2 --seed 3 --json");
  ASSERT_EQ(g.code, 0) << g.out;
  EXPECT_EQ(nlohmann::json::parse(g.out)["per_run"].size(), 2u);
  EXPECT_EQ(g.out, runMforge("casebase eval " + cases + " --density 0.05 --size 60x60 --runs 2 --seed 3 --json").out);
  // The same report on one thread and on three.
  EXPECT_EQ(runMforge("casebase eval " + cases + " --density 0.05 --size 60x60 --runs 3 --seed 3 --json -j 1").out,
            runMforge("casebase eval " + cases + " --density 0.05 --size 60x60 --runs 3 --seed 3 --json -j 3").out);
}

TEST(CasebaseCli, ContinuesFromALibraryAndWritesMissionLabText) {
  const Logged& l = logged();
  ASSERT_TRUE(l.ok);
  std::string first = tmp("first.json"), text = tmp("lib.cases"), cont = tmp("cont.json");
  ASSERT_EQ(runMforge("casebase train " + l.log + " -o " + first).code, 0);
  ASSERT_EQ(runMforge("casebase train " + l.log + " -o " + text).code, 0);
  EXPECT_NE(readText(text).find("- Features Vector Size"), std::string::npos);
  auto c = runMforge("casebase train " + l.log + " --from " + first + " -o " + cont + " --json");
  ASSERT_EQ(c.code, 0);
  auto a = nlohmann::json::parse(readText(first)), b = nlohmann::json::parse(readText(cont));
  // The second pass meets the same situations again: the first library's cases are used more.
  EXPECT_GT(b["cases"][0]["uses"].get<long>(), a["cases"][0]["uses"].get<long>());
}

// `casebase import | export` against MissionLab's own file: the shipped library imported to our JSON
// and exported again is the shipped file, byte for byte; a trained library's statistics, which the
// text cannot hold, are named as dropped; the wrong extension is a usage error, a broken file exit 3.
TEST(CasebaseCli, ImportExportReproduceTheShippedLibrary) {
  const std::string shipped =
      std::string(MFORGE_SOURCE_DIR) + "/../shared/missionlab/demos/mars_demos/cbr_behavioral_select.cases";
  if (!std::ifstream(shipped).good()) GTEST_SKIP() << "needs ../shared (MissionLab's demos)";
  const std::string prefix = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string json = tmp(prefix + ".json"), back = tmp(prefix + ".cases"), again = tmp(prefix + "_again.json");
  auto im = runMforge("casebase import " + shipped + " -o " + json + " --json");
  ASSERT_EQ(im.code, 0) << im.out;
  auto j = nlohmann::json::parse(im.out);
  EXPECT_EQ(j["format"], "mforge-cases");
  EXPECT_EQ(j["cases"], 7);
  EXPECT_EQ(j["regions"], 4);
  EXPECT_EQ(nlohmann::json::parse(readText(json))["format"], "mforge-cases");
  ASSERT_EQ(runMforge("casebase export " + json + " -o " + back).code, 0);
  EXPECT_EQ(readText(back), readText(shipped));
  ASSERT_EQ(runMforge("casebase import " + back + " -o " + again).code, 0);
  EXPECT_EQ(readText(again), readText(json));
  // A trained library carries uses and activation: exported, they are named as not written.
  const Logged& l = logged();
  ASSERT_TRUE(l.ok);
  const std::string trained = tmp(prefix + "_trained.json");
  ASSERT_EQ(runMforge("casebase train " + l.log + " -o " + trained).code, 0);
  auto ex = runMforge("casebase export " + trained + " -o " + back + " --json", true);
  ASSERT_EQ(ex.code, 0) << ex.out;
  EXPECT_NE(ex.out.find("training statistics (uses, activation) that .cases cannot hold"), std::string::npos) << ex.out;
  EXPECT_NE(readText(back).find("- Features Vector Size"), std::string::npos);
  // Usage and bad input.
  EXPECT_EQ(runMforge("casebase export " + json + " -o " + tmp(prefix + "_x.json")).code, 2);
  EXPECT_EQ(runMforge("casebase import " + shipped + " -o " + tmp(prefix + "_x.cases")).code, 2);
  const std::string broken = tmp(prefix + "_broken.cases");
  std::string text = readText(shipped);
  text.replace(text.find("Features Vector Size"), 20, "Features Vector Sise");
  std::ofstream(broken, std::ios::binary) << text;
  auto b = runMforge("casebase import " + broken + " -o " + tmp(prefix + "_y.json"), true);
  EXPECT_EQ(b.code, 3);
  EXPECT_NE(b.out.find(broken + ":"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("error:"), std::string::npos) << b.out;
  EXPECT_FALSE(std::ifstream(tmp(prefix + "_y.json")).good());
}

TEST(CasebaseCli, BadInputIsExit3WithALocation) {
  const Logged& l = logged();
  ASSERT_TRUE(l.ok);
  std::string bad = tmp("bad.jsonl"), plain = tmp("plain.jsonl");
  std::string text = readText(l.log);
  std::size_t second = text.find('\n') + 1;
  std::ofstream(bad, std::ios::binary) << text.substr(0, second) << "{\"type\": \"step\", oops}\n";
  auto r = runMforge("casebase train " + bad + " -o " + tmp("x.json"), true);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find(bad + ":2:"), std::string::npos) << r.out;
  // A log written without --log-obstacles names the flag.
  ASSERT_EQ(runMforge("run " + kGoto + " --world " + l.field + " --max-steps 200 --sensor-range 10 --log " + plain).code, 0);
  auto p = runMforge("casebase train " + plain + " -o " + tmp("y.json"), true);
  EXPECT_EQ(p.code, 3);
  EXPECT_NE(p.out.find("--log-obstacles"), std::string::npos) << p.out;
  EXPECT_EQ(runMforge("casebase train " + l.log + " -o " + tmp("z.json") + " --regions 0").code, 2);
  EXPECT_EQ(runMforge("casebase eval " + tmp("missing.json") + " --density 0.1").code, 3);
  EXPECT_EQ(runMforge("casebase eval " + tmp("first.json") + " --world a.ovl --density 0.1").code, 2);
}

// `run --log-features`: a log with the features and without the obstacles trains a library from the
// same records; its records are shorter; features of other regions are refused by a trainer of 4 and
// used by one of as many.
TEST(CasebaseCli, TrainFromLoggedFeatures) {
  const Logged& l = logged();
  ASSERT_TRUE(l.ok);
  const std::string features = tmp("features.jsonl"), six = tmp("features6.jsonl");
  const std::string run = "run " + kGoto + " --world " + l.field + " --max-steps 1500 --sensor-range 10 --log ";
  ASSERT_EQ(runMforge(run + features + " --log-features").code, 0);
  ASSERT_EQ(runMforge(run + six + " --log-features --feature-regions 6").code, 0);
  EXPECT_LT(readText(features).size(), readText(l.log).size());
  EXPECT_EQ(readText(features).find("\"obstacles\""), std::string::npos);
  auto from_obstacles = runMforge("casebase train " + l.log + " -o " + tmp("fo.json") + " --json");
  auto from_features = runMforge("casebase train " + features + " -o " + tmp("ff.json") + " --json");
  ASSERT_EQ(from_obstacles.code, 0) << from_obstacles.out;
  ASSERT_EQ(from_features.code, 0) << from_features.out;
  auto a = nlohmann::json::parse(from_obstacles.out), b = nlohmann::json::parse(from_features.out);
  EXPECT_EQ(a["records"], b["records"]);
  EXPECT_EQ(b["records_with_logged_features"], b["records_with_goal"]);  // every record with a goal
  EXPECT_EQ(a["records_with_logged_features"], 0);
  EXPECT_GE(b["cases"].get<int>(), 1);
  auto refused = runMforge("casebase train " + six + " -o " + tmp("f6.json"), true);
  EXPECT_EQ(refused.code, 3);
  EXPECT_NE(refused.out.find(six + ":"), std::string::npos) << refused.out;
  EXPECT_NE(refused.out.find("--regions 6"), std::string::npos) << refused.out;
  auto used = runMforge("casebase train " + six + " --regions 6 -o " + tmp("f6.json") + " --json");
  ASSERT_EQ(used.code, 0) << used.out;
  EXPECT_EQ(nlohmann::json::parse(used.out)["records"], a["records"]);
  // A log of both whose features have other settings: computed from the obstacles, and said so.
  const std::string both6 = tmp("both6.jsonl");
  ASSERT_EQ(runMforge(run + both6 + " --log-features --feature-regions 6 --log-obstacles").code, 0);
  auto recomputed = runMforge("casebase train " + both6 + " -o " + tmp("b6.json"), true);
  ASSERT_EQ(recomputed.code, 0) << recomputed.out;
  EXPECT_NE(recomputed.out.find("computed from its obstacles"), std::string::npos) << recomputed.out;
  EXPECT_EQ(readText(tmp("b6.json")), readText(tmp("fo.json")));  // what the obstacles alone train
  EXPECT_EQ(runMforge(run + tmp("f17.jsonl") + " --log-features --feature-regions 17").code, 2);
  EXPECT_EQ(runMforge("run " + kGoto + " --world " + l.field + " --max-steps 10 --log-features").code, 2);
}

// `casebase tune`: a library trained from the log is tuned and shrunk on small generated fields; the
// report files are written, the tuned row is never worse on the training fields, the same command
// gives the same bytes, and bad input / options are exit 3 / 2.
TEST(CasebaseCli, TuneShrinksAndReports) {
  const Logged& l = logged();
  ASSERT_TRUE(l.ok);
  const std::string start = tmp("tune_start.json"), out = tmp("tuned.json"), again = tmp("tuned_again.json");
  const std::string report = tmp("tune_report"), report2 = tmp("tune_report2");
  auto t = runMforge("casebase train " + l.log + " -o " + start + " --json");
  ASSERT_EQ(t.code, 0);
  ASSERT_GE(nlohmann::json::parse(t.out)["cases"].get<int>(), 2);  // something to shrink
  const std::string opts = " --fields 2 --held-out 2 --evals 6 --size 40x30 --max-steps 500 --seed 2";
  auto r = runMforge("casebase tune " + start + " -o " + out + " --keep 1" + opts + " --report " + report + " --json -j 1");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["cases_out"].get<int>(), 1);
  ASSERT_EQ(j["rows"].size(), 4u);
  for (std::size_t i = 1; i < 4; i += 2)
    EXPECT_LE(j["rows"][i]["train"]["objective"].get<double>(), j["rows"][i - 1]["train"]["objective"].get<double>());
  auto tuned = nlohmann::json::parse(readText(out));
  EXPECT_EQ(tuned["cases"].size(), 1u);
  std::string csv = readText(report + "/casebase-tune.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);  // header + 4 rows
  EXPECT_NE(readText(report + "/casebase-tune.md").find("mforge casebase tune " + start), std::string::npos);
  EXPECT_EQ(readText(report + "/casebase-tune.svg").rfind("<svg", 0), 0u);
  // The same bytes again, on 3 threads.
  ASSERT_EQ(runMforge("casebase tune " + start + " -o " + again + " --keep 1" + opts + " --report " + report2 + " -j 3").code, 0);
  EXPECT_EQ(readText(out), readText(again));
  EXPECT_EQ(csv, readText(report2 + "/casebase-tune.csv"));
  EXPECT_EQ(readText(report + "/casebase-tune.svg"), readText(report2 + "/casebase-tune.svg"));

  // A malformed library is exit 3 at its location; inconsistent options are exit 2.
  const std::string bad = tmp("tune_bad.json");
  std::ofstream(bad, std::ios::binary) << "{\"format\": \"mforge-cases\", \"version\": 1, \"cases\": [oops]}\n";
  auto b = runMforge("casebase tune " + bad + " -o " + tmp("tune_x.json") + opts, true);
  EXPECT_EQ(b.code, 3);
  EXPECT_NE(b.out.find(bad + ":1:"), std::string::npos) << b.out;
  EXPECT_EQ(runMforge("casebase tune " + start + " -o " + tmp("tune_y.json") + " --keep 50" + opts).code, 2);
  EXPECT_EQ(runMforge("casebase tune " + start + " -o " + tmp("tune_y.json") + " --keep 2 3" + opts).code, 2);
  EXPECT_EQ(runMforge("casebase tune " + start + " -o " + tmp("tune_y.json") + " --algorithm nelder" + opts).code, 2);
  EXPECT_EQ(runMforge("casebase tune " + start + " -o " + tmp("tune_y.json") + " --evals 0" + opts).code, 2);
  EXPECT_EQ(runMforge("casebase tune " + start + " -o " + tmp("tune_y.json") + " -j 999" + opts).code, 2);
}

}  // namespace
