// Pictures of one robot's run log (docs/sim.md "Plotting a run log", `mforge sim plot-log`): what a
// learning robot did over time, from the records `mforge run --log` writes. Stacked line plots, each
// drawn only when the log has its data:
//   * the distance to the current goal;
//   * learning momentum (the "lm" key): the three gains; the sphere of influence and the wander
//     persistence; the situation of each re-assessment;
//   * the CBR selector (the "cbr" key): the case applied; its gains; its sphere and noise persistence;
//   * the assemblage the first FSA runs, one lane each; QLEARN's reward of each decision (the "q" key).
// Deterministic: the same log gives the same bytes.
#pragma once

#include <string>
#include <vector>

#include "mforge/support/error.hpp"

namespace mforge::experiments {

struct LogPlotOptions {
  std::string robot;      // the robot's name in the log's header; empty: the first robot
  bool all_robots = false;  // every robot of the header, one after the other (excludes `robot`)
  int max_points = 2000;  // per line: a longer log is drawn from every k-th record (k as small as fits)
};

struct LogPlot {
  std::string svg;
  std::string robot;                // the first robot drawn
  std::vector<std::string> robots;  // every robot drawn, in header order (one unless all_robots)
  std::int64_t steps = 0;           // the drawn robots' step records read (with all_robots: every robot's)
  std::vector<std::string> panels;  // titles of the panels drawn, top to bottom
};

// Reads `log_path` (sim::RunLogReader, streaming) and draws the robot's panels (with all_robots,
// each robot's below the previous one's, skipping robots with nothing to draw). Errors: the reader's
// (kIo, kBadInput at file:line:col); kUsage for a robot the log does not have or bad options.
Expected<LogPlot> plotRunLog(const std::string& log_path, const LogPlotOptions& options);

}  // namespace mforge::experiments
