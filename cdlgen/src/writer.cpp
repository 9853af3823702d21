// CDL writer: see writer.hpp.
#include "mforge/cdlgen/writer.hpp"

#include <cstdio>
#include <set>
#include <string>

namespace mforge::cdl {
namespace {

using runtime::Parameter;

std::string ind(int n) { return std::string(static_cast<std::size_t>(n), ' '); }

std::string gui(const runtime::GuiPos& g) {
  return g.present ? "<" + std::to_string(g.x) + "," + std::to_string(g.y) + ">" : "";
}
std::string label(const std::string& l) { return l.empty() ? "" : "|" + l + "|"; }

class Writer {
 public:
  explicit Writer(const runtime::Mission& m) : m_(m) {}

  std::string run(const WriteOptions& options) {
    out_ += "/*************************************************\n*\n* This CDL file ";
    out_ += options.header_name.empty() ? "mission" : options.header_name;
    out_ += " was written by mforge\n*\n**************************************************/\n\n";
    if (!m_.arch.empty()) out_ += "bindArch " + m_.arch + ";\n\n";
    std::set<std::string> groups;
    for (const runtime::Robot& r : m_.robots)
      for (const runtime::Output& o : r.outputs)
        for (const runtime::Fsa& f : o.controller.fsa) instGroups(f, groups);
    for (const runtime::Fsa& f : m_.fsas) instGroups(f, groups);
    for (const runtime::Robot& r : m_.robots)
      for (const runtime::Output& o : r.outputs)
        if (!o.bp_name.empty()) {
          out_ += "instBP" + gui(o.bp_gui) + (o.bp_label.empty() ? "" : " " + label(o.bp_label)) + " " +
                  o.bp_name + " from " + output(o, 2) + ";\n\n";
        }
    for (const runtime::Robot& r : m_.robots)
      if (!r.bp_name.empty())
        out_ += "instBP" + gui(r.bp_gui) + (r.bp_label.empty() ? "" : " " + label(r.bp_label)) + " " +
                r.bp_name + " from " + vehicle(r) + ";\n\n";
    // The final robot list.
    out_ += m_.name.empty() ? "[\n" : m_.name + ":[\n";
    std::string items;
    if (!m_.robots.empty()) {
      std::string inner = "[\n";
      for (std::size_t i = 0; i < m_.robots.size(); ++i) {
        const runtime::Robot& r = m_.robots[i];
        inner += ind(4) + (r.bp_name.empty() ? vehicle(r) : r.bp_name) + (i + 1 < m_.robots.size() ? ",\n" : "");
      }
      inner += "]" + gui(m_.inner_gui) + label(m_.inner_label);
      items += inner;
    }
    for (const runtime::Fsa& f : m_.fsas) {
      if (!items.empty()) items += ",\n";
      items += fsa(f, 2);
    }
    out_ += items + "\n]" + gui(m_.gui) + label(m_.label) + "\n";
    return out_;
  }

 private:
  void instGroups(const runtime::Fsa& f, std::set<std::string>& done) {
    for (const runtime::State& s : f.states) {
      for (const runtime::Fsa& sub : s.sub_fsa) instGroups(sub, done);
      if (s.group.empty() || !done.insert(s.group).second) continue;
      out_ += "instGroup " + s.group + " from " + groupBody(s.parameters, member(s, 2), 2) + ";\n\n";
    }
  }

  // `[ %a = {..}, %b = {..}\n, MEMBER]` in cfgedit's layout.
  static std::string groupBody(const std::vector<Parameter>& params, const std::string& member, int depth) {
    std::string s = "[\n";
    bool any = false;
    for (const Parameter& p : params) {
      if (!p.overridden) continue;
      s += (any ? ",\n" : "") + ind(depth + 2) + "%" + p.name + " = {" + p.value.raw + "}";
      any = true;
    }
    if (any) s += "\n,\n";
    s += ind(depth) + member + "]";
    return s;
  }

  static bool anyOverride(const std::vector<Parameter>& params) {
    for (const Parameter& p : params)
      if (p.overridden) return true;
    return false;
  }

  // The member of a state's group: its assemblage, or its inline FSA / coordinator.
  std::string member(const runtime::State& s, int depth) {
    if (!s.sub_fsa.empty()) return fsa(s.sub_fsa[0], depth);
    if (!s.coordinator.empty()) return coordinator(s.coordinator[0], depth);
    return s.assemblage;
  }

  std::string stateValue(const runtime::State& s, int depth) {
    if (!s.group.empty()) return s.group;
    if (!anyOverride(s.parameters) && !s.group_gui.present && (!s.sub_fsa.empty() || !s.coordinator.empty()))
      return member(s, depth);
    return groupBody(s.parameters, member(s, depth + 2), depth + 2) + gui(s.group_gui);
  }

  std::string fsa(const runtime::Fsa& f, int depth) {
    std::string s = (f.name.empty() ? "" : f.name + ":") + "FSA(\n";
    std::vector<std::string> parts;
    for (const runtime::State& st : f.states)
      parts.push_back(ind(depth + 4) + "society[" + st.name + "]" + gui(st.gui) + label(st.label) + " = " +
                      stateValue(st, depth + 4));
    for (const runtime::Rule& r : f.rules)
      parts.push_back(ind(depth + 4) + "rules[" + r.from + "]" + gui(r.from_gui) + label(r.from_label) +
                      " = if " + groupBody(r.parameters, r.trigger, depth + 6) + gui(r.gui) + label(r.label) +
                      "\n goto " + r.to);
    for (std::size_t i = 0; i < parts.size(); ++i) s += parts[i] + (i + 1 < parts.size() ? ",\n" : "");
    s += ")" + gui(f.gui) + label(f.label);
    return s;
  }

  std::string coordinator(const runtime::Coordinator& c, int depth) {
    std::string s = (c.name.empty() ? "" : c.name + ":") + c.kind + "(\n";
    std::vector<std::string> parts;
    for (const Parameter& p : c.parameters)
      parts.push_back(ind(depth + 2) + (p.overridden ? "" : "") + p.name + " = {" + p.value.raw + "}");
    for (const runtime::CoordinatorMember& m : c.members) {
      std::string v;
      if (m.agent.empty()) {
        const Parameter* p = runtime::findParameter(m.parameters, "value");
        v = "{" + (p ? p->value.raw : std::string()) + "}";
      } else {
        v = groupBody(m.parameters, m.agent, depth + 4) + label(m.label);
      }
      parts.push_back(ind(depth + 2) + m.list + "[" + m.index + "] = " + v);
      if (m.list == "members") {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", m.weight);
        parts.push_back(ind(depth + 2) + "weight[" + m.index + "] = {" + buf + "}");
      }
    }
    for (std::size_t i = 0; i < parts.size(); ++i) s += parts[i] + (i + 1 < parts.size() ? ",\n" : "");
    s += ")" + label(c.label);
    return s;
  }

  std::string controller(const runtime::Controller& c, int depth) {
    switch (c.kind) {
      case runtime::Controller::Kind::kFsa: return fsa(c.fsa[0], depth);
      case runtime::Controller::Kind::kCoordinator: return coordinator(c.coordinator[0], depth);
      case runtime::Controller::Kind::kAgent:
        if (!anyOverride(c.parameters)) return c.agent;
        return groupBody(c.parameters, c.agent, depth + 2);
      case runtime::Controller::Kind::kNone: return "";
    }
    return "";
  }

  std::string output(const runtime::Output& o, int depth) {
    std::string s = o.bp_class + "(\n";
    if (!o.input.empty()) s += ind(depth) + o.input + "<0,0> = ,\n";
    for (const Parameter& p : o.bp_parameters)
      if (p.overridden) s += ind(depth) + p.name + " = {" + p.value.raw + "},\n";
    s += ind(depth) + "bound_to = " + (o.actuator_name.empty() ? "" : o.actuator_name + ":") + o.actuator + "(\n";
    std::vector<std::string> parts;
    if (!o.input.empty())
      parts.push_back(ind(depth + 6) + o.input + gui(o.input_gui) + " = " + controller(o.controller, depth + 6));
    for (const Parameter& p : o.parameters)
      if (p.overridden) parts.push_back(ind(depth + 6) + p.name + " = {" + p.value.raw + "}");
    for (std::size_t i = 0; i < parts.size(); ++i) s += parts[i] + (i + 1 < parts.size() ? ",\n" : "");
    s += ")" + gui(o.actuator_gui) + label(o.actuator_label) + "\n)";
    return s;
  }

  std::string vehicle(const runtime::Robot& r) {
    std::string s = "vehicle(\n  bound_to = " + (r.name.empty() ? "" : r.name + ":") + r.robot_class + "(\n";
    s += (r.name.empty() ? "" : r.name + ":") + "[\n";
    for (std::size_t i = 0; i < r.outputs.size(); ++i) {
      const runtime::Output& o = r.outputs[i];
      s += ind(10) + (o.bp_name.empty() ? output(o, 12) : o.bp_name) + (i + 1 < r.outputs.size() ? ",\n" : "");
    }
    s += "]\n)" + gui(r.gui) + label(r.label) + "\n)";
    return s;
  }

  const runtime::Mission& m_;
  std::string out_;
};

}  // namespace

std::string writeCdl(const runtime::Mission& mission, const WriteOptions& options) {
  return Writer(mission).run(options);
}

}  // namespace mforge::cdl
