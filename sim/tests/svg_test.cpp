// The SVG renderer: well-formed output, y flipped, trajectories with labelled state-change markers.
#include <string>

#include <gtest/gtest.h>

#include "mforge/sim/svg.hpp"

namespace mforge::sim {
namespace {

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(Svg, WorldAndTrajectory) {
  auto w = readOvl(
      "SCENARIO \"a <b> & c\"\nMISSION-AREA 10 10\nPP StartPlace 1 1 0.2\nPP hidden* 2 2 0.2\nOBSTACLE 5 9 1\n"
      "WALL 0 5 3 5\n\nOBJECT 8 8 1 Fixed red\n",
      "s.ovl");
  ASSERT_TRUE(w.ok()) << w.error().str();
  SvgOptions opt;
  opt.max_pixels = 100;
  Trajectory t;
  t.label = "robot 1";
  t.points = {{1, 1}, {2, 1}, {3, 2}};
  t.marks = {{0, "Start"}, {2, "GoTo"}, {9, "ignored"}};
  opt.trajectories.push_back(t);
  std::string svg = renderSvg(*w, opt);
  EXPECT_EQ(svg.rfind("<svg ", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("a &lt;b&gt; &amp; c"), std::string::npos);
  // Obstacle at y = 9 of 10 → 1 m from the top: 10 px + margin 10.
  EXPECT_NE(svg.find("<circle cx=\"60.00\" cy=\"20.00\" r=\"10.00\"/>"), std::string::npos) << svg;
  EXPECT_NE(svg.find(">StartPlace</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">hidden"), std::string::npos);
  EXPECT_NE(svg.find(">GoTo</text>"), std::string::npos);
  EXPECT_EQ(svg.find("ignored"), std::string::npos);
  EXPECT_EQ(count(svg, "<rect"), 1 + 2);  // area + two markers
  EXPECT_EQ(renderSvg(*w, opt), svg);     // deterministic
}

}  // namespace
}  // namespace mforge::sim
