// Experiment 4 of issue 5 (the MARS report's Figure 19): expected payoff of the room-clearing plan
// against the cost of failure. For every cost c the room-clearing POMDP (examples/room_clearing/) is
// rebuilt with the failure penalty set to −c, solved (point-based solver, backup budget), turned into
// a policy graph and evaluated exactly: the "POMDP plan" re-solved at c. The baseline is the plan
// solved at the reference cost (100, the example's) kept fixed and evaluated exactly under each
// cost's model: the same graph, other rewards.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mforge/experiments/report.hpp"
#include "mforge/pomdp/model.hpp"
#include "mforge/support/error.hpp"

namespace mforge::experiments {

// examples/room_clearing/room_clearing.POMDP, embedded at build time (the binary needs no source tree).
const std::string& roomClearingModelText();

struct PomdpCostConfig {
  std::vector<double> costs = {0, 100, 250, 500, 1000, 2000, 3000, 4000, 5000, 6000, 7000, 8000, 9000, 10000, 11000, 12000};
  double reference_cost = 100;   // the baseline plan is the one solved at this cost
  std::string model_text;        // Cassandra text; empty: roomClearingModelText()
  std::string model_name = "examples/room_clearing/room_clearing.POMDP";
  // Failure rules: the reward rules whose value is −failure_cost_in_model (the example file's
  // COST_OF_FAILURE); each cost c replaces their value by −c.
  double failure_cost_in_model = 100;
  std::int64_t max_backups = 20000;  // solver budget per cost: reproducible on any machine
  double precision = 1e-6;           // solver stops earlier once its bounds at b0 are this close
  int max_nodes = 0;                 // policy-graph node budget (0: none)
  std::uint64_t seed = 0;            // the solver's (reserved: it is deterministic today)
  // The plans are summarised by the actions they take while the observation is always this one
  // (or, after an action that cannot produce it, the action's first possible observation).
  std::string path_observation = "quiet";
  std::function<void(const std::string&)> progress;  // one line per cost (may be empty)
  // Threads for the costs' solves (support::resolveJobs: 0 = the machine's); the results do not depend on it.
  unsigned jobs = 1;

  Expected<void> validate() const;
};

struct PomdpCostPoint {
  double cost = 0;
  double pomdp_payoff = 0;     // exact value from b0 of the plan re-solved at `cost`
  double baseline_payoff = 0;  // exact value from b0 of the reference plan under `cost`'s model
  double upper_bound = 0;      // the solver's upper bound on the optimal value at b0
  int pomdp_nodes = 0;
  std::string quiet_path;      // the re-solved plan's actions while every observation is `path_observation`
};

struct PomdpCostResult {
  std::vector<PomdpCostPoint> points;
  int baseline_nodes = 0;
  std::string baseline_quiet_path;
  int failure_rules = 0;       // reward rules that carry the cost
};

// Parses the model, finds the failure rules (kBadInput when there are none) and runs every cost.
Expected<PomdpCostResult> runPomdpCost(const PomdpCostConfig& config);

// The model with every failure rule's value set to −cost and the expected reward recomputed.
pomdp::Model withFailureCost(const pomdp::Model& model, const std::vector<std::size_t>& failure_rules, double cost);

// The artifacts: one row per cost.
Table pomdpCostTable(const PomdpCostResult& result);
std::string pomdpCostSvg(const PomdpCostResult& result);
std::string pomdpCostMarkdown(const PomdpCostResult& result, const PomdpCostConfig& config, const std::string& command);

}  // namespace mforge::experiments
