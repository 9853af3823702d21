#include "mforge/pomdp/belief.hpp"

#include <algorithm>
#include <cmath>

namespace mforge::pomdp {

std::uint64_t Belief::hash() const {
  // FNV-1a over indices and probabilities rounded to 1e-9, so beliefs equal up to round-off collide.
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= (v >> (8 * i)) & 0xffu;
      h *= 1099511628211ull;
    }
  };
  for (std::size_t i = 0; i < index.size(); ++i) {
    mix(static_cast<std::uint64_t>(index[i]));
    mix(static_cast<std::uint64_t>(std::llround(prob[i] * 1e9)));
  }
  return h;
}

Belief Belief::fromDense(const Vector& dense, double threshold) {
  Belief b;
  for (int s = 0; s < dense.size(); ++s) {
    if (dense[s] > threshold) {
      b.index.push_back(s);
      b.prob.push_back(dense[s]);
    }
  }
  return b;
}

Vector Belief::toDense(int num_states) const {
  Vector v = Vector::Zero(num_states);
  for (std::size_t i = 0; i < index.size(); ++i) v[index[i]] = prob[i];
  return v;
}

Vector backupVector(const Model& model, int action, const std::vector<const double*>& cont) {
  const int S = model.numStates();
  Vector next = Vector::Zero(S);
  if (model.isMdp()) {
    if (cont[0] != nullptr) next = Eigen::Map<const Vector>(cont[0], S);
  } else {
    const SparseMatrix& Om = model.observation[action];
    for (int s2 = 0; s2 < S; ++s2) {
      double x = 0.0;
      for (SparseMatrix::InnerIterator o(Om, s2); o; ++o) {
        const double* c = cont[o.col()];
        if (c != nullptr) x += o.value() * c[s2];
      }
      next[s2] = x;
    }
  }
  return model.reward.col(action) + model.discount * (model.transition[action] * next);
}

BeliefUpdater::BeliefUpdater(const Model& model)
    : model_(model),
      accumulator_(static_cast<std::size_t>(model.numStates()), 0.0),
      is_touched_(static_cast<std::size_t>(model.numStates()), 0),
      per_observation_(static_cast<std::size_t>(std::max(1, model.numObservations()))) {}

void BeliefUpdater::predict(const Belief& b, int action, Belief& out) {
  const SparseMatrix& T = model_.transition[action];
  touched_.clear();
  for (std::size_t i = 0; i < b.index.size(); ++i) {
    const double p = b.prob[i];
    for (SparseMatrix::InnerIterator it(T, b.index[i]); it; ++it) {
      const int s2 = it.col();
      if (!is_touched_[s2]) {
        is_touched_[s2] = 1;
        touched_.push_back(s2);
      }
      accumulator_[s2] += p * it.value();
    }
  }
  std::sort(touched_.begin(), touched_.end());
  out.index.clear();
  out.prob.clear();
  for (int s2 : touched_) {
    if (accumulator_[s2] > 0.0) {
      out.index.push_back(s2);
      out.prob.push_back(accumulator_[s2]);
    }
    accumulator_[s2] = 0.0;
    is_touched_[s2] = 0;
  }
}

void BeliefUpdater::expand(const Belief& b, int action, std::vector<Branch>& branches) {
  Belief predicted;
  predict(b, action, predicted);
  if (model_.isMdp()) {
    branches.resize(1);
    branches[0].observation = 0;
    branches[0].probability = 1.0;
    branches[0].belief = std::move(predicted);
    return;
  }
  const SparseMatrix& O = model_.observation[action];
  observations_touched_.clear();
  for (std::size_t i = 0; i < predicted.index.size(); ++i) {
    const int s2 = predicted.index[i];
    for (SparseMatrix::InnerIterator it(O, s2); it; ++it) {
      const double q = predicted.prob[i] * it.value();
      if (q <= 0.0) continue;
      auto& bucket = per_observation_[it.col()];
      if (bucket.empty()) observations_touched_.push_back(static_cast<int>(it.col()));
      bucket.emplace_back(s2, q);
    }
  }
  std::sort(observations_touched_.begin(), observations_touched_.end());
  branches.resize(observations_touched_.size());
  for (std::size_t k = 0; k < observations_touched_.size(); ++k) {
    const int o = observations_touched_[k];
    auto& bucket = per_observation_[o];
    Branch& br = branches[k];
    br.observation = o;
    double total = 0.0;
    for (const auto& e : bucket) total += e.second;
    br.probability = total;
    br.belief.index.resize(bucket.size());
    br.belief.prob.resize(bucket.size());
    // States arrive in increasing order because `predicted` is sorted.
    for (std::size_t i = 0; i < bucket.size(); ++i) {
      br.belief.index[i] = bucket[i].first;
      br.belief.prob[i] = bucket[i].second / total;
    }
    bucket.clear();
  }
}

double BeliefUpdater::update(const Belief& b, int action, int observation, Belief& out) {
  std::vector<Branch> branches;
  expand(b, action, branches);
  for (auto& br : branches) {
    if (br.observation == observation) {
      out = std::move(br.belief);
      return br.probability;
    }
  }
  out = Belief{};
  return 0.0;
}

}  // namespace mforge::pomdp
