// Learning a case library from logged runs (`mforge casebase train`; docs/casebase.md "The
// algorithm"; ALGORITHMS.md §3 "Learning (2002)" and "Forgetting (2004)").
//
// CaseTrainer replays run logs record by record: for each robot it computes the situation with the
// runtime's own feature code (runtime::CbrSituation: spatial features, motion, smoothed
// traversability), matches it against the library with the runtime's similarities, lets the runtime's
// switching tree (runtime::cbrNeedSwitch) decide when a case episode ends, rewards the case that ran by
// its progress toward the goal per time unit (runtime::cbrLearnSuccess), creates a case when the best
// match is not similar enough, adapts a case that did not help with the runtime's motion rules
// (runtime::cbrMotionAdapt), and forgets a case (lowest spreading activation, or lowest usage) when the
// library is full. No random numbers: the same logs in the same order give the same library.
//
// Memory is constant in the log length: the library is capped, and the per-robot state and the
// reader's buffer are fixed; the per-record work allocates nothing once the reader's record has grown.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mforge/casebase/case_library.hpp"
#include "mforge/runtime/cbr.hpp"
#include "mforge/sim/run_log.hpp"
#include "mforge/support/error.hpp"

namespace mforge::casebase {

enum class ForgetPolicy { kActivation, kUsage };

struct TrainOptions {
  runtime::CbrConfig cbr;       // features (num_regions, ...), similarity form, switching tree
  int max_cases = 10;           // library cap (MissionLab: 10)
  ForgetPolicy forget = ForgetPolicy::kActivation;
  // Spreading activation: every application multiplies all activations by `decay`, adds 1 to the
  // applied case and spread * S to every other case whose spatial similarity S with it is >= neighbour.
  double decay = 0.95;
  double spread = 0.5;
  double neighbour = 0.9;
  // Creation: a case is created when the best match's overall similarity 0.9 S + 0.1 S_t is below
  // create_successful (the best case has success > 0.8) or create_other (otherwise).
  double create_successful = 0.95;
  double create_other = 0.85;
  double range = 1000.0;        // obstacle range of the features (the runtime's GoTo_CBR reads 1000 m)
  Expected<void> validate() const;  // kUsage
};

struct TrainStats {
  std::int64_t logs = 0;
  std::int64_t records = 0;     // step records read
  std::int64_t used = 0;        // ... that had a goal (fed to the trainer)
  std::int64_t logged_features = 0;  // ... of them whose logged features were used (--log-features)
  std::int64_t logs_with_other_features = 0;  // logs whose features' settings were not the trainer's
  std::int64_t episodes = 0;    // case applications
  std::int64_t created = 0;
  std::int64_t forgotten = 0;
};

class CaseTrainer {
 public:
  // Starts from `start` (may be empty; its cases must have options.cbr.features.num_regions regions,
  // checked by validate of the options and by trainLog/library callers).
  CaseTrainer(const TrainOptions& options, const CaseLibrary& start);

  // Where trainLog is in its log: step records read, bytes consumed, and the file's size (0 when it
  // cannot be known, e.g. a pipe).
  struct LogProgress {
    std::int64_t records = 0;
    std::uint64_t bytes = 0, size = 0;
  };

  // Streams one log (sim::RunLogReader) through the trainer. A record's logged CBR features
  // (`mforge run --log-features`) are used as they are when the log's feature settings are the
  // trainer's (usesLoggedFeatures); otherwise the features are computed from the logged obstacles.
  // Errors: the reader's (file:line:col), a step record with neither usable features nor its
  // obstacles (`--log-obstacles`), a log where no record has a goal.
  // `progress`, when set, is called after every `every` step records of the log (progress of a long
  // read; it changes nothing trained).
  Expected<void> trainLog(const std::string& path, const std::function<void(const LogProgress&)>& progress = {},
                          std::int64_t every = std::int64_t{1} << 20);

  // The record-level interface trainLog uses (also for tests and the benchmark): a run with `robots`
  // robots starts; then one call per step record (pose in the world, goal in the world, obstacles
  // egocentric); endRun() rewards the cases still running.
  void beginRun(int robots);
  void record(int robot, runtime::Vec2 position, double heading_deg, runtime::Vec2 goal,
              const runtime::Obstacle* obstacles, int n);
  // The same with the spatial features given (density and distance of each of the options'
  // num_regions regions, as cbrSpatialFeatures computes them with the trainer's settings).
  void record(int robot, runtime::Vec2 position, double heading_deg, runtime::Vec2 goal, const double* density,
              const double* distance);
  // Whether a log whose header says its features were computed with `logged` can skip the features'
  // computation: the same regions, inflation, density threshold and range as the trainer's.
  bool usesLoggedFeatures(const sim::RunLogFeatureConfig& logged) const;
  void noGoal(int robot);  // a record without a goal ends that robot's episode
  void endRun();

  CaseLibrary library() const;
  const TrainStats& stats() const { return stats_; }
  // The runtime cases and their statistics, in library order (tests).
  const std::vector<runtime::CbrCase>& cases() const { return lib_; }
  struct Usage {
    std::int64_t uses = 0;
    double activation = 0.0;
  };
  const std::vector<Usage>& usage() const { return usage_; }

 private:
  struct Robot {
    runtime::CbrSituation situation;
    int current = -1;           // index into lib_
    int cycles = 0;             // cycles of the current episode
    double start_distance = 0.0;
    double time_thresh = 0.0;
    runtime::Vec2 goal;         // the goal of the current episode
  };
  void startRecord(Robot& r, runtime::Vec2 goal);  // counts the record; a new goal ends the episode
  void learn(Robot& r);  // matching, switching and learning once r's situation is updated
  void caseTraversability(std::size_t index);
  void match(const Robot& r, std::size_t& best, double& spatial, double& temporal);
  void finishEpisode(Robot& r);
  void apply(Robot& r, std::size_t index, double spatial, double temporal);
  std::size_t create(const Robot& r, std::size_t base);
  std::size_t victim(std::size_t keep) const;
  void remove(std::size_t index);
  void activate(std::size_t index);

  TrainOptions options_;
  CaseLibrary names_;                        // the starting library (names, types, feature degrees)
  std::vector<runtime::CbrCase> lib_;        // capacity max_cases, reserved once
  std::vector<Usage> usage_;
  std::vector<double> case_f_;               // per case: traversability, kCbrMaxRegions each
  std::vector<Robot> robots_;
  double weights_[runtime::kCbrMaxRegions] = {};
  int next_id_ = 1;
  TrainStats stats_;
};

}  // namespace mforge::casebase
