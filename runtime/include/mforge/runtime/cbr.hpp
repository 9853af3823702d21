// Spatio-temporal case-based reasoning for behavioural selection (Likhachev & Arkin, ICRA 2001;
// Likhachev, Kaess & Arkin, ICRA 2002; ALGORITHMS.md §3; MissionLab's CBRGetCase, PRIMITIVES.md §5).
//
// Two layers, both plain data and allocation-free per cycle:
//  * Feature extraction (cbrSpatialFeatures, CbrMotion, cbrTraversability): what the robot's situation
//    looks like to the case library. Tool code (the `casebase` trainer) calls the same functions.
//  * CbrController: the robot-global selector CBRGetCase runs each cycle: features -> two-stage
//    selection (spatial, temporal, with Gaussian acceptance noise) -> "bestness" draw -> the
//    case-switching tree -> adaptation -> the 8 outputs GoTo_CBR's DATABASE_* nodes read.
//
// Units: distances in metres, motion features in [0, 1] (speed / max speed), case time in units of
// `time_units` cycles. Egocentric inputs (x along the heading, y to the left).
#pragma once

#include <cstdint>
#include <vector>

#include "mforge/runtime/math.hpp"
#include "mforge/runtime/rng.hpp"
#include "mforge/runtime/robot_io.hpp"

namespace mforge::runtime {

constexpr int kCbrMaxRegions = 16;  // angular regions a feature vector can hold (MissionLab uses 4)
constexpr int kCbrOutputs = 8;      // the case outputs GoTo_CBR reads

// The case outputs, in MissionLab's order (and the blackboard keys GoTo_CBR reads).
enum CbrOutput : int {
  kCbrMoveToGoalGain = 0,
  kCbrNoiseGain,
  kCbrNoisePersistence,  // a whole number of cycles
  kCbrObstacleGain,
  kCbrObstacleSphere,
  kCbrBiasX,
  kCbrBiasY,
  kCbrBiasGain,
};

// One output's name, default, bounds, type and whether adaptation may change it (MissionLab's values;
// the bias bounds are [0, 0], so MissionLab's controller never biases).
struct CbrOutputSpec {
  const char* name;
  double def, lo, hi;
  bool is_int;
  bool adapt;
};
const CbrOutputSpec& cbrOutputSpec(int output);
// The output index of a name ("Obstacle_Gain"), or -1.
int cbrOutputIndex(const char* name);

// ---- features ------------------------------------------------------------------------------------

// The spatial features: distance to the goal, and per angular region j (region 0 centred on the goal
// direction, then counter-clockwise) the obstacle density G_j in [0, 1] and the distance R_j to the
// densest cluster (0 when the region is empty).
struct CbrSpatial {
  double goal_distance = 0.0;
  int num_regions = 4;
  double density[kCbrMaxRegions] = {};
  double distance[kCbrMaxRegions] = {};
};

// A full feature vector, the environment's or a case's (a case's time is how long it asks to be
// applied before the switching tree may replace it while it still fits; ALGORITHMS.md §3).
struct CbrFeatures {
  CbrSpatial spatial;
  double short_term = 0.0;  // short-term motion in [0, 1]
  double long_term = 0.0;   // long-term motion in [0, 1]
  double case_time = 0.0;   // in time units
};

struct CbrFeatureConfig {
  int num_regions = 4;            // N (MissionLab: 4, 90 degrees each)
  double inflate = 0.5;           // m added to every obstacle radius (MissionLab's OBS_SAFETY_MARGIN)
  double dense_enough = 0.9;      // a cluster this dense ends the search of its region (REGDENSITYTHRESH)
  double max_speed = 0.1;         // m per cycle that counts as motion 1 (MissionLab's MAXVEL)
  // Exponential smoothing windows in cycles: short-term motion compares a 20- and a 5-cycle average
  // position, long-term a 600- and a 40-cycle one (MissionLab's simulation values).
  int short_long_window = 20, short_short_window = 5;
  int long_long_window = 600, long_short_window = 40;
  // MissionLab starts each slow average this far (x and y, m) behind the first position, so the first
  // cycles read as motion (the shipped cases were recorded that way: ST 1.0, LT 0.25).
  double short_start_offset = 2.0, long_start_offset = 5.0;
  bool valid() const;
};

// Density and distance per region from egocentric obstacles (those whose centre lies within
// r + range). Obstacles are inflated, turned into the goal's frame and sorted by distance; those
// farther than the goal are ignored. Each obstacle's presence in a region is the angular overlap of
// its inflated disc with the region, as a fraction of the region; a cluster is an obstacle plus the
// present obstacles whose distance lies within its radius of its own, with density
// presence + mean(others' presence); the densest cluster (the first above dense_enough ends the
// search) gives G_j (clipped to 1) and R_j (its nearest member's distance |c| - r). No allocation.
void cbrSpatialFeatures(const CbrFeatureConfig& config, Vec2 goal_ego, const Obstacle* obstacles, int n,
                        double range, CbrSpatial& out);

// The temporal features: four exponentially smoothed positions, each with decay
// a = (0.1 / 0.5)^(2 / window) (it reaches 90% of a doubled step in half a window); motion =
// |slow - fast| / ((slow_window - fast_window) / 2) / max_speed, clipped to 1.
class CbrMotion {
 public:
  void configure(const CbrFeatureConfig& config);  // computes the decays; call once (not per cycle)
  void reset() { started_ = false; }
  // Feeds this cycle's world position; returns the short- and long-term motion.
  void update(Vec2 position, double& short_term, double& long_term);

 private:
  double decay_[4] = {0, 0, 0, 0};
  double norm_[2] = {1, 1};
  double max_speed_ = 0.1;
  double offset_[2] = {2.0, 5.0};
  Vec2 avg_[4];  // short: slow, fast; long: slow, fast
  bool started_ = false;
};

// Traversability per region (ALGORITHMS.md §3): D = goal distance clipped to [d_min, d_max];
// F_j = 1 if R_j > d_j else 1 - (d_j - R_j) G_j / D, where d_0 = D and, walking outward in mirrored
// pairs, d_j = min(D, (R_prev + d_min) / cos(360 / N)) (for N = 4 the cosine is 0, so d_j = D).
void cbrTraversability(const CbrSpatial& s, double d_min, double d_max, double* f);

// Region weights, larger toward the goal: the back region(s) get 0.1; walking forward on each side a
// region gets the running sum of that side divided by 0.05; region 0 gets (left + right sum) / 0.05.
// N = 4: [84, 2, 0.1, 2].
void cbrRegionWeights(int num_regions, double* w);

// Spatial similarity S = 1 - sum w_i (a_i - b_i)^2 / sum w_i (MissionLab), or with the square root of
// the weighted mean (the seed report's form) when sqrt_form.
double cbrSpatialSimilarity(const double* a, const double* b, const double* w, int n, bool sqrt_form);
// Temporal similarity S_t = 1 - (0.001 dST^2 + 0.1 dLT^2) / 0.101.
double cbrTemporalSimilarity(double short_env, double long_env, double short_case, double long_case);

// ---- cases and the controller ---------------------------------------------------------------------

// A case as the runtime holds it (casebase's CaseLibrary converts to and from files).
struct CbrCase {
  int id = 0;
  CbrFeatures features;
  double out[kCbrOutputs] = {1.0, 0.2, 10.0, 1.0, 1.5, 0.0, 0.0, 0.0};
  bool adapt[kCbrOutputs] = {true, true, true, false, true, false, false, false};
  bool has_adaptation = false;       // the last adaptation vector is known
  double adaptation[kCbrOutputs] = {};
  double success = 0.0;              // in [-1, 1]
  double heur_thresh = 0.0;          // learning: the progress rate the case counts as good
  double improvement = 0.0;          // learning: > 0 when the last adaptation helped
  // Statistics for the trainer's forgetting (casebase train): applications of the case, counted by the
  // controller (a case it creates starts at 0), and the spreading activation the library came with,
  // carried unchanged (the runtime does not forget, so it does not spread activation).
  std::int64_t uses = 0;
  double activation = 0.0;
};

// Clips each output to its bounds (integers to whole numbers), then enforces the safety rule
// Obstacle_Gain >= Noise_Gain + MoveToGoal_Gain (so a gain can end above its upper bound).
void cbrLimitOutputs(double* out);

// What the switching tree looks at.
struct CbrSwitchInput {
  double case_time = 0.0;       // time units the current case has run
  double time_thresh = 0.0;     // time units it asked for (its case time, lengthened by adaptation)
  double short_term = 0.0, long_term = 0.0;
  double sim_current = 0.0;     // spatial similarity of the current case with the environment
  double sim_new = 0.0;         // ... of the newly selected case
};

struct CbrConfig {
  CbrFeatureConfig features;
  bool sqrt_similarity = false;       // the seed's form of S instead of MissionLab's
  double d_min = 0.01, d_max = 7.0;   // goal-distance clip for traversability
  // Acceptance noise: a case passes a stage if (best - its similarity) <= sigma |N(0, 1)|.
  double sigma_spatial = 0.025, sigma_temporal = 0.25;
  double sigma_bestness = 0.1;        // the draw weights exp(-(best - b)^2 / (2 sigma^2))
  double w_success = 0.8, w_temporal = 0.1, w_spatial = 0.1;  // bestness
  // The switching tree (MissionLab's simulation values).
  int time_units = 5;                 // cycles per case-time unit
  double max_apply_time = 10.0;       // units: always switch beyond (50 cycles)
  double sim_low = 0.6, sim_high = 0.85, sim_diff = 0.3;
  double long_thresh = 0.2, short_thresh = 0.2, short_low_thresh = 0.05;
  // Adaptation.
  double adapt_delta = 0.5;           // random delta magnitude 0.5 (1 - 0.95 success)
  bool adapt_random = true;           // MissionLab's random delta and reuse of a helpful adaptation
  double smooth_f = 0.2;              // F <- (1 - smooth_f) F_new + smooth_f F_old
  // Online learning (ALGORITHMS.md §3 "Learning (2002)"): success from progress, case creation.
  bool learn = false;
  int library_cap = 10;
  // The blackboard MissionLab's CBRGetCase writes holds doubles with 4 decimals.
  bool round_outputs = true;
  bool valid() const;
};

// The switching tree (ALGORITHMS.md §3): true = switch to the new case.
bool cbrNeedSwitch(const CbrConfig& config, const CbrSwitchInput& in);

// The seed's motion rules of adaptation (docs/runtime.md "Applying a case"): raise Noise_Gain and
// Noise_Persistence when the robot hardly moves, then bounds and the safety rule (cbrLimitOutputs).
// Returns the case's time threshold (its case time, lengthened when the motion is low).
double cbrMotionAdapt(const CbrConfig& config, double short_term, double long_term, double case_time, double* out);

// Delayed reward of a case being left (learning with a window of one case): `perf` is the progress
// toward the goal per time unit while it ran; updates success, heur_thresh and improvement.
void cbrLearnSuccess(CbrCase& c, double perf);

// The environment's side of matching, one call per cycle: spatial features, short- and long-term
// motion, and the smoothed traversability F <- (1 - smooth_f) F_new + smooth_f F_old (from 1). The
// controller and the casebase trainer share it. No allocation.
class CbrSituation {
 public:
  void configure(const CbrConfig& config);  // also resets
  void reset();
  void update(Vec2 position, Vec2 goal_ego, const Obstacle* obstacles, int n, double range);
  // The same with the spatial features already computed (by cbrSpatialFeatures with this
  // situation's feature settings, e.g. read from a run log's "features"): the density and distance
  // of each of its num_regions regions.
  void update(Vec2 position, Vec2 goal_ego, const double* density, const double* distance);
  const CbrFeatures& features() const { return env_; }   // case_time is left 0
  const double* traversability() const { return f_; }     // num_regions values

 private:
  void updateRest(Vec2 position);  // motion and smoothed traversability from env_.spatial

  CbrFeatureConfig features_;
  double d_min_ = 0.01, d_max_ = 7.0, smooth_f_ = 0.2;
  double step_cos_ = 0.0;  // cosDeg(360 / N), traversability's, computed once in configure()
  CbrMotion motion_;
  CbrFeatures env_;
  double f_[kCbrMaxRegions] = {};
  double old_f_[kCbrMaxRegions] = {};
};

// Per-cycle diagnostics of the last step.
struct CbrStepInfo {
  int case_id = -1;             // the applied case
  bool switched = false;        // a (new) case was applied this cycle
  bool created = false;         // learning created a case
  double sim_spatial = 0.0;     // of the applied case with the environment
  double f[kCbrMaxRegions] = {};
  CbrFeatures env;
};

// The robot-global CBR controller. init() copies the library and reserves room for learning
// (allocates); step() never allocates.
class CbrController {
 public:
  bool init(const CbrConfig& config, const std::vector<CbrCase>& library, std::uint64_t seed);
  // One CBRGetCase call: pose in the world, goal and obstacles egocentric. Writes the 8 outputs
  // (after adaptation, bounds and the safety rule; rounded as MissionLab's blackboard holds them).
  void step(Vec2 position, Vec2 goal_ego, const Obstacle* obstacles, int n, double range, double* out);
  const CbrStepInfo& info() const { return info_; }
  const std::vector<CbrCase>& library() const { return lib_; }
  int currentCase() const { return current_; }  // index into library(), -1 before the first step

 private:
  double uniform();     // [0, 1)
  double gaussAbs();    // |N(0, 1)|
  void similarities(const CbrCase& c, double& spatial, double& temporal) const;
  int select();
  void apply(int index);
  void adapt(CbrCase& c);
  void learnFrom();     // rewards the case being left
  int maybeCreate(int index);

  CbrConfig config_;
  CbrSituation situation_;
  Pcg32 rng_;
  std::vector<CbrCase> lib_;
  std::vector<double> sim_s_, sim_t_, best_;  // per case, sized at init
  std::vector<unsigned char> pass_;
  double weights_[kCbrMaxRegions] = {};
  double env_f_[kCbrMaxRegions] = {};
  CbrFeatures env_;
  CbrCase cur_;                  // the applied (adapted) copy
  int current_ = -1;
  int case_cycles_ = 0;          // cycles since the current case was applied
  double time_thresh_ = 0.0;
  // learning: where the current case started
  double start_distance_ = 0.0;
  CbrStepInfo info_;
};

}  // namespace mforge::runtime
