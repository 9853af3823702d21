// sensing_bench: the simulator's per-cycle obstacle queries (docs/benchmarks/sensing.md):
// senseObstacles (the nearest 128 within 1000 m, as `mforge run` senses) and collides (the robot's
// disc), each by scanning every obstacle and with the run's ObstacleIndex, on generated 100 x 100 m
// fields of densities 0.1 and 0.3, from 64 poses along the field's middle. Both forms give the same
// answers (sim_tests Geometry.ObstacleIndexGivesTheFullScansAnswers); only the time differs.
// Run: build/bench/sensing_bench [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bench_field.hpp"
#include "mforge/sim/field.hpp"
#include "mforge/sim/geometry.hpp"

namespace sim = mforge::sim;

namespace {

sim::World field(double density) {
  auto f = sim::generateField(mforge::bench::benchFieldOptions(density, 3));
  if (!f) {
    std::fprintf(stderr, "sensing_bench: %s\n", f.error().str().c_str());
    std::exit(1);
  }
  return *f;
}

std::vector<sim::Pose> poses() {
  std::vector<sim::Pose> out;
  for (int i = 0; i < 64; ++i) out.push_back(sim::Pose{sim::Vec2{5.0 + 1.4 * i, 50.0 + (i % 7) - 3.0}, 0.1 * i});
  return out;
}

// state.range(0): density in percent; state.range(1): 0 scans, 1 uses the index, 2 the index and the
// memory of the previous call (the poses are 1.4 m apart, a few cycles of a robot).
void BM_SenseObstacles(benchmark::State& state) {
  const sim::World w = field(static_cast<double>(state.range(0)) / 100.0);
  const sim::ObstacleIndex index(w);
  const std::vector<sim::Pose> ps = poses();
  sim::SenseMemory memory;
  std::size_t k = 0, seen = 0;
  for (auto _ : state) {
    const sim::Pose& p = ps[k++ % ps.size()];
    auto s = state.range(1) == 2   ? sim::senseObstacles(w, index, p, 1000.0, 128, &memory)
             : state.range(1) == 1 ? sim::senseObstacles(w, index, p, 1000.0, 128)
                                   : sim::senseObstacles(w, p, 1000.0, 128);
    seen += s.size();
    benchmark::DoNotOptimize(s.data());
  }
  state.counters["obstacles"] = static_cast<double>(w.obstacles.size());
  state.counters["reported"] = benchmark::Counter(static_cast<double>(seen), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_SenseObstacles)->Args({10, 0})->Args({10, 1})->Args({10, 2})->Args({30, 0})->Args({30, 1})->Args({30, 2});

void BM_Collides(benchmark::State& state) {
  const sim::World w = field(static_cast<double>(state.range(0)) / 100.0);
  const sim::ObstacleIndex index(w);
  const std::vector<sim::Pose> ps = poses();
  std::size_t k = 0, hits = 0;
  for (auto _ : state) {
    const sim::Vec2 c = ps[k++ % ps.size()].position;
    hits += state.range(1) ? sim::collides(w, index, c) : sim::collides(w, c);
  }
  benchmark::DoNotOptimize(hits);
}
BENCHMARK(BM_Collides)->Args({10, 0})->Args({10, 1})->Args({30, 0})->Args({30, 1});

}  // namespace

BENCHMARK_MAIN();
