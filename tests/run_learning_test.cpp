// End-to-end tests of learning in `mforge run`: MissionLab's learning-momentum demo in its own world,
// the LM options, and a QLEARN mission whose Q-table is created, reloaded and rewritten (--qtable).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "test_missions.hpp"

namespace {

using mforge::testing::readText;
using mforge::testing::runMforge;

std::string tmp(const std::string& name) { return ::testing::TempDir() + "/run_learning_" + name; }

void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string demoDir() { return std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/mars_demos"; }

bool haveDemo() { return std::filesystem::exists(demoDir() + "/sample_lm.cdl"); }

TEST(RunLearning, SampleLmVisitsEveryStateWithLearningMomentum) {
  if (!haveDemo()) GTEST_SKIP() << "MissionLab demos not found under " << MFORGE_SHARED_DIR;
  for (const char* strategy : {"balloon", "squeeze"}) {
    auto r = runMforge("run " + demoDir() + "/sample_lm.cdl --world " + demoDir() +
                       "/sample_lm.ovl --seed 3 --max-steps 3000 --json --lm-strategy " + strategy);
    ASSERT_EQ(r.code, 0) << r.out;
    auto j = nlohmann::json::parse(r.out);
    // Both robots patrol (10,20) <-> (50,20) for ever: the run stops at --max-steps, never completes.
    EXPECT_FALSE(j["completed"].get<bool>());
    EXPECT_EQ(j["states_visited"], j["states_total"]) << strategy;
    ASSERT_EQ(j["robots"].size(), 2u);
    for (const auto& robot : j["robots"]) {
      EXPECT_EQ(robot["states_visited"], robot["states_total"]) << robot["name"];
      EXPECT_GE(robot["collisions"].get<long long>(), 0);  // reported
      EXPECT_GT(robot["distance"].get<double>(), 80.0);    // at least one lap of 2 x 40 m
    }
  }
}

TEST(RunLearning, SampleLmIsDeterministicAndTheStrategyMatters) {
  if (!haveDemo()) GTEST_SKIP();
  std::string base = "run " + demoDir() + "/sample_lm.cdl --world " + demoDir() + "/sample_lm.ovl --max-steps 1500 ";
  auto a = runMforge(base + "--seed 5 --log " + tmp("a.jsonl"));
  auto b = runMforge(base + "--seed 5 --log " + tmp("b.jsonl"));
  auto c = runMforge(base + "--seed 5 --lm-strategy squeeze --log " + tmp("c.jsonl"));
  auto d = runMforge(base + "--seed 5 --lm-max-persistence 1 --log " + tmp("d.jsonl"));
  ASSERT_EQ(a.code, 0);
  ASSERT_EQ(c.code, 0);
  ASSERT_EQ(d.code, 0);
  std::string la = readText(tmp("a.jsonl")), lb = readText(tmp("b.jsonl"));
  EXPECT_FALSE(la.empty());
  EXPECT_TRUE(la == lb) << "same seed, different run logs";
  EXPECT_FALSE(la == readText(tmp("c.jsonl"))) << "--lm-strategy squeeze changed nothing";
  EXPECT_FALSE(la == readText(tmp("d.jsonl"))) << "--lm-max-persistence 1 changed nothing";
}

TEST(RunLearning, BadLearningOptionsAreUsageErrors) {
  if (!haveDemo()) GTEST_SKIP();
  std::string base = "run " + demoDir() + "/sample_lm.cdl --world " + demoDir() + "/sample_lm.ovl --max-steps 10 ";
  EXPECT_EQ(runMforge(base + "--lm-strategy inflate").code, 2);
  EXPECT_EQ(runMforge(base + "--lm-max-persistence 0").code, 2);
  EXPECT_EQ(runMforge(base + "--q-gamma 1.5").code, 2);
}

using mforge::testing::kQlearnMission;

const char* kEmptyWorld = "MISSION-AREA 30 20\nCONTROL MEASURES:\nPP StartPlace 10 10 0.2\n";

TEST(RunLearning, QTableIsCreatedReloadedAndDecayed) {
  spit(tmp("q.cdl"), kQlearnMission);
  spit(tmp("q.ovl"), kEmptyWorld);
  std::string table = tmp("q.qtable.json");
  std::remove(table.c_str());
  std::string base = "run " + tmp("q.cdl") + " --world " + tmp("q.ovl") + " --max-steps 800 --json --qtable " + table;
  auto first = runMforge(base + " --seed 1", true);
  ASSERT_EQ(first.code, 0) << first.out;
  ASSERT_TRUE(std::filesystem::exists(table));
  auto t1 = nlohmann::json::parse(readText(table));
  EXPECT_EQ(t1["format"], "mforge-qtable");
  ASSERT_EQ(t1["tables"].size(), 1u);
  const auto& e1 = t1["tables"][0];
  EXPECT_EQ(e1["robot"], "qRobot");
  EXPECT_EQ(e1["states"], 8);
  EXPECT_EQ(e1["actions"], 2);
  EXPECT_EQ(e1["runs"], 1);
  EXPECT_DOUBLE_EQ(e1["alpha"].get<double>(), 0.1);    // 0.2 * alphaDecay
  EXPECT_DOUBLE_EQ(e1["epsilon"].get<double>(), 0.15); // 0.3 * randomDecay
  EXPECT_EQ(e1["triggers"], nlohmann::json::array({"AtGoal", "AtGoal"}));
  ASSERT_EQ(e1["q"].size(), 8u);

  // The second run starts from the saved table (and its decayed rates) and writes run 2.
  auto second = runMforge(base + " --seed 1", true);
  ASSERT_EQ(second.code, 0) << second.out;
  auto t2 = nlohmann::json::parse(readText(table));
  EXPECT_EQ(t2["tables"][0]["runs"], 2);
  EXPECT_DOUBLE_EQ(t2["tables"][0]["alpha"].get<double>(), 0.05);
  EXPECT_NE(t2["tables"][0]["q"], e1["q"]);

  // Same start table + same seed = same learned table.
  spit(tmp("q2.qtable.json"), readText(table));
  std::string copy = tmp("q3.qtable.json");
  spit(copy, readText(table));
  auto a = runMforge("run " + tmp("q.cdl") + " --world " + tmp("q.ovl") + " --max-steps 300 --seed 2 --qtable " + tmp("q2.qtable.json"));
  auto b = runMforge("run " + tmp("q.cdl") + " --world " + tmp("q.ovl") + " --max-steps 300 --seed 2 --qtable " + copy);
  ASSERT_EQ(a.code, 0);
  ASSERT_EQ(b.code, 0);
  EXPECT_EQ(readText(tmp("q2.qtable.json")), readText(copy));
}

TEST(RunLearning, BadQTablesAreBadInput) {
  spit(tmp("b.cdl"), kQlearnMission);
  spit(tmp("b.ovl"), kEmptyWorld);
  std::string base = "run " + tmp("b.cdl") + " --world " + tmp("b.ovl") + " --max-steps 10 --qtable ";
  spit(tmp("bad1.json"), "{ \"format\": \"mforge-qtable\", \n \"version\": 1, ");
  auto r1 = runMforge(base + tmp("bad1.json"), true);
  EXPECT_EQ(r1.code, 3);
  EXPECT_NE(r1.out.find("bad1.json:"), std::string::npos) << r1.out;
  EXPECT_NE(r1.out.find("error:"), std::string::npos) << r1.out;
  // A table of the wrong size for the mission.
  spit(tmp("bad2.json"), R"({"format": "mforge-qtable", "version": 1, "tables": [{"robot": "qRobot", "learner": 0,
      "states": 2, "actions": 2, "alpha": 0.1, "epsilon": 0.1, "runs": 1, "q": [[1, 2], [3, 4]]}]})");
  auto r2 = runMforge(base + tmp("bad2.json"), true);
  EXPECT_EQ(r2.code, 3);
  EXPECT_NE(r2.out.find("8 states"), std::string::npos) << r2.out;
  // A size claim checked before anything is allocated.
  spit(tmp("bad3.json"), R"({"format": "mforge-qtable", "version": 1, "tables": [{"robot": "qRobot", "learner": 0,
      "states": 1000000000, "actions": 2, "alpha": 0.1, "epsilon": 0.1, "runs": 1, "q": []}]})");
  EXPECT_EQ(runMforge(base + tmp("bad3.json")).code, 3);
  // Rows of the wrong length, a non-finite alpha.
  spit(tmp("bad4.json"), R"({"format": "mforge-qtable", "version": 1, "tables": [{"robot": "qRobot", "learner": 0,
      "states": 8, "actions": 2, "alpha": 2.0, "epsilon": 0.1, "runs": 1, "q": [[1,1],[1,1],[1,1],[1,1],[1,1],[1,1],[1,1],[1,1]]}]})");
  EXPECT_EQ(runMforge(base + tmp("bad4.json")).code, 3);
}

}  // namespace
