// Deterministic number formatting for artifacts: the shortest text that reads back to the same
// double, identical on every platform (fmt's Dragonbox), never locale-dependent.
#pragma once

#include <string>

#include <fmt/format.h>

namespace mforge {

inline std::string formatDouble(double v) { return fmt::format("{}", v); }

// Fixed number of significant digits, for human-facing tables.
inline std::string formatSig(double v, int digits) { return fmt::format("{:.{}g}", v, digits); }

}  // namespace mforge
