#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "mforge/runtime/math.hpp"
#include "mforge/runtime/rng.hpp"

namespace mforge::runtime {
namespace {

TEST(RuntimeMath, SinCosMatchLibmClosely) {
  for (int i = -7200; i <= 7200; ++i) {
    double deg = i * 0.137;
    // Reference in long double on the exactly reduced angle (the degree reduction is exact).
    long double red = std::fmod(static_cast<long double>(deg), 360.0L);
    long double rad = red * 3.14159265358979323846264338327950288L / 180.0L;
    EXPECT_NEAR(sinDeg(deg), static_cast<double>(std::sin(rad)), 1e-15) << deg;
    EXPECT_NEAR(cosDeg(deg), static_cast<double>(std::cos(rad)), 1e-15) << deg;
  }
}

TEST(RuntimeMath, ExactAtRightAngles) {
  EXPECT_EQ(sinDeg(0.0), 0.0);
  EXPECT_EQ(cosDeg(0.0), 1.0);
  EXPECT_EQ(sinDeg(90.0), 1.0);
  EXPECT_EQ(cosDeg(90.0), 0.0);
  EXPECT_EQ(cosDeg(180.0), -1.0);
  EXPECT_EQ(sinDeg(270.0), -1.0);
  EXPECT_EQ(sinDeg(-90.0), -1.0);
  EXPECT_EQ(cosDeg(720.0), 1.0);
}

TEST(RuntimeMath, Atan2MatchesLibm) {
  for (int i = 0; i < 2000; ++i) {
    double a = i * 0.0031415 * 2.0 - 3.14;
    for (double r : {1e-3, 0.5, 1.0, 37.0}) {
      double x = r * std::cos(a), y = r * std::sin(a);
      EXPECT_NEAR(atan2Deg(y, x), std::atan2(y, x) * 180.0 / kPi, 1e-12) << x << "," << y;
    }
  }
  EXPECT_EQ(atan2Deg(0.0, 0.0), 0.0);
  EXPECT_EQ(atan2Deg(0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(atan2Deg(1.0, 0.0), 90.0);
  EXPECT_DOUBLE_EQ(atan2Deg(0.0, -1.0), 180.0);
  EXPECT_DOUBLE_EQ(atan2Deg(-1.0, 0.0), -90.0);
  EXPECT_DOUBLE_EQ(atan2Deg(1.0, 1.0), 45.0);
}

TEST(RuntimeMath, Atan2ArrayBitIdenticalToAtan2Deg) {
  // Every branch of atan2Deg in every lane position and every tail length: random directions over many
  // magnitudes, the reduction's border tan(15 deg), |y| = |x|, zeros of both signs, axes, infinities,
  // subnormals. Where atan2Deg gives NaN (NaN inputs, both infinite) the array gives NaN too.
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const double special[] = {0.0, -0.0, 1.0, -1.0, 0.26794919243112270, -0.26794919243112270, 1e-310, -1e-310,
                            1e300, -1e300, inf, -inf, 3.5, -3.5};
  std::vector<double> y, x;
  for (double a : special)
    for (double b : special) { y.push_back(a); x.push_back(b); }
  for (int i = 0; i < 200000; ++i) {
    double scale = std::ldexp(1.0, static_cast<int>(rng() % 60) - 30);
    y.push_back(u(rng) * scale);
    x.push_back(i % 5 == 0 ? y.back() * (rng() % 2 ? 1.0 : -1.0) : u(rng) * scale);
  }
  y.push_back(nan); x.push_back(1.0);
  y.push_back(1.0); x.push_back(nan);
  std::vector<double> out(y.size());
  long compared = 0;
  std::vector<int> widths = {1, 2};  // every implementation this CPU can run, and the one it picks
  if (detail::atan2DegArrayLanes() == 4) widths.push_back(4);
  for (int lanes : widths) {
    auto run = [&](const double* yy, const double* xx, double* o, int n) {
      if (lanes == 0) atan2DegArray(yy, xx, o, n);
      else detail::atan2DegArrayWith(lanes, yy, xx, o, n);
    };
    for (int n = 0; n <= 9; ++n) {  // short arrays: the padded tail at every length
      for (std::size_t start = 0; start + n <= 300; start += 7) {
        run(y.data() + start, x.data() + start, out.data(), n);
        for (int i = 0; i < n; ++i, ++compared) {
          double want = atan2Deg(y[start + i], x[start + i]);
          if (std::isnan(want)) {  // (inf, inf): a NaN, whose sign bit the compiler may choose
            EXPECT_TRUE(std::isnan(out[i])) << lanes << ": " << y[start + i] << ", " << x[start + i];
            continue;
          }
          ASSERT_EQ(std::memcmp(&want, &out[i], sizeof want), 0) << lanes << ": " << y[start + i] << ", " << x[start + i];
        }
      }
    }
    run(y.data(), x.data(), out.data(), static_cast<int>(y.size()));
    for (std::size_t i = 0; i < y.size(); ++i, ++compared) {
      double want = atan2Deg(y[i], x[i]);
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(out[i])) << lanes << ": " << i;
        continue;
      }
      ASSERT_EQ(std::memcmp(&want, &out[i], sizeof want), 0)
          << lanes << ": " << y[i] << ", " << x[i] << ": " << want << " vs " << out[i];
    }
  }
  std::vector<double> picked(y.size());
  atan2DegArray(y.data(), x.data(), picked.data(), static_cast<int>(y.size()));
  EXPECT_EQ(std::memcmp(picked.data(), out.data(), y.size() * sizeof(double)), 0);  // last width = the pick
  EXPECT_GT(compared, 600000);
}

TEST(RuntimeMath, EgocentricFrame) {
  // Robot at (1, 1) heading north: a point to its north is ahead (+x), one to its west is left (+y).
  Vec2 ahead = worldToEgo(Vec2(1.0, 3.0), Vec2(1.0, 1.0), 90.0);
  EXPECT_NEAR(ahead.x, 2.0, 1e-15);
  EXPECT_NEAR(ahead.y, 0.0, 1e-15);
  Vec2 left = worldToEgo(Vec2(-1.0, 1.0), Vec2(1.0, 1.0), 90.0);
  EXPECT_NEAR(left.x, 0.0, 1e-15);
  EXPECT_NEAR(left.y, 2.0, 1e-15);
}

TEST(RuntimeMath, LengthHelpersFollowMissionLab) {
  EXPECT_EQ(mlLength(Vec2(0.003, 0.0)), 0.0);  // 9e-6 < 1e-5
  EXPECT_NEAR(mlLength(Vec2(0.004, 0.0)), 0.004, 1e-18);
  EXPECT_EQ(mlUnit(Vec2(0.001, 0.001)), Vec2());
  EXPECT_EQ(mlUnit(Vec2(3.0, 4.0)), Vec2(0.6, 0.8));
}

TEST(RuntimeRng, Pcg32ReferenceSequence) {
  // pcg32-demo: pcg32_srandom_r(&rng, 42u, 54u).
  Pcg32 rng(42u, 54u);
  EXPECT_EQ(rng.next(), 0xa15c02b7u);
  EXPECT_EQ(rng.next(), 0x7b47f409u);
  EXPECT_EQ(rng.next(), 0xba1d3330u);
  EXPECT_EQ(rng.next(), 0x83d2f293u);
  EXPECT_EQ(rng.next(), 0xbfa4784bu);
  EXPECT_EQ(rng.next(), 0xcbed606eu);
}

}  // namespace
}  // namespace mforge::runtime
