// An anytime point-based POMDP solver of the HSVI/SARSOP family.
//
// Lower bound: a set of alpha vectors, initialised with the exact values of the blind policies
// ("always do a") and improved by point-based backups. Upper bound: the fast informed bound (FIB,
// Hauskrecht 2000) as corner values plus sawtooth interpolation over belief points (Hauskrecht 2000;
// Smith & Simmons 2005). Beliefs are explored by HSVI2's heuristic depth-first trials from b0
// (action with the best upper bound, observation with the largest weighted excess gap).
//
// Every alpha vector remembers how it was made: the action and, per observation, the alpha vector
// the backup chose. Those records are a closed controller whose exact value is at least the lower
// bound (policy_graph.hpp builds it). Everything is sparse: no |S|×|S| dense structure is formed.
//
// Contract: Options in (validate() first), Summary out; deterministic for the same model and
// options as long as the run stops on precision or the backup budget (not the wall-clock limit).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mforge/pomdp/belief.hpp"
#include "mforge/pomdp/model.hpp"
#include "mforge/support/error.hpp"

namespace mforge::pomdp {

struct AlphaVector {
  Vector values;               // over all states
  int action = 0;
  std::vector<int> successor;  // per observation: the record (see ControllerRecord) the backup chose
  Belief witness;              // the belief at which the backup made it
};

// What one backup decided: its action and, per observation, the record of the vector it continued
// with (-1: the observation cannot occur after this action). Records outlive pruned vectors, so the
// records reachable from a vector form a controller whose value is at least that vector.
struct ControllerRecord {
  int action = 0;
  std::vector<int> successor;
};

struct SolverOptions {
  double precision = 1e-3;       // stop once upper − lower ≤ precision at b0
  double time_limit_s = 60.0;    // 0 = no limit
  std::int64_t max_backups = 0;  // lower-bound backups; 0 = no limit. Reproducible on any machine.
  std::uint64_t seed = 0;        // seeds the exploration walk (explore_beliefs); same seed, same run
  double progress_interval_s = 0.25;
  // Trials stop at a belief once its gap is below max(precision, trial_gap_fraction·root gap)·γ^−depth.
  double trial_gap_fraction = 0.5;
  // Belief-based pruning of the lower bound runs when the alpha set has grown by this factor.
  double prune_growth = 1.25;
  // Lower-bound sweeps over the stored beliefs: at most this many sweep backups per trial backup
  // (0 = pure HSVI trials).
  double sweep_ratio = 6.0;
  // Perseus stages (Spaan & Vlassis 2005) over a fixed set of this many beliefs reached from b0 by
  // random exploration share the sweep budget with the upper bound's points (0 = none).
  int explore_beliefs = 2000;

  Expected<void> validate() const;
};

enum class Termination { kPrecision, kTimeLimit, kBackupBudget, kNoProgress };
const char* toString(Termination t);

struct SolverProgress {
  double time_s = 0.0;
  double lower = 0.0;
  double upper = 0.0;
  std::size_t alpha_vectors = 0;
  std::size_t belief_points = 0;
  std::int64_t backups = 0;
};

struct SolverSummary {
  Termination termination = Termination::kPrecision;
  double lower_bound = 0.0;
  double upper_bound = 0.0;
  double time_s = 0.0;
  std::int64_t backups = 0;
  std::int64_t trials = 0;
  std::size_t alpha_vectors = 0;
  std::size_t belief_points = 0;
  // Every improvement of the lower bound at b0, as (time, value): for "time to within 1%".
  std::vector<std::pair<double, double>> lower_history;
};

struct Solution {
  std::vector<AlphaVector> alphas;        // the lower bound (live vectors)
  std::vector<int> alpha_record;          // record of each live vector
  std::vector<ControllerRecord> records;  // every vector ever made; successors index this list
  Belief start;                           // b0
  SolverSummary summary;
};

using ProgressCallback = std::function<void(const SolverProgress&)>;

Expected<Solution> solve(const Model& model, const SolverOptions& options, const ProgressCallback& progress = {});

// Lower-bound value max_k α_k·b and the index of the maximising vector.
double lowerValue(const std::vector<AlphaVector>& alphas, const Belief& b, int* best = nullptr);

}  // namespace mforge::pomdp
