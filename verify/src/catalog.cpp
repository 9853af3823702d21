// Library declarations for the verifier: see catalog.hpp.
#include "mforge/verify/catalog.hpp"

#include <algorithm>
#include <cctype>
#include <set>

namespace mforge::verify {
namespace {

using cdl::Expr;
using cdl::Link;

constexpr int kMaxDepth = 64;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

class EntityWalker {
 public:
  explicit EntityWalker(const cdl::SymbolTable& symbols) : sym_(symbols) {}

  EntityDecl run(const cdl::NamedDef& d) {
    EntityDecl e;
    e.name = d.name;
    e.defined_in = d.library + ":" + d.name;
    std::set<std::string> seen{d.name};
    walk(d.expr, true, 0, seen);
    for (auto& [name, decl] : params_) e.parameters.push_back(decl);
    const Expr* core = unwrap(d.expr, 0);
    if (core) {
      e.core = core->name;
      if (const cdl::ClassDef* c = sym_.findClass(core->name)) {
        std::string type = lower(c->type);
        if (type == "boolean") e.kind = EntityDecl::Kind::kTrigger;
        else if (type == "vector") e.kind = EntityDecl::Kind::kAssemblage;
      }
      const std::string& k = e.core;
      e.stop_like = k == "NOOP" || k == "NULL_MS" || k == "HALT" || k == "TERMINATE_MISSION" || k == "RESET_WORLD";
      e.ends_run = k == "HALT" || k == "TERMINATE_MISSION" || k == "RESET_WORLD";
      if (k == "True") e.always_true = true;
      if (k == "False") e.always_false = true;
      if (k == "CONSTANT") {
        for (const Link& l : core->args)
          if (l.is_link && !l.pushed && l.name == "value" && l.value[0].kind == Expr::Kind::kInit) {
            runtime::Value v = runtime::parseValue(l.value[0].text);
            if (v.kind == runtime::ValueKind::kBool) (v.boolean ? e.always_true : e.always_false) = true;
          }
      }
    }
    return e;
  }

 private:
  ParameterDecl& declare(const std::string& name) {
    ParameterDecl& p = params_[name];
    p.name = name;
    return p;
  }

  // `group_level`: e is the entity's top group or a member of it (where `%x = {v}` are the
  // GUI-editable defaults, MISSIONLAB §6); deeper, pushed names are declared without defaults.
  void walk(const Expr& e, bool group_level, int depth, std::set<std::string>& seen) {
    if (depth > kMaxDepth) return;
    if (e.kind == Expr::Kind::kPushUp && !e.push_name.empty()) {
      ParameterDecl& p = declare(e.push_name);
      if (p.gui_type.empty()) p.gui_type = e.text;
    }
    if (e.kind == Expr::Kind::kRef) {
      const cdl::NamedDef* d = sym_.findNamed(e.name);
      if (d && d->library != "mission" && seen.insert(e.name).second) walk(d->expr, group_level, depth + 1, seen);
      return;
    }
    bool group = e.kind == Expr::Kind::kGroup;
    // The entity's own defaults first: outer definitions win over those of what it wraps.
    for (const Link& l : e.args) {
      if (!l.is_link || !l.pushed) continue;
      ParameterDecl& p = declare(l.name);
      const Expr& v = l.value[0];
      if (group && group_level && v.kind == Expr::Kind::kInit && !p.has_default) {
        p.has_default = true;
        p.default_value = runtime::parseValue(v.text);
      }
      if (v.kind == Expr::Kind::kPushUp && !v.text.empty() && v.push_name.empty() && p.gui_type.empty())
        p.gui_type = v.text;
    }
    for (const Link& l : e.args)
      for (const Expr& v : l.value) walk(v, group && group_level && !l.is_link, depth + 1, seen);
  }

  // The agent an entity comes down to: through groups (their member) and library references.
  const Expr* unwrap(const Expr& e, int depth) const {
    if (depth > kMaxDepth) return nullptr;
    switch (e.kind) {
      case Expr::Kind::kAgent: return &e;
      case Expr::Kind::kGroup: {
        const Expr* member = nullptr;
        for (const Link& l : e.args)
          if (!l.is_link) member = &l.value[0];
        return member ? unwrap(*member, depth + 1) : nullptr;
      }
      case Expr::Kind::kRef: {
        const cdl::NamedDef* d = sym_.findNamed(e.name);
        if (d) return unwrap(d->expr, depth + 1);
        if (sym_.findClass(e.name)) return &e;  // a class used by name
        return nullptr;
      }
      default: return nullptr;
    }
  }

  const cdl::SymbolTable& sym_;
  std::map<std::string, ParameterDecl> params_;
};

}  // namespace

const ParameterDecl* EntityDecl::findParameter(const std::string& param) const {
  auto it = std::lower_bound(parameters.begin(), parameters.end(), param,
                             [](const ParameterDecl& p, const std::string& n) { return p.name < n; });
  return it != parameters.end() && it->name == param ? &*it : nullptr;
}

Catalog Catalog::fromSymbols(const cdl::SymbolTable& symbols) {
  Catalog c;
  for (const cdl::NamedDef* d : symbols.visibleNamed()) {
    if (d->library == "mission") {
      c.mission_groups[d->name] = d->where;
      continue;
    }
    c.add(EntityWalker(symbols).run(*d));
  }
  return c;
}

void Catalog::add(EntityDecl entity) {
  std::sort(entity.parameters.begin(), entity.parameters.end(),
            [](const ParameterDecl& a, const ParameterDecl& b) { return a.name < b.name; });
  std::string name = entity.name;
  entities_[name] = std::move(entity);
}

const EntityDecl* Catalog::find(const std::string& name) const {
  auto it = entities_.find(name);
  return it == entities_.end() ? nullptr : &it->second;
}

std::vector<std::string> Catalog::names(EntityDecl::Kind kind) const {
  std::vector<std::string> out;
  for (const auto& [name, e] : entities_)
    if (e.kind == kind && !name.empty() && name[0] != '$') out.push_back(name);
  return out;
}

}  // namespace mforge::verify
