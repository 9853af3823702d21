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

#include "mforge/runtime/executor.hpp"
#include "mforge/runtime/learning_momentum.hpp"
#include "mforge/runtime/mission.hpp"
#include "mforge/sim/svg.hpp"
#include "mforge/sim/world.hpp"
#include "mforge/support/error.hpp"

namespace mforge::sim {

class RunLogWriter;

// Receives exactly what each robot's executor saw and answered, cycle by cycle (`mforge run
// --record-io`, which writes them as line-protocol streams: docs/formats/line-protocol.md).
class RunIoRecorder {
 public:
  virtual ~RunIoRecorder() = default;
  // Once per robot, in order, before the first cycle: its name and executor configuration.
  virtual void robot(int index, const std::string& name, const runtime::ExecutorConfig& config) = 0;
  // After robot `index` stepped on `frame` and answered `command`; `completed` is Executor::completed().
  virtual void cycle(int index, const runtime::SensorFrame& frame, const runtime::Command& command,
                     bool completed) = 0;
};

// One QLEARN coordinator's learned table (docs/formats/qtable.md): Q[state][action], row-major, with
// state = current assemblage + actions * (trigger bitmask). alpha and epsilon are the values the next
// run starts from (already decayed); runs counts the mission runs that trained it.
struct QTable {
  std::string robot;               // robot name
  int learner = 0;                 // the robot's QLEARN coordinators in compile order
  int states = 0, actions = 0;
  std::vector<std::string> triggers;   // trigger names, bit i = triggers[i]
  std::vector<std::string> assemblages; // action names
  double alpha = 0.1, epsilon = 0.1, gamma = 0.8;
  std::int64_t runs = 0;
  std::vector<double> q;           // states * actions
};

// One robot's CBR case library, by robot name: what a run with CBR learning ends with
// (RunSummary::cbr_libraries), and what a later run can start from (RunOptions::cbr_libraries_in),
// as QTable is for QLEARN.
struct RobotCases {
  std::string robot;               // robot name
  std::vector<runtime::CbrCase> cases;
  std::vector<std::string> names;  // parallel to cases (runtime::cbrCaseName; empty: none)
};

struct RunOptions {
  std::uint64_t seed = 1;          // executor RNG (NOISE) and sensor noise
  std::int64_t max_steps = 5000;   // cycles before a run that has not completed stops
  double dt = 1.0;                 // seconds per cycle
  std::optional<Vec2> start;       // overrides the world's start place (robot k at start + (k,0))
  std::optional<double> start_heading_deg;  // overrides the world's HEADING
  double sensor_range = 1000.0;    // metres: obstacles/objects delivered to the runtime (each node applies its own range)
  double sensor_noise = 0.0;       // std-dev (m) of Gaussian noise on perceived obstacle/object centres
  std::string mission_path;        // metadata for the log header
  RunIoRecorder* record_io = nullptr;  // --record-io: sees every robot's frames and commands
  runtime::LmStrategy lm_strategy = runtime::LmStrategy::kBallooning;  // GoTo_LM (--lm-strategy)
  int lm_max_persistence = 15;     // GoTo_LM's max wander persistence (--lm-max-persistence)
  double q_gamma = 0.8;            // QLEARN discount (--q-gamma)
  // QLEARN tables to start from (--qtable), matched by robot name and learner index; a learner with
  // no table starts fresh (U[1, 2)). Sizes must match the mission's (kBadInput otherwise).
  std::vector<QTable> qtables_in;
  // GoTo_CBR / GoToOutdoor_CBR: the case library (--cases; casebase reads the file) and the CBR
  // controller's settings. A mission with a CBR state and no library fails to load (kBadInput).
  std::optional<std::vector<runtime::CbrCase>> cbr_cases;
  std::vector<std::string> cbr_case_names;  // parallel to *cbr_cases (optional): the names a saved library keeps
  runtime::CbrConfig cbr;
  // Libraries by robot name that replace cbr_cases for those robots (a learned library carried into
  // the next run: `mforge run --episodes N --cbr-learn`). Each name at most once.
  std::vector<RobotCases> cbr_libraries_in;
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
  std::vector<QTable> qtables;     // every QLEARN coordinator's table at the end of the run (decayed rates)
  // With cbr.learn: every CBR robot's case library at the end of the run, in robot order.
  std::vector<RobotCases> cbr_libraries;
};

// The name robot k of `mission` runs under in logs, summaries and learned files: its CDL name, or
// "robot<k+1>" for an unnamed one.
std::string robotName(const runtime::Mission& mission, std::size_t k);

// The names of the robots whose programs run a CBR selector (GoTo_CBR), in robot order: those a run
// with `options.cbr.learn` returns a library for. A robot the runtime cannot compile is left out
// (runMission reports it).
std::vector<std::string> cbrRobotNames(const runtime::Mission& mission, const RunOptions& options);

// Runs every robot of `mission` in `world`. Fails with kBadInput when a robot cannot be compiled by the
// runtime (the message is the runtime's, naming the robot/state/primitive) or the mission has no
// robot, with kUsage when options are invalid. `log` (may be null) receives the run log.
Expected<RunSummary> runMission(const runtime::Mission& mission, const World& world,
                                const RunOptions& options, RunLogWriter* log = nullptr);

}  // namespace mforge::sim
