// SVG drawings of a world and, optionally, robot trajectories (for `mforge sim show` and
// `mforge run --svg`). World coordinates are metres with y up; the SVG flips y so north is up.
// Output is deterministic (fixed number formatting, file order).
#pragma once

#include <string>
#include <vector>

#include "mforge/sim/world.hpp"

namespace mforge::sim {

struct Trajectory {
  std::string label;        // e.g. "robot 1"
  std::vector<Vec2> points; // positions, in order
  // A marker at points[index] labelled with the FSA state entered there.
  struct Mark {
    std::size_t index = 0;
    std::string label;
  };
  std::vector<Mark> marks;
};

struct SvgOptions {
  double max_pixels = 900.0;   // the longer side of the drawing, in pixels
  bool labels = true;          // draw place/object labels (names ending in '*' are never labelled)
  bool regions = true;         // draw boundaries, rooms, areas
  std::vector<Trajectory> trajectories;
  double time = 0.0;           // where MOVING objects are drawn (their path is drawn too)
};

std::string renderSvg(const World& world, const SvgOptions& options = {});

}  // namespace mforge::sim
