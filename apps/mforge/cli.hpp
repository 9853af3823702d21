// Shared plumbing of the mforge front end: how a verb registers, how results and errors leave the
// process. Exit codes (SPEC §5): 0 success, 1 negative result, 2 usage, 3 bad input, 4 internal.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/runtime/program.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/support/error.hpp"

namespace mforge::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitNegative = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitBadInput = 3;
inline constexpr int kExitInternal = 4;

// Each verb stores its action here; main() runs the one CLI11 selected.
struct Dispatcher {
  std::function<int()> action;
  // Binds `fn` as the action of `cmd`.
  void bind(CLI::App* cmd, std::function<int()> fn);
};

// Prints `error` compiler-style on stderr and returns the matching exit code.
int fail(const Error& error);

// Prints one JSON object on stdout (pretty, stable key order as inserted by nlohmann's ordered_json).
void printJson(const nlohmann::ordered_json& object);

// Writes an artifact atomically, refusing to overwrite any of `inputs`.
Expected<void> writeArtifact(const std::string& path, const std::string& content,
                             const std::vector<std::string>& inputs = {});

// GoTo_CBR's case library for `mission`: `cases` (.cases or .json) if given, else, when the mission has
// a CBR state, MissionLab's fixed cbr_behavioral_select.cases beside the mission file (MissionLab's
// controller opens that name in the robot's working directory); no library when there is neither (the
// runtime's load error then names what is missing). Checks the library's region count against
// `num_regions`. Shared by `mforge run` and `mforge runtime emit` (run_commands.cpp). The names go to
// CompileInputs::cbr_case_names, so that a library the robot saves keeps them.
struct LoadedCases {
  std::vector<runtime::CbrCase> cases;
  std::vector<std::string> names;  // parallel
};
Expected<std::optional<LoadedCases>> loadCaseLibraryFor(const std::string& cases, const std::string& mission_path,
                                                        const runtime::Mission& mission, int num_regions);


// The CDL libraries of a verb: its --lib directories, else $MFORGE_CDL_LIB when set, else the
// built-in library (cdl_commands.cpp).
cdl::LibraryOptions cdlLibraries(const std::vector<std::string>& lib_dirs);

// Reads and lowers a mission with cdlLibraries(lib_dirs), printing the mission's own warnings on
// stderr (library oddities are MissionLab's, not the user's, and are not shown).
Expected<cdl::LoadedMission> loadMission(const std::string& path, const std::vector<std::string>& lib_dirs);

// Reads a world (.ovl, docs/formats/world.md) with the simulator's reader, printing its warnings
// (ignored items) on stderr as `file:line:col: warning: ...`. Every verb that takes --world uses it
// (sim_commands.cpp).
Expected<sim::World> loadWorld(const std::string& path);

// "X<sep>Y" as two numbers (--size 100x100, --start 5,50); a usage error naming `flag` otherwise.
Expected<sim::Vec2> parsePair(const std::string& text, char sep, const char* flag);

// One registration function per tool, each in its own <tool>_commands.cpp.
void registerPomdpCommands(CLI::App& app, Dispatcher& dispatcher);
void registerCdlCommands(CLI::App& app, Dispatcher& dispatcher);      // cdl check|fmt|dot, cdlgen
void registerVerifyCommands(CLI::App& app, Dispatcher& dispatcher);   // verify
void registerCdlgenCommands(CLI::App& app, Dispatcher& dispatcher);   // cdlgen
void registerSimCommands(CLI::App& app, Dispatcher& dispatcher);      // sim field|show|info
void registerRunCommands(CLI::App& app, Dispatcher& dispatcher);      // run
void registerRuntimeCommands(CLI::App& app, Dispatcher& dispatcher);  // runtime emit
void registerExperimentCommands(CLI::App& app, Dispatcher& dispatcher);  // experiment pomdp-cost|lm
void registerPlanCommands(CLI::App& app, Dispatcher& dispatcher);     // plan

}  // namespace mforge::cli
