#include "mforge/experiments/lm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/goal_mission.hpp"
#include "mforge/experiments/svg_plot.hpp"
#include "mforge/sim/field.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/support/format.hpp"
#include "mforge/support/parallel.hpp"

namespace mforge::experiments {

using runtime::LmStrategy;

std::vector<LmSet> defaultLmSets() {
  return {{"A", 0.15, 0}, {"B", 0.15, 1}, {"C", 0.20, 2}, {"D", 0.20, 3}};
}

std::vector<LmSeries> defaultLmSeries() {
  return {{"no LM, wander 0.3", false, 0.3, LmStrategy::kBallooning, 15},
          {"no LM, wander 0.5", false, 0.5, LmStrategy::kBallooning, 15},
          {"LM balloon, pers. 15", true, 0.0, LmStrategy::kBallooning, 15},
          {"LM balloon, pers. 10", true, 0.0, LmStrategy::kBallooning, 10},
          {"LM squeeze, pers. 15", true, 0.0, LmStrategy::kSqueezing, 15}};
}

Expected<void> LmConfig::validate() const {
  auto usage = [](std::string m) { return Error{ErrorCode::kUsage, "lm: " + std::move(m), {}}; };
  if (sets.empty() || series.empty()) return usage("needs at least one set and one series");
  if (runs < 1 || runs > 100000) return usage("--runs must be in [1, 100000]");
  if (max_steps < 1 || max_steps > 10'000'000) return usage("--max-steps must be in [1, 10000000]");
  if (!(width > 0 && height > 0 && width <= 10000 && height <= 10000)) return usage("field size must be in (0, 10000] m");
  for (const auto& s : sets)
    if (!(s.density >= 0 && s.density <= 0.6) || s.field_index < 0)
      return usage(fmt::format("set {}: density must be in [0, 0.6]", s.name));
  for (const auto& s : series)
    if (!std::isfinite(s.wander_gain) || s.wander_gain < 0 || s.max_persistence < 1)
      return usage(fmt::format("series '{}': wander gain must be >= 0 and max persistence >= 1", s.name));
  if (!(goal_tolerance > 0)) return usage("goal tolerance must be positive");
  return {};
}

std::string lmMissionCdl(const LmSeries& series, const LmConfig& config) {
  // bench/missions/goto.cdl and goto_lm.cdl: learning momentum's initial values (goal 1, obstacle 1,
  // sphere 1, margin 0.5) as GoTo's fixed gains, plus the series' wander gain; GoTo_LM starts there.
  cdl::GoalMission m;
  m.comment = "mforge experiment lm: " + series.name;
  m.assemblage = series.lm ? "GoTo_LM" : "GoTo";
  m.goal_x = config.goal.x;
  m.goal_y = config.goal.y;
  m.tolerance = config.goal_tolerance;
  if (series.lm) m.parameters = {{"move_to_goal_gain", "1.0"}, {"noise_gain", "0.0"}};
  else m.parameters = {{"move_to_location_gain", "1.0"}, {"wander_gain", formatDouble(series.wander_gain)}};
  m.parameters.insert(m.parameters.end(), {{"avoid_obstacle_gain", "1.0"},
                                           {"avoid_obstacle_sphere", "1.0"},
                                           {"avoid_obstacle_safety_margin", "0.5"}});
  return cdl::goalMissionCdl(m);
}

namespace {

double nan() { return std::numeric_limits<double>::quiet_NaN(); }

}  // namespace

std::pair<double, double> wilsonInterval(int successes, int trials) {
  if (trials <= 0) return {0.0, 1.0};
  constexpr double z = 1.959963984540054;  // the standard normal's 97.5 % quantile
  const double n = trials, p = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  // At 0 and n successes the ends are exactly 0 and 1 (the formula gives them up to rounding).
  return {successes <= 0 ? 0.0 : std::max(0.0, centre - half), successes >= trials ? 1.0 : std::min(1.0, centre + half)};
}

namespace {

void summarise(LmCell& cell) {
  double steps = 0, dist = 0, coll = 0;
  cell.completed = 0;
  for (const LmRun& r : cell.runs) {
    coll += static_cast<double>(r.collisions);
    if (!r.completed) continue;
    ++cell.completed;
    steps += static_cast<double>(r.steps);
    dist += r.distance;
  }
  const double n = static_cast<double>(cell.runs.size());
  cell.completion = n > 0 ? cell.completed / n : 0.0;
  std::tie(cell.completion_lo, cell.completion_hi) = wilsonInterval(cell.completed, static_cast<int>(cell.runs.size()));
  cell.mean_steps = cell.completed > 0 ? steps / cell.completed : nan();
  cell.mean_distance = cell.completed > 0 ? dist / cell.completed : nan();
  cell.mean_collisions = n > 0 ? coll / n : 0.0;
}

// Means over the runs (same run seed) that every series of the set completed.
void summariseCommon(std::vector<LmCell>& cells, std::size_t first, std::size_t count) {
  const std::size_t runs = cells[first].runs.size();
  std::vector<char> common(runs, 1);
  for (std::size_t k = 0; k < count; ++k)
    for (std::size_t r = 0; r < runs; ++r) common[r] = common[r] && cells[first + k].runs[r].completed;
  for (std::size_t k = 0; k < count; ++k) {
    LmCell& c = cells[first + k];
    double steps = 0, dist = 0;
    c.common_runs = 0;
    for (std::size_t r = 0; r < runs; ++r) {
      if (!common[r]) continue;
      ++c.common_runs;
      steps += static_cast<double>(c.runs[r].steps);
      dist += c.runs[r].distance;
    }
    c.mean_steps_common = c.common_runs > 0 ? steps / c.common_runs : nan();
    c.mean_distance_common = c.common_runs > 0 ? dist / c.common_runs : nan();
  }
}

}  // namespace

Expected<LmResult> runLm(const LmConfig& config) {
  if (auto v = config.validate(); !v) return v.error();
  std::vector<runtime::Mission> missions;
  for (const LmSeries& s : config.series) {
    const std::string name = fmt::format("<lm series '{}'>", s.name);
    auto loaded = cdl::loadMissionText(lmMissionCdl(s, config), name);
    if (!loaded) return loaded.error();
    missions.push_back(std::move(loaded->mission));
  }

  LmResult result;
  for (std::size_t si = 0; si < config.sets.size(); ++si) {
    const LmSet& set = config.sets[si];
    sim::FieldOptions fo;
    fo.density = set.density;
    fo.width = config.width;
    fo.height = config.height;
    fo.seed = config.seed + static_cast<std::uint64_t>(set.field_index);
    fo.start = config.start;
    fo.goal = config.goal;
    sim::FieldSummary fs;
    auto world = sim::generateField(fo, &fs);
    if (!world) return world.error();
    result.fields.push_back({fo.seed, fs.coverage, static_cast<int>(world->obstacles.size())});

    const std::size_t first = result.cells.size();
    for (std::size_t k = 0; k < config.series.size(); ++k) {
      const LmSeries& series = config.series[k];
      LmCell cell;
      cell.set = static_cast<int>(si);
      cell.series = static_cast<int>(k);
      auto runs = support::parallelMap<LmRun>(
          static_cast<std::size_t>(config.runs), config.jobs, [&](std::size_t r) -> Expected<LmRun> {
            sim::RunOptions ro;
            ro.seed = config.seed + static_cast<std::uint64_t>(r);
            ro.max_steps = config.max_steps;
            ro.lm_strategy = series.strategy;
            ro.lm_max_persistence = series.max_persistence;
            auto run = sim::runMission(missions[k], *world, ro);
            if (!run) return run.error();
            return LmRun{run->completed, run->steps, run->distance, run->collisions};
          });
      if (!runs) return runs.error();
      cell.runs = std::move(*runs);
      summarise(cell);
      if (config.progress)
        config.progress(fmt::format("lm: set {} (density {}), {}: {}/{} completed", set.name,
                                    formatDouble(set.density), series.name, cell.completed, config.runs));
      result.cells.push_back(std::move(cell));
    }
    summariseCommon(result.cells, first, config.series.size());
  }

  result.lm_min_completion = 1.0;
  bool any_lm = false;
  std::map<double, std::pair<int, int>> nolm;  // density -> (completed, runs)
  for (const LmCell& c : result.cells) {
    const LmSeries& s = config.series[static_cast<std::size_t>(c.series)];
    if (s.lm) {
      any_lm = true;
      result.lm_min_completion = std::min(result.lm_min_completion, c.completion);
    } else {
      auto& [done, total] = nolm[config.sets[static_cast<std::size_t>(c.set)].density];
      done += c.completed;
      total += static_cast<int>(c.runs.size());
    }
  }
  if (!any_lm) result.lm_min_completion = nan();
  for (const auto& [d, counts] : nolm)
    result.nolm_completion_by_density.emplace_back(d, static_cast<double>(counts.first) / counts.second);
  return result;
}

Table lmTable(const LmResult& result, const LmConfig& config) {
  Table t;
  t.columns = {"set", "density", "field_seed", "series", "lm", "wander_gain", "strategy", "max_persistence", "runs",
               "completed", "completion_pct", "mean_steps", "mean_distance_m", "mean_collisions", "common_runs",
               "mean_steps_common", "mean_distance_common_m", "completion_ci95_lo_pct", "completion_ci95_hi_pct"};
  for (const LmCell& c : result.cells) {
    const LmSet& set = config.sets[static_cast<std::size_t>(c.set)];
    const LmSeries& s = config.series[static_cast<std::size_t>(c.series)];
    t.addRow({set.name, formatCell(set.density, 2), std::to_string(result.fields[static_cast<std::size_t>(c.set)].seed),
              s.name, s.lm ? "yes" : "no", s.lm ? "-" : formatCell(s.wander_gain, 2),
              s.lm ? (s.strategy == LmStrategy::kBallooning ? "ballooning" : "squeezing") : "-",
              s.lm ? std::to_string(s.max_persistence) : "10", std::to_string(c.runs.size()),
              std::to_string(c.completed), formatCell(100.0 * c.completion, 1), formatCell(c.mean_steps, 1),
              formatCell(c.mean_distance, 2), formatCell(c.mean_collisions, 2), std::to_string(c.common_runs),
              formatCell(c.mean_steps_common, 1), formatCell(c.mean_distance_common, 2),
              formatCell(100.0 * c.completion_lo, 1), formatCell(100.0 * c.completion_hi, 1)});
  }
  return t;
}

Table lmRunsTable(const LmResult& result, const LmConfig& config) {
  Table t;
  t.columns = {"set", "series", "run_seed", "completed", "steps", "distance_m", "collisions"};
  for (const LmCell& c : result.cells) {
    for (std::size_t r = 0; r < c.runs.size(); ++r) {
      const LmRun& run = c.runs[r];
      t.addRow({config.sets[static_cast<std::size_t>(c.set)].name, config.series[static_cast<std::size_t>(c.series)].name,
                std::to_string(config.seed + r), run.completed ? "1" : "0", std::to_string(run.steps),
                formatCell(run.distance, 3), std::to_string(run.collisions)});
    }
  }
  return t;
}

namespace {

BarChart lmChart(const LmResult& result, const LmConfig& config, bool steps) {
  BarChart chart;
  chart.title = steps ? "Learning momentum: mean steps of completed runs" : "Learning momentum: runs completed";
  chart.y_label = steps ? "mean steps (completed runs)" : "% of runs completed";
  for (const auto& s : config.sets) chart.groups.push_back(fmt::format("Set {} ({}%)", s.name, formatCell(100 * s.density, 0)));
  for (const auto& s : config.series) chart.series.push_back(s.name);
  chart.values.assign(config.series.size(), std::vector<double>(config.sets.size(), nan()));
  if (!steps) {
    chart.y_label = "% of runs completed (bars: 95 % Wilson interval)";
    chart.lo = chart.hi = chart.values;
  }
  for (const LmCell& c : result.cells) {
    const auto k = static_cast<std::size_t>(c.series), g = static_cast<std::size_t>(c.set);
    chart.values[k][g] = steps ? c.mean_steps : 100.0 * c.completion;
    if (!steps) {
      chart.lo[k][g] = 100.0 * c.completion_lo;
      chart.hi[k][g] = 100.0 * c.completion_hi;
    }
  }
  return chart;
}

}  // namespace

std::string lmCompletionSvg(const LmResult& result, const LmConfig& config) {
  return renderBarChart(lmChart(result, config, false));
}

std::string lmStepsSvg(const LmResult& result, const LmConfig& config) {
  return renderBarChart(lmChart(result, config, true));
}

std::string lmMarkdown(const LmResult& result, const LmConfig& config, const std::string& command) {
  std::string s = "# Learning momentum in random obstacle fields\n\n";
  s += fmt::format("Regenerate: `{}` (writes lm.csv, lm-runs.csv, lm.svg, lm-steps.svg and this file).\n\n", command);
  s += fmt::format(
      "Setup: {} × {} m fields (`generateField`, obstacle radii 0.5–2 m), start ({}, {}), goal ({}, {}) with "
      "tolerance {} m, at most {} cycles of 1 s, {} runs per (set, series) with run seeds {}…{} (the field is "
      "fixed per set). GoTo without LM runs goal gain 1, obstacle gain 1, sphere 1 m, margin 0.5 m and the "
      "series' wander gain (wander persistence 10); GoTo_LM starts from the same values and adapts them. "
      "Mean steps and distance are over the completed runs; the `common` columns average over the runs "
      "every series of the set completed.\n\n",
      formatDouble(config.width), formatDouble(config.height), formatDouble(config.start.x),
      formatDouble(config.start.y), formatDouble(config.goal.x), formatDouble(config.goal.y),
      formatDouble(config.goal_tolerance), config.max_steps, config.runs, config.seed, config.seed + config.runs - 1);
  s += "| set | density | field seed | coverage | obstacles |\n|---|---:|---:|---:|---:|\n";
  for (std::size_t i = 0; i < config.sets.size(); ++i)
    s += fmt::format("| {} | {} | {} | {} | {} |\n", config.sets[i].name, formatCell(config.sets[i].density, 2),
                     result.fields[i].seed, formatCell(result.fields[i].coverage, 4), result.fields[i].obstacles);
  s += "\n";
  Table t = lmTable(result, config);
  // The markdown leaves out the columns that only restate the series name.
  Table shown;
  const std::vector<std::size_t> keep = {0, 1, 3, 8, 9, 10, 17, 18, 11, 12, 13, 14, 15, 16};
  for (std::size_t i : keep) shown.columns.push_back(t.columns[i]);
  for (const auto& row : t.rows) {
    std::vector<std::string> r;
    for (std::size_t i : keep) r.push_back(row[i]);
    shown.addRow(std::move(r));
  }
  s += toMarkdown(shown, {false, true, false, true, true, true, true, true, true, true, true, true, true, true});
  s += fmt::format("\nLowest LM completion over all sets: **{}%**.", formatCell(100 * result.lm_min_completion, 1));
  for (const auto& [d, c] : result.nolm_completion_by_density)
    s += fmt::format(" Non-LM completion at density {}: **{}%**.", formatCell(d, 2), formatCell(100 * c, 1));
  s += "\n";
  return s;
}

}  // namespace mforge::experiments
