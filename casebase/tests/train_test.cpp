// CaseTrainer (train.hpp, docs/casebase.md): case creation and reuse, success from progress, the cap
// and forgetting, determinism, and the errors of a bad or incomplete log.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mforge/casebase/train.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/sim/run_log.hpp"

namespace {

namespace rt = mforge::runtime;
using mforge::casebase::CaseLibrary;
using mforge::casebase::CaseTrainer;
using mforge::casebase::ForgetPolicy;
using mforge::casebase::TrainOptions;

// A situation: one obstacle at a fixed egocentric place (or none) while the robot drives east at
// 0.1 m per cycle toward a goal at (1000, 0).
struct Situation {
  bool obstacle = false;
  rt::Obstacle o;
};
Situation freeSpace() { return Situation{}; }
Situation ahead(double x, double r) { return Situation{true, rt::Obstacle{rt::Vec2(x, 0.0), r}}; }

struct Driver {
  CaseTrainer& trainer;
  double x = 0.0;
  void drive(const Situation& s, int records, double speed = 0.1) {
    for (int i = 0; i < records; ++i) {
      trainer.record(0, rt::Vec2(x, 0.0), 0.0, rt::Vec2(1000.0, 0.0), &s.o, s.obstacle ? 1 : 0);
      x += speed;
    }
  }
};

// The (unsmoothed) traversability the features give for a situation.
std::vector<double> traversability(const Situation& s) {
  rt::CbrConfig c;
  rt::CbrSpatial sp;
  rt::cbrSpatialFeatures(c.features, rt::Vec2(100.0, 0.0), &s.o, s.obstacle ? 1 : 0, 1000.0, sp);
  double f[rt::kCbrMaxRegions];
  rt::cbrTraversability(sp, c.d_min, c.d_max, f);
  return std::vector<double>(f, f + c.features.num_regions);
}

double similarity(const std::vector<double>& a, const std::vector<double>& b) {
  double w[rt::kCbrMaxRegions];
  rt::cbrRegionWeights(static_cast<int>(a.size()), w);
  return rt::cbrSpatialSimilarity(a.data(), b.data(), w, static_cast<int>(a.size()), false);
}

TrainOptions sharpOptions() {
  TrainOptions o;
  o.cbr.smooth_f = 0.0;  // the situation's F is this cycle's: no blending at the segment boundaries
  return o;
}

// The trainer's situation is the runtime controller's: the same features and smoothed F, cycle by cycle.
TEST(CaseTrainer, FeaturesAreTheRuntimeControllers) {
  rt::CbrConfig config;
  rt::CbrController controller;
  ASSERT_TRUE(controller.init(config, {}, 5));
  rt::CbrSituation situation;
  situation.configure(config);
  double out[rt::kCbrOutputs];
  for (int i = 0; i < 300; ++i) {
    rt::Obstacle obs[2] = {{rt::Vec2(2.0 + 0.01 * i, 0.3), 1.0}, {rt::Vec2(-1.0, 2.0 - 0.005 * i), 0.6}};
    int n = (i / 50) % 3;
    rt::Vec2 pos(0.07 * i, 0.01 * i), goal_ego(30.0 - 0.07 * i, 4.0);
    controller.step(pos, goal_ego, obs, n, 1000.0, out);
    situation.update(pos, goal_ego, obs, n, 1000.0);
    const rt::CbrStepInfo& info = controller.info();
    ASSERT_EQ(info.env.spatial.goal_distance, situation.features().spatial.goal_distance);
    ASSERT_EQ(info.env.short_term, situation.features().short_term) << i;
    ASSERT_EQ(info.env.long_term, situation.features().long_term) << i;
    for (int j = 0; j < config.features.num_regions; ++j) {
      ASSERT_EQ(info.env.spatial.density[j], situation.features().spatial.density[j]) << i;
      ASSERT_EQ(info.f[j], situation.traversability()[j]) << i;
    }
  }
}

TEST(CaseTrainer, CreatesCasesForNewSituationsAndReusesThemWhenTheyRepeat) {
  TrainOptions o = sharpOptions();
  CaseTrainer t(o, CaseLibrary{});
  Driver d{t};
  t.beginRun(1);
  d.drive(freeSpace(), 200);
  EXPECT_EQ(t.cases().size(), 1u);  // the default case for the first situation, reused on the way
  d.drive(ahead(3.0, 1.5), 200);
  ASSERT_EQ(t.cases().size(), 2u);  // a blocked front is not similar enough
  EXPECT_LT(t.cases()[1].features.spatial.distance[0], 1.5);
  auto created = t.stats().created;
  auto episodes = t.stats().episodes;
  // The same two situations again: reused, nothing created.
  d.drive(freeSpace(), 200);
  d.drive(ahead(3.0, 1.5), 200);
  t.endRun();
  EXPECT_EQ(t.stats().created, created);
  EXPECT_EQ(t.cases().size(), 2u);
  EXPECT_GT(t.stats().episodes, episodes);
  EXPECT_GE(t.usage()[0].uses, 2);
  EXPECT_GE(t.usage()[1].uses, 2);
}

TEST(CaseTrainer, SuccessGrowsWhileTheRobotProgressesAndFallsWhenItStalls) {
  TrainOptions o = sharpOptions();
  CaseTrainer moving(o, CaseLibrary{});
  Driver d{moving};
  moving.beginRun(1);
  d.drive(freeSpace(), 400);
  moving.endRun();
  ASSERT_EQ(moving.cases().size(), 1u);
  EXPECT_GT(moving.cases()[0].success, 0.0);

  CaseTrainer stuck(o, CaseLibrary{});
  Driver s{stuck};
  stuck.beginRun(1);
  s.drive(freeSpace(), 400, 0.0);  // standing still: no progress toward the goal
  stuck.endRun();
  ASSERT_GE(stuck.cases().size(), 1u);
  EXPECT_LT(stuck.cases()[0].success, 0.0);
  // The case that did not help was adapted with the motion rules: more noise than the default 0.2.
  EXPECT_GT(stuck.cases()[0].out[rt::kCbrNoiseGain], rt::cbrOutputSpec(rt::kCbrNoiseGain).def);
}

// A: free space (much used); B: a blocked front (used once); C: a half-open front, nearer A than B.
// With room for two cases, C makes the trainer forget B, the least used and least activated.
void forgetLeastUsed(ForgetPolicy policy) {
  Situation a = freeSpace(), b = ahead(2.5, 1.5), c = ahead(4.5, 1.5);
  auto fa = traversability(a), fb = traversability(b), fc = traversability(c);
  ASSERT_GT(similarity(fc, fa), similarity(fc, fb));  // C's nearest case is A: A is kept as C's base
  TrainOptions o = sharpOptions();
  o.max_cases = 2;
  o.forget = policy;
  o.create_other = 0.95;  // C differs enough from A to be a case of its own
  ASSERT_LT(0.9 * similarity(fc, fa) + 0.1, o.create_other);
  CaseTrainer t(o, CaseLibrary{});
  Driver d{t};
  t.beginRun(1);
  d.drive(a, 400);
  d.drive(b, 30);
  ASSERT_EQ(t.cases().size(), 2u);
  int id_a = t.cases()[0].id, id_b = t.cases()[1].id;
  EXPECT_GT(t.usage()[0].uses, t.usage()[1].uses);
  EXPECT_GT(t.usage()[0].activation, t.usage()[1].activation);
  d.drive(c, 100);
  t.endRun();
  ASSERT_EQ(t.cases().size(), 2u);  // the cap holds
  EXPECT_GE(t.stats().forgotten, 1);
  EXPECT_EQ(t.cases()[0].id, id_a);
  EXPECT_NE(t.cases()[1].id, id_b);
  EXPECT_GT(t.cases()[1].id, id_b);  // the new case for C
  EXPECT_GT(t.cases()[1].features.spatial.distance[0], 1.5);
}

// Two robots in one log keep their own features and episodes: a second robot that repeats the first
// one's trajectory record for record finds the same cases and uses each twice as often.
TEST(CaseTrainer, RobotsOfALogAreTrackedSeparately) {
  TrainOptions o = sharpOptions();
  auto drive = [&](int robots) {
    CaseTrainer t(o, CaseLibrary{});
    t.beginRun(robots);
    Situation segments[3] = {freeSpace(), ahead(3.0, 1.5), freeSpace()};
    double x = 0.0;
    for (const Situation& s : segments)
      for (int i = 0; i < 150; ++i, x += 0.1)
        for (int r = 0; r < robots; ++r)
          t.record(r, rt::Vec2(x, 10.0 * r), 0.0, rt::Vec2(1000.0, 10.0 * r), &s.o, s.obstacle ? 1 : 0);
    t.endRun();
    return t;
  };
  CaseTrainer one = drive(1), two = drive(2);
  ASSERT_EQ(one.cases().size(), two.cases().size());
  for (std::size_t i = 0; i < one.cases().size(); ++i) {
    EXPECT_EQ(one.cases()[i].features.spatial.density[0], two.cases()[i].features.spatial.density[0]);
    EXPECT_EQ(one.cases()[i].features.short_term, two.cases()[i].features.short_term);
    EXPECT_EQ(one.cases()[i].features.long_term, two.cases()[i].features.long_term);
    EXPECT_EQ(2 * one.usage()[i].uses, two.usage()[i].uses);
  }
}

TEST(CaseTrainer, LibraryOfOneKeepsItsCase) {
  TrainOptions o = sharpOptions();
  o.max_cases = 1;
  CaseTrainer t(o, CaseLibrary{});
  Driver d{t};
  t.beginRun(1);
  d.drive(freeSpace(), 100);
  d.drive(ahead(2.5, 1.5), 100);
  t.endRun();
  ASSERT_EQ(t.cases().size(), 1u);
  EXPECT_EQ(t.stats().created, 1);
  EXPECT_EQ(t.stats().forgotten, 0);
}

TEST(CaseTrainer, FullLibraryForgetsTheLeastActivatedCase) { forgetLeastUsed(ForgetPolicy::kActivation); }
TEST(CaseTrainer, FullLibraryForgetsTheLeastUsedCase) { forgetLeastUsed(ForgetPolicy::kUsage); }

// ---- logs ------------------------------------------------------------------------------------------

std::string tmp(const std::string& name) { return ::testing::TempDir() + "/casebase_train_" + name; }

// A log of one robot driving east through a field of obstacles that come and go.
// With `features`, the records with a goal also carry the CBR features of their obstacles (MissionLab's
// settings, as `mforge run --log-features` logs them).
std::string writeLog(const std::string& path, bool log_obstacles, bool with_goal = true, int steps = 600,
                     bool features = false) {
  std::ostringstream text;
  mforge::sim::RunLogWriter w(text, log_obstacles);
  if (features) w.logFeatures(mforge::sim::RunLogFeatureConfig{});
  mforge::sim::RunLogHeader h;
  h.mission = "m.cdl";
  h.world = "w.ovl";
  h.max_steps = steps;
  h.sensor_range = 1000;
  mforge::sim::RunLogHeader::RobotInfo r;
  r.name = "robot1";
  r.max_vel = 0.5;
  r.fsas = {"FSA"};
  r.states_total = 2;
  h.robots.push_back(r);
  h.features = w.features();
  w.header(h);
  for (int i = 0; i < steps; ++i) {
    mforge::sim::RunLogStep s;
    s.step = i;
    s.t = i;
    s.x = 0.1 * i;
    s.y = 0.02 * (i % 7);
    s.heading_deg = 0.0;
    if (with_goal) s.goal = mforge::sim::Vec2{80.0, 0.0};
    s.fsas = {{"FSA", "Go", "GoTo_CBR"}};
    int phase = (i / 100) % 3;
    if (phase > 0) {
      s.obstacles.push_back({mforge::sim::Vec2{phase == 1 ? 3.0 : 5.0, 0.5 * phase}, 1.2});
      s.obstacles.push_back({mforge::sim::Vec2{6.0, -2.0}, 0.8});
    }
    s.num_obstacles = static_cast<int>(s.obstacles.size());
    if (features && s.goal) {
      std::vector<rt::Obstacle> obs;
      for (const auto& [c, radius] : s.obstacles) obs.push_back(rt::Obstacle{rt::Vec2(c.x, c.y), radius});
      mforge::sim::logStepFeatures(*w.features(), obs.data(), static_cast<int>(obs.size()), s);
    }
    w.step(s);
  }
  mforge::sim::RunSummary sum;
  sum.steps = steps;
  sum.robots.push_back(mforge::sim::RobotResult{});
  sum.robots.back().name = "robot1";
  w.footer(sum);
  std::ofstream(path, std::ios::binary) << text.str();
  return text.str();
}

std::string trainJson(const std::vector<std::string>& logs, const TrainOptions& options = TrainOptions{}) {
  CaseTrainer t(options, CaseLibrary{});
  for (const auto& l : logs) {
    auto r = t.trainLog(l);
    EXPECT_TRUE(r) << r.error().str();
  }
  return mforge::casebase::writeCasesJson(t.library());
}

TEST(CaseTrainer, SameLogsGiveByteIdenticalLibraries) {
  std::string a = tmp("det_a.jsonl"), b = tmp("det_b.jsonl");
  writeLog(a, true);
  writeLog(b, true, true, 300);
  std::string first = trainJson({a, b});
  EXPECT_EQ(first, trainJson({a, b}));
  EXPECT_NE(first, trainJson({b, a}));  // the order of the logs is part of the input
  auto lib = mforge::casebase::readCasesJson(first, "x.json");
  ASSERT_TRUE(lib) << lib.error().str();
  EXPECT_GE(lib->cases.size(), 2u);
  EXPECT_GT(lib->cases.front().uses, 0);  // the statistics survive the file
  EXPECT_EQ(mforge::casebase::writeCasesJson(*lib), first);
}

// Progress within a log: a call every `every` step records, with the bytes read so far (growing, at
// most the file's size), and the same library as without it.
TEST(CaseTrainer, ProgressWithinALogChangesNothingTrained) {
  const std::string path = tmp("progress.jsonl");
  writeLog(path, true, true, 300);
  std::vector<CaseTrainer::LogProgress> seen;
  CaseTrainer t(TrainOptions{}, CaseLibrary{});
  auto r = t.trainLog(path, [&](const CaseTrainer::LogProgress& p) { seen.push_back(p); }, 70);
  ASSERT_TRUE(r) << r.error().str();
  const auto size = std::filesystem::file_size(path);
  ASSERT_EQ(static_cast<std::int64_t>(seen.size()), t.stats().records / 70);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].records, 70 * static_cast<std::int64_t>(i + 1));
    EXPECT_EQ(seen[i].size, size);
    EXPECT_LE(seen[i].bytes, size);
    if (i > 0) {
      EXPECT_GT(seen[i].bytes, seen[i - 1].bytes);
    }
  }
  EXPECT_EQ(mforge::casebase::writeCasesJson(t.library()), trainJson({path}));
}

TEST(CaseTrainer, MalformedLogIsAnErrorAtFileLineColumn) {
  std::string path = tmp("bad.jsonl");
  std::string text = writeLog(tmp("good.jsonl"), true, true, 20);
  // Break the fourth line (the third step record).
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) pos = text.find('\n', pos) + 1;
  text.insert(pos + 1, "\"pose\": oops, ");
  std::ofstream(path, std::ios::binary) << text;
  CaseTrainer t(TrainOptions{}, CaseLibrary{});
  auto r = t.trainLog(path);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, mforge::ErrorCode::kBadInput);
  EXPECT_EQ(r.error().where.file, path);
  EXPECT_EQ(r.error().where.line, 4);
  EXPECT_GT(r.error().where.col, 0);
}

TEST(CaseTrainer, LogWithoutObstaclesOrGoalNamesWhatIsMissing) {
  std::string no_obstacles = tmp("noobs.jsonl"), no_goal = tmp("nogoal.jsonl");
  writeLog(no_obstacles, false);
  writeLog(no_goal, true, false);
  CaseTrainer t(TrainOptions{}, CaseLibrary{});
  auto r = t.trainLog(no_obstacles);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("--log-obstacles"), std::string::npos) << r.error().str();
  EXPECT_EQ(r.error().where.line, 102);  // the first record with obstacles: step 100, after the header
  auto g = t.trainLog(no_goal);
  ASSERT_FALSE(g);
  EXPECT_NE(g.error().message.find("'goal'"), std::string::npos) << g.error().str();
}

// A log that carries the features (`--log-features`) trains the library its obstacles train, bit for
// bit, without them: the trainer takes the features as they are when the log's settings are its own.
// (The log's obstacles here are exact at the log's 1e-4 m, so both routes see the same numbers.)
TEST(CaseTrainer, LoggedFeaturesTrainTheLibraryTheObstaclesTrain) {
  const std::string obstacles = tmp("feat_obs.jsonl"), features = tmp("feat_only.jsonl"), both = tmp("feat_both.jsonl");
  writeLog(obstacles, true);
  writeLog(features, false, true, 600, true);
  writeLog(both, true, true, 600, true);
  const std::string want = trainJson({obstacles});
  auto lib = mforge::casebase::readCasesJson(want, "x.json");
  ASSERT_TRUE(lib) << lib.error().str();
  EXPECT_GE(lib->cases.size(), 2u);  // the obstacles shaped the library
  EXPECT_EQ(trainJson({features}), want);
  EXPECT_EQ(trainJson({both}), want);
  CaseTrainer t(TrainOptions{}, CaseLibrary{});
  EXPECT_TRUE(t.usesLoggedFeatures(mforge::sim::RunLogFeatureConfig{}));
}

// Features of other settings are not used: the obstacles are (the same library as from them alone),
// and without obstacles the trainer says which settings differ.
TEST(CaseTrainer, FeaturesOfOtherSettingsAreRecomputedOrRefused) {
  const std::string obstacles = tmp("feat6_obs.jsonl"), features = tmp("feat6_only.jsonl"), both = tmp("feat6_both.jsonl");
  writeLog(obstacles, true);
  writeLog(features, false, true, 600, true);
  writeLog(both, true, true, 600, true);
  TrainOptions six;
  six.cbr.features.num_regions = 6;
  CaseTrainer probe(six, CaseLibrary{});
  EXPECT_FALSE(probe.usesLoggedFeatures(mforge::sim::RunLogFeatureConfig{}));
  const std::string want = trainJson({obstacles}, six);
  EXPECT_EQ(trainJson({both}, six), want);
  EXPECT_NE(want, trainJson({obstacles}));  // 6 regions are another library
  TrainOptions shorter;
  shorter.range = 50.0;
  CaseTrainer t(shorter, CaseLibrary{});
  auto r = t.trainLog(features);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, mforge::ErrorCode::kBadInput);
  EXPECT_EQ(r.error().where.line, 102);  // the first record with obstacles (step 100)
  EXPECT_NE(r.error().message.find("range 1000 m"), std::string::npos) << r.error().str();
  EXPECT_NE(r.error().message.find("50 m"), std::string::npos) << r.error().str();
  CaseTrainer t6(six, CaseLibrary{});
  auto r6 = t6.trainLog(features);
  ASSERT_FALSE(r6);
  EXPECT_NE(r6.error().message.find("--regions 4"), std::string::npos) << r6.error().str();
}

}  // namespace
