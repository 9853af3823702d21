// rocksample_gen N K -o FILE.POMDP: writes RockSample[N,K] (bench/rocksample.hpp) as a Cassandra
// .POMDP file. Exit codes follow the mforge front end: 0 ok, 2 usage, 3 cannot write, 4 internal.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "mforge/pomdp/io.hpp"
#include "mforge/support/files.hpp"
#include "rocksample.hpp"

namespace {

int fail(const mforge::Error& error) {
  std::fprintf(stderr, "%s\n", error.str().c_str());
  switch (error.code) {
    case mforge::ErrorCode::kUsage: return 2;
    case mforge::ErrorCode::kBadInput:
    case mforge::ErrorCode::kIo: return 3;
    case mforge::ErrorCode::kInternal: return 4;
  }
  return 4;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes the RockSample[N,K] POMDP (Smith & Simmons 2004) as a Cassandra .POMDP file"};
  int n = 0, k = 0;
  std::string output;
  double half_distance = 20.0;
  app.add_option("N", n, "grid size")->required();
  app.add_option("K", k, "number of rocks")->required();
  app.add_option("-o,--output", output, "output .POMDP file")->required();
  app.add_option("--half-efficiency-distance", half_distance,
                 "distance at which a check is right with probability 0.75")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  auto spec = mforge::bench::publishedRockSampleLayout(n, k);
  if (!spec) return fail(spec.error());
  spec->half_efficiency_distance = half_distance;
  auto model = mforge::bench::makeRockSample(*spec);
  if (!model) return fail(model.error());
  if (auto ok = model->validate(); !ok) {
    return fail(mforge::Error{mforge::ErrorCode::kInternal, "generated model is invalid: " + ok.error().message, {}});
  }
  if (auto written = mforge::writeFileAtomic(output, mforge::pomdp::writeCassandra(*model)); !written) {
    return fail(written.error());
  }
  return 0;
}
