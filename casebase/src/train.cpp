// CaseTrainer: a case library from logged runs (train.hpp; docs/casebase.md "The algorithm").
#include "mforge/casebase/train.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>
#include <tuple>

#include <fmt/format.h>

#include "mforge/sim/run_log_reader.hpp"

namespace mforge::casebase {

namespace rt = mforge::runtime;

namespace {

double clip01(double v) { return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v); }

}  // namespace

Expected<void> TrainOptions::validate() const {
  auto bad = [](std::string m) { return Error{ErrorCode::kUsage, std::move(m), {}}; };
  if (!cbr.valid()) return bad("the CBR settings are not valid (--regions must lie in [1, 16])");
  if (max_cases < 1 || max_cases > kMaxCases) return bad(fmt::format("--max-cases must lie in [1, {}]", kMaxCases));
  auto unit = [](double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; };
  if (!unit(decay) || !unit(neighbour) || !std::isfinite(spread) || spread < 0.0 || !unit(create_successful) ||
      !unit(create_other) || !std::isfinite(range) || range < 0.0)
    return bad("training parameters out of range");
  return {};
}

CaseTrainer::CaseTrainer(const TrainOptions& options, const CaseLibrary& start) : options_(options), names_(start) {
  lib_ = toRuntimeCases(start);
  std::size_t cap = std::max(lib_.size(), static_cast<std::size_t>(options_.max_cases)) + 1;
  lib_.reserve(cap);
  usage_.reserve(cap);
  case_f_.reserve(cap * rt::kCbrMaxRegions);
  for (const Case& c : start.cases) {
    usage_.push_back(Usage{c.uses, c.activation});
    next_id_ = std::max(next_id_, c.id + 1);
  }
  rt::cbrRegionWeights(options_.cbr.features.num_regions, weights_);
  for (std::size_t i = 0; i < lib_.size(); ++i) caseTraversability(i);
}

// A case's F is fixed while it is stored (its features never change): computed once, as the
// runtime's controller computes it every cycle.
void CaseTrainer::caseTraversability(std::size_t index) {
  case_f_.resize(lib_.size() * rt::kCbrMaxRegions, 1.0);
  rt::CbrSpatial s = lib_[index].features.spatial;
  s.num_regions = options_.cbr.features.num_regions;
  rt::cbrTraversability(s, options_.cbr.d_min, options_.cbr.d_max, &case_f_[index * rt::kCbrMaxRegions]);
}

void CaseTrainer::beginRun(int robots) {
  robots_.assign(static_cast<std::size_t>(robots < 0 ? 0 : robots), Robot());
  for (Robot& r : robots_) r.situation.configure(options_.cbr);
  ++stats_.logs;
}

// The best case: highest spatial similarity S, then temporal S_t, then success, then the lowest
// index (the runtime's two-stage selection with its acceptance noise set to zero).
void CaseTrainer::match(const Robot& r, std::size_t& best, double& spatial, double& temporal) {
  const rt::CbrFeatures& env = r.situation.features();
  int n = options_.cbr.features.num_regions;
  best = 0;
  spatial = temporal = -HUGE_VAL;
  for (std::size_t i = 0; i < lib_.size(); ++i) {
    double s = rt::cbrSpatialSimilarity(r.situation.traversability(), &case_f_[i * rt::kCbrMaxRegions], weights_, n,
                                        options_.cbr.sqrt_similarity);
    double t = rt::cbrTemporalSimilarity(env.short_term, env.long_term, lib_[i].features.short_term,
                                         lib_[i].features.long_term);
    bool better = s > spatial || (s == spatial && (t > temporal || (t == temporal && lib_[i].success > lib_[best].success)));
    if (better) {
      best = i;
      spatial = s;
      temporal = t;
    }
  }
}

void CaseTrainer::record(int robot, rt::Vec2 position, double heading_deg, rt::Vec2 goal, const rt::Obstacle* obstacles,
                         int n) {
  Robot& r = robots_[static_cast<std::size_t>(robot)];
  startRecord(r, goal);
  r.situation.update(position, rt::worldToEgo(goal, position, heading_deg), obstacles, n, options_.range);
  learn(r);
}

void CaseTrainer::record(int robot, rt::Vec2 position, double heading_deg, rt::Vec2 goal, const double* density,
                         const double* distance) {
  Robot& r = robots_[static_cast<std::size_t>(robot)];
  startRecord(r, goal);
  r.situation.update(position, rt::worldToEgo(goal, position, heading_deg), density, distance);
  learn(r);
}

bool CaseTrainer::usesLoggedFeatures(const sim::RunLogFeatureConfig& logged) const {
  const rt::CbrFeatureConfig& f = options_.cbr.features;
  return logged.regions == f.num_regions && logged.inflate == f.inflate && logged.dense_enough == f.dense_enough &&
         logged.range == options_.range;
}

void CaseTrainer::startRecord(Robot& r, rt::Vec2 goal) {
  ++stats_.used;
  // Progress toward a goal that moved says nothing about the case: a new goal ends the episode.
  if (r.current >= 0 && (goal.x != r.goal.x || goal.y != r.goal.y)) finishEpisode(r);
  r.goal = goal;
}

void CaseTrainer::learn(Robot& r) {
  const rt::CbrFeatures& env = r.situation.features();
  if (lib_.empty()) {  // MissionLab's default case for the first situation, as the runtime's controller does
    rt::CbrCase d;
    d.id = next_id_++;
    d.features = env;
    for (int k = 0; k < rt::kCbrOutputs; ++k) {
      d.out[k] = rt::cbrOutputSpec(k).def;
      d.adapt[k] = rt::cbrOutputSpec(k).adapt;
    }
    lib_.push_back(d);
    usage_.push_back(Usage{});
    caseTraversability(0);
    ++stats_.created;
  }
  ++r.cycles;
  std::size_t best = 0;
  double s = 0.0, t = 0.0;
  match(r, best, s, t);
  if (r.current < 0) {
    apply(r, best, s, t);
    return;
  }
  const rt::CbrConfig& c = options_.cbr;
  auto cur = static_cast<std::size_t>(r.current);
  rt::CbrSwitchInput in;
  in.case_time = std::floor(static_cast<double>(r.cycles) / c.time_units);
  in.time_thresh = r.time_thresh;
  in.short_term = env.short_term;
  in.long_term = env.long_term;
  in.sim_current = rt::cbrSpatialSimilarity(r.situation.traversability(), &case_f_[cur * rt::kCbrMaxRegions], weights_,
                                            c.features.num_regions, c.sqrt_similarity);
  in.sim_new = clip01(s);
  if (rt::cbrNeedSwitch(c, in)) {
    finishEpisode(r);
    apply(r, best, s, t);
  }
}

void CaseTrainer::noGoal(int robot) { finishEpisode(robots_[static_cast<std::size_t>(robot)]); }

void CaseTrainer::endRun() {
  for (Robot& r : robots_) finishEpisode(r);
}

// Delayed reward: the progress toward the goal per time unit while the case ran.
void CaseTrainer::finishEpisode(Robot& r) {
  if (r.current < 0) return;
  double units = std::max(1.0, static_cast<double>(r.cycles) / options_.cbr.time_units);
  double perf = (r.start_distance - r.situation.features().spatial.goal_distance) / units;
  rt::cbrLearnSuccess(lib_[static_cast<std::size_t>(r.current)], perf);
  r.current = -1;
}

void CaseTrainer::apply(Robot& r, std::size_t index, double spatial, double temporal) {
  double overall = 0.9 * spatial + 0.1 * temporal;
  double threshold = lib_[index].success > 0.8 ? options_.create_successful : options_.create_other;
  if (overall < threshold) index = create(r, index);
  const rt::CbrFeatures& env = r.situation.features();
  rt::CbrCase& c = lib_[index];
  // A case whose last episode did not help is adapted with the runtime's motion rules; one that helped
  // keeps its outputs (its time threshold still follows the motion).
  double scratch[rt::kCbrOutputs];
  std::copy(c.out, c.out + rt::kCbrOutputs, scratch);
  r.time_thresh = rt::cbrMotionAdapt(options_.cbr, env.short_term, env.long_term, c.features.case_time,
                                     c.improvement > 0.0 ? scratch : c.out);
  r.current = static_cast<int>(index);
  r.cycles = 0;
  r.start_distance = env.spatial.goal_distance;
  ++usage_[index].uses;
  activate(index);
  ++stats_.episodes;
}

// A copy of the base case's outputs for the current situation; when the library is full another case
// is forgotten first.
std::size_t CaseTrainer::create(const Robot& r, std::size_t base) {
  rt::CbrCase fresh = lib_[base];
  if (lib_.size() >= static_cast<std::size_t>(options_.max_cases)) {
    std::size_t v = victim(base);
    if (v == lib_.size()) return base;  // a library of one: its only case is the base, nothing to forget
    remove(v);
    ++stats_.forgotten;
  }
  fresh.id = next_id_++;
  fresh.features = r.situation.features();
  fresh.features.case_time = 0.0;
  fresh.success = 0.0;
  fresh.improvement = 0.0;
  fresh.has_adaptation = false;
  for (double& a : fresh.adaptation) a = 0.0;
  lib_.push_back(fresh);
  usage_.push_back(Usage{});
  caseTraversability(lib_.size() - 1);
  ++stats_.created;
  return lib_.size() - 1;
}

// The case to forget (never `keep`): lowest activation (then fewest uses) or fewest uses (then lowest
// activation); the oldest (smallest id) breaks the remaining ties.
std::size_t CaseTrainer::victim(std::size_t keep) const {
  std::size_t v = lib_.size();
  auto key = [&](std::size_t i) {
    const Usage& u = usage_[i];
    double first = options_.forget == ForgetPolicy::kActivation ? u.activation : static_cast<double>(u.uses);
    double second = options_.forget == ForgetPolicy::kActivation ? static_cast<double>(u.uses) : u.activation;
    return std::make_tuple(first, second, lib_[i].id);
  };
  for (std::size_t i = 0; i < lib_.size(); ++i) {
    if (i == keep) continue;
    if (v == lib_.size() || key(i) < key(v)) v = i;
  }
  return v;
}

void CaseTrainer::remove(std::size_t index) {
  lib_.erase(lib_.begin() + static_cast<std::ptrdiff_t>(index));
  usage_.erase(usage_.begin() + static_cast<std::ptrdiff_t>(index));
  auto f = case_f_.begin() + static_cast<std::ptrdiff_t>(index * rt::kCbrMaxRegions);
  case_f_.erase(f, f + rt::kCbrMaxRegions);
  for (Robot& r : robots_) {
    if (r.current == static_cast<int>(index)) r.current = -1;  // its episode is dropped unrewarded
    else if (r.current > static_cast<int>(index)) --r.current;
  }
}

// Spreading activation (Kira & Arkin 2004): all activations decay, the applied case gains 1 and its
// spatial neighbours a share of it.
void CaseTrainer::activate(std::size_t index) {
  int n = options_.cbr.features.num_regions;
  const double* fi = &case_f_[index * rt::kCbrMaxRegions];
  for (std::size_t i = 0; i < lib_.size(); ++i) {
    Usage& u = usage_[i];
    u.activation *= options_.decay;
    if (i == index) {
      u.activation += 1.0;
      continue;
    }
    double s = rt::cbrSpatialSimilarity(fi, &case_f_[i * rt::kCbrMaxRegions], weights_, n, options_.cbr.sqrt_similarity);
    if (s >= options_.neighbour) u.activation += options_.spread * s;
  }
}

CaseLibrary CaseTrainer::library() const {
  CaseLibrary out = fromRuntimeCases(lib_, names_.cases.empty() ? true : names_.modifiable);
  for (std::size_t i = 0; i < out.cases.size(); ++i) {
    Case& c = out.cases[i];
    c.name = fmt::format("LEARNED*{}", c.id);
    for (const Case& old : names_.cases)
      if (old.id == c.id) {
        c.name = old.name;
        c.type = old.type;
      }
    c.uses = usage_[i].uses;
    c.activation = usage_[i].activation;
  }
  return out;
}

Expected<void> CaseTrainer::trainLog(const std::string& path, const std::function<void(const LogProgress&)>& progress,
                                    std::int64_t every) {
  auto reader = sim::RunLogReader::open(path);
  if (!reader) return reader.error();
  LogProgress at;
  if (progress) {
    std::error_code ec;
    const auto size = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
    at.size = ec ? 0 : static_cast<std::uint64_t>(size);
  }
  beginRun(static_cast<int>(reader->header().robots.size()));
  sim::RunLogStep step;
  rt::Obstacle obstacles[rt::kMaxObstacles];
  bool any_goal = false;
  const bool logged_features = reader->header().features && usesLoggedFeatures(*reader->header().features);
  if (reader->header().features && !logged_features) ++stats_.logs_with_other_features;
  for (;;) {
    auto more = reader->next(step);
    if (!more) return more.error();
    if (!*more) break;
    ++stats_.records;
    if (progress && every > 0 && ++at.records % every == 0) {
      at.bytes = reader->bytesRead();
      progress(at);
    }
    if (!step.goal) {
      noGoal(step.robot);
      continue;
    }
    if (step.has_features && logged_features) {
      record(step.robot, rt::Vec2(step.x, step.y), step.heading_deg, rt::Vec2(step.goal->x, step.goal->y),
             step.density.data(), step.distance.data());
      ++stats_.logged_features;
      any_goal = true;
      continue;
    }
    if (step.num_obstacles > 0 && step.obstacles.empty()) {
      const SourceLocation where{path, static_cast<int>(reader->line()), 1};
      if (step.has_features) {
        const sim::RunLogFeatureConfig& f = *reader->header().features;
        return badInput(where, fmt::format("step {} of robot {}: the log's features were computed with {} regions, "
                                        "inflation {} m, density threshold {} and range {} m, the trainer's are {} "
                                        "regions, {} m, {} and {} m, and the record has no 'obstacles' to compute "
                                        "them from (train with --regions {}, or log with --log-obstacles)",
                                        step.step, step.robot, f.regions, f.inflate, f.dense_enough, f.range,
                                        options_.cbr.features.num_regions, options_.cbr.features.inflate,
                                        options_.cbr.features.dense_enough, options_.range, f.regions));
      }
      return badInput(where, fmt::format("step {} of robot {} perceived {} obstacle(s) but the record has no 'obstacles': "
                                      "the trainer needs them (or its features); write the log with `mforge run ... "
                                      "--log FILE --log-obstacles` (or --log-features)",
                                      step.step, step.robot, step.num_obstacles));
    }
    int n = static_cast<int>(std::min<std::size_t>(step.obstacles.size(), rt::kMaxObstacles));
    for (int i = 0; i < n; ++i) {
      const auto& o = step.obstacles[static_cast<std::size_t>(i)];
      obstacles[i].center = rt::Vec2(o.first.x, o.first.y);
      obstacles[i].radius = o.second;
    }
    record(step.robot, rt::Vec2(step.x, step.y), step.heading_deg, rt::Vec2(step.goal->x, step.goal->y), obstacles, n);
    any_goal = true;
  }
  endRun();
  if (!any_goal)
    return badInput(SourceLocation{path, 1, 1},
                    "no step record has a 'goal': the trainer measures progress toward the goal of the logged state "
                    "(log a mission whose state moves to a goal, e.g. GoTo or GoTo_CBR)");
  return {};
}

}  // namespace mforge::casebase
