// Learning momentum (GoTo_LM) and the QLEARN coordinator: situation classification, bounds, the two
// LM strategies, determinism by seed, the Watkins update against a hand computation, Q-table
// save/load through the executor, and QLEARN missions compiled from hand-built IR.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "mforge/runtime/executor.hpp"
#include "mforge/runtime/learned_files.hpp"
#include "mforge/runtime/learning_momentum.hpp"
#include "mforge/runtime/qlearn.hpp"
#include "test_util.hpp"

namespace mforge::runtime {
namespace {

ExecutorConfig seeded(std::uint64_t seed) {
  ExecutorConfig c;
  c.seed = seed;
  return c;
}


using testing::frameAt;
using testing::fsaOf;
using testing::integrate;
using testing::missionWith;
using testing::P;
using testing::R;
using testing::S;

// ---- learning momentum: pure pieces ---------------------------------------------------------------

TEST(LearningMomentum, ClassifiesTheFourSituations) {
  EXPECT_EQ(lmClassify(0.019, 0.5, 5.0), LmSituation::kNoMovement);           // barely moving
  EXPECT_EQ(lmClassify(0.2, 0.2 * 0.03, 0.0), LmSituation::kProgress);        // ratio 0.03 > 0.025
  EXPECT_EQ(lmClassify(0.2, 0.2 * 0.02, 1.5), LmSituation::kNoProgressWithObstacles);  // >= 1.5
  EXPECT_EQ(lmClassify(0.2, 0.2 * 0.02, 1.49), LmSituation::kNoProgressWithoutObstacles);
  EXPECT_EQ(lmClassify(0.2, -0.1, 0.0), LmSituation::kNoProgressWithoutObstacles);  // moving away
}

TEST(LearningMomentum, BoundsInOrderObstacleDominates) {
  LmValues v;
  v.goal_gain = 7.0;       // -> 2
  v.wander_gain = 4.0;     // stays 4
  v.obstacle_gain = 0.0;   // lower bound goal + wander = 6, then upper bound 5 wins (MissionLab's order)
  v.sphere = -1.0;         // -> 0.1
  v.persistence = 40;      // -> max
  lmApplyBounds(v, 15);
  EXPECT_DOUBLE_EQ(v.goal_gain, 2.0);
  EXPECT_DOUBLE_EQ(v.wander_gain, 4.0);
  EXPECT_DOUBLE_EQ(v.obstacle_gain, 5.0);
  EXPECT_DOUBLE_EQ(v.sphere, 0.1);
  EXPECT_EQ(v.persistence, 15);

  LmValues w;
  w.goal_gain = 0.1;       // -> 0.5
  w.wander_gain = 0.0;     // -> 0.01
  w.obstacle_gain = 0.2;   // -> 0.51 = goal + wander
  w.sphere = 9.0;          // -> 5
  w.persistence = 0;       // -> 1
  lmApplyBounds(w, 10);
  EXPECT_DOUBLE_EQ(w.goal_gain, 0.5);
  EXPECT_DOUBLE_EQ(w.wander_gain, 0.01);
  EXPECT_DOUBLE_EQ(w.obstacle_gain, 0.5 + 0.01);
  EXPECT_DOUBLE_EQ(w.sphere, 5.0);
  EXPECT_EQ(w.persistence, 1);
}

TEST(LearningMomentum, StrategiesDifferOnlyInTheBlockedSphere) {
  LmDeltaTable b = lmDeltaTable(LmStrategy::kBallooning), q = lmDeltaTable(LmStrategy::kSqueezing);
  const int blocked = static_cast<int>(LmSituation::kNoProgressWithObstacles);
  EXPECT_GT(b.d[blocked][kLmSphere].hi, 0.0);
  EXPECT_GE(b.d[blocked][kLmSphere].lo, 0.0);
  EXPECT_LT(q.d[blocked][kLmSphere].lo, 0.0);
  EXPECT_LE(q.d[blocked][kLmSphere].hi, 0.0);
  for (int s = 0; s < kLmSituations; ++s)
    for (int p = 0; p < kLmParams; ++p) {
      if (s == blocked && p == kLmSphere) continue;
      EXPECT_EQ(b.d[s][p].lo, q.d[s][p].lo);
      EXPECT_EQ(b.d[s][p].hi, q.d[s][p].hi);
    }
}

// Drives the end-of-cycle routine directly: the robot stands still next to 3 affecting obstacles, so
// every re-assessment is NO_MOVEMENT; moving it in a circle around the goal is NO_PROGRESS.
TEST(LearningMomentum, EndOfCycleReassessesEveryTenCycles) {
  LmState st;
  LmConfig cfg;
  LmDeltaTable t = lmDeltaTable(cfg.strategy);
  Pcg32 rng(5);
  for (int c = 1; c <= 31; ++c) {
    st.noteGoalDistance(10.0);
    st.noteAffectingObstacles(3);
    lmEndOfCycle(st, cfg, t, Vec2(1.0, 1.0), rng);
  }
  // MissionLab's counter: re-assessments at the 11th, 21st and 31st end of cycle.
  EXPECT_EQ(st.updates, 3u);
  EXPECT_EQ(st.situation, LmSituation::kNoMovement);
  EXPECT_EQ(st.situation_counts[static_cast<int>(LmSituation::kNoMovement)], 3u);
  // NO_MOVEMENT raises the wander gain by [0.1, 0.5] each time, from its lower bound.
  EXPECT_GE(st.values.wander_gain, 0.01 + 0.1 * 2);
  EXPECT_LE(st.values.wander_gain, 0.01 + 0.5 * 3 + 1e-12);
  EXPECT_GE(st.values.obstacle_gain, st.values.goal_gain + st.values.wander_gain);
}

TEST(LearningMomentum, SpheresGrowWhenBallooningAndShrinkWhenSqueezing) {
  // Moving sideways (no progress to the goal) with 2 affecting obstacles per cycle.
  auto run = [](LmStrategy s) {
    LmState st;
    LmConfig cfg;
    cfg.strategy = s;
    LmDeltaTable t = lmDeltaTable(s);
    Pcg32 rng(11);
    double before = -1.0;
    for (int c = 0; c < 40; ++c) {
      st.noteGoalDistance(20.0);  // constant: ratio 0
      st.noteAffectingObstacles(2);
      lmEndOfCycle(st, cfg, t, Vec2(0.1 * c, 0.0), rng);
      if (c == 0) before = st.values.sphere;
    }
    EXPECT_EQ(st.situation_counts[static_cast<int>(LmSituation::kNoProgressWithObstacles)], st.updates);
    return st.values.sphere - before;
  };
  double grow = run(LmStrategy::kBallooning);
  double shrink = run(LmStrategy::kSqueezing);
  EXPECT_GT(grow, 0.0);
  EXPECT_LT(shrink, 0.0);
}

// ---- GoTo_LM in the executor ----------------------------------------------------------------------

Mission lmMission(double gx, double gy) {
  return missionWith(fsaOf({S("Start", "Stop"),
                            S("Go", "GoTo_LM", {P("Goal_Location", std::to_string(gx) + ", " + std::to_string(gy))}),
                            S("Done", "Stop")},
                           {R("Start", "Go", "Immediate"),
                            R("Go", "Done", "AtGoal", {P("Goal_Location", std::to_string(gx) + ", " + std::to_string(gy)),
                                                       P("Goal_Tolerance", "0.5")})}),
                     DriveSettings{0.5, 0.2, 0.05, false, 1.0});
}

// A wall of obstacles across the path, world frame (the frame is made egocentric per cycle).
struct World {
  std::vector<Vec2> centers;
  double radius = 0.6;
};

void senseInto(const World& w, const Pose& p, SensorFrame& f) {
  f.num_obstacles = 0;
  for (Vec2 c : w.centers)
    if (f.num_obstacles < kMaxObstacles) f.obstacles[f.num_obstacles++] = Obstacle{testing::ego(p, c.x, c.y), w.radius};
}

struct LmRun {
  std::vector<double> trace;  // x, y per cycle
  LmState lm;
  bool completed = false;
};

LmRun runLm(std::uint64_t seed, LmStrategy strategy, const World& w, int cycles) {
  Program prog;
  LoadError err;
  EXPECT_TRUE(compile(lmMission(20.0, 0.0), 0, prog, err)) << err.message;
  EXPECT_TRUE(prog.uses_lm);
  auto ex = std::make_unique<Executor>();
  ExecutorConfig cfg;
  cfg.seed = seed;
  cfg.lm.strategy = strategy;
  EXPECT_TRUE(ex->init(prog, cfg));
  auto f = std::make_unique<SensorFrame>();
  Pose pose{0.0, 0.0, 0.0};
  Command cmd;
  LmRun out;
  for (int c = 0; c < cycles && !ex->completed(); ++c) {
    *f = frameAt(c, pose.x, pose.y, pose.heading_deg);
    senseInto(w, pose, *f);
    ex->step(*f, cmd);
    EXPECT_TRUE(isFinite(cmd.velocity));
    EXPECT_LE(norm(cmd.velocity), 0.5 + 1e-12);
    integrate(pose, cmd.velocity, 1.0);
    out.trace.push_back(pose.x);
    out.trace.push_back(pose.y);
  }
  out.lm = ex->learningMomentum();
  out.completed = ex->completed();
  return out;
}

World wall() {
  World w;
  for (int k = -3; k <= 3; ++k) w.centers.push_back(Vec2(8.0, 1.0 * k));
  return w;
}

TEST(GoToLm, CompilesAndReadsTheLmValues) {
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(lmMission(5.0, 0.0), 0, prog, err)) << err.message;
  int bound = 0;
  for (const SchemaNode& n : prog.schemas)
    if (n.lm != LmBinding::kNone) ++bound;
  EXPECT_EQ(bound, 3);  // goal, obstacle (+ sphere), wander (+ persistence)
  // In the open, the goal is reached and every re-assessment but the first windows says PROGRESS.
  World none;
  LmRun r = runLm(3, LmStrategy::kBallooning, none, 2000);
  EXPECT_TRUE(r.completed);
  EXPECT_GT(r.lm.updates, 3u);
  EXPECT_GE(r.lm.situation_counts[static_cast<int>(LmSituation::kProgress)], r.lm.updates - 1);
  EXPECT_DOUBLE_EQ(r.lm.values.goal_gain, 2.0);  // PROGRESS pushes the goal gain to its bound
}

TEST(GoToLm, DeterministicBySeed) {
  World w = wall();
  LmRun a = runLm(7, LmStrategy::kBallooning, w, 600);
  LmRun b = runLm(7, LmStrategy::kBallooning, w, 600);
  LmRun c = runLm(8, LmStrategy::kBallooning, w, 600);
  EXPECT_EQ(a.trace, b.trace);
  EXPECT_NE(a.trace, c.trace);
  LmRun d = runLm(7, LmStrategy::kSqueezing, w, 600);
  EXPECT_NE(a.trace, d.trace);
}

TEST(GoToLm, BlockedByAWallTheSphereMovesTheStrategysWay) {
  // A dense wall the goal vector points into: the robot gets NO_PROGRESS_WITH_OBSTACLES at some point;
  // ballooning then never lowers the sphere in that situation, squeezing never raises it.
  World w;
  for (int k = -12; k <= 12; ++k) w.centers.push_back(Vec2(8.0, 0.5 * k));
  for (LmStrategy s : {LmStrategy::kBallooning, LmStrategy::kSqueezing}) {
    Program prog;
    LoadError err;
    ASSERT_TRUE(compile(lmMission(20.0, 0.0), 0, prog, err)) << err.message;
    auto ex = std::make_unique<Executor>();
    ExecutorConfig cfg;
    cfg.seed = 21;
    cfg.lm.strategy = s;
    ASSERT_TRUE(ex->init(prog, cfg));
    auto f = std::make_unique<SensorFrame>();
    Pose pose{0.0, 0.0, 0.0};
    Command cmd;
    int blocked_updates = 0;
    std::uint64_t seen = 0;
    double sphere = -1.0;
    for (int c = 0; c < 1500; ++c) {
      *f = frameAt(c, pose.x, pose.y, pose.heading_deg);
      senseInto(w, pose, *f);
      ex->step(*f, cmd);
      integrate(pose, cmd.velocity, 1.0);
      const LmState& lm = ex->learningMomentum();
      if (lm.updates != seen) {
        seen = lm.updates;
        if (lm.situation == LmSituation::kNoProgressWithObstacles && sphere >= 0.0) {
          ++blocked_updates;
          if (s == LmStrategy::kBallooning) EXPECT_GE(lm.values.sphere, std::fmin(sphere, 5.0) - 1e-12);
          else EXPECT_LE(lm.values.sphere, std::fmax(sphere, 0.1) + 1e-12);
        }
        sphere = lm.values.sphere;
      }
    }
    EXPECT_GT(blocked_updates, 0) << toString(s);
  }
}

// ---- QLEARN ---------------------------------------------------------------------------------------

TEST(QLearn, StateIndexAndReinforcerWildcards) {
  EXPECT_EQ(qState(1, 2, 3u), 7);  // MoveToward with Detect and Near: sample_qlearn's state 7
  EXPECT_EQ(qState(0, 3, 2u), 6);
  QReinforcer r[3] = {{6, 1, 10.0}, {kQAny, 0, -1.0}, {7, kQAny, 0.5}};
  EXPECT_DOUBLE_EQ(qReward(r, 3, 6, 1), 10.0);
  EXPECT_DOUBLE_EQ(qReward(r, 3, 6, 0), -1.0);
  EXPECT_DOUBLE_EQ(qReward(r, 3, 7, 0), -0.5);
  EXPECT_DOUBLE_EQ(qReward(r, 3, 7, 1), 0.5);
  EXPECT_DOUBLE_EQ(qReward(r, 3, 2, 1), 0.0);
}

TEST(QLearn, WatkinsUpdateMatchesHandComputation) {
  // 3 states x 2 actions.
  double q[6] = {1.0, 1.5, 1.2, 1.9, 1.1, 1.3};
  // Q(0,1) += 0.1 * (10 + 0.8 * max(Q(1,.)) - Q(0,1)) = 1.5 + 0.1 * (10 + 1.52 - 1.5) = 2.502
  qWatkinsUpdate(q, 2, 0, 1, 10.0, 1, 0.1, 0.8);
  EXPECT_NEAR(q[1], 2.502, 1e-12);
  for (int i : {0, 2, 3, 4, 5}) EXPECT_NE(q[i], 2.502);
  // Terminal-like self loop: Q(2,0) += 0.5 * (0 + 0.8 * 1.3 - 1.1) = 1.1 - 0.03 = 1.07
  qWatkinsUpdate(q, 2, 2, 0, 0.0, 2, 0.5, 0.8);
  EXPECT_NEAR(q[4], 1.07, 1e-12);
}

TEST(QLearn, GreedyAndEpsilon) {
  double row[4] = {1.0, 3.0, 3.0, 2.0};
  EXPECT_EQ(qGreedy(row, 4), 1);  // first of the ties
  Pcg32 rng(9);
  int greedy = 0, n = 4000;
  for (int i = 0; i < n; ++i) greedy += qChoose(row, 4, 0.2, rng) == 1;
  // P(greedy) = 0.8 + 0.2 / 4 = 0.85.
  EXPECT_NEAR(static_cast<double>(greedy) / n, 0.85, 0.03);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(qChoose(row, 4, 0.0, rng), 1);
  double t[64];
  qInitTable(t, 64, rng);
  for (double v : t) {
    EXPECT_GE(v, 1.0);
    EXPECT_LT(v, 2.0);
  }
}

CoordinatorMember member(const std::string& list, const std::string& index, const std::string& agent,
                         std::vector<Parameter> ps = {}) {
  CoordinatorMember m;
  m.list = list;
  m.index = index;
  m.agent = agent;
  m.parameters = std::move(ps);
  return m;
}

// QLEARN as the wheels' controller: triggers AtGoal(A) and AtGoal(B), society GoTo A / GoTo B, reward
// for being at B while driving to B.
Mission qlearnMission(double epsilon = 0.1, double timeout = 20) {
  Coordinator c;
  c.kind = "QLEARN";
  c.members.push_back(member("triggers", "T0", "AtGoal", {P("Goal_Location", "0, 0"), P("Goal_Tolerance", "1.0")}));
  c.members.push_back(member("triggers", "T1", "AtGoal", {P("Goal_Location", "6, 0"), P("Goal_Tolerance", "1.0")}));
  c.members.push_back(member("society", "A", "GoTo", {P("Goal_Location", "0, 0")}));
  c.members.push_back(member("society", "B", "GoTo", {P("Goal_Location", "6, 0")}));
  Parameter v;
  v.name = "value";
  v.value = parseValue("-1000, 1, 10");
  CoordinatorMember rein = member("reinforcers", "$R1", "");
  rein.parameters.push_back(v);
  c.members.push_back(rein);
  c.parameters = {P("ActionTimeout", std::to_string(timeout)), P("alpha", "0.2"), P("alphaDecay", "0.9"),
                  P("random", std::to_string(epsilon)), P("randomDecay", "0.5")};
  Mission m = missionWith(Fsa{}, DriveSettings{0.5, 0.2, 0.05, false, 1.0});
  Controller& ctl = m.robots[0].outputs[0].controller;
  ctl.kind = Controller::Kind::kCoordinator;
  ctl.fsa.clear();
  ctl.coordinator.push_back(c);
  return m;
}

void runQ(Executor& ex, int cycles, Pose& pose) {
  auto f = std::make_unique<SensorFrame>();
  Command cmd;
  for (int c = 0; c < cycles; ++c) {
    *f = frameAt(c, pose.x, pose.y, pose.heading_deg);
    ex.step(*f, cmd);
    ASSERT_TRUE(isFinite(cmd.velocity));
    integrate(pose, cmd.velocity, 1.0);
  }
}

// An executor of `prog` after one 500-cycle run from the origin, its rates decayed by endRun().
std::unique_ptr<Executor> trainedQ(const Program& prog, std::uint64_t seed) {
  auto ex = std::make_unique<Executor>();
  EXPECT_TRUE(ex->init(prog, seeded(seed)));
  Pose pose{0.0, 0.0, 0.0};
  runQ(*ex, 500, pose);
  ex->endRun();
  return ex;
}

TEST(QLearn, CompilesTablesSizedAtCompile) {
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(qlearnMission(), 0, prog, err)) << err.message;
  ASSERT_EQ(prog.qlearners.size(), 1u);
  const QLearnEntry& q = prog.qlearners[0];
  EXPECT_EQ(q.num_actions, 2);
  EXPECT_EQ(q.num_triggers, 2);
  EXPECT_EQ(q.num_states, 8);
  EXPECT_EQ(prog.q_values.size(), 16u);
  EXPECT_EQ(prog.reinforcers.size(), 1u);
  EXPECT_EQ(prog.reinforcers[0].state, kQAny);
  EXPECT_DOUBLE_EQ(q.alpha, 0.2);
  EXPECT_DOUBLE_EQ(q.epsilon_decay, 0.5);
}

TEST(QLearn, BadCoordinatorsAreLoadErrors) {
  Program prog;
  LoadError err;
  Mission m = qlearnMission();
  auto& c = m.robots[0].outputs[0].controller.coordinator[0];
  c.members[4].parameters[0].value = parseValue("9, 1, 10");  // state 9 of 8
  EXPECT_FALSE(compile(m, 0, prog, err));
  EXPECT_NE(err.message.find("reinforcers"), std::string::npos) << err.message;
  m = qlearnMission();
  m.robots[0].outputs[0].controller.coordinator[0].parameters.push_back(P("alpha", "1.5"));
  m.robots[0].outputs[0].controller.coordinator[0].parameters.erase(
      m.robots[0].outputs[0].controller.coordinator[0].parameters.begin() + 1);
  EXPECT_FALSE(compile(m, 0, prog, err));
  m = qlearnMission();
  m.robots[0].outputs[0].controller.coordinator[0].members[2].agent = "NoSuchThing";
  EXPECT_FALSE(compile(m, 0, prog, err));
  EXPECT_NE(err.message.find("NoSuchThing"), std::string::npos) << err.message;
}

TEST(QLearn, LearnsTheRewardedActionAndIsDeterministic) {
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(qlearnMission(0.3, 20), 0, prog, err)) << err.message;
  auto run = [&](std::uint64_t seed) {
    auto ex = std::make_unique<Executor>();
    ExecutorConfig cfg;
    cfg.seed = seed;
    EXPECT_TRUE(ex->init(prog, cfg));
    Pose pose{0.0, 0.0, 0.0};
    runQ(*ex, 3000, pose);
    const double* q = ex->qValues(0);
    return std::vector<double>(q, q + 16);
  };
  std::vector<double> a = run(4), b = run(4), c = run(5);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // At B (bit 1 set) while running B: state 1 + 2*2 = 5; the rewarded action B dominates there.
  EXPECT_GT(a[5 * 2 + 1], a[5 * 2 + 0]);
  EXPECT_GT(a[5 * 2 + 1], 10.0);
}

TEST(QLearn, TableSaveLoadRoundTripAndDecay) {
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(qlearnMission(0.3, 20), 0, prog, err)) << err.message;
  auto ex = trainedQ(prog, 1);
  EXPECT_DOUBLE_EQ(ex->qLearner(0).alpha, 0.2 * 0.9);
  EXPECT_DOUBLE_EQ(ex->qLearner(0).epsilon, 0.3 * 0.5);
  std::vector<double> saved(ex->qValues(0), ex->qValues(0) + 16);
  // A fresh executor with another seed starts elsewhere; loading makes it identical.
  auto ex2 = std::make_unique<Executor>();
  ASSERT_TRUE(ex2->init(prog, seeded(99)));
  EXPECT_NE(std::vector<double>(ex2->qValues(0), ex2->qValues(0) + 16), saved);
  ASSERT_TRUE(ex2->setQTable(0, saved.data(), 16, ex->qLearner(0).alpha, ex->qLearner(0).epsilon));
  EXPECT_EQ(std::vector<double>(ex2->qValues(0), ex2->qValues(0) + 16), saved);
  EXPECT_DOUBLE_EQ(ex2->qLearner(0).alpha, 0.18);
  // Size mismatches and non-finite values are refused and change nothing.
  EXPECT_FALSE(ex2->setQTable(0, saved.data(), 15, 0.1, 0.1));
  std::vector<double> bad = saved;
  bad[3] = NAN;
  EXPECT_FALSE(ex2->setQTable(0, bad.data(), 16, 0.1, 0.1));
  EXPECT_FALSE(ex2->setQTable(1, saved.data(), 16, 0.1, 0.1));
  EXPECT_EQ(std::vector<double>(ex2->qValues(0), ex2->qValues(0) + 16), saved);
}

// The robot's own Q-table writer (learned_files.hpp): JSON that holds the executor's table bit for
// bit, its decayed rates, the names, and the run count from the callback; a failed stream is false.
std::int64_t threeRunsBefore(int) { return 3; }

TEST(LearnedFiles, QTableFileHoldsTheExecutorsTableExactly) {
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(qlearnMission(0.3, 20), 0, prog, err)) << err.message;
  auto ex = trainedQ(prog, 2);
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* f = open_memstream(&text, &size);
  ASSERT_NE(f, nullptr);
  ASSERT_TRUE(writeQTableFile(f, *ex, "m \"q\".cdl", "qRobot", 0.8, &threeRunsBefore));
  std::fclose(f);
  const auto j = nlohmann::json::parse(std::string(text, size));
  std::free(text);
  EXPECT_EQ(j["format"], "mforge-qtable");
  EXPECT_EQ(j["mission"], "m \"q\".cdl");  // escaped and read back
  ASSERT_EQ(j["tables"].size(), 1u);
  const auto& t = j["tables"][0];
  EXPECT_EQ(t["robot"], "qRobot");
  EXPECT_EQ(t["runs"], 4);
  EXPECT_EQ(t["states"], 8);
  EXPECT_EQ(t["actions"], 2);
  EXPECT_EQ(t["assemblages"].size(), 2u);
  EXPECT_EQ(t["triggers"].size(), 2u);
  EXPECT_EQ(t["alpha"].get<double>(), ex->qLearner(0).alpha);
  EXPECT_EQ(t["epsilon"].get<double>(), ex->qLearner(0).epsilon);
  const double* q = ex->qValues(0);
  for (int s = 0; s < 8; ++s)
    for (int a = 0; a < 2; ++a) EXPECT_EQ(t["q"][s][a].get<double>(), q[s * 2 + a]) << s << " " << a;  // exact
  // No CBR controller: nothing to write. A full device: the write fails.
  std::FILE* sink = std::fopen("/dev/null", "w");
  ASSERT_NE(sink, nullptr);
  EXPECT_FALSE(writeCaseLibraryFile(sink, *ex));
  std::fclose(sink);
  if (std::FILE* full = std::fopen("/dev/full", "w")) {
    std::setvbuf(full, nullptr, _IONBF, 0);
    EXPECT_FALSE(writeQTableFile(full, *ex, "m", "r", 0.8, nullptr));
    std::fclose(full);
  }
}

TEST(QLearn, InsideAnFsaState) {
  Fsa f = fsaOf({S("Start", "Stop"), S("Learn", "QLEARN")}, {R("Start", "Learn", "Immediate")});
  f.states[1].assemblage = "QLEARN";
  f.states[1].defined_in = "";
  f.states[1].coordinator = qlearnMission().robots[0].outputs[0].controller.coordinator;
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(missionWith(f, DriveSettings{0.5, 0.2, 0.05, false, 1.0}), 0, prog, err)) << err.message;
  auto ex = std::make_unique<Executor>();
  ASSERT_TRUE(ex->init(prog, seeded(2)));
  Pose pose{0.0, 0.0, 0.0};
  runQ(*ex, 400, pose);
  EXPECT_GT(ex->qLearner(0).queries, 0u);
  EXPECT_TRUE(ex->completed());  // the Learn state has no rules: terminal
}

}  // namespace
}  // namespace mforge::runtime
