// Policy graph -> mission generation (generate.hpp) and binding files (binding.hpp).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "mforge/cdlgen/binding.hpp"
#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/generate.hpp"
#include "mforge/pomdp/io.hpp"
#include "mforge/pomdp/policy_io.hpp"
#include "mforge/support/files.hpp"

namespace mforge::cdl {
namespace {

std::string example(const char* name) {
  return std::string(MFORGE_SOURCE_DIR) + "/examples/room_clearing/" + name;
}
std::string libDir() { return std::string(MFORGE_SHARED_DIR) + "/missionlab/lib"; }

const pomdp::Model& roomModel() {
  static const pomdp::Model model = [] {
    auto m = pomdp::readModelFile(example("room_clearing.POMDP"));
    EXPECT_TRUE(m.ok()) << (m ? "" : m.error().str());
    return m.value();
  }();
  return model;
}

// The example's binding text (tests edit copies of it).
std::string bindingText() {
  auto text = readFile(example("room_clearing.bind.json"));
  EXPECT_TRUE(text.ok());
  return text.value();
}

Expected<Binding> readB(const std::string& text) {
  return readBinding(text, "b.json", roomModel().actions, roomModel().observations);
}

// Replaces the first occurrence of `from` (which must exist) in `text`.
std::string edit(std::string text, const std::string& from, const std::string& to) {
  std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// actions: 0 listen, 1 approach, 2 enter, 3 report-occupied; observations: 0 quiet, 1 noise, 2 nothing.
// approach -> listen -> (quiet: enter, noise: report); node 4 (listen forever) is only reachable
// through `nothing` after listening, which no run sees.
pomdp::PolicyGraph handGraph() {
  pomdp::PolicyGraph g;
  g.nodes = {
      {1, {-1, -1, 1}},  // 0 approach
      {0, {2, 3, 4}},    // 1 listen
      {2, {-1, -1, 2}},  // 2 enter
      {3, {-1, -1, 3}},  // 3 report-occupied
      {0, {4, 4, 4}},    // 4 listen (unreachable)
  };
  g.start = 0;
  return g;
}

const runtime::Fsa& theFsa(const runtime::Mission& m) { return m.robots.at(0).outputs.at(0).controller.fsa.at(0); }

std::vector<const runtime::Rule*> rulesFrom(const runtime::Fsa& f, const std::string& state) {
  std::vector<const runtime::Rule*> out;
  for (const runtime::Rule& r : f.rules)
    if (r.from == state) out.push_back(&r);
  return out;
}

std::string param(const std::vector<runtime::Parameter>& ps, const std::string& name) {
  const runtime::Parameter* p = runtime::findParameter(ps, name);
  return p ? p->value.raw : "<absent>";
}

// ---- binding reader ----------------------------------------------------------------------------

TEST(BindingReader, ReadsTheExample) {
  auto b = readB(bindingText());
  ASSERT_TRUE(b.ok()) << b.error().str();
  EXPECT_EQ(b->arch, "AuRA.urban");
  EXPECT_EQ(b->robot_name, "RoomClearer");
  ASSERT_EQ(b->actions.size(), 4u);
  EXPECT_EQ(b->actions[0].behavior.name, "Stop");
  EXPECT_EQ(b->actions[0].completion.name, "Wait");
  ASSERT_EQ(b->actions[0].completion.parameters.size(), 1u);
  EXPECT_EQ(b->actions[0].completion.parameters[0].raw, "5");
  EXPECT_EQ(b->actions[1].behavior.parameters.at(0).raw, "20.0, 10.0");  // numbers as written
  EXPECT_TRUE(b->actions[2].ends_mission);
  EXPECT_EQ(b->actions[2].completion.name, "AtGoal");
  EXPECT_EQ(b->actions[2].final_state.name, "Stop");
  EXPECT_TRUE(b->actions[3].ends_mission);
  EXPECT_FALSE(b->actions[3].final_state.present());
  ASSERT_TRUE(b->observations[1].has_value());
  EXPECT_EQ(b->observations[1]->trigger.name, "DetectSound");
  EXPECT_TRUE(b->observations[0]->otherwise);
  EXPECT_FALSE(b->observations[2].has_value());
  EXPECT_EQ(b->drive.size(), 4u);
  const ObservationBinding* o = observationFor(b.value(), 0, 1);
  ASSERT_NE(o, nullptr);
  EXPECT_EQ(o->trigger.name, "DetectSound");
  EXPECT_EQ(observationFor(b.value(), 0, 2), nullptr);
}

struct BadBinding {
  const char* name;
  const char* from;
  const char* to;
  const char* where;    // expected "b.json:line:col" prefix
  const char* message;  // expected substring
};

class BindingErrors : public ::testing::TestWithParam<BadBinding> {};

TEST_P(BindingErrors, NameLineColumnAndPointer) {
  const BadBinding& c = GetParam();
  auto b = readB(edit(bindingText(), c.from, c.to));
  ASSERT_FALSE(b.ok()) << c.name;
  std::string msg = b.error().str();
  EXPECT_EQ(b.error().code, ErrorCode::kBadInput);
  EXPECT_EQ(msg.rfind(c.where, 0), 0u) << msg;
  EXPECT_NE(msg.find(c.message), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    All, BindingErrors,
    ::testing::Values(
        BadBinding{"UnknownAction", "\"enter\": {", "\"entre\": {", "b.json:20:5:",
                   "unknown action \"entre\" (the model's actions: listen, approach, enter, report-occupied) (at /actions/entre)"},
        BadBinding{"UnknownObservation", "\"noise\": {", "\"noises\": {", "b.json:32:5:",
                   "unknown observation \"noises\""},
        BadBinding{"MissingCompletion", "\"completion\": { \"trigger\": \"Wait\", \"parameters\": { \"Delay\": 5 } }",
                   "\"parameters\": {}", "b.json:11:15:",
                   "action \"listen\" needs a \"completion\" trigger"},
        BadBinding{"ObjectParameter", "\"Delay\": 5", "\"Delay\": {\"s\": 5}", "b.json:13:67:",
                   "parameter \"Delay\" must be a number, [x, y], a boolean, or a string, not an object "
                   "(at /actions/listen/completion/parameters/Delay)"},
        BadBinding{"NullParameter", "\"Delay\": 5", "\"Delay\": null", "b.json:13:67:", "not null"},
        BadBinding{"MixedArray", "[20.0, 10.0]", "[20.0, \"x\"]", "b.json:17:47:",
                   "must hold only numbers (at /actions/approach/parameters/Goal_Location/1)"},
        BadBinding{"EmptyArray", "[20.0, 10.0]", "[]", "b.json:17:40:", "empty array"},
        BadBinding{"BraceInString", "\"Volume_threshold\": 3.0", "\"Volume_threshold\": \"{3}\"", "b.json:32:78:",
                   "may not contain braces"},
        BadBinding{"UnknownKey", "0.5 } },\n      \"ends_mission\"", "0.5 } },\n      \"ends_misson\"",
                   "b.json:24:7:", "unknown key \"ends_misson\" (expected assemblage, parameters, completion, observe, ends_mission, observations) (at /actions/enter/ends_misson)"},
        BadBinding{"TypoKey", "\"assemblage\": \"Stop\",\n      \"completion\"", "\"assemblge\": \"Stop\",\n      \"completion\"",
                   "b.json:12:7:", "unknown key \"assemblge\""},
        BadBinding{"BadName", "\"assemblage\": \"GoTo\",\n      \"parameters\": { \"Goal_Location\": [20.0",
                   "\"assemblage\": \"Go To\",\n      \"parameters\": { \"Goal_Location\": [20.0", "b.json:16:21:",
                   "the assemblage \"Go To\" is not a CDL name"},
        BadBinding{"BadFormat", "\"mforge-binding\"", "\"mforge-bindings\"", "b.json:2:13:", "\"format\" must be"},
        BadBinding{"BadVersion", "\"version\": 1", "\"version\": 2", "b.json:3:14:", "unsupported binding version"},
        BadBinding{"DuplicateKey", "\"arch\": \"AuRA.urban\",", "\"arch\": \"AuRA.urban\", \"arch\": \"AuRA\",",
                   "b.json:5:25:", "duplicate key \"arch\""},
        BadBinding{"SyntaxError", "\"version\": 1,", "\"version\": 1,,", "b.json:3:16:", "expected a string key"},
        BadBinding{"NegativeVelocity", "\"max_vel\": 0.5", "\"max_vel\": -0.5", "b.json:7:25:",
                   "\"max_vel\" must not be negative"},
        BadBinding{"BadEndsMission", "\"ends_mission\": { \"assemblage\": \"Stop\" }", "\"ends_mission\": 1",
                   "b.json:24:23:", "\"ends_mission\" must be true, false"}),
    [](const ::testing::TestParamInfo<BadBinding>& p) { return std::string(p.param.name); });

TEST(BindingReader, MissingActionBinding) {
  std::string text = edit(bindingText(),
                          "},\n    \"report-occupied\": {\n      \"assemblage\": \"Stop\",\n      \"ends_mission\": true\n    }\n",
                          "}\n");
  auto b = readB(text);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().str().find("action \"report-occupied\" of the model has no binding (at /actions)"),
            std::string::npos)
      << b.error().str();
}

TEST(BindingReader, TruncatedFile) {
  std::string text = bindingText();
  auto b = readB(text.substr(0, text.size() / 2));
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().str().find("b.json:"), std::string::npos);
}

TEST(BindingReader, DeepNestingIsAnErrorNotACrash) {
  std::string text = std::string(100000, '[') + std::string(100000, ']');
  auto b = readB(text);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("nested deeper"), std::string::npos);
}

TEST(BindingReader, MissingFile) {
  auto b = readBindingFile("/nonexistent/b.json", roomModel().actions, roomModel().observations);
  ASSERT_FALSE(b.ok());
}

// ---- generation ---------------------------------------------------------------------------------

TEST(Generate, HandMadeGraph) {
  auto b = readB(bindingText());
  ASSERT_TRUE(b.ok()) << b.error().str();
  auto r = generateMission(roomModel(), handGraph(), b.value());
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_TRUE(r->warnings.empty());
  const runtime::Fsa& f = theFsa(r->mission);
  std::vector<std::string> names;
  for (const runtime::State& s : f.states) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"Start", "N0_approach", "N1_listen", "N1_listen_observe", "N2_enter",
                                             "N2_enter_end", "N3_report_occupied"}));
  EXPECT_EQ(r->nodes, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(r->dropped_nodes, (std::vector<int>{4}));
  EXPECT_EQ(r->start_state, "N0_approach");
  EXPECT_EQ(r->mission.robots.at(0).name, "RoomClearer");
  EXPECT_EQ(r->mission.arch, "AuRA.urban");

  // Start -> start node via Immediate.
  auto start = rulesFrom(f, "Start");
  ASSERT_EQ(start.size(), 1u);
  EXPECT_EQ(start[0]->trigger, "Immediate");
  EXPECT_EQ(start[0]->to, "N0_approach");
  // approach has one possible observation: its completion goes straight to the successor, and
  // AtGoal's Goal_Location follows the GoTo's.
  auto approach = rulesFrom(f, "N0_approach");
  ASSERT_EQ(approach.size(), 1u);
  EXPECT_EQ(approach[0]->trigger, "AtGoal");
  EXPECT_EQ(approach[0]->to, "N1_listen");
  EXPECT_EQ(param(approach[0]->parameters, "Goal_Location"), "20.0, 10.0");
  EXPECT_EQ(param(approach[0]->parameters, "Goal_Tolerance"), "0.5");
  EXPECT_EQ(param(f.findState("N0_approach")->parameters, "Goal_Location"), "20.0, 10.0");
  // listen: completion -> observe state -> one rule per observation a run can see, otherwise last.
  auto listen = rulesFrom(f, "N1_listen");
  ASSERT_EQ(listen.size(), 1u);
  EXPECT_EQ(listen[0]->trigger, "Wait");
  EXPECT_EQ(listen[0]->to, "N1_listen_observe");
  EXPECT_EQ(param(listen[0]->parameters, "Delay"), "5");
  auto observe = rulesFrom(f, "N1_listen_observe");
  ASSERT_EQ(observe.size(), 2u);  // no rule for `nothing`: listening never hears it before the end
  EXPECT_EQ(observe[0]->trigger, "DetectSound");
  EXPECT_EQ(observe[0]->to, "N3_report_occupied");
  EXPECT_EQ(observe[0]->label, "noise");
  EXPECT_EQ(observe[1]->trigger, "Immediate");
  EXPECT_EQ(observe[1]->to, "N2_enter");
  EXPECT_EQ(f.findState("N1_listen_observe")->assemblage, "Stop");
  // Ending actions: report-occupied's node state is terminal; enter drives into the room, then a
  // terminal Stop state.
  EXPECT_TRUE(rulesFrom(f, "N3_report_occupied").empty());
  auto enter = rulesFrom(f, "N2_enter");
  ASSERT_EQ(enter.size(), 1u);
  EXPECT_EQ(enter[0]->trigger, "AtGoal");
  EXPECT_EQ(enter[0]->to, "N2_enter_end");
  EXPECT_EQ(param(enter[0]->parameters, "Goal_Location"), "26.0, 10.0");
  EXPECT_EQ(f.findState("N2_enter_end")->assemblage, "Stop");
  EXPECT_TRUE(rulesFrom(f, "N2_enter_end").empty());
  EXPECT_EQ(f.findState("N2_enter")->assemblage, "GoTo");
  EXPECT_EQ(param(f.findState("N2_enter")->parameters, "Goal_Location"), "26.0, 10.0");
  EXPECT_EQ(r->rules, 6);
  int terminal = 0;
  for (const GeneratedState& s : r->states) terminal += s.terminal;
  EXPECT_EQ(terminal, 2);
  // Every state has a label (MissionLab's code generator needs one).
  for (const runtime::State& s : f.states) EXPECT_FALSE(s.label.empty()) << s.name;
  // Drive settings.
  EXPECT_EQ(r->mission.robots[0].outputs[0].drive.max_vel, 0.5);
  EXPECT_EQ(r->mission.robots[0].outputs[0].drive.base_vel, 0.3);
  EXPECT_EQ(r->mission.robots[0].outputs[0].drive.bp_base_vel, 0.3);
}

TEST(Generate, SelfLoopReentersTheNodeState) {
  auto b = readB(bindingText());
  ASSERT_TRUE(b.ok());
  pomdp::PolicyGraph g = handGraph();
  g.nodes[1].successor = {2, 1, 4};  // noise: listen again
  auto r = generateMission(roomModel(), g, b.value());
  ASSERT_TRUE(r.ok()) << r.error().str();
  auto observe = rulesFrom(theFsa(r->mission), "N1_listen_observe");
  ASSERT_EQ(observe.size(), 2u);
  EXPECT_EQ(observe[0]->to, "N1_listen");
  EXPECT_EQ(observe[1]->to, "N2_enter");
  EXPECT_EQ(r->dropped_nodes, (std::vector<int>{3, 4}));
}

TEST(Generate, SameSuccessorForEveryObservationSkipsTheObserveState) {
  auto b = readB(bindingText());
  ASSERT_TRUE(b.ok());
  pomdp::PolicyGraph g = handGraph();
  g.nodes[1].successor = {2, 2, 2};
  auto r = generateMission(roomModel(), g, b.value());
  ASSERT_TRUE(r.ok()) << r.error().str();
  const runtime::Fsa& f = theFsa(r->mission);
  EXPECT_EQ(f.findState("N1_listen_observe"), nullptr);
  auto listen = rulesFrom(f, "N1_listen");
  ASSERT_EQ(listen.size(), 1u);
  EXPECT_EQ(listen[0]->to, "N2_enter");
}

TEST(Generate, EndingActionWithoutAFinalStateIsTerminal) {
  std::string text = edit(bindingText(),
                          "\"completion\": { \"trigger\": \"AtGoal\", \"parameters\": { \"Goal_Tolerance\": 0.5 } },\n"
                          "      \"ends_mission\": { \"assemblage\": \"Stop\" }",
                          "\"ends_mission\": true");
  auto b = readB(text);
  ASSERT_TRUE(b.ok()) << b.error().str();
  auto r = generateMission(roomModel(), handGraph(), b.value());
  ASSERT_TRUE(r.ok()) << r.error().str();
  const runtime::Fsa& f = theFsa(r->mission);
  EXPECT_TRUE(rulesFrom(f, "N2_enter").empty());
  EXPECT_EQ(f.findState("N2_enter_end"), nullptr);
  EXPECT_EQ(r->rules, 5);
}

TEST(BindingReader, FinalStateNeedsACompletionTrigger) {
  std::string text = edit(bindingText(),
                          "\"completion\": { \"trigger\": \"AtGoal\", \"parameters\": { \"Goal_Tolerance\": 0.5 } },\n"
                          "      \"ends_mission\": { \"assemblage\": \"Stop\" }",
                          "\"ends_mission\": { \"assemblage\": \"Stop\" }");
  auto b = readB(text);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().str().find("b.json:23:23: error: action \"enter\" ends the mission in a final state, so it needs "
                                 "a \"completion\" trigger"),
            std::string::npos)
      << b.error().str();
}

TEST(Generate, RobotNameOption) {
  auto b = readB(bindingText());
  ASSERT_TRUE(b.ok());
  GenerateOptions o;
  o.robot_name = "Scout";
  auto r = generateMission(roomModel(), handGraph(), b.value(), o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->mission.robots[0].name, "Scout");
  o.robot_name = "my robot";
  auto bad = generateMission(roomModel(), handGraph(), b.value(), o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::kUsage);
}

TEST(Generate, Deterministic) {
  auto b = readB(bindingText());
  ASSERT_TRUE(b.ok());
  auto one = generateMission(roomModel(), handGraph(), b.value());
  auto two = generateMission(roomModel(), handGraph(), b.value());
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->cdl, two->cdl);
}

TEST(Generate, LowersWithMissionLabsLibraries) {
  if (!std::filesystem::is_directory(libDir())) GTEST_SKIP() << "no MissionLab libraries at " << libDir();
  auto b = readB(bindingText());
  ASSERT_TRUE(b.ok());
  GenerateOptions o;
  o.libraries.dirs = {libDir()};
  auto theirs = generateMission(roomModel(), handGraph(), b.value(), o);
  ASSERT_TRUE(theirs.ok()) << theirs.error().str();
  EXPECT_TRUE(theirs->warnings.empty());
  EXPECT_EQ(theirs->libraries.back(), libDir() + "/agents.AuRA.urban");
  auto ours = generateMission(roomModel(), handGraph(), b.value());
  ASSERT_TRUE(ours.ok());
  EXPECT_EQ(ours->cdl, theirs->cdl);  // same text, whichever library checked it
  // And each library accepts the text generated against the other.
  auto cross = loadMissionText(ours->cdl, "m.cdl", LibraryOptions{{libDir()}});
  ASSERT_TRUE(cross.ok()) << cross.error().str();
  EXPECT_EQ(theFsa(cross->mission).states.size(), 7u);
}

struct BadGeneration {
  const char* name;
  const char* from;
  const char* to;
  const char* where;
  const char* message;
};

class GenerateErrors : public ::testing::TestWithParam<BadGeneration> {};

TEST_P(GenerateErrors, PointIntoTheBindingFile) {
  const BadGeneration& c = GetParam();
  auto b = readB(edit(bindingText(), c.from, c.to));
  ASSERT_TRUE(b.ok()) << b.error().str();
  auto r = generateMission(roomModel(), handGraph(), b.value());
  ASSERT_FALSE(r.ok()) << c.name;
  std::string msg = r.error().str();
  EXPECT_EQ(r.error().code, ErrorCode::kBadInput);
  EXPECT_EQ(msg.rfind(c.where, 0), 0u) << msg;
  EXPECT_NE(msg.find(c.message), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    All, GenerateErrors,
    ::testing::Values(
        BadGeneration{"UnknownAssemblage", "\"assemblage\": \"GoTo\"", "\"assemblage\": \"GoThere\"", "b.json:16:21:",
                      "assemblage 'GoThere' is not defined by mforge's built-in library under bindArch AuRA.urban "
                      "(at /actions/approach/assemblage)"},
        BadGeneration{"UnknownTrigger", "\"trigger\": \"Wait\"", "\"trigger\": \"Wiat\"", "b.json:13:34:",
                      "trigger 'Wiat' is not defined"},
        BadGeneration{"UnknownParameter", "\"Delay\": 5", "\"Dealy\": 5", "b.json:13:67:",
                      "trigger 'Wait' has no parameter 'Dealy' (its parameters: Delay)"},
        BadGeneration{"PointExpected", "[20.0, 10.0]", "20", "b.json:17:40:",
                      "parameter 'Goal_Location' of GoTo is a point ({1.0, 1.0} by default), not a number ({20})"},
        BadGeneration{"NumberExpected", "\"Delay\": 5", "\"Delay\": [5, 6]", "b.json:13:67:",
                      "parameter 'Delay' of Wait is a number"},
        BadGeneration{"ObservationUnbound", "\"quiet\": { \"trigger\": \"Immediate\", \"otherwise\": true }",
                      "\"nothing\": { \"trigger\": \"Immediate\" }", "b.json:11:15:",  // the listen action's object
                      "observation 'quiet' has no trigger, but a run can see it after action 'listen' (policy node 1)"},
        BadGeneration{"TwoOtherwise", "\"Volume_threshold\": 3.0 } }", "\"Volume_threshold\": 3.0 }, \"otherwise\": true }",
                      "b.json:", "are both \"otherwise\""},
        // Line 6: `  "robot": { "name": "RoomClearer", "class": "MRV2" },`, the class value at column 46.
        BadGeneration{"UnknownRobotClass", "\"class\": \"MRV2\"", "\"class\": \"MRVe5\"", "b.json:6:46:",
                      "robot class 'MRVe5' is not defined by mforge's built-in library under bindArch AuRA.urban "
                      "(at /robot/class)"},
        BadGeneration{"UnknownArch", "\"arch\": \"AuRA.urban\"", "\"arch\": \"Subsumption\"", "b.json",
                      "unknown architecture 'Subsumption'"}),
    [](const ::testing::TestParamInfo<BadGeneration>& p) { return std::string(p.param.name); });

TEST(Generate, PerActionObservationOverride) {
  std::string text = edit(bindingText(), "\"completion\": { \"trigger\": \"Wait\", \"parameters\": { \"Delay\": 5 } }",
                          "\"completion\": { \"trigger\": \"Wait\", \"parameters\": { \"Delay\": 5 } },\n"
                          "      \"observe\": { \"assemblage\": \"Wander\" },\n"
                          "      \"observations\": { \"noise\": { \"trigger\": \"DetectSound\", \"parameters\": "
                          "{ \"Volume_threshold\": 1.5 } } }");
  auto b = readB(text);
  ASSERT_TRUE(b.ok()) << b.error().str();
  auto r = generateMission(roomModel(), handGraph(), b.value());
  ASSERT_TRUE(r.ok()) << r.error().str();
  const runtime::Fsa& f = theFsa(r->mission);
  EXPECT_EQ(f.findState("N1_listen_observe")->assemblage, "Wander");
  auto observe = rulesFrom(f, "N1_listen_observe");
  ASSERT_EQ(observe.size(), 2u);
  EXPECT_EQ(param(observe[0]->parameters, "Volume_threshold"), "1.5");
}

TEST(Generate, RejectsAnOpenGraph) {
  auto b = readB(bindingText());
  ASSERT_TRUE(b.ok());
  pomdp::PolicyGraph g = handGraph();
  g.nodes[1].successor = {2, -1, 4};
  auto r = generateMission(roomModel(), g, b.value());
  ASSERT_FALSE(r.ok());
}

// ---- the committed example ---------------------------------------------------------------------

TEST(Generate, ExampleRegeneratesToTheCommittedFile) {
  auto policy = pomdp::readPolicyFile(example("room_clearing.policy.json"), roomModel());
  ASSERT_TRUE(policy.ok()) << policy.error().str();
  auto b = readBindingFile(example("room_clearing.bind.json"), roomModel().actions, roomModel().observations);
  ASSERT_TRUE(b.ok()) << b.error().str();
  GenerateOptions o;
  o.header_name = "room_clearing.cdl";
  auto r = generateMission(roomModel(), policy.value(), b.value(), o);
  ASSERT_TRUE(r.ok()) << r.error().str();
  auto committed = readFile(example("room_clearing.cdl"));
  ASSERT_TRUE(committed.ok()) << committed.error().str();
  EXPECT_EQ(r->cdl, committed.value())
      << "regenerate with: build/mforge cdlgen --pomdp examples/room_clearing/room_clearing.POMDP "
         "--policy examples/room_clearing/room_clearing.policy.json --bind examples/room_clearing/room_clearing.bind.json "
         "-o examples/room_clearing/room_clearing.cdl";
  // The committed file lowers with both libraries.
  auto ours = loadMissionFile(example("room_clearing.cdl"));
  ASSERT_TRUE(ours.ok()) << ours.error().str();
  if (std::filesystem::is_directory(libDir())) {
    auto theirs = loadMissionFile(example("room_clearing.cdl"), LibraryOptions{{libDir()}});
    ASSERT_TRUE(theirs.ok()) << theirs.error().str();
  }
}

TEST(Generate, PgAndPolicyJsonGiveTheSameMission) {
  auto b = readB(bindingText());
  ASSERT_TRUE(b.ok());
  auto json = pomdp::readPolicyFile(example("room_clearing.policy.json"), roomModel());
  ASSERT_TRUE(json.ok()) << json.error().str();
  // pomdp-solve's .pg alone (no .alpha): the start node defaults to node 0, which is the start here.
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "mforge_generate_test";
  std::filesystem::create_directories(dir);
  std::string pg = (dir / "rc.pg").string();
  std::filesystem::remove(dir / "rc.alpha");
  ASSERT_TRUE(writeFileAtomic(pg, pomdp::writePg(json.value())).ok());
  auto from_pg = pomdp::readPolicyFile(pg, roomModel());
  ASSERT_TRUE(from_pg.ok()) << from_pg.error().str();
  ASSERT_EQ(json->start, 0);
  auto r1 = generateMission(roomModel(), json.value(), b.value());
  auto r2 = generateMission(roomModel(), from_pg.value(), b.value());
  ASSERT_TRUE(r1.ok() && r2.ok());
  EXPECT_EQ(r1->cdl, r2->cdl);
  std::filesystem::remove_all(dir);
}

TEST(Generate, NodeStateNames) {
  EXPECT_EQ(nodeStateName(3, "report-occupied"), "N3_report_occupied");
  EXPECT_EQ(nodeStateName(12, "a.b c"), "N12_a_b_c");
}

}  // namespace
}  // namespace mforge::cdl
