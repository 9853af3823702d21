// Diagnostics and their renderings: see diagnostic.hpp.
#include "mforge/verify/diagnostic.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace mforge::verify {

const char* toString(Severity severity) {
  switch (severity) {
    case Severity::kError: return "error";
    case Severity::kWarning: return "warning";
    case Severity::kNote: return "note";
  }
  return "error";
}

const std::vector<RuleInfo>& rules() {
  static const std::vector<RuleInfo> kRules = {
      {"syntax-error", Severity::kError, "The mission is not valid CDL"},
      {"library-error", Severity::kError, "A library file could not be parsed"},
      {"unknown-name", Severity::kError, "A name the libraries do not define (outside states and triggers)"},
      {"invalid-mission", Severity::kError, "The mission cannot be lowered (robot not bound, inputs not connected, ...)"},
      {"no-start", Severity::kError, "The FSA has no state named Start"},
      {"multiple-start", Severity::kError, "The FSA defines Start more than once"},
      {"duplicate-state", Severity::kError, "A state is defined more than once"},
      {"undefined-state", Severity::kError, "A rule leaves from or goes to a state the FSA does not define"},
      {"unknown-assemblage", Severity::kError, "A state's behavior names no assemblage of the libraries"},
      {"unknown-trigger", Severity::kError, "A rule's trigger names no trigger of the libraries"},
      {"unknown-parameter", Severity::kError,
       "The mission sets a parameter the assemblage or trigger does not declare (MissionLab drops it)"},
      {"wrong-shape", Severity::kError, "A parameter value has the wrong shape (a number where a point is expected)"},
      {"atgoal-mismatch", Severity::kError,
       "An AtGoal's Goal_Location is farther than its Goal_Tolerance from the state's goal: it never fires"},
      {"negative-wait", Severity::kError, "A Wait trigger has a negative delay"},
      {"goal-outside-area", Severity::kError, "A goal lies outside the world's mission area"},
      {"unreachable-state", Severity::kWarning, "No sequence of rules leads from Start to the state"},
      {"missing-exit", Severity::kWarning, "A state without rules whose behavior keeps moving the robot"},
      {"trap-cycle", Severity::kWarning, "States from which no terminal state can be reached"},
      {"shadowed-rule", Severity::kWarning, "A rule can never fire: an earlier rule of its state is always true or identical"},
      {"never-fires", Severity::kWarning, "A rule whose trigger is always false"},
      {"goal-in-obstacle", Severity::kWarning, "A goal lies inside an obstacle of the world"},
      {"goal-on-wall", Severity::kWarning, "A goal lies within a robot radius of a wall of the world"},
      {"cdl-warning", Severity::kWarning, "A warning of the CDL front end about the mission file"},
  };
  return kRules;
}

const RuleInfo* findRule(std::string_view code) {
  for (const RuleInfo& r : rules())
    if (code == r.code) return &r;
  return nullptr;
}

Counts count(const std::vector<Diagnostic>& diagnostics) {
  Counts c;
  for (const Diagnostic& d : diagnostics) {
    if (d.severity == Severity::kError) ++c.errors;
    else if (d.severity == Severity::kWarning) ++c.warnings;
    else ++c.notes;
  }
  return c;
}

void sortDiagnostics(std::vector<Diagnostic>& diagnostics) {
  std::stable_sort(diagnostics.begin(), diagnostics.end(), [](const Diagnostic& a, const Diagnostic& b) {
    if (a.where.file != b.where.file) return a.where.file < b.where.file;
    if (a.where.line != b.where.line) return a.where.line < b.where.line;
    if (a.where.col != b.where.col) return a.where.col < b.where.col;
    return a.code < b.code;
  });
}

namespace {

std::string plural(int n, const char* word) { return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s"); }

nlohmann::ordered_json editJson(const TextEdit& e) {
  nlohmann::ordered_json j;
  j["file"] = e.begin.file;
  j["line"] = e.begin.line;
  j["col"] = e.begin.col;
  j["end_line"] = e.end_line;
  j["end_col"] = e.end_col;
  j["text"] = e.text;
  return j;
}

}  // namespace

std::string renderText(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) {
    std::string loc = d.where.str();
    out += fmt::format("{}{}: {} [{}]\n", loc.empty() ? "" : loc + ": ", toString(d.severity), d.message, d.code);
    for (const Fix& f : d.fixes)
      out += fmt::format("  fix{}: {}\n", f.safe ? " (safe, --fix applies it)" : "", f.description);
  }
  Counts c = count(diagnostics);
  out += fmt::format("{}, {}", plural(c.errors, "error"), plural(c.warnings, "warning"));
  if (c.notes) out += ", " + plural(c.notes, "note");
  out += "\n";
  return out;
}

nlohmann::ordered_json renderJson(const std::vector<Diagnostic>& diagnostics) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Diagnostic& d : diagnostics) {
    nlohmann::ordered_json j;
    j["code"] = d.code;
    j["severity"] = toString(d.severity);
    j["file"] = d.where.file;
    j["line"] = d.where.line;
    j["col"] = d.where.col;
    j["message"] = d.message;
    nlohmann::ordered_json fixes = nlohmann::ordered_json::array();
    for (const Fix& f : d.fixes) {
      nlohmann::ordered_json fj;
      fj["description"] = f.description;
      fj["safe"] = f.safe;
      nlohmann::ordered_json edits = nlohmann::ordered_json::array();
      for (const TextEdit& e : f.edits) edits.push_back(editJson(e));
      fj["edits"] = edits;
      fixes.push_back(fj);
    }
    j["fixes"] = fixes;
    list.push_back(j);
  }
  Counts c = count(diagnostics);
  nlohmann::ordered_json out;
  out["diagnostics"] = list;
  out["errors"] = c.errors;
  out["warnings"] = c.warnings;
  out["notes"] = c.notes;
  return out;
}

nlohmann::ordered_json renderSarif(const std::vector<Diagnostic>& diagnostics, const std::string& tool_version) {
  auto level = [](Severity s) { return s == Severity::kError ? "error" : s == Severity::kWarning ? "warning" : "note"; };
  nlohmann::ordered_json rule_list = nlohmann::ordered_json::array();
  for (const RuleInfo& r : rules()) {
    nlohmann::ordered_json j;
    j["id"] = r.code;
    j["shortDescription"] = {{"text", r.summary}};
    j["defaultConfiguration"] = {{"level", level(r.severity)}};
    rule_list.push_back(j);
  }
  auto region = [](int line, int col, int end_line, int end_col) {
    nlohmann::ordered_json r;
    r["startLine"] = line;
    if (col > 0) r["startColumn"] = col;
    if (end_line > 0) r["endLine"] = end_line;
    if (end_col > 0) r["endColumn"] = end_col;
    return r;
  };
  nlohmann::ordered_json results = nlohmann::ordered_json::array();
  for (const Diagnostic& d : diagnostics) {
    nlohmann::ordered_json j;
    j["ruleId"] = d.code;
    for (std::size_t i = 0; i < rules().size(); ++i)
      if (d.code == rules()[i].code) j["ruleIndex"] = i;
    j["level"] = level(d.severity);
    j["message"] = {{"text", d.message}};
    nlohmann::ordered_json phys;
    phys["artifactLocation"] = {{"uri", d.where.file}};
    if (d.where.line > 0) phys["region"] = region(d.where.line, d.where.col, 0, 0);
    nlohmann::ordered_json loc;
    loc["physicalLocation"] = phys;
    j["locations"] = nlohmann::ordered_json::array({loc});
    // SARIF fixes need artifact changes: only the fix-its with text edits qualify.
    nlohmann::ordered_json fixes = nlohmann::ordered_json::array();
    for (const Fix& f : d.fixes) {
      if (f.edits.empty()) continue;
      nlohmann::ordered_json changes = nlohmann::ordered_json::array();
      for (const TextEdit& e : f.edits) {
        nlohmann::ordered_json rep;
        rep["deletedRegion"] = region(e.begin.line, e.begin.col, e.end_line, e.end_col);
        rep["insertedContent"] = {{"text", e.text}};
        nlohmann::ordered_json ch;
        ch["artifactLocation"] = {{"uri", e.begin.file}};
        ch["replacements"] = nlohmann::ordered_json::array({rep});
        changes.push_back(ch);
      }
      nlohmann::ordered_json fj;
      fj["description"] = {{"text", f.description}};
      fj["artifactChanges"] = changes;
      fixes.push_back(fj);
    }
    if (!fixes.empty()) j["fixes"] = fixes;
    results.push_back(j);
  }
  nlohmann::ordered_json driver;
  driver["name"] = "mforge";
  driver["version"] = tool_version;
  driver["rules"] = rule_list;
  nlohmann::ordered_json run;
  run["tool"] = {{"driver", driver}};
  run["results"] = results;
  nlohmann::ordered_json log;
  log["$schema"] = "https://json.schemastore.org/sarif-2.1.0.json";
  log["version"] = "2.1.0";
  log["runs"] = nlohmann::ordered_json::array({run});
  return log;
}

}  // namespace mforge::verify
