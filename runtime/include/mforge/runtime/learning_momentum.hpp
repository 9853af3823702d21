// Learning momentum (Lee & Arkin 2001; ALGORITHMS.md §2, PRIMITIVES.md §5): the robot-global routine
// that, at the end of every control cycle, records how the robot moved and, every 10 cycles, nudges
// the gains GoTo_LM reads (goal, obstacle, wander, sphere of influence, wander persistence) by random
// deltas chosen by the situation it classifies. Plain data and pure functions: the Executor owns one
// LmState and calls lmEndOfCycle(); MOVE_TO and AVOID_OBSTACLES feed the history slot of the cycle.
#pragma once

#include <cstdint>

#include "mforge/runtime/math.hpp"
#include "mforge/runtime/rng.hpp"
#include "mforge/runtime/robot_io.hpp"

namespace mforge::runtime {

// MissionLab's history: a ring of 5 cycles, and a re-assessment every 10 cycles.
constexpr int kLmWindow = 5;
constexpr int kLmInterval = 10;

enum class LmSituation : std::uint8_t {
  kNoMovement = 0,
  kProgress = 1,
  kNoProgressWithObstacles = 2,
  kNoProgressWithoutObstacles = 3,
};
constexpr int kLmSituations = 4;
const char* toString(LmSituation s);

// What the robot does when blocked by obstacles: grow the sphere of influence (MissionLab's table,
// "ballooning") or shrink it to slip between obstacles ("squeezing").
enum class LmStrategy : std::uint8_t { kBallooning = 0, kSqueezing = 1 };
const char* toString(LmStrategy s);

// The five adjusted parameters, in MissionLab's order (goal, object, noise, sphere, persistence).
enum LmParam : int { kLmGoalGain = 0, kLmObstacleGain, kLmWanderGain, kLmSphere, kLmPersistence, kLmParams };

struct LmRange {
  double lo = 0.0, hi = 0.0;
};

// Delta ranges [situation][parameter]; persistence deltas are whole numbers (inclusive range).
struct LmDeltaTable {
  LmRange d[kLmSituations][kLmParams];
};
// MissionLab's table (ballooning) or the same with the NO_PROGRESS_WITH_OBSTACLES sphere delta negated
// (squeezing: [-0.5, 0]).
LmDeltaTable lmDeltaTable(LmStrategy strategy);

struct LmConfig {
  LmStrategy strategy = LmStrategy::kBallooning;
  int max_persistence = 15;          // MissionLab: 15; the seed's Table 1 also uses 10
  bool valid() const { return max_persistence >= 1 && max_persistence <= 1000000; }
};

// The values GoTo_LM reads (MissionLab's blackboard keys LM_move_to_goal_gain, LM_object_gain,
// LM_wander_gain, LM_sphere_of_influence, LM_wander_persistence).
struct LmValues {
  double goal_gain = 1.0;
  double obstacle_gain = 1.0;
  double wander_gain = 0.0;
  double sphere = 1.0;
  int persistence = 10;
};

// Bounds, applied in this order after each update: goal in [0.5, 2]; wander in [0.01, 5]; obstacle in
// [goal + wander, 5] (avoidance must dominate); sphere in [0.1, 5]; persistence in [1, max].
void lmApplyBounds(LmValues& v, int max_persistence);

// The situation from the averaged history (MissionLab's thresholds 0.02, 0.025 and 1.5).
LmSituation lmClassify(double avg_motion, double avg_motion_to_goal, double avg_obstacles);

struct LmState {
  // The ring of the last 5 cycles: step length, distance to the goal (written by MOVE_TO), number of
  // obstacles with non-zero repulsion (counted by AVOID_OBSTACLES; cleared only at a re-assessment,
  // so between two re-assessments a slot collects two cycles, as in MissionLab).
  double step[kLmWindow] = {0, 0, 0, 0, 0};
  double goal_distance[kLmWindow] = {0, 0, 0, 0, 0};
  int obstacles[kLmWindow] = {0, 0, 0, 0, 0};
  int offset = 0;                    // the slot of the current cycle
  int count = 0;                     // cycles since the last re-assessment
  bool started = false;              // the first end of cycle has run (it writes the initial values)
  Vec2 last_pos;
  LmValues values;                   // in effect once `started`
  // Diagnostics of the last re-assessment.
  LmSituation situation = LmSituation::kNoMovement;
  double avg_motion = 0.0, avg_motion_to_goal = 0.0, avg_obstacles = 0.0;
  std::uint64_t updates = 0;
  std::uint64_t situation_counts[kLmSituations] = {0, 0, 0, 0};

  // Side effects of the primitives during the cycle.
  void noteGoalDistance(double d) { goal_distance[offset] = d; }
  void noteAffectingObstacles(int n) { obstacles[offset] += n; }
};

// The number of obstacles AVOID_OBSTACLES(sphere, margin) gives a non-zero repulsion (in `range`).
int lmAffectingObstacles(double sphere, double margin, const Obstacle* obs, int n, double range);

// MissionLab's end-of-cycle routine at robot position `pos`. Draws from `rng` only at re-assessments
// (three doubles and two draws for the sphere and persistence).
void lmEndOfCycle(LmState& st, const LmConfig& cfg, const LmDeltaTable& table, Vec2 pos, Pcg32& rng);

// A uniform double in [lo, hi) and a uniform integer in [lo, hi] from the runtime's generator.
double lmUniform(Pcg32& rng, double lo, double hi);
int lmUniformInt(Pcg32& rng, int lo, int hi);

}  // namespace mforge::runtime
