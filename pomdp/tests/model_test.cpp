#include <gtest/gtest.h>

#include "mforge/pomdp/model.hpp"
#include "tiny_models.hpp"

namespace mforge::pomdp {
namespace {

TEST(Model, TigerIsValidAndRewardsAreExpected) {
  Model m = testing::tiger();
  ASSERT_TRUE(m.validate().ok());
  EXPECT_DOUBLE_EQ(m.reward(0, 0), -1.0);
  EXPECT_DOUBLE_EQ(m.reward(0, 1), -100.0);
  EXPECT_DOUBLE_EQ(m.reward(1, 1), 10.0);
  EXPECT_EQ(m.nonzeros(), 2u + 4u + 4u + 4u + 4u + 4u);
  EXPECT_GT(m.memoryBytes(), 0u);
}

TEST(Model, LastMatchingRewardRuleWins) {
  RewardFunction r({{kAny, kAny, kAny, kAny, 1.0}, {0, 1, kAny, 2, 5.0}, {0, kAny, kAny, kAny, 3.0},
                    {0, 1, 0, kAny, 7.0}},
                   2, 2);
  EXPECT_EQ(r(1, 0, 0, 0), 1.0);
  EXPECT_EQ(r(0, 1, 1, 2), 3.0);  // the later (0,*) rule overrides the earlier specific one
  EXPECT_EQ(r(0, 1, 0, 2), 7.0);
  EXPECT_FALSE(r.stateActionOnly());
}

TEST(Model, ValidateNamesBadRow) {
  Model m = testing::tiger();
  m.observation[1] = testing::denseToSparse({{0.5, 0.5}, {0.4, 0.7}});
  auto v = m.validate();
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.error().message.find("O: action 'open-left', state 'tiger-right'"), std::string::npos)
      << v.error().message;
}

}  // namespace
}  // namespace mforge::pomdp
