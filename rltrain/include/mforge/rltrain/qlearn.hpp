// Q-learning of QLEARN's assemblage selection (ALGORITHMS.md §4, docs/rltrain.md "rltrain q").
//
// Offline (`rltrain q LOG...`): the run logs' "q" records are the runtime coordinator's decisions,
// (state, action, reward, update) per learner and cycle (docs/formats/runlog.md). Consecutive
// decisions of one learner within one scope form the transitions the runtime learned from,
// (s, a, r, s') with s' the state of the next decision; they are collected from streamed logs into a
// compact replay buffer and swept repeatedly with the runtime's own Watkins update
// (runtime::qWatkinsUpdate), in log order. Online (`rltrain q --online`): episodes of sim::runMission,
// each starting from the tables the previous one ended with, as repeated `mforge run --qtable` runs do.
// Both give sim::QTable sets that qTableFileJson (qtable_file.hpp) writes as mforge-qtable v1
// (docs/formats/qtable.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mforge/runtime/mission.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/sim/run_log.hpp"
#include "mforge/sim/world.hpp"
#include "mforge/support/error.hpp"

namespace mforge::rltrain {

// One replayed transition of table `table`: Q(s, a) learns from reward r and the next state s2.
struct QTransition {
  std::uint32_t table = 0;
  std::uint32_t s = 0, a = 0, s2 = 0;
  double r = 0.0;
};

// One learner's decisions within one log (or one run), in order, paired into the transitions the
// runtime learned from: a decision with "update" completes the learner's previous decision, whose
// state, action and reward it joins with its own state. `rltrain q`'s reader and experiments that
// collect transitions from runs in process both use it.
class QDecisionChain {
 public:
  struct Step {
    bool start = false;          // the chain's first decision: a run's start state
    bool transition = false;     // `t` below is a transition
    bool orphan_update = false;  // "update" with no earlier decision (a malformed log)
    QTransition t;
  };
  // Feeds the next decision of the learner of table `table`.
  Step push(const sim::RunLogStep::QDecision& d, std::uint32_t table) {
    Step out;
    out.start = !valid_;
    if (d.update) {
      if (valid_) {
        out.transition = true;
        out.t = QTransition{table, s_, a_, static_cast<std::uint32_t>(d.state), r_};
      } else {
        out.orphan_update = true;
      }
    }
    valid_ = true;
    s_ = static_cast<std::uint32_t>(d.state);
    a_ = static_cast<std::uint32_t>(d.action);
    r_ = d.reward;
    return out;
  }

 private:
  bool valid_ = false;
  std::uint32_t s_ = 0, a_ = 0;
  double r_ = 0.0;
};

struct QOfflineOptions {
  int sweeps = 10;                  // passes over the replay buffer
  double alpha = 0.1;               // learning rate of the sweeps
  double gamma = -1.0;              // discount; < 0: the logs' (the runtime's q_gamma of the logged run)
  std::uint64_t seed = 1;           // tables without an initial one start at U[1, 2) from this seed
  std::vector<sim::QTable> init;    // starting tables, matched by robot name and learner
  std::size_t max_transitions = std::size_t{1} << 25;  // replay buffer cap (24 bytes each), checked before growing
  std::size_t reader_buffer_bytes = std::size_t{1} << 20;
};

struct QOfflineResult {
  std::int64_t logs = 0;
  std::int64_t records = 0;         // step records read
  std::int64_t decisions = 0;       // "q" decisions read
  std::int64_t transitions = 0;     // replayed per sweep
  int sweeps = 0;
  std::vector<double> sweep_delta;  // per sweep: max |ΔQ| of one update
  std::string mission;              // the first log's mission path (for the Q-table file)
  std::vector<sim::QTable> tables;  // in order of first appearance in the logs
};

// Streams `logs` (constant memory for the reading; the replay buffer holds 24 bytes per transition),
// then sweeps. Errors: kBadInput with file:line:col for a malformed log, a log whose header has no
// QLEARN coordinator, a learner whose size differs between logs, an "update" without an earlier
// decision; kBadInput when the logs hold no transition at all; kUsage for bad options.
Expected<QOfflineResult> trainQOffline(const std::vector<std::string>& logs, const QOfflineOptions& options);

// Reads the logs only: the step records and the replay buffer (exposed for the benchmark and tests).
struct QReplay {
  std::int64_t logs = 0, records = 0, decisions = 0;
  std::string mission;
  std::vector<sim::QTable> tables;          // sized and named, q empty
  std::vector<double> log_gamma;            // per table: the discount of the last log that had it
  std::vector<QTransition> transitions;
  // Per log and learner, the state of its first decision: {table, state} (the runs' start states).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> starts;
};
Expected<QReplay> readQReplay(const std::vector<std::string>& logs, const QOfflineOptions& options);

struct QEpisode {
  int episode = 0;                  // from 0
  std::uint64_t seed = 0;           // options.seed + episode
  bool completed = false;
  std::int64_t steps = 0;
  std::int64_t decisions = 0;       // QLEARN decisions over all learners
  double reward = 0.0;              // sum of the decisions' rewards
};

struct QOnlineOptions {
  int episodes = 10;
  sim::RunOptions run;              // per episode; seed and qtables_in are set for each
  std::vector<sim::QTable> init;    // tables of the first episode (empty: fresh U[1, 2) tables)
};

struct QOnlineResult {
  std::vector<QEpisode> episodes;
  std::vector<sim::QTable> tables;  // after the last episode (rates decayed once per episode)
};

// Episode i runs with seed run.seed + i from the tables episode i - 1 ended with (sim::runMission
// loads, trains, decays and returns them: the code path of `mforge run --qtable`). kBadInput when the
// mission has no QLEARN coordinator or cannot be run.
Expected<QOnlineResult> trainQOnline(const runtime::Mission& mission, const sim::World& world,
                                     const QOnlineOptions& options);


// The greedy action of every state of `t` (the first best on ties, as the runtime chooses).
std::vector<int> greedyActions(const sim::QTable& t);

}  // namespace mforge::rltrain
