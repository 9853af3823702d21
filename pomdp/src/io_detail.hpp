// Helpers shared by the model readers and writers (private to pomdp/src): number syntax, name
// syntax, building Eigen row-major matrices from per-row lists without a dense intermediate, and
// the entry-point wrapper that turns a thrown InputError into an Error value.
#pragma once

#include <charconv>
#include <cstdint>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mforge/pomdp/model.hpp"
#include "mforge/support/error.hpp"

namespace mforge::pomdp::detail {

// How far a probability may leave [0, 1], and a row's sum 1, in what the readers accept (the
// tolerance they pass to Model::validate).
constexpr double kRowTolerance = 1e-5;

// Cassandra's number syntax: [+-]? digits+ ('.' digits*)? ([eE] [+-]? digits+)? -- so `5`, `5.`,
// `0.5`, `1e-3`, but not `.5` or `5e`. Returns false when `token` is not such a number.
inline bool parseCassandraNumber(std::string_view token, double& out) {
  std::size_t i = 0;
  const std::size_t n = token.size();
  if (i < n && (token[i] == '+' || token[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < n && token[i] >= '0' && token[i] <= '9') ++i, ++digits;
  if (digits == 0) return false;
  if (i < n && token[i] == '.') {
    ++i;
    while (i < n && token[i] >= '0' && token[i] <= '9') ++i;
  }
  if (i < n && (token[i] == 'e' || token[i] == 'E')) {
    ++i;
    if (i < n && (token[i] == '+' || token[i] == '-')) ++i;
    std::size_t exp_digits = 0;
    while (i < n && token[i] >= '0' && token[i] <= '9') ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  if (i != n) return false;
  // from_chars rejects a leading '+'.
  std::string_view body = token[0] == '+' ? token.substr(1) : token;
  auto [ptr, ec] = std::from_chars(body.data(), body.data() + body.size(), out);
  return ec == std::errc() && ptr == body.data() + body.size();
}

// A general decimal number as XML files write them (also `.5`, `+1`, `inf` rejected).
inline bool parseXmlNumber(std::string_view token, double& out) {
  if (token.empty()) return false;
  std::string_view body = token[0] == '+' ? token.substr(1) : token;
  if (body.empty() || !((body[0] >= '0' && body[0] <= '9') || body[0] == '.' || body[0] == '-')) return false;
  auto [ptr, ec] = std::from_chars(body.data(), body.data() + body.size(), out, std::chars_format::general);
  return ec == std::errc() && ptr == body.data() + body.size();
}

// Cassandra mnemonic: a letter, then letters, digits, '-' and '_'.
inline bool isCassandraName(std::string_view s) {
  if (s.empty()) return false;
  auto letter = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); };
  if (!letter(s[0])) return false;
  for (char c : s)
    if (!(letter(c) || (c >= '0' && c <= '9') || c == '-' || c == '_')) return false;
  return true;
}

// Words the Cassandra lexer reserves; they cannot be used as names.
inline bool isCassandraKeyword(std::string_view t) {
  static constexpr std::string_view kWords[] = {"discount", "values",  "states",  "actions", "observations",
                                                "start",    "include", "exclude", "uniform", "identity",
                                                "reset",    "reward",  "cost",    "T",       "O",
                                                "R"};
  for (auto w : kWords)
    if (t == w) return true;
  return false;
}

// True when names are exactly "0", "1", ..., "n-1": a model declared by count.
inline bool isIndexNaming(const std::vector<std::string>& names) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] != std::to_string(i)) return false;
  return true;
}

inline std::vector<std::string> indexNames(int n) {
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) names.push_back(std::to_string(i));
  return names;
}

// Fills a row-major sparse matrix row by row (columns ascending within a row) through Eigen's
// low-level append API: no dense intermediate, no triplet sort, no final copy.
class RowMajorBuilder {
 public:
  RowMajorBuilder(int rows, int cols, std::size_t expected_nonzeros = 0) : m_(rows, cols) {
    m_.reserve(static_cast<Eigen::Index>(expected_nonzeros));
    if (rows > 0) m_.startVec(0);
  }
  void add(int col, double value) { m_.insertBack(row_, col) = value; }
  void endRow() {
    ++row_;
    if (row_ < m_.outerSize()) m_.startVec(row_);
  }
  SparseMatrix finish() {
    while (row_ < m_.outerSize()) endRow();
    m_.finalize();
    return std::move(m_);
  }

 private:
  SparseMatrix m_;
  int row_ = 0;
};

// Runs a reader body that may throw InputError and returns its result as an Expected value; a
// bad_alloc (a model too large for this machine despite the size checks) becomes an error too.
template <typename Fn>
Expected<Model> catchInputErrors(const std::string& filename, Fn&& body) {
  try {
    return body();
  } catch (const InputError& e) {
    return e.error;
  } catch (const std::bad_alloc&) {
    return Error{ErrorCode::kBadInput, "model too large: out of memory while reading it", SourceLocation{filename, 0, 0}};
  } catch (const std::length_error&) {
    return Error{ErrorCode::kBadInput, "model too large while reading it", SourceLocation{filename, 0, 0}};
  }
}

}  // namespace mforge::pomdp::detail
