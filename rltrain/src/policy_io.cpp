// MDP policy files (docs/formats/mdp-policy.md).
#include "mforge/rltrain/policy_io.hpp"

namespace mforge::rltrain {

nlohmann::ordered_json policyJson(const Mdp& mdp, const MdpSolution& solution, const std::string& algorithm,
                                  const std::string& model) {
  nlohmann::ordered_json j;
  j["format"] = kMdpPolicyFormat;
  j["version"] = kMdpPolicyVersion;
  j["model"] = model;
  j["algorithm"] = algorithm;
  j["method"] = solution.method;
  j["states"] = mdp.numStates();
  j["actions"] = mdp.numActions();
  j["discount"] = mdp.discount;
  j["iterations"] = solution.iterations;
  j["residual"] = solution.residual;
  j["converged"] = solution.converged;
  j["start_value"] = solution.start_value;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int s = 0; s < mdp.numStates(); ++s) {
    const int a = solution.policy[static_cast<std::size_t>(s)];
    nlohmann::ordered_json row;
    row["state"] = mdp.states[static_cast<std::size_t>(s)];
    row["action"] = mdp.actions[static_cast<std::size_t>(a)];
    row["action_index"] = a;
    row["value"] = solution.values[s];
    rows.push_back(std::move(row));
  }
  j["policy"] = std::move(rows);
  return j;
}

std::string writePolicyJson(const Mdp& mdp, const MdpSolution& solution, const std::string& algorithm,
                            const std::string& model) {
  return policyJson(mdp, solution, algorithm, model).dump(2) + "\n";
}

}  // namespace mforge::rltrain
