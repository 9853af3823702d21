// One pair per diagnostic: a small mission that triggers it and a near-identical one that does not.
#include <gtest/gtest.h>

#include "test_util.hpp"

namespace mforge::verify {
namespace {

using namespace testing;

// A clean two-leg mission: Start -> S1 (GoTo) -> Done (Stop).
std::string clean() {
  return mission(body(state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                      rule("Start", "Immediate", "S1") +
                      rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}")));
}

TEST(Checks, CleanMissionHasNoDiagnostics) {
  VerifyResult r = run(clean());
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r);
  ASSERT_TRUE(r.mission.has_value());
}

TEST(Checks, NoStart) {
  VerifyResult bad = run(mission(body(goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                                      rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}"))));
  auto d = withCode(bad, "no-start");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_EQ(d[0]->severity, Severity::kError);
  ASSERT_EQ(d[0]->fixes.size(), 1u);
  EXPECT_TRUE(d[0]->fixes[0].safe);
  EXPECT_EQ(d[0]->fixes[0].ir.kind, IrEdit::Kind::kInsertStart);
  EXPECT_EQ(d[0]->fixes[0].ir.target, "S1");
  EXPECT_FALSE(has(run(clean()), "no-start"));
}

TEST(Checks, NoStartLowercaseIsRenamed) {
  VerifyResult bad = run(mission(body(state("start", "[ Stop ]") + state("Done", "[ Stop ]") +
                                      rule("start", "Immediate", "Done"))));
  auto d = withCode(bad, "no-start");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_EQ(d[0]->fixes[0].ir.kind, IrEdit::Kind::kRenameState);
}

TEST(Checks, MultipleStart) {
  std::string base = goTo("S1", "10, 20") + state("Done", "[ Stop ]") + rule("Start", "Immediate", "S1") +
                     rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}");
  VerifyResult bad = run(mission(body(state("Start", "[ Stop ]") + state("Start", "[ Stop ]") + base)));
  EXPECT_EQ(withCode(bad, "multiple-start").size(), 1u) << dump(bad);
  VerifyResult good = run(mission(body(state("Start", "[ Stop ]") + base)));
  EXPECT_FALSE(has(good, "multiple-start")) << dump(good);
}

TEST(Checks, DuplicateState) {
  std::string base = state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                     rule("Start", "Immediate", "S1") + rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}");
  VerifyResult bad = run(mission(body(base + state("Done", "[ Stop ]"))));
  EXPECT_EQ(withCode(bad, "duplicate-state").size(), 1u) << dump(bad);
  EXPECT_TRUE(run(mission(body(base))).diagnostics.empty());
}

TEST(Checks, UndefinedState) {
  std::string base = state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                     rule("Start", "Immediate", "S1");
  VerifyResult bad = run(mission(body(base + rule("S1", "AtGoal", "Dome", "%Goal_Location = {10, 20}"))));
  auto d = withCode(bad, "undefined-state");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_EQ(d[0]->severity, Severity::kError);
  ASSERT_EQ(d[0]->fixes.size(), 1u);
  EXPECT_NE(d[0]->fixes[0].description.find("'Done'"), std::string::npos);
  ASSERT_EQ(d[0]->fixes[0].edits.size(), 1u);
  EXPECT_EQ(d[0]->fixes[0].edits[0].text, "Done");
  EXPECT_FALSE(has(run(mission(body(base + rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}")))),
                   "undefined-state"));
}

TEST(Checks, UnknownAssemblage) {
  std::string rest = state("Done", "[ Stop ]") + rule("Start", "Immediate", "S1") +
                     rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}");
  VerifyResult bad = run(mission(body(state("Start", "[ Stop ]") +
                                      state("S1", "[ %Goal_Location = {10, 20}, GoToo ]") + rest)));
  auto d = withCode(bad, "unknown-assemblage");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  ASSERT_FALSE(d[0]->fixes.empty());
  EXPECT_NE(d[0]->fixes[0].description.find("'GoTo'"), std::string::npos);
  EXPECT_FALSE(has(run(mission(body(state("Start", "[ Stop ]") + goTo("S1", "10, 20") + rest))), "unknown-assemblage"));
}

TEST(Checks, UnknownTrigger) {
  std::string base = state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                     rule("Start", "Immediate", "S1");
  VerifyResult bad = run(mission(body(base + rule("S1", "AtGoall", "Done", "%Goal_Location = {10, 20}"))));
  auto d = withCode(bad, "unknown-trigger");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_NE(d[0]->fixes.at(0).description.find("'AtGoal'"), std::string::npos);
  EXPECT_FALSE(has(run(mission(body(base + rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}")))),
                   "unknown-trigger"));
}

TEST(Checks, UnknownParameterSuggestsClosestName) {
  std::string rest = state("Done", "[ Stop ]") + rule("Start", "Immediate", "S1") +
                     rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}");
  std::string text = mission(body(state("Start", "[ Stop ]") +
                                  state("S1", "[ %Goal_Locaton = {10, 20}, GoTo ]") + rest));
  VerifyResult bad = run(text);
  auto d = withCode(bad, "unknown-parameter");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_EQ(d[0]->severity, Severity::kError);
  EXPECT_NE(d[0]->message.find("%Goal_Locaton"), std::string::npos);
  ASSERT_EQ(d[0]->fixes.size(), 1u);
  ASSERT_EQ(d[0]->fixes[0].edits.size(), 1u);
  const TextEdit& e = d[0]->fixes[0].edits[0];
  EXPECT_EQ(e.text, "Goal_Location");
  // The edit covers exactly the misspelled name.
  std::size_t line_start = 0;
  for (int l = 1; l < e.begin.line; ++l) line_start = text.find('\n', line_start) + 1;
  EXPECT_EQ(text.substr(line_start + static_cast<std::size_t>(e.begin.col - 1),
                        static_cast<std::size_t>(e.end_col - e.begin.col)),
            "Goal_Locaton");
  // On a trigger too.
  VerifyResult bad2 = run(mission(body(state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                                       rule("Start", "Immediate", "S1") +
                                       rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}, %Goal_Tolerence = {1}"))));
  EXPECT_EQ(withCode(bad2, "unknown-parameter").size(), 1u) << dump(bad2);
  EXPECT_FALSE(has(run(clean()), "unknown-parameter"));
}

TEST(Checks, WrongShape) {
  std::string rest = state("Done", "[ Stop ]") + rule("Start", "Immediate", "S1") +
                     rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}");
  VerifyResult bad = run(mission(body(state("Start", "[ Stop ]") + goTo("S1", "10") + rest)));
  auto d = withCode(bad, "wrong-shape");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_NE(d[0]->message.find("a point"), std::string::npos);
  VerifyResult bad2 = run(mission(body(state("Start", "[ Stop ]") +
                                       state("S1", "[ %Goal_Location = {10, 20}, %avoid_obstacle_gain = {1, 2}, GoTo ]") +
                                       rest)));
  EXPECT_EQ(withCode(bad2, "wrong-shape").size(), 1u) << dump(bad2);
  EXPECT_FALSE(has(run(mission(body(state("Start", "[ Stop ]") + goTo("S1", "10, 20") + rest))), "wrong-shape"));
}

TEST(Checks, UnreachableState) {
  std::string base = state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                     rule("Start", "Immediate", "S1") + rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}");
  VerifyResult bad = run(mission(body(base + goTo("Lost", "5, 5") + rule("Lost", "AtGoal", "Done", "%Goal_Location = {5, 5}"))));
  auto d = withCode(bad, "unreachable-state");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_EQ(d[0]->severity, Severity::kWarning);
  EXPECT_TRUE(d[0]->fixes.at(0).safe);
  VerifyResult good = run(mission(body(base + goTo("Lost", "5, 5") + rule("Lost", "AtGoal", "Done", "%Goal_Location = {5, 5}") +
                                       rule("S1", "Wait", "Lost", "%Delay = {30}"))));
  EXPECT_FALSE(has(good, "unreachable-state")) << dump(good);
}

TEST(Checks, MissingExit) {
  std::string base = state("Start", "[ Stop ]") + goTo("S1", "10, 20") + rule("Start", "Immediate", "S1");
  VerifyResult bad = run(mission(body(base)));
  auto d = withCode(bad, "missing-exit");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_EQ(d[0]->severity, Severity::kWarning);
  EXPECT_FALSE(has(run(clean()), "missing-exit"));
  // Terminate / TerminateMission end the run: no warning.
  VerifyResult t = run(mission(body(state("Start", "[ Stop ]") + state("End", "[ TerminateMission ]") +
                                    rule("Start", "Immediate", "End"))));
  EXPECT_FALSE(has(t, "missing-exit")) << dump(t);
}

TEST(Checks, TrapCycle) {
  std::string loop = state("Start", "[ Stop ]") + goTo("A", "10, 20") + goTo("B", "30, 20") +
                     rule("Start", "Immediate", "A") + rule("A", "AtGoal", "B", "%Goal_Location = {10, 20}") +
                     rule("B", "AtGoal", "A", "%Goal_Location = {30, 20}");
  VerifyResult bad = run(mission(body(loop)));
  auto d = withCode(bad, "trap-cycle");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_EQ(d[0]->severity, Severity::kWarning);
  // An exit to a terminal state clears it.
  VerifyResult good = run(mission(body(loop + state("Done", "[ Stop ]") + rule("B", "Wait", "Done", "%Delay = {600}"))));
  EXPECT_FALSE(has(good, "trap-cycle")) << dump(good);
  // The recurrent annotation silences it, in either comment style.
  EXPECT_FALSE(has(run(mission(body(loop), "// mforge: recurrent\n")), "trap-cycle"));
  EXPECT_FALSE(has(run(mission(body(loop), "/* mforge: recurrent (a patrol) */\n")), "trap-cycle"));
  VerifyRequest req;
  req.recurrent = true;
  EXPECT_FALSE(has(run(mission(body(loop)), req), "trap-cycle"));
}

TEST(Checks, ShadowedRuleAfterAlwaysTrue) {
  std::string base = state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                     state("Other", "[ Stop ]");
  VerifyResult bad = run(mission(body(base + rule("Start", "Immediate", "S1") + rule("Start", "Wait", "Other") +
                                      rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}"))));
  auto d = withCode(bad, "shadowed-rule");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_TRUE(d[0]->fixes.at(0).safe);
  EXPECT_EQ(d[0]->fixes[0].ir.kind, IrEdit::Kind::kDropRule);
  EXPECT_TRUE(has(bad, "unreachable-state"));  // Other is reachable only through the dead rule
  VerifyResult good = run(mission(body(base + rule("Start", "Wait", "Other") + rule("Start", "Immediate", "S1") +
                                       rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}"))));
  EXPECT_FALSE(has(good, "shadowed-rule")) << dump(good);
}

TEST(Checks, ShadowedRuleIdentical) {
  std::string base = state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                     state("Other", "[ Stop ]") + rule("Start", "Immediate", "S1") +
                     rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}");
  VerifyResult bad = run(mission(body(base + rule("S1", "AtGoal", "Other", "%Goal_Location = {10, 20}"))));
  EXPECT_EQ(withCode(bad, "shadowed-rule").size(), 1u) << dump(bad);
  VerifyResult good = run(mission(body(base + rule("S1", "AtGoal", "Other", "%Goal_Location = {10, 20}, %Goal_Tolerance = {2}"))));
  EXPECT_FALSE(has(good, "shadowed-rule")) << dump(good);
}

TEST(Checks, NeverFires) {
  std::string base = state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                     rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}");
  VerifyResult bad = run(mission(body(base + rule("Start", "Never", "S1"))));
  EXPECT_EQ(withCode(bad, "never-fires").size(), 1u) << dump(bad);
  EXPECT_FALSE(has(run(mission(body(base + rule("Start", "Immediate", "S1")))), "never-fires"));
}

TEST(Checks, AtGoalMismatch) {
  std::string base = state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                     rule("Start", "Immediate", "S1");
  VerifyResult bad = run(mission(body(base + rule("S1", "AtGoal", "Done", "%Goal_Location = {30, 20}"))));
  auto d = withCode(bad, "atgoal-mismatch");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_EQ(d[0]->severity, Severity::kError);
  ASSERT_EQ(d[0]->fixes.at(0).edits.size(), 1u);
  EXPECT_EQ(d[0]->fixes[0].edits[0].text, "10, 20");
  // Within the tolerance (0.5 by default) is normal.
  EXPECT_FALSE(has(run(mission(body(base + rule("S1", "AtGoal", "Done", "%Goal_Location = {10.3, 20}")))), "atgoal-mismatch"));
  // A wider tolerance covers the difference.
  EXPECT_FALSE(has(run(mission(body(base + rule("S1", "AtGoal", "Done", "%Goal_Location = {12, 20}, %Goal_Tolerance = {3}")))),
                   "atgoal-mismatch"));
  // Forgetting the trigger's goal: it keeps the library default {1, 1}.
  EXPECT_TRUE(has(run(mission(body(base + rule("S1", "AtGoal", "Done")))), "atgoal-mismatch"));
}

TEST(Checks, NegativeWait) {
  std::string base = state("Start", "[ Stop ]") + state("Done", "[ Stop ]");
  VerifyResult bad = run(mission(body(base + rule("Start", "Wait", "Done", "%Delay = {-5}"))));
  auto d = withCode(bad, "negative-wait");
  ASSERT_EQ(d.size(), 1u) << dump(bad);
  EXPECT_EQ(d[0]->severity, Severity::kError);
  EXPECT_FALSE(has(run(mission(body(base + rule("Start", "Wait", "Done", "%Delay = {0}")))), "negative-wait"));
}

TEST(Checks, FrontEndErrorsBecomeDiagnostics) {
  VerifyResult syntax = run(mission(body(state("Start", "[ Stop ") + state("Done", "[ Stop ]"))));
  EXPECT_EQ(withCode(syntax, "syntax-error").size(), 1u) << dump(syntax);
  EXPECT_FALSE(syntax.mission.has_value());
  std::string robot_typo = clean();
  robot_typo.replace(robot_typo.find("MRV2"), 4, "MRV3");
  VerifyResult name = run(robot_typo);
  EXPECT_EQ(withCode(name, "unknown-name").size(), 1u) << dump(name);
  EXPECT_GT(count(name.diagnostics).errors, 0);
}

TEST(Checks, MissingLabelIsAFrontEndWarning) {
  std::string text = mission(body(state("Start", "[ Stop ]") + "  society[Done] = [ Stop ],\n" +
                                  rule("Start", "Immediate", "Done")));
  VerifyResult r = run(text);
  EXPECT_EQ(withCode(r, "cdl-warning").size(), 1u) << dump(r);
  EXPECT_EQ(count(r.diagnostics).errors, 0);
}

TEST(Checks, UnreadableFileIsAnError) {
  auto r = verifyFile("/nonexistent/mission.cdl");
  EXPECT_FALSE(r.ok());
}

TEST(Checks, RecurrentAnnotation) {
  EXPECT_TRUE(hasRecurrentAnnotation("// mforge: recurrent\n"));
  EXPECT_TRUE(hasRecurrentAnnotation("x; /* mforge:recurrent */"));
  EXPECT_FALSE(hasRecurrentAnnotation("mforge: recurrent"));            // not in a comment
  EXPECT_FALSE(hasRecurrentAnnotation("// mforge: recurrently wrong"));
  EXPECT_FALSE(hasRecurrentAnnotation("// the mforge: recurrent tag"));  // words before it
}

TEST(Checks, WorksWithoutCatalogOnIr) {
  VerifyResult r = run(mission(body(state("Start", "[ Stop ]") + state("Done", "[ Stop ]") +
                                    rule("Start", "Immediate", "Done") + rule("Start", "Immediate", "Done"))));
  ASSERT_TRUE(r.mission);
  std::vector<Diagnostic> d = verify(*r.mission);  // no catalog, no source
  ASSERT_EQ(d.size(), 1u) << renderText(d);
  EXPECT_EQ(d[0].code, "shadowed-rule");
}

}  // namespace
}  // namespace mforge::verify
