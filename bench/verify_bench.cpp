// mforge verify on a generated 1000-state mission (issue 3: under 50 ms). Three timings:
// the whole front end + checks (what `mforge verify` does after reading the file), lowering alone
// for comparison, and the checks alone on the lowered IR. Results: docs/benchmarks/verify.md.
//
// `verify_bench --write-mission OUT.cdl [--states N]` writes the generated mission (default 1000
// states) instead of benchmarking, for timing the whole `mforge verify OUT.cdl` process.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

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

// --write-mission OUT [--states N]: 0 when written, -1 when the flag is absent, 1 on an error.
int writeMission(int argc, char** argv) {
  const char* out = nullptr;
  int states = 1000;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--write-mission") == 0 && i + 1 < argc) out = argv[++i];
    else if (std::strcmp(argv[i], "--states") == 0 && i + 1 < argc) states = std::atoi(argv[++i]);
  }
  if (!out) return -1;
  std::string text = mforge::bench::generateChainMission(states);
  std::FILE* f = std::fopen(out, "wb");
  bool ok = f && std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (f && std::fclose(f) != 0) ok = false;
  if (!ok) {
    std::fprintf(stderr, "verify_bench: cannot write %s\n", out);
    return 1;
  }
  std::fprintf(stderr, "%s: %d-state mission, %zu bytes\n", out, states < 3 ? 3 : states, text.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (int rc = writeMission(argc, argv); rc >= 0) return rc;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
