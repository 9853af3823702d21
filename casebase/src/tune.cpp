// Fine-tuning a case library in simulation (tune.hpp; docs/casebase.md "casebase tune").
#include "mforge/casebase/tune.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include <fmt/format.h>
#include <nlopt.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/goal_mission.hpp"
#include "mforge/runtime/cbr.hpp"
#include "mforge/sim/field.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/support/parallel.hpp"

namespace mforge::casebase {

namespace rt = mforge::runtime;

namespace {

Error usage(std::string m) { return Error{ErrorCode::kUsage, std::move(m), {}}; }

// One set of fields with their seeds, and the mission every run drives (all fields share start and
// goal, so one mission serves them all).
struct FieldSet {
  std::vector<sim::World> worlds;
  std::vector<std::uint64_t> seeds;
};

struct Setup {
  const TuneOptions& options;
  runtime::Mission mission;
  FieldSet train, held_out;
};

Expected<FieldSet> makeFields(const TuneOptions& o, std::uint64_t first_seed, int per_density) {
  FieldSet set;
  std::vector<double> densities;
  for (std::size_t d = 0; d < o.densities.size(); ++d)
    for (int i = 0; i < per_density; ++i) {
      densities.push_back(o.densities[d]);
      // Densities get disjoint seed ranges, so adding one leaves the others' fields as they were.
      set.seeds.push_back(first_seed + static_cast<std::uint64_t>(d) * 10'000ULL + static_cast<std::uint64_t>(i));
    }
  auto worlds = support::parallelMap<sim::World>(set.seeds.size(), o.jobs, [&](std::size_t k) {
    sim::FieldOptions fo;
    fo.density = densities[k];
    fo.width = o.width;
    fo.height = o.height;
    fo.start = sim::Vec2{5.0, o.height / 2.0};
    fo.goal = sim::Vec2{o.width - 5.0, o.height / 2.0};
    fo.seed = set.seeds[k];
    return sim::generateField(fo);
  });
  if (!worlds) return worlds.error();
  set.worlds = std::move(*worlds);
  return set;
}

// One GoTo_CBR run per field with the library (as `mforge casebase eval` runs it).
Expected<TuneScore> evaluate(const Setup& s, const CaseLibrary& lib, const FieldSet& fields) {
  sim::RunOptions base;
  base.max_steps = s.options.max_steps;
  base.mission_path = "<casebase tune>";
  if (lib.numRegions() != 0) base.cbr.features.num_regions = lib.numRegions();
  base.cbr_cases = toRuntimeCases(lib);
  struct Outcome {
    bool completed = false;
    std::int64_t steps = 0;
    double distance = 0.0;
  };
  auto runs = support::parallelMap<Outcome>(fields.worlds.size(), s.options.jobs, [&](std::size_t i) -> Expected<Outcome> {
    sim::RunOptions o = base;
    o.seed = fields.seeds[i];
    auto run = sim::runMission(s.mission, fields.worlds[i], o);
    if (!run) return run.error();
    return Outcome{run->completed, run->steps, run->distance};
  });
  if (!runs) return runs.error();
  TuneScore score;
  double steps = 0.0, distance = 0.0;
  for (const Outcome& run : *runs) {  // in field order, so the sums do not depend on the threads
    ++score.runs;
    if (run.completed) {
      ++score.solved;
      steps += static_cast<double>(run.steps);
      distance += run.distance;
    }
  }
  if (score.solved > 0) {
    score.mean_steps = steps / score.solved;
    score.mean_distance = distance / score.solved;
  }
  score.objective = static_cast<double>(score.runs - score.solved) +
                    score.mean_steps / (static_cast<double>(s.options.max_steps) + 1.0);
  return score;
}

// The optimisation variables: output k of case i, scaled to [0, 1] over the output's bounds.
struct Variable {
  std::size_t c;
  int k;
};

std::vector<Variable> variables(const CaseLibrary& lib) {
  std::vector<Variable> v;
  for (std::size_t c = 0; c < lib.cases.size(); ++c)
    for (int k : tunableOutputs()) v.push_back(Variable{c, k});
  return v;
}

double toUnit(double value, int k) {
  const rt::CbrOutputSpec& sp = rt::cbrOutputSpec(k);
  return std::clamp((value - sp.lo) / (sp.hi - sp.lo), 0.0, 1.0);
}

double fromUnit(double x, int k) {
  const rt::CbrOutputSpec& sp = rt::cbrOutputSpec(k);
  double v = sp.lo + std::clamp(x, 0.0, 1.0) * (sp.hi - sp.lo);
  if (sp.is_int) v = std::floor(v + 0.5);
  return std::clamp(v, sp.lo, sp.hi);
}

CaseLibrary decode(const CaseLibrary& lib, const std::vector<Variable>& vars, const std::vector<double>& x) {
  CaseLibrary out = lib;
  for (std::size_t i = 0; i < vars.size(); ++i)
    out.cases[vars[i].c].outputs[static_cast<std::size_t>(vars[i].k)].value = fromUnit(x[i], vars[i].k);
  return out;
}

// The objective as NLopt sees it, keeping the best point and counting the budget. A failed run stops
// the optimiser and is reported after it returns.
class Minimiser {
 public:
  Minimiser(const Setup& s, const CaseLibrary& lib, int budget, std::string label, const TuneProgress& progress)
      : s_(s), lib_(lib), vars_(variables(lib)), budget_(budget), label_(std::move(label)), progress_(progress) {}

  // Evaluates the untuned point, then lets NLopt search from it.
  Expected<void> run() {
    std::vector<double> x0(vars_.size());
    for (std::size_t i = 0; i < vars_.size(); ++i)
      x0[i] = toUnit(lib_.cases[vars_[i].c].outputs[static_cast<std::size_t>(vars_[i].k)].value, vars_[i].k);
    x0_ = x0;
    auto first = eval(x0);
    if (!first) return first.error();
    if (budget_ <= 1 || vars_.empty()) return {};
    const unsigned n = static_cast<unsigned>(vars_.size());
    nlopt_srand(s_.options.seed);  // BOBYQA and COBYLA draw nothing; pinned all the same
    nlopt_opt opt = nlopt_create(s_.options.algorithm == TuneAlgorithm::kBobyqa ? NLOPT_LN_BOBYQA : NLOPT_LN_COBYLA, n);
    std::vector<double> lo(n, 0.0), hi(n, 1.0), step(n, s_.options.initial_step), x = x0;
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_initial_step(opt, step.data());
    nlopt_set_min_objective(opt, &Minimiser::trampoline, this);
    // NLopt's own first call is at x0, which is answered from memory: budget_ evaluations in all.
    nlopt_set_maxeval(opt, budget_);
    double value = 0.0;
    nlopt_optimize(opt, x.data(), &value);  // its result code does not matter: the best point is kept
    nlopt_destroy(opt);
    if (error_) return *error_;
    return {};
  }

  CaseLibrary best() const { return at(best_x_); }
  const TuneScore& bestScore() const { return best_score_; }
  const TuneScore& firstScore() const { return first_score_; }
  int evaluations() const { return evaluations_; }

 private:
  // The untuned point is the library itself (scaling there and back could move a value by an ulp).
  CaseLibrary at(const std::vector<double>& x) const { return x == x0_ ? lib_ : decode(lib_, vars_, x); }

  Expected<double> eval(const std::vector<double>& x) {
    if (evaluations_ > 0 && x == x0_) return first_score_.objective;
    auto score = evaluate(s_, at(x), s_.train);
    if (!score) return score.error();
    ++evaluations_;
    if (evaluations_ == 1) first_score_ = *score;
    if (evaluations_ == 1 || score->objective < best_score_.objective) {  // strict: the first of equals is kept
      best_score_ = *score;
      best_x_ = x;
      if (evaluations_ > 1) note("improved");
    }
    if (evaluations_ % 10 == 0 || evaluations_ == budget_) note("");
    return score->objective;
  }

  void note(const char* what) const {
    if (!progress_) return;
    progress_(fmt::format("  {}: evaluation {}/{}{}{}: best objective {:.4f} (solved {}/{}, mean steps {:.1f})", label_,
                          evaluations_, budget_, *what ? ", " : "", what, best_score_.objective, best_score_.solved,
                          best_score_.runs, best_score_.mean_steps));
  }

  static double trampoline(unsigned n, const double* x, double*, void* data) {
    auto* self = static_cast<Minimiser*>(data);
    if (self->error_ || self->evaluations_ >= self->budget_) return self->best_score_.objective;
    auto v = self->eval(std::vector<double>(x, x + n));
    if (!v) {
      self->error_ = v.error();
      return HUGE_VAL;
    }
    return *v;
  }

  const Setup& s_;
  CaseLibrary lib_;
  std::vector<Variable> vars_;
  int budget_;
  std::string label_;
  const TuneProgress& progress_;
  std::vector<double> x0_, best_x_;
  TuneScore first_score_, best_score_;
  int evaluations_ = 0;
  std::optional<Error> error_;
};

std::string scoreCells(const TuneScore& s) {
  return fmt::format("{},{},{:.4f},{:.4f}", s.runs, s.solved, s.mean_steps, s.mean_distance);
}

}  // namespace

Expected<void> TuneOptions::validate() const {
  if (densities.empty() || densities.size() > 100) return usage("--density: give 1 to 100 densities");
  for (double d : densities)
    if (!std::isfinite(d) || d < 0.0 || d > 0.5) return usage(fmt::format("--density {} is not in [0, 0.5]", d));
  if (fields < 1 || fields > 10000) return usage("--fields must lie in [1, 10000]");
  if (held_out < 0 || held_out > 100000) return usage("--held-out must lie in [0, 100000]");
  if (evals < 1 || evals > 1000000) return usage("--evals must lie in [1, 1000000]");
  if (!(initial_step > 0.0 && initial_step <= 0.5)) return usage("the initial step must lie in (0, 0.5]");
  if (max_steps < 1 || max_steps > 100'000'000) return usage("--max-steps must lie in [1, 100000000]");
  if (!(width >= 20.0 && width <= 10000.0 && height >= 10.0 && height <= 10000.0))
    return usage("the field size must be at least 20 x 10 m and at most 10000 m a side");
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (keep[i] < 1) return usage(fmt::format("--keep {} is not a size (at least 1)", keep[i]));
    if (i > 0 && keep[i] >= keep[i - 1]) return usage("--keep sizes must decrease (e.g. --keep 6 3 1)");
  }
  return {};
}

std::vector<int> tunableOutputs() {
  std::vector<int> k;
  for (int i = 0; i < rt::kCbrOutputs; ++i)
    if (rt::cbrOutputSpec(i).hi > rt::cbrOutputSpec(i).lo) k.push_back(i);
  return k;
}

CaseLibrary keepMostUsed(const CaseLibrary& lib, int k) {
  std::vector<std::size_t> order(lib.cases.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const Case& x = lib.cases[a];
    const Case& y = lib.cases[b];
    return x.uses != y.uses ? x.uses > y.uses : x.activation > y.activation;
  });
  order.resize(std::min(order.size(), static_cast<std::size_t>(std::max(k, 0))));
  std::sort(order.begin(), order.end());
  CaseLibrary out;
  out.modifiable = lib.modifiable;
  for (std::size_t i : order) out.cases.push_back(lib.cases[i]);
  return out;
}

std::string goToCbrMissionCdl(double goal_x, double goal_y) {
  cdl::GoalMission m;
  m.assemblage = "GoTo_CBR";
  m.goal_x = goal_x;
  m.goal_y = goal_y;
  m.tolerance = 1.0;
  m.parameters = {{"avoid_obstacle_safety_margin", "0.5"}};
  m.robot = "evalRobot";
  return cdl::goalMissionCdl(m);
}

Expected<TuneResult> tune(const CaseLibrary& start, const TuneOptions& options, const TuneProgress& progress) {
  if (auto v = options.validate(); !v) return v.error();
  if (start.cases.empty()) return usage("the library has no case to tune");
  if (!options.keep.empty() && options.keep.front() >= static_cast<int>(start.cases.size()))
    return usage(fmt::format("--keep {} is not smaller than the library's {} case(s)", options.keep.front(),
                             start.cases.size()));
  if (auto v = validate(start); !v) return v.error();
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  auto mission = cdl::loadMissionText(goToCbrMissionCdl(options.width - 5.0, options.height / 2.0), "<casebase tune mission>");
  if (!mission) return mission.error();
  Setup s{options, std::move(mission->mission), {}, {}};
  auto train = makeFields(options, options.seed, options.fields);
  if (!train) return train.error();
  s.train = std::move(*train);
  auto held = makeFields(options, options.seed + kHeldOutSeedOffset, options.held_out);
  if (!held) return held.error();
  s.held_out = std::move(*held);

  TuneResult result;
  // Tuning starts from the outputs clipped into their bounds (the runtime clips them when it applies a
  // case), so the untuned row is the optimiser's first point.
  CaseLibrary current = start;
  for (Case& c : current.cases)
    for (int k : tunableOutputs()) {
      const rt::CbrOutputSpec& sp = rt::cbrOutputSpec(k);
      double& v = c.outputs[static_cast<std::size_t>(k)].value;
      v = std::clamp(sp.is_int ? std::floor(v + 0.5) : v, sp.lo, sp.hi);
    }
  std::vector<int> sizes = {static_cast<int>(current.cases.size())};
  sizes.insert(sizes.end(), options.keep.begin(), options.keep.end());
  for (int size : sizes) {
    if (size < static_cast<int>(current.cases.size())) current = keepMostUsed(current, size);
    std::string label = fmt::format("{} case(s)", size);
    say(fmt::format("tune {}: {} variable(s), {} training run(s) per evaluation, {} evaluation(s) ({})", label,
                    variables(current).size(), s.train.worlds.size(), options.evals,
                    options.algorithm == TuneAlgorithm::kBobyqa ? "BOBYQA" : "COBYLA"));
    Minimiser m(s, current, options.evals, label, progress);
    if (auto r = m.run(); !r) return r.error();
    TuneRow untuned{size, false, 0, m.firstScore(), {}};
    TuneRow tuned{size, true, m.evaluations(), m.bestScore(), {}};
    CaseLibrary best = m.best();
    auto h0 = evaluate(s, current, s.held_out);
    if (!h0) return h0.error();
    auto h1 = evaluate(s, best, s.held_out);
    if (!h1) return h1.error();
    untuned.held_out = *h0;
    tuned.held_out = *h1;
    for (const TuneRow& r : {untuned, tuned})
      say(fmt::format("{} {}: train solved {}/{} (objective {:.4f}), held-out solved {}/{}, mean steps {:.1f}, mean "
                      "distance {:.2f} m",
                      label, r.tuned ? "tuned" : "untuned", r.train.solved, r.train.runs, r.train.objective,
                      r.held_out.solved, r.held_out.runs, r.held_out.mean_steps, r.held_out.mean_distance));
    result.rows.push_back(untuned);
    result.rows.push_back(tuned);
    current = std::move(best);
  }
  result.library = std::move(current);
  return result;
}

std::string tuneCsv(const TuneResult& result) {
  std::string s =
      "cases,tuned,evaluations,train_runs,train_solved,train_mean_steps,train_mean_distance,train_objective,"
      "held_out_runs,held_out_solved,held_out_mean_steps,held_out_mean_distance\n";
  for (const TuneRow& r : result.rows)
    s += fmt::format("{},{},{},{},{:.6f},{}\n", r.cases, r.tuned ? 1 : 0, r.evaluations, scoreCells(r.train),
                     r.train.objective, scoreCells(r.held_out));
  return s;
}

std::string tuneMarkdown(const TuneResult& result, const TuneOptions& o, const std::string& command) {
  std::string densities;
  for (double d : o.densities) densities += fmt::format("{}{}", densities.empty() ? "" : ", ", d);
  std::string s = fmt::format(
      "# Case library size vs performance (`mforge casebase tune`)\n\n"
      "GoTo_CBR on generated {}x{} m fields of density {} (start (5, {}), goal ({}, {}), at most {} steps): "
      "{} training field(s) and {} held-out field(s) per density. Tuning: {} with {} evaluation(s) per library "
      "size; objective = unsolved runs + mean steps / (max steps + 1) on the training fields. Mean steps and "
      "distance are over the solved runs.\n\n"
      "| cases | library | evaluations | train solved | train objective | held-out solved | held-out mean steps | "
      "held-out mean distance (m) |\n"
      "|---|---|---|---|---|---|---|---|\n",
      o.width, o.height, densities, o.height / 2.0, o.width - 5.0, o.height / 2.0, o.max_steps,
      o.fields, o.held_out, o.algorithm == TuneAlgorithm::kBobyqa ? "BOBYQA" : "COBYLA", o.evals);
  auto pct = [](const TuneScore& sc) { return sc.runs ? 100.0 * sc.solved / sc.runs : 0.0; };
  for (const TuneRow& r : result.rows)
    s += fmt::format("| {} | {} | {} | {}/{} | {:.4f} | {}/{} ({:.0f} %) | {} | {} |\n", r.cases,
                     r.tuned ? "tuned" : "untuned", r.evaluations, r.train.solved, r.train.runs, r.train.objective,
                     r.held_out.solved, r.held_out.runs, pct(r.held_out),
                     r.held_out.solved ? fmt::format("{:.1f}", r.held_out.mean_steps) : "–",
                     r.held_out.solved ? fmt::format("{:.2f}", r.held_out.mean_distance) : "–");
  s += fmt::format("\nRegenerate:\n\n```\n{}\n```\n", command);
  return s;
}

}  // namespace mforge::casebase
