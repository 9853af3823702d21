#include <algorithm>

#include <gtest/gtest.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/experiments/lm.hpp"

namespace mforge::experiments {
namespace {

// A 30 x 20 m field, two runs per series: the full experiment's code path in a second.
LmConfig tinyConfig() {
  LmConfig c;
  c.sets = {{"A", 0.05, 0}, {"B", 0.10, 1}};
  c.runs = 2;
  c.max_steps = 600;
  c.width = 30;
  c.height = 20;
  c.start = {3, 10};
  c.goal = {27, 10};
  c.seed = 7;
  return c;
}

TEST(LmExperiment, EverySeriesMissionLoads) {
  LmConfig c = tinyConfig();
  for (const auto& s : c.series) {
    auto m = cdl::loadMissionText(lmMissionCdl(s, c), "series");
    ASSERT_TRUE(m) << s.name << ": " << m.error().str();
    EXPECT_EQ(m->mission.robots.size(), 1u);
  }
}

TEST(LmExperiment, TablesHaveOneRowPerCellAndRun) {
  LmConfig c = tinyConfig();
  auto r = runLm(c);
  ASSERT_TRUE(r) << r.error().str();
  ASSERT_EQ(r->cells.size(), c.sets.size() * c.series.size());
  EXPECT_EQ(lmTable(*r, c).rows.size(), c.sets.size() * c.series.size());
  EXPECT_EQ(lmRunsTable(*r, c).rows.size(), c.sets.size() * c.series.size() * 2);
  double lm_min = 1.0;
  for (const auto& cell : r->cells) {
    EXPECT_EQ(cell.runs.size(), 2u);
    EXPECT_GE(cell.completion, 0.0);
    EXPECT_LE(cell.completion, 1.0);
    EXPECT_LE(cell.common_runs, cell.completed);
    for (const auto& run : cell.runs) EXPECT_LE(run.steps, c.max_steps);
    if (c.series[static_cast<std::size_t>(cell.series)].lm) lm_min = std::min(lm_min, cell.completion);
  }
  EXPECT_DOUBLE_EQ(r->lm_min_completion, lm_min);
  ASSERT_EQ(r->nolm_completion_by_density.size(), 2u);
  EXPECT_LT(r->nolm_completion_by_density[0].first, r->nolm_completion_by_density[1].first);
  // The fields really are different and dense as asked.
  EXPECT_NE(r->fields[0].seed, r->fields[1].seed);
  EXPECT_NEAR(r->fields[1].coverage, 0.10, 0.011);
}

TEST(LmExperiment, EmptyFieldIsCompletedByEverySeries) {
  LmConfig c = tinyConfig();
  c.sets = {{"E", 0.0, 0}};
  auto r = runLm(c);
  ASSERT_TRUE(r) << r.error().str();
  for (const auto& cell : r->cells) {
    EXPECT_EQ(cell.completed, 2) << c.series[static_cast<std::size_t>(cell.series)].name;
    // At least the straight line less the goal tolerance.
    EXPECT_GE(cell.mean_distance, 24.0 - c.goal_tolerance - 1e-9);
    EXPECT_EQ(cell.common_runs, 2);
  }
}

TEST(LmExperiment, OutputsAreByteIdenticalForTheSameSeedWhateverTheThreadCount) {
  LmConfig c = tinyConfig();
  LmConfig threaded = c;
  threaded.jobs = 3;
  auto a = runLm(c), b = runLm(threaded);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(toCsv(lmTable(*a, c)), toCsv(lmTable(*b, c)));
  EXPECT_EQ(toCsv(lmRunsTable(*a, c)), toCsv(lmRunsTable(*b, c)));
  EXPECT_EQ(lmCompletionSvg(*a, c), lmCompletionSvg(*b, c));
  EXPECT_EQ(lmStepsSvg(*a, c), lmStepsSvg(*b, c));
  EXPECT_EQ(lmMarkdown(*a, c, "cmd"), lmMarkdown(*b, c, "cmd"));
  // Another seed changes the fields and the runs.
  LmConfig d = c;
  d.seed = 8;
  auto e = runLm(d);
  ASSERT_TRUE(e);
  EXPECT_NE(toCsv(lmRunsTable(*a, c)), toCsv(lmRunsTable(*e, d)));
}

TEST(LmExperiment, WilsonIntervalHasItsClosedFormsAndSymmetry) {
  // 0 of n: [0, z^2 / (n + z^2)]; n of n mirrors it.
  const double z2 = 1.959963984540054 * 1.959963984540054;
  auto none = wilsonInterval(0, 100), all = wilsonInterval(100, 100);
  EXPECT_DOUBLE_EQ(none.first, 0.0);
  EXPECT_NEAR(none.second, z2 / (100 + z2), 1e-12);
  EXPECT_NEAR(all.first, 1.0 - none.second, 1e-12);
  EXPECT_DOUBLE_EQ(all.second, 1.0);
  for (int k = 0; k <= 40; ++k) {
    auto a = wilsonInterval(k, 40), b = wilsonInterval(40 - k, 40);
    EXPECT_NEAR(a.first, 1.0 - b.second, 1e-12);
    EXPECT_LE(a.first, k / 40.0);
    EXPECT_GE(a.second, k / 40.0);
  }
  // Narrower with more trials at the same rate.
  auto small = wilsonInterval(66, 100), large = wilsonInterval(660, 1000);
  EXPECT_LT(large.second - large.first, small.second - small.first);
  EXPECT_EQ(wilsonInterval(0, 0), std::make_pair(0.0, 1.0));
}

TEST(LmExperiment, BadConfigIsUsage) {
  LmConfig c = tinyConfig();
  c.runs = 0;
  auto r = runLm(c);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUsage);
}

}  // namespace
}  // namespace mforge::experiments
