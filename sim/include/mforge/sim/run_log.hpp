// The run log of `mforge run` (docs/formats/runlog.md): JSON Lines, schema "mforge-runlog" version 1.
// One header record, one "step" record per robot per cycle, one footer record. Written as it goes to
// a std::ostream; numbers use the shortest round-trip form (obstacles: rounded to 1e-4 m), so the same
// run gives the same bytes.
// A RunLogTap receives the same records as structs instead (no text), for in-process consumers.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "mforge/sim/world.hpp"

namespace mforge::runtime {
struct Obstacle;
}

namespace mforge::sim {

struct RunSummary;

inline constexpr const char* kRunLogSchema = "mforge-runlog";
inline constexpr int kRunLogVersion = 1;

// How the CBR features a log carries were computed ("features" in the header; `mforge run
// --log-features`): runtime::cbrSpatialFeatures with these settings over the obstacles the robot
// perceived. A trainer whose settings are the same can use the logged features instead of computing
// them again from logged obstacles.
struct RunLogFeatureConfig {
  int regions = 4;             // angular regions (1..16; MissionLab: 4)
  double inflate = 0.5;        // m added to every obstacle radius
  double dense_enough = 0.9;   // a cluster this dense ends its region's search
  double range = 1000.0;       // obstacle range of the features (GoTo_CBR reads 1000 m)
  bool operator==(const RunLogFeatureConfig&) const = default;
};

struct RunLogHeader {
  std::string mission;      // mission path
  std::string world;        // world path
  std::uint64_t seed = 1;
  double dt = 1.0;
  std::int64_t max_steps = 0;
  double sensor_range = 0.0;
  double sensor_noise = 0.0;
  struct RobotInfo {
    std::string name;
    Vec2 start;
    double heading_deg = 0.0;
    double max_vel = 0.0;
    std::vector<std::string> fsas;   // FSA names, program order
    int states_total = 0;
    // The robot's QLEARN coordinators in compile order ("qlearners"; written only when it has some):
    // what `rltrain q` needs to rebuild their tables. alpha and epsilon are the rates of this run.
    struct QLearnerInfo {
      int states = 0, actions = 0;
      std::vector<std::string> triggers;     // bit i of the state's bitmask
      std::vector<std::string> assemblages;  // actions, society order
      double alpha = 0.0, epsilon = 0.0, alpha_decay = 1.0, epsilon_decay = 1.0, gamma = 0.8;
      double action_timeout = 0.0;           // cycles
    };
    std::vector<QLearnerInfo> qlearners;
  };
  std::vector<RobotInfo> robots;
  std::optional<RunLogFeatureConfig> features;  // when the step records carry "features"
};

struct RunLogStep {
  std::int64_t step = 0;
  double t = 0.0;
  int robot = 0;
  double x = 0.0, y = 0.0, heading_deg = 0.0;  // the pose the robot sensed this cycle
  std::optional<Vec2> goal;                     // the current state's goal, when it has one
  struct FsaState {
    std::string fsa, state, task;
  };
  std::vector<FsaState> fsas;                   // current state of each started FSA after the step
  std::vector<std::string> transitions;         // "fsa:from->to" taken this cycle
  double vx = 0.0, vy = 0.0;                    // commanded velocity, egocentric m/s
  bool safe_stop = false;
  std::string safe_stop_reason;
  bool halted = false;
  std::int64_t collisions = 0;                  // contacts so far
  bool in_collision = false;                    // after the move
  struct EventRec {
    std::string kind;
    int object = -1;                            // object id, -1 when none
    int code = 0;
  };
  std::vector<EventRec> events;
  int num_obstacles = 0;                        // perceived obstacles delivered
  int num_objects = 0;
  std::vector<std::pair<Vec2, double>> obstacles;  // egocentric centre and radius (only with log_obstacles;
                                                   // the log holds them rounded to 1e-4 m)
  int carrying = -1;                            // object id carried, -1 when none
  // QLEARN decisions of this cycle ("q"; the key is written only for robots with QLEARN coordinators,
  // has_q says whether the record had it). A decision in state `state` chose `action`, which the
  // reinforcers rewarded with `reward` (R(state, action)); `update` says it also completed the learner's
  // previous decision with Watkins' update (false on the first decision after the coordinator gained
  // scope), so (previous state, previous action, previous reward, state) is a transition the runtime
  // learned from.
  struct QDecision {
    int learner = 0;
    int state = 0;
    int action = 0;
    double reward = 0.0;
    bool update = false;
  };
  bool has_q = false;
  std::vector<QDecision> q;
  // Trigger values ("triggers"): every rule the FSAs evaluated this cycle (the rules of each FSA's
  // current state, all evaluated every cycle), in program order: the rule in transitions' form
  // ("fsa:From->To"), its trigger's name ("AtGoal") and whether it was true. Empty when no rule ran
  // (a safe stop, the FSA's first cycle).
  struct TriggerValue {
    std::string rule;
    std::string trigger;
    bool value = false;
  };
  std::vector<TriggerValue> triggers;
  // Learning momentum's parameters in effect this cycle ("lm"; written for robots that run it, from
  // the cycle after its first end of cycle on): the gains, sphere and wander persistence GoTo_LM read,
  // and the situation of the re-assessment that set them ("none" before the first one).
  struct LmParams {
    double goal = 0.0, obstacle = 0.0, wander = 0.0, sphere = 0.0;
    int persistence = 0;
    std::string situation;
  };
  std::optional<LmParams> lm;
  // The CBR selector's choice this cycle ("cbr"; robots with GoTo_CBR, once a case is applied): the
  // case's id and the outputs it posted, in runtime::cbrOutputSpec order (MoveToGoal_Gain, Noise_Gain,
  // Noise_Persistence, Obstacle_Gain, Obstacle_Sphere, Bias_Vector_X, Bias_Vector_Y, Bias_Vector_Gain).
  struct CbrParams {
    int case_id = 0;
    std::array<double, 8> outputs{};
  };
  std::optional<CbrParams> cbr;
  // The CBR spatial features of this cycle ("features"; logs whose header has "features", records
  // with a goal): density and distance per region, as runtime::cbrSpatialFeatures computes them from
  // the perceived obstacles with the header's settings, in shortest round-trip form (exact).
  bool has_features = false;
  std::vector<double> density, distance;  // header.features->regions values each

  // Empties what a record may leave out (obstacles, q, triggers, lm, cbr, features): a reader reusing
  // the step calls it before reading the next record.
  void clearOptionalKeys() {
    has_features = false;
    density.clear();
    distance.clear();
    obstacles.clear();
    q.clear();
    has_q = false;
    triggers.clear();
    lm.reset();
    cbr.reset();
  }
};

// Fills `step`'s "features" (has_features, density, distance) as runMission logs them:
// runtime::cbrSpatialFeatures with `config` over the `n` perceived `obstacles` (egocentric), the
// goal turned into the frame of the step's pose as a trainer reading the record turns it, so logged
// and recomputed features are the same values. `step.goal` must be set.
void logStepFeatures(const RunLogFeatureConfig& config, const runtime::Obstacle* obstacles, int n, RunLogStep& step);

// Receives a run's log as records instead of text (RunLogWriter's tap form).
class RunLogTap {
 public:
  virtual ~RunLogTap() = default;
  virtual void header(const RunLogHeader&) {}
  virtual void step(const RunLogStep&) {}
  virtual void footer(const RunSummary&) {}
};

class RunLogWriter {
 public:
  explicit RunLogWriter(std::ostream& out, bool log_obstacles = false)
      : out_(&out), log_obstacles_(log_obstacles) {}
  // Hands every record to `tap` and writes no text.
  explicit RunLogWriter(RunLogTap& tap, bool log_obstacles = false) : tap_(&tap), log_obstacles_(log_obstacles) {}
  bool logObstacles() const { return log_obstacles_; }
  // Step records with a goal also carry the CBR features computed with `config` ("features";
  // runMission fills RunLogStep::density/distance and the header's features).
  void logFeatures(const RunLogFeatureConfig& config) { features_ = config; }
  const std::optional<RunLogFeatureConfig>& features() const { return features_; }
  void header(const RunLogHeader& h);
  void step(const RunLogStep& s);
  void footer(const RunSummary& summary);
  std::uint64_t records() const { return records_; }

 private:
  std::ostream* out_ = nullptr;
  RunLogTap* tap_ = nullptr;
  bool log_obstacles_;
  std::optional<RunLogFeatureConfig> features_;
  std::uint64_t records_ = 0;
};

// JSON string literal (quotes included) for `s`.
std::string jsonString(const std::string& s);

}  // namespace mforge::sim
