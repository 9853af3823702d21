// What the libraries declare, as the verifier needs it: for each assemblage and trigger the
// parameters it declares (with their defaults and GUI types), and what kind of behavior it is
// (a trigger that is always true, a behavior that stops the robot, ...). The mission IR keeps only
// resolved values; this is the other half of the parameter checks (unknown names, wrong shapes).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "mforge/cdlgen/symbols.hpp"
#include "mforge/runtime/mission.hpp"
#include "mforge/support/error.hpp"

namespace mforge::verify {

struct ParameterDecl {
  std::string name;
  bool has_default = false;
  runtime::Value default_value;  // meaningful when has_default
  std::string gui_type;          // "Map_Location", "Range_01", ... or ""
};

struct EntityDecl {
  enum class Kind { kAssemblage, kTrigger, kOther };
  std::string name;
  std::string defined_in;        // "agents.AuRA.urban:GoTo"
  Kind kind = Kind::kOther;
  std::string core;              // the primitive / coordinator class it comes down to ("NOOP", "COOP")
  std::vector<ParameterDecl> parameters;  // sorted by name
  bool stop_like = false;        // NOOP / NULL_MS / HALT / TERMINATE_MISSION / RESET_WORLD: the robot stays put
  bool ends_run = false;         // HALT / TERMINATE_MISSION / RESET_WORLD: ends the robot's run or episode
  bool always_true = false;      // CONSTANT {true} (Immediate, FirstTime)
  bool always_false = false;     // CONSTANT {false} (Never)

  const ParameterDecl* findParameter(const std::string& param) const;
};

class Catalog {
 public:
  // Every named library definition visible under the symbol table's current architecture (the one
  // the mission bound), and where the mission's own named groups were written.
  static Catalog fromSymbols(const cdl::SymbolTable& symbols);

  void add(EntityDecl entity);
  const EntityDecl* find(const std::string& name) const;
  // Public names (not `$private`) of the given kind, sorted.
  std::vector<std::string> names(EntityDecl::Kind kind) const;

  // Where the mission's named groups (`instGroup $AN_376 from [...]`) start.
  std::map<std::string, SourceLocation> mission_groups;

 private:
  std::map<std::string, EntityDecl> entities_;
};

}  // namespace mforge::verify
