// RockSample[n,k] (Smith & Simmons, "Heuristic Search Value Iteration for POMDPs", UAI 2004) built
// directly as a sparse pomdp::Model, so benchmarks do not depend on third-party model files.
//
// An n x n grid with k rocks at fixed cells, each good or bad. The robot starts at (0, n/2) knowing
// its position but not the rocks: b0 is uniform over the 2^k rock states at the start cell. Actions,
// in this order: north (y+1), south (y-1), east (x+1), west (x-1), sample, check1 .. checkk.
// Observations: none, good, bad. Moves and sample observe `none`; check_i reads rock i correctly with
// probability eta(d) = (1 + 2^(-d/d0)) / 2, d the Euclidean distance to the rock, d0 = 20.
// Rewards: east from x = n-1 pays +10 and enters the absorbing `terminal` state; sampling a good rock
// pays +10 and makes it bad; sampling a bad rock or an empty cell costs 10; any other move into a
// wall leaves the robot in place at no cost. Discount 0.95. |S| = n^2 2^k + 1.
//
// bench/README.md lists where each layout comes from and how this model differs from zmdp's
// RockSample_*.pomdp and SARSOP's RockSample_7_8.pomdpx.
#pragma once

#include <cstdint>
#include <vector>

#include "mforge/pomdp/model.hpp"
#include "mforge/support/error.hpp"

namespace mforge::bench {

struct GridCell {
  int x = 0;  // column, east is +x
  int y = 0;  // row, north is +y
  friend bool operator==(const GridCell&, const GridCell&) = default;
};

// One RockSample instance. publishedRockSampleLayout() gives the literature's; tests may build others.
struct RockSampleSpec {
  int n = 0;
  std::vector<GridCell> rocks;  // rock i (0-based) is `check{i+1}` in action names
  GridCell start;
  double half_efficiency_distance = 20.0;  // d0 in eta(d)
};

// Action and observation indices of every RockSample model: check_i (1-based) is kCheck1 + i - 1.
namespace rocksample {
inline constexpr int kNorth = 0, kSouth = 1, kEast = 2, kWest = 3, kSample = 4, kCheck1 = 5;
inline constexpr int kObsNone = 0, kObsGood = 1, kObsBad = 2;
}  // namespace rocksample

inline constexpr double kRockSampleDiscount = 0.95;
inline constexpr double kExitReward = 10.0;
inline constexpr double kGoodSampleReward = 10.0;
inline constexpr double kBadSampleReward = -10.0;
inline constexpr int kMaxRocks = 20;

// The layout used in the literature for (n, k) in {(4,4), (5,5), (5,7), (7,8), (10,10), (11,11)};
// a kUsage error for n or k out of range or any other pair.
Expected<RockSampleSpec> publishedRockSampleLayout(int n, int k);

// Builds the model; a kUsage error when the spec is inconsistent (rocks off the grid or sharing a
// cell, start off the grid, too many states). The result passes Model::validate().
Expected<pomdp::Model> makeRockSample(const RockSampleSpec& spec);
// makeRockSample(publishedRockSampleLayout(n, k)).
Expected<pomdp::Model> makeRockSample(int n, int k);

// Probability that check_i reads rock i correctly at distance d: (1 + 2^(-d/d0)) / 2.
double checkAccuracy(double distance, double half_efficiency_distance = 20.0);

// State numbering, the same as zmdp's numeric RockSample files: the rock bits vary fastest, then y,
// then x; rock i is bit k-1-i of `rock_bits` (rock 1 is the most significant), 1 = good. The
// terminal state is last.
inline int rockSampleState(int n, int k, int x, int y, std::uint32_t rock_bits) {
  return static_cast<int>(rock_bits) + (1 << k) * (y + n * x);
}
inline int rockSampleTerminal(int n, int k) { return n * n * (1 << k); }
inline std::uint32_t rockMask(int k, int rock) { return std::uint32_t{1} << (k - 1 - rock); }

}  // namespace mforge::bench
