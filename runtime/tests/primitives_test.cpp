// Each primitive against vectors hand-computed from the PRIMITIVES.md formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mforge/runtime/primitives.hpp"

namespace mforge::runtime {
namespace {

void expectVec(Vec2 got, double x, double y, double tol = 1e-12) {
  EXPECT_NEAR(got.x, x, tol) << "x";
  EXPECT_NEAR(got.y, y, tol) << "y";
}

Obstacle obs(double x, double y, double r) {
  Obstacle o;
  o.center = Vec2(x, y);
  o.radius = r;
  return o;
}

PerceivedObject obj(int id, std::uint32_t bits, double x, double y, double r) {
  PerceivedObject o;
  o.id = id;
  o.class_bits = bits;
  o.center = Vec2(x, y);
  o.radius = r;
  return o;
}

TEST(Primitives, MoveTo) {
  expectVec(prim::moveTo(true, Vec2(3, 4)), 0.6, 0.8);
  expectVec(prim::moveTo(false, Vec2(3, 4)), 0, 0);
  expectVec(prim::moveTo(true, Vec2(0.002, 0.0)), 0, 0);  // within ~3 mm: zero, no arrival radius otherwise
  expectVec(prim::moveTo(true, Vec2(0.01, 0.0)), 1, 0);
}

TEST(Primitives, MoveToGoal) {
  expectVec(prim::moveToGoal(Vec2(3, 4), 5.0), 0, 0);  // |goal| = 5 is not > 5
  expectVec(prim::moveToGoal(Vec2(3, 4), 4.9), 0.6, 0.8);
}

TEST(Primitives, AvoidObstaclesZones) {
  // sphere 3, margin 0.5; obstacle r 0.5 at 2 m ahead: R = 1, m = (3 - (2 - 1)) / 3 = 2/3, pushed back.
  Obstacle a[] = {obs(2, 0, 0.5)};
  expectVec(prim::avoidObstacles(3.0, 0.5, a, 1, 1000), -2.0 / 3.0, 0);
  // Inside R: GT_INFINITY away from it.
  Obstacle b[] = {obs(0, 0.9, 0.5)};
  expectVec(prim::avoidObstacles(3.0, 0.5, b, 1, 1000), 0, -1e12, 1e-3);
  // Beyond R + sphere: nothing.
  Obstacle c[] = {obs(4.01, 0, 0.5)};
  expectVec(prim::avoidObstacles(3.0, 0.5, c, 1, 1000), 0, 0);
  // At the robot's centre: pushed toward -y (the robot's right).
  Obstacle d[] = {obs(0, 0, 0.2)};
  expectVec(prim::avoidObstacles(3.0, 0.5, d, 1, 1000), 0, -1e12, 1e-3);
  // Not normalised: two obstacles add. Left obstacle at (0, 2.5) r 0: R = 0.5, m = (3 - 2) / 3 = 1/3.
  Obstacle e[] = {obs(2, 0, 0.5), obs(0, 2.5, 0.0)};
  expectVec(prim::avoidObstacles(3.0, 0.5, e, 2, 1000), -2.0 / 3.0, -1.0 / 3.0);
  // The sensor range filter (centre distance <= r + range).
  expectVec(prim::avoidObstacles(3.0, 0.5, e, 2, 2.0), -2.0 / 3.0, 0);
  // sphere 0: only the infinite zone.
  expectVec(prim::avoidObstacles(0.0, 0.5, a, 1, 1000), 0, 0);
}

TEST(Primitives, SwirlIsTangential) {
  // Dead ahead: a = (-1, 0), angle 180 (not < 0) -> clockwise -> (0, 1): swirl left. m = 2/3.
  Obstacle a[] = {obs(2, 0, 0.5)};
  expectVec(prim::swirlObstacles(3.0, 0.5, a, 1, 1000), 0, 2.0 / 3.0);
  // On the left at (0, 2): a = (0, -1), angle -90 < 0 -> counter-clockwise -> (1, 0). R = 1, m = 2/3.
  Obstacle b[] = {obs(0, 2, 0.5)};
  expectVec(prim::swirlObstacles(3.0, 0.5, b, 1, 1000), 2.0 / 3.0, 0);
  // Inside the margin: straight away, 1e12; at the centre: +y (opposite of AVOID_OBSTACLES).
  Obstacle c[] = {obs(0, 0, 0.2)};
  expectVec(prim::swirlObstacles(3.0, 0.5, c, 1, 1000), 0, 1e12, 1e-3);
}

TEST(Primitives, AvoidObjectsFromEdge) {
  // Object r 0.5 at 1.5 m: closest point 1 m away; margin 0.5, sphere 1: (1 - (1 - 0.5)) / 1 = 0.5.
  PerceivedObject a[] = {obj(1, kClassRed, 1.5, 0, 0.5)};
  expectVec(prim::avoidObjects(1.0, 0.5, a, 1, 1000, kClassRed, false), -0.5, 0);
  // Edge exactly at margin + sphere: zero contribution.
  PerceivedObject b[] = {obj(1, kClassRed, 2.0, 0, 0.5)};
  expectVec(prim::avoidObjects(1.0, 0.5, b, 1, 1000, kClassRed, false), 0, 0);
  // Inside the circle: pushed straight ahead with 1e12.
  PerceivedObject c[] = {obj(1, kClassRed, 0.2, 0, 0.5)};
  expectVec(prim::avoidObjects(1.0, 0.5, c, 1, 1000, kClassRed, false), 1e12, 0, 1e-3);
  // Class filter: a red object is ignored when only orange is selected, kept by remove_these.
  expectVec(prim::avoidObjects(1.0, 0.5, a, 1, 1000, kClassOrange, false), 0, 0);
  expectVec(prim::avoidObjects(1.0, 0.5, a, 1, 1000, 0u, true), -0.5, 0);
}

TEST(Primitives, ClosestObjectAndLocation) {
  PerceivedObject a[] = {obj(1, kClassRed, 5, 0, 1), obj(2, kClassRed, 0, 3.5, 0.5), obj(3, kClassOrange, 1, 0, 0)};
  EXPECT_EQ(prim::closestObject(a, 3, 1000, kClassRed, false), 1);  // edge 3 vs 4
  EXPECT_EQ(prim::closestObject(a, 3, 1000, kClassAll, false), 2);
  EXPECT_EQ(prim::closestObject(a, 3, 2.9, kClassRed, false), -1);  // range on the edge distance
  EXPECT_EQ(prim::closestObject(a, 3, 1000, 0u, false), -1);        // classes {0} keep nothing
  expectVec(prim::objectLocation(a[1]), 0, 3.0);
  PerceivedObject inside = obj(4, kClassRed, 0.1, 0, 0.5);
  expectVec(prim::objectLocation(inside), 0, 0);
}

TEST(Primitives, MoveToFreeSpaceSectors) {
  EXPECT_EQ(prim::sectorOf(0.0), 0);
  EXPECT_EQ(prim::sectorOf(14.9), 0);
  EXPECT_EQ(prim::sectorOf(15.0), 1);
  EXPECT_EQ(prim::sectorOf(350.0), 0);  // MissionLab's index 12, the intended sector 0
  EXPECT_EQ(prim::sectorOf(-30.0), 11);
  EXPECT_EQ(prim::sectorOf(180.0), 6);
  // Nothing within the horizon: straight ahead, unit length.
  expectVec(prim::moveToFreeSpace(2.0, nullptr, 0, 2.0), 1, 0);
  // Ahead blocked (far edge 1.5 < 2): the first free sector is 30 deg left, magnitude 1 - 1/6.
  Obstacle a[] = {obs(1, 0, 0.5)};
  expectVec(prim::moveToFreeSpace(2.0, a, 1, 1000), std::sqrt(3.0) / 2.0 * (5.0 / 6.0), 0.5 * (5.0 / 6.0), 1e-15);
  // Ahead and left blocked: 30 deg right.
  Obstacle b[] = {obs(1, 0, 0.5), obs(std::sqrt(3.0) / 2.0, 0.5, 0.2)};
  expectVec(prim::moveToFreeSpace(2.0, b, 2, 1000), std::sqrt(3.0) / 2.0 * (5.0 / 6.0), -0.5 * (5.0 / 6.0), 1e-15);
  // An obstacle whose far edge reaches past the horizon does not block.
  Obstacle c[] = {obs(1.8, 0, 0.5)};
  expectVec(prim::moveToFreeSpace(2.0, c, 1, 1000), 1, 0);
}

TEST(Primitives, MoveAhead) {
  // Robot heading 90 (north), desired 0 (east): east is to its right.
  expectVec(prim::moveAhead(90.0, 0.0), 0, -1, 1e-15);
  expectVec(prim::moveAhead(0.0, 0.0), 1, 0);
}

TEST(Primitives, NoisePersistenceIntegerDegreesWorldFixed) {
  Pcg32 rng(99);
  Pcg32 ref(99);
  prim::NoiseState st;
  const int persistence = 2;
  std::vector<Vec2> out;
  for (int i = 0; i < 7; ++i) out.push_back(prim::noise(st, persistence, 0.0, rng));
  // Draws in cycles 0, 3, 6 (every persistence + 1 cycles), each an integer number of degrees.
  int theta0 = static_cast<int>((ref.next() >> 8) % 360u);
  int theta1 = static_cast<int>((ref.next() >> 8) % 360u);
  int theta2 = static_cast<int>((ref.next() >> 8) % 360u);
  expectVec(out[0], cosDeg(theta0), sinDeg(theta0), 0);
  EXPECT_EQ(out[1], out[0]);
  EXPECT_EQ(out[2], out[0]);
  expectVec(out[3], cosDeg(theta1), sinDeg(theta1), 0);
  EXPECT_EQ(out[4], out[3]);
  EXPECT_EQ(out[5], out[3]);
  expectVec(out[6], cosDeg(theta2), sinDeg(theta2), 0);
  // World-fixed: the same world direction seen by a robot heading 90 is rotated by -90.
  Vec2 turned = prim::noise(st, persistence, 90.0, rng);
  Vec2 w = out[6];
  expectVec(turned, w.y, -w.x, 1e-15);
  // A reset draws again in the next call.
  st.reset();
  Pcg32 ref2 = rng;
  Vec2 fresh = prim::noise(st, persistence, 0.0, rng);
  int theta3 = static_cast<int>((ref2.next() >> 8) % 360u);
  expectVec(fresh, cosDeg(theta3), sinDeg(theta3), 0);
}

TEST(Primitives, AvoidPastPushesAwayFromVisitedCells) {
  std::vector<std::uint32_t> cells(20 * 20, 0u);
  prim::PastGrid g;
  g.cells = cells.data();
  g.size = 20;
  g.scale = 10.0;
  expectVec(prim::avoidPast(g, 1, 1, Pose{0.05, 0.05, 0.0}), 0, 0);  // nothing visited yet
  // One cell east: the old 3x3 mark covers the robot's column and the one west of it: X = 3, Y = 0,
  // C = 6; magnitude 6 / (40 * 1) = 0.15, pointing east (away from the visits), egocentric at heading 0.
  expectVec(prim::avoidPast(g, 1, 1, Pose{0.15, 0.05, 0.0}), 0.15, 0, 1e-15);
  // The same place seen heading north: east is to the right.
  std::vector<std::uint32_t> cells2(20 * 20, 0u);
  prim::PastGrid g2;
  g2.cells = cells2.data();
  g2.size = 20;
  (void)prim::avoidPast(g2, 1, 1, Pose{0.05, 0.05, 90.0});
  expectVec(prim::avoidPast(g2, 1, 1, Pose{0.15, 0.05, 90.0}), 0, -0.15, 1e-15);
}

TEST(Primitives, Triggers) {
  EXPECT_TRUE(prim::isAtGoal(true, Vec2(0.3, 0.4), 0.5));
  EXPECT_FALSE(prim::isAtGoal(true, Vec2(0.3, 0.41), 0.5));
  EXPECT_FALSE(prim::isAtGoal(false, Vec2(0, 0), 0.5));

  prim::WaitState w;
  EXPECT_FALSE(prim::wait(w, 10.0, 2.0));
  EXPECT_FALSE(prim::wait(w, 11.0, 2.0));
  EXPECT_TRUE(prim::wait(w, 12.0, 2.0));
  prim::WaitState w0;
  EXPECT_TRUE(prim::wait(w0, 3.0, 0.0));  // delay 0 fires in the first cycle

  // MOVED_DISTANCE sums |dx| and |dy|: back and forth counts.
  prim::MovedDistanceState m;
  EXPECT_FALSE(prim::movedDistance(m, Vec2(0, 0), 2.0));
  EXPECT_FALSE(prim::movedDistance(m, Vec2(1, 0), 2.0));
  EXPECT_TRUE(prim::movedDistance(m, Vec2(0, 0), 2.0));
  prim::MovedDistanceState m2;
  EXPECT_FALSE(prim::movedDistance(m2, Vec2(0, 0), 1.5));
  EXPECT_FALSE(prim::movedDistance(m2, Vec2(1, 1), 1.5));  // 1^2 + 1^2 = 2 < 2.25
  EXPECT_TRUE(prim::movedDistance(m2, Vec2(1, 1.2), 1.5));  // 1^2 + 1.2^2 = 2.44
  prim::MovedDistanceState m0;
  EXPECT_TRUE(prim::movedDistance(m0, Vec2(4, 4), 0.0));  // desired 0 fires in the first cycle
}

TEST(Primitives, NotProgressingBuffersTwentyCyclesThenDetectsStall) {
  prim::NotProgressingState st;
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(prim::isNotProgressing(st, Vec2(0, 0), Vec2(10, 0), 0.5)) << i;
  EXPECT_TRUE(prim::isNotProgressing(st, Vec2(0, 0), Vec2(10, 0), 0.5));  // stalled: did not move
  // Moving steadily toward the goal and closing in re-arms it (false again).
  prim::NotProgressingState mv;
  bool any = false;
  for (int i = 0; i < 60; ++i) any = any || prim::isNotProgressing(mv, Vec2(0.1 * i, 0), Vec2(10, 0), 0.5);
  EXPECT_FALSE(any);
}

TEST(Primitives, DriveScalesAndClips) {
  expectVec(prim::drive(Vec2(1, 0), 0.2, 0.1, 0.05, false), 0.1, 0);            // base_vel scaling
  expectVec(prim::drive(Vec2(10, 0), 0.2, 0.1, 0.05, false), 0.2, 0);           // clipped to max_vel
  expectVec(prim::drive(Vec2(10, 0), 0.2, 0.1, 0.05, true), 0.05, 0);           // cautious: every clip
  expectVec(prim::drive(Vec2(1.5, 0), 0.2, 0.1, 0.05, true), 0.15, 0);          // not clipped: unchanged
  expectVec(prim::drive(Vec2(0, 1e12), 0.2, 0.1, 0.05, false), 0, 0.2);         // "infinite" vector
  expectVec(prim::drive(Vec2(5, 0), 0.2, 0.1, 0.05, true, true), 0.2, 0);       // DRIVE_W_SPIN: finite -> max
  expectVec(prim::drive(Vec2(1e12, 0), 0.2, 0.1, 0.05, true, true), 0.05, 0);   // infinite -> cautious
  Vec2 u = prim::drive(Vec2(3e11, 7e11), 0.5, 0.3, 0.2, false);
  EXPECT_LE(norm(u), 0.5);
  expectVec(prim::drive(Vec2(NAN, 0), 0.2, 0.1, 0.05, false), 0, 0);
}

}  // namespace
}  // namespace mforge::runtime
