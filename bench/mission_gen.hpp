// A generated CDL mission of N states for the verifier's benchmark and its scale test: Start
// (Stop) -> S1 ... S{N-2} (each a GoTo to its own waypoint, leaving on AtGoal at that waypoint, or
// back to the previous waypoint after a Wait) -> Done (Stop). Valid against mforge's standard
// library and MissionLab's AuRA.urban; verify reports nothing on it.
#pragma once

#include <string>

#include <fmt/format.h>

namespace mforge::bench {

inline std::string generateChainMission(int states) {
  if (states < 3) states = 3;
  std::string s = "bindArch AuRA.urban;\n\ninstBP<1,2> |Wheels| $W from movement(\n  v<0,0> = ,\n"
                  "  bound_to = base:DRIVE(\n        v<3,4> = FSA(\n";
  s += "            society[Start]<5,6>|Start| = [\n              Stop]<10,10>,\n";
  const int legs = states - 2;
  for (int i = 1; i <= legs; ++i)
    s += fmt::format("            society[S{0}]<{1},{2}>|Leg {0}| = [\n                %Goal_Location = {{{1}.5, {2}.5}}\n,\n"
                     "              GoTo]<0,0>,\n",
                     i, i % 40, i / 40);
  s += "            society[Done]<9,9>|Done| = [\n              Stop]<10,10>,\n";
  s += "            rules[Start]<5,6>|Start| = if [\n              Immediate]<0,0>|T0|\n goto S1,\n";
  for (int i = 1; i <= legs; ++i) {
    std::string next = i == legs ? "Done" : fmt::format("S{}", i + 1);
    s += fmt::format("            rules[S{0}]<0,0>|Leg {0}| = if [\n                %Goal_Location = {{{1}.5, {2}.5}},\n"
                     "                %Goal_Tolerance = {{1.0}}\n,\n              AtGoal]<0,0>|A{0}|\n goto {3},\n",
                     i, i % 40, i / 40, next);
    if (i > 1)
      s += fmt::format("            rules[S{0}]<0,0>|Leg {0}| = if [\n                %Delay = {{120}}\n,\n"
                       "              Wait]<0,0>|W{0}|\n goto S{1},\n",
                       i, i - 1);
  }
  s.erase(s.size() - 2);  // the last ",\n"
  s += ")<9,9>|Machine|,\n        max_vel = {0.5})<1,2>|Actuator|\n);\n\n";
  s += "instBP<0,0> $V from vehicle(\n  bound_to = r1:MRV2(\nr1:[\n          $W]\n)<13,13>|The robot|\n);\n\n";
  s += "Cfg:[\n[\n    $V]<0,0>|The Configuration|\n]<10,10>\n";
  return s;
}

}  // namespace mforge::bench
