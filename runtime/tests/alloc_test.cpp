// No heap allocation after initialisation: the global operator new/delete are replaced in this binary
// and counted while the executor runs 10000 control cycles over a mission that exercises every
// implemented state kind, trigger, re-entry, sub-FSAs and safe stops.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "mforge/runtime/executor.hpp"
#include "test_util.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
std::atomic<long> g_frees{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load()) g_allocations.fetch_add(1);
  void* p = std::malloc(n == 0 ? 1 : n);
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_counting.load()) g_allocations.fetch_add(1);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept {
  if (p && g_counting.load()) g_frees.fetch_add(1);
  std::free(p);
}
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }

namespace mforge::runtime {
namespace {

using testing::frameAt;
using testing::fsaOf;
using testing::missionWith;
using testing::P;
using testing::R;
using testing::S;

TEST(RuntimeAlloc, CountingWorks) {
  g_allocations = 0;
  g_counting = true;
  int* p = new int(3);
  g_counting = false;
  delete p;
  EXPECT_EQ(g_allocations.load(), 1);
}

TEST(RuntimeAlloc, NoAllocationInTenThousandCycles) {
  Fsa inner = fsaOf({S("Start", "Stop"), S("Go", "GoTo", {P("Goal_Location", "0, 10"), P("wander_gain", "0.3")})},
                    {R("Start", "Go", "Immediate"), R("Go", "Start", "MovedDistance", {P("Desired_distance", "3")})});
  State sub = S("Sub", "FSA");
  sub.sub_fsa.push_back(inner);
  Mission m = missionWith(fsaOf(
      {S("Start", "Wander"), S("Go", "GoTo", {P("Goal_Location", "5, 5")}), S("Seek", "MoveTo", {P("Objects", "Flags")}),
       S("Flee", "MoveAway", {P("Objects", "Rocks")}), S("Follow", "Follow"), S("Ahead", "MoveAhead", {P("desired_heading", "45")}),
       S("Pick", "PickUp", {P("Objects", "Mines")}), S("Drop", "PutInBasket"), sub},
      {R("Start", "Start", "Wait", {P("Delay", "4")}), R("Start", "Go", "MovedDistance", {P("Desired_distance", "0.3")}),
       R("Go", "Seek", "AtGoal", {P("Goal_Location", "5, 5"), P("Goal_Tolerance", "2")}),
       R("Go", "Seek", "NoProgress", {P("Goal_Location", "5, 5")}), R("Go", "Seek", "Wait", {P("Delay", "15")}),
       R("Seek", "Flee", "Near", {P("Objects", "Flags"), P("Distance", "0.5")}), R("Seek", "Flee", "Wait", {P("Delay", "10")}),
       R("Flee", "Follow", "AwayFrom", {P("Objects", "Rocks")}), R("Flee", "Follow", "UnDetect", {P("Objects", "Rocks")}),
       R("Follow", "Ahead", "Detect", {P("Objects", "Mines")}), R("Follow", "Ahead", "Wait", {P("Delay", "6")}),
       R("Ahead", "Pick", "Wait", {P("Delay", "5")}), R("Pick", "Drop", "FirstTime"), R("Drop", "Sub", "Immediate"),
       R("Sub", "Start", "Wait", {P("Delay", "12")}), R("Sub", "Start", "Never")}));
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(m, 0, prog, err)) << err.message;
  Executor ex;
  ex.init(prog);  // may allocate
  SensorFrame* frame = new SensorFrame();
  Command cmd;
  Pose pose{0, 0, 0};
  Pcg32 rng(3);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * (rng.next() / 4294967296.0); };
  std::uint64_t transitions_before = ex.log().total();
  int safe_stops = 0;
  bool visited[64] = {};

  g_allocations = 0;
  g_frees = 0;
  g_counting = true;
  for (int i = 1; i <= 10000; ++i) {
    *frame = frameAt(i, pose.x, pose.y, pose.heading_deg);
    frame->num_obstacles = static_cast<int>(rng.next() % 12);
    for (int k = 0; k < frame->num_obstacles; ++k) frame->obstacles[k] = Obstacle{Vec2(uni(-4, 4), uni(-4, 4)), uni(0, 0.5)};
    frame->num_objects = static_cast<int>(rng.next() % 5);
    for (int k = 0; k < frame->num_objects; ++k)
      frame->objects[k] = PerceivedObject{k, 1u << (rng.next() % 11), Vec2(uni(-3, 3), uni(-3, 3)), uni(0, 0.4), true};
    if (i % 997 == 0) frame->pose.x = std::nan("");  // bad data now and then
    ex.step(*frame, cmd);
    if (cmd.safe_stop) ++safe_stops;
    visited[ex.currentState(0)] = true;
    testing::integrate(pose, cmd.velocity, 1.0);
    if (std::fabs(pose.x) > 50 || std::fabs(pose.y) > 50) pose = Pose{0, 0, pose.heading_deg};
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(g_frees.load(), 0);
  EXPECT_EQ(safe_stops, 10);
  EXPECT_GT(ex.log().total() - transitions_before, 100u);  // the FSA really moved around
  for (int k = 0; k < 9; ++k) EXPECT_TRUE(visited[k]) << ex.program().states[static_cast<std::size_t>(k)].name;
  delete frame;
}

// Learning momentum and QLEARN: GoTo_LM's re-assessments and the Q-learner's queries and updates run
// every cycle inside step(), on the tables sized by compile().
TEST(RuntimeAlloc, NoAllocationWithLearningMomentumAndQLearn) {
  Coordinator c;
  c.kind = "QLEARN";
  auto member = [](const char* list, const char* index, const char* agent, std::vector<Parameter> ps) {
    CoordinatorMember m;
    m.list = list;
    m.index = index;
    m.agent = agent;
    m.parameters = std::move(ps);
    return m;
  };
  c.members.push_back(member("triggers", "T0", "AtGoal", {P("Goal_Location", "0, 0"), P("Goal_Tolerance", "1")}));
  c.members.push_back(member("triggers", "T1", "Wait", {P("Delay", "7")}));
  c.members.push_back(member("society", "A", "GoTo", {P("Goal_Location", "0, 0")}));
  c.members.push_back(member("society", "B", "GoTo_LM", {P("Goal_Location", "6, 3")}));
  c.members.push_back(member("society", "C", "Wander", {}));
  c.members.push_back(member("reinforcers", "R", "", {P("value", "-1000, 1, 2")}));
  c.parameters = {P("ActionTimeout", "15"), P("alpha", "0.3"), P("random", "0.2")};
  State learn = S("Learn", "QLEARN");
  learn.defined_in = "";
  learn.coordinator.push_back(c);
  Mission m = missionWith(fsaOf({S("Start", "GoTo_LM", {P("Goal_Location", "8, 0")}), learn},
                                {R("Start", "Learn", "Wait", {P("Delay", "40")}), R("Learn", "Start", "Wait", {P("Delay", "300")})}));
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(m, 0, prog, err)) << err.message;
  ASSERT_TRUE(prog.uses_lm);
  Executor ex;
  ExecutorConfig cfg;
  cfg.lm.strategy = LmStrategy::kSqueezing;
  ASSERT_TRUE(ex.init(prog, cfg));  // may allocate
  SensorFrame* frame = new SensorFrame();
  Command cmd;
  Pose pose{0, 0, 0};
  Pcg32 rng(8);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * (rng.next() / 4294967296.0); };
  g_allocations = 0;
  g_frees = 0;
  g_counting = true;
  for (int i = 1; i <= 10000; ++i) {
    *frame = frameAt(i, pose.x, pose.y, pose.heading_deg);
    frame->num_obstacles = static_cast<int>(rng.next() % 16);
    for (int k = 0; k < frame->num_obstacles; ++k) frame->obstacles[k] = Obstacle{Vec2(uni(-4, 4), uni(-4, 4)), uni(0, 0.8)};
    ex.step(*frame, cmd);
    testing::integrate(pose, cmd.velocity, 1.0);
    if (std::fabs(pose.x) > 50 || std::fabs(pose.y) > 50) pose = Pose{0, 0, pose.heading_deg};
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(g_frees.load(), 0);
  EXPECT_GT(ex.learningMomentum().updates, 500u);
  EXPECT_GT(ex.qLearner(0).updates, 50u);
  delete frame;
}

// CBR: features, two-stage selection, the switching tree, adaptation and learning (case creation up to
// the cap) run inside step() on storage sized by Executor::init.
TEST(RuntimeAlloc, NoAllocationWithCbr) {
  std::vector<CbrCase> lib(2);
  lib[0].id = 1;
  lib[1].id = 2;
  lib[1].features.spatial.density[0] = 0.7;
  lib[1].features.spatial.distance[0] = 1.5;
  lib[1].features.long_term = 0.1;
  Mission m = missionWith(fsaOf({S("Start", "GoTo_CBR", {P("Goal_Location", "30, 5")}),
                                 S("Out", "GoToOutdoor_CBR", {P("Goal_Location", "-20, 0")})},
                                {R("Start", "Out", "Wait", {P("Delay", "700")}), R("Out", "Start", "Wait", {P("Delay", "900")})}));
  CompileInputs in;
  in.cbr_cases = &lib;
  in.cbr.learn = true;
  Program prog;
  LoadError err;
  ASSERT_TRUE(compile(m, 0, in, prog, err)) << err.message;
  Executor ex;
  ASSERT_TRUE(ex.init(prog));  // may allocate
  SensorFrame* frame = new SensorFrame();
  Command cmd;
  Pose pose{0, 0, 0};
  Pcg32 rng(21);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * (rng.next() / 4294967296.0); };
  int switches = 0;
  g_allocations = 0;
  g_frees = 0;
  g_counting = true;
  for (int i = 1; i <= 10000; ++i) {
    *frame = frameAt(i, pose.x, pose.y, pose.heading_deg);
    frame->num_obstacles = static_cast<int>(rng.next() % 40);
    for (int k = 0; k < frame->num_obstacles; ++k) frame->obstacles[k] = Obstacle{Vec2(uni(-8, 8), uni(-8, 8)), uni(0, 0.8)};
    ex.step(*frame, cmd);
    if (ex.cbr().info().switched) ++switches;
    testing::integrate(pose, cmd.velocity, 1.0);
    if (std::fabs(pose.x) > 50 || std::fabs(pose.y) > 50) pose = Pose{0, 0, pose.heading_deg};
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(g_frees.load(), 0);
  EXPECT_GT(switches, 50);
  EXPECT_GT(ex.cbr().library().size(), 2u);  // learning created cases (within the reserved cap)
  EXPECT_LE(ex.cbr().library().size(), 10u);
  delete frame;
}

}  // namespace
}  // namespace mforge::runtime
