// Helpers for the runtime tests: build small Mission IRs by hand, make sensor frames, integrate motion.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "mforge/runtime/executor.hpp"
#include "mforge/runtime/mission.hpp"

namespace mforge::runtime::testing {

inline Parameter P(const std::string& name, const std::string& raw) {
  Parameter p;
  p.name = name;
  p.value = parseValue(raw);
  p.overridden = true;
  return p;
}

inline State S(const std::string& name, const std::string& assemblage, std::vector<Parameter> params = {}) {
  State s;
  s.name = name;
  s.assemblage = assemblage;
  s.defined_in = "agents.gen:" + assemblage;
  s.parameters = std::move(params);
  return s;
}

inline Rule R(const std::string& from, const std::string& to, const std::string& trigger,
              std::vector<Parameter> params = {}) {
  Rule r;
  r.from = from;
  r.to = to;
  r.trigger = trigger;
  r.defined_in = "agents.gen:" + trigger;
  r.parameters = std::move(params);
  return r;
}

inline Mission missionWith(Fsa fsa, DriveSettings drive = {}) {
  Mission m;
  Robot r;
  r.name = "robot1";
  Output o;
  o.bp_name = "$BP";
  o.bp_class = "movement";
  o.actuator = "DRIVE";
  o.drive = drive;
  o.controller.kind = Controller::Kind::kFsa;
  o.controller.fsa.push_back(std::move(fsa));
  r.outputs.push_back(std::move(o));
  m.robots.push_back(std::move(r));
  return m;
}

inline Fsa fsaOf(std::vector<State> states, std::vector<Rule> rules) {
  Fsa f;
  f.name = "FSA";
  f.states = std::move(states);
  f.rules = std::move(rules);
  return f;
}

inline SensorFrame frameAt(double t, double x, double y, double heading) {
  SensorFrame f;
  f.time = t;
  f.has_pose = true;
  f.pose_time = t;
  f.pose = Pose{x, y, heading};
  f.has_obstacles = true;
  f.obstacles_time = t;
  f.has_objects = true;
  f.objects_time = t;
  return f;
}

// MissionLab's holonomic simulator step: displacement = rotate(u, heading) * dt; the robot turns to
// face its motion when |u| >= ~0.003.
inline void integrate(Pose& p, Vec2 u, double dt) {
  Vec2 d = rotateDeg(u, p.heading_deg) * dt;
  p.x += d.x;
  p.y += d.y;
  if (mlLength(u) > 0.0) p.heading_deg = atan2Deg(d.y, d.x);
}

// Ego position of a world point seen from pose p.
inline Vec2 ego(const Pose& p, double wx, double wy) { return worldToEgo(Vec2(wx, wy), Vec2(p.x, p.y), p.heading_deg); }

}  // namespace mforge::runtime::testing
