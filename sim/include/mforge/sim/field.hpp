// Random circular-obstacle fields (`mforge sim field`): obstacles are added one by one until the
// union of the discs covers `density` of the mission area (measured on the coverage grid of
// geometry.hpp), keeping discs of radius `clear` around the start and the goal free.
//
// Deterministic: the same FieldOptions (seed included) give the same World on every platform — the
// generator uses its own xoshiro256** stream and its own uniform mapping, never
// std::uniform_*_distribution (whose output the standard leaves to the implementation).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "mforge/sim/world.hpp"
#include "mforge/support/error.hpp"

namespace mforge::sim {

struct FieldOptions {
  double density = 0.2;       // target fraction of the area covered, in [0, 0.6]
  double width = 50.0;        // mission area (m)
  double height = 50.0;
  std::uint64_t seed = 1;
  double radius_min = 0.5;    // obstacle radii uniform in [radius_min, radius_max]
  double radius_max = 2.0;
  std::optional<Vec2> start;  // default (2, H/2); written as PP StartPlace
  std::optional<Vec2> goal;   // default (W - 2, H/2); written as PP Goal
  double clear = 1.5;         // free radius around start and goal (m), on top of the obstacle's radius
  double tolerance = 0.002;   // stop once |coverage - density| <= tolerance (widened to the share of
                              // one smallest disc in small areas, never beyond 0.01)
  std::uint64_t max_attempts = 2'000'000;  // candidate discs tried before giving up

  // Usage errors (kUsage) for inconsistent options.
  Expected<void> validate() const;
};

enum class FieldTermination { kReachedDensity, kAttemptsExhausted };

struct FieldSummary {
  FieldTermination termination = FieldTermination::kReachedDensity;
  double coverage = 0.0;       // achieved (grid measure)
  std::uint64_t attempts = 0;  // candidates drawn
  double cell = 0.0;           // grid cell used
};

// Generates the field. Returns kBadInput when the density cannot be reached within tolerance
// (e.g. the clear zones leave too little room), kUsage when the options are invalid.
Expected<World> generateField(const FieldOptions& options, FieldSummary* summary = nullptr);

}  // namespace mforge::sim
