// The deliberative layer: planned paths are free at the clearance (checked by an independent test
// of discs against the world), deterministic by seed, shortened, refused where the ends are blocked,
// not found where no path exists, and the waypoint mission they become crosses a dense field that the
// reactive GoTo alone does not.
#include <gtest/gtest.h>

#include <cmath>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/goal_mission.hpp"
#include "mforge/plan/planner.hpp"
#include "mforge/sim/field.hpp"
#include "mforge/sim/geometry.hpp"
#include "mforge/sim/run.hpp"

namespace mforge::plan {
namespace {

sim::World denseField(double density, std::uint64_t seed) {
  sim::FieldOptions o;
  o.width = 100;
  o.height = 100;
  o.density = density;
  o.seed = seed;
  o.start = sim::Vec2{5, 50};
  o.goal = sim::Vec2{95, 50};
  auto w = sim::generateField(o);
  EXPECT_TRUE(w.ok());
  return w ? *w : sim::World{};
}

// Independent of FreeSpace: a disc of radius clearance - 1e-6 at every point 1 cm apart along the
// path overlaps no solid (sim::collides, CGAL), and stays in the mission area.
void expectFree(const sim::World& world, const std::vector<sim::Vec2>& path, double clearance) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    const sim::Vec2 a = path[i - 1], b = path[i];
    const int steps = std::max(1, static_cast<int>(std::hypot(b.x - a.x, b.y - a.y) / 0.01));
    for (int k = 0; k <= steps; ++k) {
      const double t = static_cast<double>(k) / steps;
      const sim::Vec2 p{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
      ASSERT_FALSE(sim::collides(world, p, clearance - 1e-6)) << "segment " << i << " at (" << p.x << ", " << p.y << ")";
      ASSERT_TRUE(p.x >= clearance - 1e-6 && p.x <= world.width - clearance + 1e-6 && p.y >= clearance - 1e-6 &&
                  p.y <= world.height - clearance + 1e-6);
    }
  }
}

TEST(Planner, DensePathIsFreeShortenedAndDeterministic) {
  const sim::World world = denseField(0.3, 4);
  PlanOptions o;
  o.clearance = 0.5;
  auto a = planPath(world, {5, 50}, {95, 50}, o);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(a->found);
  EXPECT_GT(a->iterations, 0);  // the straight line is blocked: RRT-Connect ran
  ASSERT_GE(a->waypoints.size(), 3u);
  EXPECT_EQ(a->waypoints.front(), (sim::Vec2{5, 50}));
  EXPECT_EQ(a->waypoints.back(), (sim::Vec2{95, 50}));
  expectFree(world, a->raw, o.clearance);
  expectFree(world, a->waypoints, o.clearance);
  EXPECT_LE(a->length, a->raw_length + 1e-9);
  EXPECT_GE(a->length, 90.0);
  EXPECT_GE(a->min_clearance, o.clearance);
  // The same seed gives the same path, in the same process too (OMPL's own generators are not used).
  auto b = planPath(world, {5, 50}, {95, 50}, o);
  ASSERT_TRUE(b.ok() && b->found);
  EXPECT_EQ(a->raw, b->raw);
  EXPECT_EQ(a->waypoints, b->waypoints);
  o.seed = 2;
  auto c = planPath(world, {5, 50}, {95, 50}, o);
  ASSERT_TRUE(c.ok() && c->found);
  EXPECT_NE(a->raw, c->raw);
  expectFree(world, c->waypoints, o.clearance);
}

TEST(Planner, OpenWorldIsOneSegmentAndBlockedEndsAreRefused) {
  sim::World open;
  open.has_area = true;
  open.width = 50;
  open.height = 30;
  auto p = planPath(open, {2, 2}, {48, 28}, PlanOptions{});
  ASSERT_TRUE(p.ok() && p->found);
  EXPECT_EQ(p->waypoints.size(), 2u);
  EXPECT_EQ(p->iterations, 0);
  EXPECT_NEAR(p->length, std::hypot(46.0, 26.0), 1e-9);

  sim::World one = open;
  one.obstacles.push_back(sim::Obstacle{{25, 15}, 2.0, {}});
  auto around = planPath(one, {20, 15}, {30, 15}, PlanOptions{});
  ASSERT_TRUE(around.ok() && around->found);
  EXPECT_GE(around->waypoints.size(), 3u);  // it goes around
  expectFree(one, around->waypoints, PlanOptions{}.clearance);
  auto inside = planPath(one, {25.5, 15}, {40, 15}, PlanOptions{});
  ASSERT_FALSE(inside.ok());
  EXPECT_EQ(inside.error().code, ErrorCode::kBadInput);
  EXPECT_NE(inside.error().message.find("start"), std::string::npos) << inside.error().message;
  auto edge = planPath(open, {2, 2}, {49.9, 15}, PlanOptions{});  // closer to the area's edge than the clearance
  ASSERT_FALSE(edge.ok());
  EXPECT_NE(edge.error().message.find("goal"), std::string::npos);
  PlanOptions bad;
  bad.clearance = 0.1;  // less than the robot
  EXPECT_EQ(planPath(open, {2, 2}, {48, 28}, bad).error().code, ErrorCode::kUsage);
}

TEST(Planner, NoPathInsideARingIsNotFound) {
  sim::World ring;
  ring.has_area = true;
  ring.width = 40;
  ring.height = 40;
  for (int k = 0; k < 36; ++k) {  // touching discs of radius 1 on a circle of radius 8 around (20, 20)
    const double t = k * 2.0 * M_PI / 36;
    ring.obstacles.push_back(sim::Obstacle{{20 + 8 * std::cos(t), 20 + 8 * std::sin(t)}, 1.0, {}});
  }
  PlanOptions o;
  o.max_iterations = 2000;
  std::vector<int> reported;
  o.progress = [&reported](int done, int budget) {
    EXPECT_EQ(budget, 2000);
    reported.push_back(done);
  };
  auto p = planPath(ring, {20, 20}, {3, 3}, o);
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_FALSE(p->found);
  EXPECT_EQ(p->iterations, 2000);
  EXPECT_TRUE(p->waypoints.empty());
  // Every tenth of the budget, the last at the budget itself.
  std::vector<int> tenths;
  for (int k = 1; k <= 10; ++k) tenths.push_back(200 * k);
  EXPECT_EQ(reported, tenths);

  // A path RRT-Connect finds within the first tenth reports nothing, and the progress callback does
  // not change the path. (One disc on the straight line, so the planner runs.)
  sim::World one;
  one.has_area = true;
  one.width = 50;
  one.height = 30;
  one.obstacles.push_back(sim::Obstacle{{25, 15}, 3.0, {}});
  reported.clear();
  auto quick = planPath(one, {2, 15}, {48, 15}, o);
  ASSERT_TRUE(quick.ok() && quick->found);
  ASSERT_GT(quick->iterations, 0);
  ASSERT_LT(quick->iterations, 200);
  EXPECT_TRUE(reported.empty());
  o.progress = nullptr;
  auto silent = planPath(one, {2, 15}, {48, 15}, o);
  ASSERT_TRUE(silent.ok() && silent->found);
  EXPECT_EQ(quick->raw, silent->raw);
  EXPECT_GT(quick->raw.size(), 2u);
}

TEST(Planner, TheWaypointMissionCrossesADenseFieldGoToAloneDoesNot) {
  const sim::World world = denseField(0.3, 4);
  PlanOptions o;
  auto p = planPath(world, {5, 50}, {95, 50}, o);
  ASSERT_TRUE(p.ok() && p->found);
  const std::string text = pathMissionCdl(*p, waypointMission(o.clearance));
  auto planned = cdl::loadMissionText(text, "planned.cdl");
  ASSERT_TRUE(planned.ok()) << planned.error().message;
  // Start, a Via state per corner, Go, Done.
  ASSERT_EQ(planned->mission.robots.size(), 1u);
  sim::RunOptions run;
  run.max_steps = 3000;
  auto r = sim::runMission(planned->mission, world, run);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->completed);
  EXPECT_EQ(r->collisions, 0);
  EXPECT_EQ(r->states_visited, static_cast<int>(p->waypoints.size()) + 1);  // Start, vias, Go, Done
  // The reactive layer alone (GoTo straight to the goal, same avoidance) stays trapped.
  cdl::GoalMission direct = waypointMission(o.clearance);
  direct.goal_x = 95;
  direct.goal_y = 50;
  auto alone = cdl::loadMissionText(cdl::goalMissionCdl(direct), "direct.cdl");
  ASSERT_TRUE(alone.ok());
  auto d = sim::runMission(alone->mission, world, run);
  ASSERT_TRUE(d.ok());
  EXPECT_FALSE(d->completed);
}

}  // namespace
}  // namespace mforge::plan
