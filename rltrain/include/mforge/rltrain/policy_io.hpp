// MDP policy files (docs/formats/mdp-policy.md): format "mforge-mdp-policy", version 1 — the
// solver's summary, then per state its action and value. Deterministic: same solution, same bytes.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "mforge/rltrain/mdp.hpp"
#include "mforge/rltrain/solve.hpp"

namespace mforge::rltrain {

inline constexpr const char* kMdpPolicyFormat = "mforge-mdp-policy";
inline constexpr int kMdpPolicyVersion = 1;

// The policy document; `algorithm` is "vi" or "pi", `model` the path it was solved from.
nlohmann::ordered_json policyJson(const Mdp& mdp, const MdpSolution& solution, const std::string& algorithm,
                                  const std::string& model);

// policyJson(...) as text, two-space indented, with a final newline.
std::string writePolicyJson(const Mdp& mdp, const MdpSolution& solution, const std::string& algorithm,
                            const std::string& model);

}  // namespace mforge::rltrain
