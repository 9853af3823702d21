// `mforge experiment` end to end: small configurations of each experiment through the CLI.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace {

using mforge::testing::readText;
using mforge::testing::runMforge;

std::string freshDir(const std::string& name) {
  const std::string dir = std::string(MFORGE_BINARY_DIR) + "/test-out/experiment_cli/" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(ExperimentCli, PomdpCostJsonHasTheHeadlineArrays) {
  const std::string dir = freshDir("pomdp-cost");
  auto r = runMforge("experiment pomdp-cost --costs 0,100,1000,5000 --max-backups 500 --json -q -j 1 -o " + dir);
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["costs"].size(), 4u);
  ASSERT_EQ(j["pomdp_payoff"].size(), 4u);
  ASSERT_EQ(j["baseline_payoff"].size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_GE(j["pomdp_payoff"][i].get<double>(), j["baseline_payoff"][i].get<double>() - 1e-9) << i;
  EXPECT_NEAR(j["pomdp_payoff"][1].get<double>(), j["baseline_payoff"][1].get<double>(), 1e-9);
  EXPECT_GT(j["pomdp_payoff"][3].get<double>(), j["baseline_payoff"][3].get<double>());
  EXPECT_TRUE(j["pomdp_at_least_baseline"].get<bool>());
  // The artifacts exist, and a second run, on 3 threads, writes the same bytes.
  const std::string csv = readText(dir + "/pomdp-cost.csv"), svg = readText(dir + "/pomdp-cost.svg"),
                    md = readText(dir + "/pomdp-cost.md");
  EXPECT_NE(csv.find("cost_of_failure"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(md.find("| 5000 |"), std::string::npos);
  ASSERT_EQ(runMforge("experiment pomdp-cost --costs 0,100,1000,5000 --max-backups 500 -q -j 3 -o " + dir).code, 0);
  EXPECT_EQ(readText(dir + "/pomdp-cost.csv"), csv);
  EXPECT_EQ(readText(dir + "/pomdp-cost.svg"), svg);
  EXPECT_EQ(readText(dir + "/pomdp-cost.md"), md);
}

TEST(ExperimentCli, LmSmallRunWritesEveryArtifact) {
  const std::string dir = freshDir("lm");
  auto r = runMforge("experiment lm --runs 1 --max-steps 300 --json -q -o " + dir);
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.contains("lm_min_completion"));
  EXPECT_TRUE(j["nolm_completion_15"].is_number());
  EXPECT_TRUE(j["nolm_completion_20"].is_number());
  EXPECT_EQ(j["series"].size(), 20u);  // 4 sets x 5 series
  for (const char* f : {"lm.csv", "lm-runs.csv", "lm.svg", "lm-steps.svg", "lm.md"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
}

TEST(ExperimentCli, BadOptionsAreUsageErrors) {
  EXPECT_EQ(runMforge("experiment pomdp-cost --max-backups 0").code, 2);
  EXPECT_EQ(runMforge("experiment lm --runs 0").code, 2);
  EXPECT_EQ(runMforge("experiment lm --jobs 257").code, 2);
  EXPECT_EQ(runMforge("experiment nosuch").code, 2);
}

TEST(ExperimentCli, ModelWithoutFailureRewardIsBadInput) {
  const std::string dir = freshDir("bad-model");
  std::filesystem::create_directories(dir);
  const std::string model = dir + "/tiny.POMDP";
  {
    std::FILE* f = std::fopen(model.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("discount: 0.9\nvalues: reward\nstates: 2\nactions: 1\nobservations: 1\nT: 0\nidentity\nO: 0\nuniform\nR: 0 : * : * : * 1\n", f);
    std::fclose(f);
  }
  auto r = runMforge("experiment pomdp-cost --model " + model + " -q -o " + dir, true);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("error:"), std::string::npos) << r.out;
}

TEST(ExperimentCli, QlearnSmallRunHasTheHeadlineFractions) {
  const std::string dir = freshDir("qlearn");
  const std::string args = "experiment qlearn --episodes 20 --eval-every 10 --eval-runs 8 --seed 3 -q -o " + dir;
  auto r = runMforge(args + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"learned_success", "handmade_success", "initial_success", "model_based_success"}) {
    ASSERT_TRUE(j[k].is_number()) << k;
    EXPECT_GE(j[k].get<double>(), 0.0) << k;
    EXPECT_LE(j[k].get<double>(), 1.0) << k;
  }
  EXPECT_EQ(j["curve"].size(), 3u);  // before training, after 10 and after 20 episodes
  const std::string csv = readText(dir + "/qlearn.csv"), svg = readText(dir + "/qlearn.svg"),
                    md = readText(dir + "/qlearn.md");
  EXPECT_NE(csv.find("learned_success"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(md.find("mforge experiment qlearn --episodes 20"), std::string::npos);
  ASSERT_EQ(runMforge(args).code, 0);
  EXPECT_EQ(readText(dir + "/qlearn.csv"), csv);
  EXPECT_EQ(readText(dir + "/qlearn.svg"), svg);
  EXPECT_EQ(readText(dir + "/qlearn.md"), md);
  EXPECT_EQ(runMforge("experiment qlearn --eval-runs 0").code, 2);
}

// The example mission and world parse and run (the hand-written FSA and the QLEARN mission).
TEST(ExperimentCli, InterceptExampleRuns) {
  const std::string ex = std::string(MFORGE_SOURCE_DIR) + "/examples/intercept/";
  for (const char* m : {"intercept_fsa.cdl", "intercept_qlearn.cdl"}) {
    auto r = runMforge("run " + ex + m + " --world " + ex + "intercept.ovl --max-steps 400 --seed 2 --json");
    ASSERT_EQ(r.code, 0) << m << ": " << r.out;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["robots"].size(), 1u) << m;
    EXPECT_GT(j["distance"].get<double>(), 1.0) << m;  // the robot moved
    EXPECT_EQ(j["collisions"].get<int>(), 0) << m;
  }
}

// Experiments 1, 2 and 5 with small configurations (two densities, two fields, a few evaluations).
TEST(ExperimentCli, CbrHospitalCasebaseSmallRuns) {
  const std::string small = " --runs 2 --tune-fields 1 --tune-evals 2 --library-fields 1 --library-evals 2 --max-steps 800 -q";
  const std::string dir = freshDir("cbr");
  const std::string args = "experiment cbr --densities 0.05,0.1" + small + " -o " + dir;
  auto r = runMforge(args + " --json -j 1");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"mean_improvement_distance_pct", "mean_improvement_steps_pct"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_GE(j["cbr_solved"].get<int>(), 0);
  EXPECT_LE(j["cbr_solved"].get<int>(), 4);
  EXPECT_LE(j["static_solved"].get<int>(), 4);
  EXPECT_EQ(j["densities"].size(), 2u);
  for (const char* f : {"cbr.csv", "cbr-runs.csv", "cbr.svg", "cbr.md", "cbr-library.json"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  const std::string csv = readText(dir + "/cbr.csv"), md = readText(dir + "/cbr.md");
  EXPECT_NE(md.find("mforge experiment cbr --densities 0.05,0.1 --runs 2"), std::string::npos);
  // The --jobs value is not in the regenerating command, and 2 threads write the same bytes.
  EXPECT_EQ(md.find("--jobs"), std::string::npos);
  ASSERT_EQ(runMforge(args + " --jobs 2").code, 0);
  EXPECT_EQ(readText(dir + "/cbr.csv"), csv);
  EXPECT_EQ(readText(dir + "/cbr.md"), md);
  // The library it wrote reads back and runs as --cases.
  const std::string given = freshDir("cbr-given");
  auto g = runMforge("experiment cbr --densities 0.05" + small + " --cases " + dir + "/cbr-library.json --json -o " + given);
  ASSERT_EQ(g.code, 0) << g.out;

  const std::string hdir = freshDir("hospital");
  auto h = runMforge("experiment hospital --worlds 1 --train-worlds 1 --tune-evals 2 --library-fields 1 --library-evals 2 "
                     "--max-steps 800 -q --json --cases " + dir + "/cbr-library.json -o " + hdir);
  ASSERT_EQ(h.code, 0) << h.out;
  auto hj = nlohmann::json::parse(h.out);
  EXPECT_TRUE(hj.contains("improvement_distance_pct"));
  EXPECT_TRUE(hj.contains("improvement_steps_pct"));
  for (const char* f : {"hospital.csv", "hospital.svg", "hospital.md"})
    EXPECT_TRUE(std::filesystem::exists(hdir + "/" + f)) << f;

  // Experiment 5: the shipped library when the corpus is there, else only the learned one.
  const std::string shipped = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/mars_demos/cbr_behavioral_select.cases";
  const bool have = std::filesystem::exists(shipped);
  const std::string cdir = freshDir("casebase");
  auto c = runMforge("experiment casebase --densities 0.05" + small + " --json --shipped " +
                     (have ? shipped : dir + "/absent.cases") + " -o " + cdir);
  ASSERT_EQ(c.code, 0) << c.out;
  auto cj = nlohmann::json::parse(c.out);
  EXPECT_EQ(cj["shipped_found"].get<bool>(), have);
  EXPECT_TRUE(cj.contains("learned_improvement_pct"));
  EXPECT_EQ(cj.contains("shipped_solved"), have);
  if (!have) {
    EXPECT_TRUE(cj["shipped_improvement_pct"].is_null());
  }
  EXPECT_TRUE(std::filesystem::exists(cdir + "/casebase.md"));
  // The default --shipped is relative to the repository root; from the tests' working directory it
  // is found beside the source tree (when the corpus lies there), and the command keeps it as given.
  const std::string beside = std::string(MFORGE_SOURCE_DIR) + "/../shared/missionlab/demos/mars_demos/cbr_behavioral_select.cases";
  const std::string ddir = freshDir("casebase-default");
  auto d = runMforge("experiment casebase --densities 0.05" + small + " --json -o " + ddir);
  ASSERT_EQ(d.code, 0) << d.out;
  EXPECT_EQ(nlohmann::json::parse(d.out)["shipped_found"].get<bool>(), std::filesystem::exists(beside));
  if (std::filesystem::exists(beside))
    EXPECT_NE(readText(ddir + "/casebase.md").find("--shipped ../shared/missionlab/"), std::string::npos);

  EXPECT_EQ(runMforge("experiment cbr --runs 0").code, 2);
  EXPECT_EQ(runMforge("experiment cbr --densities 0.9 -q").code, 2);
  const std::string bad = given + "/bad.cases";
  {
    std::FILE* f = std::fopen(bad.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("7\n1 - modifiable library\nnot a case\n", f);
    std::fclose(f);
  }
  auto b = runMforge("experiment hospital --cases " + bad + " -q", true);
  EXPECT_EQ(b.code, 3) << b.out;
  EXPECT_NE(b.out.find("error:"), std::string::npos) << b.out;
}

// --validation runs experiment 1 on validation fields (training-range seeds) and says so.
TEST(ExperimentCli, CbrValidationUsesValidationFields) {
  const std::string dir = freshDir("cbr-validation");
  auto r = runMforge("experiment cbr --densities 0.05 --runs 2 --tune-fields 1 --tune-evals 2 --library-fields 1 "
                     "--library-evals 2 --max-steps 800 -q --validation --json -o " + dir);
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string md = readText(dir + "/cbr.md"), runs = readText(dir + "/cbr-runs.csv");
  EXPECT_NE(md.find("--validation"), std::string::npos);
  EXPECT_NE(md.find("Validation fields"), std::string::npos);
  // Seed 1, training range (+1000000), density 0, k = 5000: field seed 1005001; test fields start at 1.
  EXPECT_NE(runs.find(",1005001,"), std::string::npos) << runs;
  EXPECT_EQ(runs.find("\n0.05,1,"), std::string::npos) << runs;
}

// --library-regions N builds the library with N angular regions: every case has N, the command that
// regenerates the files says so, and a library of another count is not mixed in (the robot takes the
// library's count). Out-of-range counts are usage errors.
TEST(ExperimentCli, CbrLibraryRegions) {
  const std::string dir = freshDir("cbr-regions");
  auto r = runMforge("experiment cbr --densities 0.05 --runs 1 --tune-fields 1 --tune-evals 2 --library-fields 1 "
                     "--library-evals 2 --max-steps 800 -q --library-regions 8 --json -o " + dir);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(readText(dir + "/cbr.md").find("--library-regions 8"), std::string::npos);
  const auto lib = nlohmann::json::parse(readText(dir + "/cbr-library.json"));
  ASSERT_FALSE(lib["cases"].empty());
  for (const auto& c : lib["cases"]) EXPECT_EQ(c["features"]["regions"].size(), 8u);
  EXPECT_EQ(runMforge("experiment cbr --library-regions 0 -q").code, 2);
  EXPECT_EQ(runMforge("experiment cbr --library-regions 17 -q").code, 2);
}

}  // namespace
