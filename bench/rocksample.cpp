#include "rocksample.hpp"

#include <cmath>
#include <cstddef>
#include <string>
#include <utility>

#include <Eigen/SparseCore>
#include <fmt/format.h>

namespace mforge::bench {

namespace {

using pomdp::SparseMatrix;
using Triplets = std::vector<Eigen::Triplet<double>>;

Error usage(std::string message) { return Error{ErrorCode::kUsage, std::move(message), {}}; }

struct Layout {
  int n;
  std::vector<GridCell> rocks;
};

// Rock cells as (x, y). Sources (bench/README.md): [4,4] from our spec; [5,5], [5,7], [7,8] and
// [10,10] from Trey Smith's zmdp generators (src/pomdpModels/gen_RockSample_*); [11,11] from
// Silver & Veness's POMCP, which states it equals RockSample_11_11.pomdp(x).
const std::vector<Layout>& publishedLayouts() {
  static const std::vector<Layout> layouts = {
      {4, {{3, 1}, {2, 1}, {1, 3}, {1, 0}}},
      {5, {{2, 4}, {0, 4}, {3, 3}, {2, 2}, {4, 1}}},
      {5, {{1, 0}, {2, 1}, {1, 2}, {2, 2}, {4, 2}, {0, 3}, {3, 4}}},
      {7, {{2, 0}, {0, 1}, {3, 1}, {6, 3}, {2, 4}, {3, 4}, {5, 5}, {1, 6}}},
      {10, {{0, 3}, {0, 7}, {1, 8}, {3, 3}, {3, 8}, {4, 3}, {5, 8}, {6, 1}, {9, 3}, {9, 9}}},
      {11, {{0, 3}, {0, 7}, {1, 8}, {2, 4}, {3, 3}, {3, 8}, {4, 3}, {5, 8}, {6, 1}, {9, 3}, {9, 9}}},
  };
  return layouts;
}

bool onGrid(int n, GridCell c) { return c.x >= 0 && c.x < n && c.y >= 0 && c.y < n; }

std::string stateName(int x, int y, int k, std::uint32_t bits) {
  std::string name = fmt::format("s{}_{}", x, y);
  if (k > 0) name += '_';
  for (int i = 0; i < k; ++i) name += (bits & rockMask(k, i)) ? '1' : '0';
  return name;
}

SparseMatrix fromTriplets(int rows, int cols, const Triplets& t) {
  SparseMatrix m(rows, cols);
  m.setFromTriplets(t.begin(), t.end());
  m.makeCompressed();
  return m;
}

}  // namespace

double checkAccuracy(double distance, double half_efficiency_distance) {
  return 0.5 * (1.0 + std::exp2(-distance / half_efficiency_distance));
}

Expected<RockSampleSpec> publishedRockSampleLayout(int n, int k) {
  if (n < 1 || n > 64) return usage(fmt::format("RockSample grid size {} is out of range 1..64", n));
  if (k < 0 || k > kMaxRocks) return usage(fmt::format("RockSample rock count {} is out of range 0..{}", k, kMaxRocks));
  for (const auto& layout : publishedLayouts()) {
    if (layout.n == n && static_cast<int>(layout.rocks.size()) == k) {
      RockSampleSpec spec;
      spec.n = n;
      spec.rocks = layout.rocks;
      spec.start = {0, n / 2};
      return spec;
    }
  }
  return usage(fmt::format(
      "no published RockSample[{},{}] layout; known: [4,4] [5,5] [5,7] [7,8] [10,10] [11,11]", n, k));
}

Expected<pomdp::Model> makeRockSample(int n, int k) {
  auto spec = publishedRockSampleLayout(n, k);
  if (!spec) return spec.error();
  return makeRockSample(*spec);
}

Expected<pomdp::Model> makeRockSample(const RockSampleSpec& spec) {
  const int n = spec.n;
  const int k = static_cast<int>(spec.rocks.size());
  if (n < 1 || n > 64) return usage(fmt::format("RockSample grid size {} is out of range 1..64", n));
  if (k > kMaxRocks) return usage(fmt::format("RockSample rock count {} is out of range 0..{}", k, kMaxRocks));
  if (!(spec.half_efficiency_distance > 0.0)) return usage("RockSample half-efficiency distance must be positive");
  if (!onGrid(n, spec.start)) return usage(fmt::format("start ({}, {}) is off the grid", spec.start.x, spec.start.y));

  std::vector<int> rock_at(static_cast<std::size_t>(n) * n, -1);
  for (int i = 0; i < k; ++i) {
    const GridCell c = spec.rocks[i];
    if (!onGrid(n, c)) return usage(fmt::format("rock {} at ({}, {}) is off the grid", i + 1, c.x, c.y));
    int& slot = rock_at[static_cast<std::size_t>(c.y) * n + c.x];
    if (slot >= 0) return usage(fmt::format("rocks {} and {} share cell ({}, {})", slot + 1, i + 1, c.x, c.y));
    slot = i;
  }

  const std::uint32_t rock_states = std::uint32_t{1} << k;
  const std::size_t num_states = static_cast<std::size_t>(n) * n * rock_states + 1;
  const std::size_t num_actions = 5 + static_cast<std::size_t>(k);
  if (num_states > pomdp::kMaxStates || num_states * num_actions > pomdp::kMaxStateActions) {
    return usage(fmt::format("RockSample[{},{}] has {} states, more than mforge accepts", n, k, num_states));
  }
  const int S = static_cast<int>(num_states), A = static_cast<int>(num_actions), O = 3;
  const int terminal = rockSampleTerminal(n, k);

  pomdp::Model m;
  m.discount = kRockSampleDiscount;
  m.states.resize(num_states);
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (std::uint32_t r = 0; r < rock_states; ++r) m.states[rockSampleState(n, k, x, y, r)] = stateName(x, y, k, r);
  m.states[terminal] = "terminal";
  m.actions = {"north", "south", "east", "west", "sample"};
  for (int i = 0; i < k; ++i) m.actions.push_back(fmt::format("check{}", i + 1));
  m.observations = {"none", "good", "bad"};

  // T: one successor per (s, a). O: `none` after every move and sample, and in the terminal state.
  std::vector<pomdp::RewardRule> rules;
  rules.reserve(static_cast<std::size_t>(n) * rock_states + num_states);
  m.transition.reserve(num_actions);
  m.observation.reserve(num_actions);
  for (int a = 0; a < A; ++a) {
    Triplets t, o;
    t.reserve(num_states);
    o.reserve(a >= rocksample::kCheck1 ? 2 * num_states : num_states);
    for (int x = 0; x < n; ++x) {
      for (int y = 0; y < n; ++y) {
        const int rock_here = rock_at[static_cast<std::size_t>(y) * n + x];
        for (std::uint32_t r = 0; r < rock_states; ++r) {
          const int s = rockSampleState(n, k, x, y, r);
          int next = s;
          switch (a) {
            case rocksample::kNorth: if (y + 1 < n) next = rockSampleState(n, k, x, y + 1, r); break;
            case rocksample::kSouth: if (y > 0) next = rockSampleState(n, k, x, y - 1, r); break;
            case rocksample::kWest: if (x > 0) next = rockSampleState(n, k, x - 1, y, r); break;
            case rocksample::kEast:
              if (x + 1 < n) {
                next = rockSampleState(n, k, x + 1, y, r);
              } else {
                next = terminal;
                rules.push_back({a, s, pomdp::kAny, pomdp::kAny, kExitReward});
              }
              break;
            case rocksample::kSample: {
              const bool good = rock_here >= 0 && (r & rockMask(k, rock_here)) != 0;
              if (good) next = rockSampleState(n, k, x, y, r & ~rockMask(k, rock_here));
              rules.push_back({a, s, pomdp::kAny, pomdp::kAny, good ? kGoodSampleReward : kBadSampleReward});
              break;
            }
            default: break;  // check: the state does not change
          }
          t.emplace_back(s, next, 1.0);

          // Row s of O[a] is the observation on *arriving* in s (O(a, s', o)).
          if (a < rocksample::kCheck1) {
            o.emplace_back(s, rocksample::kObsNone, 1.0);
            continue;
          }
          const int rock = a - rocksample::kCheck1;
          const GridCell c = spec.rocks[rock];
          const double eta = checkAccuracy(std::hypot(x - c.x, y - c.y), spec.half_efficiency_distance);
          const bool good = (r & rockMask(k, rock)) != 0;
          const int right = good ? rocksample::kObsGood : rocksample::kObsBad;
          const int wrong = good ? rocksample::kObsBad : rocksample::kObsGood;
          o.emplace_back(s, right, eta);
          if (eta < 1.0) o.emplace_back(s, wrong, 1.0 - eta);
        }
      }
    }
    t.emplace_back(terminal, terminal, 1.0);
    o.emplace_back(terminal, rocksample::kObsNone, 1.0);
    m.transition.push_back(fromTriplets(S, S, t));
    m.observation.push_back(fromTriplets(S, O, o));
  }
  m.full_reward = pomdp::RewardFunction(std::move(rules), S, A);

  m.initial_belief = pomdp::Vector::Zero(S);
  const double p = 1.0 / static_cast<double>(rock_states);
  for (std::uint32_t r = 0; r < rock_states; ++r) {
    m.initial_belief[rockSampleState(n, k, spec.start.x, spec.start.y, r)] = p;
  }
  m.computeExpectedReward();
  return m;
}

}  // namespace mforge::bench
