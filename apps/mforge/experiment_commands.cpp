// mforge experiment pomdp-cost | lm: the seed report's experiments, regenerated (docs/experiments.md).
// Each verb runs one experiment of the experiments library with its full configuration (flags shrink
// it) and writes NAME.csv, NAME.svg and NAME.md into -o DIR (docs/results by default).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/experiments/lm.hpp"
#include "mforge/experiments/pomdp_cost.hpp"
#include "mforge/support/files.hpp"
#include "mforge/support/format.hpp"

namespace mforge::cli {

namespace {

using namespace mforge::experiments;

struct CommonArgs {
  std::string out_dir = "docs/results";
  bool json = false;
  bool quiet = false;
  unsigned long long seed = 1;
};

void addCommon(CLI::App* cmd, CommonArgs& a) {
  cmd->add_option("-o,--output-dir", a.out_dir, "Directory for the CSV, SVG and markdown files")->capture_default_str();
  cmd->add_flag("--json", a.json, "Print the headline figures as one JSON object");
  cmd->add_flag("-q,--quiet", a.quiet, "No progress lines on stderr");
  cmd->add_option("--seed", a.seed, "Seed of every random choice")->capture_default_str();
}

std::function<void(const std::string&)> progressPrinter(const CommonArgs& a) {
  if (a.quiet) return {};
  return [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
}

// Writes each (file name, content) into the output directory; returns the paths written.
Expected<std::vector<std::string>> writeOutputs(const std::string& dir,
                                                const std::vector<std::pair<std::string, std::string>>& files) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{ErrorCode::kIo, fmt::format("cannot create directory '{}': {}", dir, ec.message()), {dir, 0, 0}};
  std::vector<std::string> paths;
  for (const auto& [name, content] : files) {
    std::string path = (std::filesystem::path(dir) / name).string();
    if (auto w = writeArtifact(path, content); !w) return w.error();
    paths.push_back(std::move(path));
  }
  return paths;
}

// --- pomdp-cost ---------------------------------------------------------------------------------

struct PomdpCostArgs {
  CommonArgs common;
  std::vector<double> costs = PomdpCostConfig{}.costs;
  double reference_cost = PomdpCostConfig{}.reference_cost;
  long long max_backups = PomdpCostConfig{}.max_backups;
  double precision = PomdpCostConfig{}.precision;
  int max_nodes = 0;
  std::string model;
};

std::string joinCosts(const std::vector<double>& costs) {
  std::string s;
  for (double c : costs) s += (s.empty() ? "" : ",") + formatDouble(c);
  return s;
}

int runPomdpCostCommand(const PomdpCostArgs& a) {
  PomdpCostConfig config;
  config.costs = a.costs;
  config.reference_cost = a.reference_cost;
  config.max_backups = a.max_backups;
  config.precision = a.precision;
  config.max_nodes = a.max_nodes;
  config.seed = a.common.seed;
  config.progress = progressPrinter(a.common);
  if (!a.model.empty()) {
    auto text = readFile(a.model);
    if (!text) return fail(text.error());
    config.model_text = std::move(*text);
    config.model_name = a.model;
  }
  auto result = runPomdpCost(config);
  if (!result) return fail(result.error());

  // The command that regenerates these files, with every setting spelled out.
  std::string command = fmt::format("mforge experiment pomdp-cost --costs {} --reference-cost {} --max-backups {} --precision {}",
                                    joinCosts(a.costs), formatDouble(a.reference_cost), a.max_backups,
                                    formatDouble(a.precision));
  if (a.max_nodes > 0) command += fmt::format(" --max-nodes {}", a.max_nodes);
  if (!a.model.empty()) command += " --model " + a.model;
  auto written = writeOutputs(a.common.out_dir, {{"pomdp-cost.csv", toCsv(pomdpCostTable(*result))},
                                                 {"pomdp-cost.svg", pomdpCostSvg(*result)},
                                                 {"pomdp-cost.md", pomdpCostMarkdown(*result, config, command)}});
  if (!written) return fail(written.error());

  nlohmann::ordered_json costs = nlohmann::ordered_json::array(), pomdp = costs, baseline = costs, nodes = costs;
  bool ge = true, strict = true;
  for (const auto& p : result->points) {
    costs.push_back(p.cost);
    pomdp.push_back(p.pomdp_payoff);
    baseline.push_back(p.baseline_payoff);
    nodes.push_back(p.pomdp_nodes);
    if (p.pomdp_payoff < p.baseline_payoff - 1e-6) ge = false;
    if (p.cost >= 1000 && !(p.pomdp_payoff > p.baseline_payoff + 1e-6)) strict = false;
  }
  if (a.common.json) {
    nlohmann::ordered_json j;
    j["experiment"] = "pomdp-cost";
    j["costs"] = costs;
    j["pomdp_payoff"] = pomdp;
    j["baseline_payoff"] = baseline;
    j["pomdp_nodes"] = nodes;
    j["reference_cost"] = a.reference_cost;
    j["baseline_nodes"] = result->baseline_nodes;
    j["pomdp_at_least_baseline"] = ge;
    j["pomdp_above_baseline_from_1000"] = strict;
    j["outputs"] = *written;
    printJson(j);
  } else {
    std::printf("%s", toMarkdown(pomdpCostTable(*result)).c_str());
    std::printf("POMDP >= baseline at every cost: %s; strictly above for costs >= 1000: %s\n", ge ? "yes" : "no",
                strict ? "yes" : "no");
    for (const auto& p : *written) std::printf("wrote %s\n", p.c_str());
  }
  return kExitOk;
}

// --- lm -----------------------------------------------------------------------------------------

struct LmArgs {
  CommonArgs common;
  int runs = LmConfig{}.runs;
  long long max_steps = LmConfig{}.max_steps;
};

int runLmCommand(const LmArgs& a) {
  LmConfig config;
  config.runs = a.runs;
  config.max_steps = a.max_steps;
  config.seed = a.common.seed;
  config.progress = progressPrinter(a.common);
  auto result = runLm(config);
  if (!result) return fail(result.error());

  const std::string command =
      fmt::format("mforge experiment lm --runs {} --max-steps {} --seed {}", a.runs, a.max_steps, a.common.seed);
  auto written = writeOutputs(a.common.out_dir, {{"lm.csv", toCsv(lmTable(*result, config))},
                                                 {"lm-runs.csv", toCsv(lmRunsTable(*result, config))},
                                                 {"lm.svg", lmCompletionSvg(*result, config)},
                                                 {"lm-steps.svg", lmStepsSvg(*result, config)},
                                                 {"lm.md", lmMarkdown(*result, config, command)}});
  if (!written) return fail(written.error());

  if (a.common.json) {
    auto nolmAt = [&](double density) -> nlohmann::ordered_json {
      for (const auto& [d, c] : result->nolm_completion_by_density)
        if (std::abs(d - density) < 1e-9) return c;
      return nullptr;
    };
    nlohmann::ordered_json j;
    j["experiment"] = "lm";
    j["lm_min_completion"] = result->lm_min_completion;
    j["nolm_completion_15"] = nolmAt(0.15);
    j["nolm_completion_20"] = nolmAt(0.20);
    nlohmann::ordered_json cells = nlohmann::ordered_json::array();
    for (const LmCell& c : result->cells) {
      const LmSet& set = config.sets[static_cast<std::size_t>(c.set)];
      nlohmann::ordered_json cj;
      cj["set"] = set.name;
      cj["density"] = set.density;
      cj["field_seed"] = result->fields[static_cast<std::size_t>(c.set)].seed;
      cj["series"] = config.series[static_cast<std::size_t>(c.series)].name;
      cj["lm"] = config.series[static_cast<std::size_t>(c.series)].lm;
      cj["runs"] = c.runs.size();
      cj["completed"] = c.completed;
      cj["completion"] = c.completion;
      cj["mean_steps"] = c.mean_steps;        // NaN (no completed run) prints as null
      cj["mean_distance"] = c.mean_distance;
      cj["common_runs"] = c.common_runs;
      cj["mean_steps_common"] = c.mean_steps_common;
      cj["mean_distance_common"] = c.mean_distance_common;
      cells.push_back(std::move(cj));
    }
    j["series"] = std::move(cells);
    j["outputs"] = *written;
    printJson(j);
  } else {
    std::printf("%s", toMarkdown(lmTable(*result, config)).c_str());
    for (const auto& p : *written) std::printf("wrote %s\n", p.c_str());
  }
  return kExitOk;
}

}  // namespace

void registerExperimentCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto* ex = app.add_subcommand("experiment", "Regenerate the seed report's experiments: CSV + SVG + markdown table");
  ex->require_subcommand(1);

  static PomdpCostArgs pc;
  auto* c_pc = ex->add_subcommand("pomdp-cost",
                                  "Room clearing: payoff of the re-solved POMDP plan vs a fixed baseline, per cost of failure");
  addCommon(c_pc, pc.common);
  c_pc->add_option("--costs", pc.costs, "Costs of failure (comma separated)")->delimiter(',')->capture_default_str();
  c_pc->add_option("--reference-cost", pc.reference_cost, "The baseline is the plan solved at this cost")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  c_pc->add_option("--max-backups", pc.max_backups, "Solver backup budget per cost (reproducible)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  c_pc->add_option("--precision", pc.precision, "Solver target gap at b0")->capture_default_str()->check(CLI::PositiveNumber);
  c_pc->add_option("--max-nodes", pc.max_nodes, "Policy-graph node budget (0: none)")->check(CLI::NonNegativeNumber);
  c_pc->add_option("--model", pc.model,
                   "Cassandra .POMDP whose reward rules of value -100 carry the cost (default: the embedded "
                   "examples/room_clearing/room_clearing.POMDP)");
  dispatcher.bind(c_pc, [] { return runPomdpCostCommand(pc); });

  static LmArgs lm;
  auto* c_lm = ex->add_subcommand("lm", "Learning momentum: 4 fixed fields x 5 robot series x N runs");
  addCommon(c_lm, lm.common);
  c_lm->add_option("--runs", lm.runs, "Runs per (set, series)")->capture_default_str()->check(CLI::Range(1, 100000));
  c_lm->add_option("--max-steps", lm.max_steps, "Cycle budget of a run (1 s cycles)")
      ->capture_default_str()->check(CLI::Range(1LL, 10000000LL));
  dispatcher.bind(c_lm, [] { return runLmCommand(lm); });
}

}  // namespace mforge::cli
