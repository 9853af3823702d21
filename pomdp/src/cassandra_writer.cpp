// Writer for Cassandra's `.POMDP` format. Deterministic: formatDouble (shortest round-trip text) for
// every number, rows and entries in index order, reward rules in model order, so reading the output
// back gives an approxEqual model with tolerance 0.
//
// Names are written when every name of a kind is a valid Cassandra mnemonic (and not a keyword,
// and unique); names "0".."N-1" and names the format cannot carry are written as a count, which
// reads back as "0".."N-1".
#include <string>
#include <unordered_set>

#include <fmt/format.h>

#include "io_detail.hpp"
#include "mforge/pomdp/io.hpp"
#include "mforge/support/format.hpp"

namespace mforge::pomdp {
namespace {

bool writableAsNames(const std::vector<std::string>& names) {
  if (names.empty() || detail::isIndexNaming(names)) return false;
  std::unordered_set<std::string> seen;
  for (const auto& n : names) {
    if (!detail::isCassandraName(n) || detail::isCassandraKeyword(n)) return false;
    if (!seen.insert(n).second) return false;
  }
  return true;
}

class Writer {
 public:
  explicit Writer(const Model& m)
      : m_(m), state_names_(writableAsNames(m.states)), action_names_(writableAsNames(m.actions)),
        obs_names_(writableAsNames(m.observations)) {}

  std::string run() {
    out_ += "# Written by mforge (Cassandra .POMDP format).\n";
    out_ += fmt::format("discount: {}\n", formatDouble(m_.discount));
    out_ += "values: reward\n";
    declare("states", m_.states, state_names_);
    declare("actions", m_.actions, action_names_);
    if (!m_.isMdp()) declare("observations", m_.observations, obs_names_);
    out_ += "start:";
    for (Eigen::Index s = 0; s < m_.initial_belief.size(); ++s) {
      out_ += ' ';
      out_ += formatDouble(m_.initial_belief[s]);
    }
    out_ += "\n\n";
    for (int a = 0; a < m_.numActions() && a < static_cast<int>(m_.transition.size()); ++a) {
      writeMatrix("T", a, m_.transition[static_cast<std::size_t>(a)], [&](int c) { return state(c); });
    }
    for (int a = 0; a < m_.numActions() && a < static_cast<int>(m_.observation.size()); ++a) {
      writeMatrix("O", a, m_.observation[static_cast<std::size_t>(a)], [&](int c) { return observation(c); });
    }
    for (const RewardRule& r : m_.full_reward.rules()) {
      out_ += fmt::format("R: {} : {} : {} : {} {}\n", r.action == kAny ? "*" : action(r.action),
                          r.state == kAny ? "*" : state(r.state), r.next_state == kAny ? "*" : state(r.next_state),
                          r.observation == kAny ? "*" : observation(r.observation), formatDouble(r.value));
    }
    return std::move(out_);
  }

 private:
  void declare(const char* keyword, const std::vector<std::string>& names, bool as_names) {
    if (!as_names) {
      out_ += fmt::format("{}: {}\n", keyword, names.size());
      return;
    }
    out_ += fmt::format("{}:", keyword);
    std::size_t width = 0;
    for (const auto& n : names) {
      if (width > 100) {
        out_ += "\n ";
        width = 0;
      }
      out_ += ' ';
      out_ += n;
      width += n.size() + 1;
    }
    out_ += '\n';
  }

  std::string state(int s) const {
    return state_names_ ? m_.states[static_cast<std::size_t>(s)] : std::to_string(s);
  }
  std::string action(int a) const {
    return action_names_ ? m_.actions[static_cast<std::size_t>(a)] : std::to_string(a);
  }
  std::string observation(int o) const {
    return obs_names_ ? m_.observations[static_cast<std::size_t>(o)] : std::to_string(o);
  }

  // Sparse rows as one `X: a : r : c p` line per non-zero; rows denser than half as `X: a : r` + row.
  template <typename ColName>
  void writeMatrix(const char* which, int a, const SparseMatrix& mat, ColName&& col_name) {
    const std::string an = action(a);
    for (int r = 0; r < mat.outerSize(); ++r) {
      std::size_t nnz = 0;
      for (SparseMatrix::InnerIterator it(mat, r); it; ++it)
        if (it.value() != 0.0) ++nnz;
      if (nnz == 0) continue;
      if (2 * nnz > static_cast<std::size_t>(mat.cols())) {
        out_ += fmt::format("{}: {} : {}\n", which, an, state(r));
        std::vector<double> dense(static_cast<std::size_t>(mat.cols()), 0.0);
        for (SparseMatrix::InnerIterator it(mat, r); it; ++it) dense[static_cast<std::size_t>(it.col())] = it.value();
        for (std::size_t c = 0; c < dense.size(); ++c) {
          if (c > 0) out_ += ' ';
          out_ += formatDouble(dense[c]);
        }
        out_ += '\n';
        continue;
      }
      for (SparseMatrix::InnerIterator it(mat, r); it; ++it) {
        if (it.value() == 0.0) continue;
        out_ += fmt::format("{}: {} : {} : {} {}\n", which, an, state(r), col_name(static_cast<int>(it.col())),
                            formatDouble(it.value()));
      }
    }
  }

  const Model& m_;
  bool state_names_;
  bool action_names_;
  bool obs_names_;
  std::string out_;
};

}  // namespace

std::string writeCassandra(const Model& model) { return Writer(model).run(); }

}  // namespace mforge::pomdp
