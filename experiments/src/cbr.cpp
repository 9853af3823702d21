// Experiment 1 (`mforge experiment cbr`) and the machinery the CBR experiments share (cbr.hpp).
#include "mforge/experiments/cbr.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include <fmt/format.h>
#include <nlopt.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/goal_mission.hpp"
#include "mforge/experiments/svg_plot.hpp"
#include "mforge/runtime/cbr.hpp"
#include "mforge/sim/field.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/support/format.hpp"
#include "mforge/support/parallel.hpp"
#include "mforge/support/splitmix.hpp"

namespace mforge::experiments {

namespace rt = mforge::runtime;

namespace {

double nan() { return std::numeric_limits<double>::quiet_NaN(); }

Error usage(const std::string& what, std::string m) { return Error{ErrorCode::kUsage, what + ": " + std::move(m), {}}; }

// The route and the DRIVE settings both missions share (bench/missions/goto.cdl's shape).
std::string missionCdl(const std::string& title, std::vector<std::pair<std::string, std::string>> parameters,
                       const std::string& assemblage, const CbrSetup& setup) {
  cdl::GoalMission m;
  m.comment = "mforge experiment: " + title;
  m.assemblage = assemblage;
  m.goal_x = setup.goal.x;
  m.goal_y = setup.goal.y;
  m.tolerance = setup.goal_tolerance;
  m.parameters = std::move(parameters);
  m.parameters.emplace_back("avoid_obstacle_safety_margin", "0.5");
  return cdl::goalMissionCdl(m);
}

Expected<runtime::Mission> loadMission(const std::string& text, const std::string& name) {
  auto loaded = cdl::loadMissionText(text, name);
  if (!loaded) return loaded.error();
  return std::move(loaded->mission);
}

RunOutcome outcomeOf(const sim::RunSummary& s, sim::Vec2 goal) {
  double remaining = 0;
  if (!s.robots.empty() && !s.robots[0].trajectory.points.empty()) {
    const sim::Vec2 p = s.robots[0].trajectory.points.back();
    remaining = std::hypot(goal.x - p.x, goal.y - p.y);
  }
  return {s.completed, s.steps, s.distance, remaining};
}

// Parameters <-> the unit cube NLopt searches (persistence rounded to whole cycles).
constexpr int kParams = 5;
// Applies `map(value, lo, hi)` to each of the five parameters, into u[0..4].
template <class Map>
void mapParams(const StaticParams& p, const ParamBounds& b, double* u, Map map) {
  u[0] = map(p.goal_gain, b.goal_lo, b.goal_hi);
  u[1] = map(p.obstacle_gain, b.obstacle_lo, b.obstacle_hi);
  u[2] = map(p.sphere, b.sphere_lo, b.sphere_hi);
  u[3] = map(p.wander_gain, b.wander_lo, b.wander_hi);
  u[4] = map(static_cast<double>(p.persistence), b.persistence_lo, b.persistence_hi);
}
void toUnit(const StaticParams& p, const ParamBounds& b, double* u) {
  mapParams(p, b, u, [](double v, double lo, double hi) { return std::clamp((v - lo) / (hi - lo), 0.0, 1.0); });
}
StaticParams fromUnit(const double* u, const ParamBounds& b) {
  auto v = [](double x, double lo, double hi) { return lo + std::clamp(x, 0.0, 1.0) * (hi - lo); };
  // Values are rounded to 4 decimals (what a case file and the runtime's board hold), so the tuned
  // parameters print exactly as they ran.
  auto r4 = [](double x) { return std::round(x * 10000.0) / 10000.0; };
  StaticParams p;
  p.goal_gain = r4(v(u[0], b.goal_lo, b.goal_hi));
  p.obstacle_gain = r4(v(u[1], b.obstacle_lo, b.obstacle_hi));
  p.sphere = r4(v(u[2], b.sphere_lo, b.sphere_hi));
  p.wander_gain = r4(v(u[3], b.wander_lo, b.wander_hi));
  p.persistence = static_cast<int>(std::lround(v(u[4], b.persistence_lo, b.persistence_hi)));
  return p;
}

// A budgeted, bounded BOBYQA minimisation on the unit cube that remembers the best point it saw (the
// objective is piecewise constant, so NLopt's own stopping point is not necessarily the best).
// `starts` are evaluated first; BOBYQA starts from the best of them with the remaining budget.
struct Minimiser {
  std::function<Expected<double>(const std::vector<double>&)> f;
  std::vector<double> best_x;
  double best = HUGE_VAL;
  int evaluations = 0, budget = 0;
  std::optional<Error> error;

  Expected<double> eval(const std::vector<double>& x) {
    ++evaluations;
    auto v = f(x);
    if (!v) return v.error();
    if (*v < best) {  // strict: the first of equal points is kept
      best = *v;
      best_x = x;
    }
    return *v;
  }

  static double trampoline(unsigned n, const double* x, double*, void* data) {
    auto* self = static_cast<Minimiser*>(data);
    if (self->error || self->evaluations >= self->budget) return self->best;
    auto v = self->eval(std::vector<double>(x, x + n));
    if (!v) {
      self->error = v.error();
      return HUGE_VAL;
    }
    return *v;
  }

  Expected<void> run(const std::vector<std::vector<double>>& starts, int total_budget) {
    budget = total_budget;
    for (const auto& s : starts) {
      if (evaluations >= budget) break;
      if (auto v = eval(s); !v) return v.error();
    }
    const unsigned n = static_cast<unsigned>(best_x.size());
    if (evaluations >= budget || n == 0) return {};
    nlopt_opt opt = nlopt_create(NLOPT_LN_BOBYQA, n);
    std::vector<double> lo(n, 0.0), hi(n, 1.0), step(n, 0.15), x = best_x;
    for (unsigned i = 0; i < n; ++i) x[i] = std::clamp(x[i], 0.0, 1.0);
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_initial_step(opt, step.data());
    nlopt_set_min_objective(opt, &Minimiser::trampoline, this);
    nlopt_set_maxeval(opt, budget - evaluations);
    double value = 0;
    nlopt_optimize(opt, x.data(), &value);  // its result code does not matter: best_x is kept
    nlopt_destroy(opt);
    if (error) return *error;
    return {};
  }
};

// The rule's stuck offsets <-> the unit cube: [-range / 2, range / 2] of each parameter's range.
void offsetToUnit(const StaticParams& p, const ParamBounds& b, double* u) {
  mapParams(p, b, u, [](double v, double lo, double hi) { return std::clamp(0.5 + v / (hi - lo), 0.0, 1.0); });
}
StaticParams offsetFromUnit(const double* u, const ParamBounds& b) {
  auto v = [](double x, double lo, double hi) {
    return std::round((std::clamp(x, 0.0, 1.0) - 0.5) * (hi - lo) * 10000.0) / 10000.0;
  };
  StaticParams p;
  p.goal_gain = v(u[0], b.goal_lo, b.goal_hi);
  p.obstacle_gain = v(u[1], b.obstacle_lo, b.obstacle_hi);
  p.sphere = v(u[2], b.sphere_lo, b.sphere_hi);
  p.wander_gain = v(u[3], b.wander_lo, b.wander_hi);
  p.persistence =
      static_cast<int>(std::lround((std::clamp(u[4], 0.0, 1.0) - 0.5) * (b.persistence_hi - b.persistence_lo)));
  return p;
}

const ParamBounds kBounds;

}  // namespace

Expected<void> CbrSetup::validate() const {
  if (!(width >= 10 && height >= 10 && width <= 10000 && height <= 10000)) return usage("cbr", "field size must be in [10, 10000] m");
  if (max_steps < 1 || max_steps > 10'000'000) return usage("cbr", "--max-steps must be in [1, 10000000]");
  if (!(goal_tolerance > 0)) return usage("cbr", "goal tolerance must be positive");
  return {};
}

std::uint64_t cbrFieldSeed(const CbrSetup& setup, FieldUse use, int density_index, int k) {
  return setup.seed + static_cast<std::uint64_t>(use) * 1'000'000ULL + static_cast<std::uint64_t>(density_index) * 10'000ULL +
         static_cast<std::uint64_t>(k);
}

std::uint64_t cbrValidationSeed(const CbrSetup& setup, int density_index, int k) {
  return cbrFieldSeed(setup, FieldUse::kTrain, density_index, 5000 + k);
}

Expected<sim::World> cbrField(const CbrSetup& setup, double density, std::uint64_t seed) {
  sim::FieldOptions fo;
  fo.density = density;
  fo.width = setup.width;
  fo.height = setup.height;
  fo.seed = seed;
  fo.radius_min = setup.radius_min;
  fo.radius_max = setup.radius_max;
  fo.start = setup.start;
  fo.goal = setup.goal;
  return sim::generateField(fo);
}

Expected<std::vector<sim::World>> cbrFields(const CbrSetup& setup, const std::vector<double>& densities,
                                            const std::vector<std::uint64_t>& seeds) {
  if (densities.size() != seeds.size())
    return Error{ErrorCode::kInternal, "cbrFields: one density per seed", {}};
  return support::parallelMap<sim::World>(seeds.size(), setup.jobs,
                                          [&](std::size_t i) { return cbrField(setup, densities[i], seeds[i]); });
}

std::string cbrGotoMissionCdl(const StaticParams& p, const CbrSetup& setup) {
  return missionCdl("GoTo with static parameters",
                    {{"move_to_location_gain", formatDouble(p.goal_gain)},
                     {"wander_gain", formatDouble(p.wander_gain)},
                     {"persistence", std::to_string(p.persistence)},
                     {"avoid_obstacle_gain", formatDouble(p.obstacle_gain)},
                     {"avoid_obstacle_sphere", formatDouble(p.sphere)}},
                    "GoTo", setup);
}

std::string cbrCaseMissionCdl(const CbrSetup& setup) { return missionCdl("GoTo_CBR", {}, "GoTo_CBR", setup); }

double tuningCost(const std::vector<RunOutcome>& runs, std::int64_t max_steps, double route_length) {
  if (runs.empty()) return 0;
  const double budget = static_cast<double>(max_steps), route = route_length > 0 ? route_length : 1.0;
  double sum = 0;
  for (const RunOutcome& r : runs) sum += r.solved ? static_cast<double>(r.steps) : budget * (2.0 + r.remaining / route);
  return sum / static_cast<double>(runs.size());
}

namespace {
double routeLength(const CbrSetup& s) { return std::hypot(s.goal.x - s.start.x, s.goal.y - s.start.y); }
}  // namespace

namespace {

// One run per world (run seed seeds[i]), on up to `jobs` threads; outcomes in world order.
Expected<std::vector<RunOutcome>> runMissionOn(const runtime::Mission& mission, const sim::RunOptions& base,
                                               const std::vector<sim::World>& worlds,
                                               const std::vector<std::uint64_t>& seeds, sim::Vec2 goal, unsigned jobs) {
  return support::parallelMap<RunOutcome>(worlds.size(), jobs, [&](std::size_t i) -> Expected<RunOutcome> {
    sim::RunOptions ro = base;
    ro.seed = seeds[i];
    auto run = sim::runMission(mission, worlds[i], ro);
    if (!run) return run.error();
    return outcomeOf(*run, goal);
  });
}

}  // namespace

Expected<std::vector<RunOutcome>> runStaticSystem(const StaticParams& params, const std::vector<sim::World>& worlds,
                                                  const std::vector<std::uint64_t>& seeds, const CbrSetup& setup) {
  auto mission = loadMission(cbrGotoMissionCdl(params, setup), "<cbr experiment: GoTo>");
  if (!mission) return mission.error();
  sim::RunOptions ro;
  ro.max_steps = setup.max_steps;
  return runMissionOn(*mission, ro, worlds, seeds, setup.goal, setup.jobs);
}

Expected<std::vector<RunOutcome>> runCbrSystem(const casebase::CaseLibrary& library, const std::vector<sim::World>& worlds,
                                               const std::vector<std::uint64_t>& seeds, const CbrSetup& setup) {
  auto mission = loadMission(cbrCaseMissionCdl(setup), "<cbr experiment: GoTo_CBR>");
  if (!mission) return mission.error();
  sim::RunOptions ro;
  ro.max_steps = setup.max_steps;
  if (library.numRegions() != 0) ro.cbr.features.num_regions = library.numRegions();
  ro.cbr_cases = casebase::toRuntimeCases(library);
  return runMissionOn(*mission, ro, worlds, seeds, setup.goal, setup.jobs);
}

Expected<TunedStatic> tuneStatic(const std::vector<sim::World>& fields, const std::vector<std::uint64_t>& run_seeds,
                                 const CbrSetup& setup, const StaticTuneConfig& config) {
  Minimiser m;
  m.f = [&](const std::vector<double>& u) -> Expected<double> {
    auto runs = runStaticSystem(fromUnit(u.data(), kBounds), fields, run_seeds, setup);
    if (!runs) return runs.error();
    return tuningCost(*runs, setup.max_steps, routeLength(setup));
  };
  // Five guesses a person would try, from fast and bold (the first) through the LM experiment's GoTo
  // to cautious and ever noisier ones for dense fields.
  std::vector<std::vector<double>> starts;
  for (const StaticParams& p : {StaticParams{1.5, 1.5, 1.0, 0.2, 10}, StaticParams{1.0, 1.0, 1.0, 0.3, 10},
                                StaticParams{1.0, 2.0, 2.0, 0.8, 20}, StaticParams{1.2, 2.5, 1.5, 1.2, 30},
                                StaticParams{0.8, 3.0, 3.0, 1.5, 40}}) {
    std::vector<double> u(kParams);
    toUnit(p, kBounds, u.data());
    starts.push_back(u);
  }
  if (auto r = m.run(starts, config.evals); !r) return r.error();
  TunedStatic t;
  t.params = fromUnit(m.best_x.data(), kBounds);
  t.evaluations = m.evaluations;
  auto runs = runStaticSystem(t.params, fields, run_seeds, setup);
  if (!runs) return runs.error();
  t.cost = tuningCost(*runs, setup.max_steps, routeLength(setup));
  t.train_fields = static_cast<int>(runs->size());
  for (const RunOutcome& r : *runs) t.train_solved += r.solved;
  return t;
}

namespace {

// A case's traversability per region, as the runtime's controller computes it; returns the regions.
int caseTraversability(const casebase::Case& c, const runtime::CbrConfig& cbr, double* f) {
  rt::CbrSpatial s;
  s.goal_distance = c.goal_distance.value;
  s.num_regions = static_cast<int>(std::min<std::size_t>(c.regions.size(), rt::kCbrMaxRegions));
  for (int j = 0; j < s.num_regions; ++j) {
    s.density[j] = c.regions[static_cast<std::size_t>(j)].density.value;
    s.distance[j] = c.regions[static_cast<std::size_t>(j)].distance.value;
  }
  for (int j = 0; j < rt::kCbrMaxRegions; ++j) f[j] = 1.0;
  rt::cbrTraversability(s, cbr.d_min, cbr.d_max, f);
  return s.num_regions;
}

}  // namespace

std::vector<CaseRule> baselineRuleStarts(const std::vector<StaticParams>& tuned) {
  if (tuned.empty()) return {};
  // The open end from the sparsest density's tuned GoTo (the best static setting where it is open),
  // once with the default start's blocked end and once with the densest density's tuned GoTo.
  const CaseRule reference;
  std::vector<CaseRule> starts = {CaseRule{tuned.front(), reference.blocked, {}}};
  if (tuned.size() > 1) starts.push_back(CaseRule{tuned.front(), tuned.back(), {}});
  return starts;
}

std::vector<CaseRule> defaultRuleStarts() {
  // The previous sessions' starting rule first (it sets the tuning objective's reference), then two
  // that keep the goal pull at its bound in clutter (speed: DRIVE's speed is base_vel times the summed
  // vector, and the goal vector is the part that points ahead), one with a wider, noisier blocked end.
  return {CaseRule{}, CaseRule{{1.5, 1.5, 1.0, 0.0, 10}, {1.5, 2.0, 1.0, 0.5, 15}, {}},
          CaseRule{{1.5, 1.5, 0.7, 0.1, 10}, {1.5, 2.0, 2.0, 1.0, 25}, {}}};
}

void applyCaseRule(const CaseRule& rule, const runtime::CbrConfig& cbr, casebase::CaseLibrary& library) {
  for (casebase::Case& c : library.cases) {
    double f[rt::kCbrMaxRegions];
    const int regions = caseTraversability(c, cbr, f);
    double mean = 0.0;
    for (int j = 0; j < regions; ++j) mean += std::clamp(f[j], 0.0, 1.0);
    mean = regions > 0 ? mean / regions : 1.0;
    // toward the goal, and with ahead < 1 the whole view (ahead = 1 gives F0 exactly)
    const double t = std::clamp(rule.ahead * std::clamp(f[0], 0.0, 1.0) + (1.0 - rule.ahead) * mean, 0.0, 1.0);
    const double still = 1.0 - std::clamp(c.long_term.value, 0.0, 1.0);  // how little the robot moved
    auto mix = [&](double open, double blocked, double stuck) {
      return std::round((blocked + t * (open - blocked) + still * stuck) * 10000.0) / 10000.0;
    };
    const CaseRule& r = rule;
    c.outputs[rt::kCbrMoveToGoalGain].value = mix(r.open.goal_gain, r.blocked.goal_gain, r.stuck.goal_gain);
    c.outputs[rt::kCbrObstacleGain].value = mix(r.open.obstacle_gain, r.blocked.obstacle_gain, r.stuck.obstacle_gain);
    c.outputs[rt::kCbrObstacleSphere].value = mix(r.open.sphere, r.blocked.sphere, r.stuck.sphere);
    c.outputs[rt::kCbrNoiseGain].value = mix(r.open.wander_gain, r.blocked.wander_gain, r.stuck.wander_gain);
    c.outputs[rt::kCbrNoisePersistence].value = std::round(rule.blocked.persistence +
                                                           t * (rule.open.persistence - rule.blocked.persistence) +
                                                           still * rule.stuck.persistence);
    for (auto& o : c.outputs) {
      o.has_adaptation = false;
      o.adaptation = 0;
    }
    c.success = 1.0;
    c.improvement = 0.0;
  }
}

namespace {

// A recorder that feeds every cycle of a run straight into the trainer (what `mforge run --log
// --log-obstacles` followed by `casebase train` does, without the file).
class TrainerFeed : public sim::RunIoRecorder {
 public:
  TrainerFeed(casebase::CaseTrainer& trainer, sim::Vec2 goal) : trainer_(trainer), goal_(goal) {}
  void robot(int, const std::string&, const runtime::ExecutorConfig&) override {}
  void cycle(int index, const runtime::SensorFrame& frame, const runtime::Command&, bool) override {
    if (!frame.has_pose) return;
    trainer_.record(index, rt::Vec2(frame.pose.x, frame.pose.y), frame.pose.heading_deg, rt::Vec2(goal_.x, goal_.y),
                    frame.obstacles, frame.has_obstacles ? frame.num_obstacles : 0);
  }

 private:
  casebase::CaseTrainer& trainer_;
  sim::Vec2 goal_;
};

}  // namespace

casebase::TrainOptions defaultLibraryTraining() {
  casebase::TrainOptions t;
  t.max_cases = 10;
  t.create_other = 0.95;
  return t;
}

Expected<BuiltLibrary> buildCbrLibrary(const CbrSetup& setup, const LibraryConfig& config, const Progress& progress) {
  if (auto v = setup.validate(); !v) return v.error();
  if (config.densities.empty() || config.log_params.empty() || config.log_fields < 1 || config.tune_fields < 1 ||
      config.evals < 1)
    return usage("cbr library", "needs densities, at least one log and one tuning field, one evaluation and one case");
  // 1. The situations: GoTo runs on training fields, every cycle fed to the trainer.
  if (auto v = config.train.validate(); !v) return v.error();
  casebase::CaseTrainer trainer(config.train, casebase::CaseLibrary{});
  for (const StaticParams& logged : config.log_params) {
    auto mission = loadMission(cbrGotoMissionCdl(logged, setup), "<cbr library: logged GoTo>");
    if (!mission) return mission.error();
    for (std::size_t di = 0; di < config.densities.size(); ++di) {
      for (int k = 0; k < config.log_fields; ++k) {
        // Training seeds past the tuning fields' (k >= 1000), so the logged fields are fields of their own.
        std::uint64_t seed = cbrFieldSeed(setup, FieldUse::kTrain, static_cast<int>(di), 1000 + k);
        auto world = cbrField(setup, config.densities[di], seed);
        if (!world) return world.error();
        TrainerFeed feed(trainer, setup.goal);
        sim::RunOptions ro;
        ro.seed = seed;
        ro.max_steps = setup.max_steps;
        ro.record_io = &feed;
        trainer.beginRun(1);
        auto run = sim::runMission(*mission, *world, ro);
        if (!run) return run.error();
        trainer.endRun();
      }
    }
  }
  BuiltLibrary built;
  built.train = trainer.stats();
  built.library = trainer.library();
  if (progress)
    progress(fmt::format("cbr library: {} logged runs, {} records, {} cases ({} created, {} forgotten)",
                         built.train.logs, built.train.used, built.library.cases.size(), built.train.created,
                         built.train.forgotten));

  // 2. The outputs: the rule's 10 values, tuned on training fields of every density.
  std::vector<double> field_densities;
  std::vector<std::uint64_t> seeds;
  for (std::size_t di = 0; di < config.densities.size(); ++di)
    for (int k = 0; k < config.tune_fields; ++k) {
      field_densities.push_back(config.densities[di]);
      seeds.push_back(cbrFieldSeed(setup, FieldUse::kTrain, static_cast<int>(di), 2000 + k));
    }
  auto generated = cbrFields(setup, field_densities, seeds);
  if (!generated) return generated.error();
  const std::vector<sim::World>& fields = *generated;
  const rt::CbrConfig cbr;
  // The search space: open and blocked on the unit cube of the bounds, and with `motion` the stuck
  // offsets on the unit cube of [-range / 2, range / 2] (0.5 is no offset).
  // With `tune_ahead`, the last value is CaseRule::ahead itself (already on [0, 1]).
  const std::size_t ahead_at = static_cast<std::size_t>((config.motion ? 3 : 2) * kParams);
  auto ruleOf = [&](const std::vector<double>& u) {
    CaseRule r;
    r.open = fromUnit(u.data(), kBounds);
    r.blocked = fromUnit(u.data() + kParams, kBounds);
    if (config.motion) r.stuck = offsetFromUnit(u.data() + 2 * kParams, kBounds);
    if (config.tune_ahead) r.ahead = u[ahead_at];
    return r;
  };
  auto unitOf = [&](const CaseRule& r) {
    std::vector<double> u(ahead_at + (config.tune_ahead ? 1 : 0));
    toUnit(r.open, kBounds, u.data());
    toUnit(r.blocked, kBounds, u.data() + kParams);
    if (config.motion) offsetToUnit(r.stuck, kBounds, u.data() + 2 * kParams);
    if (config.tune_ahead) u[ahead_at] = std::clamp(r.ahead, 0.0, 1.0);
    return u;
  };
  // The objective weighs every density alike: the mean over densities of the cost relative to the
  // starting rule's cost at that density (pooled, the failures of the dense fields would drown what
  // the open fields gain from a faster rule).
  const std::size_t per = static_cast<std::size_t>(config.tune_fields);
  std::vector<double> reference;
  auto relative = [&](const std::vector<RunOutcome>& runs) {
    double sum = 0;
    const bool first = reference.empty();
    for (std::size_t di = 0; di < config.densities.size(); ++di) {
      std::vector<RunOutcome> block(runs.begin() + static_cast<std::ptrdiff_t>(di * per),
                                    runs.begin() + static_cast<std::ptrdiff_t>((di + 1) * per));
      double c = tuningCost(block, setup.max_steps, routeLength(setup));
      if (first) reference.push_back(c > 0 ? c : 1.0);
      sum += c / reference[di];
    }
    return sum / static_cast<double>(config.densities.size());
  };
  Minimiser m;
  m.f = [&](const std::vector<double>& u) -> Expected<double> {
    casebase::CaseLibrary lib = built.library;
    applyCaseRule(ruleOf(u), cbr, lib);
    auto runs = runCbrSystem(lib, fields, seeds, setup);
    if (!runs) return runs.error();
    double cost = relative(*runs);
    if (progress && m.evaluations % 10 == 0)
      progress(fmt::format("cbr library: tuning evaluation {}/{}, best relative cost {:.3f}", m.evaluations, config.evals,
                           std::min(cost, m.best)));
    return cost;
  };
  std::vector<std::vector<double>> starts;
  std::vector<CaseRule> rules = config.starts.empty() ? std::vector<CaseRule>{CaseRule{}} : config.starts;
  if (config.tune_ahead) {
    const std::size_t given = rules.size();
    for (std::size_t i = 0; i < given; ++i) {
      CaseRule r = rules[i];
      r.ahead = 0.5;
      rules.push_back(r);
    }
  }
  for (const CaseRule& r : rules) starts.push_back(unitOf(r));
  built.starts = static_cast<int>(starts.size());
  if (auto r = m.run(starts, config.evals); !r) return r.error();
  built.rule = ruleOf(m.best_x);
  built.evaluations = m.evaluations;
  applyCaseRule(built.rule, cbr, built.library);
  auto runs = runCbrSystem(built.library, fields, seeds, setup);
  if (!runs) return runs.error();
  built.cost = relative(*runs);
  built.tune_fields = static_cast<int>(runs->size());
  for (const RunOutcome& r : *runs) built.tune_solved += r.solved;
  return built;
}

Comparison compareRuns(const std::vector<RunOutcome>& system, const std::vector<RunOutcome>& baseline) {
  Comparison c;
  double d = 0, sd = 0, st = 0, sst = 0;
  for (std::size_t i = 0; i < system.size() && i < baseline.size(); ++i) {
    c.solved += system[i].solved;
    c.static_solved += baseline[i].solved;
    if (!system[i].solved || !baseline[i].solved) continue;
    ++c.common;
    d += system[i].distance;
    sd += baseline[i].distance;
    st += static_cast<double>(system[i].steps);
    sst += static_cast<double>(baseline[i].steps);
  }
  if (c.common == 0) {
    c.distance = c.static_distance = c.steps = c.static_steps = nan();
    c.improvement_distance_pct = c.improvement_steps_pct = nan();
    return c;
  }
  const double n = c.common;
  c.distance = d / n;
  c.static_distance = sd / n;
  c.steps = st / n;
  c.static_steps = sst / n;
  c.improvement_distance_pct = 100.0 * (c.static_distance - c.distance) / c.static_distance;
  c.improvement_steps_pct = 100.0 * (c.static_steps - c.steps) / c.static_steps;
  return c;
}

MeanImprovement meanImprovement(const std::vector<std::vector<RunOutcome>>& system,
                                const std::vector<std::vector<RunOutcome>>& baseline) {
  MeanImprovement m;
  for (std::size_t b = 0; b < system.size() && b < baseline.size(); ++b) {
    const Comparison c = compareRuns(system[b], baseline[b]);
    if (c.common == 0) continue;
    ++m.blocks;
    m.distance_pct += c.improvement_distance_pct;
    m.steps_pct += c.improvement_steps_pct;
  }
  m.distance_pct = m.blocks ? m.distance_pct / m.blocks : nan();
  m.steps_pct = m.blocks ? m.steps_pct / m.blocks : nan();
  return m;
}

ImprovementInterval bootstrapMeanImprovement(const std::vector<std::vector<RunOutcome>>& system,
                                             const std::vector<std::vector<RunOutcome>>& baseline, int replicates,
                                             std::uint64_t seed, double level) {
  ImprovementInterval out;
  out.level = level;
  SplitMix64 rng(seed ^ 0xb0075742a9ull);
  std::vector<double> distance, steps;
  const std::size_t blocks = std::min(system.size(), baseline.size());
  std::vector<std::vector<RunOutcome>> sys(blocks), base(blocks);
  for (int r = 0; r < replicates; ++r) {
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::size_t n = std::min(system[b].size(), baseline[b].size());
      sys[b].resize(n);
      base[b].resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t k = std::min(n - 1, static_cast<std::size_t>(rng.unit() * static_cast<double>(n)));
        sys[b][i] = system[b][k];
        base[b][i] = baseline[b][k];
      }
    }
    const MeanImprovement m = meanImprovement(sys, base);
    if (m.blocks == 0) continue;
    distance.push_back(m.distance_pct);
    steps.push_back(m.steps_pct);
  }
  out.replicates = static_cast<int>(distance.size());
  // The empirical quantile at p (the nearest rank at or below p * (n - 1)).
  auto quantile = [](std::vector<double>& v, double p) {
    if (v.empty()) return nan();
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size() - 1)))];
  };
  const double tail = (1.0 - level) / 2.0;
  out.distance_lo = quantile(distance, tail);
  out.distance_hi = quantile(distance, 1.0 - tail);
  out.steps_lo = quantile(steps, tail);
  out.steps_hi = quantile(steps, 1.0 - tail);
  return out;
}

Expected<void> CbrExpConfig::validate() const {
  if (auto v = setup.validate(); !v) return v;
  if (densities.empty()) return usage("cbr", "needs at least one density");
  for (double d : densities)
    if (!(d >= 0 && d <= 0.6)) return usage("cbr", "densities must lie in [0, 0.6]");
  if (densities.size() > 100) return usage("cbr", "at most 100 densities");
  if (runs < 1 || runs > 10000) return usage("cbr", "--runs must be in [1, 10000]");
  if (validation && runs > 5000) return usage("cbr", "--runs must be at most 5000 on validation fields");
  if (tune.fields < 1 || tune.fields > 1000 || tune.evals < 1 || tune.evals > 100000)
    return usage("cbr", "--tune-fields must be in [1, 1000] and --tune-evals in [1, 100000]");
  if (library.log_fields < 1 || library.log_fields > 1000 || library.tune_fields < 1 || library.tune_fields > 1000 ||
      library.evals < 1 || library.evals > 100000)
    return usage("cbr", "--library-fields must be in [1, 1000] and --library-evals in [1, 100000]");
  return {};
}

Expected<BuiltLibrary> givenOrBuiltLibrary(const std::optional<casebase::CaseLibrary>& given, const CbrSetup& setup,
                                           const LibraryConfig& config, const Progress& progress, bool& built) {
  built = !given;
  if (!given) return buildCbrLibrary(setup, config, progress);
  BuiltLibrary out;
  out.library = *given;
  return out;
}

namespace {
std::uint64_t testSeed(const CbrExpConfig& config, int density_index, int k) {
  return config.validation ? cbrValidationSeed(config.setup, density_index, k)
                           : cbrFieldSeed(config.setup, FieldUse::kTest, density_index, k);
}
}  // namespace

Expected<CbrExpResult> runCbrExperiment(const CbrExpConfig& config) {
  if (auto v = config.validate(); !v) return v.error();
  // 1. The baseline, tuned for each density on its training fields (training seeds 0 ... fields - 1).
  //    It comes first because the library's tuning may start from it (LibraryConfig::baseline_starts).
  std::vector<TunedStatic> tuned;
  for (std::size_t di = 0; di < config.densities.size(); ++di) {
    std::vector<std::uint64_t> train_seeds;
    for (int k = 0; k < config.tune.fields; ++k)
      train_seeds.push_back(cbrFieldSeed(config.setup, FieldUse::kTrain, static_cast<int>(di), k));
    auto train = cbrFields(config.setup, std::vector<double>(train_seeds.size(), config.densities[di]), train_seeds);
    if (!train) return train.error();
    auto t = tuneStatic(*train, train_seeds, config.setup, config.tune);
    if (!t) return t.error();
    tuned.push_back(*t);
  }
  // 2. Our library.
  LibraryConfig library_config = config.library;
  if (library_config.baseline_starts) {
    std::vector<StaticParams> params;
    for (const TunedStatic& t : tuned)
      if (t.train_solved > 0) params.push_back(t.params);  // densities where the baseline solves something
    for (const CaseRule& r : baselineRuleStarts(params)) library_config.starts.push_back(r);
  }
  CbrExpResult result;
  auto library = givenOrBuiltLibrary(config.cases, config.setup, library_config, config.progress, result.built);
  if (!library) return library.error();
  result.library = std::move(*library);
  std::vector<const casebase::CaseLibrary*> libraries = {&result.library.library};
  result.system_names = {config.cases ? "CBR (" + config.cases_name + ")" : "CBR (ours)"};
  for (const auto& [name, lib] : config.others) {
    libraries.push_back(&lib);
    result.system_names.push_back("CBR (" + name + ")");
  }

  // 3. Both systems on the test fields.
  for (std::size_t di = 0; di < config.densities.size(); ++di) {
    const double density = config.densities[di];
    CbrDensityResult dr;
    dr.density = density;
    std::vector<std::uint64_t> test_seeds;
    for (int k = 0; k < config.runs; ++k) test_seeds.push_back(testSeed(config, static_cast<int>(di), k));
    auto generated = cbrFields(config.setup, std::vector<double>(test_seeds.size(), density), test_seeds);
    if (!generated) return generated.error();
    const std::vector<sim::World>& test = *generated;
    dr.tuned = tuned[di];
    auto st = runStaticSystem(dr.tuned.params, test, test_seeds, config.setup);
    if (!st) return st.error();
    dr.static_runs = std::move(*st);
    for (const casebase::CaseLibrary* lib : libraries) {
      auto runs = runCbrSystem(*lib, test, test_seeds, config.setup);
      if (!runs) return runs.error();
      dr.comparisons.push_back(compareRuns(*runs, dr.static_runs));
      dr.intervals.push_back(bootstrapMeanImprovement({*runs}, {dr.static_runs}, kBootstrapReplicates,
                                                      config.setup.seed + di));
      dr.system_runs.push_back(std::move(*runs));
    }
    if (config.progress) {
      const Comparison& c = dr.comparisons[0];
      config.progress(fmt::format("cbr: density {}: static solved {}/{}, CBR solved {}; over {} common runs distance "
                                  "{:.1f}% and steps {:.1f}% better",
                                  formatDouble(density), c.static_solved, config.runs, c.solved, c.common,
                                  c.improvement_distance_pct, c.improvement_steps_pct));
    }
    result.densities.push_back(std::move(dr));
  }

  const std::size_t systems = libraries.size();
  result.mean_improvement_distance_pct.assign(systems, 0);
  result.mean_improvement_steps_pct.assign(systems, 0);
  result.improvement_interval.assign(systems, ImprovementInterval{});
  result.solved.assign(systems, 0);
  result.never_fewer.assign(systems, true);
  for (std::size_t s = 0; s < systems; ++s) {
    std::vector<std::vector<RunOutcome>> sys, base;
    for (const CbrDensityResult& dr : result.densities) {
      const Comparison& c = dr.comparisons[s];
      result.solved[s] += c.solved;
      if (c.solved < c.static_solved) result.never_fewer[s] = false;
      sys.push_back(dr.system_runs[s]);
      base.push_back(dr.static_runs);
    }
    const MeanImprovement m = meanImprovement(sys, base);
    result.mean_improvement_distance_pct[s] = m.distance_pct;
    result.mean_improvement_steps_pct[s] = m.steps_pct;
    result.improvement_interval[s] = bootstrapMeanImprovement(sys, base, kBootstrapReplicates, config.setup.seed);
  }
  for (const CbrDensityResult& dr : result.densities) result.static_solved += dr.comparisons[0].static_solved;
  return result;
}

namespace {

std::string paramsText(const StaticParams& p) {
  return fmt::format("goal {}, obstacle {}, sphere {}, wander {}, persistence {}", formatCell(p.goal_gain, 3),
                     formatCell(p.obstacle_gain, 3), formatCell(p.sphere, 3), formatCell(p.wander_gain, 3), p.persistence);
}

std::string logParamsText(const std::vector<StaticParams>& settings) {
  std::string s;
  for (const StaticParams& p : settings) s += (s.empty() ? "" : "; ") + paramsText(p);
  return s;
}

}  // namespace

Table cbrTable(const CbrExpResult& result, const CbrExpConfig& config) {
  Table t;
  t.columns = {"density", "system", "runs", "solved", "static_solved", "common_runs", "mean_distance_m",
               "static_mean_distance_m", "distance_improvement_pct", "mean_steps", "static_mean_steps",
               "steps_improvement_pct", "static_goal_gain", "static_obstacle_gain", "static_sphere",
               "static_wander_gain", "static_persistence", "static_train_solved", "static_train_cost",
               "distance_improvement_ci95_lo", "distance_improvement_ci95_hi", "steps_improvement_ci95_lo",
               "steps_improvement_ci95_hi"};
  for (const CbrDensityResult& dr : result.densities)
    for (std::size_t s = 0; s < dr.comparisons.size(); ++s) {
      const Comparison& c = dr.comparisons[s];
      const ImprovementInterval& ci = dr.intervals[s];
      const StaticParams& p = dr.tuned.params;
      t.addRow({formatCell(dr.density, 2), result.system_names[s], std::to_string(config.runs), std::to_string(c.solved),
                std::to_string(c.static_solved), std::to_string(c.common), formatCell(c.distance, 2),
                formatCell(c.static_distance, 2), formatCell(c.improvement_distance_pct, 1), formatCell(c.steps, 1),
                formatCell(c.static_steps, 1), formatCell(c.improvement_steps_pct, 1), formatCell(p.goal_gain, 4),
                formatCell(p.obstacle_gain, 4), formatCell(p.sphere, 4), formatCell(p.wander_gain, 4),
                std::to_string(p.persistence),
                fmt::format("{}/{}", dr.tuned.train_solved, dr.tuned.train_fields), formatCell(dr.tuned.cost, 1),
                formatCell(ci.distance_lo, 1), formatCell(ci.distance_hi, 1), formatCell(ci.steps_lo, 1),
                formatCell(ci.steps_hi, 1)});
    }
  return t;
}

Table cbrRunsTable(const CbrExpResult& result, const CbrExpConfig& config) {
  Table t;
  t.columns = {"density", "field_seed", "system", "solved", "steps", "distance_m"};
  for (std::size_t di = 0; di < result.densities.size(); ++di) {
    const CbrDensityResult& dr = result.densities[di];
    for (std::size_t k = 0; k < dr.static_runs.size(); ++k) {
      const std::string seed = std::to_string(testSeed(config, static_cast<int>(di), static_cast<int>(k)));
      auto row = [&](const std::string& name, const RunOutcome& r) {
        t.addRow({formatCell(dr.density, 2), seed, name, r.solved ? "1" : "0", std::to_string(r.steps),
                  formatCell(r.distance, 3)});
      };
      row("static", dr.static_runs[k]);
      for (std::size_t s = 0; s < dr.system_runs.size(); ++s) row(result.system_names[s], dr.system_runs[s][k]);
    }
  }
  return t;
}

std::string cbrSvg(const CbrExpResult& result, const CbrExpConfig&) {
  LinePlot plot;
  plot.title = "CBR vs NLopt-tuned static GoTo: improvement over commonly solved runs";
  plot.x_label = "obstacle density";
  plot.y_label = "% improvement (positive: CBR better; bars: 95 % bootstrap)";
  plot.bar_reach = 0.5;  // the dense fields' few common runs give bars of 100 points and more
  for (std::size_t s = 0; s < result.system_names.size(); ++s) {
    LineSeries dist, steps;
    dist.name = result.system_names[s] + ": travelled distance";
    steps.name = result.system_names[s] + ": time steps";
    steps.dashed = true;
    for (const CbrDensityResult& dr : result.densities) {
      const ImprovementInterval& ci = dr.intervals[s];
      dist.x.push_back(dr.density);
      steps.x.push_back(dr.density);
      dist.y.push_back(dr.comparisons[s].improvement_distance_pct);
      steps.y.push_back(dr.comparisons[s].improvement_steps_pct);
      dist.lo.push_back(ci.distance_lo);
      dist.hi.push_back(ci.distance_hi);
      steps.lo.push_back(ci.steps_lo);
      steps.hi.push_back(ci.steps_hi);
    }
    plot.series.push_back(std::move(dist));
    plot.series.push_back(std::move(steps));
  }
  // The seed's average improvement, the target.
  if (!result.densities.empty()) {
    LineSeries target;
    target.name = "seed: 17 % average";
    target.dashed = true;
    target.markers = false;
    target.x = {result.densities.front().density, result.densities.back().density};
    target.y = {17.0, 17.0};
    plot.series.push_back(std::move(target));
  }
  return renderLinePlot(plot);
}

Table cbrLibraryTable(const casebase::CaseLibrary& library, const runtime::CbrConfig& cbr) {
  Table t;
  t.columns = {"id", "F0", "F1", "F2", "F3", "short_term", "long_term", "goal_gain", "noise_gain", "persistence",
               "obstacle_gain", "sphere", "success"};
  for (const casebase::Case& c : library.cases) {
    double f[rt::kCbrMaxRegions];
    const int regions = caseTraversability(c, cbr, f);
    auto fj = [&](int j) { return j < regions ? formatCell(f[j], 2) : std::string("-"); };
    t.addRow({std::to_string(c.id), fj(0), fj(1), fj(2), fj(3), formatCell(c.short_term.value, 2),
              formatCell(c.long_term.value, 2), formatCell(c.outputs[rt::kCbrMoveToGoalGain].value, 3),
              formatCell(c.outputs[rt::kCbrNoiseGain].value, 3),
              formatCell(c.outputs[rt::kCbrNoisePersistence].value, 0),
              formatCell(c.outputs[rt::kCbrObstacleGain].value, 3), formatCell(c.outputs[rt::kCbrObstacleSphere].value, 3),
              formatCell(c.success, 2)});
  }
  return t;
}

std::string cbrMarkdown(const CbrExpResult& result, const CbrExpConfig& config, const std::string& command,
                        const std::string& title) {
  const CbrSetup& su = config.setup;
  std::string s = "# " + title + "\n\n";
  s += fmt::format("Regenerate: `{}`.\n\n", command);
  if (config.validation)
    s += "**Validation fields** (training-range seeds no tuning uses), not the test fields: for choosing methods.\n\n";
  s += fmt::format(
      "Setup: {} × {} m fields (`generateField`, obstacle radii {}–{} m, density = covered fraction), start ({}, {}), "
      "goal ({}, {}) within {} m, at most {} cycles of 1 s, {} test fields per density (each run once with its field "
      "seed as run seed). Both systems drive DRIVE with base_vel 0.2 and max_vel 0.5, margin 0.5 m. The static "
      "baseline is GoTo with goal gain, obstacle gain, sphere, wander gain and wander persistence tuned per density "
      "by NLopt (BOBYQA on the unit cube of the case-output bounds, obstacle gain up to 3; 5 starting guesses then "
      "BOBYQA, {} evaluations in all) on {} training fields of that density: it minimises the mean of steps "
      "(solved) or {} × (2 + remaining distance / route length) (unsolved). Means are over the runs both systems solve.\n\n",
      formatDouble(su.width), formatDouble(su.height), formatDouble(su.radius_min), formatDouble(su.radius_max),
      formatDouble(su.start.x), formatDouble(su.start.y), formatDouble(su.goal.x), formatDouble(su.goal.y),
      formatDouble(su.goal_tolerance), su.max_steps, config.runs, config.tune.evals, config.tune.fields,
      su.max_steps);
  if (result.built) {
    const BuiltLibrary& b = result.library;
    const int values = (config.library.motion ? 15 : 10) + (config.library.tune_ahead ? 1 : 0);
    const bool ahead = config.library.tune_ahead;
    const int starts = b.starts;
    s += fmt::format(
        "Our library: `casebase::CaseTrainer` on {} logged GoTo runs ({}; {} per density and setting, training fields) gave "
        "{} cases ({} records, {} created, {} forgotten, cap {}, creation below overall similarity {}); each case's outputs then follow the rule "
        "out = blocked + {}·(open − blocked){} (F0 = the case's traversability toward the goal{}{}), success 1, whose {} "
        "values NLopt ({} starting rule{}, then BOBYQA; {} evaluations) tuned on {} training fields ({} per density) with the same cost, "
        "averaged over the densities relative to the first starting rule's: {} of them solved, relative cost {:.3f}.\n\n* open: {}\n* blocked: {}\n",
        b.train.logs, logParamsText(config.library.log_params), config.library.log_fields, b.library.cases.size(),
        b.train.used, b.train.created, b.train.forgotten, config.library.train.max_cases,
        formatDouble(config.library.train.create_other), ahead ? "t" : "F0", config.library.motion ? " + (1 − LT)·stuck" : "",
        ahead ? ", t = a·F0 + (1 − a)·the mean of its traversabilities" : "",
        config.library.motion ? ", LT its long-term motion" : "", values, starts, starts == 1 ? "" : "s", b.evaluations,
        b.tune_fields, config.library.tune_fields, b.tune_solved, b.cost, paramsText(b.rule.open),
        paramsText(b.rule.blocked));
    if (config.library.motion) s += fmt::format("* stuck (offsets): {}\n", paramsText(b.rule.stuck));
    if (ahead) s += fmt::format("* weight of F0, a: {:.3f}\n", b.rule.ahead);
    s += "\n";
  } else {
    s += fmt::format("Library: {} ({} cases).\n\n", config.cases_name, result.library.library.cases.size());
  }
  for (const auto& [name, lib] : config.others) s += fmt::format("Also compared: {} ({} cases).\n\n", name, lib.cases.size());
  Table t = cbrTable(result, config);
  Table shown;
  const std::vector<std::size_t> keep = {0, 1, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  for (std::size_t i : keep) shown.columns.push_back(t.columns[i]);
  for (const auto& row : t.rows) {
    std::vector<std::string> r;
    for (std::size_t i : keep) r.push_back(row[i]);
    shown.addRow(std::move(r));
  }
  s += toMarkdown(shown, {true, false, true, true, true, true, true, true, true, true, true});
  s += "\nStatic parameters found per density (goal, obstacle, sphere, wander, persistence; training fields solved):\n\n";
  s += "| density | static parameters | training solved | training cost |\n|---:|---|---:|---:|\n";
  for (const CbrDensityResult& dr : result.densities)
    s += fmt::format("| {} | {} | {}/{} | {} |\n", formatCell(dr.density, 2), paramsText(dr.tuned.params),
                     dr.tuned.train_solved, dr.tuned.train_fields, formatCell(dr.tuned.cost, 1));
  s += "\n";
  for (std::size_t k = 0; k < result.system_names.size(); ++k) {
    const ImprovementInterval& ci = result.improvement_interval[k];
    s += fmt::format("{}: mean improvement over the densities **{}% distance, {}% steps** (95 % bootstrap intervals "
                     "{} to {}% and {} to {}%); solved {} of {} (static {}); fewer solved than static at some "
                     "density: {}.\n\n",
                     result.system_names[k], formatCell(result.mean_improvement_distance_pct[k], 1),
                     formatCell(result.mean_improvement_steps_pct[k], 1), formatCell(ci.distance_lo, 1),
                     formatCell(ci.distance_hi, 1), formatCell(ci.steps_lo, 1), formatCell(ci.steps_hi, 1),
                     result.solved[k], config.runs * static_cast<int>(config.densities.size()), result.static_solved,
                     result.never_fewer[k] ? "no" : "yes");
  }
  s += fmt::format("The intervals redraw each density's {} test fields with replacement ({} replicates, a field's two "
                   "runs kept paired) and recompute the mean: they show the test fields' sampling noise, with the "
                   "tuned baseline and the library held fixed.\n\n",
                   config.runs, kBootstrapReplicates);
  s += "Cases of the first library (F = traversability, region 0 toward the goal):\n\n";
  s += toMarkdown(cbrLibraryTable(result.library.library, runtime::CbrConfig{}),
                  std::vector<bool>(13, true));
  return s;
}

}  // namespace mforge::experiments
