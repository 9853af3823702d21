#include "mforge/runtime/executor.hpp"

#include <cmath>

#include "mforge/runtime/qlearn.hpp"

namespace mforge::runtime {

bool Executor::init(const Program& program, const ExecutorConfig& config) {
  program_ = program;
  bool ok = config.valid();
  config_ = ok ? config : ExecutorConfig();
  rng_.reseed(config.seed);
  log_ = Log();
  cycle_ = 0;
  have_time_ = false;
  last_time_ = 0.0;
  halted_ = false;
  safe_stop_ = SafeStopReason::kNone;
  for (FsaEntry& f : program_.fsas) { f.started = false; f.entered = false; f.current = f.start; f.last_out = Vec2(); }
  for (SchemaNode& s : program_.schemas) s.fresh = true;
  for (TriggerNode& t : program_.triggers) {
    t.wait = prim::WaitState();
    t.moved = prim::MovedDistanceState();
    t.progress.reset();
    t.evaluations = 0;
  }
  rule_cycle_.assign(program_.rules.size(), 0u);
  rule_value_.assign(program_.rules.size(), 0u);
  past_ = prim::PastGrid();
  if (program_.uses_past_grid) {
    past_cells_.assign(300u * 300u, 0u);
    past_.cells = past_cells_.data();
    past_.size = 300;
    past_.scale = 10.0;
  }
  lm_ = LmState();
  for (double& v : cbr_board_) v = 0.0;  // every CBR gain reads 0 until the first case is applied
  if (program_.uses_cbr) cbr_.init(program_.cbr, program_.cbr_cases, config_.seed);
  episode_done_ = false;
  lm_table_ = lmDeltaTable(config_.lm.strategy);
  for (std::size_t i = 0; i < program_.qlearners.size(); ++i) resetQLearn(static_cast<int>(i));
  // Q tables start in U[1, 2) (MissionLab), drawn once per run from the seeded generator.
  qInitTable(program_.q_values.data(), static_cast<int>(program_.q_values.size()), rng_);
  return ok;
}

int Executor::currentState(int fsa) const {
  if (fsa < 0 || fsa >= numFsas()) return -1;
  return program_.fsas[static_cast<std::size_t>(fsa)].current;
}

const char* Executor::currentStateName(int fsa) const {
  int s = currentState(fsa);
  return s < 0 ? "" : program_.states[static_cast<std::size_t>(s)].name.c_str();
}

const char* Executor::currentTask(int fsa) const {
  int s = currentState(fsa);
  return s < 0 ? "" : program_.states[static_cast<std::size_t>(s)].assemblage.c_str();
}

bool Executor::completed() const {
  if (halted_ || episode_done_) return true;
  auto terminal = [&](int fi) {
    const FsaEntry& f = program_.fsas[static_cast<std::size_t>(fi)];
    return f.started && program_.states[static_cast<std::size_t>(f.current)].terminal();
  };
  // Each FSA the robot runs (wheels, camera) must have reached a terminal state (MISSIONLAB.md §5).
  if (program_.root_fsa < 0 || !terminal(program_.root_fsa)) return false;
  return program_.pantilt_fsa < 0 || terminal(program_.pantilt_fsa);
}

SafeStopReason Executor::validate(const SensorFrame& f, int& bad) const {
  bad = -1;
  if (!isFinite(f.time) || (have_time_ && !(f.time > last_time_))) return SafeStopReason::kBadClock;
  auto stale = [&](double t) { return !isFinite(t) || t > f.time || f.time - t > config_.max_sensor_age; };
  if (!f.has_pose) return SafeStopReason::kPoseMissing;
  const double kAbsurd = 1e9;
  if (!isFinite(f.pose.x) || !isFinite(f.pose.y) || !isFinite(f.pose.heading_deg) || std::fabs(f.pose.x) > kAbsurd ||
      std::fabs(f.pose.y) > kAbsurd || std::fabs(f.pose.heading_deg) > kAbsurd)
    return SafeStopReason::kPoseBad;
  if (stale(f.pose_time)) return SafeStopReason::kStale;
  if (program_.uses_obstacles) {
    if (!f.has_obstacles) return SafeStopReason::kObstaclesMissing;
    if (f.num_obstacles < 0 || f.num_obstacles > kMaxObstacles) return SafeStopReason::kObstacleBad;
    if (stale(f.obstacles_time)) return SafeStopReason::kStale;
    for (int i = 0; i < f.num_obstacles; ++i) {
      const Obstacle& o = f.obstacles[i];
      if (!isFinite(o.center) || !isFinite(o.radius) || o.radius < 0.0 || std::fabs(o.center.x) > kAbsurd ||
          std::fabs(o.center.y) > kAbsurd || o.radius > kAbsurd) {
        bad = i;
        return SafeStopReason::kObstacleBad;
      }
    }
  }
  if (program_.uses_objects) {
    if (!f.has_objects) return SafeStopReason::kObjectsMissing;
    if (f.num_objects < 0 || f.num_objects > kMaxObjects) return SafeStopReason::kObjectBad;
    if (stale(f.objects_time)) return SafeStopReason::kStale;
    for (int i = 0; i < f.num_objects; ++i) {
      const PerceivedObject& o = f.objects[i];
      if (!isFinite(o.center) || !isFinite(o.radius) || o.radius < 0.0 || std::fabs(o.center.x) > kAbsurd ||
          std::fabs(o.center.y) > kAbsurd || o.radius > kAbsurd) {
        bad = i;
        return SafeStopReason::kObjectBad;
      }
    }
  }
  if (program_.uses_sound) {
    if (!f.has_sound) return SafeStopReason::kSoundMissing;
    if (!isFinite(f.sound_level) || f.sound_level < 0.0 || f.sound_level > kAbsurd) return SafeStopReason::kSoundBad;
    if (stale(f.sound_time)) return SafeStopReason::kStale;
  }
  return SafeStopReason::kNone;
}

void Executor::addEvent(EventKind kind, int object_id, int code) {
  if (!command_ || command_->num_events >= kMaxEvents) return;
  Event& e = command_->events[command_->num_events++];
  e.kind = kind;
  e.object_id = object_id;
  e.code = code;
}

void Executor::runCycle(RobotIo& io, SensorFrame& scratch, Command& command) {
  if (!io.readSensors(scratch)) {
    scratch.has_pose = false;
  }
  step(scratch, command);
  io.writeCommand(command);
}

void Executor::step(const SensorFrame& frame, Command& command) {
  command.velocity = Vec2();
  command.safe_stop = false;
  command.reason = SafeStopReason::kNone;
  command.halted = false;
  command.pantilt_valid = false;
  command.pan_deg = 0.0;
  command.tilt_deg = 0.0;
  command.num_events = 0;
  ++cycle_;
  if (halted_) { command.halted = true; return; }

  int bad = -1;
  SafeStopReason reason = validate(frame, bad);
  if (reason != SafeStopReason::kNone) {
    command.safe_stop = true;
    command.reason = reason;
    if (safe_stop_ != reason) {
      LogEntry e;
      e.kind = LogKind::kSafeStop;
      e.cycle = cycle_;
      e.time = frame.time;
      e.reason = reason;
      e.index = bad;
      log_.push(e);
      command_ = &command;
      addEvent(EventKind::kSafeStop, kNoId, static_cast<int>(reason));
      command_ = nullptr;
    }
    safe_stop_ = reason;
    // A clock that went backwards keeps the last good time so recovery needs a newer frame.
    if (reason != SafeStopReason::kBadClock && isFinite(frame.time) && (!have_time_ || frame.time > last_time_)) {
      last_time_ = frame.time;
      have_time_ = true;
    }
    return;
  }
  if (safe_stop_ != SafeStopReason::kNone) {
    LogEntry e;
    e.kind = LogKind::kRecovered;
    e.cycle = cycle_;
    e.time = frame.time;
    e.reason = safe_stop_;
    log_.push(e);
    safe_stop_ = SafeStopReason::kNone;
  }
  last_time_ = frame.time;
  have_time_ = true;

  frame_ = &frame;
  command_ = &command;
  Vec2 v;
  if (program_.root_fsa >= 0) v = runFsa(program_.root_fsa);
  else if (program_.root_behavior >= 0) v = runBehavior(program_.root_behavior);
  const DriveConfig& d = program_.drive;
  Vec2 u = prim::drive(v, d.max_vel, d.base_vel, d.cautious_vel, d.cautious_mode, d.spin_variant);
  if (!isFinite(u) || norm(u) > d.max_vel) {
    u = Vec2();
    command.safe_stop = true;
    command.reason = SafeStopReason::kCommandNotFinite;
    LogEntry e;
    e.kind = LogKind::kSafeStop;
    e.cycle = cycle_;
    e.time = frame.time;
    e.reason = SafeStopReason::kCommandNotFinite;
    log_.push(e);
  }
  if (program_.has_pantilt && !halted_) {
    Vec2 look;
    if (program_.pantilt_fsa >= 0) look = runFsa(program_.pantilt_fsa);
    else if (program_.pantilt_behavior >= 0) look = runBehavior(program_.pantilt_behavior);
    // PANTILT: only when x != 0, pan = atan(y / x) and tilt = atan(z / x), in whole degrees.
    if (look.x != 0.0 && isFinite(look)) {
      command.pantilt_valid = true;
      command.pan_deg = std::floor(atan2Deg(look.y / look.x, 1.0) + 0.5);
      command.tilt_deg = 0.0;
    }
  }
  if (halted_) { u = Vec2(); command.halted = true; command.pantilt_valid = false; }
  // MissionLab's robot-global learning-momentum routine runs at the end of every (running) cycle.
  if (program_.uses_lm && !halted_) lmEndOfCycle(lm_, config_.lm, lm_table_, Vec2(frame.pose.x, frame.pose.y), rng_);
  command.velocity = u;
  frame_ = nullptr;
  command_ = nullptr;
}

void Executor::resetBehavior(int bi) {
  const Behavior& b = program_.behaviors[static_cast<std::size_t>(bi)];
  for (int i = 0; i < b.num_schemas; ++i) program_.schemas[static_cast<std::size_t>(b.first_schema + i)].fresh = true;
  if (b.kind == BehaviorKind::kQLearn) resetQLearn(b.qlearn);
  if (b.kind == BehaviorKind::kSubFsa) {
    FsaEntry& sub = program_.fsas[static_cast<std::size_t>(b.sub_fsa)];
    sub.started = false;  // restarts at Start (its first cycle outputs 0, as any FSA's)
    sub.entered = false;
    sub.current = sub.start;
  }
}

void Executor::enterState(int fi, int si) {
  FsaEntry& f = program_.fsas[static_cast<std::size_t>(fi)];
  f.current = si;
  const StateEntry& s = program_.states[static_cast<std::size_t>(si)];
  // The state's nodes regain scope: their headers re-run (lazily, on their next evaluation, so WAIT and
  // MOVED_DISTANCE start from the frame of the state's first cycle).
  if (s.behavior >= 0) resetBehavior(s.behavior);
  for (int r = 0; r < s.num_rules; ++r) {
    const RuleEntry& re = program_.rules[static_cast<std::size_t>(s.first_rule + r)];
    for (int k = 0; k < re.num_nodes; ++k) {
      TriggerNode& t = program_.triggers[static_cast<std::size_t>(re.first_node + k)];
      t.wait = prim::WaitState();
      t.moved = prim::MovedDistanceState();
      t.progress.reset();
    }
  }
}

int Executor::lastRuleValue(int rule) const {
  if (rule < 0 || static_cast<std::size_t>(rule) >= rule_cycle_.size()) return -1;
  const std::size_t r = static_cast<std::size_t>(rule);
  return cycle_ > 0 && rule_cycle_[r] == cycle_ ? static_cast<int>(rule_value_[r]) : -1;
}

Vec2 Executor::runFsa(int fi) {
  FsaEntry& f = program_.fsas[static_cast<std::size_t>(fi)];
  if (!f.started) {
    // MissionLab's first FSA cycle: nothing has been requested yet; output 0, no transition.
    f.started = true;
    f.entered = false;
    f.last_out = Vec2();
    enterState(fi, f.start);
    return Vec2();
  }
  int cur = f.current;
  const StateEntry& s = program_.states[static_cast<std::size_t>(cur)];
  Vec2 member = s.behavior >= 0 ? runBehavior(s.behavior) : Vec2();
  if (halted_) return Vec2();
  Vec2 out = f.entered ? f.last_out : member;  // a state's entry cycle repeats the previous vector
  // Every trigger of the current state runs each cycle (they are all requested); the first true one in
  // file order wins.
  int target = -1;
  for (int r = 0; r < s.num_rules; ++r) {
    const std::size_t ri = static_cast<std::size_t>(s.first_rule + r);
    const RuleEntry& re = program_.rules[ri];
    bool fired = evalTrigger(re.trigger);
    rule_cycle_[ri] = cycle_;
    rule_value_[ri] = fired ? 1u : 0u;
    if (fired && target < 0) target = re.to;
  }
  f.entered = false;
  f.last_out = out;
  if (target >= 0) {
    LogEntry e;
    e.kind = LogKind::kTransition;
    e.cycle = cycle_;
    e.time = frame_->time;
    e.fsa = fi;
    e.from = cur;
    e.to = target;
    log_.push(e);
    enterState(fi, target);
    FsaEntry& f2 = program_.fsas[static_cast<std::size_t>(fi)];
    f2.entered = true;
    f2.transitions++;
  }
  return out;
}

Vec2 Executor::runBehavior(int bi) {
  const Behavior& b = program_.behaviors[static_cast<std::size_t>(bi)];
  const SensorFrame& fr = *frame_;
  switch (b.kind) {
    case BehaviorKind::kCoop: {
      Vec2 sum;
      for (int i = 0; i < b.num_schemas; ++i) {
        SchemaNode& n = program_.schemas[static_cast<std::size_t>(b.first_schema + i)];
        Vec2 v = runSchema(n);  // every member runs, weight 0 or not
        double w = n.weight;
        if (lm_.started) {      // GoTo_LM's gains, once the LM routine has written them
          if (n.lm == LmBinding::kGoal) w = lm_.values.goal_gain;
          else if (n.lm == LmBinding::kObstacle) w = lm_.values.obstacle_gain;
          else if (n.lm == LmBinding::kWander) w = lm_.values.wander_gain;
        }
        sum += v * w;
      }
      return sum;
    }
    case BehaviorKind::kSubFsa: return runFsa(b.sub_fsa);
    case BehaviorKind::kQLearn: return runQLearn(b.qlearn);
    case BehaviorKind::kCbr: return runCbr(bi);
    case BehaviorKind::kResetWorld: episode_done_ = true; return Vec2();  // MissionLab restarts the robots here
    case BehaviorKind::kHalt: {
      if (!halted_) {
        halted_ = true;
        addEvent(EventKind::kHalt, kNoId, 0);
        LogEntry e;
        e.kind = LogKind::kHalt;
        e.cycle = cycle_;
        e.time = fr.time;
        log_.push(e);
      }
      return Vec2();
    }
    case BehaviorKind::kTerminateMission: addEvent(EventKind::kTerminateMission, kNoId, 0); return Vec2();
    case BehaviorKind::kPickUp:
    case BehaviorKind::kDrop: {
      int c = prim::closestObject(fr.objects, fr.num_objects, b.range, b.classes, false);
      if (c >= 0)
        addEvent(b.kind == BehaviorKind::kPickUp ? EventKind::kPickUp : EventKind::kDrop, fr.objects[c].id, 0);
      return Vec2();
    }
  }
  return Vec2();
}

Vec2 Executor::runSchema(SchemaNode& n) {
  const SensorFrame& fr = *frame_;
  Vec2 pos(fr.pose.x, fr.pose.y);
  double heading = fr.pose.heading_deg;
  bool fresh = n.fresh;
  n.fresh = false;
  switch (n.kind) {
    case SchemaKind::kMoveToGoal: {
      Vec2 goal = worldToEgo(n.goal, pos, heading);
      if (program_.uses_lm) lm_.noteGoalDistance(norm(goal));  // MOVE_TO feeds the LM history
      return prim::moveTo(true, goal);
    }
    case SchemaKind::kMoveToGoalRadius: return prim::moveToGoal(worldToEgo(n.goal, pos, heading), n.a);
    case SchemaKind::kMoveToObject: {
      int c = prim::closestObject(fr.objects, fr.num_objects, n.range, n.classes, n.remove_these);
      Vec2 goal = c < 0 ? Vec2() : prim::objectLocation(fr.objects[c]);
      if (program_.uses_lm) lm_.noteGoalDistance(norm(goal));
      if (c < 0) return Vec2();
      return prim::moveTo(true, goal);
    }
    case SchemaKind::kAvoidObstacles: {
      double sphere = n.lm == LmBinding::kObstacle && lm_.started ? lm_.values.sphere : n.a;
      if (program_.uses_lm)  // AVOID_OBSTACLES counts the obstacles it is repelled by
        lm_.noteAffectingObstacles(lmAffectingObstacles(sphere, n.b, fr.obstacles, fr.num_obstacles, n.range));
      return prim::avoidObstacles(sphere, n.b, fr.obstacles, fr.num_obstacles, n.range);
    }
    case SchemaKind::kSwirlObstacles: return prim::swirlObstacles(n.a, n.b, fr.obstacles, fr.num_obstacles, n.range);
    case SchemaKind::kAvoidObjects:
      return prim::avoidObjects(n.a, n.b, fr.objects, fr.num_objects, n.range, n.classes, n.remove_these);
    case SchemaKind::kNoise:
      if (fresh) n.noise.reset();
      return prim::noise(n.noise, n.lm == LmBinding::kWander && lm_.started ? lm_.values.persistence : n.persistence,
                         heading, rng_);
    case SchemaKind::kMoveToFreeSpace: return prim::moveToFreeSpace(n.a, fr.obstacles, fr.num_obstacles, n.range);
    case SchemaKind::kMoveAhead: return prim::moveAhead(heading, n.a);
    case SchemaKind::kBiasVector: {
      // HeadRelUnitV: the unit vector at atan2(YComp, XComp) in the frame whose x axis points to the goal.
      Vec2 to_goal = n.goal - pos;
      return rotateDeg(Vec2(1.0, 0.0), atan2Deg(to_goal.y, to_goal.x) + atan2Deg(n.b, n.a) - heading);
    }
    case SchemaKind::kIntercept: {
      // The assumed robot speed is what DRIVE makes of this node's unit vector at its COOP weight.
      if (fresh) n.intercept.reset();
      int c = prim::closestObject(fr.objects, fr.num_objects, n.range, n.classes, n.remove_these);
      double speed = program_.drive.base_vel * n.weight;
      if (speed > program_.drive.max_vel) speed = program_.drive.max_vel;
      return prim::intercept(n.intercept, c >= 0, c >= 0 ? fr.objects[c].id : -1,
                             c >= 0 ? fr.objects[c].center : Vec2(), pos, heading, fr.objects_time, speed, n.a);
    }
    case SchemaKind::kAvoidPast:
      if (!past_.cells) return Vec2();
      return prim::avoidPast(past_, n.persistence, n.mark, fr.pose);
  }
  return Vec2();
}

bool Executor::evalTrigger(int ti) {
  TriggerNode& t = program_.triggers[static_cast<std::size_t>(ti)];
  ++t.evaluations;
  const SensorFrame& fr = *frame_;
  Vec2 pos(fr.pose.x, fr.pose.y);
  switch (t.kind) {
    case TriggerKind::kConstant: return t.value;
    case TriggerKind::kAtGoal: return prim::isAtGoal(true, worldToEgo(t.goal, pos, fr.pose.heading_deg), t.a);
    case TriggerKind::kIsAnObject:
      return prim::closestObject(fr.objects, fr.num_objects, t.range, t.classes, t.remove_these) >= 0;
    case TriggerKind::kNear: {
      int c = prim::closestObject(fr.objects, fr.num_objects, t.range, t.classes, t.remove_these);
      return prim::isAtGoal(c >= 0, c >= 0 ? prim::objectLocation(fr.objects[c]) : Vec2(), t.a);
    }
    case TriggerKind::kWait: return prim::wait(t.wait, fr.time, t.a);
    case TriggerKind::kMovedDistance: return prim::movedDistance(t.moved, pos, t.a);
    case TriggerKind::kNotProgressing: return prim::isNotProgressing(t.progress, pos, t.goal, t.a);
    case TriggerKind::kDetectSound: return fr.sound_level > t.a;
    case TriggerKind::kNot: return !evalTrigger(t.left);
    case TriggerKind::kAnd: {
      bool a = evalTrigger(t.left);
      bool b = evalTrigger(t.right);  // both children run every cycle (no short circuit)
      return a && b;
    }
    case TriggerKind::kOr: {
      bool a = evalTrigger(t.left);
      bool b = evalTrigger(t.right);
      return a || b;
    }
  }
  return false;
}

// ---- CBR (cbr.hpp, docs/runtime.md "CBR") ---------------------------------------------------------

// CBRAgent(CBRGetCase(goal), COOP): the COOP's DATABASE nodes read what CBRGetCase posted on the previous
// cycle (MissionLab runs them in parallel; all 0 before the first case), then the controller runs.
Vec2 Executor::runCbr(int bi) {
  const Behavior& b = program_.behaviors[static_cast<std::size_t>(bi)];
  const SensorFrame& fr = *frame_;
  const double* o = cbr_board_;
  Vec2 sum;
  for (int i = 0; i < b.num_schemas; ++i) {
    SchemaNode& n = program_.schemas[static_cast<std::size_t>(b.first_schema + i)];
    double w = n.weight;
    switch (n.cbr) {
      case CbrBinding::kNone: break;
      case CbrBinding::kGoal: w = o[kCbrMoveToGoalGain]; break;
      case CbrBinding::kObstacle: w = o[kCbrObstacleGain]; n.a = o[kCbrObstacleSphere]; break;
      case CbrBinding::kSphere: n.a = o[kCbrObstacleSphere]; break;
      case CbrBinding::kNoise: w = o[kCbrNoiseGain]; n.persistence = static_cast<int>(o[kCbrNoisePersistence]); break;
      case CbrBinding::kBias: w = o[kCbrBiasGain]; n.a = o[kCbrBiasX]; n.b = o[kCbrBiasY]; break;
    }
    sum += runSchema(n) * w;  // every member runs, weight 0 or not
  }
  Vec2 pos(fr.pose.x, fr.pose.y);
  cbr_.step(pos, worldToEgo(b.cbr_goal, pos, fr.pose.heading_deg), fr.obstacles, fr.num_obstacles, b.cbr_range,
            cbr_board_);
  return sum;
}

// ---- QLEARN (ALGORITHMS.md §4, docs/runtime.md "QLEARN") ----------------------------------------

void Executor::resetQLearn(int li) {
  QLearnEntry& q = program_.qlearners[static_cast<std::size_t>(li)];
  // The coordinator gains scope: a new episode of decisions (the table itself persists).
  q.started = false;
  q.action = -1;
  q.prev_state = q.prev_action = -1;
  q.prev_reward = 0.0;
  q.last_bits = 0;
  q.since_query = 0;
  for (int k = 0; k < q.num_trigger_nodes; ++k) {
    TriggerNode& t = program_.triggers[static_cast<std::size_t>(q.first_trigger_node + k)];
    t.wait = prim::WaitState();
    t.moved = prim::MovedDistanceState();
    t.progress.reset();
  }
}

Vec2 Executor::runQLearn(int li) {
  QLearnEntry& q = program_.qlearners[static_cast<std::size_t>(li)];
  const int actions = q.num_actions;
  // Every trigger input runs each cycle; bit i is input i.
  std::uint32_t bits = 0;
  for (int t = 0; t < q.num_triggers; ++t)
    if (evalTrigger(program_.qlearn_triggers[static_cast<std::size_t>(q.first_trigger + t)])) bits |= 1u << t;
  int state = qState(q.action < 0 ? 0 : q.action, actions, bits);
  const QReinforcer* rs = program_.reinforcers.data() + q.first_reinforcer;
  // Queried on its first cycle, when the bitmask changes, when the running action is rewarded in this
  // state, and after ActionTimeout cycles without a query.
  bool query = !q.started || bits != q.last_bits || static_cast<double>(q.since_query) >= q.action_timeout ||
               qReward(rs, q.num_reinforcers, state, q.action) != 0.0;
  if (query) {
    double* table = program_.q_values.data() + q.first_q;
    if (q.prev_state >= 0) {
      qWatkinsUpdate(table, actions, q.prev_state, q.prev_action, q.prev_reward, state, q.alpha, config_.q_gamma);
      ++q.updates;
    }
    int a = qChoose(table + state * actions, actions, q.epsilon, rng_);
    q.prev_state = state;
    q.prev_action = a;
    q.prev_reward = qReward(rs, q.num_reinforcers, state, a);
    q.total_reward += q.prev_reward;
    if (a != q.action) resetBehavior(program_.qlearn_actions[static_cast<std::size_t>(q.first_action + a)]);
    q.action = a;
    q.since_query = 0;
    q.started = true;
    ++q.queries;
  }
  q.last_bits = bits;
  ++q.since_query;
  return runBehavior(program_.qlearn_actions[static_cast<std::size_t>(q.first_action + q.action)]);
}

const double* Executor::qValues(int i) const {
  return program_.q_values.data() + program_.qlearners[static_cast<std::size_t>(i)].first_q;
}

bool Executor::setQTable(int i, const double* values, int count, double alpha, double epsilon) {
  if (i < 0 || i >= numQLearners() || !values) return false;
  QLearnEntry& q = program_.qlearners[static_cast<std::size_t>(i)];
  if (count != q.num_states * q.num_actions) return false;
  if (!isFinite(alpha) || alpha < 0.0 || alpha > 1.0 || !isFinite(epsilon) || epsilon < 0.0 || epsilon > 1.0)
    return false;
  for (int k = 0; k < count; ++k)
    if (!isFinite(values[k])) return false;
  for (int k = 0; k < count; ++k) program_.q_values[static_cast<std::size_t>(q.first_q + k)] = values[k];
  q.alpha = alpha;
  q.epsilon = epsilon;
  return true;
}

void Executor::endRun() {
  for (QLearnEntry& q : program_.qlearners) {
    q.alpha *= q.alpha_decay;
    q.epsilon *= q.epsilon_decay;
  }
}

}  // namespace mforge::runtime
