// POMDPX reader: sizes of the 6 SARSOP examples against their variable declarations (counted by a
// regex scan, not by the reader), the flattening order, and the TBL semantics (`*`, `-`,
// identity, uniform, later entries override, several observation variables, rewards on s').
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include "mforge/pomdp/io.hpp"
#include "mforge/support/files.hpp"

namespace mforge::pomdp {
namespace {

const std::string kPomdpxDir = std::string(MFORGE_SHARED_DIR) + "/pomdp/pomdpx";

int countWords(const std::string& s) {
  std::istringstream in(s);
  std::string w;
  int n = 0;
  while (in >> w) ++n;
  return n;
}

// Product of the domain sizes (<ValueEnum> words or <NumValues>) of every <tag ...> variable; -1
// when there is none.
long long declaredProduct(const std::string& text, const std::string& tag) {
  std::regex re("<" + tag + "[^>]*>\\s*<(ValueEnum|NumValues)>([^<]*)</");
  long long p = 1;
  bool any = false;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
    p *= (*it)[1].str() == "NumValues" ? std::stoll((*it)[2].str()) : countWords((*it)[2].str());
    any = true;
  }
  return any ? p : -1;
}

TEST(PomdpxCorpus, SizesAreTheProductsOfTheDeclaredVariables) {
  const char* files[] = {"Tiger", "Hallway", "Hallway2", "TagAvoid", "RockSample_7_8", "RockSample_11_11"};
  if (!std::filesystem::is_directory(kPomdpxDir)) GTEST_SKIP() << "no corpus at " << kPomdpxDir;
  for (const char* name : files) {
    SCOPED_TRACE(name);
    const std::string path = kPomdpxDir + "/" + name + ".pomdpx";
    auto text = readFile(path);
    ASSERT_TRUE(text.ok());
    auto m = readModelFile(path);
    ASSERT_TRUE(m.ok()) << m.error().str();
    EXPECT_EQ(m->numStates(), declaredProduct(*text, "StateVar"));
    EXPECT_EQ(m->numActions(), declaredProduct(*text, "ActionVar"));
    EXPECT_EQ(m->numObservations(), declaredProduct(*text, "ObsVar"));
    EXPECT_NEAR(m->initial_belief.sum(), 1.0, 1e-9);
  }
}

TEST(PomdpxCorpus, KnownSizes) {
  if (!std::filesystem::is_directory(kPomdpxDir)) GTEST_SKIP() << "no corpus at " << kPomdpxDir;
  auto tiger = readModelFile(kPomdpxDir + "/Tiger.pomdpx");
  ASSERT_TRUE(tiger.ok()) << tiger.error().str();
  EXPECT_EQ(tiger->numStates(), 2);
  EXPECT_EQ(tiger->numActions(), 3);
  EXPECT_EQ(tiger->numObservations(), 2);
  EXPECT_DOUBLE_EQ(tiger->reward(0, 1), -100.0);
  EXPECT_DOUBLE_EQ(tiger->reward(1, 1), 10.0);
  EXPECT_DOUBLE_EQ(tiger->reward(0, 0), -1.0);
  EXPECT_EQ(tiger->observation[0].coeff(0, 0), 0.85);
  EXPECT_EQ(tiger->transition[0].coeff(1, 1), 1.0);
  EXPECT_EQ(tiger->transition[0].coeff(1, 0), 0.0);

  auto rs = readModelFile(kPomdpxDir + "/RockSample_7_8.pomdpx");
  ASSERT_TRUE(rs.ok()) << rs.error().str();
  EXPECT_EQ(rs->numStates(), 50 * 256);
  EXPECT_EQ(rs->numActions(), 13);
  EXPECT_EQ(rs->numObservations(), 2);
  // First variable most significant, names joined with '_'.
  EXPECT_EQ(rs->states[0], "s00_bad_bad_bad_bad_bad_bad_bad_bad");
  EXPECT_EQ(rs->states[1], "s00_bad_bad_bad_bad_bad_bad_bad_good");
  EXPECT_EQ(rs->states[256], "s01_bad_bad_bad_bad_bad_bad_bad_bad");
  // The robot starts at s03 with the rocks uniform.
  EXPECT_DOUBLE_EQ(rs->initial_belief[3 * 256 + 17], 1.0 / 256);
  EXPECT_EQ(rs->initial_belief[0], 0.0);
  // Rewards only depend on (s, a): flattened to (a, s) rules.
  EXPECT_TRUE(rs->full_reward.stateActionOnly());
}

// ----- inline models -----

std::string doc(const std::string& variables, const std::string& body) {
  return "<?xml version='1.0'?>\n<pomdpx version='1.0'>\n<Discount>0.9</Discount>\n<Variable>\n" + variables +
         "</Variable>\n" + body + "</pomdpx>\n";
}

Model read(const std::string& text) {
  auto m = readPomdpx(text, "inline.pomdpx");
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().str());
  return m.ok() ? std::move(m).value() : Model{};
}

const std::string kTwoVars =
    "<StateVar vnamePrev='x0' vnameCurr='x1'><ValueEnum>a b</ValueEnum></StateVar>\n"
    "<StateVar vnamePrev='y0' vnameCurr='y1'><NumValues>3</NumValues></StateVar>\n"
    "<ObsVar vname='o'><ValueEnum>lo hi</ValueEnum></ObsVar>\n"
    "<ObsVar vname='p'><ValueEnum>u v</ValueEnum></ObsVar>\n"
    "<ActionVar vname='act'><ValueEnum>stay flip</ValueEnum></ActionVar>\n"
    "<RewardVar vname='r'/>\n<RewardVar vname='r2'/>\n";

TEST(PomdpxSemantics, FactoredTablesFlattenAsDocumented) {
  const std::string body =
      "<InitialStateBelief>\n"
      "<CondProb><Var>x0</Var><Parent>null</Parent><Parameter type='TBL'><Entry><Instance>-</Instance>"
      "<ProbTable>0.25 0.75</ProbTable></Entry></Parameter></CondProb>\n"
      "<CondProb><Var>y0</Var><Parameter><Entry><Instance>-</Instance><ProbTable>uniform</ProbTable></Entry>"
      "</Parameter></CondProb>\n"
      "</InitialStateBelief>\n"
      "<StateTransitionFunction>\n"
      // x flips under 'flip', stays otherwise; later entries override the '*' one.
      "<CondProb><Var>x1</Var><Parent>act x0</Parent><Parameter><Entry><Instance>* - -</Instance>"
      "<ProbTable>identity</ProbTable></Entry><Entry><Instance>flip - -</Instance><ProbTable>0 1 1 0</ProbTable>"
      "</Entry></Parameter></CondProb>\n"
      // y: uniform from s2, stays elsewhere (depends on x0 too, which it ignores).
      "<CondProb><Var>y1</Var><Parent>y0 x0</Parent><Parameter><Entry><Instance>- * -</Instance>"
      "<ProbTable>1 0 0 0 1 0 0 0 1</ProbTable></Entry><Entry><Instance>s2 * -</Instance>"
      "<ProbTable>uniform</ProbTable></Entry></Parameter></CondProb>\n"
      "</StateTransitionFunction>\n"
      "<ObsFunction>\n"
      "<CondProb><Var>o</Var><Parent>x1</Parent><Parameter><Entry><Instance>a lo</Instance><ProbTable>1</ProbTable>"
      "</Entry><Entry><Instance>b -</Instance><ProbTable>0.4 0.6</ProbTable></Entry></Parameter></CondProb>\n"
      "<CondProb><Var>p</Var><Parent>act</Parent><Parameter><Entry><Instance>* *</Instance><ProbTable>0.5</ProbTable>"
      "</Entry></Parameter></CondProb>\n"
      "</ObsFunction>\n"
      "<RewardFunction>\n"
      "<Func><Var>r</Var><Parent>act x0</Parent><Parameter><Entry><Instance>flip *</Instance>"
      "<ValueTable>-1</ValueTable></Entry></Parameter></Func>\n"
      "<Func><Var>r2</Var><Parent>y1</Parent><Parameter><Entry><Instance>-</Instance>"
      "<ValueTable>0 0 10</ValueTable></Entry></Parameter></Func>\n"
      "</RewardFunction>\n";
  Model m = read(doc(kTwoVars, body));
  ASSERT_EQ(m.numStates(), 6);
  ASSERT_EQ(m.numObservations(), 4);
  EXPECT_EQ(m.states, (std::vector<std::string>{"a_s0", "a_s1", "a_s2", "b_s0", "b_s1", "b_s2"}));
  EXPECT_EQ(m.observations, (std::vector<std::string>{"lo_u", "lo_v", "hi_u", "hi_v"}));
  EXPECT_DOUBLE_EQ(m.initial_belief[4], 0.75 / 3);
  // stay: (a, s1) -> (a, s1); flip: (a, s1) -> (b, s1); (b, s2) -> (a, y uniform).
  EXPECT_EQ(m.transition[0].coeff(1, 1), 1.0);
  EXPECT_EQ(m.transition[1].coeff(1, 4), 1.0);
  EXPECT_DOUBLE_EQ(m.transition[1].coeff(5, 0), 1.0 / 3);
  EXPECT_DOUBLE_EQ(m.transition[1].coeff(5, 2), 1.0 / 3);
  // O(s' = b_*, lo_v) = 0.4 * 0.5.
  EXPECT_DOUBLE_EQ(m.observation[0].coeff(3, 1), 0.2);
  EXPECT_EQ(m.observation[0].coeff(0, 0), 0.5);
  EXPECT_EQ(m.observation[0].coeff(0, 2), 0.0);
  // Reward: -1 for flip plus 10 when y lands in s2, flattened to (a, s, s', *) rules.
  EXPECT_FALSE(m.full_reward.stateActionOnly());
  EXPECT_EQ(m.full_reward(1, 2, 5, 0), 9.0);
  EXPECT_DOUBLE_EQ(m.reward(5, 1), -1.0 + 10.0 / 3);
  EXPECT_DOUBLE_EQ(m.reward(2, 0), 10.0 / 3);  // stay from a_s2: y uniform
  EXPECT_EQ(m.reward(1, 0), 0.0);
}

TEST(PomdpxSemantics, StateActionRewardsUseCoarseRules) {
  const std::string vars =
      "<StateVar vnamePrev='s0' vnameCurr='s1'><ValueEnum>a b c</ValueEnum></StateVar>\n"
      "<ActionVar vname='act'><ValueEnum>go wait</ValueEnum></ActionVar>\n<RewardVar vname='r'/>\n";
  const std::string body =
      "<InitialStateBelief><CondProb><Var>s0</Var><Parent>null</Parent><Parameter><Entry><Instance>-</Instance>"
      "<ProbTable>1 0 0</ProbTable></Entry></Parameter></CondProb></InitialStateBelief>\n"
      "<StateTransitionFunction><CondProb><Var>s1</Var><Parent>act s0</Parent><Parameter><Entry>"
      "<Instance>* * -</Instance><ProbTable>uniform</ProbTable></Entry></Parameter></CondProb>"
      "</StateTransitionFunction>\n"
      "<RewardFunction><Func><Var>r</Var><Parent>act s0</Parent><Parameter>"
      "<Entry><Instance>go *</Instance><ValueTable>2</ValueTable></Entry>"
      "<Entry><Instance>wait b</Instance><ValueTable>-3</ValueTable></Entry></Parameter></Func></RewardFunction>\n";
  Model m = read(doc(vars, body));
  EXPECT_TRUE(m.isMdp());
  const auto& rules = m.full_reward.rules();
  ASSERT_EQ(rules.size(), 2u);
  EXPECT_EQ(rules[0], (RewardRule{0, kAny, kAny, kAny, 2.0}));
  EXPECT_EQ(rules[1], (RewardRule{1, 1, kAny, kAny, -3.0}));
}

}  // namespace
}  // namespace mforge::pomdp
