// The mission IR: what a CDL mission means once libraries are resolved, shared by every tool
// (cdlgen lowers CDL into it, verify checks it, the CDL writer prints it back, the runtime runs it).
//
// Shape: Mission -> robots (in the order of the mission's final robot list) -> outputs (one per
// instantiated output binding point: `movement` on a DRIVE, `pantilt` on a PANTILT, ...) -> the
// controller driving that output (an FSA, a COOP/QLEARN coordinator, or a plain agent) -> FSA states
// and rules. Every parameter is fully resolved: the library entity's defaults overridden by the values
// the mission pushes up (`[ %Goal_Location = {40.25, 4.30}, GoTo ]`), as typed values.
//
// Plain C++17 value types with no dependency besides the standard library: the runtime is a separate
// product (-fno-exceptions -fno-rtti). operator== compares everything except source positions
// (`where` fields), so round-trip tests can compare a mission with its re-parsed written form.
#pragma once

#include <cstdlib>
#include <string>
#include <vector>

namespace mforge::runtime {

// Where something was written: file:line:col (1-based; 0 = unknown). Never part of IR equality.
struct SourcePos {
  std::string file;
  int line = 0;
  int col = 0;
};

// cfgedit's `<x,y>` GUI position. Meaningless for execution, kept so writing round-trips.
struct GuiPos {
  bool present = false;
  int x = 0;
  int y = 0;
  friend bool operator==(const GuiPos& a, const GuiPos& b) {
    return a.present == b.present && (!a.present || (a.x == b.x && a.y == b.y));
  }
  friend bool operator!=(const GuiPos& a, const GuiPos& b) { return !(a == b); }
};

enum class ValueKind {
  kNone,           // no value given (`v = ,`) or a pushed-up `{^}` nobody bound
  kNumber,         // {0.5}
  kPoint,          // {1.0, 1.0}
  kList,           // {1, 2, 3} (three or more numbers)
  kBool,           // {true} / {false}
  kText,           // {"text"} (quotes removed) or any other raw initializer text
  kObjectClasses,  // {Flags} / {Mines, Rocks}: object-class names (MISSIONLAB §9)
};

const char* toString(ValueKind kind);

// A typed parameter value. `raw` is the initializer's text between the braces exactly as written
// (so the writer reproduces it); the typed fields are what the runtime uses.
struct Value {
  ValueKind kind = ValueKind::kNone;
  double number = 0.0;              // kNumber
  double x = 0.0, y = 0.0;          // kPoint
  std::vector<double> list;         // kList (and kPoint: {x, y})
  bool boolean = false;             // kBool
  std::string text;                 // kText (unquoted)
  std::vector<std::string> classes; // kObjectClasses
  std::string raw;                  // initializer text without the braces

  friend bool operator==(const Value& a, const Value& b);
  friend bool operator!=(const Value& a, const Value& b) { return !(a == b); }
};

// Classifies an initializer's text (without braces) into a typed Value.
Value parseValue(const std::string& raw);

// One resolved parameter of a state, trigger, actuator or coordinator member.
struct Parameter {
  std::string name;          // the pushed-up name without '%': "Goal_Location", "avoid_obstacle_gain"
  Value value;
  std::string gui_type;      // GUI type from `{^Type %name}` in the library ("Map_Location"), may be ""
  bool overridden = false;   // true when the mission set it; false when it is the library default

  friend bool operator==(const Parameter& a, const Parameter& b) {
    return a.name == b.name && a.value == b.value && a.gui_type == b.gui_type &&
           a.overridden == b.overridden;
  }
  friend bool operator!=(const Parameter& a, const Parameter& b) { return !(a == b); }
};

// Finds a parameter by name; nullptr when absent.
const Parameter* findParameter(const std::vector<Parameter>& params, const std::string& name);

struct Fsa;
struct Coordinator;

// A state of an FSA: `society[NAME]<x,y>|label| = <behavior>`.
struct State {
  std::string name;          // "Start", "$AN_396", "S1"
  std::string label;         // cfgedit's |label| ("State2"); "" when absent
  GuiPos gui;                // position of the society entry
  std::string assemblage;    // library assemblage ("GoTo") or, for an inline primitive network, its
                             // top agent class ("COOP", "FSA"); "" for an unresolved reference
  std::string defined_in;    // library entity that defined the assemblage: "agents.AuRA.urban:GoTo"
  std::string group;         // name of the instGroup / named group it came from ("$AN_376"), or ""
  GuiPos group_gui;          // `<x,y>` after the override group `[ ... ]<x,y>`
  std::vector<Parameter> parameters;  // resolved, sorted by name
  std::vector<Fsa> sub_fsa;           // 0 or 1: the state's behavior is itself an FSA
  std::vector<Coordinator> coordinator;  // 0 or 1: an inline COOP/QLEARN written in the mission
  SourcePos where;

  friend bool operator==(const State& a, const State& b);
  friend bool operator!=(const State& a, const State& b) { return !(a == b); }
};

// A transition: `rules[FROM]<x,y>|label| = if [ overrides, Trigger ]<x,y>|label| goto TO`.
struct Rule {
  std::string from;
  std::string to;
  std::string trigger;       // library trigger ("AtGoal") or inline agent class
  std::string defined_in;    // "agents.AuRA.urban:AtGoal"
  std::string from_label;    // the |label| after rules[FROM] (cfgedit repeats the state's label)
  GuiPos from_gui;           // the <x,y> after rules[FROM]
  std::string label;         // the transition's |label| ("Trans5")
  GuiPos gui;                // the transition's <x,y>
  std::vector<Parameter> parameters;  // resolved trigger parameters, sorted by name
  SourcePos where;

  friend bool operator==(const Rule& a, const Rule& b);
  friend bool operator!=(const Rule& a, const Rule& b) { return !(a == b); }
};

// A finite state automaton (MISSIONLAB §5). Rules keep file order: the first true trigger wins.
struct Fsa {
  std::string name;          // inline name (`FSA1:FSA(...)`), or ""
  std::string label;         // |The State Machine|
  GuiPos gui;
  std::vector<State> states; // in file order of their society entries
  std::vector<Rule> rules;   // in file order
  SourcePos where;

  const State* findState(const std::string& state_name) const;
  friend bool operator==(const Fsa& a, const Fsa& b);
  friend bool operator!=(const Fsa& a, const Fsa& b) { return !(a == b); }
};

// One member of a COOP (members[A] with weight[A]) or a QLEARN (triggers/society/reinforcers[X]).
struct CoordinatorMember {
  std::string list;          // "members", "triggers", "society", "reinforcers"
  std::string index;         // "A", "$AN_1507"
  std::string agent;         // library entity or agent class of the member ("MoveToGoal", "IS_AN_OBJECT")
  std::string defined_in;    // library entity that defined it ("agents.AuRA.urban:GoTo"), "" for a class
  std::string label;         // its |label|
  double weight = 1.0;       // COOP weight[index] (1.0 when not given)
  std::vector<Parameter> parameters;  // the member's resolved overrides
  SourcePos where;

  friend bool operator==(const CoordinatorMember& a, const CoordinatorMember& b);
  friend bool operator!=(const CoordinatorMember& a, const CoordinatorMember& b) { return !(a == b); }
};

// A COOP (weighted vector sum) or QLEARN (RLstyle) coordinator written in the mission itself.
struct Coordinator {
  std::string kind;          // "COOP", "QLEARN" (or another coordinator class)
  std::string name;          // inline name, or ""
  std::string label;
  std::vector<CoordinatorMember> members;   // file order
  std::vector<Parameter> parameters;        // QLEARN: QfileName, alpha, ...; COOP: pushed-up overrides
  SourcePos where;

  friend bool operator==(const Coordinator& a, const Coordinator& b);
  friend bool operator!=(const Coordinator& a, const Coordinator& b) { return !(a == b); }
};

// What produces the vector on an output binding point.
struct Controller {
  enum class Kind { kNone, kFsa, kCoordinator, kAgent };
  Kind kind = Kind::kNone;
  std::vector<Fsa> fsa;                  // kFsa: exactly one
  std::vector<Coordinator> coordinator;  // kCoordinator: exactly one
  std::string agent;                     // kAgent: the agent/assemblage name
  std::vector<Parameter> parameters;     // kAgent: its resolved parameters

  friend bool operator==(const Controller& a, const Controller& b);
  friend bool operator!=(const Controller& a, const Controller& b) { return !(a == b); }
};

// DRIVE's settings (MISSIONLAB §8): defaults of the library's actuator, overridden by the mission.
struct DriveSettings {
  double max_vel = 0.2;
  double base_vel = 0.1;
  double cautious_vel = 0.05;
  bool cautious_mode = false;
  double bp_base_vel = 1.0;   // the movement binding point's own base_vel
  friend bool operator==(const DriveSettings& a, const DriveSettings& b) {
    return a.max_vel == b.max_vel && a.base_vel == b.base_vel && a.cautious_vel == b.cautious_vel &&
           a.cautious_mode == b.cautious_mode && a.bp_base_vel == b.bp_base_vel;
  }
  friend bool operator!=(const DriveSettings& a, const DriveSettings& b) { return !(a == b); }
};

// An instantiated output binding point: `instBP $AN_380 from movement(..., bound_to = base:DRIVE(v = ...))`.
struct Output {
  std::string bp_name;       // "$AN_380"
  std::string bp_label;      // |The Wheels Binding Point|
  GuiPos bp_gui;
  std::string bp_class;      // "movement", "pantilt"
  std::string actuator;      // "DRIVE", "DRIVE_W_SPIN", "PANTILT"
  std::string actuator_name; // "base", "camera"
  std::string actuator_label;
  GuiPos actuator_gui;
  std::string input;         // the actuator's vector input ("v", "look_loc")
  GuiPos input_gui;          // the <x,y> after that input's name
  DriveSettings drive;       // meaningful for movement outputs
  std::vector<Parameter> parameters;  // the actuator's resolved settings (max_vel, base_vel, ...)
  Controller controller;
  std::vector<Parameter> bp_parameters;  // the binding point's own resolved inputs (base_vel)
  SourcePos where;

  friend bool operator==(const Output& a, const Output& b);
  friend bool operator!=(const Output& a, const Output& b) { return !(a == b); }
};

// A robot: `instBP $AN_524 from vehicle(bound_to = robot1:MRV2(robot1:[ $AN_380 ]))`.
struct Robot {
  std::string name;          // "PatrolCarRobot1" ("" when the robot is anonymous)
  std::string robot_class;   // "MRV2"
  std::string defined_in;    // library entity: "default.AuRA.urban:MRV2"
  std::string bp_name;       // the vehicle binding point instance ("$AN_524")
  std::string bp_label;
  GuiPos bp_gui;
  std::string label;         // |The robot|
  GuiPos gui;
  std::vector<Output> outputs;  // in the order the robot lists them
  SourcePos where;

  friend bool operator==(const Robot& a, const Robot& b);
  friend bool operator!=(const Robot& a, const Robot& b) { return !(a == b); }
};

struct Mission {
  std::string arch;          // bindArch: "AuRA", "AuRA.urban", "AuRA.naval", "UGV"
  std::string name;          // name of the final configuration group ("NoName"), may be ""
  std::string label;         // its |label| ("The Configuration")
  GuiPos gui;
  GuiPos inner_gui;          // the <x,y> of the inner robot list group
  std::string inner_label;   // its |label| ("The Configuration")
  std::vector<Robot> robots; // in the order of the final robot list
  std::vector<Fsa> fsas;     // FSAs that belong to no robot (sub-FSA files: `[ FSA1:FSA(...) ]`)
  SourcePos where;

  // Every FSA of the mission, depth first: robots' outputs, their states' sub-FSAs, then `fsas`.
  std::vector<const Fsa*> allFsas() const;

  friend bool operator==(const Mission& a, const Mission& b);
  friend bool operator!=(const Mission& a, const Mission& b) { return !(a == b); }
};

// ---------------------------------------------------------------------------------------------
// Inline definitions (header-only so the runtime needs no separate library for the IR).

inline const char* toString(ValueKind kind) {
  switch (kind) {
    case ValueKind::kNone: return "none";
    case ValueKind::kNumber: return "number";
    case ValueKind::kPoint: return "point";
    case ValueKind::kList: return "list";
    case ValueKind::kBool: return "bool";
    case ValueKind::kText: return "text";
    case ValueKind::kObjectClasses: return "object_classes";
  }
  return "none";
}

inline bool operator==(const Value& a, const Value& b) {
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case ValueKind::kNone: return true;
    case ValueKind::kNumber: return a.number == b.number;
    case ValueKind::kPoint: return a.x == b.x && a.y == b.y;
    case ValueKind::kList: return a.list == b.list;
    case ValueKind::kBool: return a.boolean == b.boolean;
    case ValueKind::kText: return a.text == b.text;
    case ValueKind::kObjectClasses: return a.classes == b.classes;
  }
  return false;
}

namespace detail {
inline std::string trimCopy(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\n' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\n' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}
// Strict decimal number: [+-]digits[.digits][(e|E)[+-]digits] (validated here, converted by strtod
// in the "C" locale, which the runtime never changes).
inline bool parseNumber(const std::string& s, double& out) {
  std::size_t i = 0, n = s.size();
  if (n == 0) return false;
  if (s[i] == '+' || s[i] == '-') ++i;
  bool digits = false;
  while (i < n && s[i] >= '0' && s[i] <= '9') { ++i; digits = true; }
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && s[i] >= '0' && s[i] <= '9') { ++i; digits = true; }
  }
  if (!digits) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    bool edig = false;
    while (i < n && s[i] >= '0' && s[i] <= '9') { ++i; edig = true; }
    if (!edig) return false;
  }
  if (i != n) return false;
  out = std::strtod(s.c_str(), nullptr);
  return true;
}
inline bool isIdentifier(const std::string& s) {
  if (s.empty()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    bool digit = c >= '0' && c <= '9';
    if (!(alpha || (i > 0 && digit))) return false;
  }
  return true;
}
}  // namespace detail

inline Value parseValue(const std::string& raw) {
  Value v;
  v.raw = raw;
  std::string t = detail::trimCopy(raw);
  if (t.empty()) { v.kind = ValueKind::kNone; return v; }
  if (t.size() >= 2 && t.front() == '"' && t.back() == '"') {
    v.kind = ValueKind::kText;
    v.text = t.substr(1, t.size() - 2);
    return v;
  }
  if (t == "true" || t == "TRUE" || t == "True" || t == "false" || t == "FALSE" || t == "False") {
    v.kind = ValueKind::kBool;
    v.boolean = t[0] == 't' || t[0] == 'T';
    return v;
  }
  // Split on commas.
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= t.size(); ++i) {
    if (i == t.size() || t[i] == ',') { parts.push_back(detail::trimCopy(t.substr(start, i - start))); start = i + 1; }
  }
  std::vector<double> nums;
  bool all_numbers = true;
  for (const std::string& p : parts) {
    double d = 0.0;
    if (!detail::parseNumber(p, d)) { all_numbers = false; break; }
    nums.push_back(d);
  }
  if (all_numbers) {
    if (nums.size() == 1) { v.kind = ValueKind::kNumber; v.number = nums[0]; }
    else if (nums.size() == 2) { v.kind = ValueKind::kPoint; v.x = nums[0]; v.y = nums[1]; v.list = nums; }
    else { v.kind = ValueKind::kList; v.list = nums; }
    return v;
  }
  bool all_names = true;
  for (const std::string& p : parts) all_names = all_names && detail::isIdentifier(p);
  if (all_names) { v.kind = ValueKind::kObjectClasses; v.classes = parts; return v; }
  v.kind = ValueKind::kText;
  v.text = t;
  return v;
}

inline const Parameter* findParameter(const std::vector<Parameter>& params, const std::string& name) {
  for (const Parameter& p : params) if (p.name == name) return &p;
  return nullptr;
}

inline bool operator==(const State& a, const State& b) {
  return a.name == b.name && a.label == b.label && a.gui == b.gui && a.assemblage == b.assemblage &&
         a.defined_in == b.defined_in && a.group == b.group && a.group_gui == b.group_gui &&
         a.parameters == b.parameters && a.sub_fsa == b.sub_fsa && a.coordinator == b.coordinator;
}

inline bool operator==(const Rule& a, const Rule& b) {
  return a.from == b.from && a.to == b.to && a.trigger == b.trigger && a.defined_in == b.defined_in &&
         a.from_label == b.from_label && a.from_gui == b.from_gui && a.label == b.label &&
         a.gui == b.gui && a.parameters == b.parameters;
}

inline const State* Fsa::findState(const std::string& state_name) const {
  for (const State& s : states) if (s.name == state_name) return &s;
  return nullptr;
}

inline bool operator==(const Fsa& a, const Fsa& b) {
  return a.name == b.name && a.label == b.label && a.gui == b.gui && a.states == b.states &&
         a.rules == b.rules;
}

inline bool operator==(const CoordinatorMember& a, const CoordinatorMember& b) {
  return a.list == b.list && a.index == b.index && a.agent == b.agent && a.defined_in == b.defined_in &&
         a.label == b.label && a.weight == b.weight && a.parameters == b.parameters;
}

inline bool operator==(const Coordinator& a, const Coordinator& b) {
  return a.kind == b.kind && a.name == b.name && a.label == b.label && a.members == b.members &&
         a.parameters == b.parameters;
}

inline bool operator==(const Controller& a, const Controller& b) {
  return a.kind == b.kind && a.fsa == b.fsa && a.coordinator == b.coordinator && a.agent == b.agent &&
         a.parameters == b.parameters;
}

inline bool operator==(const Output& a, const Output& b) {
  return a.bp_name == b.bp_name && a.bp_label == b.bp_label && a.bp_gui == b.bp_gui &&
         a.bp_class == b.bp_class && a.actuator == b.actuator && a.actuator_name == b.actuator_name &&
         a.actuator_label == b.actuator_label && a.actuator_gui == b.actuator_gui &&
         a.input == b.input && a.input_gui == b.input_gui && a.drive == b.drive &&
         a.parameters == b.parameters && a.controller == b.controller &&
         a.bp_parameters == b.bp_parameters;
}

inline bool operator==(const Robot& a, const Robot& b) {
  return a.name == b.name && a.robot_class == b.robot_class && a.defined_in == b.defined_in &&
         a.bp_name == b.bp_name && a.bp_label == b.bp_label && a.bp_gui == b.bp_gui &&
         a.label == b.label && a.gui == b.gui && a.outputs == b.outputs;
}

inline bool operator==(const Mission& a, const Mission& b) {
  return a.arch == b.arch && a.name == b.name && a.label == b.label && a.gui == b.gui &&
         a.inner_gui == b.inner_gui && a.inner_label == b.inner_label && a.robots == b.robots &&
         a.fsas == b.fsas;
}

namespace detail {
inline void collectFsas(const Fsa& fsa, std::vector<const Fsa*>& out) {
  out.push_back(&fsa);
  for (const State& s : fsa.states)
    for (const Fsa& sub : s.sub_fsa) collectFsas(sub, out);
}
}  // namespace detail

inline std::vector<const Fsa*> Mission::allFsas() const {
  std::vector<const Fsa*> out;
  for (const Robot& r : robots)
    for (const Output& o : r.outputs)
      for (const Fsa& f : o.controller.fsa) detail::collectFsas(f, out);
  for (const Fsa& f : fsas) detail::collectFsas(f, out);
  return out;
}

}  // namespace mforge::runtime
