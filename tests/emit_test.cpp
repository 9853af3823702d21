// `mforge runtime emit` end to end (docs/emit.md): emit a mission, record its line-protocol streams with
// `mforge run --record-io`, build the emitted project with make, replay sensors.txt through
// DIR/mission and compare with commands.txt byte for byte; then the same cross-built for aarch64 and
// run under qemu-aarch64 (skipped when the cross compiler or qemu is absent). This also checks that the
// Program rebuilt from the emitted tables drives exactly the commands the compiled one did.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "test_missions.hpp"

namespace {

namespace fs = std::filesystem;
using mforge::testing::runMforge;

std::string tmp(const std::string& name) { return ::testing::TempDir() + "/emit_test_" + name; }

void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// Runs a shell command; returns its exit code (-1 when it did not exit normally).
int sh(const std::string& cmd) {
  int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool onPath(const std::string& tool) { return sh("command -v " + tool + " >/dev/null 2>&1") == 0; }

int countLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

// A five-state mission in our library: two GoTo legs with some wander (NOISE: the seed matters), a
// Wait as a second rule, a Wander leg ended by MovedDistance, then Stop.
std::string legsMission() {
  return R"CDL(bindArch AuRA.urban;
instBP<1,1> |The Wheels Binding Point| $BP from movement(
  v<0,0> = ,
  bound_to = base:DRIVE(
        v<1,1> = FSA(
            society[Start]<1,1>|Start| = [
                %Goal_Location = {10.0, 12.0},
                %wander_gain = {0.3}
,
              GoTo]<10,10>,
            society[Leg2]<1,1>|Leg2| = [
                %Goal_Location = {20.0, 8.0}
,
              GoTo]<10,10>,
            society[Leg3]<1,1>|Leg3| = [
                %Goal_Location = {27.0, 10.0},
                %avoid_obstacle_gain = {1.5}
,
              GoTo]<10,10>,
            society[Roam]<1,1>|Roam| = [
              Wander]<10,10>,
            society[Done]<1,1>|Done| = [
              Stop]<10,10>,
            rules[Start]<1,1>|Start| = if [
                %Goal_Location = {10.0, 12.0}
,
              AtGoal]<1,1>|T1|
 goto Leg2,
            rules[Start]<1,1>|Start| = if [
                %Delay = {300}
,
              Wait]<1,1>|T2|
 goto Leg2,
            rules[Leg2]<1,1>|Leg2| = if [
                %Goal_Location = {20.0, 8.0}
,
              AtGoal]<1,1>|T3|
 goto Leg3,
            rules[Leg3]<1,1>|Leg3| = if [
                %Goal_Location = {27.0, 10.0}
,
              AtGoal]<1,1>|T4|
 goto Roam,
            rules[Roam]<1,1>|Roam| = if [
                %Desired_distance = {4.0}
,
              MovedDistance]<1,1>|T5|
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

struct Recorded {
  std::string sensors, commands;
  int steps = 0;
};

// `mforge run --record-io` of `mission`; the streams of its robot `robot`.
Recorded record(const std::string& name, const std::string& mission, const std::string& world, const std::string& extra,
                const std::string& robot) {
  std::string io = tmp(name + "_io");
  fs::remove_all(io);
  auto r = runMforge("run " + mission + " --world " + world + " " + extra + " --record-io " + io + " --json");
  EXPECT_EQ(r.code, 0) << r.out;
  Recorded rec;
  if (r.code != 0) return rec;
  rec.steps = nlohmann::json::parse(r.out)["steps"].get<int>();
  rec.sensors = io + "/" + robot + "/sensors.txt";
  rec.commands = io + "/" + robot + "/commands.txt";
  return rec;
}

// Emits `mission` into a fresh directory and checks the --json summary.
std::string emitInto(const std::string& name, const std::string& mission, const std::string& robot) {
  std::string dir = tmp(name + "_prog");
  fs::remove_all(dir);
  auto e = runMforge("runtime emit " + mission + " -o " + dir + " --json");
  EXPECT_EQ(e.code, 0) << e.out;
  if (e.code != 0) return dir;
  auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["dir"], dir);
  EXPECT_EQ(j["robot"], robot);
  EXPECT_GT(j["files"].size(), 8u);
  for (const char* f : {"Makefile", "CMakeLists.txt", "main.cpp", "mission_tables.cpp"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  EXPECT_FALSE(fs::exists(dir + "/runtime/src/compile.cpp"));  // no IR compiler on the robot
  return dir;
}

// Builds `dir` with make (warnings are errors here), replays `rec` through `runner DIR/mission` and
// compares the output with the recorded commands byte for byte.
void buildAndReplay(const std::string& dir, const Recorded& rec, const std::string& make_vars, const std::string& runner) {
  ASSERT_EQ(sh("make -s -C " + dir + " " + make_vars + " CXXFLAGS=-Werror >" + dir + "/make.log 2>&1"), 0)
      << mforge::testing::readText(dir + "/make.log");
  ASSERT_TRUE(fs::exists(dir + "/mission"));
  std::string out = dir + "/replayed.txt";
  ASSERT_EQ(sh(runner + dir + "/mission < " + rec.sensors + " > " + out), 0);
  std::string expected = mforge::testing::readText(rec.commands);
  std::string got = mforge::testing::readText(out);
  EXPECT_EQ(countLines(expected), rec.steps + 1);  // header + one command per cycle
  ASSERT_EQ(got.size(), expected.size());
  EXPECT_TRUE(got == expected) << "replayed commands differ from the recorded ones";
}

// The mission and its world, written per test (ctest runs the tests of this file in parallel).
class EmitReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    mission_ = tmp(name + "_legs.cdl");
    spit(mission_, legsMission());
    world_ = tmp(name + "_legs.ovl");
    fs::remove(world_);
    auto g = runMforge("sim field --density 0.1 --size 30x20 --seed 6 --start 2,10 --goal 28,10 -o " + world_);
    ASSERT_EQ(g.code, 0) << g.out;
  }
  std::string mission_, world_;
};

TEST_F(EmitReplay, NativeBuildReplaysTheRecordedCommandsByteForByte) {
  if (!onPath("make") || !onPath("g++")) GTEST_SKIP() << "make or g++ not installed";
  Recorded rec = record("legs", mission_, world_, "--start 2,10 --max-steps 800 --seed 9", "Robot1");
  ASSERT_GT(rec.steps, 50);
  std::string commands = mforge::testing::readText(rec.commands);
  EXPECT_NE(commands.find("\nC 0 0 - 0 0 "), std::string::npos);     // the FSA's first cycle outputs 0
  EXPECT_NE(commands.find(" - 0 1 0 0 0 0\n"), std::string::npos);    // ...and the mission completes
  std::string dir = emitInto("legs", mission_, "Robot1");
  buildAndReplay(dir, rec, "", "");
  // The tables, not the seed, carry the mission: another seed gives other commands.
  Recorded other = record("legs_seed2", mission_, world_, "--start 2,10 --max-steps 800 --seed 10", "Robot1");
  EXPECT_NE(mforge::testing::readText(other.commands), commands);
  std::string out = dir + "/replayed2.txt";
  ASSERT_EQ(sh(dir + "/mission < " + other.sensors + " > " + out), 0);
  EXPECT_EQ(mforge::testing::readText(out), mforge::testing::readText(other.commands));
}

TEST_F(EmitReplay, Aarch64BuildUnderQemuReplaysByteForByte) {
  if (!onPath("make") || !onPath("aarch64-linux-gnu-g++") || !onPath("qemu-aarch64") ||
      !fs::exists("/usr/aarch64-linux-gnu"))
    GTEST_SKIP() << "aarch64-linux-gnu-g++ or qemu-aarch64 not installed (scripts/install-deps.sh)";
  Recorded rec = record("legs_arm", mission_, world_, "--start 2,10 --max-steps 800 --seed 9", "Robot1");
  std::string dir = emitInto("legs_arm", mission_, "Robot1");
  buildAndReplay(dir, rec, "CXX=aarch64-linux-gnu-g++", "qemu-aarch64 -L /usr/aarch64-linux-gnu ");
  std::string elf = mforge::testing::readText(dir + "/mission");
  ASSERT_GT(elf.size(), 20u);
  EXPECT_EQ(elf.substr(1, 3), "ELF");
  EXPECT_EQ(static_cast<unsigned char>(elf[18]), 183u);  // e_machine = EM_AARCH64
}

TEST(EmitDemo, SampleHospitalReplaysByteForByte) {
  std::string demo = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/usability_demos-2000";
  if (!fs::exists(demo + "/sample_hospital.cdl")) GTEST_SKIP() << "no " << demo;
  if (!onPath("make") || !onPath("g++")) GTEST_SKIP() << "make or g++ not installed";
  std::string mission = demo + "/sample_hospital.cdl";
  auto e = runMforge("runtime emit " + mission + " -o " + tmp("hospital_probe") + " --json");
  ASSERT_EQ(e.code, 0) << e.out;
  std::string robot = nlohmann::json::parse(e.out)["robot"].get<std::string>();
  Recorded rec = record("hospital", mission, demo + "/hospital.ovl", "--max-steps 20000", robot);
  std::string dir = emitInto("hospital", mission, robot);
  buildAndReplay(dir, rec, "", "");
}

// A two-robot demo: --robot picks the second robot, whose recorded config carries its own seed.
TEST(EmitDemo, SampleAirportSecondRobotReplaysByteForByte) {
  std::string demo = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/usability_demos-2000";
  if (!fs::exists(demo + "/sample_airport.cdl")) GTEST_SKIP() << "no " << demo;
  if (!onPath("make") || !onPath("g++")) GTEST_SKIP() << "make or g++ not installed";
  std::string mission = demo + "/sample_airport.cdl";
  const std::string robot = "sample_airportRobot2";
  Recorded rec = record("airport", mission, demo + "/airport.ovl", "--max-steps 3000 --seed 4", robot);
  std::string first = mforge::testing::readText(::testing::TempDir() + "/emit_test_airport_io/sample_airportRobot1/sensors.txt");
  EXPECT_NE(first.find("config seed=4 "), std::string::npos);
  EXPECT_EQ(mforge::testing::readText(rec.sensors).find("config seed=4 "), std::string::npos);  // robot 2: seed + phi
  std::string dir = tmp("airport_prog");
  fs::remove_all(dir);
  auto e = runMforge("runtime emit " + mission + " --robot " + robot + " -o " + dir + " --json");
  ASSERT_EQ(e.code, 0) << e.out;
  EXPECT_EQ(nlohmann::json::parse(e.out)["robot"], robot);
  buildAndReplay(dir, rec, "", "");
}

TEST(EmitCli, BadMissionExits3WithItsLocation) {
  std::string bad = tmp("bad.cdl");
  spit(bad, "instBP<1,1> $BP from movement(\n  bound_to = base:DRIVE(v<1,1> = [ NoSuchAssemblage ]\n");
  auto r = runMforge("runtime emit " + bad + " -o " + tmp("bad_prog"), true);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find(bad + ":"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("error:"), std::string::npos) << r.out;
}

TEST(EmitCli, UnknownRobotExits3AndNamesTheRobots) {
  std::string m = tmp("named.cdl");
  spit(m, legsMission());
  auto r = runMforge("runtime emit " + m + " --robot Nobody -o " + tmp("nobody_prog"), true);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("Robot1"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(tmp("nobody_prog")));
}

// Learning momentum is not carried by the tables yet: refused, not emitted without it.
// Learning momentum on the robot: its gains adapt from the robot's own motion, and the recorded
// config line carries the strategy and the largest persistence, so the replay is still exact.
TEST(EmitDemo, SampleLmWithSqueezingReplaysByteForByte) {
  std::string demo = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/mars_demos";
  if (!fs::exists(demo + "/sample_lm.cdl")) GTEST_SKIP() << "no " << demo;
  if (!onPath("make") || !onPath("g++")) GTEST_SKIP() << "make or g++ not installed";
  std::string mission = demo + "/sample_lm.cdl";
  auto e = runMforge("runtime emit " + mission + " -o " + tmp("lm_probe") + " --json");
  ASSERT_EQ(e.code, 0) << e.out;
  std::string robot = nlohmann::json::parse(e.out)["robot"].get<std::string>();
  Recorded rec = record("lm", mission, demo + "/sample_lm.ovl",
                        "--max-steps 1500 --seed 5 --lm-strategy squeeze --lm-max-persistence 10", robot);
  EXPECT_NE(mforge::testing::readText(rec.sensors).find("lm_strategy=squeeze lm_max_persistence=10"), std::string::npos);
  std::string dir = emitInto("lm", mission, robot);
  buildAndReplay(dir, rec, "", "");
}

// QLEARN on the robot: the learner's tables (inputs, society, reinforcers, Q-table size) are carried;
// the emitted program draws the same initial Q-values from the recorded seed and learns online
// exactly as the simulator's executor did.
TEST(EmitDemo, QLearnRobotReplaysByteForByte) {
  if (!onPath("make") || !onPath("g++")) GTEST_SKIP() << "make or g++ not installed";
  const std::string mission = tmp("qlearn.cdl"), world = tmp("qlearn.ovl");
  spit(mission, mforge::testing::kQlearnMission);
  spit(world, "MISSION-AREA 30 20\nCONTROL MEASURES:\nPP StartPlace 10 10 0.2\n");
  auto e = runMforge("runtime emit " + mission + " -o " + tmp("qlearn_probe") + " --json");
  ASSERT_EQ(e.code, 0) << e.out;
  std::string robot = nlohmann::json::parse(e.out)["robot"].get<std::string>();
  Recorded rec = record("qlearn", mission, world, "--max-steps 400 --seed 11", robot);
  std::string dir = emitInto("qlearn", mission, robot);
  buildAndReplay(dir, rec, "", "");

  // A table trained by one run, embedded with --qtable, drives the robot as `mforge run --qtable` does.
  const std::string q = tmp("qlearn_q.json"), q0 = tmp("qlearn_q0.json");
  fs::remove(q);
  ASSERT_EQ(runMforge("run " + mission + " --world " + world + " --max-steps 400 --seed 12 --qtable " + q).code, 0);
  fs::copy_file(q, q0, fs::copy_options::overwrite_existing);
  Recorded trained = record("qlearn_trained", mission, world, "--max-steps 400 --seed 11 --qtable " + q, robot);
  std::string tdir = tmp("qlearn_trained_prog");
  fs::remove_all(tdir);
  ASSERT_EQ(runMforge("runtime emit " + mission + " --qtable " + q0 + " -o " + tdir).code, 0);
  EXPECT_NE(mforge::testing::readText(tdir + "/mission_tables.cpp").find("kTrainedQ0"), std::string::npos);
  buildAndReplay(tdir, trained, "", "");
  EXPECT_NE(mforge::testing::readText(trained.commands), mforge::testing::readText(rec.commands));  // the table matters
  // The robot saves the table it ends with, as `mforge run --qtable` rewrote q after that run: the
  // same values, decayed rates, names and run count (2), in a file both tools read.
  const std::string saved = tmp("qlearn_saved.json");
  fs::remove(saved);
  ASSERT_EQ(sh(tdir + "/mission --save-qtable " + saved + " < " + trained.sensors + " > /dev/null"), 0);
  const auto robot_file = nlohmann::json::parse(mforge::testing::readText(saved));
  EXPECT_EQ(robot_file, nlohmann::json::parse(mforge::testing::readText(q)));
  EXPECT_EQ(robot_file["tables"][0]["runs"], 2);
  EXPECT_EQ(runMforge("run " + mission + " --world " + world + " --max-steps 50 --qtable " + saved).code, 0);
  EXPECT_EQ(runMforge("runtime emit " + mission + " --qtable " + saved + " -o " + tmp("qlearn_resaved")).code, 0);
  EXPECT_EQ(sh(dir + "/mission --save-cases " + tmp("qlearn_no_cases.json") + " < /dev/null 2>/dev/null"), 2);  // no CBR
  EXPECT_EQ(runMforge("runtime emit " + mission + " --qtable " + tmp("no_such_q.json") + " -o " + tmp("q_missing"), true).code, 3);
}

// CBR on the robot: the case library and the controller's settings are compiled into the tables. The
// selector's noise, Gaussian draws and exp/log run on the runtime's own routines, so the aarch64
// build under qemu replays the x86-64 simulator's commands too.
TEST(EmitDemo, SampleCbrReplaysByteForByteNativeAndOnAarch64) {
  std::string demo = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/mars_demos";
  if (!fs::exists(demo + "/sample_cbr_behavioral_select.cdl")) GTEST_SKIP() << "no " << demo;
  if (!onPath("make") || !onPath("g++")) GTEST_SKIP() << "make or g++ not installed";
  std::string mission = demo + "/sample_cbr_behavioral_select.cdl";
  std::string cases = " --cases " + demo + "/cbr_behavioral_select.cases";
  auto e = runMforge("runtime emit " + mission + cases + " -o " + tmp("cbr_probe") + " --json");
  ASSERT_EQ(e.code, 0) << e.out;
  std::string robot = nlohmann::json::parse(e.out)["robot"].get<std::string>();
  Recorded rec = record("cbr", mission, demo + "/sample_cbr_behavioral_select.ovl", "--seed 3" + cases, robot);
  std::string dir = tmp("cbr_prog");
  fs::remove_all(dir);
  ASSERT_EQ(runMforge("runtime emit " + mission + cases + " -o " + dir).code, 0);
  buildAndReplay(dir, rec, "", "");
  if (!onPath("aarch64-linux-gnu-g++") || !onPath("qemu-aarch64") || !fs::exists("/usr/aarch64-linux-gnu"))
    GTEST_SKIP() << "aarch64-linux-gnu-g++ or qemu-aarch64 not installed (scripts/install-deps.sh)";
  std::string arm = tmp("cbr_prog_arm");
  fs::remove_all(arm);
  ASSERT_EQ(runMforge("runtime emit " + mission + cases + " -o " + arm).code, 0);
  buildAndReplay(arm, rec, "CXX=aarch64-linux-gnu-g++", "qemu-aarch64 -L /usr/aarch64-linux-gnu ");
}

// CBR learning on the robot outlives the program: --save-cases writes the library the robot ended
// with, the one `mforge run --cbr-learn --cases-out` writes after the same run.
TEST(EmitDemo, SampleCbrRobotSavesTheLibraryItLearned) {
  std::string demo = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/mars_demos";
  if (!fs::exists(demo + "/sample_cbr_behavioral_select.cdl")) GTEST_SKIP() << "no " << demo;
  if (!onPath("make") || !onPath("g++")) GTEST_SKIP() << "make or g++ not installed";
  std::string mission = demo + "/sample_cbr_behavioral_select.cdl";
  std::string cases = " --cases " + demo + "/cbr_behavioral_select.cases --cbr-learn";
  const std::string simulated = tmp("cbr_learned_sim.json"), saved = tmp("cbr_learned_robot.json");
  auto e = runMforge("runtime emit " + mission + cases + " -o " + tmp("cbr_learn_probe") + " --json");
  ASSERT_EQ(e.code, 0) << e.out;
  std::string robot = nlohmann::json::parse(e.out)["robot"].get<std::string>();
  Recorded rec = record("cbr_learn", mission, demo + "/sample_cbr_behavioral_select.ovl",
                        "--seed 3 --cases-out " + simulated + cases, robot);
  std::string dir = tmp("cbr_learn_prog");
  fs::remove_all(dir);
  ASSERT_EQ(runMforge("runtime emit " + mission + cases + " -o " + dir).code, 0);
  buildAndReplay(dir, rec, "", "");
  fs::remove(saved);
  ASSERT_EQ(sh(dir + "/mission --save-cases " + saved + " < " + rec.sensors + " > /dev/null"), 0);
  const auto robot_file = nlohmann::json::parse(mforge::testing::readText(saved));
  EXPECT_EQ(robot_file, nlohmann::json::parse(mforge::testing::readText(simulated)));
  // Every application of a case counts: the library says how often the robot used each.
  long long uses = 0;
  for (const auto& c : robot_file["cases"]) uses += c.value("uses", 0LL);
  EXPECT_GT(uses, 0);
  EXPECT_NE(robot_file, nlohmann::json::parse(runMforge("casebase import " + demo + "/cbr_behavioral_select.cases -o " +
                                                        tmp("cbr_shipped.json")).code == 0
                                                  ? mforge::testing::readText(tmp("cbr_shipped.json"))
                                                  : std::string("{}")));  // it learned
  EXPECT_EQ(runMforge("casebase show " + saved).code, 0);
  EXPECT_EQ(sh(dir + "/mission --save-qtable " + tmp("cbr_no_q.json") + " < /dev/null 2>/dev/null"), 2);  // no QLEARN
}

// The intercept example (examples/intercept): QLEARN choosing among Stop, Intercept (which leads a
// moving target from successive sightings), MoveTo and GoTo, against a scripted MOVING target. The
// emitted program learns and leads exactly as the simulator's executor did, on x86-64 and on aarch64.
TEST(EmitDemo, InterceptExampleReplaysByteForByteNativeAndOnAarch64) {
  if (!onPath("make") || !onPath("g++")) GTEST_SKIP() << "make or g++ not installed";
  const std::string ex = std::string(MFORGE_SOURCE_DIR) + "/examples/intercept";
  const std::string mission = ex + "/intercept_qlearn.cdl", world = ex + "/intercept.ovl";
  auto e = runMforge("runtime emit " + mission + " -o " + tmp("intercept_probe") + " --json");
  ASSERT_EQ(e.code, 0) << e.out;
  std::string robot = nlohmann::json::parse(e.out)["robot"].get<std::string>();
  Recorded rec = record("intercept", mission, world, "--max-steps 300 --seed 5", robot);
  ASSERT_GT(rec.steps, 20);
  std::string dir = emitInto("intercept", mission, robot);
  buildAndReplay(dir, rec, "", "");
  if (!onPath("aarch64-linux-gnu-g++") || !onPath("qemu-aarch64") || !fs::exists("/usr/aarch64-linux-gnu"))
    GTEST_SKIP() << "aarch64-linux-gnu-g++ or qemu-aarch64 not installed (scripts/install-deps.sh)";
  std::string arm = tmp("intercept_prog_arm");
  fs::remove_all(arm);
  ASSERT_EQ(runMforge("runtime emit " + mission + " -o " + arm).code, 0);
  buildAndReplay(arm, rec, "CXX=aarch64-linux-gnu-g++", "qemu-aarch64 -L /usr/aarch64-linux-gnu ");
}

// The main job's mission (examples/room_clearing: POMDP -> policy graph -> cdlgen CDL) in the
// occupied-room world: the robot program listens (DetectSound) to the recorded microphone levels
// (the line protocol's A section) and ends in the same state, command for command.
TEST(EmitDemo, RoomClearingMissionReplaysByteForByte) {
  if (!onPath("make") || !onPath("g++")) GTEST_SKIP() << "make or g++ not installed";
  const std::string ex = std::string(MFORGE_SOURCE_DIR) + "/examples/room_clearing";
  const std::string mission = ex + "/room_clearing.cdl";
  Recorded rec = record("room", mission, ex + "/room_occupied.ovl", "--max-steps 500 --seed 3", "RoomClearer");
  ASSERT_GT(rec.steps, 20);
  std::string sensors = mforge::testing::readText(rec.sensors);
  EXPECT_NE(sensors.find(" A "), std::string::npos);  // the microphone is in the stream
  std::string dir = emitInto("room", mission, "RoomClearer");
  buildAndReplay(dir, rec, "", "");
}

TEST(EmitCli, HelpDescribesTheVerb) {
  auto r = runMforge("runtime emit --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--robot"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("-o"), std::string::npos) << r.out;
}

// The emitted program rejects a bad sensor line with <stdin>:line:col, answers it with a safe stop and
// exits 3; a missing header is fatal.
TEST_F(EmitReplay, EmittedProgramRejectsBadLines) {
  if (!onPath("make") || !onPath("g++")) GTEST_SKIP() << "make or g++ not installed";
  std::string dir = emitInto("legs_bad", mission_, "Robot1");
  ASSERT_EQ(sh("make -s -C " + dir + " >" + dir + "/make.log 2>&1"), 0) << mforge::testing::readText(dir + "/make.log");
  std::string in = dir + "/in.txt", out = dir + "/out.txt", err = dir + "/err.txt";
  spit(in, "mforge-line-protocol 1\nconfig seed=3 max_sensor_age=2\nS 0 P 0 2 10 0 O 0 0 J 0 0\nS 1 P 1 2 10 x\n");
  EXPECT_EQ(sh(dir + "/mission < " + in + " > " + out + " 2> " + err), 3) << mforge::testing::readText(err);
  std::string o = mforge::testing::readText(out);
  EXPECT_EQ(countLines(o), 3) << o;  // header + one command per sensor record
  EXPECT_NE(o.find("C 0 0 pose_missing 0 0 0 0 0 1 safe_stop - 2\n"), std::string::npos) << o;
  EXPECT_NE(mforge::testing::readText(err).find("<stdin>:4:14: error: expected the heading"), std::string::npos)
      << mforge::testing::readText(err);
  spit(in, "S 0 P 0 2 10 0\n");
  EXPECT_EQ(sh(dir + "/mission < " + in + " > " + out + " 2> " + err), 3);
  EXPECT_NE(mforge::testing::readText(err).find("<stdin>:1:1: error:"), std::string::npos);
}

}  // namespace
