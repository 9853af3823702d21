// Case libraries for the CBR behavioural selector (ALGORITHMS.md §3; docs/formats/cases.md): the
// in-memory CaseLibrary, our versioned JSON format, and MissionLab's `.cases` text format
// (cbr_behavioral_select.cases). The robot never parses files: toRuntimeCases() turns a library into
// the runtime's plain CbrCase arrays, which compile() puts into the Program.
//
// Readers return Expected<CaseLibrary>; malformed input is an Error with `file:line:col` (for the
// .cases format the exact token; for JSON syntax the byte, for JSON content line 1 with the JSON path in
// the message). Sizes are checked before anything is allocated for them.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "mforge/runtime/cbr.hpp"
#include "mforge/support/error.hpp"

namespace mforge::casebase {

// A feature value as MissionLab stores it: the value plus three degrees it carries along but never
// uses in matching (probability, importance, membership; all 1 in practice).
struct Feature {
  double value = 0.0;
  double prob = 1.0;
  double importance = 1.0;
  double membership = 1.0;
  friend bool operator==(const Feature&, const Feature&) = default;
};

struct Region {
  Feature density;   // G_j in [0, 1]
  Feature distance;  // R_j in metres
  friend bool operator==(const Region&, const Region&) = default;
};

// One case output (runtime::CbrOutput order; runtime::cbrOutputSpec names them).
struct Output {
  double value = 0.0;           // whole numbers for Noise_Persistence
  bool adapt = false;           // adaptation may change it
  bool has_adaptation = false;  // the last adaptation step is known
  double adaptation = 0.0;
  friend bool operator==(const Output&, const Output&) = default;
};

struct Case {
  int type = 1;                 // MissionLab's MOVETO_CASE_TYPE
  int id = 1;
  std::string name;             // one token (no whitespace)
  Feature goal_distance;
  std::vector<Region> regions;  // region 0 centred on the goal, then counter-clockwise
  Feature short_term, long_term;
  Feature case_time;            // time units the case asks to run
  std::array<Output, runtime::kCbrOutputs> outputs{};
  double success = 0.0;         // [-1, 1]
  double heur_thresh = 0.0;     // learning: "Heuristics Threshold"
  double improvement = 0.0;     // learning: "Improvement"
  // Training statistics (casebase train; JSON only, MissionLab's text has no place for them):
  // applications of the case and its spreading activation (docs/casebase.md).
  std::int64_t uses = 0;
  double activation = 0.0;
  friend bool operator==(const Case&, const Case&) = default;
};

// A case with MissionLab's default outputs (runtime::cbrOutputSpec) and `regions` empty regions.
Case defaultCase(int id, int regions);

struct CaseLibrary {
  bool modifiable = true;       // MissionLab saves a modifiable library after learning
  std::vector<Case> cases;
  // The number of regions every case has (0 for an empty library).
  int numRegions() const { return cases.empty() ? 0 : static_cast<int>(cases.front().regions.size()); }
  friend bool operator==(const CaseLibrary&, const CaseLibrary&) = default;
};

// Limits the readers enforce before allocating.
constexpr int kMaxCases = 100000;
constexpr int kMaxRegions = runtime::kCbrMaxRegions;

// Consistency: at least one region and at most kMaxRegions, the same number in every case, unique ids,
// finite values, whole-number persistence, one-token names. `file` names the source in the error;
// a reader that knows where case i starts passes `case_at`, and an error about a case points there.
Expected<void> validate(const CaseLibrary& lib, const std::string& file = "",
                        const std::function<SourceLocation(std::size_t)>& case_at = {});

// MissionLab's `.cases` text (see docs/formats/cases.md for the grammar).
Expected<CaseLibrary> readCasesText(std::string_view text, const std::string& file);
// Writes MissionLab's layout (%f values); fails on a library validate() rejects.
Expected<std::string> writeCasesText(const CaseLibrary& lib);

// Our JSON format ("format": "mforge-cases", "version": 1).
Expected<CaseLibrary> readCasesJson(std::string_view text, const std::string& file);
std::string writeCasesJson(const CaseLibrary& lib);

// Reads either format: `.json` by extension, `.cases` by extension, otherwise by content (a leading
// '{' is JSON).
Expected<CaseLibrary> readCaseLibraryFile(const std::string& path);
// The text to write at `path`: MissionLab's `.cases` layout when it ends in `.cases`, else our JSON.
Expected<std::string> caseLibraryFileText(const CaseLibrary& lib, const std::string& path);

// The runtime's view (names, types and the unused degrees are dropped; caseNames keeps the names for
// CompileInputs::cbr_case_names) and back (`names`, parallel to `cases`, e.g. runtime::cbrCaseName's;
// DEFAULT*<id> where none is given).
std::vector<runtime::CbrCase> toRuntimeCases(const CaseLibrary& lib);
std::vector<std::string> caseNames(const CaseLibrary& lib);
CaseLibrary fromRuntimeCases(const std::vector<runtime::CbrCase>& cases, bool modifiable = true,
                             const std::vector<std::string>& names = {});

// MissionLab's fixed library file name (its CBR controller opens it in the working directory).
inline constexpr const char* kMissionLabCasesFile = "cbr_behavioral_select.cases";

}  // namespace mforge::casebase
