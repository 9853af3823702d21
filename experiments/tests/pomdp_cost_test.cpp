#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "mforge/experiments/pomdp_cost.hpp"
#include "mforge/pomdp/io.hpp"

namespace mforge::experiments {
namespace {

PomdpCostConfig smallConfig() {
  PomdpCostConfig c;
  c.costs = {0, 100, 2000};
  c.max_backups = 400;
  return c;
}

TEST(PomdpCost, EmbeddedModelIsTheExampleFile) {
  std::ifstream in(std::string(MFORGE_SOURCE_DIR) + "/examples/room_clearing/room_clearing.POMDP", std::ios::binary);
  ASSERT_TRUE(in) << "example file missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), roomClearingModelText());
}

TEST(PomdpCost, FailureRulesAreTheOccupiedEntries) {
  auto m = pomdp::readCassandra(roomClearingModelText(), "room_clearing.POMDP");
  ASSERT_TRUE(m) << m.error().str();
  std::vector<std::size_t> rules;
  for (std::size_t i = 0; i < m->full_reward.rules().size(); ++i)
    if (m->full_reward.rules()[i].value == -100) rules.push_back(i);
  ASSERT_EQ(rules.size(), 2u);
  // At the file's own cost the rebuilt model is the file's model.
  EXPECT_TRUE(pomdp::approxEqual(withFailureCost(*m, rules, 100), *m, 0.0));
  // At another cost only R(occupied, enter) changes, by exactly the cost difference.
  const pomdp::Model hi = withFailureCost(*m, rules, 5000);
  for (int s = 0; s < m->numStates(); ++s)
    for (int a = 0; a < m->numActions(); ++a) {
      const bool failure = m->actions[a] == "enter" && m->states[s].find("occupied") != std::string::npos;
      EXPECT_NEAR(hi.reward(s, a) - m->reward(s, a), failure ? -4900.0 : 0.0, 1e-9) << m->states[s] << " " << m->actions[a];
    }
}

TEST(PomdpCost, ResolvedPlanNeverLosesToTheBaseline) {
  auto r = runPomdpCost(smallConfig());
  ASSERT_TRUE(r) << r.error().str();
  ASSERT_EQ(r->points.size(), 3u);
  EXPECT_EQ(r->failure_rules, 2);
  for (const auto& p : r->points) {
    EXPECT_GE(p.pomdp_payoff, p.baseline_payoff - 1e-9) << "cost " << p.cost;
    EXPECT_LE(p.pomdp_payoff, p.upper_bound + 1e-6) << "cost " << p.cost;  // exact value below the upper bound
  }
  // At the reference cost the re-solved plan is the baseline.
  EXPECT_NEAR(r->points[1].pomdp_payoff, r->points[1].baseline_payoff, 1e-9);
  // The baseline's payoff is affine in the cost (its probability of failing does not change) ...
  const double slope = (r->points[1].baseline_payoff - r->points[0].baseline_payoff) / 100.0;
  EXPECT_LT(slope, 0.0);
  EXPECT_NEAR(r->points[2].baseline_payoff, r->points[1].baseline_payoff + slope * 1900.0, 1e-6);
  // ... so at a high cost the re-solved plan, which fails less often, is strictly better.
  EXPECT_GT(r->points[2].pomdp_payoff, r->points[2].baseline_payoff + 1.0);
}

TEST(PomdpCost, ArtifactsAreDeterministicWhateverTheThreadCount) {
  PomdpCostConfig threaded = smallConfig();
  threaded.jobs = 2;
  auto a = runPomdpCost(smallConfig()), b = runPomdpCost(threaded);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(toCsv(pomdpCostTable(*a)), toCsv(pomdpCostTable(*b)));
  EXPECT_EQ(pomdpCostSvg(*a), pomdpCostSvg(*b));
  EXPECT_EQ(pomdpCostMarkdown(*a, smallConfig(), "cmd"), pomdpCostMarkdown(*b, smallConfig(), "cmd"));
  const std::string csv = toCsv(pomdpCostTable(*a));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);  // header + one row per cost
}

TEST(PomdpCost, ModelWithoutFailureRuleIsBadInput) {
  PomdpCostConfig c = smallConfig();
  c.failure_cost_in_model = 12345;
  auto r = runPomdpCost(c);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kBadInput);
}

TEST(PomdpCost, BadConfigIsUsage) {
  PomdpCostConfig c = smallConfig();
  c.max_backups = 0;
  EXPECT_EQ(c.validate().error().code, ErrorCode::kUsage);
  c = smallConfig();
  c.costs = {-5};
  EXPECT_FALSE(c.validate());
}

}  // namespace
}  // namespace mforge::experiments
