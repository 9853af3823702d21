// `mforge run`: the simulator's run loop. Every robot of a mission is compiled by the runtime
// (runtime::compile) and stepped by its own runtime::Executor, one control cycle per step, against a
// World: the simulator senses (obstacles, walls, objects, moving objects) in the robot's frame,
// integrates the command (MISSIONLAB.md §9: a holonomic point that faces its direction of travel,
// displacement = velocity × dt), counts collisions of the 0.25 m disc, and handles pick-up / drop
// events. Completion is MISSIONLAB.md §5's: the run ends when every robot has completed (each FSA in a
// terminal state, or halted), else it stops at max_steps. Deterministic: same inputs and seed, same
// summary and log bytes. docs/sim.md ("mforge run"), docs/formats/runlog.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mforge/runtime/mission.hpp"
#include "mforge/sim/svg.hpp"
#include "mforge/sim/world.hpp"
#include "mforge/support/error.hpp"

namespace mforge::sim {

class RunLogWriter;

struct RunOptions {
  std::uint64_t seed = 1;          // executor RNG (NOISE) and sensor noise
  std::int64_t max_steps = 5000;   // cycles before a run that has not completed stops
  double dt = 1.0;                 // seconds per cycle
  std::optional<Vec2> start;       // overrides the world's start place (robot k at start + (k,0))
  std::optional<double> start_heading_deg;  // overrides the world's HEADING
  double sensor_range = 1000.0;    // metres: obstacles/objects delivered to the runtime (each node applies its own range)
  double sensor_noise = 0.0;       // std-dev (m) of Gaussian noise on perceived obstacle/object centres
  std::string mission_path;        // metadata for the log header
  // kUsage error naming the offending option, or success.
  Expected<void> validate() const;
};

struct FsaResult {
  std::string fsa;                 // FSA name ("" when unnamed)
  std::string final_state;
  bool terminal = false;
};

struct RobotResult {
  std::string name;
  bool completed = false;
  std::string final_state;         // the root FSA's final state ("" for a single-assemblage robot)
  std::vector<FsaResult> fsas;     // every FSA of the robot's program (root, sub-FSAs, camera)
  std::int64_t steps = 0;          // cycles this robot ran (== the run's steps)
  double distance = 0.0;           // metres travelled
  std::int64_t collisions = 0;     // contacts: cycles where the disc starts overlapping a solid
  std::int64_t collision_steps = 0;  // cycles spent overlapping a solid
  int states_visited = 0;          // distinct (FSA, state) entered
  int states_total = 0;            // states of the robot's FSAs
  int picked_up = 0, dropped = 0;
  bool halted = false;
  std::int64_t safe_stops = 0;     // cycles the executor safe-stopped
  Trajectory trajectory;           // positions (one per cycle + the final one) and state-change marks
};

struct RunSummary {
  bool completed = false;
  std::int64_t steps = 0;
  double sim_time = 0.0;           // steps × dt
  double distance = 0.0;
  std::int64_t collisions = 0;
  int states_visited = 0;
  int states_total = 0;
  std::vector<RobotResult> robots;
  World final_world;               // the world after pick-ups and drops (for the picture)
};

// Runs every robot of `mission` in `world`. Fails with kBadInput when a robot cannot be compiled by the
// runtime (the message is the runtime's, naming the robot/state/primitive) or the mission has no
// robot, with kUsage when options are invalid. `log` (may be null) receives the run log.
Expected<RunSummary> runMission(const runtime::Mission& mission, const World& world,
                                const RunOptions& options, RunLogWriter* log = nullptr);

}  // namespace mforge::sim
