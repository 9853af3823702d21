// Explicit MDPs: conversion from pomdp::Model, validation, reading.
#include "mforge/rltrain/mdp.hpp"

#include <cmath>

#include <fmt/format.h>

#include "mforge/pomdp/io.hpp"

namespace mforge::rltrain {

namespace {

Error invalid(std::string message) { return Error{ErrorCode::kBadInput, std::move(message), {}}; }

// Re-anchors an error without a file at `path`.
Error at(Error e, const std::string& path) {
  if (e.where.file.empty()) e.where.file = path;
  return e;
}

}  // namespace

Expected<void> Mdp::validate(double tolerance) const {
  const int S = numStates();
  const int A = numActions();
  if (S == 0 || A == 0) return invalid(fmt::format("an MDP needs states and actions (has {} and {})", S, A));
  if (!(discount >= 0.0 && discount < 1.0)) {
    Error e = invalid(fmt::format("discount {}: value and policy iteration need a discount in [0, 1)", discount));
    e.where = discount_where;
    return e;
  }
  if (static_cast<int>(transition.size()) != A) {
    return invalid(fmt::format("{} transition matrices for {} actions", transition.size(), A));
  }
  if (reward.rows() != S || reward.cols() != A) {
    return invalid(fmt::format("reward table is {}x{}, expected {}x{}", reward.rows(), reward.cols(), S, A));
  }
  if (!reward.allFinite()) return invalid("a reward is not finite");
  for (int a = 0; a < A; ++a) {
    const SparseMatrix& T = transition[static_cast<std::size_t>(a)];
    if (T.rows() != S || T.cols() != S) {
      return invalid(fmt::format("T for action '{}' is {}x{}, expected {}x{}", actions[static_cast<std::size_t>(a)],
                                 T.rows(), T.cols(), S, S));
    }
    for (int s = 0; s < S; ++s) {
      double sum = 0.0;
      for (SparseMatrix::InnerIterator it(T, s); it; ++it) {
        if (!(it.value() >= 0.0 && it.value() <= 1.0)) {
          return invalid(fmt::format("T: action '{}', state '{}': probability {} is not in [0, 1]",
                                     actions[static_cast<std::size_t>(a)], states[static_cast<std::size_t>(s)],
                                     it.value()));
        }
        sum += it.value();
      }
      if (std::abs(sum - 1.0) > tolerance) {
        return invalid(fmt::format("T: action '{}', state '{}': row sums to {:.6g}, not 1",
                                   actions[static_cast<std::size_t>(a)], states[static_cast<std::size_t>(s)], sum));
      }
    }
  }
  if (start.size() != S) return invalid(fmt::format("start distribution has {} entries, expected {}", start.size(), S));
  if (!((start.array() >= 0.0).all() && std::abs(start.sum() - 1.0) <= tolerance)) {
    return invalid("the start distribution is not a probability distribution");
  }
  return {};
}

Mdp mdpFromModel(pomdp::Model model) {
  Mdp m;
  m.states = std::move(model.states);
  m.actions = std::move(model.actions);
  m.discount = model.discount;
  m.discount_where = model.discount_where;
  m.transition = std::move(model.transition);
  m.reward = std::move(model.reward);
  m.start = std::move(model.initial_belief);
  return m;
}

namespace {

Expected<Mdp> fromRead(Expected<pomdp::Model> model, const std::string& path, bool allow_pomdp) {
  if (!model) return at(model.error(), path);
  if (!model->isMdp() && !allow_pomdp) {
    return Error{ErrorCode::kBadInput,
                 fmt::format("the model declares {} observations: it is a POMDP, not an MDP", model->numObservations()),
                 SourceLocation{path, 0, 0}};
  }
  Mdp mdp = mdpFromModel(std::move(*model));
  if (auto v = mdp.validate(); !v) return at(v.error(), path);
  return mdp;
}

}  // namespace

Expected<Mdp> readMdpFile(const std::string& path, bool allow_pomdp, pomdp::ReadNotes* notes) {
  return fromRead(pomdp::readModelFile(path, notes), path, allow_pomdp);
}

Expected<Mdp> readMdpText(const std::string& text, const std::string& filename, bool allow_pomdp,
                          pomdp::ReadNotes* notes) {
  return fromRead(pomdp::readCassandra(text, filename, notes), filename, allow_pomdp);
}

}  // namespace mforge::rltrain
