// Verifier diagnostics: what `mforge verify` reports about a mission, and how it is printed.
//
// A Diagnostic has a stable code (see rules() and docs/verify.md), a severity, the `file:line:col`
// it is about, a one-line message and zero or more fix-its. A fix-it describes its change in words,
// may carry text edits (for editors and SARIF) and, when it is safe to apply without a human's
// judgement, an edit of the mission IR that applyFixes() performs (verify.hpp).
//
// Three renderings: compiler-style text, a JSON object whose `diagnostics` list holds objects with
// code, severity, file, line, col, message, fixes; and SARIF 2.1.0. All are deterministic.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "mforge/support/error.hpp"

namespace mforge::verify {

enum class Severity { kError, kWarning, kNote };

const char* toString(Severity severity);  // "error", "warning", "note"

// Replace the text from `begin` (inclusive) to (end_line, end_col) (exclusive) by `text`.
// An insertion has end == begin.
struct TextEdit {
  SourceLocation begin;
  int end_line = 0;
  int end_col = 0;
  std::string text;
};

// An edit of the mission IR. FSAs are numbered in runtime::Mission::allFsas() order.
struct IrEdit {
  enum class Kind {
    kNone,         // the fix-it is advice only
    kInsertStart,  // add state `Start` (assemblage, defined_in) with one rule `trigger` -> `target`
    kRenameState,  // rename state `state` to `name` (society entry and every rule)
    kRemoveState,  // remove state `state` and every rule from or to it
    kDropRule,     // remove rule number `rule` (index in Fsa::rules)
  };
  Kind kind = Kind::kNone;
  std::size_t fsa = 0;
  std::size_t rule = 0;
  std::string state;
  std::string name;
  std::string target;
  std::string assemblage, assemblage_defined_in;
  std::string trigger, trigger_defined_in;
};

struct Fix {
  std::string description;      // "insert state 'Start' with `if [Immediate] goto S1`"
  bool safe = false;            // applied by `mforge verify --fix`
  std::vector<TextEdit> edits;  // optional textual form
  IrEdit ir;
};

struct Diagnostic {
  std::string code;             // stable: "no-start", "unknown-parameter", ...
  Severity severity = Severity::kError;
  SourceLocation where;
  std::string message;          // one line
  std::vector<Fix> fixes;
};

// The catalogue of codes, with default severity and a one-line summary (SARIF rules, docs).
struct RuleInfo {
  const char* code;
  Severity severity;
  const char* summary;
};
const std::vector<RuleInfo>& rules();
const RuleInfo* findRule(std::string_view code);

struct Counts {
  int errors = 0;
  int warnings = 0;
  int notes = 0;
};
Counts count(const std::vector<Diagnostic>& diagnostics);

// Sorts by file, line, col, then code (stable for equal keys): the order every renderer prints.
void sortDiagnostics(std::vector<Diagnostic>& diagnostics);

// `file:line:col: severity: message [code]`, each fix-it on an indented `fix:` line, then a
// summary line ("2 errors, 1 warning").
std::string renderText(const std::vector<Diagnostic>& diagnostics);

// {"diagnostics": [...], "errors": n, "warnings": n, "notes": n}.
nlohmann::ordered_json renderJson(const std::vector<Diagnostic>& diagnostics);

// A SARIF 2.1.0 log with one run of tool "mforge" (rules = every code, results = the diagnostics).
nlohmann::ordered_json renderSarif(const std::vector<Diagnostic>& diagnostics,
                                   const std::string& tool_version = "0.1.0");

}  // namespace mforge::verify
