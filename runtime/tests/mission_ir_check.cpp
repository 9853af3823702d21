// Compile check: the mission IR builds as C++17 with -fno-exceptions -fno-rtti (the runtime's flags).
#include "mforge/runtime/mission.hpp"

namespace mforge::runtime {
bool missionIrSelfCheck() {
  Mission a;
  Mission b = a;
  Value v = parseValue("1.0, 2.5");
  return a == b && v.kind == ValueKind::kPoint && a.allFsas().empty();
}
}  // namespace mforge::runtime
