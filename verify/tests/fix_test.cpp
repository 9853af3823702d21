// --fix: the safe fix-its applied to the IR, written with cdlgen's writer, verified again.
#include <gtest/gtest.h>

#include "test_util.hpp"

namespace mforge::verify {
namespace {

using namespace testing;

VerifyResult fixAndReverify(const std::string& text, std::vector<std::string>* changes, std::string* written) {
  VerifyResult r = run(text);
  EXPECT_TRUE(r.mission.has_value()) << dump(r);
  if (!r.mission) return r;
  runtime::Mission m = *r.mission;
  *changes = applyFixes(m, r.diagnostics);
  *written = writeFixedCdl(m, r.recurrent, "fixed.cdl");
  auto again = verifyText(*written, "fixed.cdl");
  EXPECT_TRUE(again.ok());
  return again.ok() ? std::move(again.value()) : VerifyResult{};
}

TEST(Fix, InsertsStartRemovesUnreachableDropsShadowed) {
  // No Start in the main FSA... (a second mission below covers the other two fixes.)
  std::vector<std::string> changes;
  std::string written;
  VerifyResult a = fixAndReverify(mission(body(goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                                               rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}"))),
                                  &changes, &written);
  EXPECT_EQ(changes.size(), 1u);
  EXPECT_FALSE(has(a, "no-start")) << dump(a) << written;
  EXPECT_TRUE(a.diagnostics.empty()) << dump(a);
  EXPECT_NE(written.find("society[Start]"), std::string::npos);

  VerifyResult b = fixAndReverify(
      mission(body(state("Start", "[ Stop ]") + goTo("S1", "10, 20") + state("Done", "[ Stop ]") +
                   goTo("Lost", "3, 3") + state("Other", "[ Stop ]") + rule("Start", "Immediate", "S1") +
                   rule("Start", "Wait", "Other") + rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}") +
                   rule("S1", "AtGoal", "Done", "%Goal_Location = {10, 20}") +
                   rule("Lost", "AtGoal", "Done", "%Goal_Location = {3, 3}"))),
      &changes, &written);
  // Two shadowed rules dropped, two unreachable states (Lost, Other) removed.
  EXPECT_EQ(changes.size(), 4u);
  for (const char* code : {"shadowed-rule", "unreachable-state", "no-start"}) EXPECT_FALSE(has(b, code)) << code << dump(b);
  EXPECT_TRUE(b.diagnostics.empty()) << dump(b) << written;
  EXPECT_EQ(written.find("Lost"), std::string::npos);
}

TEST(Fix, KeepsTheRecurrentAnnotationAndLeavesUnsafeOnesAlone) {
  std::vector<std::string> changes;
  std::string written;
  std::string loop = state("Start", "[ Stop ]") + state("A", "[ %Goal_Locaton = {10, 20}, GoTo ]") +
                     goTo("B", "30, 20") + rule("Start", "Immediate", "A") +
                     rule("A", "AtGoal", "B", "%Goal_Location = {1, 1}") +
                     rule("B", "AtGoal", "A", "%Goal_Location = {30, 20}");
  VerifyResult r = fixAndReverify(mission(body(loop), "// mforge: recurrent\n"), &changes, &written);
  EXPECT_TRUE(changes.empty());
  EXPECT_EQ(written.rfind(std::string(kRecurrentAnnotation), 0), 0u);
  EXPECT_FALSE(has(r, "trap-cycle"));
  EXPECT_TRUE(has(r, "unknown-parameter"));  // not a safe fix: still reported
}

}  // namespace
}  // namespace mforge::verify
