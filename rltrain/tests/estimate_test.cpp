// MDPs estimated from QLEARN transitions (estimate.hpp): exact counts on a hand-made replay, the
// state names, unvisited pairs, the start distribution and the errors; a Monte Carlo oracle (a
// known MDP sampled with a fixed seed must be recovered within its sampling error, and solve to the
// true MDP's policy); and the Cassandra round trip of the estimated model.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "mforge/pomdp/io.hpp"
#include "mforge/rltrain/estimate.hpp"
#include "mforge/rltrain/solve.hpp"

namespace mforge::rltrain {
namespace {

const SourceLocation kWhere{"logs.jsonl", 1, 1};

// A learner with `assemblages` and `triggers` (QLEARN's state space: N_b · 2^triggers states).
sim::QTable learner(std::string robot, std::vector<std::string> assemblages, std::vector<std::string> triggers,
                    int index = 0) {
  sim::QTable t;
  t.robot = std::move(robot);
  t.learner = index;
  t.actions = static_cast<int>(assemblages.size());
  t.states = t.actions << triggers.size();
  t.assemblages = std::move(assemblages);
  t.triggers = std::move(triggers);
  return t;
}

double entry(const Mdp& m, int a, int s, int s2) { return m.transition[static_cast<std::size_t>(a)].coeff(s, s2); }

TEST(MdpEstimate, CountsAndMeansOfAHandMadeReplay) {
  QReplay r;
  r.logs = 2;
  r.tables.push_back(learner("R", {"Wait", "Go"}, {"Near"}));  // 4 states
  r.log_gamma = {0.9};
  // (s, a) = (0, Go): to 1 twice (rewards 1, 3), to 3 once (reward 5). (1, Wait): to 2 (reward -2).
  r.transitions = {{0, 0, 1, 1, 1.0}, {0, 0, 1, 3, 5.0}, {0, 0, 1, 1, 3.0}, {0, 1, 0, 2, -2.0}};
  r.starts = {{0, 0}, {0, 0}};
  MdpEstimateOptions o;
  o.unvisited_reward = -7.0;
  auto e = estimateMdp(r, o, kWhere);
  ASSERT_TRUE(e.ok()) << e.error().str();
  const Mdp& m = e->mdp;
  ASSERT_EQ(m.numStates(), 4);
  ASSERT_EQ(m.numActions(), 2);
  EXPECT_EQ(m.states, (std::vector<std::string>{"Wait", "Go", "Wait-Near", "Go-Near"}));
  EXPECT_EQ(m.actions, (std::vector<std::string>{"Wait", "Go"}));
  EXPECT_EQ(m.discount, 0.9);
  EXPECT_DOUBLE_EQ(entry(m, 1, 0, 1), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(entry(m, 1, 0, 3), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(m.reward(0, 1), 3.0);  // (1 + 5 + 3) / 3
  EXPECT_DOUBLE_EQ(entry(m, 0, 1, 2), 1.0);
  EXPECT_DOUBLE_EQ(m.reward(1, 0), -2.0);
  // Unvisited pairs: a self-loop with the given reward.
  EXPECT_DOUBLE_EQ(entry(m, 0, 0, 0), 1.0);
  EXPECT_DOUBLE_EQ(m.reward(0, 0), -7.0);
  EXPECT_DOUBLE_EQ(entry(m, 1, 3, 3), 1.0);
  EXPECT_DOUBLE_EQ(m.reward(3, 1), -7.0);
  EXPECT_EQ(e->transitions, 4);
  EXPECT_EQ(e->visited_pairs, 2);
  EXPECT_EQ(e->visited_states, 2);
  EXPECT_EQ(e->pair_count[0 * 2 + 1], 3);
  // Both runs started in state 0.
  EXPECT_EQ(e->starts, 2);
  EXPECT_DOUBLE_EQ(m.start[0], 1.0);
  EXPECT_TRUE(m.validate().ok());
  // --gamma replaces the logs' discount.
  o.gamma = 0.5;
  EXPECT_EQ(estimateMdp(r, o, kWhere)->mdp.discount, 0.5);
}

TEST(MdpEstimate, NamesTellRepeatedMembersApart) {
  sim::QTable t = learner("R", {"GoTo", "GoTo", "Stop"}, {"Near", "AtGoal", "Near"});
  EXPECT_EQ(qStateName(t, 0), "GoTo_0");
  EXPECT_EQ(qStateName(t, 2), "Stop");
  EXPECT_EQ(qStateName(t, 1 + 3 * 0b101), "GoTo_1-Near_0-Near_2");
  EXPECT_EQ(qStateName(t, 2 + 3 * 0b010), "Stop-AtGoal");
}

TEST(MdpEstimate, PicksTheLearnerAndRefusesWhatItCannotEstimate) {
  QReplay r;
  r.tables.push_back(learner("A", {"x", "y"}, {}));
  r.tables.push_back(learner("B", {"x", "y"}, {}));
  r.log_gamma = {0.8, 0.8};
  r.transitions = {{1, 0, 1, 1, 2.0}};
  MdpEstimateOptions o;
  auto two = estimateMdp(r, o, kWhere);
  ASSERT_FALSE(two.ok());
  EXPECT_EQ(two.error().code, ErrorCode::kBadInput);
  EXPECT_NE(two.error().message.find("choose one with --robot"), std::string::npos) << two.error().message;
  EXPECT_EQ(two.error().where.file, "logs.jsonl");
  o.robot = "A";  // a learner without transitions
  auto none = estimateMdp(r, o, kWhere);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("no transitions"), std::string::npos) << none.error().message;
  o.robot = "B";
  auto b = estimateMdp(r, o, kWhere);
  ASSERT_TRUE(b.ok()) << b.error().str();
  EXPECT_EQ(b->robot, "B");
  // No start decisions recorded: uniform start.
  EXPECT_DOUBLE_EQ(b->mdp.start[0], 0.5);
  o.learner = 1;
  EXPECT_FALSE(estimateMdp(r, o, kWhere).ok());
  o.learner = 0;
  o.max_state_actions = 3;  // 2 states x 2 actions is more
  auto big = estimateMdp(r, o, kWhere);
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.error().code, ErrorCode::kBadInput);
  o.max_state_actions = 1 << 20;
  o.gamma = 1.0;
  EXPECT_EQ(estimateMdp(r, o, kWhere).error().code, ErrorCode::kUsage);
  o.gamma = -1.0;
  r.log_gamma = {0.8, 1.0};  // the logs' discount cannot be solved
  EXPECT_EQ(estimateMdp(r, o, kWhere).error().code, ErrorCode::kBadInput);
  r.log_gamma = {0.8, 0.8};
  r.transitions.push_back({1, 5, 0, 0, 1.0});  // a state outside the learner
  EXPECT_EQ(estimateMdp(r, o, kWhere).error().code, ErrorCode::kBadInput);
}

// The oracle: a random MDP, sampled for many steps under uniformly random actions. Every estimated
// probability must lie within 5 standard errors of the true one, every mean reward within 5 of its
// noise's, and the estimated MDP must solve to the true MDP's optimal policy where that policy wins
// by a clear margin; VI and PI must agree on the estimate.
TEST(MdpEstimate, RecoversASampledMdpWithinItsSamplingError) {
  constexpr int kStates = 6, kActions = 3;
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<std::vector<double>>> T(kActions, std::vector<std::vector<double>>(kStates));
  std::vector<std::vector<double>> R(kStates, std::vector<double>(kActions));
  for (int a = 0; a < kActions; ++a) {
    for (int s = 0; s < kStates; ++s) {
      std::vector<double>& row = T[static_cast<std::size_t>(a)][static_cast<std::size_t>(s)];
      row.assign(kStates, 0.0);
      double sum = 0.0;
      for (int k = 0; k < 3; ++k) {  // three successors of random weight
        const int to = static_cast<int>(u(rng) * kStates) % kStates;
        const double w = 0.2 + u(rng);
        row[static_cast<std::size_t>(to)] += w;
        sum += w;
      }
      for (double& p : row) p /= sum;
      R[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)] = 10.0 * u(rng) - 5.0;
    }
  }
  // The truth as an Mdp, for its optimal policy.
  Mdp truth;
  for (int s = 0; s < kStates; ++s) truth.states.push_back("s" + std::to_string(s));
  for (int a = 0; a < kActions; ++a) truth.actions.push_back("a" + std::to_string(a));
  truth.discount = 0.9;
  truth.reward.resize(kStates, kActions);
  for (int a = 0; a < kActions; ++a) {
    SparseMatrix m(kStates, kStates);
    std::vector<Eigen::Triplet<double, int>> e;
    for (int s = 0; s < kStates; ++s) {
      truth.reward(s, a) = R[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)];
      for (int k = 0; k < kStates; ++k) {
        const double p = T[static_cast<std::size_t>(a)][static_cast<std::size_t>(s)][static_cast<std::size_t>(k)];
        if (p > 0.0) e.emplace_back(s, k, p);
      }
    }
    m.setFromTriplets(e.begin(), e.end());
    truth.transition.push_back(m);
  }
  truth.start = Vector::Constant(kStates, 1.0 / kStates);
  ASSERT_TRUE(truth.validate().ok());

  // Sample: uniform actions, reward = R(s, a) + U(-1, 1) noise (standard deviation 1/sqrt(3)).
  QReplay r;
  r.tables.push_back(learner("R", {"a0", "a1", "a2"}, {"t"}));  // 6 states
  r.log_gamma = {0.9};
  constexpr int kSteps = 300000;
  int s = 0;
  r.starts = {{0, 0}};
  for (int i = 0; i < kSteps; ++i) {
    const int a = static_cast<int>(u(rng) * kActions) % kActions;
    const auto& row = T[static_cast<std::size_t>(a)][static_cast<std::size_t>(s)];
    double x = u(rng);
    int to = kStates - 1;
    for (int k = 0; k < kStates; ++k) {
      x -= row[static_cast<std::size_t>(k)];
      if (x < 0.0) {
        to = k;
        break;
      }
    }
    const double reward = R[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)] + (2.0 * u(rng) - 1.0);
    r.transitions.push_back({0, static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(a),
                             static_cast<std::uint32_t>(to), reward});
    s = to;
  }
  auto e = estimateMdp(r, MdpEstimateOptions{}, kWhere);
  ASSERT_TRUE(e.ok()) << e.error().str();
  ASSERT_EQ(e->visited_pairs, kStates * kActions);
  const Mdp& m = e->mdp;
  for (int a = 0; a < kActions; ++a) {
    for (int i = 0; i < kStates; ++i) {
      const double n = static_cast<double>(e->pair_count[static_cast<std::size_t>(i * kActions + a)]);
      ASSERT_GT(n, 1000.0);
      for (int k = 0; k < kStates; ++k) {
        const double p = T[static_cast<std::size_t>(a)][static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
        const double sigma = std::sqrt(std::max(p * (1.0 - p), 1e-12) / n);
        EXPECT_NEAR(entry(m, a, i, k), p, 5.0 * sigma + 1e-12) << "a" << a << " s" << i << " -> s" << k;
      }
      EXPECT_NEAR(m.reward(i, a), R[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)],
                  5.0 / std::sqrt(3.0 * n));
    }
  }
  auto vi = valueIteration(m);
  auto pi = policyIteration(m);
  auto best = policyIteration(truth);
  ASSERT_TRUE(vi.ok() && pi.ok() && best.ok());
  EXPECT_EQ(vi->policy, pi->policy);
  for (int i = 0; i < kStates; ++i) EXPECT_NEAR(vi->values[i], pi->values[i], 1e-6);
  int compared = 0;
  for (int i = 0; i < kStates; ++i) {
    // The true optimal action's margin over the runner-up.
    const int a_star = best->policy[static_cast<std::size_t>(i)];
    double margin = 1e300;
    for (int a = 0; a < kActions; ++a)
      if (a != a_star) margin = std::min(margin, qValue(truth, best->values, i, a_star) - qValue(truth, best->values, i, a));
    if (margin < 0.5) continue;
    ++compared;
    EXPECT_EQ(pi->policy[static_cast<std::size_t>(i)], a_star) << "state " << i << ", margin " << margin;
    EXPECT_NEAR(pi->values[i], best->values[i], 0.05 * (1.0 + std::fabs(best->values[i])));
  }
  EXPECT_GE(compared, 3);
}

TEST(MdpEstimate, WrittenAsCassandraItReadsBackAsTheSameMdp) {
  QReplay r;
  r.tables.push_back(learner("R", {"Wait", "Go"}, {"Near", "Far"}));
  r.log_gamma = {0.75};
  r.transitions = {{0, 0, 1, 5, 1.5}, {0, 5, 0, 2, -0.25}, {0, 2, 1, 0, 4.0}, {0, 0, 1, 2, 0.5}};
  r.starts = {{0, 0}, {0, 2}, {0, 2}};
  MdpEstimateOptions o;
  o.unvisited_reward = -1.0;
  auto e = estimateMdp(r, o, kWhere);
  ASSERT_TRUE(e.ok()) << e.error().str();
  const std::string text = pomdp::writeCassandra(mdpAsModel(e->mdp));
  auto back = readMdpText(text, "estimated.mdp");
  ASSERT_TRUE(back.ok()) << back.error().str() << "\n" << text;
  const Mdp& a = e->mdp;
  const Mdp& b = *back;
  EXPECT_EQ(b.states, a.states);  // "Go-Near-Far" and the like are Cassandra names
  EXPECT_EQ(b.actions, a.actions);
  EXPECT_EQ(b.discount, a.discount);
  EXPECT_EQ(b.start, a.start);
  EXPECT_EQ(b.reward, a.reward);
  for (int k = 0; k < a.numActions(); ++k)
    EXPECT_EQ(Eigen::MatrixXd(b.transition[static_cast<std::size_t>(k)]),
              Eigen::MatrixXd(a.transition[static_cast<std::size_t>(k)]));
}

}  // namespace
}  // namespace mforge::rltrain
