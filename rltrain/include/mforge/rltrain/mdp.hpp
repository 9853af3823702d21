// An explicit, finite, discounted MDP: sparse transitions per action, the expected reward R(s,a),
// a discount and a start distribution. Read from Cassandra `.POMDP`-format files without an
// `observations:` line (pomdp's reader: every grammar form, file:line:col errors), or taken from a
// POMDP as its underlying fully observable MDP. docs/rltrain.md.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "mforge/pomdp/io.hpp"
#include "mforge/pomdp/model.hpp"
#include "mforge/support/error.hpp"

namespace mforge::rltrain {

using Vector = Eigen::VectorXd;
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

struct Mdp {
  std::vector<std::string> states;
  std::vector<std::string> actions;
  double discount = 0.95;
  SourceLocation discount_where;  // where a file declared it (pomdp::Model::discount_where)
  // transition[a](s, s') = T(s, a, s'); every row sums to 1.
  std::vector<SparseMatrix> transition;
  // reward(s, a): expected immediate reward of taking a in s.
  Eigen::MatrixXd reward;
  // Start distribution over states (sums to 1): what "the value of the start" averages over.
  Vector start;

  int numStates() const { return static_cast<int>(states.size()); }
  int numActions() const { return static_cast<int>(actions.size()); }

  // Dimensions, rows that sum to 1 (± tolerance) with entries in [0, 1], finite rewards, a start
  // distribution, and a discount in [0, 1) (value and policy iteration here need γ < 1).
  Expected<void> validate(double tolerance = 1e-5) const;
};

// The MDP of `model` (its states, actions, T, R(s,a), discount and start belief). For a POMDP this
// is the underlying fully observable MDP: observations are dropped.
Mdp mdpFromModel(pomdp::Model model);

// Reads an MDP file (Cassandra format, or any format pomdp::readModelFile reads). A model with
// observations is refused unless `allow_pomdp`, in which case its underlying MDP is returned.
// Errors carry the file and, for syntax errors, line:col; warnings go to `notes`.
Expected<Mdp> readMdpFile(const std::string& path, bool allow_pomdp = false, pomdp::ReadNotes* notes = nullptr);

// The same from text already in memory (Cassandra format); `filename` names it in errors.
Expected<Mdp> readMdpText(const std::string& text, const std::string& filename, bool allow_pomdp = false,
                          pomdp::ReadNotes* notes = nullptr);

}  // namespace mforge::rltrain
