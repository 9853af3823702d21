// Mission IR -> Program. The IR names each state's assemblage and each rule's trigger with their
// resolved parameters but not their primitive wiring, so this file holds the runtime's own mapping
// from the standard library names (cdlgen/lib/agents.gen; MissionLab's agents.AuRA.urban where its
// wiring differs, chosen by the entity's `defined_in`) to primitive trees (docs/runtime.md).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "mforge/runtime/program.hpp"
#include "mforge/runtime/qlearn.hpp"

namespace mforge::runtime {
namespace {

struct ClassName {
  const char* name;
  int bit;
};
const ClassName kClassNames[] = {
    {"Mine", 0}, {"Mines", 0}, {"Can", 0}, {"Cans", 0}, {"Biohazard", 0}, {"Victim", 0}, {"Victims", 0},
    {"Hostage", 0}, {"Hostages", 0}, {"Biological_Agent", 0}, {"Biological_Agents", 0},
    {"Enemy", 1}, {"Enemies", 1}, {"Enemy_Robot", 1}, {"Enemy_Robots", 1}, {"Red_Flag", 1}, {"Red_Flags", 1},
    {"Biohazard_Sign", 1}, {"Red_Robot", 1},
    {"Flag", 2}, {"Flags", 2}, {"Possible_Victim", 2}, {"Possible_Victims", 2},
    {"EOD_Area", 3}, {"EOD_Areas", 3}, {"Basket", 3}, {"Baskets", 3}, {"Chemical_Agent", 3},
    {"Chemical_Agents", 3}, {"Biohazard_Container", 3}, {"Green_Robot", 3},
    {"Rock", 4}, {"Rocks", 4}, {"Safe_Material", 4},
    {"Trees_and_Shrubs", 5},
    {"Home_Base", 6}, {"Start_Place", 6},
    {"Unknown_Object", 7}, {"Unknown_Objects", 7}, {"Possible_Biohazard", 7},
    {"Hiding_Place", 8}, {"Hiding_Places", 8}, {"Possible_Hostage", 8}, {"Possible_Hostages", 8},
    {"Radioactive_Material", 8}, {"Radioactive_Materials", 8},
    {"Banana", 9}, {"Yellow_Robot", 9},
    {"Friendly_Robot", 10}, {"Friendly_Robots", 10}, {"Blue_Robot", 10},
};

class Compiler {
 public:
  Compiler(const Mission& m, Program& p, LoadError& e) : mission_(m), prog_(p), err_(e) {}
  void setInputs(const CompileInputs* inputs) { inputs_ = inputs; }

  bool robot(int index);

 private:
  bool fail(const std::string& msg) {
    err_.message = context_ + msg;
    return false;
  }
  bool controller(const Controller& c, int& fsa_index, int& behavior_index);
  bool fsa(const Fsa& f, int& out_index);
  bool state(const State& s, int& behavior);
  bool trigger(const Rule& r, int& root);
  bool goToLm(const std::vector<Parameter>& ps, Behavior& b);
  bool goToCbr(const State& s, Behavior& b);
  bool qlearn(const Coordinator& c, int& behavior);

  // parameter readers (false + error on a wrong type)
  bool num(const std::vector<Parameter>& ps, const char* name, double def, double& out);
  bool point(const std::vector<Parameter>& ps, const char* name, Vec2 def, Vec2& out);
  bool classes(const std::vector<Parameter>& ps, const char* name, std::uint32_t def, std::uint32_t& out);

  int addSchema(const SchemaNode& n) {
    prog_.schemas.push_back(n);
    if (n.kind == SchemaKind::kAvoidObstacles || n.kind == SchemaKind::kSwirlObstacles ||
        n.kind == SchemaKind::kMoveToFreeSpace) {
      prog_.uses_obstacles = true;
      if (n.range > prog_.max_obstacle_range) prog_.max_obstacle_range = n.range;
    }
    if (n.kind == SchemaKind::kMoveToObject || n.kind == SchemaKind::kAvoidObjects || n.kind == SchemaKind::kIntercept)
      noteObjects(n.range);
    if (n.kind == SchemaKind::kAvoidPast) prog_.uses_past_grid = true;
    return static_cast<int>(prog_.schemas.size()) - 1;
  }
  void noteObjects(double range) {
    prog_.uses_objects = true;
    if (range > prog_.max_object_range) prog_.max_object_range = range;
  }
  int addTrigger(const TriggerNode& n) {
    prog_.triggers.push_back(n);
    if (n.kind == TriggerKind::kIsAnObject || n.kind == TriggerKind::kNear) noteObjects(n.range);
    if (n.kind == TriggerKind::kDetectSound) prog_.uses_sound = true;
    return static_cast<int>(prog_.triggers.size()) - 1;
  }

  const Mission& mission_;
  const CompileInputs* inputs_ = nullptr;
  Program& prog_;
  LoadError& err_;
  std::string context_;
};

bool isUrban(const std::string& defined_in) { return defined_in.rfind("agents.AuRA.urban:", 0) == 0; }

// The runtime knows the wiring of the standard libraries' entities by name. An entity of the same name
// defined elsewhere (in the mission itself, or in a user library) may be wired differently, so it is
// refused rather than run with the wrong primitives. "" (a hand-built IR) counts as standard.
bool standardLibrary(const std::string& defined_in) {
  if (defined_in.empty()) return true;
  std::string file = defined_in.substr(0, defined_in.find(':'));
  return file == "agents.gen" || file == "agents.AuRA" || file == "agents.AuRA.urban" ||
         file == "agents.AuRA.naval" || file == "agents.UGV";
}

bool Compiler::num(const std::vector<Parameter>& ps, const char* name, double def, double& out) {
  out = def;
  const Parameter* p = findParameter(ps, name);
  if (!p || p->value.kind == ValueKind::kNone) return true;
  if (p->value.kind == ValueKind::kNumber && isFinite(p->value.number)) { out = p->value.number; return true; }
  if (p->value.kind == ValueKind::kBool) { out = p->value.boolean ? 1.0 : 0.0; return true; }
  return fail(std::string("parameter %") + name + " = {" + p->value.raw + "} is not a finite number");
}

bool Compiler::point(const std::vector<Parameter>& ps, const char* name, Vec2 def, Vec2& out) {
  out = def;
  const Parameter* p = findParameter(ps, name);
  if (!p || p->value.kind == ValueKind::kNone) return true;
  if ((p->value.kind == ValueKind::kPoint || (p->value.kind == ValueKind::kList && p->value.list.size() >= 2)) &&
      isFinite(p->value.list[0]) && isFinite(p->value.list[1])) {
    out = Vec2(p->value.list[0], p->value.list[1]);
    return true;
  }
  return fail(std::string("parameter %") + name + " = {" + p->value.raw + "} is not a location {x, y}");
}

bool Compiler::classes(const std::vector<Parameter>& ps, const char* name, std::uint32_t def, std::uint32_t& out) {
  out = def;
  const Parameter* p = findParameter(ps, name);
  if (!p || p->value.kind == ValueKind::kNone) return true;
  const Value& v = p->value;
  if (v.kind == ValueKind::kNumber) {
    if (v.number >= 0.0 && v.number <= 4294967295.0 && std::floor(v.number) == v.number) {
      out = static_cast<std::uint32_t>(v.number);
      return true;
    }
  } else if (v.kind == ValueKind::kObjectClasses) {
    out = 0;
    for (const std::string& c : v.classes) {
      std::uint32_t bits = 0;
      if (!classBitsForName(c, bits)) return fail("unknown object class '" + c + "' in %" + name);
      out |= bits;
    }
    return true;
  } else if (v.kind == ValueKind::kText && v.text.find('|') != std::string::npos) {
    // cfgedit's CheckBox choices OR-ed together: {Flags | Hiding_Places}.
    out = 0;
    std::size_t start = 0;
    const std::string& t = v.text;
    for (std::size_t i = 0; i <= t.size(); ++i) {
      if (i < t.size() && t[i] != '|') continue;
      std::string part = t.substr(start, i - start);
      start = i + 1;
      std::size_t b = part.find_first_not_of(" \t"), e = part.find_last_not_of(" \t");
      if (b == std::string::npos) return fail(std::string("empty class in %") + name + " = {" + v.raw + "}");
      part = part.substr(b, e - b + 1);
      std::uint32_t bits = 0;
      if (!classBitsForName(part, bits)) {
        double d = 0.0;
        char* endp = nullptr;
        d = std::strtod(part.c_str(), &endp);
        if (endp == part.c_str() || *endp != '\0' || d < 0.0 || std::floor(d) != d || d > 4294967295.0)
          return fail("unknown object class '" + part + "' in %" + name);
        bits = static_cast<std::uint32_t>(d);
      }
      out |= bits;
    }
    return true;
  }
  return fail(std::string("parameter %") + name + " = {" + v.raw + "} is not an object class list");
}

bool Compiler::robot(int index) {
  if (index < 0 || index >= static_cast<int>(mission_.robots.size()))
    return fail("robot index " + std::to_string(index) + " out of range (the mission has " +
                std::to_string(mission_.robots.size()) + " robots)");
  const Robot& r = mission_.robots[static_cast<std::size_t>(index)];
  prog_.robot_name = r.name;
  context_ = "robot '" + r.name + "': ";
  const Output* movement = nullptr;
  const Output* pantilt = nullptr;
  for (const Output& o : r.outputs) {
    bool is_drive = o.actuator == "DRIVE" || o.actuator == "DRIVE_W_SPIN" || o.actuator == "MOVE_ROBOT";
    if (o.bp_class == "movement" && is_drive) {
      if (movement) return fail("more than one movement output");
      movement = &o;
    } else if (o.actuator == "PANTILT") {
      if (pantilt) return fail("more than one PANTILT output");
      pantilt = &o;
    } else {
      return fail("output " + o.bp_name + " (" + o.bp_class + ") uses actuator " + o.actuator +
                  ", which the runtime does not implement");
    }
  }
  if (!movement) return fail("no movement output (DRIVE)");
  const DriveSettings& d = movement->drive;
  if (!isFinite(d.max_vel) || !isFinite(d.base_vel) || !isFinite(d.cautious_vel) || d.max_vel < 0.0 ||
      d.cautious_vel < 0.0)
    return fail("DRIVE settings must be finite and max_vel, cautious_vel >= 0");
  prog_.drive.max_vel = d.max_vel;
  prog_.drive.base_vel = d.base_vel;
  prog_.drive.cautious_vel = d.cautious_vel;
  prog_.drive.cautious_mode = d.cautious_mode;
  prog_.drive.spin_variant = movement->actuator == "DRIVE_W_SPIN";

  std::string robot_context = context_;
  if (!controller(movement->controller, prog_.root_fsa, prog_.root_behavior)) return false;
  if (pantilt) {
    context_ = robot_context + "camera output " + pantilt->bp_name + ": ";
    if (!controller(pantilt->controller, prog_.pantilt_fsa, prog_.pantilt_behavior)) return false;
    prog_.has_pantilt = true;
  }
  return true;
}

bool Compiler::controller(const Controller& c, int& fsa_index, int& behavior_index) {
  switch (c.kind) {
    case Controller::Kind::kFsa: {
      if (c.fsa.size() != 1) return fail("FSA controller without exactly one FSA");
      return fsa(c.fsa[0], fsa_index);
    }
    case Controller::Kind::kAgent: {
      State s;
      s.name = "(agent)";
      s.assemblage = c.agent;
      s.parameters = c.parameters;
      return state(s, behavior_index);
    }
    case Controller::Kind::kCoordinator:
      if (c.coordinator.size() == 1 && c.coordinator[0].kind == "QLEARN") return qlearn(c.coordinator[0], behavior_index);
      return fail("an inline " + (c.coordinator.empty() ? std::string("coordinator") : c.coordinator[0].kind) +
                  " controller is not implemented by the runtime (only library assemblages and FSAs)");
    case Controller::Kind::kNone: break;
  }
  return fail("the output has no controller");
}

bool Compiler::fsa(const Fsa& f, int& out_index) {
  std::string saved = context_;
  out_index = static_cast<int>(prog_.fsas.size());
  prog_.fsas.push_back(FsaEntry());
  int first_state = static_cast<int>(prog_.states.size());
  int start = -1;
  for (std::size_t i = 0; i < f.states.size(); ++i) {
    StateEntry e;
    e.name = f.states[i].name;
    e.label = f.states[i].label;
    e.assemblage = f.states[i].assemblage;
    prog_.states.push_back(e);
    if (e.name == "Start") start = first_state + static_cast<int>(i);
  }
  {
    FsaEntry& fe = prog_.fsas[static_cast<std::size_t>(out_index)];
    fe.name = f.name;
    fe.first_state = first_state;
    fe.num_states = static_cast<int>(f.states.size());
    fe.start = start;
  }
  if (start < 0) return fail("FSA " + (f.name.empty() ? f.label : f.name) + " has no state named Start");
  auto stateIndex = [&](const std::string& name) {
    for (std::size_t i = 0; i < f.states.size(); ++i)
      if (f.states[i].name == name) return first_state + static_cast<int>(i);
    return -1;
  };
  for (std::size_t i = 0; i < f.states.size(); ++i) {
    const State& s = f.states[i];
    context_ = saved + "state '" + s.name + "'" + (s.label.empty() ? "" : " |" + s.label + "|") + ": ";
    int b = -1;
    if (!state(s, b)) return false;
    StateEntry& e = prog_.states[static_cast<std::size_t>(first_state) + i];
    e.behavior = b;
    // The state's rules in file order.
    e.first_rule = static_cast<int>(prog_.rules.size());
    for (const Rule& r : f.rules) {
      if (r.from != s.name) continue;
      RuleEntry re;
      re.to = stateIndex(r.to);
      if (re.to < 0) return fail("rule to unknown state '" + r.to + "'");
      re.trigger_name = r.trigger;
      context_ = saved + "rule " + r.from + " -> " + r.to + ": ";
      re.first_node = static_cast<int>(prog_.triggers.size());
      if (!trigger(r, re.trigger)) return false;
      re.num_nodes = static_cast<int>(prog_.triggers.size()) - re.first_node;
      prog_.rules.push_back(re);
      StateEntry& e2 = prog_.states[static_cast<std::size_t>(first_state) + i];
      e2.num_rules++;
    }
  }
  for (const Rule& r : f.rules)
    if (stateIndex(r.from) < 0) return fail("rule from unknown state '" + r.from + "'");
  context_ = saved;
  return true;
}

bool Compiler::state(const State& s, int& behavior) {
  const std::string& a = s.assemblage;
  const std::vector<Parameter>& ps = s.parameters;
  bool urban = isUrban(s.defined_in);
  Behavior b;
  b.first_schema = static_cast<int>(prog_.schemas.size());
  auto finish = [&]() {
    b.num_schemas = static_cast<int>(prog_.schemas.size()) - b.first_schema;
    prog_.behaviors.push_back(b);
    behavior = static_cast<int>(prog_.behaviors.size()) - 1;
    return true;
  };
  auto notImplemented = [&](const char* primitive) {
    return fail("assemblage '" + a + "'" + (s.defined_in.empty() ? "" : " (" + s.defined_in + ")") +
                " uses primitive " + primitive + ", which the runtime does not implement");
  };
  if (!s.sub_fsa.empty()) {
    int fi = -1;
    std::string saved = context_;
    if (!fsa(s.sub_fsa[0], fi)) return false;
    context_ = saved;
    b.kind = BehaviorKind::kSubFsa;
    b.sub_fsa = fi;
    return finish();
  }
  if (s.coordinator.size() == 1 && s.coordinator[0].kind == "QLEARN") return qlearn(s.coordinator[0], behavior);
  if (!s.coordinator.empty())
    return fail("inline " + s.coordinator[0].kind + " is not implemented by the runtime (only library assemblages)");
  if (a.empty()) return fail("unresolved behavior (no assemblage)");
  if (!standardLibrary(s.defined_in))
    return fail("assemblage '" + a + "' is defined in " + s.defined_in +
                "; the runtime implements the standard library's assemblages only (agents.gen, agents.AuRA*)");

  // Obs(sphere, margin) with the given range, weight.
  auto obs = [&](double w, double sphere, double margin, double range) {
    SchemaNode n;
    n.kind = SchemaKind::kAvoidObstacles;
    n.weight = w; n.a = sphere; n.b = margin; n.range = range;
    addSchema(n);
  };
  // $Wander's own %persistence (10) if the IR carries it.
  double persistence = 10.0;
  if (!num(ps, "persistence", 10.0, persistence)) return false;
  if (std::floor(persistence) != persistence || persistence < -1e6 || persistence > 1e6)
    return fail("parameter %persistence must be a whole number of cycles");
  auto wnd = [&](double w, int) {
    SchemaNode n;
    n.kind = SchemaKind::kNoise;
    n.weight = w; n.persistence = static_cast<int>(persistence);
    addSchema(n);
  };
  // The shared "move to object + Obs + Wnd (+ Tel, which is exactly zero)" shape.
  auto toObjectShape = [&](std::uint32_t def_classes, double def_gain, double def_avoid, double def_sphere,
                           double def_margin) {
    std::uint32_t cls = 0;
    double g = 0, av = 0, wg = 0, sp = 0, mg = 0;
    if (!classes(ps, "Objects", def_classes, cls) || !num(ps, "move_to_object_gain", def_gain, g) ||
        !num(ps, "avoid_obstacle_gain", def_avoid, av) || !num(ps, "wander_gain", 0.0, wg) ||
        !num(ps, "avoid_obstacle_sphere", def_sphere, sp) || !num(ps, "avoid_obstacle_safety_margin", def_margin, mg))
      return false;
    SchemaNode n;
    n.kind = SchemaKind::kMoveToObject;
    n.weight = g; n.classes = cls; n.range = 1000.0;
    addSchema(n);
    obs(av, sp, mg, 1000.0);
    wnd(wg, 10);
    return finish();
  };

  if (a == "GoTo") {
    Vec2 goal;
    double g = 0, wg = 0, av = 0, sp = 0, mg = 0;
    if (!point(ps, "Goal_Location", Vec2(1.0, 1.0), goal) || !num(ps, "move_to_location_gain", 1.0, g) ||
        !num(ps, "wander_gain", 0.0, wg) || !num(ps, "avoid_obstacle_gain", urban ? 0.03 : 1.0, av) ||
        !num(ps, "avoid_obstacle_sphere", urban ? 1.5 : 3.0, sp) ||
        !num(ps, "avoid_obstacle_safety_margin", 0.5, mg))
      return false;
    SchemaNode n;
    n.kind = SchemaKind::kMoveToGoal;
    n.weight = g; n.goal = goal;
    addSchema(n);
    obs(av, sp, mg, 1000.0);
    wnd(wg, 10);
    return finish();
  }
  if (a == "MoveTo" || a == "MoveToward") {
    if (urban && a == "MoveToward") return toObjectShape(1u << 7, 1.0, 1.0, 2.2, 0.3);
    return toObjectShape(0u, 1.0, 1.0, 3.0, 0.5);
  }
  if (a == "Intercept") {  // mforge's own (agents.gen): MoveTo's shape with INTERCEPT for MOVE_TO
    std::uint32_t cls = 0;
    double g = 0, lead = 0, av = 0, wg = 0, sp = 0, mg = 0;
    if (!classes(ps, "Objects", 0u, cls) || !num(ps, "intercept_gain", 1.0, g) ||
        !num(ps, "max_lead_time", 30.0, lead) || !num(ps, "avoid_obstacle_gain", 1.0, av) ||
        !num(ps, "wander_gain", 0.0, wg) || !num(ps, "avoid_obstacle_sphere", 3.0, sp) ||
        !num(ps, "avoid_obstacle_safety_margin", 0.5, mg))
      return false;
    if (!(lead >= 0.0 && lead <= 1e6)) return fail("parameter %max_lead_time must be in [0, 1e6] seconds");
    SchemaNode n;
    n.kind = SchemaKind::kIntercept;
    n.weight = g; n.a = lead; n.classes = cls; n.range = 1000.0;
    addSchema(n);
    obs(av, sp, mg, 1000.0);
    wnd(wg, 10);
    return finish();
  }
  if (a == "Follow") return toObjectShape(1u << 10, 1.0, 0.5, 1.2, 0.3);
  if (a == "StayWith") return toObjectShape(1u << 0, 1.0, 0.5, 1.2, 0.3);
  if (a == "MoveAway") {
    std::uint32_t cls = 0;
    double g = 0, av = 0, wg = 0, sp = 0, mg = 0;
    if (!classes(ps, "Objects", urban ? (1u << 1) : 0u, cls) || !num(ps, "move_away_object_gain", 1.0, g) ||
        !num(ps, "avoid_obstacle_gain", urban ? 0.5 : 0.33, av) || !num(ps, "wander_gain", 0.1, wg) ||
        !num(ps, "avoid_obstacle_sphere", urban ? 1.2 : 0.5, sp) ||
        !num(ps, "avoid_obstacle_safety_margin", 0.3, mg))
      return false;
    SchemaNode n;
    n.kind = SchemaKind::kAvoidObjects;
    n.weight = g; n.a = 1.0; n.b = 0.5; n.classes = cls; n.range = 1000.0;
    addSchema(n);
    obs(av, sp, mg, 1000.0);
    wnd(wg, 10);
    return finish();
  }
  if (a == "Wander") {
    double curious = 0, cautious = 0;
    if (!num(ps, "curious", 0.8, curious) || !num(ps, "cautious", 0.5, cautious)) return false;
    wnd(0.8, 10);
    if (urban) {
      obs(cautious, 1.5, 0.3, 2.0);
    } else {
      SchemaNode n;  // AVOID_OBJECTS(1.0, 0.5) on every object within 2 m (classes {0}, removed)
      n.kind = SchemaKind::kAvoidObjects;
      n.weight = cautious; n.a = 1.0; n.b = 0.5; n.classes = 0; n.remove_these = true; n.range = 2.0;
      addSchema(n);
    }
    SchemaNode f;
    f.kind = SchemaKind::kMoveToFreeSpace;
    f.weight = curious; f.a = 2.0; f.range = 2.0;
    addSchema(f);
    return finish();
  }
  if (a == "MoveAhead") {
    double h = 0, g = 0, av = 0, wg = 0, sp = 0, mg = 0;
    if (!num(ps, "desired_heading", 0.0, h) || !num(ps, "move_ahead_gain", 1.0, g) ||
        !num(ps, "avoid_obstacles_gain", 0.33, av) || !num(ps, "wander_gain", 0.0, wg) ||
        !num(ps, "avoid_obstacle_sphere", 0.5, sp) || !num(ps, "avoid_obstacle_safety_margin", 0.3, mg))
      return false;
    SchemaNode n;
    n.kind = SchemaKind::kMoveAhead;
    n.weight = g; n.a = h;
    addSchema(n);
    obs(av, sp, mg, 1000.0);
    wnd(wg, 10);
    return finish();
  }
  if (a == "Stop") return finish();  // NOOP: a COOP of no members outputs zero
  if (a == "Terminate") { b.kind = BehaviorKind::kHalt; return finish(); }
  if (a == "TerminateMission") { b.kind = BehaviorKind::kTerminateMission; return finish(); }
  if (a == "PickUp") {
    b.kind = BehaviorKind::kPickUp;
    b.range = urban ? 15.0 : 1.0;
    if (!classes(ps, "Objects", urban ? 1u : 0u, b.classes)) return false;
    noteObjects(b.range);
    return finish();
  }
  if (a == "PutInBasket" || a == "PutInEOD" || a == "DropObject") {
    b.kind = BehaviorKind::kDrop;
    if (a == "PutInBasket") { b.classes = 3u; b.range = 1.0; }
    else if (a == "PutInEOD") { b.classes = 1u; b.range = 15.0; }
    else { b.classes = 1u << 3; b.range = 1000.0; }
    noteObjects(b.range);
    return finish();
  }
  if (a == "Spin") return notImplemented("SPIN");
  if (a == "GoTo_LM") return goToLm(ps, b) && finish();
  if (a == "GoTo_CBR" || a == "GoToOutdoor_CBR") return goToCbr(s, b) && finish();
  if (a == "ResetWorld") { b.kind = BehaviorKind::kResetWorld; return finish(); }  // ends the episode
  if (a == "COOP" || a == "FSA")
    return fail("inline " + a + " network is not implemented by the runtime (only library assemblages)");
  return fail("assemblage '" + a + "'" + (s.defined_in.empty() ? "" : " (" + s.defined_in + ")") +
              " is not implemented by the runtime");
}

// GoTo_LM (agents.gen / agents.AuRA.urban): COOP{MoveToGoal, AVOID_OBSTACLES(sphere =
// LM_sphere_of_influence, margin), NOISE(LM_wander_persistence), Telop} with the weights LM_move_to_goal_gain,
// LM_object_gain, LM_wander_gain. The CDL values are the DATABASE nodes' initial values, in effect until
// the robot's learning-momentum routine first writes the keys (PRIMITIVES.md §5).
bool Compiler::goToLm(const std::vector<Parameter>& ps, Behavior& b) {
  Vec2 goal;
  double g = 0, av = 0, sp = 0, mg = 0, ng = 0;
  if (!point(ps, "Goal_Location", Vec2(1.0, 1.0), goal) || !num(ps, "move_to_goal_gain", 1.0, g) ||
      !num(ps, "avoid_obstacle_gain", 1.0, av) || !num(ps, "avoid_obstacle_sphere", 3.0, sp) ||
      !num(ps, "avoid_obstacle_safety_margin", 0.5, mg) || !num(ps, "noise_gain", 0.0, ng))
    return false;
  b.kind = BehaviorKind::kCoop;
  SchemaNode n;
  n.kind = SchemaKind::kMoveToGoal;
  n.weight = g; n.goal = goal; n.lm = LmBinding::kGoal;
  addSchema(n);
  SchemaNode o;
  o.kind = SchemaKind::kAvoidObstacles;
  o.weight = av; o.a = sp; o.b = mg; o.range = 1000.0; o.lm = LmBinding::kObstacle;
  addSchema(o);
  SchemaNode w;
  w.kind = SchemaKind::kNoise;
  w.weight = ng; w.persistence = 10; w.lm = LmBinding::kWander;
  addSchema(w);
  prog_.uses_lm = true;
  return true;
}

// GoTo_CBR / GoToOutdoor_CBR (agents.AuRA.urban; our agents.gen wires them the same way):
// CBRAgent(CBRGetCase(goal), COOP{MoveToGoal w = MoveToGoal_Gain, AVOID_OBSTACLES(Obstacle_Sphere,
// margin) w = Obstacle_Gain, NOISE(Noise_Persistence) w = Noise_Gain, HeadRelUnitV(goal, Bias_Vector_X,
// Bias_Vector_Y) w = Bias_Vector_Gain}). The outdoor variant swirls (SWIRL_STATIC_OBSTACLES takes the
// case's obstacle gain) and keeps an AVOID_OBSTACLES of fixed gain %avoid_obstacle_gain (0.5) with the
// case's sphere; both use %obstacle_safety_margin. Every bound value is a DATABASE_* read of what the
// CBR controller posted (0 until it first runs). The case library comes from CompileInputs.
bool Compiler::goToCbr(const State& s, Behavior& b) {
  const std::vector<Parameter>& ps = s.parameters;
  if (!inputs_ || !inputs_->cbr_cases)
    return fail("assemblage '" + s.assemblage + "' uses primitive CBRGetCase, which needs a case library; none was given "
                "(MissionLab reads cbr_behavioral_select.cases; mforge run --cases FILE)");
  if (!inputs_->cbr.valid()) return fail("the CBR settings are not valid");
  for (const CbrCase& c : *inputs_->cbr_cases)
    if (c.features.spatial.num_regions != inputs_->cbr.features.num_regions)
      return fail("CBR case " + std::to_string(c.id) + " has " + std::to_string(c.features.spatial.num_regions) +
                  " regions; the controller uses " + std::to_string(inputs_->cbr.features.num_regions));
  bool outdoor = s.assemblage == "GoToOutdoor_CBR";
  Vec2 goal;
  double margin = 0.5, fixed_gain = 0.5;
  if (!point(ps, "Goal_Location", Vec2(1.0, 1.0), goal)) return false;
  if (outdoor ? !num(ps, "obstacle_safety_margin", 0.5, margin) || !num(ps, "avoid_obstacle_gain", 0.5, fixed_gain)
              : !num(ps, "avoid_obstacle_safety_margin", 0.5, margin))
    return false;
  b.kind = BehaviorKind::kCbr;
  b.cbr_goal = goal;
  b.cbr_range = 1000.0;
  auto add = [&](SchemaKind kind, CbrBinding binding, double weight) {
    SchemaNode n;
    n.kind = kind;
    n.weight = weight;
    n.goal = goal;
    n.b = margin;
    n.range = 1000.0;
    n.persistence = 0;
    n.cbr = binding;
    addSchema(n);
  };
  add(SchemaKind::kMoveToGoal, CbrBinding::kGoal, 0.0);
  add(outdoor ? SchemaKind::kSwirlObstacles : SchemaKind::kAvoidObstacles, CbrBinding::kObstacle, 0.0);
  add(SchemaKind::kNoise, CbrBinding::kNoise, 0.0);
  add(SchemaKind::kBiasVector, CbrBinding::kBias, 0.0);
  if (outdoor) add(SchemaKind::kAvoidObstacles, CbrBinding::kSphere, fixed_gain);
  if (!prog_.uses_cbr) {  // one robot-global controller, whichever state runs it
    prog_.uses_cbr = true;
    prog_.cbr = inputs_->cbr;
    prog_.cbr_cases = *inputs_->cbr_cases;
    if (inputs_->cbr_case_names) prog_.cbr_case_names = *inputs_->cbr_case_names;
  }
  return true;
}

// QLEARN(triggers[...], society[...], reinforcers[...] = {state, action, value}, QfileName, ActionTimeout,
// alpha, alphaDecay, random, randomDecay): its triggers and society members must be library triggers and
// assemblages (the IR does not keep an inline primitive network's wiring).
bool Compiler::qlearn(const Coordinator& c, int& behavior) {
  std::vector<const CoordinatorMember*> trig, soc, reinf;
  for (const CoordinatorMember& m : c.members) {
    if (m.list == "triggers") trig.push_back(&m);
    else if (m.list == "society") soc.push_back(&m);
    else if (m.list == "reinforcers") reinf.push_back(&m);
    else return fail("QLEARN member list '" + m.list + "' is not triggers, society or reinforcers");
  }
  if (soc.empty()) return fail("QLEARN has no society (no assemblage to choose)");
  if (static_cast<int>(soc.size()) > kQMaxActions)
    return fail("QLEARN has " + std::to_string(soc.size()) + " society members; the runtime allows " +
                std::to_string(kQMaxActions));
  if (static_cast<int>(trig.size()) > kQMaxTriggers)
    return fail("QLEARN has " + std::to_string(trig.size()) + " triggers; the runtime allows " +
                std::to_string(kQMaxTriggers));
  const long actions = static_cast<long>(soc.size());
  const long states = actions << trig.size();
  if (states * actions > kQMaxEntries)
    return fail("QLEARN's Q table would have " + std::to_string(states * actions) + " entries; the runtime allows " +
                std::to_string(kQMaxEntries));
  QLearnEntry q;
  const std::vector<Parameter>& ps = c.parameters;
  if (!num(ps, "ActionTimeout", 300.0, q.action_timeout) || !num(ps, "alpha", 0.1, q.alpha) ||
      !num(ps, "alphaDecay", 1.0, q.alpha_decay) || !num(ps, "random", 0.1, q.epsilon) ||
      !num(ps, "randomDecay", 1.0, q.epsilon_decay))
    return false;
  auto unit = [](double v) { return v >= 0.0 && v <= 1.0; };
  if (!unit(q.alpha) || !unit(q.alpha_decay) || !unit(q.epsilon) || !unit(q.epsilon_decay))
    return fail("QLEARN's alpha, alphaDecay, random and randomDecay must lie in [0, 1]");
  if (q.action_timeout < 1.0) return fail("QLEARN's ActionTimeout must be at least 1 cycle");
  std::string saved = context_;
  // Triggers: each a library trigger, compiled like a rule's.
  q.first_trigger = static_cast<int>(prog_.qlearn_triggers.size());
  q.first_trigger_node = static_cast<int>(prog_.triggers.size());
  for (const CoordinatorMember* m : trig) {
    if (m->agent.empty()) return fail("QLEARN trigger [" + m->index + "] has no trigger");
    context_ = saved + "QLEARN trigger [" + m->index + "]: ";
    Rule r;
    r.trigger = m->agent;
    r.defined_in = m->defined_in;  // the library's wiring and defaults (urban or ours), as for a rule
    r.parameters = m->parameters;
    int root = -1;
    if (!trigger(r, root)) return false;
    prog_.qlearn_triggers.push_back(root);
    prog_.qlearn_trigger_names.push_back(m->agent);
  }
  q.num_triggers = static_cast<int>(trig.size());
  q.num_trigger_nodes = static_cast<int>(prog_.triggers.size()) - q.first_trigger_node;
  // Society: each a library assemblage, compiled like a state's.
  Behavior b;
  b.kind = BehaviorKind::kQLearn;
  b.first_schema = static_cast<int>(prog_.schemas.size());
  std::vector<int> members;
  for (const CoordinatorMember* m : soc) {
    context_ = saved + "QLEARN society [" + m->index + "]: ";
    if (m->agent == "QLEARN" || m->agent == "COOP" || m->agent == "FSA")
      return fail("an inline " + m->agent + " network is not implemented by the runtime (only library assemblages)");
    State s;
    s.name = m->index;
    s.assemblage = m->agent;
    s.defined_in = m->defined_in;  // as for a state
    s.parameters = m->parameters;
    int mb = -1;
    if (!state(s, mb)) return false;
    members.push_back(mb);
    prog_.qlearn_action_names.push_back(m->agent);
  }
  context_ = saved;
  // Reinforcers: {state, action, value}, -1000 = any.
  q.first_reinforcer = static_cast<int>(prog_.reinforcers.size());
  for (const CoordinatorMember* m : reinf) {
    const Parameter* p = findParameter(m->parameters, "value");
    const Value* v = p ? &p->value : nullptr;
    if (!v || v->kind != ValueKind::kList || v->list.size() != 3)
      return fail("QLEARN reinforcers[" + m->index + "] must be {state, action, value}");
    QReinforcer e;
    double st = v->list[0], ac = v->list[1];
    auto whole = [](double d) { return isFinite(d) && std::floor(d) == d; };
    bool state_ok = whole(st) && (st == kQAny || (st >= 0 && st < static_cast<double>(states)));
    bool action_ok = whole(ac) && (ac == kQAny || (ac >= 0 && ac < static_cast<double>(actions)));
    if (!state_ok || !action_ok || !isFinite(v->list[2]))
      return fail("QLEARN reinforcers[" + m->index + "] = {" + v->raw + "}: state must be in [0, " +
                  std::to_string(states) + ") and action in [0, " + std::to_string(actions) +
                  ") or -1000, value finite");
    e.state = static_cast<int>(st);
    e.action = static_cast<int>(ac);
    e.value = v->list[2];
    prog_.reinforcers.push_back(e);
  }
  q.num_reinforcers = static_cast<int>(reinf.size());
  q.first_action = static_cast<int>(prog_.qlearn_actions.size());
  for (int mb : members) prog_.qlearn_actions.push_back(mb);
  q.num_actions = static_cast<int>(actions);
  q.num_states = static_cast<int>(states);
  q.first_q = static_cast<int>(prog_.q_values.size());
  prog_.q_values.resize(prog_.q_values.size() + static_cast<std::size_t>(states * actions), 0.0);
  b.qlearn = static_cast<int>(prog_.qlearners.size());
  prog_.qlearners.push_back(q);
  b.num_schemas = static_cast<int>(prog_.schemas.size()) - b.first_schema;
  prog_.behaviors.push_back(b);
  behavior = static_cast<int>(prog_.behaviors.size()) - 1;
  return true;
}

bool Compiler::trigger(const Rule& r, int& root) {
  const std::string& t = r.trigger;
  const std::vector<Parameter>& ps = r.parameters;
  bool urban = isUrban(r.defined_in);
  if (!standardLibrary(r.defined_in))
    return fail("trigger '" + t + "' is defined in " + r.defined_in +
                "; the runtime implements the standard library's triggers only (agents.gen, agents.AuRA*)");
  TriggerNode n;
  auto detect = [&](double range) {
    TriggerNode d;
    d.kind = TriggerKind::kIsAnObject;
    d.range = range;
    if (!classes(ps, "Objects", urban ? (1u << 7) : 0u, d.classes)) return -1;
    return addTrigger(d);
  };
  auto near = [&](double def_distance) {
    TriggerNode d;
    d.kind = TriggerKind::kNear;
    if (!classes(ps, "Objects", 0u, d.classes) || !num(ps, "Distance", def_distance, d.a)) return -1;
    d.range = d.a;  // the detection range is the Distance as well
    return addTrigger(d);
  };
  auto negate = [&](int child) {
    if (child < 0) return -1;
    TriggerNode d;
    d.kind = TriggerKind::kNot;
    d.left = child;
    return addTrigger(d);
  };
  if (t == "Immediate" || t == "FirstTime" || t == "Holding" || t == "NotHolding") {
    n.kind = TriggerKind::kConstant; n.value = true;
    root = addTrigger(n);
    return true;
  }
  if (t == "Never") {
    n.kind = TriggerKind::kConstant; n.value = false;
    root = addTrigger(n);
    return true;
  }
  if (t == "AtGoal") {
    n.kind = TriggerKind::kAtGoal;
    if (!point(ps, "Goal_Location", Vec2(1.0, 1.0), n.goal) || !num(ps, "Goal_Tolerance", urban ? 1.0 : 0.5, n.a))
      return false;
    root = addTrigger(n);
    return true;
  }
  if (t == "Detect") { root = detect(urban ? 1000.0 : 50.0); return root >= 0; }
  if (t == "UnDetect" || t == "NotDetected") { root = negate(detect(urban ? 1000.0 : 50.0)); return root >= 0; }
  if (t == "Near") { root = near(0.1); return root >= 0; }
  if (t == "AwayFrom") { root = negate(near(0.9)); return root >= 0; }
  if (t == "Wait") {
    n.kind = TriggerKind::kWait;
    if (!num(ps, "Delay", 20.0, n.a)) return false;
    root = addTrigger(n);
    return true;
  }
  if (t == "MovedDistance") {
    n.kind = TriggerKind::kMovedDistance;
    if (!num(ps, "Desired_distance", 5.0, n.a)) return false;
    root = addTrigger(n);
    return true;
  }
  if (t == "NoProgress") {
    n.kind = TriggerKind::kNotProgressing;
    if (!point(ps, "Goal_Location", Vec2(1.0, 1.0), n.goal) || !num(ps, "Patient", 0.5, n.a)) return false;
    root = addTrigger(n);
    return true;
  }
  if (t == "DetectSound") {
    n.kind = TriggerKind::kDetectSound;
    if (!num(ps, "Volume_threshold", 3.0, n.a)) return false;
    root = addTrigger(n);
    return true;
  }
  return fail("trigger '" + t + "'" + (r.defined_in.empty() ? "" : " (" + r.defined_in + ")") +
              " is not implemented by the runtime");
}

}  // namespace

bool classBitsForName(const std::string& name, std::uint32_t& bits) {
  if (name == "AnyObject" || name == "AnyObjects" || name == "All") { bits = kClassAll; return true; }
  for (const ClassName& c : kClassNames) {
    if (name == c.name) { bits = 1u << c.bit; return true; }
  }
  return false;
}

bool compile(const Mission& mission, int robot_index, Program& out, LoadError& error) {
  return compile(mission, robot_index, CompileInputs(), out, error);
}

bool compile(const Mission& mission, int robot_index, const CompileInputs& inputs, Program& out, LoadError& error) {
  out = Program();
  error.message.clear();
  Compiler c(mission, out, error);
  c.setInputs(&inputs);
  if (!c.robot(robot_index)) {
    out = Program();
    return false;
  }
  return true;
}

}  // namespace mforge::runtime
