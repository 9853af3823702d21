// A small SVG plot writer for experiment figures (no dependencies): line plots of y against x, and
// grouped bar charts. Axes with "nice" ticks (1, 2, 5 × 10^k), axis labels, a title and a legend.
// Deterministic: the same plot gives the same bytes (numbers printed with fixed precision).
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace mforge::experiments {

struct LineSeries {
  std::string name;
  std::vector<double> x, y;  // same length; NaN points are skipped (the line breaks there)
  bool dashed = false;
  // Optional error bars: empty, or one [lo, hi] per point (NaN: no bar at that point).
  std::vector<double> lo, hi;
  bool markers = true;  // a dot at each point (off for reference lines)
};

struct LinePlot {
  std::string title;
  std::string x_label, y_label;
  std::vector<LineSeries> series;
  int width = 760, height = 460;
  // How far error bars may widen the y axis beyond the points, as a multiple of the points' span
  // (infinite: always to the bars' ends). A longer bar is cut at the frame and drawn without its cap
  // there, so one huge interval does not flatten every line.
  double bar_reach = std::numeric_limits<double>::infinity();
  // The y values are whole numbers (ids, lanes, categories): ticks at whole numbers only.
  bool integer_y = false;
};

struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> groups;   // categories along the x axis
  std::vector<std::string> series;   // one bar per series in every group
  std::vector<std::vector<double>> values;  // values[series][group]; NaN: no bar
  std::vector<std::vector<double>> lo, hi;  // optional error bars, shaped as values (NaN: none)
  bool zero_based = true;            // the y axis starts at 0
  int width = 760, height = 460;
};

std::string renderLinePlot(const LinePlot& plot);
std::string renderBarChart(const BarChart& chart);

// Pictures from renderLinePlot / renderBarChart stacked top to bottom into one SVG, each kept whole
// as a nested <svg>; as wide as the widest.
std::string stackPictures(const std::vector<std::string>& pictures);

// Tick positions covering [lo, hi] with about `target` steps of 1, 2 or 5 × 10^k (exposed for tests).
std::vector<double> niceTicks(double lo, double hi, int target = 6);

}  // namespace mforge::experiments
