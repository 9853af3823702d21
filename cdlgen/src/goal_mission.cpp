// The drive-to-a-goal mission text (goal_mission.hpp).
#include "mforge/cdlgen/goal_mission.hpp"

#include <fmt/format.h>

#include "mforge/support/format.hpp"

namespace mforge::cdl {

std::string goalMissionCdl(const GoalMission& m) {
  const std::string goal = fmt::format("{}, {}", formatDouble(m.goal_x), formatDouble(m.goal_y));
  // %name = {value} lines, comma-separated; the Goal_Location first.
  std::string params = fmt::format("                %Goal_Location = {{{}}}", goal);
  for (const auto& [name, value] : m.parameters) params += fmt::format(",\n                %{} = {{{}}}", name, value);
  std::string out;
  if (!m.comment.empty()) out += "/* " + m.comment + " */\n";
  out += fmt::format(R"cdl(bindArch AuRA.urban;

instBP<1,1> |The Wheels Binding Point| $BP from movement(
  v<0,0> = ,
  bound_to = base:DRIVE(
        v<1,1> = FSA(
            society[Start]<1,1>|Start| = [
              Stop]<1,1>
,
            society[Go]<1,1>|Go| = [
{params}
,
              {assemblage}]<1,1>
,
            society[Done]<1,1>|Done| = [
              Stop]<1,1>
,
            rules[Start]<1,1>|Start| = if [
              Immediate]<1,1>|T0|
 goto Go,
            rules[Go]<1,1>|Go| = if [
                %Goal_Tolerance = {{{tol}}},
                %Goal_Location = {{{goal}}}
,
              AtGoal]<1,1>|T1|
 goto Done)<1,1>|The State Machine|
,
        max_vel = {{{max_vel}}},
        base_vel = {{{base_vel}}},
        cautious_vel = {{{cautious_vel}}},
        cautious_mode = {{false}})<1,1>|The Wheel Actuator|
);

instBP<1,1> $R from vehicle(
  bound_to = {robot}:DEFAULT_ROBOT(
{robot}:[
          $BP]
)<1,1>|Individual Robot|
);

NoName:[
[
    $R]<1,1>|Group of Robots|
]<1,1>
)cdl",
                     fmt::arg("goal", goal), fmt::arg("params", params), fmt::arg("assemblage", m.assemblage),
                     fmt::arg("tol", formatDouble(m.tolerance)), fmt::arg("max_vel", formatDouble(m.max_vel)),
                     fmt::arg("base_vel", formatDouble(m.base_vel)),
                     fmt::arg("cautious_vel", formatDouble(m.cautious_vel)), fmt::arg("robot", m.robot));
  return out;
}

}  // namespace mforge::cdl
