// An MDP estimated from run logs' QLEARN transitions (estimate.hpp, docs/rltrain.md "MDPs from logs").
#include "mforge/rltrain/estimate.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include <Eigen/SparseCore>
#include <fmt/format.h>

namespace mforge::rltrain {

namespace {

// The table the options name, or why there is none.
Expected<std::uint32_t> pickTable(const QReplay& replay, const MdpEstimateOptions& o, const SourceLocation& where) {
  if (o.robot.empty()) {
    // Exactly one robot with a learner; then the learner by index.
    std::vector<std::string> robots;
    for (const sim::QTable& t : replay.tables)
      if (std::find(robots.begin(), robots.end(), t.robot) == robots.end()) robots.push_back(t.robot);
    if (robots.size() > 1) {
      std::string list;
      for (const auto& r : robots) list += (list.empty() ? "'" : ", '") + r + "'";
      return badInput(where, fmt::format("the logs hold QLEARN learners of {} robots ({}): choose one with --robot",
                                         robots.size(), list));
    }
  }
  for (std::size_t i = 0; i < replay.tables.size(); ++i) {
    const sim::QTable& t = replay.tables[i];
    if ((o.robot.empty() || t.robot == o.robot) && t.learner == o.learner) return static_cast<std::uint32_t>(i);
  }
  std::string have;
  for (const sim::QTable& t : replay.tables) have += fmt::format("{}'{}' learner {}", have.empty() ? "" : ", ", t.robot, t.learner);
  return badInput(where, fmt::format("no QLEARN learner {}{} in the logs (they hold: {})", o.learner,
                                     o.robot.empty() ? std::string() : " of robot '" + o.robot + "'",
                                     have.empty() ? "none" : have));
}

}  // namespace

namespace {

// names[k], with "_k" appended when the name occurs more than once (the log names a QLEARN member by
// its agent, so two Near triggers both read "Near": Near_0, Near_1); `fallback` + k past the list's end.
std::string memberName(const std::vector<std::string>& names, int k, const char* fallback) {
  if (k < 0 || k >= static_cast<int>(names.size())) return fmt::format("{}{}", fallback, k);
  const std::string& n = names[static_cast<std::size_t>(k)];
  return std::count(names.begin(), names.end(), n) > 1 ? fmt::format("{}_{}", n, k) : n;
}

}  // namespace

std::string qStateName(const sim::QTable& table, int s) {
  const int nb = table.assemblages.empty() ? std::max(1, table.actions) : static_cast<int>(table.assemblages.size());
  const int running = s % nb;
  const long long bits = s / nb;
  std::string name = memberName(table.assemblages, running, "a");
  for (int b = 0; b < 62 && (bits >> b) != 0; ++b) {
    if (((bits >> b) & 1) == 0) continue;
    name += '-';
    name += memberName(table.triggers, b, "t");
  }
  return name;
}

Expected<MdpEstimate> estimateMdp(const QReplay& replay, const MdpEstimateOptions& o, const SourceLocation& where) {
  if (!(std::isfinite(o.unvisited_reward)))
    return Error{ErrorCode::kUsage, fmt::format("--unvisited-reward must be finite, got {}", o.unvisited_reward), {}};
  if (!(o.gamma < 1.0) || std::isnan(o.gamma))
    return Error{ErrorCode::kUsage, fmt::format("--gamma must be in [0, 1) for an MDP, got {}", o.gamma), {}};
  auto picked = pickTable(replay, o, where);
  if (!picked) return picked.error();
  const std::uint32_t id = *picked;
  const sim::QTable& table = replay.tables[id];
  const std::int64_t S = table.states, A = table.actions;
  if (S < 1 || A < 1) return badInput(where, fmt::format("learner with {} states and {} actions", S, A));
  if (S > o.max_state_actions / A) {
    return badInput(where, fmt::format("robot '{}' learner {}: {} states x {} actions is more than the {} "
                                       "state-action pairs an estimated MDP may hold",
                                       table.robot, table.learner, S, A, o.max_state_actions));
  }

  MdpEstimate out;
  out.table = table;
  out.table.q.clear();
  out.mission = replay.mission;
  out.robot = table.robot;
  out.learner = table.learner;
  out.logs = replay.logs;
  out.records = replay.records;
  out.decisions = replay.decisions;
  out.pair_count.assign(static_cast<std::size_t>(S * A), 0);

  // Counts per (a, s, s') in an ordered map (deterministic, sparse), reward sums per (s, a) in the
  // replay's order (so the means do not depend on anything but the logs).
  std::map<std::pair<std::int64_t, std::int64_t>, std::int64_t> counts;  // key (a * S + s, s')
  std::vector<double> reward_sum(static_cast<std::size_t>(S * A), 0.0);
  for (const QTransition& t : replay.transitions) {
    if (t.table != id) continue;
    if (t.s >= S || t.s2 >= S || t.a >= A) {
      return badInput(where, fmt::format("a transition ({}, {}) -> {} outside the learner's {} states x {} actions",
                                         t.s, t.a, t.s2, S, A));
    }
    const auto cell = static_cast<std::size_t>(static_cast<std::int64_t>(t.s) * A + t.a);
    ++out.pair_count[cell];
    reward_sum[cell] += t.r;
    ++counts[{static_cast<std::int64_t>(t.a) * S + t.s, t.s2}];
    ++out.transitions;
  }
  if (out.transitions == 0) {
    return badInput(where, fmt::format("robot '{}' learner {}: no transitions in {} log(s) ({} decisions): a "
                                       "transition needs two decisions of the learner in one log",
                                       table.robot, table.learner, replay.logs, replay.decisions));
  }

  Mdp& mdp = out.mdp;
  for (std::int64_t s = 0; s < S; ++s) mdp.states.push_back(qStateName(table, static_cast<int>(s)));
  for (std::int64_t a = 0; a < A; ++a) {
    mdp.actions.push_back(memberName(table.assemblages, static_cast<int>(a), "a"));
  }
  mdp.discount = o.gamma >= 0.0 ? o.gamma : (id < replay.log_gamma.size() ? replay.log_gamma[id] : table.gamma);
  if (!(mdp.discount >= 0.0 && mdp.discount < 1.0)) {
    return badInput(where, fmt::format("the logs' discount q_gamma is {}; value and policy iteration need one in "
                                       "[0, 1) (--gamma sets it)",
                                       mdp.discount));
  }
  mdp.reward = Eigen::MatrixXd::Constant(S, A, o.unvisited_reward);
  std::vector<std::vector<Eigen::Triplet<double, int>>> entries(static_cast<std::size_t>(A));
  for (const auto& [key, n] : counts) {
    const std::int64_t a = key.first / S, s = key.first % S;
    const auto cell = static_cast<std::size_t>(s * A + a);
    entries[static_cast<std::size_t>(a)].emplace_back(static_cast<int>(s), static_cast<int>(key.second),
                                                      static_cast<double>(n) / static_cast<double>(out.pair_count[cell]));
  }
  std::vector<bool> state_visited(static_cast<std::size_t>(S), false);
  for (std::int64_t s = 0; s < S; ++s) {
    for (std::int64_t a = 0; a < A; ++a) {
      const auto cell = static_cast<std::size_t>(s * A + a);
      const std::int64_t n = out.pair_count[cell];
      if (n == 0) {
        entries[static_cast<std::size_t>(a)].emplace_back(static_cast<int>(s), static_cast<int>(s), 1.0);
        continue;
      }
      mdp.reward(s, a) = reward_sum[cell] / static_cast<double>(n);
      ++out.visited_pairs;
      state_visited[static_cast<std::size_t>(s)] = true;
    }
  }
  out.visited_states = std::count(state_visited.begin(), state_visited.end(), true);
  for (std::int64_t a = 0; a < A; ++a) {
    SparseMatrix T(static_cast<int>(S), static_cast<int>(S));
    auto& e = entries[static_cast<std::size_t>(a)];
    T.setFromTriplets(e.begin(), e.end());
    T.makeCompressed();
    mdp.transition.push_back(std::move(T));
  }
  mdp.start = Vector::Zero(S);
  for (const auto& [table_id, s] : replay.starts) {
    if (table_id != id || s >= S) continue;
    mdp.start[s] += 1.0;
    ++out.starts;
  }
  if (out.starts > 0) mdp.start /= static_cast<double>(out.starts);
  else mdp.start.setConstant(1.0 / static_cast<double>(S));
  if (auto v = mdp.validate(); !v) return Error{ErrorCode::kInternal, "estimated MDP: " + v.error().message, where};
  return out;
}

Expected<MdpEstimate> estimateMdpFromLogs(const std::vector<std::string>& logs, const MdpEstimateOptions& options) {
  QOfflineOptions read;
  auto replay = readQReplay(logs, read);
  if (!replay) return replay.error();
  return estimateMdp(*replay, options, SourceLocation{logs.front(), 1, 1});
}

sim::QTable qTableOfSolution(const MdpEstimate& estimate, const MdpSolution& solution) {
  sim::QTable t = estimate.table;
  const Mdp& mdp = estimate.mdp;
  t.gamma = mdp.discount;
  t.q.assign(static_cast<std::size_t>(mdp.numStates()) * static_cast<std::size_t>(mdp.numActions()), 0.0);
  for (int s = 0; s < mdp.numStates(); ++s)
    for (int a = 0; a < mdp.numActions(); ++a)
      t.q[static_cast<std::size_t>(s) * static_cast<std::size_t>(mdp.numActions()) + static_cast<std::size_t>(a)] =
          qValue(mdp, solution.values, s, a);
  return t;
}

pomdp::Model mdpAsModel(const Mdp& mdp) {
  pomdp::Model m;
  m.states = mdp.states;
  m.actions = mdp.actions;
  m.discount = mdp.discount;
  m.transition = mdp.transition;
  m.initial_belief = mdp.start;
  std::vector<pomdp::RewardRule> rules;
  for (int s = 0; s < mdp.numStates(); ++s) {
    for (int a = 0; a < mdp.numActions(); ++a) {
      if (mdp.reward(s, a) == 0.0) continue;
      pomdp::RewardRule r;
      r.action = a;
      r.state = s;
      r.value = mdp.reward(s, a);
      rules.push_back(r);
    }
  }
  m.full_reward = pomdp::RewardFunction(std::move(rules), mdp.numStates(), mdp.numActions());
  m.reward = mdp.reward;
  return m;
}

}  // namespace mforge::rltrain
