// End to end: CDL -> cdlgen's front end -> Mission IR -> compile -> Executor, stepped with synthetic
// sensor frames of a holonomic robot integrating its own commands (MissionLab's simulator model).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/runtime/executor.hpp"
#include "../../tests/test_missions.hpp"
#include "test_util.hpp"

namespace mforge::runtime {
namespace {

struct World {
  std::vector<Obstacle> obstacles;  // world-frame centres
};

// One frame of perception: every obstacle circle in egocentric coordinates.
SensorFrame sense(double t, const Pose& p, const World& w) {
  SensorFrame f = testing::frameAt(t, p.x, p.y, p.heading_deg);
  f.num_obstacles = 0;
  for (const Obstacle& o : w.obstacles) {
    if (f.num_obstacles == kMaxObstacles) break;
    f.obstacles[f.num_obstacles++] = Obstacle{testing::ego(p, o.center.x, o.center.y), o.radius};
  }
  return f;
}

struct Trace {
  std::vector<std::string> states;  // state names in the order entered
  std::vector<Pose> at_change;      // pose when each was entered
  double closest_to_obstacle = 1e9;
  double max_speed = 0.0;
};

Trace run(const Program& prog, Pose pose, const World& world, int cycles) {
  Executor ex;
  ex.init(prog);
  Trace tr;
  Command c;
  std::string last = ex.currentStateName(0);
  for (int i = 1; i <= cycles; ++i) {
    SensorFrame f = sense(i, pose, world);
    ex.step(f, c);
    EXPECT_FALSE(c.safe_stop);
    tr.max_speed = std::max(tr.max_speed, norm(c.velocity));
    testing::integrate(pose, c.velocity, 1.0);
    for (const Obstacle& o : world.obstacles)
      tr.closest_to_obstacle = std::min(tr.closest_to_obstacle, norm(Vec2(pose.x, pose.y) - o.center) - o.radius);
    std::string now = ex.currentStateName(0);
    if (now != last) {
      tr.states.push_back(now);
      tr.at_change.push_back(pose);
      last = now;
    }
    if (ex.completed()) break;
  }
  return tr;
}

TEST(RuntimeEndToEnd, PatrolCarPatrolsItsFourCorners) {
  std::string path = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/tmr_demos/PatrolCar.cdl";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  auto loaded = cdl::loadMissionFile(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().str();
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(loaded->mission, 0, prog, err)) << err.message;
  EXPECT_EQ(loaded->mission.robots[0].outputs[0].controller.fsa[0].findState("$AN_396")->defined_in, "agents.gen:GoTo");
  EXPECT_EQ(prog.robot_name, "PatrolCarRobot1");
  EXPECT_DOUBLE_EQ(prog.drive.max_vel, 0.5);
  EXPECT_DOUBLE_EQ(prog.drive.base_vel, 0.3);
  World world;
  Trace tr = run(prog, Pose{93.0, 20.0, 0.0}, world, 2000);
  // Start -Immediate-> $AN_396 (96.5,120) -> $AN_400 (91,120) -> $AN_408 (91,15) -> $AN_424 (96.5,15) -> $AN_396
  ASSERT_GE(tr.states.size(), 6u);
  EXPECT_EQ(tr.states[0], "$AN_396");
  EXPECT_EQ(tr.states[1], "$AN_400");
  EXPECT_EQ(tr.states[2], "$AN_408");
  EXPECT_EQ(tr.states[3], "$AN_424");
  EXPECT_EQ(tr.states[4], "$AN_396");
  const double goals[][2] = {{96.5, 120}, {91.0, 120}, {91.0, 15}, {96.5, 15}};
  for (int k = 0; k < 4; ++k) {
    const Pose& p = tr.at_change[static_cast<std::size_t>(k) + 1];  // left goal k on arrival
    EXPECT_LE(std::hypot(p.x - goals[k][0], p.y - goals[k][1]), 0.5 + 1e-9) << k;
  }
  EXPECT_LE(tr.max_speed, 0.5);
}

// The same mission against MissionLab's own libraries (agents.AuRA.urban): GoTo's urban defaults
// (avoid gain 0.03, sphere 1.5) arrive as resolved parameters; the wiring is chosen by defined_in.
TEST(RuntimeEndToEnd, PatrolCarWithMissionLabsUrbanLibrary) {
  std::string path = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/tmr_demos/PatrolCar.cdl";
  std::string lib = std::string(MFORGE_SHARED_DIR) + "/missionlab/lib";
  if (!std::filesystem::exists(path) || !std::filesystem::exists(lib)) GTEST_SKIP() << "no MissionLab corpus";
  cdl::LibraryOptions opts;
  opts.dirs.push_back(lib);
  auto loaded = cdl::loadMissionFile(path, opts);
  ASSERT_TRUE(loaded.ok()) << loaded.error().str();
  const Fsa& fsa = loaded->mission.robots[0].outputs[0].controller.fsa[0];
  EXPECT_EQ(fsa.findState("$AN_396")->defined_in, "agents.AuRA.urban:GoTo");
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(loaded->mission, 0, prog, err)) << err.message;
  bool found_urban_obs = false;
  for (const SchemaNode& n : prog.schemas)
    if (n.kind == SchemaKind::kAvoidObstacles && n.weight == 0.03 && n.a == 1.5) found_urban_obs = true;
  EXPECT_TRUE(found_urban_obs);
  World world;
  world.obstacles.push_back(Obstacle{Vec2(96.0, 60.0), 0.3});  // on the way north
  Trace tr = run(prog, Pose{93.0, 20.0, 0.0}, world, 2000);
  ASSERT_GE(tr.states.size(), 5u);
  EXPECT_EQ(tr.states[0], "$AN_396");
  EXPECT_EQ(tr.states[1], "$AN_400");
  EXPECT_EQ(tr.states[2], "$AN_408");
  EXPECT_EQ(tr.states[3], "$AN_424");
  EXPECT_EQ(tr.states[4], "$AN_396");
  EXPECT_GT(tr.closest_to_obstacle, 0.0);
}

// QLEARN's triggers and society members carry their library entity like states and rules do: with
// MissionLab's libraries the shared QLEARN mission's GoTo members are agents.AuRA.urban's (avoid gain
// 0.03, sphere 1.5) and its AtGoal inputs urban's (tolerance 1.0); with ours, agents.gen's.
TEST(RuntimeEndToEnd, QLearnMembersTakeTheirLibrarysWiring) {
  std::string lib = std::string(MFORGE_SHARED_DIR) + "/missionlab/lib";
  if (!std::filesystem::exists(lib)) GTEST_SKIP() << "no MissionLab corpus";
  auto urbanAvoid = [](const Program& prog) {
    for (const SchemaNode& n : prog.schemas)
      if (n.kind == SchemaKind::kAvoidObstacles && n.weight == 0.03 && n.a == 1.5) return true;
    return false;
  };
  cdl::LibraryOptions opts;
  opts.dirs.push_back(lib);
  auto theirs = cdl::loadMissionText(mforge::testing::kQlearnMission, "q.cdl", opts);
  ASSERT_TRUE(theirs.ok()) << theirs.error().str();
  const Coordinator& q = theirs->mission.robots[0].outputs[0].controller.coordinator.at(0);
  int society = 0, triggers = 0;
  for (const CoordinatorMember& m : q.members) {
    if (m.list == "society") {
      EXPECT_EQ(m.defined_in, "agents.AuRA.urban:GoTo");
      ++society;
    }
    if (m.list == "triggers") {
      EXPECT_EQ(m.defined_in, "agents.AuRA.urban:AtGoal");
      ++triggers;
    }
  }
  EXPECT_EQ(society, 2);
  EXPECT_EQ(triggers, 2);
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(theirs->mission, 0, prog, err)) << err.message;
  EXPECT_TRUE(urbanAvoid(prog));

  auto ours = cdl::loadMissionText(mforge::testing::kQlearnMission, "q.cdl");
  ASSERT_TRUE(ours.ok()) << ours.error().str();
  Program ours_prog;
  ASSERT_TRUE(compile(ours->mission, 0, ours_prog, err)) << err.message;
  EXPECT_FALSE(urbanAvoid(ours_prog));
}

// Every MissionLab demo the front end lowers with our library: each robot either compiles or gets a
// load error that says what is missing; the ones that compile run 300 cycles with finite, bounded
// commands.
TEST(RuntimeEndToEnd, DemoCorpusLoadsOrNamesWhatIsMissing) {
  std::string demos = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos";
  if (!std::filesystem::exists(demos)) GTEST_SKIP() << "no " << demos;
  int lowered = 0, compiled = 0, refused = 0;
  std::string refusals;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(demos)) {
    if (entry.path().extension() != ".cdl") continue;
    auto loaded = cdl::loadMissionFile(entry.path().string());
    if (!loaded.ok()) continue;
    ++lowered;
    const Mission& m = loaded->mission;
    for (int r = 0; r < static_cast<int>(m.robots.size()); ++r) {
      Program prog;
      LoadError err;
      if (!compile(m, r, prog, err)) {
        ++refused;
        EXPECT_FALSE(err.message.empty());
        refusals += entry.path().filename().string() + ": " + err.message + "\n";
        continue;
      }
      ++compiled;
      Executor ex;
      ex.init(prog);
      Pose pose{10, 10, 0};
      Command c;
      for (int i = 1; i <= 300; ++i) {
        SensorFrame f = testing::frameAt(i, pose.x, pose.y, pose.heading_deg);
        ex.step(f, c);
        ASSERT_TRUE(isFinite(c.velocity));
        ASSERT_LE(norm(c.velocity), prog.drive.max_vel);
        testing::integrate(pose, c.velocity, 1.0);
      }
    }
  }
  std::printf("demos lowered %d, robots compiled %d, refused %d\n%s", lowered, compiled, refused, refusals.c_str());
  EXPECT_GE(lowered, 20);
  EXPECT_GE(compiled, 25);  // every robot, sample_lm.cdl's GoTo_LM included (learning momentum)
}

const char* kInlineMission = R"CDL(
bindArch AuRA.urban;
instGroup $G1 from [
    %Goal_Location = {6.0, 0.0}
,
  GoTo];
instGroup $G2 from [
  Stop];
instGroup $G3 from [
    %Goal_Location = {6.0, 6.0}
,
  GoTo];
instBP<1,1> |The Wheels Binding Point| $BP from movement(
  v<0,0> = ,
  bound_to = base:DRIVE(
        v<1,1> = FSA(
            society[Start]<1,1>|Start| = $G1,
            society[Pause]<1,1>|Pause| = $G2,
            society[North]<1,1>|North| = $G3,
            society[Done]<1,1>|Done| = $G2,
            rules[Start]<1,1>|Start| = if [
                %Goal_Location = {6.0, 0.0}
,
              AtGoal]<1,1>|T1|
 goto Pause,
            rules[Pause]<1,1>|Pause| = if [
                %Delay = {3}
,
              Wait]<1,1>|T2|
 goto North,
            rules[North]<1,1>|North| = if [
                %Goal_Location = {6.0, 6.0}
,
              AtGoal]<1,1>|T3|
 goto Done)<1,1>|The State Machine|
,
        max_vel = {0.5},
        base_vel = {0.3},
        cautious_vel = {0.2},
        cautious_mode = {false})<1,1>|The Wheels Actuator|
);
instBP<0,0> $V from vehicle(
  bound_to = Robot1:MRV2(
Robot1:[
          $BP]
)<1,1>|The robot|
);
NoName:[
[
    $V]<0,0>|The Configuration|
]<1,1>
)CDL";

TEST(RuntimeEndToEnd, InlineMissionAroundAnObstacleCompletes) {
  auto loaded = cdl::loadMissionText(kInlineMission, "inline.cdl");
  ASSERT_TRUE(loaded.ok()) << loaded.error().str();
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(loaded->mission, 0, prog, err)) << err.message;
  ASSERT_TRUE(prog.uses_obstacles);
  World world;
  world.obstacles.push_back(Obstacle{Vec2(3.0, 0.3), 0.4});
  world.obstacles.push_back(Obstacle{Vec2(6.5, 3.0), 0.3});
  Trace tr = run(prog, Pose{0.0, 0.0, 0.0}, world, 400);
  ASSERT_EQ(tr.states.size(), 3u);
  EXPECT_EQ(tr.states[0], "Pause");
  EXPECT_EQ(tr.states[1], "North");
  EXPECT_EQ(tr.states[2], "Done");
  EXPECT_LE(std::hypot(tr.at_change[2].x - 6.0, tr.at_change[2].y - 6.0), 0.5 + 1e-9);
  EXPECT_GT(tr.closest_to_obstacle, 0.0);  // never inside an obstacle
  EXPECT_LE(tr.max_speed, 0.5);
}

}  // namespace
}  // namespace mforge::runtime
