// Experiments 1, 2 and 5 (cbr.hpp) on small configurations: a 30 x 20 m field, two densities, a few
// NLopt evaluations. Properties that could fail, and byte-identical outputs for the same seed.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/experiments/cbr.hpp"
#include "mforge/runtime/cbr.hpp"
#include "mforge/support/splitmix.hpp"

namespace mforge::experiments {
namespace {

CbrSetup tinySetup() {
  CbrSetup s;
  s.width = 30;
  s.height = 20;
  s.start = {3, 10};
  s.goal = {27, 10};
  s.max_steps = 600;
  s.seed = 5;
  return s;
}

LibraryConfig tinyLibrary() {
  LibraryConfig l;
  l.densities = {0.05, 0.15};
  l.log_fields = 1;
  l.tune_fields = 1;
  l.evals = 3;
  return l;
}

CbrExpConfig tinyConfig() {
  CbrExpConfig c;
  c.setup = tinySetup();
  c.densities = {0.05, 0.15};
  c.runs = 3;
  c.tune.fields = 2;
  c.tune.evals = 4;
  c.library = tinyLibrary();
  return c;
}

TEST(CbrExperiment, BothMissionsLoadAndGoToTakesEveryParameter) {
  CbrSetup s = tinySetup();
  auto a = cdl::loadMissionText(cbrGotoMissionCdl(StaticParams{1.25, 2.5, 3.0, 0.7, 23}, s), "goto");
  ASSERT_TRUE(a) << a.error().str();
  auto b = cdl::loadMissionText(cbrCaseMissionCdl(s), "cbr");
  ASSERT_TRUE(b) << b.error().str();
  // A different persistence changes a noisy run (so the parameter really reaches the NOISE schema).
  auto world = cbrField(s, 0.0, 1);
  ASSERT_TRUE(world);
  std::vector<sim::World> worlds = {*world};
  auto p5 = runStaticSystem(StaticParams{0.5, 1.0, 1.0, 1.5, 5}, worlds, {3}, s);
  auto p50 = runStaticSystem(StaticParams{0.5, 1.0, 1.0, 1.5, 50}, worlds, {3}, s);
  ASSERT_TRUE(p5 && p50);
  EXPECT_NE((*p5)[0].distance, (*p50)[0].distance);
}

TEST(CbrExperiment, TuningCostRanksEveryFailureBelowEverySuccess) {
  std::vector<RunOutcome> runs = {{true, 100, 30.0, 0.0}, {false, 600, 50.0, 12.0}};
  EXPECT_DOUBLE_EQ(tuningCost(runs, 600, 24.0), (100.0 + 600.0 * 2.5) / 2.0);
  EXPECT_DOUBLE_EQ(tuningCost({}, 600, 24.0), 0.0);
  // The slowest success costs less than the closest failure; a closer failure costs less.
  EXPECT_LT(tuningCost({{true, 600, 1.0, 0.0}}, 600, 24.0), tuningCost({{false, 600, 1.0, 0.0}}, 600, 24.0));
  EXPECT_LT(tuningCost({{false, 600, 1.0, 3.0}}, 600, 24.0), tuningCost({{false, 600, 1.0, 9.0}}, 600, 24.0));
}

TEST(CbrExperiment, ComparisonAveragesOnlyRunsBothSolve) {
  std::vector<RunOutcome> sys = {{true, 80, 40.0}, {true, 500, 90.0}, {false, 600, 10.0}};
  std::vector<RunOutcome> base = {{true, 100, 50.0}, {false, 600, 70.0}, {true, 200, 60.0}};
  Comparison c = compareRuns(sys, base);
  EXPECT_EQ(c.solved, 2);
  EXPECT_EQ(c.static_solved, 2);
  EXPECT_EQ(c.common, 1);
  EXPECT_DOUBLE_EQ(c.improvement_distance_pct, 20.0);
  EXPECT_DOUBLE_EQ(c.improvement_steps_pct, 20.0);
  Comparison none = compareRuns({{false, 1, 1.0}}, {{true, 1, 1.0}});
  EXPECT_EQ(none.common, 0);
  EXPECT_TRUE(std::isnan(none.improvement_steps_pct));
}

// Runs on n fields: baseline steps and distance drawn around 1000 / 150, the system's the baseline's
// times the factors plus noise of the given size (0: exactly proportional); every run solved.
void syntheticRuns(int n, double step_factor, double distance_factor, double noise, std::uint64_t seed,
                   std::vector<RunOutcome>& system, std::vector<RunOutcome>& baseline) {
  SplitMix64 rng(seed);
  system.clear();
  baseline.clear();
  for (int i = 0; i < n; ++i) {
    RunOutcome b;
    b.solved = true;
    b.steps = 500 + static_cast<std::int64_t>(1000 * rng.unit());
    b.distance = 100 + 100 * rng.unit();
    RunOutcome s = b;
    s.steps = static_cast<std::int64_t>(std::llround(static_cast<double>(b.steps) * step_factor *
                                                     (1.0 + noise * (rng.unit() - 0.5))));
    s.distance = b.distance * distance_factor * (1.0 + noise * (rng.unit() - 0.5));
    baseline.push_back(b);
    system.push_back(s);
  }
}

TEST(CbrExperiment, MeanImprovementAveragesTheBlocksWithCommonRuns) {
  std::vector<std::vector<RunOutcome>> sys(3), base(3);
  syntheticRuns(10, 0.8, 0.9, 0.0, 1, sys[0], base[0]);
  syntheticRuns(10, 1.0, 1.0, 0.0, 2, sys[1], base[1]);
  syntheticRuns(4, 0.5, 0.5, 0.0, 3, sys[2], base[2]);
  for (RunOutcome& r : sys[2]) r.solved = false;  // no common run: the block does not count
  const MeanImprovement m = meanImprovement(sys, base);
  EXPECT_EQ(m.blocks, 2);
  const double d0 = compareRuns(sys[0], base[0]).improvement_distance_pct;
  const double s0 = compareRuns(sys[0], base[0]).improvement_steps_pct;
  EXPECT_NEAR(d0, 10.0, 1e-9);
  EXPECT_NEAR(s0, 20.0, 0.05);  // steps are whole numbers
  EXPECT_DOUBLE_EQ(m.distance_pct, (d0 + 0.0) / 2.0);
  EXPECT_DOUBLE_EQ(m.steps_pct, (s0 + 0.0) / 2.0);
}

TEST(CbrExperiment, BootstrapIntervalIsExactForProportionalRunsAndNarrowsWithMoreFields) {
  // Exactly proportional distances: every replicate gives the same 10 %, so the interval is a point.
  std::vector<std::vector<RunOutcome>> sys(1), base(1);
  syntheticRuns(30, 0.8, 0.9, 0.0, 4, sys[0], base[0]);
  ImprovementInterval exact = bootstrapMeanImprovement(sys, base, 500, 7);
  EXPECT_EQ(exact.replicates, 500);
  EXPECT_NEAR(exact.distance_lo, 10.0, 1e-9);
  EXPECT_NEAR(exact.distance_hi, 10.0, 1e-9);
  // Noisy runs: the interval holds the point estimate, is the same for the same seed, and is wider
  // with 10 fields than with 400 drawn the same way.
  auto width = [](const ImprovementInterval& ci) { return ci.distance_hi - ci.distance_lo; };
  std::vector<std::vector<RunOutcome>> few_s(1), few_b(1), many_s(1), many_b(1);
  syntheticRuns(10, 0.8, 0.9, 0.6, 5, few_s[0], few_b[0]);
  syntheticRuns(400, 0.8, 0.9, 0.6, 6, many_s[0], many_b[0]);
  const ImprovementInterval few = bootstrapMeanImprovement(few_s, few_b, 1000, 7);
  const ImprovementInterval many = bootstrapMeanImprovement(many_s, many_b, 1000, 7);
  for (const auto* ci : {&few, &many}) {
    EXPECT_LT(ci->distance_lo, ci->distance_hi);
    EXPECT_LT(ci->steps_lo, ci->steps_hi);
  }
  const MeanImprovement point = meanImprovement(many_s, many_b);
  EXPECT_LE(many.distance_lo, point.distance_pct);
  EXPECT_GE(many.distance_hi, point.distance_pct);
  EXPECT_LE(many.steps_lo, point.steps_pct);
  EXPECT_GE(many.steps_hi, point.steps_pct);
  EXPECT_GT(width(few), 2.0 * width(many));
  const ImprovementInterval again = bootstrapMeanImprovement(few_s, few_b, 1000, 7);
  EXPECT_EQ(again.distance_lo, few.distance_lo);
  EXPECT_EQ(again.steps_hi, few.steps_hi);
  // Nothing solved in common: no replicate counts and the interval is NaN.
  for (RunOutcome& r : few_s[0]) r.solved = false;
  const ImprovementInterval none = bootstrapMeanImprovement(few_s, few_b, 100, 7);
  EXPECT_EQ(none.replicates, 0);
  EXPECT_TRUE(std::isnan(none.distance_lo));
}

TEST(CbrExperiment, CaseRuleInterpolatesByTraversabilityTowardTheGoal) {
  casebase::CaseLibrary lib;
  lib.cases = {casebase::defaultCase(1, 4), casebase::defaultCase(2, 4)};
  lib.cases[1].id = 2;
  for (auto& c : lib.cases) c.goal_distance.value = 5.0;
  lib.cases[1].regions[0].density.value = 1.0;  // a dense cluster right ahead: F0 = 0
  lib.cases[1].regions[0].distance.value = 0.0;
  CaseRule rule;
  rule.open = StaticParams{1.4, 1.6, 0.7, 0.0, 6};
  rule.blocked = StaticParams{0.6, 2.4, 4.0, 1.0, 30};
  applyCaseRule(rule, runtime::CbrConfig{}, lib);
  const auto& open = lib.cases[0].outputs;
  const auto& blocked = lib.cases[1].outputs;
  EXPECT_DOUBLE_EQ(open[runtime::kCbrMoveToGoalGain].value, 1.4);
  EXPECT_DOUBLE_EQ(open[runtime::kCbrNoisePersistence].value, 6);
  EXPECT_DOUBLE_EQ(blocked[runtime::kCbrMoveToGoalGain].value, 0.6);
  EXPECT_DOUBLE_EQ(blocked[runtime::kCbrObstacleSphere].value, 4.0);
  EXPECT_DOUBLE_EQ(blocked[runtime::kCbrNoiseGain].value, 1.0);
  EXPECT_DOUBLE_EQ(lib.cases[1].success, 1.0);
  EXPECT_TRUE(casebase::validate(lib));
}

// With ahead < 1 the openness mixes F0 with the mean over the regions: one dense cluster ahead in
// an otherwise open view (F = 0, 1, 1, 1: mean 0.75) sits between the ends, and the whole view
// blocked stays at the blocked end.
TEST(CbrExperiment, CaseRuleAheadWeightMixesInTheWholeView) {
  casebase::CaseLibrary lib;
  lib.cases = {casebase::defaultCase(1, 4), casebase::defaultCase(2, 4)};
  lib.cases[1].id = 2;
  for (auto& c : lib.cases) c.goal_distance.value = 5.0;
  lib.cases[0].regions[0].density.value = 1.0;  // only ahead: F = 0, 1, 1, 1
  lib.cases[0].regions[0].distance.value = 0.0;
  for (auto& g : lib.cases[1].regions) {  // everywhere: F = 0, 0, 0, 0
    g.density.value = 1.0;
    g.distance.value = 0.0;
  }
  CaseRule rule;
  rule.open = StaticParams{1.4, 1.6, 0.7, 0.0, 6};
  rule.blocked = StaticParams{0.6, 2.4, 4.0, 1.0, 30};
  casebase::CaseLibrary f0_only = lib;
  applyCaseRule(rule, runtime::CbrConfig{}, f0_only);
  EXPECT_DOUBLE_EQ(f0_only.cases[0].outputs[runtime::kCbrMoveToGoalGain].value, 0.6);  // F0 alone: blocked
  rule.ahead = 0.5;  // t = 0.5 * 0 + 0.5 * 0.75 = 0.375
  applyCaseRule(rule, runtime::CbrConfig{}, lib);
  EXPECT_DOUBLE_EQ(lib.cases[0].outputs[runtime::kCbrMoveToGoalGain].value, 0.9);     // 0.6 + 0.375 * 0.8
  EXPECT_DOUBLE_EQ(lib.cases[0].outputs[runtime::kCbrObstacleSphere].value, 2.7625);  // 4 - 0.375 * 3.3
  EXPECT_DOUBLE_EQ(lib.cases[0].outputs[runtime::kCbrNoisePersistence].value, 21);    // round(30 - 0.375 * 24)
  EXPECT_DOUBLE_EQ(lib.cases[1].outputs[runtime::kCbrMoveToGoalGain].value, 0.6);
  EXPECT_DOUBLE_EQ(lib.cases[1].outputs[runtime::kCbrObstacleSphere].value, 4.0);
}

TEST(CbrExperiment, CaseRuleStuckOffsetScalesWithHowLittleTheCaseMoved) {
  casebase::CaseLibrary lib;
  lib.cases = {casebase::defaultCase(1, 4), casebase::defaultCase(2, 4), casebase::defaultCase(3, 4)};
  for (std::size_t i = 0; i < lib.cases.size(); ++i) {
    lib.cases[i].id = static_cast<int>(i) + 1;
    lib.cases[i].goal_distance.value = 5.0;  // no obstacle: F0 = 1, the open end
  }
  lib.cases[0].long_term.value = 1.0;  // moving: no offset
  lib.cases[1].long_term.value = 0.0;  // not moving: the whole offset
  lib.cases[2].long_term.value = 0.5;  // half of it
  CaseRule rule;
  rule.open = StaticParams{1.4, 1.6, 0.7, 0.1, 6};
  rule.stuck = StaticParams{-0.4, 0.0, 2.0, 0.8, 20};
  applyCaseRule(rule, runtime::CbrConfig{}, lib);
  EXPECT_DOUBLE_EQ(lib.cases[0].outputs[runtime::kCbrMoveToGoalGain].value, 1.4);
  EXPECT_DOUBLE_EQ(lib.cases[0].outputs[runtime::kCbrNoisePersistence].value, 6);
  EXPECT_DOUBLE_EQ(lib.cases[1].outputs[runtime::kCbrMoveToGoalGain].value, 1.0);
  EXPECT_DOUBLE_EQ(lib.cases[1].outputs[runtime::kCbrNoiseGain].value, 0.9);
  EXPECT_DOUBLE_EQ(lib.cases[1].outputs[runtime::kCbrObstacleSphere].value, 2.7);
  EXPECT_DOUBLE_EQ(lib.cases[1].outputs[runtime::kCbrNoisePersistence].value, 26);
  EXPECT_DOUBLE_EQ(lib.cases[2].outputs[runtime::kCbrNoiseGain].value, 0.5);
  EXPECT_DOUBLE_EQ(lib.cases[2].outputs[runtime::kCbrNoisePersistence].value, 16);
  EXPECT_TRUE(casebase::validate(lib));
}

TEST(CbrExperiment, LibraryTuningLogsEverySettingAndNeverEndsAboveItsFirstStart) {
  LibraryConfig l = tinyLibrary();
  l.log_params = {StaticParams{1.0, 1.0, 1.0, 0.3, 10}, StaticParams{1.2, 2.5, 1.5, 1.2, 30}};
  l.motion = true;
  l.starts = defaultRuleStarts();
  ASSERT_EQ(l.starts.size(), 3u);
  l.evals = 5;  // the three starts, then BOBYQA
  auto b = buildCbrLibrary(tinySetup(), l, {});
  ASSERT_TRUE(b) << b.error().str();
  EXPECT_EQ(b->starts, 3);
  EXPECT_EQ(b->rule.ahead, 1.0);  // not tuned unless asked
  LibraryConfig with_ahead = l;
  with_ahead.tune_ahead = true;  // every start again with ahead 0.5
  with_ahead.evals = 7;
  auto a = buildCbrLibrary(tinySetup(), with_ahead, {});
  ASSERT_TRUE(a) << a.error().str();
  EXPECT_EQ(a->starts, 6);
  EXPECT_GE(a->rule.ahead, 0.0);
  EXPECT_LE(a->rule.ahead, 1.0);
  EXPECT_LE(a->cost, 1.0 + 1e-12);
  EXPECT_EQ(b->train.logs, 2 * 2 * 1);  // settings x densities x fields
  EXPECT_EQ(b->evaluations, 5);
  EXPECT_LE(b->cost, 1.0 + 1e-12);      // relative to the first start, which is evaluated first
  EXPECT_TRUE(casebase::validate(b->library));
  LibraryConfig none = l;
  none.log_params.clear();
  auto bad = buildCbrLibrary(tinySetup(), none, {});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kUsage);
}


TEST(CbrExperiment, BaselineStartsTakeTheOpenEndFromTheSparsestDensity) {
  const StaticParams sparse{1.4, 1.3, 0.7, 0.25, 11}, mid{1.2, 2.0, 2.0, 1.0, 25}, dense{1.1, 1.6, 2.4, 1.2, 30};
  const CaseRule reference;
  auto starts = baselineRuleStarts({sparse, mid, dense});
  ASSERT_EQ(starts.size(), 2u);
  for (const CaseRule& r : starts) {
    EXPECT_EQ(r.open.goal_gain, sparse.goal_gain);
    EXPECT_EQ(r.open.wander_gain, sparse.wander_gain);
    EXPECT_EQ(r.open.persistence, sparse.persistence);
  }
  EXPECT_EQ(starts[0].blocked.sphere, reference.blocked.sphere);
  EXPECT_EQ(starts[1].blocked.sphere, dense.sphere);
  EXPECT_EQ(starts[1].blocked.persistence, dense.persistence);
  EXPECT_EQ(baselineRuleStarts({sparse}).size(), 1u);
  EXPECT_TRUE(baselineRuleStarts({}).empty());

  // In the experiment the baseline is tuned first and its starts follow the configured ones.
  CbrExpConfig c = tinyConfig();
  c.library.baseline_starts = true;
  c.library.evals = 4;
  auto r = runCbrExperiment(c);
  ASSERT_TRUE(r) << r.error().str();
  int solving = 0;
  for (const CbrDensityResult& d : r->densities) solving += d.tuned.train_solved > 0;
  ASSERT_GE(solving, 1);
  EXPECT_EQ(r->library.starts, 1 + static_cast<int>(baselineRuleStarts(std::vector<StaticParams>(
                                       static_cast<std::size_t>(solving), StaticParams{})).size()));
  EXPECT_EQ(r->library.evaluations, 4);
  CbrExpConfig plain = tinyConfig();
  plain.library.evals = 4;
  auto p = runCbrExperiment(plain);
  ASSERT_TRUE(p) << p.error().str();
  EXPECT_EQ(p->library.starts, 1);
  for (std::size_t d = 0; d < p->densities.size(); ++d)  // the baseline does not depend on the library
    EXPECT_EQ(p->densities[d].tuned.cost, r->densities[d].tuned.cost);
}
TEST(CbrExperiment, ValidationFieldsAreNeitherTestNorTuningFields) {
  CbrSetup s = tinySetup();
  for (int d = 0; d < 8; ++d)
    for (int k = 0; k < 5000; k += 13) {
      const std::uint64_t v = cbrValidationSeed(s, d, k);
      for (int d2 = 0; d2 < 8; ++d2)
        for (int j = 0; j < 3000; j += 11) {
          ASSERT_NE(v, cbrFieldSeed(s, FieldUse::kTest, d2, j));
          ASSERT_NE(v, cbrFieldSeed(s, FieldUse::kTrain, d2, j));  // baseline 0.., logs 1000.., rule 2000..
        }
    }
  CbrExpConfig c = tinyConfig();
  c.densities = {0.05};
  c.library.densities = {0.05};
  c.runs = 2;
  c.validation = true;
  auto r = runCbrExperiment(c);
  ASSERT_TRUE(r) << r.error().str();
  const Table t = cbrRunsTable(*r, c);
  ASSERT_EQ(t.rows.size(), 4u);
  EXPECT_EQ(t.rows[0][1], std::to_string(cbrValidationSeed(c.setup, 0, 0)));
  EXPECT_EQ(t.rows[2][1], std::to_string(cbrValidationSeed(c.setup, 0, 1)));
  EXPECT_NE(cbrMarkdown(*r, c, "cmd", "t").find("Validation fields"), std::string::npos);
}

TEST(CbrExperiment, TunedStaticIsNoWorseThanItsStartingGuesses) {
  CbrSetup s = tinySetup();
  std::vector<sim::World> fields;
  std::vector<std::uint64_t> seeds;
  for (int k = 0; k < 2; ++k) {
    seeds.push_back(cbrFieldSeed(s, FieldUse::kTrain, 0, k));
    auto w = cbrField(s, 0.15, seeds.back());
    ASSERT_TRUE(w);
    fields.push_back(*w);
  }
  StaticTuneConfig tc;
  tc.fields = 2;
  tc.evals = 8;
  auto t = tuneStatic(fields, seeds, s, tc);
  ASSERT_TRUE(t) << t.error().str();
  EXPECT_EQ(t->evaluations, 8);
  EXPECT_EQ(t->train_fields, 2);
  for (const StaticParams& guess : {StaticParams{1.5, 1.5, 1.0, 0.2, 10}, StaticParams{1.0, 1.0, 1.0, 0.3, 10},
                                    StaticParams{0.8, 3.0, 3.0, 1.5, 40}}) {
    auto runs = runStaticSystem(guess, fields, seeds, s);
    ASSERT_TRUE(runs);
    EXPECT_LE(t->cost, tuningCost(*runs, s.max_steps, 24.0) + 1e-9);
  }
  ParamBounds b;
  EXPECT_GE(t->params.goal_gain, b.goal_lo);
  EXPECT_LE(t->params.goal_gain, b.goal_hi);
  EXPECT_GE(t->params.persistence, 5);
  EXPECT_LE(t->params.persistence, 50);
}

TEST(CbrExperiment, TestAndTrainingFieldsNeverShareASeed) {
  CbrSetup s = tinySetup();
  for (int d = 0; d < 8; ++d)
    for (int k = 0; k < 100; ++k)
      for (int j = 0; j < 3000; j += 7)
        ASSERT_NE(cbrFieldSeed(s, FieldUse::kTest, d, k), cbrFieldSeed(s, FieldUse::kTrain, d, j));
}

TEST(CbrExperiment, SmallRunIsConsistentAndByteIdenticalWhateverTheThreadCount) {
  CbrExpConfig c = tinyConfig();
  auto a = runCbrExperiment(c);
  ASSERT_TRUE(a) << a.error().str();
  ASSERT_TRUE(a->built);
  EXPECT_GE(a->library.library.cases.size(), 1u);
  EXPECT_LE(a->library.library.cases.size(), static_cast<std::size_t>(c.library.train.max_cases));
  EXPECT_TRUE(casebase::validate(a->library.library));
  ASSERT_EQ(a->densities.size(), 2u);
  int static_solved = 0;
  for (const CbrDensityResult& dr : a->densities) {
    ASSERT_EQ(dr.static_runs.size(), 3u);
    ASSERT_EQ(dr.system_runs.size(), 1u);
    const Comparison& cmp = dr.comparisons[0];
    EXPECT_LE(cmp.common, std::min(cmp.solved, cmp.static_solved));
    for (const RunOutcome& r : dr.system_runs[0]) EXPECT_LE(r.steps, c.setup.max_steps);
    static_solved += cmp.static_solved;
  }
  EXPECT_EQ(a->static_solved, static_solved);
  EXPECT_EQ(cbrTable(*a, c).rows.size(), 2u);
  EXPECT_EQ(cbrRunsTable(*a, c).rows.size(), 2u * 3u * 2u);
  CbrExpConfig threaded = c;
  threaded.setup.jobs = 2;
  auto b = runCbrExperiment(threaded);
  ASSERT_TRUE(b);
  EXPECT_EQ(toCsv(cbrTable(*a, c)), toCsv(cbrTable(*b, c)));
  EXPECT_EQ(toCsv(cbrRunsTable(*a, c)), toCsv(cbrRunsTable(*b, c)));
  EXPECT_EQ(cbrSvg(*a, c), cbrSvg(*b, c));
  EXPECT_EQ(cbrMarkdown(*a, c, "cmd", "t"), cbrMarkdown(*b, c, "cmd", "t"));
  EXPECT_EQ(casebase::writeCasesJson(a->library.library), casebase::writeCasesJson(b->library.library));
  // A given library is used as it is, and a second one is compared on the same runs.
  CbrExpConfig given = c;
  given.cases = a->library.library;
  given.cases_name = "ours";
  given.others = {{"again", a->library.library}};
  auto g = runCbrExperiment(given);
  ASSERT_TRUE(g) << g.error().str();
  EXPECT_FALSE(g->built);
  ASSERT_EQ(g->system_names.size(), 2u);
  EXPECT_EQ(cbrRunsTable(*g, given).rows.size(), 2u * 3u * 3u);
  for (std::size_t d = 0; d < 2; ++d) {
    // Same library, same seeds: the same runs.
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(g->densities[d].system_runs[0][k].steps, a->densities[d].system_runs[0][k].steps);
      EXPECT_EQ(g->densities[d].system_runs[1][k].steps, a->densities[d].system_runs[0][k].steps);
    }
  }
}

TEST(CbrExperiment, ShippedLibraryRunsOnTheSameFields) {
  const std::string path = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/mars_demos/cbr_behavioral_select.cases";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no MissionLab corpus at " << path;
  auto shipped = casebase::readCaseLibraryFile(path);
  ASSERT_TRUE(shipped) << shipped.error().str();
  CbrExpConfig c = tinyConfig();
  c.densities = {0.10};
  c.library.densities = {0.10};
  c.others = {{"shipped", *shipped}};
  auto r = runCbrExperiment(c);
  ASSERT_TRUE(r) << r.error().str();
  ASSERT_EQ(r->solved.size(), 2u);
  EXPECT_EQ(r->densities[0].comparisons[1].static_solved, r->densities[0].comparisons[0].static_solved);
}

HospitalConfig tinyHospital() {
  HospitalConfig h;
  h.setup = tinySetup();
  h.band_from = 6;
  h.band_to = 24;
  h.band_densities = {0.05, 0.30, 0.0, 0.20, 0.10};
  h.worlds = 2;
  h.train_worlds = 1;
  h.tune_evals = 3;
  h.library = tinyLibrary();
  return h;
}

TEST(HospitalExperiment, BandsHaveTheirOwnDensities) {
  HospitalConfig h = tinyHospital();
  auto w = hospitalWorld(h, 11);
  ASSERT_TRUE(w) << w.error().str();
  const double band = (h.band_to - h.band_from) / 5.0;
  std::vector<double> area(5, 0.0);
  for (const sim::Obstacle& o : w->obstacles) {
    ASSERT_GE(o.center.x, h.band_from);
    ASSERT_LE(o.center.x, h.band_to);
    int b = std::min(4, static_cast<int>((o.center.x - h.band_from) / band));
    area[static_cast<std::size_t>(b)] += o.radius * o.radius;
  }
  EXPECT_EQ(area[2], 0.0);            // the empty band
  EXPECT_GT(area[1], area[3]);        // 0.30 > 0.20
  EXPECT_GT(area[3], area[4]);        // 0.20 > 0.10
  auto again = hospitalWorld(h, 11);
  ASSERT_TRUE(again);
  EXPECT_EQ(*again, *w);
  auto other = hospitalWorld(h, 12);
  ASSERT_TRUE(other);
  EXPECT_NE(other->obstacles, w->obstacles);
}

TEST(HospitalExperiment, SmallRunIsByteIdenticalWhateverTheThreadCount) {
  HospitalConfig h = tinyHospital();
  HospitalConfig threaded = h;
  threaded.setup.jobs = 2;
  auto a = runHospital(h), b = runHospital(threaded);
  ASSERT_TRUE(a) << a.error().str();
  ASSERT_TRUE(b);
  ASSERT_EQ(a->static_runs.size(), 2u);
  ASSERT_EQ(a->cbr_runs.size(), 2u);
  EXPECT_LE(a->comparison.common, 2);
  EXPECT_EQ(toCsv(hospitalTable(*a)), toCsv(hospitalTable(*b)));
  const std::string svg = hospitalSvg(*a, h);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(svg, hospitalSvg(*b, h));
  EXPECT_EQ(hospitalMarkdown(*a, h, "cmd"), hospitalMarkdown(*b, h, "cmd"));
}

TEST(HospitalExperiment, BadBandsAreUsageErrors) {
  HospitalConfig h = tinyHospital();
  h.band_to = 40;  // beyond the 30 m field
  auto r = runHospital(h);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUsage);
}

}  // namespace
}  // namespace mforge::experiments
