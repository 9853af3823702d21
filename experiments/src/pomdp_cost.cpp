#include "mforge/experiments/pomdp_cost.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "mforge/experiments/svg_plot.hpp"
#include "mforge/pomdp/evaluate.hpp"
#include "mforge/pomdp/io.hpp"
#include "mforge/pomdp/policy_graph.hpp"
#include "mforge/pomdp/solver.hpp"
#include "mforge/support/format.hpp"
#include "mforge/support/parallel.hpp"

namespace mforge::experiments {

using pomdp::Model;
using pomdp::PolicyGraph;

Expected<void> PomdpCostConfig::validate() const {
  auto usage = [](std::string m) { return Error{ErrorCode::kUsage, std::move(m), {}}; };
  if (costs.empty()) return usage("pomdp-cost: no costs given");
  for (double c : costs)
    if (!std::isfinite(c) || c < 0 || c > 1e9) return usage(fmt::format("pomdp-cost: cost {} is not in [0, 1e9]", c));
  if (!std::isfinite(reference_cost) || reference_cost < 0) return usage("pomdp-cost: the reference cost must be >= 0");
  if (max_backups <= 0) return usage("pomdp-cost: --max-backups must be positive (the run must be reproducible)");
  if (!(precision > 0)) return usage("pomdp-cost: --precision must be positive");
  if (max_nodes < 0) return usage("pomdp-cost: --max-nodes must be >= 0");
  return {};
}

Model withFailureCost(const Model& model, const std::vector<std::size_t>& failure_rules, double cost) {
  Model m = model;
  std::vector<pomdp::RewardRule> rules = model.full_reward.rules();
  for (std::size_t i : failure_rules) rules[i].value = -cost;
  m.full_reward = pomdp::RewardFunction(std::move(rules), m.numStates(), m.numActions());
  m.computeExpectedReward();
  return m;
}

namespace {

struct Plan {
  PolicyGraph graph;
  double value = 0;  // exact, from b0, under the model it was solved for
  double upper = 0;
};

Expected<Plan> solvePlan(const Model& model, const PomdpCostConfig& config) {
  pomdp::SolverOptions so;
  so.precision = config.precision;
  so.max_backups = config.max_backups;
  so.seed = config.seed;
  so.time_limit_s = 0;  // budgets only: wall-clock limits would make the plans machine-dependent
  so.progress_interval_s = 0;
  if (auto v = so.validate(); !v) return v.error();
  auto sol = pomdp::solve(model, so);
  if (!sol) return sol.error();
  pomdp::ImproveOptions io;
  io.max_nodes = config.max_nodes;
  io.time_limit_s = 0;
  Plan plan;
  plan.graph = pomdp::policyGraphFromSolution(model, *sol, io);
  plan.upper = sol->summary.upper_bound;
  auto exact = pomdp::evaluateExact(model, plan.graph);
  if (!exact) return exact.error();
  plan.value = exact->start_value;
  return plan;
}

// The actions the plan takes while it keeps observing `observation` ("listen ×3, enter").
std::string quietPath(const Model& model, const PolicyGraph& graph, const std::string& observation) {
  const auto possible = pomdp::possibleObservations(model);
  const auto it = std::find(model.observations.begin(), model.observations.end(), observation);
  const int wanted = it == model.observations.end() ? -1 : static_cast<int>(it - model.observations.begin());
  std::vector<std::pair<std::string, int>> runs;  // (action, repetitions)
  std::vector<char> seen(static_cast<std::size_t>(graph.size()), 0);
  int node = graph.start;
  std::string tail;
  for (int step = 0; step < 64; ++step) {
    if (seen[static_cast<std::size_t>(node)]) {
      tail = ", (repeats)";
      break;
    }
    seen[static_cast<std::size_t>(node)] = 1;
    const auto& n = graph.nodes[static_cast<std::size_t>(node)];
    const std::string& name = model.actions[static_cast<std::size_t>(n.action)];
    if (!runs.empty() && runs.back().first == name) ++runs.back().second;
    else runs.emplace_back(name, 1);
    const auto& can = possible[static_cast<std::size_t>(n.action)];
    int o = wanted >= 0 && can[static_cast<std::size_t>(wanted)] ? wanted : -1;
    for (int k = 0; o < 0 && k < static_cast<int>(can.size()); ++k)
      if (can[static_cast<std::size_t>(k)]) o = k;
    if (o < 0 || n.successor[static_cast<std::size_t>(o)] < 0) break;
    // Stop once the mission is over: the rest is what the controller does in the absorbing state.
    if (name == "enter" || name == "report-occupied") break;
    node = n.successor[static_cast<std::size_t>(o)];
  }
  std::string s;
  for (const auto& [name, count] : runs) {
    if (!s.empty()) s += ", ";
    s += count > 1 ? fmt::format("{} x{}", name, count) : name;
  }
  return s + tail;
}

}  // namespace

Expected<PomdpCostResult> runPomdpCost(const PomdpCostConfig& config) {
  if (auto v = config.validate(); !v) return v.error();
  const std::string& text = config.model_text.empty() ? roomClearingModelText() : config.model_text;
  auto model = pomdp::readCassandra(text, config.model_name);
  if (!model) return model.error();
  if (model->isMdp()) return badInput({config.model_name, 0, 0}, "pomdp-cost needs a POMDP (no observations: line)");

  PomdpCostResult result;
  std::vector<std::size_t> failure_rules;
  const auto& rules = model->full_reward.rules();
  for (std::size_t i = 0; i < rules.size(); ++i)
    if (rules[i].value == -config.failure_cost_in_model) failure_rules.push_back(i);
  if (failure_rules.empty())
    return badInput({config.model_name, 0, 0},
                    fmt::format("no reward rule has the failure value {} (the cost of failure to vary)",
                                -config.failure_cost_in_model));
  result.failure_rules = static_cast<int>(failure_rules.size());

  auto reference = solvePlan(withFailureCost(*model, failure_rules, config.reference_cost), config);
  if (!reference) return reference.error();
  result.baseline_nodes = reference->graph.size();
  result.baseline_quiet_path = quietPath(*model, reference->graph, config.path_observation);

  // Each cost is its own model and solve (on config.jobs threads); progress lines come in cost order.
  auto points = support::parallelMap<PomdpCostPoint>(
      config.costs.size(), config.jobs, [&](std::size_t i) -> Expected<PomdpCostPoint> {
        const double cost = config.costs[i];
        const Model m = withFailureCost(*model, failure_rules, cost);
        auto plan = solvePlan(m, config);
        if (!plan) return plan.error();
        auto baseline = pomdp::evaluateExact(m, reference->graph);
        if (!baseline) return baseline.error();
        PomdpCostPoint p;
        p.cost = cost;
        p.pomdp_payoff = plan->value;
        p.baseline_payoff = baseline->start_value;
        p.upper_bound = plan->upper;
        p.pomdp_nodes = plan->graph.size();
        p.quiet_path = quietPath(m, plan->graph, config.path_observation);
        return p;
      });
  if (!points) return points.error();
  result.points = std::move(*points);
  if (config.progress)
    for (const PomdpCostPoint& p : result.points)
      config.progress(fmt::format("pomdp-cost: cost {}: POMDP plan {:.3f} ({} nodes), baseline {:.3f}", p.cost,
                                  p.pomdp_payoff, p.pomdp_nodes, p.baseline_payoff));
  return result;
}

Table pomdpCostTable(const PomdpCostResult& result) {
  Table t;
  t.columns = {"cost_of_failure", "pomdp_payoff", "baseline_payoff", "difference", "upper_bound", "pomdp_nodes",
               "pomdp_plan_while_quiet"};
  for (const auto& p : result.points) {
    t.addRow({formatCell(p.cost, 0), formatCell(p.pomdp_payoff, 4), formatCell(p.baseline_payoff, 4),
              formatCell(p.pomdp_payoff - p.baseline_payoff, 4), formatCell(p.upper_bound, 4),
              std::to_string(p.pomdp_nodes), p.quiet_path});
  }
  return t;
}

std::string pomdpCostSvg(const PomdpCostResult& result) {
  LinePlot plot;
  plot.title = "Room clearing: expected payoff vs cost of failure";
  plot.x_label = "cost of failure";
  plot.y_label = "expected payoff of the plan (exact)";
  LineSeries pomdp{"POMDP plan (re-solved)", {}, {}, false, {}, {}, true};
  LineSeries base{"baseline (plan at cost 100)", {}, {}, true, {}, {}, true};
  for (const auto& p : result.points) {
    pomdp.x.push_back(p.cost), pomdp.y.push_back(p.pomdp_payoff);
    base.x.push_back(p.cost), base.y.push_back(p.baseline_payoff);
  }
  plot.series = {pomdp, base};
  return renderLinePlot(plot);
}

std::string pomdpCostMarkdown(const PomdpCostResult& result, const PomdpCostConfig& config, const std::string& command) {
  std::string s = "# Room clearing: expected payoff vs cost of failure\n\n";
  s += fmt::format("Regenerate: `{}` (writes pomdp-cost.csv, pomdp-cost.svg and this file).\n\n", command);
  s += fmt::format(
      "Model: `{}` with its {} failure reward rule(s) (value {}) set to −cost. Each cost is solved with a budget "
      "of {} backups (precision {}), turned into a policy graph and evaluated exactly; the baseline is the plan "
      "solved at cost {} ({} nodes; while quiet: {}), evaluated exactly under each cost's model.\n\n",
      config.model_name, result.failure_rules, formatDouble(-config.failure_cost_in_model), config.max_backups,
      formatDouble(config.precision), formatDouble(config.reference_cost), result.baseline_nodes,
      result.baseline_quiet_path);
  Table t = pomdpCostTable(result);
  s += toMarkdown(t, {true, true, true, true, true, true, false});
  bool ge = true, strict = true;
  for (const auto& p : result.points) {
    if (p.pomdp_payoff < p.baseline_payoff - 1e-6) ge = false;
    if (p.cost >= 1000 && !(p.pomdp_payoff > p.baseline_payoff + 1e-6)) strict = false;
  }
  s += fmt::format("\nPOMDP plan ≥ baseline at every cost: **{}**; strictly above for every cost ≥ 1000: **{}**.\n",
                   ge ? "yes" : "no", strict ? "yes" : "no");
  return s;
}

}  // namespace mforge::experiments
