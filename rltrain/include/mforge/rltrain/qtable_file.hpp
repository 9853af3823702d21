// Q-table files (docs/formats/qtable.md): the one reader and writer of "mforge-qtable" v1, shared by
// `mforge run --qtable`, `mforge runtime emit --qtable` and `mforge rltrain q`.
#pragma once

#include <string>
#include <vector>

#include "mforge/sim/run.hpp"
#include "mforge/support/error.hpp"

namespace mforge::rltrain {

// Reads a Q-table file. A path that does not exist is an empty set (a run then starts fresh); a
// malformed file is kBadInput at file:line:col (JSON syntax) or file:1:1 naming the field. Sizes are
// checked against the runtime's limit (states x actions <= 2^20) before anything is allocated.
Expected<std::vector<sim::QTable>> readQTableFile(const std::string& path);

// The file's text for `tables` (`mission` is informational): shortest round-trip numbers, so
// write -> read is exact and the same tables give the same bytes.
std::string qTableFileJson(const std::vector<sim::QTable>& tables, const std::string& mission);

}  // namespace mforge::rltrain
