// Value iteration and policy iteration on an explicit MDP (ALGORITHMS.md §4-§5, docs/rltrain.md).
//
// Value iteration sweeps Bellman backups (Gauss–Seidel by default, Jacobi on request) until the
// change of a sweep is below ε(1−γ)/2γ, which makes the greedy policy ε-optimal and puts the values
// within ε/2 of v*. Policy iteration evaluates each policy exactly — a sparse direct solve of
// (I − γ P_π) v = r_π with UMFPACK — and improves it greedily until no state changes its action.
// Both report the same canonical greedy policy of their final values: per state, the lowest-index
// action whose Q-value is within a relative 1e-9 of the best, so the two agree when their values do.
#pragma once

#include <string>
#include <vector>

#include "mforge/rltrain/mdp.hpp"
#include "mforge/support/error.hpp"

namespace mforge::rltrain {

struct MdpSolution {
  Vector values;              // v(s)
  std::vector<int> policy;    // greedy action per state
  long iterations = 0;        // VI sweeps, or PI improvement steps (= policy evaluations)
  double residual = 0.0;      // Bellman residual ||T v − v||∞ of the returned values
  bool converged = false;     // stopped on its criterion, not on max_iterations
  double start_value = 0.0;   // Σ_s start(s) v(s)
  std::string method;         // "value-iteration (gauss-seidel)", "policy-iteration (umfpack)", ...
};

struct ValueIterationOptions {
  double epsilon = 1e-8;      // the greedy policy is ε-optimal; values are within ε/2 of v*
  long max_iterations = 10'000'000;
  bool jacobi = false;        // Jacobi sweeps (each from the previous sweep's values) instead of Gauss–Seidel
  Expected<void> validate() const;
};

struct PolicyIterationOptions {
  long max_iterations = 100'000;  // policy improvement steps
  Expected<void> validate() const;
};

// Errors: kUsage for bad options, kBadInput when the MDP does not validate.
Expected<MdpSolution> valueIteration(const Mdp& mdp, const ValueIterationOptions& options = {});
Expected<MdpSolution> policyIteration(const Mdp& mdp, const PolicyIterationOptions& options = {});

// v_π: solves (I − γ P_π) v = r_π with UMFPACK. kInternal if the factorisation fails.
Expected<Vector> evaluatePolicy(const Mdp& mdp, const std::vector<int>& policy);

// Q(s, a) = R(s, a) + γ Σ_s' T(s, a, s') v(s').
double qValue(const Mdp& mdp, const Vector& v, int s, int a);
// ||T v − v||∞ with T the Bellman optimality operator.
double bellmanResidual(const Mdp& mdp, const Vector& v);
// The canonical greedy policy of v (see the file comment).
std::vector<int> greedyPolicy(const Mdp& mdp, const Vector& v);

}  // namespace mforge::rltrain
