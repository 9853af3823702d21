// mforge experiment pomdp-cost | lm | qlearn | cbr | hospital | casebase: the seed report's experiments, regenerated (docs/experiments.md).
// Each verb runs one experiment of the experiments library with its full configuration (flags shrink
// it) and writes NAME.csv, NAME.svg and NAME.md into -o DIR (docs/results by default).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/casebase/case_library.hpp"
#include "mforge/experiments/cbr.hpp"
#include "mforge/experiments/lm.hpp"
#include "mforge/experiments/pomdp_cost.hpp"
#include "mforge/experiments/qlearn.hpp"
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
  unsigned jobs = 0;
};

void addCommon(CLI::App* cmd, CommonArgs& a) {
  cmd->add_option("-o,--output-dir", a.out_dir, "Directory for the CSV, SVG and markdown files")->capture_default_str();
  cmd->add_flag("--json", a.json, "Print the headline figures as one JSON object");
  cmd->add_flag("-q,--quiet", a.quiet, "No progress lines on stderr");
  cmd->add_option("--seed", a.seed, "Seed of every random choice. Fields and runs are numbered seed + offset + index "
                  "(indices below 100000): seeds 100000 apart share nothing, closer ones share fields")
      ->capture_default_str();
  cmd->add_option("-j,--jobs", a.jobs, "Threads for the independent runs (0: every hardware thread); the outputs do not "
                  "depend on it")
      ->capture_default_str()
      ->check(CLI::Range(0u, 256u));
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

// The text output's last lines: one "wrote PATH" per file written.
void printWritten(const std::vector<std::string>& paths) {
  for (const auto& p : paths) std::printf("wrote %s\n", p.c_str());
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
  config.jobs = a.common.jobs;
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
    printWritten(*written);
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
  config.jobs = a.common.jobs;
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
    printWritten(*written);
  }
  return kExitOk;
}

// --- qlearn -------------------------------------------------------------------------------------

struct QlearnArgs {
  CommonArgs common;
  int episodes = QlearnConfig{}.episodes;
  int eval_every = QlearnConfig{}.eval_every;
  int eval_runs = QlearnConfig{}.eval_runs;
  long long max_steps = QlearnConfig{}.max_steps;
  double gamma = QlearnConfig{}.gamma;
};

int runQlearnCommand(const QlearnArgs& a) {
  QlearnConfig config;
  config.episodes = a.episodes;
  config.eval_every = a.eval_every;
  config.eval_runs = a.eval_runs;
  config.max_steps = a.max_steps;
  config.gamma = a.gamma;
  config.seed = a.common.seed;
  config.jobs = a.common.jobs;
  config.progress = progressPrinter(a.common);
  auto result = runQlearn(config);
  if (!result) return fail(result.error());

  const std::string command =
      fmt::format("mforge experiment qlearn --episodes {} --eval-every {} --eval-runs {} --max-steps {} --q-gamma {} --seed {}",
                  a.episodes, a.eval_every, a.eval_runs, a.max_steps, formatDouble(a.gamma), a.common.seed);
  auto written = writeOutputs(a.common.out_dir, {{"qlearn.csv", toCsv(qlearnTable(*result, config))},
                                                 {"qlearn.svg", qlearnSvg(*result, config)},
                                                 {"qlearn.md", qlearnMarkdown(*result, config, command)}});
  if (!written) return fail(written.error());

  if (a.common.json) {
    nlohmann::ordered_json j;
    j["experiment"] = "qlearn";
    j["learned_success"] = result->learned_success;
    j["handmade_success"] = result->handmade_success;
    j["initial_success"] = result->initial_success;
    j["model_based_success"] = result->model_success;  // NaN (no transitions) prints as null
    j["episodes"] = a.episodes;
    j["eval_runs"] = a.eval_runs;
    nlohmann::ordered_json curve = nlohmann::ordered_json::array();
    for (const QlearnPoint& p : result->curve) {
      nlohmann::ordered_json pj;
      pj["episodes"] = p.episodes;
      pj["success"] = p.success;
      pj["train_success"] = p.train_success;  // NaN (no training yet) prints as null
      curve.push_back(std::move(pj));
    }
    j["curve"] = std::move(curve);
    j["outputs"] = *written;
    printJson(j);
  } else {
    std::printf("%s", toMarkdown(qlearnTable(*result, config)).c_str());
    std::printf("learned success %s, model-based %s, hand-written FSA %s\n", formatCell(result->learned_success, 3).c_str(),
                formatCell(result->model_success, 3).c_str(), formatCell(result->handmade_success, 3).c_str());
    printWritten(*written);
  }
  return kExitOk;
}

// --- cbr | hospital | casebase (experiments 1, 2 and 5) ------------------------------------------

struct CbrArgs {
  CommonArgs common;
  std::vector<double> densities = CbrExpConfig{}.densities;
  int runs = CbrExpConfig{}.runs;
  int tune_fields = StaticTuneConfig{}.fields;
  int tune_evals = StaticTuneConfig{}.evals;
  int library_fields = LibraryConfig{}.tune_fields;
  int library_evals = LibraryConfig{}.evals;
  bool library_baseline_starts = false;
  bool library_ahead = false;
  int library_regions = LibraryConfig{}.train.cbr.features.num_regions;
  long long max_steps = CbrSetup{}.max_steps;
  std::string cases;    // use this library instead of building ours
  bool validation = false;  // cbr | casebase: validation fields instead of the test fields
  std::string shipped = "../shared/missionlab/demos/mars_demos/cbr_behavioral_select.cases";  // casebase only
  // hospital only
  int worlds = HospitalConfig{}.worlds;
  int train_worlds = HospitalConfig{}.train_worlds;
};

void addCbrOptions(CLI::App* cmd, CbrArgs& a, bool field_experiment) {
  addCommon(cmd, a.common);
  if (field_experiment) {
    cmd->add_option("--densities", a.densities, "Obstacle densities (comma separated)")->delimiter(',')->capture_default_str();
    cmd->add_option("--runs", a.runs, "Test fields per density")->capture_default_str()->check(CLI::Range(1, 10000));
    cmd->add_option("--tune-fields", a.tune_fields, "Training fields per density for the static baseline's tuning")
        ->capture_default_str()->check(CLI::Range(1, 1000));
    cmd->add_option("--tune-evals", a.tune_evals, "NLopt evaluations per density for the static baseline")
        ->capture_default_str()->check(CLI::Range(1, 100000));
    cmd->add_flag("--validation", a.validation,
                  "Run on validation fields (training seeds no tuning uses) instead of the test fields, to choose "
                  "methods without looking at the test fields");
  } else {
    cmd->add_option("--worlds", a.worlds, "Test worlds")->capture_default_str()->check(CLI::Range(1, 10000));
    cmd->add_option("--train-worlds", a.train_worlds, "Training worlds the static baseline is tuned on")
        ->capture_default_str()->check(CLI::Range(1, 1000));
    cmd->add_option("--tune-evals", a.tune_evals, "NLopt evaluations for the static baseline")
        ->capture_default_str()->check(CLI::Range(1, 100000));
  }
  cmd->add_option("--library-fields", a.library_fields, "Training fields per density for tuning our library's outputs")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--library-evals", a.library_evals, "NLopt evaluations for our library's outputs")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--library-regions", a.library_regions,
                  "Angular regions of our library's features (MissionLab's 4; the robot's CBR takes the library's)")
      ->capture_default_str()->check(CLI::Range(1, runtime::kCbrMaxRegions));
  cmd->add_flag("--library-ahead", a.library_ahead,
                "Also tune how much the rule's openness reads the region toward the goal against the mean of all "
                "regions (from 1 and from 0.5)");
  if (field_experiment)
    cmd->add_flag("--library-baseline-starts", a.library_baseline_starts,
                  "Also start our library's tuning from rules made of the tuned static baseline (open end: the "
                  "sparsest density's parameters)");
  cmd->add_option("--max-steps", a.max_steps, "Cycle budget of a run (1 s cycles)")
      ->capture_default_str()->check(CLI::Range(1LL, 10000000LL));
  cmd->add_option("--cases", a.cases, "Use this case library (.json or .cases) instead of building ours");
}

std::string joinNumbers(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ",") + formatDouble(x);
  return s;
}

// Fills what the three experiments share; returns the library flags of the regenerating command.
Expected<std::string> cbrCommon(const CbrArgs& a, CbrSetup& setup, LibraryConfig& library,
                                std::optional<casebase::CaseLibrary>& cases, std::string& cases_name) {
  setup.max_steps = a.max_steps;
  setup.seed = a.common.seed;
  setup.jobs = a.common.jobs;
  library.tune_fields = a.library_fields;
  library.evals = a.library_evals;
  library.baseline_starts = a.library_baseline_starts;
  library.train.cbr.features.num_regions = a.library_regions;
  library.tune_ahead = a.library_ahead;
  std::string flags = fmt::format("--max-steps {} --seed {}", a.max_steps, a.common.seed);
  if (!a.cases.empty()) {
    auto lib = casebase::readCaseLibraryFile(a.cases);
    if (!lib) return lib.error();
    cases = std::move(*lib);
    cases_name = a.cases;
    flags += " --cases " + a.cases;
  } else {
    flags += fmt::format(" --library-fields {} --library-evals {}", a.library_fields, a.library_evals);
    if (a.library_baseline_starts) flags += " --library-baseline-starts";
    if (a.library_ahead) flags += " --library-ahead";
    if (a.library_regions != LibraryConfig{}.train.cbr.features.num_regions)
      flags += fmt::format(" --library-regions {}", a.library_regions);
  }
  return flags;
}

nlohmann::ordered_json nullable(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; }

nlohmann::ordered_json densitiesJson(const CbrExpResult& r) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const CbrDensityResult& dr : r.densities) {
    nlohmann::ordered_json d;
    d["density"] = dr.density;
    d["static_solved"] = dr.comparisons[0].static_solved;
    nlohmann::ordered_json systems = nlohmann::ordered_json::array();
    for (std::size_t s = 0; s < dr.comparisons.size(); ++s) {
      const Comparison& c = dr.comparisons[s];
      nlohmann::ordered_json sj;
      sj["system"] = r.system_names[s];
      sj["solved"] = c.solved;
      sj["common_runs"] = c.common;
      sj["improvement_distance_pct"] = nullable(c.improvement_distance_pct);
      sj["improvement_steps_pct"] = nullable(c.improvement_steps_pct);
      systems.push_back(std::move(sj));
    }
    d["systems"] = std::move(systems);
    arr.push_back(std::move(d));
  }
  return arr;
}

// The experiment-1 configuration `cbr` and `casebase` share, and the regenerating command line of
// `mforge experiment VERB` with it.
Expected<std::string> cbrExpConfig(const CbrArgs& a, const char* verb, CbrExpConfig& config) {
  auto flags = cbrCommon(a, config.setup, config.library, config.cases, config.cases_name);
  if (!flags) return flags.error();
  config.densities = a.densities;
  config.runs = a.runs;
  config.tune.fields = a.tune_fields;
  config.tune.evals = a.tune_evals;
  config.library.densities = a.densities;
  config.validation = a.validation;
  config.progress = progressPrinter(a.common);
  std::string command = fmt::format("mforge experiment {} --densities {} --runs {} --tune-fields {} --tune-evals {} {}",
                                    verb, joinNumbers(a.densities), a.runs, a.tune_fields, a.tune_evals, *flags);
  if (a.validation) command += " --validation";
  return command;
}

// The end of `cbr` and `casebase`: --json adds the per-density figures and the files written to the
// verb's headline object `j` and prints it; text output is the table and the paths.
int finishCbr(const CbrArgs& a, nlohmann::ordered_json j, const CbrExpResult& result, const CbrExpConfig& config,
              const std::vector<std::string>& written) {
  if (a.common.json) {
    j["densities"] = densitiesJson(result);
    j["outputs"] = written;
    printJson(j);
  } else {
    std::printf("%s", toMarkdown(cbrTable(result, config)).c_str());
    printWritten(written);
  }
  return kExitOk;
}

int runCbrCommand(const CbrArgs& a) {
  CbrExpConfig config;
  auto command = cbrExpConfig(a, "cbr", config);
  if (!command) return fail(command.error());
  auto result = runCbrExperiment(config);
  if (!result) return fail(result.error());
  std::vector<std::pair<std::string, std::string>> files = {
      {"cbr.csv", toCsv(cbrTable(*result, config))},
      {"cbr-runs.csv", toCsv(cbrRunsTable(*result, config))},
      {"cbr.svg", cbrSvg(*result, config)},
      {"cbr.md", cbrMarkdown(*result, config, *command, "Experiment 1: CBR vs NLopt-tuned static parameters")}};
  if (result->built) files.push_back({"cbr-library.json", casebase::writeCasesJson(result->library.library)});
  auto written = writeOutputs(a.common.out_dir, files);
  if (!written) return fail(written.error());
  nlohmann::ordered_json j;
  if (a.common.json) {
    j["experiment"] = "cbr";
    j["mean_improvement_distance_pct"] = nullable(result->mean_improvement_distance_pct[0]);
    j["mean_improvement_steps_pct"] = nullable(result->mean_improvement_steps_pct[0]);
    const ImprovementInterval& ci = result->improvement_interval[0];
    j["mean_improvement_distance_pct_ci95"] = {nullable(ci.distance_lo), nullable(ci.distance_hi)};
    j["mean_improvement_steps_pct_ci95"] = {nullable(ci.steps_lo), nullable(ci.steps_hi)};
    j["cbr_solved"] = result->solved[0];
    j["static_solved"] = result->static_solved;
    j["cbr_never_solves_fewer"] = static_cast<bool>(result->never_fewer[0]);
    j["library_cases"] = result->library.library.cases.size();
  }
  return finishCbr(a, std::move(j), *result, config, *written);
}

int runCasebaseExpCommand(const CbrArgs& a) {
  CbrExpConfig config;
  auto built = cbrExpConfig(a, "casebase", config);
  if (!built) return fail(built.error());
  bool shipped = false;
  std::error_code ec;
  // The default path is relative to the repository root, where the README's commands run; from
  // another directory the same path beside the source tree this binary was built from is tried
  // (the regenerating command keeps the path as given).
  std::string path = a.shipped;
  if (!path.empty() && !std::filesystem::exists(path, ec) && std::filesystem::path(path).is_relative()) {
    const std::filesystem::path beside = std::filesystem::path(MFORGE_SOURCE_DIR) / path;
    if (std::filesystem::exists(beside, ec)) {
      path = beside.lexically_normal().string();
      if (config.progress) config.progress(fmt::format("casebase: the shipped library: {}", path));
    }
  }
  if (!path.empty() && std::filesystem::exists(path, ec)) {
    auto lib = casebase::readCaseLibraryFile(path);
    if (!lib) return fail(lib.error());
    config.others.emplace_back("shipped MissionLab library", std::move(*lib));
    shipped = true;
  } else if (config.progress) {
    config.progress(fmt::format("casebase: the shipped library '{}' is absent: reporting the learned library only", a.shipped));
  }
  auto result = runCbrExperiment(config);
  if (!result) return fail(result.error());
  std::string command = *built;
  if (shipped) command += " --shipped " + a.shipped;
  std::string md = cbrMarkdown(*result, config, command, "Experiment 5: learned vs shipped case library");
  if (!shipped)
    md += fmt::format("\nThe shipped MissionLab library ({}) was not found: only the learned library is reported.\n", a.shipped);
  auto written = writeOutputs(a.common.out_dir, {{"casebase.csv", toCsv(cbrTable(*result, config))},
                                                 {"casebase-runs.csv", toCsv(cbrRunsTable(*result, config))},
                                                 {"casebase.svg", cbrSvg(*result, config)},
                                                 {"casebase.md", md}});
  if (!written) return fail(written.error());
  auto both = [&](std::size_t s) {
    return nullable((result->mean_improvement_distance_pct[s] + result->mean_improvement_steps_pct[s]) / 2.0);
  };
  nlohmann::ordered_json j;
  if (a.common.json) {
    j["experiment"] = "casebase";
    // The mean of the distance and steps improvements (each averaged over the densities).
    j["learned_improvement_pct"] = both(0);
    j["shipped_improvement_pct"] = shipped ? both(1) : nlohmann::ordered_json(nullptr);
    j["learned_improvement_distance_pct"] = nullable(result->mean_improvement_distance_pct[0]);
    j["learned_improvement_steps_pct"] = nullable(result->mean_improvement_steps_pct[0]);
    j["learned_solved"] = result->solved[0];
    if (shipped) {
      j["shipped_improvement_distance_pct"] = nullable(result->mean_improvement_distance_pct[1]);
      j["shipped_improvement_steps_pct"] = nullable(result->mean_improvement_steps_pct[1]);
      j["shipped_solved"] = result->solved[1];
    }
    j["shipped_found"] = shipped;
    j["static_solved"] = result->static_solved;
  }
  return finishCbr(a, std::move(j), *result, config, *written);
}

int runHospitalCommand(const CbrArgs& a) {
  HospitalConfig config;
  auto flags = cbrCommon(a, config.setup, config.library, config.cases, config.cases_name);
  if (!flags) return fail(flags.error());
  config.worlds = a.worlds;
  config.train_worlds = a.train_worlds;
  config.tune_evals = a.tune_evals;
  config.progress = progressPrinter(a.common);
  auto result = runHospital(config);
  if (!result) return fail(result.error());
  const std::string command = fmt::format("mforge experiment hospital --worlds {} --train-worlds {} --tune-evals {} {}",
                                          a.worlds, a.train_worlds, a.tune_evals, *flags);
  auto written = writeOutputs(a.common.out_dir, {{"hospital.csv", toCsv(hospitalTable(*result))},
                                                 {"hospital.svg", hospitalSvg(*result, config)},
                                                 {"hospital.md", hospitalMarkdown(*result, config, command)}});
  if (!written) return fail(written.error());
  const Comparison& c = result->comparison;
  if (a.common.json) {
    nlohmann::ordered_json j;
    j["experiment"] = "hospital";
    j["improvement_distance_pct"] = nullable(c.improvement_distance_pct);
    j["improvement_steps_pct"] = nullable(c.improvement_steps_pct);
    j["improvement_distance_pct_ci95"] = {nullable(result->interval.distance_lo), nullable(result->interval.distance_hi)};
    j["improvement_steps_pct_ci95"] = {nullable(result->interval.steps_lo), nullable(result->interval.steps_hi)};
    j["cbr_solved"] = c.solved;
    j["static_solved"] = c.static_solved;
    j["common_runs"] = c.common;
    j["worlds"] = a.worlds;
    j["outputs"] = *written;
    printJson(j);
  } else {
    std::printf("%s", toMarkdown(hospitalTable(*result)).c_str());
    std::printf("distance %s%% and steps %s%% better with CBR over %d common runs\n",
                formatCell(c.improvement_distance_pct, 1).c_str(), formatCell(c.improvement_steps_pct, 1).c_str(), c.common);
    printWritten(*written);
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

  static QlearnArgs ql;
  auto* c_ql = ex->add_subcommand("qlearn", "Intercept scenario: QLEARN learning curve vs the hand-written FSA");
  addCommon(c_ql, ql.common);
  c_ql->add_option("--episodes", ql.episodes, "Training episodes (the Q table carried)")
      ->capture_default_str()->check(CLI::Range(0, 1000000));
  c_ql->add_option("--eval-every", ql.eval_every, "Evaluate after every K training episodes")
      ->capture_default_str()->check(CLI::Range(1, 1000000));
  c_ql->add_option("--eval-runs", ql.eval_runs, "Evaluation episodes (fixed seeds; the FSA runs the same)")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  c_ql->add_option("--max-steps", ql.max_steps, "Cycle budget of an episode (1 s cycles)")
      ->capture_default_str()->check(CLI::Range(1LL, 10000000LL));
  c_ql->add_option("--q-gamma", ql.gamma, "QLEARN discount factor (mforge run --q-gamma)")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  dispatcher.bind(c_ql, [] { return runQlearnCommand(ql); });

  static CbrArgs cbr;
  auto* c_cbr = ex->add_subcommand("cbr", "CBR vs NLopt-tuned static GoTo over random fields of density 0.05...0.40");
  addCbrOptions(c_cbr, cbr, true);
  dispatcher.bind(c_cbr, [] { return runCbrCommand(cbr); });

  static CbrArgs hosp;
  auto* c_hosp = ex->add_subcommand("hospital", "Hospital approach: CBR vs static GoTo across five bands of different density");
  addCbrOptions(c_hosp, hosp, false);
  dispatcher.bind(c_hosp, [] { return runHospitalCommand(hosp); });

  static CbrArgs cbx;
  auto* c_cbx = ex->add_subcommand("casebase", "Our learned case library vs MissionLab's shipped one on the experiment-1 fields");
  addCbrOptions(c_cbx, cbx, true);
  c_cbx->add_option("--shipped", cbx.shipped, "MissionLab's cbr_behavioral_select.cases (skipped when absent)")
      ->capture_default_str();
  dispatcher.bind(c_cbx, [] { return runCasebaseExpCommand(cbx); });
}

}  // namespace mforge::cli
