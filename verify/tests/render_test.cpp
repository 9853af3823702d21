// Text, JSON and SARIF 2.1.0 renderings of diagnostics.
#include <set>

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace mforge::verify {
namespace {

using namespace testing;

VerifyResult typoMission() {
  return run(mission(body(state("Start", "[ Stop ]") + state("S1", "[ %Goal_Locaton = {10, 20}, GoTo ]") +
                          state("Lost", "[ Stop ]") + rule("Start", "Immediate", "S1"))));
}

TEST(Render, Text) {
  VerifyResult r = typoMission();
  std::string t = renderText(r.diagnostics);
  EXPECT_NE(t.find("m.cdl:"), std::string::npos) << t;
  EXPECT_NE(t.find(": error: "), std::string::npos) << t;
  EXPECT_NE(t.find("[unknown-parameter]"), std::string::npos) << t;
  EXPECT_NE(t.find("  fix: rename '%Goal_Locaton' to '%Goal_Location'"), std::string::npos) << t;
  EXPECT_NE(t.find("1 error, "), std::string::npos) << t;
}

TEST(Render, JsonShape) {
  VerifyResult r = typoMission();
  nlohmann::ordered_json j = renderJson(r.diagnostics);
  ASSERT_TRUE(j["diagnostics"].is_array());
  ASSERT_FALSE(j["diagnostics"].empty());
  std::set<std::string> severities{"error", "warning", "note"};
  for (const auto& d : j["diagnostics"]) {
    for (const char* k : {"code", "severity", "file", "message"}) EXPECT_TRUE(d[k].is_string()) << k;
    for (const char* k : {"line", "col"}) EXPECT_TRUE(d[k].is_number_integer()) << k;
    EXPECT_TRUE(severities.count(d["severity"].get<std::string>()));
    EXPECT_TRUE(d["fixes"].is_array());
    EXPECT_NE(findRule(d["code"].get<std::string>()), nullptr);
  }
  EXPECT_EQ(j["errors"], 1);
  // Round trip through text.
  EXPECT_EQ(nlohmann::json::parse(j.dump()).at("diagnostics").size(), r.diagnostics.size());
}

TEST(Render, SarifShape) {
  VerifyResult r = typoMission();
  nlohmann::ordered_json s = renderSarif(r.diagnostics);
  EXPECT_EQ(s["version"], "2.1.0");
  EXPECT_TRUE(s["$schema"].is_string());
  ASSERT_EQ(s["runs"].size(), 1u);
  const auto& run0 = s["runs"][0];
  EXPECT_EQ(run0["tool"]["driver"]["name"], "mforge");
  const auto& rule_list = run0["tool"]["driver"]["rules"];
  ASSERT_EQ(rule_list.size(), rules().size());
  std::set<std::string> ids;
  for (const auto& rl : rule_list) ids.insert(rl["id"].get<std::string>());
  ASSERT_EQ(run0["results"].size(), r.diagnostics.size());
  std::set<std::string> levels{"error", "warning", "note", "none"};
  bool saw_fix = false;
  for (const auto& res : run0["results"]) {
    EXPECT_TRUE(ids.count(res["ruleId"].get<std::string>()));
    EXPECT_EQ(rule_list[res["ruleIndex"].get<std::size_t>()]["id"], res["ruleId"]);
    EXPECT_TRUE(levels.count(res["level"].get<std::string>()));
    EXPECT_TRUE(res["message"]["text"].is_string());
    ASSERT_EQ(res["locations"].size(), 1u);
    const auto& pl = res["locations"][0]["physicalLocation"];
    EXPECT_EQ(pl["artifactLocation"]["uri"], "m.cdl");
    EXPECT_GE(pl["region"]["startLine"].get<int>(), 1);
    if (res.contains("fixes")) {
      saw_fix = true;
      for (const auto& f : res["fixes"]) {
        EXPECT_TRUE(f["description"]["text"].is_string());
        ASSERT_FALSE(f["artifactChanges"].empty());
        const auto& rep = f["artifactChanges"][0]["replacements"][0];
        EXPECT_GE(rep["deletedRegion"]["startLine"].get<int>(), 1);
        EXPECT_TRUE(rep["insertedContent"]["text"].is_string());
      }
    }
  }
  EXPECT_TRUE(saw_fix);
}

TEST(Render, EveryCodeIsDocumented) {
  std::string doc;
  {
    auto text = readFile(std::string(MFORGE_SOURCE_DIR) + "/docs/verify.md");
    ASSERT_TRUE(text.ok());
    doc = text.value();
  }
  for (const RuleInfo& r : rules()) EXPECT_NE(doc.find(std::string("`") + r.code + "`"), std::string::npos) << r.code;
}

}  // namespace
}  // namespace mforge::verify
