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

}  // namespace mforge::cdl
