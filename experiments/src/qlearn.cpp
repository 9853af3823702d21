#include "mforge/experiments/qlearn.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/experiments/svg_plot.hpp"
#include "mforge/rltrain/estimate.hpp"
#include "mforge/rltrain/qlearn.hpp"
#include "mforge/rltrain/solve.hpp"
#include "mforge/runtime/program.hpp"
#include "mforge/support/format.hpp"
#include "mforge/support/parallel.hpp"
#include "mforge/support/splitmix.hpp"

namespace mforge::experiments {

namespace {

double nan() { return std::numeric_limits<double>::quiet_NaN(); }

// The episode variation's own stream (splitmix64, independent of the executor's PCG32 stream).
struct SplitMix {
  SplitMix64 g;
  explicit SplitMix(std::uint64_t seed) : g(seed ^ 0x5bd1e9955bd1e995ull) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * g.unit(); }
};

constexpr std::uint64_t kEvalSeedBase = 1000003;  // evaluation seeds never coincide with training seeds

struct Missions {
  runtime::Mission qlearn, fsa;
  sim::World world;
};

Expected<Missions> loadMissions() {
  Missions m;
  auto world = sim::readOvl(interceptWorldText(), "examples/intercept/intercept.ovl");
  if (!world) return world.error();
  if (world->moving.empty()) return Error{ErrorCode::kBadInput, "the intercept world has no MOVING target", {}};
  m.world = std::move(*world);
  auto q = cdl::loadMissionText(interceptQlearnMissionText(), "examples/intercept/intercept_qlearn.cdl");
  if (!q) return q.error();
  m.qlearn = std::move(q->mission);
  auto f = cdl::loadMissionText(interceptFsaMissionText(), "examples/intercept/intercept_fsa.cdl");
  if (!f) return f.error();
  m.fsa = std::move(f->mission);
  return m;
}

struct EpisodeOutcome {
  bool caught = false;
  std::int64_t steps = 0;
  std::vector<sim::QTable> tables;  // the learner's table after the episode
};

// Collects one run's transitions of the robot's first learner into `replay` (table 0), as
// `rltrain q` reads them from a log.
class TransitionTap : public sim::RunLogTap {
 public:
  explicit TransitionTap(rltrain::QReplay& replay) : replay_(replay) {}
  void step(const sim::RunLogStep& s) override {
    ++replay_.records;
    for (const sim::RunLogStep::QDecision& d : s.q) {
      if (s.robot != 0 || d.learner != 0) continue;
      ++replay_.decisions;
      const rltrain::QDecisionChain::Step st = chain_.push(d, 0);
      if (st.start) replay_.starts.emplace_back(0, static_cast<std::uint32_t>(d.state));
      if (st.transition) replay_.transitions.push_back(st.t);
    }
  }

 private:
  rltrain::QReplay& replay_;
  rltrain::QDecisionChain chain_;
};

// Runs `mission` on episode `ep`; `tables` (may be empty) are the learner's tables to start from;
// `log` (may be null) sees the run's records.
Expected<EpisodeOutcome> runEpisode(const runtime::Mission& mission, const sim::World& base, const QlearnEpisode& ep,
                                    const QlearnConfig& config, const std::vector<sim::QTable>& tables,
                                    sim::RunLogWriter* log = nullptr) {
  sim::RunOptions ro;
  ro.seed = ep.seed;
  ro.max_steps = config.max_steps;
  ro.q_gamma = config.gamma;
  ro.start = ep.start;
  ro.qtables_in = tables;
  auto run = sim::runMission(mission, qlearnEpisodeWorld(base, ep), ro, log);
  if (!run) return run.error();
  EpisodeOutcome out;
  out.caught = run->completed;  // the only terminal state of both missions is Caught
  out.steps = run->steps;
  out.tables = std::move(run->qtables);
  return out;
}

// Success rate (and mean steps of the caught episodes) of `mission` over the evaluation episodes,
// starting every episode from `tables` frozen (alpha = epsilon = 0: greedy, no learning).
Expected<std::pair<QlearnPoint, std::vector<char>>> evaluate(const runtime::Mission& mission, const sim::World& world,
                                                             const QlearnConfig& config,
                                                             std::vector<sim::QTable> tables) {
  for (sim::QTable& t : tables) t.alpha = t.epsilon = 0.0;
  QlearnPoint p;
  std::vector<char> caught;
  int n = 0;
  double steps = 0;
  // The episodes are independent (the tables are frozen): run them on config.jobs threads.
  auto outs = support::parallelMap<EpisodeOutcome>(
      static_cast<std::size_t>(config.eval_runs), config.jobs, [&](std::size_t j) {
        return runEpisode(mission, world, qlearnEpisode(config.seed + kEvalSeedBase + static_cast<std::uint64_t>(j), config),
                          config, tables);
      });
  if (!outs) return outs.error();
  for (const EpisodeOutcome& out : *outs) {
    caught.push_back(out.caught ? 1 : 0);
    if (out.caught) {
      ++n;
      steps += static_cast<double>(out.steps);
    }
  }
  p.success = static_cast<double>(n) / config.eval_runs;
  p.mean_steps = n > 0 ? steps / n : nan();
  return std::make_pair(p, caught);
}

}  // namespace

Expected<double> qlearnEvaluate(const runtime::Mission& mission, const QlearnConfig& config) {
  if (auto v = config.validate(); !v) return v.error();
  auto world = sim::readOvl(interceptWorldText(), "examples/intercept/intercept.ovl");
  if (!world) return world.error();
  auto ev = evaluate(mission, *world, config, {});
  if (!ev) return ev.error();
  return ev->first.success;
}

Expected<void> QlearnConfig::validate() const {
  auto usage = [](std::string m) { return Error{ErrorCode::kUsage, "qlearn: " + std::move(m), {}}; };
  if (episodes < 0 || episodes > 1000000) return usage("--episodes must be in [0, 1000000]");
  if (eval_every < 1 || eval_every > 1000000) return usage("--eval-every must be in [1, 1000000]");
  if (eval_runs < 1 || eval_runs > 100000) return usage("--eval-runs must be in [1, 100000]");
  if (max_steps < 1 || max_steps > 10'000'000) return usage("--max-steps must be in [1, 10000000]");
  if (!(gamma >= 0.0 && gamma <= 1.0)) return usage("--q-gamma must be in [0, 1]");
  for (double v : {start_x_lo, start_x_hi, start_y_lo, start_y_hi})
    if (!std::isfinite(v)) return usage("the start box must be finite");
  if (!(start_x_lo <= start_x_hi && start_y_lo <= start_y_hi)) return usage("the start box is empty");
  return {};
}

QlearnEpisode qlearnEpisode(std::uint64_t seed, const QlearnConfig& config) {
  SplitMix rng(seed);
  QlearnEpisode ep;
  ep.seed = seed;
  ep.start.x = rng.uniform(config.start_x_lo, config.start_x_hi);
  ep.start.y = rng.uniform(config.start_y_lo, config.start_y_hi);
  ep.target_phase_m = rng.uniform(0.0, 1.0);  // a fraction of the route until qlearnEpisodeWorld scales it
  return ep;
}

sim::MovingObject shiftedRoute(const sim::MovingObject& m, double offset) {
  // The closed cycle the object drives: LOOP = the waypoints and the closing leg; BOUNCE = there and back.
  std::vector<sim::Vec2> cycle = m.waypoints;
  if (m.mode == sim::PathMode::kBounce)
    for (std::size_t i = m.waypoints.size() - 1; i-- > 1;) cycle.push_back(m.waypoints[i]);
  if (m.mode == sim::PathMode::kStop || cycle.size() < 2) return m;  // no cycle to shift along
  double total = 0;
  for (std::size_t i = 0; i < cycle.size(); ++i) {
    const sim::Vec2 a = cycle[i], b = cycle[(i + 1) % cycle.size()];
    total += std::hypot(b.x - a.x, b.y - a.y);
  }
  if (!(total > 0)) return m;
  double s = std::fmod(offset, total);
  if (s < 0) s += total;
  sim::MovingObject out = m;
  out.mode = sim::PathMode::kLoop;
  out.waypoints.clear();
  for (std::size_t i = 0; i < cycle.size(); ++i) {
    const sim::Vec2 a = cycle[i], b = cycle[(i + 1) % cycle.size()];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (s < len || i + 1 == cycle.size()) {
      const double f = len > 0 ? std::min(1.0, s / len) : 0.0;
      out.waypoints.push_back({a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)});
      for (std::size_t k = 1; k <= cycle.size(); ++k) out.waypoints.push_back(cycle[(i + k) % cycle.size()]);
      break;
    }
    s -= len;
  }
  return out;
}

sim::World qlearnEpisodeWorld(const sim::World& base, const QlearnEpisode& episode) {
  sim::World w = base;
  for (sim::MovingObject& m : w.moving) {
    // The phase is a fraction of the route's cycle length (the route's total: one lap, or there and back).
    double total = 0;
    for (std::size_t i = 0; i + 1 < m.waypoints.size(); ++i)
      total += std::hypot(m.waypoints[i + 1].x - m.waypoints[i].x, m.waypoints[i + 1].y - m.waypoints[i].y);
    if (m.mode == sim::PathMode::kBounce) total *= 2;
    if (m.mode == sim::PathMode::kLoop && m.waypoints.size() >= 2)
      total += std::hypot(m.waypoints.front().x - m.waypoints.back().x, m.waypoints.front().y - m.waypoints.back().y);
    m = shiftedRoute(m, episode.target_phase_m * total);
  }
  return w;
}

Expected<QlearnResult> runQlearn(const QlearnConfig& config) {
  if (auto v = config.validate(); !v) return v.error();
  auto missions = loadMissions();
  if (!missions) return missions.error();

  QlearnResult result;
  // The hand-written FSA over the evaluation episodes (it has no table; its result cannot depend on training).
  auto fsa = evaluate(missions->fsa, missions->world, config, {});
  if (!fsa) return fsa.error();
  result.handmade_success = fsa->first.success;
  result.handmade_mean_steps = fsa->first.mean_steps;
  result.handmade_caught = std::move(fsa->second);
  if (config.progress)
    config.progress(fmt::format("qlearn: hand-written FSA caught {} of {}", formatCell(result.handmade_success * config.eval_runs, 0),
                                config.eval_runs));

  // The untrained table: the one the first training episode would start from (U[1, 2) drawn with its
  // seed), taken from a 1-cycle run (the learner has not run yet), with the CDL's alpha and random.
  std::vector<sim::QTable> tables;
  {
    sim::RunOptions ro;
    ro.seed = qlearnEpisode(config.seed, config).seed;
    ro.max_steps = 1;
    auto probe = sim::runMission(missions->qlearn, missions->world, ro);
    if (!probe) return probe.error();
    runtime::Program prog;
    runtime::LoadError err;
    if (probe->qtables.size() != 1 || !runtime::compile(missions->qlearn, 0, prog, err) || prog.qlearners.size() != 1)
      return Error{ErrorCode::kInternal, "the intercept mission must have one QLEARN learner", {}};
    tables = probe->qtables;
    tables[0].alpha = prog.qlearners[0].alpha;
    tables[0].epsilon = prog.qlearners[0].epsilon;
    tables[0].runs = 0;
  }
  result.initial_table = tables[0];

  auto point = [&](int episodes, int since) -> Expected<void> {
    auto ev = evaluate(missions->qlearn, missions->world, config, tables);
    if (!ev) return ev.error();
    QlearnPoint p = ev->first;
    p.episodes = episodes;
    p.alpha = tables[0].alpha;
    p.epsilon = tables[0].epsilon;
    int caught = 0;
    for (int e = episodes - since; e < episodes; ++e) caught += result.train_caught[static_cast<std::size_t>(e)];
    p.train_success = since > 0 ? static_cast<double>(caught) / since : nan();
    result.curve.push_back(p);
    if (config.progress)
      config.progress(fmt::format("qlearn: after {} episodes: greedy success {} (as trained {}), alpha {}, epsilon {}",
                                  episodes, formatCell(p.success, 3), formatCell(p.train_success, 3),
                                  formatCell(p.alpha, 4), formatCell(p.epsilon, 4)));
    return {};
  };

  if (auto p = point(0, 0); !p) return p.error();
  // The training episodes' transitions, for the model-based table.
  rltrain::QReplay replay;
  replay.tables = {tables[0]};
  replay.tables[0].q.clear();
  replay.log_gamma = {config.gamma};
  int since = 0;
  for (int e = 0; e < config.episodes; ++e) {
    TransitionTap tap(replay);
    sim::RunLogWriter log(tap);
    ++replay.logs;
    auto out = runEpisode(missions->qlearn, missions->world, qlearnEpisode(config.seed + static_cast<std::uint64_t>(e), config),
                          config, tables, &log);
    if (!out) return out.error();
    result.train_caught.push_back(out->caught ? 1 : 0);
    tables = std::move(out->tables);
    ++since;
    if ((e + 1) % config.eval_every == 0 || e + 1 == config.episodes) {
      if (auto p = point(e + 1, since); !p) return p.error();
      since = 0;
    }
  }
  result.final_table = tables[0];
  result.initial_success = result.curve.front().success;
  result.learned_success = result.curve.back().success;

  // Model-based: the training episodes' MDP, solved, its Q-values evaluated like the learned table.
  if (!replay.transitions.empty() && config.gamma < 1.0) {  // value iteration needs a discount below 1
    auto est = rltrain::estimateMdp(replay, {}, SourceLocation{"qlearn training episodes", 0, 0});
    if (!est) return est.error();
    auto sol = rltrain::policyIteration(est->mdp);
    if (!sol) return sol.error();
    result.model_table = rltrain::qTableOfSolution(*est, *sol);
    result.model_transitions = est->transitions;
    result.model_visited_pairs = est->visited_pairs;
    result.model_state_actions = static_cast<std::int64_t>(est->mdp.numStates()) * est->mdp.numActions();
    auto ev = evaluate(missions->qlearn, missions->world, config, {result.model_table});
    if (!ev) return ev.error();
    result.model_success = ev->first.success;
    result.model_mean_steps = ev->first.mean_steps;
    if (config.progress)
      config.progress(fmt::format("qlearn: model-based (PI on the MDP of {} transitions): greedy success {}",
                                  result.model_transitions, formatCell(result.model_success, 3)));
  } else {
    result.model_success = result.model_mean_steps = nan();
  }
  return result;
}

Table qlearnTable(const QlearnResult& result, const QlearnConfig& config) {
  Table t;
  t.columns = {"episodes", "eval_runs", "learned_success", "learned_mean_steps", "train_success", "alpha", "epsilon",
               "handmade_success", "handmade_mean_steps"};
  for (const QlearnPoint& p : result.curve)
    t.addRow({std::to_string(p.episodes), std::to_string(config.eval_runs), formatCell(p.success, 3),
              formatCell(p.mean_steps, 1), formatCell(p.train_success, 3), formatCell(p.alpha, 4),
              formatCell(p.epsilon, 4), formatCell(result.handmade_success, 3),
              formatCell(result.handmade_mean_steps, 1)});
  return t;
}

Table qlearnPolicyTable(const QlearnResult& result) {
  // The states that occur: no target in sight, in sight, close, strike (each band implies the wider
  // ones); per running assemblage, the greedy choice of the untrained and the trained table.
  const sim::QTable& q0 = result.initial_table;
  const sim::QTable& q = result.final_table;
  Table t;
  t.columns = {"running", "sight", "close", "strike", "initial_choice", "trained_choice", "trained_q"};
  const int n = q.actions;
  for (unsigned bits : {0u, 1u, 3u, 7u}) {
    for (int a = 0; a < n; ++a) {
      const int s = a + n * static_cast<int>(bits);
      if (s >= q.states) continue;
      auto best = [&](const sim::QTable& tab) {
        int b = 0;
        for (int k = 1; k < n; ++k)
          if (tab.q[static_cast<std::size_t>(s * n + k)] > tab.q[static_cast<std::size_t>(s * n + b)]) b = k;
        return b;
      };
      const int b0 = best(q0), b1 = best(q);
      std::string qs;
      for (int k = 0; k < n; ++k) {
        if (k > 0) qs += ' ';
        qs += formatCell(q.q[static_cast<std::size_t>(s * n + k)], 2);
      }
      t.addRow({q.assemblages[static_cast<std::size_t>(a)], (bits & 1u) ? "yes" : "no", (bits & 2u) ? "yes" : "no",
                (bits & 4u) ? "yes" : "no", q0.assemblages[static_cast<std::size_t>(b0)], q.assemblages[static_cast<std::size_t>(b1)], qs});
    }
  }
  return t;
}

std::string qlearnSvg(const QlearnResult& result, const QlearnConfig& config) {
  LinePlot plot;
  plot.title = fmt::format("Intercept: success rate over {} evaluation episodes", config.eval_runs);
  plot.x_label = "training episodes";
  plot.y_label = "success rate (target caught)";
  LineSeries learned{"QLEARN, greedy", {}, {}, false, {}, {}, true};
  LineSeries trained{"QLEARN, as trained", {}, {}, true, {}, {}, true};
  LineSeries fsa{"hand-written FSA", {}, {}, true, {}, {}, true};
  for (const QlearnPoint& p : result.curve) {
    learned.x.push_back(p.episodes);
    learned.y.push_back(p.success);
    trained.x.push_back(p.episodes);
    trained.y.push_back(p.train_success);
  }
  const double last = result.curve.empty() ? 0.0 : result.curve.back().episodes;
  fsa.x = {0.0, std::max(1.0, last)};
  fsa.y = {result.handmade_success, result.handmade_success};
  plot.series = {learned, trained, fsa};
  if (std::isfinite(result.model_success)) {
    LineSeries model{fmt::format("model-based, {} episodes", config.episodes), {}, {}, true, {}, {}, true};
    model.x = {0.0, std::max(1.0, last)};
    model.y = {result.model_success, result.model_success};
    plot.series.push_back(model);
  }
  return renderLinePlot(plot);
}

std::string qlearnMarkdown(const QlearnResult& result, const QlearnConfig& config, const std::string& command) {
  std::string s = "# Q-learning on the intercept scenario (rolling ambush)\n\n";
  s += fmt::format("Regenerate: `{}` (writes qlearn.csv, qlearn.svg and this file).\n\n", command);
  s += fmt::format(
      "Setup: `examples/intercept/` (world `intercept.ovl`, missions `intercept_qlearn.cdl` and `intercept_fsa.cdl`). "
      "The target (2 m, red) drives along the road y = 40 from x = 0 to 100 and back at 0.5 m/s; the robot drives at "
      "0.25 m/s. An episode starts the robot uniformly in [{}, {}] x [{}, {}] and the target at a uniform phase of "
      "its route, both drawn from the episode's seed, and succeeds when the mission reaches Caught (target rim within "
      "1 m) within {} cycles of 1 s. The learner chooses among Stop (wait), Intercept, MoveTo (pursue) and GoTo the "
      "ambush spot (hide) from three bits (target within 30, 5 and 1.5 m of the robot), with reward 10 in the 1.5 m "
      "band and discount γ = {}. {} training episodes (seeds {}…) carry the Q table from one to the next "
      "(ε-greedy, α and ε decayed per episode by the CDL's alphaDecay and randomDecay). Every {} episodes the table "
      "is evaluated **greedily and frozen** (α = ε = 0, the trained table unchanged) on the same {} evaluation "
      "episodes (seeds {}…), which the hand-written FSA also runs. `train_success` is the as-trained success of the "
      "training episodes since the previous point.\n\n",
      formatDouble(config.start_x_lo), formatDouble(config.start_x_hi), formatDouble(config.start_y_lo),
      formatDouble(config.start_y_hi), config.max_steps, formatDouble(config.gamma), config.episodes, config.seed, config.eval_every,
      config.eval_runs, config.seed + kEvalSeedBase);
  s += toMarkdown(qlearnTable(result, config), {true, true, true, true, true, true, true, true, true});
  s += fmt::format("\nLearned (greedy, after {} episodes): **{}**; untrained table: **{}**; hand-written FSA: **{}**.\n\n",
                   config.episodes, formatCell(result.learned_success, 3), formatCell(result.initial_success, 3),
                   formatCell(result.handmade_success, 3));
  s += fmt::format(
      "Model-based, from the same {} training episodes: the MDP estimated from their {} transitions ({} of {} "
      "state-action pairs seen; T = counts, R = mean rewards, unseen pairs reward-0 self-loops; `mforge rltrain pi "
      "--from-logs`), solved by policy iteration, its Q-values evaluated greedily and frozen on the same evaluation "
      "episodes: **{}** (mean cycles of the caught ones {}).\n\n",
      config.episodes, result.model_transitions, result.model_visited_pairs, result.model_state_actions,
      formatCell(result.model_success, 3), formatCell(result.model_mean_steps, 1));
  s += "Greedy choice per state (running assemblage × triggers), before and after training; `trained_q` lists the "
       "trained Q values in society order (Wait, Intercept, Pursue, Hide):\n\n";
  s += toMarkdown(qlearnPolicyTable(result));
  return s;
}

}  // namespace mforge::experiments
