// Collision, clearance, sensing and ray queries against hand-computed answers.
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "mforge/sim/geometry.hpp"

namespace mforge::sim {
namespace {

// A 20x20 world: obstacle 0 at (10,10) r 1, obstacle 1 at (15,10) r 2, a wall along x = 5 from
// y = 0 to y = 20 (two segments), a post at (18,18), a red object at (3,3) d 2, an orange one at
// (12,3) d 1.
World sample() {
  auto w = readOvl(
      "MISSION-AREA 20 20\n"
      "OBSTACLE 10 10 1\n"
      "OBSTACLE 15 10 2\n"
      "WALL \"west\" 5 0 5 10 5 20\n"
      "\n"
      "WALL \"post\" 18 18\n"
      "\n"
      "OBJECT 3 3 2 Fixed red\n"
      "OBJECT 12 3 1 Movable orange\n",
      "g.ovl");
  EXPECT_TRUE(w.ok()) << w.error().str();
  return *w;
}

TEST(Geometry, DiscCollisions) {
  World w = sample();
  EXPECT_FALSE(collides(w, {8.7, 10}));      // 1.3 from the centre: clearance 0.3 > 0.25
  EXPECT_TRUE(collides(w, {8.76, 10}));      // 1.24 < 1.25
  EXPECT_TRUE(collides(w, {8.75, 10}));      // touching counts
  EXPECT_FALSE(collides(w, {5.26, 3}));      // 0.26 from the wall
  EXPECT_TRUE(collides(w, {5.2, 3}));
  EXPECT_TRUE(collides(w, {18, 18.2}));      // the post
  EXPECT_FALSE(collides(w, {3, 3}));         // objects never collide
  EXPECT_FALSE(collides(w, {12.5, 10}, 0.0)); // a point 2.5 from both centres: outside r 1 and r 2
}

TEST(Geometry, CollisionList) {
  World w = sample();
  // (12.6, 10): 2.6 from obstacle 0 (reach 1.25) no; 2.4 from obstacle 1 (reach 2.25)... no.
  EXPECT_TRUE(collisions(w, {12.6, 10}).empty());
  // (12.5, 10) r 1.6: reaches obstacle 0 (2.5 <= 2.6) and obstacle 1 (2.5 <= 3.6).
  auto c = collisions(w, {12.5, 10}, 1.6);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0], (SolidRef{SolidKind::kObstacle, 0, 0}));
  EXPECT_EQ(c[1], (SolidRef{SolidKind::kObstacle, 1, 0}));
  // Straddling the joint of the west wall: both segments.
  auto d = collisions(w, {5.1, 10});
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], (SolidRef{SolidKind::kWall, 0, 0}));
  EXPECT_EQ(d[1], (SolidRef{SolidKind::kWall, 0, 1}));
}

TEST(Geometry, NearestSolid) {
  World w = sample();
  auto n = nearestSolid(w, {10, 13});
  ASSERT_TRUE(n);
  EXPECT_EQ(n->solid, (SolidRef{SolidKind::kObstacle, 0, 0}));
  EXPECT_DOUBLE_EQ(n->distance, 2.0);
  EXPECT_DOUBLE_EQ(n->closest.x, 10);
  EXPECT_DOUBLE_EQ(n->closest.y, 11);
  auto m = nearestSolid(w, {6, 15});
  ASSERT_TRUE(m);
  EXPECT_EQ(m->solid, (SolidRef{SolidKind::kWall, 0, 1}));
  EXPECT_DOUBLE_EQ(m->distance, 1.0);
  EXPECT_DOUBLE_EQ(m->closest.y, 15);
  auto inside = nearestSolid(w, {15, 10.5});
  ASSERT_TRUE(inside);
  EXPECT_DOUBLE_EQ(inside->distance, -1.5);
  EXPECT_FALSE(nearestSolid(World{}, {0, 0}));
}

TEST(Geometry, SenseObstaclesEgocentric) {
  World w = sample();
  Pose pose{{10, 7}, std::acos(-1.0) / 2};  // facing north
  auto s = senseObstacles(w, pose, 3.0);
  // Obstacle 0: edge at distance 2. Obstacle 1: centre (15,10), |(5,3)| = 5.83 - 2 = 3.83 > 3.
  // Wall at x = 5: 5 m away.
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].kind, Sensed::Kind::kObstacle);
  EXPECT_EQ(s[0].index, 0);
  EXPECT_DOUBLE_EQ(s[0].distance, 2.0);
  EXPECT_DOUBLE_EQ(s[0].offset.x, 0.0);
  EXPECT_DOUBLE_EQ(s[0].offset.y, 3.0);
  EXPECT_NEAR(s[0].local.x, 3.0, 1e-12);  // straight ahead
  EXPECT_NEAR(s[0].local.y, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(s[0].radius, 1.0);
  auto far = senseObstacles(w, pose, 5.0);
  // Obstacle 0 (2), obstacle 1 (3.83), wall segment 0 at (5,7) (5); segment 1's nearest point (5,10) is 5.83.
  ASSERT_EQ(far.size(), 3u);
  EXPECT_EQ(far[0].index, 0);
  EXPECT_EQ(far[1].index, 1);
  EXPECT_EQ(far[2].kind, Sensed::Kind::kWall);
  EXPECT_DOUBLE_EQ(far[2].distance, 5.0);
  EXPECT_DOUBLE_EQ(far[2].offset.x, -5.0);
  EXPECT_NEAR(far[2].local.y, 5.0, 1e-12);  // to the left when facing north
}

// The nearest max_count are the first max_count of the full list, in the same order, with the same
// bits: on random worlds whose obstacles sit on a coarse grid with repeated radii (so many ties in
// distance, broken by kind and index), with walls and posts, from random poses.
TEST(Geometry, SenseNearestIsThePrefixOfTheFullList) {
  std::mt19937_64 rng(7);
  auto same = [](const Sensed& a, const Sensed& b) {
    return a.kind == b.kind && a.index == b.index && a.segment == b.segment && a.class_bits == b.class_bits &&
           std::memcmp(&a.offset, &b.offset, sizeof a.offset) == 0 && std::memcmp(&a.local, &b.local, sizeof a.local) == 0 &&
           std::memcmp(&a.radius, &b.radius, sizeof a.radius) == 0 &&
           std::memcmp(&a.distance, &b.distance, sizeof a.distance) == 0;
  };
  long compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::string ovl = "MISSION-AREA 40 40\n";
    const int obstacles = 50 + static_cast<int>(rng() % 300);
    for (int i = 0; i < obstacles; ++i)
      ovl += "OBSTACLE " + std::to_string(rng() % 41) + " " + std::to_string(rng() % 41) + " " +
             std::to_string(1 + rng() % 2) + "\n";
    ovl += "WALL \"w\" 0 0 40 0 40 40\n\nWALL \"post\" 20 20\n\n";
    for (int i = 0; i < 30; ++i)
      ovl += "OBJECT " + std::to_string(rng() % 41) + " " + std::to_string(rng() % 41) + " 1 Fixed red\n";
    auto w = readOvl(ovl, "t.ovl");
    ASSERT_TRUE(w.ok()) << w.error().str();
    for (int k = 0; k < 10; ++k) {
      Pose pose{{static_cast<double>(rng() % 41), static_cast<double>(rng() % 41)}, static_cast<double>(rng() % 628) / 100.0};
      const double range = k % 3 == 0 ? 1000.0 : 3.0 + static_cast<double>(rng() % 20);
      const auto all = senseObstacles(*w, pose, range);
      const auto objects = senseObjects(*w, pose, range);
      for (std::size_t count : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{128}, all.size(), all.size() + 5}) {
        const auto nearest = senseObstacles(*w, pose, range, count);
        ASSERT_EQ(nearest.size(), std::min(count, all.size()));
        for (std::size_t i = 0; i < nearest.size(); ++i, ++compared) ASSERT_TRUE(same(nearest[i], all[i])) << trial << " " << i;
        const auto near_objects = senseObjects(*w, pose, range, ~0u, 0.0, count);
        ASSERT_EQ(near_objects.size(), std::min(count, objects.size()));
        for (std::size_t i = 0; i < near_objects.size(); ++i, ++compared) ASSERT_TRUE(same(near_objects[i], objects[i]));
      }
    }
  }
  EXPECT_GT(compared, 50000);
}

// The obstacle grid changes no answer: senseObstacles and collides with an ObstacleIndex give the same
// solids, bits and order as the full scans, on random worlds with ties (a coarse lattice of centres,
// repeated radii), duplicates, one-row and empty worlds, with and without walls, from poses inside,
// on cell borders and far outside the obstacles' box, for short and long ranges and every count.
TEST(Geometry, ObstacleIndexGivesTheFullScansAnswers) {
  std::mt19937_64 rng(11);
  auto same = [](const Sensed& a, const Sensed& b) {
    return a.kind == b.kind && a.index == b.index && a.segment == b.segment &&
           std::memcmp(&a.offset, &b.offset, sizeof a.offset) == 0 && std::memcmp(&a.local, &b.local, sizeof a.local) == 0 &&
           std::memcmp(&a.radius, &b.radius, sizeof a.radius) == 0 &&
           std::memcmp(&a.distance, &b.distance, sizeof a.distance) == 0;
  };
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * static_cast<double>(rng() % 1000001) / 1e6; };
  long compared = 0, hits = 0, tests = 0;
  for (int trial = 0; trial < 60; ++trial) {
    World w;
    const int shape = trial % 6;
    const int n = shape == 5 ? 0 : 1 + static_cast<int>(rng() % 600);
    for (int i = 0; i < n; ++i) {
      Obstacle o;
      if (shape == 0) o.center = Vec2{static_cast<double>(rng() % 41), static_cast<double>(rng() % 41)};  // lattice
      else if (shape == 1) o.center = Vec2{uni(-50, 150), 20.0};                                          // one row
      else o.center = Vec2{uni(0, 100), uni(0, 100)};
      o.radius = shape == 0 ? static_cast<double>(1 + rng() % 2) : uni(0.0, shape == 4 ? 8.0 : 2.0);
      w.obstacles.push_back(o);
      if (rng() % 17 == 0) w.obstacles.push_back(o);  // a duplicate
    }
    if (trial % 2 == 0) {
      Wall wall;
      wall.points = {Vec2{0, 0}, Vec2{100, 0}, Vec2{100, 100}};
      w.walls.push_back(wall);
    }
    const ObstacleIndex index(w);
    ASSERT_EQ(index.size(), w.obstacles.size());
    for (int k = 0; k < 25; ++k) {
      Vec2 p;
      if (k % 5 == 0) p = Vec2{uni(-3000, 3000), uni(-3000, 3000)};  // mostly far outside
      else if (k % 5 == 1 && !w.obstacles.empty()) p = w.obstacles[rng() % w.obstacles.size()].center;  // on a centre
      else p = Vec2{std::round(uni(-10, 110)), std::round(uni(-10, 110))};  // whole numbers: cell borders
      const Pose pose{p, uni(0, 6.28)};
      const double range = k % 3 == 0 ? 1000.0 : uni(0.0, 30.0);
      for (std::size_t count : {std::size_t{0}, std::size_t{1}, std::size_t{5}, std::size_t{128}, std::size_t{100000}}) {
        const auto full = senseObstacles(w, pose, range, count);
        const auto fast = senseObstacles(w, index, pose, range, count);
        ASSERT_EQ(fast.size(), full.size()) << trial << " " << k << " " << count;
        for (std::size_t i = 0; i < full.size(); ++i, ++compared) ASSERT_TRUE(same(fast[i], full[i])) << trial << " " << k << " " << i;
      }
      for (double radius : {0.25, 3.0}) {
        const bool hit = collides(w, p, radius);
        ASSERT_EQ(collides(w, index, p, radius), hit) << trial << " " << k;
        hits += hit;
        ++tests;
      }
    }
  }
  EXPECT_GT(compared, 100000);
  EXPECT_GT(hits, 50);          // both answers occur
  EXPECT_GT(tests - hits, 50);
}

// With a memory of the previous call (SenseMemory, one per robot) the answers stay the full scan's:
// random walks with steps of up to 0.5 m and occasional jumps, the count and range changing now and
// then, one memory carried from world to world.
TEST(Geometry, SenseMemoryChangesNoAnswer) {
  std::mt19937_64 rng(23);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * static_cast<double>(rng() % 1000001) / 1e6; };
  auto same = [](const Sensed& a, const Sensed& b) {
    return a.kind == b.kind && a.index == b.index && a.segment == b.segment &&
           std::memcmp(&a.offset, &b.offset, sizeof a.offset) == 0 && std::memcmp(&a.local, &b.local, sizeof a.local) == 0 &&
           std::memcmp(&a.distance, &b.distance, sizeof a.distance) == 0;
  };
  SenseMemory memory;
  long compared = 0;
  for (int trial = 0; trial < 12; ++trial) {
    World w;
    const int n = 20 + static_cast<int>(rng() % 700);
    for (int i = 0; i < n; ++i) {
      Obstacle o;
      o.center = trial % 3 == 0 ? Vec2{static_cast<double>(rng() % 61), static_cast<double>(rng() % 61)}
                                : Vec2{uni(0, 60), uni(0, 60)};
      o.radius = trial % 3 == 0 ? 1.0 : uni(0.5, 2.0);
      w.obstacles.push_back(o);
    }
    if (trial % 4 == 1) w.walls.push_back(Wall{"w", {Vec2{0, 0}, Vec2{60, 0}}, {}});
    const ObstacleIndex index(w);
    Vec2 p{uni(0, 60), uni(0, 60)};
    std::size_t count = 128;
    double range = 1000.0;
    for (int step = 0; step < 300; ++step) {
      if (rng() % 50 == 0) p = Vec2{uni(-20, 80), uni(-20, 80)};
      else p = Vec2{p.x + uni(-0.5, 0.5), p.y + uni(-0.5, 0.5)};
      if (rng() % 40 == 0) count = std::size_t{1} + rng() % 200;
      if (rng() % 40 == 0) range = rng() % 2 ? 1000.0 : uni(2.0, 25.0);
      const Pose pose{p, uni(0, 6.28)};
      const auto full = senseObstacles(w, pose, range, count);
      const auto fast = senseObstacles(w, index, pose, range, count, &memory);
      ASSERT_EQ(fast.size(), full.size()) << trial << " " << step;
      for (std::size_t i = 0; i < full.size(); ++i, ++compared) ASSERT_TRUE(same(fast[i], full[i])) << trial << " " << step << " " << i;
    }
  }
  EXPECT_GT(compared, 150000);
}

TEST(Geometry, SenseObjectsByClass) {
  World w = sample();
  Pose pose{{7, 3}, 0};
  auto all = senseObjects(w, pose, 10.0);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].index, 0);  // red at 4 - 1 = 3
  EXPECT_DOUBLE_EQ(all[0].distance, 3.0);
  EXPECT_EQ(all[1].index, 1);  // orange at 5 - 0.5 = 4.5
  EXPECT_DOUBLE_EQ(all[1].distance, 4.5);
  auto mines = senseObjects(w, pose, 10.0, 1u << classNameBit("Mines"));
  ASSERT_EQ(mines.size(), 1u);
  EXPECT_EQ(mines[0].index, 1);
  EXPECT_TRUE(senseObjects(w, pose, 2.9).empty());
}

TEST(Geometry, SenseMovingObjectsAtTime) {
  World w = sample();
  MovingObject m;
  m.name = "intruder";
  m.radius = 0.5;
  m.color = "red";
  m.class_bits = 1u << 1;
  m.speed = 1;
  m.mode = PathMode::kStop;
  m.waypoints = {{0, 19}, {19, 19}};
  w.moving.push_back(m);
  Pose pose{{10, 17}, 0};
  auto at0 = senseObjects(w, pose, 2.0, 1u << 1, 0.0);
  EXPECT_TRUE(at0.empty());
  auto at10 = senseObjects(w, pose, 2.0, 1u << 1, 10.0);  // at (10, 19): 2 - 0.5 = 1.5
  ASSERT_EQ(at10.size(), 1u);
  EXPECT_EQ(at10[0].kind, Sensed::Kind::kMoving);
  EXPECT_DOUBLE_EQ(at10[0].distance, 1.5);
}

TEST(Geometry, RayCasting) {
  World w = sample();
  auto east = castRay(w, {7, 10}, 0.0, 100);
  ASSERT_TRUE(east);
  EXPECT_EQ(east->solid, (SolidRef{SolidKind::kObstacle, 0, 0}));
  EXPECT_NEAR(east->distance, 2.0, 1e-12);
  auto west = castRay(w, {7, 4}, std::acos(-1.0), 100);
  ASSERT_TRUE(west);
  EXPECT_EQ(west->solid.kind, SolidKind::kWall);
  EXPECT_NEAR(west->distance, 2.0, 1e-9);
  EXPECT_NEAR(west->point.x, 5.0, 1e-9);
  EXPECT_FALSE(castRay(w, {7, 4}, std::acos(-1.0), 1.5));  // out of range
  auto inside = castRay(w, {10, 10}, 1.0, 10);
  ASSERT_TRUE(inside);
  EXPECT_EQ(inside->distance, 0.0);
}

TEST(Geometry, CoverageOfKnownDiscs) {
  World w;
  w.has_area = true;
  w.width = 10;
  w.height = 10;
  w.obstacles.push_back(Obstacle{{5, 5}, 2, {}});
  double pi = std::acos(-1.0);
  EXPECT_NEAR(obstacleCoverage(w, 0.01), pi * 4 / 100, 1e-3);
  w.obstacles.push_back(Obstacle{{5, 5}, 1, {}});  // inside the first: union unchanged
  EXPECT_NEAR(obstacleCoverage(w, 0.01), pi * 4 / 100, 1e-3);
  w.obstacles.push_back(Obstacle{{0, 0}, 2, {}});  // a quarter inside the area
  EXPECT_NEAR(obstacleCoverage(w, 0.01), pi * 5 / 100, 1e-3);
}

}  // namespace
}  // namespace mforge::sim
