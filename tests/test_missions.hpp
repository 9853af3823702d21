// CDL missions several integration tests share (tests/run_learning_test.cpp, tests/emit_test.cpp).
#pragma once

namespace mforge::testing {

// A QLEARN robot in our library's terms: triggers AtGoal(A), AtGoal(B); society GoTo A, GoTo B; reward
// 10 for driving to B (any state).
inline const char* const kQlearnMission = R"CDL(bindArch AuRA.urban;
instBP<1,1> |The Wheels Binding Point| $BP from movement(
  v<0,0> = ,
  bound_to = base:DRIVE(
        v<1,1> = QLEARN(
            triggers[$T0]<1,1> = [
                %Goal_Location = {10, 10},
                %Goal_Tolerance = {1.0}
,
              AtGoal]<1,1>
,
            triggers[$T1]<1,1> = [
                %Goal_Location = {16, 10},
                %Goal_Tolerance = {1.0}
,
              AtGoal]<1,1>
,
            society[$A]<1,1> = [
                %Goal_Location = {10, 10}
,
              GoTo]<1,1>
,
            society[$B]<1,1> = [
                %Goal_Location = {16, 10}
,
              GoTo]<1,1>
,
            reinforcers[$R1] = {-1000,1,10},
            QfileName = {"Qtest"},
            ActionTimeout = {20},
            alpha = {0.2},
            alphaDecay = {0.5},
            random = {0.3},
            randomDecay = {0.5})<1,1>
,
        max_vel = {0.5},
        base_vel = {0.2},
        cautious_vel = {0.05},
        cautious_mode = {false})<1,1>|The Wheel Actuator|
);
instBP<1,1> $R from vehicle(
  bound_to = qRobot:DEFAULT_ROBOT(
qRobot:[
          $BP]
)<1,1>|Individual Robot|
);
NoName:[
[
    $R]<1,1>|Group of Robots|
]<1,1>
)CDL";

}  // namespace mforge::testing
