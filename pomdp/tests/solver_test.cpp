// Solver oracle tests: the bounds must bracket the exact optimum, computed here independently by
// exact value iteration for two-state models (alpha vectors are lines over b(s1) ∈ [0, 1], so the
// upper envelope can be pruned exactly without linear programming).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mforge/pomdp/evaluate.hpp"
#include "mforge/pomdp/io.hpp"
#include "mforge/pomdp/policy_graph.hpp"
#include "mforge/pomdp/solver.hpp"
#include "tiny_models.hpp"

namespace mforge::pomdp {
namespace {

using Line = std::pair<double, double>;  // (value at s0, value at s1)

// Keeps the lines that are maximal somewhere on [0, 1] (b = weight of s1).
std::vector<Line> upperEnvelope(std::vector<Line> lines) {
  std::sort(lines.begin(), lines.end(), [](const Line& a, const Line& b) {
    double sa = a.second - a.first, sb = b.second - b.first;
    return sa != sb ? sa < sb : a.first > b.first;
  });
  std::vector<Line> hull;
  auto slope = [](const Line& l) { return l.second - l.first; };
  for (const Line& l : lines) {
    if (!hull.empty() && std::abs(slope(hull.back()) - slope(l)) < 1e-15) continue;  // same slope, lower
    while (!hull.empty()) {
      const Line& h = hull.back();
      // l dominates h wherever h would still be on top: drop h if l ≥ h at b = 0.
      if (l.first >= h.first) { hull.pop_back(); continue; }
      if (hull.size() >= 2) {
        const Line& g = hull[hull.size() - 2];
        // Intersection of g,h vs g,l: h is useless if l overtakes g before h does.
        double bgh = (g.first - h.first) / (slope(h) - slope(g));
        double bgl = (g.first - l.first) / (slope(l) - slope(g));
        if (bgl <= bgh) { hull.pop_back(); continue; }
      }
      break;
    }
    hull.push_back(l);
  }
  // Keep only lines on top somewhere inside [0, 1].
  std::vector<Line> inside;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    double lo = 0.0, hi = 1.0;
    if (i > 0) lo = (hull[i - 1].first - hull[i].first) / (slope(hull[i]) - slope(hull[i - 1]));
    if (i + 1 < hull.size()) hi = (hull[i].first - hull[i + 1].first) / (slope(hull[i + 1]) - slope(hull[i]));
    if (hi >= 0.0 && lo <= 1.0 && hi >= lo) inside.push_back(hull[i]);
  }
  return inside;
}

// Exact optimal value from b0 of a two-state POMDP by value iteration to `horizon` steps.
double exactTwoStateValue(const Model& m, int horizon) {
  const int A = m.numActions(), O = m.numObservations();
  std::vector<Line> gamma{{0.0, 0.0}};
  for (int t = 0; t < horizon; ++t) {
    std::vector<Line> next;
    for (int a = 0; a < A; ++a) {
      // Cross-sum over observations of the projected line sets.
      std::vector<Line> acc{{m.reward(0, a), m.reward(1, a)}};
      for (int o = 0; o < O; ++o) {
        std::vector<Line> proj;
        for (const Line& l : gamma) {
          double v[2];
          for (int s = 0; s < 2; ++s) {
            v[s] = 0.0;
            for (int s2 = 0; s2 < 2; ++s2)
              v[s] += m.transition[a].coeff(s, s2) * m.observation[a].coeff(s2, o) * (s2 == 0 ? l.first : l.second);
          }
          proj.emplace_back(m.discount * v[0], m.discount * v[1]);
        }
        proj = upperEnvelope(proj);
        std::vector<Line> sum;
        for (const Line& x : acc)
          for (const Line& y : proj) sum.emplace_back(x.first + y.first, x.second + y.second);
        acc = upperEnvelope(sum);
      }
      next.insert(next.end(), acc.begin(), acc.end());
    }
    gamma = upperEnvelope(next);
  }
  double best = -1e300;
  for (const Line& l : gamma) best = std::max(best, m.initial_belief[0] * l.first + m.initial_belief[1] * l.second);
  return best;
}

TEST(Solver, TigerBoundsBracketTheExactOptimum) {
  Model m = testing::tiger(0.95);
  const double exact = exactTwoStateValue(m, 400);
  EXPECT_NEAR(exact, 19.37, 0.01);  // published optimum for tiger.95
  SolverOptions opt;
  opt.precision = 1e-3;
  opt.time_limit_s = 0;
  opt.max_backups = 200000;
  auto sol = solve(m, opt);
  ASSERT_TRUE(sol.ok()) << sol.error().str();
  EXPECT_LE(sol->summary.lower_bound, exact + 1e-6);
  EXPECT_GE(sol->summary.upper_bound, exact - 1e-6);
  EXPECT_EQ(sol->summary.termination, Termination::kPrecision);
  EXPECT_LE(sol->summary.upper_bound - sol->summary.lower_bound, 1e-3 + 1e-12);
}

class RandomTwoState : public ::testing::TestWithParam<unsigned> {};

TEST_P(RandomTwoState, BoundsBracketExactAndGraphIsClosed) {
  Model m = testing::randomModel(2, 3, 2, GetParam(), 0.9);
  const double exact = exactTwoStateValue(m, 300);
  SolverOptions opt;
  opt.precision = 1e-4;
  opt.time_limit_s = 0;
  opt.max_backups = 50000;
  auto sol = solve(m, opt);
  ASSERT_TRUE(sol.ok());
  EXPECT_LE(sol->summary.lower_bound, exact + 1e-6);
  EXPECT_GE(sol->summary.upper_bound, exact - 1e-6);
  ImproveOptions io;
  io.time_limit_s = 0;
  PolicyGraph g = policyGraphFromSolution(m, *sol, io);
  ASSERT_TRUE(checkClosed(m, g).ok());
  auto ev = evaluateExact(m, g);
  ASSERT_TRUE(ev.ok());
  // A controller can never beat the optimum, and ours is at least the solver's lower bound.
  EXPECT_LE(ev->start_value, exact + 1e-6);
  EXPECT_GE(ev->start_value, sol->summary.lower_bound - 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Seeds, RandomTwoState, ::testing::Values(1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u));

TEST(Solver, LowerNeverExceedsUpperOnLargerRandomModels) {
  for (unsigned seed : {11u, 12u, 13u}) {
    Model m = testing::randomModel(12, 3, 3, seed, 0.95);
    SolverOptions opt;
    opt.time_limit_s = 0;
    opt.max_backups = 3000;
    std::vector<SolverProgress> seen;
    auto sol = solve(m, opt, [&](const SolverProgress& p) { seen.push_back(p); });
    ASSERT_TRUE(sol.ok());
    EXPECT_LE(sol->summary.lower_bound, sol->summary.upper_bound + 1e-9);
    for (const auto& p : seen) EXPECT_LE(p.lower, p.upper + 1e-9);
    ASSERT_FALSE(seen.empty());
  }
}

TEST(Solver, BackupBudgetIsDeterministic) {
  Model m = testing::randomModel(10, 3, 3, 42, 0.95);
  SolverOptions opt;
  opt.time_limit_s = 0;
  opt.max_backups = 500;
  opt.precision = 1e-9;
  auto a = solve(m, opt);
  auto b = solve(m, opt);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->summary.termination, Termination::kBackupBudget);
  EXPECT_EQ(a->summary.lower_bound, b->summary.lower_bound);
  EXPECT_EQ(a->summary.upper_bound, b->summary.upper_bound);
  ASSERT_EQ(a->alphas.size(), b->alphas.size());
  for (std::size_t k = 0; k < a->alphas.size(); ++k) EXPECT_EQ(a->alphas[k].values, b->alphas[k].values);
}

TEST(Solver, RejectsUndiscountedModels) {
  Model m = testing::tiger(1.0);
  auto sol = solve(m, SolverOptions{});
  ASSERT_FALSE(sol.ok());
  EXPECT_NE(sol.error().message.find("discount"), std::string::npos);
}

// The exploration walk is seeded: the same seed repeats the run exactly, and every vector the
// record controller is made of stays a lower bound whatever the seed.
TEST(Solver, ExplorationIsSeededAndKeepsTheBounds) {
  Model m = testing::randomModel(14, 3, 3, 77, 0.95);
  SolverOptions opt;
  opt.time_limit_s = 0;
  opt.max_backups = 800;
  opt.precision = 1e-9;
  opt.explore_beliefs = 200;
  opt.seed = 5;
  auto a = solve(m, opt), b = solve(m, opt);
  opt.seed = 6;
  auto c = solve(m, opt);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->summary.lower_bound, b->summary.lower_bound);
  ASSERT_EQ(a->alphas.size(), b->alphas.size());
  for (std::size_t k = 0; k < a->alphas.size(); ++k) EXPECT_EQ(a->alphas[k].values, b->alphas[k].values);
  for (const auto* s : {&*a, &*c}) EXPECT_LE(s->summary.lower_bound, s->summary.upper_bound + 1e-9);
  opt.explore_beliefs = -1;
  EXPECT_FALSE(opt.validate().ok());
}


// The offset in `text` of 1-based (line, col).
std::size_t offsetOf(const std::string& text, int line, int col) {
  std::size_t offset = 0;
  for (int l = 1; l < line; ++l) offset = text.find('\n', offset) + 1;
  return offset + static_cast<std::size_t>(col - 1);
}

// Discount 1 is a valid model (info, simulation), but the point-based solver and exact evaluation
// need it below 1; the refusal points at the number in whichever format declared it.
TEST(DiscountOne, RefusalsPointAtTheDeclaredDiscount) {
  const Model model = testing::tiger(1.0);
  for (ModelFormat format : {ModelFormat::kCassandra, ModelFormat::kPomdpx, ModelFormat::kJson}) {
    const std::string text = writeModel(model, format);
    auto read = format == ModelFormat::kCassandra ? readCassandra(text, "m")
                : format == ModelFormat::kPomdpx  ? readPomdpx(text, "m")
                                                  : readModelJson(text, "m");
    ASSERT_TRUE(read.ok()) << read.error().str();
    auto solved = solve(*read, SolverOptions{});
    ASSERT_FALSE(solved.ok());
    const SourceLocation at = solved.error().where;
    EXPECT_EQ(at.file, "m");
    ASSERT_GT(at.line, 0) << solved.error().str();
    EXPECT_EQ(text[offsetOf(text, at.line, at.col)], '1') << solved.error().str();
    PolicyGraph g;
    g.nodes.push_back({0, {0, 0}});
    auto exact = evaluateExact(*read, g);
    ASSERT_FALSE(exact.ok());
    EXPECT_EQ(exact.error().where, at) << exact.error().str();
  }
}

}  // namespace
}  // namespace mforge::pomdp
