// The run loop of `mforge run` (run.hpp, docs/sim.md "mforge run").
#include "mforge/sim/run.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <utility>

#include <fmt/format.h>

#include "mforge/runtime/executor.hpp"
#include "mforge/runtime/learned_files.hpp"
#include "mforge/runtime/math.hpp"
#include "mforge/runtime/program.hpp"
#include "mforge/sim/geometry.hpp"
#include "mforge/sim/run_log.hpp"
#include "mforge/support/splitmix.hpp"

namespace mforge::sim {

namespace rt = mforge::runtime;

Expected<void> RunOptions::validate() const {
  auto bad = [](std::string m) { return Error{ErrorCode::kUsage, std::move(m), {}}; };
  if (max_steps < 1 || max_steps > 100'000'000) return bad(fmt::format("--max-steps must be in [1, 1e8], got {}", max_steps));
  if (!std::isfinite(dt) || dt <= 0.0 || dt > 3600.0) return bad(fmt::format("--dt must be in (0, 3600] seconds, got {}", dt));
  if (!std::isfinite(sensor_range) || sensor_range <= 0.0) return bad("--sensor-range must be a positive number");
  if (!std::isfinite(sensor_noise) || sensor_noise < 0.0) return bad("--sensor-noise must be a non-negative number");
  if (start && (!std::isfinite(start->x) || !std::isfinite(start->y))) return bad("--start must be finite");
  if (start_heading_deg && !std::isfinite(*start_heading_deg)) return bad("--start heading must be finite");
  if (lm_max_persistence < 1 || lm_max_persistence > 1000000)
    return bad(fmt::format("--lm-max-persistence must be in [1, 1e6], got {}", lm_max_persistence));
  if (!std::isfinite(q_gamma) || q_gamma < 0.0 || q_gamma > 1.0)
    return bad(fmt::format("--q-gamma must be in [0, 1], got {}", q_gamma));
  if (!cbr.valid()) return bad("the CBR settings are not valid (regions in [1, 16], positive max speed, ...)");
  for (std::size_t i = 0; i < cbr_libraries_in.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (cbr_libraries_in[k].robot == cbr_libraries_in[i].robot)
        return bad(fmt::format("two CBR libraries for robot '{}'", cbr_libraries_in[i].robot));
  return {};
}

std::string robotName(const rt::Mission& mission, std::size_t k) {
  const std::string& name = mission.robots[k].name;
  return name.empty() ? fmt::format("robot{}", k + 1) : name;
}

std::vector<std::string> cbrRobotNames(const rt::Mission& mission, const RunOptions& options) {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < mission.robots.size(); ++k) {
    static const std::vector<rt::CbrCase> kNoCases;  // whether a robot runs CBR does not depend on its cases
    rt::CompileInputs inputs;
    inputs.cbr = options.cbr;
    inputs.cbr_cases = &kNoCases;
    rt::Program program;
    rt::LoadError err;
    if (rt::compile(mission, static_cast<int>(k), inputs, program, err) && program.uses_cbr)
      names.push_back(robotName(mission, k));
  }
  return names;
}

namespace {

constexpr int kMovingIdBase = 1'000'000;  // ids of MOVING objects: kMovingIdBase + index

// MissionLab's console keeps a robot's position in [0.5, W - 0.5] x [0.5, H - 0.5] of the overlay's
// MISSION-AREA (PRIMITIVES.md §9); a world without one does not confine its robots.
constexpr double kAreaInset = 0.5;
Vec2 clampToArea(const World& world, Vec2 p) {
  if (!world.has_area || world.width < 2 * kAreaInset || world.height < 2 * kAreaInset) return p;
  p.x = std::clamp(p.x, kAreaInset, world.width - kAreaInset);
  p.y = std::clamp(p.y, kAreaInset, world.height - kAreaInset);
  return p;
}

// splitmix64 + Box-Muller: portable, seeded Gaussian noise (std::normal_distribution is not portable).
struct Noise {
  SplitMix64 g;
  explicit Noise(std::uint64_t seed) : g(seed ^ 0x9e3779b97f4a7c15ull) {}
  // In (0, 1): the top 53 bits plus half a step, so log(u1) below is finite.
  double uniform() { return (static_cast<double>(g.next() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double gauss() {
    double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * rt::kPi * u2);
  }
};

double soundLevel(const World& world, const std::vector<char>& sounding, Vec2 at) {
  double level = 0.0;
  for (std::size_t i = 0; i < world.sounds.size(); ++i) {
    if (!sounding[i]) continue;
    double dx = world.sounds[i].position.x - at.x, dy = world.sounds[i].position.y - at.y;
    double d2 = dx * dx + dy * dy;
    level += world.sounds[i].level / (d2 > 1.0 ? d2 : 1.0);
  }
  return level;
}

static_assert(std::tuple_size<decltype(RunLogStep::CbrParams::outputs)>::value == rt::kCbrOutputs);

// The run log's trigger values and learned parameters of this cycle (docs/formats/runlog.md): every
// rule the step evaluated, learning momentum's values in effect (`lm`, taken before the step: its end
// of cycle changes them), and the CBR case and the outputs it posted.

void logTriggersAndParameters(const rt::Executor& ex, const rt::LmState* lm, RunLogStep& rec) {
  const rt::Program& p = ex.program();
  for (const rt::FsaEntry& fe : p.fsas) {
    for (int si = fe.first_state; si < fe.first_state + fe.num_states; ++si) {
      const rt::StateEntry& st = p.states[static_cast<std::size_t>(si)];
      for (int ri = st.first_rule; ri < st.first_rule + st.num_rules; ++ri) {
        const int value = ex.lastRuleValue(ri);
        if (value < 0) continue;
        const rt::RuleEntry& rule = p.rules[static_cast<std::size_t>(ri)];
        rec.triggers.push_back({fmt::format("{}{}{}->{}", fe.name, fe.name.empty() ? "" : ":", st.name,
                                            p.states[static_cast<std::size_t>(rule.to)].name),
                                rule.trigger_name, value == 1});
      }
    }
  }
  if (lm) {
    rec.lm = RunLogStep::LmParams{lm->values.goal_gain, lm->values.obstacle_gain, lm->values.wander_gain,
                                  lm->values.sphere,    lm->values.persistence,
                                  lm->updates > 0 ? rt::toString(lm->situation) : "none"};
  }
  if (p.uses_cbr && ex.cbr().currentCase() >= 0) {
    RunLogStep::CbrParams c;
    c.case_id = ex.cbr().library()[static_cast<std::size_t>(ex.cbr().currentCase())].id;
    for (int k = 0; k < rt::kCbrOutputs; ++k) c.outputs[static_cast<std::size_t>(k)] = ex.cbrOutputs()[k];
    rec.cbr = c;
  }
}

struct Robot {
  std::string name;
  rt::Program program;
  std::unique_ptr<rt::Executor> ex;
  std::unique_ptr<rt::SensorFrame> frame;
  rt::Pose pose;
  std::set<std::pair<int, int>> visited;  // (fsa, state index)
  std::vector<int> last_state;             // per FSA, -1 when not started
  bool in_collision = false;
  std::vector<std::uint64_t> q_queries, q_updates;  // per QLEARN learner: counts after the last cycle
  int carrying = -1;                       // object id
  WorldObject carried;
  RobotResult result;
  SenseMemory sense;                       // the obstacles it sensed last cycle (for the next search)
};

// The goal of the state FSA `fsa` of `p` is in, when its behavior is a COOP with a goal schema.
std::optional<Vec2> currentGoal(const rt::Program& p, int fsa) {
  if (fsa < 0) return std::nullopt;
  for (int depth = 0; depth < 8; ++depth) {
    const rt::FsaEntry& f = p.fsas[static_cast<std::size_t>(fsa)];
    const rt::StateEntry& st = p.states[static_cast<std::size_t>(f.current)];
    if (st.behavior < 0) return std::nullopt;
    const rt::Behavior& b = p.behaviors[static_cast<std::size_t>(st.behavior)];
    if (b.kind == rt::BehaviorKind::kSubFsa) {
      fsa = b.sub_fsa;
      if (fsa < 0) return std::nullopt;
      continue;
    }
    if (b.kind != rt::BehaviorKind::kCoop && b.kind != rt::BehaviorKind::kCbr) return std::nullopt;
    for (int i = 0; i < b.num_schemas; ++i) {
      const rt::SchemaNode& s = p.schemas[static_cast<std::size_t>(b.first_schema + i)];
      if (s.kind == rt::SchemaKind::kMoveToGoal || s.kind == rt::SchemaKind::kMoveToGoalRadius)
        return Vec2{s.goal.x, s.goal.y};
    }
    return std::nullopt;
  }
  return std::nullopt;
}

// The learners of `ex` start from the saved tables of robot `robot` (QLEARN, docs/formats/qtable.md).
Expected<void> loadQTables(rt::Executor& ex, const std::string& robot, const std::vector<QTable>& tables) {
  for (const QTable& t : tables) {
    if (t.robot != robot) continue;
    if (t.learner < 0 || t.learner >= ex.numQLearners())
      return Error{ErrorCode::kBadInput,
                   fmt::format("Q-table for robot '{}' learner {}: the robot has {} QLEARN coordinator(s)", robot,
                               t.learner, ex.numQLearners()), {}};
    const rt::QLearnEntry& q = ex.qLearner(t.learner);
    if (t.states != q.num_states || t.actions != q.num_actions)
      return Error{ErrorCode::kBadInput,
                   fmt::format("Q-table for robot '{}' learner {} is {}x{}; the mission's is {} states x {} actions",
                               robot, t.learner, t.states, t.actions, q.num_states, q.num_actions), {}};
    if (!ex.setQTable(t.learner, t.q.data(), static_cast<int>(t.q.size()), t.alpha, t.epsilon))
      return Error{ErrorCode::kBadInput,
                   fmt::format("Q-table for robot '{}' learner {}: values must be finite and alpha, epsilon in [0, 1]",
                               robot, t.learner), {}};
  }
  return {};
}

void saveQTables(const rt::Executor& ex, const std::string& robot, double gamma, const std::vector<QTable>& in,
                 std::vector<QTable>& out) {
  const rt::Program& p = ex.program();
  for (int i = 0; i < ex.numQLearners(); ++i) {
    const rt::QLearnEntry& q = ex.qLearner(i);
    QTable t;
    t.robot = robot;
    t.learner = i;
    t.states = q.num_states;
    t.actions = q.num_actions;
    for (int k = 0; k < q.num_triggers; ++k) t.triggers.push_back(p.qlearn_trigger_names[static_cast<std::size_t>(q.first_trigger + k)]);
    for (int k = 0; k < q.num_actions; ++k) t.assemblages.push_back(p.qlearn_action_names[static_cast<std::size_t>(q.first_action + k)]);
    t.alpha = q.alpha;
    t.epsilon = q.epsilon;
    t.gamma = gamma;
    t.runs = 1;
    for (const QTable& prev : in)
      if (prev.robot == robot && prev.learner == i) t.runs = prev.runs + 1;
    const double* v = ex.qValues(i);
    t.q.assign(v, v + static_cast<std::ptrdiff_t>(q.num_states) * q.num_actions);
    out.push_back(std::move(t));
  }
}

}  // namespace

Expected<RunSummary> runMission(const rt::Mission& mission, const World& world, const RunOptions& opt,
                                RunLogWriter* log) {
  if (auto v = opt.validate(); !v) return v.error();
  if (mission.robots.empty())
    return Error{ErrorCode::kBadInput, "the mission has no robot to run", {}};

  // The world as it changes: static objects (ids = their index in world.objects) can be picked up.
  World live = world;
  // Its obstacles never change: one grid for every cycle's sensing and collision test (the same
  // results as scanning them all).
  const ObstacleIndex obstacle_index(live);
  std::vector<int> live_ids;
  for (std::size_t i = 0; i < world.objects.size(); ++i) live_ids.push_back(static_cast<int>(i));

  Vec2 base = opt.start ? *opt.start : world.startPosition();
  double heading0 = opt.start_heading_deg ? *opt.start_heading_deg : world.startHeadingRad() * rt::kRadToDeg;

  std::vector<Robot> robots(mission.robots.size());
  RunLogHeader header;
  header.mission = opt.mission_path;
  header.world = world.path;
  header.seed = opt.seed;
  header.dt = opt.dt;
  header.max_steps = opt.max_steps;
  header.sensor_range = opt.sensor_range;
  header.sensor_noise = opt.sensor_noise;
  if (log) header.features = log->features();
  for (std::size_t k = 0; k < robots.size(); ++k) {
    Robot& r = robots[k];
    rt::LoadError err;
    rt::CompileInputs inputs;
    r.name = robotName(mission, k);
    inputs.cbr_cases = opt.cbr_cases ? &*opt.cbr_cases : nullptr;
    inputs.cbr_case_names = &opt.cbr_case_names;
    for (const RobotCases& c : opt.cbr_libraries_in)
      if (c.robot == r.name) {
        inputs.cbr_cases = &c.cases;
        inputs.cbr_case_names = &c.names;
      }
    inputs.cbr = opt.cbr;
    if (!rt::compile(mission, static_cast<int>(k), inputs, r.program, err))
      return Error{ErrorCode::kBadInput, err.message, SourceLocation{mission.robots[k].where.file,
                                                                     mission.robots[k].where.line,
                                                                     mission.robots[k].where.col}};
    r.ex = std::make_unique<rt::Executor>();
    rt::ExecutorConfig cfg;
    cfg.seed = opt.seed + static_cast<std::uint64_t>(k) * 0x9e3779b97f4a7c15ull;
    cfg.max_sensor_age = std::max(1.0, 2.0 * opt.dt);
    cfg.lm.strategy = opt.lm_strategy;
    cfg.lm.max_persistence = opt.lm_max_persistence;
    cfg.q_gamma = opt.q_gamma;
    if (!r.ex->init(r.program, cfg)) return Error{ErrorCode::kInternal, "executor rejected its configuration", {}};
    if (opt.record_io) opt.record_io->robot(static_cast<int>(k), r.name, cfg);
    if (auto q = loadQTables(*r.ex, r.name, opt.qtables_in); !q) return q.error();
    r.frame = std::make_unique<rt::SensorFrame>();
    r.pose = rt::Pose{base.x + static_cast<double>(k), base.y, heading0};
    r.last_state.assign(r.program.fsas.size(), -1);
    r.result.name = r.name;
    for (const rt::FsaEntry& f : r.program.fsas) r.result.states_total += f.num_states;
    r.result.trajectory.label = r.name;
    RunLogHeader::RobotInfo info;
    info.name = r.name;
    info.start = Vec2{r.pose.x, r.pose.y};
    info.heading_deg = r.pose.heading_deg;
    info.max_vel = r.program.drive.max_vel;
    for (const rt::FsaEntry& f : r.program.fsas) info.fsas.push_back(f.name);
    info.states_total = r.result.states_total;
    for (int i = 0; i < r.ex->numQLearners(); ++i) {
      const rt::QLearnEntry& q = r.ex->qLearner(i);
      RunLogHeader::RobotInfo::QLearnerInfo qi;
      qi.states = q.num_states;
      qi.actions = q.num_actions;
      for (int t = 0; t < q.num_triggers; ++t)
        qi.triggers.push_back(r.program.qlearn_trigger_names[static_cast<std::size_t>(q.first_trigger + t)]);
      for (int a = 0; a < q.num_actions; ++a)
        qi.assemblages.push_back(r.program.qlearn_action_names[static_cast<std::size_t>(q.first_action + a)]);
      qi.alpha = q.alpha;  // after --qtable: the rates this run learns with
      qi.epsilon = q.epsilon;
      qi.alpha_decay = q.alpha_decay;
      qi.epsilon_decay = q.epsilon_decay;
      qi.gamma = opt.q_gamma;
      qi.action_timeout = q.action_timeout;
      info.qlearners.push_back(std::move(qi));
      r.q_queries.push_back(q.queries);
      r.q_updates.push_back(q.updates);
    }
    header.robots.push_back(std::move(info));
  }
  if (log) log->header(header);

  Noise noise(opt.seed);
  Noise sound_draws(opt.seed ^ 0x736f756e64ull);  // its own stream: sound sources never shift sensor noise
  std::vector<char> sounding(world.sounds.size(), 0);
  RunSummary sum;
  rt::Command cmd;
  std::int64_t step = 0;
  bool all_done = false;
  for (; step < opt.max_steps && !all_done; ++step) {
    double t = static_cast<double>(step) * opt.dt;
    all_done = true;
    // Which sources sound this cycle: one draw per source and cycle, the same for every robot.
    for (std::size_t i = 0; i < world.sounds.size(); ++i)
      sounding[i] = sound_draws.uniform() < world.sounds[i].probability ? 1 : 0;
    for (std::size_t k = 0; k < robots.size(); ++k) {
      Robot& r = robots[k];
      rt::SensorFrame& f = *r.frame;
      f.time = t;
      f.has_pose = true;
      f.pose_time = t;
      f.pose = r.pose;
      Pose sp{Vec2{r.pose.x, r.pose.y}, r.pose.heading_deg * rt::kDegToRad};
      rt::Vec2 me(r.pose.x, r.pose.y);
      // rt::worldToEgo(me + offset, me, heading) with the rotation's cosine and sine computed once per
      // cycle (the same values).
      const double ego_c = rt::cosDeg(-r.pose.heading_deg), ego_s = rt::sinDeg(-r.pose.heading_deg);
      auto ego = [&](Vec2 offset) {
        const rt::Vec2 v = (me + rt::Vec2(offset.x, offset.y)) - me;
        rt::Vec2 e(v.x * ego_c - v.y * ego_s, v.x * ego_s + v.y * ego_c);
        if (opt.sensor_noise > 0.0) {
          e.x += opt.sensor_noise * noise.gauss();
          e.y += opt.sensor_noise * noise.gauss();
        }
        return e;
      };
      // Obstacles and walls (wall hits as r = 0.1 points, docs/runtime.md), nearest first.
      f.has_obstacles = true;
      f.obstacles_time = t;
      f.num_obstacles = 0;
      for (const Sensed& s : senseObstacles(live, obstacle_index, sp, opt.sensor_range, rt::kMaxObstacles, &r.sense)) {
        if (f.num_obstacles == rt::kMaxObstacles) break;
        f.obstacles[f.num_obstacles++] =
            rt::Obstacle{ego(s.offset), s.kind == Sensed::Kind::kWall ? 0.1 : s.radius};
      }
      // Objects: static ones still in the world, moving ones at time t, and the other robots.
      f.has_objects = true;
      f.objects_time = t;
      f.num_objects = 0;
      for (const Sensed& s : senseObjects(live, sp, opt.sensor_range, ~0u, t, rt::kMaxObjects)) {
        if (f.num_objects == rt::kMaxObjects) break;
        rt::PerceivedObject o;
        if (s.kind == Sensed::Kind::kMoving) {
          o.id = kMovingIdBase + s.index;
        } else {
          o.id = live_ids[static_cast<std::size_t>(s.index)];
          o.movable = live.objects[static_cast<std::size_t>(s.index)].mobility == Mobility::kMovable;
        }
        o.class_bits = s.class_bits == 0 ? static_cast<std::uint32_t>(rt::kClassUnlisted) : s.class_bits;
        o.center = ego(s.offset);
        o.radius = s.radius;
        f.objects[f.num_objects++] = o;
      }

      // The microphone (when the world has sound sources or the program listens): the summed level
      // of this cycle's sounding sources, each level / max(1, d^2).
      f.has_sound = !world.sounds.empty() || r.program.uses_sound;
      f.sound_time = t;
      f.sound_level = soundLevel(world, sounding, Vec2{r.pose.x, r.pose.y});

      // Learning momentum's values in effect this cycle (its end of cycle, inside step, updates them).
      const bool lm_in_effect = log && r.program.uses_lm && r.ex->learningMomentum().started;
      const rt::LmState lm_before = lm_in_effect ? r.ex->learningMomentum() : rt::LmState();
      r.ex->step(f, cmd);
      if (opt.record_io) opt.record_io->cycle(static_cast<int>(k), f, cmd, r.ex->completed());
      if (cmd.safe_stop) ++r.result.safe_stops;

      // State bookkeeping: visited (fsa, state) pairs, transitions, trajectory marks.
      const rt::Program& p = r.ex->program();
      RunLogStep rec;
      if (r.result.trajectory.points.empty()) r.result.trajectory.points.push_back(Vec2{r.pose.x, r.pose.y});
      for (std::size_t fi = 0; fi < p.fsas.size(); ++fi) {
        const rt::FsaEntry& fe = p.fsas[fi];
        if (!fe.started) continue;
        r.visited.insert({static_cast<int>(fi), fe.current});
        const std::string& sname = p.states[static_cast<std::size_t>(fe.current)].name;
        if (r.last_state[fi] != fe.current) {
          if (r.last_state[fi] >= 0)
            rec.transitions.push_back(fmt::format("{}{}{}->{}", fe.name, fe.name.empty() ? "" : ":",
                                                  p.states[static_cast<std::size_t>(r.last_state[fi])].name, sname));
          const std::string& lbl = p.states[static_cast<std::size_t>(fe.current)].label;
          r.result.trajectory.marks.push_back(
              {r.result.trajectory.points.size() - 1, lbl.empty() ? sname : lbl});
          r.last_state[fi] = fe.current;
        }
        if (log)
          rec.fsas.push_back({fe.name, sname, p.states[static_cast<std::size_t>(fe.current)].assemblage});
      }

      // Events: pick up (the object leaves the world and travels with the robot), drop (placed at the robot).
      for (int e = 0; e < cmd.num_events; ++e) {
        const rt::Event& ev = cmd.events[e];
        if (ev.kind == rt::EventKind::kPickUp && r.carrying < 0) {
          for (std::size_t i = 0; i < live_ids.size(); ++i) {
            if (live_ids[i] != ev.object_id || live.objects[i].mobility != Mobility::kMovable) continue;
            r.carrying = live_ids[i];
            r.carried = live.objects[i];
            live.objects.erase(live.objects.begin() + static_cast<std::ptrdiff_t>(i));
            live_ids.erase(live_ids.begin() + static_cast<std::ptrdiff_t>(i));
            ++r.result.picked_up;
            break;
          }
        } else if (ev.kind == rt::EventKind::kDrop && r.carrying >= 0) {
          r.carried.center = Vec2{r.pose.x, r.pose.y};
          live.objects.push_back(r.carried);
          live_ids.push_back(r.carrying);
          r.carrying = -1;
          ++r.result.dropped;
        }
      }

      if (log) {
        rec.step = step;
        rec.t = t;
        rec.robot = static_cast<int>(k);
        rec.x = r.pose.x;
        rec.y = r.pose.y;
        rec.heading_deg = r.pose.heading_deg;
        rec.goal = currentGoal(p, p.root_fsa);
        rec.vx = cmd.velocity.x;
        rec.vy = cmd.velocity.y;
        rec.safe_stop = cmd.safe_stop;
        rec.safe_stop_reason = rt::toString(cmd.reason);
        rec.halted = cmd.halted;
        for (int e = 0; e < cmd.num_events; ++e)
          rec.events.push_back({rt::toString(cmd.events[e].kind),
                                cmd.events[e].object_id == rt::kNoId ? -1 : cmd.events[e].object_id,
                                cmd.events[e].code});
        logTriggersAndParameters(*r.ex, lm_in_effect ? &lm_before : nullptr, rec);
        rec.num_obstacles = f.num_obstacles;
        rec.num_objects = f.num_objects;
        rec.has_q = r.ex->numQLearners() > 0;
      }
      // QLEARN decisions of this cycle: a learner decided when its query count moved (at most once
      // per cycle); its last decision is then (prev_state, prev_action, prev_reward).
      for (int i = 0; i < r.ex->numQLearners(); ++i) {
        const rt::QLearnEntry& q = r.ex->qLearner(i);
        const auto li = static_cast<std::size_t>(i);
        if (log && q.queries != r.q_queries[li])
          rec.q.push_back({i, q.prev_state, q.prev_action, q.prev_reward, q.updates != r.q_updates[li]});
        r.q_queries[li] = q.queries;
        r.q_updates[li] = q.updates;
      }
      if (log) {
        if (log->logObstacles())
          for (int i = 0; i < f.num_obstacles; ++i)
            rec.obstacles.push_back({Vec2{f.obstacles[i].center.x, f.obstacles[i].center.y}, f.obstacles[i].radius});
        if (log->features() && rec.goal) logStepFeatures(*log->features(), f.obstacles, f.num_obstacles, rec);
      }

      // Motion: holonomic point facing its direction of travel (MISSIONLAB.md §9).
      rt::Vec2 d = rt::rotateDeg(cmd.velocity, r.pose.heading_deg) * opt.dt;
      double len = rt::norm(d);
      if (len > 0.0) {
        Vec2 from{r.pose.x, r.pose.y};
        Vec2 to = clampToArea(world, Vec2{r.pose.x + d.x, r.pose.y + d.y});
        r.pose.x = to.x;
        r.pose.y = to.y;
        r.pose.heading_deg = rt::atan2Deg(d.y, d.x);
        r.result.distance += rt::norm(rt::Vec2(to.x - from.x, to.y - from.y));
      }
      bool hit = collides(live, obstacle_index, Vec2{r.pose.x, r.pose.y}, kRobotRadius);
      if (hit && !r.in_collision) ++r.result.collisions;
      if (hit) ++r.result.collision_steps;
      r.in_collision = hit;
      r.result.trajectory.points.push_back(Vec2{r.pose.x, r.pose.y});
      ++r.result.steps;

      if (log) {
        rec.collisions = r.result.collisions;
        rec.in_collision = hit;
        rec.carrying = r.carrying;
        log->step(rec);
      }
      if (!r.ex->completed()) all_done = false;
    }
  }

  sum.steps = step;
  sum.sim_time = static_cast<double>(step) * opt.dt;
  sum.completed = all_done;
  for (Robot& r : robots) {
    const rt::Program& p = r.ex->program();
    r.result.completed = r.ex->completed();
    r.result.halted = r.ex->halted();
    r.result.states_visited = static_cast<int>(r.visited.size());
    for (std::size_t fi = 0; fi < p.fsas.size(); ++fi) {
      const rt::FsaEntry& fe = p.fsas[fi];
      const rt::StateEntry& st = p.states[static_cast<std::size_t>(fe.current)];
      r.result.fsas.push_back({fe.name, fe.started ? st.name : std::string(), fe.started && st.terminal()});
    }
    if (p.root_fsa >= 0) r.result.final_state = r.ex->currentStateName(p.root_fsa);
    sum.distance += r.result.distance;
    sum.collisions += r.result.collisions;
    sum.states_visited += r.result.states_visited;
    sum.states_total += r.result.states_total;
    // Carried objects are drawn where the robot ended.
    if (r.carrying >= 0) {
      r.carried.center = Vec2{r.pose.x, r.pose.y};
      live.objects.push_back(r.carried);
    }
    sum.robots.push_back(std::move(r.result));
    r.ex->endRun();  // per run: alpha *= alphaDecay, epsilon *= randomDecay
    saveQTables(*r.ex, r.name, opt.q_gamma, opt.qtables_in, sum.qtables);
    if (opt.cbr.learn && r.program.uses_cbr) {
      RobotCases learned{r.name, r.ex->cbr().library(), {}};
      for (std::size_t k = 0; k < learned.cases.size(); ++k) learned.names.push_back(rt::cbrCaseName(*r.ex, k));
      sum.cbr_libraries.push_back(std::move(learned));
    }
  }
  sum.final_world = std::move(live);
  if (log) log->footer(sum);
  return sum;
}

}  // namespace mforge::sim
