// mforge rltrain vi | pi: value iteration and policy iteration on an explicit MDP (docs/rltrain.md).
#include <cstdio>
#include <string>

#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/rltrain/mdp.hpp"
#include "mforge/rltrain/policy_io.hpp"
#include "mforge/rltrain/solve.hpp"
#include "mforge/support/format.hpp"

namespace mforge::cli {

void registerRltrainCommands(CLI::App& app, Dispatcher& dispatcher);

namespace {

using namespace mforge::rltrain;

// States listed in the text report; -o and --json always hold them all.
constexpr int kPrintedStates = 50;

struct SolveMdpArgs {
  std::string model;
  std::string output;
  bool json = false;
  bool underlying_mdp = false;
  long max_iterations = 0;   // 0: the algorithm's default
  double epsilon = ValueIterationOptions{}.epsilon;
  bool jacobi = false;
};

Expected<Mdp> loadMdp(const SolveMdpArgs& args) {
  pomdp::ReadNotes notes;
  auto mdp = readMdpFile(args.model, args.underlying_mdp, &notes);
  for (const auto& w : notes.warnings) {
    std::string place = w.where.str();
    std::fprintf(stderr, "%s%swarning: %s\n", place.c_str(), place.empty() ? "" : ": ", w.message.c_str());
  }
  if (!mdp && mdp.error().message.find("it is a POMDP") != std::string::npos) {
    Error e = mdp.error();
    e.message += " (--underlying-mdp solves its fully observable MDP)";
    return e;
  }
  return mdp;
}

void printReport(const SolveMdpArgs& args, const Mdp& mdp, const MdpSolution& sol, const char* algorithm) {
  std::printf("%s on %s: %d states, %d actions, discount %s\n", sol.method.c_str(), args.model.c_str(),
              mdp.numStates(), mdp.numActions(), formatDouble(mdp.discount).c_str());
  std::printf("  iterations   %ld%s\n", sol.iterations,
              std::string(algorithm) == "vi" ? " sweeps" : " policy evaluations");
  std::printf("  residual     %s (Bellman, max over states)\n", formatSig(sol.residual, 3).c_str());
  std::printf("  converged    %s\n", sol.converged ? "yes" : "no (iteration budget spent)");
  std::printf("  start value  %s\n", formatSig(sol.start_value, 10).c_str());
  std::printf("  policy       state -> action (value)\n");
  const int shown = std::min(mdp.numStates(), kPrintedStates);
  for (int s = 0; s < shown; ++s) {
    std::printf("    %s -> %s (%s)\n", mdp.states[static_cast<std::size_t>(s)].c_str(),
                mdp.actions[static_cast<std::size_t>(sol.policy[static_cast<std::size_t>(s)])].c_str(),
                formatSig(sol.values[s], 10).c_str());
  }
  if (shown < mdp.numStates()) {
    std::printf("    ... %d more states (-o FILE writes them all)\n", mdp.numStates() - shown);
  }
  if (!args.output.empty()) std::printf("  wrote        %s\n", args.output.c_str());
}

int runSolveMdp(const SolveMdpArgs& args, const char* algorithm) {
  auto mdp = loadMdp(args);
  if (!mdp) return fail(mdp.error());
  Expected<MdpSolution> sol = Error{};
  if (std::string(algorithm) == "vi") {
    ValueIterationOptions opt;
    opt.epsilon = args.epsilon;
    opt.jacobi = args.jacobi;
    if (args.max_iterations > 0) opt.max_iterations = args.max_iterations;
    sol = valueIteration(*mdp, opt);
  } else {
    PolicyIterationOptions opt;
    if (args.max_iterations > 0) opt.max_iterations = args.max_iterations;
    sol = policyIteration(*mdp, opt);
  }
  if (!sol) return fail(sol.error());
  if (!args.output.empty()) {
    if (auto w = writeArtifact(args.output, writePolicyJson(*mdp, *sol, algorithm, args.model), {args.model}); !w) {
      return fail(w.error());
    }
  }
  if (args.json) {
    nlohmann::ordered_json j = policyJson(*mdp, *sol, algorithm, args.model);
    if (!args.output.empty()) j["output"] = args.output;
    printJson(j);
  } else {
    printReport(args, *mdp, *sol, algorithm);
  }
  if (!sol->converged) {
    std::fprintf(stderr, "%s did not converge in %ld iterations (residual %s)\n", algorithm, sol->iterations,
                 formatSig(sol->residual, 3).c_str());
    return kExitNegative;
  }
  return kExitOk;
}

void addCommonOptions(CLI::App* cmd, SolveMdpArgs& args) {
  cmd->add_option("MODEL", args.model, "MDP file: Cassandra .POMDP format without 'observations:'")->required();
  cmd->add_option("-o,--output", args.output, "Write the policy and values as JSON (docs/formats/mdp-policy.md)");
  cmd->add_flag("--json", args.json, "Print the policy document as one JSON object");
  cmd->add_flag("--underlying-mdp", args.underlying_mdp,
                "Accept a POMDP and solve its fully observable MDP (observations ignored)");
}

}  // namespace

void registerRltrainCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto* rl = app.add_subcommand("rltrain", "MDPs: value iteration, policy iteration");
  rl->require_subcommand(1);

  static SolveMdpArgs vi;
  auto* c_vi = rl->add_subcommand("vi", "Value iteration: Bellman sweeps until the residual bound eps(1-g)/2g");
  addCommonOptions(c_vi, vi);
  c_vi->add_option("--epsilon", vi.epsilon, "The greedy policy is epsilon-optimal; values within epsilon/2 of v*")
      ->capture_default_str()->check(CLI::PositiveNumber);
  c_vi->add_option("--max-iterations", vi.max_iterations, "Sweep budget (exit 1 when spent)")
      ->check(CLI::PositiveNumber);
  c_vi->add_flag("--jacobi", vi.jacobi, "Jacobi sweeps instead of Gauss-Seidel");
  dispatcher.bind(c_vi, [] { return runSolveMdp(vi, "vi"); });

  static SolveMdpArgs pi;
  auto* c_pi = rl->add_subcommand("pi", "Policy iteration: exact evaluation (UMFPACK) and greedy improvement");
  addCommonOptions(c_pi, pi);
  c_pi->add_option("--max-iterations", pi.max_iterations, "Improvement-step budget (exit 1 when spent)")
      ->check(CLI::PositiveNumber);
  dispatcher.bind(c_pi, [] { return runSolveMdp(pi, "pi"); });
}

}  // namespace mforge::cli
