// Reader for Cassandra's `.POMDP` format: the complete grammar of ALGORITHMS.md §5 (pomdp-solve's
// parser.y plus the quirks of the public collection).
//
// Two passes over the text: a lexer that splits it into whitespace-separated tokens (':' is a token
// of its own, '#' starts a comment) with their line:col, then a recursive-descent parser. T and O
// are kept as one sorted sparse list per (action, row) while parsing, so "the last specification
// wins" is a plain overwrite (a 0 erases) and nothing |S|x|S| is ever allocated; each row also
// remembers the statement that last touched it, so a row that does not sum to 1 is reported at
// that statement.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "io_detail.hpp"
#include "mforge/pomdp/io.hpp"

namespace mforge::pomdp {
namespace {

using detail::kRowTolerance;
// Upper bound on stored T and O entries while parsing (16 bytes each): a `T: * : * : * 0.5` in a
// huge model is reported instead of exhausting memory.
constexpr std::size_t kMaxStoredEntries = std::size_t{200'000'000};

struct Token {
  std::string_view text;  // empty at end of input
  int line = 0;
  int col = 0;
};

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

std::vector<Token> lex(std::string_view text) {
  std::vector<Token> tokens;
  tokens.reserve(text.size() / 4 + 16);
  int line = 1, col = 1;
  std::size_t i = 0;
  const std::size_t n = text.size();
  while (i < n) {
    char c = text[i];
    if (c == '\n') {
      ++line;
      col = 1;
      ++i;
    } else if (isSpace(c)) {
      ++col;
      ++i;
    } else if (c == '#') {
      while (i < n && text[i] != '\n') ++i, ++col;
    } else if (c == ':') {
      tokens.push_back({text.substr(i, 1), line, col});
      ++i;
      ++col;
    } else {
      std::size_t start = i;
      int start_col = col;
      while (i < n && !isSpace(text[i]) && text[i] != ':' && text[i] != '#') ++i, ++col;
      tokens.push_back({text.substr(start, i - start), line, start_col});
    }
  }
  tokens.push_back({std::string_view(), line, col});
  return tokens;
}

bool looksNumeric(std::string_view t) {
  return !t.empty() && ((t[0] >= '0' && t[0] <= '9') || t[0] == '-' || t[0] == '+' || t[0] == '.');
}

bool isAllDigits(std::string_view t) {
  if (t.empty()) return false;
  for (char c : t)
    if (c < '0' || c > '9') return false;
  return true;
}

bool isKeyword(std::string_view t) { return detail::isCassandraKeyword(t); }

// One sparse row: (column, value) pairs sorted by column, no zeros stored.
using Row = std::vector<std::pair<int, double>>;

// Per-(action, row) sparse storage for T (rows = states, cols = states) or O (cols = observations).
class RowTable {
 public:
  RowTable() = default;
  RowTable(int actions, int rows, int cols)
      : rows_per_action_(rows), cols_(cols),
        rows_(static_cast<std::size_t>(actions) * static_cast<std::size_t>(rows)),
        where_(rows_.size(), {0, 0}) {}

  Row& row(int a, int s) { return rows_[index(a, s)]; }
  std::pair<int, int>& where(int a, int s) { return where_[index(a, s)]; }

  void set(int a, int s, int col, double p) {
    Row& r = row(a, s);
    auto it = std::lower_bound(r.begin(), r.end(), col, [](const auto& e, int c) { return e.first < c; });
    if (it != r.end() && it->first == col) {
      if (p == 0.0) {
        r.erase(it);
        --stored_;
      } else {
        it->second = p;
      }
    } else if (p != 0.0) {
      r.insert(it, {col, p});
      ++stored_;
    }
  }

  // Replaces a whole row with `values` (length cols_), dropping zeros.
  void assign(int a, int s, const std::vector<double>& values) {
    Row& r = row(a, s);
    stored_ -= r.size();
    r.clear();
    for (int c = 0; c < cols_; ++c)
      if (values[static_cast<std::size_t>(c)] != 0.0) r.emplace_back(c, values[static_cast<std::size_t>(c)]);
    stored_ += r.size();
  }

  void fill(int a, int s, double p) {
    Row& r = row(a, s);
    stored_ -= r.size();
    r.clear();
    if (p != 0.0) {
      r.reserve(static_cast<std::size_t>(cols_));
      for (int c = 0; c < cols_; ++c) r.emplace_back(c, p);
    }
    stored_ += r.size();
  }

  void assignSparse(int a, int s, const Row& values) {
    Row& r = row(a, s);
    stored_ -= r.size();
    r = values;
    stored_ += r.size();
  }

  std::size_t stored() const { return stored_; }

  // Moves action a's rows into an Eigen matrix and frees them.
  SparseMatrix take(int a) {
    detail::RowMajorBuilder b(rows_per_action_, cols_);
    for (int s = 0; s < rows_per_action_; ++s) {
      Row& r = row(a, s);
      for (const auto& [c, v] : r) b.add(c, v);
      b.endRow();
      Row().swap(r);
    }
    return b.finish();
  }

 private:
  std::size_t index(int a, int s) const {
    return static_cast<std::size_t>(a) * static_cast<std::size_t>(rows_per_action_) + static_cast<std::size_t>(s);
  }
  int rows_per_action_ = 0;
  int cols_ = 0;
  std::vector<Row> rows_;
  std::vector<std::pair<int, int>> where_;  // (line, col) of the last statement touching the row
  std::size_t stored_ = 0;
};

enum class Kind { kState, kAction, kObservation };

const char* kindName(Kind k) {
  switch (k) {
    case Kind::kState: return "state";
    case Kind::kAction: return "action";
    case Kind::kObservation: return "observation";
  }
  return "?";
}

struct NameSet {
  int count = 0;
  bool by_count = false;  // declared as `states: N`
  std::vector<std::string> names;
  std::unordered_map<std::string_view, int> index;  // keys view the source text
  Token declared;              // the `states:` keyword
  std::vector<Token> name_at;  // where each name is declared (empty when by_count)
  // Where element i was declared: its name, or the keyword of a counted set.
  const Token& where(int i) const { return by_count ? declared : name_at[static_cast<std::size_t>(i)]; }
};

class CassandraParser {
 public:
  CassandraParser(std::string_view text, const std::string& filename, ReadNotes* notes)
      : tokens_(lex(text)), file_(filename), notes_(notes) {}

  Model run() {
    parsePreamble();
    allocate();
    parseStart();
    parseSpecifications();
    return finish();
  }

 private:
  // ----- token access -----
  const Token& peek(std::size_t k = 0) const {
    std::size_t i = std::min(pos_ + k, tokens_.size() - 1);
    return tokens_[i];
  }
  const Token& next() {
    const Token& t = tokens_[pos_];
    if (pos_ + 1 < tokens_.size()) ++pos_;
    return t;
  }
  bool atEnd() const { return tokens_[pos_].text.empty(); }

  SourceLocation loc(const Token& t) const { return SourceLocation{file_, t.line, t.col}; }
  [[noreturn]] void fail(const Token& t, std::string message) const {
    throw InputError{badInput(loc(t), std::move(message))};
  }
  static std::string describe(const Token& t) {
    return t.text.empty() ? std::string("end of input") : fmt::format("'{}'", t.text);
  }

  void expectColon(const Token& after) {
    const Token& t = peek();
    if (t.text != ":") fail(t, fmt::format("expected ':' after '{}', got {}", after.text, describe(t)));
    next();
  }

  bool isPreambleKeyword(std::string_view t) const {
    return t == "discount" || t == "values" || t == "states" || t == "actions" || t == "observations";
  }

  // True when the token at offset k starts a statement (a keyword followed by its ':').
  bool statementStartsAt(std::size_t k) const {
    std::string_view t = peek(k).text;
    std::string_view after = peek(k + 1).text;
    if (t == "start") return after == ":" || after == "include" || after == "exclude";
    if (isPreambleKeyword(t) || t == "T" || t == "O" || t == "R") return after == ":";
    return false;
  }

  // ----- numbers -----
  double number(const Token& t, const char* what) const {
    if (t.text.empty()) fail(t, fmt::format("unexpected end of input, expected {}", what));
    double v = 0.0;
    if (!detail::parseCassandraNumber(t.text, v)) {
      if (!t.text.empty() && t.text[0] == '.') {
        fail(t, fmt::format("bad number '{}': a digit is required before the decimal point", t.text));
      }
      if (looksNumeric(t.text)) fail(t, fmt::format("bad number '{}'", t.text));
      fail(t, fmt::format("expected {}, got {}", what, describe(t)));
    }
    if (!std::isfinite(v)) fail(t, fmt::format("number '{}' is out of range", t.text));
    return v;
  }

  double probability(const Token& t) const {
    double p = number(t, "a probability");
    if (t.text[0] == '-' && p != 0.0) fail(t, fmt::format("negative probability {}", t.text));
    if (t.text[0] == '-' || t.text[0] == '+') fail(t, fmt::format("probability '{}' must be unsigned", t.text));
    if (p > 1.0 + kRowTolerance) fail(t, fmt::format("probability {} is greater than 1", t.text));
    return p;
  }

  // ----- preamble -----
  void parsePreamble() {
    while (!atEnd() && isPreambleKeyword(peek().text)) {
      const Token kw = next();
      expectColon(kw);
      if (kw.text == "discount") {
        if (seen_discount_) fail(kw, "duplicate 'discount:'");
        seen_discount_ = true;
        const Token& t = next();
        discount_ = number(t, "the discount factor");
        discount_where_ = loc(t);
        if (!(discount_ >= 0.0 && discount_ <= 1.0)) fail(t, fmt::format("discount {} is not in [0, 1]", t.text));
      } else if (kw.text == "values") {
        if (seen_values_) fail(kw, "duplicate 'values:'");
        seen_values_ = true;
        const Token& t = next();
        if (t.text == "reward" || t.text == "cost") {
          cost_ = t.text == "cost";
        } else if (t.text == "rewards" || t.text == "costs") {
          cost_ = t.text == "costs";
          warn(t, fmt::format("'values: {}' read as 'values: {}'", t.text, cost_ ? "cost" : "reward"));
        } else {
          fail(t, fmt::format("expected 'reward' or 'cost' after 'values:', got {}", describe(t)));
        }
      } else {
        Kind k = kw.text == "states" ? Kind::kState : kw.text == "actions" ? Kind::kAction : Kind::kObservation;
        NameSet& set = names(k);
        bool& seen = k == Kind::kState ? seen_states_ : k == Kind::kAction ? seen_actions_ : seen_observations_;
        if (seen) fail(kw, fmt::format("duplicate '{}:'", kw.text));
        seen = true;
        parseNameSet(kw, k, set);
      }
    }
    const Token& here = peek();
    if (!seen_discount_) fail(here, "missing 'discount:' in the preamble");
    if (!seen_states_) fail(here, "missing 'states:' in the preamble");
    if (!seen_actions_) fail(here, "missing 'actions:' in the preamble");
    if (!seen_values_) warn(here, "no 'values:' in the preamble; reading values as rewards");
    const std::size_t sa = static_cast<std::size_t>(states_.count) * static_cast<std::size_t>(actions_.count);
    if (sa > kMaxStateActions) {
      fail(here, fmt::format("{} states x {} actions exceed the limit of {} state-action pairs", states_.count,
                             actions_.count, kMaxStateActions));
    }
  }

  void parseNameSet(const Token& kw, Kind k, NameSet& set) {
    const std::size_t limit = k == Kind::kState    ? kMaxStates
                              : k == Kind::kAction ? kMaxActions
                                                   : kMaxObservations;
    set.declared = kw;
    const Token& first = peek();
    if (first.text.empty()) fail(first, fmt::format("unexpected end of input after '{}:'", kw.text));
    if (isAllDigits(first.text)) {
      next();
      std::uint64_t n = 0;
      auto [ptr, ec] = std::from_chars(first.text.data(), first.text.data() + first.text.size(), n);
      if (ec != std::errc() || n > limit) {
        fail(first, fmt::format("{} {}s exceed the limit of {}", first.text, kindName(k), limit));
      }
      if (n == 0) fail(first, fmt::format("'{}: 0': at least one {} is needed", kw.text, kindName(k)));
      set.count = static_cast<int>(n);
      set.by_count = true;
      return;
    }
    if (looksNumeric(first.text)) fail(first, fmt::format("expected a count or names after '{}:', got {}", kw.text, describe(first)));
    while (!atEnd() && !statementStartsAt(0)) {
      const Token& t = next();
      if (!detail::isCassandraName(t.text) || isKeyword(t.text)) {
        fail(t, fmt::format("'{}' is not a valid {} name (a letter, then letters, digits, '-' or '_'; not a keyword)",
                            t.text, kindName(k)));
      }
      if (set.names.size() >= limit) fail(t, fmt::format("more than {} {}s", limit, kindName(k)));
      auto [it, inserted] = set.index.emplace(t.text, static_cast<int>(set.names.size()));
      if (!inserted) fail(t, fmt::format("duplicate {} name '{}'", kindName(k), t.text));
      set.names.emplace_back(t.text);
      set.name_at.push_back(t);
    }
    if (set.names.empty()) fail(peek(), fmt::format("expected a count or names after '{}:', got {}", kw.text, describe(peek())));
    set.count = static_cast<int>(set.names.size());
  }

  NameSet& names(Kind k) {
    return k == Kind::kState ? states_ : k == Kind::kAction ? actions_ : observations_;
  }
  const NameSet& names(Kind k) const {
    return k == Kind::kState ? states_ : k == Kind::kAction ? actions_ : observations_;
  }

  void warn(const Token& t, std::string message) {
    if (notes_ != nullptr) notes_->warnings.push_back(badInput(loc(t), std::move(message)));
  }

  void allocate() {
    S_ = states_.count;
    A_ = actions_.count;
    O_ = observations_.count;
    T_ = RowTable(A_, S_, S_);
    if (O_ > 0) O_table_ = RowTable(A_, S_, O_);
    start_.assign(static_cast<std::size_t>(S_), 1.0 / S_);
    scratch_.assign(static_cast<std::size_t>(std::max(S_, O_)), 0.0);
  }

  // ----- references: name, index or '*' -----
  int ref(Kind k) {
    const Token& t = next();
    if (t.text == "*") return kAny;
    return concreteRef(t, k);
  }

  int concreteRef(const Token& t, Kind k) const {
    const NameSet& set = names(k);
    if (t.text.empty()) fail(t, fmt::format("unexpected end of input, expected {} {}", k == Kind::kAction ? "an" : "a", kindName(k)));
    if (k == Kind::kObservation && set.count == 0) {
      fail(t, fmt::format("{} names an observation, but the model has no 'observations:'", describe(t)));
    }
    if (isAllDigits(t.text)) {
      std::uint64_t n = 0;
      auto [ptr, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), n);
      if (ec != std::errc() || n >= static_cast<std::uint64_t>(set.count)) {
        fail(t, fmt::format("{} index {} is out of range (there are {} {}s)", kindName(k), t.text, set.count,
                            kindName(k)));
      }
      return static_cast<int>(n);
    }
    if (detail::isCassandraName(t.text) && !isKeyword(t.text)) {
      auto it = set.index.find(t.text);
      if (it == set.index.end()) fail(t, fmt::format("undefined {} '{}'", kindName(k), t.text));
      return it->second;
    }
    fail(t, fmt::format("expected {} {} (name, index or '*'), got {}", k == Kind::kAction ? "an" : "a", kindName(k),
                        describe(t)));
  }

  // ----- start belief -----
  void parseStart() {
    if (peek().text != "start") return;
    const Token kw = next();
    start_token_ = kw;
    has_start_ = true;
    if (peek().text == "include" || peek().text == "exclude") {
      const Token mode = next();
      expectColon(mode);
      std::vector<char> listed(static_cast<std::size_t>(S_), 0);
      int n = 0;
      while (!atEnd() && !statementStartsAt(0)) {
        const Token& t = next();
        if (t.text == "*") {
          std::fill(listed.begin(), listed.end(), 1);
          continue;
        }
        listed[static_cast<std::size_t>(concreteRef(t, Kind::kState))] = 1;
        ++n;
      }
      if (n == 0 && std::find(listed.begin(), listed.end(), 1) == listed.end()) {
        fail(peek(), fmt::format("'start {}:' needs at least one state", mode.text));
      }
      const bool include = mode.text == "include";
      int k = 0;
      for (char c : listed) k += (c != 0) == include ? 1 : 0;
      if (k == 0) fail(mode, "'start exclude:' excludes every state");
      for (int s = 0; s < S_; ++s) start_[static_cast<std::size_t>(s)] = ((listed[static_cast<std::size_t>(s)] != 0) == include) ? 1.0 / k : 0.0;
      return;
    }
    expectColon(kw);
    const Token& t = peek();
    if (t.text == "uniform") {
      next();
      return;
    }
    if (t.text.empty() || statementStartsAt(0)) fail(t, fmt::format("expected the start belief after 'start:', got {}", describe(t)));
    if (!looksNumeric(t.text)) {
      const int s = concreteRef(next(), Kind::kState);
      std::fill(start_.begin(), start_.end(), 0.0);
      start_[static_cast<std::size_t>(s)] = 1.0;
      return;
    }
    std::vector<Token> numbers;
    while (!atEnd() && looksNumeric(peek().text)) numbers.push_back(next());
    if (static_cast<int>(numbers.size()) == S_) {
      double sum = 0.0;
      for (int s = 0; s < S_; ++s) {
        start_[static_cast<std::size_t>(s)] = probability(numbers[static_cast<std::size_t>(s)]);
        sum += start_[static_cast<std::size_t>(s)];
      }
      if (std::abs(sum - 1.0) > kRowTolerance) fail(kw, fmt::format("start belief sums to {:.6g}, not 1", sum));
      return;
    }
    // A lone integer in a multi-state model is a state index (ALGORITHMS §5 pitfalls).
    if (numbers.size() == 1 && isAllDigits(numbers[0].text)) {
      const int s = concreteRef(numbers[0], Kind::kState);
      std::fill(start_.begin(), start_.end(), 0.0);
      start_[static_cast<std::size_t>(s)] = 1.0;
      return;
    }
    const Token& at = numbers.size() > static_cast<std::size_t>(S_) ? numbers[static_cast<std::size_t>(S_)] : peek();
    fail(at, fmt::format("start vector has {} entries, expected {} (one per state)", numbers.size(), S_));
  }

  // ----- T, O, R -----
  void parseSpecifications() {
    while (!atEnd()) {
      const Token stmt = next();
      if ((stmt.text == "T" || stmt.text == "O" || stmt.text == "R") && peek().text == ":") {
        next();
        if (stmt.text == "T") parseTransition(stmt);
        else if (stmt.text == "O") parseObservation(stmt);
        else parseReward(stmt);
        continue;
      }
      if (stmt.text == "start") {
        fail(stmt, has_start_ ? "duplicate 'start' statement (only one is allowed)"
                              : "'start' must come right after the preamble, before any T:, O: or R:");
      }
      if (isPreambleKeyword(stmt.text)) {
        bool seen = stmt.text == "discount" ? seen_discount_ : stmt.text == "values" ? seen_values_
                    : stmt.text == "states" ? seen_states_ : stmt.text == "actions" ? seen_actions_ : seen_observations_;
        fail(stmt, seen ? fmt::format("duplicate '{}:'", stmt.text)
                        : fmt::format("'{}:' must be in the preamble, before 'start' and any T:, O: or R:", stmt.text));
      }
      if (looksNumeric(stmt.text)) {
        fail(stmt, fmt::format("unexpected number {}: too many entries in the previous specification?", describe(stmt)));
      }
      fail(stmt, fmt::format("expected 'T:', 'O:' or 'R:', got {}", describe(stmt)));
    }
  }

  // Reads n probabilities (or signed numbers for rewards) into scratch_.
  void readNumbers(int n, bool probabilities, const Token& stmt, const char* what) {
    for (int i = 0; i < n; ++i) {
      const Token& t = peek();
      if (t.text.empty() || !looksNumeric(t.text)) {
        fail(t, fmt::format("{} at {}:{} needs {} numbers, got {} before {}", what, stmt.line, stmt.col, n, i,
                            describe(t)));
      }
      next();
      scratch_[static_cast<std::size_t>(i)] = probabilities ? probability(t) : number(t, "a number");
    }
  }

  void expectNoMoreNumbers(int n, const Token& stmt, const char* what) {
    const Token& t = peek();
    if (looksNumeric(t.text)) {
      fail(t, fmt::format("too many numbers: {} at {}:{} needs {}", what, stmt.line, stmt.col, n));
    }
  }

  template <typename Fn>
  void forEach(int ref_value, int count, Fn&& fn) {
    if (ref_value == kAny) {
      for (int i = 0; i < count; ++i) fn(i);
    } else {
      fn(ref_value);
    }
  }

  void guardDense(const RowTable& table, std::size_t extra, const Token& stmt) const {
    if (table.stored() + extra > kMaxStoredEntries) {
      fail(stmt, fmt::format("this specification would store more than {} non-zero probabilities", kMaxStoredEntries));
    }
  }

  void touch(RowTable& table, int a, int s, const Token& stmt) { table.where(a, s) = {stmt.line, stmt.col}; }

  void parseTransition(const Token& stmt) {
    const int a = ref(Kind::kAction);
    const std::size_t nA = a == kAny ? static_cast<std::size_t>(A_) : 1;
    if (peek().text == ":") {
      next();
      const int s = ref(Kind::kState);
      const std::size_t nS = s == kAny ? static_cast<std::size_t>(S_) : 1;
      if (peek().text == ":") {
        next();
        const int s2 = ref(Kind::kState);
        const double p = probability(next());
        if (s2 == kAny && p != 0.0) guardDense(T_, nA * nS * static_cast<std::size_t>(S_), stmt);
        forEach(a, A_, [&](int ai) {
          forEach(s, S_, [&](int si) {
            if (s2 == kAny) T_.fill(ai, si, p);
            else T_.set(ai, si, s2, p);
            touch(T_, ai, si, stmt);
          });
        });
        expectNoMoreNumbers(1, stmt, "'T: a : s : s'' (one probability)");
        return;
      }
      const Token& kw = peek();
      if (kw.text == "uniform") {
        next();
        guardDense(T_, nA * nS * static_cast<std::size_t>(S_), stmt);
        forEach(a, A_, [&](int ai) { forEach(s, S_, [&](int si) { T_.fill(ai, si, 1.0 / S_); touch(T_, ai, si, stmt); }); });
        return;
      }
      if (kw.text == "reset") {
        next();
        Row belief;
        for (int i = 0; i < S_; ++i)
          if (start_[static_cast<std::size_t>(i)] != 0.0) belief.emplace_back(i, start_[static_cast<std::size_t>(i)]);
        guardDense(T_, nA * nS * belief.size(), stmt);
        forEach(a, A_, [&](int ai) { forEach(s, S_, [&](int si) { T_.assignSparse(ai, si, belief); touch(T_, ai, si, stmt); }); });
        return;
      }
      if (kw.text == "identity") fail(kw, "'identity' is only allowed for a whole matrix ('T: a identity')");
      readNumbers(S_, true, stmt, "the T row");
      guardDense(T_, nA * nS * static_cast<std::size_t>(S_), stmt);
      forEach(a, A_, [&](int ai) { forEach(s, S_, [&](int si) { T_.assign(ai, si, scratch_); touch(T_, ai, si, stmt); }); });
      expectNoMoreNumbers(S_, stmt, "the T row");
      return;
    }
    const Token& kw = peek();
    if (kw.text == "uniform") {
      next();
      guardDense(T_, nA * static_cast<std::size_t>(S_) * static_cast<std::size_t>(S_), stmt);
      forEach(a, A_, [&](int ai) { for (int si = 0; si < S_; ++si) { T_.fill(ai, si, 1.0 / S_); touch(T_, ai, si, stmt); } });
      return;
    }
    if (kw.text == "identity") {
      next();
      forEach(a, A_, [&](int ai) {
        for (int si = 0; si < S_; ++si) {
          T_.assignSparse(ai, si, Row{{si, 1.0}});
          touch(T_, ai, si, stmt);
        }
      });
      return;
    }
    if (kw.text == "reset") fail(kw, "'reset' is only allowed for a row ('T: a : s reset')");
    for (int si = 0; si < S_; ++si) {
      readNumbers(S_, true, stmt, "the T matrix");
      forEach(a, A_, [&](int ai) { T_.assign(ai, si, scratch_); touch(T_, ai, si, stmt); });
      guardDense(T_, 0, stmt);
    }
    expectNoMoreNumbers(S_ * S_, stmt, "the T matrix");
  }

  void parseObservation(const Token& stmt) {
    if (O_ == 0) fail(stmt, "'O:' in a model without 'observations:'");
    const int a = ref(Kind::kAction);
    const std::size_t nA = a == kAny ? static_cast<std::size_t>(A_) : 1;
    if (peek().text == ":") {
      next();
      const int s2 = ref(Kind::kState);
      const std::size_t nS = s2 == kAny ? static_cast<std::size_t>(S_) : 1;
      if (peek().text == ":") {
        next();
        const int o = ref(Kind::kObservation);
        const double p = probability(next());
        if (o == kAny && p != 0.0) guardDense(O_table_, nA * nS * static_cast<std::size_t>(O_), stmt);
        forEach(a, A_, [&](int ai) {
          forEach(s2, S_, [&](int si) {
            if (o == kAny) O_table_.fill(ai, si, p);
            else O_table_.set(ai, si, o, p);
            touch(O_table_, ai, si, stmt);
          });
        });
        expectNoMoreNumbers(1, stmt, "'O: a : s' : o' (one probability)");
        return;
      }
      const Token& kw = peek();
      if (kw.text == "uniform") {
        next();
        guardDense(O_table_, nA * nS * static_cast<std::size_t>(O_), stmt);
        forEach(a, A_, [&](int ai) { forEach(s2, S_, [&](int si) { O_table_.fill(ai, si, 1.0 / O_); touch(O_table_, ai, si, stmt); }); });
        return;
      }
      if (kw.text == "identity" || kw.text == "reset") fail(kw, fmt::format("'{}' is not allowed for O", kw.text));
      readNumbers(O_, true, stmt, "the O row");
      guardDense(O_table_, nA * nS * static_cast<std::size_t>(O_), stmt);
      forEach(a, A_, [&](int ai) { forEach(s2, S_, [&](int si) { O_table_.assign(ai, si, scratch_); touch(O_table_, ai, si, stmt); }); });
      expectNoMoreNumbers(O_, stmt, "the O row");
      return;
    }
    const Token& kw = peek();
    if (kw.text == "uniform") {
      next();
      guardDense(O_table_, nA * static_cast<std::size_t>(S_) * static_cast<std::size_t>(O_), stmt);
      forEach(a, A_, [&](int ai) { for (int si = 0; si < S_; ++si) { O_table_.fill(ai, si, 1.0 / O_); touch(O_table_, ai, si, stmt); } });
      return;
    }
    if (kw.text == "identity" || kw.text == "reset") fail(kw, fmt::format("'{}' is not allowed for O", kw.text));
    for (int si = 0; si < S_; ++si) {
      readNumbers(O_, true, stmt, "the O matrix");
      forEach(a, A_, [&](int ai) { O_table_.assign(ai, si, scratch_); touch(O_table_, ai, si, stmt); });
      guardDense(O_table_, 0, stmt);
    }
    expectNoMoreNumbers(S_ * O_, stmt, "the O matrix");
  }

  void addRule(int a, int s, int s2, int o, double v) {
    // `values: cost` negates; keep 0 as +0 so writers never have to spell a negative zero.
    rules_.push_back(RewardRule{a, s, s2, o, cost_ && v != 0.0 ? -v : v});
  }

  void parseReward(const Token& stmt) {
    const int a = ref(Kind::kAction);
    if (peek().text != ":") fail(peek(), fmt::format("expected ':' after the action in 'R:', got {}", describe(peek())));
    next();
    const int s = ref(Kind::kState);
    // In an MDP the observation position can only be '*', and row forms carry one value per s'.
    const int per_row = std::max(O_, 1);
    if (peek().text == ":") {
      next();
      const int s2 = ref(Kind::kState);
      if (peek().text == ":") {
        next();
        const Token& ot = peek();
        int o = kAny;
        if (ot.text == "*") next();
        else o = concreteRef(next(), Kind::kObservation);
        addRule(a, s, s2, o, number(next(), "a reward value"));
        expectNoMoreNumbers(1, stmt, "'R: a : s : s' : o' (one value)");
        return;
      }
      readNumbers(per_row, false, stmt, "the R row");
      for (int o = 0; o < per_row; ++o) addRule(a, s, s2, O_ == 0 ? kAny : o, scratch_[static_cast<std::size_t>(o)]);
      expectNoMoreNumbers(per_row, stmt, "the R row");
      return;
    }
    for (int s2 = 0; s2 < S_; ++s2) {
      readNumbers(per_row, false, stmt, "the R matrix");
      for (int o = 0; o < per_row; ++o) addRule(a, s, s2, O_ == 0 ? kAny : o, scratch_[static_cast<std::size_t>(o)]);
    }
    expectNoMoreNumbers(S_ * per_row, stmt, "the R matrix");
  }

  // ----- assembling the model -----
  void checkRows(RowTable& table, const char* which, int cols, const std::vector<std::string>& state_names,
                 const std::vector<std::string>& action_names) {
    (void)cols;
    for (int a = 0; a < A_; ++a) {
      for (int s = 0; s < S_; ++s) {
        double sum = 0.0;
        for (const auto& [c, v] : table.row(a, s)) sum += v;
        if (std::abs(sum - 1.0) <= kRowTolerance) continue;
        auto [line, col] = table.where(a, s);
        std::string msg = fmt::format("{}: action '{}', state '{}': row sums to {:.6g}, not 1", which,
                                      action_names[static_cast<std::size_t>(a)],
                                      state_names[static_cast<std::size_t>(s)], sum);
        if (line == 0) {
          msg += fmt::format(" (no {}: statement sets this row; the state is declared here)", which);
          line = states_.where(s).line;
          col = states_.where(s).col;
        } else {
          msg += " (last set here)";
        }
        throw InputError{badInput(SourceLocation{file_, line, col}, std::move(msg))};
      }
    }
  }

  Model finish() {
    Model m;
    m.states = states_.by_count ? detail::indexNames(S_) : std::move(states_.names);
    m.actions = actions_.by_count ? detail::indexNames(A_) : std::move(actions_.names);
    if (O_ > 0) m.observations = observations_.by_count ? detail::indexNames(O_) : std::move(observations_.names);
    m.discount = discount_;
    m.discount_where = discount_where_;
    checkRows(T_, "T", S_, m.states, m.actions);
    if (O_ > 0) checkRows(O_table_, "O", O_, m.states, m.actions);
    m.transition.reserve(static_cast<std::size_t>(A_));
    for (int a = 0; a < A_; ++a) m.transition.push_back(T_.take(a));
    if (O_ > 0) {
      m.observation.reserve(static_cast<std::size_t>(A_));
      for (int a = 0; a < A_; ++a) m.observation.push_back(O_table_.take(a));
    }
    m.initial_belief = Eigen::Map<const Vector>(start_.data(), S_);
    m.full_reward = RewardFunction(std::move(rules_), S_, A_);
    m.computeExpectedReward();
    auto v = m.validate(kRowTolerance);
    if (!v) {
      Error e = v.error();
      if (e.where.file.empty()) e.where = has_start_ && e.message.rfind("start", 0) == 0 ? loc(start_token_) : SourceLocation{file_, 0, 0};
      throw InputError{std::move(e)};
    }
    return m;
  }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  const std::string& file_;
  ReadNotes* notes_;

  bool seen_discount_ = false, seen_values_ = false, seen_states_ = false, seen_actions_ = false,
       seen_observations_ = false;
  double discount_ = 0.95;
  SourceLocation discount_where_;
  bool cost_ = false;
  NameSet states_, actions_, observations_;

  int S_ = 0, A_ = 0, O_ = 0;
  RowTable T_, O_table_;
  std::vector<double> start_;
  bool has_start_ = false;
  Token start_token_;
  std::vector<double> scratch_;
  std::vector<RewardRule> rules_;
};

}  // namespace

Expected<Model> readCassandra(std::string_view text, const std::string& filename, ReadNotes* notes) {
  return detail::catchInputErrors(filename, [&] { return CassandraParser(text, filename, notes).run(); });
}

}  // namespace mforge::pomdp
