// sim::runMission on hand-built Mission IRs: options, completion, pick-up / drop, moving objects,
// an in-memory log. (The CDL-level and demo tests are in tests/run_cli_test.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "mforge/runtime/cbr.hpp"
#include "mforge/runtime/mission.hpp"
#include "mforge/sim/field.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/sim/run_log.hpp"

namespace mforge::sim {
namespace {

namespace rt = mforge::runtime;

rt::Parameter P(const std::string& name, const std::string& raw) {
  rt::Parameter p;
  p.name = name;
  p.value = rt::parseValue(raw);
  p.overridden = true;
  return p;
}

rt::State S(const std::string& name, const std::string& assemblage, std::vector<rt::Parameter> params = {},
            const std::string& file = "agents.gen") {
  rt::State s;
  s.name = name;
  s.assemblage = assemblage;
  s.defined_in = file + ":" + assemblage;
  s.parameters = std::move(params);
  return s;
}

rt::Rule R(const std::string& from, const std::string& to, const std::string& trigger,
           std::vector<rt::Parameter> params = {}) {
  rt::Rule r;
  r.from = from;
  r.to = to;
  r.trigger = trigger;
  r.defined_in = "agents.gen:" + trigger;
  r.parameters = std::move(params);
  return r;
}

rt::Mission missionOf(std::vector<rt::State> states, std::vector<rt::Rule> rules) {
  rt::Fsa f;
  f.name = "FSA";
  f.states = std::move(states);
  f.rules = std::move(rules);
  rt::Mission m;
  rt::Robot r;
  r.name = "robot1";
  rt::Output o;
  o.bp_name = "$BP";
  o.bp_class = "movement";
  o.actuator = "DRIVE";
  o.drive.max_vel = 0.5;
  o.drive.base_vel = 0.5;
  o.controller.kind = rt::Controller::Kind::kFsa;
  o.controller.fsa.push_back(std::move(f));
  r.outputs.push_back(std::move(o));
  m.robots.push_back(std::move(r));
  return m;
}

rt::Mission goTo(double x, double y) {
  std::string g = std::to_string(x) + ", " + std::to_string(y);
  return missionOf({S("Start", "GoTo", {P("Goal_Location", g)}), S("Done", "Stop")},
                   {R("Start", "Done", "AtGoal", {P("Goal_Location", g), P("Goal_Tolerance", "0.5")})});
}

TEST(RunOptions, Validate) {
  RunOptions o;
  EXPECT_TRUE(o.validate().ok());
  o.dt = 0;
  EXPECT_FALSE(o.validate().ok());
  o = RunOptions{};
  o.max_steps = 0;
  EXPECT_FALSE(o.validate().ok());
  o = RunOptions{};
  o.sensor_noise = -1;
  EXPECT_FALSE(o.validate().ok());
  o = RunOptions{};
  o.sensor_range = std::nan("");
  EXPECT_FALSE(o.validate().ok());
}

TEST(RunMission, GoToCompletesWithLog) {
  World w;
  w.has_area = true;
  w.width = 20;
  w.height = 10;
  RunOptions o;
  o.start = Vec2{1, 5};
  o.max_steps = 200;
  std::ostringstream text;
  RunLogWriter log(text);
  auto r = runMission(goTo(8, 5), w, o, &log);
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_TRUE(r->completed);
  EXPECT_LT(r->steps, 200);
  EXPECT_EQ(r->states_visited, 2);
  EXPECT_EQ(r->states_total, 2);
  ASSERT_EQ(r->robots.size(), 1u);
  EXPECT_EQ(r->robots[0].final_state, "Done");
  const auto& tr = r->robots[0].trajectory;
  EXPECT_LE(std::hypot(tr.points.back().x - 8, tr.points.back().y - 5), 0.5 + 1e-9);
  ASSERT_EQ(tr.marks.size(), 2u);
  EXPECT_EQ(tr.marks[0].label, "Start");
  EXPECT_EQ(log.records(), static_cast<std::uint64_t>(r->steps) + 2);
  // Same inputs, same bytes.
  std::ostringstream again;
  RunLogWriter log2(again);
  ASSERT_TRUE(runMission(goTo(8, 5), w, o, &log2).ok());
  EXPECT_EQ(text.str(), again.str());
}

// `--log-features`: each record with a goal carries what cbrSpatialFeatures gives for the robot's
// perceived obstacles (the tap sees them exact) and the goal in the frame of the logged pose, with the
// logged settings; the header names them, and records without a goal carry none.
TEST(RunMission, LoggedFeaturesAreThoseOfThePerceivedObstacles) {
  struct Tap : RunLogTap {
    RunLogHeader head;
    std::vector<RunLogStep> steps;
    void header(const RunLogHeader& h) override { head = h; }
    void step(const RunLogStep& s) override { steps.push_back(s); }
  } tap;
  FieldOptions fo;
  fo.density = 0.15;
  fo.width = 30;
  fo.height = 20;
  fo.seed = 5;
  fo.start = Vec2{2, 10};
  fo.goal = Vec2{28, 10};
  auto w = generateField(fo);
  ASSERT_TRUE(w.ok()) << w.error().str();
  RunOptions o;
  o.start = Vec2{2, 10};
  o.max_steps = 150;
  o.sensor_range = 8.0;
  RunLogWriter log(tap, true);
  const RunLogFeatureConfig config{5, 0.5, 0.9, 6.0};
  log.logFeatures(config);
  auto r = runMission(goTo(28, 10), *w, o, &log);
  ASSERT_TRUE(r.ok()) << r.error().str();
  ASSERT_TRUE(tap.head.features.has_value());
  EXPECT_EQ(*tap.head.features, config);
  ASSERT_FALSE(tap.steps.empty());
  rt::CbrFeatureConfig cfg;
  cfg.num_regions = config.regions;
  int with_obstacles = 0, dense = 0;
  for (const RunLogStep& s : tap.steps) {
    ASSERT_EQ(s.has_features, s.goal.has_value()) << s.step;
    if (!s.goal) continue;
    std::vector<rt::Obstacle> obs;
    for (const auto& [c, radius] : s.obstacles) obs.push_back(rt::Obstacle{rt::Vec2(c.x, c.y), radius});
    rt::CbrSpatial want;
    rt::cbrSpatialFeatures(cfg, rt::worldToEgo(rt::Vec2(s.goal->x, s.goal->y), rt::Vec2(s.x, s.y), s.heading_deg),
                           obs.data(), static_cast<int>(obs.size()), config.range, want);
    ASSERT_EQ(s.density.size(), 5u);
    ASSERT_EQ(s.distance.size(), 5u);
    for (int j = 0; j < 5; ++j) {
      EXPECT_EQ(s.density[static_cast<std::size_t>(j)], want.density[j]) << s.step << " region " << j;
      EXPECT_EQ(s.distance[static_cast<std::size_t>(j)], want.distance[j]) << s.step << " region " << j;
      dense += s.density[static_cast<std::size_t>(j)] > 0.0;
    }
    with_obstacles += !obs.empty();
  }
  EXPECT_GT(with_obstacles, 0);
  EXPECT_GT(dense, 0);  // the features saw obstacles, not only empty regions
  // The text log holds the same values: its header and records name them ("features").
  std::ostringstream text;
  RunLogWriter tlog(text);
  tlog.logFeatures(config);
  ASSERT_TRUE(runMission(goTo(28, 10), *w, o, &tlog).ok());
  EXPECT_NE(text.str().find("\"features\":{\"regions\":5,\"inflate\":0.5,\"dense_enough\":0.9,\"range\":6}"),
            std::string::npos);
  EXPECT_NE(text.str().find("\"features\":{\"density\":["), std::string::npos);
}

// MissionLab's feature settings are the defaults of both the log's and the runtime's configurations.
TEST(RunLogFeatureConfig, DefaultsAreTheRuntimes) {
  const RunLogFeatureConfig logged;
  const rt::CbrFeatureConfig runtime;
  EXPECT_EQ(logged.regions, runtime.num_regions);
  EXPECT_EQ(logged.inflate, runtime.inflate);
  EXPECT_EQ(logged.dense_enough, runtime.dense_enough);
}

// A goal outside the MISSION-AREA: the robot is held at the area's inset edge (x = W - 0.5), as
// MissionLab's console holds it, and its distance counts only the displacement it made. Without an
// area it drives on to the goal.
TEST(RunMission, MissionAreaConfinesTheRobot) {
  World w;
  w.has_area = true;
  w.width = 10;
  w.height = 10;
  RunOptions o;
  o.start = Vec2{5, 5};
  o.max_steps = 60;
  auto r = runMission(goTo(30, 5), w, o);
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_FALSE(r->completed);
  for (const Vec2& p : r->robots[0].trajectory.points) {
    EXPECT_GE(p.x, 0.5);
    EXPECT_LE(p.x, 9.5);
  }
  EXPECT_DOUBLE_EQ(r->robots[0].trajectory.points.back().x, 9.5);
  EXPECT_NEAR(r->robots[0].distance, 4.5, 1e-9);

  w.has_area = false;
  auto free = runMission(goTo(30, 5), w, o);
  ASSERT_TRUE(free.ok());
  EXPECT_TRUE(free->completed);
  EXPECT_GT(free->robots[0].trajectory.points.back().x, 29.0);
}

TEST(RunMission, NoRobotIsBadInput) {
  rt::Mission m;
  auto r = runMission(m, World{}, RunOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kBadInput);
}

TEST(RunMission, UnimplementedPrimitiveIsBadInput) {
  auto m = missionOf({S("Start", "Spin")}, {});
  auto r = runMission(m, World{}, RunOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("SPIN"), std::string::npos) << r.error().message;
}

TEST(RunMission, PickUpCarriesAndDropPlacesTheObject) {
  World w;
  WorldObject can;
  can.center = Vec2{3, 0};
  can.radius = 0.2;
  can.mobility = Mobility::kMovable;
  can.color = "orange";
  can.class_bits = 1u;
  w.objects.push_back(can);
  WorldObject basket;
  basket.center = Vec2{10, 0};
  basket.radius = 0.5;
  basket.mobility = Mobility::kContainer;
  basket.color = "green";
  basket.class_bits = 1u << 3;
  w.objects.push_back(basket);
  auto m = missionOf({S("Start", "PickUp", {}, "agents.AuRA.urban"), S("Carry", "GoTo", {P("Goal_Location", "6, 4")}),
                      S("Drop", "DropObject"), S("Done", "Stop")},
                     {R("Start", "Carry", "Wait", {P("Delay", "2")}),
                      R("Carry", "Drop", "AtGoal", {P("Goal_Location", "6, 4"), P("Goal_Tolerance", "0.5")}),
                      R("Drop", "Done", "Wait", {P("Delay", "2")})});
  RunOptions o;
  o.start = Vec2{0, 0};
  o.max_steps = 300;
  auto r = runMission(m, w, o);
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_TRUE(r->completed);
  EXPECT_EQ(r->robots[0].picked_up, 1);
  EXPECT_EQ(r->robots[0].dropped, 1);
  ASSERT_EQ(r->final_world.objects.size(), 2u);
  const WorldObject& moved = r->final_world.objects.back();
  EXPECT_EQ(moved.color, "orange");
  EXPECT_LE(std::hypot(moved.center.x - 6, moved.center.y - 4), 0.6);
}

TEST(RunMission, MovingObjectsArePerceived) {
  World w;
  MovingObject mo;
  mo.name = "car";
  mo.radius = 0.5;
  mo.color = "red";
  mo.class_bits = 1u << 1;
  mo.speed = 1.0;
  mo.mode = PathMode::kLoop;
  mo.waypoints = {Vec2{5, 0}, Vec2{5, 5}};
  w.moving.push_back(mo);
  RunOptions o;
  o.start = Vec2{0, 0};
  o.max_steps = 3;
  std::ostringstream text;
  RunLogWriter log(text);
  auto r = runMission(missionOf({S("Start", "Stop")}, {}), w, o, &log);
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_NE(text.str().find("\"num_objects\":1"), std::string::npos) << text.str();
}

// The microphone: a source of level L is heard at L / max(1, d^2); one that sounds with probability p
// per cycle first fires after a geometric number of cycles (mean 1/p), drawn from the run's seed.
TEST(RunMission, SoundSourcesAreHeardByDistanceAndProbability) {
  auto listener = missionOf({S("Start", "Stop"), S("Heard", "Stop")},
                            {R("Start", "Heard", "DetectSound", {P("Volume_threshold", "3")})});
  auto cyclesToHear = [&](const World& w, std::uint64_t seed, std::int64_t max_steps) {
    RunOptions o;
    o.start = Vec2{0, 0};
    o.seed = seed;
    o.max_steps = max_steps;
    auto r = runMission(listener, w, o);
    EXPECT_TRUE(r.ok()) << r.error().str();
    return r.ok() && r->completed ? r->steps : -1;
  };
  World near_enough, too_far, silent;
  near_enough.sounds.push_back(SoundSource{"s", Vec2{1.5, 0}, 8.0, 1.0, {}});  // 8 / 2.25 = 3.6
  too_far.sounds.push_back(SoundSource{"s", Vec2{2.0, 0}, 8.0, 1.0, {}});      // 8 / 4 = 2
  silent.sounds.push_back(SoundSource{"s", Vec2{0.5, 0}, 8.0, 0.0, {}});       // never sounds
  EXPECT_GT(cyclesToHear(near_enough, 1, 50), 0);
  EXPECT_LE(cyclesToHear(near_enough, 1, 50), 3);
  EXPECT_EQ(cyclesToHear(too_far, 1, 50), -1);
  EXPECT_EQ(cyclesToHear(silent, 1, 50), -1);
  // Two quiet sources add up: 2 + 2 >= 3.
  World two = too_far;
  two.sounds.push_back(SoundSource{"t", Vec2{-2.0, 0}, 8.0, 1.0, {}});
  EXPECT_GT(cyclesToHear(two, 1, 50), 0);
  // A listener without any source in the world still has a microphone (silence), not a safe stop.
  EXPECT_EQ(cyclesToHear(World{}, 1, 20), -1);

  // Intermittent: the first sounding cycle is geometric with p = 0.25. The run completes one cycle
  // after the trigger fires, so steps - 1 - (cycles before the first evaluation) is the number of
  // failures; compare the mean with the geometric mean 1/p, over 2000 seeds (4 sigma).
  World sometimes;
  sometimes.sounds.push_back(SoundSource{"s", Vec2{1.0, 0}, 8.0, 0.25, {}});
  std::int64_t baseline = cyclesToHear(near_enough, 1, 50);  // the same mission with p = 1
  double sum = 0.0;
  const int kSeeds = 2000;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    std::int64_t c = cyclesToHear(sometimes, static_cast<std::uint64_t>(seed), 10000);
    ASSERT_GT(c, 0);
    sum += static_cast<double>(c - baseline + 1);
  }
  double mean = sum / kSeeds, p = 0.25;
  double sigma = std::sqrt((1 - p) / (p * p) / kSeeds);
  EXPECT_NEAR(mean, 1.0 / p, 4 * sigma);
  EXPECT_EQ(cyclesToHear(sometimes, 7, 10000), cyclesToHear(sometimes, 7, 10000));  // seeded
}

}  // namespace
}  // namespace mforge::sim
