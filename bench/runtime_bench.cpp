// runtime_bench: the robot runtime's cost per control cycle (docs/benchmarks/runtime.md).
//   Executor::step for a 10-state GoTo mission (each state: GoTo with obstacle avoidance, rules AtGoal
//   and Wait) with 0 and 100 obstacles in view, and the line protocol's cost to format and parse such a
//   frame (what the emitted program adds per cycle).
// Run: build/bench/runtime_bench [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/runtime/executor.hpp"
#include "mforge/runtime/line_protocol.hpp"
#include "mforge/runtime/rng.hpp"

namespace rt = mforge::runtime;
namespace lp = mforge::runtime::lp;

namespace {

// A ring of `states` GoTo states: state i drives to waypoint i and moves on when AtGoal fires or after
// a long Wait; the last state leads back to Start.
std::string ringMission(int states) {
  std::string society, rules;
  auto name = [](int i) { return i == 0 ? std::string("Start") : fmt::format("S{}", i); };
  for (int i = 0; i < states; ++i) {
    double x = 5.0 + 3.0 * i, y = 5.0 + 2.0 * (i % 3);
    society += fmt::format(R"(            society[{0}]<1,1>|{0}| = [
                %Goal_Location = {{{1}, {2}}},
                %avoid_obstacle_gain = {{1.0}}
,
              GoTo]<10,10>,
)",
                           name(i), x, y);
    rules += fmt::format(R"(            rules[{0}]<1,1>|{0}| = if [
                %Goal_Location = {{{2}, {3}}}
,
              AtGoal]<1,1>|A{1}|
 goto {4},
            rules[{0}]<1,1>|{0}| = if [
                %Delay = {{1000}}
,
              Wait]<1,1>|W{1}|
 goto {4},
)",
                         name(i), i, x, y, name((i + 1) % states));
  }
  rules.resize(rules.size() - 2);  // the last rule ends the FSA
  return "bindArch AuRA.urban;\ninstBP<1,1> |W| $BP from movement(\n  v<0,0> = ,\n  bound_to = base:DRIVE(\n"
         "        v<1,1> = FSA(\n" +
         society + rules +
         ")<1,1>|FSA|\n,\n        max_vel = {0.5},\n        base_vel = {0.3},\n        cautious_vel = {0.2},\n"
         "        cautious_mode = {false})<1,1>|A|\n);\ninstBP<0,0> $V from vehicle(\n  bound_to = Robot1:MRV2(\n"
         "Robot1:[\n          $BP]\n)<1,1>|R|\n);\nNoName:[\n[\n    $V]<0,0>|C|\n]<1,1>\n";
}

rt::Program ringProgram(int states) {
  auto m = mforge::cdl::loadMissionText(ringMission(states), "ring.cdl");
  if (!m) {
    std::fprintf(stderr, "%s\n", m.error().str().c_str());
    std::exit(1);
  }
  rt::Program p;
  rt::LoadError err;
  if (!rt::compile(m->mission, 0, p, err)) {
    std::fprintf(stderr, "%s\n", err.message.c_str());
    std::exit(1);
  }
  return p;
}

// `n` obstacles scattered 0.5 to 8 m around the robot (seeded), many inside the avoidance spheres.
void fillFrame(rt::SensorFrame& f, int n) {
  rt::Pcg32 rng(42);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * (rng.next() / 4294967296.0); };
  f.has_pose = true;
  f.pose = rt::Pose{2.0, 5.0, 30.0};
  f.has_obstacles = true;
  f.num_obstacles = n;
  for (int i = 0; i < n; ++i) {
    double r = uniform(0.5, 8.0), a = uniform(0.0, 360.0);
    f.obstacles[i] = rt::Obstacle{rt::Vec2(r * rt::cosDeg(a), r * rt::sinDeg(a)), uniform(0.1, 0.8)};
  }
  f.has_objects = true;
  f.num_objects = 0;
}

void BM_ExecutorStep(benchmark::State& state) {
  const int states = static_cast<int>(state.range(0));
  const int obstacles = static_cast<int>(state.range(1));
  rt::Program p = ringProgram(states);
  auto ex = std::make_unique<rt::Executor>();
  ex->init(p, rt::ExecutorConfig{});
  auto f = std::make_unique<rt::SensorFrame>();
  fillFrame(*f, obstacles);
  rt::Command cmd;
  double t = 0.0;
  for (auto _ : state) {
    f->time = f->pose_time = f->obstacles_time = f->objects_time = t;
    t += 0.1;
    ex->step(*f, cmd);
    benchmark::DoNotOptimize(cmd.velocity);
  }
  if (cmd.safe_stop) state.SkipWithError("the benchmark frame safe-stopped");
  state.counters["states"] = static_cast<double>(p.states.size());
  state.counters["obstacles"] = obstacles;
}
BENCHMARK(BM_ExecutorStep)->Args({10, 100})->Args({10, 0})->Args({10, 128});

void BM_FormatFrame(benchmark::State& state) {
  auto f = std::make_unique<rt::SensorFrame>();
  fillFrame(*f, static_cast<int>(state.range(0)));
  std::string buf(lp::kMaxLine + 1, '\0');
  std::size_t n = 0;
  for (auto _ : state) {
    n = lp::formatFrame(*f, buf.data(), buf.size());
    benchmark::DoNotOptimize(n);
  }
  state.counters["bytes"] = static_cast<double>(n);
}
BENCHMARK(BM_FormatFrame)->Arg(100);

void BM_ParseFrame(benchmark::State& state) {
  auto f = std::make_unique<rt::SensorFrame>();
  fillFrame(*f, static_cast<int>(state.range(0)));
  std::string buf(lp::kMaxLine + 1, '\0');
  buf.resize(lp::formatFrame(*f, buf.data(), buf.size()));
  auto g = std::make_unique<rt::SensorFrame>();
  lp::ParseError err;
  for (auto _ : state) {
    bool ok = lp::parseFrame(buf.data(), buf.size(), *g, err);
    benchmark::DoNotOptimize(ok);
  }
}
BENCHMARK(BM_ParseFrame)->Arg(100);

}  // namespace

BENCHMARK_MAIN();
