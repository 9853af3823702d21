// Kernel benchmarks of the POMDP solver. Run: build/bench/pomdp_bench
// Results and the machine they were measured on go in docs/benchmarks/pomdp.md.
#include <benchmark/benchmark.h>

#include "mforge/pomdp/belief.hpp"
#include "mforge/pomdp/evaluate.hpp"
#include "mforge/pomdp/policy_graph.hpp"
#include "mforge/pomdp/solver.hpp"
#include "rocksample.hpp"

namespace {

using namespace mforge::pomdp;

// The two sizes the benchmarks use: RockSample[4,4] and [7,8], built once.
const Model& rockSample(int n, int k) {
  static Model m44 = *mforge::bench::makeRockSample(4, 4);
  static Model m78 = *mforge::bench::makeRockSample(7, 8);
  return n == 4 && k == 4 ? m44 : m78;
}

// Expanding b0 over every action and observation: the inner loop of every backup.
void BM_ExpandStartBelief(benchmark::State& state) {
  const Model& m = rockSample(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  BeliefUpdater updater(m);
  Belief b0 = Belief::fromDense(m.initial_belief);
  std::vector<Branch> branches;
  for (auto _ : state) {
    for (int a = 0; a < m.numActions(); ++a) {
      updater.expand(b0, a, branches);
      benchmark::DoNotOptimize(branches.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * m.numActions());
}
BENCHMARK(BM_ExpandStartBelief)->Args({4, 4})->Args({7, 8});

// The solver with a fixed backup budget (machine-independent work).
void BM_SolveBudget(benchmark::State& state) {
  const Model& m = rockSample(4, 4);
  SolverOptions opt;
  opt.time_limit_s = 0;
  opt.max_backups = state.range(0);
  opt.precision = 1e-9;
  for (auto _ : state) {
    auto sol = solve(m, opt);
    benchmark::DoNotOptimize(sol.ok());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_SolveBudget)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);

// Exact evaluation (UMFPACK) of the policy graph the solver emits for RockSample[4,4].
void BM_ExactEvaluation(benchmark::State& state) {
  const Model& m = rockSample(4, 4);
  SolverOptions opt;
  opt.time_limit_s = 0;
  opt.max_backups = 2000;
  auto sol = solve(m, opt);
  ImproveOptions io;
  io.time_limit_s = 0;
  io.max_iterations = 2;
  PolicyGraph g = policyGraphFromSolution(m, *sol, io);
  for (auto _ : state) {
    auto ev = evaluateExact(m, g);
    benchmark::DoNotOptimize(ev.ok());
  }
  state.counters["nodes"] = g.size();
}
BENCHMARK(BM_ExactEvaluation)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
