#include "mforge/runtime/executor.hpp"

#include <cmath>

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
  past_ = prim::PastGrid();
  if (program_.uses_past_grid) {
    past_cells_.assign(300u * 300u, 0u);
    past_.cells = past_cells_.data();
    past_.size = 300;
    past_.scale = 10.0;
  }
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
  if (halted_) return true;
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
  command.velocity = u;
  frame_ = nullptr;
  command_ = nullptr;
}

void Executor::resetBehavior(int bi) {
  const Behavior& b = program_.behaviors[static_cast<std::size_t>(bi)];
  for (int i = 0; i < b.num_schemas; ++i) program_.schemas[static_cast<std::size_t>(b.first_schema + i)].fresh = true;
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
    const RuleEntry& re = program_.rules[static_cast<std::size_t>(s.first_rule + r)];
    bool fired = evalTrigger(re.trigger);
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
        sum += v * n.weight;
      }
      return sum;
    }
    case BehaviorKind::kSubFsa: return runFsa(b.sub_fsa);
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
    case SchemaKind::kMoveToGoal: return prim::moveTo(true, worldToEgo(n.goal, pos, heading));
    case SchemaKind::kMoveToGoalRadius: return prim::moveToGoal(worldToEgo(n.goal, pos, heading), n.a);
    case SchemaKind::kMoveToObject: {
      int c = prim::closestObject(fr.objects, fr.num_objects, n.range, n.classes, n.remove_these);
      if (c < 0) return Vec2();
      return prim::moveTo(true, prim::objectLocation(fr.objects[c]));
    }
    case SchemaKind::kAvoidObstacles: return prim::avoidObstacles(n.a, n.b, fr.obstacles, fr.num_obstacles, n.range);
    case SchemaKind::kSwirlObstacles: return prim::swirlObstacles(n.a, n.b, fr.obstacles, fr.num_obstacles, n.range);
    case SchemaKind::kAvoidObjects:
      return prim::avoidObjects(n.a, n.b, fr.objects, fr.num_objects, n.range, n.classes, n.remove_these);
    case SchemaKind::kNoise:
      if (fresh) n.noise.reset();
      return prim::noise(n.noise, n.persistence, heading, rng_);
    case SchemaKind::kMoveToFreeSpace: return prim::moveToFreeSpace(n.a, fr.obstacles, fr.num_obstacles, n.range);
    case SchemaKind::kMoveAhead: return prim::moveAhead(heading, n.a);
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

}  // namespace mforge::runtime
