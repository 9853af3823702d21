// The run log of `mforge run` (docs/formats/runlog.md): JSON Lines, schema "mforge-runlog" version 1.
// One header record, one "step" record per robot per cycle, one footer record. Written as it goes to
// a std::ostream; numbers use the shortest round-trip form, so the same run gives the same bytes.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "mforge/sim/world.hpp"

namespace mforge::sim {

struct RunSummary;

inline constexpr const char* kRunLogSchema = "mforge-runlog";
inline constexpr int kRunLogVersion = 1;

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
  };
  std::vector<RobotInfo> robots;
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
  std::vector<std::pair<Vec2, double>> obstacles;  // egocentric centre and radius (only with log_obstacles)
  int carrying = -1;                            // object id carried, -1 when none
};

class RunLogWriter {
 public:
  explicit RunLogWriter(std::ostream& out, bool log_obstacles = false)
      : out_(out), log_obstacles_(log_obstacles) {}
  bool logObstacles() const { return log_obstacles_; }
  void header(const RunLogHeader& h);
  void step(const RunLogStep& s);
  void footer(const RunSummary& summary);
  std::uint64_t records() const { return records_; }

 private:
  std::ostream& out_;
  bool log_obstacles_;
  std::uint64_t records_ = 0;
};

// JSON string literal (quotes included) for `s`.
std::string jsonString(const std::string& s);

}  // namespace mforge::sim
