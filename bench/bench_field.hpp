// The benchmarks' generated field: 100 x 100 m, start (5, 50), goal (95, 50) (experiment 1's layout).
#pragma once

#include <cstdint>

#include "mforge/sim/field.hpp"

namespace mforge::bench {

inline sim::FieldOptions benchFieldOptions(double density, std::uint64_t seed) {
  sim::FieldOptions o;
  o.density = density;
  o.width = o.height = 100.0;
  o.seed = seed;
  o.start = sim::Vec2{5.0, 50.0};
  o.goal = sim::Vec2{95.0, 50.0};
  return o;
}

}  // namespace mforge::bench
