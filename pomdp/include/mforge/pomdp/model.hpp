// The sparse POMDP model every mforge POMDP tool shares.
//
// A Model is a plain value: names, discount, per-action sparse transition and observation matrices,
// the expected immediate reward R(s,a) that solvers use, the full reward R(a,s,s',o) that the
// simulator uses, and the start belief. Readers (io.hpp) build it from Cassandra `.POMDP`, SARSOP
// `.pomdpx` or mforge JSON; validate() checks the stochastic invariants.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "mforge/support/error.hpp"

namespace mforge::pomdp {

using Vector = Eigen::VectorXd;
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
using SparseVector = Eigen::SparseVector<double, 0, int>;

// Largest model mforge accepts; readers check declared sizes against these before allocating.
inline constexpr std::size_t kMaxStates = 5'000'000;
inline constexpr std::size_t kMaxActions = 100'000;
inline constexpr std::size_t kMaxObservations = 1'000'000;
// |S|*|A| bounds the dense R(s,a) matrix.
inline constexpr std::size_t kMaxStateActions = 200'000'000;

inline constexpr int kAny = -1;  // wildcard in a RewardRule

// One `R: a : s : s' : o value` specification; kAny is the `*` wildcard.
struct RewardRule {
  int action = kAny;
  int state = kAny;
  int next_state = kAny;
  int observation = kAny;
  double value = 0.0;
  friend bool operator==(const RewardRule&, const RewardRule&) = default;
};

// The full reward R(a,s,s',o) as an ordered list of rules: the value of an entry is the value of
// the last rule that matches it, 0 when none does (Cassandra's "last specification wins").
// Values are rewards (a `values: cost` file is negated on reading).
class RewardFunction {
 public:
  RewardFunction() = default;
  RewardFunction(std::vector<RewardRule> rules, int num_states, int num_actions);

  double operator()(int action, int state, int next_state, int observation) const;

  const std::vector<RewardRule>& rules() const { return rules_; }
  // True when no rule names a specific next state or observation: R depends on (a, s) only.
  bool stateActionOnly() const { return state_action_only_; }
  std::size_t memoryBytes() const;

  friend bool operator==(const RewardFunction& a, const RewardFunction& b) { return a.rules_ == b.rules_; }

 private:
  std::vector<RewardRule> rules_;
  int num_states_ = 0;
  bool state_action_only_ = true;
  // bucket_start_[a*|S|+s] .. bucket_start_[a*|S|+s+1]: indices into bucket_rules_ of the rules
  // that can match (a, s), in file order. Lookups scan one bucket backwards.
  std::vector<std::int64_t> bucket_start_;
  std::vector<int> bucket_rules_;
};

struct Model {
  std::vector<std::string> states;
  std::vector<std::string> actions;
  std::vector<std::string> observations;  // empty for an MDP (no `observations:` line)
  double discount = 0.95;
  // Where the file declared the discount (empty for a model built in code): solvers that need a
  // discount below 1 point there when they refuse one.
  SourceLocation discount_where;

  // transition[a](s, s') = T(s, a, s'); every row sums to 1.
  std::vector<SparseMatrix> transition;
  // observation[a](s', o) = O(a, s', o); every row sums to 1. Empty for an MDP.
  std::vector<SparseMatrix> observation;
  // reward(s, a) = sum_s' T(s,a,s') sum_o O(a,s',o) R(a,s,s',o): what solvers optimise.
  Eigen::MatrixXd reward;
  // The full reward, for simulation and for writing the model back out.
  RewardFunction full_reward;
  // Start belief b0 over states; sums to 1.
  Vector initial_belief;

  int numStates() const { return static_cast<int>(states.size()); }
  int numActions() const { return static_cast<int>(actions.size()); }
  int numObservations() const { return static_cast<int>(observations.size()); }
  bool isMdp() const { return observations.empty(); }

  // Stored non-zeros of T and O over all actions.
  std::size_t nonzeros() const;
  // Bytes held by the model's arrays (matrices, reward tables, names).
  std::size_t memoryBytes() const;

  // Recomputes `reward` from `full_reward`, `transition` and `observation`.
  void computeExpectedReward();

  // Checks dimensions, that every T and O row and b0 sum to 1 within tolerance, and that all
  // probabilities are in [0,1]. The error names the action and state of the first bad row.
  Expected<void> validate(double tolerance = 1e-5) const;
};

// Structural equality up to a tolerance on every number (used by round-trip tests).
bool approxEqual(const Model& a, const Model& b, double tolerance = 1e-12);

}  // namespace mforge::pomdp
