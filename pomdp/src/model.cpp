#include "mforge/pomdp/model.hpp"

#include <cmath>

#include <fmt/format.h>

namespace mforge::pomdp {

RewardFunction::RewardFunction(std::vector<RewardRule> rules, int num_states, int num_actions)
    : rules_(std::move(rules)), num_states_(num_states) {
  for (const auto& r : rules_) {
    if (r.next_state != kAny || r.observation != kAny) state_action_only_ = false;
  }
  // Counting pass, then fill: one bucket per (a, s) holding the rules that can match it.
  const std::size_t buckets = static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions);
  bucket_start_.assign(buckets + 1, 0);
  auto forEachBucket = [&](const RewardRule& r, auto&& fn) {
    int a0 = r.action == kAny ? 0 : r.action, a1 = r.action == kAny ? num_actions : r.action + 1;
    int s0 = r.state == kAny ? 0 : r.state, s1 = r.state == kAny ? num_states : r.state + 1;
    for (int a = a0; a < a1; ++a)
      for (int s = s0; s < s1; ++s) fn(static_cast<std::size_t>(a) * num_states + s);
  };
  for (const auto& r : rules_) forEachBucket(r, [&](std::size_t b) { ++bucket_start_[b + 1]; });
  for (std::size_t b = 0; b < buckets; ++b) bucket_start_[b + 1] += bucket_start_[b];
  bucket_rules_.resize(static_cast<std::size_t>(bucket_start_[buckets]));
  std::vector<std::int64_t> fill(bucket_start_.begin(), bucket_start_.end() - 1);
  for (std::size_t i = 0; i < rules_.size(); ++i) {
    forEachBucket(rules_[i], [&](std::size_t b) { bucket_rules_[fill[b]++] = static_cast<int>(i); });
  }
}

double RewardFunction::operator()(int action, int state, int next_state, int observation) const {
  if (bucket_start_.empty()) return 0.0;
  const std::size_t b = static_cast<std::size_t>(action) * num_states_ + state;
  for (std::int64_t i = bucket_start_[b + 1] - 1; i >= bucket_start_[b]; --i) {
    const RewardRule& r = rules_[bucket_rules_[i]];
    if ((r.next_state == kAny || r.next_state == next_state) &&
        (r.observation == kAny || r.observation == observation)) {
      return r.value;
    }
  }
  return 0.0;
}

std::size_t RewardFunction::memoryBytes() const {
  return rules_.capacity() * sizeof(RewardRule) + bucket_start_.capacity() * sizeof(std::int64_t) +
         bucket_rules_.capacity() * sizeof(int);
}

std::size_t Model::nonzeros() const {
  std::size_t n = 0;
  for (const auto& t : transition) n += static_cast<std::size_t>(t.nonZeros());
  for (const auto& o : observation) n += static_cast<std::size_t>(o.nonZeros());
  return n;
}

namespace {
std::size_t sparseBytes(const SparseMatrix& m) {
  return static_cast<std::size_t>(m.nonZeros()) * (sizeof(double) + sizeof(int)) +
         static_cast<std::size_t>(m.outerSize() + 1) * sizeof(int);
}
}  // namespace

std::size_t Model::memoryBytes() const {
  std::size_t bytes = sizeof(Model);
  for (const auto& t : transition) bytes += sparseBytes(t);
  for (const auto& o : observation) bytes += sparseBytes(o);
  bytes += static_cast<std::size_t>(reward.size()) * sizeof(double);
  bytes += static_cast<std::size_t>(initial_belief.size()) * sizeof(double);
  bytes += full_reward.memoryBytes();
  for (const auto* names : {&states, &actions, &observations}) {
    for (const auto& n : *names) bytes += sizeof(std::string) + (n.size() > 15 ? n.capacity() : 0);
  }
  return bytes;
}

void Model::computeExpectedReward() {
  const int S = numStates(), A = numActions(), O = numObservations();
  reward.setZero(S, A);
  for (int a = 0; a < A; ++a) {
    for (int s = 0; s < S; ++s) {
      if (full_reward.stateActionOnly()) {
        reward(s, a) = full_reward(a, s, 0, 0);
        continue;
      }
      double sum = 0.0;
      for (SparseMatrix::InnerIterator t(transition[a], s); t; ++t) {
        const int s2 = t.col();
        if (O == 0) {
          sum += t.value() * full_reward(a, s, s2, 0);
          continue;
        }
        double inner = 0.0;
        for (SparseMatrix::InnerIterator o(observation[a], s2); o; ++o) {
          inner += o.value() * full_reward(a, s, s2, o.col());
        }
        sum += t.value() * inner;
      }
      reward(s, a) = sum;
    }
  }
}

Expected<void> Model::validate(double tolerance) const {
  const int S = numStates(), A = numActions(), O = numObservations();
  auto bad = [](std::string msg) { return Error{ErrorCode::kBadInput, std::move(msg), {}}; };
  if (S <= 0 || A <= 0) return bad("model needs at least one state and one action");
  if (!(discount >= 0.0 && discount <= 1.0)) return bad(fmt::format("discount {} is not in [0, 1]", discount));
  if (static_cast<int>(transition.size()) != A) return bad("one transition matrix per action expected");
  if (O > 0 && static_cast<int>(observation.size()) != A) return bad("one observation matrix per action expected");
  if (initial_belief.size() != S) return bad("start belief has the wrong size");
  // Every row of a stochastic matrix: entries in [0, 1], sum 1.
  auto checkRows = [&](const SparseMatrix& m, const char* which, int a) -> Expected<void> {
    for (int s = 0; s < S; ++s) {
      double sum = 0.0;
      for (SparseMatrix::InnerIterator it(m, s); it; ++it) {
        if (!(it.value() >= -tolerance && it.value() <= 1.0 + tolerance)) {
          return bad(fmt::format("{}: action '{}', state '{}': probability {} is not in [0, 1]", which, actions[a],
                                 states[s], it.value()));
        }
        sum += it.value();
      }
      if (std::abs(sum - 1.0) > tolerance) {
        return bad(fmt::format("{}: action '{}', state '{}': row sums to {}, not 1", which, actions[a], states[s], sum));
      }
    }
    return {};
  };
  for (int a = 0; a < A; ++a) {
    if (transition[a].rows() != S || transition[a].cols() != S) return bad("transition matrix has the wrong shape");
    if (auto r = checkRows(transition[a], "T", a); !r) return r;
    if (O == 0) continue;
    if (observation[a].rows() != S || observation[a].cols() != O) return bad("observation matrix has the wrong shape");
    if (auto r = checkRows(observation[a], "O", a); !r) return r;
  }
  double b0 = initial_belief.sum();
  if (std::abs(b0 - 1.0) > tolerance || initial_belief.minCoeff() < -tolerance) {
    return bad(fmt::format("start belief sums to {}, not 1", b0));
  }
  return {};
}

namespace {
bool sparseApproxEqual(const SparseMatrix& a, const SparseMatrix& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  SparseMatrix d = a - b;
  for (int k = 0; k < d.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(d, k); it; ++it)
      if (std::abs(it.value()) > tol) return false;
  return true;
}
}  // namespace

bool approxEqual(const Model& a, const Model& b, double tol) {
  if (a.states != b.states || a.actions != b.actions || a.observations != b.observations) return false;
  if (std::abs(a.discount - b.discount) > tol) return false;
  if (a.transition.size() != b.transition.size() || a.observation.size() != b.observation.size()) return false;
  for (std::size_t i = 0; i < a.transition.size(); ++i)
    if (!sparseApproxEqual(a.transition[i], b.transition[i], tol)) return false;
  for (std::size_t i = 0; i < a.observation.size(); ++i)
    if (!sparseApproxEqual(a.observation[i], b.observation[i], tol)) return false;
  if (a.reward.rows() != b.reward.rows() || a.reward.cols() != b.reward.cols()) return false;
  if (a.reward.size() > 0 && (a.reward - b.reward).cwiseAbs().maxCoeff() > tol) return false;
  if (a.initial_belief.size() != b.initial_belief.size()) return false;
  if (a.initial_belief.size() > 0 && (a.initial_belief - b.initial_belief).cwiseAbs().maxCoeff() > tol) return false;
  return true;
}

}  // namespace mforge::pomdp
