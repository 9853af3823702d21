// The CBR selector (cbr.hpp): features on hand-built obstacle layouts, traversability, weights and
// similarities against hand computation, the switching tree's branches, the output bounds and the
// safety rule, adaptation when stuck, determinism by seed, and GoTo_CBR / GoToOutdoor_CBR in the executor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "mforge/runtime/cbr.hpp"
#include "mforge/runtime/executor.hpp"
#include "test_util.hpp"

namespace mforge::runtime {
namespace {

using testing::fsaOf;
using testing::frameAt;
using testing::missionWith;
using testing::P;
using testing::R;
using testing::S;

CbrSpatial spatial(Vec2 goal, std::vector<Obstacle> obs, int regions = 4) {
  CbrFeatureConfig cfg;
  cfg.num_regions = regions;
  CbrSpatial s;
  cbrSpatialFeatures(cfg, goal, obs.data(), static_cast<int>(obs.size()), 1000.0, s);
  return s;
}

double deg(double rad) { return rad * 180.0 / kPi; }

TEST(CbrFeatures, NothingAroundIsFullyTraversable) {
  CbrSpatial s = spatial(Vec2(20, 0), {});
  EXPECT_DOUBLE_EQ(s.goal_distance, 20.0);
  double f[kCbrMaxRegions];
  cbrTraversability(s, 0.01, 7.0, f);
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(s.density[j], 0.0);
    EXPECT_EQ(s.distance[j], 0.0);
    EXPECT_EQ(f[j], 1.0);
  }
}

TEST(CbrFeatures, ObstacleDeadAheadMakesRegionZeroDense) {
  // Goal 10 m ahead, an obstacle of r 0.5 at 5 m: inflated to r 1.0, it spans 2 asin(1/5) of region 0's 90 degrees.
  CbrSpatial s = spatial(Vec2(10, 0), {Obstacle{Vec2(5, 0), 0.5}});
  double want = 2.0 * deg(std::asin(1.0 / 5.0)) / 90.0;
  EXPECT_NEAR(s.density[0], want, 1e-12);
  EXPECT_DOUBLE_EQ(s.distance[0], 4.0);  // |c| - inflated r
  for (int j = 1; j < 4; ++j) EXPECT_EQ(s.density[j], 0.0) << j;
  double f[kCbrMaxRegions];
  cbrTraversability(s, 0.01, 7.0, f);
  // D = min(10, 7) = 7; R_0 = 4 < 7: F_0 = 1 - (7 - 4) G_0 / 7.
  EXPECT_NEAR(f[0], 1.0 - 3.0 * want / 7.0, 1e-12);
  EXPECT_LT(f[0], 1.0);
  for (int j = 1; j < 4; ++j) EXPECT_EQ(f[j], 1.0);
}

TEST(CbrFeatures, RegionsFollowTheGoalDirection) {
  // The goal lies to the robot's left: an obstacle on the robot's left is ahead (region 0), one straight
  // ahead of the robot is on the goal's right (region 3), one behind the robot on the goal's left (region 1).
  CbrSpatial s = spatial(Vec2(0, 10), {Obstacle{Vec2(0, 5), 0.5}, Obstacle{Vec2(4, 0), 0.2}, Obstacle{Vec2(-3, 0), 0.2}});
  EXPECT_GT(s.density[0], 0.0);
  EXPECT_DOUBLE_EQ(s.distance[0], 4.0);
  EXPECT_GT(s.density[3], 0.0);
  EXPECT_DOUBLE_EQ(s.distance[3], 4.0 - 0.7);
  EXPECT_GT(s.density[1], 0.0);
  EXPECT_EQ(s.density[2], 0.0);
}

TEST(CbrFeatures, ObstaclesBeyondTheGoalAreIgnored) {
  CbrSpatial s = spatial(Vec2(3, 0), {Obstacle{Vec2(5, 0), 0.5}});
  EXPECT_EQ(s.density[0], 0.0);
}

TEST(CbrFeatures, ClusterDensityAndInsideAnObstacle) {
  // Two equal obstacles side by side at the same distance: the cluster's density is p + p (one member).
  CbrSpatial two = spatial(Vec2(20, 0), {Obstacle{Vec2(8, 1), 0.3}, Obstacle{Vec2(8, -1), 0.3}});
  CbrSpatial one = spatial(Vec2(20, 0), {Obstacle{Vec2(8, 1), 0.3}});
  EXPECT_NEAR(two.density[0], 2.0 * one.density[0], 1e-12);
  // Inside an inflated obstacle every region is fully present at distance 0.
  CbrSpatial in = spatial(Vec2(20, 0), {Obstacle{Vec2(0.3, 0), 0.4}});
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(in.density[j], 1.0);
    EXPECT_EQ(in.distance[j], 0.0);
  }
  // A wide obstacle straddling the region boundary at 45 degrees counts in both regions.
  CbrSpatial edge = spatial(Vec2(20, 0), {Obstacle{Vec2(3, 3), 0.5}});
  EXPECT_GT(edge.density[0], 0.0);
  EXPECT_GT(edge.density[1], 0.0);
  EXPECT_NEAR(edge.density[0], edge.density[1], 1e-12);
}

TEST(CbrFeatures, ConfigurableRegions) {
  CbrSpatial s = spatial(Vec2(10, 0), {Obstacle{Vec2(0, 4), 0.5}}, 8);  // 45-degree regions; obstacle at 90
  EXPECT_EQ(s.num_regions, 8);
  EXPECT_GT(s.density[2], 0.0);
  EXPECT_EQ(s.density[1], 0.0);
  EXPECT_EQ(s.density[0], 0.0);
  // N = 8: cos 45 > 0, so region 1 is measured only as far as region 0's obstacle projects:
  // d_1 = min(D, (R_0 + 0.01) / cos 45).
  CbrSpatial t;
  t.num_regions = 8;
  t.goal_distance = 6.0;
  t.density[0] = 0.5;
  t.distance[0] = 2.0;
  t.density[1] = 0.4;
  t.distance[1] = 1.0;
  double f[kCbrMaxRegions];
  cbrTraversability(t, 0.01, 7.0, f);
  EXPECT_NEAR(f[0], 1.0 - (6.0 - 2.0) * 0.5 / 6.0, 1e-12);
  double d1 = std::min(6.0, 2.01 / std::cos(kPi / 4.0));
  EXPECT_NEAR(f[1], 1.0 - (d1 - 1.0) * 0.4 / 6.0, 1e-12);
  EXPECT_EQ(f[7], 1.0);  // empty: R = 0 but G = 0
}

// The straightforward form of cbrSpatialFeatures the implementation was restructured from (one
// record per obstacle, sorted on insertion, every region's presence of every obstacle, wrap180 by
// division): the restructured one must give the same features bit for bit.
namespace reference {
double minD(double a, double b) { return a < b ? a : b; }
double maxD(double a, double b) { return a > b ? a : b; }
double wrap180(double a) { return a - std::floor((a + 180.0) / 360.0) * 360.0; }
double arcOverlap(double off, double half, double region_half) {
  double total = 0.0;
  for (int s = -1; s <= 1; ++s) {
    double c = off + 360.0 * s;
    double lo = maxD(c - half, -region_half), hi = minD(c + half, region_half);
    if (hi > lo) total += hi - lo;
  }
  return total;
}
struct Item {
  double centre = 0.0, dist = 0.0, radius = 0.0, angle = 0.0, half = 0.0;
};
CbrSpatial spatialFeatures(const CbrFeatureConfig& cfg, Vec2 goal_ego, const Obstacle* obstacles, int n,
                           double range) {
  constexpr double kZero = 1e-7;
  CbrSpatial out;
  int regions = cfg.num_regions < 1 ? 1 : (cfg.num_regions > kCbrMaxRegions ? kCbrMaxRegions : cfg.num_regions);
  out.num_regions = regions;
  double goal_distance = norm(goal_ego);
  out.goal_distance = goal_distance;
  double goal_angle = atan2Deg(goal_ego.y, goal_ego.x);
  std::vector<Item> items;
  if (n > kMaxObstacles) n = kMaxObstacles;
  for (int i = 0; i < n; ++i) {
    const Obstacle& o = obstacles[i];
    if (!(norm(o.center) <= o.radius + range)) continue;
    Item it;
    Vec2 c = rotateDeg(o.center, -goal_angle);
    it.centre = norm(c);
    if (it.centre > goal_distance) continue;
    it.radius = o.radius + cfg.inflate;
    it.angle = atan2Deg(c.y, c.x);
    bool inside = it.centre <= it.radius;
    it.dist = inside ? 0.0 : it.centre - it.radius;
    double s = it.radius / it.centre;
    it.half = inside ? 180.0 : atan2Deg(s, std::sqrt(maxD(0.0, 1.0 - s * s)));
    auto at = std::upper_bound(items.begin(), items.end(), it.centre,
                               [](double c0, const Item& x) { return c0 < x.centre; });
    items.insert(at, it);
  }
  const int count = static_cast<int>(items.size());
  double width = 360.0 / regions;
  std::vector<double> presence(items.size());
  for (int j = 0; j < regions; ++j) {
    double centre = width * j;
    for (int i = 0; i < count; ++i) {
      const Item& it = items[i];
      presence[i] = it.half >= 180.0 ? 1.0 : minD(1.0, arcOverlap(wrap180(it.angle - centre), it.half, width / 2.0) / width);
    }
    double best = 0.0, best_dist = 0.0;
    for (int i = 0; i < count; ++i) {
      if (presence[i] < kZero) continue;
      double lo = items[i].dist - items[i].radius, hi = items[i].dist + items[i].radius;
      double sum = 0.0, dist = items[i].dist;
      int members = 0;
      for (int k = i - 1; k >= 0 && items[k].dist >= lo; --k) {
        if (presence[k] < kZero) continue;
        dist = items[k].dist;
        sum += presence[k];
        ++members;
      }
      for (int k = i + 1; k < count && items[k].dist <= hi; ++k) {
        if (presence[k] < kZero) continue;
        sum += presence[k];
        ++members;
      }
      double density = members > 0 ? presence[i] + sum / members : presence[i];
      if (density > best) {
        best = density;
        best_dist = dist;
      }
      if (best > cfg.dense_enough) break;
    }
    out.density[j] = minD(1.0, best);
    out.distance[j] = best_dist;
  }
  return out;
}
}  // namespace reference

TEST(CbrFeatures, BitIdenticalToTheStraightforwardForm) {
  // Random layouts: clusters, obstacles on region borders (bearings at multiples of the region width
  // and half-width), obstacles the robot is inside, beyond the goal or out of range, duplicates (the
  // sort's stability), goals in every direction, every region count.
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  std::vector<Obstacle> obs;
  long compared = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    CbrFeatureConfig cfg;
    cfg.num_regions = 1 + static_cast<int>(rng() % kCbrMaxRegions);
    if (trial % 3 == 0) cfg.num_regions = 4;
    const double width = 360.0 / cfg.num_regions;
    const double goal_deg = trial % 5 == 0 ? width * static_cast<double>(rng() % 8) : 360.0 * u(rng);
    const double goal_dist = 0.5 + 30.0 * unit(rng);
    const Vec2 goal = rotateDeg(Vec2(goal_dist, 0.0), goal_deg);
    const int n = static_cast<int>(rng() % 40);
    obs.clear();
    for (int i = 0; i < n; ++i) {
      Obstacle o;
      const double d = (rng() % 10 == 0) ? 0.3 * unit(rng) : 25.0 * unit(rng);
      double bearing = 360.0 * u(rng);
      if (rng() % 4 == 0) bearing = goal_deg + width * (static_cast<double>(rng() % 33) / 2.0 - 8.0);  // borders
      o.center = rotateDeg(Vec2(d, 0.0), bearing);
      o.radius = rng() % 8 == 0 ? 0.0 : 2.0 * unit(rng);
      obs.push_back(o);
      if (rng() % 10 == 0) obs.push_back(o);  // a duplicate
    }
    const double range = trial % 7 == 0 ? 8.0 : 1000.0;
    CbrSpatial got;
    cbrSpatialFeatures(cfg, goal, obs.data(), static_cast<int>(obs.size()), range, got);
    const CbrSpatial want = reference::spatialFeatures(cfg, goal, obs.data(), static_cast<int>(obs.size()), range);
    ASSERT_EQ(got.num_regions, want.num_regions);
    ASSERT_EQ(got.goal_distance, want.goal_distance);
    for (int j = 0; j < kCbrMaxRegions; ++j) {
      ASSERT_EQ(got.density[j], want.density[j]) << "trial " << trial << " region " << j;
      ASSERT_EQ(got.distance[j], want.distance[j]) << "trial " << trial << " region " << j;
    }
    compared += static_cast<long>(obs.size());
  }
  EXPECT_GT(compared, 300000);
}

TEST(CbrFeatures, MotionStartsLikeMissionLabAndSettles) {
  CbrFeatureConfig cfg;
  CbrMotion m;
  m.configure(cfg);
  double st = 0, lt = 0;
  m.update(Vec2(15, 30), st, lt);
  // The shipped library's first case was recorded on MissionLab's first cycle: ST 1.000000, LT 0.251187.
  EXPECT_EQ(st, 1.0);
  EXPECT_NEAR(lt, 0.251187, 5e-7);
  // Standing still, both decay to 0.
  for (int i = 0; i < 5000; ++i) m.update(Vec2(15, 30), st, lt);
  EXPECT_LT(st, 1e-9);
  EXPECT_LT(lt, 1e-9);
  // Steady motion at v per cycle: an average with decay a lags v a / (1 - a) behind, so the motion is
  // (lag_slow - lag_fast) / ((W_slow - W_fast) / 2) / max_speed.
  auto lag = [](double window) {
    double a = std::pow(0.2, 2.0 / window);
    return a / (1.0 - a);
  };
  double v = 0.05;
  for (int i = 1; i <= 20000; ++i) m.update(Vec2(15 + v * i, 30), st, lt);
  EXPECT_NEAR(st, (lag(20) - lag(5)) * v / 7.5 / 0.1, 1e-9);
  EXPECT_NEAR(lt, (lag(600) - lag(40)) * v / 280.0 / 0.1, 1e-9);
}

TEST(CbrSimilarity, WeightsAndFormulasMatchHandComputation) {
  double w[kCbrMaxRegions];
  cbrRegionWeights(4, w);
  EXPECT_DOUBLE_EQ(w[0], 84.0);
  EXPECT_DOUBLE_EQ(w[1], 2.0);
  EXPECT_DOUBLE_EQ(w[2], 0.1);
  EXPECT_DOUBLE_EQ(w[3], 2.0);
  cbrRegionWeights(1, w);
  EXPECT_DOUBLE_EQ(w[0], 1.0);
  cbrRegionWeights(2, w);
  EXPECT_DOUBLE_EQ(w[0], 4.0);
  EXPECT_DOUBLE_EQ(w[1], 0.1);
  cbrRegionWeights(8, w);
  for (int j = 1; j < 4; ++j) EXPECT_DOUBLE_EQ(w[j], w[8 - j]);  // mirrored
  EXPECT_DOUBLE_EQ(w[1], 84.0);  // [3528, 84, 4, 0.1, 0.1, 0.1, 4, 84]: the backward half gets 0.1 each
  EXPECT_DOUBLE_EQ(w[2], 4.0);
  EXPECT_DOUBLE_EQ(w[3], 0.1);
  EXPECT_DOUBLE_EQ(w[4], 0.1);
  EXPECT_DOUBLE_EQ(w[0], (88.2 + 88.2) / 0.05);

  double a[4] = {1.0, 0.5, 1.0, 1.0}, b[4] = {0.5, 1.0, 1.0, 0.0};
  cbrRegionWeights(4, w);
  double mean = (84 * 0.25 + 2 * 0.25 + 0.1 * 0 + 2 * 1.0) / 88.1;
  EXPECT_NEAR(cbrSpatialSimilarity(a, b, w, 4, false), 1.0 - mean, 1e-15);
  EXPECT_NEAR(cbrSpatialSimilarity(a, b, w, 4, true), 1.0 - std::sqrt(mean), 1e-15);
  EXPECT_EQ(cbrSpatialSimilarity(a, a, w, 4, false), 1.0);
  EXPECT_NEAR(cbrTemporalSimilarity(0.2, 0.9, 0.7, 0.1), 1.0 - (0.001 * 0.25 + 0.1 * 0.64) / 0.101, 1e-15);
  EXPECT_EQ(cbrTemporalSimilarity(0.3, 0.3, 0.3, 0.3), 1.0);
}

TEST(CbrSwitch, EveryBranchOfTheTree) {
  CbrConfig c;
  CbrSwitchInput in;
  in.time_thresh = 2;
  in.sim_current = 0.9;
  in.sim_new = 0.95;
  in.short_term = in.long_term = 0.5;
  in.case_time = 11;  // beyond max_apply_time (10 units): always switch
  EXPECT_TRUE(cbrNeedSwitch(c, in));
  in.case_time = 2;  // young and fitting: keep even without motion
  in.short_term = in.long_term = 0.0;
  EXPECT_FALSE(cbrNeedSwitch(c, in));
  in.sim_new = 1.0;
  in.sim_current = 0.65;  // young but the new case is 0.35 better: go on down the tree (no motion -> switch)
  EXPECT_TRUE(cbrNeedSwitch(c, in));
  in.case_time = 5;  // old enough; long-term progress...
  in.long_term = 0.5;
  in.short_term = 0.01;  // ...but stalled now: switch
  in.sim_current = 0.9;
  in.sim_new = 0.95;
  EXPECT_TRUE(cbrNeedSwitch(c, in));
  in.short_term = 0.3;  // moving: keep while it fits
  EXPECT_FALSE(cbrNeedSwitch(c, in));
  in.sim_current = 0.55;  // no longer fits
  EXPECT_TRUE(cbrNeedSwitch(c, in));
  in.long_term = 0.1;  // no long-term progress, short-term motion: keep iff S_cur > 0.85
  in.short_term = 0.3;
  in.sim_current = 0.9;
  EXPECT_FALSE(cbrNeedSwitch(c, in));
  in.sim_current = 0.8;
  EXPECT_TRUE(cbrNeedSwitch(c, in));
  in.short_term = 0.1;  // no motion at all: switch
  in.sim_current = 0.99;
  EXPECT_TRUE(cbrNeedSwitch(c, in));
}

TEST(CbrOutputs, BoundsThenTheSafetyRule) {
  double out[kCbrOutputs] = {3.0, 1.0, 60.7, 0.5, 0.1, 2.0, -1.0, 4.0};
  cbrLimitOutputs(out);
  EXPECT_EQ(out[kCbrMoveToGoalGain], 1.5);
  EXPECT_EQ(out[kCbrNoiseGain], 1.0);
  EXPECT_EQ(out[kCbrNoisePersistence], 50.0);
  EXPECT_EQ(out[kCbrObstacleGain], 2.5);  // raised to noise + goal, above its 2.0 bound
  EXPECT_EQ(out[kCbrObstacleSphere], 0.5);
  EXPECT_EQ(out[kCbrBiasX], 0.0);
  EXPECT_EQ(out[kCbrBiasY], 0.0);
  EXPECT_EQ(out[kCbrBiasGain], 0.0);
  double low[kCbrOutputs] = {0.5, 0.1, 7.9, 1.9, 2.0, 0, 0, 0};
  cbrLimitOutputs(low);
  EXPECT_EQ(low[kCbrNoisePersistence], 7.0);
  EXPECT_EQ(low[kCbrObstacleGain], 1.9);  // already safe
  EXPECT_EQ(cbrOutputIndex("Noise_Persistence"), kCbrNoisePersistence);
  EXPECT_EQ(cbrOutputIndex("Noise_Persist"), -1);
}

// Three cases: open ground, a blocked front, open ahead but cluttered sides.
std::vector<CbrCase> threeCases() {
  std::vector<CbrCase> lib(3);
  for (int i = 0; i < 3; ++i) {
    lib[static_cast<std::size_t>(i)].id = i + 1;
    lib[static_cast<std::size_t>(i)].features.spatial.goal_distance = 20;
    lib[static_cast<std::size_t>(i)].features.short_term = 1.0;
    lib[static_cast<std::size_t>(i)].features.long_term = 0.5;
  }
  lib[1].features.spatial.density[0] = 0.8;
  lib[1].features.spatial.distance[0] = 1.0;
  lib[1].out[kCbrNoiseGain] = 0.8;
  for (int j = 1; j < 4; ++j) {
    lib[2].features.spatial.density[j] = 0.8;
    lib[2].features.spatial.distance[j] = 1.0;
  }
  lib[2].out[kCbrObstacleSphere] = 3.0;
  return lib;
}

// Runs the controller `cycles` times on a robot that random-walks among random obstacles.
std::vector<double> drive(std::uint64_t seed, int cycles, const CbrConfig& cfg, std::vector<CbrCase> lib) {
  CbrController c;
  EXPECT_TRUE(c.init(cfg, lib, seed));
  Pcg32 rng(99);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * (rng.next() / 4294967296.0); };
  std::vector<double> stream;
  Obstacle obs[20];
  Vec2 pos(0, 0);
  for (int i = 0; i < cycles; ++i) {
    int n = static_cast<int>(rng.next() % 20);
    for (int k = 0; k < n; ++k) obs[k] = Obstacle{Vec2(uni(-6, 6), uni(-6, 6)), uni(0, 0.6)};
    double out[kCbrOutputs];
    c.step(pos, Vec2(15, 2) - pos, obs, n, 1000.0, out);
    for (int k = 0; k < kCbrOutputs; ++k) {
      EXPECT_TRUE(isFinite(out[k]));
      const CbrOutputSpec& s = cbrOutputSpec(k);
      if (k != kCbrObstacleGain) {
        EXPECT_GE(out[k], s.lo);
        EXPECT_LE(out[k], s.hi);
      }
      stream.push_back(out[k]);
    }
    EXPECT_GE(out[kCbrObstacleGain] + 1e-9, out[kCbrNoiseGain] + out[kCbrMoveToGoalGain]);
    pos += Vec2(uni(-0.1, 0.12), uni(-0.1, 0.1));
    stream.push_back(c.info().case_id);
  }
  return stream;
}

TEST(CbrController, DeterministicBySeedAndAlwaysSafe) {
  CbrConfig cfg;
  auto a = drive(7, 1500, cfg, threeCases());
  auto b = drive(7, 1500, cfg, threeCases());
  auto c = drive(8, 1500, cfg, threeCases());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  cfg.learn = true;  // learning too is a function of the seed
  EXPECT_EQ(drive(3, 1500, cfg, threeCases()), drive(3, 1500, cfg, threeCases()));
  cfg.sqrt_similarity = true;
  auto sqrt_run = drive(3, 800, cfg, threeCases());
  EXPECT_EQ(sqrt_run, drive(3, 800, cfg, threeCases()));
  cfg.sqrt_similarity = false;
  EXPECT_NE(sqrt_run, drive(3, 800, cfg, threeCases()));  // the option changes which cases pass
}

TEST(CbrController, SelectsTheCaseThatFitsTheSituation) {
  CbrConfig cfg;
  cfg.adapt_random = false;
  CbrController c;
  ASSERT_TRUE(c.init(cfg, threeCases(), 5));
  double out[kCbrOutputs];
  // A big obstacle 2 m ahead on the way to the goal: only case 2 (blocked front) has a low F_0.
  Obstacle block{Vec2(2.0, 0.0), 0.6};
  for (int i = 0; i < 10; ++i) c.step(Vec2(0, 0), Vec2(20, 0), &block, 1, 1000.0, out);
  EXPECT_EQ(c.info().case_id, 2);
  EXPECT_EQ(out[kCbrNoiseGain], 0.8);
  EXPECT_LT(c.info().f[0], 0.7);
  // Open ground: never the blocked-front case (case 3 differs from case 1 only at the sides, where the
  // weights are small, so either may be drawn).
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    CbrController open;
    ASSERT_TRUE(open.init(cfg, threeCases(), seed));
    open.step(Vec2(0, 0), Vec2(20, 0), nullptr, 0, 1000.0, out);
    EXPECT_NE(open.info().case_id, 2);
    EXPECT_EQ(open.info().f[0], 1.0);
  }
}

TEST(CbrController, StuckRobotGetsMoreNoise) {
  CbrConfig cfg;
  cfg.adapt_random = false;  // only the seed's rules
  std::vector<CbrCase> lib(1);
  lib[0].id = 1;
  lib[0].out[kCbrNoiseGain] = 0.05;
  lib[0].features.short_term = 1.0;
  lib[0].features.long_term = 0.5;
  CbrController stuck, moving;
  ASSERT_TRUE(stuck.init(cfg, lib, 1));
  ASSERT_TRUE(moving.init(cfg, lib, 1));
  double out[kCbrOutputs], out_moving[kCbrOutputs];
  for (int i = 0; i < 400; ++i) {
    stuck.step(Vec2(0, 0), Vec2(30, 0), nullptr, 0, 1000.0, out);
    Vec2 p(0.1 * i, 0);
    moving.step(p, Vec2(100, 0) - p, nullptr, 0, 1000.0, out_moving);
  }
  EXPECT_GT(out[kCbrNoiseGain], 0.05);
  EXPECT_GE(out[kCbrNoiseGain], 0.1);        // the lower bound when stuck
  EXPECT_GT(out[kCbrNoisePersistence], 10.0);
  EXPECT_EQ(out_moving[kCbrNoiseGain], 0.05);  // moving steadily: the case as it is
  EXPECT_EQ(out_moving[kCbrNoisePersistence], 10.0);
}

TEST(CbrController, EmptyLibraryStartsWithTheDefaultCase) {
  CbrController c;
  ASSERT_TRUE(c.init(CbrConfig(), {}, 2));
  double out[kCbrOutputs];
  c.step(Vec2(0, 0), Vec2(5, 5), nullptr, 0, 1000.0, out);
  ASSERT_EQ(c.library().size(), 1u);
  EXPECT_EQ(c.info().case_id, 1);
  EXPECT_GE(out[kCbrObstacleGain], out[kCbrNoiseGain] + out[kCbrMoveToGoalGain] - 1e-9);
}

TEST(CbrController, LearningStaysWithinTheCap) {
  CbrConfig cfg;
  cfg.learn = true;
  CbrController c;
  Pcg32 rng(4);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * (rng.next() / 4294967296.0); };
  Obstacle obs[30];
  double out[kCbrOutputs];
  bool created = false;
  long long switches = 0;
  std::vector<CbrCase> given = threeCases();
  given[1].uses = 5;  // statistics the library came with
  given[1].activation = 0.25;
  ASSERT_TRUE(c.init(cfg, given, 11));
  for (int i = 0; i < 6000; ++i) {
    int n = static_cast<int>(rng.next() % 30);
    for (int k = 0; k < n; ++k) obs[k] = Obstacle{Vec2(uni(-5, 5), uni(-5, 5)), uni(0, 1.0)};
    c.step(Vec2(0.01 * i, 0), Vec2(80.0 - 0.01 * i, 0), obs, n, 1000.0, out);
    created = created || c.info().created;
    switches += c.info().switched;
  }
  EXPECT_TRUE(created);
  EXPECT_LE(c.library().size(), 10u);
  // Every application counts once, on top of what the library came with; activation rides along.
  long long uses = 0;
  for (const CbrCase& k : c.library()) uses += k.uses;
  EXPECT_GT(switches, 1);
  EXPECT_EQ(uses, switches + 5);
  EXPECT_EQ(c.library()[1].activation, 0.25);
  for (std::size_t k = given.size(); k < c.library().size(); ++k) EXPECT_EQ(c.library()[k].activation, 0.0);
  bool success_moved = false;
  for (const CbrCase& k : c.library()) success_moved = success_moved || k.success != 0.0;
  EXPECT_TRUE(success_moved);
}

// GoTo_CBR and GoToOutdoor_CBR in the executor: zero output until the first case is posted, then bounded
// commands; without a library the state is a load error that names CBRGetCase.
TEST(CbrExecutor, GoToCbrStatesCompileAndRun) {
  for (const char* name : {"GoTo_CBR", "GoToOutdoor_CBR"}) {
    Mission m = missionWith(fsaOf({S("Start", name, {P("Goal_Location", "20, 0")})}, {}));
    Program prog;
    LoadError err;
    EXPECT_FALSE(compile(m, 0, prog, err));
    EXPECT_NE(err.message.find("CBRGetCase"), std::string::npos) << err.message;
    std::vector<CbrCase> lib = threeCases();
    CompileInputs in;
    in.cbr_cases = &lib;
    ASSERT_TRUE(compile(m, 0, in, prog, err)) << err.message;
    EXPECT_TRUE(prog.uses_cbr);
    EXPECT_TRUE(prog.uses_obstacles);
    EXPECT_EQ(prog.cbr_cases.size(), 3u);
    Executor ex;
    ASSERT_TRUE(ex.init(prog));
    SensorFrame* frame = new SensorFrame();
    Command cmd;
    Pose pose{0, 0, 0};
    double moved = 0.0;
    for (int i = 1; i <= 300; ++i) {
      *frame = frameAt(i, pose.x, pose.y, pose.heading_deg);
      frame->num_obstacles = 1;
      frame->obstacles[0] = Obstacle{worldToEgo(Vec2(8, 0.3), Vec2(pose.x, pose.y), pose.heading_deg), 0.5};
      ex.step(*frame, cmd);
      if (i <= 2) {  // the FSA's first cycle, then the CBR gains still read 0
        EXPECT_EQ(cmd.velocity, Vec2()) << name << " cycle " << i;
      }
      EXPECT_LE(norm(cmd.velocity), prog.drive.max_vel + 1e-12);
      moved += norm(cmd.velocity);
      testing::integrate(pose, cmd.velocity, 1.0);
    }
    EXPECT_GT(moved, 5.0) << name;
    EXPECT_GT(pose.x, 5.0) << name;  // it made its way toward the goal
    EXPECT_GE(ex.cbr().info().case_id, 1);
    EXPECT_GE(ex.cbrOutputs()[kCbrObstacleGain],
              ex.cbrOutputs()[kCbrNoiseGain] + ex.cbrOutputs()[kCbrMoveToGoalGain] - 1e-9);
    delete frame;
  }
}

TEST(CbrExecutor, RegionCountMustMatchTheLibrary) {
  Mission m = missionWith(fsaOf({S("Start", "GoTo_CBR")}, {}));
  std::vector<CbrCase> lib = threeCases();
  CompileInputs in;
  in.cbr_cases = &lib;
  in.cbr.features.num_regions = 8;
  Program prog;
  LoadError err;
  EXPECT_FALSE(compile(m, 0, in, prog, err));
  EXPECT_NE(err.message.find("regions"), std::string::npos) << err.message;
}

}  // namespace
}  // namespace mforge::runtime
