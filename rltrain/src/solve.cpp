// Value iteration and policy iteration (solve.hpp).
#include "mforge/rltrain/solve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/SparseCore>
#include <Eigen/UmfPackSupport>
#include <fmt/format.h>

namespace mforge::rltrain {

namespace {

// Q-values within this fraction of max(1, |best|) count as ties.
constexpr double kTieTolerance = 1e-9;

double tieTolerance(double best) { return kTieTolerance * std::max(1.0, std::abs(best)); }

// max_a Q(s, a) and the lowest-index action within the tie tolerance of it.
std::pair<double, int> bestAction(const Mdp& mdp, const Vector& v, int s) {
  const int A = mdp.numActions();
  double best = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < A; ++a) best = std::max(best, qValue(mdp, v, s, a));
  const double tol = tieTolerance(best);
  for (int a = 0; a < A; ++a) {
    if (qValue(mdp, v, s, a) >= best - tol) return {best, a};
  }
  return {best, 0};  // unreachable: the best action is within tolerance of itself
}

MdpSolution finish(const Mdp& mdp, Vector values, std::vector<int> policy, long iterations, bool converged,
                   std::string method) {
  MdpSolution sol;
  sol.values = std::move(values);
  sol.policy = std::move(policy);
  sol.iterations = iterations;
  sol.residual = bellmanResidual(mdp, sol.values);
  sol.converged = converged;
  sol.start_value = mdp.start.dot(sol.values);
  sol.method = std::move(method);
  return sol;
}

}  // namespace

Expected<void> ValueIterationOptions::validate() const {
  if (!(epsilon > 0.0) || !std::isfinite(epsilon)) {
    return Error{ErrorCode::kUsage, fmt::format("--epsilon {}: expected a positive number", epsilon), {}};
  }
  if (max_iterations < 1) {
    return Error{ErrorCode::kUsage, fmt::format("--max-iterations {}: expected at least 1", max_iterations), {}};
  }
  return {};
}

Expected<void> PolicyIterationOptions::validate() const {
  if (max_iterations < 1) {
    return Error{ErrorCode::kUsage, fmt::format("--max-iterations {}: expected at least 1", max_iterations), {}};
  }
  return {};
}

double qValue(const Mdp& mdp, const Vector& v, int s, int a) {
  double expected = 0.0;
  for (SparseMatrix::InnerIterator it(mdp.transition[static_cast<std::size_t>(a)], s); it; ++it) {
    expected += it.value() * v[it.col()];
  }
  return mdp.reward(s, a) + mdp.discount * expected;
}

double bellmanResidual(const Mdp& mdp, const Vector& v) {
  double r = 0.0;
  for (int s = 0; s < mdp.numStates(); ++s) r = std::max(r, std::abs(bestAction(mdp, v, s).first - v[s]));
  return r;
}

std::vector<int> greedyPolicy(const Mdp& mdp, const Vector& v) {
  std::vector<int> policy(static_cast<std::size_t>(mdp.numStates()));
  for (int s = 0; s < mdp.numStates(); ++s) policy[static_cast<std::size_t>(s)] = bestAction(mdp, v, s).second;
  return policy;
}

Expected<MdpSolution> valueIteration(const Mdp& mdp, const ValueIterationOptions& options) {
  if (auto o = options.validate(); !o) return o.error();
  if (auto m = mdp.validate(); !m) return m.error();
  const int S = mdp.numStates();
  const int A = mdp.numActions();
  const double gamma = mdp.discount;
  // ||v_{k+1} − v_k||∞ < ε(1−γ)/2γ  ⇒  ||v_{k+1} − v*||∞ < ε/2 and the greedy policy is ε-optimal
  // (Puterman, Thm 6.3.1; the Gauss–Seidel operator is a γ-contraction too, Thm 6.3.4).
  const double threshold = gamma > 0.0 ? options.epsilon * (1.0 - gamma) / (2.0 * gamma)
                                       : std::numeric_limits<double>::infinity();
  Vector v = Vector::Zero(S);
  Vector next = Vector::Zero(S);
  long k = 0;
  bool converged = false;
  while (k < options.max_iterations) {
    ++k;
    // Gauss–Seidel reads the values this sweep has already updated (in place); Jacobi reads v only.
    Vector& out = options.jacobi ? next : v;
    double change = 0.0;
    for (int s = 0; s < S; ++s) {
      double best = -std::numeric_limits<double>::infinity();
      for (int a = 0; a < A; ++a) best = std::max(best, qValue(mdp, v, s, a));
      change = std::max(change, std::abs(best - v[s]));
      out[s] = best;
    }
    if (options.jacobi) v.swap(next);
    if (change < threshold) {
      converged = true;
      break;
    }
  }
  std::vector<int> policy = greedyPolicy(mdp, v);
  return finish(mdp, std::move(v), std::move(policy), k, converged,
                options.jacobi ? "value-iteration (jacobi)" : "value-iteration (gauss-seidel)");
}

Expected<Vector> evaluatePolicy(const Mdp& mdp, const std::vector<int>& policy) {
  const int S = mdp.numStates();
  if (static_cast<int>(policy.size()) != S) {
    return Error{ErrorCode::kInternal, fmt::format("policy of {} states for an MDP of {}", policy.size(), S), {}};
  }
  std::vector<Eigen::Triplet<double, int>> triplets;
  Vector rhs(S);
  for (int s = 0; s < S; ++s) {
    const int a = policy[static_cast<std::size_t>(s)];
    rhs[s] = mdp.reward(s, a);
    triplets.emplace_back(s, s, 1.0);
    for (SparseMatrix::InnerIterator it(mdp.transition[static_cast<std::size_t>(a)], s); it; ++it) {
      triplets.emplace_back(s, static_cast<int>(it.col()), -mdp.discount * it.value());
    }
  }
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> system(S, S);
  system.setFromTriplets(triplets.begin(), triplets.end());  // sums the diagonal duplicates
  Eigen::UmfPackLU<Eigen::SparseMatrix<double, Eigen::ColMajor, int>> lu;
  lu.compute(system);
  if (lu.info() != Eigen::Success) {
    return Error{ErrorCode::kInternal, "UMFPACK could not factorise I - gamma P_pi", {}};
  }
  Vector v = lu.solve(rhs);
  if (lu.info() != Eigen::Success || !v.allFinite()) {
    return Error{ErrorCode::kInternal, "UMFPACK could not solve (I - gamma P_pi) v = r_pi", {}};
  }
  return v;
}

Expected<MdpSolution> policyIteration(const Mdp& mdp, const PolicyIterationOptions& options) {
  if (auto o = options.validate(); !o) return o.error();
  if (auto m = mdp.validate(); !m) return m.error();
  const int S = mdp.numStates();
  // Start from the policy that is greedy for the immediate reward (v = 0).
  std::vector<int> policy = greedyPolicy(mdp, Vector::Zero(S));
  Vector v;
  long k = 0;
  bool converged = false;
  while (k < options.max_iterations) {
    ++k;
    auto evaluated = evaluatePolicy(mdp, policy);
    if (!evaluated) return evaluated.error();
    v = std::move(*evaluated);
    // Improve: switch only on a strict improvement beyond the tie tolerance, so PI cannot cycle
    // between equally good actions.
    bool changed = false;
    for (int s = 0; s < S; ++s) {
      auto [best, a] = bestAction(mdp, v, s);
      int& current = policy[static_cast<std::size_t>(s)];
      if (a != current && best > qValue(mdp, v, s, current) + tieTolerance(best)) {
        current = a;
        changed = true;
      }
    }
    if (!changed) {
      converged = true;
      break;
    }
  }
  // Report the canonical greedy policy of v. Where ties made it differ from the last evaluated
  // policy its value is the same up to the tie tolerance; evaluate it anyway, so that the values
  // returned are exactly the reported policy's.
  if (converged) {
    std::vector<int> canonical = greedyPolicy(mdp, v);
    if (canonical != policy) {
      auto evaluated = evaluatePolicy(mdp, canonical);
      if (!evaluated) return evaluated.error();
      v = std::move(*evaluated);
      policy = std::move(canonical);
    }
  }
  return finish(mdp, std::move(v), std::move(policy), k, converged, "policy-iteration (umfpack)");
}

}  // namespace mforge::rltrain
