// Exact and Monte-Carlo evaluation of policy graphs.
//
// Exact: V(n,s) = R(s,a_n) + γ Σ_s' T(s,a_n,s') Σ_o O(a_n,s',o) V(succ(n,o), s'), a sparse
// nonsymmetric system with |N|·|S| unknowns. It is solved in two parts: first the (node, state)
// pairs reachable from (start, supp b0) — that alone gives the value from b0 — then the remaining
// pairs given the first part, so every node's whole value vector is exact (the .alpha file needs it).
// Each part is a direct sparse LU (UMFPACK through Eigen) up to a size limit; beyond it, or if the
// factorisation fails, Gauss–Seidel sweeps to a residual far below any reported digit.
#pragma once

#include <cstdint>
#include <string>

#include "mforge/pomdp/model.hpp"
#include "mforge/pomdp/policy_graph.hpp"
#include "mforge/support/error.hpp"

namespace mforge::pomdp {

struct ExactValue {
  Eigen::MatrixXd values;  // |N| × |S|: row n is node n's value vector
  double start_value = 0.0;  // b0 · V(start, ·)
  std::size_t reachable_pairs = 0;
  std::size_t unknowns = 0;
  std::string method;  // "umfpack" or "gauss-seidel"
  double residual = 0.0;  // max |V − backup(V)| after solving
};

struct ExactOptions {
  enum class Method { kAuto, kDirect, kIterative };
  // kAuto: UMFPACK up to max_direct_unknowns per block (a strongly connected component of the
  // graph), when its estimated cost is below Gauss–Seidel's; Gauss–Seidel otherwise or if LU fails.
  // Beyond ~150k unknowns the symbolic analysis alone (METIS on millions of non-zeros) costs more
  // than Gauss–Seidel on these systems.
  // kIterative: Gauss–Seidel only, warm-started from `initial` when given (|N|×|S|, rows of nodes
  // that have no estimate may be zero): what policy iteration uses between exact reports.
  Method method = Method::kAuto;
  std::size_t max_direct_unknowns = 150'000;
  double tolerance = 1e-11;   // relative change per sweep at which Gauss–Seidel stops
  bool full_vectors = true;   // also solve the pairs the start cannot reach
  const Eigen::MatrixXd* initial = nullptr;
};

Expected<ExactValue> evaluateExact(const Model& model, const PolicyGraph& graph, const ExactOptions& options = {});

// Number of (node, state) pairs reachable from (start, supp b0), counting at most `limit`: the size
// of the system that determines the value from b0.
std::size_t countReachablePairs(const Model& model, const PolicyGraph& graph, std::size_t limit);

struct MonteCarloOptions {
  int simulations = 1000;
  std::uint64_t seed = 1;
  int horizon = 0;  // 0: long enough that the truncated tail is below 1e-6 of the reward scale
};

struct MonteCarloValue {
  double mean = 0.0;
  double stddev = 0.0;
  double ci95 = 0.0;  // half-width of the 95% confidence interval of the mean
  int simulations = 0;
  int horizon = 0;
};

// Simulates the controller in the model with the full reward R(a,s,s',o); deterministic in the seed.
MonteCarloValue simulate(const Model& model, const PolicyGraph& graph, const MonteCarloOptions& options);

}  // namespace mforge::pomdp
