// End-to-end tests of the mforge front end: exit codes, --json contracts, determinism.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "mforge/support/files.hpp"

namespace {

using CmdResult = mforge::testing::CommandResult;
CmdResult run(const std::string& args, bool capture_stderr = false) {
  return mforge::testing::runMforge(args, capture_stderr);
}
CmdResult runWithStderr(const std::string& args) { return run(args, true); }

const std::string kExample = std::string(MFORGE_SOURCE_DIR) + "/examples/room_clearing/room_clearing.POMDP";
std::string tmp(const std::string& name) { return ::testing::TempDir() + "/cli_" + name; }

TEST(Cli, InfoJsonHasTheContractKeys) {
  CmdResult r = run("pomdp info " + kExample + " --json");
  ASSERT_EQ(r.code, 0);
  auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"states", "actions", "observations", "discount", "nonzeros", "memory_bytes"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["states"], 5);
  EXPECT_EQ(j["actions"], 4);
  EXPECT_EQ(j["observations"], 3);
}

TEST(Cli, SolveWritesArtifactsAndJsonSummary) {
  const std::string prefix = tmp("rc");
  CmdResult r = run("pomdp solve " + kExample + " -o " + prefix + " --max-backups 5000 --time-limit 0 --json -q");
  ASSERT_EQ(r.code, 0);
  auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"lower_bound", "upper_bound", "time_s", "alpha_vectors", "graph_nodes", "graph_value",
                          "start_node", "termination"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_LE(j["lower_bound"].get<double>(), j["upper_bound"].get<double>() + 1e-9);
  EXPECT_GE(j["graph_value"].get<double>(), j["lower_bound"].get<double>() - 1e-6);
  for (const char* suffix : {".pg", ".alpha", ".bound.alpha", ".policy.json"})
    EXPECT_TRUE(mforge::readFile(prefix + suffix).ok()) << suffix;
  // eval agrees with solve, from policy.json and from the pomdp-solve files.
  CmdResult e = run("pomdp eval " + kExample + " --policy " + prefix + ".policy.json --exact --json");
  ASSERT_EQ(e.code, 0);
  auto je = nlohmann::json::parse(e.out);
  EXPECT_NEAR(je["value_exact"].get<double>(), j["graph_value"].get<double>(), 1e-9);
  CmdResult pg = run("pomdp eval " + kExample + " --policy " + prefix + ".pg --exact --json");
  ASSERT_EQ(pg.code, 0);
  auto jp = nlohmann::json::parse(pg.out);
  EXPECT_EQ(jp["start_node"], j["start_node"]);
  EXPECT_NEAR(jp["value_exact"].get<double>(), j["graph_value"].get<double>(), 1e-9);
}

TEST(Cli, SolveWithBackupBudgetIsByteIdentical) {
  const std::string a = tmp("det_a"), b = tmp("det_b");
  ASSERT_EQ(run("pomdp solve " + kExample + " -o " + a + " --max-backups 3000 --time-limit 0 --precision 1e-9 -q").code, 0);
  ASSERT_EQ(run("pomdp solve " + kExample + " -o " + b + " --max-backups 3000 --time-limit 0 --precision 1e-9 -q").code, 0);
  for (const char* suffix : {".pg", ".alpha", ".bound.alpha", ".policy.json"}) {
    auto x = mforge::readFile(a + suffix), y = mforge::readFile(b + suffix);
    ASSERT_TRUE(x.ok() && y.ok());
    EXPECT_EQ(*x, *y) << suffix;
  }
}

TEST(Cli, MonteCarloIsDeterministicAndAgreesWithExact) {
  const std::string prefix = tmp("mc");
  ASSERT_EQ(run("pomdp solve " + kExample + " -o " + prefix + " --max-backups 5000 --time-limit 0 -q").code, 0);
  CmdResult a = run("pomdp eval " + kExample + " --policy " + prefix + ".policy.json --exact --sims 20000 --seed 5 --json");
  CmdResult b = run("pomdp eval " + kExample + " --policy " + prefix + ".policy.json --exact --sims 20000 --seed 5 --json");
  ASSERT_EQ(a.code, 0);
  EXPECT_EQ(a.out, b.out);
  auto j = nlohmann::json::parse(a.out);
  // 4 standard errors: fails by chance with probability < 1e-4.
  EXPECT_NEAR(j["mc_mean"].get<double>(), j["value_exact"].get<double>(), 4.0 * j["mc_ci95"].get<double>() / 1.96);
}

TEST(Cli, BadInputExitsThreeWithLocation) {
  const std::string path = tmp("bad.POMDP");
  std::ofstream(path) << "discount: 0.9\nstates: 2\nactions: 1\nobservations: 1\nT: 0 : 0 : 5 1.0\n";
  CmdResult r = runWithStderr("pomdp info " + path);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find(path + ":5:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("error:"), std::string::npos);
}

TEST(Cli, MissingFileExitsThreeAndUsageErrorsExitTwo) {
  EXPECT_EQ(run("pomdp info /nonexistent/model.POMDP").code, 3);
  EXPECT_EQ(run("pomdp solve").code, 2);
  EXPECT_EQ(run("pomdp frobnicate").code, 2);
  EXPECT_EQ(run("pomdp solve " + kExample + " -o x --precision -1").code, 2);
}

TEST(Cli, HelpForEveryPomdpVerb) {
  for (const char* verb : {"info", "solve", "eval", "convert", "dot"}) {
    CmdResult r = run(std::string("pomdp ") + verb + " --help");
    EXPECT_EQ(r.code, 0) << verb;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << verb;
  }
}

TEST(Cli, RefusesToOverwriteTheInput) {
  const std::string copy = tmp("input.POMDP");
  auto text = mforge::readFile(kExample);
  ASSERT_TRUE(text.ok());
  ASSERT_TRUE(mforge::writeFileAtomic(copy, *text).ok());
  CmdResult r = run("pomdp convert " + copy + " " + copy);
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(*mforge::readFile(copy), *text);
}

TEST(Cli, ConvertRoundTripKeepsTheSolution) {
  const std::string json = tmp("rc.json"), back = tmp("rc_back.POMDP");
  ASSERT_EQ(run("pomdp convert " + kExample + " " + json).code, 0);
  ASSERT_EQ(run("pomdp convert " + json + " " + back).code, 0);
  CmdResult a = run("pomdp info " + kExample + " --json"), b = run("pomdp info " + back + " --json");
  auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(ja["states"], jb["states"]);
  EXPECT_EQ(ja["nonzeros"], jb["nonzeros"]);
}

// The pipeline of the README's main job: solve → cdlgen → verify gives a clean mission.
TEST(Cli, VerifyAcceptsWhatCdlgenEmits) {
  const std::string prefix = tmp("pipe"), mission = tmp("pipe.cdl");
  const std::string dir = std::string(MFORGE_SOURCE_DIR) + "/examples/room_clearing/";
  ASSERT_EQ(run("pomdp solve " + kExample + " -o " + prefix + " --max-backups 5000 --time-limit 0 -q").code, 0);
  ASSERT_EQ(run("cdlgen --pomdp " + kExample + " --policy " + prefix + ".policy.json --bind " + dir +
                "room_clearing.bind.json -o " + mission).code, 0);
  CmdResult v = run("verify " + mission + " --format json");
  ASSERT_EQ(v.code, 0) << v.out;
  auto j = nlohmann::json::parse(v.out);
  EXPECT_TRUE(j["diagnostics"].empty()) << v.out;
  CmdResult c = run("cdl check " + mission + " --json");
  EXPECT_EQ(c.code, 0);
}

// Fuzzing findings (docs/cdl.md "Robustness"): each was a crash or exit 4 before; now exit 3 with a place.
TEST(Cli, FuzzFindingsAreBadInput) {
  const std::string deep = tmp("deep.cdl");
  std::ofstream(deep) << "X:" << std::string(20000, '[') << " GoTo " << std::string(20000, ']') << "\n";
  CmdResult c = runWithStderr("cdl check " + deep);
  EXPECT_EQ(c.code, 3) << c.out;  // was SIGSEGV
  EXPECT_NE(c.out.find(deep + ":1:203: error: expression nests more than 200 levels deep"), std::string::npos) << c.out;

  const std::string policy = tmp("typed.policy.json");
  std::ofstream(policy) << "{\"format\": 5}\n";
  CmdResult p = runWithStderr("pomdp eval " + kExample + " --policy " + policy + " --exact");
  EXPECT_EQ(p.code, 3) << p.out;  // was exit 4 (nlohmann type_error)
  EXPECT_NE(p.out.find("not an mforge policy"), std::string::npos) << p.out;

  // A policy that is not closed: cdlgen named no file before; now it points at the node (column 70:
  // node 0's object in the nodes list).
  const std::string open_policy = tmp("open.policy.json");
  std::ofstream(open_policy) << "{\"format\": \"mforge-policy\", \"version\": 1, \"start_node\": 0, "
                                "\"nodes\": [{\"id\": 0, \"action\": \"listen\", \"successors\": {}}]}\n";
  const std::string bind = std::string(MFORGE_SOURCE_DIR) + "/examples/room_clearing/room_clearing.bind.json";
  CmdResult g = runWithStderr("cdlgen --pomdp " + kExample + " --policy " + open_policy + " --bind " + bind + " -o " +
                              tmp("open.cdl"));
  EXPECT_EQ(g.code, 3) << g.out;
  EXPECT_NE(g.out.find(open_policy + ":1:70: error: node 0: no successor"), std::string::npos) << g.out;
}

}  // namespace
