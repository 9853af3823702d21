// mforge's own JSON model format ("format": "mforge-pomdp", "version": 1; docs/formats/pomdp.md).
//
// The writer builds the text itself so numbers go through formatDouble (shortest round-trip,
// platform independent) and the layout is fixed: one line per matrix row, keys in a fixed order.
// The reader uses nlohmann::json; syntax errors carry line:col (converted from nlohmann's byte
// offset), structural errors carry a JSON path such as `transition[2][17]` in the message.
#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <unordered_set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mforge/support/json.hpp"

#include "io_detail.hpp"
#include "mforge/pomdp/io.hpp"
#include "mforge/support/format.hpp"

namespace mforge::pomdp {
namespace {

constexpr int kJsonVersion = 1;

void appendJsonString(std::string& out, const std::string& s) {
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20) out += fmt::format("\\u{:04x}", c);
        else out += static_cast<char>(c);
    }
  }
  out += '"';
}

// JSON has no inf/nan; a model holding one is invalid anyway, so write null and let the reader reject it.
// A negative zero is spelled "-0.0": nlohmann reads "-0" as the integer 0 and would lose the sign.
std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  if (v == 0.0 && std::signbit(v)) return "-0.0";
  return formatDouble(v);
}

void appendNames(std::string& out, const char* key, const std::vector<std::string>& names) {
  out += fmt::format("  \"{}\": [", key);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ", ";
    appendJsonString(out, names[i]);
  }
  out += "],\n";
}

// One action's matrix as [[row, col, value], ...], one line per non-empty row.
void appendMatrix(std::string& out, const SparseMatrix& m) {
  out += "    [";
  bool first_row = true;
  for (int r = 0; r < m.outerSize(); ++r) {
    bool any = false;
    for (SparseMatrix::InnerIterator it(m, r); it; ++it) {
      if (it.value() == 0.0) continue;
      if (!any) {
        out += first_row ? "\n      " : ",\n      ";
        first_row = false;
        any = true;
      } else {
        out += ", ";
      }
      out += fmt::format("[{}, {}, {}]", r, it.col(), jsonNumber(it.value()));
    }
  }
  out += first_row ? "]" : "\n    ]";
}

void appendMatrices(std::string& out, const char* key, const std::vector<SparseMatrix>& ms, bool last) {
  out += fmt::format("  \"{}\": [", key);
  for (std::size_t a = 0; a < ms.size(); ++a) {
    out += a == 0 ? "\n" : ",\n";
    appendMatrix(out, ms[a]);
  }
  out += ms.empty() ? "]" : "\n  ]";
  out += last ? "\n" : ",\n";
}

std::string ruleField(int v) { return v == kAny ? std::string("\"*\"") : std::to_string(v); }

// ----- reading -----

class JsonReader {
 public:
  JsonReader(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  Model run() {
    auto parsed = parseJsonDocument(text_, file_);
    if (!parsed) throw InputError{parsed.error()};
    const nlohmann::json& doc = *parsed;
    if (!doc.is_object()) fail("", "the top level must be an object");
    const auto& fmt_field = member(doc, "format", "");
    if (!fmt_field.is_string() || fmt_field.get<std::string>() != "mforge-pomdp") {
      fail("format", "expected \"mforge-pomdp\"");
    }
    const auto& version = member(doc, "version", "");
    if (!version.is_number_integer()) fail("version", "expected an integer");
    if (version.get<long long>() != kJsonVersion) {
      fail("version", fmt::format("version {} is not supported (this reader reads version {})",
                                  version.dump(), kJsonVersion));
    }
    Model m;
    const auto& discount = member(doc, "discount", "");
    if (!discount.is_number()) fail("discount", "expected a number");
    m.discount = discount.get<double>();
    m.discount_where = locationOfJsonPath(text_, "discount", file_);
    m.states = names(doc, "states", kMaxStates, true);
    m.actions = names(doc, "actions", kMaxActions, true);
    if (doc.contains("observations")) m.observations = names(doc, "observations", kMaxObservations, false);
    const int S = m.numStates(), A = m.numActions(), O = m.numObservations();
    if (static_cast<std::size_t>(S) * static_cast<std::size_t>(A) > kMaxStateActions) {
      fail("", fmt::format("{} states x {} actions exceed the limit of {}", S, A, kMaxStateActions));
    }
    const auto& b0 = member(doc, "initial_belief", "");
    if (!b0.is_array() || static_cast<int>(b0.size()) != S) {
      fail("initial_belief", fmt::format("expected an array of {} numbers", S));
    }
    m.initial_belief.resize(S);
    for (int s = 0; s < S; ++s) m.initial_belief[s] = num(b0[static_cast<std::size_t>(s)], fmt::format("initial_belief[{}]", s));
    for (int s = 0; s < S; ++s)
      if (!(m.initial_belief[s] >= -detail::kRowTolerance))
        fail(fmt::format("initial_belief[{}]", s), fmt::format("probability {} is negative", m.initial_belief[s]));
    if (std::abs(m.initial_belief.sum() - 1.0) > detail::kRowTolerance)
      fail("initial_belief", fmt::format("the start belief sums to {:.6g}, not 1", m.initial_belief.sum()));
    m.transition = matrices(doc, "transition", m, S);
    if (O > 0) {
      m.observation = matrices(doc, "observation", m, O);
    } else if (doc.contains("observation") && !(doc["observation"].is_array() && doc["observation"].empty())) {
      fail("observation", "observation matrices given for a model without observations");
    }
    std::vector<RewardRule> rules;
    if (doc.contains("reward_rules")) {
      const auto& rr = doc["reward_rules"];
      if (!rr.is_array()) fail("reward_rules", "expected an array of [action, state, next_state, observation, value]");
      rules.reserve(rr.size());
      for (std::size_t i = 0; i < rr.size(); ++i) {
        const std::string path = fmt::format("reward_rules[{}]", i);
        const auto& r = rr[i];
        if (!r.is_array() || r.size() != 5) fail(path, "expected [action, state, next_state, observation, value]");
        RewardRule rule;
        rule.action = ruleIndex(r[0], A, path + "[0]");
        rule.state = ruleIndex(r[1], S, path + "[1]");
        rule.next_state = ruleIndex(r[2], S, path + "[2]");
        rule.observation = ruleIndex(r[3], O, path + "[3]");
        rule.value = num(r[4], path + "[4]");
        rules.push_back(rule);
      }
    }
    m.full_reward = RewardFunction(std::move(rules), S, A);
    m.computeExpectedReward();
    auto v = m.validate();
    if (!v) {
      Error e = v.error();
      e.where = SourceLocation{file_, 0, 0};
      throw InputError{std::move(e)};
    }
    return m;
  }

 private:
  [[noreturn]] void fail(const std::string& path, std::string message) const {
    std::string msg = path.empty() ? std::move(message) : fmt::format("{}: {}", path, message);
    throw InputError{badInput(locationOfJsonPath(text_, path, file_), std::move(msg))};
  }

  const nlohmann::json& member(const nlohmann::json& obj, const char* key, const std::string& path) const {
    auto it = obj.find(key);
    if (it == obj.end()) fail(path, fmt::format("missing \"{}\"", key));
    return *it;
  }

  double num(const nlohmann::json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, "expected a number");
    return v.get<double>();
  }

  int index(const nlohmann::json& v, int bound, const std::string& path) const {
    if (!v.is_number_integer()) fail(path, "expected an integer index");
    long long i = v.get<long long>();
    if (i < 0 || i >= bound) fail(path, fmt::format("index {} is out of range [0, {})", i, bound));
    return static_cast<int>(i);
  }

  int ruleIndex(const nlohmann::json& v, int bound, const std::string& path) const {
    if (v.is_string() && v.get<std::string>() == "*") return kAny;
    return index(v, bound, path);
  }

  std::vector<std::string> names(const nlohmann::json& doc, const char* key, std::size_t limit, bool required) const {
    if (!doc.contains(key)) {
      if (required) fail("", fmt::format("missing \"{}\"", key));
      return {};
    }
    const auto& arr = doc[key];
    if (!arr.is_array()) fail(key, "expected an array of names");
    if (arr.size() > limit) fail(key, fmt::format("{} entries exceed the limit of {}", arr.size(), limit));
    std::vector<std::string> out;
    out.reserve(arr.size());
    std::unordered_set<std::string> seen;
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string path = fmt::format("{}[{}]", key, i);
      if (!arr[i].is_string()) fail(path, "expected a string");
      std::string name = arr[i].get<std::string>();
      // Names are looked up by policies and bindings and written into .POMDP and .pomdpx files as
      // single tokens: an empty, blank, wildcard or repeated name would be silently ambiguous.
      if (name.empty() || name == "*" || name == "-" ||
          std::any_of(name.begin(), name.end(), [](char c) { return static_cast<unsigned char>(c) <= ' '; })) {
        fail(path, fmt::format("\"{}\" is not a name (names are non-empty, without spaces, not \"*\" or \"-\")", name));
      }
      if (!seen.insert(name).second) fail(path, fmt::format("\"{}\" is listed twice", name));
      out.push_back(std::move(name));
    }
    return out;
  }

  // The per-action matrices of `key`; rows are m's states, and every row must be a distribution.
  std::vector<SparseMatrix> matrices(const nlohmann::json& doc, const char* key, const Model& m, int cols) const {
    const int A = m.numActions(), rows = m.numStates();
    const auto& arr = member(doc, key, "");
    if (!arr.is_array() || static_cast<int>(arr.size()) != A) fail(key, fmt::format("expected one matrix per action ({})", A));
    std::vector<SparseMatrix> out;
    out.reserve(static_cast<std::size_t>(A));
    for (int a = 0; a < A; ++a) {
      const std::string path = fmt::format("{}[{}]", key, a);
      const auto& entries = arr[static_cast<std::size_t>(a)];
      if (!entries.is_array()) fail(path, "expected an array of [row, column, value]");
      std::vector<std::tuple<int, int, double>> t;
      t.reserve(entries.size());
      // Each row's sum and its first entry, so that a row that is not a distribution points at itself.
      std::vector<double> row_sum(static_cast<std::size_t>(rows), 0.0);
      std::vector<std::size_t> row_first(static_cast<std::size_t>(rows), entries.size());
      for (std::size_t i = 0; i < entries.size(); ++i) {
        const std::string epath = fmt::format("{}[{}]", path, i);
        const auto& e = entries[i];
        if (!e.is_array() || e.size() != 3) fail(epath, "expected [row, column, value]");
        const int r = index(e[0], rows, epath + "[0]");
        const double v = num(e[2], epath + "[2]");
        if (!(v >= -detail::kRowTolerance && v <= 1.0 + detail::kRowTolerance))
          fail(epath + "[2]", fmt::format("probability {} is not in [0, 1]", v));
        t.emplace_back(r, index(e[1], cols, epath + "[1]"), v);
        row_sum[static_cast<std::size_t>(r)] += v;
        row_first[static_cast<std::size_t>(r)] = std::min(row_first[static_cast<std::size_t>(r)], i);
      }
      for (int r = 0; r < rows; ++r) {
        const std::size_t ri = static_cast<std::size_t>(r);
        if (std::abs(row_sum[ri] - 1.0) <= detail::kRowTolerance) continue;
        fail(row_first[ri] < entries.size() ? fmt::format("{}[{}]", path, row_first[ri]) : path,
             fmt::format("action '{}', state '{}': row sums to {:.6g}, not 1", m.actions[static_cast<std::size_t>(a)],
                         m.states[ri], row_sum[ri]));
      }
      std::stable_sort(t.begin(), t.end(), [](const auto& x, const auto& y) {
        return std::tie(std::get<0>(x), std::get<1>(x)) < std::tie(std::get<0>(y), std::get<1>(y));
      });
      detail::RowMajorBuilder b(rows, cols);
      int row = 0;
      for (std::size_t i = 0; i < t.size(); ++i) {
        auto [r, c, v] = t[i];
        if (i > 0 && std::get<0>(t[i - 1]) == r && std::get<1>(t[i - 1]) == c) {
          fail(path, fmt::format("entry ({}, {}) is given twice", r, c));
        }
        while (row < r) {
          b.endRow();
          ++row;
        }
        if (v != 0.0) b.add(c, v);
      }
      out.push_back(b.finish());
    }
    return out;
  }

  std::string_view text_;
  const std::string& file_;
};

}  // namespace

std::string writeModelJson(const Model& m) {
  std::string out;
  out += "{\n";
  out += "  \"format\": \"mforge-pomdp\",\n";
  out += fmt::format("  \"version\": {},\n", kJsonVersion);
  out += fmt::format("  \"discount\": {},\n", jsonNumber(m.discount));
  appendNames(out, "states", m.states);
  appendNames(out, "actions", m.actions);
  if (!m.isMdp()) appendNames(out, "observations", m.observations);
  out += "  \"initial_belief\": [";
  for (Eigen::Index s = 0; s < m.initial_belief.size(); ++s) {
    if (s > 0) out += ", ";
    out += jsonNumber(m.initial_belief[s]);
  }
  out += "],\n";
  appendMatrices(out, "transition", m.transition, false);
  if (!m.isMdp()) appendMatrices(out, "observation", m.observation, false);
  out += "  \"reward_rules\": [";
  const auto& rules = m.full_reward.rules();
  for (std::size_t i = 0; i < rules.size(); ++i) {
    const RewardRule& r = rules[i];
    out += i == 0 ? "\n    " : ",\n    ";
    out += fmt::format("[{}, {}, {}, {}, {}]", ruleField(r.action), ruleField(r.state), ruleField(r.next_state),
                       ruleField(r.observation), jsonNumber(r.value));
  }
  out += rules.empty() ? "]\n" : "\n  ]\n";
  out += "}\n";
  return out;
}

Expected<Model> readModelJson(std::string_view text, const std::string& filename, ReadNotes* notes) {
  (void)notes;
  return detail::catchInputErrors(filename, [&] { return JsonReader(text, filename).run(); });
}

}  // namespace mforge::pomdp
