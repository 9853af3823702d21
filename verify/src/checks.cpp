// The verifier's checks on the mission IR: see verify.hpp and docs/verify.md.
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "mforge/support/format.hpp"
#include "mforge/sim/geometry.hpp"
#include "mforge/verify/verify.hpp"
#include "text_util.hpp"

namespace mforge::verify {
namespace {

using runtime::Fsa;
using runtime::Parameter;
using runtime::Rule;
using runtime::State;
using runtime::Value;
using runtime::ValueKind;
constexpr std::size_t npos = std::string_view::npos;

using sim::kRobotRadius;  // MISSIONLAB §9: robots are discs of radius 0.25 m

std::string sq(const std::string& s) { return "'" + s + "'"; }
std::string num(double v) { return formatSig(v, 6); }
std::string point(double x, double y) { return "(" + num(x) + ", " + num(y) + ")"; }

const char* shapeName(ValueKind k) {
  switch (k) {
    case ValueKind::kNumber: return "a number";
    case ValueKind::kPoint: return "a point {x, y}";
    case ValueKind::kList: return "a list of numbers";
    case ValueKind::kBool: return "a boolean";
    case ValueKind::kObjectClasses: return "object classes";
    case ValueKind::kText: return "text";
    case ValueKind::kNone: return "nothing";
  }
  return "a value";
}

// The shape a declared parameter expects: its default's, or what its GUI type implies.
ValueKind expectedShape(const ParameterDecl& d) {
  if (d.gui_type == "Map_Location" || d.gui_type == "TwoWorldPoints") return ValueKind::kPoint;
  if (d.has_default) return d.default_value.kind;
  return ValueKind::kNone;
}

// Only the mix-ups that cannot be meant: numbers vs points vs lists, booleans for geometry.
bool shapeMismatch(ValueKind expected, ValueKind actual) {
  switch (expected) {
    case ValueKind::kPoint:
      return actual == ValueKind::kNumber || actual == ValueKind::kList || actual == ValueKind::kBool;
    case ValueKind::kNumber:
      return actual == ValueKind::kPoint || actual == ValueKind::kList;
    case ValueKind::kBool:
    case ValueKind::kObjectClasses:
      return actual == ValueKind::kPoint || actual == ValueKind::kList;
    default: return false;  // lists of any length, text and object classes are accepted
  }
}

class Checker {
 public:
  Checker(const runtime::Mission& m, const VerifyOptions& o)
      : m_(m), opt_(o), src_(o.source, o.file.empty() ? m.where.file : o.file) {}

  std::vector<Diagnostic> run() {
    std::vector<const Fsa*> fsas = m_.allFsas();
    for (std::size_t i = 0; i < fsas.size(); ++i) checkFsa(*fsas[i], i);
    return std::move(out_);
  }

 private:
  // ---- plumbing --------------------------------------------------------------------------------
  SourceLocation loc(const runtime::SourcePos& p) const {
    SourceLocation l{p.file, p.line, p.col};
    if (l.file.empty()) l.file = opt_.file.empty() ? m_.where.file : opt_.file;
    return l;
  }

  Diagnostic& add(const char* code, SourceLocation where, std::string message) {
    const RuleInfo* r = findRule(code);
    Diagnostic d;
    d.code = code;
    d.severity = r ? r->severity : Severity::kError;
    d.where = std::move(where);
    d.message = std::move(message);
    out_.push_back(std::move(d));
    return out_.back();
  }

  static std::string fsaName(const Fsa& f) {
    if (!f.name.empty()) return "FSA " + sq(f.name);
    if (!f.label.empty()) return "FSA " + sq(f.label);
    return "the FSA";
  }
  static std::string stateName(const State& s) {
    return s.label.empty() || s.label == s.name ? sq(s.name) : sq(s.name) + " (|" + s.label + "|)";
  }

  const EntityDecl* entity(const std::string& name, const std::string& defined_in) const {
    if (!opt_.catalog || defined_in.empty()) return nullptr;
    const EntityDecl* e = opt_.catalog->find(name);
    return e && e->defined_in == defined_in ? e : nullptr;
  }

  bool stopLike(const State& s) const {
    if (!s.sub_fsa.empty() || !s.coordinator.empty()) return false;
    if (const EntityDecl* e = entity(s.assemblage, s.defined_in)) return e->stop_like;
    static const std::set<std::string> kNames = {"Stop", "Terminate", "TerminateMission", "ResetWorld"};
    return kNames.count(s.assemblage) > 0;
  }
  bool endsRun(const State& s) const {
    if (!s.sub_fsa.empty() || !s.coordinator.empty()) return false;
    if (const EntityDecl* e = entity(s.assemblage, s.defined_in)) return e->ends_run;
    static const std::set<std::string> kNames = {"Terminate", "TerminateMission", "ResetWorld"};
    return kNames.count(s.assemblage) > 0;
  }
  bool alwaysTrue(const Rule& r) const {
    if (const EntityDecl* e = entity(r.trigger, r.defined_in)) return e->always_true;
    return !opt_.catalog && (r.trigger == "Immediate" || r.trigger == "FirstTime");
  }
  bool alwaysFalse(const Rule& r) const {
    if (const EntityDecl* e = entity(r.trigger, r.defined_in)) return e->always_false;
    return !opt_.catalog && r.trigger == "Never";
  }
  // With --world: why a DetectSound can never fire there (its sources, all at once within 1 m,
  // are not louder than its threshold; docs/formats/world.md), or "" when it can.
  std::string silentInWorld(const Rule& r) const {
    if (!opt_.world || !triggerIs(r, "DETECT_SOUND", "DetectSound")) return "";
    const Parameter* th = runtime::findParameter(r.parameters, "Volume_threshold");
    if (!th || th->value.kind != ValueKind::kNumber) return "";
    double loudest = 0.0;  // no point hears more than the sum of the sources' levels
    for (const sim::SoundSource& src : opt_.world->sounds)
      if (src.probability > 0.0) loudest += src.level;
    if (loudest > th->value.number) return "";
    return opt_.world->sounds.empty()
               ? fmt::format("the world has no SOUND sources, so nothing is louder than Volume_threshold {}",
                             num(th->value.number))
               : fmt::format("its SOUND sources together reach at most level {}, not louder than Volume_threshold {}",
                             num(loudest), num(th->value.number));
  }
  bool triggerIs(const Rule& r, const char* core, const char* name) const {
    if (const EntityDecl* e = entity(r.trigger, r.defined_in)) return e->core == core;
    return r.trigger == name;
  }

  // Text window in which a state's / rule's mission overrides were written.
  struct Window {
    std::size_t begin = npos, end = npos;
  };
  Window stateWindow(const State& s) const {
    Window w;
    if (!s.group.empty() && opt_.catalog) {
      auto it = opt_.catalog->mission_groups.find(s.group);
      if (it != opt_.catalog->mission_groups.end()) {
        w.begin = src_.offset(it->second);
        if (w.begin != npos) w.end = src_.findAny(w.begin, {";"});
        return w;
      }
    }
    w.begin = src_.offset(s.where);
    if (w.begin != npos) w.end = src_.findAny(w.begin + 1, {"society[", "rules["});
    return w;
  }
  Window ruleWindow(const Rule& r) const {
    Window w;
    w.begin = src_.offset(r.where);
    if (w.begin != npos) w.end = src_.findAny(w.begin, {"goto"});
    return w;
  }
  // Location of `%name` inside the window, else `fallback`.
  SourceLocation paramLoc(const Window& w, const std::string& name, const SourceLocation& fallback,
                          std::size_t* at = nullptr) const {
    std::size_t p = w.begin == npos ? npos : src_.findWord("%" + name, w.begin, w.end);
    if (at) *at = p;
    return p == npos ? fallback : src_.location(p);
  }
  // A text edit replacing the `{...}` value after `%name` at offset `at`.
  bool valueEdit(std::size_t at, const std::string& text, TextEdit& edit) const {
    if (at == npos) return false;
    std::string_view t = src_.text();
    std::size_t open = t.find('{', at);
    std::size_t close = open == npos ? npos : t.find('}', open);
    if (close == npos || t.substr(at, open - at).find(',') != npos) return false;
    edit.begin = src_.location(open + 1);
    SourceLocation e = src_.location(close);
    edit.end_line = e.line;
    edit.end_col = e.col;
    edit.text = text;
    return true;
  }
  bool wordEdit(std::size_t at, std::size_t length, const std::string& text, TextEdit& edit) const {
    if (at == npos) return false;
    edit.begin = src_.location(at);
    SourceLocation e = src_.location(at + length);
    edit.end_line = e.line;
    edit.end_col = e.col;
    edit.text = text;
    return true;
  }

  // ---- checks ----------------------------------------------------------------------------------
  void checkFsa(const Fsa& f, std::size_t index) {
    const std::size_t n = f.states.size();
    std::map<std::string, std::size_t> by_name;
    for (std::size_t i = 0; i < n; ++i) {
      const State& s = f.states[i];
      if (by_name.emplace(s.name, i).second) continue;
      if (s.name == "Start")
        add("multiple-start", loc(s.where), fsaName(f) + " defines state 'Start' more than once (MissionLab requires exactly one)");
      else
        add("duplicate-state", loc(s.where), fmt::format("state {} is defined more than once", sq(s.name)));
    }
    auto start = by_name.find("Start");
    if (start == by_name.end()) noStart(f, index);

    // Rules: endpoints, triggers, parameters, shadowing.
    std::vector<bool> live(f.rules.size(), false);
    std::map<std::string, std::vector<std::size_t>> rules_of;
    std::vector<std::string> state_names;
    for (const State& s : f.states) state_names.push_back(s.name);
    for (std::size_t i = 0; i < f.rules.size(); ++i) {
      const Rule& r = f.rules[i];
      bool from_ok = by_name.count(r.from) > 0, to_ok = by_name.count(r.to) > 0;
      if (!from_ok) undefinedState(r, r.from, "leaves from", state_names);
      if (!to_ok) undefinedState(r, r.to, "goes to", state_names);
      auto window = [this, &r] { return ruleWindow(r); };
      if (r.defined_in.empty()) unknownEntity(r.trigger, loc(r.where), window(), false);
      else checkParameters(r.trigger, r.defined_in, r.parameters, window, loc(r.where), "trigger");
      if (from_ok) rules_of[r.from].push_back(i);
      live[i] = from_ok && to_ok;
    }
    for (auto& [from, list] : rules_of) shadowing(f, index, list, live);

    for (const State& s : f.states) {
      auto window = [this, &s] { return stateWindow(s); };
      if (s.defined_in.empty() && s.sub_fsa.empty() && s.coordinator.empty())
        unknownEntity(s.assemblage, loc(s.where), window(), true);
      else if (s.sub_fsa.empty() && s.coordinator.empty())
        checkParameters(s.assemblage, s.defined_in, s.parameters, window, loc(s.where), "assemblage");
    }
    for (std::size_t i = 0; i < f.rules.size(); ++i) missionLabLogic(f, f.rules[i], by_name);
    if (opt_.world)
      for (const State& s : f.states) worldChecks(s);

    // Graph checks over the rules that can fire.
    std::vector<std::vector<std::size_t>> succ(n);
    std::vector<bool> has_rules(n, false);
    for (std::size_t i = 0; i < f.rules.size(); ++i) {
      auto a = by_name.find(f.rules[i].from);
      if (a != by_name.end()) has_rules[a->second] = true;
      if (!live[i]) continue;
      succ[a->second].push_back(by_name.at(f.rules[i].to));
    }
    std::vector<bool> reached(n, false);
    bool have_start = start != by_name.end();
    if (have_start) {
      std::vector<std::size_t> stack{start->second};
      reached[start->second] = true;
      while (!stack.empty()) {
        std::size_t s = stack.back();
        stack.pop_back();
        for (std::size_t t : succ[s])
          if (!reached[t]) {
            reached[t] = true;
            stack.push_back(t);
          }
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (reached[i] || by_name.at(f.states[i].name) != i) continue;
        const State& s = f.states[i];
        Diagnostic& d = add("unreachable-state", loc(s.where),
                            fmt::format("state {} of {} is unreachable: no rule leads to it from Start", stateName(s), fsaName(f)));
        Fix fix;
        fix.description = fmt::format("remove state {} and its rules", sq(s.name));
        fix.safe = true;
        fix.ir.kind = IrEdit::Kind::kRemoveState;
        fix.ir.fsa = index;
        fix.ir.state = s.name;
        d.fixes.push_back(std::move(fix));
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const State& s = f.states[i];
      if (has_rules[i] || (have_start && !reached[i]) || by_name.at(s.name) != i) continue;
      if (s.defined_in.empty() && s.sub_fsa.empty() && s.coordinator.empty()) continue;  // unknown: reported
      if (stopLike(s)) continue;
      add("missing-exit", loc(s.where),
          fmt::format("state {} has no rules and its behavior {} keeps running: the robot never leaves it "
                      "(add a rule, or end in Stop if this is not the mission's intended end)",
                      stateName(s), sq(s.sub_fsa.empty() ? s.assemblage : "FSA")));
    }
    if (have_start && !opt_.recurrent) trapCycles(f, by_name, succ, reached);
  }

  void noStart(const Fsa& f, std::size_t index) {
    Diagnostic& d = add("no-start", loc(f.where), fsaName(f) + " has no state named 'Start' (MissionLab requires exactly one)");
    if (f.states.empty()) return;
    Fix fix;
    fix.ir.fsa = index;
    for (const State& s : f.states)
      if (s.name != "Start" && detail::editDistance(s.name, "Start") == 0) {  // `start`, `START`
        fix.description = fmt::format("rename state {} to 'Start'", sq(s.name));
        fix.safe = true;
        fix.ir.kind = IrEdit::Kind::kRenameState;
        fix.ir.state = s.name;
        fix.ir.name = "Start";
        d.fixes.push_back(std::move(fix));
        return;
      }
    const EntityDecl* stop = opt_.catalog ? opt_.catalog->find("Stop") : nullptr;
    const EntityDecl* trig = nullptr;
    if (opt_.catalog)
      for (const char* t : {"Immediate", "FirstTime"}) {
        const EntityDecl* e = opt_.catalog->find(t);
        if (e && e->always_true) {
          trig = e;
          break;
        }
      }
    fix.ir.kind = IrEdit::Kind::kInsertStart;
    fix.ir.target = f.states.front().name;
    fix.ir.assemblage = "Stop";
    fix.ir.assemblage_defined_in = stop ? stop->defined_in : "";
    fix.ir.trigger = trig ? trig->name : "Immediate";
    fix.ir.trigger_defined_in = trig ? trig->defined_in : "";
    fix.safe = !opt_.catalog || (stop && trig);
    fix.description = fmt::format("insert state 'Start' (Stop) with the rule `if [{}] goto {}`", fix.ir.trigger, fix.ir.target);
    d.fixes.push_back(std::move(fix));
  }

  void undefinedState(const Rule& r, const std::string& name, const char* verb, const std::vector<std::string>& names) {
    Window w = ruleWindow(r);
    SourceLocation where = loc(r.where);
    std::size_t at = npos;
    if (w.begin != npos) {
      if (std::string(verb) == "goes to") {
        std::size_t g = src_.findAny(w.begin, {"goto"});
        at = src_.findWord(name, g, src_.findAny(g, {",", ")"}));
      } else {
        at = src_.findWord(name, w.begin, w.end);
      }
      if (at != npos) where = src_.location(at);
    }
    Diagnostic& d = add("undefined-state", where,
                        fmt::format("rule {} undefined state {} (trigger {})", verb, sq(name), r.trigger));
    std::string best = detail::closest(name, names);
    if (!best.empty()) {
      Fix fix;
      fix.description = fmt::format("did you mean {}?", sq(best));
      TextEdit e;
      if (wordEdit(at, name.size(), best, e)) fix.edits.push_back(e);
      d.fixes.push_back(std::move(fix));
    }
  }

  void unknownEntity(const std::string& name, SourceLocation where, const Window& w, bool assemblage) {
    std::size_t at = w.begin == npos ? npos : src_.findWord(name, w.begin, w.end);
    if (at != npos) where = src_.location(at);
    Diagnostic& d = add(assemblage ? "unknown-assemblage" : "unknown-trigger", where,
                        fmt::format("{} {} is not defined by the libraries", assemblage ? "assemblage" : "trigger", sq(name)));
    if (!opt_.catalog) return;
    std::string best = detail::closest(name, opt_.catalog->names(assemblage ? EntityDecl::Kind::kAssemblage : EntityDecl::Kind::kTrigger));
    if (best.empty()) return;
    Fix fix;
    fix.description = fmt::format("did you mean {}?", sq(best));
    TextEdit e;
    if (wordEdit(at, name.size(), best, e)) fix.edits.push_back(e);
    d.fixes.push_back(std::move(fix));
  }

  // `window` is computed only when there is something to report (text searches are not free).
  void checkParameters(const std::string& name, const std::string& defined_in, const std::vector<Parameter>& params,
                       const std::function<Window()>& window, const SourceLocation& where, const char* what) {
    const EntityDecl* e = entity(name, defined_in);
    if (!e) return;
    for (const Parameter& p : params) {
      if (!p.overridden) continue;
      const ParameterDecl* decl = e->findParameter(p.name);
      ValueKind expected = decl ? expectedShape(*decl) : ValueKind::kNone;
      if (decl && !shapeMismatch(expected, p.value.kind)) continue;
      std::size_t at = npos;
      SourceLocation ploc = paramLoc(window(), p.name, where, &at);
      if (!decl) {
        std::vector<std::string> declared;
        for (const ParameterDecl& q : e->parameters) declared.push_back(q.name);
        Diagnostic& d = add("unknown-parameter", ploc,
                            fmt::format("{} {} has no parameter {} (MissionLab silently drops it)", what, sq(name),
                                        sq("%" + p.name)));
        std::string best = detail::closest(p.name, declared);
        if (!best.empty()) {
          d.message += fmt::format("; did you mean {}?", sq("%" + best));
          Fix fix;
          fix.description = fmt::format("rename {} to {}", sq("%" + p.name), sq("%" + best));
          TextEdit te;
          if (wordEdit(at == npos ? npos : at + 1, p.name.size(), best, te)) fix.edits.push_back(te);
          d.fixes.push_back(std::move(fix));
        }
        continue;
      }
      add("wrong-shape", ploc,
            fmt::format("{} of {} {} expects {}, got {} {{{}}}", sq("%" + p.name), what, sq(name),
                        shapeName(expected), shapeName(p.value.kind), p.value.raw));
    }
  }

  void shadowing(const Fsa& f, std::size_t index, const std::vector<std::size_t>& list, std::vector<bool>& live) {
    std::size_t always = npos;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const Rule& r = f.rules[list[k]];
      std::string why;
      if (always != npos) {
        why = fmt::format("the earlier rule `if [{}] goto {}` is always true", f.rules[always].trigger, f.rules[always].to);
      } else {
        for (std::size_t j = 0; j < k && why.empty(); ++j) {
          const Rule& q = f.rules[list[j]];
          if (q.trigger == r.trigger && q.defined_in == r.defined_in && q.parameters == r.parameters)
            why = fmt::format("an earlier rule has the same trigger {} with the same parameters (it goes to {})",
                              sq(r.trigger), sq(q.to));
        }
      }
      if (!why.empty()) {
        live[list[k]] = false;
        Diagnostic& d = add("shadowed-rule", loc(r.where),
                            fmt::format("rule `if [{}] goto {}` of state {} can never fire: {}", r.trigger, r.to,
                                        sq(r.from), why));
        Fix fix;
        fix.description = fmt::format("drop the rule `if [{}] goto {}`", r.trigger, r.to);
        fix.safe = true;
        fix.ir.kind = IrEdit::Kind::kDropRule;
        fix.ir.fsa = index;
        fix.ir.rule = list[k];
        d.fixes.push_back(std::move(fix));
        continue;
      }
      if (alwaysFalse(r)) {
        live[list[k]] = false;
        add("never-fires", loc(r.where),
            fmt::format("rule `if [{}] goto {}` of state {} never fires: its trigger is always false", r.trigger,
                        r.to, sq(r.from)));
        continue;
      }
      if (std::string silent = silentInWorld(r); !silent.empty()) {
        live[list[k]] = false;
        add("never-fires", loc(r.where),
            fmt::format("rule `if [{}] goto {}` of state {} never fires in {}: {}", r.trigger, r.to, sq(r.from),
                        opt_.world->path, silent));
        continue;
      }
      if (always == npos && alwaysTrue(r)) always = list[k];
    }
  }

  void missionLabLogic(const Fsa& f, const Rule& r, const std::map<std::string, std::size_t>& by_name) {
    auto from = by_name.find(r.from);
    if (triggerIs(r, "IS_AT_GOAL", "AtGoal") && from != by_name.end()) {
      const State& s = f.states[from->second];
      const Parameter* goal = runtime::findParameter(s.parameters, "Goal_Location");
      const Parameter* tgoal = runtime::findParameter(r.parameters, "Goal_Location");
      const Parameter* tol = runtime::findParameter(r.parameters, "Goal_Tolerance");
      // Only a goal the mission set: a state left at the library's default goal has a different
      // problem (often a misspelled override, reported as unknown-parameter).
      if (goal && tgoal && tol && goal->overridden && !stopLike(s) && goal->value.kind == ValueKind::kPoint &&
          tgoal->value.kind == ValueKind::kPoint && tol->value.kind == ValueKind::kNumber) {
        double d = std::hypot(goal->value.x - tgoal->value.x, goal->value.y - tgoal->value.y);
        if (d > tol->value.number + 1e-9) {
          std::size_t at = npos;
          SourceLocation where = paramLoc(ruleWindow(r), "Goal_Location", loc(r.where), &at);
          Diagnostic& dg = add("atgoal-mismatch", where,
                               fmt::format("AtGoal at {} is {} m from the goal {} of state {} ({}), more than its "
                                           "Goal_Tolerance {}: the transition to {} never fires",
                                           point(tgoal->value.x, tgoal->value.y), num(d),
                                           point(goal->value.x, goal->value.y), sq(s.name), s.assemblage,
                                           num(tol->value.number), sq(r.to)));
          Fix fix;
          fix.description = fmt::format("use the state's goal: %Goal_Location = {{{}}}", goal->value.raw);
          TextEdit e;
          if (tgoal->overridden && valueEdit(at, goal->value.raw, e)) fix.edits.push_back(e);
          dg.fixes.push_back(std::move(fix));
        }
      }
    }
    if (triggerIs(r, "WAIT", "Wait")) {
      const Parameter* delay = runtime::findParameter(r.parameters, "Delay");
      if (delay && delay->value.kind == ValueKind::kNumber && delay->value.number < 0) {
        std::size_t at = npos;
        SourceLocation where = paramLoc(ruleWindow(r), "Delay", loc(r.where), &at);
        Diagnostic& d = add("negative-wait", where,
                            fmt::format("Wait with a negative delay {{{}}} (rule to {}): a delay is a duration, use 0 to "
                                        "fire at once", delay->value.raw, sq(r.to)));
        Fix fix;
        fix.description = "use %Delay = {0} (fires at once)";
        TextEdit e;
        if (valueEdit(at, "0", e)) fix.edits.push_back(e);
        d.fixes.push_back(std::move(fix));
      }
    }
  }

  void worldChecks(const State& s) {
    const Parameter* goal = runtime::findParameter(s.parameters, "Goal_Location");
    if (!goal || goal->value.kind != ValueKind::kPoint || stopLike(s)) return;
    const sim::World& w = *opt_.world;
    const sim::Vec2 g{goal->value.x, goal->value.y};
    SourceLocation where = paramLoc(stateWindow(s), "Goal_Location", loc(s.where));
    if (!sim::insideArea(w, g)) {
      add("goal-outside-area", where,
          fmt::format("goal {} of state {} lies outside the mission area [0, {}] x [0, {}] of {}", point(g.x, g.y),
                      sq(s.name), num(w.width), num(w.height), w.path));
      return;
    }
    if (int o = sim::obstacleContaining(w, g); o >= 0) {
      const sim::Obstacle& ob = w.obstacles[static_cast<std::size_t>(o)];
      add("goal-in-obstacle", where,
          fmt::format("goal {} of state {} lies inside the obstacle at {} radius {} ({})", point(g.x, g.y),
                      sq(s.name), point(ob.center.x, ob.center.y), num(ob.radius), ob.where.str()));
      return;
    }
    if (auto wall = sim::nearestWall(w, g); wall && wall->distance < kRobotRadius) {
      const sim::Wall& pl = w.walls[static_cast<std::size_t>(wall->solid.index)];
      add("goal-on-wall", where,
          fmt::format("goal {} of state {} is {} m from wall {}({}), closer than the robot's radius {} m",
                      point(g.x, g.y), sq(s.name), num(wall->distance), pl.name.empty() ? "" : sq(pl.name) + " ",
                      pl.where.str(), num(kRobotRadius)));
    }
  }

  // Reachable states from which no terminal state (no rule that can fire, or a behavior that ends
  // the run) can be reached; one warning per closed region (bottom strongly connected component).
  void trapCycles(const Fsa& f, const std::map<std::string, std::size_t>& by_name,
                  const std::vector<std::vector<std::size_t>>& succ, const std::vector<bool>& reached) {
    const std::size_t n = f.states.size();
    std::vector<std::vector<std::size_t>> pred(n);
    for (std::size_t s = 0; s < n; ++s)
      for (std::size_t t : succ[s]) pred[t].push_back(s);
    std::vector<bool> finishes(n, false);
    std::vector<std::size_t> stack;
    for (std::size_t s = 0; s < n; ++s)
      if (reached[s] && (succ[s].empty() || endsRun(f.states[s]))) {
        finishes[s] = true;
        stack.push_back(s);
      }
    while (!stack.empty()) {
      std::size_t s = stack.back();
      stack.pop_back();
      for (std::size_t p : pred[s])
        if (!finishes[p]) {
          finishes[p] = true;
          stack.push_back(p);
        }
    }
    std::vector<bool> trapped(n, false);
    bool any = false;
    for (std::size_t s = 0; s < n; ++s) any |= trapped[s] = reached[s] && !finishes[s];
    if (!any) return;
    // Tarjan's SCC over the trapped states (iterative).
    std::vector<int> idx(n, -1), low(n, 0), comp(n, -1);
    std::vector<bool> on(n, false);
    std::vector<std::size_t> st;
    int counter = 0, ncomp = 0;
    for (std::size_t root = 0; root < n; ++root) {
      if (!trapped[root] || idx[root] >= 0) continue;
      std::vector<std::pair<std::size_t, std::size_t>> call{{root, 0}};
      idx[root] = low[root] = counter++;
      st.push_back(root);
      on[root] = true;
      while (!call.empty()) {
        auto& [v, k] = call.back();
        if (k < succ[v].size()) {
          std::size_t w = succ[v][k++];
          if (!trapped[w]) continue;
          if (idx[w] < 0) {
            idx[w] = low[w] = counter++;
            st.push_back(w);
            on[w] = true;
            call.push_back({w, 0});
          } else if (on[w]) {
            low[v] = std::min(low[v], idx[w]);
          }
          continue;
        }
        if (low[v] == idx[v]) {
          std::size_t w;
          do {
            w = st.back();
            st.pop_back();
            on[w] = false;
            comp[w] = ncomp;
          } while (w != v);
          ++ncomp;
        }
        std::size_t done = v;
        call.pop_back();
        if (!call.empty()) low[call.back().first] = std::min(low[call.back().first], low[done]);
      }
    }
    std::vector<bool> bottom(static_cast<std::size_t>(ncomp), true);
    for (std::size_t s = 0; s < n; ++s)
      if (trapped[s])
        for (std::size_t t : succ[s])
          if (trapped[t] && comp[t] != comp[s]) bottom[static_cast<std::size_t>(comp[s])] = false;
    for (int c = 0; c < ncomp; ++c) {
      if (!bottom[static_cast<std::size_t>(c)]) continue;
      std::vector<std::string> names;
      std::size_t first = npos;
      for (std::size_t s = 0; s < n; ++s)
        if (comp[s] == c) {
          if (first == npos) first = s;
          names.push_back(stateName(f.states[s]));
        }
      std::string list;
      for (std::size_t i = 0; i < names.size() && i < 6; ++i) list += (i ? ", " : "") + names[i];
      if (names.size() > 6) list += fmt::format(", ... ({} states)", names.size());
      Diagnostic& d = add("trap-cycle", loc(f.states[first].where),
                          fmt::format("{} can loop forever: no terminal state is reachable from {} (a patrol? mark "
                                      "the mission `{}`)", fsaName(f), list, kRecurrentAnnotation));
      Fix fix;
      fix.description = fmt::format("if the mission is meant to run forever, add the comment `{}`", kRecurrentAnnotation);
      if (!src_.empty()) {
        TextEdit e;
        e.begin = SourceLocation{src_.file(), 1, 1};
        e.end_line = 1;
        e.end_col = 1;
        e.text = std::string(kRecurrentAnnotation) + "\n";
        fix.edits.push_back(e);
      }
      d.fixes.push_back(std::move(fix));
    }
    (void)by_name;
  }

  const runtime::Mission& m_;
  const VerifyOptions& opt_;
  detail::SourceText src_;
  std::vector<Diagnostic> out_;
};

}  // namespace

Expected<void> VerifyOptions::validate() const {
  if (world && world->has_area && (!(world->width > 0) || !(world->height > 0)))
    return badInput(SourceLocation{world->path, 0, 0}, "the world's MISSION-AREA must be positive");
  return {};
}

bool hasRecurrentAnnotation(std::string_view text) {
  for (std::size_t at = text.find("mforge:"); at != npos; at = text.find("mforge:", at + 1)) {
    // Inside a comment: `//` or `/*` earlier on the same line, only blanks between it and `mforge:`.
    std::size_t line = text.rfind('\n', at);
    line = line == npos ? 0 : line + 1;
    std::string_view before = text.substr(line, at - line);
    std::size_t c = before.rfind("//");
    if (c == npos) c = before.rfind("/*");
    if (c == npos || before.substr(c + 2).find_first_not_of(" \t") != npos) continue;
    std::size_t w = text.find_first_not_of(" \t", at + 7);
    if (w != npos && text.substr(w, 9) == "recurrent" &&
        (w + 9 >= text.size() || !detail::SourceText::ident(text[w + 9])))
      return true;
  }
  return false;
}

std::vector<Diagnostic> verify(const runtime::Mission& mission, const VerifyOptions& options) {
  std::vector<Diagnostic> out = Checker(mission, options).run();
  sortDiagnostics(out);
  return out;
}

}  // namespace mforge::verify
