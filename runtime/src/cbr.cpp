// Spatio-temporal CBR for behavioural selection (cbr.hpp; ALGORITHMS.md §3; docs/runtime.md "CBR").
#include "mforge/runtime/cbr.hpp"

#include <cmath>

namespace mforge::runtime {
namespace {

const CbrOutputSpec kOutputs[kCbrOutputs] = {
    {"MoveToGoal_Gain", 1.0, 0.1, 1.5, false, true},
    {"Noise_Gain", 0.2, 0.0, 1.5, false, true},
    {"Noise_Persistence", 10.0, 5.0, 50.0, true, true},
    {"Obstacle_Gain", 1.0, 0.2, 2.0, false, false},
    {"Obstacle_Sphere", 1.5, 0.5, 15.0, false, true},
    {"Bias_Vector_X", 0.0, 0.0, 0.0, false, false},
    {"Bias_Vector_Y", 0.0, 0.0, 0.0, false, false},
    {"Bias_Vector_Gain", 0.0, 0.0, 0.0, false, false},
};

constexpr std::uint64_t kCbrStream = 0xc3b2a19f8e7d6c5bULL;  // the controller's own PCG32 stream
constexpr double kZero = 1e-7;                                 // MissionLab's IS_ZERO

double clip(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }
// Toward zero with floor only (exact).
double truncate(double v) { return v < 0.0 ? -std::floor(-v) : std::floor(v); }
double minD(double a, double b) { return a < b ? a : b; }
double maxD(double a, double b) { return a > b ? a : b; }

// Angle wrapped into [-180, 180).
double wrap180(double a) { return a - std::floor((a + 180.0) / 360.0) * 360.0; }

// The obstacles of one call, in structure-of-arrays form so that each stage is a tight loop over
// plain arrays. Stack scratch (~29 KB), written before it is read: nothing is zeroed per call but the
// [regions][count] presences.
struct Scratch {
  double centre[kMaxObstacles];               // |c| (the sort key)
  double radius[kMaxObstacles];               // inflated
  // atan2 arguments and results, bearings at [0, count), half-widths at [count, 2 count): the bearing of
  // the centre from the goal direction, and half the angular width of the inflated disc (180 inside),
  // in degrees.
  double atan_y[2 * kMaxObstacles], atan_x[2 * kMaxObstacles], atan_deg[2 * kMaxObstacles];
  int order[kMaxObstacles];                   // indices by increasing centre (stable)
  // Sorted copies for the region stage.
  double s_dist[kMaxObstacles], s_radius[kMaxObstacles], s_angle[kMaxObstacles], s_half[kMaxObstacles];
  double presence[kCbrMaxRegions][kMaxObstacles];  // per region; only [regions][count] is written
  // Cluster windows in sorted order (clusterWindows), and one region's present obstacles at a time:
  // their indices in sorted order, and per index the count of present obstacles before it.
  int window_lo[kMaxObstacles], window_hi[kMaxObstacles];
  int present[kMaxObstacles], rank[kMaxObstacles + 1];
};

// a - floor((a + 180) / 360) * 360 (wrap180) without the division for the offsets the region stage
// forms (an angle in [-180, 180] minus a region centre in [0, 360)): there t = a + 180 lies in
// [-360, 720), and correctly rounded division is monotonic with fl(t / 360) < 1 for every double
// t < 360 and < 2 for t < 720 (the largest doubles below 360 and 720 divide to 1 - 2^-53 and
// 2 - 2^-52), so the floor is -1, 0 or 1 by comparison alone — the same value. Anything else (and
// |t| so small the quotient could underflow) takes wrap180 itself.
double wrap180Offset(double a) {
  const double t = a + 180.0;
  if (!(t >= -360.0 && t < 720.0) || (t < 0.0 && t > -1e-300)) return wrap180(a);
  const double k = t < 0.0 ? -1.0 : (t < 360.0 ? 0.0 : 1.0);
  return a - k * 360.0;
}

// Degrees of the arc [centre - half, centre + half] (offset `off` from the region centre, half <= 90)
// inside the region [-region_half, region_half], counting every turn of the circle.
double arcOverlap(double off, double half, double region_half) {
  double total = 0.0;
  for (int s = -1; s <= 1; ++s) {
    const double c = off + 360.0 * s;
    const double lo = maxD(c - half, -region_half), hi = minD(c + half, region_half);
    if (hi > lo) total += hi - lo;
  }
  return total;
}

// The cluster around obstacle i (see cbrSpatialFeatures) is the present obstacles whose distance lies
// within its radius of its own, scanning outward from i in sorted order until one, present or not,
// falls outside. Where that scan stops does not depend on the region: [window_lo[i], window_hi[i]]
// are the sorted indices it reaches, found once for every region.
void clusterWindows(Scratch& w, int count) {
  for (int i = 0; i < count; ++i) {
    const double lo = w.s_dist[i] - w.s_radius[i], hi = w.s_dist[i] + w.s_radius[i];
    int a = i, b = i;
    while (a > 0 && w.s_dist[a - 1] >= lo) --a;
    while (b + 1 < count && w.s_dist[b + 1] <= hi) ++b;
    w.window_lo[i] = a;
    w.window_hi[i] = b;
  }
}

// The densest cluster of region j over the sorted obstacles' presences. The scans visit only the
// region's present obstacles (absent ones would add exactly 0 and count for nothing), through the
// list of them in sorted order: a window's present members are one run of the list, from the rank of
// its first index to the rank past its last. The sums add the same presences in the same order as a
// scan of every obstacle would (from i - 1 down, then from i + 1 up), so the result is the same bits.
void densestCluster(Scratch& w, int j, int count, double dense_enough, double& best, double& best_dist) {
  const double* presence = w.presence[j];
  int n = 0;  // the list, built without a branch on presence
  for (int k = 0; k < count; ++k) {
    w.rank[k] = n;
    w.present[n] = k;
    n += !(presence[k] < kZero);
  }
  w.rank[count] = n;
  best = 0.0;
  best_dist = 0.0;
  for (int p = 0; p < n; ++p) {
    const int i = w.present[p];
    const int first = w.rank[w.window_lo[i]], last = w.rank[w.window_hi[i] + 1];  // the window's run [first, last)
    double sum = 0.0;
    for (int q = p - 1; q >= first; --q) sum += presence[w.present[q]];
    for (int q = p + 1; q < last; ++q) sum += presence[w.present[q]];
    const int members = last - first - 1;
    // The nearest member in sorted order below i, where the backward scan ended; i itself without one.
    const double dist = first < p ? w.s_dist[w.present[first]] : w.s_dist[i];
    const double density = members > 0 ? presence[i] + sum / members : presence[i];
    if (density > best) {
      best = density;
      best_dist = dist;
    }
    if (best > dense_enough) break;
  }
}

double roundTo4(double v) {
  double a = std::floor(std::fabs(v) * 10000.0 + 0.5) / 10000.0;
  return v < 0.0 ? -a : a;
}

}  // namespace

const CbrOutputSpec& cbrOutputSpec(int output) {
  return kOutputs[output < 0 || output >= kCbrOutputs ? 0 : output];
}

int cbrOutputIndex(const char* name) {
  for (int k = 0; k < kCbrOutputs; ++k) {
    const char* a = kOutputs[k].name;
    const char* b = name;
    while (*a && *a == *b) { ++a; ++b; }
    if (*a == '\0' && *b == '\0') return k;
  }
  return -1;
}

bool CbrFeatureConfig::valid() const {
  auto window = [](int w) { return w >= 1 && w <= 1000000; };
  return num_regions >= 1 && num_regions <= kCbrMaxRegions && isFinite(inflate) && inflate >= 0.0 &&
         isFinite(dense_enough) && isFinite(max_speed) && max_speed > 0.0 && window(short_long_window) &&
         window(short_short_window) && window(long_long_window) && window(long_short_window) &&
         short_long_window != short_short_window && long_long_window != long_short_window &&
         isFinite(short_start_offset) && isFinite(long_start_offset);
}

bool CbrConfig::valid() const {
  auto finite = [](double v) { return isFinite(v); };
  return features.valid() && finite(d_min) && finite(d_max) && d_min > 0.0 && d_max >= d_min &&
         finite(sigma_spatial) && sigma_spatial >= 0.0 && finite(sigma_temporal) && sigma_temporal >= 0.0 &&
         finite(sigma_bestness) && sigma_bestness > 0.0 && finite(w_success) && finite(w_temporal) &&
         finite(w_spatial) && time_units >= 1 && finite(max_apply_time) && finite(sim_low) && finite(sim_high) &&
         finite(sim_diff) && finite(long_thresh) && long_thresh > 0.0 && finite(short_thresh) && short_thresh > 0.0 &&
         finite(short_low_thresh) && finite(adapt_delta) && finite(smooth_f) && smooth_f >= 0.0 && smooth_f <= 1.0 &&
         library_cap >= 1 && library_cap <= 100000;
}

// ---- features --------------------------------------------------------------------------------------

void cbrSpatialFeatures(const CbrFeatureConfig& cfg, Vec2 goal_ego, const Obstacle* obstacles, int n, double range,
                        CbrSpatial& out) {
  int regions = cfg.num_regions < 1 ? 1 : (cfg.num_regions > kCbrMaxRegions ? kCbrMaxRegions : cfg.num_regions);
  out = CbrSpatial();
  out.num_regions = regions;
  const double goal_distance = norm(goal_ego);
  out.goal_distance = goal_distance;

  // Inflate, turn into the goal's frame, drop what lies beyond the goal.
  Scratch w;
  int count = 0;
  if (n > kMaxObstacles) n = kMaxObstacles;
  // rotateDeg(centre, -goal_angle) with the rotation's cosine and sine computed once (same values),
  // and only when there is something to turn.
  const double goal_angle = n > 0 ? atan2Deg(goal_ego.y, goal_ego.x) : 0.0;
  const double rot_c = n > 0 ? cosDeg(-goal_angle) : 1.0, rot_s = n > 0 ? sinDeg(-goal_angle) : 0.0;
  for (int i = 0; i < n; ++i) {
    const Obstacle& o = obstacles[i];
    if (!(norm(o.center) <= o.radius + range)) continue;
    const Vec2 c(o.center.x * rot_c - o.center.y * rot_s, o.center.x * rot_s + o.center.y * rot_c);
    const double centre = norm(c);
    if (centre > goal_distance) continue;
    w.atan_y[count] = c.y;  // the centre in the goal's frame: the bearing's atan2 arguments
    w.atan_x[count] = c.x;
    w.centre[count] = centre;
    w.radius[count] = o.radius + cfg.inflate;
    ++count;
  }
  // Bearings and half-widths asin(r / |c|) = atan2(r / |c|, sqrt(1 - (r / |c|)^2)); an obstacle the
  // robot is inside covers every direction.
  // Both atan2 of every obstacle in one array call (SIMD lanes, bit-identical to atan2Deg one by one).
  for (int i = 0; i < count; ++i) {
    const double s = w.radius[i] / w.centre[i];
    w.atan_y[count + i] = s;
    w.atan_x[count + i] = std::sqrt(maxD(0.0, 1.0 - s * s));
  }
  if (count > 0) atan2DegArray(w.atan_y, w.atan_x, w.atan_deg, 2 * count);
  const double* bearing = w.atan_deg;
  double* half_width = w.atan_deg + count;
  for (int i = 0; i < count; ++i)
    if (w.centre[i] <= w.radius[i]) half_width[i] = 180.0;
  // Sort by centre distance (stable insertion: the input is usually nearest first already).
  for (int i = 0; i < count; ++i) {
    int k = i;
    while (k > 0 && w.centre[w.order[k - 1]] > w.centre[i]) {
      w.order[k] = w.order[k - 1];
      --k;
    }
    w.order[k] = i;
  }
  for (int i = 0; i < count; ++i) {
    const int o = w.order[i];
    const bool inside = w.centre[o] <= w.radius[o];
    w.s_dist[i] = inside ? 0.0 : w.centre[o] - w.radius[o];
    w.s_radius[i] = w.radius[o];
    w.s_angle[i] = bearing[o];
    w.s_half[i] = half_width[o];
  }

  // Each obstacle's presence per region (its angular overlap with the region as a fraction of it), then
  // per region the densest cluster. An arc of at most 180 degrees touches few regions: the overlap is
  // computed for the regions between the ones its ends (widened by 1e-6 degrees, far beyond the
  // rounding of the offsets) fall in, and is exactly 0 for the others, as the formula would give.
  const double width = 360.0 / regions, region_half = width / 2.0, per_degree = regions / 360.0;
  constexpr double kMargin = 1e-6;  // degrees
  for (int j = 0; j < regions; ++j)
    for (int i = 0; i < count; ++i) w.presence[j][i] = 0.0;
  for (int i = 0; i < count; ++i) {
    const double angle = w.s_angle[i], half = w.s_half[i];
    if (half >= 180.0) {
      for (int j = 0; j < regions; ++j) w.presence[j][i] = 1.0;
      continue;
    }
    // Regions by index around the circle: region r covers [r - 1/2, r + 1/2) region widths.
    const double lo = std::floor((angle - half - kMargin) * per_degree + 0.5);
    const double hi = std::floor((angle + half + kMargin) * per_degree + 0.5);
    int first = 0, last = regions - 1;
    if (lo >= -regions && hi <= regions && hi - lo < regions) {  // r in [-N, N] maps below; false for NaN
      first = static_cast<int>(lo);
      last = static_cast<int>(hi);
    }
    for (int r = first; r <= last; ++r) {
      const int j = r < 0 ? r + regions : (r >= regions ? r - regions : r);
      w.presence[j][i] = minD(1.0, arcOverlap(wrap180Offset(angle - width * j), half, region_half) / width);
    }
  }
  clusterWindows(w, count);
  for (int j = 0; j < regions; ++j) {
    double best = 0.0, best_dist = 0.0;
    densestCluster(w, j, count, cfg.dense_enough, best, best_dist);
    out.density[j] = minD(1.0, best);
    out.distance[j] = best_dist;
  }
}

void CbrMotion::configure(const CbrFeatureConfig& cfg) {
  const int windows[4] = {cfg.short_long_window, cfg.short_short_window, cfg.long_long_window, cfg.long_short_window};
  double ln_fifth = logOwn(0.2);  // (1 - 0.9) / (1 - 0.5)
  for (int k = 0; k < 4; ++k) decay_[k] = expOwn(ln_fifth * 2.0 / static_cast<double>(windows[k]));
  norm_[0] = std::fabs(static_cast<double>(cfg.short_long_window - cfg.short_short_window)) / 2.0;
  norm_[1] = std::fabs(static_cast<double>(cfg.long_long_window - cfg.long_short_window)) / 2.0;
  max_speed_ = cfg.max_speed;
  offset_[0] = cfg.short_start_offset;
  offset_[1] = cfg.long_start_offset;
  started_ = false;
}

void CbrMotion::update(Vec2 p, double& short_term, double& long_term) {
  if (!started_) {
    avg_[0] = p - Vec2(offset_[0], offset_[0]);
    avg_[1] = p;
    avg_[2] = p - Vec2(offset_[1], offset_[1]);
    avg_[3] = p;
    started_ = true;
  }
  for (int k = 0; k < 4; ++k) avg_[k] = avg_[k] * decay_[k] + p * (1.0 - decay_[k]);
  short_term = minD(1.0, norm(avg_[0] - avg_[1]) / norm_[0] / max_speed_);
  long_term = minD(1.0, norm(avg_[2] - avg_[3]) / norm_[1] / max_speed_);
}

namespace {
int clippedRegions(int n) { return n < 1 ? 1 : (n > kCbrMaxRegions ? kCbrMaxRegions : n); }
// The cosine of the angle between neighbouring regions, cosDeg(360 / N).
double regionStepCos(int num_regions) { return cosDeg(360.0 / clippedRegions(num_regions)); }

// cbrTraversability with that cosine given (CbrSituation computes it once).
void traversabilityWith(const CbrSpatial& s, double d_min, double d_max, double c, double* f) {
  int n = clippedRegions(s.num_regions);
  double big_d = clip(s.goal_distance, d_min, d_max);
  auto region = [&](int j, double d) {
    double r = s.distance[j], g = s.density[j];
    f[j] = r > d ? 1.0 : 1.0 - (d - r) / big_d * g;
  };
  region(0, big_d);
  // Walking outward on both sides, a region lying within 90 degrees of the previous one is measured
  // only as far as the previous region's obstacle projects onto it (MissionLab; for N <= 4 the angle
  // is >= 90 degrees and every region is measured to D).
  auto reach = [&](double r_prev) { return c > kZero ? minD(big_d, (r_prev + d_min) / c) : big_d; };
  double r_left = s.distance[0], r_right = s.distance[0];
  int left = 1, right = n - 1;
  int paired = n % 2 == 0 ? n - 2 : n - 1;
  for (int done = 0; done < paired; done += 2) {
    region(left, reach(r_left));
    r_left = s.distance[left++];
    region(right, reach(r_right));
    r_right = s.distance[right--];
  }
  if (n % 2 == 0 && n > 1) region(left, reach(r_left));  // the region straight back
}
}  // namespace

void cbrTraversability(const CbrSpatial& s, double d_min, double d_max, double* f) {
  traversabilityWith(s, d_min, d_max, regionStepCos(s.num_regions), f);
}

void cbrRegionWeights(int n, double* w) {
  if (n < 1) n = 1;
  if (n > kCbrMaxRegions) n = kCbrMaxRegions;
  constexpr double kBack = 0.1, kDelta = 0.05;
  for (int i = 0; i < n; ++i) w[i] = 0.0;
  double right_sum = 0.0, left_sum = 0.0;
  int right = n / 2 + 1, left = n / 2;
  if (n % 2 == 0) {
    w[n / 2] = kBack;
    left = n / 2 - 1;
    right_sum = left_sum = kBack;
  }
  // The rest of the backward-looking half on each side.
  int i = 0;
  for (i = 0; i < (n - right) / 2; ++i) { w[right + i] = kBack; right_sum += kBack; }
  right += i;
  for (i = 0; i < left / 2; ++i) { w[left - i] = kBack; left_sum += kBack; }
  left -= i;
  // Forward: each region may differ by at most kDelta times what lies behind it and still dominate.
  for (i = 0; right + i < n; ++i) {
    double t = (right_sum > 0.0 ? right_sum : kBack) / kDelta;
    w[right + i] = t;
    right_sum += t;
  }
  for (i = 0; i < left; ++i) {
    double t = (left_sum > 0.0 ? left_sum : kBack) / kDelta;
    w[left - i] = t;
    left_sum += t;
  }
  w[0] = (left_sum + right_sum) / kDelta;
  if (w[0] == 0.0) w[0] = 1.0;
}

double cbrSpatialSimilarity(const double* a, const double* b, const double* w, int n, bool sqrt_form) {
  double num = 0.0, den = 0.0;
  for (int i = 0; i < n; ++i) {
    double d = a[i] - b[i];
    num += w[i] * d * d;
    den += w[i];
  }
  double mean = den > 0.0 ? num / den : 0.0;
  return 1.0 - (sqrt_form ? std::sqrt(mean) : mean);
}

double cbrTemporalSimilarity(double short_env, double long_env, double short_case, double long_case) {
  constexpr double kShort = 0.001, kLong = 0.1;
  double ds = short_env - short_case, dl = long_env - long_case;
  return 1.0 - (kShort * ds * ds + kLong * dl * dl) / (kShort + kLong);
}

void cbrLimitOutputs(double* out) {
  for (int k = 0; k < kCbrOutputs; ++k) {
    const CbrOutputSpec& s = kOutputs[k];
    double v = isFinite(out[k]) ? out[k] : s.def;
    v = clip(v, s.lo, s.hi);
    if (s.is_int) v = truncate(v);
    out[k] = v;
  }
  double floor_gain = out[kCbrNoiseGain] + out[kCbrMoveToGoalGain];
  if (out[kCbrObstacleGain] < floor_gain) out[kCbrObstacleGain] = floor_gain;
}

bool cbrNeedSwitch(const CbrConfig& c, const CbrSwitchInput& in) {
  bool fits = in.sim_current > c.sim_low && in.sim_new - in.sim_current < c.sim_diff;
  if (in.case_time > c.max_apply_time) return true;   // used too long
  if (in.case_time <= in.time_thresh && fits) return false;  // young and still fitting
  if (in.long_term > c.long_thresh) {                 // progress over the long term
    if (in.short_term < c.short_low_thresh) return true;  // ...but stalled right now
    return !fits;
  }
  if (in.short_term > c.short_thresh) return !(in.sim_current > c.sim_high);
  return true;  // neither long- nor short-term motion
}

double cbrMotionAdapt(const CbrConfig& config, double short_term, double long_term, double case_time, double* out) {
  // The seed's rules: when the robot hardly moves, raise the noise (inversely to the motion) and let the
  // case run longer; less so when only the long-term, and less again when only the short-term motion is low.
  double lt = long_term, st = short_term;
  double lt_t = config.long_thresh, st_t = config.short_thresh;
  auto ratio = [](double num, double den, double cap) { return den > 0.0 ? minD(cap, num / den) : cap; };
  double& noise = out[kCbrNoiseGain];
  double& persistence = out[kCbrNoisePersistence];
  double time_thresh = truncate(case_time);
  if (lt < lt_t && st < st_t) {
    double m = ratio(4.0 * (lt_t + st_t), lt + st, 10.0);
    noise = maxD(0.1, noise * m);
    persistence = truncate(persistence * m);
    time_thresh += truncate(time_thresh * ratio(4.0 * (lt_t + st_t), lt + st, 5.0));
  } else if (lt < lt_t) {
    double m = ratio(4.0 * lt_t, lt, 5.0);
    noise *= m;
    persistence = truncate(persistence * m);
    time_thresh += truncate(time_thresh * ratio(4.0 * (lt_t + st_t), lt + st, 5.0));
  } else if (st < st_t) {
    double m = ratio(4.0 * st_t, st, 2.0);
    noise = maxD(0.1, noise * m);
    persistence = truncate(persistence * m);
  }
  cbrLimitOutputs(out);
  return time_thresh;
}


void cbrLearnSuccess(CbrCase& c, double perf) {
  double reward = perf > 0.9 * c.heur_thresh ? 0.05 : (perf < 0.0 ? -0.1 : -0.05);
  bool improved = perf - 0.9 * c.heur_thresh >= 0.0 && perf > kZero;
  c.heur_thresh = perf > c.heur_thresh ? perf : 0.99 * c.heur_thresh + 0.01 * perf;
  c.improvement = minD(100.0, improved ? maxD(1.0, c.improvement + 1.0) : c.improvement - 1.0);
  if (c.improvement > 4.0 && reward > 0.0) reward *= c.improvement / 4.0;
  c.success = 0.9 * c.success + 0.1 * clip(c.success + reward, -1.0, 1.0);
}

void CbrSituation::configure(const CbrConfig& config) {
  features_ = config.features;
  d_min_ = config.d_min;
  d_max_ = config.d_max;
  smooth_f_ = config.smooth_f;
  step_cos_ = regionStepCos(features_.num_regions);
  motion_.configure(features_);
  reset();
}

void CbrSituation::reset() {
  motion_.reset();
  env_ = CbrFeatures();
  for (int j = 0; j < kCbrMaxRegions; ++j) f_[j] = old_f_[j] = 1.0;  // fully traversable
}

void CbrSituation::update(Vec2 position, Vec2 goal_ego, const Obstacle* obstacles, int n, double range) {
  cbrSpatialFeatures(features_, goal_ego, obstacles, n, range, env_.spatial);
  updateRest(position);
}

void CbrSituation::update(Vec2 position, Vec2 goal_ego, const double* density, const double* distance) {
  CbrSpatial& s = env_.spatial;
  s = CbrSpatial();  // as cbrSpatialFeatures fills it
  s.num_regions = clippedRegions(features_.num_regions);
  s.goal_distance = norm(goal_ego);
  for (int j = 0; j < s.num_regions; ++j) {
    s.density[j] = density[j];
    s.distance[j] = distance[j];
  }
  updateRest(position);
}

void CbrSituation::updateRest(Vec2 position) {
  motion_.update(position, env_.short_term, env_.long_term);
  traversabilityWith(env_.spatial, d_min_, d_max_, step_cos_, f_);
  for (int j = 0; j < env_.spatial.num_regions; ++j) {
    f_[j] = (1.0 - smooth_f_) * f_[j] + smooth_f_ * old_f_[j];
    old_f_[j] = f_[j];
  }
}

// ---- the controller -----------------------------------------------------------------------------------

bool CbrController::init(const CbrConfig& config, const std::vector<CbrCase>& library, std::uint64_t seed) {
  bool ok = config.valid();
  config_ = ok ? config : CbrConfig();
  situation_.configure(config_);
  rng_.reseed(seed, kCbrStream);
  lib_ = library;
  std::size_t cap = lib_.size() + 1;  // + the default case an empty library gets
  if (config_.learn && static_cast<std::size_t>(config_.library_cap) + 1 > cap)
    cap = static_cast<std::size_t>(config_.library_cap) + 1;
  lib_.reserve(cap);
  sim_s_.assign(cap, 0.0);
  sim_t_.assign(cap, 0.0);
  best_.assign(cap, 0.0);
  pass_.assign(cap, 0);
  cbrRegionWeights(config_.features.num_regions, weights_);
  for (int j = 0; j < kCbrMaxRegions; ++j) env_f_[j] = 1.0;  // fully traversable
  env_ = CbrFeatures();
  cur_ = CbrCase();
  current_ = -1;
  case_cycles_ = 0;
  time_thresh_ = 0.0;
  start_distance_ = 0.0;
  info_ = CbrStepInfo();
  return ok;
}

double CbrController::uniform() { return static_cast<double>(rng_.next()) * (1.0 / 4294967296.0); }

double CbrController::gaussAbs() {
  double u1 = (static_cast<double>(rng_.next()) + 1.0) * (1.0 / 4294967296.0);  // (0, 1]
  double u2 = uniform();
  return std::fabs(std::sqrt(-2.0 * logOwn(u1)) * cosDeg(360.0 * u2));
}

void CbrController::similarities(const CbrCase& c, double& spatial, double& temporal) const {
  double f[kCbrMaxRegions];
  CbrSpatial s = c.features.spatial;
  s.num_regions = config_.features.num_regions;  // a case holds as many regions as the library was built with
  cbrTraversability(s, config_.d_min, config_.d_max, f);
  spatial = cbrSpatialSimilarity(env_f_, f, weights_, config_.features.num_regions, config_.sqrt_similarity);
  temporal = cbrTemporalSimilarity(env_.short_term, env_.long_term, c.features.short_term, c.features.long_term);
}

int CbrController::select() {
  int n = static_cast<int>(lib_.size());
  double max_s = -HUGE_VAL;
  for (int i = 0; i < n; ++i) {
    similarities(lib_[static_cast<std::size_t>(i)], sim_s_[static_cast<std::size_t>(i)],
                 sim_t_[static_cast<std::size_t>(i)]);
    max_s = maxD(max_s, sim_s_[static_cast<std::size_t>(i)]);
  }
  // Stage 1 (spatial) and stage 2 (temporal): keep what lies within a random |N(0, sigma)| of the best.
  double max_t = -HUGE_VAL;
  for (int i = 0; i < n; ++i) {
    auto u = static_cast<std::size_t>(i);
    pass_[u] = max_s - sim_s_[u] <= config_.sigma_spatial * gaussAbs();
    if (pass_[u]) max_t = maxD(max_t, sim_t_[u]);
  }
  double max_b = -HUGE_VAL;
  for (int i = 0; i < n; ++i) {
    auto u = static_cast<std::size_t>(i);
    if (!pass_[u]) continue;
    pass_[u] = max_t - sim_t_[u] <= config_.sigma_temporal * gaussAbs();
    if (!pass_[u]) continue;
    best_[u] = config_.w_success * lib_[u].success + config_.w_temporal * sim_t_[u] + config_.w_spatial * sim_s_[u];
    max_b = maxD(max_b, best_[u]);
  }
  // Stage 3: draw one, weighted by a Gaussian of its distance from the best "bestness".
  double two_var = 2.0 * config_.sigma_bestness * config_.sigma_bestness;
  double total = 0.0;
  int last = -1;
  for (int i = 0; i < n; ++i) {
    auto u = static_cast<std::size_t>(i);
    if (!pass_[u]) continue;
    double d = max_b - best_[u];
    best_[u] = expOwn(-d * d / two_var);
    total += best_[u];
    last = i;
  }
  double draw = uniform() * total, run = 0.0;
  for (int i = 0; i < n; ++i) {
    auto u = static_cast<std::size_t>(i);
    if (!pass_[u]) continue;
    run += best_[u];
    if (draw < run) return i;
  }
  return last;  // rounding at the very end of the interval
}

void CbrController::adapt(CbrCase& c) {
  if (config_.adapt_random) {
    // A random step whose size shrinks with success; reuse the last step when it helped, lean away from
    // it when it did not (MissionLab scales real values only; whole numbers are added as they are).
    double mag = config_.adapt_delta * (1.0 - 0.95 * c.success);
    double step[kCbrOutputs];
    for (int k = 0; k < kCbrOutputs; ++k) {
      step[k] = 0.0;
      if (!c.adapt[k]) continue;
      double r = (uniform() - 0.5) * mag;
      step[k] = kOutputs[k].is_int ? (r > 0.0 ? -1.0 : 1.0) : r;
    }
    if (c.has_adaptation && c.improvement <= 0.0) {
      for (int k = 0; k < kCbrOutputs; ++k)
        step[k] = kOutputs[k].is_int ? step[k] + c.adaptation[k] : 0.8 * step[k] - 0.2 * c.adaptation[k];
    } else if (c.has_adaptation) {
      for (int k = 0; k < kCbrOutputs; ++k) step[k] = c.adaptation[k];
      if (c.out[kCbrNoiseGain] < kZero)  // no noise and a weak goal pull is a local minimum
        c.out[kCbrMoveToGoalGain] = minD(c.out[kCbrMoveToGoalGain] + 0.1, kOutputs[kCbrMoveToGoalGain].hi);
    }
    for (int k = 0; k < kCbrOutputs; ++k) {
      c.adaptation[k] = step[k];
      if (c.adapt[k]) c.out[k] += step[k];
    }
    c.has_adaptation = true;
  }
  time_thresh_ = cbrMotionAdapt(config_, env_.short_term, env_.long_term, c.features.case_time, c.out);
}

void CbrController::learnFrom() {
  // Delayed reward from the progress toward the goal per time unit while the case ran (MissionLab's
  // learning with a window of one case).
  double units = maxD(1.0, static_cast<double>(case_cycles_) / config_.time_units);
  cbrLearnSuccess(lib_[static_cast<std::size_t>(current_)], (start_distance_ - env_.spatial.goal_distance) / units);
}

int CbrController::maybeCreate(int index) {
  int similar = 0;
  for (std::size_t i = 0; i < lib_.size(); ++i)
    if (sim_s_[i] >= 0.9 && sim_t_[i] >= 0.1) ++similar;
  if (static_cast<int>(lib_.size()) >= config_.library_cap || similar > 3 || lib_.size() >= lib_.capacity())
    return index;
  const CbrCase& base = lib_[static_cast<std::size_t>(index)];
  double overall = 0.9 * sim_s_[static_cast<std::size_t>(index)] + 0.1 * sim_t_[static_cast<std::size_t>(index)];
  bool create = base.success > 0.8 ? overall <= 0.95 : !(overall > 0.85 && similar > 1);
  if (!create) return index;
  CbrCase fresh = base;  // its outputs, the current situation
  int max_id = 0;
  for (const CbrCase& c : lib_) max_id = c.id > max_id ? c.id : max_id;
  fresh.id = max_id + 1;
  fresh.features = env_;
  fresh.features.case_time = 0.0;
  fresh.success = 0.0;
  fresh.improvement = 0.0;
  fresh.has_adaptation = false;
  for (double& a : fresh.adaptation) a = 0.0;
  fresh.uses = 0;
  fresh.activation = 0.0;
  lib_.push_back(fresh);  // capacity reserved at init: no allocation
  std::size_t k = lib_.size() - 1;
  sim_s_[k] = sim_s_[static_cast<std::size_t>(index)];
  sim_t_[k] = 1.0;
  info_.created = true;
  return static_cast<int>(k);
}

void CbrController::apply(int index) {
  if (config_.learn) index = maybeCreate(index);
  current_ = index;
  ++lib_[static_cast<std::size_t>(index)].uses;
  cur_ = lib_[static_cast<std::size_t>(index)];
  case_cycles_ = 0;
  adapt(cur_);
  // The adapted outputs and the adaptation go back into the library (they persist for the next use).
  CbrCase& stored = lib_[static_cast<std::size_t>(index)];
  for (int k = 0; k < kCbrOutputs; ++k) {
    stored.out[k] = cur_.out[k];
    stored.adaptation[k] = cur_.adaptation[k];
  }
  stored.has_adaptation = cur_.has_adaptation;
  start_distance_ = env_.spatial.goal_distance;
  info_.switched = true;
}

void CbrController::step(Vec2 position, Vec2 goal_ego, const Obstacle* obstacles, int n, double range, double* out) {
  info_.switched = false;
  info_.created = false;
  // Features of the situation.
  situation_.update(position, goal_ego, obstacles, n, range);
  env_ = situation_.features();
  ++case_cycles_;
  env_.case_time = std::floor(static_cast<double>(case_cycles_) / config_.time_units);
  for (int j = 0; j < kCbrMaxRegions; ++j) env_f_[j] = situation_.traversability()[j];
  // An empty library starts with the default case for the current situation.
  if (lib_.empty()) {
    CbrCase d;
    d.id = 1;
    d.features = env_;
    for (int k = 0; k < kCbrOutputs; ++k) {
      d.out[k] = kOutputs[k].def;
      d.adapt[k] = kOutputs[k].adapt;
    }
    lib_.push_back(d);
  }
  int chosen = select();
  if (current_ < 0) {
    apply(chosen);
  } else {
    double s_cur = 0.0, t_cur = 0.0;
    similarities(lib_[static_cast<std::size_t>(current_)], s_cur, t_cur);
    CbrSwitchInput in;
    in.case_time = env_.case_time;
    in.time_thresh = time_thresh_;
    in.short_term = env_.short_term;
    in.long_term = env_.long_term;
    in.sim_current = s_cur;
    in.sim_new = clip(sim_s_[static_cast<std::size_t>(chosen)], 0.0, 1.0);
    if (cbrNeedSwitch(config_, in)) {
      if (config_.learn) learnFrom();
      apply(chosen);
    }
  }
  double s = 0.0, t = 0.0;
  similarities(lib_[static_cast<std::size_t>(current_)], s, t);
  info_.case_id = cur_.id;
  info_.sim_spatial = s;
  info_.env = env_;
  for (int j = 0; j < kCbrMaxRegions; ++j) info_.f[j] = env_f_[j];
  for (int k = 0; k < kCbrOutputs; ++k) out[k] = config_.round_outputs && !kOutputs[k].is_int ? roundTo4(cur_.out[k]) : cur_.out[k];
  // Rounding each gain on its own may undo the safety rule by 1e-4: restore it on the posted values.
  double floor_gain = out[kCbrNoiseGain] + out[kCbrMoveToGoalGain];
  if (out[kCbrObstacleGain] < floor_gain) out[kCbrObstacleGain] = floor_gain;
}

}  // namespace mforge::runtime
