#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mforge/pomdp/io.hpp"
#include "rocksample.hpp"

namespace mforge::bench {
namespace {

namespace rs = rocksample;
using pomdp::Model;
using pomdp::SparseMatrix;

Model build(int n, int k) {
  auto m = makeRockSample(n, k);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
  return std::move(m).value();
}

// The only successor of s under a (T has one non-zero per row), or -1.
int successor(const Model& m, int a, int s) {
  int next = -1, count = 0;
  for (SparseMatrix::InnerIterator it(m.transition[a], s); it; ++it) {
    next = it.col();
    ++count;
    EXPECT_DOUBLE_EQ(it.value(), 1.0);
  }
  EXPECT_EQ(count, 1);
  return next;
}

double obsProb(const Model& m, int a, int s2, int o) { return m.observation[a].coeff(s2, o); }

TEST(RockSample, CountsFor44And78) {
  Model m44 = build(4, 4);
  EXPECT_EQ(m44.numStates(), 257);
  EXPECT_EQ(m44.numActions(), 9);
  EXPECT_EQ(m44.numObservations(), 3);

  Model m78 = build(7, 8);
  EXPECT_EQ(m78.numStates(), 12545);
  EXPECT_EQ(m78.numActions(), 13);
  EXPECT_EQ(m78.numObservations(), 3);
  EXPECT_EQ(m78.actions, (std::vector<std::string>{"north", "south", "east", "west", "sample", "check1", "check2",
                                                   "check3", "check4", "check5", "check6", "check7", "check8"}));
  EXPECT_EQ(m78.observations, (std::vector<std::string>{"none", "good", "bad"}));
  EXPECT_EQ(m78.states.back(), "terminal");
  EXPECT_EQ(m78.states[rockSampleState(7, 8, 0, 3, 0b10000001)], "s0_3_10000001");
  EXPECT_DOUBLE_EQ(m78.discount, 0.95);
}

TEST(RockSample, EveryPublishedLayoutValidatesAndStaysSparse) {
  const std::vector<std::pair<int, int>> sizes = {{4, 4}, {5, 5}, {5, 7}, {7, 8}, {10, 10}, {11, 11}};
  for (auto [n, k] : sizes) {
    SCOPED_TRACE(::testing::Message() << "RockSample[" << n << "," << k << "]");
    Model m = build(n, k);
    ASSERT_EQ(m.numStates(), n * n * (1 << k) + 1);
    ASSERT_EQ(m.numActions(), 5 + k);
    auto v = m.validate(1e-12);
    EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.error().message);
    EXPECT_TRUE(m.full_reward.stateActionOnly());
    for (int a = 0; a < m.numActions(); ++a) {
      EXPECT_EQ(m.transition[a].nonZeros(), m.numStates());  // exactly one successor per state
      EXPECT_LE(m.observation[a].nonZeros(), 2 * m.numStates());
      for (int s = 0; s < m.numStates(); ++s) EXPECT_LE(m.observation[a].row(s).nonZeros(), 2);
    }
  }
}

TEST(RockSample, EastFromLastColumnExitsWithTen) {
  Model m = build(7, 8);
  const int terminal = rockSampleTerminal(7, 8);
  for (int y = 0; y < 7; ++y) {
    for (std::uint32_t r : {0u, 0b10110010u, 0xFFu}) {
      const int s = rockSampleState(7, 8, 6, y, r);
      EXPECT_EQ(successor(m, rs::kEast, s), terminal);
      EXPECT_DOUBLE_EQ(m.reward(s, rs::kEast), 10.0);
    }
  }
  // Elsewhere east just moves.
  const int s = rockSampleState(7, 8, 5, 2, 0b1u);
  EXPECT_EQ(successor(m, rs::kEast, s), rockSampleState(7, 8, 6, 2, 0b1u));
  EXPECT_DOUBLE_EQ(m.reward(s, rs::kEast), 0.0);
}

TEST(RockSample, TerminalIsAbsorbingAndSilent) {
  Model m = build(4, 4);
  const int terminal = rockSampleTerminal(4, 4);
  for (int a = 0; a < m.numActions(); ++a) {
    EXPECT_EQ(successor(m, a, terminal), terminal);
    EXPECT_DOUBLE_EQ(m.reward(terminal, a), 0.0);
    EXPECT_DOUBLE_EQ(obsProb(m, a, terminal, rs::kObsNone), 1.0);
  }
  EXPECT_DOUBLE_EQ(m.initial_belief[terminal], 0.0);
}

TEST(RockSample, WallBumpsStayPutAtNoCost) {
  Model m = build(7, 8);
  const std::uint32_t r = 0b01011010u;
  const struct {
    int a, x, y;
  } bumps[] = {{rs::kNorth, 3, 6}, {rs::kSouth, 3, 0}, {rs::kWest, 0, 3}, {rs::kNorth, 0, 6}, {rs::kWest, 0, 0}};
  for (const auto& b : bumps) {
    const int s = rockSampleState(7, 8, b.x, b.y, r);
    EXPECT_EQ(successor(m, b.a, s), s) << m.actions[b.a] << " at (" << b.x << "," << b.y << ")";
    EXPECT_DOUBLE_EQ(m.reward(s, b.a), 0.0);
  }
  // Ordinary moves: north is y+1, south y-1, west x-1; rocks unchanged; observation `none`.
  const int s = rockSampleState(7, 8, 3, 3, r);
  EXPECT_EQ(successor(m, rs::kNorth, s), rockSampleState(7, 8, 3, 4, r));
  EXPECT_EQ(successor(m, rs::kSouth, s), rockSampleState(7, 8, 3, 2, r));
  EXPECT_EQ(successor(m, rs::kWest, s), rockSampleState(7, 8, 2, 3, r));
  for (int a : {rs::kNorth, rs::kSouth, rs::kEast, rs::kWest, rs::kSample}) {
    EXPECT_DOUBLE_EQ(obsProb(m, a, s, rs::kObsNone), 1.0);
  }
}

TEST(RockSample, SamplingGoodRockPaysAndSpoilsIt) {
  Model m = build(7, 8);
  const int k = 8;
  // Rock 3 (index 2) of [7,8] is at (3, 1).
  const std::uint32_t good = 0b00100000u;
  ASSERT_EQ(good, rockMask(k, 2));
  const int s_good = rockSampleState(7, k, 3, 1, good | 0b1u);
  const int s_after = rockSampleState(7, k, 3, 1, 0b1u);
  EXPECT_EQ(successor(m, rs::kSample, s_good), s_after);
  EXPECT_DOUBLE_EQ(m.reward(s_good, rs::kSample), 10.0);
  // Now bad: sampling again costs 10 and changes nothing.
  EXPECT_EQ(successor(m, rs::kSample, s_after), s_after);
  EXPECT_DOUBLE_EQ(m.reward(s_after, rs::kSample), -10.0);
  // No rock at (4, 4): -10, stay put.
  const int s_empty = rockSampleState(7, k, 4, 4, 0xFFu);
  EXPECT_EQ(successor(m, rs::kSample, s_empty), s_empty);
  EXPECT_DOUBLE_EQ(m.reward(s_empty, rs::kSample), -10.0);
}

TEST(RockSample, CheckAccuracyFallsWithDistance) {
  EXPECT_DOUBLE_EQ(checkAccuracy(0.0), 1.0);
  EXPECT_DOUBLE_EQ(checkAccuracy(20.0), 0.75);
  double previous = 1.0;
  for (double d = 0.5; d < 100.0; d += 0.5) {
    const double eta = checkAccuracy(d);
    EXPECT_LT(eta, previous);
    EXPECT_GT(eta, 0.5);
    previous = eta;
  }

  Model m = build(7, 8);
  const int k = 8, check1 = rs::kCheck1;  // rock 1 is at (2, 0)
  const std::uint32_t good = rockMask(k, 0);
  // At the rock: always right.
  EXPECT_DOUBLE_EQ(obsProb(m, check1, rockSampleState(7, k, 2, 0, good), rs::kObsGood), 1.0);
  EXPECT_EQ(m.observation[check1].row(rockSampleState(7, k, 2, 0, good)).nonZeros(), 1);
  EXPECT_DOUBLE_EQ(obsProb(m, check1, rockSampleState(7, k, 2, 0, 0), rs::kObsBad), 1.0);
  // Farther away: less accurate, good and bad symmetric, checking does not move.
  double previous_right = 1.0;
  for (int x = 3; x < 7; ++x) {
    const int s_good = rockSampleState(7, k, x, 0, good), s_bad = rockSampleState(7, k, x, 0, 0);
    const double right = obsProb(m, check1, s_good, rs::kObsGood);
    EXPECT_DOUBLE_EQ(right, checkAccuracy(x - 2.0));
    EXPECT_LT(right, previous_right);
    EXPECT_DOUBLE_EQ(obsProb(m, check1, s_good, rs::kObsBad), 1.0 - right);
    EXPECT_DOUBLE_EQ(obsProb(m, check1, s_bad, rs::kObsBad), right);
    EXPECT_DOUBLE_EQ(obsProb(m, check1, s_bad, rs::kObsNone), 0.0);
    EXPECT_EQ(successor(m, check1, s_good), s_good);
    EXPECT_DOUBLE_EQ(m.reward(s_good, check1), 0.0);
    previous_right = right;
  }
  // Euclidean distance: from (5, 4) to rock 1 at (2, 0) is 5.
  EXPECT_DOUBLE_EQ(obsProb(m, check1, rockSampleState(7, k, 5, 4, good), rs::kObsGood), checkAccuracy(5.0));
}

TEST(RockSample, StartBeliefIsUniformOverRocksAtStartCell) {
  for (auto [n, k] : std::vector<std::pair<int, int>>{{4, 4}, {7, 8}}) {
    Model m = build(n, k);
    int nonzeros = 0;
    for (int s = 0; s < m.numStates(); ++s) {
      if (m.initial_belief[s] != 0.0) ++nonzeros;
    }
    EXPECT_EQ(nonzeros, 1 << k);
    for (std::uint32_t r = 0; r < (1u << k); ++r) {
      EXPECT_DOUBLE_EQ(m.initial_belief[rockSampleState(n, k, 0, n / 2, r)], 1.0 / (1 << k));
    }
  }
}

TEST(RockSample, PublishedLayoutsMatchTheLiterature) {
  auto l44 = publishedRockSampleLayout(4, 4);
  ASSERT_TRUE(l44.ok());
  EXPECT_EQ(l44->rocks, (std::vector<GridCell>{{3, 1}, {2, 1}, {1, 3}, {1, 0}}));
  EXPECT_EQ(l44->start, (GridCell{0, 2}));
  auto l78 = publishedRockSampleLayout(7, 8);
  ASSERT_TRUE(l78.ok());
  EXPECT_EQ(l78->rocks, (std::vector<GridCell>{{2, 0}, {0, 1}, {3, 1}, {6, 3}, {2, 4}, {3, 4}, {5, 5}, {1, 6}}));
  EXPECT_EQ(l78->start, (GridCell{0, 3}));
  EXPECT_DOUBLE_EQ(l78->half_efficiency_distance, 20.0);
}

TEST(RockSample, RejectsUnknownLayoutsAndBadSizes) {
  for (auto [n, k] : std::vector<std::pair<int, int>>{{6, 6}, {7, 7}, {0, 4}, {-3, 2}, {4, -1}, {100, 4}, {4, 99}}) {
    auto m = makeRockSample(n, k);
    ASSERT_FALSE(m.ok()) << n << "," << k;
    EXPECT_EQ(m.error().code, ErrorCode::kUsage);
  }
  EXPECT_NE(makeRockSample(6, 6).error().message.find("no published RockSample[6,6]"), std::string::npos);

  RockSampleSpec clash{4, {{1, 1}, {1, 1}}, {0, 2}};
  ASSERT_FALSE(makeRockSample(clash).ok());
  RockSampleSpec off_grid{4, {{4, 1}}, {0, 2}};
  ASSERT_FALSE(makeRockSample(off_grid).ok());
  RockSampleSpec bad_start{4, {{1, 1}}, {0, 4}};
  ASSERT_FALSE(makeRockSample(bad_start).ok());
}

TEST(RockSample, CustomSpecWithoutRocks) {
  // k = 0: a plain corridor to the exit; still a valid POMDP.
  RockSampleSpec spec{3, {}, {0, 1}};
  auto m = makeRockSample(spec);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->numStates(), 10);
  EXPECT_EQ(m->numActions(), 5);
  EXPECT_TRUE(m->validate().ok());
  EXPECT_EQ(m->states[rockSampleState(3, 0, 2, 1, 0)], "s2_1");
}

TEST(RockSample, CassandraRoundTrip) {
  // What rocksample_gen writes reads back as the same model.
  for (auto [n, k] : std::vector<std::pair<int, int>>{{4, 4}, {5, 5}}) {
    Model m = build(n, k);
    const std::string text = pomdp::writeCassandra(m);
    auto back = pomdp::readCassandra(text, "rocksample.POMDP");
    ASSERT_TRUE(back.ok()) << back.error().str();
    EXPECT_TRUE(pomdp::approxEqual(m, *back, 0.0));
    EXPECT_TRUE(back->validate().ok());
  }
}

}  // namespace
}  // namespace mforge::bench
