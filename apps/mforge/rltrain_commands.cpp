// mforge rltrain vi | pi: value iteration and policy iteration on an explicit MDP; mforge rltrain q:
// Q-learning of QLEARN tables from run logs or simulated episodes (docs/rltrain.md).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/rltrain/qtable_file.hpp"
#include "mforge/cdlgen/frontend.hpp"
#include "mforge/rltrain/estimate.hpp"
#include "mforge/rltrain/mdp.hpp"
#include "mforge/pomdp/io.hpp"
#include "mforge/rltrain/policy_io.hpp"
#include "mforge/rltrain/qlearn.hpp"
#include "mforge/rltrain/solve.hpp"
#include "mforge/sim/world.hpp"
#include "mforge/support/format.hpp"

namespace mforge::cli {

void registerRltrainCommands(CLI::App& app, Dispatcher& dispatcher);

namespace {

using namespace mforge::rltrain;

// States listed in the text report; -o and --json always hold them all.
constexpr int kPrintedStates = 50;

struct SolveMdpArgs {
  std::string model;
  std::vector<std::string> logs;   // --from-logs: estimate the MDP from these run logs instead
  std::string robot;               // --robot / --learner: whose QLEARN learner (from logs)
  int learner = 0;
  double gamma = -1.0;             // --gamma (from logs; < 0: the logs')
  double unvisited_reward = 0.0;   // --unvisited-reward (from logs)
  std::string model_out;           // --model-out: the estimated MDP as a Cassandra file
  std::string qtable_out;          // --qtable-out: the solution's Q-values as the learner's Q-table
  std::string output;
  bool json = false;
  bool underlying_mdp = false;
  long max_iterations = 0;   // 0: the algorithm's default
  double epsilon = ValueIterationOptions{}.epsilon;
  bool jacobi = false;
};

// What the MDP was made from, for the report and the policy file's "model".
std::string modelLabel(const SolveMdpArgs& args) {
  if (args.logs.empty()) return args.model;
  return args.logs.size() == 1 ? args.logs.front() : fmt::format("{} run logs", args.logs.size());
}

// --from-logs: the estimated MDP (estimate.hpp), its summary for the report and the JSON, and
// --model-out.
Expected<MdpEstimate> estimateFromLogs(const SolveMdpArgs& args, nlohmann::ordered_json& summary) {
  MdpEstimateOptions o;
  o.robot = args.robot;
  o.learner = args.learner;
  o.gamma = args.gamma;
  o.unvisited_reward = args.unvisited_reward;
  auto est = estimateMdpFromLogs(args.logs, o);
  if (!est) return est.error();
  const std::int64_t pairs = static_cast<std::int64_t>(est->mdp.numStates()) * est->mdp.numActions();
  summary["logs"] = args.logs;
  summary["robot"] = est->robot;
  summary["learner"] = est->learner;
  summary["records"] = est->records;
  summary["transitions"] = est->transitions;
  summary["state_actions"] = pairs;
  summary["visited_state_actions"] = est->visited_pairs;
  summary["visited_states"] = est->visited_states;
  summary["unvisited_reward"] = args.unvisited_reward;
  summary["start_decisions"] = est->starts;
  if (!args.model_out.empty()) {
    std::string text = fmt::format(
        "# An MDP estimated by mforge rltrain --from-logs: robot '{}', QLEARN learner {}, {} transitions of {} "
        "log(s).\n# T = transition counts / n(s,a), R = mean reward; {} of {} state-action pairs never seen "
        "(self-loops, reward {}).\n",
        est->robot, est->learner, est->transitions, est->logs, pairs - est->visited_pairs, pairs,
        formatDouble(args.unvisited_reward));
    const pomdp::Model model = mdpAsModel(est->mdp);
    // The states' names, also when the format cannot carry them (then the file numbers the states).
    for (int st = 0; st < est->mdp.numStates(); ++st)
      text += fmt::format("# state {}: {}\n", st, est->mdp.states[static_cast<std::size_t>(st)]);
    text += pomdp::writeCassandra(model);
    if (auto w = writeArtifact(args.model_out, text, args.logs); !w) return w.error();
    summary["model_out"] = args.model_out;
  }
  return est;
}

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

void printReport(const SolveMdpArgs& args, const Mdp& mdp, const MdpSolution& sol, const char* algorithm,
                 const nlohmann::ordered_json& estimate) {
  if (!estimate.empty()) {
    std::printf("estimated from %zu run log(s): robot '%s', QLEARN learner %d, %lld transitions\n",
                args.logs.size(), estimate["robot"].get<std::string>().c_str(), estimate["learner"].get<int>(),
                estimate["transitions"].get<long long>());
    std::printf("  visited      %lld of %lld state-action pairs, %lld of %d states (unvisited pairs: self-loops, "
                "reward %s)\n",
                estimate["visited_state_actions"].get<long long>(), estimate["state_actions"].get<long long>(),
                estimate["visited_states"].get<long long>(), mdp.numStates(), formatDouble(args.unvisited_reward).c_str());
    if (estimate.contains("model_out"))
      std::printf("  wrote        %s (the estimated MDP, Cassandra format)\n",
                  estimate["model_out"].get<std::string>().c_str());
    if (estimate.contains("qtable_out"))
      std::printf("  wrote        %s (Q-table of the solution below: mforge run --qtable)\n",
                  estimate["qtable_out"].get<std::string>().c_str());
  }
  std::printf("%s on %s: %d states, %d actions, discount %s\n", sol.method.c_str(), modelLabel(args).c_str(),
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
  if (args.model.empty() == args.logs.empty())
    return fail(Error{ErrorCode::kUsage, "give either an MDP file or --from-logs LOG..., not both or neither", {}});
  if (args.logs.empty() && (!args.robot.empty() || args.learner != 0 || args.gamma >= 0.0 ||
                            args.unvisited_reward != 0.0 || !args.model_out.empty() || !args.qtable_out.empty()))
    return fail(Error{ErrorCode::kUsage,
                      "--robot, --learner, --gamma, --unvisited-reward, --model-out and --qtable-out apply to "
                      "--from-logs only",
                      {}});
  if (!args.logs.empty() && args.underlying_mdp)
    return fail(Error{ErrorCode::kUsage, "--underlying-mdp applies to a model file, not to --from-logs", {}});
  nlohmann::ordered_json estimate = nlohmann::ordered_json::object();
  // The MDP solved: the file's, or the estimate's (not copied out of it).
  Expected<MdpEstimate> est = MdpEstimate{};
  Expected<Mdp> file = Mdp{};
  if (args.logs.empty()) {
    file = loadMdp(args);
    if (!file) return fail(file.error());
  } else {
    est = estimateFromLogs(args, estimate);
    if (!est) return fail(est.error());
  }
  const Mdp* mdp = args.logs.empty() ? &*file : &est->mdp;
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
  if (!args.qtable_out.empty()) {
    const std::string text = qTableFileJson({qTableOfSolution(*est, *sol)}, est->mission);
    if (auto w = writeArtifact(args.qtable_out, text, args.logs); !w) return fail(w.error());
    estimate["qtable_out"] = args.qtable_out;
  }
  if (!args.output.empty()) {
    nlohmann::ordered_json doc = policyJson(*mdp, *sol, algorithm, modelLabel(args));
    if (!estimate.empty()) doc["estimate"] = estimate;
    const std::vector<std::string> inputs = args.logs.empty() ? std::vector<std::string>{args.model} : args.logs;
    if (auto w = writeArtifact(args.output, doc.dump(2) + "\n", inputs); !w) return fail(w.error());
  }
  if (args.json) {
    nlohmann::ordered_json j = policyJson(*mdp, *sol, algorithm, modelLabel(args));
    if (!estimate.empty()) j["estimate"] = estimate;
    if (!args.output.empty()) j["output"] = args.output;
    printJson(j);
  } else {
    printReport(args, *mdp, *sol, algorithm, estimate);
  }
  if (!sol->converged) {
    std::fprintf(stderr, "%s did not converge in %ld iterations (residual %s)\n", algorithm, sol->iterations,
                 formatSig(sol->residual, 3).c_str());
    return kExitNegative;
  }
  return kExitOk;
}

void addCommonOptions(CLI::App* cmd, SolveMdpArgs& args) {
  cmd->add_option("MODEL", args.model, "MDP file: Cassandra .POMDP format without 'observations:'");
  cmd->add_option("--from-logs", args.logs,
                  "Instead of MODEL: estimate the MDP of a QLEARN learner from run logs (transition counts, mean "
                  "rewards; docs/rltrain.md)")
      ->expected(1, -1);
  cmd->add_option("--robot", args.robot, "From logs: the learner's robot (default: the only one with a learner)");
  cmd->add_option("--learner", args.learner, "From logs: the robot's QLEARN coordinator, in compile order")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--gamma", args.gamma, "From logs: discount in [0, 1) (default: the logs' q_gamma)");
  cmd->add_option("--unvisited-reward", args.unvisited_reward,
                  "From logs: reward of the self-loop standing in for a state-action pair the logs never show")
      ->capture_default_str();
  cmd->add_option("--model-out", args.model_out, "From logs: write the estimated MDP (Cassandra format)");
  cmd->add_option("--qtable-out", args.qtable_out,
                  "From logs: write the solution's Q-values as the learner's Q-table (mforge run --qtable loads it)");
  cmd->add_option("-o,--output", args.output, "Write the policy and values as JSON (docs/formats/mdp-policy.md)");
  cmd->add_flag("--json", args.json, "Print the policy document as one JSON object");
  cmd->add_flag("--underlying-mdp", args.underlying_mdp,
                "Accept a POMDP and solve its fully observable MDP (observations ignored)");
}

// ---- rltrain q: Q-learning of QLEARN tables (docs/rltrain.md "rltrain q") ----------------------

struct QArgs {
  std::vector<std::string> logs;
  std::string output;
  std::string init;                // --init Q0.json: starting tables
  int sweeps = rltrain::QOfflineOptions{}.sweeps;
  double alpha = rltrain::QOfflineOptions{}.alpha;
  double gamma = -1.0;             // offline: the logs'; online: 0.8 (mforge run --q-gamma)
  std::uint64_t seed = 1;
  long max_transitions = static_cast<long>(rltrain::QOfflineOptions{}.max_transitions);
  bool json = false;
  bool online = false;
  std::string mission, world;
  std::vector<std::string> libs;
  int episodes = 10;
  std::int64_t max_steps = 5000;
};

Expected<std::vector<sim::QTable>> loadInit(const QArgs& a) {
  if (a.init.empty()) return std::vector<sim::QTable>{};
  if (!std::filesystem::exists(a.init)) return badInput({a.init, 0, 0}, "no such Q-table file (--init)");
  return rltrain::readQTableFile(a.init);
}

nlohmann::ordered_json tablesJson(const std::vector<sim::QTable>& tables) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const sim::QTable& t : tables) {
    nlohmann::ordered_json e;
    e["robot"] = t.robot;
    e["learner"] = t.learner;
    e["states"] = t.states;
    e["actions"] = t.actions;
    e["greedy"] = rltrain::greedyActions(t);
    list.push_back(e);
  }
  return list;
}

void printTables(const std::vector<sim::QTable>& tables) {
  for (const sim::QTable& t : tables) {
    std::printf("  table        %s learner %d: %d states x %d actions, greedy action per state:\n", t.robot.c_str(),
                t.learner, t.states, t.actions);
    std::vector<int> g = rltrain::greedyActions(t);
    const int shown = std::min(t.states, kPrintedStates);
    for (int s = 0; s < shown; ++s) {
      const int a = g[static_cast<std::size_t>(s)], n = t.actions;
      std::printf("    s%d (running %s, bits %d) -> %d %s\n", s, t.assemblages[static_cast<std::size_t>(s % n)].c_str(),
                  s / n, a, t.assemblages[static_cast<std::size_t>(a)].c_str());
    }
    if (shown < t.states) std::printf("    ... %d more states\n", t.states - shown);
  }
}

int runQOffline(const QArgs& a) {
  if (a.logs.empty()) return fail(Error{ErrorCode::kUsage, "rltrain q needs run logs (or --online)", {}});
  rltrain::QOfflineOptions o;
  o.sweeps = a.sweeps;
  o.alpha = a.alpha;
  o.gamma = a.gamma;
  o.seed = a.seed;
  if (a.max_transitions < 1) return fail(Error{ErrorCode::kUsage, "--max-transitions must be positive", {}});
  o.max_transitions = static_cast<std::size_t>(a.max_transitions);
  auto init = loadInit(a);
  if (!init) return fail(init.error());
  o.init = std::move(*init);
  auto r = rltrain::trainQOffline(a.logs, o);
  if (!r) {
    Error e = r.error();
    if (!a.init.empty() && e.message.rfind("initial Q-table", 0) == 0) e.where = SourceLocation{a.init, 0, 0};
    return fail(e);
  }
  if (auto w = writeArtifact(a.output, rltrain::qTableFileJson(r->tables, r->mission), a.logs); !w)
    return fail(w.error());
  const double last = r->sweep_delta.back();
  if (a.json) {
    nlohmann::ordered_json j;
    j["mode"] = "offline";
    j["logs"] = r->logs;
    j["records"] = r->records;
    j["decisions"] = r->decisions;
    j["transitions"] = r->transitions;
    j["sweeps"] = r->sweeps;
    j["alpha"] = a.alpha;
    j["max_delta_last_sweep"] = last;
    j["sweep_delta"] = r->sweep_delta;
    j["tables"] = tablesJson(r->tables);
    j["output"] = a.output;
    printJson(j);
  } else {
    std::printf("rltrain q: %lld log(s), %lld step records, %lld decisions, %lld transitions\n",
                static_cast<long long>(r->logs), static_cast<long long>(r->records),
                static_cast<long long>(r->decisions), static_cast<long long>(r->transitions));
    std::printf("  sweeps       %d (alpha %s, gamma %s)\n", r->sweeps, formatDouble(a.alpha).c_str(),
                formatDouble(r->tables.front().gamma).c_str());
    std::printf("  max |dQ|     %s (last sweep; first %s)\n", formatSig(last, 3).c_str(),
                formatSig(r->sweep_delta.front(), 3).c_str());
    printTables(r->tables);
    std::printf("  wrote        %s\n", a.output.c_str());
  }
  return kExitOk;
}

int runQOnline(const QArgs& a) {
  if (!a.logs.empty()) return fail(Error{ErrorCode::kUsage, "--online trains in the simulator: give no run logs", {}});
  if (a.mission.empty() || a.world.empty())
    return fail(Error{ErrorCode::kUsage, "--online needs --mission M.cdl and --world W.ovl", {}});
  rltrain::QOnlineOptions o;
  o.episodes = a.episodes;
  o.run.seed = a.seed;
  o.run.max_steps = a.max_steps;
  o.run.mission_path = a.mission;
  o.run.q_gamma = a.gamma < 0.0 ? sim::RunOptions{}.q_gamma : a.gamma;
  if (auto v = o.run.validate(); !v) return fail(v.error());
  auto init = loadInit(a);
  if (!init) return fail(init.error());
  o.init = std::move(*init);

  auto loaded = loadMission(a.mission, a.libs);
  if (!loaded) return fail(loaded.error());
  auto cases = loadCaseLibraryFor("", a.mission, loaded->mission, o.run.cbr.features.num_regions);
  if (!cases) return fail(cases.error());
  if (*cases) {
    o.run.cbr_cases = std::move((*cases)->cases);
    o.run.cbr_case_names = std::move((*cases)->names);
  }
  auto world = loadWorld(a.world);
  if (!world) return fail(world.error());

  auto r = rltrain::trainQOnline(loaded->mission, *world, o);
  if (!r) {
    Error e = r.error();
    if (e.where.file.empty() && e.code == ErrorCode::kBadInput) e.where = SourceLocation{a.mission, 0, 0};
    return fail(e);
  }
  if (auto w = writeArtifact(a.output, rltrain::qTableFileJson(r->tables, a.mission), {a.mission, a.world}); !w)
    return fail(w.error());
  if (a.json) {
    nlohmann::ordered_json j;
    j["mode"] = "online";
    j["episodes"] = static_cast<int>(r->episodes.size());
    int completed = 0;
    nlohmann::ordered_json curve = nlohmann::ordered_json::array();
    for (const rltrain::QEpisode& e : r->episodes) {
      completed += e.completed ? 1 : 0;
      nlohmann::ordered_json row;
      row["episode"] = e.episode;
      row["seed"] = e.seed;
      row["completed"] = e.completed;
      row["steps"] = e.steps;
      row["decisions"] = e.decisions;
      row["reward"] = e.reward;
      curve.push_back(row);
    }
    j["completed"] = completed;
    j["curve"] = curve;
    j["tables"] = tablesJson(r->tables);
    j["output"] = a.output;
    printJson(j);
  } else {
    std::printf("rltrain q --online: %d episode(s) of %s in %s, seeds %llu..%llu\n", a.episodes, a.mission.c_str(),
                a.world.c_str(), static_cast<unsigned long long>(a.seed),
                static_cast<unsigned long long>(a.seed + static_cast<std::uint64_t>(a.episodes) - 1));
    std::printf("  episode  completed    steps  decisions      reward\n");
    for (const rltrain::QEpisode& e : r->episodes)
      std::printf("  %7d  %9s  %7lld  %9lld  %10s\n", e.episode, e.completed ? "yes" : "no",
                  static_cast<long long>(e.steps), static_cast<long long>(e.decisions), formatSig(e.reward, 6).c_str());
    printTables(r->tables);
    std::printf("  wrote        %s\n", a.output.c_str());
  }
  return kExitOk;
}

}  // namespace

void registerRltrainCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto* rl = app.add_subcommand("rltrain", "MDPs (value and policy iteration) and Q-learning of QLEARN tables");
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

  static QArgs q;
  auto* c_q = rl->add_subcommand("q", "Q-learning of QLEARN tables from run logs (or --online in the simulator)");
  c_q->add_option("LOG", q.logs, "Run logs with QLEARN decisions (mforge run --log; docs/formats/runlog.md)");
  c_q->add_option("-o,--output", q.output, "Q-table file to write (docs/formats/qtable.md)")->required();
  c_q->add_option("--sweeps", q.sweeps, "Offline: passes of Watkins updates over the replay buffer")
      ->capture_default_str()->check(CLI::Range(1, 1000000));
  c_q->add_option("--alpha", q.alpha, "Offline: learning rate of the sweeps")->capture_default_str();
  c_q->add_option("--gamma", q.gamma, "Discount (default: the logs' / 0.8 online, as mforge run --q-gamma)");
  c_q->add_option("--seed", q.seed,
                  "Offline: seed of the U[1,2) start tables; online: seed of episode 0 (episode i: S+i)")
      ->capture_default_str();
  c_q->add_option("--init", q.init, "Start from this Q-table file (tables matched by robot and learner)");
  c_q->add_option("--max-transitions", q.max_transitions, "Offline: replay buffer limit (24 bytes per transition)")
      ->capture_default_str();
  c_q->add_flag("--json", q.json, "Print the summary as one JSON object");
  c_q->add_flag("--online", q.online, "Train by running episodes in the simulator instead of reading logs");
  c_q->add_option("--mission", q.mission, "Online: the CDL mission");
  c_q->add_option("--world", q.world, "Online: the world (.ovl)");
  c_q->add_option("--lib", q.libs, "Online: CDL library directory (default $MFORGE_CDL_LIB, else ours)");
  c_q->add_option("--episodes", q.episodes, "Online: episodes to run")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  c_q->add_option("--max-steps", q.max_steps, "Online: cycles per episode")->capture_default_str();
  dispatcher.bind(c_q, [] { return q.online ? runQOnline(q) : runQOffline(q); });
}

}  // namespace mforge::cli
