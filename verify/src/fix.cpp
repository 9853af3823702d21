// Applying the safe fix-its to the IR, and writing the result: see verify.hpp.
#include <algorithm>
#include <map>
#include <set>

#include <fmt/format.h>

#include "mforge/cdlgen/writer.hpp"
#include "mforge/verify/verify.hpp"

namespace mforge::verify {
namespace {

// Mutable FSAs in Mission::allFsas() order.
void collect(runtime::Fsa& f, std::vector<runtime::Fsa*>& out) {
  out.push_back(&f);
  for (runtime::State& s : f.states)
    for (runtime::Fsa& sub : s.sub_fsa) collect(sub, out);
}

std::vector<runtime::Fsa*> mutableFsas(runtime::Mission& m) {
  std::vector<runtime::Fsa*> out;
  for (runtime::Robot& r : m.robots)
    for (runtime::Output& o : r.outputs)
      for (runtime::Fsa& f : o.controller.fsa) collect(f, out);
  for (runtime::Fsa& f : m.fsas) collect(f, out);
  return out;
}

struct FsaEdits {
  std::set<std::size_t> drop_rules;
  std::set<std::string> remove_states;
  std::map<std::string, std::string> renames;
  const IrEdit* insert_start = nullptr;
};

}  // namespace

std::vector<std::string> applyFixes(runtime::Mission& mission, const std::vector<Diagnostic>& diagnostics) {
  std::vector<runtime::Fsa*> fsas = mutableFsas(mission);
  std::map<std::size_t, FsaEdits> edits;
  std::vector<std::string> changes;
  for (const Diagnostic& d : diagnostics)
    for (const Fix& f : d.fixes) {
      if (!f.safe || f.ir.kind == IrEdit::Kind::kNone || f.ir.fsa >= fsas.size()) continue;
      FsaEdits& e = edits[f.ir.fsa];
      bool fresh = true;
      switch (f.ir.kind) {
        case IrEdit::Kind::kDropRule: fresh = e.drop_rules.insert(f.ir.rule).second; break;
        case IrEdit::Kind::kRemoveState: fresh = e.remove_states.insert(f.ir.state).second; break;
        case IrEdit::Kind::kRenameState: fresh = e.renames.emplace(f.ir.state, f.ir.name).second; break;
        case IrEdit::Kind::kInsertStart:
          fresh = !e.insert_start;
          if (fresh) e.insert_start = &f.ir;
          break;
        case IrEdit::Kind::kNone: break;
      }
      if (fresh) changes.push_back(fmt::format("{}: {}", d.where.str(), f.description));
    }
  // Highest index first: editing FSA k can only move FSAs nested in it, which come after k.
  for (auto it = edits.rbegin(); it != edits.rend(); ++it) {
    runtime::Fsa& f = *fsas[it->first];
    const FsaEdits& e = it->second;
    std::vector<runtime::Rule> kept;
    for (std::size_t i = 0; i < f.rules.size(); ++i) {
      const runtime::Rule& r = f.rules[i];
      if (e.drop_rules.count(i) || e.remove_states.count(r.from) || e.remove_states.count(r.to)) continue;
      kept.push_back(r);
    }
    f.rules = std::move(kept);
    f.states.erase(std::remove_if(f.states.begin(), f.states.end(),
                                  [&](const runtime::State& s) { return e.remove_states.count(s.name) > 0; }),
                   f.states.end());
    for (const auto& [from, to] : e.renames) {
      for (runtime::State& s : f.states)
        if (s.name == from) s.name = to;
      for (runtime::Rule& r : f.rules) {
        if (r.from == from) r.from = to;
        if (r.to == from) r.to = to;
      }
    }
    if (const IrEdit* ins = e.insert_start) {
      runtime::State s;
      s.name = "Start";
      s.label = "Start";
      s.assemblage = ins->assemblage;
      s.defined_in = ins->assemblage_defined_in;
      s.where = f.where;
      runtime::Rule r;
      r.from = "Start";
      r.to = ins->target;
      r.trigger = ins->trigger;
      r.defined_in = ins->trigger_defined_in;
      r.from_label = "Start";
      r.where = f.where;
      f.states.insert(f.states.begin(), std::move(s));
      f.rules.insert(f.rules.begin(), std::move(r));
    }
  }
  return changes;
}

std::string writeFixedCdl(const runtime::Mission& mission, bool recurrent, const std::string& header_name) {
  cdl::WriteOptions wo;
  wo.header_name = header_name;
  std::string text = cdl::writeCdl(mission, wo);
  if (recurrent) text = std::string(kRecurrentAnnotation) + "\n" + text;
  return text;
}

}  // namespace mforge::verify
