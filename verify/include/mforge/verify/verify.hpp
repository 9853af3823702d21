// Static checks of FSA missions (issue 3, docs/verify.md): the mistakes MissionLab's own tools
// miss or reject with a bare message — a missing or doubled Start, rules to undefined states,
// unknown assemblages, triggers and parameters (MissionLab silently drops `%Goal_Locaton`), values
// of the wrong shape, unreachable states, missing exit conditions, trap cycles, rules that can never
// fire, an AtGoal that cannot fire because its goal is not the GoTo's, a negative Wait, and, with
// a world, goals outside the mission area, inside an obstacle or on a wall.
//
// Entry points:
//  * verify(mission, options): the checks on a lowered mission IR. Parameter and entity checks need
//    the library declarations (options.catalog); without them only the structural checks run.
//  * verifyText / verifyFile: the whole front end for `mforge verify`: reads the libraries, parses
//    and lowers the mission leniently (verify.cpp turns front-end errors into diagnostics with
//    codes), builds the catalog and runs verify(). Fails (Error) only when a file cannot be read.
//  * applyFixes(mission, diagnostics): applies the safe fix-its to the IR and says what changed;
//    writeFixedCdl() prints the result with cdlgen's writer, keeping the recurrent annotation.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mforge/cdlgen/library.hpp"
#include "mforge/runtime/mission.hpp"
#include "mforge/verify/catalog.hpp"
#include "mforge/verify/diagnostic.hpp"
#include "mforge/sim/world.hpp"

namespace mforge::verify {

// The annotation that marks a mission as recurrent (patrols, infinite-horizon policies): a CDL
// comment anywhere in the file, `// mforge: recurrent` or `/* mforge: recurrent */`. MissionLab's
// compiler ignores comments, so the file stays valid CDL.
inline constexpr std::string_view kRecurrentAnnotation = "// mforge: recurrent";
bool hasRecurrentAnnotation(std::string_view cdl_text);

struct VerifyOptions {
  bool recurrent = false;             // silences trap-cycle
  const sim::World* world = nullptr;  // non-owning; goal checks when set (sim::readOvl)
  const Catalog* catalog = nullptr;   // non-owning; parameter and entity checks when set
  std::string_view source;            // the mission's text: precise columns and text edits (optional)
  std::string file;                   // names diagnostics that have no IR location

  Expected<void> validate() const;
};

std::vector<Diagnostic> verify(const runtime::Mission& mission, const VerifyOptions& options = {});

struct VerifyRequest {
  cdl::LibraryOptions libraries;
  const sim::World* world = nullptr;  // non-owning
  bool recurrent = false;             // in addition to the file's own annotation
};

struct VerifyResult {
  std::vector<Diagnostic> diagnostics;             // sorted
  std::optional<runtime::Mission> mission;         // absent when the mission could not be lowered
  std::shared_ptr<const Catalog> catalog;          // absent when the libraries could not be read
  bool recurrent = false;                          // the file carries the annotation
};

Expected<VerifyResult> verifyText(std::string_view text, const std::string& path,
                                  const VerifyRequest& request = {});
Expected<VerifyResult> verifyFile(const std::string& path, const VerifyRequest& request = {});

// Applies every safe fix-it of `diagnostics` to `mission` (which they were computed on) and returns
// one line per change ("removed unreachable state 'S3'"), in diagnostic order.
std::vector<std::string> applyFixes(runtime::Mission& mission, const std::vector<Diagnostic>& diagnostics);

// The mission as CDL (cdlgen's writer), with the recurrent annotation first when `recurrent`.
std::string writeFixedCdl(const runtime::Mission& mission, bool recurrent, const std::string& header_name = "");

}  // namespace mforge::verify
