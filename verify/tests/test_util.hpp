// Helpers shared by the verifier's tests: a small mission in cfgedit's style around an FSA body.
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mforge/support/files.hpp"
#include "mforge/verify/verify.hpp"

namespace mforge::verify::testing {

inline std::string sharedDir() { return MFORGE_SHARED_DIR; }
inline std::string missionlabLib() { return sharedDir() + "/missionlab/lib"; }
inline std::string missionlabDemos() { return sharedDir() + "/missionlab/demos"; }
inline bool haveMissionLab() { return std::filesystem::is_directory(missionlabLib()); }

// `body` is the inside of `FSA( ... )`: society and rules entries, comma-separated.
inline std::string mission(const std::string& body, const std::string& prefix = "") {
  return prefix + "bindArch AuRA.urban;\n\ninstBP<1,2> |Wheels| $W from movement(\n  v<0,0> = ,\n"
                  "  bound_to = base:DRIVE(\n        v<3,4> = FSA(\n" +
         body +
         ")<9,9>|Machine|,\n        max_vel = {0.5})<1,2>|Actuator|\n);\n\n"
         "instBP<0,0> $V from vehicle(\n  bound_to = r1:MRV2(\nr1:[\n          $W]\n)<13,13>|The robot|\n);\n\n"
         "Cfg:[\n[\n    $V]<0,0>|The Configuration|\n]<10,10>\n";
}

inline std::string state(const std::string& name, const std::string& behavior) {
  return "  society[" + name + "]<0,0>|" + name + "| = " + behavior + ",\n";
}
inline std::string goTo(const std::string& name, const std::string& goal) {
  return state(name, "[ %Goal_Location = {" + goal + "}, GoTo ]");
}
inline std::string rule(const std::string& from, const std::string& trigger, const std::string& to,
                        const std::string& overrides = "") {
  return "  rules[" + from + "]<0,0>|" + from + "| = if [ " + (overrides.empty() ? "" : overrides + ", ") + trigger +
         " ]<0,0> goto " + to + ",\n";
}
// Removes the trailing ",\n" of the last entry.
inline std::string body(std::string entries) {
  if (entries.size() >= 2 && entries.compare(entries.size() - 2, 2, ",\n") == 0) entries.erase(entries.size() - 2);
  return entries + "\n";
}

inline VerifyResult run(const std::string& text, const VerifyRequest& req = {}) {
  auto r = verifyText(text, "m.cdl", req);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().str());
  return r.ok() ? std::move(r.value()) : VerifyResult{};
}

inline std::vector<const Diagnostic*> withCode(const VerifyResult& r, const std::string& code) {
  std::vector<const Diagnostic*> out;
  for (const Diagnostic& d : r.diagnostics)
    if (d.code == code) out.push_back(&d);
  return out;
}
inline bool has(const VerifyResult& r, const std::string& code) { return !withCode(r, code).empty(); }

inline std::string dump(const VerifyResult& r) { return renderText(r.diagnostics); }

}  // namespace mforge::verify::testing
