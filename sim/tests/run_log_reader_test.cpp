// sim::RunLogReader: what RunLogWriter writes reads back field for field (from random records and
// from a real sim::runMission log), malformed and truncated logs are rejected at the right
// line:col, and a large log is streamed with bounded memory (peak RSS, not time).
#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <regex>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "mforge/runtime/mission.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/sim/run_log.hpp"
#include "mforge/sim/run_log_reader.hpp"

namespace mforge::sim {
namespace {

std::string tempPath(const std::string& name) { return ::testing::TempDir() + "run_log_reader_" + name; }

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

RunLogHeader sampleHeader() {
  RunLogHeader h;
  h.mission = "missions/a \"quoted\" name\\x.cdl";
  h.world = "worlds/w\t1.ovl";
  h.seed = 18446744073709551615ull;
  h.dt = 0.1;
  h.max_steps = 5000;
  h.sensor_range = 7.5;
  h.sensor_noise = 0.02;
  for (int i = 0; i < 2; ++i) {
    RunLogHeader::RobotInfo r;
    r.name = i == 0 ? "robot1" : "r\u00e9bot\n2";
    r.start = Vec2{1.25 + i, -3.5};
    r.heading_deg = 90.0 * i;
    r.max_vel = 0.5;
    r.fsas = {"FSA", "Sub" + std::to_string(i)};
    r.states_total = 3 + i;
    h.robots.push_back(r);
  }
  h.features = RunLogFeatureConfig{3, 0.25, 0.875, 12.5};
  return h;
}

// A random step record whose every field is exercised; doubles are arbitrary (the writer prints
// the shortest round-trip form, so they read back exactly).
RunLogStep randomStep(std::mt19937_64& rng, std::int64_t step, int robot) {
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  auto coin = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  RunLogStep s;
  s.step = step;
  s.t = static_cast<double>(step) * 0.1;
  s.robot = robot;
  s.x = u(rng);
  s.y = u(rng);
  s.heading_deg = u(rng) * 3.6;
  if (coin(0.7)) s.goal = Vec2{u(rng), u(rng)};
  const int nf = static_cast<int>(rng() % 3);
  for (int k = 0; k < nf; ++k) {
    s.fsas.push_back({k == 0 ? "FSA" : "Sub\"" + std::to_string(k), "State" + std::to_string(rng() % 10),
                      k == 0 ? "GoTo" : "Wander\\"});
  }
  if (coin(0.2)) s.transitions.push_back("FSA:State1->State" + std::to_string(rng() % 10));
  if (coin(0.05)) s.transitions.push_back("Inner->Outer");
  s.vx = u(rng) / 100;
  s.vy = u(rng) / 100;
  if (coin(0.1)) {
    s.safe_stop = true;
    s.safe_stop_reason = "pose missing";
  }
  s.halted = coin(0.05);
  s.collisions = static_cast<std::int64_t>(rng() % 1000);
  s.in_collision = coin(0.1);
  if (coin(0.1)) s.events.push_back({"pick_up", static_cast<int>(rng() % 5), 0});
  if (coin(0.05)) s.events.push_back({"halt", -1, 2});
  s.num_obstacles = static_cast<int>(rng() % 4);
  s.num_objects = static_cast<int>(rng() % 3);
  for (int k = 0; k < s.num_obstacles; ++k) s.obstacles.push_back({Vec2{u(rng), u(rng)}, 0.5 + (rng() % 4) * 0.25});
  s.carrying = coin(0.3) ? 1000000 + static_cast<int>(rng() % 3) : -1;
  const int nt = static_cast<int>(rng() % 3);
  for (int k = 0; k < nt; ++k)
    s.triggers.push_back({k == 0 ? "FSA:Go->Done" : "Sub1:Wait\"->Go", k == 1 ? "AtGoal" : "Timeout" + std::to_string(k), coin(0.5)});
  if (coin(0.5))
    s.lm = RunLogStep::LmParams{u(rng) / 10, u(rng) / 10, u(rng) / 10, u(rng) / 10, static_cast<int>(rng() % 16),
                                coin(0.5) ? "progress" : "none"};
  if (coin(0.3)) {
    RunLogStep::CbrParams c;
    c.case_id = static_cast<int>(rng() % 20) - 1;
    for (double& o : c.outputs) o = u(rng) / 25;
    s.cbr = c;
  }
  if (s.goal && coin(0.4)) {  // the header's 3 regions
    s.has_features = true;
    for (int j = 0; j < 3; ++j) {
      s.density.push_back(std::uniform_real_distribution<double>(0, 1)(rng));
      s.distance.push_back(std::fabs(u(rng)));
    }
  }
  return s;
}

RunSummary sampleSummary(std::int64_t steps) {
  RunSummary r;
  r.completed = true;
  r.steps = steps;
  r.sim_time = static_cast<double>(steps) * 0.1;
  r.distance = 12.375;
  r.collisions = 4;
  r.states_visited = 5;
  r.states_total = 7;
  for (int i = 0; i < 2; ++i) {
    RobotResult b;
    b.name = i == 0 ? "robot1" : "robot2";
    b.completed = i == 0;
    b.final_state = "Done" + std::to_string(i);
    b.steps = steps;
    b.distance = 6.1875 + i;
    b.collisions = 2 * i;
    b.states_visited = 2 + i;
    b.states_total = 3 + i;
    r.robots.push_back(b);
  }
  r.completed = false;  // robot2 did not complete
  return r;
}

// An obstacle number as the log holds it: v rounded to 4 decimals (printf's correctly rounded form).
double loggedObstacleNumber(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%.4f", v);
  return std::strtod(text, nullptr);
}

void expectStepEq(const RunLogStep& a, const RunLogStep& b, bool with_obstacles) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.robot, b.robot);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.heading_deg, b.heading_deg);
  EXPECT_EQ(a.goal, b.goal);
  ASSERT_EQ(a.fsas.size(), b.fsas.size());
  for (std::size_t k = 0; k < a.fsas.size(); ++k) {
    EXPECT_EQ(a.fsas[k].fsa, b.fsas[k].fsa);
    EXPECT_EQ(a.fsas[k].state, b.fsas[k].state);
    EXPECT_EQ(a.fsas[k].task, b.fsas[k].task);
  }
  EXPECT_EQ(a.transitions, b.transitions);
  EXPECT_EQ(a.vx, b.vx);
  EXPECT_EQ(a.vy, b.vy);
  EXPECT_EQ(a.safe_stop, b.safe_stop);
  EXPECT_EQ(a.safe_stop_reason, b.safe_stop_reason);
  EXPECT_EQ(a.halted, b.halted);
  EXPECT_EQ(a.collisions, b.collisions);
  EXPECT_EQ(a.in_collision, b.in_collision);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (std::size_t k = 0; k < a.events.size(); ++k) {
    EXPECT_EQ(a.events[k].kind, b.events[k].kind);
    EXPECT_EQ(a.events[k].object, b.events[k].object);
    EXPECT_EQ(a.events[k].code, b.events[k].code);
  }
  EXPECT_EQ(a.num_obstacles, b.num_obstacles);
  EXPECT_EQ(a.num_objects, b.num_objects);
  EXPECT_EQ(a.carrying, b.carrying);
  ASSERT_EQ(a.triggers.size(), b.triggers.size());
  for (std::size_t k = 0; k < a.triggers.size(); ++k) {
    EXPECT_EQ(a.triggers[k].rule, b.triggers[k].rule);
    EXPECT_EQ(a.triggers[k].trigger, b.triggers[k].trigger);
    EXPECT_EQ(a.triggers[k].value, b.triggers[k].value);
  }
  ASSERT_EQ(a.lm.has_value(), b.lm.has_value());
  if (a.lm) {
    EXPECT_EQ(a.lm->goal, b.lm->goal);
    EXPECT_EQ(a.lm->obstacle, b.lm->obstacle);
    EXPECT_EQ(a.lm->wander, b.lm->wander);
    EXPECT_EQ(a.lm->sphere, b.lm->sphere);
    EXPECT_EQ(a.lm->persistence, b.lm->persistence);
    EXPECT_EQ(a.lm->situation, b.lm->situation);
  }
  ASSERT_EQ(a.has_features, b.has_features);
  EXPECT_EQ(a.density, b.density);  // shortest round-trip form: exact
  EXPECT_EQ(a.distance, b.distance);
  ASSERT_EQ(a.cbr.has_value(), b.cbr.has_value());
  if (a.cbr) {
    EXPECT_EQ(a.cbr->case_id, b.cbr->case_id);
    EXPECT_EQ(a.cbr->outputs, b.cbr->outputs);
  }
  if (with_obstacles) {
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    // The writer prints obstacles rounded to 1e-4 m (docs/formats/runlog.md): they read back as the
    // doubles nearest those decimals.
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      EXPECT_EQ(loggedObstacleNumber(a.obstacles[k].first.x), b.obstacles[k].first.x);
      EXPECT_EQ(loggedObstacleNumber(a.obstacles[k].first.y), b.obstacles[k].first.y);
      EXPECT_EQ(loggedObstacleNumber(a.obstacles[k].second), b.obstacles[k].second);
    }
  } else {
    EXPECT_TRUE(b.obstacles.empty());
  }
}

void expectHeaderEq(const RunLogHeader& a, const RunLogHeader& b) {
  EXPECT_EQ(a.mission, b.mission);
  EXPECT_EQ(a.world, b.world);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.max_steps, b.max_steps);
  EXPECT_EQ(a.sensor_range, b.sensor_range);
  EXPECT_EQ(a.sensor_noise, b.sensor_noise);
  EXPECT_EQ(a.features, b.features);
  ASSERT_EQ(a.robots.size(), b.robots.size());
  for (std::size_t i = 0; i < a.robots.size(); ++i) {
    EXPECT_EQ(a.robots[i].name, b.robots[i].name);
    EXPECT_EQ(a.robots[i].start, b.robots[i].start);
    EXPECT_EQ(a.robots[i].heading_deg, b.robots[i].heading_deg);
    EXPECT_EQ(a.robots[i].max_vel, b.robots[i].max_vel);
    EXPECT_EQ(a.robots[i].fsas, b.robots[i].fsas);
    EXPECT_EQ(a.robots[i].states_total, b.robots[i].states_total);
  }
}

void expectFooterEq(const RunSummary& a, const RunLogFooter& b) {
  EXPECT_EQ(a.completed, b.completed);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.sim_time, b.sim_time);
  EXPECT_EQ(a.distance, b.distance);
  EXPECT_EQ(a.collisions, b.collisions);
  EXPECT_EQ(a.states_visited, b.states_visited);
  EXPECT_EQ(a.states_total, b.states_total);
  ASSERT_EQ(a.robots.size(), b.robots.size());
  for (std::size_t i = 0; i < a.robots.size(); ++i) {
    EXPECT_EQ(a.robots[i].name, b.robots[i].name);
    EXPECT_EQ(a.robots[i].completed, b.robots[i].completed);
    EXPECT_EQ(a.robots[i].final_state, b.robots[i].final_state);
    EXPECT_EQ(a.robots[i].steps, b.robots[i].steps);
    EXPECT_EQ(a.robots[i].distance, b.robots[i].distance);
    EXPECT_EQ(a.robots[i].collisions, b.robots[i].collisions);
    EXPECT_EQ(a.robots[i].states_visited, b.robots[i].states_visited);
    EXPECT_EQ(a.robots[i].states_total, b.robots[i].states_total);
  }
}

// Writes `cycles` cycles of two robots; returns the steps written.
std::vector<RunLogStep> writeRandomLog(const std::string& path, int cycles, bool obstacles, std::uint64_t seed) {
  std::ofstream out(path, std::ios::binary);
  RunLogWriter w(out, obstacles);
  w.header(sampleHeader());
  std::mt19937_64 rng(seed);
  std::vector<RunLogStep> steps;
  for (int c = 0; c < cycles; ++c) {
    for (int r = 0; r < 2; ++r) {
      steps.push_back(randomStep(rng, c, r));
      w.step(steps.back());
    }
  }
  w.footer(sampleSummary(cycles));
  return steps;
}

void expectReadsBack(bool obstacles, std::size_t buffer_bytes) {
  // One file per test: ctest runs the tests of this binary in parallel processes.
  const std::string path = tempPath(std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".jsonl");
  const std::vector<RunLogStep> written = writeRandomLog(path, 1500, obstacles, 42);
  RunLogReaderOptions opt;
  opt.buffer_bytes = buffer_bytes;
  auto reader = RunLogReader::open(path, opt);
  ASSERT_TRUE(reader.ok()) << reader.error().str();
  expectHeaderEq(sampleHeader(), reader->header());
  RunLogStep step;
  std::size_t n = 0;
  for (;;) {
    auto more = reader->next(step);
    ASSERT_TRUE(more.ok()) << more.error().str();
    if (!*more) break;
    ASSERT_LT(n, written.size());
    expectStepEq(written[n], step, obstacles);
    EXPECT_EQ(reader->line(), static_cast<std::int64_t>(n) + 2);
    ++n;
  }
  EXPECT_EQ(n, written.size());
  ASSERT_TRUE(reader->footer().has_value());
  expectFooterEq(sampleSummary(1500), *reader->footer());
  // At the end it stays at the end.
  auto again = reader->next(step);
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(*again);
  std::remove(path.c_str());
}

TEST(RunLogReader, RandomRecordsReadBackFieldEqual) { expectReadsBack(false, RunLogReaderOptions{}.buffer_bytes); }

TEST(RunLogReader, ObstaclesReadBack) { expectReadsBack(true, RunLogReaderOptions{}.buffer_bytes); }

TEST(RunLogReader, SmallBufferRefillsAcrossLines) {
  // 4 KiB holds only a few lines: every refill moves a partial line to the front.
  expectReadsBack(true, 4096);
}

TEST(RunLogReader, NumbersReadBackExactly) {
  // Short decimals take the reader's fast path, the rest std::from_chars: both must give back the
  // very double the writer printed (it prints the shortest round-trip form).
  std::vector<double> values = {0.1,    0.2,     0.30000000000000004, 1e-7,  123456789012345678.0, 5e-324,
                                1.7976931348623157e308, 2.2250738585072014e-308, -2.5, 1e22, 1e23, 9007199254740993.0,
                                0.000123456789012345, 999999999999999.9, 4.35, 1.005, -0.001};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1000.0, 1000.0);
  for (int i = 0; i < 3000; ++i) {
    const double scale = std::pow(10.0, static_cast<int>(rng() % 8));
    values.push_back(std::round(u(rng) * scale) / scale);  // up to 7 decimals
  }
  const std::string path = tempPath("numbers.jsonl");
  {
    std::ofstream out(path, std::ios::binary);
    RunLogWriter w(out);
    RunLogHeader h = sampleHeader();
    w.header(h);
    for (std::size_t i = 0; i < values.size(); ++i) {
      RunLogStep s;
      s.step = static_cast<std::int64_t>(i);
      s.x = values[i];
      s.y = -values[i];
      w.step(s);
    }
    w.footer(sampleSummary(1));
  }
  auto reader = RunLogReader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().str();
  RunLogStep s;
  std::size_t n = 0;
  for (;;) {
    auto more = reader->next(s);
    ASSERT_TRUE(more.ok()) << more.error().str();
    if (!*more) break;
    ASSERT_LT(n, values.size());
    EXPECT_EQ(s.x, values[n]) << n;
    EXPECT_EQ(s.y, values[n] == 0.0 ? 0.0 : -values[n]) << n;
    ++n;
  }
  EXPECT_EQ(n, values.size());
  std::remove(path.c_str());
}

namespace rt = mforge::runtime;

rt::Parameter P(const std::string& name, const std::string& raw) {
  rt::Parameter p;
  p.name = name;
  p.value = rt::parseValue(raw);
  p.overridden = true;
  return p;
}

rt::Mission goToMission(double x, double y) {
  const std::string g = std::to_string(x) + ", " + std::to_string(y);
  rt::Fsa f;
  f.name = "FSA";
  rt::State start;
  start.name = "Start";
  start.assemblage = "GoTo";
  start.defined_in = "agents.gen:GoTo";
  start.parameters = {P("Goal_Location", g)};
  rt::State done;
  done.name = "Done";
  done.assemblage = "Stop";
  done.defined_in = "agents.gen:Stop";
  f.states = {start, done};
  rt::Rule rule;
  rule.from = "Start";
  rule.to = "Done";
  rule.trigger = "AtGoal";
  rule.defined_in = "agents.gen:AtGoal";
  rule.parameters = {P("Goal_Location", g), P("Goal_Tolerance", "0.5")};
  f.rules = {rule};
  rt::Output o;
  o.bp_name = "$BP";
  o.bp_class = "movement";
  o.actuator = "DRIVE";
  o.drive.max_vel = 0.5;
  o.drive.base_vel = 0.5;
  o.controller.kind = rt::Controller::Kind::kFsa;
  o.controller.fsa.push_back(std::move(f));
  rt::Robot r;
  r.name = "robot1";
  r.outputs.push_back(std::move(o));
  rt::Mission m;
  m.robots.push_back(std::move(r));
  return m;
}

TEST(RunLogReader, ReadsARunMissionLog) {
  World w;
  w.has_area = true;
  w.width = 20;
  w.height = 10;
  RunOptions o;
  o.start = Vec2{1, 5};
  o.max_steps = 200;
  o.mission_path = "goto.cdl";
  const std::string path = tempPath("mission.jsonl");
  Expected<RunSummary> sum = Error{};
  {
    std::ofstream out(path, std::ios::binary);
    RunLogWriter log(out, true);
    sum = runMission(goToMission(8, 5), w, o, &log);
  }
  ASSERT_TRUE(sum.ok()) << sum.error().str();
  ASSERT_TRUE(sum->completed);
  std::int64_t steps = 0;
  std::string last_state;
  RunLogStep last;
  RunLogVisitor v;
  v.on_header = [&](const RunLogHeader& h) -> Expected<void> {
    EXPECT_EQ(h.mission, "goto.cdl");
    EXPECT_EQ(h.max_steps, 200);
    EXPECT_EQ(h.robots.size(), 1u);
    return {};
  };
  v.on_step = [&](const RunLogStep& s) -> Expected<void> {
    EXPECT_EQ(s.step, steps);
    ++steps;
    last = s;
    return {};
  };
  bool footer = false;
  v.on_footer = [&](const RunLogFooter& f) -> Expected<void> {
    footer = true;
    expectFooterEq(*sum, f);
    return {};
  };
  auto r = readRunLog(path, v);
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_TRUE(footer);
  EXPECT_EQ(steps, sum->steps);
  ASSERT_FALSE(last.fsas.empty());
  EXPECT_EQ(last.fsas[0].state, "Done");
  // The pose logged last is the one sensed before the final move: within one step of the end point.
  const Vec2 end = sum->robots[0].trajectory.points.back();
  EXPECT_LE(std::hypot(last.x - end.x, last.y - end.y), 0.5 + 1e-9);
  std::remove(path.c_str());
}

TEST(RunLogReader, VisitorErrorStopsTheRead) {
  const std::string path = tempPath("visitor.jsonl");
  writeRandomLog(path, 50, false, 3);
  int seen = 0;
  RunLogVisitor v;
  v.on_step = [&](const RunLogStep&) -> Expected<void> {
    if (++seen == 10) return Error{ErrorCode::kUsage, "enough", {}};
    return {};
  };
  auto r = readRunLog(path, v);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "enough");
  EXPECT_EQ(seen, 10);
  std::remove(path.c_str());
}

// ----- malformed logs -----

// The three lines of a small valid log, as the writer writes them.
struct ValidLines {
  std::string header, step, footer;
};

ValidLines validLines() {
  std::ostringstream h, s, f;
  RunLogWriter wh(h), ws(s), wf(f);
  RunLogHeader header = sampleHeader();
  wh.header(header);
  std::mt19937_64 rng(1);
  RunLogStep step = randomStep(rng, 0, 1);
  step.events = {{"drop", 3, 0}};
  step.fsas = {{"FSA", "Start", "GoTo"}};
  step.goal = Vec2{4.5, -1.0};
  step.has_features = true;
  step.density = {0.5, 0.25, 1.0};
  step.distance = {2.5, 0.0, 7.125};
  ws.step(step);
  wf.footer(sampleSummary(1));
  auto chop = [](std::string x) {
    x.pop_back();  // the newline
    return x;
  };
  return {chop(h.str()), chop(s.str()), chop(f.str())};
}

// Replaces the first `from` in `text` by `to` (the case must find it).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// 1-based column of `needle` in `line`.
int colOf(const std::string& line, const std::string& needle) {
  std::size_t at = line.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return static_cast<int>(at) + 1;
}

struct Rejected {
  Error error;
  std::int64_t steps_read = 0;
};

// Reads `text` to the end; the read must fail.
Rejected readToFailure(const std::string& text, const std::string& name, RunLogReaderOptions opt = {}) {
  const std::string path = tempPath(name);
  writeText(path, text);
  Rejected out;
  auto reader = RunLogReader::open(path, opt);
  if (!reader) {
    out.error = reader.error();
  } else {
    RunLogStep s;
    for (;;) {
      auto more = reader->next(s);
      if (!more) {
        out.error = more.error();
        // A failed reader stays failed.
        auto again = reader->next(s);
        EXPECT_FALSE(again.ok());
        break;
      }
      if (!*more) {
        ADD_FAILURE() << name << ": read without error";
        break;
      }
      ++out.steps_read;
    }
  }
  std::remove(path.c_str());
  EXPECT_EQ(out.error.where.file, path);
  return out;
}

void expectRejected(const std::string& text, const std::string& name, int line, int col, const std::string& message) {
  Rejected r = readToFailure(text, name);
  EXPECT_EQ(r.error.code, ErrorCode::kBadInput) << r.error.str();
  EXPECT_EQ(r.error.where.line, line) << name << ": " << r.error.str();
  EXPECT_EQ(r.error.where.col, col) << name << ": " << r.error.str();
  EXPECT_NE(r.error.message.find(message), std::string::npos) << name << ": " << r.error.str();
  EXPECT_NE(r.error.str().find(":" + std::to_string(line) + ":" + std::to_string(col) + ": error: "), std::string::npos)
      << r.error.str();
}

TEST(RunLogReaderMalformed, TheValidLinesRead) {
  ValidLines v = validLines();
  const std::string path = tempPath("valid.jsonl");
  writeText(path, v.header + "\n" + v.step + "\n" + v.step + "\n" + v.footer + "\n");
  auto reader = RunLogReader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().str();
  RunLogStep s;
  int n = 0;
  for (;;) {
    auto more = reader->next(s);
    ASSERT_TRUE(more.ok()) << more.error().str();
    if (!*more) break;
    ++n;
  }
  EXPECT_EQ(n, 2);
  std::remove(path.c_str());
}

TEST(RunLogReaderMalformed, TruncatedLastLineWithoutNewline) {
  ValidLines v = validLines();
  const std::string cut = v.step.substr(0, v.step.size() / 2);
  expectRejected(v.header + "\n" + v.step + "\n" + cut, "cut.jsonl", 3, static_cast<int>(cut.size()) + 1,
                 "no newline");
}

TEST(RunLogReaderMalformed, TruncatedRecordIsInvalidJson) {
  ValidLines v = validLines();
  // Cut inside the "fsa" array, then a newline: the parser fails somewhere on line 3.
  const std::string cut = v.step.substr(0, v.step.find("\"fsa\":[") + 12);
  Rejected r = readToFailure(v.header + "\n" + v.step + "\n" + cut + "\n" + v.footer + "\n", "cutnl.jsonl");
  EXPECT_EQ(r.error.where.line, 3) << r.error.str();
  EXPECT_GE(r.error.where.col, 1);
  EXPECT_LE(r.error.where.col, static_cast<int>(cut.size()) + 1);
  EXPECT_EQ(r.steps_read, 1);
}

// Lines simdjson rejects before it starts iterating (stage 1: an unclosed string, a control or
// non-UTF-8 byte) have no position inside the document: the error names the line, at column 1,
// whether it is the first line or a later one.
TEST(RunLogReaderMalformed, LinesTheParserCannotStartAreErrorsNotCrashes) {
  ValidLines v = validLines();
  expectRejected("{\"bad\n", "unclosed_first.jsonl", 1, 1, "invalid JSON in the line");
  expectRejected(v.header + "\n" + "{\"type\":\"step\",\"x\":\"open\n" + v.footer + "\n", "unclosed_later.jsonl", 2, 1,
                 "invalid JSON in the line");
  expectRejected(v.header + "\n" + "{\"type\":\"st\xff\xfe\"}\n", "not_utf8.jsonl", 2, 1, "invalid JSON in the line");
}

TEST(RunLogReaderMalformed, MissingFooter) {
  ValidLines v = validLines();
  expectRejected(v.header + "\n" + v.step + "\n", "nofooter.jsonl", 3, 1, "without a footer");
  // ...accepted when the caller allows it.
  const std::string path = tempPath("nofooter_ok.jsonl");
  writeText(path, v.header + "\n" + v.step + "\n");
  RunLogReaderOptions opt;
  opt.require_footer = false;
  auto reader = RunLogReader::open(path, opt);
  ASSERT_TRUE(reader.ok());
  RunLogStep s;
  auto a = reader->next(s);
  ASSERT_TRUE(a.ok() && *a);
  auto b = reader->next(s);
  ASSERT_TRUE(b.ok());
  EXPECT_FALSE(*b);
  EXPECT_FALSE(reader->footer().has_value());
  std::remove(path.c_str());
}

TEST(RunLogReaderMalformed, HeaderChecks) {
  ValidLines v = validLines();
  const std::string rest = "\n" + v.footer + "\n";
  std::string bad = replaced(v.header, "\"mforge-runlog\"", "\"other-log\"");
  expectRejected(bad + rest, "schema.jsonl", 1, colOf(bad, "\"other-log\""), "not a run log");
  bad = replaced(v.header, "\"version\":1", "\"version\":2");
  expectRejected(bad + rest, "version.jsonl", 1, colOf(bad, ":2,") + 1, "version 2 is not supported");
  bad = replaced(v.header, "\"dt\":0.1,", "");
  expectRejected(bad + rest, "nodt.jsonl", 1, 1, "without \"dt\"");
  bad = replaced(v.header, "\"dt\":0.1", "\"dt\":\"fast\"");
  expectRejected(bad + rest, "dttype.jsonl", 1, colOf(bad, "\"fast\""), "\"dt\": expected a number");
  expectRejected(v.step + "\n" + v.footer + "\n", "stepfirst.jsonl", 1, 1, "must be the header");
  expectRejected("", "empty.jsonl", 1, 1, "empty file");
  expectRejected(v.header + "\n" + v.header + "\n" + v.footer + "\n", "twoheaders.jsonl", 2, 1, "second header");
}

TEST(RunLogReaderMalformed, StepChecks) {
  ValidLines v = validLines();
  auto log = [&](const std::string& step) { return v.header + "\n" + v.step + "\n" + step + "\n" + v.footer + "\n"; };
  std::string bad = replaced(v.step, "\"step\":0", "\"step\":\"zero\"");
  expectRejected(log(bad), "steptype.jsonl", 3, colOf(bad, "\"zero\""), "\"step\": expected an integer");
  bad = replaced(v.step, "\"halted\":false,", "");
  expectRejected(log(bad), "nohalted.jsonl", 3, 1, "without \"halted\"");
  bad = replaced(v.step, "\"robot\":1", "\"robot\":2");
  expectRejected(log(bad), "robot.jsonl", 3, colOf(bad, ":2,") + 1, "not a robot of the header");
  bad = replaced(v.step, "\"cmd\":[", "\"cmd\":[1,");
  expectRejected(log(bad), "cmd.jsonl", 3, colOf(bad, "[1,"), "expected 2 numbers, got 3");
  bad = replaced(v.step, "\"type\":\"step\"", "\"type\":\"stop\"");
  expectRejected(log(bad), "type.jsonl", 3, colOf(bad, "\"stop\""), "unknown record type");
  bad = replaced(v.step, "{\"type\":\"step\",", "{");
  expectRejected(log(bad), "notype.jsonl", 3, 1, "without a \"type\"");
  expectRejected(log(v.step + " x"), "trailing.jsonl", 3, static_cast<int>(v.step.size()) + 2, "text after its '}'");
  expectRejected(log(""), "emptyline.jsonl", 3, 1, "empty line");
  expectRejected(log("[1,2]"), "array.jsonl", 3, 1, "a record (a JSON object)");
  bad = replaced(v.step, "\"object\":3", "\"object\":-3");
  expectRejected(log(bad), "object.jsonl", 3, colOf(bad, "\"object\":-3") + 9, "out of range");
  // An escaped key is still the key it spells ("\u0074" is "t").
  {
    const std::string escaped = replaced(v.step, "\"t\":", "\"\\u0074\":");
    const std::string path = tempPath("escaped.jsonl");
    writeText(path, v.header + "\n" + escaped + "\n" + v.footer + "\n");
    auto reader = RunLogReader::open(path);
    ASSERT_TRUE(reader.ok()) << reader.error().str();
    RunLogStep s;
    auto more = reader->next(s);
    ASSERT_TRUE(more.ok()) << more.error().str();
    EXPECT_TRUE(*more);
    std::remove(path.c_str());
  }
  // Unknown keys are skipped, wherever they are.
  const std::string extra = replaced(v.step, "\"robot\":1,", "\"robot\":1,\"future\":{\"a\":[1,{\"b\":null}]},");
  Rejected r = readToFailure(log(extra) + v.step + "\n", "extra.jsonl");
  EXPECT_EQ(r.error.where.line, 5) << r.error.str();
  EXPECT_NE(r.error.message.find("after the footer"), std::string::npos) << r.error.str();
  EXPECT_EQ(r.steps_read, 2);
}

// The CBR features (`mforge run --log-features`): the header's settings are checked, and a step's
// arrays must match its region count, on the fast path and the general one alike.
TEST(RunLogReaderMalformed, FeatureChecks) {
  ValidLines v = validLines();
  const std::string features = ",\"features\":{\"regions\":3,\"inflate\":0.25,\"dense_enough\":0.875,\"range\":12.5}";
  ASSERT_NE(v.header.find(features), std::string::npos) << v.header;
  ASSERT_NE(v.step.find("\"features\":{\"density\":[0.5,0.25,1],\"distance\":[2.5,0,7.125]}"), std::string::npos)
      << v.step;
  auto log = [&](const std::string& header, const std::string& step) {
    return header + "\n" + step + "\n" + v.footer + "\n";
  };
  const std::string no_features = replaced(v.header, features, "");
  expectRejected(log(no_features, v.step), "nofeatures.jsonl", 2, colOf(v.step, "{\"density\""),
                 "the header has no \"features\" settings");
  std::string bad = replaced(v.header, "\"regions\":3", "\"regions\":17");
  expectRejected(log(bad, v.step), "regions.jsonl", 1, colOf(bad, "17"), "more than 16");
  bad = replaced(v.header, "\"regions\":3", "\"regions\":0");
  expectRejected(log(bad, v.step), "regions0.jsonl", 1, colOf(bad, "\"regions\":0") + 10, "out of range");
  bad = replaced(v.header, ",\"range\":12.5", "");
  expectRejected(log(bad, v.step), "norange.jsonl", 1, colOf(bad, "{\"regions\""), "needs regions, inflate");
  bad = replaced(v.step, "[0.5,0.25,1]", "[0.5,0.25]");
  expectRejected(log(v.header, bad), "short.jsonl", 2, colOf(bad, "[0.5,0.25]"), "one value per region (3)");
  bad = replaced(v.step, "[2.5,0,7.125]", "[2.5,0,7.125,1]");
  expectRejected(log(v.header, bad), "long.jsonl", 2, colOf(bad, "7.125,1]") + 6, "one value per region (3)");
  bad = replaced(v.step, ",\"distance\":[2.5,0,7.125]", "");
  expectRejected(log(v.header, bad), "nodistance.jsonl", 2, colOf(bad, "{\"density\""), "needs density and distance");
  // A log without features reads as before: no step has them.
  const std::string path = tempPath("without_features.jsonl");
  writeText(path, log(no_features, replaced(v.step, ",\"features\":{\"density\":[0.5,0.25,1],\"distance\":[2.5,0,7.125]}", "")));
  auto reader = RunLogReader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().str();
  EXPECT_FALSE(reader->header().features.has_value());
  RunLogStep s;
  auto more = reader->next(s);
  ASSERT_TRUE(more.ok() && *more) << (more.ok() ? "" : more.error().str());
  EXPECT_FALSE(s.has_features);
  std::remove(path.c_str());
}

TEST(RunLogReaderMalformed, LineLongerThanTheBuffer) {
  ValidLines v = validLines();
  std::string longer = replaced(v.step, "\"robot\":1,", "\"robot\":1,\"pad\":\"" + std::string(5000, 'x') + "\",");
  RunLogReaderOptions opt;
  opt.buffer_bytes = 4096;
  Rejected r = readToFailure(v.header + "\n" + longer + "\n" + v.footer + "\n", "long.jsonl", opt);
  EXPECT_EQ(r.error.where.line, 2) << r.error.str();
  EXPECT_NE(r.error.message.find("longer than 4096 bytes"), std::string::npos) << r.error.str();
}

TEST(RunLogReader, MissingFileIsAnIoError) {
  auto r = RunLogReader::open(tempPath("does_not_exist.jsonl"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  RunLogReaderOptions opt;
  opt.buffer_bytes = 100;
  auto u = RunLogReader::open(tempPath("x.jsonl"), opt);
  ASSERT_FALSE(u.ok());
  EXPECT_EQ(u.error().code, ErrorCode::kUsage);
}

// ----- memory -----

// A field of /proc/self/status in kB, or -1.
long procStatusKb(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
  }
  return -1;
}

TEST(RunLogReader, LargeLogIsStreamedInBoundedMemory) {
  // 100k cycles of two robots with obstacles: 200k step records, well over 50 MB on disk, so a reader
  // that held the file (or the records) would grow far beyond the bound.
  const std::string path = tempPath("large.jsonl");
  const int cycles = 100000;
  {
    std::ofstream out(path, std::ios::binary);
    RunLogWriter w(out, true);
    w.header(sampleHeader());
    std::mt19937_64 rng(9);
    for (int c = 0; c < cycles; ++c) {
      for (int r = 0; r < 2; ++r) w.step(randomStep(rng, c, r));
    }
    w.footer(sampleSummary(cycles));
  }
  std::ifstream size_probe(path, std::ios::binary | std::ios::ate);
  const auto file_bytes = static_cast<long long>(size_probe.tellg());
  ASSERT_GT(file_bytes, 50ll << 20);
  // Reset the peak (VmHWM) to the current RSS where the kernel allows it (Linux >= 4.0).
  { std::ofstream("/proc/self/clear_refs") << "5"; }
  const long before = procStatusKb("VmHWM");
  if (before < 0) GTEST_SKIP() << "no /proc/self/status";
  std::int64_t steps = 0;
  double checksum = 0;
  {
    auto reader = RunLogReader::open(path);
    ASSERT_TRUE(reader.ok()) << reader.error().str();
    RunLogStep s;
    for (;;) {
      auto more = reader->next(s);
      ASSERT_TRUE(more.ok()) << more.error().str();
      if (!*more) break;
      ++steps;
      checksum += s.x + static_cast<double>(s.obstacles.size());
    }
    EXPECT_EQ(reader->bytesRead(), static_cast<std::uint64_t>(file_bytes));
  }
  const long after = procStatusKb("VmHWM");
  RecordProperty("file_bytes", std::to_string(file_bytes));
  RecordProperty("peak_rss_growth_kb", std::to_string(after - before));
  EXPECT_EQ(steps, 2 * cycles);
  EXPECT_TRUE(std::isfinite(checksum));
  // The 1 MiB buffer, the parser's index of one line and a step record: a few MB at most.
  EXPECT_LT(after - before, 4 * 1024) << "peak RSS grew by " << (after - before) << " kB reading " << file_bytes
                                      << " bytes";
  std::remove(path.c_str());
}

// ----- QLEARN decisions ("qlearners" in the header, "q" in steps) -----

// sampleHeader() whose first robot has two QLEARN coordinators (2 actions x 2 triggers, 3 x 0).
RunLogHeader qHeader() {
  RunLogHeader h = sampleHeader();
  RunLogHeader::RobotInfo::QLearnerInfo a;
  a.states = 8;
  a.actions = 2;
  a.triggers = {"AtGoal", "Detect \"x\""};
  a.assemblages = {"GoTo", "Wander"};
  a.alpha = 0.2;
  a.epsilon = 0.3;
  a.alpha_decay = 0.5;
  a.epsilon_decay = 0.9;
  a.gamma = 0.8;
  a.action_timeout = 20;
  RunLogHeader::RobotInfo::QLearnerInfo b = a;
  b.states = 3;
  b.actions = 3;
  b.triggers.clear();
  b.assemblages = {"A", "B", "C"};
  b.action_timeout = 300;
  h.robots[0].qlearners = {a, b};
  return h;
}

// Random decisions of robot 0's learners (robot 1 has none: no "q" key).
RunLogStep qStep(std::mt19937_64& rng, std::int64_t step, int robot) {
  RunLogStep s = randomStep(rng, step, robot);
  if (robot != 0) return s;
  s.has_q = true;
  const int n = static_cast<int>(rng() % 3);
  for (int k = 0; k < n; ++k) {
    const int learner = static_cast<int>(rng() % 2);
    const int states = learner == 0 ? 8 : 3, actions = learner == 0 ? 2 : 3;
    s.q.push_back({learner, static_cast<int>(rng() % states), static_cast<int>(rng() % actions),
                   (rng() % 4 == 0) ? 10.0 : -0.125 * static_cast<double>(rng() % 9), rng() % 5 != 0});
  }
  return s;
}

void expectQEq(const RunLogStep& a, const RunLogStep& b) {
  EXPECT_EQ(a.has_q, b.has_q);
  ASSERT_EQ(a.q.size(), b.q.size());
  for (std::size_t k = 0; k < a.q.size(); ++k) {
    EXPECT_EQ(a.q[k].learner, b.q[k].learner);
    EXPECT_EQ(a.q[k].state, b.q[k].state);
    EXPECT_EQ(a.q[k].action, b.q[k].action);
    EXPECT_EQ(a.q[k].reward, b.q[k].reward);
    EXPECT_EQ(a.q[k].update, b.q[k].update);
  }
}

// A log of qHeader() and `cycles` cycles of qStep() for both robots; returns the steps written.
std::vector<RunLogStep> writeQLog(const std::string& path, int cycles, std::uint64_t seed) {
  std::ofstream out(path, std::ios::binary);
  RunLogWriter w(out);
  w.header(qHeader());
  std::mt19937_64 rng(seed);
  std::vector<RunLogStep> written;
  for (int c = 0; c < cycles; ++c)
    for (int r = 0; r < 2; ++r) {
      written.push_back(qStep(rng, c, r));
      w.step(written.back());
    }
  w.footer(sampleSummary(cycles));
  return written;
}

TEST(RunLogReaderQ, DecisionsAndLearnersReadBackInBothFieldModes) {
  const std::string path = tempPath("q_roundtrip.jsonl");
  const std::vector<RunLogStep> written = writeQLog(path, 400, 7);
  for (RunLogFields fields : {RunLogFields::kAll, RunLogFields::kQLearning}) {
    RunLogReaderOptions opt;
    opt.fields = fields;
    auto reader = RunLogReader::open(path, opt);
    ASSERT_TRUE(reader.ok()) << reader.error().str();
    const RunLogHeader expected = qHeader();
    expectHeaderEq(expected, reader->header());
    const auto& got = reader->header().robots;
    ASSERT_EQ(got[0].qlearners.size(), 2u);
    EXPECT_TRUE(got[1].qlearners.empty());
    for (std::size_t i = 0; i < 2; ++i) {
      const auto& e = expected.robots[0].qlearners[i];
      const auto& g = got[0].qlearners[i];
      EXPECT_EQ(g.states, e.states);
      EXPECT_EQ(g.actions, e.actions);
      EXPECT_EQ(g.triggers, e.triggers);
      EXPECT_EQ(g.assemblages, e.assemblages);
      EXPECT_EQ(g.alpha, e.alpha);
      EXPECT_EQ(g.epsilon, e.epsilon);
      EXPECT_EQ(g.alpha_decay, e.alpha_decay);
      EXPECT_EQ(g.epsilon_decay, e.epsilon_decay);
      EXPECT_EQ(g.gamma, e.gamma);
      EXPECT_EQ(g.action_timeout, e.action_timeout);
    }
    RunLogStep step;
    std::size_t n = 0;
    for (;;) {
      auto more = reader->next(step);
      ASSERT_TRUE(more.ok()) << more.error().str();
      if (!*more) break;
      ASSERT_LT(n, written.size());
      EXPECT_EQ(step.step, written[n].step);
      EXPECT_EQ(step.t, written[n].t);
      EXPECT_EQ(step.robot, written[n].robot);
      expectQEq(written[n], step);
      if (fields == RunLogFields::kAll) expectStepEq(written[n], step, false);
      ++n;
    }
    EXPECT_EQ(n, written.size());
  }
  std::remove(path.c_str());
}

// The writer-shape scan reads "q" too, in both field sets, to the general path's values; a decision
// outside the header's tables leaves the line to the general path, which reports it.
TEST(RunLogReaderQ, TheFastPathReadsDecisionsInBothFieldModes) {
  const std::string path = tempPath("q_fast.jsonl");
  const std::vector<RunLogStep> written = writeQLog(path, 300, 19);
  auto readWith = [&](RunLogFields fields, bool fast, std::int64_t* fast_steps) {
    RunLogReaderOptions opt;
    opt.fields = fields;
    opt.writer_shape_fast_path = fast;
    std::vector<RunLogStep> steps;
    auto reader = RunLogReader::open(path, opt);
    EXPECT_TRUE(reader.ok());
    if (!reader.ok()) return steps;
    RunLogStep step;
    for (;;) {
      auto more = reader->next(step);
      EXPECT_TRUE(more.ok()) << more.error().str();
      if (!more.ok() || !*more) break;
      steps.push_back(step);
    }
    *fast_steps = reader->writerShapeSteps();
    return steps;
  };
  std::int64_t escaped = 0;
  for (const RunLogStep& w : written) {
    bool esc = false;
    for (const auto& f : w.fsas) esc = esc || f.fsa.find_first_of("\"\\") != std::string::npos ||
                                        f.task.find_first_of("\"\\") != std::string::npos;
    for (const auto& t : w.triggers) esc = esc || t.rule.find('"') != std::string::npos;
    escaped += esc ? 1 : 0;
  }
  for (RunLogFields fields : {RunLogFields::kAll, RunLogFields::kQLearning}) {
    std::int64_t fast_n = 0, general_n = 0;
    const auto fast = readWith(fields, true, &fast_n), general = readWith(fields, false, &general_n);
    ASSERT_EQ(fast.size(), written.size());
    ASSERT_EQ(general.size(), written.size());
    EXPECT_EQ(general_n, 0);
    EXPECT_EQ(fast_n, static_cast<std::int64_t>(written.size()) - escaped);
    EXPECT_GT(fast_n, 100);
    for (std::size_t n = 0; n < written.size(); ++n) {
      SCOPED_TRACE(n);
      EXPECT_EQ(fast[n].step, general[n].step);
      EXPECT_EQ(fast[n].t, general[n].t);
      EXPECT_EQ(fast[n].robot, general[n].robot);
      expectQEq(general[n], fast[n]);
      expectQEq(written[n], fast[n]);
    }
  }
  // A decision of a learner robot 0 does not have: both paths give the general path's error.
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("{\"learner\":1,", text.find('\n'));  // in a step, not the header
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 13, "{\"learner\":7,");
  writeText(path, text);
  for (RunLogFields fields : {RunLogFields::kAll, RunLogFields::kQLearning}) {
    std::string errors[2];
    for (int fast = 0; fast < 2; ++fast) {
      RunLogReaderOptions opt;
      opt.fields = fields;
      opt.writer_shape_fast_path = fast == 1;
      auto reader = RunLogReader::open(path, opt);
      ASSERT_TRUE(reader.ok());
      RunLogStep step;
      for (;;) {
        auto more = reader->next(step);
        if (!more.ok()) {
          errors[fast] = more.error().str();
          break;
        }
        if (!*more) break;
      }
    }
    EXPECT_NE(errors[0].find("learner 7 is not a QLEARN coordinator"), std::string::npos) << errors[0];
    EXPECT_EQ(errors[0], errors[1]);
  }
  std::remove(path.c_str());
}

TEST(RunLogReaderQ, LogsWithoutDecisionsReadAsBefore) {
  // The version-1 log of before "q" existed: no "qlearners", no "q"; has_q stays false.
  ValidLines v = validLines();
  const std::string path = tempPath("q_old.jsonl");
  writeText(path, v.header + "\n" + v.step + "\n" + v.footer + "\n");
  auto reader = RunLogReader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().str();
  for (const auto& r : reader->header().robots) EXPECT_TRUE(r.qlearners.empty());
  RunLogStep s;
  s.has_q = true;
  s.q.push_back({});
  auto more = reader->next(s);
  ASSERT_TRUE(more.ok() && *more);
  EXPECT_FALSE(s.has_q);
  EXPECT_TRUE(s.q.empty());
  std::remove(path.c_str());
}

TEST(RunLogReaderQ, BadDecisionsAndLearnersAreRejected) {
  std::ostringstream hs, ss, fs;
  RunLogWriter wh(hs), ws(ss), wf(fs);
  wh.header(qHeader());
  std::mt19937_64 rng(3);
  RunLogStep step = randomStep(rng, 0, 0);
  step.has_q = true;
  step.q = {{0, 5, 1, 10.0, true}};
  ws.step(step);
  wf.footer(sampleSummary(1));
  auto chop = [](std::string x) {
    x.pop_back();
    return x;
  };
  const std::string h = chop(hs.str()), st = chop(ss.str()), f = chop(fs.str());
  auto log = [&](const std::string& header, const std::string& s) { return header + "\n" + s + "\n" + f + "\n"; };
  {  // the valid pair reads
    Rejected ok = readToFailure(log(h, st) + st + "\n", "q_valid.jsonl");
    EXPECT_EQ(ok.steps_read, 1);
    EXPECT_NE(ok.error.message.find("after the footer"), std::string::npos) << ok.error.str();
  }
  std::string bad = replaced(st, "\"learner\":0", "\"learner\":2");
  expectRejected(log(h, bad), "q_learner.jsonl", 2, colOf(bad, "\"q\":[") + 4, "learner 2 is not a QLEARN coordinator");
  bad = replaced(st, "\"state\":5", "\"state\":8");
  expectRejected(log(h, bad), "q_state.jsonl", 2, colOf(bad, "\"q\":[") + 4, "out of range");
  bad = replaced(st, ",\"update\":true", "");
  expectRejected(log(h, bad), "q_update.jsonl", 2, colOf(bad, "\"q\":[") + 5, "needs learner, state, action");
  bad = replaced(st, "\"reward\":10", "\"reward\":\"ten\"");
  expectRejected(log(h, bad), "q_reward.jsonl", 2, colOf(bad, "\"ten\""), "\"reward\": expected a number");
  // Robot 1 has no learner: a decision of it is an error.
  bad = replaced(st, "\"robot\":0", "\"robot\":1");
  expectRejected(log(h, bad), "q_robot.jsonl", 2, colOf(bad, "\"q\":[") + 4, "the header lists 0");
  // Header: sizes that do not fit actions * 2^triggers, rates outside [0, 1], a missing key.
  bad = replaced(h, "\"states\":8", "\"states\":9");
  expectRejected(log(bad, st), "q_size.jsonl", 1, colOf(bad, "{\"learner\":0"), "states = actions * 2^triggers");
  bad = replaced(h, "\"alpha\":0.2", "\"alpha\":1.5");
  expectRejected(log(bad, st), "q_alpha.jsonl", 1, colOf(bad, "1.5"), "not in [0, 1]");
  bad = replaced(h, ",\"action_timeout\":20}", ",\"x\":1}");
  expectRejected(log(bad, st), "q_timeout.jsonl", 1, 1, "without \"action_timeout\"");
}

TEST(RunLogReaderQ, TheQLearningFieldSetStillChecksEveryLine) {
  // kQLearning skips the values of the keys it does not extract, but not the checks that the keys are
  // there and that the line is one well-formed JSON object.
  ValidLines v = validLines();
  RunLogReaderOptions q;
  q.fields = RunLogFields::kQLearning;
  auto log = [&](const std::string& step) { return v.header + "\n" + step + "\n" + v.footer + "\n"; };
  Rejected r = readToFailure(log(replaced(v.step, "\"halted\":false,", "")), "qf_nohalted.jsonl", q);
  EXPECT_EQ(r.error.where.line, 2);
  EXPECT_NE(r.error.message.find("without \"halted\""), std::string::npos) << r.error.str();
  r = readToFailure(log(replaced(v.step, "\"cmd\":[", "\"cmd\":[[")), "qf_unbalanced.jsonl", q);
  EXPECT_EQ(r.error.where.line, 2);
  EXPECT_EQ(r.error.code, ErrorCode::kBadInput) << r.error.str();
  r = readToFailure(log(replaced(v.step, "\"robot\":1", "\"robot\":5")), "qf_robot.jsonl", q);
  EXPECT_NE(r.error.message.find("not a robot of the header"), std::string::npos) << r.error.str();
  // A skipped value of the wrong type is not looked at (that is the point of the field set).
  const std::string path = tempPath("qf_skipped.jsonl");
  writeText(path, log(replaced(v.step, "\"halted\":false", "\"halted\":\"no\"")));
  auto reader = RunLogReader::open(path, q);
  ASSERT_TRUE(reader.ok());
  RunLogStep s;
  auto more = reader->next(s);
  ASSERT_TRUE(more.ok()) << more.error().str();
  EXPECT_TRUE(*more);
  EXPECT_EQ(s.robot, 1);
  std::remove(path.c_str());
}


// ---- the writer-shape fast path (RunLogReaderOptions::writer_shape_fast_path) ----------------------

// Reads `path` to its end with the fast path on or off: every step, then the footer or the error.
struct ReadOutcome {
  std::vector<RunLogStep> steps;
  std::string error;  // empty when the whole log read
  std::int64_t fast_steps = 0;  // steps the writer-shape scan read
};
ReadOutcome readAll(const std::string& path, bool fast) {
  ReadOutcome r;
  RunLogReaderOptions opt;
  opt.writer_shape_fast_path = fast;
  auto reader = RunLogReader::open(path, opt);
  if (!reader) {
    r.error = reader.error().str();
    return r;
  }
  RunLogStep step;
  for (;;) {
    auto more = reader->next(step);
    if (!more) {
      r.error = more.error().str();
      return r;
    }
    if (!*more) {
      r.fast_steps = reader->writerShapeSteps();
      return r;
    }
    r.steps.push_back(step);
  }
}

void expectSameSteps(const ReadOutcome& a, const ReadOutcome& b) {
  EXPECT_EQ(a.error, b.error);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t n = 0; n < a.steps.size(); ++n) {
    SCOPED_TRACE(n);
    RunLogStep sa = a.steps[n], sb = b.steps[n];
    sa.obstacles.clear();
    sb.obstacles.clear();
    expectStepEq(sa, sb, false);
    ASSERT_EQ(a.steps[n].obstacles.size(), b.steps[n].obstacles.size());
    for (std::size_t k = 0; k < a.steps[n].obstacles.size(); ++k) {
      EXPECT_EQ(a.steps[n].obstacles[k].first, b.steps[n].obstacles[k].first);
      EXPECT_EQ(a.steps[n].obstacles[k].second, b.steps[n].obstacles[k].second);
    }
    expectQEq(a.steps[n], b.steps[n]);
  }
}

TEST(RunLogReaderFastPath, ReadsWhatTheGeneralPathReads) {
  // Random records (some with escaped strings, which the fast path leaves to the general one), with
  // and without obstacles, and numbers in exponent form (cmd of 1e-5 m/s and smaller).
  for (bool obstacles : {false, true}) {
    const std::string path = tempPath(std::string("fast_same_") + (obstacles ? "obs" : "plain") + ".jsonl");
    std::vector<RunLogStep> written = writeRandomLog(path, 400, obstacles, 7);
    {
      std::ofstream out(path, std::ios::binary);
      RunLogWriter w(out, obstacles);
      w.header(sampleHeader());
      for (std::size_t n = 0; n < written.size(); ++n) {
        if (n % 3 == 0) written[n].vy = 3.0e-7 * static_cast<double>(n + 1);
        w.step(written[n]);
      }
      w.footer(sampleSummary(400));
    }
    const ReadOutcome fast = readAll(path, true), general = readAll(path, false);
    ASSERT_EQ(fast.error, "");
    ASSERT_EQ(fast.steps.size(), written.size());
    expectSameSteps(fast, general);
    // Every step line without an escape is the writer's shape, triggers, lm and cbr included, and
    // takes the scan; the general path reads none.
    std::ifstream in(path, std::ios::binary);
    std::string line;
    std::int64_t plain = 0, plain_with_parameters = 0;
    while (std::getline(in, line)) {
      if (line.rfind("{\"type\":\"step\"", 0) != 0 || line.find('\\') != std::string::npos) continue;
      ++plain;
      if (line.find("\"lm\":") != std::string::npos && line.find("\"cbr\":") != std::string::npos &&
          line.find("\"triggers\":[[") != std::string::npos)
        ++plain_with_parameters;
    }
    EXPECT_GT(plain_with_parameters, 0);
    EXPECT_EQ(fast.fast_steps, plain);
    EXPECT_EQ(general.fast_steps, 0);
  }
}

TEST(RunLogReaderFastPath, MutatedLinesGiveTheGeneralPathsValuesOrError) {
  // Single-byte changes, deletions and insertions anywhere in a step line: with and without the fast
  // path the reader gives the same steps and the same file:line:col error, so the fast path never
  // accepts a line the general path refuses nor reads one differently.
  const std::string base_path = tempPath("fast_mutation_base.jsonl");
  writeRandomLog(base_path, 6, true, 11);
  std::ifstream in(base_path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t body = text.find('\n') + 1, tail = text.rfind('\n', text.size() - 2) + 1;  // the step lines
  ASSERT_LT(body, tail);
  const std::string alphabet = "0123456789-+.eE\"\\,:[]{} ntrufalsx\x01\x80";
  std::mt19937_64 rng(2026);
  const std::string path = tempPath("fast_mutation.jsonl");
  int accepted = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    std::string t = text;
    const int edits = 1 + static_cast<int>(rng() % 2);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = body + rng() % (tail - body - 1);
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0: t[at] = c; break;
        case 1: t.erase(at, 1); break;
        default: t.insert(at, 1, c); break;
      }
    }
    std::ofstream(path, std::ios::binary) << t;
    const ReadOutcome fast = readAll(path, true), general = readAll(path, false);
    SCOPED_TRACE(trial);
    expectSameSteps(fast, general);
    if (HasFailure()) return;
    accepted += fast.error.empty();
  }
  EXPECT_GT(accepted, 0);  // some mutations (a digit for a digit) keep the log valid
}

// An integer field with more digits than any int64 (fuzzing found the fast path's accumulation
// overflowing, undefined behaviour, before it refused the number): refused on both paths.
TEST(RunLogReaderIntegers, TooManyDigitsAreRefusedOnBothPaths) {
  const std::string base_path = tempPath("long_integer_base.jsonl");
  writeRandomLog(base_path, 1, false, 5);
  std::ifstream in(base_path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("\"step\":", text.find('\n') + 1);
  ASSERT_NE(at, std::string::npos);
  const std::size_t digits = at + 7, end = text.find(',', digits);
  for (const char* n : {"1844674407370955161600", "99999999999999999999"}) {  // beyond int64
    SCOPED_TRACE(n);
    const std::string path = tempPath("long_integer.jsonl");
    std::ofstream(path, std::ios::binary) << text.substr(0, digits) + n + text.substr(end);
    for (bool fast : {true, false}) EXPECT_NE(readAll(path, fast).error, "") << "fast " << fast;
  }
}

// Decimals of 16 to 19 significant digits (the shortest round-trip form of most doubles, e.g. a
// log's poses and CBR features) overflow the exact one-division conversion and take the reader's
// integer quotient: random ones, and decimals within 1e-19 of the midpoint between two neighbouring
// doubles (the hardest to round), must read to std::from_chars' double bit for bit on both paths.
TEST(RunLogReader, LongDecimalsReadToTheCorrectlyRoundedDouble) {
  ValidLines v = validLines();
  std::ostringstream plain;  // a step of the writer's shape (no escapes): the fast path takes it
  RunLogWriter w(plain);
  RunLogStep base;
  base.x = 1.5;
  base.fsas = {{"FSA", "Go", "GoTo"}};
  w.step(base);
  v.step = plain.str().substr(0, plain.str().size() - 1);
  const std::size_t at = v.step.find("\"x\":") + 4, end = v.step.find(',', at);
  ASSERT_LT(at, end);
  std::mt19937_64 rng(77);
  std::vector<std::string> numbers;
  for (int i = 0; i < 3000; ++i) {
    const int total = 16 + static_cast<int>(rng() % 4), int_digits = 1 + static_cast<int>(rng() % 4);
    std::string n = rng() % 2 ? "-" : "";
    for (int k = 0; k < total; ++k) {
      if (k == int_digits) n += '.';
      n += static_cast<char>('0' + (k == 0 && int_digits > 1 ? 1 + rng() % 9 : rng() % 10));
    }
    numbers.push_back(n);
  }
  std::uniform_real_distribution<double> u(1.0, 2000.0);
  for (int i = 0; i < 3000; ++i) {  // near the midpoint of d and the next double up, 19 digits
    const double d = u(rng);
    const long double mid = (static_cast<long double>(d) + std::nextafter(d, 1e308)) / 2;
    char text[64];
    std::snprintf(text, sizeof text, "%.*Lf", 18 - static_cast<int>(std::floor(std::log10(d))), mid);
    numbers.push_back(text);
  }
  std::string log = v.header + "\n";
  for (const std::string& n : numbers) log += v.step.substr(0, at) + n + v.step.substr(end) + "\n";
  log += v.footer + "\n";
  const std::string path = tempPath("long_decimals.jsonl");
  writeText(path, log);
  for (bool fast : {true, false}) {
    SCOPED_TRACE(fast ? "fast path" : "general path");
    const ReadOutcome r = readAll(path, fast);
    ASSERT_EQ(r.error, "");
    ASSERT_EQ(r.steps.size(), numbers.size());
    EXPECT_EQ(r.fast_steps, fast ? static_cast<std::int64_t>(numbers.size()) : 0);
    for (std::size_t i = 0; i < numbers.size(); ++i) {
      double want = 0.0;
      std::from_chars(numbers[i].data(), numbers[i].data() + numbers[i].size(), want);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(r.steps[i].x), std::bit_cast<std::uint64_t>(want)) << numbers[i];
    }
  }
  std::remove(path.c_str());
}

TEST(RunLogReaderObstacles, NumbersOfEveryShapeReadToTheCorrectlyRoundedDouble) {
  // Both reading paths convert the obstacle arrays' numbers with the reader's own decimal conversion
  // (plainDecimal; the general path falls back to from_chars only for other shapes), so comparing the
  // paths cannot check it. Here an independent oracle does: numbers of every length, written into a
  // step line, must read to std::from_chars' double bit for bit, and every shape JSON refuses ("01",
  // "1.", ".5", "+1", ...) must be refused by both paths, though from_chars converts some of them.
  const std::string base_path = tempPath("obstacle_shapes_base.jsonl");
  writeRandomLog(base_path, 1, true, 5);
  std::ifstream in(base_path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t line = text.find('\n') + 1, at = text.find(",\"obstacles\":[", line);
  ASSERT_NE(at, std::string::npos);
  const std::size_t close = text.find("]]}", at);
  ASSERT_NE(close, std::string::npos);
  std::mt19937_64 rng(31);
  auto digits = [&](int n, bool lead_nonzero) {
    std::string d;
    for (int i = 0; i < n; ++i) d += static_cast<char>('0' + (i == 0 && lead_nonzero ? 1 + rng() % 9 : rng() % 10));
    return d;
  };
  std::vector<std::string> numbers;
  for (int int_digits = 1; int_digits <= 9; ++int_digits)
    for (int decimals = 0; decimals <= 9; ++decimals)
      for (int sign = 0; sign < 2; ++sign)
        for (int rep = 0; rep < 3; ++rep) {
          std::string n = sign ? "-" : "";
          n += digits(int_digits, int_digits > 1);
          if (decimals > 0) {
            n += '.';
            n += digits(decimals, false);
          }
          numbers.push_back(n);
        }
  for (const char* odd : {"0", "-0", "0.0", "-0.0001", "0.5", "9999999.9999999", "-1234567.7654321", "12345678.5",
                          "1.12345678", "1e3", "2.5E-2", "00.5", "01", "1.", ".5", "-", "-.5", "1.2.3", "+1"})
    numbers.push_back(odd);
  const std::regex json_number("-?(0|[1-9][0-9]*)(\\.[0-9]+)?([eE][-+]?[0-9]+)?");
  const std::string path = tempPath("obstacle_shapes.jsonl");
  int valid = 0, refused = 0;
  for (const std::string& n : numbers) {
    SCOPED_TRACE(n);
    double expected = 0.0;
    const bool is_number = std::regex_match(n, json_number);
    const auto conv = std::from_chars(n.data(), n.data() + n.size(), expected);
    const bool converts = conv.ec == std::errc() && conv.ptr == n.data() + n.size();
    if (is_number) {
      ASSERT_TRUE(converts);
    }
    // The number as x, y and r of obstacles in the middle of an array, then in its last obstacle
    // (where the line ends a few bytes later).
    for (int place = 0; place < 2; ++place) {
      std::string t = text.substr(0, at);
      t += ",\"obstacles\":[[1.5,2.25,0.5],[";
      for (const std::string& part : {n, std::string(",-3.5,"), n, std::string("],["), n, std::string(","), n})
        t += part;
      t += ",1]";
      if (place == 0) t += ",[4,5.125,6.0625],[-7.5,8,9.75]";
      t += ']';
      t += text.substr(close + 2);
      std::ofstream(path, std::ios::binary) << t;
      for (bool fast : {true, false}) {
        const ReadOutcome got = readAll(path, fast);
        if (!is_number) {
          EXPECT_NE(got.error, "") << "fast " << fast;
          ++refused;
          continue;
        }
        ASSERT_EQ(got.error, "") << "fast " << fast;
        ASSERT_FALSE(got.steps.empty());  // the first step line is the one rewritten
        const auto& obs = got.steps[0].obstacles;
        ASSERT_EQ(obs.size(), place == 0 ? 5u : 3u);
        for (double v : {obs[1].first.x, obs[1].second, obs[2].first.x, obs[2].first.y}) {
          EXPECT_EQ(std::bit_cast<std::uint64_t>(v), std::bit_cast<std::uint64_t>(expected)) << v << " fast " << fast;
        }
        EXPECT_EQ(obs[0].first.y, 2.25);
        EXPECT_EQ(obs[1].first.y, -3.5);
        ++valid;
      }
    }
  }
  EXPECT_GT(valid, 2000);
  EXPECT_EQ(refused, 32);  // "00.5", "01", "1.", ".5", "-", "-.5", "1.2.3", "+1": both places, both paths
}

}  // namespace
}  // namespace mforge::sim
