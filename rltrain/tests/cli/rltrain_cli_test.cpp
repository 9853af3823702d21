// `mforge rltrain vi|pi` as a user runs it: text, --json and -o output, exit codes, errors.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "../../../tests/cli_support.hpp"

namespace mforge::testing {
namespace {

const std::string kData = std::string(MFORGE_SOURCE_DIR) + "/rltrain/tests/data/";

std::string tmp(const std::string& name) { return ::testing::TempDir() + "rltrain_cli_" + name; }

TEST(RltrainCli, ViAndPiAgreeOnTheChain) {
  CommandResult vi = runMforge("rltrain vi " + kData + "chain.mdp --json");
  CommandResult pi = runMforge("rltrain pi " + kData + "chain.mdp --json");
  ASSERT_EQ(vi.code, 0) << vi.out;
  ASSERT_EQ(pi.code, 0) << pi.out;
  auto a = nlohmann::json::parse(vi.out);
  auto b = nlohmann::json::parse(pi.out);
  EXPECT_EQ(a["algorithm"], "vi");
  EXPECT_EQ(b["algorithm"], "pi");
  ASSERT_EQ(a["policy"].size(), 2u);
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_EQ(a["policy"][s]["action"], b["policy"][s]["action"]);
    EXPECT_NEAR(a["policy"][s]["value"].get<double>(), b["policy"][s]["value"].get<double>(), 1e-6);
  }
  EXPECT_NEAR(b["start_value"].get<double>(), 14.4 / 0.82, 1e-9);
  EXPECT_TRUE(a["converged"].get<bool>());
}

TEST(RltrainCli, OutputFileIsDeterministic) {
  const std::string out1 = tmp("p1.json"), out2 = tmp("p2.json");
  CommandResult r1 = runMforge("rltrain pi " + kData + "absorbing.mdp -o " + out1);
  CommandResult r2 = runMforge("rltrain pi " + kData + "absorbing.mdp -o " + out2);
  ASSERT_EQ(r1.code, 0);
  ASSERT_EQ(r2.code, 0);
  EXPECT_NE(r1.out.find("entry -> safe"), std::string::npos) << r1.out;
  const std::string a = readText(out1);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, readText(out2));
  auto j = nlohmann::json::parse(a);
  EXPECT_EQ(j["format"], "mforge-mdp-policy");
  EXPECT_EQ(j["policy"].size(), 4u);
  std::remove(out1.c_str());
  std::remove(out2.c_str());
}

TEST(RltrainCli, BadInputExitsThreeWithLineAndColumn) {
  const std::string bad = tmp("bad.mdp");
  {
    std::ofstream f(bad);
    f << "discount: 0.9\nvalues: reward\nstates: a b\nactions: x\nT: x : a : c 1\n";
  }
  CommandResult r = runMforge("rltrain vi " + bad, true);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find(bad + ":5:12: error: undefined state 'c'"), std::string::npos) << r.out;
  std::remove(bad.c_str());
  const std::string pomdp = std::string(MFORGE_SOURCE_DIR) + "/examples/room_clearing/room_clearing.POMDP";
  CommandResult p = runMforge("rltrain pi " + pomdp, true);
  EXPECT_EQ(p.code, 3);
  EXPECT_NE(p.out.find("it is a POMDP"), std::string::npos) << p.out;
  CommandResult u = runMforge("rltrain pi --underlying-mdp --json " + pomdp);
  EXPECT_EQ(u.code, 0);
  EXPECT_EQ(runMforge("rltrain vi " + tmp("missing.mdp")).code, 3);
  EXPECT_EQ(runMforge("rltrain vi --epsilon 0 " + kData + "chain.mdp").code, 2);
  EXPECT_EQ(runMforge("rltrain vi --help").code, 0);
}

TEST(RltrainCli, SpentBudgetExitsOne) {
  CommandResult r = runMforge("rltrain vi --max-iterations 2 " + kData + "chain.mdp", true);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("did not converge"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace mforge::testing
