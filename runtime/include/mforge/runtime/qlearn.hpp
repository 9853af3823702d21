// Q-learning assemblage selection (Martinson, Stoytchev & Arkin 2002; ALGORITHMS.md §4): the pure
// pieces of the QLEARN coordinator the Executor runs (docs/runtime.md "QLEARN"). The tables live in
// Program (QLearnEntry, QReinforcer, q_values), sized by compile(); nothing here allocates.
#pragma once

#include <cstdint>

#include "mforge/runtime/program.hpp"
#include "mforge/runtime/rng.hpp"

namespace mforge::runtime {

// Limits checked by compile() before it sizes a table.
constexpr int kQMaxTriggers = 16;
constexpr int kQMaxActions = 64;
constexpr long kQMaxEntries = 1L << 20;  // states * actions of one learner

// state = current assemblage + N_b * (trigger bitmask); bit i is trigger input i.
inline int qState(int action, int num_actions, std::uint32_t bits) {
  return action + num_actions * static_cast<int>(bits);
}

// The sum of the values of the reinforcers matching (state, action); kQAny matches anything.
double qReward(const QReinforcer* reinforcers, int n, int state, int action);

// The action with the largest value in `row` (the first one on ties).
int qGreedy(const double* row, int actions);
double qMax(const double* row, int actions);

// Watkins' update: Q(s,a) += alpha * (r + gamma * max_b Q(s',b) - Q(s,a)). `q` is the whole table.
void qWatkinsUpdate(double* q, int actions, int s, int a, double r, int s_next, double alpha, double gamma);

// A uniform double in [0, 1) (53 bits from two draws).
double qUniform01(Pcg32& rng);

// epsilon-greedy: with probability epsilon a uniformly random action, else the greedy one. Always draws
// the exploration variate (and the action variate only when exploring).
int qChoose(const double* row, int actions, double epsilon, Pcg32& rng);

// Fills n entries with U[1, 2).
void qInitTable(double* q, int n, Pcg32& rng);

}  // namespace mforge::runtime
