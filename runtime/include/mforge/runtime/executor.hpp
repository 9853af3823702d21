// Executes a compiled Program, one control cycle per step(). init() allocates (it copies the program
// and sizes every table); step() never allocates, never throws, and always returns a finite command
// within max_vel.
#pragma once

#include <cstdint>
#include <vector>

#include "mforge/runtime/learning_momentum.hpp"
#include "mforge/runtime/program.hpp"
#include "mforge/runtime/rng.hpp"
#include "mforge/runtime/robot_io.hpp"

namespace mforge::runtime {

struct ExecutorConfig {
  std::uint64_t seed = 1;          // the RNG seed (NOISE); same seed + same frames = same commands
  double max_sensor_age = 1.0;     // seconds: older samples (time - sample_time > this) are stale
  LmConfig lm;                     // learning momentum (GoTo_LM): strategy, max wander persistence
  double q_gamma = 0.8;            // QLEARN discount (MissionLab hard-codes 0.8)
  bool valid() const {
    return isFinite(max_sensor_age) && max_sensor_age >= 0.0 && lm.valid() && isFinite(q_gamma) && q_gamma >= 0.0 &&
           q_gamma <= 1.0;
  }
};

enum class LogKind : std::uint8_t { kSafeStop, kRecovered, kTransition, kHalt };

inline const char* toString(LogKind kind) {
  switch (kind) {
    case LogKind::kSafeStop: return "safe_stop";
    case LogKind::kRecovered: return "recovered";
    case LogKind::kTransition: return "transition";
    case LogKind::kHalt: return "halt";
  }
  return "?";
}

struct LogEntry {
  LogKind kind = LogKind::kTransition;
  std::uint64_t cycle = 0;
  double time = 0.0;
  SafeStopReason reason = SafeStopReason::kNone;
  int fsa = -1, from = -1, to = -1;  // kTransition: state indices
  int index = -1;                  // kSafeStop: offending obstacle/object index, or -1
};

// A fixed ring of the most recent log entries (oldest overwritten).
class Log {
 public:
  static constexpr int kCapacity = 256;
  void push(const LogEntry& e) { entries_[total_ % kCapacity] = e; ++total_; }
  std::uint64_t total() const { return total_; }
  int size() const { return total_ < kCapacity ? static_cast<int>(total_) : kCapacity; }
  // i-th retained entry, oldest first.
  const LogEntry& at(int i) const {
    std::uint64_t first = total_ < kCapacity ? 0 : total_ - kCapacity;
    return entries_[(first + static_cast<std::uint64_t>(i)) % kCapacity];
  }

 private:
  LogEntry entries_[kCapacity];
  std::uint64_t total_ = 0;
};

class Executor {
 public:
  // Copies `program` and resets all state. Allocates; call once before the control loop. Returns
  // false (and keeps the default config) when `config` is not valid().
  bool init(const Program& program, const ExecutorConfig& config = {});

  // One control cycle. No allocation.
  void step(const SensorFrame& frame, Command& command);
  // Reads a frame from `io` (a failed read is a missing pose), steps, writes the command.
  void runCycle(RobotIo& io, SensorFrame& scratch, Command& command);

  // Every top-level FSA is in a terminal state (no rules), the program halted, or a ResetWorld ran.
  bool completed() const;
  bool halted() const { return halted_; }
  bool safeStopped() const { return safe_stop_ != SafeStopReason::kNone; }
  std::uint64_t cycles() const { return cycle_; }

  // The current state of FSA `fsa` (0 = the root FSA; sub-FSAs follow in compile order).
  int numFsas() const { return static_cast<int>(program_.fsas.size()); }
  int currentState(int fsa = 0) const;
  const char* currentStateName(int fsa = 0) const;
  const char* currentTask(int fsa = 0) const;  // the assemblage name of the current state
  const Program& program() const { return program_; }
  const Log& log() const { return log_; }

  // The CBR controller (meaningful when program().uses_cbr) and the outputs it last posted.
  const CbrController& cbr() const { return cbr_; }
  const double* cbrOutputs() const { return cbr_board_; }

  // Learning momentum (meaningful when program().uses_lm).
  const LmState& learningMomentum() const { return lm_; }

  // What rule `rule` (an index into program().rules) found in the last cycle: 1 if its trigger was
  // true, 0 if false, -1 if that cycle did not evaluate it (its state was not current, or the cycle
  // was a safe stop). Every rule of a current state is evaluated each cycle (MISSIONLAB §5).
  int lastRuleValue(int rule) const;

  // QLEARN learners (program().qlearners), in compile order. The Q table of learner i is
  // qValues(i)[state * actions + action] with the sizes in program().qlearners[i].
  int numQLearners() const { return static_cast<int>(program_.qlearners.size()); }
  const QLearnEntry& qLearner(int i) const { return program_.qlearners[static_cast<std::size_t>(i)]; }
  const double* qValues(int i) const;
  // Replaces learner i's table (states * actions finite values) and its current alpha and epsilon, as
  // loaded from a saved Q-table. No allocation. False (nothing changed) on a size mismatch or a value
  // that is not finite.
  bool setQTable(int i, const double* values, int count, double alpha, double epsilon);
  // The end of a mission run: alpha *= alphaDecay and epsilon *= randomDecay for every learner.
  void endRun();

 private:
  SafeStopReason validate(const SensorFrame& f, int& bad_index) const;
  Vec2 runFsa(int fsa);
  Vec2 runBehavior(int behavior);
  Vec2 runSchema(SchemaNode& node);
  Vec2 runQLearn(int learner);
  Vec2 runCbr(int behavior);
  void resetQLearn(int learner);
  bool evalTrigger(int node);
  void enterState(int fsa, int state);
  void resetBehavior(int behavior);
  void addEvent(EventKind kind, int object_id, int code);

  Program program_;
  ExecutorConfig config_;
  Pcg32 rng_;
  std::vector<std::uint32_t> past_cells_;
  std::vector<std::uint64_t> rule_cycle_;  // per rule: the cycle that last evaluated it (0 = never)
  std::vector<std::uint8_t> rule_value_;   // per rule: its trigger's value then
  prim::PastGrid past_;
  LmState lm_;
  CbrController cbr_;
  bool episode_done_ = false;           // a ResetWorld state ran (RESET_WORLD ends the episode)
  double cbr_board_[kCbrOutputs] = {};  // MissionLab's blackboard keys GoTo_CBR reads
  LmDeltaTable lm_table_;
  Log log_;
  std::uint64_t cycle_ = 0;
  bool have_time_ = false;
  double last_time_ = 0.0;
  bool halted_ = false;
  SafeStopReason safe_stop_ = SafeStopReason::kNone;
  // valid during step()
  const SensorFrame* frame_ = nullptr;
  Command* command_ = nullptr;
};

}  // namespace mforge::runtime
