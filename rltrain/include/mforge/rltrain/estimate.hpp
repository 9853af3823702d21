// An explicit MDP estimated from run logs (`rltrain vi|pi --from-logs`, docs/rltrain.md "MDPs from
// logs"): certainty equivalence over the QLEARN decisions the logs record.
//
// The states and actions are one QLEARN learner's: s = running assemblage + N_b · trigger bitmask,
// a = the assemblage chosen. Every transition (s, a, r, s') of the learner (qlearn.hpp's replay: two
// consecutive decisions of one learner in one log) counts once:
//
//   T(s, a, s') = n(s, a, s') / n(s, a)      R(s, a) = the mean reward of the n(s, a) transitions
//
// A pair (s, a) the logs never show has no estimate; it becomes a self-loop with reward
// `unvisited_reward` (default 0: "stays, earns nothing"), and the result says how many pairs that
// is. The start distribution is the empirical distribution of the learner's first decision in each
// log (uniform over the states when no log has one). The discount is the logs' q_gamma unless given.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mforge/pomdp/model.hpp"
#include "mforge/rltrain/mdp.hpp"
#include "mforge/rltrain/qlearn.hpp"
#include "mforge/rltrain/solve.hpp"
#include "mforge/support/error.hpp"

namespace mforge::rltrain {

struct MdpEstimateOptions {
  std::string robot;             // the learner's robot; empty: the logs must hold exactly one robot with a learner
  int learner = 0;               // the robot's QLEARN coordinators in compile order
  double gamma = -1.0;           // discount; < 0: the logs' (the learner's q_gamma)
  double unvisited_reward = 0.0; // reward of the self-loop that stands in for an unvisited (s, a)
  // Largest states × actions accepted, checked before anything is allocated (the runtime's Q-table limit).
  std::int64_t max_state_actions = std::int64_t{1} << 20;
};

struct MdpEstimate {
  Mdp mdp;
  std::string robot;
  int learner = 0;
  std::int64_t logs = 0, records = 0, decisions = 0;
  std::int64_t transitions = 0;         // of this learner
  std::int64_t visited_pairs = 0;       // (s, a) with at least one transition
  std::int64_t visited_states = 0;      // s with at least one outgoing transition
  std::int64_t starts = 0;              // first decisions behind the start distribution
  std::vector<std::int64_t> pair_count; // n(s, a) at s * actions + a
  sim::QTable table;                    // the learner as the logs describe it (q empty)
  std::string mission;                  // the first log's mission
};

// Estimates the learner's MDP from the transitions of `replay` (readQReplay). Errors: kBadInput
// when the learner is missing, ambiguous or too large, or has no transition; kUsage for bad options.
// `where` names the logs in errors.
Expected<MdpEstimate> estimateMdp(const QReplay& replay, const MdpEstimateOptions& options,
                                  const SourceLocation& where);

// readQReplay(logs) then estimateMdp.
Expected<MdpEstimate> estimateMdpFromLogs(const std::vector<std::string>& logs, const MdpEstimateOptions& options);

// The learner's Q-table from a solution of its estimated MDP, Q(s, a) = R(s, a) + γ Σ T(s, a, s') v(s')
// (qValue): a table `mforge run --qtable` loads, whose greedy choice is the solution's policy up to
// ties. Rates, triggers and run count as the logs left them; the discount is the MDP's.
sim::QTable qTableOfSolution(const MdpEstimate& estimate, const MdpSolution& solution);

// The name of QLEARN state s: the running assemblage, then "-" and each trigger whose bit is set
// ("Intercept", "Intercept-Near_0-Near_2": a name the learner lists twice gets its index). Valid
// Cassandra names when the assemblages' and triggers' are, so a written model keeps them.
std::string qStateName(const sim::QTable& table, int s);

// The MDP as a pomdp::Model without observations (reward rules R: a : s : * : *), for
// pomdp::writeCassandra: a file `rltrain vi FILE` reads back to the same MDP.
pomdp::Model mdpAsModel(const Mdp& mdp);

}  // namespace mforge::rltrain
