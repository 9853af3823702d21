// Experiment 2 (`mforge experiment hospital`; cbr.hpp): CBR vs static GoTo across five bands of
// different density, the MARS report's approximate "hospital approach".
#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/experiments/cbr.hpp"
#include "mforge/sim/field.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/sim/svg.hpp"
#include "mforge/support/format.hpp"
#include "mforge/support/parallel.hpp"

namespace mforge::experiments {

namespace {

Error usage(std::string m) { return Error{ErrorCode::kUsage, "hospital: " + std::move(m), {}}; }

// Hospital worlds come from their own seed range (the field experiments use < 2'000'000).
constexpr std::uint64_t kTestBase = 5'000'000, kTrainBase = 6'000'000;

}  // namespace

Expected<void> HospitalConfig::validate() const {
  if (auto v = setup.validate(); !v) return v;
  if (band_densities.empty() || band_densities.size() > 100) return usage("needs 1 to 100 bands");
  for (double d : band_densities)
    if (!(d >= 0 && d <= 0.6)) return usage("band densities must lie in [0, 0.6]");
  if (!(band_from >= 0 && band_to <= setup.width && band_to - band_from >= 1.0 * static_cast<double>(band_densities.size())))
    return usage("the bands must lie inside the field, each at least 1 m wide");
  if (worlds < 1 || worlds > 10000 || train_worlds < 1 || train_worlds > 1000 || tune_evals < 1 || tune_evals > 100000)
    return usage("--worlds must be in [1, 10000], --train-worlds in [1, 1000], --tune-evals in [1, 100000]");
  return {};
}

Expected<sim::World> hospitalWorld(const HospitalConfig& config, std::uint64_t seed) {
  const CbrSetup& su = config.setup;
  sim::World w;
  w.scenario = fmt::format("mforge hospital approach seed {}", seed);
  w.has_area = true;
  w.width = su.width;
  w.height = su.height;
  sim::Place sp;
  sp.name = "StartPlace";
  sp.position = su.start;
  sp.radius = 0.2;
  sp.has_radius = true;
  sim::Place gp = sp;
  gp.name = "Goal";
  gp.position = su.goal;
  w.places = {sp, gp};
  const double band = (config.band_to - config.band_from) / static_cast<double>(config.band_densities.size());
  for (std::size_t b = 0; b < config.band_densities.size(); ++b) {
    // One homogeneous field the size of the band (its own start and goal in two corners, no clear
    // zone), shifted into place.
    sim::FieldOptions fo;
    fo.density = config.band_densities[b];
    fo.width = band;
    fo.height = su.height;
    fo.seed = seed * 16 + b;
    fo.radius_min = su.radius_min;
    fo.radius_max = su.radius_max;
    fo.start = sim::Vec2{0, 0};
    fo.goal = sim::Vec2{band, 0};
    fo.clear = 0;
    auto field = sim::generateField(fo);
    if (!field) return field.error();
    const double x0 = config.band_from + band * static_cast<double>(b);
    for (sim::Obstacle o : field->obstacles) {
      o.center.x = std::round((o.center.x + x0) * 1000.0) / 1000.0;
      // Keep the start's and the goal's clear zones (generateField's 1.5 m beyond the radius).
      auto clear = [&](sim::Vec2 p) {
        double dx = o.center.x - p.x, dy = o.center.y - p.y, reach = o.radius + 1.5;
        return dx * dx + dy * dy > reach * reach;
      };
      if (clear(su.start) && clear(su.goal)) w.obstacles.push_back(o);
    }
  }
  return w;
}

Expected<HospitalResult> runHospital(const HospitalConfig& config) {
  if (auto v = config.validate(); !v) return v.error();
  HospitalResult result;
  auto library = givenOrBuiltLibrary(config.cases, config.setup, config.library, config.progress, result.built);
  if (!library) return library.error();
  result.library = std::move(*library);
  std::vector<std::uint64_t> train_seeds;
  for (int k = 0; k < config.train_worlds; ++k)
    train_seeds.push_back(config.setup.seed + kTrainBase + static_cast<std::uint64_t>(k));
  for (int k = 0; k < config.worlds; ++k) result.seeds.push_back(config.setup.seed + kTestBase + static_cast<std::uint64_t>(k));
  auto worldsOf = [&](const std::vector<std::uint64_t>& seeds) {
    return support::parallelMap<sim::World>(seeds.size(), config.setup.jobs,
                                            [&](std::size_t i) { return hospitalWorld(config, seeds[i]); });
  };
  auto train_worlds = worldsOf(train_seeds);
  if (!train_worlds) return train_worlds.error();
  auto test_worlds = worldsOf(result.seeds);
  if (!test_worlds) return test_worlds.error();
  const std::vector<sim::World>&train = *train_worlds, &test = *test_worlds;
  StaticTuneConfig tc;
  tc.fields = config.train_worlds;
  tc.evals = config.tune_evals;
  auto tuned = tuneStatic(train, train_seeds, config.setup, tc);
  if (!tuned) return tuned.error();
  result.tuned = *tuned;
  if (config.progress)
    config.progress(fmt::format("hospital: static tuned on {} training worlds: {}/{} solved, cost {:.1f}",
                                config.train_worlds, tuned->train_solved, tuned->train_fields, tuned->cost));
  auto st = runStaticSystem(result.tuned.params, test, result.seeds, config.setup);
  if (!st) return st.error();
  result.static_runs = std::move(*st);
  auto cb = runCbrSystem(result.library.library, test, result.seeds, config.setup);
  if (!cb) return cb.error();
  result.cbr_runs = std::move(*cb);
  result.comparison = compareRuns(result.cbr_runs, result.static_runs);
  result.interval = bootstrapMeanImprovement({result.cbr_runs}, {result.static_runs}, kBootstrapReplicates, config.setup.seed);
  if (config.progress)
    config.progress(fmt::format("hospital: static solved {}/{}, CBR {}; distance {:.1f}% and steps {:.1f}% better",
                                result.comparison.static_solved, config.worlds, result.comparison.solved,
                                result.comparison.improvement_distance_pct, result.comparison.improvement_steps_pct));
  return result;
}

Table hospitalTable(const HospitalResult& result) {
  Table t;
  t.columns = {"world_seed", "static_solved", "static_steps", "static_distance_m", "cbr_solved", "cbr_steps",
               "cbr_distance_m"};
  for (std::size_t k = 0; k < result.seeds.size(); ++k) {
    const RunOutcome &s = result.static_runs[k], &c = result.cbr_runs[k];
    t.addRow({std::to_string(result.seeds[k]), s.solved ? "1" : "0", std::to_string(s.steps), formatCell(s.distance, 3),
              c.solved ? "1" : "0", std::to_string(c.steps), formatCell(c.distance, 3)});
  }
  return t;
}

std::string hospitalSvg(const HospitalResult& result, const HospitalConfig& config) {
  // The first test world with both robots' paths (the seed's Figure 4 puts them side by side).
  auto world = hospitalWorld(config, result.seeds.empty() ? config.setup.seed + kTestBase : result.seeds[0]);
  if (!world) return "";
  sim::SvgOptions opt;
  auto path = [&](const std::string& label, const std::string& cdl, const sim::RunOptions& ro) {
    auto m = cdl::loadMissionText(cdl, "<hospital>");
    if (!m) return;
    auto run = sim::runMission(m->mission, *world, ro);
    if (!run || run->robots.empty()) return;
    sim::Trajectory t = run->robots[0].trajectory;
    t.label = label;
    t.marks.clear();
    opt.trajectories.push_back(std::move(t));
  };
  sim::RunOptions ro;
  ro.max_steps = config.setup.max_steps;
  ro.seed = result.seeds.empty() ? 1 : result.seeds[0];
  path("static GoTo", cbrGotoMissionCdl(result.tuned.params, config.setup), ro);
  sim::RunOptions rc = ro;
  if (result.library.library.numRegions() != 0) rc.cbr.features.num_regions = result.library.library.numRegions();
  rc.cbr_cases = casebase::toRuntimeCases(result.library.library);
  path("GoTo_CBR", cbrCaseMissionCdl(config.setup), rc);
  return sim::renderSvg(*world, opt);
}

std::string hospitalMarkdown(const HospitalResult& result, const HospitalConfig& config, const std::string& command) {
  const CbrSetup& su = config.setup;
  const StaticParams& p = result.tuned.params;
  std::string bands;
  for (double d : config.band_densities) bands += (bands.empty() ? "" : ", ") + formatDouble(d);
  std::string s = "# Experiment 2: hospital approach, CBR vs static parameters\n\n";
  s += fmt::format("Regenerate: `{}`.\n\n", command);
  s += fmt::format(
      "Setup: {} × {} m worlds with five homogeneous bands between x = {} and {} m of densities {} (each band a "
      "`generateField` of its own, obstacle radii {}–{} m), start ({}, {}), goal ({}, {}) within {} m, at most {} "
      "cycles of 1 s. {} test worlds (seeds {}…), each run once by each system with the world seed as run seed. The "
      "static GoTo was tuned by NLopt (BOBYQA, {} evaluations) on {} training worlds of the same generator (other "
      "seeds): goal {}, obstacle {}, sphere {}, wander {}, persistence {} ({}/{} training worlds solved). ",
      formatDouble(su.width), formatDouble(su.height), formatDouble(config.band_from), formatDouble(config.band_to), bands,
      formatDouble(su.radius_min), formatDouble(su.radius_max), formatDouble(su.start.x), formatDouble(su.start.y),
      formatDouble(su.goal.x), formatDouble(su.goal.y), formatDouble(su.goal_tolerance), su.max_steps, config.worlds,
      result.seeds.empty() ? 0 : result.seeds[0], result.tuned.evaluations, config.train_worlds,
      formatCell(p.goal_gain, 3), formatCell(p.obstacle_gain, 3), formatCell(p.sphere, 3), formatCell(p.wander_gain, 3),
      p.persistence, result.tuned.train_solved, result.tuned.train_fields);
  s += result.built ? fmt::format("GoTo_CBR uses our library as experiment 1 builds it ({} cases; trained on "
                                  "homogeneous fields, never on these worlds).\n\n",
                                  result.library.library.cases.size())
                    : fmt::format("GoTo_CBR uses {} ({} cases).\n\n", config.cases_name, result.library.library.cases.size());
  const Comparison& c = result.comparison;
  s += "| system | solved | mean distance (m), common runs | mean steps, common runs |\n|---|---:|---:|---:|\n";
  s += fmt::format("| static GoTo | {}/{} | {} | {} |\n", c.static_solved, config.worlds, formatCell(c.static_distance, 2),
                   formatCell(c.static_steps, 1));
  s += fmt::format("| GoTo_CBR | {}/{} | {} | {} |\n\n", c.solved, config.worlds, formatCell(c.distance, 2),
                   formatCell(c.steps, 1));
  const ImprovementInterval& ci = result.interval;
  s += fmt::format("Over the {} worlds both solve, CBR travels **{}%** less distance and takes **{}%** fewer steps "
                   "(seed: 23.7% and 24.3%); 95 % bootstrap intervals {} to {}% and {} to {}% (the {} test worlds "
                   "redrawn with replacement, {} replicates, baseline and library fixed). hospital.svg shows both "
                   "paths in the first test world.\n\n",
                   c.common, formatCell(c.improvement_distance_pct, 1), formatCell(c.improvement_steps_pct, 1),
                   formatCell(ci.distance_lo, 1), formatCell(ci.distance_hi, 1), formatCell(ci.steps_lo, 1),
                   formatCell(ci.steps_hi, 1), config.worlds, kBootstrapReplicates);
  s += toMarkdown(hospitalTable(result), std::vector<bool>(7, true));
  return s;
}

}  // namespace mforge::experiments
