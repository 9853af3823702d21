// mforge cdlgen: a POMDP, its policy graph (policy.json, or pomdp-solve's .pg + .alpha) and a binding
// file -> a MissionLab CDL mission (docs/cdlgen.md; binding format: docs/formats/binding.md).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mforge/cdlgen/binding.hpp"
#include "mforge/cdlgen/generate.hpp"
#include "mforge/pomdp/io.hpp"
#include "mforge/pomdp/policy_graph.hpp"
#include "mforge/pomdp/policy_io.hpp"

namespace mforge::cli {
namespace {

struct CdlgenArgs {
  std::string pomdp;
  std::string policy;
  std::string bind;
  std::string out;
  std::vector<std::string> libs;
  std::string robot;
  bool json = false;
};

int runCdlgen(const CdlgenArgs& a) {
  auto model = pomdp::readModelFile(a.pomdp);
  if (!model) return fail(model.error());
  auto graph = pomdp::readPolicyFile(a.policy, model.value());
  if (!graph) return fail(graph.error());
  // A graph that is not closed is the policy file's fault: name it (checkClosed knows no file).
  if (auto closed = pomdp::checkClosed(model.value(), graph.value()); !closed) {
    Error e = closed.error();
    if (e.where.file.empty()) e.where = SourceLocation{a.policy, 0, 0};
    return fail(e);
  }
  auto binding = cdl::readBindingFile(a.bind, model->actions, model->observations);
  if (!binding) return fail(binding.error());

  cdl::GenerateOptions options;
  options.libraries = cdlLibraries(a.libs);
  options.robot_name = a.robot;
  options.header_name = std::filesystem::path(a.out).filename().string();
  auto result = cdl::generateMission(model.value(), graph.value(), binding.value(), options);
  if (!result) return fail(result.error());
  for (const cdl::Warning& w : result->warnings) std::fprintf(stderr, "%s\n", w.str().c_str());

  std::vector<std::string> inputs{a.pomdp, a.policy, a.bind};
  if (std::filesystem::path(a.policy).extension() == ".pg") {
    std::filesystem::path alpha = a.policy;
    alpha.replace_extension(".alpha");
    inputs.push_back(alpha.string());
  }
  auto written = writeArtifact(a.out, result->cdl, inputs);
  if (!written) return fail(written.error());

  int observe = 0, terminal = 0;
  for (const cdl::GeneratedState& s : result->states) {
    observe += s.role == cdl::GeneratedState::Role::kObserve;
    terminal += s.terminal;
  }
  const runtime::Robot& robot = result->mission.robots.at(0);
  if (a.json) {
    nlohmann::ordered_json j;
    j["output"] = a.out;
    j["arch"] = result->mission.arch;
    j["robot"] = robot.name;
    j["libraries"] = result->libraries;
    j["states"] = result->states.size();
    j["rules"] = result->rules;
    j["observe_states"] = observe;
    j["terminal_states"] = terminal;
    j["nodes"] = result->nodes.size();
    j["nodes_total"] = graph->size();
    j["start_node"] = graph->start;
    j["start_state"] = result->start_state;
    j["node_ids"] = result->nodes;
    j["dropped_nodes"] = result->dropped_nodes;
    nlohmann::ordered_json states = nlohmann::ordered_json::array();
    for (const cdl::GeneratedState& s : result->states) {
      nlohmann::ordered_json sj;
      sj["name"] = s.name;
      sj["node"] = s.node;
      sj["role"] = s.role == cdl::GeneratedState::Role::kStart     ? "start"
                   : s.role == cdl::GeneratedState::Role::kNode    ? "node"
                   : s.role == cdl::GeneratedState::Role::kObserve ? "observe"
                                                                   : "end";
      sj["terminal"] = s.terminal;
      states.push_back(sj);
    }
    j["state_list"] = states;
    j["warnings"] = result->warnings.size();
    printJson(j);
    return kExitOk;
  }
  std::fprintf(stderr, "wrote %s: %zu state(s), %d rule(s) from %zu of %d policy-graph node(s) (start node %d -> %s)\n",
               a.out.c_str(), result->states.size(), result->rules, result->nodes.size(), graph->size(),
               graph->start, result->start_state.c_str());
  if (!result->dropped_nodes.empty()) {
    std::string list;
    for (int n : result->dropped_nodes) list += (list.empty() ? "" : ", ") + std::to_string(n);
    std::fprintf(stderr, "  dropped node(s) no run reaches: %s\n", list.c_str());
  }
  return kExitOk;
}

}  // namespace

void registerCdlgenCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto args = std::make_shared<CdlgenArgs>();
  CLI::App* cmd = app.add_subcommand(
      "cdlgen", "Turn a policy graph into a MissionLab CDL mission, using a binding file (docs/cdlgen.md)");
  cmd->add_option("--pomdp", args->pomdp, "POMDP model (.POMDP, .pomdpx or JSON)")->required();
  cmd->add_option("--policy", args->policy,
                  "Policy graph: PREFIX.policy.json, or pomdp-solve's X.pg (start node from X.alpha when present)")
      ->required();
  cmd->add_option("--bind", args->bind, "Binding file (JSON, docs/formats/binding.md)")->required();
  cmd->add_option("-o,--output", args->out, "Mission file to write (.cdl)")->required();
  cmd->add_option("--lib", args->libs,
                  "Directory of CDL libraries to check the mission against (replaces the built-in library; "
                  "repeatable). Default: $MFORGE_CDL_LIB if set.");
  cmd->add_option("--robot", args->robot, "Robot name (default: the binding's robot.name, else Robot1)");
  cmd->add_flag("--json", args->json, "Print one JSON summary object on stdout");
  dispatcher.bind(cmd, [args] { return runCdlgen(*args); });
}

}  // namespace mforge::cli
