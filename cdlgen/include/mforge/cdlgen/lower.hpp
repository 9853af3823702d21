// Lowering: CDL syntax tree (+ the symbol table it was parsed against) -> the runtime's Mission IR.
// Resolves each state's and trigger's library entity, its defaults and the mission's pushed-up
// overrides (MISSIONLAB.md §6), keeps rules in file order, and checks what MissionLab's compiler
// checks: one `Start` per FSA, rules between existing states, robots bound to a `vehicle`, and every
// input of a primitive the mission wires itself connected.
#pragma once

#include <vector>

#include "mforge/cdlgen/ast.hpp"
#include "mforge/cdlgen/parser.hpp"
#include "mforge/cdlgen/symbols.hpp"
#include "mforge/runtime/mission.hpp"

namespace mforge::cdl {

Expected<runtime::Mission> lowerMission(const File& file, const SymbolTable& symbols,
                                        std::vector<Warning>* warnings = nullptr);

struct LowerOptions {
  // Lenient lowering, for `mforge verify`, which reports these problems itself as diagnostics:
  // an FSA without `Start`, a state defined twice (both kept, in file order), rules of / to
  // undefined states (kept), and a state or trigger naming no known entity (kept with its name as
  // `assemblage` / `trigger`, an empty `defined_in`, and the mission's overrides as parameters;
  // such a mission parses only with ParseOptions::resolve_names off). Other errors still fail.
  bool lenient = false;
};

Expected<runtime::Mission> lowerMission(const File& file, const SymbolTable& symbols,
                                        std::vector<Warning>* warnings, const LowerOptions& options);

}  // namespace mforge::cdl
