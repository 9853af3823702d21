// End-to-end tests of `mforge run`: completion, determinism, collisions, exit codes, the demos.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace {

using RunCmd = mforge::testing::CommandResult;
using mforge::testing::runMforge;

std::string runTmp(const std::string& name) { return ::testing::TempDir() + "/run_cli_" + name; }

std::string slurp(const std::string& path) { return mforge::testing::readText(path); }

void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// Start -> GoTo goal -> AtGoal -> Stop, with our library.
std::string goToMission(double gx, double gy, double avoid_gain = 1.0) {
  return R"CDL(bindArch AuRA.urban;
instGroup $G1 from [
    %Goal_Location = {)CDL" + std::to_string(gx) + ", " + std::to_string(gy) + R"CDL(},
    %avoid_obstacle_gain = {)CDL" + std::to_string(avoid_gain) + R"CDL(}
,
  GoTo];
instGroup $G2 from [
  Stop];
instBP<1,1> |The Wheels Binding Point| $BP from movement(
  v<0,0> = ,
  bound_to = base:DRIVE(
        v<1,1> = FSA(
            society[Start]<1,1>|Start| = $G1,
            society[Done]<1,1>|Done| = $G2,
            rules[Start]<1,1>|Start| = if [
                %Goal_Location = {)CDL" + std::to_string(gx) + ", " + std::to_string(gy) + R"CDL(}
,
              AtGoal]<1,1>|T1|
 goto Done)<1,1>|The State Machine|
,
        max_vel = {0.5},
        base_vel = {0.3},
        cautious_vel = {0.2},
        cautious_mode = {false})<1,1>|The Wheels Actuator|
);
instBP<0,0> $V from vehicle(
  bound_to = Robot1:MRV2(
Robot1:[
          $BP]
)<1,1>|The robot|
);
NoName:[
[
    $V]<0,0>|The Configuration|
]<1,1>
)CDL";
}

std::string smallWorld(const std::string& name, double density, const std::string& size) {
  std::string path = runTmp(name + ".ovl");
  std::filesystem::remove(path);
  RunCmd g = runMforge("sim field --density " + std::to_string(density) + " --size " + size + " --seed 3 -o " + path +
                       " --start 2,5 --goal 14,5");
  EXPECT_EQ(g.code, 0);
  return path;
}

TEST(RunCli, GoToCompletesAndReachesGoal) {
  std::string mission = runTmp("goto.cdl");
  spit(mission, goToMission(14.0, 5.0));
  std::string world = smallWorld("small", 0.0, "16x10");
  RunCmd r = runMforge("run " + mission + " --world " + world + " --start 2,5 --max-steps 500 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_EQ(j["outcome"], "completed");
  EXPECT_EQ(j["final_state"], "Done");
  EXPECT_EQ(j["states_visited"], j["states_total"]);
  EXPECT_EQ(j["states_total"], 2);
  EXPECT_LT(j["steps"].get<int>(), 500);
  EXPECT_GT(j["distance"].get<double>(), 10.0);
  EXPECT_EQ(j["collisions"], 0);
  ASSERT_EQ(j["robots"].size(), 1u);
  EXPECT_EQ(j["robots"][0]["name"], "Robot1");
  EXPECT_EQ(j["robots"][0]["steps"], j["steps"]);
}

TEST(RunCli, LogAndSvgAreDeterministic) {
  std::string mission = runTmp("det.cdl");
  spit(mission, goToMission(14.0, 5.0));
  std::string world = smallWorld("det", 0.1, "16x10");
  std::string out[2];
  std::string svg[2];
  std::string json[2];
  for (int i = 0; i < 2; ++i) {
    std::string log = runTmp("det" + std::to_string(i) + ".jsonl");
    std::string pic = runTmp("det" + std::to_string(i) + ".svg");
    std::filesystem::remove(log);
    std::filesystem::remove(pic);
    RunCmd r = runMforge("run " + mission + " --world " + world + " --start 2,5 --max-steps 400 --seed 7 --sensor-noise 0.05 --log " +
                         log + " --svg " + pic + " --json");
    ASSERT_EQ(r.code, 0) << r.out;
    auto j = nlohmann::json::parse(r.out);
    j.erase("time_s");
    j.erase("log");
    j.erase("svg");
    json[i] = j.dump();
    out[i] = slurp(log);
    svg[i] = slurp(pic);
  }
  EXPECT_FALSE(out[0].empty());
  EXPECT_EQ(out[0], out[1]);
  EXPECT_EQ(svg[0], svg[1]);
  EXPECT_EQ(json[0], json[1]);
  EXPECT_NE(svg[0].find("<svg"), std::string::npos);
  // Schema: header first, footer last, every line a JSON object.
  std::istringstream lines(out[0]);
  std::string line, first, last;
  int n = 0;
  while (std::getline(lines, line)) {
    auto rec = nlohmann::json::parse(line);
    ASSERT_TRUE(rec.is_object());
    if (n == 0) first = line;
    last = line;
    ++n;
  }
  auto h = nlohmann::json::parse(first);
  EXPECT_EQ(h["type"], "header");
  EXPECT_EQ(h["schema"], "mforge-runlog");
  EXPECT_EQ(h["version"], 1);
  auto f = nlohmann::json::parse(last);
  EXPECT_EQ(f["type"], "footer");
  EXPECT_EQ(n, f["steps"].get<int>() + 2);  // one robot: one record per cycle
}

TEST(RunCli, CollisionsCountedBehindAWall) {
  std::string world = runTmp("wall.ovl");
  spit(world, "MISSION-AREA 16 10\nWALL \"w\" 8 0 8 10\n");
  // With obstacle avoidance the robot stops in front of the wall: no contact, no completion.
  std::string avoiding = runTmp("wall_avoid.cdl");
  spit(avoiding, goToMission(14.0, 5.0));
  RunCmd a = runMforge("run " + avoiding + " --world " + world + " --start 2,5 --max-steps 200 --json");
  ASSERT_EQ(a.code, 0) << a.out;
  auto ja = nlohmann::json::parse(a.out);
  EXPECT_FALSE(ja["completed"].get<bool>());
  EXPECT_EQ(ja["collisions"], 0);
  // Without it the robot drives through the wall (MissionLab's motion model) and the contact counts.
  std::string blind = runTmp("wall_blind.cdl");
  spit(blind, goToMission(14.0, 5.0, 0.0));
  RunCmd r = runMforge("run " + blind + " --world " + world + " --start 2,5 --max-steps 200 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_EQ(j["collisions"], 1);
  EXPECT_GE(j["robots"][0]["collision_steps"].get<int>(), 1);
}

TEST(RunCli, BadInputsExitThree) {
  std::string mission = runTmp("bad.cdl");
  spit(mission, goToMission(4.0, 5.0));
  std::string world = runTmp("bad.ovl");
  spit(world, "MISSION-AREA 16 10\nOBSTACLE 1 2\n");
  EXPECT_EQ(runMforge("run " + mission + " --world " + world).code, 3);
  std::string broken = runTmp("broken.cdl");
  spit(broken, "bindArch AuRA.urban;\ninstGroup $G1 from [ GoTo\n");
  std::string good_world = smallWorld("bad_ok", 0.0, "16x10");
  EXPECT_EQ(runMforge("run " + broken + " --world " + good_world).code, 3);
  EXPECT_EQ(runMforge("run " + mission + " --world " + good_world + " --dt 0").code, 2);
}

TEST(RunCli, PatrolCarRunsToMaxStepsAndVisitsAllStates) {
  std::string demo = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/tmr_demos/PatrolCar.cdl";
  if (!std::filesystem::exists(demo)) GTEST_SKIP() << "no " << demo;
  std::string world = runTmp("patrol.ovl");
  std::filesystem::remove(world);
  ASSERT_EQ(runMforge("sim field --density 0 --size 130x140 --seed 1 -o " + world).code, 0);
  RunCmd r = runMforge("run " + demo + " --world " + world + " --max-steps 6000 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["completed"].get<bool>());
  EXPECT_EQ(j["steps"], 6000);
  EXPECT_EQ(j["states_visited"], j["states_total"]) << r.out;
}

}  // namespace

namespace {

TEST(RunCli, SampleHospitalReachesItsLastState) {
  std::string dir = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/usability_demos-2000";
  if (!std::filesystem::exists(dir + "/sample_hospital.cdl")) GTEST_SKIP() << "no " << dir;
  RunCmd r = runMforge("run " + dir + "/sample_hospital.cdl --world " + dir + "/hospital.ovl --max-steps 20000 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  // Its last state is a GoTo with no rules: terminal, so entering it completes the run (MISSIONLAB §5).
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_EQ(j["states_visited"], j["states_total"]);
  EXPECT_LT(j["steps"].get<int>(), 20000);
}

}  // namespace

namespace {

// Issue 4, must-show 1: MissionLab demos run in their own worlds with a fixed seed, complete, and
// every robot enters every state of its FSA; collisions are reported per robot.
struct Demo {
  const char* dir;      // under missionlab/demos
  const char* mission;
  const char* world;
  int robots;
};

void PrintTo(const Demo& d, std::ostream* os) { *os << d.dir << "/" << d.mission; }

class RunDemo : public ::testing::TestWithParam<Demo> {};

TEST_P(RunDemo, CompletesAndEntersEveryState) {
  const Demo& d = GetParam();
  std::string dir = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/" + d.dir;
  if (!std::filesystem::exists(dir + "/" + d.mission)) GTEST_SKIP() << "no " << dir;
  RunCmd r = runMforge("run " + dir + "/" + d.mission + " --world " + dir + "/" + d.world +
                       " --max-steps 20000 --seed 1 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["completed"].get<bool>());
  ASSERT_EQ(j["robots"].size(), static_cast<std::size_t>(d.robots));
  for (const auto& robot : j["robots"]) {
    EXPECT_EQ(robot["states_visited"], robot["states_total"]) << robot["name"];
    EXPECT_TRUE(robot.contains("collisions")) << robot["name"];
  }
  EXPECT_EQ(j["states_visited"], j["states_total"]);
}

INSTANTIATE_TEST_SUITE_P(MustShow, RunDemo,
                         ::testing::Values(Demo{"usability_demos-2000", "sample_coc.cdl", "gt_campus.ovl", 1},
                                           Demo{"usability_demos-2000", "sample_airport.cdl", "airport.ovl", 2},
                                           Demo{"usability_demos-1997/Task1", "example.cdl", "World_A.ovl", 1}),
                         [](const ::testing::TestParamInfo<Demo>& param_info) {
                           std::string name = param_info.param.mission;
                           return name.substr(0, name.find('.'));
                         });

// Task1 with our library: the robot detects the flag, picks it up and carries it to Home_Base (the
// mission's last rule fires only near the base, after the pick-up state).
TEST(RunCli, Task1PicksUpTheFlagAndBringsItHome) {
  std::string dir = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/usability_demos-1997/Task1";
  if (!std::filesystem::exists(dir + "/example.cdl")) GTEST_SKIP() << "no " << dir;
  RunCmd r = runMforge("run " + dir + "/example.cdl --world " + dir + "/World_A.ovl --max-steps 20000 --seed 1 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["robots"].size(), 1u);
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_GE(j["robots"][0]["picked_up"].get<int>(), 1);
}

}  // namespace

// The run log's trigger values and learned parameters (docs/formats/runlog.md, SPEC §6): every rule
// of the current state with its trigger's value, true exactly when its transition is taken; learning
// momentum's values in effect, changing only at its re-assessments (every 10 cycles).
std::vector<nlohmann::json> logSteps(const std::string& log) {
  std::vector<nlohmann::json> steps;
  std::istringstream lines(slurp(log));
  std::string line;
  while (std::getline(lines, line)) {
    auto rec = nlohmann::json::parse(line);
    if (rec["type"] == "step") steps.push_back(rec);
  }
  return steps;
}

TEST(RunCli, LogHasTriggerValuesTrueExactlyWhenTheRuleFires) {
  std::string mission = runTmp("triggers.cdl");
  spit(mission, goToMission(14.0, 5.0));
  std::string world = smallWorld("triggers", 0.0, "16x10");
  std::string log = runTmp("triggers.jsonl");
  RunCmd r = runMforge("run " + mission + " --world " + world + " --start 2,5 --max-steps 400 --seed 3 --log " + log);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto steps = logSteps(log);
  ASSERT_GT(steps.size(), 10u);
  EXPECT_TRUE(steps.front()["triggers"].empty());  // the FSA's first cycle evaluates no rule
  int fired = 0;
  for (std::size_t n = 1; n < steps.size(); ++n) {
    const auto& s = steps[n];
    const bool transition = !s["transitions"].empty();
    if (s["triggers"].empty()) {
      EXPECT_EQ(s["state"], "Done") << n;  // a terminal state has no rules
      continue;
    }
    ASSERT_EQ(s["triggers"].size(), 1u) << n;
    const auto& t = s["triggers"][0];
    EXPECT_EQ(t[0], "Start->Done");
    EXPECT_EQ(t[1], "AtGoal");
    EXPECT_EQ(t[2].get<bool>(), transition) << n;
    fired += t[2].get<bool>() ? 1 : 0;
  }
  EXPECT_EQ(fired, 1);
  EXPECT_EQ(steps.back()["state"], "Done");
  EXPECT_FALSE(steps.back().contains("lm"));  // no learning momentum in this mission
  EXPECT_FALSE(steps.back().contains("cbr"));
}

TEST(RunCli, LogHasLearningMomentumsValuesChangingOnlyAtReassessments) {
  std::string world = smallWorld("lmlog", 0.15, "30x10");
  std::string log = runTmp("lmlog.jsonl");
  RunCmd r = runMforge("run " + std::string(MFORGE_SOURCE_DIR) + "/bench/missions/goto_lm.cdl --world " + world +
                       " --start 2,5 --max-steps 300 --seed 5 --lm-strategy squeeze --lm-max-persistence 12 --log " +
                       log);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto steps = logSteps(log);
  ASSERT_GT(steps.size(), 60u);
  EXPECT_FALSE(steps[0].contains("lm"));  // written from the cycle after LM's first end of cycle
  const std::set<std::string> situations = {"none", "no_movement", "progress", "no_progress_with_obstacles",
                                            "no_progress_without_obstacles"};
  std::string previous;
  int changes = 0;
  for (std::size_t n = 1; n < steps.size(); ++n) {
    SCOPED_TRACE(n);
    ASSERT_TRUE(steps[n].contains("lm"));
    const auto& lm = steps[n]["lm"];
    const double goal = lm["goal"], obstacle = lm["obstacle"], wander = lm["wander"], sphere = lm["sphere"];
    const int persistence = lm["persistence"];
    EXPECT_TRUE(goal >= 0.5 && goal <= 2.0);
    EXPECT_TRUE(wander >= 0.01 - 1e-12 || n <= 10);  // the initial wander gain is 0
    EXPECT_TRUE(obstacle <= 5.0 && obstacle >= goal + wander - 1e-9);
    EXPECT_TRUE(sphere >= 0.1 && sphere <= 5.0);
    EXPECT_TRUE(persistence >= 1 && persistence <= 12);
    EXPECT_EQ(situations.count(lm["situation"].get<std::string>()), 1u) << lm["situation"];
    EXPECT_EQ(lm["situation"] == "none", n <= 10);  // the first re-assessment ends cycle 10
    const std::string now = lm.dump();
    if (n > 1 && now != previous) {
      ++changes;
      EXPECT_EQ((n - 1) % 10, 0u) << "LM changed its values between re-assessments";
    }
    previous = now;
  }
  EXPECT_GE(changes, 5);
}

// `run --episodes N` is N runs with seeds S..S+N-1 whose QLEARN tables carry from one to the next:
// the same bytes as N single runs with --qtable, one log per episode, and a summary over them.
TEST(RunCliEpisodes, EqualRepeatedRunsWithAQTable) {
  const std::string dir = std::string(MFORGE_SOURCE_DIR) + "/examples/intercept/";
  const std::string mission = dir + "intercept_qlearn.cdl", world = dir + "intercept.ovl";
  const std::string prefix = runTmp(::testing::UnitTest::GetInstance()->current_test_info()->name());
  const std::string q_once = prefix + "_once.json", q_rep = prefix + "_rep.json", log = prefix + ".jsonl";
  std::remove(q_once.c_str());
  std::remove(q_rep.c_str());
  const std::string base = "run " + mission + " --world " + world + " --max-steps 300 ";
  RunCmd r = runMforge(base + "--episodes 3 --seed 5 --qtable " + q_once + " --log " + log + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["episodes"], 3);
  EXPECT_EQ(j["first_seed"], 5);
  ASSERT_EQ(j["runs"].size(), 3u);
  int completed = 0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(j["runs"][i]["seed"], 5 + i);
    completed += j["runs"][i]["completed"].get<bool>() ? 1 : 0;
  }
  EXPECT_EQ(j["completed_episodes"], completed);
  for (int i = 0; i < 3; ++i) {
    const std::string single_log = prefix + "_single.jsonl";
    ASSERT_EQ(runMforge(base + "--seed " + std::to_string(5 + i) + " --qtable " + q_rep + " --log " + single_log).code, 0);
    // The episode's own log is the single run's, byte for byte.
    EXPECT_EQ(slurp(prefix + "-" + std::to_string(i) + ".jsonl"), slurp(single_log)) << i;
  }
  EXPECT_EQ(slurp(q_once), slurp(q_rep));
  EXPECT_EQ(nlohmann::json::parse(slurp(q_once))["tables"][0]["runs"], 3);
  // One episode is a plain run: the single-run JSON, the log at its own path.
  RunCmd one = runMforge(base + "--episodes 1 --json --log " + log);
  ASSERT_EQ(one.code, 0);
  EXPECT_TRUE(nlohmann::json::parse(one.out).contains("final_state"));
  EXPECT_FALSE(slurp(log).empty());
  EXPECT_EQ(runMforge(base + "--episodes 2 --record-io " + prefix + "_io").code, 2);
  EXPECT_EQ(runMforge(base + "--episodes 0").code, 2);
}

// --cbr-learn with --episodes carries each robot's learned case library into the next episode, as
// repeated single runs that hand the library on with --cases-out / --cases would: the same logs and
// the same final library, byte for byte. Learning changes the library, and the carried library
// changes the next run, so the comparison is not vacuous.
TEST(RunCliEpisodes, EqualRepeatedRunsWithALearnedCaseLibrary) {
  const std::string prefix = runTmp(::testing::UnitTest::GetInstance()->current_test_info()->name());
  const std::string field = prefix + "_field.ovl", shipped = std::string(MFORGE_SHARED_DIR) +
                                                             "/missionlab/demos/mars_demos/cbr_behavioral_select.cases";
  ASSERT_EQ(runMforge("sim field --density 0.15 --size 100x100 --seed 7 --start 5,50 --goal 95,50 -o " + field).code, 0);
  const std::string base = "run " + std::string(MFORGE_SOURCE_DIR) + "/bench/missions/goto_cbr.cdl --world " + field +
                           " --max-steps 1500 --cbr-learn ";
  const std::string carried = prefix + "_carried.json";
  RunCmd r = runMforge(base + "--cases " + shipped + " --episodes 3 --seed 5 --cases-out " + carried + " --log " +
                       prefix + ".jsonl --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["cases_out"], carried);
  std::string lib = shipped;
  std::vector<std::string> libs;
  for (int i = 0; i < 3; ++i) {
    const std::string out = prefix + "_single" + std::to_string(i) + ".json", log = prefix + "_single.jsonl";
    ASSERT_EQ(runMforge(base + "--cases " + lib + " --seed " + std::to_string(5 + i) + " --cases-out " + out +
                        " --log " + log).code, 0);
    EXPECT_EQ(slurp(prefix + "-" + std::to_string(i) + ".jsonl"), slurp(log)) << i;
    libs.push_back(slurp(out));
    lib = out;
  }
  EXPECT_EQ(slurp(carried), libs.back());
  EXPECT_NE(libs[0], libs[1]);  // the library learns
  // Episode 1 with the shipped library instead of the carried one runs differently.
  const std::string fresh = prefix + "_fresh.jsonl";
  ASSERT_EQ(runMforge(base + "--cases " + shipped + " --seed 6 --log " + fresh).code, 0);
  EXPECT_NE(slurp(fresh), slurp(prefix + "-1.jsonl"));

  // --cases-out without learning is a usage error; a mission without GoTo_CBR writes nothing.
  EXPECT_EQ(runMforge(base.substr(0, base.find("--cbr-learn")) + "--cases " + shipped + " --cases-out " + carried).code, 2);
  const std::string none = prefix + "_none.json";
  std::remove(none.c_str());
  RunCmd g = runMforge("run " + std::string(MFORGE_SOURCE_DIR) + "/bench/missions/goto.cdl --world " + field +
                       " --max-steps 10 --cbr-learn --cases-out " + none, /*capture_stderr=*/true);
  EXPECT_EQ(g.code, 0);
  EXPECT_NE(g.out.find("not written"), std::string::npos) << g.out;
  EXPECT_FALSE(std::filesystem::exists(none));
}

// A library the robot saves keeps the names of the cases it was given (here the trainer's LEARNED*<id>
// of experiment 1's library, renamed in part) and names the cases it created LEARNED*<id>, as
// `casebase train` does; each case counts its uses. The names survive a carried episode too.
TEST(RunCliEpisodes, SavedLibraryKeepsTheGivenNames) {
  const std::string prefix = runTmp(::testing::UnitTest::GetInstance()->current_test_info()->name());
  const std::string field = prefix + "_field.ovl", given = prefix + "_given.json", out = prefix + "_out.json";
  ASSERT_EQ(runMforge("sim field --density 0.2 --size 100x100 --seed 9 --start 5,50 --goal 95,50 -o " + field).code, 0);
  auto lib = nlohmann::json::parse(slurp(std::string(MFORGE_SOURCE_DIR) + "/docs/results/cbr-library.json"));
  ASSERT_GE(lib["cases"].size(), 3u);
  lib["cases"][0]["name"] = "Open_Field";
  lib["cases"][2]["name"] = "Tight_Spot";
  lib["cases"].erase(lib["cases"].begin() + 3, lib["cases"].end());  // room to create cases
  {
    std::ofstream f(given);
    f << lib.dump(2);
  }
  std::map<int, std::string> names;
  for (const auto& c : lib["cases"]) names[c["id"].get<int>()] = c["name"].get<std::string>();
  RunCmd r = runMforge("run " + std::string(MFORGE_SOURCE_DIR) + "/bench/missions/goto_cbr.cdl --world " + field +
                       " --max-steps 1500 --cbr-learn --episodes 2 --seed 3 --cases " + given + " --cases-out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto saved = nlohmann::json::parse(slurp(out));
  ASSERT_GT(saved["cases"].size(), lib["cases"].size());  // it created cases
  long long uses = 0;
  for (const auto& c : saved["cases"]) {
    const int id = c["id"].get<int>();
    const std::string name = c["name"].get<std::string>();
    if (names.count(id)) EXPECT_EQ(name, names[id]) << id;
    else EXPECT_EQ(name, "LEARNED*" + std::to_string(id));
    uses += c.value("uses", 0LL);
  }
  EXPECT_GT(uses, 0);
}

// --cases-out holds one library: a mission with two GoTo_CBR robots is refused before anything runs
// (exit 2, naming both, no log written). The same mission runs, both robots learning, without it.
TEST(RunCliEpisodes, CasesOutRefusesTwoCbrRobotsBeforeRunning) {
  const std::string prefix = runTmp(::testing::UnitTest::GetInstance()->current_test_info()->name());
  const std::string field = prefix + "_field.ovl";
  ASSERT_EQ(runMforge("sim field --density 0.05 --size 100x100 --seed 3 --start 5,50 --goal 95,50 -o " + field).code, 0);
  // goto_cbr.cdl's robot, and a second one with its own binding point, in one group.
  const std::string one = slurp(std::string(MFORGE_SOURCE_DIR) + "/bench/missions/goto_cbr.cdl");
  const std::string robots = one.substr(0, one.find("NoName:["));
  std::string second = robots.substr(robots.find("instBP"));
  auto replaceAll = [](std::string& s, const std::string& from, const std::string& to) {
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  };
  replaceAll(second, "$BP", "$BP2");
  replaceAll(second, "$R ", "$R2 ");
  replaceAll(second, "fieldRobot", "secondRobot");
  const std::string mission = prefix + "_two.cdl";
  spit(mission, robots + second + "NoName:[\n[\n    $R,\n    $R2]<1,1>|Group of Robots|\n]<1,1>\n");

  const std::string base = "run " + mission + " --world " + field + " --max-steps 20 --cbr-learn --cases " +
                           std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/mars_demos/cbr_behavioral_select.cases ";
  const std::string out = prefix + "_out.json", log = prefix + ".jsonl", io = prefix + "_io";
  for (const std::string& f : {out, log, io}) std::filesystem::remove_all(f);
  // --record-io's file is written as soon as the run ends, before anything else is checked.
  RunCmd refused = runMforge(base + "--cases-out " + out + " --log " + log + " --record-io " + io, /*capture_stderr=*/true);
  EXPECT_EQ(refused.code, 2) << refused.out;
  EXPECT_NE(refused.out.find("fieldRobot and secondRobot"), std::string::npos) << refused.out;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(log));
  EXPECT_FALSE(std::filesystem::exists(io));

  RunCmd both = runMforge(base + "--json");
  ASSERT_EQ(both.code, 0) << both.out;
  EXPECT_EQ(nlohmann::json::parse(both.out)["robots"].size(), 2u);
}
