// One call from a .cdl file to the Mission IR: pick the architecture the mission binds, load that
// architecture's libraries (ours or --lib's), parse the mission against them, lower it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "mforge/cdlgen/ast.hpp"
#include "mforge/cdlgen/library.hpp"
#include "mforge/cdlgen/parser.hpp"
#include "mforge/runtime/mission.hpp"

namespace mforge::cdl {

struct LoadedMission {
  File ast;
  runtime::Mission mission;
  std::vector<Warning> warnings;
  std::vector<std::string> libraries;  // library files loaded, in order
};

// Parses and lowers mission text; `path` names it in diagnostics.
Expected<LoadedMission> loadMissionText(std::string_view text, const std::string& path,
                                        const LibraryOptions& libraries = {});

// Reads `path` and calls loadMissionText.
Expected<LoadedMission> loadMissionFile(const std::string& path, const LibraryOptions& libraries = {});

// Parses only (libraries, then the mission), without lowering.
Expected<File> parseMissionText(std::string_view text, const std::string& path,
                                const LibraryOptions& libraries = {},
                                std::vector<Warning>* warnings = nullptr);

}  // namespace mforge::cdl
