// Policy artifacts: pomdp-solve's `.pg` and `.alpha` formats (so existing tools read ours and ours
// read theirs) and mforge's `policy.json` (names, start node, per-node values). Formats are
// documented in docs/formats/policy.md.
//
// Alignment, as pomdp-solve aligns them: `.pg` line k is node k (ids 0..N−1) and goes with `.alpha`
// vector k, the node's exact value vector over all states; a reader picks the start node by argmax
// b0·α when no start node is given.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "mforge/pomdp/model.hpp"
#include "mforge/pomdp/policy_graph.hpp"
#include "mforge/support/error.hpp"

namespace mforge::pomdp {

struct PolicyValues {
  Eigen::MatrixXd node_values;  // |N| × |S|, exact
  double graph_value = 0.0;     // b0 · V(start)
  double lower_bound = 0.0;     // solver bounds at b0 (NaN when unknown)
  double upper_bound = 0.0;
};

std::string writePg(const PolicyGraph& graph);
// Each vector: action index line, the values line, a blank line.
std::string writeAlpha(const std::vector<int>& actions, const Eigen::MatrixXd& vectors);
std::string writePolicyJson(const Model& model, const PolicyGraph& graph, const PolicyValues& values);

// Reads `.pg` text. Node ids must be 0..N−1 in order; `-` or `X` is a missing successor.
Expected<PolicyGraph> readPg(std::string_view text, const std::string& filename, const Model& model);
// Reads `.alpha` text into (actions, |K|×|S| vectors).
Expected<std::pair<std::vector<int>, Eigen::MatrixXd>> readAlpha(std::string_view text, const std::string& filename,
                                                                 const Model& model);
Expected<PolicyGraph> readPolicyJson(std::string_view text, const std::string& filename, const Model& model);

// Reads a policy from `path`: `*.json` as policy.json; `*.pg` as pomdp-solve's graph, taking the
// start node from the sibling `.alpha` (same prefix) by argmax b0·α when it exists, else node 0.
Expected<PolicyGraph> readPolicyFile(const std::string& path, const Model& model);

}  // namespace mforge::pomdp

namespace mforge::pomdp {
// Graphviz text of a policy graph: one box per node (id, action, value at b0 when known), one edge
// per successor labelled with the observations that lead there; the start node is bold.
std::string policyGraphDot(const Model& model, const PolicyGraph& graph, const Eigen::MatrixXd* node_values = nullptr);
}  // namespace mforge::pomdp
