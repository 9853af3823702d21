// The CDL symbol table. MissionLab's lexer returns different token kinds for an identifier depending
// on what it was declared as (agent class, binding-point class, robot, named agent, ...), so the
// libraries must be loaded before a mission parses (MISSIONLAB.md §2). Our parser consults this table
// the same way: a name followed by `(` must be a declared class, a bare name a declared agent.
//
// Scoping (MISSIONLAB.md §5): every definition belongs to an architecture (`defAgent[AuRA] ...`, or
// whatever `bindArch` was in force in the file that defined it) or to none (generic). A lookup made
// while architecture A is bound sees A's definitions first, then the generic ones.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "mforge/cdlgen/ast.hpp"

namespace mforge::cdl {

// A declared class: defType/defOp/defAgent/defSensor/defActuator/defIBP/defOBP/defRBP/defRobot.
struct ClassDef {
  Statement::Kind kind = Statement::Kind::kDefAgent;
  std::string name;
  std::string arch;       // "" = generic
  std::string binds;
  std::string type;
  std::string style;      // defOp: FSAstyle|SELECTstyle|MDLstyle|RLstyle
  std::string label;
  std::vector<ParamDecl> params;
  std::string library;    // file tag the definition came from ("default.AuRA.urban", "mission")
  SourceLocation where;

  // The parameter named `param` (also inside `list [ ... ]`), or nullptr.
  const ParamDecl* findParam(const std::string& param) const;
};

// A named agent: a top-level `Name:[ ... ]` / `Name:CLASS(...)`, an instGroup, instBP or instAgent.
struct NamedDef {
  std::string name;
  std::string arch;
  Statement::Kind kind = Statement::Kind::kAgent;  // kAgent, kInstGroup, kInstBP, kInstAgent
  std::string from;       // instBP: the binding-point class
  Expr expr;              // the definition (a copy of the AST)
  Gui gui;
  bool has_label = false;
  std::string label;
  std::string library;
  SourceLocation where;
};

class SymbolTable {
 public:
  // The architecture in force (bindArch); "" while none is bound.
  const std::string& arch() const { return arch_; }
  void setArch(std::string arch) { arch_ = std::move(arch); }

  // The tag recorded on definitions added from now on ("default.gen", "agents.AuRA", "mission").
  const std::string& library() const { return library_; }
  void setLibrary(std::string tag) { library_ = std::move(tag); }

  void addType(const std::string& name, const std::string& arch);
  void addClass(ClassDef def);
  void addNamed(NamedDef def);

  bool hasType(const std::string& name) const;
  const ClassDef* findClass(const std::string& name) const;
  const NamedDef* findNamed(const std::string& name) const;

  // Every named definition visible under the current architecture, sorted by name (for "did you
  // mean" suggestions).
  std::vector<const NamedDef*> visibleNamed() const;

  std::size_t classCount() const { return classes_.size(); }
  std::size_t namedCount() const { return named_.size(); }

 private:
  template <typename T>
  const T* pick(const std::map<std::string, std::map<std::string, T>>& table,
                const std::string& name) const;

  std::string arch_;
  std::string library_;
  // name -> arch -> definition (later definitions in the same scope replace earlier ones).
  std::map<std::string, std::map<std::string, bool>> types_;
  std::map<std::string, std::map<std::string, ClassDef>> classes_;
  std::map<std::string, std::map<std::string, NamedDef>> named_;
};

// The built-in declarations MissionLab's compiler makes before reading any library (its
// `preload.cdl` and main.cc): free types number/string/direction/location, C types per architecture,
// and the agents True()/False().
void addBuiltins(SymbolTable& symbols);

}  // namespace mforge::cdl
