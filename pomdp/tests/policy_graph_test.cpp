#include <gtest/gtest.h>

#include <Eigen/LU>

#include "mforge/pomdp/evaluate.hpp"
#include "mforge/pomdp/policy_graph.hpp"
#include "mforge/pomdp/solver.hpp"
#include "tiny_models.hpp"

namespace mforge::pomdp {
namespace {

// The tiger controller that listens until two more growls came from one side than the other.
PolicyGraph countingTiger() {
  PolicyGraph g;
  // 0: even, 1: one left, 2: one right, 3: open right (tiger left), 4: open left (tiger right)
  g.nodes = {{0, {1, 2}}, {0, {3, 0}}, {0, {0, 4}}, {2, {0, 0}}, {1, {0, 0}}};
  g.start = 0;
  return g;
}

TEST(PolicyGraph, ExactValueMatchesMonteCarlo) {
  Model m = testing::tiger();
  PolicyGraph g = countingTiger();
  ASSERT_TRUE(checkClosed(m, g).ok());
  auto ev = evaluateExact(m, g);
  ASSERT_TRUE(ev.ok()) << ev.error().str();
  EXPECT_LT(ev->residual, 1e-8);
  MonteCarloOptions mc;
  mc.simulations = 20000;
  mc.seed = 7;
  auto sim = simulate(m, g, mc);
  EXPECT_NEAR(sim.mean, ev->start_value, 3.0 * sim.ci95 / 1.96 + 1e-3)
      << "exact " << ev->start_value << " mc " << sim.mean << " ± " << sim.ci95;
}

TEST(PolicyGraph, MonteCarloIsDeterministicInTheSeed) {
  Model m = testing::tiger();
  PolicyGraph g = countingTiger();
  MonteCarloOptions mc;
  mc.simulations = 500;
  mc.seed = 3;
  EXPECT_EQ(simulate(m, g, mc).mean, simulate(m, g, mc).mean);
  mc.seed = 4;
  auto other = simulate(m, g, mc);
  mc.seed = 3;
  EXPECT_NE(other.mean, simulate(m, g, mc).mean);
}

TEST(PolicyGraph, MinimiseMergesBisimilarNodesAndKeepsValue) {
  Model m = testing::tiger();
  PolicyGraph g = countingTiger();
  // Duplicate node 0 as node 5 and point node 3 at the copy: same behavior, one node more,
  // plus an unreachable node 6.
  g.nodes.push_back(g.nodes[0]);
  g.nodes[3].successor = {5, 5};
  g.nodes.push_back({1, {6, 6}});
  PolicyGraph small = minimise(m, g);
  EXPECT_EQ(small.size(), 5);
  auto a = evaluateExact(m, g), b = evaluateExact(m, small);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NEAR(a->start_value, b->start_value, 1e-9);
}

TEST(PolicyGraph, CheckClosedNamesMissingSuccessor) {
  Model m = testing::tiger();
  PolicyGraph g = countingTiger();
  g.nodes[1].successor[1] = -1;
  auto c = checkClosed(m, g);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("node 1"), std::string::npos);
  EXPECT_NE(c.error().message.find("tiger-right"), std::string::npos);
}

TEST(PolicyGraph, ImproveNeverLowersTheValue) {
  Model m = testing::randomModel(8, 3, 3, 99, 0.95);
  // A poor start: a blind controller.
  PolicyGraph g;
  g.nodes = {{0, {0, 0, 0}}};
  auto before = evaluateExact(m, g);
  ASSERT_TRUE(before.ok());
  ImproveOptions opt;
  opt.time_limit_s = 0;
  ImproveSummary s;
  PolicyGraph better = improve(m, g, opt, &s);
  auto after = evaluateExact(m, better);
  ASSERT_TRUE(after.ok());
  EXPECT_GE(after->start_value, before->start_value - 1e-9);
  EXPECT_TRUE(checkClosed(m, better).ok());
}

TEST(PolicyGraph, SolverGraphOnTigerIsSmallAndNearOptimal) {
  Model m = testing::tiger();
  SolverOptions so;
  so.time_limit_s = 0;
  so.max_backups = 20000;
  auto sol = solve(m, so);
  ASSERT_TRUE(sol.ok());
  ImproveOptions io;
  io.time_limit_s = 0;
  io.max_nodes = 10;
  PolicyGraph g = policyGraphFromSolution(m, *sol, io);
  EXPECT_LE(g.size(), 10);
  auto ev = evaluateExact(m, g);
  ASSERT_TRUE(ev.ok());
  EXPECT_GE(ev->start_value, 19.3);
}

}  // namespace
}  // namespace mforge::pomdp

namespace mforge::pomdp {
namespace {

// Dense oracle: the whole |N|·|S| system solved by a dense LU, independent of the block order.
Eigen::MatrixXd denseValues(const Model& m, const PolicyGraph& g) {
  const int S = m.numStates(), N = g.size();
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(N * S, N * S);
  Eigen::VectorXd r(N * S);
  for (int n = 0; n < N; ++n) {
    const int a = g.nodes[n].action;
    for (int s = 0; s < S; ++s) {
      r[n * S + s] = m.reward(s, a);
      for (SparseMatrix::InnerIterator t(m.transition[a], s); t; ++t)
        for (SparseMatrix::InnerIterator o(m.observation[a], t.col()); o; ++o)
          A(n * S + s, g.nodes[n].successor[o.col()] * S + t.col()) -= m.discount * t.value() * o.value();
    }
  }
  Eigen::VectorXd x = A.partialPivLu().solve(r);
  Eigen::MatrixXd V(N, S);
  for (int n = 0; n < N; ++n) V.row(n) = x.segment(n * S, S).transpose();
  return V;
}

// A graph with an acyclic chain (solved by substitution), a two-node cycle and self-loops (small
// factorised blocks): every method and the dense oracle agree on every node's whole vector.
TEST(PolicyGraph, BlockTriangularEvaluationMatchesADenseSolve) {
  Model m = testing::randomModel(9, 3, 3, 21, 0.93);
  PolicyGraph g;
  g.nodes = {{0, {1, 2, 3}}, {1, {2, 2, 4}}, {2, {3, 4, 3}}, {0, {4, 5, 5}}, {1, {5, 4, 4}}, {2, {5, 5, 5}}, {0, {6, 6, 6}},
             {1, {7, 7, 6}}};
  g.start = 0;
  ASSERT_TRUE(checkClosed(m, g).ok());
  const Eigen::MatrixXd oracle = denseValues(m, g);
  for (auto method : {ExactOptions::Method::kAuto, ExactOptions::Method::kDirect, ExactOptions::Method::kIterative}) {
    ExactOptions eo;
    eo.method = method;
    auto ev = evaluateExact(m, g, eo);
    ASSERT_TRUE(ev.ok()) << ev.error().str();
    EXPECT_LT((ev->values - oracle).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_NEAR(ev->start_value, m.initial_belief.dot(oracle.row(0).transpose()), 1e-8);
  }
}

// The record controller realises the lower bound: every vector is the backup of the vectors it
// points to, so the controller's exact value from b0 equals the bound (up to the blind vectors'
// convergence), and evaluating it needs no factorisation of a cyclic system larger than one node.
TEST(PolicyGraph, RecordControllerValueEqualsTheLowerBound) {
  Model m = testing::randomModel(12, 3, 3, 31, 0.95);
  SolverOptions opt;
  opt.time_limit_s = 0;
  opt.max_backups = 1500;
  opt.explore_beliefs = 300;
  auto sol = solve(m, opt);
  ASSERT_TRUE(sol.ok());
  int start = 0;
  lowerValue(sol->alphas, sol->start, &start);
  PolicyGraph rec = graphFromRecords(m, sol->records, sol->alpha_record[start]);
  ASSERT_TRUE(checkClosed(m, rec).ok());
  auto ev = evaluateExact(m, rec);
  ASSERT_TRUE(ev.ok());
  EXPECT_NEAR(ev->start_value, sol->summary.lower_bound, 1e-7 * std::max(1.0, std::abs(sol->summary.lower_bound)));
}

}  // namespace
}  // namespace mforge::pomdp
