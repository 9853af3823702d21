// `mforge rltrain vi|pi` as a user runs it: text, --json and -o output, exit codes, errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "../../../tests/cli_support.hpp"
#include "../../../tests/test_missions.hpp"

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

// ---- rltrain q ----

void spitText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// The shared QLEARN mission and a world that starts the robot away from both goals, in files named
// after the test: ctest runs the tests in parallel, and one test must not rewrite another's mission.
struct QFiles {
  std::string prefix = std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_";
  std::string cdl = tmp(prefix + "q.cdl"), ovl = tmp(prefix + "q.ovl");
  QFiles() {
    spitText(cdl, kQlearnMission);
    spitText(ovl, "MISSION-AREA 30 20\nCONTROL MEASURES:\nPP StartPlace 4 10 0.2\n");
  }
  std::string run(const std::string& extra) const { return "run " + cdl + " --world " + ovl + " " + extra; }
};

TEST(RltrainCliQ, OfflineTrainingWritesATableThatRunAndEmitLoad) {
  QFiles f;
  const std::string l1 = tmp("q1.jsonl"), l2 = tmp("q2.jsonl"), q = tmp("q.json"), q2 = tmp("q_again.json");
  ASSERT_EQ(runMforge(f.run("--max-steps 300 --seed 1 --log " + l1)).code, 0);
  ASSERT_EQ(runMforge(f.run("--max-steps 300 --seed 2 --log " + l2)).code, 0);
  CommandResult r = runMforge("rltrain q " + l1 + " " + l2 + " -o " + q + " --sweeps 20 --seed 3 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["mode"], "offline");
  EXPECT_EQ(j["logs"], 2);
  EXPECT_EQ(j["records"], 600);
  EXPECT_EQ(j["sweeps"], 20);
  EXPECT_GT(j["transitions"].get<int>(), 10);
  EXPECT_EQ(j["transitions"].get<int>() + 2, j["decisions"].get<int>());  // one scope per log
  EXPECT_EQ(j["sweep_delta"].size(), 20u);
  EXPECT_LE(j["max_delta_last_sweep"].get<double>(), j["sweep_delta"][0].get<double>());
  auto t = nlohmann::json::parse(readText(q));
  EXPECT_EQ(t["format"], "mforge-qtable");
  EXPECT_EQ(t["tables"][0]["runs"], 2);
  // Deterministic: the same logs and seed give the same bytes; the text form says what it wrote.
  CommandResult again = runMforge("rltrain q " + l1 + " " + l2 + " -o " + q2 + " --sweeps 20 --seed 3");
  ASSERT_EQ(again.code, 0);
  EXPECT_NE(again.out.find("wrote        " + q2), std::string::npos) << again.out;
  EXPECT_EQ(readText(q), readText(q2));
  // mforge run continues from it (and rewrites it with runs + 1); runtime emit embeds it.
  CommandResult run = runMforge(f.run("--max-steps 50 --seed 4 --qtable " + q2), true);
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_EQ(nlohmann::json::parse(readText(q2))["tables"][0]["runs"], 3);
  CommandResult emit = runMforge("runtime emit " + f.cdl + " --qtable " + q + " -o " + tmp("emit_q"), true);
  EXPECT_EQ(emit.code, 0) << emit.out;
  for (const auto& p : {l1, l2, q, q2}) std::remove(p.c_str());
}

TEST(RltrainCliQ, OnlineEpisodesEqualRepeatedRunsWithAQTable) {
  QFiles f;
  const std::string online = tmp("online.json"), repeated = tmp("repeated.json");
  std::remove(repeated.c_str());
  CommandResult r = runMforge("rltrain q --online --mission " + f.cdl + " --world " + f.ovl +
                              " --episodes 4 --max-steps 150 --seed 7 -o " + online + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["mode"], "online");
  ASSERT_EQ(j["curve"].size(), 4u);
  EXPECT_EQ(j["curve"][3]["seed"], 10);
  for (int i = 0; i < 4; ++i)
    ASSERT_EQ(runMforge(f.run("--max-steps 150 --seed " + std::to_string(7 + i) + " --qtable " + repeated)).code, 0);
  EXPECT_EQ(readText(online), readText(repeated));
  CommandResult text = runMforge("rltrain q --online --mission " + f.cdl + " --world " + f.ovl +
                                 " --episodes 2 --max-steps 50 -o " + online);
  ASSERT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("episode  completed    steps  decisions      reward"), std::string::npos) << text.out;
  std::remove(online.c_str());
  std::remove(repeated.c_str());
}

TEST(RltrainCliQ, BadLogsExitThreeWithLineAndColumn) {
  QFiles f;
  const std::string log = tmp("bad_q.jsonl"), out = tmp("bad_q.json");
  ASSERT_EQ(runMforge(f.run("--max-steps 20 --log " + log)).code, 0);
  std::string text = readText(log);
  // A malformed second line.
  std::string broken = text;
  broken.replace(broken.find("\"step\":0"), 8, "\"step\":x");
  spitText(log, broken);
  CommandResult r = runMforge("rltrain q " + log + " -o " + out, true);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find(log + ":2:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("error:"), std::string::npos) << r.out;
  // A log without QLEARN decisions.
  std::string noq = text;
  const std::size_t at = noq.find(",\"qlearners\":");
  noq.erase(at, noq.find("]}]}", at) + 1 - at);
  spitText(log, noq);
  r = runMforge("rltrain q " + log + " -o " + out, true);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find(log + ":1:1: error: the log's header lists no QLEARN coordinator"), std::string::npos) << r.out;
  EXPECT_EQ(runMforge("rltrain q " + tmp("missing.jsonl") + " -o " + out).code, 3);
  // Usage: no log, no -o, online without a world.
  EXPECT_EQ(runMforge("rltrain q -o " + out).code, 2);
  EXPECT_EQ(runMforge("rltrain q " + log).code, 2);
  EXPECT_EQ(runMforge("rltrain q --online --mission " + f.cdl + " -o " + out).code, 2);
  EXPECT_EQ(runMforge("rltrain q " + log + " --alpha 0 -o " + out).code, 2);
  EXPECT_FALSE(std::ifstream(out).good());
  std::remove(log.c_str());
}

// ---- rltrain vi|pi --from-logs ----

TEST(RltrainCliFromLogs, ViAndPiAgreeAndTheWrittenModelSolvesTheSame) {
  QFiles f;
  std::string logs;
  for (int seed = 1; seed <= 3; ++seed) {
    const std::string log = tmp(f.prefix + std::to_string(seed) + ".jsonl");
    ASSERT_EQ(runMforge(f.run("--max-steps 400 --seed " + std::to_string(seed) + " --log " + log)).code, 0);
    logs += " " + log;
  }
  const std::string model = tmp(f.prefix + "est.mdp"), policy = tmp(f.prefix + "policy.json");
  CommandResult vi = runMforge("rltrain vi --from-logs" + logs + " --model-out " + model + " -o " + policy + " --json");
  CommandResult pi = runMforge("rltrain pi --from-logs" + logs + " --json");
  ASSERT_EQ(vi.code, 0) << vi.out;
  ASSERT_EQ(pi.code, 0) << pi.out;
  auto a = nlohmann::json::parse(vi.out), b = nlohmann::json::parse(pi.out);
  const auto& est = a["estimate"];
  EXPECT_EQ(est["robot"], "qRobot");
  EXPECT_EQ(est["logs"].size(), 3u);
  EXPECT_EQ(est["start_decisions"], 3);
  EXPECT_GT(est["transitions"].get<int>(), 10);
  EXPECT_GT(est["visited_state_actions"].get<int>(), 0);
  EXPECT_LE(est["visited_state_actions"].get<int>(), est["state_actions"].get<int>());
  nlohmann::json without_file = est;
  without_file.erase("model_out");
  EXPECT_EQ(without_file, b["estimate"]);
  // The state names: the running assemblage (the society's two GoTo, told apart by index) and the
  // triggers that hold (two AtGoal).
  EXPECT_EQ(a["policy"][0]["state"], "GoTo_0");
  EXPECT_EQ(a["policy"][3]["state"], "GoTo_1-AtGoal_0");
  ASSERT_EQ(a["policy"].size(), b["policy"].size());
  ASSERT_GT(a["policy"].size(), 0u);
  for (std::size_t s = 0; s < a["policy"].size(); ++s) {
    EXPECT_EQ(a["policy"][s]["action"], b["policy"][s]["action"]) << s;
    EXPECT_NEAR(a["policy"][s]["value"].get<double>(), b["policy"][s]["value"].get<double>(), 1e-6) << s;
  }
  // The written model is the same MDP: solving the file gives the same values and actions.
  CommandResult file = runMforge("rltrain vi " + model + " --json");
  ASSERT_EQ(file.code, 0) << file.out;
  auto c = nlohmann::json::parse(file.out);
  ASSERT_EQ(c["policy"].size(), a["policy"].size());
  for (std::size_t s = 0; s < a["policy"].size(); ++s) {
    EXPECT_EQ(c["policy"][s]["state"], a["policy"][s]["state"]) << s;
    EXPECT_EQ(c["policy"][s]["action"], a["policy"][s]["action"]) << s;
    EXPECT_NEAR(c["policy"][s]["value"].get<double>(), a["policy"][s]["value"].get<double>(), 1e-9) << s;
  }
  EXPECT_EQ(c["discount"], a["discount"]);
  // Deterministic, and the text form says what it read and wrote.
  const std::string first = readText(policy);
  ASSERT_FALSE(first.empty());
  CommandResult again = runMforge("rltrain vi --from-logs" + logs + " --model-out " + model + " -o " + policy);
  ASSERT_EQ(again.code, 0);
  EXPECT_EQ(readText(policy), first);
  EXPECT_NE(again.out.find("estimated from 3 run log(s): robot 'qRobot', QLEARN learner 0"), std::string::npos)
      << again.out;
  EXPECT_EQ(nlohmann::json::parse(first)["estimate"], est);
  // --qtable-out: the solution's Q-values as the learner's table; its greedy actions are the policy's
  // (where no two actions tie), and mforge run continues from it.
  const std::string qtable = tmp(f.prefix + "q.json");
  CommandResult qt = runMforge("rltrain pi --from-logs" + logs + " --qtable-out " + qtable + " --json");
  ASSERT_EQ(qt.code, 0) << qt.out;
  auto qj = nlohmann::json::parse(qt.out);
  EXPECT_EQ(qj["estimate"]["qtable_out"], qtable);
  auto table = nlohmann::json::parse(readText(qtable))["tables"][0];
  EXPECT_EQ(table["robot"], "qRobot");
  EXPECT_EQ(table["gamma"], qj["discount"]);
  ASSERT_EQ(table["q"].size(), qj["policy"].size());
  int checked = 0;
  for (std::size_t st = 0; st < table["q"].size(); ++st) {
    const auto& row = table["q"][st];
    std::size_t best = 0;
    double gap = 1e300;
    for (std::size_t k = 1; k < row.size(); ++k)
      if (row[k].get<double>() > row[best].get<double>()) best = k;
    for (std::size_t k = 0; k < row.size(); ++k)
      if (k != best) gap = std::min(gap, row[best].get<double>() - row[k].get<double>());
    if (gap < 1e-6) continue;
    ++checked;
    EXPECT_EQ(qj["policy"][st]["action_index"].get<std::size_t>(), best) << st;
    EXPECT_NEAR(std::max(row[0].get<double>(), row[1].get<double>()), qj["policy"][st]["value"].get<double>(), 1e-9);
  }
  EXPECT_GT(checked, 0);
  CommandResult run = runMforge(f.run("--max-steps 50 --seed 9 --qtable " + qtable), true);
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_EQ(nlohmann::json::parse(readText(qtable))["tables"][0]["runs"], table["runs"].get<int>() + 1);
  std::remove(qtable.c_str());
  // --gamma overrides the logs' discount.
  CommandResult g = runMforge("rltrain pi --from-logs" + logs + " --gamma 0.5 --json");
  ASSERT_EQ(g.code, 0) << g.out;
  EXPECT_EQ(nlohmann::json::parse(g.out)["discount"].get<double>(), 0.5);
  std::remove(model.c_str());
  std::remove(policy.c_str());
}

TEST(RltrainCliFromLogs, BadInputAndUsage) {
  QFiles f;
  const std::string log = tmp(f.prefix + "l.jsonl");
  ASSERT_EQ(runMforge(f.run("--max-steps 30 --log " + log)).code, 0);
  // No such learner / robot: exit 3, naming what the logs hold.
  CommandResult r = runMforge("rltrain vi --from-logs " + log + " --learner 1", true);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find(log + ":1:1: error: no QLEARN learner 1"), std::string::npos) << r.out;
  r = runMforge("rltrain vi --from-logs " + log + " --robot Nobody", true);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find("'qRobot' learner 0"), std::string::npos) << r.out;
  // A log without QLEARN: the reader's error.
  std::string noq = readText(log);
  const std::size_t at = noq.find(",\"qlearners\":");
  ASSERT_NE(at, std::string::npos);
  noq.erase(at, noq.find("]}]}", at) + 1 - at);
  spitText(log, noq);
  r = runMforge("rltrain pi --from-logs " + log, true);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find(log + ":1:1: error: the log's header lists no QLEARN coordinator"), std::string::npos) << r.out;
  // Usage: both or neither of MODEL and --from-logs, log options on a model file, a discount of 1.
  EXPECT_EQ(runMforge("rltrain vi " + kData + "chain.mdp --from-logs " + log).code, 2);
  EXPECT_EQ(runMforge("rltrain vi").code, 2);
  EXPECT_EQ(runMforge("rltrain vi " + kData + "chain.mdp --robot qRobot").code, 2);
  EXPECT_EQ(runMforge("rltrain vi " + kData + "chain.mdp --model-out " + tmp(f.prefix + "x.mdp")).code, 2);
  EXPECT_EQ(runMforge("rltrain pi " + kData + "chain.mdp --qtable-out " + tmp(f.prefix + "x.json")).code, 2);
  EXPECT_EQ(runMforge("rltrain vi --from-logs " + log + " --underlying-mdp").code, 2);
  ASSERT_EQ(runMforge(f.run("--max-steps 30 --log " + log)).code, 0);
  EXPECT_EQ(runMforge("rltrain vi --from-logs " + log + " --gamma 1").code, 2);
  std::remove(log.c_str());
}

}  // namespace
}  // namespace mforge::testing
