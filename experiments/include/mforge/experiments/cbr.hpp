// Experiments 1, 2 and 5 of issue 5 (the MARS report's CBR results, docs/experiments.md):
//  * `cbr` (experiment 1, seed Figure 3): GoTo_CBR with our case library against GoTo with the best
//    static parameters NLopt finds for each density, on random fields of density 0.05 ... 0.40;
//  * `hospital` (experiment 2, seed Figure 4): the same two in a world of five bands of different
//    density between start and goal;
//  * `casebase` (experiment 5): our library against MissionLab's shipped one on the experiment-1 fields.
//
// Shared machinery, declared here so the tests can reach it: the two missions (GoTo with the five
// parameters a case outputs, GoTo_CBR), the NLopt tuning of the static parameters on training fields,
// and the construction of our library (casebase::CaseTrainer on logged training runs for the
// situations, then the case outputs set by a rule of the case's features whose values NLopt tunes on
// training fields). Training fields and test fields never share a seed. Everything is deterministic: NLopt runs
// derivative-free on a fixed evaluation budget, and every simulation has a fixed seed.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mforge/casebase/case_library.hpp"
#include "mforge/casebase/train.hpp"
#include "mforge/experiments/report.hpp"
#include "mforge/sim/world.hpp"
#include "mforge/support/error.hpp"

namespace mforge::experiments {

using Progress = std::function<void(const std::string&)>;

// GoTo's parameters, the five a case outputs (MoveToGoal_Gain, Obstacle_Gain, Obstacle_Sphere,
// Noise_Gain, Noise_Persistence).
struct StaticParams {
  double goal_gain = 1.0;
  double obstacle_gain = 1.0;
  double sphere = 1.0;
  double wander_gain = 0.3;
  int persistence = 10;
};

// The world and run settings every CBR experiment shares (issue 5's defaults).
struct CbrSetup {
  double width = 100, height = 100;
  sim::Vec2 start{5, 50}, goal{95, 50};
  double goal_tolerance = 1.0;
  double radius_min = 0.5, radius_max = 2.0;
  std::int64_t max_steps = 3000;
  std::uint64_t seed = 1;
  // Threads for the independent runs (support::resolveJobs: 0 = the machine's). Not part of the
  // results: every run has its own seed and lands in its own slot, so outputs are byte-identical
  // for every value.
  unsigned jobs = 1;
  Expected<void> validate() const;
};

// Seeds of the fields (and of the runs on them): test and training fields come from disjoint ranges.
enum class FieldUse { kTest = 0, kTrain = 1 };
std::uint64_t cbrFieldSeed(const CbrSetup& setup, FieldUse use, int density_index, int k);
// Validation fields: training seeds past every tuning and logging field (k >= 5000).
std::uint64_t cbrValidationSeed(const CbrSetup& setup, int density_index, int k);
Expected<sim::World> cbrField(const CbrSetup& setup, double density, std::uint64_t seed);
// cbrField for each (density, seed) pair, generated on setup.jobs threads, in the seeds' order.
Expected<std::vector<sim::World>> cbrFields(const CbrSetup& setup, const std::vector<double>& densities,
                                            const std::vector<std::uint64_t>& seeds);

// GoTo from the start to the goal with the given parameters (margin 0.5 m, DRIVE base_vel 0.2,
// max_vel 0.5, AtGoal within goal_tolerance), and GoTo_CBR on the same route.
std::string cbrGotoMissionCdl(const StaticParams& p, const CbrSetup& setup);
std::string cbrCaseMissionCdl(const CbrSetup& setup);

struct RunOutcome {
  bool solved = false;
  std::int64_t steps = 0;
  double distance = 0;
  double remaining = 0;  // distance from the final position to the goal (m)
};

// What one tuning objective value is: the mean over the fields of steps for a solved run and
// max_steps * (2 + remaining / route length) for an unsolved one, so solving one more field outweighs
// any saving in steps, and among unsolved runs getting closer to the goal counts (without that the
// objective is flat where nothing is solved, and the search cannot move).
double tuningCost(const std::vector<RunOutcome>& runs, std::int64_t max_steps, double route_length);

// The bounds of every tuned parameter: the case outputs' own (docs/formats/cases.md), with the
// obstacle gain allowed up to 3 (what the safety rule lets a case reach: 1.5 + 1.5).
struct ParamBounds {
  double goal_lo = 0.1, goal_hi = 1.5;
  double obstacle_lo = 0.2, obstacle_hi = 3.0;
  double sphere_lo = 0.5, sphere_hi = 15.0;
  double wander_lo = 0.0, wander_hi = 1.5;
  double persistence_lo = 5, persistence_hi = 50;
};

struct StaticTuneConfig {
  int fields = 4;     // training fields per density
  int evals = 24;     // objective evaluations per density (5 fixed starting guesses, then BOBYQA)
};

struct TunedStatic {
  StaticParams params;
  double cost = 0;          // tuningCost on the training fields
  int train_solved = 0, train_fields = 0;
  int evaluations = 0;
};

// NLopt (BOBYQA, bounded, derivative-free) over the five GoTo parameters on `fields`.
Expected<TunedStatic> tuneStatic(const std::vector<sim::World>& fields, const std::vector<std::uint64_t>& run_seeds,
                                 const CbrSetup& setup, const StaticTuneConfig& config);

casebase::TrainOptions defaultLibraryTraining();

// The rule that sets a case's outputs from its features: a case whose traversability toward the goal
// is F0 and whose long-term motion is LT gets
//   out = blocked + F0 (open - blocked) + (1 - LT) stuck
// for each of the five outputs (persistence rounded; the runtime then applies its bounds and safety
// rule). `stuck` is an offset for the situations the robot met while hardly moving (LT is the
// runtime's long-term motion feature, 1 when the robot progresses at 0.1 m per cycle or more); all
// zero, the rule is the two-point rule of F0 alone.
struct CaseRule {
  StaticParams open{1.5, 1.5, 1.0, 0.0, 10};
  StaticParams blocked{1.0, 2.0, 2.0, 0.5, 15};
  StaticParams stuck{0.0, 0.0, 0.0, 0.0, 0};
  // The weight of F0 in the rule's openness t = ahead·F0 + (1 − ahead)·mean_j F_j (1: F0 alone, as
  // above). Below 1 a case with one obstacle ahead in an otherwise open view counts as more open
  // than a case cluttered all around.
  double ahead = 1.0;
};

// Starting rules for the output tuning (the best of them is BOBYQA's start): the rule of the previous
// sessions, and two faster ones that keep the goal gain high in clutter.
std::vector<CaseRule> defaultRuleStarts();

// Starting rules from the static baseline tuned per density (`tuned`, sparsest first, the densities
// where it solved a training field): open end = the sparsest density's parameters; blocked end = the
// default start's, and then the densest density's.
std::vector<CaseRule> baselineRuleStarts(const std::vector<StaticParams>& tuned);

// How our library is built.
struct LibraryConfig {
  std::vector<double> densities = {0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40};
  int log_fields = 2;    // per density: logged GoTo runs the trainer learns the situations from
  // The logged GoTo's parameter settings; each is logged on the same log_fields fields per density.
  std::vector<StaticParams> log_params = {StaticParams{1.0, 1.0, 1.0, 0.3, 10}};
  // The trainer's options: MissionLab's cap of 10 cases; a case is created when the best match's
  // overall similarity is below create_other (0.95, ALGORITHMS §3's value for a successful case: with
  // the default 0.85 a few dozen runs make only 3 cases).
  casebase::TrainOptions train = defaultLibraryTraining();
  // The output tuning: fields per density of its objective, and objective evaluations (the starts,
  // then BOBYQA). 8 and 80 since 2026-12-25 (2 and 40 before: docs/experiments.md, experiment 1).
  int tune_fields = 8;
  int evals = 80;
  bool motion = false;   // tune the rule's `stuck` offsets too (15 values instead of 10)
  // Tune CaseRule::ahead too (one value more), from every starting rule as given and again with
  // ahead 0.5.
  bool tune_ahead = false;
  // The starting rules: by default the previous sessions' one alone (defaultRuleStarts() adds two
  // faster ones: better on the validation fields' improvements, but fewer solved at 0.25 and 0.35 —
  // docs/experiments.md, experiment 1).
  std::vector<CaseRule> starts = {CaseRule{}};
  // Experiments 1 and 5: add baselineRuleStarts() of the static baseline tuned for the same densities
  // to `starts` (the baseline is tuned first).
  bool baseline_starts = false;
};

void applyCaseRule(const CaseRule& rule, const runtime::CbrConfig& cbr, casebase::CaseLibrary& library);

struct BuiltLibrary {
  casebase::CaseLibrary library;
  casebase::TrainStats train;
  CaseRule rule;
  double cost = 0;            // tuning objective of the final rule (relative to the first starting rule's: 1)
  int tune_solved = 0, tune_fields = 0;
  int evaluations = 0;
  int starts = 0;             // starting rules evaluated before BOBYQA
};

// Logs GoTo runs (every setting of log_params) on training fields into casebase::CaseTrainer (the
// situations: case features), then tunes the rule's 10 values (15 with `motion`) with NLopt on other
// training fields: the starting rules are evaluated first, then BOBYQA runs from the best of them
// (objective: the mean over densities of tuningCost relative to the first starting rule's). Success is
// set to 1 for every case (the runtime then adapts a case's outputs by small random steps only).
Expected<BuiltLibrary> buildCbrLibrary(const CbrSetup& setup, const LibraryConfig& config, const Progress& progress);

// `given` when there is one (--cases), else ours from buildCbrLibrary; `built` says which.
Expected<BuiltLibrary> givenOrBuiltLibrary(const std::optional<casebase::CaseLibrary>& given, const CbrSetup& setup,
                                           const LibraryConfig& config, const Progress& progress, bool& built);

// Runs GoTo_CBR with `library` (or GoTo with `params`) on each world with the matching run seed.
Expected<std::vector<RunOutcome>> runCbrSystem(const casebase::CaseLibrary& library, const std::vector<sim::World>& worlds,
                                               const std::vector<std::uint64_t>& seeds, const CbrSetup& setup);
Expected<std::vector<RunOutcome>> runStaticSystem(const StaticParams& params, const std::vector<sim::World>& worlds,
                                                  const std::vector<std::uint64_t>& seeds, const CbrSetup& setup);

// A comparison of one system against the static baseline over the same runs.
struct Comparison {
  int solved = 0, static_solved = 0, common = 0;
  double distance = 0, static_distance = 0;  // means over the runs both solve (NaN when none)
  double steps = 0, static_steps = 0;
  double improvement_distance_pct = 0, improvement_steps_pct = 0;  // (static - system) / static * 100
};
Comparison compareRuns(const std::vector<RunOutcome>& system, const std::vector<RunOutcome>& baseline);

// The mean over blocks (densities) of compareRuns' improvements, counting only blocks with commonly
// solved runs (NaN when none has any): the headline statistic of experiments 1 and 5.
struct MeanImprovement {
  double distance_pct = 0, steps_pct = 0;
  int blocks = 0;  // blocks that counted
};
MeanImprovement meanImprovement(const std::vector<std::vector<RunOutcome>>& system,
                                const std::vector<std::vector<RunOutcome>>& baseline);

// A percentile-bootstrap interval of meanImprovement: each replicate redraws every block's fields
// with replacement (a field's two runs stay paired) and recomputes the statistic; the interval holds
// the central `level` of the replicates (a replicate where no block has common runs is dropped).
// It measures the test fields' sampling noise only: the tuned baseline and the library are fixed.
struct ImprovementInterval {
  double level = 0.95;
  double distance_lo = 0, distance_hi = 0, steps_lo = 0, steps_hi = 0;  // percent; NaN without replicates
  int replicates = 0;                                                    // that counted
};
ImprovementInterval bootstrapMeanImprovement(const std::vector<std::vector<RunOutcome>>& system,
                                             const std::vector<std::vector<RunOutcome>>& baseline, int replicates,
                                             std::uint64_t seed, double level = 0.95);
inline constexpr int kBootstrapReplicates = 2000;

// ---- experiment 1 (`cbr`) and experiment 5 (`casebase`) -------------------------------------------

struct CbrExpConfig {
  CbrSetup setup;
  std::vector<double> densities = {0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40};
  int runs = 40;                  // test fields per density
  StaticTuneConfig tune;
  LibraryConfig library;
  std::optional<casebase::CaseLibrary> cases;  // use this library instead of building ours
  std::string cases_name;                       // where it came from (for the markdown)
  // Run on validation fields instead of the test fields: training-range seeds no tuning uses
  // (cbrValidationSeed), for choosing how to build the library without looking at the test fields.
  bool validation = false;
  // Experiment 5: further libraries compared on the same fields (name, library).
  std::vector<std::pair<std::string, casebase::CaseLibrary>> others;
  Progress progress;
  Expected<void> validate() const;
};

struct CbrDensityResult {
  double density = 0;
  TunedStatic tuned;
  std::vector<RunOutcome> static_runs;
  std::vector<std::vector<RunOutcome>> system_runs;  // [0] ours, then CbrExpConfig::others
  std::vector<Comparison> comparisons;               // same order
  std::vector<ImprovementInterval> intervals;        // same order: 95 % bootstrap over this density's fields
};

struct CbrExpResult {
  BuiltLibrary library;           // ours (the rule and cost are unset when the library was given)
  bool built = false;
  std::vector<std::string> system_names;  // "CBR (ours)", then the others
  std::vector<CbrDensityResult> densities;
  // Per system: the mean over densities (with commonly solved runs) of the improvements, and the
  // total solved counts.
  std::vector<double> mean_improvement_distance_pct, mean_improvement_steps_pct;
  std::vector<ImprovementInterval> improvement_interval;  // 95 %, kBootstrapReplicates, per system
  std::vector<int> solved;
  int static_solved = 0;
  std::vector<bool> never_fewer;  // no density where the system solves fewer runs than static
};

Expected<CbrExpResult> runCbrExperiment(const CbrExpConfig& config);

Table cbrTable(const CbrExpResult& result, const CbrExpConfig& config);      // one row per (density, system)
Table cbrRunsTable(const CbrExpResult& result, const CbrExpConfig& config);  // one row per test run
std::string cbrSvg(const CbrExpResult& result, const CbrExpConfig& config);  // improvement vs density
std::string cbrMarkdown(const CbrExpResult& result, const CbrExpConfig& config, const std::string& command,
                        const std::string& title);
Table cbrLibraryTable(const casebase::CaseLibrary& library, const runtime::CbrConfig& cbr);

// ---- experiment 2 (`hospital`) --------------------------------------------------------------------

struct HospitalConfig {
  CbrSetup setup;
  // Five bands across the route, each homogeneous: x from band_from to band_to in equal widths.
  std::vector<double> band_densities = {0.10, 0.25, 0.05, 0.30, 0.15};
  double band_from = 10, band_to = 90;
  int worlds = 20;          // test worlds (seeds distinct from the training worlds)
  int train_worlds = 6;     // the static baseline is tuned on these
  int tune_evals = 30;
  LibraryConfig library;
  std::optional<casebase::CaseLibrary> cases;
  std::string cases_name;
  Progress progress;
  Expected<void> validate() const;
};

// The hospital-approach world of a seed: each band is a generateField of its density (obstacle
// centres inside the band), the start and goal clear zones kept free.
Expected<sim::World> hospitalWorld(const HospitalConfig& config, std::uint64_t seed);

struct HospitalResult {
  BuiltLibrary library;
  bool built = false;
  TunedStatic tuned;
  std::vector<std::uint64_t> seeds;
  std::vector<RunOutcome> static_runs, cbr_runs;
  Comparison comparison;
  ImprovementInterval interval;  // of comparison's improvements: 95 %, kBootstrapReplicates over the worlds
};

Expected<HospitalResult> runHospital(const HospitalConfig& config);
Table hospitalTable(const HospitalResult& result);  // one row per test world
std::string hospitalSvg(const HospitalResult& result, const HospitalConfig& config);  // world 1: both paths
std::string hospitalMarkdown(const HospitalResult& result, const HospitalConfig& config, const std::string& command);

}  // namespace mforge::experiments
