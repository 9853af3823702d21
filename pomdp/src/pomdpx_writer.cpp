// Writer for SARSOP's POMDPX, in flat form: one state variable (state_0/state_1), one observation
// variable, one action variable and one reward variable. T and O are written as one TBL entry per
// non-zero; the initial belief as one `-` entry; rewards as one Func whose entries are the model's
// RewardRules in order (`*` for wildcards; POMDPX, like Cassandra, lets later entries override).
// Deterministic: formatDouble for numbers, index order everywhere.
#include <string>

#include <fmt/format.h>

#include "mforge/pomdp/io.hpp"
#include "mforge/support/format.hpp"

namespace mforge::pomdp {
namespace {

std::string escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

void valueEnum(std::string& out, const std::vector<std::string>& names) {
  out += "<ValueEnum>";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ' ';
    out += escape(names[i]);
  }
  out += "</ValueEnum>";
}

void entry(std::string& out, const std::string& instance, const char* table, const std::string& value) {
  out += fmt::format("<Entry><Instance>{}</Instance><{}>{}</{}></Entry>\n", instance, table, value, table);
}

}  // namespace

std::string writePomdpx(const Model& m) {
  const bool pomdp = !m.isMdp();
  auto st = [&](int s) { return escape(m.states[static_cast<std::size_t>(s)]); };
  auto ac = [&](int a) { return escape(m.actions[static_cast<std::size_t>(a)]); };
  auto ob = [&](int o) { return escape(m.observations[static_cast<std::size_t>(o)]); };

  std::string out;
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<pomdpx version=\"1.0\" id=\"mforge\" xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"pomdpx.xsd\">\n";
  out += "<Description>Written by mforge (flat POMDPX).</Description>\n";
  out += fmt::format("<Discount>{}</Discount>\n", formatDouble(m.discount));
  out += "<Variable>\n";
  out += "<StateVar vnamePrev=\"state_0\" vnameCurr=\"state_1\" fullyObs=\"false\">";
  valueEnum(out, m.states);
  out += "</StateVar>\n";
  if (pomdp) {
    out += "<ObsVar vname=\"obs\">";
    valueEnum(out, m.observations);
    out += "</ObsVar>\n";
  }
  out += "<ActionVar vname=\"action\">";
  valueEnum(out, m.actions);
  out += "</ActionVar>\n";
  out += "<RewardVar vname=\"reward\"/>\n";
  out += "</Variable>\n";

  out += "<InitialStateBelief>\n<CondProb><Var>state_0</Var><Parent>null</Parent><Parameter type=\"TBL\">\n";
  {
    std::string values;
    for (Eigen::Index s = 0; s < m.initial_belief.size(); ++s) {
      if (s > 0) values += ' ';
      values += formatDouble(m.initial_belief[s]);
    }
    entry(out, "-", "ProbTable", values);
  }
  out += "</Parameter></CondProb>\n</InitialStateBelief>\n";

  out += "<StateTransitionFunction>\n<CondProb><Var>state_1</Var><Parent>action state_0</Parent>"
         "<Parameter type=\"TBL\">\n";
  for (int a = 0; a < static_cast<int>(m.transition.size()); ++a) {
    const SparseMatrix& t = m.transition[static_cast<std::size_t>(a)];
    for (int s = 0; s < t.outerSize(); ++s)
      for (SparseMatrix::InnerIterator it(t, s); it; ++it)
        if (it.value() != 0.0)
          entry(out, fmt::format("{} {} {}", ac(a), st(s), st(static_cast<int>(it.col()))), "ProbTable",
                formatDouble(it.value()));
  }
  out += "</Parameter></CondProb>\n</StateTransitionFunction>\n";

  if (pomdp) {
    out += "<ObsFunction>\n<CondProb><Var>obs</Var><Parent>action state_1</Parent><Parameter type=\"TBL\">\n";
    for (int a = 0; a < static_cast<int>(m.observation.size()); ++a) {
      const SparseMatrix& o = m.observation[static_cast<std::size_t>(a)];
      for (int s = 0; s < o.outerSize(); ++s)
        for (SparseMatrix::InnerIterator it(o, s); it; ++it)
          if (it.value() != 0.0)
            entry(out, fmt::format("{} {} {}", ac(a), st(s), ob(static_cast<int>(it.col()))), "ProbTable",
                  formatDouble(it.value()));
    }
    out += "</Parameter></CondProb>\n</ObsFunction>\n";
  }

  // The coarsest Func parents that still carry every rule: state_1 and obs only when some rule
  // names a next state or an observation.
  bool uses_next = false, uses_obs = false;
  for (const RewardRule& r : m.full_reward.rules()) {
    uses_next = uses_next || r.next_state != kAny;
    uses_obs = uses_obs || r.observation != kAny;
  }
  uses_obs = uses_obs && pomdp;
  out += "<RewardFunction>\n<Func><Var>reward</Var><Parent>action state_0";
  if (uses_next) out += " state_1";
  if (uses_obs) out += " obs";
  out += "</Parent><Parameter type=\"TBL\">\n";
  for (const RewardRule& r : m.full_reward.rules()) {
    std::string inst = fmt::format("{} {}", r.action == kAny ? "*" : ac(r.action), r.state == kAny ? "*" : st(r.state));
    if (uses_next) {
      inst += ' ';
      inst += r.next_state == kAny ? "*" : st(r.next_state);
    }
    if (uses_obs) {
      inst += ' ';
      inst += r.observation == kAny ? "*" : ob(r.observation);
    }
    entry(out, inst, "ValueTable", formatDouble(r.value));
  }
  out += "</Parameter></Func>\n</RewardFunction>\n";
  out += "</pomdpx>\n";
  return out;
}

}  // namespace mforge::pomdp
