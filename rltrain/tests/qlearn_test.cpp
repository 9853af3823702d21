// rltrain q: the run log's QLEARN decisions against the runtime that made them, offline training
// against the runtime's own learning and against a closed-form Q*, determinism, and bad logs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "../../tests/test_missions.hpp"
#include "mforge/cdlgen/frontend.hpp"
#include "mforge/rltrain/qlearn.hpp"
#include "mforge/rltrain/qtable_file.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/sim/run_log.hpp"
#include "mforge/sim/run_log_reader.hpp"

namespace mforge::rltrain {
namespace {

std::string tmp(const std::string& name) { return ::testing::TempDir() + "rltrain_qlearn_" + name; }

// kQlearnMission's robot: triggers AtGoal (10, 10) and AtGoal (16, 10) (tolerance 1), society GoTo
// (10, 10), GoTo (16, 10), reward 10 for action 1 in any state, ActionTimeout 20, alpha 0.2.
const sim::Vec2 kGoals[2] = {{10.0, 10.0}, {16.0, 10.0}};

runtime::Mission qMission() {
  auto loaded = cdl::loadMissionText(testing::kQlearnMission, "qlearn.cdl");
  EXPECT_TRUE(loaded.ok()) << loaded.error().str();
  return loaded->mission;
}

sim::World qWorld() {
  auto w = sim::readOvl("MISSION-AREA 30 20\nCONTROL MEASURES:\nPP StartPlace 4 10 0.2\n", "q.ovl");
  EXPECT_TRUE(w.ok()) << w.error().str();
  return *w;
}

// Runs the mission with `seed`, writing its log to `path`.
sim::RunSummary runLogged(const std::string& path, std::uint64_t seed, std::int64_t steps,
                          const std::vector<sim::QTable>& tables = {}) {
  std::ofstream out(path, std::ios::binary);
  sim::RunLogWriter log(out);
  sim::RunOptions o;
  o.seed = seed;
  o.max_steps = steps;
  o.qtables_in = tables;
  auto r = sim::runMission(qMission(), qWorld(), o, &log);
  EXPECT_TRUE(r.ok()) << r.error().str();
  return *r;
}

TEST(QLearnLog, DecisionsDecomposeIntoTheRunningActionAndTheTriggerBits) {
  const std::string path = tmp("decompose.jsonl");
  runLogged(path, 3, 600);
  auto reader = sim::RunLogReader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().str();
  ASSERT_EQ(reader->header().robots.size(), 1u);
  ASSERT_EQ(reader->header().robots[0].qlearners.size(), 1u);
  const auto& info = reader->header().robots[0].qlearners[0];
  EXPECT_EQ(info.states, 8);
  EXPECT_EQ(info.actions, 2);
  EXPECT_EQ(info.action_timeout, 20.0);
  EXPECT_EQ(info.alpha, 0.2);
  sim::RunLogStep s;
  int decisions = 0, bits_seen = 0, timeouts = 0, rewarded_requeries = 0;
  int prev_action = -1;
  std::int64_t prev_step = -1;
  for (;;) {
    auto more = reader->next(s);
    ASSERT_TRUE(more.ok()) << more.error().str();
    if (!*more) break;
    ASSERT_TRUE(s.has_q);
    ASSERT_LE(s.q.size(), 1u);
    // A cycle after a decision for action 1 (rewarded in every state) is always a decision.
    if (prev_action == 1 && s.step == prev_step + 1) {
      EXPECT_EQ(s.q.size(), 1u) << "step " << s.step;
    }
    if (s.q.empty()) continue;
    const sim::RunLogStep::QDecision& d = s.q[0];
    ++decisions;
    EXPECT_EQ(d.learner, 0);
    // state = running action + N_b * bits: the running action is the previous decision's (0 first).
    EXPECT_EQ(d.update, prev_action >= 0) << "step " << s.step;
    EXPECT_EQ(d.state % 2, prev_action < 0 ? 0 : prev_action) << "step " << s.step;
    // Bit i is AtGoal(goal i) at the pose the robot sensed this cycle.
    const int bits = d.state / 2;
    for (int i = 0; i < 2; ++i) {
      const double dist = std::hypot(s.x - kGoals[i].x, s.y - kGoals[i].y);
      if (std::fabs(dist - 1.0) < 1e-6) continue;
      EXPECT_EQ((bits >> i) & 1, dist <= 1.0 ? 1 : 0) << "step " << s.step << " dist " << dist;
    }
    bits_seen |= bits;
    EXPECT_EQ(d.reward, d.action == 1 ? 10.0 : 0.0);
    if (prev_step >= 0) {
      EXPECT_LE(s.step - prev_step, 20) << "ActionTimeout is 20 cycles";
      if (s.step - prev_step == 20) ++timeouts;
      if (prev_action == 1) ++rewarded_requeries;
    }
    prev_action = d.action;
    prev_step = s.step;
  }
  EXPECT_GT(decisions, 20);
  EXPECT_NE(bits_seen & 1, 0) << "goal A was reached (states with a trigger bit set were checked)";
  EXPECT_GT(timeouts, 0) << "some decisions came from ActionTimeout";
  EXPECT_GT(rewarded_requeries, 0);
  std::remove(path.c_str());
}

TEST(QLearnOffline, OneSweepFromTheRunsStartTableIsTheRuntimesLearning) {
  // The runtime starts from U[1, 2) drawn from its seed and applies one Watkins update per decision
  // that completes an earlier one; replaying the log's transitions once, in order, from the same start
  // table with the run's alpha and gamma must give the very same table.
  const std::string path = tmp("replay.jsonl");
  const std::uint64_t seed = 5;
  sim::RunSummary run = runLogged(path, seed, 500);
  ASSERT_EQ(run.qtables.size(), 1u);
  QOfflineOptions o;
  o.sweeps = 1;
  o.alpha = 0.2;
  o.seed = seed;  // robot 0's executor seed is the run's seed
  auto r = trainQOffline({path}, o);
  ASSERT_TRUE(r.ok()) << r.error().str();
  ASSERT_EQ(r->tables.size(), 1u);
  EXPECT_GT(r->transitions, 20);
  EXPECT_EQ(r->transitions + 1, r->decisions);  // one scope: every decision but the first updates
  EXPECT_EQ(r->tables[0].q, run.qtables[0].q);
  EXPECT_EQ(r->tables[0].robot, "qRobot");
  EXPECT_EQ(r->tables[0].gamma, 0.8);
  EXPECT_DOUBLE_EQ(r->tables[0].alpha, 0.1);    // the next run's: 0.2 * alphaDecay
  EXPECT_DOUBLE_EQ(r->tables[0].epsilon, 0.15); // 0.3 * randomDecay
  EXPECT_EQ(r->tables[0].runs, 1);
  // Another start table gives another result (the comparison above is not vacuous).
  o.seed = seed + 1;
  auto other = trainQOffline({path}, o);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(other->tables[0].q, run.qtables[0].q);
  std::remove(path.c_str());
}

// A synthetic log of one learner (2 actions, 1 trigger that never fires): choosing action a moves to
// state a, and staying with the running action pays 1. Q*(s, s) = 1/(1-γ), Q*(s, other) = γ/(1-γ).
void writeStayLog(const std::string& path, int decisions, std::uint64_t seed) {
  std::ofstream out(path, std::ios::binary);
  sim::RunLogWriter w(out);
  sim::RunLogHeader h;
  h.mission = "stay.cdl";
  h.world = "none.ovl";
  h.max_steps = decisions;
  sim::RunLogHeader::RobotInfo r;
  r.name = "stayer";
  sim::RunLogHeader::RobotInfo::QLearnerInfo q;
  q.states = 4;
  q.actions = 2;
  q.triggers = {"Never"};
  q.assemblages = {"Left", "Right"};
  q.alpha = 0.5;
  q.epsilon = 0.5;
  q.gamma = 0.8;
  q.action_timeout = 1;
  r.qlearners = {q};
  h.robots = {r};
  w.header(h);
  std::mt19937_64 rng(seed);
  int running = 0;
  for (int i = 0; i < decisions; ++i) {
    sim::RunLogStep s;
    s.step = i;
    s.t = i;
    s.has_q = true;
    const int a = static_cast<int>(rng() % 2);
    s.q.push_back({0, running, a, a == running ? 1.0 : 0.0, i > 0});
    running = a;
    w.step(s);
  }
  sim::RunSummary sum;
  sum.steps = decisions;
  sum.robots.resize(1);
  w.footer(sum);
}

TEST(QLearnOffline, SweepsConvergeToTheClosedFormQ) {
  const std::string path = tmp("stay.jsonl");
  writeStayLog(path, 300, 11);
  QOfflineOptions o;
  o.sweeps = 400;
  o.alpha = 0.5;
  auto r = trainQOffline({path}, o);
  ASSERT_TRUE(r.ok()) << r.error().str();
  ASSERT_EQ(r->tables.size(), 1u);
  EXPECT_EQ(r->transitions, 299);
  EXPECT_EQ(r->records, 300);
  const sim::QTable& t = r->tables[0];
  const double gamma = 0.8, stay = 1.0 / (1.0 - gamma), move = gamma / (1.0 - gamma);
  for (int s = 0; s < 2; ++s) {
    EXPECT_NEAR(t.q[static_cast<std::size_t>(s) * 2 + s], stay, 1e-9) << "state " << s;
    EXPECT_NEAR(t.q[static_cast<std::size_t>(s) * 2 + (1 - s)], move, 1e-9) << "state " << s;
  }
  std::vector<int> greedy = greedyActions(t);
  EXPECT_EQ(greedy[0], 0);
  EXPECT_EQ(greedy[1], 1);
  EXPECT_LT(r->sweep_delta.back(), 1e-9);
  EXPECT_GT(r->sweep_delta.front(), 0.1);
  // States 2 and 3 (the trigger on) never occur: they keep their U[1, 2) start values.
  for (std::size_t k = 4; k < 8; ++k) {
    EXPECT_GE(t.q[k], 1.0);
    EXPECT_LT(t.q[k], 2.0);
  }
  std::remove(path.c_str());
}

TEST(QLearnOffline, SameLogsAndSeedGiveTheSameFile) {
  const std::string a = tmp("det_a.jsonl"), b = tmp("det_b.jsonl");
  runLogged(a, 1, 300);
  runLogged(b, 2, 300);
  QOfflineOptions o;
  o.sweeps = 7;
  o.seed = 9;
  auto r1 = trainQOffline({a, b}, o);
  auto r2 = trainQOffline({a, b}, o);
  ASSERT_TRUE(r1.ok() && r2.ok());
  EXPECT_EQ(r1->tables[0].runs, 2);
  EXPECT_EQ(qTableFileJson(r1->tables, r1->mission), qTableFileJson(r2->tables, r2->mission));
  o.seed = 10;
  auto r3 = trainQOffline({a, b}, o);
  ASSERT_TRUE(r3.ok());
  EXPECT_NE(qTableFileJson(r1->tables, r1->mission), qTableFileJson(r3->tables, r3->mission));
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(QLearnOffline, InitialTablesAreUsedAndChecked) {
  const std::string path = tmp("init.jsonl");
  sim::RunSummary run = runLogged(path, 4, 300);
  QOfflineOptions o;
  o.sweeps = 1;
  o.alpha = 0.2;
  o.seed = 4;
  auto fresh = trainQOffline({path}, o);
  ASSERT_TRUE(fresh.ok());
  o.init = run.qtables;  // start from what the run learned instead
  o.seed = 999;          // not used: the table comes from init
  auto r = trainQOffline({path}, o);
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_NE(r->tables[0].q, fresh->tables[0].q);
  EXPECT_EQ(r->tables[0].runs, 2);
  o.init[0].states = 4;
  o.init[0].q.resize(8);
  auto bad = trainQOffline({path}, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("4 states x 2 actions"), std::string::npos) << bad.error().str();
  std::remove(path.c_str());
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

TEST(QLearnOffline, LogsWithoutDecisionsAreBadInput) {
  const std::string path = tmp("noq.jsonl");
  runLogged(path, 1, 50);
  // The same log as a mission without QLEARN (or an older writer) would have it.
  std::string text = slurp(path);
  const std::size_t at = text.find(",\"qlearners\":");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find("]}]}", at) + 1 - at);
  spit(path, text);
  auto r = trainQOffline({path}, QOfflineOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kBadInput);
  EXPECT_EQ(r.error().where.file, path);
  EXPECT_EQ(r.error().where.line, 1);
  EXPECT_NE(r.error().message.find("no QLEARN coordinator"), std::string::npos) << r.error().str();

  // A log with one decision only: no transition to learn from.
  writeStayLog(path, 1, 1);
  r = trainQOffline({path}, QOfflineOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no Q-learning transitions"), std::string::npos) << r.error().str();

  // An update with nothing before it: line 2 (the first step).
  writeStayLog(path, 3, 1);
  text = slurp(path);
  const std::size_t u = text.find("\"update\":false");
  ASSERT_NE(u, std::string::npos);
  text.replace(u, 14, "\"update\":true");
  spit(path, text);
  r = trainQOffline({path}, QOfflineOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where.line, 2);
  EXPECT_NE(r.error().message.find("no earlier decision"), std::string::npos) << r.error().str();

  // The replay buffer's limit is checked before it grows.
  writeStayLog(path, 10, 1);
  QOfflineOptions small;
  small.max_transitions = 5;
  r = trainQOffline({path}, small);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("more than 5 transitions"), std::string::npos) << r.error().str();
  std::remove(path.c_str());
}

TEST(QLearnOnline, EpisodesCarryTheTablesAsRepeatedRunsDo) {
  QOnlineOptions o;
  o.episodes = 3;
  o.run.seed = 21;
  o.run.max_steps = 200;
  auto r = trainQOnline(qMission(), qWorld(), o);
  ASSERT_TRUE(r.ok()) << r.error().str();
  ASSERT_EQ(r->episodes.size(), 3u);
  // The same three runs by hand, each from the tables the previous one returned.
  std::vector<sim::QTable> tables;
  for (int i = 0; i < 3; ++i) {
    sim::RunOptions ro;
    ro.seed = 21 + static_cast<std::uint64_t>(i);
    ro.max_steps = 200;
    ro.qtables_in = tables;
    auto run = sim::runMission(qMission(), qWorld(), ro);
    ASSERT_TRUE(run.ok());
    EXPECT_EQ(r->episodes[static_cast<std::size_t>(i)].steps, run->steps);
    EXPECT_EQ(r->episodes[static_cast<std::size_t>(i)].seed, ro.seed);
    tables = run->qtables;
  }
  ASSERT_EQ(r->tables.size(), 1u);
  EXPECT_EQ(r->tables[0].q, tables[0].q);
  EXPECT_EQ(r->tables[0].runs, 3);
  EXPECT_DOUBLE_EQ(r->tables[0].alpha, 0.2 * 0.5 * 0.5 * 0.5);
  // Rewards: 10 per decision for action 1, so a multiple of 10, and some decisions chose it.
  for (const QEpisode& e : r->episodes) {
    EXPECT_GT(e.decisions, 0);
    EXPECT_EQ(std::fmod(e.reward, 10.0), 0.0);
  }
  EXPECT_GT(r->episodes.back().reward, 0.0);
}

}  // namespace
}  // namespace mforge::rltrain
