// MissionLab's primitives (PRIMITIVES.md §2-§7), as plain functions over the perceived data plus the
// small state structs of the stateful ones. No allocation; all vectors egocentric unless noted.
#pragma once

#include <cstdint>

#include "mforge/runtime/math.hpp"
#include "mforge/runtime/rng.hpp"
#include "mforge/runtime/robot_io.hpp"

namespace mforge::runtime::prim {

// ---- perception ------------------------------------------------------------------------------

// DETECT_OBSTACLES(range): a circle is in range when its centre distance is <= r + range.
inline bool obstacleInRange(const Obstacle& o, double range) { return norm(o.center) <= o.radius + range; }

// Edge distance of a circle object from the robot's centre: max(0, |c| - r).
inline double edgeDistance(const PerceivedObject& o) {
  double d = norm(o.center) - o.radius;
  return d > 0.0 ? d : 0.0;
}

// DETECT_OBJECTS(range) + FILTER_OBJECTS_BY_CLASS(remove_these, classes).
inline bool objectSelected(const PerceivedObject& o, double range, std::uint32_t classes, bool remove_these) {
  if (edgeDistance(o) > range) return false;
  bool matches = (o.class_bits & classes) != 0;
  return matches != remove_these;
}

// CLOSEST_OBJECT over the selected objects: index of the smallest edge distance (first wins a tie),
// or -1 when none is selected.
inline int closestObject(const PerceivedObject* objs, int n, double range, std::uint32_t classes, bool remove_these) {
  int best = -1;
  double best_d = 0.0;
  for (int i = 0; i < n; ++i) {
    if (!objectSelected(objs[i], range, classes, remove_these)) continue;
    double d = edgeDistance(objs[i]);
    if (best < 0 || d < best_d) { best = i; best_d = d; }
  }
  return best;
}

// OBJECT_LOCATION: the rim point toward the robot, (0, 0) when the robot is inside the circle.
inline Vec2 objectLocation(const PerceivedObject& o) {
  double d = norm(o.center);
  if (d <= o.radius || d == 0.0) return Vec2();
  return o.center * ((d - o.radius) / d);
}

// ---- motor schemas ---------------------------------------------------------------------------

// MOVE_TO(have_a_goal, goal): unit vector toward the goal, 0 unless have_a_goal and |goal| > ~0.003.
inline Vec2 moveTo(bool have_a_goal, Vec2 goal) {
  if (!have_a_goal) return Vec2();
  return mlUnit(goal);
}

// MOVE_TO_GOAL(goal, success_radius): unit(goal) if |goal| > success_radius, else 0.
inline Vec2 moveToGoal(Vec2 goal, double success_radius) {
  if (mlLength(goal) > success_radius) return mlUnit(goal);
  return Vec2();
}

// AVOID_OBSTACLES magnitude for one obstacle at helper-distance d with R = r + margin.
inline double avoidMagnitude(double d, double big_r, double sphere) {
  if (d <= big_r) return kGtInfinity;
  if (sphere > 0.0 && d <= big_r + sphere) return (sphere - (d - big_r)) / sphere;
  return 0.0;
}

// AVOID_OBSTACLES(sphere, safety_margin, readings within range): sum of m * unit(-c), not normalised.
// An obstacle at the robot's centre (d < 1e-5) pushes along -y (its centre's y is taken as 1).
inline Vec2 avoidObstacles(double sphere, double margin, const Obstacle* obs, int n, double range) {
  Vec2 out;
  for (int i = 0; i < n; ++i) {
    if (!obstacleInRange(obs[i], range)) continue;
    Vec2 c = obs[i].center;
    double d = mlLength(c);
    if (d < kEpsZero) c.y = 1.0;
    double m = avoidMagnitude(d, obs[i].radius + margin, sphere);
    if (m != 0.0) out += mlUnit(-c) * m;
  }
  return out;
}

// SWIRL_STATIC_OBSTACLES(sphere, safety_margin, goal (ignored, as in MissionLab), readings).
inline Vec2 swirlObstacles(double sphere, double margin, const Obstacle* obs, int n, double range) {
  Vec2 out;
  for (int i = 0; i < n; ++i) {
    if (!obstacleInRange(obs[i], range)) continue;
    Vec2 c = obs[i].center;
    double d = mlLength(c);
    double big_r = obs[i].radius + margin;
    double m = avoidMagnitude(d, big_r, sphere);
    if (m == 0.0) continue;
    Vec2 a = d < kEpsZero ? Vec2(0.0, 1.0) : mlUnit(-c);
    if (d > big_r) {
      // Tangential: counter-clockwise when angle(a) < 0 (obstacle on the left), clockwise otherwise.
      if (atan2Deg(a.y, a.x) < 0.0) a = Vec2(-a.y, a.x);
      else a = Vec2(a.y, -a.x);
    }
    out += a * m;
  }
  return out;
}

// AVOID_OBJECTS(sphere, margin, objects): minus the sum of contributions toward each closest point;
// the margin is measured from the object's edge; a robot inside a circle is pushed straight ahead.
inline Vec2 avoidObjects(double sphere, double margin, const PerceivedObject* objs, int n, double range,
                         std::uint32_t classes, bool remove_these) {
  Vec2 sum;
  for (int i = 0; i < n; ++i) {
    if (!objectSelected(objs[i], range, classes, remove_these)) continue;
    Vec2 p = objectLocation(objs[i]);
    double d = mlLength(p);
    Vec2 u = d < kEpsZero ? Vec2(-1.0, 0.0) : mlUnit(p);  // -(-x) = +x: straight ahead
    if (d < margin) sum += u * kGtInfinity;
    else if (d <= margin + sphere && sphere > 0.0) sum += u * ((sphere - (d - margin)) / sphere);
  }
  return -sum;
}

// The 12 sectors of PROBE / MOVE_TO_FREE_SPACE: index of a bearing (degrees, any range). MissionLab
// computes index 12 for bearings in [345, 360) (out of bounds); we use the intended sector 0.
inline int sectorOf(double bearing_deg) {
  double b = bearing_deg - std::floor(bearing_deg / 360.0) * 360.0;
  int k = static_cast<int>(std::floor((b + 15.0) / 30.0));
  return k >= 12 ? 0 : k;
}

// Sector choice shared by PROBE and MOVE_TO_FREE_SPACE: sectors 0, 12-0(=0), 1, 11, 2, 10, ... 6.
inline Vec2 chooseSector(const bool blocked[12]) {
  for (int i = 0; i <= 6; ++i) {
    int cand[2] = {i, (12 - i) % 12};
    for (int s : cand) {
      if (!blocked[s]) {
        double mag = 1.0 - static_cast<double>(i) / 6.0;
        return Vec2(cosDeg(s * 30.0), sinDeg(s * 30.0)) * mag;
      }
    }
  }
  return Vec2();
}

// MOVE_TO_FREE_SPACE(horizon, readings): an obstacle blocks its centre's sector when its far edge
// |c| + r lies inside the horizon; one at (or enclosing) the robot's centre blocks all of them.
inline Vec2 moveToFreeSpace(double horizon, const Obstacle* obs, int n, double range) {
  bool blocked[12] = {};
  for (int i = 0; i < n; ++i) {
    if (!obstacleInRange(obs[i], range)) continue;
    double q = norm(obs[i].center) + obs[i].radius;
    if (q < kEpsZero) {
      for (bool& b : blocked) b = true;
    } else if (q < horizon) {
      blocked[sectorOf(atan2Deg(obs[i].center.y, obs[i].center.x))] = true;
    }
  }
  return chooseSector(blocked);
}

// MOVE_AHEAD(heading): the egocentric unit vector pointing in the world direction `heading`.
inline Vec2 moveAhead(double robot_heading_deg, double desired_deg) {
  double delta = robot_heading_deg - desired_deg;
  delta = delta - std::floor((delta + 180.0) / 360.0) * 360.0;  // [-180, 180)
  return Vec2(cosDeg(delta), -sinDeg(delta));
}

// NOISE(persistence, heading): a world-fixed unit direction redrawn every persistence + 1 cycles.
struct NoiseState {
  int counter = kIntInfinity;
  Vec2 world_dir;
  void reset() { counter = kIntInfinity; world_dir = Vec2(); }
};
inline Vec2 noise(NoiseState& st, int persistence, double robot_heading_deg, Pcg32& rng) {
  if (st.counter >= persistence) {
    int theta = static_cast<int>((rng.next() >> 8) % 360u);
    st.world_dir = Vec2(cosDeg(theta), sinDeg(theta));
    st.counter = 0;
  } else {
    ++st.counter;
  }
  return rotateDeg(st.world_dir, -robot_heading_deg);
}

// INTERCEPT (mforge's own, the seed's "rolling ambush"; not a MissionLab primitive): head for the point
// where the robot, at `speed` m/s, can meet the target. The target's world velocity is estimated from
// its successive perceptions (the difference of its world centres over the frames' object times, while
// the closest wanted object keeps its id). With d = the target's offset from the robot and v its
// velocity, the lead time τ is the smallest τ > 0 with |d + v·τ| = speed·τ; without one (a faster
// target moving away) τ = |d| / speed. τ is clipped to [0, max_lead]; until a velocity is known
// (first perception, new id) τ = 0, which is MOVE_TO toward the target's centre.
struct InterceptState {
  bool has_last = false;
  int id = -1;
  Vec2 last;                 // world centre at last_time
  double last_time = 0.0;
  bool has_velocity = false;
  Vec2 velocity;             // world m/s
  void reset() { *this = InterceptState(); }
};

// Updates the velocity estimate with a perception of object `id` at world centre `centre`, time `t`.
inline void interceptObserve(InterceptState& st, int id, Vec2 centre, double t) {
  if (st.has_last && st.id == id && t > st.last_time) {
    st.velocity = (centre - st.last) * (1.0 / (t - st.last_time));
    st.has_velocity = isFinite(st.velocity);  // a vanishing time step could overflow
    if (!st.has_velocity) st.velocity = Vec2();
  } else if (!st.has_last || st.id != id) {
    st.has_velocity = false;
    st.velocity = Vec2();
  }
  st.has_last = true;
  st.id = id;
  st.last = centre;
  st.last_time = t;
}

// The lead time for offset d, target velocity v, robot speed s (> 0), clipped to [0, max_lead].
inline double interceptLeadTime(Vec2 d, Vec2 v, double s, double max_lead) {
  // (v·v − s²) τ² + 2 (d·v) τ + d·d = 0
  double a = dot(v, v) - s * s, b = 2.0 * dot(d, v), c = dot(d, d);
  double tau = -1.0;
  if (a > -1e-12 && a < 1e-12) {
    if (b < 0.0) tau = -c / b;
  } else {
    double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      double r = std::sqrt(disc);
      double t1 = (-b - r) / (2.0 * a), t2 = (-b + r) / (2.0 * a);
      double lo = t1 < t2 ? t1 : t2, hi = t1 < t2 ? t2 : t1;
      tau = lo > 0.0 ? lo : hi;
    }
  }
  if (!(tau > 0.0)) tau = std::sqrt(c) / s;
  if (tau > max_lead) tau = max_lead;
  return tau < 0.0 ? 0.0 : tau;
}

// The egocentric unit vector toward the aim point, 0 when there is no target. `target_ego` is the
// target's egocentric centre; the robot is at `pos` with `heading_deg`; time `t`.
inline Vec2 intercept(InterceptState& st, bool have_target, int id, Vec2 target_ego, Vec2 pos, double heading_deg,
                      double t, double speed, double max_lead) {
  if (!have_target) return Vec2();
  Vec2 d = rotateDeg(target_ego, heading_deg);  // world offset
  interceptObserve(st, id, pos + d, t);
  if (!st.has_velocity || !(speed > 0.0)) return moveTo(true, target_ego);
  double tau = interceptLeadTime(d, st.velocity, speed, max_lead);
  return moveTo(true, rotateDeg(d + st.velocity * tau, -heading_deg));
}

// AVOID_PAST: the robot-global visit grid (cells of 1/scale m), shared by every AVOID_PAST node.
// The caller owns the storage (size*size counters), allocated once at initialisation.
struct PastGrid {
  std::uint32_t* cells = nullptr;
  int size = 0;              // N
  double scale = 10.0;       // cells per metre
  int off_x = 0, off_y = 0;  // cell index = offset + floor(scale * position)
  bool placed = false;
};
inline std::uint32_t& pastCell(PastGrid& g, int ix, int iy) { return g.cells[iy * g.size + ix]; }
inline void pastRecentre(PastGrid& g, Vec2 pos, bool keep) {
  int cx = static_cast<int>(std::floor(g.scale * pos.x)), cy = static_cast<int>(std::floor(g.scale * pos.y));
  int new_x = g.size / 2 - cx, new_y = g.size / 2 - cy;
  if (keep && g.placed) {
    // Shift the counts by (new - old) cells, keeping the overlap. Walk in the order that reads each
    // source cell before overwriting it.
    int dx = new_x - g.off_x, dy = new_y - g.off_y;
    int n = g.size;
    for (int step_y = 0; step_y < n; ++step_y) {
      int y = dy > 0 ? n - 1 - step_y : step_y;
      for (int step_x = 0; step_x < n; ++step_x) {
        int x = dx > 0 ? n - 1 - step_x : step_x;
        int sx = x - dx, sy = y - dy;
        std::uint32_t v = (sx >= 0 && sx < n && sy >= 0 && sy < n) ? pastCell(g, sx, sy) : 0u;
        pastCell(g, x, y) = v;
      }
    }
  } else {
    for (int i = 0; i < g.size * g.size; ++i) g.cells[i] = 0;
  }
  g.off_x = new_x;
  g.off_y = new_y;
  g.placed = true;
}
// AVOID_PAST(horizon h, mark m, pose): vector away from visited cells in the (2h+1)^2 window, magnitude
// C / (40 h^2) clipped to [0, 100], made egocentric; then marks the (2m+1)^2 cells around the robot.
inline Vec2 avoidPast(PastGrid& g, int h, int m, Pose pose) {
  Vec2 pos(pose.x, pose.y);
  if (!g.placed) pastRecentre(g, pos, false);
  int ix = g.off_x + static_cast<int>(std::floor(g.scale * pos.x));
  int iy = g.off_y + static_cast<int>(std::floor(g.scale * pos.y));
  int edge = h > m ? h : m;
  if (ix < edge || iy < edge || ix >= g.size - edge || iy >= g.size - edge) {
    pastRecentre(g, pos, true);
    ix = g.off_x + static_cast<int>(std::floor(g.scale * pos.x));
    iy = g.off_y + static_cast<int>(std::floor(g.scale * pos.y));
  }
  double sx = 0.0, sy = 0.0, total = 0.0;
  for (int y = iy - h; y <= iy + h; ++y) {
    for (int x = ix - h; x <= ix + h; ++x) {
      if (x < 0 || y < 0 || x >= g.size || y >= g.size) continue;
      double c = static_cast<double>(pastCell(g, x, y));
      if (c == 0.0) continue;
      if (x < ix) sx += c; else if (x > ix) sx -= c;
      if (y < iy) sy += c; else if (y > iy) sy -= c;
      total += c;
    }
  }
  Vec2 out;
  if (sx != 0.0 || sy != 0.0) {
    double mag = h > 0 ? total / (40.0 * h * h) : 0.0;
    if (mag > 100.0) mag = 100.0;
    if (mag < 0.0) mag = 0.0;
    out = rotateDeg(Vec2(sx, sy) * (1.0 / norm(Vec2(sx, sy))) * mag, -pose.heading_deg);
  }
  for (int y = iy - m; y <= iy + m; ++y)
    for (int x = ix - m; x <= ix + m; ++x)
      if (x >= 0 && y >= 0 && x < g.size && y < g.size) ++pastCell(g, x, y);
  return out;
}

// ---- triggers --------------------------------------------------------------------------------

// IS_AT_GOAL(have_a_goal, goal, success_radius).
inline bool isAtGoal(bool have_a_goal, Vec2 goal, double success_radius) {
  return have_a_goal && mlLength(goal) <= success_radius;
}

// WAIT(delay): true once now >= entry + delay (simulated seconds since state entry).
struct WaitState {
  bool fresh = true;
  double start = 0.0;
};
inline bool wait(WaitState& st, double now, double delay) {
  if (st.fresh) { st.start = now; st.fresh = false; }
  return now >= st.start + delay;
}

// MOVED_DISTANCE(desired, position): (sum|dx|)^2 + (sum|dy|)^2 >= desired^2 since state entry.
struct MovedDistanceState {
  bool fresh = true;
  Vec2 last;
  double sum_x = 0.0, sum_y = 0.0;
};
inline bool movedDistance(MovedDistanceState& st, Vec2 pos, double desired) {
  if (st.fresh) { st.fresh = false; st.last = pos; st.sum_x = 0.0; st.sum_y = 0.0; }
  st.sum_x += std::fabs(pos.x - st.last.x);
  st.sum_y += std::fabs(pos.y - st.last.y);
  st.last = pos;
  return st.sum_x * st.sum_x + st.sum_y * st.sum_y >= desired * desired;
}

// IS_NOT_PROGRESSING(desired_location (world), patient): PRIMITIVES.md §6, its "net effect".
struct NotProgressingState {
  static constexpr int kRing = 20;
  bool initialize = true;
  bool buffering = false;
  double ring[kRing] = {};
  int h = 0;
  double init_distance = 0.0;
  Vec2 last_pos;
  bool first = true;  // the initialising cycle: the stall test divides 0 by 0 (false)
  void reset() { *this = NotProgressingState(); }
};
inline bool isNotProgressing(NotProgressingState& st, Vec2 pos, Vec2 desired, double patient) {
  double dist = norm(pos - desired);
  bool init_cycle = false;
  if (st.initialize) {
    st.init_distance = dist;
    for (double& r : st.ring) r = 0.0;
    st.buffering = true;
    st.last_pos = pos;
    st.initialize = false;
    init_cycle = true;
  }
  double dl = norm(pos - st.last_pos);
  bool stalled = !init_cycle && dl <= 0.0;
  double expected = st.init_distance - dl;
  if (expected < 0.0) expected = 0.0;
  bool out = !st.buffering && (expected / dist <= 1.0 - patient || stalled);
  st.ring[st.h] = dist;
  if (!st.buffering) {
    double sum = 0.0;
    for (double r : st.ring) sum += r;
    double mean = sum / NotProgressingState::kRing;
    if (dist >= kEpsZero && mean / dist >= 1.0 + 0.2 * patient) st.initialize = true;
  }
  st.last_pos = pos;
  if (++st.h == NotProgressingState::kRing) { st.h = 0; st.buffering = false; }
  return out;
}

// ---- actuator --------------------------------------------------------------------------------

// DRIVE(v, max_vel, base_vel, cautious_vel, cautious_mode); `spin_variant` = DRIVE_W_SPIN's rule
// (cautious_vel only for "infinite" vectors). The result never exceeds max_vel.
inline Vec2 drive(Vec2 v, double max_vel, double base_vel, double cautious_vel, bool cautious_mode,
                  bool spin_variant = false) {
  Vec2 u = v * base_vel;
  double len = norm(u);
  if (!isFinite(len)) return Vec2();
  if (len > max_vel) {
    bool cautious = cautious_mode && (!spin_variant || len > 0.001 * kGtInfinity * base_vel);
    double lim = cautious ? cautious_vel : max_vel;
    if (lim > max_vel) lim = max_vel;
    if (lim < 0.0) lim = 0.0;
    u = u * (lim / len);
    // Rounding can leave |u| a hair above the limit; shrink until it is not.
    while (norm(u) > lim) u = u * (1.0 - 1e-12);
  }
  return u;
}

}  // namespace mforge::runtime::prim
