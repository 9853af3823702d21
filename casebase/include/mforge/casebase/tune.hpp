// Fine-tuning a case library in simulation (`mforge casebase tune`; docs/casebase.md "casebase tune";
// issue 5: "fine-tuning of the case parameters to decrease the size of the case library").
//
// tune() optimises the outputs of a library's cases with NLopt (BOBYQA or COBYLA, derivative-free,
// bounded by the runtime's output bounds, runtime::cbrOutputSpec) over simulated GoTo_CBR episodes on
// seeded training fields (sim::generateField), then shrinks the library: for each requested size K it
// keeps the K most used cases of the current library and tunes again. Every library on the way is
// measured on held-out fields (other seeds), which gives the table of library size vs performance.
//
// The objective of a library on a set of fields is lexicographic in one number: the count of unsolved
// runs plus the mean steps of the solved runs divided by (max_steps + 1) (< 1), so a library that
// solves more runs is always better, and among those solving as many, the faster one. The untuned
// library is evaluated first and the best point seen is kept, so tuning never makes the training
// objective worse. No wall clock: fixed evaluation budgets; the same inputs and seed give the same
// library and table, byte for byte.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mforge/casebase/case_library.hpp"
#include "mforge/support/error.hpp"

namespace mforge::casebase {

enum class TuneAlgorithm { kBobyqa, kCobyla };

struct TuneOptions {
  std::vector<double> densities = {0.15};  // field densities; every density gets its own fields
  int fields = 4;                 // training fields per density (seeds seed, seed + 1, ...)
  int held_out = 10;              // held-out fields per density (seeds seed + kHeldOutSeedOffset + i)
  std::vector<int> keep;          // library sizes to shrink to, each smaller than the last; empty: none
  int evals = 60;                 // objective evaluations per tuning, the untuned library's included
  TuneAlgorithm algorithm = TuneAlgorithm::kBobyqa;
  double initial_step = 0.15;     // NLopt's first step, as a fraction of each output's range
  std::uint64_t seed = 1;
  std::int64_t max_steps = 3000;  // cycles before a run counts as unsolved
  double width = 100.0, height = 100.0;  // field size; start (5, H/2), goal (W - 5, H/2)
  unsigned jobs = 1;  // threads for the runs (support::resolveJobs: 0 = the machine's); results do not depend on it
  Expected<void> validate() const;  // kUsage errors naming the option
};

inline constexpr std::uint64_t kHeldOutSeedOffset = 1'000'000;

// A library measured on a set of fields (one GoTo_CBR run per field, run seed = field seed).
struct TuneScore {
  int runs = 0;
  int solved = 0;
  double mean_steps = 0.0;     // over the solved runs (0 when none)
  double mean_distance = 0.0;  // metres, over the solved runs (0 when none)
  double objective = 0.0;      // (runs - solved) + mean_steps / (max_steps + 1); lower is better
};

// One library of the way: its size, whether it is the tuned one, and its scores.
struct TuneRow {
  int cases = 0;
  bool tuned = false;
  int evaluations = 0;         // objective evaluations its tuning used (0 for an untuned row)
  TuneScore train, held_out;
};

struct TuneResult {
  CaseLibrary library;         // the last tuned library (the smallest size asked for)
  std::vector<TuneRow> rows;   // untuned and tuned row per size, in order
};

// Progress lines (one per evaluation batch and per row), for stderr.
using TuneProgress = std::function<void(const std::string&)>;

// Tunes `start` (at least one case). Errors: kUsage for bad options (or a --keep larger than the
// library), the simulator's errors otherwise.
Expected<TuneResult> tune(const CaseLibrary& start, const TuneOptions& options, const TuneProgress& progress = {});

// The outputs tune() changes: those whose bounds are not a single point (all but the bias vector).
std::vector<int> tunableOutputs();

// The library's cases in the order tune() keeps them: most `uses` first, then higher activation,
// then library order. keepMostUsed returns the first `k`, in their library order.
CaseLibrary keepMostUsed(const CaseLibrary& lib, int k);

// GoTo_CBR from the world's start to `goal` (AtGoal within 1 m), then stop; max_vel 0.5 like
// bench/missions/goto.cdl. The mission `mforge casebase eval` and tune() run.
std::string goToCbrMissionCdl(double goal_x, double goal_y);

// The table of a result: CSV (one line per row) and markdown (with the command that regenerates it).
std::string tuneCsv(const TuneResult& result);
std::string tuneMarkdown(const TuneResult& result, const TuneOptions& options, const std::string& command);

}  // namespace mforge::casebase
