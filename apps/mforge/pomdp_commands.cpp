// mforge pomdp info | solve | eval | convert | dot
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/pomdp/evaluate.hpp"
#include "mforge/pomdp/io.hpp"
#include "mforge/pomdp/policy_graph.hpp"
#include "mforge/pomdp/policy_io.hpp"
#include "mforge/pomdp/solver.hpp"
#include "mforge/support/format.hpp"
#include "mforge/support/graphviz.hpp"

namespace mforge::cli {

namespace {

using namespace mforge::pomdp;

Expected<Model> loadModel(const std::string& path) {
  ReadNotes notes;
  auto model = readModelFile(path, &notes);
  for (const auto& w : notes.warnings) {
    std::string place = w.where.str();
    std::fprintf(stderr, "%s%swarning: %s\n", place.c_str(), place.empty() ? "" : ": ", w.message.c_str());
  }
  return model;
}

// Reads a policy and checks that it is a closed controller of `model`.
Expected<PolicyGraph> loadPolicy(const std::string& path, const Model& model) {
  auto graph = readPolicyFile(path, model);
  if (!graph) return graph;
  if (auto c = checkClosed(model, *graph); !c) {
    Error e = c.error();
    if (e.where.file.empty()) e.where = SourceLocation{path, 0, 0};
    return e;
  }
  return graph;
}

struct InfoArgs {
  std::string model;
  bool json = false;
};

int runInfo(const InfoArgs& args) {
  auto model = loadModel(args.model);
  if (!model) return fail(model.error());
  const Model& m = *model;
  if (args.json) {
    nlohmann::ordered_json j;
    j["states"] = m.numStates();
    j["actions"] = m.numActions();
    j["observations"] = m.numObservations();
    j["discount"] = m.discount;
    j["nonzeros"] = m.nonzeros();
    j["memory_bytes"] = m.memoryBytes();
    j["mdp"] = m.isMdp();
    printJson(j);
    return kExitOk;
  }
  std::printf("model         %s\n", args.model.c_str());
  std::printf("states        %d\n", m.numStates());
  std::printf("actions       %d\n", m.numActions());
  std::printf("observations  %d%s\n", m.numObservations(), m.isMdp() ? " (an MDP)" : "");
  std::printf("discount      %s\n", formatDouble(m.discount).c_str());
  std::printf("nonzeros      %zu (T and O over all actions)\n", m.nonzeros());
  std::printf("memory        %.1f KiB\n", static_cast<double>(m.memoryBytes()) / 1024.0);
  std::printf("reward range  [%s, %s] (R(s,a))\n", formatSig(m.reward.minCoeff(), 6).c_str(),
              formatSig(m.reward.maxCoeff(), 6).c_str());
  return kExitOk;
}

struct SolveArgs {
  std::string model;
  std::string prefix;
  double time_limit = 60.0;
  double precision = 1e-3;
  long long max_backups = 0;
  int max_nodes = 0;
  int explore_beliefs = SolverOptions{}.explore_beliefs;
  unsigned long long seed = 0;
  double target = std::numeric_limits<double>::quiet_NaN();
  bool json = false;
  bool quiet = false;
};

int runSolve(const SolveArgs& args) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto model = loadModel(args.model);
  if (!model) return fail(model.error());
  const Model& m = *model;
  SolverOptions opt;
  opt.precision = args.precision;
  opt.max_backups = args.max_backups;
  opt.seed = args.seed;
  opt.explore_beliefs = args.explore_beliefs;
  // The limit covers the whole command: most of it for the search, the rest for the controller.
  opt.time_limit_s = args.time_limit > 0 ? 0.75 * args.time_limit : 0.0;
  if (auto v = opt.validate(); !v) return fail(v.error());
  bool header = false;
  auto progress = [&](const SolverProgress& p) {
    if (args.quiet) return;
    if (!header) {
      std::fprintf(stderr, "%9s %12s %12s %11s %8s %9s %9s\n", "time(s)", "lower", "upper", "gap", "#alpha",
                   "#beliefs", "#backups");
      header = true;
    }
    std::fprintf(stderr, "%9.2f %12.6g %12.6g %11.4g %8zu %9zu %9lld\n", p.time_s, p.lower, p.upper, p.upper - p.lower,
                 p.alpha_vectors, p.belief_points, static_cast<long long>(p.backups));
  };
  auto sol = solve(m, opt, progress);
  if (!sol) {
    Error e = sol.error();
    if (e.where.file.empty()) e.where = SourceLocation{args.model, 0, 0};
    return fail(e);
  }
  const SolverSummary& sum = sol->summary;

  ImproveOptions io;
  io.max_nodes = args.max_nodes;
  if (args.time_limit > 0) {
    double used = std::chrono::duration<double>(Clock::now() - t0).count();
    // Keep part of what is left for the final exact evaluation and writing.
    io.time_limit_s = std::max(0.05, 0.6 * (args.time_limit - used));
  } else {
    io.time_limit_s = 0;
    io.max_iterations = 30;
  }
  if (auto v = io.validate(); !v) return fail(v.error());
  if (!args.quiet) std::fprintf(stderr, "building the policy graph (%zu backup records)...\n", sol->records.size());
  ImproveSummary isum;
  PolicyGraph graph = policyGraphFromSolution(m, *sol, io, &isum);
  auto exact = evaluateExact(m, graph);
  if (!exact) return fail(exact.error());
  if (!args.quiet) {
    std::fprintf(stderr, "policy graph: %d nodes, exact value %s (record graph %s, %d nodes)\n", graph.size(),
                 formatSig(exact->start_value, 7).c_str(), formatSig(isum.initial_value, 7).c_str(), isum.nodes_before);
  }

  PolicyValues values;
  values.node_values = exact->values;
  values.graph_value = exact->start_value;
  values.lower_bound = sum.lower_bound;
  values.upper_bound = sum.upper_bound;
  std::vector<int> node_actions;
  for (const auto& n : graph.nodes) node_actions.push_back(n.action);
  Eigen::MatrixXd bound(static_cast<long>(sol->alphas.size()), m.numStates());
  std::vector<int> bound_actions;
  for (std::size_t k = 0; k < sol->alphas.size(); ++k) {
    bound.row(static_cast<long>(k)) = sol->alphas[k].values.transpose();
    bound_actions.push_back(sol->alphas[k].action);
  }
  const std::vector<std::string> inputs{args.model};
  for (const auto& [suffix, content] :
       std::vector<std::pair<std::string, std::string>>{{".pg", writePg(graph)},
                                                        {".alpha", writeAlpha(node_actions, exact->values)},
                                                        {".bound.alpha", writeAlpha(bound_actions, bound)},
                                                        {".policy.json", writePolicyJson(m, graph, values)}}) {
    if (auto w = writeArtifact(args.prefix + suffix, content, inputs); !w) return fail(w.error());
  }
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();
  if (args.json) {
    nlohmann::ordered_json j;
    j["lower_bound"] = sum.lower_bound;
    j["upper_bound"] = sum.upper_bound;
    j["time_s"] = total;
    j["solve_time_s"] = sum.time_s;
    j["alpha_vectors"] = sum.alpha_vectors;
    j["belief_points"] = sum.belief_points;
    j["backups"] = sum.backups;
    j["graph_nodes"] = graph.size();
    j["graph_value"] = exact->start_value;
    j["start_node"] = graph.start;
    j["termination"] = toString(sum.termination);
    j["evaluation"] = exact->method;
    double target1 = sum.lower_bound - 0.01 * std::abs(sum.lower_bound);
    for (const auto& [t, v] : sum.lower_history) {
      if (v >= target1) {
        j["time_to_1pct_s"] = t;
        break;
      }
    }
    j["outputs"] = {args.prefix + ".pg", args.prefix + ".alpha", args.prefix + ".bound.alpha",
                    args.prefix + ".policy.json"};
    printJson(j);
  } else {
    std::printf("solved %s in %.2f s (%s)\n", args.model.c_str(), total, toString(sum.termination));
    std::printf("  bounds at b0     [%s, %s]\n", formatSig(sum.lower_bound, 7).c_str(), formatSig(sum.upper_bound, 7).c_str());
    std::printf("  alpha vectors    %zu\n", sum.alpha_vectors);
    std::printf("  policy graph     %d nodes, start node %d\n", graph.size(), graph.start);
    std::printf("  graph value      %s (exact, %s)\n", formatSig(exact->start_value, 7).c_str(), exact->method.c_str());
    std::printf("  wrote            %s.{pg,alpha,bound.alpha,policy.json}\n", args.prefix.c_str());
  }
  if (!std::isnan(args.target) && exact->start_value < args.target) {
    std::fprintf(stderr, "graph value %s is below the target %s\n", formatSig(exact->start_value, 7).c_str(),
                 formatSig(args.target, 7).c_str());
    return kExitNegative;
  }
  return kExitOk;
}

struct EvalArgs {
  std::string model;
  std::string policy;
  bool exact = false;
  int sims = 0;
  unsigned long long seed = 1;
  bool json = false;
};

int runEval(const EvalArgs& args) {
  auto model = loadModel(args.model);
  if (!model) return fail(model.error());
  auto graph = loadPolicy(args.policy, *model);
  if (!graph) return fail(graph.error());
  const bool do_exact = args.exact || args.sims == 0;
  const int sims = args.sims > 0 ? args.sims : (args.exact ? 0 : 1000);
  nlohmann::ordered_json j;
  j["graph_nodes"] = graph->size();
  j["start_node"] = graph->start;
  if (do_exact) {
    auto ev = evaluateExact(*model, *graph);
    if (!ev) return fail(ev.error());
    j["value_exact"] = ev->start_value;
    j["evaluation"] = ev->method;
    j["reachable_pairs"] = ev->reachable_pairs;
  }
  if (sims > 0) {
    MonteCarloOptions mc;
    mc.simulations = sims;
    mc.seed = args.seed;
    auto r = simulate(*model, *graph, mc);
    j["mc_mean"] = r.mean;
    j["mc_ci95"] = r.ci95;
    j["mc_sims"] = r.simulations;
    j["mc_horizon"] = r.horizon;
  }
  if (args.json) {
    printJson(j);
  } else {
    std::printf("policy graph   %d nodes, start node %d\n", graph->size(), graph->start);
    if (j.contains("value_exact")) std::printf("exact value    %s\n", formatSig(j["value_exact"].get<double>(), 8).c_str());
    if (j.contains("mc_mean")) {
      std::printf("monte carlo    %s ± %s (95%%, %d runs, horizon %d)\n", formatSig(j["mc_mean"].get<double>(), 6).c_str(),
                  formatSig(j["mc_ci95"].get<double>(), 3).c_str(), j["mc_sims"].get<int>(), j["mc_horizon"].get<int>());
    }
  }
  return kExitOk;
}

struct ConvertArgs {
  std::string in, out, to;
};

int runConvert(const ConvertArgs& args) {
  auto model = loadModel(args.in);
  if (!model) return fail(model.error());
  auto format = formatFromName(args.to.empty() ? args.out : args.to);
  if (!format) return fail(Error{ErrorCode::kUsage, format.error().message, {}});
  if (auto w = writeArtifact(args.out, writeModel(*model, *format), {args.in}); !w) return fail(w.error());
  return kExitOk;
}

struct DotArgs {
  std::string model, policy, out;
};

int runDot(const DotArgs& args) {
  auto model = loadModel(args.model);
  if (!model) return fail(model.error());
  auto graph = loadPolicy(args.policy, *model);
  if (!graph) return fail(graph.error());
  auto ev = evaluateExact(*model, *graph);
  std::string text = policyGraphDot(*model, *graph, ev ? &ev->values : nullptr);
  if (auto w = writeGraph(text, args.out); !w) return fail(w.error());
  return kExitOk;
}

}  // namespace

void registerPomdpCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto* pomdp = app.add_subcommand("pomdp", "POMDP models: info, solve, eval, convert, dot");
  pomdp->require_subcommand(1);

  static InfoArgs info;
  auto* c_info = pomdp->add_subcommand("info", "Print a model's sizes, discount, non-zeros and memory");
  c_info->add_option("MODEL", info.model, "Model file (.POMDP, .pomdpx or .json)")->required();
  c_info->add_flag("--json", info.json, "Print one JSON object");
  dispatcher.bind(c_info, [] { return runInfo(info); });

  static SolveArgs solveArgs;
  auto* c_solve = pomdp->add_subcommand("solve", "Solve a POMDP into a closed, exactly evaluated policy graph");
  c_solve->add_option("MODEL", solveArgs.model, "Model file")->required();
  c_solve->add_option("-o,--output", solveArgs.prefix, "Output prefix: PREFIX.pg, .alpha, .bound.alpha, .policy.json")
      ->required();
  c_solve->add_option("--time-limit", solveArgs.time_limit, "Seconds for the whole command (0 = no limit)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  c_solve->add_option("--precision", solveArgs.precision, "Stop when upper - lower <= this at b0")
      ->capture_default_str()->check(CLI::PositiveNumber);
  c_solve->add_option("--max-backups", solveArgs.max_backups, "Backup budget (0 = none; reproducible on any machine)")
      ->check(CLI::NonNegativeNumber);
  c_solve->add_option("--max-nodes", solveArgs.max_nodes, "Largest policy graph to emit (0 = no limit)")
      ->check(CLI::NonNegativeNumber);
  c_solve->add_option("--explore-beliefs", solveArgs.explore_beliefs,
                      "Beliefs gathered by random exploration from b0 for Perseus stages (0 = none)")
      ->capture_default_str()->check(CLI::Range(0, 1'000'000));
  c_solve->add_option("--seed", solveArgs.seed, "Seed of the exploration walk (same seed and budget, same output)");
  c_solve->add_option("--target", solveArgs.target, "Exit 1 when the graph value is below this");
  c_solve->add_flag("--json", solveArgs.json, "Print the summary as one JSON object");
  c_solve->add_flag("-q,--quiet", solveArgs.quiet, "No progress table on stderr");
  dispatcher.bind(c_solve, [] { return runSolve(solveArgs); });

  static EvalArgs evalArgs;
  auto* c_eval = pomdp->add_subcommand("eval", "Evaluate a policy graph exactly and/or by Monte Carlo");
  c_eval->add_option("MODEL", evalArgs.model, "Model file")->required();
  c_eval->add_option("--policy", evalArgs.policy, "policy.json or pomdp-solve .pg (start from the .alpha beside it)")
      ->required();
  c_eval->add_flag("--exact", evalArgs.exact, "Solve the linear system for the exact value");
  c_eval->add_option("--sims", evalArgs.sims, "Monte-Carlo runs")->check(CLI::Range(0, 100000000));
  c_eval->add_option("--seed", evalArgs.seed, "Seed of the simulator")->capture_default_str();
  c_eval->add_flag("--json", evalArgs.json, "Print value_exact, mc_mean, mc_ci95 as JSON");
  dispatcher.bind(c_eval, [] { return runEval(evalArgs); });

  static ConvertArgs convertArgs;
  auto* c_conv = pomdp->add_subcommand("convert", "Convert between .POMDP, .pomdpx and mforge JSON");
  c_conv->add_option("IN", convertArgs.in, "Input model")->required();
  c_conv->add_option("OUT", convertArgs.out, "Output file; format from its extension")->required();
  c_conv->add_option("--to", convertArgs.to, "Output format: pomdp | pomdpx | json");
  dispatcher.bind(c_conv, [] { return runConvert(convertArgs); });

  static DotArgs dotArgs;
  auto* c_dot = pomdp->add_subcommand("dot", "Draw a policy graph (Graphviz .dot or .svg)");
  c_dot->add_option("MODEL", dotArgs.model, "Model file")->required();
  c_dot->add_option("--policy", dotArgs.policy, "policy.json or .pg")->required();
  c_dot->add_option("-o,--output", dotArgs.out, "OUT.dot or OUT.svg")->required();
  dispatcher.bind(c_dot, [] { return runDot(dotArgs); });
}

}  // namespace mforge::cli
