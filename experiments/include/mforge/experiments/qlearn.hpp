// Issue 5's intercept experiment (the seed report's "rolling ambush", examples/intercept/): a robot at
// half the target's speed must catch a target that drives along a road. A QLEARN mission learns which
// assemblage to run (wait, intercept, pursue, hide) over E training episodes, its Q table carried from
// one episode to the next (online, ε-greedy, α and ε decayed per episode as its CDL says); every k
// episodes the current table is evaluated greedily and frozen (α = ε = 0, the trained table is not
// changed) on M fixed evaluation episodes. The hand-written FSA (pursue when the target is in sight)
// runs the same evaluation episodes. An episode is a world variation drawn from its seed: the robot's
// start south of the road and the target's phase along its back-and-forth route; success = the mission
// reached its Caught state within the cycle budget.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mforge/experiments/report.hpp"
#include "mforge/runtime/mission.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/sim/world.hpp"
#include "mforge/support/error.hpp"

namespace mforge::experiments {

// The example files, embedded at build time (examples/intercept/).
const std::string& interceptWorldText();
const std::string& interceptQlearnMissionText();
const std::string& interceptFsaMissionText();

struct QlearnConfig {
  int episodes = 300;              // training episodes
  int eval_every = 10;             // evaluate after every k training episodes (and before the first)
  int eval_runs = 200;             // M evaluation episodes, the same for every evaluation and the FSA
  std::uint64_t seed = 1;          // training episode e has seed `seed + e`; evaluation j `seed + 1000003 + j`
  std::int64_t max_steps = 300;    // cycle budget of an episode (1 s cycles)
  double gamma = 0.8;              // QLEARN discount (RunOptions::q_gamma; MissionLab's constant)
  // The episode's variation: robot start uniform in [start_x] x [start_y] (south of the road), the
  // target's phase uniform along its whole route.
  double start_x_lo = 5, start_x_hi = 95, start_y_lo = 5, start_y_hi = 25;
  std::function<void(const std::string&)> progress;  // one line per evaluation (may be empty)
  // Threads for the evaluation episodes (support::resolveJobs: 0 = the machine's); the results do not depend on it.
  unsigned jobs = 1;

  Expected<void> validate() const;
};

// One episode's world variation, deterministic from its seed.
struct QlearnEpisode {
  std::uint64_t seed = 0;
  sim::Vec2 start;
  double target_phase_m = 0;       // metres along the target's route at t = 0
};

struct QlearnPoint {
  int episodes = 0;                // training episodes before this evaluation
  double success = 0;              // greedy evaluation: caught / eval_runs
  double mean_steps = 0;           // over the caught evaluation episodes (NaN when none)
  double train_success = 0;        // as trained: caught / training episodes since the previous point (NaN at 0)
  double alpha = 0, epsilon = 0;   // the learner's rates at this point
};

struct QlearnResult {
  std::vector<QlearnPoint> curve;
  std::vector<char> train_caught;  // per training episode
  double learned_success = 0;      // the last evaluation
  double initial_success = 0;      // the first evaluation (untrained table)
  double handmade_success = 0;     // the FSA over the same evaluation episodes
  double handmade_mean_steps = 0;
  std::vector<char> handmade_caught;
  sim::QTable initial_table, final_table;
  // Model-based: the MDP estimated from the training episodes' transitions (rltrain/estimate.hpp:
  // counts, mean rewards, unvisited pairs as reward-0 self-loops), solved by policy iteration, its
  // Q-values as the table, evaluated greedily and frozen on the same evaluation episodes.
  double model_success = 0;
  double model_mean_steps = 0;
  std::int64_t model_transitions = 0, model_visited_pairs = 0, model_state_actions = 0;
  sim::QTable model_table;
};

// The episode of seed `seed`, and the world it runs in (the target's route shifted to its phase).
QlearnEpisode qlearnEpisode(std::uint64_t seed, const QlearnConfig& config);
sim::World qlearnEpisodeWorld(const sim::World& base, const QlearnEpisode& episode);
// A moving object's route started `offset` metres further along (BOUNCE becomes the equivalent LOOP).
sim::MovingObject shiftedRoute(const sim::MovingObject& m, double offset);

Expected<QlearnResult> runQlearn(const QlearnConfig& config);
// The success rate of any mission on the intercept world over the config's evaluation episodes (a
// QLEARN learner in it starts fresh, learning as its CDL says, in every episode).
Expected<double> qlearnEvaluate(const runtime::Mission& mission, const QlearnConfig& config);

Table qlearnTable(const QlearnResult& result, const QlearnConfig& config);   // one row per evaluation
Table qlearnPolicyTable(const QlearnResult& result);                          // the greedy choice per state
std::string qlearnSvg(const QlearnResult& result, const QlearnConfig& config);
std::string qlearnMarkdown(const QlearnResult& result, const QlearnConfig& config, const std::string& command);

}  // namespace mforge::experiments
