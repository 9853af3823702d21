// Graphviz export: see dot.hpp.
#include "mforge/cdlgen/dot.hpp"

#include <cstdio>
#include <map>

namespace mforge::cdl {
namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') { out += "\\n"; continue; }
    out += c;
  }
  return out + "\"";
}

std::string shortValue(const runtime::Parameter& p) {
  std::string r = p.value.raw;
  return r.size() > 24 ? r.substr(0, 21) + "..." : r;
}

class DotWriter {
 public:
  std::string run(const runtime::Mission& m) {
    out_ = "digraph mission {\n  rankdir=LR;\n  node [shape=box, style=rounded, fontname=\"Helvetica\"];\n"
           "  edge [fontname=\"Helvetica\", fontsize=10];\n";
    for (const runtime::Robot& r : m.robots)
      for (const runtime::Output& o : r.outputs)
        for (const runtime::Fsa& f : o.controller.fsa)
          fsa(f, (r.name.empty() ? r.robot_class : r.name) + " / " + o.actuator);
    for (const runtime::Fsa& f : m.fsas) fsa(f, f.name.empty() ? "FSA" : f.name);
    out_ += "}\n";
    return out_;
  }

 private:
  void fsa(const runtime::Fsa& f, const std::string& title) {
    int id = next_cluster_++;
    std::string prefix = "f" + std::to_string(id) + "_";
    out_ += "  subgraph cluster_" + std::to_string(id) + " {\n    label=" +
            quote(title + (f.label.empty() ? "" : " (" + f.label + ")")) + ";\n";
    std::map<std::string, std::string> ids;
    int n = 0;
    for (const runtime::State& s : f.states) ids[s.name] = prefix + std::to_string(n++);
    for (const runtime::State& s : f.states) {
      std::string text = s.name + (s.label.empty() || s.label == s.name ? "" : " |" + s.label + "|") + "\n" +
                         (s.assemblage.empty() ? "?" : s.assemblage);
      for (const runtime::Parameter& p : s.parameters)
        if (p.overridden) text += "\n" + p.name + " = " + shortValue(p);
      bool terminal = true;
      for (const runtime::Rule& r : f.rules) terminal = terminal && r.from != s.name;
      out_ += "    " + ids[s.name] + " [label=" + quote(text) +
              (s.name == "Start" ? ", penwidth=2" : "") + (terminal ? ", peripheries=2" : "") + "];\n";
    }
    std::map<std::string, int> order;
    for (const runtime::Rule& r : f.rules) {
      int k = ++order[r.from];
      std::string text = std::to_string(k) + ". " + r.trigger;
      for (const runtime::Parameter& p : r.parameters)
        if (p.overridden) text += "\n" + p.name + " = " + shortValue(p);
      out_ += "    " + ids[r.from] + " -> " + ids[r.to] + " [label=" + quote(text) + "];\n";
    }
    out_ += "  }\n";
    for (const runtime::State& s : f.states)
      for (const runtime::Fsa& sub : s.sub_fsa) fsa(sub, title + " / " + s.name);
  }

  std::string out_;
  int next_cluster_ = 0;
};

}  // namespace

std::string toDot(const runtime::Mission& mission) { return DotWriter().run(mission); }

}  // namespace mforge::cdl
