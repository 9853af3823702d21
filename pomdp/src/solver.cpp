// HSVI2-style anytime solver (Smith & Simmons 2005) with SARSOP-style belief pruning of the lower
// bound (Kurniawati, Hsu & Lee 2008). See solver.hpp for the contract.
#include "mforge/pomdp/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

namespace mforge::pomdp {

const char* toString(Termination t) {
  switch (t) {
    case Termination::kPrecision: return "precision";
    case Termination::kTimeLimit: return "time_limit";
    case Termination::kBackupBudget: return "backup_budget";
    case Termination::kNoProgress: return "no_progress";
  }
  return "unknown";
}

Expected<void> SolverOptions::validate() const {
  auto bad = [](std::string m) { return Error{ErrorCode::kUsage, std::move(m), {}}; };
  if (!(precision > 0.0)) return bad("precision must be positive");
  if (!(time_limit_s >= 0.0)) return bad("time limit must be >= 0");
  if (max_backups < 0) return bad("max backups must be >= 0");
  if (!(trial_gap_fraction > 0.0 && trial_gap_fraction < 1.0)) return bad("trial gap fraction must be in (0, 1)");
  if (!(prune_growth > 1.0)) return bad("prune growth must be > 1");
  if (explore_beliefs < 0 || explore_beliefs > 10'000'000) return bad("explore beliefs must be in [0, 10000000]");
  return {};
}

double lowerValue(const std::vector<AlphaVector>& alphas, const Belief& b, int* best) {
  double v = -std::numeric_limits<double>::infinity();
  int arg = -1;
  for (int k = 0; k < static_cast<int>(alphas.size()); ++k) {
    double x = b.dot(alphas[k].values);
    if (x > v) {
      v = x;
      arg = k;
    }
  }
  if (best) *best = arg;
  return v;
}

namespace {

using Clock = std::chrono::steady_clock;

// --- Lower bound: alpha vectors with provenance -------------------------------------------------

class LowerBound {
 public:
  int add(AlphaVector alpha) {
    records_.push_back({alpha.action, alpha.successor});
    const int id = static_cast<int>(records_.size()) - 1;
    vectors_.push_back(std::move(alpha));
    ids_.push_back(id);
    return id;
  }

  double value(const Belief& b, int* best = nullptr) const {
    double v = -std::numeric_limits<double>::infinity();
    int arg = -1;
    for (std::size_t k = 0; k < vectors_.size(); ++k) {
      double x = b.dot(vectors_[k].values);
      if (x > v) {
        v = x;
        arg = ids_[k];
      }
    }
    if (best) *best = arg;
    return v;
  }

  // The live vector of record `id` (only valid for live records).
  const AlphaVector& alpha(int id) const { return vectors_[position(id)]; }
  std::size_t activeCount() const { return vectors_.size(); }

  // Keeps only vectors that are best at some belief of `beliefs` (and the first `keep_first`, the
  // blind-policy vectors). Records of dropped vectors stay: the controller still refers to them.
  void pruneAgainst(const std::vector<const Belief*>& beliefs, int keep_first) {
    std::vector<char> useful(vectors_.size(), 0);
    for (int k = 0; k < keep_first && k < static_cast<int>(vectors_.size()); ++k) useful[k] = 1;
    for (const Belief* b : beliefs) {
      double v = -std::numeric_limits<double>::infinity();
      std::size_t arg = 0;
      for (std::size_t k = 0; k < vectors_.size(); ++k) {
        double x = b->dot(vectors_[k].values);
        if (x > v) {
          v = x;
          arg = k;
        }
      }
      if (!vectors_.empty()) useful[arg] = 1;
    }
    std::size_t w = 0;
    for (std::size_t k = 0; k < vectors_.size(); ++k) {
      if (!useful[k]) continue;
      if (w != k) {
        vectors_[w] = std::move(vectors_[k]);
        ids_[w] = ids_[k];
      }
      ++w;
    }
    vectors_.resize(w);
    ids_.resize(w);
  }

  const std::vector<ControllerRecord>& records() const { return records_; }
  const std::vector<AlphaVector>& vectors() const { return vectors_; }
  const std::vector<int>& ids() const { return ids_; }

 private:
  std::size_t position(int id) const {
    // ids_ is increasing: binary search.
    auto it = std::lower_bound(ids_.begin(), ids_.end(), id);
    return static_cast<std::size_t>(it - ids_.begin());
  }
  std::vector<ControllerRecord> records_;
  std::vector<AlphaVector> vectors_;  // live vectors
  std::vector<int> ids_;              // record id of each live vector, increasing
};

// --- Upper bound: FIB corner values + sawtooth ------------------------------------------------

class UpperBound {
 public:
  UpperBound(const Model& model, Eigen::MatrixXd q) : q_(std::move(q)) {
    corner_ = q_.rowwise().maxCoeff();
    scratch_.assign(static_cast<std::size_t>(model.numStates()), 0.0);
  }

  double value(const Belief& b) {
    // FIB: max_a b·Q(:,a).
    double fib = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < q_.cols(); ++a) {
      double x = 0.0;
      for (std::size_t i = 0; i < b.index.size(); ++i) x += b.prob[i] * q_(b.index[i], a);
      fib = std::max(fib, x);
    }
    double corner_b = b.dot(corner_);
    double best = std::min(fib, corner_b);
    if (points_.empty()) return best;
    // A point contributes only if its support is inside b's: filter by size and by a 64-bit
    // signature of the support before touching its entries.
    const std::uint64_t mask_b = supportMask(b);
    for (std::size_t i = 0; i < b.index.size(); ++i) scratch_[b.index[i]] = b.prob[i];
    for (std::size_t k = 0; k < points_.size(); ++k) {
      const Point& p = points_[k];
      const double gain = p.value - p.corner;  // ≤ 0 for a useful point
      if (gain >= 0.0 || p.belief.index.size() > b.index.size() || (p.mask & ~mask_b) != 0) continue;
      double ratio = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < p.belief.index.size(); ++i) {
        double bs = scratch_[p.belief.index[i]];
        if (bs <= 0.0) {
          ratio = 0.0;
          break;
        }
        ratio = std::min(ratio, bs / p.belief.prob[i]);
      }
      if (ratio > 0.0) best = std::min(best, corner_b + ratio * gain);
    }
    for (std::size_t i = 0; i < b.index.size(); ++i) scratch_[b.index[i]] = 0.0;
    return best;
  }

  // Records UB(b) ≤ v. Corner beliefs tighten the corner values directly.
  void add(const Belief& b, double v) {
    if (b.index.size() == 1) {
      const int s = b.index[0];
      if (corner_seen_.insert(s).second) corner_beliefs_.push_back(b);
      if (v < corner_[s] - 1e-12) {
        corner_[s] = v;
        for (auto& p : points_) p.corner = p.belief.dot(corner_);
      }
      return;
    }
    // A point only helps where it is below what the bound already says there.
    if (v >= value(b) - 1e-12 * std::max(1.0, std::abs(v))) return;
    const std::uint64_t h = b.hash();
    auto it = by_hash_.find(h);
    if (it != by_hash_.end() && points_[it->second].belief == b) {
      Point& p = points_[it->second];
      p.value = std::min(p.value, v);
      return;
    }
    by_hash_[h] = points_.size();
    points_.push_back({b, v, b.dot(corner_), supportMask(b)});
  }

  std::size_t size() const { return points_.size(); }
  // Every belief the bound was updated at (corner beliefs included), for pruning the lower bound.
  void collectBeliefs(std::vector<const Belief*>& out) const {
    for (const auto& p : points_) out.push_back(&p.belief);
    for (const auto& b : corner_beliefs_) out.push_back(&b);
  }

 private:
  struct Point {
    Belief belief;
    double value;
    double corner;  // b·corner_, kept current
    std::uint64_t mask;  // supportMask(belief)
  };
  static std::uint64_t supportMask(const Belief& b) {
    std::uint64_t m = 0;
    for (int s : b.index) m |= std::uint64_t{1} << (static_cast<unsigned>(s) * 2654435761u >> 26);
    return m;
  }
  Eigen::MatrixXd q_;  // FIB Q-values, |S|×|A|
  Vector corner_;
  std::vector<Point> points_;
  std::unordered_map<std::uint64_t, std::size_t> by_hash_;
  std::unordered_set<int> corner_seen_;
  std::vector<Belief> corner_beliefs_;
  std::vector<double> scratch_;
};

// --- Initial bounds ---------------------------------------------------------------------------

// Value of the blind policy "always a", approached from below: every iterate is a lower bound.
Vector blindValue(const Model& m, int a, const Clock::time_point& deadline) {
  const double gamma = m.discount;
  Vector r = m.reward.col(a);
  Vector v = Vector::Constant(m.numStates(), r.minCoeff() / (1.0 - gamma));
  const double scale = std::max(1.0, r.cwiseAbs().maxCoeff() / (1.0 - gamma));
  for (int it = 0; it < 5000; ++it) {
    Vector next = r + gamma * (m.transition[a] * v);
    double change = (next - v).cwiseAbs().maxCoeff();
    v.swap(next);
    if (change < 1e-10 * scale || Clock::now() > deadline) break;
  }
  return v;
}

// QMDP from above, then the fast informed bound from there: every iterate is an upper bound.
Eigen::MatrixXd informedBound(const Model& m, const Clock::time_point& deadline) {
  const int S = m.numStates(), A = m.numActions(), O = m.numObservations();
  const double gamma = m.discount;
  const double rmax = m.reward.maxCoeff();
  const double scale = std::max(1.0, m.reward.cwiseAbs().maxCoeff() / (1.0 - gamma));
  Eigen::MatrixXd q = Eigen::MatrixXd::Constant(S, A, rmax / (1.0 - gamma));
  for (int it = 0; it < 5000; ++it) {
    Vector v = q.rowwise().maxCoeff();
    double change = 0.0;
    for (int a = 0; a < A; ++a) {
      Vector col = m.reward.col(a) + gamma * (m.transition[a] * v);
      change = std::max(change, (q.col(a) - col).cwiseAbs().maxCoeff());
      q.col(a) = col;
    }
    if (change < 1e-9 * scale || Clock::now() > deadline) break;
  }
  if (m.isMdp()) return q;
  // FIB: Q(s,a) = R(s,a) + γ Σ_o max_a' Σ_s' T(s,a,s') O(a,s',o) Q(s',a').
  std::vector<double> acc(static_cast<std::size_t>(O) * A, 0.0);
  std::vector<int> touched;
  std::vector<char> is_touched(static_cast<std::size_t>(O), 0);
  for (int it = 0; it < 2000; ++it) {
    double change = 0.0;
    Eigen::MatrixXd next(S, A);
    for (int a = 0; a < A; ++a) {
      const SparseMatrix& T = m.transition[a];
      const SparseMatrix& Om = m.observation[a];
      for (int s = 0; s < S; ++s) {
        touched.clear();
        for (SparseMatrix::InnerIterator t(T, s); t; ++t) {
          const int s2 = t.col();
          for (SparseMatrix::InnerIterator o(Om, s2); o; ++o) {
            const int ob = o.col();
            if (!is_touched[ob]) {
              is_touched[ob] = 1;
              touched.push_back(ob);
            }
            const double w = t.value() * o.value();
            double* row = &acc[static_cast<std::size_t>(ob) * A];
            for (int a2 = 0; a2 < A; ++a2) row[a2] += w * q(s2, a2);
          }
        }
        double sum = 0.0;
        for (int ob : touched) {
          double* row = &acc[static_cast<std::size_t>(ob) * A];
          double best = row[0];
          for (int a2 = 1; a2 < A; ++a2) best = std::max(best, row[a2]);
          sum += best;
          std::fill(row, row + A, 0.0);
          is_touched[ob] = 0;
        }
        next(s, a) = m.reward(s, a) + gamma * sum;
      }
    }
    change = (next - q).cwiseAbs().maxCoeff();
    // FIB iterates from an upper bound decrease monotonically; keep the pointwise minimum anyway
    // so round-off can never loosen the bound.
    q = q.cwiseMin(next);
    if (change < 1e-9 * scale || Clock::now() > deadline) break;
  }
  return q;
}

// --- The search ---------------------------------------------------------------------------------

class Search {
 public:
  Search(const Model& model, const SolverOptions& options, const ProgressCallback& progress)
      : m_(model),
        opt_(options),
        progress_(progress),
        updater_(model),
        start_time_(Clock::now()) {}

  Solution run() {
    const int A = m_.numActions();
    const Clock::time_point init_deadline =
        opt_.time_limit_s > 0 ? start_time_ + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(0.3 * opt_.time_limit_s))
                              : Clock::time_point::max();
    // Blind-policy vectors: node "always a", every observation loops back to itself.
    for (int a = 0; a < A; ++a) {
      AlphaVector alpha;
      alpha.values = blindValue(m_, a, init_deadline);
      alpha.action = a;
      alpha.successor.assign(static_cast<std::size_t>(std::max(1, m_.numObservations())), a);
      lb_.add(std::move(alpha));
    }
    ub_.emplace(m_, informedBound(m_, init_deadline));
    possible_.assign(static_cast<std::size_t>(A), std::vector<char>(static_cast<std::size_t>(std::max(1, m_.numObservations())), 0));
    for (int a = 0; a < A && !m_.isMdp(); ++a)
      for (int k = 0; k < m_.observation[a].outerSize(); ++k)
        for (SparseMatrix::InnerIterator it(m_.observation[a], k); it; ++it)
          if (it.value() > 0.0) possible_[a][it.col()] = 1;
    root_ = Belief::fromDense(m_.initial_belief);
    const double rrange = std::max(1e-12, m_.reward.maxCoeff() - m_.reward.minCoeff());
    max_depth_ = static_cast<int>(std::clamp(
        std::log(opt_.precision * (1.0 - m_.discount) / rrange) / std::log(m_.discount), 10.0, 2000.0));
    last_prune_size_ = lb_.activeCount();
    if (opt_.explore_beliefs > 0) collectExploreSet();

    Solution sol;
    recordLower();
    report(true);
    Termination why = Termination::kPrecision;
    double last_gap = std::numeric_limits<double>::infinity();
    int stalled = 0;
    while (true) {
      const double lower = lb_.value(root_);
      const double upper = std::min(ub_->value(root_), root_upper_);
      const double gap = upper - lower;
      if (gap <= opt_.precision) { why = Termination::kPrecision; break; }
      if (outOfTime()) { why = Termination::kTimeLimit; break; }
      if (outOfBackups()) { why = Termination::kBackupBudget; break; }
      if (gap >= last_gap - 1e-12 * std::max(1.0, std::abs(gap))) {
        if (++stalled > 5000) { why = Termination::kNoProgress; break; }
      } else {
        stalled = 0;
      }
      last_gap = gap;
      // A trial that cannot descend (every child already within the threshold) would repeat
      // forever: tighten the threshold until it can, and relax it again once the gap moves.
      trial_eps_ = std::max(opt_.precision, opt_.trial_gap_fraction * gap) * tighten_;
      max_reached_depth_ = 0;
      explore(root_, 0);
      sweepLower();
      tighten_ = max_reached_depth_ == 0 ? std::max(1e-6, 0.5 * tighten_) : std::min(1.0, 2.0 * tighten_);
      ++trials_;
      maybePrune();
      recordLower();
      report(false);
    }
    report(true);
    sol.summary.termination = why;
    sol.summary.lower_bound = lb_.value(root_);
    sol.summary.upper_bound = std::min(ub_->value(root_), root_upper_);
    sol.summary.time_s = elapsed();
    sol.summary.backups = backups_;
    sol.summary.trials = trials_;
    sol.summary.belief_points = ub_->size();
    sol.alphas = lb_.vectors();
    sol.alpha_record = lb_.ids();
    sol.records = lb_.records();
    sol.summary.alpha_vectors = sol.alphas.size();
    sol.summary.lower_history = std::move(history_);
    sol.start = root_;
    return sol;
  }

 private:
  struct Expansion {
    std::vector<std::vector<Branch>> per_action;
    std::vector<std::vector<double>> ub;  // upper bound of each branch, filled by upperQ
  };

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_time_).count(); }
  bool outOfTime() const { return opt_.time_limit_s > 0 && elapsed() >= opt_.time_limit_s; }
  bool outOfBackups() const { return opt_.max_backups > 0 && backups_ >= opt_.max_backups; }

  void recordLower() {
    double v = lb_.value(root_);
    if (history_.empty() || v > history_.back().second) history_.emplace_back(elapsed(), v);
  }

  void report(bool force) {
    if (!progress_) return;
    double t = elapsed();
    if (!force && t - last_report_ < opt_.progress_interval_s) return;
    last_report_ = t;
    SolverProgress p;
    p.time_s = t;
    p.lower = lb_.value(root_);
    p.upper = std::min(ub_->value(root_), root_upper_);
    p.alpha_vectors = lb_.activeCount();
    p.belief_points = ub_->size();
    p.backups = backups_;
    progress_(p);
  }

  void expandAll(const Belief& b, Expansion& ex) {
    ex.per_action.resize(static_cast<std::size_t>(m_.numActions()));
    for (int a = 0; a < m_.numActions(); ++a) updater_.expand(b, a, ex.per_action[a]);
  }

  // Q_upper(b, a) for every action; returns the best action.
  // Q_upper(b, a) for every action from the cached upper bounds of the branches (computed on first
  // use); returns the best action. Cached values stay valid upper bounds as the bound tightens.
  int upperQ(const Belief& b, Expansion& ex, std::vector<double>& q) {
    const int A = m_.numActions();
    if (ex.ub.empty()) {
      ex.ub.resize(static_cast<std::size_t>(A));
      for (int a = 0; a < A; ++a) {
        ex.ub[a].resize(ex.per_action[a].size());
        for (std::size_t k = 0; k < ex.per_action[a].size(); ++k) ex.ub[a][k] = ub_->value(ex.per_action[a][k].belief);
      }
    }
    q.assign(static_cast<std::size_t>(A), 0.0);
    int best = 0;
    for (int a = 0; a < A; ++a) {
      double v = 0.0;
      for (std::size_t i = 0; i < b.index.size(); ++i) v += b.prob[i] * m_.reward(b.index[i], a);
      double future = 0.0;
      for (std::size_t k = 0; k < ex.per_action[a].size(); ++k) future += ex.per_action[a][k].probability * ex.ub[a][k];
      q[a] = v + m_.discount * future;
      if (q[a] > q[best]) best = a;
    }
    return best;
  }

  // Beliefs reached from b0 by random actions and sampled observations (a walk restarts at b0
  // with probability 1 − γ per step): PBVI/Perseus's belief set. Deterministic (fixed seed).
  void collectExploreSet() {
    std::mt19937_64 rng(0x9e3779b97f4a7c15ull ^ opt_.seed);
    auto u01 = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    std::unordered_set<std::uint64_t> seen;
    Belief b = root_;
    std::vector<Branch> branches;
    const int target = opt_.explore_beliefs;
    for (int steps = 0; static_cast<int>(explore_.size()) < target && steps < 20 * target; ++steps) {
      if (outOfTime()) break;
      if (u01() > m_.discount) b = root_;
      const int a = static_cast<int>(rng() % static_cast<std::uint64_t>(m_.numActions()));
      updater_.expand(b, a, branches);
      if (branches.empty()) { b = root_; continue; }
      double u = u01(), acc = 0.0;
      std::size_t k = 0;
      for (; k + 1 < branches.size(); ++k) {
        acc += branches[k].probability;
        if (u < acc) break;
      }
      b = branches[k].belief;
      if (seen.insert(b.hash()).second) explore_.push_back(b);
    }
  }

  // Perseus: back up the beliefs of the stage's set (the explored beliefs and the upper bound's
  // points) in a shuffled order, skipping those a vector made earlier in the same stage already
  // improved; a new stage starts when every belief has been improved.
  bool perseusStep(Expansion& ex) {
    if (perseus_pos_ >= perseus_order_.size()) {
      stage_.clear();
      std::vector<const Belief*> points;
      ub_->collectBeliefs(points);
      for (const Belief& b : explore_) stage_.push_back(b);
      for (const Belief* b : points) stage_.push_back(*b);
      if (stage_.empty()) return false;
      perseus_order_.resize(stage_.size());
      explore_value_.resize(stage_.size());
      for (std::size_t i = 0; i < stage_.size(); ++i) {
        perseus_order_[i] = i;
        explore_value_[i] = lb_.value(stage_[i]);
      }
      std::mt19937_64 rng(0x51ed270b27e1a3c5ull + perseus_stage_++);
      for (std::size_t i = perseus_order_.size(); i > 1; --i) std::swap(perseus_order_[i - 1], perseus_order_[rng() % i]);
      perseus_stage_value_ = explore_value_;
      perseus_pos_ = 0;
    }
    while (perseus_pos_ < perseus_order_.size()) {
      const std::size_t i = perseus_order_[perseus_pos_++];
      if (explore_value_[i] > perseus_stage_value_[i]) continue;  // already improved this stage
      ex.ub.clear();
      expandAll(stage_[i], ex);
      const std::size_t before = lb_.activeCount();
      backupLower(stage_[i], ex);
      if (lb_.activeCount() > before) {
        const Vector& alpha = lb_.vectors().back().values;
        for (std::size_t j = 0; j < stage_.size(); ++j) explore_value_[j] = std::max(explore_value_[j], stage_[j].dot(alpha));
      }
      return true;
    }
    return true;
  }

  // Point-based backup of the lower bound at b; adds the new vector if it improves b.
  void backupLower(const Belief& b, const Expansion& ex) {
    const int A = m_.numActions();
    const int O = std::max(1, m_.numObservations());
    double best_value = -std::numeric_limits<double>::infinity();
    int best_action = 0;
    std::vector<int> best_succ, succ(static_cast<std::size_t>(O));
    for (int a = 0; a < A; ++a) {
      double v = 0.0;
      for (std::size_t i = 0; i < b.index.size(); ++i) v += b.prob[i] * m_.reward(b.index[i], a);
      std::fill(succ.begin(), succ.end(), -1);
      double future = 0.0;
      for (const Branch& br : ex.per_action[a]) {
        int arg = -1;
        future += br.probability * lb_.value(br.belief, &arg);
        succ[br.observation] = arg;
      }
      v += m_.discount * future;
      if (v > best_value) {
        best_value = v;
        best_action = a;
        best_succ = succ;
      }
    }
    ++backups_;
    if (best_value <= lb_.value(b) + 1e-12 * std::max(1.0, std::abs(best_value))) return;
    // An observation impossible from b may still occur from other states: continue with the
    // blind vector of the same action there (record id = action), a valid lower bound.
    std::vector<const double*> cont(static_cast<std::size_t>(O), nullptr);
    for (int o = 0; o < O; ++o) {
      if (!m_.isMdp() && !possible_[best_action][o]) continue;
      if (best_succ[o] < 0) best_succ[o] = best_action;
      cont[o] = lb_.alpha(best_succ[o]).values.data();
    }
    AlphaVector alpha;
    alpha.values = backupVector(m_, best_action, cont);
    alpha.action = best_action;
    alpha.successor = std::move(best_succ);
    alpha.witness = b;
    lb_.add(std::move(alpha));
  }

  void explore(const Belief& b, int depth) {
    if (outOfTime() || outOfBackups()) return;
    max_reached_depth_ = std::max(max_reached_depth_, depth);
    Expansion ex;
    expandAll(b, ex);
    std::vector<double> q;
    int a_star = upperQ(b, ex, q);
    const double upper_b = std::min(q[a_star], ub_->value(b));
    ub_->add(b, q[a_star]);
    if (depth == 0) root_upper_ = std::min(root_upper_, q[a_star]);
    const double threshold = trial_eps_ * std::pow(m_.discount, -depth);
    const double gap = upper_b - lb_.value(b);
    if (gap > threshold && depth < max_depth_) {
      const double child_threshold = threshold / m_.discount;
      int next = -1;
      double best_excess = 0.0;
      const auto& branches = ex.per_action[a_star];
      for (std::size_t k = 0; k < branches.size(); ++k) {
        double excess = branches[k].probability * (ex.ub[a_star][k] - lb_.value(branches[k].belief) - child_threshold);
        if (excess > best_excess) {
          best_excess = excess;
          next = static_cast<int>(k);
        }
      }
      if (next >= 0) {
        const int explored_action = a_star;
        explore(branches[next].belief, depth + 1);
        ex.ub[explored_action][next] = ub_->value(branches[next].belief);
        a_star = upperQ(b, ex, q);
        ub_->add(b, q[a_star]);
        if (depth == 0) root_upper_ = std::min(root_upper_, q[a_star]);
      }
    }
    backupLower(b, ex);
    report(false);
  }

  // Perseus-style sweep (Spaan & Vlassis 2005): back the lower bound up at the stored beliefs,
  // newest first. Far cheaper per belief than a trial's upper-bound work, it spreads lower-bound
  // improvements. Budgeted in backups (sweep_ratio sweep backups per trial backup), not seconds,
  // so runs stay deterministic.
  void sweepLower() {
    if (opt_.sweep_ratio <= 0.0) return;
    std::vector<const Belief*> beliefs;
    ub_->collectBeliefs(beliefs);
    Expansion ex;
    if (opt_.explore_beliefs > 0) {
      while (static_cast<double>(sweep_backups_) < opt_.sweep_ratio * static_cast<double>(backups_ - sweep_backups_)) {
        if (outOfTime() || outOfBackups()) return;
        if (!perseusStep(ex)) break;
        ++sweep_backups_;
      }
      return;
    }
    for (auto it = beliefs.rbegin(); it != beliefs.rend(); ++it) {
      if (static_cast<double>(sweep_backups_) >= opt_.sweep_ratio * static_cast<double>(backups_ - sweep_backups_)) break;
      if (outOfTime() || outOfBackups()) break;
      ex.ub.clear();
      expandAll(**it, ex);
      backupLower(**it, ex);
      ++sweep_backups_;
    }
  }

  void maybePrune() {
    if (static_cast<double>(lb_.activeCount()) < opt_.prune_growth * static_cast<double>(last_prune_size_) ||
        lb_.activeCount() < 50) {
      return;
    }
    std::vector<const Belief*> beliefs;
    beliefs.push_back(&root_);
    ub_->collectBeliefs(beliefs);
    // The beliefs the live vectors were made at: a vector survives while it is still the best at
    // its own witness (or at any point of the upper bound).
    for (const auto& a : lb_.vectors())
      if (!a.witness.empty()) beliefs.push_back(&a.witness);
    // Pruning costs |alphas|·|beliefs|: skip it when the last one, scaled, would run past the limit.
    const double work = static_cast<double>(lb_.activeCount()) * static_cast<double>(beliefs.size());
    if (opt_.time_limit_s > 0 && prune_seconds_per_work_ > 0 &&
        elapsed() + prune_seconds_per_work_ * work > opt_.time_limit_s) {
      return;
    }
    const double t = elapsed();
    lb_.pruneAgainst(beliefs, m_.numActions());
    prune_seconds_per_work_ = (elapsed() - t) / std::max(1.0, work);
    last_prune_size_ = lb_.activeCount();
  }

  const Model& m_;
  const SolverOptions& opt_;
  const ProgressCallback& progress_;
  BeliefUpdater updater_;
  Clock::time_point start_time_;
  LowerBound lb_;
  std::optional<UpperBound> ub_;
  std::vector<std::vector<char>> possible_;  // possible_[a][o]: some state can emit o after a
  Belief root_;
  double root_upper_ = std::numeric_limits<double>::infinity();
  double trial_eps_ = 0.0;
  double tighten_ = 1.0;
  int max_reached_depth_ = 0;
  int max_depth_ = 100;
  std::int64_t backups_ = 0;
  std::int64_t trials_ = 0;
  std::size_t last_prune_size_ = 0;
  double prune_seconds_per_work_ = 0.0;
  std::int64_t sweep_backups_ = 0;
  double last_report_ = -1e9;
  std::vector<Belief> explore_;
  std::vector<Belief> stage_;  // the current Perseus stage's beliefs
  std::vector<double> explore_value_, perseus_stage_value_;
  std::vector<std::size_t> perseus_order_;
  std::size_t perseus_pos_ = 0;
  std::uint64_t perseus_stage_ = 0;
  std::vector<std::pair<double, double>> history_;
};

}  // namespace

Expected<Solution> solve(const Model& model, const SolverOptions& options, const ProgressCallback& progress) {
  if (auto v = options.validate(); !v) return v.error();
  if (auto v = model.validate(); !v) return v.error();
  if (!(model.discount < 1.0)) {
    return Error{ErrorCode::kBadInput,
                 fmt::format("discount {}: the point-based solver needs a discount below 1", model.discount),
                 model.discount_where};
  }
  Search search(model, options, progress);
  return search.run();
}

}  // namespace mforge::pomdp
