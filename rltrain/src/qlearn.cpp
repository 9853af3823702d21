// Q-learning from run logs and from simulated episodes (qlearn.hpp, docs/rltrain.md "rltrain q").
#include "mforge/rltrain/qlearn.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mforge/runtime/qlearn.hpp"
#include "mforge/runtime/rng.hpp"
#include "mforge/sim/run_log.hpp"
#include "mforge/sim/run_log_reader.hpp"

namespace mforge::rltrain {

namespace {

Expected<void> checkOptions(const QOfflineOptions& o) {
  auto bad = [](std::string m) { return Error{ErrorCode::kUsage, std::move(m), {}}; };
  if (o.sweeps < 1 || o.sweeps > 1'000'000) return bad(fmt::format("--sweeps must be in [1, 1e6], got {}", o.sweeps));
  if (!std::isfinite(o.alpha) || o.alpha <= 0.0 || o.alpha > 1.0)
    return bad(fmt::format("--alpha must be in (0, 1], got {}", o.alpha));
  if (!std::isfinite(o.gamma) || o.gamma > 1.0)
    return bad(fmt::format("--gamma must be in [0, 1], got {}", o.gamma));
  if (o.max_transitions < 1) return bad("the replay buffer must hold at least one transition");
  return {};
}

// The table of (robot name, learner) in `replay`, created from the header on first sight; a learner
// seen in an earlier log must have the same shape.
Expected<std::uint32_t> tableFor(QReplay& replay, const std::string& path, const std::string& robot, int learner,
                                 const sim::RunLogHeader::RobotInfo::QLearnerInfo& info) {
  for (std::size_t i = 0; i < replay.tables.size(); ++i) {
    const sim::QTable& t = replay.tables[i];
    if (t.robot != robot || t.learner != learner) continue;
    if (t.states != info.states || t.actions != info.actions || t.triggers != info.triggers ||
        t.assemblages != info.assemblages) {
      return badInput(SourceLocation{path, 1, 1},
                      fmt::format("robot '{}' learner {} is {} states x {} actions here, {} x {} in an earlier log "
                                  "(logs of different missions?)",
                                  robot, learner, info.states, info.actions, t.states, t.actions));
    }
    return static_cast<std::uint32_t>(i);
  }
  sim::QTable t;
  t.robot = robot;
  t.learner = learner;
  t.states = info.states;
  t.actions = info.actions;
  t.triggers = info.triggers;
  t.assemblages = info.assemblages;
  t.runs = 0;
  replay.tables.push_back(std::move(t));
  replay.log_gamma.push_back(info.gamma);
  return static_cast<std::uint32_t>(replay.tables.size() - 1);
}

// One log into `replay`: its learners' tables, and a transition for every decision that completed
// the previous one (the runtime's Watkins update, docs/formats/runlog.md "q").
Expected<void> readLog(QReplay& replay, const std::string& path, const QOfflineOptions& o) {
  sim::RunLogReaderOptions ro;
  ro.fields = sim::RunLogFields::kQLearning;
  ro.buffer_bytes = o.reader_buffer_bytes;
  auto reader = sim::RunLogReader::open(path, ro);
  if (!reader) return reader.error();
  const sim::RunLogHeader& h = reader->header();
  if (replay.logs == 0) replay.mission = h.mission;
  ++replay.logs;
  // ids[robot][learner] = table index; chains[same] = the learner's decisions so far.
  std::vector<std::vector<std::uint32_t>> ids(h.robots.size());
  std::vector<std::vector<QDecisionChain>> chains(h.robots.size());
  bool any = false;
  for (std::size_t r = 0; r < h.robots.size(); ++r) {
    const auto& robot = h.robots[r];
    for (std::size_t i = 0; i < robot.qlearners.size(); ++i) {
      const auto& info = robot.qlearners[i];
      auto id = tableFor(replay, path, robot.name, static_cast<int>(i), info);
      if (!id) return id.error();
      ids[r].push_back(*id);
      sim::QTable& t = replay.tables[*id];
      // The next run would start from this run's rates, decayed once (as `mforge run --qtable`).
      t.alpha = info.alpha * info.alpha_decay;
      t.epsilon = info.epsilon * info.epsilon_decay;
      t.gamma = info.gamma;
      ++t.runs;
      replay.log_gamma[*id] = info.gamma;
      any = true;
    }
    chains[r].resize(robot.qlearners.size());
  }
  if (!any) {
    return badInput(SourceLocation{path, 1, 1},
                    "the log's header lists no QLEARN coordinator (\"qlearners\"): a mission without QLEARN, or a "
                    "log written before run logs recorded Q-learning decisions");
  }
  sim::RunLogStep step;
  for (;;) {
    auto more = reader->next(step);
    if (!more) return more.error();
    if (!*more) break;
    ++replay.records;
    const auto robot = static_cast<std::size_t>(step.robot);
    for (const sim::RunLogStep::QDecision& d : step.q) {
      ++replay.decisions;
      const std::uint32_t id = ids[robot][static_cast<std::size_t>(d.learner)];
      const QDecisionChain::Step st = chains[robot][static_cast<std::size_t>(d.learner)].push(d, id);
      if (st.start) replay.starts.emplace_back(id, static_cast<std::uint32_t>(d.state));
      if (st.orphan_update) {
        return badInput(SourceLocation{path, static_cast<int>(std::min<std::int64_t>(reader->line(), 1 << 30)), 1},
                        fmt::format("robot {} learner {}: a decision with \"update\": true but no earlier decision "
                                    "in this log to update",
                                    step.robot, d.learner));
      }
      if (!st.transition) continue;
      if (replay.transitions.size() >= o.max_transitions) {
        return badInput(SourceLocation{path, static_cast<int>(std::min<std::int64_t>(reader->line(), 1 << 30)), 1},
                        fmt::format("more than {} transitions in the logs (the replay buffer's limit, {} MiB)",
                                    o.max_transitions, o.max_transitions * sizeof(QTransition) >> 20));
      }
      // Grow by doubling, but never past the cap (push_back alone could reserve twice the cap).
      if (replay.transitions.size() == replay.transitions.capacity()) {
        const std::size_t grown = std::max<std::size_t>(4096, 2 * replay.transitions.size());
        replay.transitions.reserve(std::min(o.max_transitions, grown));
      }
      replay.transitions.push_back(st.t);
    }
  }
  return {};
}

// The starting values of every table: the matching initial table, else U[1, 2) from the seed (the
// runtime's own initialisation, drawn table after table in order of appearance).
Expected<void> initTables(std::vector<sim::QTable>& tables, const QOfflineOptions& o) {
  runtime::Pcg32 rng(o.seed);
  for (sim::QTable& t : tables) {
    const auto n = static_cast<std::size_t>(t.states) * static_cast<std::size_t>(t.actions);
    const sim::QTable* from = nullptr;
    for (const sim::QTable& i : o.init)
      if (i.robot == t.robot && i.learner == t.learner) from = &i;
    if (from) {
      if (from->states != t.states || from->actions != t.actions || from->q.size() != n) {
        return Error{ErrorCode::kBadInput,
                     fmt::format("initial Q-table for robot '{}' learner {} is {} states x {} actions; the logs' is "
                                 "{} x {}",
                                 t.robot, t.learner, from->states, from->actions, t.states, t.actions),
                     {}};
      }
      t.q = from->q;
      t.runs += from->runs;
    } else {
      t.q.assign(n, 0.0);
      runtime::qInitTable(t.q.data(), static_cast<int>(n), rng);
    }
  }
  return {};
}

// One pass of Watkins updates over the buffer, in log order; returns the largest |ΔQ|.
double sweep(std::vector<sim::QTable>& tables, const std::vector<QTransition>& replay, double alpha,
             const std::vector<double>& gamma) {
  double delta = 0.0;
  for (const QTransition& t : replay) {
    sim::QTable& table = tables[t.table];
    double* q = table.q.data();
    const std::size_t cell = static_cast<std::size_t>(t.s) * static_cast<std::size_t>(table.actions) + t.a;
    const double before = q[cell];
    runtime::qWatkinsUpdate(q, table.actions, static_cast<int>(t.s), static_cast<int>(t.a), t.r,
                            static_cast<int>(t.s2), alpha, gamma[t.table]);
    delta = std::max(delta, std::fabs(q[cell] - before));
  }
  return delta;
}

// Sums the rewards and counts the decisions of an episode, from the run log's records (no text).
class RewardTap : public sim::RunLogTap {
 public:
  void step(const sim::RunLogStep& s) override {
    for (const auto& d : s.q) {
      reward += d.reward;
      ++decisions;
    }
  }
  double reward = 0.0;
  std::int64_t decisions = 0;
};

}  // namespace

Expected<QReplay> readQReplay(const std::vector<std::string>& logs, const QOfflineOptions& options) {
  if (auto ok = checkOptions(options); !ok) return ok.error();
  if (logs.empty()) return Error{ErrorCode::kUsage, "no run log given", {}};
  QReplay replay;
  for (const std::string& path : logs)
    if (auto r = readLog(replay, path, options); !r) return r.error();
  return replay;
}

Expected<QOfflineResult> trainQOffline(const std::vector<std::string>& logs, const QOfflineOptions& options) {
  auto replay = readQReplay(logs, options);
  if (!replay) return replay.error();
  if (replay->transitions.empty()) {
    return badInput(SourceLocation{logs.front(), 1, 1},
                    fmt::format("no Q-learning transitions in {} log(s) ({} step records, {} decisions): a transition "
                                "needs two decisions of one learner in one scope (\"q\" records)",
                                replay->logs, replay->records, replay->decisions));
  }
  if (auto init = initTables(replay->tables, options); !init) return init.error();
  std::vector<double> gamma = replay->log_gamma;
  if (options.gamma >= 0.0) std::fill(gamma.begin(), gamma.end(), options.gamma);
  QOfflineResult out;
  out.logs = replay->logs;
  out.records = replay->records;
  out.decisions = replay->decisions;
  out.transitions = static_cast<std::int64_t>(replay->transitions.size());
  out.mission = replay->mission;
  for (int k = 0; k < options.sweeps; ++k)
    out.sweep_delta.push_back(sweep(replay->tables, replay->transitions, options.alpha, gamma));
  out.sweeps = options.sweeps;
  for (std::size_t i = 0; i < replay->tables.size(); ++i) replay->tables[i].gamma = gamma[i];
  out.tables = std::move(replay->tables);
  return out;
}

Expected<QOnlineResult> trainQOnline(const runtime::Mission& mission, const sim::World& world,
                                     const QOnlineOptions& options) {
  if (options.episodes < 1 || options.episodes > 1'000'000)
    return Error{ErrorCode::kUsage, fmt::format("--episodes must be in [1, 1e6], got {}", options.episodes), {}};
  QOnlineResult out;
  std::vector<sim::QTable> tables = options.init;
  for (int i = 0; i < options.episodes; ++i) {
    sim::RunOptions run = options.run;
    run.seed = options.run.seed + static_cast<std::uint64_t>(i);
    run.qtables_in = std::move(tables);
    RewardTap tap;
    sim::RunLogWriter writer(tap);
    auto r = sim::runMission(mission, world, run, &writer);
    if (!r) return r.error();
    if (r->qtables.empty())
      return Error{ErrorCode::kBadInput, "the mission has no QLEARN coordinator to train", {}};
    QEpisode e;
    e.episode = i;
    e.seed = run.seed;
    e.completed = r->completed;
    e.steps = r->steps;
    e.decisions = tap.decisions;
    e.reward = tap.reward;
    out.episodes.push_back(e);
    tables = std::move(r->qtables);
  }
  out.tables = std::move(tables);
  return out;
}

std::vector<int> greedyActions(const sim::QTable& t) {
  std::vector<int> out;
  for (int s = 0; s < t.states; ++s)
    out.push_back(runtime::qGreedy(t.q.data() + static_cast<std::size_t>(s) * t.actions, t.actions));
  return out;
}

}  // namespace mforge::rltrain
