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
  auto r = runMforge("experiment pomdp-cost --costs 0,100,1000,5000 --max-backups 500 --json -q -o " + dir);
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
  // The artifacts exist, and a second run writes the same bytes.
  const std::string csv = readText(dir + "/pomdp-cost.csv"), svg = readText(dir + "/pomdp-cost.svg"),
                    md = readText(dir + "/pomdp-cost.md");
  EXPECT_NE(csv.find("cost_of_failure"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(md.find("| 5000 |"), std::string::npos);
  ASSERT_EQ(runMforge("experiment pomdp-cost --costs 0,100,1000,5000 --max-backups 500 -q -o " + dir).code, 0);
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

}  // namespace
