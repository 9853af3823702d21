// mforge runtime emit: one robot of a CDL mission as a self-contained C++17 project that builds into a
// program speaking the line protocol (docs/emit.md, docs/formats/line-protocol.md).
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/rltrain/qtable_file.hpp"
#include "mforge/cdlgen/frontend.hpp"
#include "mforge/emit/emit.hpp"
#include "mforge/runtime/program.hpp"

namespace mforge::cli {
namespace {

struct EmitArgs {
  std::string mission;
  std::string out;
  std::string robot;
  std::vector<std::string> libs;
  std::string cases;  // GoTo_CBR's case library, as `mforge run --cases`
  std::string qtable;  // trained QLEARN tables to load after init, as `mforge run --qtable`
  bool cbr_learn = false;
  bool cbr_sqrt = false;
  bool json = false;
};

int runEmit(const EmitArgs& a) {
  auto loaded = loadMission(a.mission, a.libs);
  if (!loaded) return fail(loaded.error());
  const runtime::Mission& mission = loaded->mission;
  if (mission.robots.empty()) return fail(badInput({a.mission, 0, 0}, "the mission has no robot to emit"));

  // The robot: by the name `mforge run` uses for it, or the first of the mission's robot list.
  int index = 0;
  if (!a.robot.empty()) {
    index = -1;
    std::string names;
    for (int k = 0; k < static_cast<int>(mission.robots.size()); ++k) {
      std::string name = emit::robotName(mission, k);
      if (name == a.robot && index < 0) index = k;
      names += (k ? ", " : "") + name;
    }
    if (index < 0)
      return fail(badInput({a.mission, mission.where.line, mission.where.col},
                           fmt::format("the mission has no robot '{}' (robots: {})", a.robot, names)));
  }
  const runtime::Robot& robot = mission.robots[static_cast<std::size_t>(index)];
  // The CBR case library and settings are compiled into the program's tables, exactly as `mforge run`
  // compiles them for the simulated robot.
  runtime::CompileInputs inputs;
  inputs.cbr.learn = a.cbr_learn;
  inputs.cbr.sqrt_similarity = a.cbr_sqrt;
  auto cases = loadCaseLibraryFor(a.cases, a.mission, mission, inputs.cbr.features.num_regions);
  if (!cases) return fail(cases.error());
  if (*cases) {
    inputs.cbr_cases = &(*cases)->cases;
    inputs.cbr_case_names = &(*cases)->names;
  }
  runtime::Program program;
  runtime::LoadError err;
  if (!runtime::compile(mission, index, inputs, program, err))
    return fail(badInput({robot.where.file, robot.where.line, robot.where.col}, err.message));

  emit::EmitInfo info;
  info.mission_path = a.mission;
  info.robot_name = emit::robotName(mission, index);
  if (!a.qtable.empty()) {
    if (!std::filesystem::exists(a.qtable)) return fail(badInput({a.qtable, 0, 0}, "no such Q-table file"));
    auto tables = rltrain::readQTableFile(a.qtable);
    if (!tables) return fail(tables.error());
    for (const sim::QTable& t : *tables) {
      if (t.robot != info.robot_name) continue;
      const auto learners = static_cast<int>(program.qlearners.size());
      if (t.learner < 0 || t.learner >= learners)
        return fail(badInput({a.qtable, 0, 0}, fmt::format("Q-table for learner {}: robot '{}' has {} QLEARN coordinator(s)",
                                                           t.learner, info.robot_name, learners)));
      const runtime::QLearnEntry& q = program.qlearners[static_cast<std::size_t>(t.learner)];
      if (t.states != q.num_states || t.actions != q.num_actions)
        return fail(badInput({a.qtable, 0, 0}, fmt::format("Q-table for learner {} is {}x{}; the mission's is {}x{}",
                                                           t.learner, t.states, t.actions, q.num_states, q.num_actions)));
      info.qtables.push_back({t.learner, t.q, t.alpha, t.epsilon, t.runs});
    }
  }
  auto written = emit::writeProject(a.out, emit::emitProject(program, info));
  if (!written) return fail(written.error());

  if (a.json) {
    nlohmann::ordered_json j;
    j["mission"] = a.mission;
    j["dir"] = a.out;
    j["robot"] = info.robot_name;
    j["states"] = program.states.size();
    j["files"] = *written;
    printJson(j);
  } else {
    std::fprintf(stderr, "wrote %s: robot %s (%zu state(s)), %zu file(s); build with: make -C %s\n", a.out.c_str(),
                 info.robot_name.c_str(), program.states.size(), written->size(), a.out.c_str());
  }
  return kExitOk;
}

}  // namespace

void registerRuntimeCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto* tool = app.add_subcommand("runtime", "The robot runtime: emit a mission as a dependency-free C++17 program");
  tool->require_subcommand(1);
  auto a = std::make_shared<EmitArgs>();
  auto* c = tool->add_subcommand(
      "emit", "Write one robot of a mission as a self-contained C++17 project (make -C DIR builds DIR/mission)");
  c->add_option("MISSION", a->mission, "Mission .cdl")->required();
  c->add_option("-o,--out", a->out, "Output directory (created if needed)")->required();
  c->add_option("--robot", a->robot, "Robot to emit, by name (default: the first robot of the mission)");
  c->add_option("--lib", a->libs,
                "Directory of CDL libraries replacing the built-in library; repeatable. Default: $MFORGE_CDL_LIB if set.");
  c->add_option("--cases", a->cases,
                "CBR case library for GoTo_CBR (MissionLab .cases or mforge JSON), compiled into the program; "
                "default: cbr_behavioral_select.cases beside the mission");
  c->add_option("--qtable", a->qtable,
                "Trained QLEARN Q-table (docs/formats/qtable.md) the program loads at start, as mforge run --qtable");
  c->add_flag("--cbr-learn", a->cbr_learn, "CBR online learning on the robot (as mforge run --cbr-learn)");
  c->add_flag("--cbr-sqrt-similarity", a->cbr_sqrt, "CBR spatial similarity with the seed report's square root");
  c->add_flag("--json", a->json, "Print a JSON summary (dir, robot, files) on stdout");
  dispatcher.bind(c, [a] { return runEmit(*a); });
}

}  // namespace mforge::cli
