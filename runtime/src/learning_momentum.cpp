// Learning momentum: MissionLab's end-of-cycle adjustment of GoTo_LM's gains (learning_momentum.hpp).
#include "mforge/runtime/learning_momentum.hpp"

#include "mforge/runtime/primitives.hpp"

namespace mforge::runtime {

const char* toString(LmSituation s) {
  switch (s) {
    case LmSituation::kNoMovement: return "no_movement";
    case LmSituation::kProgress: return "progress";
    case LmSituation::kNoProgressWithObstacles: return "no_progress_with_obstacles";
    case LmSituation::kNoProgressWithoutObstacles: return "no_progress_without_obstacles";
  }
  return "?";
}

const char* toString(LmStrategy s) { return s == LmStrategy::kSqueezing ? "squeeze" : "balloon"; }

LmDeltaTable lmDeltaTable(LmStrategy strategy) {
  // Rows: situations; columns: goal gain, obstacle gain, wander gain, sphere, persistence.
  LmDeltaTable t = {{
      {{-0.1, 0.0}, {-0.1, 0.0}, {0.1, 0.5}, {-0.5, 0.0}, {0.0, 1.0}},   // NO_MOVEMENT
      {{0.5, 1.0}, {-0.1, 0.0}, {-0.1, 0.0}, {-0.5, 0.0}, {-1.0, 0.0}},  // PROGRESS
      {{-0.1, 0.0}, {0.1, 0.5}, {0.0, 0.5}, {0.0, 0.5}, {0.0, 1.0}},     // NO_PROGRESS_WITH_OBSTACLES
      {{0.0, 0.3}, {-0.1, 0.0}, {-0.2, 0.0}, {0.0, 0.5}, {-1.0, 0.0}},   // NO_PROGRESS_WITHOUT_OBSTACLES
  }};
  if (strategy == LmStrategy::kSqueezing)
    t.d[static_cast<int>(LmSituation::kNoProgressWithObstacles)][kLmSphere] = LmRange{-0.5, 0.0};
  return t;
}

namespace {
double clampTo(double v, double lo, double hi) {
  if (v < lo) v = lo;  // lower bound first, then upper: MissionLab's order when lo > hi
  if (v > hi) v = hi;
  return v;
}
}  // namespace

void lmApplyBounds(LmValues& v, int max_persistence) {
  v.goal_gain = clampTo(v.goal_gain, 0.5, 2.0);
  v.wander_gain = clampTo(v.wander_gain, 0.01, 5.0);
  v.obstacle_gain = clampTo(v.obstacle_gain, v.goal_gain + v.wander_gain, 5.0);
  v.sphere = clampTo(v.sphere, 0.1, 5.0);
  if (v.persistence < 1) v.persistence = 1;
  if (v.persistence > max_persistence) v.persistence = max_persistence;
}

LmSituation lmClassify(double avg_motion, double avg_motion_to_goal, double avg_obstacles) {
  if (avg_motion < 0.02) return LmSituation::kNoMovement;
  if (avg_motion_to_goal / avg_motion > 0.025) return LmSituation::kProgress;
  if (avg_obstacles >= 1.5) return LmSituation::kNoProgressWithObstacles;
  return LmSituation::kNoProgressWithoutObstacles;
}

int lmAffectingObstacles(double sphere, double margin, const Obstacle* obs, int n, double range) {
  int count = 0;
  for (int i = 0; i < n; ++i) {
    if (!prim::obstacleInRange(obs[i], range)) continue;
    if (prim::avoidMagnitude(mlLength(obs[i].center), obs[i].radius + margin, sphere) != 0.0) ++count;
  }
  return count;
}

double lmUniform(Pcg32& rng, double lo, double hi) {
  double u = static_cast<double>(rng.next()) * (1.0 / 4294967296.0);  // [0, 1)
  return lo + (hi - lo) * u;
}

int lmUniformInt(Pcg32& rng, int lo, int hi) {
  std::uint32_t span = static_cast<std::uint32_t>(hi - lo) + 1u;
  return lo + static_cast<int>(rng.next() % span);
}

namespace {

// The averages over the ring, oldest slot first (MissionLab's UpdateHistory): mean step, mean decrease
// of the goal distance over the 4 consecutive pairs, and obstacle count / 5. Clears the obstacle slots.
void assess(LmState& st) {
  double motion = 0.0, to_goal = 0.0, obstacles = 0.0;
  for (int k = 0; k < kLmWindow; ++k) {
    int i = (st.offset + 1 + k) % kLmWindow;  // oldest .. newest (= offset)
    motion += st.step[i];
    if (k + 1 < kLmWindow) to_goal += st.goal_distance[i] - st.goal_distance[(i + 1) % kLmWindow];
    obstacles += static_cast<double>(st.obstacles[i]);
    st.obstacles[i] = 0;
  }
  st.avg_motion = motion / kLmWindow;
  st.avg_motion_to_goal = to_goal / (kLmWindow - 1);
  st.avg_obstacles = obstacles / kLmWindow;
  st.situation = lmClassify(st.avg_motion, st.avg_motion_to_goal, st.avg_obstacles);
}

}  // namespace

void lmEndOfCycle(LmState& st, const LmConfig& cfg, const LmDeltaTable& table, Vec2 pos, Pcg32& rng) {
  if (!st.started) {
    // The first end of cycle writes the initial values (replacing GoTo_LM's CDL initial values).
    st.started = true;
    st.values = LmValues();
    st.last_pos = pos;
  }
  st.step[st.offset] = norm(pos - st.last_pos);
  st.last_pos = pos;
  if (st.count == kLmInterval) {
    assess(st);
    const LmRange* d = table.d[static_cast<int>(st.situation)];
    LmValues& v = st.values;
    // Draw order as MissionLab: goal, object, noise gains; then sphere; then persistence.
    v.goal_gain += lmUniform(rng, d[kLmGoalGain].lo, d[kLmGoalGain].hi);
    v.obstacle_gain += lmUniform(rng, d[kLmObstacleGain].lo, d[kLmObstacleGain].hi);
    v.wander_gain += lmUniform(rng, d[kLmWanderGain].lo, d[kLmWanderGain].hi);
    v.sphere += lmUniform(rng, d[kLmSphere].lo, d[kLmSphere].hi);
    v.persistence += lmUniformInt(rng, static_cast<int>(d[kLmPersistence].lo), static_cast<int>(d[kLmPersistence].hi));
    lmApplyBounds(v, cfg.max_persistence);
    ++st.updates;
    ++st.situation_counts[static_cast<int>(st.situation)];
    st.count = 0;
  }
  ++st.count;
  st.offset = (st.offset + 1) % kLmWindow;
}

}  // namespace mforge::runtime
