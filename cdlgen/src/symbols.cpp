// CDL symbol table: see symbols.hpp.
#include "mforge/cdlgen/symbols.hpp"

namespace mforge::cdl {

const ParamDecl* ClassDef::findParam(const std::string& param) const {
  for (const ParamDecl& p : params) {
    if (p.name == param) return &p;
    for (const ParamDecl& m : p.members)
      if (m.name == param) return &m;
  }
  return nullptr;
}

void SymbolTable::addType(const std::string& name, const std::string& arch) { types_[name][arch] = true; }

void SymbolTable::addClass(ClassDef def) {
  std::string name = def.name;
  std::string arch = def.arch;
  classes_[name][arch] = std::move(def);
}

void SymbolTable::addNamed(NamedDef def) {
  std::string name = def.name;
  std::string arch = def.arch;
  named_[name][arch] = std::move(def);
}

template <typename T>
const T* SymbolTable::pick(const std::map<std::string, std::map<std::string, T>>& table,
                           const std::string& name) const {
  auto it = table.find(name);
  if (it == table.end()) return nullptr;
  if (!arch_.empty()) {
    auto a = it->second.find(arch_);
    if (a != it->second.end()) return &a->second;
  }
  auto g = it->second.find("");
  if (g != it->second.end()) return &g->second;
  return nullptr;
}

bool SymbolTable::hasType(const std::string& name) const { return pick(types_, name) != nullptr; }
const ClassDef* SymbolTable::findClass(const std::string& name) const { return pick(classes_, name); }
const NamedDef* SymbolTable::findNamed(const std::string& name) const { return pick(named_, name); }

std::vector<const NamedDef*> SymbolTable::visibleNamed() const {
  std::vector<const NamedDef*> out;
  for (const auto& entry : named_)
    if (const NamedDef* d = pick(named_, entry.first)) out.push_back(d);
  return out;
}

void addBuiltins(SymbolTable& symbols) {
  for (const char* t : {"number", "string", "direction", "location", "void", "boolean", "expression",
                        "member", "commands", "UTM"})
    symbols.addType(t, "");
  for (const char* arch : {"UGV", "AuRA", "AuRA.urban", "AuRA.naval"})
    for (const char* t : {"int", "char", "short", "long", "float", "double", "unsigned", "signed", "string"})
      symbols.addType(t, arch);
  for (const char* a : {"True", "False"}) {
    ClassDef def;
    def.kind = Statement::Kind::kDefAgent;
    def.name = a;
    def.type = "boolean";
    def.library = "builtin";
    symbols.addClass(std::move(def));
  }
}

}  // namespace mforge::cdl
