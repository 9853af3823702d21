// goalMissionCdl: the generated text goes through the CDL front end and lowers to the mission it
// describes (the experiments and trainers run it).
#include <gtest/gtest.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/goal_mission.hpp"

namespace mforge::cdl {
namespace {

TEST(GoalMission, LowersToStartGoDoneWithTheParameters) {
  GoalMission m;
  m.comment = "a test";
  m.assemblage = "GoTo";
  m.goal_x = 95;
  m.goal_y = 50.5;
  m.tolerance = 0.75;
  m.parameters = {{"move_to_location_gain", "1.25"}, {"avoid_obstacle_safety_margin", "0.5"}};
  m.max_vel = 0.4;
  m.robot = "probe";
  auto loaded = loadMissionText(goalMissionCdl(m), "goal.cdl");
  ASSERT_TRUE(loaded.ok()) << loaded.error().str();
  const runtime::Mission& mission = loaded->mission;
  ASSERT_EQ(mission.robots.size(), 1u);
  EXPECT_EQ(mission.robots[0].name, "probe");
  ASSERT_EQ(mission.robots[0].outputs.size(), 1u);
  const runtime::Output& out = mission.robots[0].outputs[0];
  EXPECT_DOUBLE_EQ(out.drive.max_vel, 0.4);
  ASSERT_EQ(out.controller.fsa.size(), 1u);
  const runtime::Fsa& f = out.controller.fsa[0];
  ASSERT_EQ(f.states.size(), 3u);
  const runtime::State* go = nullptr;
  for (const auto& s : f.states)
    if (s.assemblage == "GoTo") go = &s;
  ASSERT_NE(go, nullptr);
  const runtime::Parameter* goal = runtime::findParameter(go->parameters, "Goal_Location");
  ASSERT_NE(goal, nullptr);
  EXPECT_DOUBLE_EQ(goal->value.x, 95);
  EXPECT_DOUBLE_EQ(goal->value.y, 50.5);
  const runtime::Parameter* gain = runtime::findParameter(go->parameters, "move_to_location_gain");
  ASSERT_NE(gain, nullptr);
  EXPECT_EQ(gain->value.raw, "1.25");
  ASSERT_EQ(f.rules.size(), 2u);
  bool at_goal = false;
  for (const auto& r : f.rules)
    if (r.trigger == "AtGoal") {
      at_goal = true;
      const runtime::Parameter* tol = runtime::findParameter(r.parameters, "Goal_Tolerance");
      ASSERT_NE(tol, nullptr);
      EXPECT_EQ(tol->value.raw, "0.75");
    }
  EXPECT_TRUE(at_goal);
}

}  // namespace
}  // namespace mforge::cdl
