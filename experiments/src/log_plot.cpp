#include "mforge/experiments/log_plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include <fmt/format.h>

#include "mforge/experiments/svg_plot.hpp"
#include "mforge/sim/run_log_reader.hpp"

namespace mforge::experiments {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Learning momentum's situations as the log names them, numbered for the situation panel.
constexpr std::array<const char*, 5> kSituations = {"none", "no_movement", "progress", "no_progress_with_obstacles",
                                                    "no_progress_without_obstacles"};

double situationIndex(const std::string& s) {
  for (std::size_t i = 0; i < kSituations.size(); ++i)
    if (s == kSituations[i]) return static_cast<double>(i);
  return kNan;
}

// One value per kept record, for every line of every panel.
struct Columns {
  std::vector<double> step, goal_distance;
  bool any_goal = false, any_lm = false, any_cbr = false;
  std::vector<double> lm_goal, lm_obstacle, lm_wander, lm_sphere, lm_persistence, lm_situation;
  std::vector<double> cbr_case, cbr_goal, cbr_noise, cbr_obstacle, cbr_sphere, cbr_persistence;
  // The logged CBR features (`mforge run --log-features`): per region of the header's count, the
  // obstacle density and the distance to the densest cluster.
  bool any_features = false;
  std::vector<std::vector<double>> density, distance;
  // The task of the robot's first FSA, one lane per task in order of first appearance (at most
  // kMaxLanes; later ones share the last lane, "other").
  std::vector<std::string> lane_names;
  std::vector<double> lane;
  // QLEARN: the reward of each decision this cycle (the last one when several learners decided), on
  // its own step axis (decisions are sparse: thinned only when they alone exceed the point budget), and
  // the assemblage the last decision chose, held until the next one, one lane per assemblage.
  bool any_q = false;
  std::vector<double> q_step, q_reward;
  std::vector<std::string> choice_names;
  std::vector<double> choice;
  double current_choice = kNan;
};

constexpr std::size_t kMaxLanes = 12;

// Even thinning of `count` items to at most `max_points`: one item in `stride`, and always the last.
struct Thinning {
  std::int64_t count = 0, stride = 1, seen = 0;
  Thinning(std::int64_t n, int max_points) : count(n), stride(std::max<std::int64_t>(1, (n + max_points - 1) / max_points)) {}
  bool keepNext() {
    const bool keep = seen % stride == 0 || seen + 1 == count;
    ++seen;
    return keep;
  }
};

double laneOf(const std::string& name, std::vector<std::string>& names) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<double>(i + 1);
  if (names.size() + 1 >= kMaxLanes) {
    if (names.size() + 1 == kMaxLanes) names.push_back("other");
    return static_cast<double>(kMaxLanes);
  }
  names.push_back(name);
  return static_cast<double>(names.size());
}

// The name of the assemblage decision `d` chose, from the header's QLEARN coordinators.
std::string choiceName(const sim::RunLogHeader::RobotInfo& robot, const sim::RunLogStep::QDecision& d) {
  const auto& learners = robot.qlearners;
  if (d.learner >= 0 && static_cast<std::size_t>(d.learner) < learners.size()) {
    const auto& names = learners[static_cast<std::size_t>(d.learner)].assemblages;
    if (d.action >= 0 && static_cast<std::size_t>(d.action) < names.size()) return names[static_cast<std::size_t>(d.action)];
  }
  return fmt::format("action {}", d.action);
}

void keep(const sim::RunLogStep& s, Columns& c) {
  c.step.push_back(static_cast<double>(s.step));
  c.any_goal = c.any_goal || s.goal.has_value();
  c.goal_distance.push_back(s.goal ? std::hypot(s.goal->x - s.x, s.goal->y - s.y) : kNan);
  c.any_lm = c.any_lm || s.lm.has_value();
  c.lm_goal.push_back(s.lm ? s.lm->goal : kNan);
  c.lm_obstacle.push_back(s.lm ? s.lm->obstacle : kNan);
  c.lm_wander.push_back(s.lm ? s.lm->wander : kNan);
  c.lm_sphere.push_back(s.lm ? s.lm->sphere : kNan);
  c.lm_persistence.push_back(s.lm ? static_cast<double>(s.lm->persistence) : kNan);
  c.lm_situation.push_back(s.lm ? situationIndex(s.lm->situation) : kNan);
  c.any_cbr = c.any_cbr || s.cbr.has_value();
  // runtime::cbrOutputSpec order: MoveToGoal_Gain, Noise_Gain, Noise_Persistence, Obstacle_Gain,
  // Obstacle_Sphere, then the bias vector.
  c.cbr_case.push_back(s.cbr ? static_cast<double>(s.cbr->case_id) : kNan);
  c.cbr_goal.push_back(s.cbr ? s.cbr->outputs[0] : kNan);
  c.cbr_noise.push_back(s.cbr ? s.cbr->outputs[1] : kNan);
  c.cbr_persistence.push_back(s.cbr ? s.cbr->outputs[2] : kNan);
  c.cbr_obstacle.push_back(s.cbr ? s.cbr->outputs[3] : kNan);
  c.cbr_sphere.push_back(s.cbr ? s.cbr->outputs[4] : kNan);
  c.any_features = c.any_features || s.has_features;
  for (std::size_t j = 0; j < c.density.size(); ++j) {
    const bool has = s.has_features && j < s.density.size() && j < s.distance.size();
    c.density[j].push_back(has ? s.density[j] : kNan);
    c.distance[j].push_back(has ? s.distance[j] : kNan);
  }
  c.lane.push_back(s.fsas.empty() || s.fsas.front().task.empty() ? kNan : laneOf(s.fsas.front().task, c.lane_names));
  c.choice.push_back(c.current_choice);
}

LineSeries line(const std::string& name, const std::vector<double>& x, const std::vector<double>& y) {
  LineSeries s;
  s.name = name;
  s.x = x;
  s.y = y;
  s.markers = false;
  return s;
}

// One series per lane: the records whose value is that lane.
std::vector<LineSeries> lanes(const std::vector<std::string>& names, const std::vector<double>& x,
                              const std::vector<double>& values) {
  std::vector<LineSeries> out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::vector<double> y(values.size(), kNan);
    for (std::size_t k = 0; k < y.size(); ++k)
      if (values[k] == static_cast<double>(i + 1)) y[k] = values[k];
    out.push_back(line(fmt::format("{} {}", i + 1, names[i]), x, y));
    out.back().markers = true;  // a lone record still shows
  }
  return out;
}

// One line per region of the logged features: region 0 faces the goal, then they go round to the
// left (MissionLab's four: ahead, left, back, right).
std::vector<LineSeries> regionLines(const std::vector<double>& x, const std::vector<std::vector<double>>& values) {
  static constexpr const char* kFour[] = {"ahead (to the goal)", "left", "back", "right"};
  std::vector<LineSeries> out;
  for (std::size_t j = 0; j < values.size(); ++j)
    out.push_back(line(values.size() == 4 ? fmt::format("{} {}", j, kFour[j])
                                          : (j == 0 ? std::string("0 (to the goal)") : fmt::format("{}", j)),
                       x, values[j]));
  return out;
}

LinePlot panel(const std::string& title, const std::string& y_label, std::vector<LineSeries> series,
               bool integer_y = false) {
  LinePlot p;
  p.integer_y = integer_y;
  p.title = title;
  p.x_label = "step (cycle)";
  p.y_label = y_label;
  p.series = std::move(series);
  p.width = 900;
  p.height = 260;
  return p;
}

// Streams the log and calls fn(step) for each of robot's step records.
template <class Fn>
Expected<void> forEachRobotStep(const std::string& log_path, const sim::RunLogReaderOptions& ro, int robot, Fn&& fn) {
  auto reader = sim::RunLogReader::open(log_path, ro);
  if (!reader) return reader.error();
  sim::RunLogStep step;
  for (;;) {
    auto more = reader->next(step);
    if (!more) return more.error();
    if (!*more) return {};
    if (step.robot == robot) fn(step);
  }
}

// One robot's panels, from two passes over the log (the first counts its records, so the thinning's
// stride is known before anything is kept); `steps` gets its record count. No panel when the robot's
// records carry nothing to draw.
Expected<std::vector<LinePlot>> robotPanels(const std::string& log_path, const sim::RunLogReaderOptions& ro,
                                            const sim::RunLogHeader& header, int robot, const LogPlotOptions& options,
                                            std::int64_t& steps) {
  const sim::RunLogHeader::RobotInfo& info = header.robots[static_cast<std::size_t>(robot)];
  std::int64_t decisions = 0;
  steps = 0;
  auto counted = forEachRobotStep(log_path, ro, robot, [&](const sim::RunLogStep& step) {
    ++steps;
    decisions += !step.q.empty();
  });
  if (!counted) return counted.error();
  Thinning records(steps, options.max_points), rewards(decisions, options.max_points);

  Columns c;
  if (header.features) {
    c.density.resize(static_cast<std::size_t>(header.features->regions));
    c.distance.resize(c.density.size());
  }
  auto kept = forEachRobotStep(log_path, ro, robot, [&](const sim::RunLogStep& step) {
    // The choice is followed through every record, so thinning does not lose a decision's effect.
    if (!step.q.empty()) {
      c.any_q = true;
      c.current_choice = laneOf(choiceName(info, step.q.back()), c.choice_names);
      if (rewards.keepNext()) {
        c.q_step.push_back(static_cast<double>(step.step));
        c.q_reward.push_back(step.q.back().reward);
      }
    }
    if (records.keepNext()) keep(step, c);
  });
  if (!kept) return kept.error();

  std::vector<LinePlot> panels;
  if (c.any_goal) panels.push_back(panel("Distance to the goal", "m", {line("to the goal", c.step, c.goal_distance)}));
  if (!c.lane_names.empty())
    panels.push_back(panel("The assemblage running (one lane each)", "lane", lanes(c.lane_names, c.step, c.lane), true));
  if (c.any_lm) {
    panels.push_back(panel("Learning momentum: gains", "gain",
                           {line("goal", c.step, c.lm_goal), line("obstacle", c.step, c.lm_obstacle),
                            line("wander", c.step, c.lm_wander)}));
    panels.push_back(panel("Learning momentum: sphere of influence and wander persistence", "m / cycles",
                           {line("sphere (m)", c.step, c.lm_sphere), line("persistence (cycles)", c.step, c.lm_persistence)}));
    panels.push_back(panel("Learning momentum: situation (1 no movement, 2 progress, 3 blocked, 4 stuck in the open)",
                           "situation", {line("situation", c.step, c.lm_situation)}, true));
  }
  if (c.any_features) {
    panels.push_back(panel("CBR features: obstacle density per region (G, 0 to 1)", "density",
                           regionLines(c.step, c.density)));
    panels.push_back(panel("CBR features: distance to the densest cluster per region (R)", "m",
                           regionLines(c.step, c.distance)));
  }
  if (c.any_cbr) {
    panels.push_back(panel("CBR: the case applied", "case id", {line("case", c.step, c.cbr_case)}, true));
    panels.push_back(panel("CBR: the case's gains", "gain",
                           {line("MoveToGoal_Gain", c.step, c.cbr_goal), line("Noise_Gain", c.step, c.cbr_noise),
                            line("Obstacle_Gain", c.step, c.cbr_obstacle)}));
    panels.push_back(panel("CBR: the case's sphere and noise persistence", "m / cycles",
                           {line("Obstacle_Sphere (m)", c.step, c.cbr_sphere),
                            line("Noise_Persistence (cycles)", c.step, c.cbr_persistence)}));
  }
  if (c.any_q) {
    panels.push_back(
        panel("QLEARN: the assemblage chosen (one lane each)", "lane", lanes(c.choice_names, c.step, c.choice), true));
    LineSeries r = line("reward", c.q_step, c.q_reward);
    r.markers = true;
    panels.push_back(panel(rewards.stride > 1 ? fmt::format("QLEARN: the reward of each decision (one decision in {})", rewards.stride)
                                        : std::string("QLEARN: the reward of each decision"),
                           "reward", {r}));
  }
  if (!panels.empty())  // the top panel names the robot and the thinning
    panels.front().title += fmt::format(" (robot {}{})", info.name,
                                        records.stride > 1 ? fmt::format(", one record in {}", records.stride) : "");
  return panels;
}

}  // namespace

Expected<LogPlot> plotRunLog(const std::string& log_path, const LogPlotOptions& options) {
  if (options.max_points < 2 || options.max_points > 1'000'000)
    return Error{ErrorCode::kUsage, fmt::format("--max-points must be in [2, 1e6], got {}", options.max_points), {}};
  if (options.all_robots && !options.robot.empty())
    return Error{ErrorCode::kUsage, "--robot and --all-robots exclude each other", {}};
  sim::RunLogReaderOptions ro;
  ro.require_footer = false;
  sim::RunLogHeader header;
  {
    auto reader = sim::RunLogReader::open(log_path, ro);
    if (!reader) return reader.error();
    header = reader->header();
  }
  const auto& robots = header.robots;
  if (robots.empty()) return Error{ErrorCode::kBadInput, "the log's header lists no robot", {log_path, 1, 1}};
  std::vector<int> drawn;
  if (options.all_robots) {
    for (std::size_t k = 0; k < robots.size(); ++k) drawn.push_back(static_cast<int>(k));
  } else if (options.robot.empty()) {
    drawn.push_back(0);
  } else {
    int found = -1;
    for (std::size_t k = 0; k < robots.size() && found < 0; ++k)
      if (robots[k].name == options.robot) found = static_cast<int>(k);
    if (found < 0) {
      std::string names;
      for (const auto& r : robots) names += (names.empty() ? "" : ", ") + r.name;
      return Error{ErrorCode::kUsage, fmt::format("{} has no robot '{}' (robots: {})", log_path, options.robot, names), {}};
    }
    drawn.push_back(found);
  }
  LogPlot out;
  std::vector<std::string> pictures;
  for (int robot : drawn) {
    std::int64_t steps = 0;
    auto panels = robotPanels(log_path, ro, header, robot, options, steps);
    if (!panels) return panels.error();
    out.steps += steps;
    if (panels->empty()) continue;  // (with --all-robots) a robot with nothing to draw
    out.robots.push_back(robots[static_cast<std::size_t>(robot)].name);
    for (const LinePlot& p : *panels) {
      out.panels.push_back(p.title);
      pictures.push_back(renderLinePlot(p));
    }
  }
  if (out.robots.empty())
    return Error{ErrorCode::kBadInput,
                 fmt::format("{} has no record with a goal, a running assemblage, learning momentum, CBR or QLEARN "
                             "to draw",
                             drawn.size() == 1 ? fmt::format("robot '{}'", robots[static_cast<std::size_t>(drawn[0])].name)
                                               : std::string("no robot")),
                 {log_path, 1, 1}};
  out.robot = out.robots.front();
  out.svg = stackPictures(pictures);
  return out;
}

}  // namespace mforge::experiments
