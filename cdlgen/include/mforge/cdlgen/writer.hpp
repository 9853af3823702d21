// CDL writer: prints a Mission IR as the CDL cfgedit writes (see MissionLab's
// demos/tmr_demos/PatrolCar.cdl): bindArch, one instGroup per state that came from a named group,
// the output binding points (movement -> DRIVE -> FSA, pantilt -> PANTILT -> ...), the vehicle
// binding point of each robot, and the final robot list. Only the parameters the mission set
// (Parameter::overridden) are written, so parse -> write -> parse gives an equal IR.
// Deterministic: the same IR always gives the same bytes.
#pragma once

#include <string>

#include "mforge/runtime/mission.hpp"

namespace mforge::cdl {

struct WriteOptions {
  std::string header_name;  // shown in the header comment ("" = "mission")
};

std::string writeCdl(const runtime::Mission& mission, const WriteOptions& options = {});

}  // namespace mforge::cdl
