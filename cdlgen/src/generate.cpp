// Policy graph -> mission: see generate.hpp and docs/cdlgen.md.
#include "mforge/cdlgen/generate.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <set>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/lower.hpp"
#include "mforge/cdlgen/writer.hpp"

namespace mforge::cdl {
namespace {

using runtime::Parameter;

runtime::GuiPos at(int x, int y) { return runtime::GuiPos{true, x, y}; }

std::string sanitize(const std::string& s) {
  std::string out;
  for (char c : s) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    out += ok ? c : '_';
  }
  return out;
}

std::string labelText(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == '|' || c == '\n' || c == '\r') ? '_' : c;
  return out;
}

Parameter overrideOf(const BoundParameter& p) {
  Parameter q;
  q.name = p.name;
  q.value = runtime::parseValue(p.raw);
  q.overridden = true;
  return q;
}

std::vector<Parameter> overrides(const std::vector<BoundParameter>& params) {
  std::vector<Parameter> out;
  for (const BoundParameter& p : params) out.push_back(overrideOf(p));
  return out;
}

Error bindingError(const Binding& b, const SourceLocation& where, const std::string& pointer,
                   const std::string& message) {
  SourceLocation w = where;
  if (w.file.empty()) w.file = b.path;
  return badInput(w, message + (pointer.empty() ? "" : " (at " + pointer + ")"));
}

std::string describeValue(const runtime::Value& v) {
  switch (v.kind) {
    case runtime::ValueKind::kPoint: return "a point";
    case runtime::ValueKind::kNumber: return "a number";
    case runtime::ValueKind::kBool: return "a boolean";
    case runtime::ValueKind::kList: return "a list of numbers";
    case runtime::ValueKind::kObjectClasses: return "object-class names";
    case runtime::ValueKind::kText: return "text";
    case runtime::ValueKind::kNone: return "empty";
  }
  return "?";
}

// What the library declares for each assemblage and trigger the binding uses: found by lowering a
// probe mission that instantiates each of them bare (so their parameters are the library defaults).
class LibraryFacts {
 public:
  Expected<void> load(const Binding& binding, const LibraryOptions& libs,
                      const std::vector<const BoundAgent*>& assemblages,
                      const std::vector<const BoundAgent*>& triggers) {
    auto symbols = loadLibraries(libs, binding.arch, nullptr, &libraries_);
    if (!symbols) {
      Error e = symbols.error();
      e.message = "loading the CDL library for architecture '" + binding.arch + "': " + e.message;
      if (e.where.file.empty()) e.where.file = binding.path;
      return e;
    }
    std::string where = libs.dirs.empty() ? "mforge's built-in library" : "the library in " + libs.dirs.front();
    std::set<std::string> names;
    for (const BoundAgent* a : assemblages) names.insert(a->name);
    for (const BoundAgent* t : triggers) names.insert(t->name);
    for (const std::vector<const BoundAgent*>* list : {&assemblages, &triggers})
      for (const BoundAgent* a : *list)
        if (!symbols->findNamed(a->name))
          return bindingError(binding, a->name_where, a->name_pointer,
                              std::string(list == &assemblages ? "assemblage" : "trigger") + " '" + a->name +
                                  "' is not defined by " + where + " under bindArch " + binding.arch);

    // The robot's class: an agent class of the library under this architecture (MRV2, ...).
    if (!symbols->findClass(binding.robot_class))
      return bindingError(binding, binding.robot_class_where, binding.robot_class_pointer,
                          "robot class '" + binding.robot_class + "' is not defined by " + where + " under bindArch " +
                              binding.arch);

    // Probe: one state per assemblage, one Start self-rule per trigger.
    runtime::Fsa fsa;
    std::vector<std::string> state_of, rule_of;
    std::set<std::string> seen_a, seen_t;
    for (const BoundAgent* a : assemblages)
      if (seen_a.insert(a->name).second) {
        runtime::State s;
        s.name = state_of.empty() ? "Start" : "P" + std::to_string(state_of.size());
        s.label = s.name;
        s.assemblage = a->name;
        fsa.states.push_back(s);
        state_of.push_back(a->name);
      }
    for (const BoundAgent* t : triggers)
      if (seen_t.insert(t->name).second) {
        runtime::Rule r;
        r.from = "Start";
        r.to = "Start";
        r.trigger = t->name;
        fsa.rules.push_back(r);
        rule_of.push_back(t->name);
      }
    runtime::Mission probe = skeleton(binding.arch, std::move(fsa));
    std::string text = writeCdl(probe);
    SymbolTable table = symbols.value();
    table.setArch("");
    table.setLibrary("mission");
    auto file = parseFile(text, "<binding probe>", table, nullptr);
    if (!file) return Error{file.error().code, "checking the binding against the library: " + file.error().str(), {binding.path, 0, 0}};
    auto lowered = lowerMission(file.value(), table, nullptr);
    if (!lowered)
      return Error{lowered.error().code, "checking the binding against the library: " + lowered.error().str(), {binding.path, 0, 0}};
    const runtime::Fsa& f = lowered->robots.at(0).outputs.at(0).controller.fsa.at(0);
    for (std::size_t i = 0; i < state_of.size(); ++i) declared_[state_of[i]] = f.states.at(i).parameters;
    for (std::size_t i = 0; i < rule_of.size(); ++i) declared_trigger_[rule_of[i]] = f.rules.at(i).parameters;
    return {};
  }

  // Checks an agent's overrides against what the library declares for it.
  Expected<void> check(const Binding& binding, const BoundAgent& a, bool trigger) const {
    const auto& table = trigger ? declared_trigger_ : declared_;
    const std::vector<Parameter>& decl = table.at(a.name);
    for (const BoundParameter& p : a.parameters) {
      const Parameter* d = runtime::findParameter(decl, p.name);
      if (!d) {
        std::string list;
        for (const Parameter& q : decl) list += (list.empty() ? "" : ", ") + q.name;
        return bindingError(binding, p.where, p.pointer,
                            std::string(trigger ? "trigger" : "assemblage") + " '" + a.name + "' has no parameter '" +
                                p.name + "' (" + (list.empty() ? "it has none" : "its parameters: " + list) + ")");
      }
      runtime::Value given = runtime::parseValue(p.raw);
      runtime::ValueKind want = d->value.kind;
      bool classes = d->gui_type == "ObjectClasses" || d->gui_type == "OneObjectClass" ||
                     d->value.kind == runtime::ValueKind::kObjectClasses;
      bool ok = true;
      if (want == runtime::ValueKind::kPoint) ok = given.kind == runtime::ValueKind::kPoint;
      else if (want == runtime::ValueKind::kBool) ok = given.kind == runtime::ValueKind::kBool;
      else if (want == runtime::ValueKind::kNumber && !classes) ok = given.kind == runtime::ValueKind::kNumber;
      if (!ok)
        return bindingError(binding, p.where, p.pointer,
                            "parameter '" + p.name + "' of " + a.name + " is " + describeValue(d->value) + " ({" +
                                d->value.raw + "} by default), not " + describeValue(given) + " ({" + p.raw + "})");
    }
    return {};
  }

  const std::vector<Parameter>& triggerParameters(const std::string& name) const { return declared_trigger_.at(name); }
  const std::vector<std::string>& libraries() const { return libraries_; }

  // A one-robot mission around `fsa` in cfgedit's layout (also used for the real mission).
  static runtime::Mission skeleton(const std::string& arch, runtime::Fsa fsa) {
    runtime::Mission m;
    m.arch = arch;
    m.name = "NoName";
    m.gui = at(10, 10);
    m.inner_gui = at(0, 0);
    m.inner_label = "The Configuration";
    runtime::Robot r;
    r.name = "Robot1";
    r.robot_class = "MRV2";
    r.bp_name = "$VehicleBP";
    r.bp_gui = at(0, 0);
    r.label = "The robot";
    r.gui = at(13, 13);
    runtime::Output o;
    o.bp_name = "$WheelsBP";
    o.bp_label = "The Wheels Binding Point";
    o.bp_gui = at(565, 111);
    o.bp_class = "movement";
    o.actuator = "DRIVE";
    o.actuator_name = "base";
    o.actuator_label = "The Wheels Actuator";
    o.actuator_gui = at(565, 111);
    o.input = "v";
    o.input_gui = at(292, 156);
    fsa.label = "The State Machine";
    fsa.gui = at(292, 156);
    o.controller.kind = runtime::Controller::Kind::kFsa;
    o.controller.fsa.push_back(std::move(fsa));
    r.outputs.push_back(std::move(o));
    m.robots.push_back(std::move(r));
    return m;
  }

 private:
  std::vector<std::string> libraries_;
  std::map<std::string, std::vector<Parameter>> declared_;
  std::map<std::string, std::vector<Parameter>> declared_trigger_;
};

// Which policy-graph edges runs use: (node, state) pairs reachable from (start, supp b0).
struct Reach {
  std::vector<std::vector<char>> used;  // used[n][o]: some run at node n observes o
  std::vector<char> reached;            // node reached by some run
};

Reach reachability(const pomdp::Model& model, const pomdp::PolicyGraph& graph, const Binding& binding) {
  const int n_nodes = graph.size();
  const int n_states = model.numStates();
  const int n_obs = model.numObservations();
  Reach r;
  r.used.assign(static_cast<std::size_t>(n_nodes), std::vector<char>(static_cast<std::size_t>(n_obs), 0));
  r.reached.assign(static_cast<std::size_t>(n_nodes), 0);
  std::vector<char> seen(static_cast<std::size_t>(n_nodes) * static_cast<std::size_t>(n_states), 0);
  std::deque<std::pair<int, int>> queue;
  auto push = [&](int node, int state) {
    char& s = seen[static_cast<std::size_t>(node) * static_cast<std::size_t>(n_states) + static_cast<std::size_t>(state)];
    if (s) return;
    s = 1;
    r.reached[static_cast<std::size_t>(node)] = 1;
    queue.emplace_back(node, state);
  };
  for (int s = 0; s < n_states; ++s)
    if (model.initial_belief[s] > 0.0) push(graph.start, s);
  while (!queue.empty()) {
    auto [node, state] = queue.front();
    queue.pop_front();
    const pomdp::PolicyNode& pn = graph.nodes[static_cast<std::size_t>(node)];
    if (binding.actions[static_cast<std::size_t>(pn.action)].ends_mission) continue;
    const pomdp::SparseMatrix& t = model.transition[static_cast<std::size_t>(pn.action)];
    const pomdp::SparseMatrix& o = model.observation[static_cast<std::size_t>(pn.action)];
    for (pomdp::SparseMatrix::InnerIterator ti(t, state); ti; ++ti) {
      if (ti.value() <= 0.0) continue;
      int next = static_cast<int>(ti.col());
      for (pomdp::SparseMatrix::InnerIterator oi(o, next); oi; ++oi) {
        if (oi.value() <= 0.0) continue;
        int obs = static_cast<int>(oi.col());
        r.used[static_cast<std::size_t>(node)][static_cast<std::size_t>(obs)] = 1;
        int succ = pn.successor[static_cast<std::size_t>(obs)];
        if (succ >= 0) push(succ, next);
      }
    }
  }
  return r;
}

class Generator {
 public:
  Generator(const pomdp::Model& model, const pomdp::PolicyGraph& graph, const Binding& binding,
            const GenerateOptions& options)
      : model_(model), graph_(graph), binding_(binding), options_(options) {}

  Expected<GenerateResult> run() {
    if (auto ok = checkInputs(); !ok) return ok.error();
    if (auto ok = checkLibrary(); !ok) return ok.error();
    Reach reach = reachability(model_, graph_, binding_);
    for (int n = 0; n < graph_.size(); ++n) {
      if (!reach.reached[static_cast<std::size_t>(n)]) continue;
      for (int o = 0; o < model_.numObservations(); ++o)
        if (reach.used[static_cast<std::size_t>(n)][static_cast<std::size_t>(o)] &&
            graph_.nodes[static_cast<std::size_t>(n)].successor[static_cast<std::size_t>(o)] < 0)
          return badInput({}, "the policy graph is not closed: node " + std::to_string(n) + " (" +
                                  actionName(n) + ") has no successor for observation '" +
                                  model_.observations[static_cast<std::size_t>(o)] + "', which a run can see there");
    }
    std::vector<int> order = nodeOrder(reach);
    GenerateResult result;
    result.nodes = order;
    for (int n = 0; n < graph_.size(); ++n)
      if (!reach.reached[static_cast<std::size_t>(n)]) result.dropped_nodes.push_back(n);

    // States: Start, then per node (in order) its node state, then its observe or end state.
    runtime::Fsa fsa;
    runtime::State start;
    start.name = "Start";
    start.label = "Start";
    start.gui = at(100, 40);
    start.group_gui = at(10, 10);
    start.assemblage = binding_.start.present() ? binding_.start.name : "Stop";
    start.parameters = overrides(binding_.start.parameters);
    fsa.states.push_back(start);
    result.states.push_back({"Start", -1, GeneratedState::Role::kStart, false});
    std::map<int, std::size_t> row_of;
    for (std::size_t k = 0; k < order.size(); ++k) row_of[order[k]] = k;

    std::vector<runtime::Rule> rules;
    result.start_state = nodeStateName(graph_.start, actionName(graph_.start));
    rules.push_back(rule(fsa.states[0], result.start_state, "Immediate", {}, "start", at(colX(0), 100)));

    for (std::size_t k = 0; k < order.size(); ++k) {
      int n = order[k];
      const pomdp::PolicyNode& pn = graph_.nodes[static_cast<std::size_t>(n)];
      const ActionBinding& ab = binding_.actions[static_cast<std::size_t>(pn.action)];
      runtime::State s = state(nodeStateName(n, actionName(n)), ab.behavior, static_cast<int>(k), 0);
      std::size_t s_index = fsa.states.size();
      fsa.states.push_back(s);
      result.states.push_back({s.name, n, GeneratedState::Role::kNode, false});
      std::vector<Parameter> completion = completionParameters(ab);

      if (ab.ends_mission) {
        if (!ab.final_state.present()) {
          result.states.back().terminal = true;
          continue;
        }
        runtime::State end = state(s.name + "_end", ab.final_state, static_cast<int>(k), 1);
        fsa.states.push_back(end);
        result.states.push_back({end.name, n, GeneratedState::Role::kEnd, true});
        rules.push_back(rule(fsa.states[s_index], end.name, ab.completion.name, completion, "completed",
                             rowGui(static_cast<int>(k), 0, 1)));
        continue;
      }

      // Observations runs can see here, in model order with `otherwise` triggers last.
      std::vector<int> seen;
      std::set<int> successors;
      for (int o = 0; o < model_.numObservations(); ++o)
        if (reach.used[static_cast<std::size_t>(n)][static_cast<std::size_t>(o)]) {
          seen.push_back(o);
          successors.insert(pn.successor[static_cast<std::size_t>(o)]);
        }
      if (successors.size() == 1) {
        int succ = *successors.begin();
        rules.push_back(rule(fsa.states[s_index], nodeStateName(succ, actionName(succ)), ab.completion.name,
                             completion, "completed", rowGui(static_cast<int>(k), 0, 1)));
        continue;
      }
      const BoundAgent& observe_behavior = ab.observe.present() ? ab.observe : ab.behavior;
      runtime::State obs = state(s.name + "_observe", observe_behavior, static_cast<int>(k), 1);
      std::size_t obs_index = fsa.states.size();
      fsa.states.push_back(obs);
      result.states.push_back({obs.name, n, GeneratedState::Role::kObserve, false});
      rules.push_back(rule(fsa.states[s_index], obs.name, ab.completion.name, completion, "completed",
                           rowGui(static_cast<int>(k), 0, 1)));
      std::vector<int> ordered;
      const ObservationBinding* fallback = nullptr;
      int fallback_obs = -1;
      for (int o : seen) {
        const ObservationBinding* ob = observationFor(binding_, pn.action, o);
        if (!ob)
          // At the action's binding: its own "observations" is one of the two places to bind it.
          return bindingError(binding_, ab.where, ab.pointer,
                              "observation '" + model_.observations[static_cast<std::size_t>(o)] +
                                  "' has no trigger, but a run can see it after action '" + actionName(n) +
                                  "' (policy node " + std::to_string(n) +
                                  "): bind it under \"observations\" (or the action's own \"observations\")");
        if (ob->otherwise) {
          if (fallback)
            return bindingError(binding_, ob->trigger.where, ob->trigger.pointer,
                                "observations '" + model_.observations[static_cast<std::size_t>(fallback_obs)] +
                                    "' and '" + model_.observations[static_cast<std::size_t>(o)] +
                                    "' are both \"otherwise\" after action '" + actionName(n) +
                                    "': only one observation rule can be tested last");
          fallback = ob;
          fallback_obs = o;
          continue;
        }
        ordered.push_back(o);
      }
      if (fallback_obs >= 0) ordered.push_back(fallback_obs);
      for (int o : ordered) {
        const ObservationBinding* ob = observationFor(binding_, pn.action, o);
        int succ = pn.successor[static_cast<std::size_t>(o)];
        int succ_row = static_cast<int>(row_of.at(succ));
        rules.push_back(rule(fsa.states[obs_index], nodeStateName(succ, actionName(succ)), ob->trigger.name,
                             overrides(ob->trigger.parameters),
                             labelText(model_.observations[static_cast<std::size_t>(o)]),
                             at(colX(1) + 100, (rowY(static_cast<int>(k)) + rowY(succ_row)) / 2)));
      }
    }
    fsa.rules = std::move(rules);
    result.rules = static_cast<int>(fsa.rules.size());

    std::set<std::string> names;
    for (const runtime::State& s : fsa.states)
      if (!names.insert(s.name).second)
        return Error{ErrorCode::kInternal, "generated two states named " + s.name, {}};

    runtime::Mission mission = LibraryFacts::skeleton(binding_.arch, std::move(fsa));
    mission.name = options_.mission_name.empty() ? "NoName" : options_.mission_name;
    runtime::Robot& robot = mission.robots[0];
    robot.name = !options_.robot_name.empty() ? options_.robot_name
                 : !binding_.robot_name.empty() ? binding_.robot_name : "Robot1";
    robot.robot_class = binding_.robot_class;
    runtime::Output& out = robot.outputs[0];
    // In cfgedit's order (PatrolCar.cdl); the lowered IR sorts them by name again.
    for (const char* key : {"max_vel", "base_vel", "cautious_vel", "cautious_mode"})
      for (const BoundParameter& p : binding_.drive)
        if (p.name == key) out.parameters.push_back(overrideOf(p));
    out.bp_parameters = overrides(binding_.movement);

    WriteOptions wo;
    wo.header_name = options_.header_name;
    result.cdl = writeCdl(mission, wo);

    // The lower-check: the text must parse and lower against the same library.
    std::string shown = options_.header_name.empty() ? "<generated mission>" : options_.header_name;
    auto loaded = loadMissionText(result.cdl, shown, options_.libraries);
    if (!loaded)
      return Error{loaded.error().code,
                   "the generated mission does not lower against the library (check the binding " + binding_.path +
                       "): " + loaded.error().str(),
                   {}};
    result.mission = std::move(loaded->mission);
    result.libraries = loaded->libraries;
    for (const Warning& w : loaded->warnings)
      if (w.where.file == shown) result.warnings.push_back(w);
    return result;
  }

 private:
  std::string actionName(int node) const {
    return model_.actions[static_cast<std::size_t>(graph_.nodes[static_cast<std::size_t>(node)].action)];
  }

  static int rowY(int row) { return 160 + 120 * row; }
  static runtime::GuiPos rowGui(int row, int col_from, int col_to) {
    return at((colX(col_from) + colX(col_to)) / 2, rowY(row));
  }
  static int colX(int col) { return 100 + 250 * col; }

  runtime::State state(const std::string& name, const BoundAgent& agent, int row, int col) const {
    runtime::State s;
    s.name = name;
    s.label = name;
    s.gui = at(colX(col), rowY(row));
    s.group_gui = at(10, 10);
    s.assemblage = agent.name;
    s.parameters = overrides(agent.parameters);
    return s;
  }

  static runtime::Rule rule(const runtime::State& from, const std::string& to, const std::string& trigger,
                            std::vector<Parameter> params, const std::string& label, runtime::GuiPos gui) {
    runtime::Rule r;
    r.from = from.name;
    r.from_label = from.label;
    r.from_gui = from.gui;
    r.to = to;
    r.trigger = trigger;
    r.parameters = std::move(params);
    r.label = label;
    r.gui = gui;
    return r;
  }

  // The completion trigger's overrides, plus the action's own values for parameters the trigger
  // also declares and the binding leaves unset (AtGoal's Goal_Location follows GoTo's).
  std::vector<Parameter> completionParameters(const ActionBinding& ab) const {
    if (!ab.completion.present()) return {};
    std::vector<Parameter> out = overrides(ab.completion.parameters);
    for (const Parameter& d : facts_.triggerParameters(ab.completion.name)) {
      if (runtime::findParameter(out, d.name)) continue;
      for (const BoundParameter& p : ab.behavior.parameters)
        if (p.name == d.name) out.push_back(overrideOf(p));
    }
    std::sort(out.begin(), out.end(), [](const Parameter& a, const Parameter& b) { return a.name < b.name; });
    return out;
  }

  Expected<void> checkInputs() const {
    const std::string& robot = options_.robot_name;
    if (!robot.empty() && (!runtime::detail::isIdentifier(robot) || sanitize(robot) != robot))
      return Error{ErrorCode::kUsage, "robot name '" + robot + "' is not a CDL name ([A-Za-z_][A-Za-z0-9_]*)", {}};
    if (model_.isMdp()) return badInput({}, "the model has no observations (an MDP): cdlgen needs a POMDP");
    if (binding_.actions.size() != model_.actions.size() || binding_.observations.size() != model_.observations.size())
      return Error{ErrorCode::kUsage, "the binding " + binding_.path + " was read for a different model", {}};
    if (graph_.size() == 0) return badInput({}, "the policy graph has no nodes");
    if (auto closed = pomdp::checkClosed(model_, graph_); !closed) return closed.error();
    return {};
  }

  Expected<void> checkLibrary() {
    std::vector<const BoundAgent*> assemblages, triggers;
    if (binding_.start.present()) assemblages.push_back(&binding_.start);
    else assemblages.push_back(&stop_);
    for (const ActionBinding& a : binding_.actions) {
      assemblages.push_back(&a.behavior);
      if (a.observe.present()) assemblages.push_back(&a.observe);
      if (a.final_state.present()) assemblages.push_back(&a.final_state);
      if (a.completion.present()) triggers.push_back(&a.completion);
      for (const auto& o : a.observations)
        if (o) triggers.push_back(&o->trigger);
    }
    for (const auto& o : binding_.observations)
      if (o) triggers.push_back(&o->trigger);
    triggers.push_back(&immediate_);
    if (auto ok = facts_.load(binding_, options_.libraries, assemblages, triggers); !ok) return ok;
    for (const BoundAgent* a : assemblages)
      if (auto ok = facts_.check(binding_, *a, false); !ok) return ok;
    for (const BoundAgent* t : triggers)
      if (auto ok = facts_.check(binding_, *t, true); !ok) return ok;
    return {};
  }

  // Assumes the graph's actions are in range (checkClosed).
  std::vector<int> nodeOrder(const Reach& reach) const {
    std::vector<int> order;
    std::vector<char> queued(static_cast<std::size_t>(graph_.size()), 0);
    std::deque<int> queue{graph_.start};
    queued[static_cast<std::size_t>(graph_.start)] = 1;
    while (!queue.empty()) {
      int n = queue.front();
      queue.pop_front();
      order.push_back(n);
      const pomdp::PolicyNode& pn = graph_.nodes[static_cast<std::size_t>(n)];
      if (binding_.actions[static_cast<std::size_t>(pn.action)].ends_mission) continue;
      for (int o = 0; o < model_.numObservations(); ++o) {
        if (!reach.used[static_cast<std::size_t>(n)][static_cast<std::size_t>(o)]) continue;
        int succ = pn.successor[static_cast<std::size_t>(o)];
        if (succ >= 0 && !queued[static_cast<std::size_t>(succ)]) {
          queued[static_cast<std::size_t>(succ)] = 1;
          queue.push_back(succ);
        }
      }
    }
    return order;
  }

  const pomdp::Model& model_;
  const pomdp::PolicyGraph& graph_;
  const Binding& binding_;
  const GenerateOptions& options_;
  LibraryFacts facts_;
  static BoundAgent builtin(const char* name) {
    BoundAgent a;
    a.name = name;
    return a;
  }
  BoundAgent stop_ = builtin("Stop");            // Start's default behavior
  BoundAgent immediate_ = builtin("Immediate");  // Start's rule
};

}  // namespace

std::string nodeStateName(int node, const std::string& action) {
  return "N" + std::to_string(node) + "_" + sanitize(action);
}

Expected<GenerateResult> generateMission(const pomdp::Model& model, const pomdp::PolicyGraph& graph,
                                         const Binding& binding, const GenerateOptions& options) {
  return Generator(model, graph, binding, options).run();
}

}  // namespace mforge::cdl
