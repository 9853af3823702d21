// Experiment 3 of issue 5 (the MARS report's Table 1, Figures 5–6): learning momentum in random
// obstacle fields. Four sets, each one fixed field (two at density 0.15, two at 0.20), times five
// series of robots (GoTo without learning at wander gain 0.3 and 0.5; GoTo_LM ballooning with max
// wander persistence 15 and 10; GoTo_LM squeezing with 15), times `runs` runs that differ only in the
// run seed (the executor's random stream: wander noise and LM's random deltas). Per (set, series):
// completion rate, mean steps and distance of the completed runs, and the same means over the runs
// that every series of the set completed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "mforge/experiments/report.hpp"
#include "mforge/runtime/learning_momentum.hpp"
#include "mforge/sim/world.hpp"
#include "mforge/support/error.hpp"

namespace mforge::experiments {

struct LmSet {
  std::string name;      // "A", "B", ...
  double density = 0.15;
  int field_index = 0;   // field seed = LmConfig::seed + field_index
};

struct LmSeries {
  std::string name;
  bool lm = false;                 // GoTo_LM (true) or GoTo with fixed gains
  double wander_gain = 0.0;        // GoTo's wander gain (no LM)
  runtime::LmStrategy strategy = runtime::LmStrategy::kBallooning;  // LM only
  int max_persistence = 15;        // LM: the bound of the adapted wander persistence
};

std::vector<LmSet> defaultLmSets();
std::vector<LmSeries> defaultLmSeries();

struct LmConfig {
  std::vector<LmSet> sets = defaultLmSets();
  std::vector<LmSeries> series = defaultLmSeries();
  int runs = 100;                  // per (set, series); run r uses run seed `seed + r`
  std::uint64_t seed = 1;
  std::int64_t max_steps = 3000;   // 1 s cycles
  double width = 100, height = 100;
  sim::Vec2 start{5, 50}, goal{95, 50};
  double goal_tolerance = 1.0;
  std::function<void(const std::string&)> progress;  // one line per (set, series) (may be empty)
  // Threads for the runs (support::resolveJobs: 0 = the machine's); the results do not depend on it.
  unsigned jobs = 1;

  Expected<void> validate() const;
};

struct LmRun {
  bool completed = false;
  std::int64_t steps = 0;
  double distance = 0;
  std::int64_t collisions = 0;
};

struct LmCell {
  int set = 0, series = 0;  // indices into the config's lists
  std::vector<LmRun> runs;
  int completed = 0;
  double completion = 0;        // completed / runs
  double completion_lo = 0, completion_hi = 0;  // its 95 % Wilson score interval
  double mean_steps = 0;        // over completed runs (NaN when none)
  double mean_distance = 0;
  double mean_collisions = 0;   // over all runs
  int common_runs = 0;          // runs (same seed) every series of the set completed
  double mean_steps_common = 0, mean_distance_common = 0;
};

struct LmFieldInfo {
  std::uint64_t seed = 0;
  double coverage = 0;
  int obstacles = 0;
};

struct LmResult {
  std::vector<LmFieldInfo> fields;  // per set
  std::vector<LmCell> cells;        // set-major: cells[set * series + k]
  double lm_min_completion = 0;     // over every LM series and set
  // Completion of the non-LM series pooled by the density of their sets, densities ascending.
  std::vector<std::pair<double, double>> nolm_completion_by_density;
};

// The CDL mission one series runs: from the world's start to `goal`, then Stop.
std::string lmMissionCdl(const LmSeries& series, const LmConfig& config);

// The 95 % Wilson score interval of a binomial proportion (successes of trials; [0, 1] when trials is 0).
std::pair<double, double> wilsonInterval(int successes, int trials);

Expected<LmResult> runLm(const LmConfig& config);

Table lmTable(const LmResult& result, const LmConfig& config);     // one row per (set, series)
Table lmRunsTable(const LmResult& result, const LmConfig& config); // one row per run
std::string lmCompletionSvg(const LmResult& result, const LmConfig& config);
std::string lmStepsSvg(const LmResult& result, const LmConfig& config);
std::string lmMarkdown(const LmResult& result, const LmConfig& config, const std::string& command);

}  // namespace mforge::experiments
