#include "tiny_models.hpp"

#include <cmath>
#include <random>

namespace mforge::pomdp::testing {

Model randomModel(int S, int A, int O, unsigned seed, double discount) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> pickS(0, S - 1), pickO(0, O - 1);
  Model m;
  for (int s = 0; s < S; ++s) m.states.push_back("s" + std::to_string(s));
  for (int a = 0; a < A; ++a) m.actions.push_back("a" + std::to_string(a));
  for (int o = 0; o < O; ++o) m.observations.push_back("o" + std::to_string(o));
  m.discount = discount;
  auto randomRows = [&](int rows, int cols, auto& pick) {
    std::vector<std::vector<double>> d(rows, std::vector<double>(cols, 0.0));
    for (int r = 0; r < rows; ++r) {
      double total = 0.0;
      for (int k = 0; k < 2; ++k) { double w = 0.1 + u(rng); d[r][pick(rng)] += w; total += w; }
      for (auto& v : d[r]) v /= total;
    }
    return denseToSparse(d);
  };
  std::vector<RewardRule> rules;
  for (int a = 0; a < A; ++a) {
    m.transition.push_back(randomRows(S, S, pickS));
    m.observation.push_back(randomRows(S, O, pickO));
    for (int s = 0; s < S; ++s) rules.push_back({a, s, kAny, kAny, std::round(20.0 * u(rng) - 10.0)});
  }
  m.full_reward = RewardFunction(std::move(rules), S, A);
  m.initial_belief = Eigen::VectorXd::Constant(S, 1.0 / S);
  m.computeExpectedReward();
  return m;
}

}  // namespace mforge::pomdp::testing
