// Graphviz export of a mission's FSAs: one cluster per FSA (robot / output / sub-FSA), a node per
// state labelled with its name, label and assemblage, an edge per rule labelled with its trigger
// and its position in the state's rule order (the first true trigger wins). Deterministic text.
#pragma once

#include <string>

#include "mforge/runtime/mission.hpp"

namespace mforge::cdl {

std::string toDot(const runtime::Mission& mission);

}  // namespace mforge::cdl
