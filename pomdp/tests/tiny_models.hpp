// Small models built in code (no parser involved), for solver and evaluation tests.
#pragma once

#include <vector>

#include <Eigen/SparseCore>

#include "mforge/pomdp/model.hpp"

namespace mforge::pomdp::testing {

inline SparseMatrix denseToSparse(const std::vector<std::vector<double>>& rows) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < static_cast<int>(rows.size()); ++i)
    for (int j = 0; j < static_cast<int>(rows[i].size()); ++j)
      if (rows[i][j] != 0.0) t.emplace_back(i, j, rows[i][j]);
  SparseMatrix m(static_cast<int>(rows.size()), static_cast<int>(rows.empty() ? 0 : rows[0].size()));
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

// Kaelbling, Littman & Cassandra's tiger: listen costs 1 (85% accurate), opening the tiger's door
// costs 100, the other door pays 10; opening resets the problem.
inline Model tiger(double discount = 0.95) {
  Model m;
  m.states = {"tiger-left", "tiger-right"};
  m.actions = {"listen", "open-left", "open-right"};
  m.observations = {"tiger-left", "tiger-right"};
  m.discount = discount;
  m.transition = {denseToSparse({{1, 0}, {0, 1}}), denseToSparse({{0.5, 0.5}, {0.5, 0.5}}),
                  denseToSparse({{0.5, 0.5}, {0.5, 0.5}})};
  m.observation = {denseToSparse({{0.85, 0.15}, {0.15, 0.85}}), denseToSparse({{0.5, 0.5}, {0.5, 0.5}}),
                   denseToSparse({{0.5, 0.5}, {0.5, 0.5}})};
  m.full_reward = RewardFunction(
      {{0, kAny, kAny, kAny, -1.0}, {1, 0, kAny, kAny, -100.0}, {1, 1, kAny, kAny, 10.0},
       {2, 0, kAny, kAny, 10.0}, {2, 1, kAny, kAny, -100.0}},
      2, 3);
  m.initial_belief = Eigen::VectorXd::Constant(2, 0.5);
  m.computeExpectedReward();
  return m;
}

// A random model with sparse rows, for property tests. Deterministic in `seed`.
Model randomModel(int states, int actions, int observations, unsigned seed, double discount = 0.9);

}  // namespace mforge::pomdp::testing
