// mforge verify on a generated 1000-state mission (issue 3: under 50 ms). Three timings:
// the whole front end + checks (what `mforge verify` does after reading the file), lowering alone
// for comparison, and the checks alone on the lowered IR. Results: docs/benchmarks/verify.md.
#include <benchmark/benchmark.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/verify/verify.hpp"
#include "mission_gen.hpp"

namespace {

void BM_VerifyText(benchmark::State& state) {
  std::string text = mforge::bench::generateChainMission(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto r = mforge::verify::verifyText(text, "gen.cdl");
    if (!r || !r->diagnostics.empty()) state.SkipWithError("generated mission does not verify cleanly");
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel("parse+lower+verify");
}
BENCHMARK(BM_VerifyText)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_LoadOnly(benchmark::State& state) {
  std::string text = mforge::bench::generateChainMission(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto r = mforge::cdl::loadMissionText(text, "gen.cdl");
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel("parse+lower (cdlgen)");
}
BENCHMARK(BM_LoadOnly)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_VerifyIr(benchmark::State& state) {
  std::string text = mforge::bench::generateChainMission(static_cast<int>(state.range(0)));
  auto full = mforge::verify::verifyText(text, "gen.cdl");
  if (!full || !full->mission) {
    state.SkipWithError("generated mission does not lower");
    return;
  }
  mforge::verify::VerifyOptions o;
  o.catalog = full->catalog.get();
  o.source = text;
  o.file = "gen.cdl";
  for (auto _ : state) {
    auto d = mforge::verify::verify(*full->mission, o);
    benchmark::DoNotOptimize(d);
  }
  state.SetLabel("verify on the IR");
}
BENCHMARK(BM_VerifyIr)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
