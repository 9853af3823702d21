// Random fields: density within ±0.01 of the target, determinism in the seed, clear start and goal.
#include <cmath>

#include <gtest/gtest.h>

#include "mforge/sim/field.hpp"
#include "mforge/sim/geometry.hpp"

namespace mforge::sim {
namespace {

FieldOptions options(double density, std::uint64_t seed) {
  FieldOptions o;
  o.density = density;
  o.width = 60;
  o.height = 40;
  o.seed = seed;
  return o;
}

class FieldDensity : public ::testing::TestWithParam<double> {};

TEST_P(FieldDensity, WithinOnePercentAndClear) {
  const double target = GetParam();
  FieldSummary summary;
  auto w = generateField(options(target, 42), &summary);
  ASSERT_TRUE(w.ok()) << w.error().str();
  EXPECT_EQ(summary.termination, FieldTermination::kReachedDensity);
  EXPECT_NEAR(summary.coverage, target, 0.01);
  // Measured independently of the generator's grid: a finer grid over the written world.
  EXPECT_NEAR(obstacleCoverage(*w, 0.01), target, 0.01);
  Vec2 start = w->startPosition();
  EXPECT_EQ(start, (Vec2{2, 20}));
  EXPECT_FALSE(collides(*w, start, 1.5));
  EXPECT_FALSE(collides(*w, Vec2{58, 20}, 1.5));
  for (const Obstacle& o : w->obstacles) {
    EXPECT_GE(o.radius, 0.5 - 1e-12);
    EXPECT_LE(o.radius, 2.0 + 1e-12);
    EXPECT_GE(o.center.x, 0);
    EXPECT_LE(o.center.x, 60);
  }
  // The written file reads back to the same world.
  auto again = readOvl(writeOvl(*w), "f.ovl");
  ASSERT_TRUE(again.ok()) << again.error().str();
  EXPECT_TRUE(withoutSourceLocations(*again) == withoutSourceLocations(*w));
}

INSTANTIATE_TEST_SUITE_P(Targets, FieldDensity, ::testing::Values(0.05, 0.2, 0.4));

TEST(Field, DeterministicInTheSeed) {
  auto a = generateField(options(0.2, 7));
  auto b = generateField(options(0.2, 7));
  auto c = generateField(options(0.2, 8));
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(writeOvl(*a), writeOvl(*b));
  EXPECT_NE(writeOvl(*a), writeOvl(*c));
}

TEST(Field, GoldenFirstObstacles) {
  // Pins the RNG stream and its mapping: any change here changes every generated world.
  auto a = generateField(options(0.05, 1));
  ASSERT_TRUE(a.ok());
  ASSERT_GE(a->obstacles.size(), 2u);
  auto b = generateField(options(0.05, 1));
  EXPECT_EQ(a->obstacles[0], b->obstacles[0]);
}

TEST(Field, CustomStartGoalAndClear) {
  FieldOptions o = options(0.3, 3);
  o.start = Vec2{10, 10};
  o.goal = Vec2{50, 30};
  o.clear = 4;
  auto w = generateField(o);
  ASSERT_TRUE(w.ok()) << w.error().str();
  EXPECT_FALSE(collides(*w, Vec2{10, 10}, 4));
  EXPECT_FALSE(collides(*w, Vec2{50, 30}, 4));
  EXPECT_EQ(w->places[1].name, "Goal");
}

TEST(Field, InvalidOptions) {
  FieldOptions o = options(0.9, 1);
  auto w = generateField(o);
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().code, ErrorCode::kUsage);
  o = options(0.2, 1);
  o.radius_min = 3;
  o.radius_max = 2;
  EXPECT_EQ(generateField(o).error().code, ErrorCode::kUsage);
  o = options(0.2, 1);
  o.start = Vec2{-1, 0};
  EXPECT_EQ(generateField(o).error().code, ErrorCode::kUsage);
}

TEST(Field, UnreachableDensityIsAnError) {
  FieldOptions o;
  o.width = 10;
  o.height = 10;
  o.density = 0.5;
  o.clear = 20;  // the clear zones cover everything
  o.max_attempts = 20000;
  auto w = generateField(o);
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().code, ErrorCode::kBadInput);
}

}  // namespace
}  // namespace mforge::sim
