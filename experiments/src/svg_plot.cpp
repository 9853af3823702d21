#include "mforge/experiments/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include <fmt/format.h>

#include "mforge/experiments/report.hpp"

namespace mforge::experiments {

namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf"};
constexpr int kPaletteSize = static_cast<int>(sizeof kPalette / sizeof kPalette[0]);

// Plot area inside the picture: room for the title above, tick labels and axis labels left and
// below, the legend on the right.
struct Frame {
  double left, top, right, bottom;
  double x0, x1, y0, y1;  // data range shown

  double px(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  double py(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }
};

const char* colour(int i) { return kPalette[i % kPaletteSize]; }

std::string num(double v) { return formatCell(v, 2); }

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Digits after the point that tell ticks `step` apart.
int tickDecimals(double step) {
  return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
}

std::string text(double x, double y, const std::string& s, const char* anchor, int size = 13,
                 const std::string& extra = "") {
  return fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{}\"{}>{}</text>\n", num(x), num(y),
                     size, anchor, extra, escape(s));
}

std::string header(int width, int height, const std::string& title) {
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n",
      width, height);
  s += fmt::format("<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"white\"/>\n", width, height);
  s += text(width / 2.0, 28, title, "middle", 16, " font-weight=\"bold\"");
  return s;
}

// Horizontal grid lines, y ticks with labels, the axis box and the y label.
std::string yAxis(const Frame& f, const std::vector<double>& ticks, const std::string& label) {
  std::string s;
  const int decimals = ticks.size() > 1 ? tickDecimals(ticks[1] - ticks[0]) : 0;
  for (double t : ticks) {
    double y = f.py(t);
    s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#dddddd\"/>\n", num(f.left), num(y),
                     num(f.right), num(y));
    s += text(f.left - 8, y + 4, formatCell(t, decimals), "end", 12);
  }
  s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333333\"/>\n",
                   num(f.left), num(f.top), num(f.right - f.left), num(f.bottom - f.top));
  double cy = (f.top + f.bottom) / 2;
  s += text(18, cy, label, "middle", 13, fmt::format(" transform=\"rotate(-90 18 {})\"", num(cy)));
  return s;
}

struct LegendEntry {
  std::string name;
  const char* colour;
  bool dashed;
  bool bar;
};

std::string legend(const Frame& f, const std::vector<LegendEntry>& entries) {
  std::string s;
  double x = f.right + 16, y = f.top + 8;
  for (const auto& e : entries) {
    if (e.bar) {
      s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"18\" height=\"12\" fill=\"{}\"/>\n", num(x), num(y - 4),
                       e.colour);
    } else {
      s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"2\"{}/>\n",
                       num(x), num(y + 2), num(x + 18), num(y + 2), e.colour,
                       e.dashed ? " stroke-dasharray=\"6 3\"" : "");
    }
    s += text(x + 24, y + 7, e.name, "start", 12);
    y += 20;
  }
  return s;
}

// A vertical error bar at pixel column x over the data interval [lo, hi], cut at the frame's data
// range; each end that is not cut gets a 3 px cap. `style` holds the path's stroke attributes.
std::string errorBar(const Frame& f, double x, double lo, double hi, const std::string& style) {
  const bool cut_lo = lo < f.y0, cut_hi = hi > f.y1;
  const double y0 = f.py(std::max(lo, f.y0)), y1 = f.py(std::min(hi, f.y1));
  std::string d = fmt::format("M{} {}V{}", num(x), num(y0), num(y1));
  if (!cut_lo) d += fmt::format("M{} {}H{}", num(x - 3), num(y0), num(x + 3));
  if (!cut_hi) d += fmt::format("M{} {}H{}", num(x - 3), num(y1), num(x + 3));
  return fmt::format("<path d=\"{}\" {}/>\n", d, style);
}

void range(const std::vector<double>& v, double& lo, double& hi) {
  for (double d : v)
    if (!std::isnan(d)) lo = std::min(lo, d), hi = std::max(hi, d);
}

}  // namespace

std::vector<double> niceTicks(double lo, double hi, int target) {
  if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    double pad = std::max(1.0, std::abs(hi) * 0.1);
    lo -= pad, hi += pad;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  const double first = std::floor(lo / step + 1e-9), last = std::ceil(hi / step - 1e-9);
  std::vector<double> ticks;
  for (double k = first; k <= last; ++k) ticks.push_back(k * step);
  if (ticks.size() < 2) ticks.push_back(ticks.back() + step);
  return ticks;
}

std::string renderLinePlot(const LinePlot& plot) {
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const auto& s : plot.series) range(s.x, xlo, xhi), range(s.y, ylo, yhi);
  // Error bars widen the axis, by at most bar_reach times the points' span on either side.
  double blo = std::numeric_limits<double>::infinity(), bhi = -blo;
  for (const auto& s : plot.series) range(s.lo, blo, bhi), range(s.hi, blo, bhi);
  if (blo <= bhi) {
    if (ylo <= yhi) {  // with points to measure the span by; bars alone set the axis
      const double reach = plot.bar_reach * std::max(yhi - ylo, 1.0);
      blo = std::max(blo, ylo - reach);
      bhi = std::min(bhi, yhi + reach);
    }
    ylo = std::min(ylo, blo);
    yhi = std::max(yhi, bhi);
  }
  if (xlo > xhi) xlo = 0, xhi = 1;
  if (ylo > yhi) ylo = 0, yhi = 1;
  auto xt = niceTicks(xlo, xhi), yt = niceTicks(ylo, yhi);
  if (plot.integer_y && yt.size() >= 2 && yt[1] - yt[0] < 1.0) {  // a short range: every whole number
    const double first = std::floor(ylo), last = std::max(std::ceil(yhi), first + 1.0);
    yt.clear();
    for (double k = first; k <= last; ++k) yt.push_back(k);
  }
  Frame f{80, 50, plot.width - 220.0, plot.height - 60.0, xt.front(), xt.back(), yt.front(), yt.back()};

  std::string s = header(plot.width, plot.height, plot.title);
  s += yAxis(f, yt, plot.y_label);
  const int xdec = tickDecimals(xt[1] - xt[0]);
  for (double t : xt) {
    double x = f.px(t);
    s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#333333\"/>\n", num(x), num(f.bottom),
                     num(x), num(f.bottom + 5));
    s += text(x, f.bottom + 20, formatCell(t, xdec), "middle", 12);
  }
  s += text((f.left + f.right) / 2, plot.height - 16, plot.x_label, "middle");

  std::vector<LegendEntry> entries;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const LineSeries& ser = plot.series[i];
    const char* c = colour(static_cast<int>(i));
    const std::string dash = ser.dashed ? " stroke-dasharray=\"6 3\"" : "";
    std::string points;
    auto flush = [&] {
      if (!points.empty())
        s += fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"2\"{} points=\"{}\"/>\n", c, dash,
                         points);
      points.clear();
    };
    for (std::size_t k = 0; k < ser.x.size() && k < ser.y.size(); ++k) {
      if (std::isnan(ser.x[k]) || std::isnan(ser.y[k])) {
        flush();
        continue;
      }
      if (!points.empty()) points += ' ';
      points += num(f.px(ser.x[k])) + "," + num(f.py(ser.y[k]));
    }
    flush();
    // Error bars, half transparent, under the points.
    const std::string bar_style = fmt::format("stroke=\"{}\" stroke-width=\"1.5\" stroke-opacity=\"0.5\" fill=\"none\"{}", c, dash);
    for (std::size_t k = 0; k < ser.x.size() && k < ser.lo.size() && k < ser.hi.size(); ++k) {
      if (std::isnan(ser.x[k]) || std::isnan(ser.lo[k]) || std::isnan(ser.hi[k])) continue;
      s += errorBar(f, f.px(ser.x[k]), ser.lo[k], ser.hi[k], bar_style);
    }
    for (std::size_t k = 0; ser.markers && k < ser.x.size() && k < ser.y.size(); ++k) {
      if (std::isnan(ser.x[k]) || std::isnan(ser.y[k])) continue;
      s += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"3\" fill=\"{}\"/>\n", num(f.px(ser.x[k])),
                       num(f.py(ser.y[k])), c);
    }
    entries.push_back({ser.name, c, ser.dashed, false});
  }
  s += legend(f, entries);
  return s + "</svg>\n";
}

std::string renderBarChart(const BarChart& chart) {
  double lo = chart.zero_based ? 0.0 : std::numeric_limits<double>::infinity(), hi = chart.zero_based ? 0.0 : -lo;
  for (const auto& v : chart.values) range(v, lo, hi);
  for (const auto& v : chart.lo) range(v, lo, hi);
  for (const auto& v : chart.hi) range(v, lo, hi);
  if (lo > hi) lo = 0, hi = 1;
  // Headroom above the tallest bar, so a bar at the top tick does not merge into the frame.
  auto yt = niceTicks(lo, hi + 0.05 * (hi - lo));
  const double groups = std::max<double>(1, static_cast<double>(chart.groups.size()));
  Frame f{80, 50, chart.width - 220.0, chart.height - 60.0, 0.0, groups, yt.front(), yt.back()};

  std::string s = header(chart.width, chart.height, chart.title);
  s += yAxis(f, yt, chart.y_label);
  const double group_w = (f.right - f.left) / groups;
  const double nser = std::max<double>(1, static_cast<double>(chart.series.size()));
  const double bar_w = group_w * 0.8 / nser;
  const double base = f.py(std::clamp(0.0, f.y0, f.y1));
  for (std::size_t g = 0; g < chart.groups.size(); ++g) {
    double gx = f.left + group_w * static_cast<double>(g);
    s += text(gx + group_w / 2, f.bottom + 20, chart.groups[g], "middle", 12);
    for (std::size_t k = 0; k < chart.series.size() && k < chart.values.size(); ++k) {
      if (g >= chart.values[k].size() || std::isnan(chart.values[k][g])) continue;
      double v = f.py(chart.values[k][g]);
      double x = gx + group_w * 0.1 + bar_w * static_cast<double>(k);
      s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"><title>{}: {}</title></rect>\n",
                       num(x), num(std::min(v, base)), num(bar_w * 0.92), num(std::abs(base - v)),
                       colour(static_cast<int>(k)), escape(chart.series[k]), formatCell(chart.values[k][g], 2));
      // The error bar, in dark grey over the bar's centre.
      if (k < chart.lo.size() && k < chart.hi.size() && g < chart.lo[k].size() && g < chart.hi[k].size() &&
          !std::isnan(chart.lo[k][g]) && !std::isnan(chart.hi[k][g]))
        s += errorBar(f, x + bar_w * 0.46, chart.lo[k][g], chart.hi[k][g],
                      "stroke=\"#333333\" stroke-width=\"1.2\" fill=\"none\"");
    }
  }
  std::vector<LegendEntry> entries;
  for (std::size_t k = 0; k < chart.series.size(); ++k) entries.push_back({chart.series[k], colour(static_cast<int>(k)), false, true});
  s += legend(f, entries);
  return s + "</svg>\n";
}

namespace {
// The value of the first `name="..."` attribute of `svg` as a number (0 when absent).
double attribute(const std::string& svg, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t at = svg.find(key);
  return at == std::string::npos ? 0.0 : std::atof(svg.c_str() + at + key.size());
}
}  // namespace

std::string stackPictures(const std::vector<std::string>& pictures) {
  double width = 0, height = 0;
  for (const std::string& p : pictures) width = std::max(width, attribute(p, "width"));
  std::string body;
  for (const std::string& p : pictures) {
    const std::size_t at = p.find("<svg ");
    if (at == std::string::npos) continue;
    body += p.substr(0, at) + fmt::format("<svg x=\"0\" y=\"{}\" ", num(height)) + p.substr(at + 5);
    if (body.back() != '\n') body += '\n';
    height += attribute(p, "height");
  }
  return fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\">\n"
                     "<rect x=\"0\" y=\"0\" width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n{2}</svg>\n",
                     num(width), num(height), body);
}

}  // namespace mforge::experiments
