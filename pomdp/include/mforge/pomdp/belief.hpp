// Beliefs and the belief update, the kernel every POMDP algorithm in mforge shares.
//
// A Belief is a sparse probability vector with sorted state indices. BeliefUpdater computes, for a
// belief b and action a, every observation's probability P(o | b, a) and successor belief
// τ(b, a, o)(s') ∝ O(a, s', o) Σ_s b(s) T(s, a, s') in one pass over the sparse rows, using
// scratch buffers sized once per model so the hot loop does not allocate.
#pragma once

#include <cstdint>
#include <vector>

#include "mforge/pomdp/model.hpp"

namespace mforge::pomdp {

struct Belief {
  std::vector<int> index;    // sorted, distinct states with non-zero probability
  std::vector<double> prob;  // same length as index

  std::size_t size() const { return index.size(); }
  bool empty() const { return index.empty(); }

  // Σ_s b(s)·v(s).
  double dot(const Vector& v) const {
    double sum = 0.0;
    for (std::size_t i = 0; i < index.size(); ++i) sum += prob[i] * v[index[i]];
    return sum;
  }
  // A stable 64-bit hash of support and probabilities (rounded), to deduplicate beliefs.
  std::uint64_t hash() const;

  static Belief fromDense(const Vector& dense, double threshold = 0.0);
  Vector toDense(int num_states) const;
  friend bool operator==(const Belief&, const Belief&) = default;
};

// One observation branch of an expansion: P(o | b, a) and the normalised successor belief.
struct Branch {
  int observation = 0;
  double probability = 0.0;
  Belief belief;
};

// α(s) = R(s,a) + γ Σ_s' T(s,a,s') Σ_o O(a,s',o) cont[o][s']: the value vector of doing `action`
// and then, after observation o, following a policy whose value vector is cont[o] (|S| doubles;
// nullptr contributes nothing and is meant for observations that cannot occur). For an MDP, cont[0].
// The point-based backup of the solver and of controller policy iteration both end here.
Vector backupVector(const Model& model, int action, const std::vector<const double*>& cont);

class BeliefUpdater {
 public:
  explicit BeliefUpdater(const Model& model);

  // Fills `branches` with every observation of non-zero probability after doing `action` in `b`
  // (sorted by observation). For an MDP-like model without observations, one branch with o = 0.
  void expand(const Belief& b, int action, std::vector<Branch>& branches);

  // The predicted (pre-observation) state distribution Σ_s b(s) T(s, a, ·).
  void predict(const Belief& b, int action, Belief& out);

  // τ(b, a, o); returns P(o | b, a) (0 leaves `out` empty).
  double update(const Belief& b, int action, int observation, Belief& out);

 private:
  const Model& model_;
  std::vector<double> accumulator_;  // dense |S| scratch, always zero between calls
  std::vector<int> touched_;
  std::vector<char> is_touched_;
  std::vector<std::vector<std::pair<int, double>>> per_observation_;
  std::vector<int> observations_touched_;
};

}  // namespace mforge::pomdp
