// Policy graphs: closed finite-state controllers, the artifact MissionLab missions are made from.
//
// A node runs one action; after the action's observation arrives the controller moves to that
// observation's successor. The graph is *closed*: every node has a successor for every observation
// its action can produce (observations the action can never produce from any state keep -1).
//
// Pipeline (policyGraphFromSolution): the solver's alpha-vector records form a controller whose exact
// value is at least the lower bound; minimise() drops unreachable nodes and merges bisimilar ones;
// improve() runs point-based controller policy iteration (Hansen 1998, with backups at beliefs the
// controller visits, as PBPI, Ji et al. 2007) that never lowers the value from b0, under a node budget.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mforge/pomdp/belief.hpp"
#include "mforge/pomdp/model.hpp"
#include "mforge/pomdp/solver.hpp"
#include "mforge/support/error.hpp"

namespace mforge::pomdp {

struct PolicyNode {
  int action = 0;
  std::vector<int> successor;  // per observation; -1 when the action cannot produce it
  friend bool operator==(const PolicyNode&, const PolicyNode&) = default;
};

struct PolicyGraph {
  std::vector<PolicyNode> nodes;
  int start = 0;
  // Per node, where a file declared it (empty for a graph built in code): checkClosed points there.
  // Not part of the graph's value (operator== ignores it).
  std::vector<SourceLocation> node_where;

  int size() const { return static_cast<int>(nodes.size()); }
  friend bool operator==(const PolicyGraph& a, const PolicyGraph& b) { return a.nodes == b.nodes && a.start == b.start; }
};

// Observations action a can produce from some state (a column of O(a) with a non-zero).
std::vector<std::vector<char>> possibleObservations(const Model& model);

// Checks that the graph is closed and well formed for `model`: actions in range, a valid successor
// for every possible observation, start in range. The error says which node and observation, at the
// node's `node_where` when the graph has it.
Expected<void> checkClosed(const Model& model, const PolicyGraph& graph);

// The controller recorded by the solver's backups, restricted to what `start_record` reaches.
PolicyGraph graphFromRecords(const Model& model, const std::vector<ControllerRecord>& records, int start_record);

// Drops nodes unreachable from the start, then merges bisimilar nodes (same action, successors in
// the same classes: Moore's partition refinement). Node order: breadth-first from the start.
// When `representative` is given, it receives for each new node the old node it came from (its
// value vector is that node's: bisimilar nodes have equal values).
PolicyGraph minimise(const Model& model, const PolicyGraph& graph, std::vector<int>* representative = nullptr);

struct ImproveOptions {
  int max_nodes = 0;            // 0 = no limit
  int max_iterations = 50;
  double time_limit_s = 10.0;   // 0 = no limit
  int belief_depth = 25;        // depth of the controller's belief tree explored for backup points
  int max_beliefs = 4000;       // belief points per iteration
  // policyGraphFromSolution prefers the compact controller unless the larger one is better by more
  // than this fraction of its value.
  double compact_tolerance = 1e-4;
  // More beliefs to back up at, after the controller's own (policyGraphFromSolution adds the
  // witness beliefs of the solver's vectors).
  std::vector<Belief> extra_beliefs;
  // Record controllers larger than this are evaluated but neither minimised nor improved.
  int max_record_nodes = 5000;
  // ... and so are record controllers whose value from b0 involves more (node, state) pairs.
  std::size_t max_record_pairs = 500'000;
  // Policy iteration evaluates whole value vectors: skip it above this many (node, state) pairs,
  // and do not grow a graph past it.
  std::size_t max_improve_pairs = 300'000;
  Expected<void> validate() const;
};

struct ImproveSummary {
  int iterations = 0;
  double initial_value = 0.0;
  double final_value = 0.0;
  int nodes_before = 0;
  int nodes_after = 0;
};

// Point-based policy iteration on the controller: evaluate exactly, back up at beliefs the controller
// reaches, replace nodes a backup dominates pointwise, add nodes that improve a belief. Never lowers
// the value at b0. With max_nodes, shrinks the graph to the budget first by redirecting edges of the
// least-visited nodes (keeping the best-valued result).
PolicyGraph improve(const Model& model, const PolicyGraph& graph, const ImproveOptions& options,
                    ImproveSummary* summary = nullptr);

// One node per live alpha vector; successor(o) = the best vector at τ(witness, a, o). Compact.
PolicyGraph graphFromWitnesses(const Model& model, const std::vector<AlphaVector>& alphas, int start_alpha);

// Merges nodes of the same action whose value vectors (rows of V) agree within delta everywhere.
PolicyGraph mergeByValue(const Model& model, const PolicyGraph& graph, const Eigen::MatrixXd& V, double delta);

// Redirects every edge into a node to a node whose value vector dominates it pointwise (within
// tolerance), then minimises: by policy improvement the value never decreases.
PolicyGraph mergeDominated(const Model& model, const PolicyGraph& graph, const Eigen::MatrixXd& V, double tolerance);

// The full pipeline from a solution: record graph → minimise → improve; returns the best graph seen.
PolicyGraph policyGraphFromSolution(const Model& model, const Solution& solution, const ImproveOptions& options,
                                    ImproveSummary* summary = nullptr);

}  // namespace mforge::pomdp
