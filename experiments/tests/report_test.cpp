#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "mforge/experiments/report.hpp"
#include "mforge/experiments/svg_plot.hpp"

namespace mforge::experiments {
namespace {

TEST(Report, CsvQuotesOnlyWhatNeedsIt) {
  Table t;
  t.columns = {"name", "value"};
  t.addRow({"plain", "1.5"});
  t.addRow({"a,b", "say \"hi\""});
  EXPECT_EQ(toCsv(t), "name,value\nplain,1.5\n\"a,b\",\"say \"\"hi\"\"\"\n");
}

TEST(Report, MarkdownAlignsAndEscapes) {
  Table t;
  t.columns = {"series", "n"};
  t.addRow({"x|y", "3"});
  EXPECT_EQ(toMarkdown(t, {false, true}), "| series | n |\n|---|---:|\n| x\\|y | 3 |\n");
}

TEST(Report, FormatCell) {
  EXPECT_EQ(formatCell(1.23456, 2), "1.23");
  EXPECT_EQ(formatCell(-0.0001, 2), "0.00");
  EXPECT_EQ(formatCell(-1.5, 1), "-1.5");
  EXPECT_EQ(formatCell(std::numeric_limits<double>::quiet_NaN(), 2), "-");
}

TEST(SvgPlot, NiceTicksCoverTheRangeInRoundSteps) {
  auto t = niceTicks(-1432.5, 12.0);
  ASSERT_GE(t.size(), 3u);
  EXPECT_LE(t.front(), -1432.5);
  EXPECT_GE(t.back(), 12.0);
  const double step = t[1] - t[0];
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], step, 1e-9);
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step)));
  EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 || std::abs(mantissa - 5) < 1e-9);
  // A flat range still gets an axis.
  auto flat = niceTicks(3.0, 3.0);
  EXPECT_LT(flat.front(), 3.0);
  EXPECT_GT(flat.back(), 3.0);
}

TEST(SvgPlot, LinePlotHasSeriesLegendAndIsDeterministic) {
  LinePlot p;
  p.title = "T <1>";
  p.x_label = "cost";
  p.y_label = "payoff";
  p.series = {{"one", {0, 1, 2}, {0, 5, 3}, false, {}, {}, true}, {"two & more", {0, 2}, {1, -1}, true, {}, {}, true}};
  const std::string svg = renderLinePlot(p);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("T &lt;1&gt;"), std::string::npos);
  EXPECT_NE(svg.find("two &amp; more"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
  std::size_t lines = 0;
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) ++lines;
  EXPECT_EQ(lines, 2u);
  EXPECT_EQ(svg, renderLinePlot(p));
}

// Whole-number series (case ids, lanes) get whole-number ticks; the default keeps the finer ones.
TEST(SvgPlot, IntegerAxesHaveWholeNumberTicks) {
  LinePlot p;
  p.series = {{"case", {0, 1, 2, 3}, {12, 13, 15, 13}, false, {}, {}, false}};
  const std::string fine = renderLinePlot(p);
  EXPECT_NE(fine.find(">12.5</text>"), std::string::npos);
  p.integer_y = true;
  const std::string whole = renderLinePlot(p);
  EXPECT_EQ(whole.find(">12.5</text>"), std::string::npos);
  for (const char* tick : {">12</text>", ">13</text>", ">14</text>", ">15</text>"})
    EXPECT_NE(whole.find(tick), std::string::npos) << tick;
}

TEST(SvgPlot, ErrorBarsAreDrawnWhereGivenAndWidenTheAxis) {
  LinePlot p;
  p.series = {{"one", {0, 1, 2}, {0, 5, 3}, false, {}, {}}};
  const std::string plain = renderLinePlot(p);
  EXPECT_EQ(plain.find("<path d=\"M"), std::string::npos);  // no bars without lo / hi
  p.series[0].lo = {-1, std::nan(""), 2};
  p.series[0].hi = {1, std::nan(""), 40};
  const std::string svg = renderLinePlot(p);
  std::size_t bars = 0;
  for (std::size_t at = svg.find("<path d=\"M"); at != std::string::npos; at = svg.find("<path d=\"M", at + 1)) ++bars;
  EXPECT_EQ(bars, 2u);  // the NaN point has none
  // The y axis now reaches the top of the tallest bar (40), beyond the largest value (5).
  EXPECT_NE(svg.find(">40<"), std::string::npos);
  EXPECT_EQ(plain.find(">40<"), std::string::npos);
  // With bar_reach 0.5 the axis may grow by at most half the points' span (5): the bar to 40 is cut
  // at the frame and loses its upper cap.
  p.bar_reach = 0.5;
  const std::string cut = renderLinePlot(p);
  EXPECT_EQ(cut.find(">40<"), std::string::npos);
  const std::size_t at = cut.rfind("<path d=\"M");
  ASSERT_NE(at, std::string::npos);
  const std::string last = cut.substr(at, cut.find('>', at) - at);
  EXPECT_EQ(std::count(last.begin(), last.end(), 'H'), 1) << last;  // one cap, not two
}

TEST(SvgPlot, SeriesWithoutMarkersDrawNoDots) {
  LinePlot p;
  p.series = {{"line", {0, 1, 2}, {1, 2, 3}, false, {}, {}}};
  auto dots = [](const std::string& svg) {
    std::size_t n = 0;
    for (std::size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(dots(renderLinePlot(p)), 3u);
  p.series[0].markers = false;
  EXPECT_EQ(dots(renderLinePlot(p)), 0u);
}

TEST(SvgPlot, BarChartErrorBarsWhereGiven) {
  BarChart c;
  c.groups = {"A", "B"};
  c.series = {"s"};
  c.values = {{50, 80}};
  EXPECT_EQ(renderBarChart(c).find("<path d=\"M"), std::string::npos);
  c.lo = {{40, std::nan("")}};
  c.hi = {{60, std::nan("")}};
  const std::string svg = renderBarChart(c);
  const std::size_t first = svg.find("<path d=\"M");
  ASSERT_NE(first, std::string::npos);
  EXPECT_EQ(svg.find("<path d=\"M", first + 1), std::string::npos);  // group B has none
}

TEST(SvgPlot, BarChartDrawsOneBarPerValue) {
  BarChart c;
  c.title = "bars";
  c.y_label = "%";
  c.groups = {"A", "B"};
  c.series = {"s1", "s2", "s3"};
  c.values = {{10, 20}, {30, std::numeric_limits<double>::quiet_NaN()}, {0, 100}};
  const std::string svg = renderBarChart(c);
  std::size_t bars = 0;
  for (std::size_t at = svg.find("<title>"); at != std::string::npos; at = svg.find("<title>", at + 1)) ++bars;
  EXPECT_EQ(bars, 5u);  // the NaN value has no bar
}

}  // namespace
}  // namespace mforge::experiments
