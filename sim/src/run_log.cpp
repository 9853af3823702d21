// The run log writer (docs/formats/runlog.md).
#include "mforge/sim/run_log.hpp"

#include <fmt/format.h>

#include "mforge/runtime/cbr.hpp"
#include "mforge/runtime/math.hpp"
#include "mforge/sim/run.hpp"

namespace mforge::sim {

std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '\t': o += "\\t"; break;
      default:
        if (c < 0x20) o += fmt::format("\\u{:04x}", c);
        else o += static_cast<char>(c);
    }
  }
  o += '"';
  return o;
}

namespace {

// Shortest round-trip; integers print without a fraction ("1", not "1.0"). Always finite here.
std::string num(double v) {
  if (v == 0.0) return "0";  // folds -0
  return fmt::format("{}", v);
}

// An obstacle coordinate or radius: rounded to 1e-4 m (fmt's correctly rounded fixed form), trailing
// zeros and a bare '.' trimmed, -0 folded ("1.5", "-0.0312", "3"). The features do not need more, and
// at most 4 fraction digits the reader converts exactly with one division (docs/formats/runlog.md).
std::string obstacleNum(double v) {
  std::string s = fmt::format("{:.4f}", v);
  std::size_t end = s.size();
  while (s[end - 1] == '0') --end;
  if (s[end - 1] == '.') --end;
  s.resize(end);
  return s == "-0" ? std::string("0") : s;
}

std::string pt(Vec2 p) { return fmt::format("[{},{}]", num(p.x), num(p.y)); }

std::string names(const std::vector<std::string>& v) {
  std::string o = "[";
  for (std::size_t k = 0; k < v.size(); ++k) o += fmt::format("{}{}", k ? "," : "", jsonString(v[k]));
  return o + "]";
}

// The header's "qlearners" of one robot (docs/formats/runlog.md).
std::string qLearners(const std::vector<RunLogHeader::RobotInfo::QLearnerInfo>& qs) {
  std::string o = ",\"qlearners\":[";
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const auto& q = qs[i];
    o += fmt::format("{}{{\"learner\":{},\"states\":{},\"actions\":{},\"triggers\":{},\"assemblages\":{},"
                     "\"alpha\":{},\"epsilon\":{},\"alpha_decay\":{},\"epsilon_decay\":{},\"gamma\":{},"
                     "\"action_timeout\":{}}}",
                     i ? "," : "", i, q.states, q.actions, names(q.triggers), names(q.assemblages), num(q.alpha),
                     num(q.epsilon), num(q.alpha_decay), num(q.epsilon_decay), num(q.gamma), num(q.action_timeout));
  }
  return o + "]";
}

}  // namespace

void logStepFeatures(const RunLogFeatureConfig& config, const runtime::Obstacle* obstacles, int n, RunLogStep& step) {
  runtime::CbrFeatureConfig cfg;
  cfg.num_regions = config.regions;
  cfg.inflate = config.inflate;
  cfg.dense_enough = config.dense_enough;
  runtime::CbrSpatial spatial;
  const runtime::Vec2 goal(step.goal->x, step.goal->y), position(step.x, step.y);
  runtime::cbrSpatialFeatures(cfg, runtime::worldToEgo(goal, position, step.heading_deg), obstacles, n, config.range,
                              spatial);
  step.density.assign(spatial.density, spatial.density + spatial.num_regions);
  step.distance.assign(spatial.distance, spatial.distance + spatial.num_regions);
  step.has_features = true;
}

void RunLogWriter::header(const RunLogHeader& h) {
  ++records_;
  if (tap_) return tap_->header(h);
  std::string o = fmt::format("{{\"type\":\"header\",\"schema\":\"{}\",\"version\":{},\"mission\":{},\"world\":{},"
                              "\"seed\":{},\"dt\":{},\"max_steps\":{},\"sensor_range\":{},\"sensor_noise\":{},"
                              "\"robot_radius\":0.25,\"robots\":[",
                              kRunLogSchema, kRunLogVersion, jsonString(h.mission), jsonString(h.world), h.seed,
                              num(h.dt), h.max_steps, num(h.sensor_range), num(h.sensor_noise));
  for (std::size_t i = 0; i < h.robots.size(); ++i) {
    const auto& r = h.robots[i];
    if (i) o += ",";
    o += fmt::format("{{\"index\":{},\"name\":{},\"start\":{},\"heading\":{},\"max_vel\":{},\"fsas\":[", i,
                     jsonString(r.name), pt(r.start), num(r.heading_deg), num(r.max_vel));
    for (std::size_t k = 0; k < r.fsas.size(); ++k) o += fmt::format("{}{}", k ? "," : "", jsonString(r.fsas[k]));
    o += fmt::format("],\"states_total\":{}", r.states_total);
    if (!r.qlearners.empty()) o += qLearners(r.qlearners);
    o += "}";
  }
  o += "]";
  if (h.features)
    o += fmt::format(",\"features\":{{\"regions\":{},\"inflate\":{},\"dense_enough\":{},\"range\":{}}}",
                     h.features->regions, num(h.features->inflate), num(h.features->dense_enough),
                     num(h.features->range));
  o += "}\n";
  *out_ << o;
}

void RunLogWriter::step(const RunLogStep& s) {
  ++records_;
  if (tap_) return tap_->step(s);
  std::string o = fmt::format("{{\"type\":\"step\",\"step\":{},\"t\":{},\"robot\":{},\"pose\":{{\"x\":{},\"y\":{},\"heading\":{}}},",
                              s.step, num(s.t), s.robot, num(s.x), num(s.y), num(s.heading_deg));
  o += fmt::format("\"goal\":{}", s.goal ? pt(*s.goal) : std::string("null"));
  o += ",\"fsa\":[";
  for (std::size_t i = 0; i < s.fsas.size(); ++i) {
    if (i) o += ",";
    o += fmt::format("{{\"fsa\":{},\"state\":{},\"task\":{}}}", jsonString(s.fsas[i].fsa), jsonString(s.fsas[i].state),
                     jsonString(s.fsas[i].task));
  }
  o += fmt::format("],\"state\":{}", jsonString(s.fsas.empty() ? std::string() : s.fsas.front().state));
  o += fmt::format(",\"assemblage\":{}", jsonString(s.fsas.empty() ? std::string() : s.fsas.front().task));
  o += ",\"transitions\":[";
  for (std::size_t i = 0; i < s.transitions.size(); ++i) o += fmt::format("{}{}", i ? "," : "", jsonString(s.transitions[i]));
  o += fmt::format("],\"cmd\":[{},{}],\"safe_stop\":{},", num(s.vx), num(s.vy),
                   s.safe_stop ? jsonString(s.safe_stop_reason) : std::string("null"));
  o += fmt::format("\"halted\":{},\"collisions\":{},\"in_collision\":{},\"events\":[", s.halted ? "true" : "false",
                   s.collisions, s.in_collision ? "true" : "false");
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const auto& e = s.events[i];
    o += fmt::format("{}{{\"kind\":\"{}\",\"object\":{},\"code\":{}}}", i ? "," : "", e.kind,
                     e.object < 0 ? std::string("null") : std::to_string(e.object), e.code);
  }
  o += fmt::format("],\"carrying\":{},\"num_obstacles\":{},\"num_objects\":{}",
                   s.carrying < 0 ? std::string("null") : std::to_string(s.carrying), s.num_obstacles, s.num_objects);
  o += ",\"triggers\":[";
  for (std::size_t i = 0; i < s.triggers.size(); ++i)
    o += fmt::format("{}[{},{},{}]", i ? "," : "", jsonString(s.triggers[i].rule), jsonString(s.triggers[i].trigger),
                     s.triggers[i].value ? "true" : "false");
  o += "]";
  if (s.lm)
    o += fmt::format(",\"lm\":{{\"goal\":{},\"obstacle\":{},\"wander\":{},\"sphere\":{},\"persistence\":{},"
                     "\"situation\":{}}}",
                     num(s.lm->goal), num(s.lm->obstacle), num(s.lm->wander), num(s.lm->sphere), s.lm->persistence,
                     jsonString(s.lm->situation));
  if (s.cbr) {
    o += fmt::format(",\"cbr\":{{\"case\":{},\"outputs\":[", s.cbr->case_id);
    for (std::size_t i = 0; i < s.cbr->outputs.size(); ++i) o += fmt::format("{}{}", i ? "," : "", num(s.cbr->outputs[i]));
    o += "]}";
  }
  if (s.has_features) {
    o += ",\"features\":{\"density\":[";
    for (std::size_t i = 0; i < s.density.size(); ++i) o += fmt::format("{}{}", i ? "," : "", num(s.density[i]));
    o += "],\"distance\":[";
    for (std::size_t i = 0; i < s.distance.size(); ++i) o += fmt::format("{}{}", i ? "," : "", num(s.distance[i]));
    o += "]}";
  }
  if (log_obstacles_) {
    o += ",\"obstacles\":[";
    for (std::size_t i = 0; i < s.obstacles.size(); ++i)
      o += fmt::format("{}[{},{},{}]", i ? "," : "", obstacleNum(s.obstacles[i].first.x),
                       obstacleNum(s.obstacles[i].first.y), obstacleNum(s.obstacles[i].second));
    o += "]";
  }
  if (s.has_q) {
    o += ",\"q\":[";
    for (std::size_t i = 0; i < s.q.size(); ++i) {
      const auto& d = s.q[i];
      o += fmt::format("{}{{\"learner\":{},\"state\":{},\"action\":{},\"reward\":{},\"update\":{}}}", i ? "," : "",
                       d.learner, d.state, d.action, num(d.reward), d.update ? "true" : "false");
    }
    o += "]";
  }
  o += "}\n";
  *out_ << o;
}

void RunLogWriter::footer(const RunSummary& r) {
  ++records_;
  if (tap_) return tap_->footer(r);
  std::string o = fmt::format("{{\"type\":\"footer\",\"outcome\":\"{}\",\"completed\":{},\"steps\":{},\"sim_time\":{},"
                              "\"distance\":{},\"collisions\":{},\"states_visited\":{},\"states_total\":{},\"robots\":[",
                              r.completed ? "completed" : "max_steps", r.completed ? "true" : "false", r.steps,
                              num(r.sim_time), num(r.distance), r.collisions, r.states_visited, r.states_total);
  for (std::size_t i = 0; i < r.robots.size(); ++i) {
    const RobotResult& b = r.robots[i];
    o += fmt::format("{}{{\"name\":{},\"completed\":{},\"final_state\":{},\"steps\":{},\"distance\":{},"
                     "\"collisions\":{},\"states_visited\":{},\"states_total\":{}}}",
                     i ? "," : "", jsonString(b.name), b.completed ? "true" : "false", jsonString(b.final_state),
                     b.steps, num(b.distance), b.collisions, b.states_visited, b.states_total);
  }
  o += "]}\n";
  *out_ << o;
}

}  // namespace mforge::sim
