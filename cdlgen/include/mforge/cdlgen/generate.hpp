// Policy graph -> MissionLab mission (`mforge cdlgen`; the mapping is documented in docs/cdlgen.md).
//
// generateMission turns a closed policy graph of a POMDP into one robot's FSA, using a binding
// (binding.hpp) that says which assemblage performs each action, which trigger says it has finished,
// and which trigger reports each observation:
//
//   Start --Immediate--> N<start>_<action>
//   N<k>_<action>  (runs the action's assemblage)  --completion--> N<k>_<action>_observe
//   N<k>_<action>_observe  --trigger(o)--> N<succ(k,o)>_<action'>   one rule per observation that can
//                                                                   occur there, `otherwise` last
//   an action that ends the mission: its node state has no rules (terminal), or --completion--> a
//   terminal N<k>_<action>_end state running the binding's final assemblage.
//
// When every observation that can occur at a node leads to the same successor (an action with one
// possible observation, like moving), the completion rule goes straight to that successor. A rule back
// to the same state re-enters it and restarts its action (MISSIONLAB §5).
//
// Reachability is that of runs: (node, state) pairs reachable from (start node, supp b0) with positive
// probability; an observation gets a rule only if some run sees it at that node, and nodes no run
// reaches are dropped. Successors of mission-ending actions are not followed.
//
// The binding is checked against the CDL library in use (assemblages, triggers and parameter names
// must exist; points and numbers must have the library default's shape; errors name the binding
// file's line:col and JSON pointer). The mission is written with writeCdl (cfgedit's layout) and
// re-parsed and lowered against the same library before it is returned. Deterministic: the same
// inputs give the same bytes.
#pragma once

#include <string>
#include <vector>

#include "mforge/cdlgen/binding.hpp"
#include "mforge/cdlgen/library.hpp"
#include "mforge/cdlgen/parser.hpp"
#include "mforge/pomdp/model.hpp"
#include "mforge/pomdp/policy_graph.hpp"
#include "mforge/runtime/mission.hpp"
#include "mforge/support/error.hpp"

namespace mforge::cdl {

struct GenerateOptions {
  LibraryOptions libraries;      // the CDL library to check against (default: mforge's own)
  std::string robot_name;        // overrides the binding's robot name; default "Robot1"
  std::string header_name;       // the file name shown in the header comment ("" = "mission")
  std::string mission_name = "NoName";  // name of the final configuration group (cfgedit's default)
};

struct GeneratedState {
  std::string name;
  int node = -1;               // policy-graph node, -1 for Start
  enum class Role { kStart, kNode, kObserve, kEnd } role = Role::kNode;
  bool terminal = false;       // no outgoing rules
};

struct GenerateResult {
  std::string cdl;                       // the mission text
  runtime::Mission mission;              // `cdl` lowered against GenerateOptions::libraries
  std::vector<std::string> libraries;    // library files it was checked against, in load order
  std::vector<Warning> warnings;         // the lowering's warnings about the mission
  std::vector<GeneratedState> states;    // in file order
  int rules = 0;
  std::vector<int> nodes;                // reachable policy-graph nodes, in state order
  std::vector<int> dropped_nodes;        // nodes no run reaches, ascending
  std::string start_state;               // the state Start's Immediate rule enters
};

Expected<GenerateResult> generateMission(const pomdp::Model& model, const pomdp::PolicyGraph& graph,
                                         const Binding& binding, const GenerateOptions& options = {});

// A CDL state name for a node and action: "N3_report_occupied" (characters other than letters,
// digits and '_' become '_').
std::string nodeStateName(int node, const std::string& action);

}  // namespace mforge::cdl
