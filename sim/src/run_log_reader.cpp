// The streaming run-log reader (docs/formats/runlog.md, "Reading a log").
//
// Lines are cut out of one fixed buffer and parsed in place by simdjson's on-demand parser (the
// buffer carries SIMDJSON_PADDING spare bytes after its end, so any line in it may be handed to the
// parser directly). Every record is an object whose fields are visited once, in file order, and
// dispatched on their key; unknown keys are skipped, and a bitmask checks that the keys version 1
// always writes were all there. Errors unwind as InputError to the public entry points.
#include "mforge/sim/run_log_reader.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <limits>
#include <span>
#include <string_view>

#include <fmt/format.h>
#include <simdjson.h>

#include "mforge/runtime/cbr.hpp"
#include "mforge/runtime/qlearn.hpp"

namespace mforge::sim {

namespace od = simdjson::ondemand;

namespace {

enum class RecordType { kHeader, kStep, kFooter };

// A header's "qlearners" are held to the runtime's limits (compile() checks the same).
constexpr std::size_t kRunLogMaxQTriggers = runtime::kQMaxTriggers;
constexpr int kRunLogMaxQActions = runtime::kQMaxActions;
constexpr std::int64_t kRunLogMaxQEntries = runtime::kQMaxEntries;
// A header's "features" regions: the runtime's feature extraction handles at most this many.
constexpr int kMaxFeatureRegions = runtime::kCbrMaxRegions;

// SourceLocation holds an int: a log of more than 2^31 lines reports its last lines as INT_MAX.
int lineNumber(std::int64_t line) {
  return static_cast<int>(std::min<std::int64_t>(line, std::numeric_limits<int>::max()));
}

// One line being parsed: where it is, for error messages, and the document simdjson iterates.
class LineParser {
 public:
  LineParser(const std::string& file, od::parser& parser) : file_(file), parser_(parser) {}

  // Starts parsing [begin, begin + len), which must have `capacity` readable bytes from begin
  // (capacity >= len + SIMDJSON_PADDING). Returns the record's type; the object is then rewound so
  // that fields() visits every field but "type".
  RecordType start(const char* begin, std::size_t len, std::size_t capacity, std::int64_t line_no) {
    begin_ = begin;
    len_ = len;
    line_ = line_no;
    if (auto e = parser_.iterate(begin, len, capacity).get(doc_)) {
      if (e == simdjson::EMPTY) failAt(begin, "empty line (every line of a run log is one JSON object)");
      // The document did not start (stage 1 failed: an unclosed string, a bad character, ...), so it
      // has no position to report: name the line.
      failAt(begin, fmt::format("invalid JSON in the line: {}", simdjson::error_message(e)));
    }
    if (auto e = doc_.get_object().get(obj_)) {
      // simdjson checks at the root that the line's last token closes the object it opens.
      if (e == simdjson::INCOMPLETE_ARRAY_OR_OBJECT) {
        failAt(lastToken(), "the record's object is not closed at the end of the line (a truncated record, or "
                            "text after its '}')");
      }
      failJson(e, "a record (a JSON object)");
    }
    od::value type_value;
    if (auto e = obj_.find_field_unordered("type").get(type_value)) {
      if (e == simdjson::NO_SUCH_FIELD) failAt(begin, "record without a \"type\"");
      failJson(e, "the record");
    }
    const char* type_at = location(type_value);
    std::string_view type;
    if (auto e = type_value.get_string().get(type)) failJson(e, "\"type\" (a string)");
    RecordType t;
    if (type == "step") t = RecordType::kStep;
    else if (type == "header") t = RecordType::kHeader;
    else if (type == "footer") t = RecordType::kFooter;
    else failAt(type_at, fmt::format("unknown record type \"{}\" (expected header, step or footer)", type));
    bool empty = false;
    if (auto e = obj_.reset().get(empty)) failJson(e, "the record");
    return t;
  }

  // Calls fn(key, value) for every field of the record's object but "type".
  template <typename Fn>
  void fields(Fn&& fn) {
    forEachField(obj_, "the record", [&](std::string_view key, od::value& v) {
      if (key != "type") fn(key, v);
    });
  }

  // After the fields: nothing but whitespace may follow the object.
  void finish() {
    // current_location() is OUT_OF_BOUNDS exactly when every token of the line has been consumed.
    const char* at = nullptr;
    if (doc_.current_location().get(at) != simdjson::OUT_OF_BOUNDS) {
      failAt(at, "unexpected text after the record's closing '}'");
    }
  }

  template <typename Fn>
  void forEachField(od::object& obj, const char* what, Fn&& fn) {
    for (auto field_result : obj) {
      od::field field;
      if (auto e = std::move(field_result).get(field)) failJson(e, what);
      fn(key(field, what), field.value());
    }
  }

  // A field's key. Keys without escapes (all the writer writes) are read in place, which saves
  // simdjson's unescaping copy on every field.
  std::string_view key(od::field& field, const char* what) {
    const char* raw = field.key().raw();
    const char* end = begin_ + len_;
    for (const char* p = raw; p < end; ++p) {
      if (*p == '"') return std::string_view(raw, static_cast<std::size_t>(p - raw));
      if (*p == '\\') break;
    }
    std::string_view k;
    if (auto e = field.unescaped_key().get(k)) failJson(e, what);
    return k;
  }

  template <typename Fn>
  void forEachElement(od::value& v, std::string_view key, Fn&& fn) {
    od::array arr;
    if (auto e = v.get_array().get(arr)) failJson(e, key, "an array");
    for (auto element_result : arr) {
      od::value element;
      if (auto e = std::move(element_result).get(element)) failJson(e, key, "an array");
      fn(element);
    }
  }

  template <typename Fn>
  void forEachObjectField(od::value& v, std::string_view key, Fn&& fn) {
    od::object obj;
    if (auto e = v.get_object().get(obj)) failJson(e, key, "an object");
    forEachField(obj, "an object", fn);
  }

  // Numbers are converted from their raw token with std::from_chars (exact, and much faster than
  // the portable number parser simdjson's header falls back to without SIMD flags). The token must
  // be a JSON number first, so "inf", "nan", "01", "1." and ".5" are refused.
  double number(od::value& v, std::string_view key) {
    const std::string_view t = token(v);
    double x = 0;
    if (!isJsonNumber(t)) failAt(t.data(), fmt::format("\"{}\": expected a number", key));
    if (fastDecimal(t, x)) return x;
    auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
    if (ec != std::errc() || end != t.data() + t.size()) {
      failAt(t.data(), fmt::format("\"{}\": \"{}\" is not a finite number", key, t));
    }
    return x;
  }
  std::int64_t integer(od::value& v, std::string_view key) {
    const std::string_view t = token(v);
    std::int64_t x = 0;
    if (!isJsonNumber(t)) failAt(t.data(), fmt::format("\"{}\": expected an integer", key));
    auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
    if (ec != std::errc() || end != t.data() + t.size()) {
      failAt(t.data(), fmt::format("\"{}\": {} is not an integer in range", key, t));
    }
    return x;
  }
  int smallInt(od::value& v, std::string_view key, std::int64_t lo = std::numeric_limits<int>::min()) {
    const char* at = location(v);
    std::int64_t x = integer(v, key);
    if (x < lo || x > std::numeric_limits<int>::max()) failAt(at, fmt::format("\"{}\": {} is out of range", key, x));
    return static_cast<int>(x);
  }
  bool boolean(od::value& v, std::string_view key) {
    bool b = false;
    if (auto e = v.get_bool().get(b)) failJson(e, key, "true or false");
    return b;
  }
  void string(od::value& v, std::string_view key, std::string& out) {
    std::string_view s;
    if (auto e = v.get_string().get(s)) failJson(e, key, "a string");
    out.assign(s.data(), s.size());
  }
  bool isNull(od::value& v, std::string_view key) {
    bool null = false;
    if (auto e = v.is_null().get(null)) failJson(e, key, "a value");
    return null;
  }
  // An object id or null (-1).
  int idOrNull(od::value& v, std::string_view key) { return isNull(v, key) ? -1 : smallInt(v, key, 0); }

  // [x, y] or [x, y, r]: `n` numbers into out.
  void numbers(od::value& v, std::string_view key, double* out, int n) {
    const char* at = location(v);
    int count = 0;
    forEachElement(v, key, [&](od::value& e) {
      double x = number(e, key);
      if (count < n) out[count] = x;
      ++count;
    });
    if (count != n) failAt(at, fmt::format("\"{}\": expected {} numbers, got {}", key, n, count));
  }
  Vec2 point(od::value& v, std::string_view key) {
    double xy[2];
    numbers(v, key, xy, 2);
    return Vec2{xy[0], xy[1]};
  }

  // The raw text of the scalar `v`, without the blanks that may follow it. Does not consume `v`:
  // the object or array iteration skips it.
  static std::string_view token(od::value& v) {
    std::string_view t = v.raw_json_token();
    while (!t.empty() && (t.back() == ' ' || t.back() == '\t' || t.back() == '\r' || t.back() == '\n')) {
      t.remove_suffix(1);
    }
    return t;
  }
  // Clinger's fast path: "-ddd.ddd" with at most 15 significant digits is w × 10^-k with w and 10^k
  // exact doubles (k ≤ 22), so one correctly rounded division gives the correctly rounded value.
  // Anything else (exponents, longer significands) returns false and goes to std::from_chars.
  static bool fastDecimal(std::string_view t, double& out) {
    static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                        1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    std::size_t i = 0;
    const bool negative = t[0] == '-';
    if (negative) ++i;
    std::uint64_t w = 0;
    int digits = 0, fraction = 0;
    bool dot = false;
    const std::size_t start = i;
    for (; i < t.size(); ++i) {
      const char c = t[i];
      if (c >= '0' && c <= '9') {
        w = w * 10 + static_cast<std::uint64_t>(c - '0');
        if (w != 0) ++digits;  // leading zeros are not significant
        if (dot) ++fraction;
        if (digits > 15) return false;
      } else if (c == '.' && !dot && i > start) {
        dot = true;
      } else {
        return false;
      }
    }
    if (i == start || t.back() == '.' || fraction > 22) return false;
    const double m = static_cast<double>(w) / kPow10[fraction];
    out = negative ? -m : m;
    return true;
  }
  // "obstacles" as the writer writes it, [[x,y,r],...] with no blanks and plain decimals, read straight
  // from the line's bytes into `out` (appended); returns false, with `out` as it was, on anything else
  // (blanks, exponents, numbers of more than 19 digits, a malformed element), which then takes the
  // general path with its errors. Every byte accepted is valid JSON, so leaving the value unconsumed
  // for simdjson to skip is safe. This is the step's hot path: an obstacle is three 16-17 digit
  // numbers, and the generic walk costs more than the conversion.
  bool obstacleArray(od::value& v, std::vector<std::pair<Vec2, double>>& out) const {
    const char* p = location(v);
    return obstacleArrayAt(p, begin_ + len_, out);
  }
  // The same on [p, end), p moved past the array when it returns true.
  static bool obstacleArrayAt(const char*& at, const char* end, std::vector<std::pair<Vec2, double>>& out) {
    const char* p = at;
    const std::size_t size = out.size();
    if (p >= end || *p != '[') return false;
    ++p;
    if (p < end && *p == ']') {
      at = p + 1;
      return true;
    }
    for (;;) {
      double xyr[3];
      if (p >= end || *p != '[') break;
      ++p;
      int k = 0;
      for (; k < 3; ++k) {
        if (!plainDecimal(p, end, xyr[k])) break;
        if (p >= end || *p != (k < 2 ? ',' : ']')) break;
        ++p;
      }
      if (k < 3 || p >= end) break;
      out.emplace_back(Vec2{xyr[0], xyr[1]}, xyr[2]);
      if (*p == ']') {
        at = p + 1;
        return true;
      }
      if (*p != ',') break;
      ++p;
    }
    out.resize(size);
    return false;
  }
  // A JSON number without exponent, -?(0|[1-9][0-9]*)(.[0-9]+)?, with at most 19 digits, from
  // [p, end): the correctly rounded double (as std::from_chars gives it), p moved past it.
  static bool plainDecimal(const char*& p, const char* end, double& out) {
    static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                        1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19};
    auto digit = [end](const char* q) { return q < end && *q >= '0' && *q <= '9'; };
    const char* q = p;
    const bool negative = q < end && *q == '-';
    if (negative) ++q;
    const char* int_begin = q;
    std::uint64_t w = 0;  // wraps on more than 19 digits, which are refused below
    for (; digit(q); ++q) w = w * 10 + static_cast<std::uint64_t>(*q - '0');
    const auto int_digits = q - int_begin;
    if (int_digits == 0 || (int_digits > 1 && *int_begin == '0')) return false;
    std::ptrdiff_t fraction = 0;
    if (q < end && *q == '.') {
      const char* first = ++q;
      for (; end - q >= 8 && eightDigits(q); q += 8) w = w * 100000000 + eightDigitValue(q);
      for (; digit(q); ++q) w = w * 10 + static_cast<std::uint64_t>(*q - '0');
      fraction = q - first;
      if (fraction == 0) return false;
    }
    if (int_digits + fraction > 19 || (q < end && (*q == 'e' || *q == 'E'))) return false;
    double m;
    if (fraction == 0) m = static_cast<double>(w);  // the conversion rounds to nearest
    else if (w < (std::uint64_t{1} << 53)) m = static_cast<double>(w) / kPow10[fraction];  // Clinger: both exact
    else m = roundedQuotient(w, static_cast<int>(fraction));
    out = negative ? -m : m;
    p = q;
    return true;
  }
  // Whether the 8 bytes at q are all ASCII digits, and their value (SWAR: each byte's digit, then
  // pairs, quads and the two halves combined by multiply-and-shift).
  static bool eightDigits(const char* q) {
    std::uint64_t v;
    std::memcpy(&v, q, 8);
    // A digit byte is 0x30..0x39: high nibble 3, and adding 6 does not carry into the high nibble.
    return ((v & 0xF0F0F0F0F0F0F0F0ULL) | (((v + 0x0606060606060606ULL) & 0xF0F0F0F0F0F0F0F0ULL) >> 4)) ==
           0x3333333333333333ULL;
  }
  static std::uint64_t eightDigitValue(const char* q) {
    std::uint64_t v;
    std::memcpy(&v, q, 8);  // little-endian: the first digit is the lowest byte
    v -= 0x3030303030303030ULL;
    v = (v * 10 + (v >> 8)) & 0x00FF00FF00FF00FFULL;          // 2-digit values in bytes 0, 2, 4, 6
    v = (v * 100 + (v >> 16)) & 0x0000FFFF0000FFFFULL;        // 4-digit values in 16-bit lanes 0 and 2
    return (v * 10000 + (v >> 32)) & 0xFFFFFFFFULL;           // the 8-digit value
  }
  // w / 10^k correctly rounded (round half to even), 1 <= k <= 19, by integer division: w * 2^s / 10^k
  // is formed with s chosen so the quotient has 64 or 65 bits, then rounded to 53 bits with the
  // remainder as sticky bit.
  static double roundedQuotient(std::uint64_t w, int k) {
    static constexpr std::uint64_t kPow10[] = {1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL,
                                               10000000ULL, 100000000ULL, 1000000000ULL, 10000000000ULL,
                                               100000000000ULL, 1000000000000ULL, 10000000000000ULL,
                                               100000000000000ULL, 1000000000000000ULL, 10000000000000000ULL,
                                               100000000000000000ULL, 1000000000000000000ULL,
                                               10000000000000000000ULL};
    if (w == 0) return 0.0;
    __extension__ typedef unsigned __int128 U128;  // GCC and Clang
    const std::uint64_t pow = kPow10[k];
    const int lw = 64 - __builtin_clzll(w), lp = 64 - __builtin_clzll(pow);
    const int s = 64 + lp - lw;  // w * 2^s < 2^(64 + lp) <= 2^128
    const U128 num = static_cast<U128>(w) << s;
    const U128 q = num / pow;
    const bool sticky = num % pow != 0;
    const int bits = (q >> 64) != 0 ? 65 : 64;
    int drop = bits - 53;
    std::uint64_t mant = static_cast<std::uint64_t>(q >> drop);
    const U128 rest = q & ((U128{1} << drop) - 1), half = U128{1} << (drop - 1);
    if (rest > half || (rest == half && (sticky || (mant & 1)))) {
      if (++mant == (std::uint64_t{1} << 53)) {
        mant >>= 1;
        ++drop;
      }
    }
    // mant < 2^53 and the exponent lies in [-116, 9]: the product with a power of two is exact.
    return static_cast<double>(mant) * std::bit_cast<double>(static_cast<std::uint64_t>(1023 + drop - s) << 52);
  }
  // JSON's number grammar, -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)?, over the whole token.
  static bool isJsonNumber(std::string_view t) {
    std::size_t i = 0;
    auto digits = [&] {
      const std::size_t first = i;
      while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i;
      return i - first;
    };
    if (i < t.size() && t[i] == '-') ++i;
    const std::size_t int_begin = i, int_digits = digits();
    if (int_digits == 0 || (int_digits > 1 && t[int_begin] == '0')) return false;
    if (i < t.size() && t[i] == '.') {
      ++i;
      if (digits() == 0) return false;
    }
    if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
      ++i;
      if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
      if (digits() == 0) return false;
    }
    return i == t.size();
  }
  // Where `v` starts in the line.
  static const char* location(od::value& v) { return v.raw_json_token().data(); }

  [[noreturn]] void failAt(const char* at, std::string message) const {
    int col = 1;
    if (at != nullptr && at >= begin_ && at <= begin_ + len_) col = static_cast<int>(at - begin_) + 1;
    throw InputError{badInput(SourceLocation{file_, lineNumber(line_), col}, std::move(message))};
  }
  // The last non-blank character of the line.
  const char* lastToken() const {
    const char* p = begin_ + len_;
    while (p > begin_ && (p[-1] == ' ' || p[-1] == '\t' || p[-1] == '\r')) --p;
    return p > begin_ ? p - 1 : begin_;
  }
  [[noreturn]] void failMissing(std::string_view record, std::string_view key) const {
    failAt(begin_, fmt::format("{} record without \"{}\"", record, key));
  }

 private:
  // A simdjson error while reading `what`: the column is where the parser stopped.
  [[noreturn]] void failJson(simdjson::error_code e, std::string_view what) {
    failAt(stopped(), fmt::format("invalid JSON in {}: {}", what, simdjson::error_message(e)));
  }
  [[noreturn]] void failJson(simdjson::error_code e, std::string_view key, std::string_view expected) {
    if (e == simdjson::INCORRECT_TYPE || e == simdjson::NUMBER_OUT_OF_RANGE || e == simdjson::NUMBER_ERROR) {
      failAt(stopped(), fmt::format("\"{}\": expected {} ({})", key, expected, simdjson::error_message(e)));
    }
    failAt(stopped(), fmt::format("invalid JSON in \"{}\": {}", key, simdjson::error_message(e)));
  }
  const char* stopped() {
    const char* at = nullptr;
    if (doc_.current_location().get(at)) return begin_ + len_;
    return at;
  }

  const std::string& file_;
  od::parser& parser_;
  od::document doc_;
  od::object obj_;
  const char* begin_ = nullptr;
  std::size_t len_ = 0;
  std::int64_t line_ = 0;
};

// Bitmask of the keys a record of version 1 always has; bit k stands for keys[k].
class Required {
 public:
  explicit Required(std::span<const char* const> keys) : keys_(keys) {}
  void see(int bit) { seen_ |= std::uint32_t{1} << bit; }
  void check(const LineParser& p, std::string_view record) const {
    for (std::size_t bit = 0; bit < keys_.size(); ++bit) {
      if (!(seen_ & (std::uint32_t{1} << bit))) p.failMissing(record, keys_[bit]);
    }
  }

 private:
  std::span<const char* const> keys_;
  std::uint32_t seen_ = 0;
};

// One entry of a robot's "qlearners": sizes are checked as the runtime's compile() checks them, so
// a table of states x actions can be allocated from it.
void parseQLearner(LineParser& p, od::value& v, RunLogHeader::RobotInfo& r) {
  enum { kLearner, kStates, kActions, kTriggers, kAssemblages, kAlpha, kEpsilon, kAlphaDecay, kEpsilonDecay, kGamma,
         kTimeout };
  static constexpr const char* kKeys[] = {"learner", "states",        "actions",       "triggers",
                                          "assemblages", "alpha",     "epsilon",       "alpha_decay",
                                          "epsilon_decay", "gamma",   "action_timeout"};
  Required req{kKeys};
  const char* at = p.location(v);
  auto& q = r.qlearners.emplace_back();
  auto rate = [&](od::value& x, std::string_view k) {
    const char* xat = p.location(x);
    double d = p.number(x, k);
    if (d < 0.0 || d > 1.0) p.failAt(xat, fmt::format("qlearner \"{}\": {} is not in [0, 1]", k, d));
    return d;
  };
  p.forEachObjectField(v, "qlearners", [&](std::string_view k, od::value& x) {
    if (k == "learner") {
      const char* lat = p.location(x);
      if (p.integer(x, k) != static_cast<std::int64_t>(r.qlearners.size()) - 1) {
        p.failAt(lat, fmt::format("qlearner \"learner\" is not its position {} in \"qlearners\"",
                                  r.qlearners.size() - 1));
      }
      req.see(kLearner);
    } else if (k == "states") {
      q.states = p.smallInt(x, k, 1);
      req.see(kStates);
    } else if (k == "actions") {
      const char* aat = p.location(x);
      q.actions = p.smallInt(x, k, 1);
      if (q.actions > kRunLogMaxQActions) {
        p.failAt(aat, fmt::format("qlearner with {} actions (at most {})", q.actions, kRunLogMaxQActions));
      }
      req.see(kActions);
    } else if (k == "triggers") {
      p.forEachElement(x, k, [&](od::value& t) {
        if (q.triggers.size() == kRunLogMaxQTriggers) {
          p.failAt(p.location(t), fmt::format("qlearner with more than {} triggers", kRunLogMaxQTriggers));
        }
        p.string(t, k, q.triggers.emplace_back());
      });
      req.see(kTriggers);
    } else if (k == "assemblages") {
      p.forEachElement(x, k, [&](od::value& a) {
        if (q.assemblages.size() == kRunLogMaxQActions) {
          p.failAt(p.location(a), fmt::format("qlearner with more than {} assemblages", kRunLogMaxQActions));
        }
        p.string(a, k, q.assemblages.emplace_back());
      });
      req.see(kAssemblages);
    } else if (k == "alpha") {
      q.alpha = rate(x, k);
      req.see(kAlpha);
    } else if (k == "epsilon") {
      q.epsilon = rate(x, k);
      req.see(kEpsilon);
    } else if (k == "alpha_decay") {
      q.alpha_decay = rate(x, k);
      req.see(kAlphaDecay);
    } else if (k == "epsilon_decay") {
      q.epsilon_decay = rate(x, k);
      req.see(kEpsilonDecay);
    } else if (k == "gamma") {
      q.gamma = rate(x, k);
      req.see(kGamma);
    } else if (k == "action_timeout") {
      q.action_timeout = p.number(x, k);
      req.see(kTimeout);
    }
  });
  req.check(p, "a qlearner of the header");
  // states = actions * 2^triggers, as the runtime sizes the table.
  if (static_cast<std::size_t>(q.actions) != q.assemblages.size() ||
      static_cast<std::int64_t>(q.states) != (static_cast<std::int64_t>(q.actions) << q.triggers.size()) ||
      static_cast<std::int64_t>(q.states) * q.actions > kRunLogMaxQEntries) {
    p.failAt(at, fmt::format("qlearner {}: {} states x {} actions does not fit {} assemblage(s) and {} trigger(s) "
                             "(states = actions * 2^triggers, states * actions <= {})",
                             r.qlearners.size() - 1, q.states, q.actions, q.assemblages.size(), q.triggers.size(),
                             kRunLogMaxQEntries));
  }
}

// The step's "q": its decisions, checked against the robot's learners once the robot is known.
void parseQ(LineParser& p, od::value& v, RunLogStep& s) {
  p.forEachElement(v, "q", [&](od::value& dv) {
    RunLogStep::QDecision& d = s.q.emplace_back();
    int seen = 0;
    p.forEachObjectField(dv, "q", [&](std::string_view k, od::value& x) {
      if (k == "learner") { d.learner = p.smallInt(x, k, 0); seen |= 1; }
      else if (k == "state") { d.state = p.smallInt(x, k, 0); seen |= 2; }
      else if (k == "action") { d.action = p.smallInt(x, k, 0); seen |= 4; }
      else if (k == "reward") { d.reward = p.number(x, k); seen |= 8; }
      else if (k == "update") { d.update = p.boolean(x, k); seen |= 16; }
    });
    if (seen != 31) p.failAt(p.location(dv), "a \"q\" decision needs learner, state, action, reward and update");
  });
  s.has_q = true;
}

// "triggers": [[rule, trigger, value], ...].
void parseTriggers(LineParser& p, od::value& v, RunLogStep& s) {
  std::size_t n = 0;
  p.forEachElement(v, "triggers", [&](od::value& tv) {
    if (n == s.triggers.size()) s.triggers.emplace_back();
    RunLogStep::TriggerValue& t = s.triggers[n++];
    int k = 0;
    p.forEachElement(tv, "triggers", [&](od::value& x) {
      if (k == 0) p.string(x, "triggers", t.rule);
      else if (k == 1) p.string(x, "triggers", t.trigger);
      else if (k == 2) t.value = p.boolean(x, "triggers");
      else p.failAt(p.location(x), "a \"triggers\" entry is [rule, trigger, value]");
      ++k;
    });
    if (k != 3) p.failAt(p.location(tv), "a \"triggers\" entry is [rule, trigger, value]");
  });
  s.triggers.resize(n);
}

// "lm": {goal, obstacle, wander, sphere, persistence, situation}.
void parseLm(LineParser& p, od::value& v, RunLogStep& s) {
  const char* at = p.location(v);
  RunLogStep::LmParams& lm = s.lm.emplace();
  int seen = 0;
  p.forEachObjectField(v, "lm", [&](std::string_view k, od::value& x) {
    if (k == "goal") { lm.goal = p.number(x, k); seen |= 1; }
    else if (k == "obstacle") { lm.obstacle = p.number(x, k); seen |= 2; }
    else if (k == "wander") { lm.wander = p.number(x, k); seen |= 4; }
    else if (k == "sphere") { lm.sphere = p.number(x, k); seen |= 8; }
    else if (k == "persistence") { lm.persistence = p.smallInt(x, k, 0); seen |= 16; }
    else if (k == "situation") { p.string(x, k, lm.situation); seen |= 32; }
  });
  if (seen != 63) p.failAt(at, "\"lm\" needs goal, obstacle, wander, sphere, persistence and situation");
}

// "cbr": {case, outputs: [8 numbers]}.
void parseCbr(LineParser& p, od::value& v, RunLogStep& s) {
  const char* at = p.location(v);
  RunLogStep::CbrParams& c = s.cbr.emplace();
  int seen = 0;
  p.forEachObjectField(v, "cbr", [&](std::string_view k, od::value& x) {
    if (k == "case") {
      c.case_id = p.smallInt(x, k);
      seen |= 1;
    } else if (k == "outputs") {
      std::size_t n = 0;
      p.forEachElement(x, k, [&](od::value& o) {
        if (n == c.outputs.size()) p.failAt(p.location(o), fmt::format("\"cbr\" has {} outputs", c.outputs.size()));
        c.outputs[n++] = p.number(o, k);
      });
      if (n != c.outputs.size()) p.failAt(at, fmt::format("\"cbr\" has {} outputs", c.outputs.size()));
      seen |= 2;
    }
  });
  if (seen != 3) p.failAt(at, "\"cbr\" needs case and outputs");
}

// "features": {density: [N numbers], distance: [N numbers]}, N the header's regions.
void parseFeatures(LineParser& p, od::value& v, RunLogStep& s, const RunLogHeader& h) {
  const char* at = p.location(v);
  if (!h.features) p.failAt(at, "\"features\" in a step, but the header has no \"features\" settings");
  const auto n = static_cast<std::size_t>(h.features->regions);
  int seen = 0;
  p.forEachObjectField(v, "features", [&](std::string_view k, od::value& x) {
    std::vector<double>* out = k == "density" ? &s.density : (k == "distance" ? &s.distance : nullptr);
    if (!out) return;
    out->clear();
    p.forEachElement(x, k, [&](od::value& o) {
      if (out->size() == n) p.failAt(p.location(o), fmt::format("\"{}\" has one value per region ({})", k, n));
      out->push_back(p.number(o, k));
    });
    if (out->size() != n) p.failAt(p.location(x), fmt::format("\"{}\" has one value per region ({})", k, n));
    seen |= out == &s.density ? 1 : 2;
  });
  if (seen != 3) p.failAt(at, "\"features\" needs density and distance");
  s.has_features = true;
}

// What is wrong with the step's "q" decisions against the header's tables, or "" when nothing is
// (every decision names a coordinator of its robot and is inside that coordinator's table).
std::string qDecisionProblem(const RunLogStep& s, const RunLogHeader& h) {
  const auto& learners = h.robots[static_cast<std::size_t>(s.robot)].qlearners;
  for (const RunLogStep::QDecision& d : s.q) {
    if (d.learner >= static_cast<int>(learners.size())) {
      return fmt::format("\"q\": learner {} is not a QLEARN coordinator of robot {} (the header lists {})", d.learner,
                         s.robot, learners.size());
    }
    const auto& l = learners[static_cast<std::size_t>(d.learner)];
    if (d.state >= l.states || d.action >= l.actions) {
      return fmt::format("\"q\": state {} / action {} out of range for learner {} ({} states, {} actions)", d.state,
                         d.action, d.learner, l.states, l.actions);
    }
  }
  return {};
}

void checkQ(LineParser& p, const char* at, const RunLogStep& s, const RunLogHeader& h) {
  if (std::string problem = qDecisionProblem(s, h); !problem.empty()) p.failAt(at, problem);
}

void parseHeader(LineParser& p, RunLogHeader& h) {
  enum { kSchema, kVersion, kMission, kWorld, kSeed, kDt, kMaxSteps, kRange, kNoise, kRobots };
  static constexpr const char* kKeys[] = {"schema", "version",      "mission",      "world",  "seed",
                                          "dt",     "max_steps",    "sensor_range", "sensor_noise", "robots"};
  Required req{kKeys};
  h = RunLogHeader{};
  std::string scratch;
  p.fields([&](std::string_view key, od::value& v) {
    if (key == "schema") {
      const char* at = p.location(v);
      p.string(v, key, scratch);
      if (scratch != kRunLogSchema) {
        p.failAt(at, fmt::format("not a run log: schema \"{}\", expected \"{}\"", scratch, kRunLogSchema));
      }
      req.see(kSchema);
    } else if (key == "version") {
      const char* at = p.location(v);
      std::int64_t version = p.integer(v, key);
      if (version != kRunLogVersion) {
        p.failAt(at, fmt::format("run log version {} is not supported (this reader reads version {})", version,
                                 kRunLogVersion));
      }
      req.see(kVersion);
    } else if (key == "mission") {
      p.string(v, key, h.mission);
      req.see(kMission);
    } else if (key == "world") {
      p.string(v, key, h.world);
      req.see(kWorld);
    } else if (key == "seed") {
      const char* at = p.location(v);
      std::uint64_t seed = 0;
      if (v.get_uint64().get(seed)) p.failAt(at, "\"seed\": expected an unsigned integer");
      h.seed = seed;
      req.see(kSeed);
    } else if (key == "dt") {
      h.dt = p.number(v, key);
      req.see(kDt);
    } else if (key == "max_steps") {
      h.max_steps = p.integer(v, key);
      req.see(kMaxSteps);
    } else if (key == "sensor_range") {
      h.sensor_range = p.number(v, key);
      req.see(kRange);
    } else if (key == "sensor_noise") {
      h.sensor_noise = p.number(v, key);
      req.see(kNoise);
    } else if (key == "robots") {
      p.forEachElement(v, key, [&](od::value& rv) {
        RunLogHeader::RobotInfo& r = h.robots.emplace_back();
        p.forEachObjectField(rv, key, [&](std::string_view k, od::value& x) {
          if (k == "index") {
            const char* iat = p.location(x);
            if (p.integer(x, k) != static_cast<std::int64_t>(h.robots.size()) - 1) {
              p.failAt(iat, fmt::format("robot \"index\" is not its position {} in \"robots\"", h.robots.size() - 1));
            }
          } else if (k == "name") {
            p.string(x, k, r.name);
          } else if (k == "start") {
            r.start = p.point(x, k);
          } else if (k == "heading") {
            r.heading_deg = p.number(x, k);
          } else if (k == "max_vel") {
            r.max_vel = p.number(x, k);
          } else if (k == "fsas") {
            p.forEachElement(x, k, [&](od::value& f) { p.string(f, k, r.fsas.emplace_back()); });
          } else if (k == "states_total") {
            r.states_total = p.smallInt(x, k, 0);
          } else if (k == "qlearners") {
            p.forEachElement(x, k, [&](od::value& qv) { parseQLearner(p, qv, r); });
          }
        });
      });
      req.see(kRobots);
    } else if (key == "features") {
      RunLogFeatureConfig& f = h.features.emplace();
      const char* at = p.location(v);
      int seen = 0;
      p.forEachObjectField(v, key, [&](std::string_view k, od::value& x) {
        const char* xat = p.location(x);
        if (k == "regions") {
          f.regions = p.smallInt(x, k, 1);
          if (f.regions > kMaxFeatureRegions)
            p.failAt(xat, fmt::format("\"regions\": {} is more than {}", f.regions, kMaxFeatureRegions));
          seen |= 1;
        } else if (k == "inflate") {
          f.inflate = p.number(x, k);
          if (f.inflate < 0.0) p.failAt(xat, "\"inflate\" is negative");
          seen |= 2;
        } else if (k == "dense_enough") {
          f.dense_enough = p.number(x, k);
          seen |= 4;
        } else if (k == "range") {
          f.range = p.number(x, k);
          if (f.range < 0.0) p.failAt(xat, "\"range\" is negative");
          seen |= 8;
        }
      });
      if (seen != 15) p.failAt(at, "\"features\" needs regions, inflate, dense_enough and range");
    }
  });
  req.check(p, "the header");
}

void parseStep(LineParser& p, RunLogStep& s, const RunLogHeader& h, bool full) {
  const int num_robots = static_cast<int>(h.robots.size());
  enum {
    kStep, kT, kRobot, kPose, kGoal, kFsa, kTransitions, kCmd, kSafeStop, kHalted, kCollisions, kInCollision,
    kEvents, kCarrying, kNumObstacles, kNumObjects
  };
  static constexpr const char* kKeys[] = {"step",        "t",        "robot",         "pose",
                                          "goal",        "fsa",      "transitions",   "cmd",
                                          "safe_stop",   "halted",   "collisions",    "in_collision",
                                          "events",      "carrying", "num_obstacles", "num_objects"};
  Required req{kKeys};
  s.clearOptionalKeys();
  const char* q_at = nullptr;
  p.fields([&](std::string_view key, od::value& v) {
    if (!full && key.size() > 1 && key != "step" && key != "robot") {
      // RunLogFields::kQLearning: the other keys must be there, their values are skipped unread.
      for (int bit = kPose; bit <= kNumObjects; ++bit)
        if (key == kKeys[bit]) return req.see(bit);
      return;
    }
    switch (key.size()) {
      case 1:
        if (key == "t") { s.t = p.number(v, key); req.see(kT); }
        else if (key == "q") { q_at = p.location(v); parseQ(p, v, s); }
        return;
      case 2:
        if (key == "lm") parseLm(p, v, s);
        return;
      case 3:
        if (key == "fsa") {
          std::size_t n = 0;
          p.forEachElement(v, key, [&](od::value& fv) {
            if (n == s.fsas.size()) s.fsas.emplace_back();
            RunLogStep::FsaState& f = s.fsas[n++];
            f.fsa.clear();  // a key left out reads as "" (clear() keeps the capacity)
            f.state.clear();
            f.task.clear();
            p.forEachObjectField(fv, key, [&](std::string_view k, od::value& x) {
              if (k == "fsa") p.string(x, k, f.fsa);
              else if (k == "state") p.string(x, k, f.state);
              else if (k == "task") p.string(x, k, f.task);
            });
          });
          s.fsas.resize(n);
          req.see(kFsa);
        } else if (key == "cbr") {
          parseCbr(p, v, s);
        } else if (key == "cmd") {
          double c[2];
          p.numbers(v, key, c, 2);
          s.vx = c[0];
          s.vy = c[1];
          req.see(kCmd);
        }
        return;
      case 4:
        if (key == "step") {
          const char* at = p.location(v);
          s.step = p.integer(v, key);
          if (s.step < 0) p.failAt(at, "\"step\" is negative");
          req.see(kStep);
        } else if (key == "pose") {
          p.forEachObjectField(v, key, [&](std::string_view k, od::value& x) {
            if (k == "x") s.x = p.number(x, k);
            else if (k == "y") s.y = p.number(x, k);
            else if (k == "heading") s.heading_deg = p.number(x, k);
          });
          req.see(kPose);
        } else if (key == "goal") {
          if (p.isNull(v, key)) s.goal.reset();
          else s.goal = p.point(v, key);
          req.see(kGoal);
        }
        return;
      case 5:
        if (key == "robot") {
          const char* at = p.location(v);
          s.robot = p.smallInt(v, key, 0);
          if (s.robot >= num_robots) {
            p.failAt(at, fmt::format("\"robot\": {} is not a robot of the header (it lists {})", s.robot, num_robots));
          }
          req.see(kRobot);
        }
        return;
      case 6:
        if (key == "halted") {
          s.halted = p.boolean(v, key);
          req.see(kHalted);
        } else if (key == "events") {
          std::size_t n = 0;
          p.forEachElement(v, key, [&](od::value& ev) {
            if (n == s.events.size()) s.events.emplace_back();
            RunLogStep::EventRec& e = s.events[n++];
            e.kind.clear();  // keys left out read as "", null, 0
            e.object = -1;
            e.code = 0;
            p.forEachObjectField(ev, key, [&](std::string_view k, od::value& x) {
              if (k == "kind") p.string(x, k, e.kind);
              else if (k == "object") e.object = p.idOrNull(x, k);
              else if (k == "code") e.code = p.smallInt(x, k);
            });
          });
          s.events.resize(n);
          req.see(kEvents);
        }
        return;
      case 8:
        if (key == "carrying") {
          s.carrying = p.idOrNull(v, key);
          req.see(kCarrying);
        } else if (key == "triggers") {
          parseTriggers(p, v, s);
        } else if (key == "features") {
          parseFeatures(p, v, s, h);
        }
        return;
      case 9:
        if (key == "safe_stop") {
          s.safe_stop = !p.isNull(v, key);
          if (s.safe_stop) p.string(v, key, s.safe_stop_reason);
          else s.safe_stop_reason.clear();
          req.see(kSafeStop);
        } else if (key == "obstacles") {
          if (p.obstacleArray(v, s.obstacles)) return;
          p.forEachElement(v, key, [&](od::value& o) {
            double xyr[3];
            p.numbers(o, key, xyr, 3);
            s.obstacles.emplace_back(Vec2{xyr[0], xyr[1]}, xyr[2]);
          });
        }
        return;
      case 10:
        if (key == "collisions") {
          s.collisions = p.integer(v, key);
          req.see(kCollisions);
        }
        return;
      case 11:
        if (key == "transitions") {
          std::size_t n = 0;
          p.forEachElement(v, key, [&](od::value& tv) {
            if (n == s.transitions.size()) s.transitions.emplace_back();
            p.string(tv, key, s.transitions[n++]);
          });
          s.transitions.resize(n);
          req.see(kTransitions);
        } else if (key == "num_objects") {
          s.num_objects = p.smallInt(v, key, 0);
          req.see(kNumObjects);
        }
        return;
      case 12:
        if (key == "in_collision") {
          s.in_collision = p.boolean(v, key);
          req.see(kInCollision);
        }
        return;
      case 13:
        if (key == "num_obstacles") {
          s.num_obstacles = p.smallInt(v, key, 0);
          req.see(kNumObstacles);
        }
        return;
      default:
        return;  // "state", "assemblage" (shorthands of fsa[0]) and keys this version does not know
    }
  });
  req.check(p, "a step");
  if (q_at) checkQ(p, q_at, s, h);
}

// ---- the step record in the writer's own shape, without simdjson -----------------------------------
//
// RunLogWriter::step writes every record with the same keys in the same order, no blanks, plain
// strings and numbers. A line in exactly that shape is read here in one pass over its bytes, straight
// into the RunLogStep: what the general path gives for it, value for value (numbers correctly rounded
// as std::from_chars rounds them). The grammar accepted is a strict subset of JSON — strings of
// printable ASCII without escapes, numbers in JSON's form, the keys in the writer's order, nothing
// after the closing '}' — so every line it accepts is one the general path reads without error and
// to the same values. Anything else (blanks, escapes, non-ASCII text, another key order, unknown
// keys, a value out of range, a "q" decision outside the header's tables, a malformed line) returns
// false and the line goes to the general path, which reports errors as before. The caller's step may
// then hold part of the line's values: the general path sets again every field its field set reads.
// This is the reader's hot path for `casebase train` and `rltrain q`: the
// general path walks each of a record's ~100 tokens through simdjson's on-demand iterator.
class WriterShape {
 public:
  WriterShape(const char* begin, std::size_t len) : p_(begin), end_(begin + len) {}

  bool step(RunLogStep& s, const RunLogHeader& h) {
    const int num_robots = static_cast<int>(h.robots.size());
    std::int64_t v = 0;
    if (!(key("{\"type\":\"step\",\"step\":") && integer(s.step) && s.step >= 0 && key(",\"t\":") && number(s.t) &&
          key(",\"robot\":") && integer(v) && v >= 0 && v < num_robots))
      return false;
    s.robot = static_cast<int>(v);
    if (!(key(",\"pose\":{\"x\":") && number(s.x) && key(",\"y\":") && number(s.y) && key(",\"heading\":") &&
          number(s.heading_deg) && key("},\"goal\":")))
      return false;
    if (key("null")) {
      s.goal.reset();
    } else {
      double g[2];
      if (!(pair(g))) return false;
      s.goal = Vec2{g[0], g[1]};
    }
    if (!(key(",\"fsa\":[") && fsas(s.fsas) && key(",\"state\":") && skipString() && key(",\"assemblage\":") &&
          skipString() && key(",\"transitions\":[") && strings(s.transitions) && key(",\"cmd\":")))
      return false;
    double c[2];
    if (!pair(c)) return false;
    s.vx = c[0];
    s.vy = c[1];
    if (!key(",\"safe_stop\":")) return false;
    if (key("null")) {
      s.safe_stop = false;
      s.safe_stop_reason.clear();
    } else {
      if (!string(s.safe_stop_reason)) return false;
      s.safe_stop = true;
    }
    if (!(key(",\"halted\":") && boolean(s.halted) && key(",\"collisions\":") && integer(s.collisions) &&
          key(",\"in_collision\":") && boolean(s.in_collision) && key(",\"events\":[") && events(s.events) &&
          key(",\"carrying\":") && idOrNull(s.carrying) && key(",\"num_obstacles\":") && count(s.num_obstacles) &&
          key(",\"num_objects\":") && count(s.num_objects)))
      return false;
    s.clearOptionalKeys();
    if (key(",\"triggers\":[") && !triggers(s.triggers)) return false;
    if (key(",\"lm\":{\"goal\":") && !lm(s.lm.emplace())) return false;
    if (key(",\"cbr\":{\"case\":") && !cbr(s.cbr.emplace())) return false;
    if (key(",\"features\":{\"density\":[")) {
      if (!(h.features && features(s.density, h.features->regions) && key(",\"distance\":[") &&
            features(s.distance, h.features->regions) && key("}")))
        return false;
      s.has_features = true;
    }
    if (key(",\"obstacles\":") && !LineParser::obstacleArrayAt(p_, end_, s.obstacles)) return false;
    if (key(",\"q\":[")) {
      // Out of the header's tables: the general path reports it.
      if (!(decisions(s.q) && qDecisionProblem(s, h).empty())) return false;
      s.has_q = true;
    }
    return key("}") && p_ == end_;
  }

 private:
  // The literal `text` (a string literal) next: consumed.
  template <std::size_t N>
  bool key(const char (&text)[N]) {
    constexpr std::size_t n = N - 1;
    if (static_cast<std::size_t>(end_ - p_) < n || std::memcmp(p_, text, n) != 0) return false;
    p_ += n;
    return true;
  }
  bool boolean(bool& b) {
    if (key("true")) b = true;
    else if (key("false")) b = false;
    else return false;
    return true;
  }
  // -?(0|[1-9][0-9]*) with at most 18 digits (so it fits an int64 without overflow).
  bool integer(std::int64_t& out) {
    const char* q = p_;
    const bool negative = q < end_ && *q == '-';
    if (negative) ++q;
    const char* first = q;
    std::uint64_t v = 0;  // unsigned: a long run of digits wraps (defined) and is refused below
    while (q < end_ && *q >= '0' && *q <= '9') v = v * 10 + static_cast<std::uint64_t>(*q++ - '0');
    const auto digits = q - first;
    if (digits == 0 || digits > 18 || (digits > 1 && *first == '0')) return false;
    if (q < end_ && (*q == '.' || *q == 'e' || *q == 'E')) return false;
    const auto value = static_cast<std::int64_t>(v);  // < 10^18
    out = negative ? -value : value;
    p_ = q;
    return true;
  }
  bool count(int& out) {  // an int >= 0
    std::int64_t v = 0;
    if (!integer(v) || v < 0 || v > std::numeric_limits<int>::max()) return false;
    out = static_cast<int>(v);
    return true;
  }
  bool idOrNull(int& out) {
    if (key("null")) {
      out = -1;
      return true;
    }
    return count(out);
  }
  // A JSON number: the plain decimals the writer prints converted in place, other forms (exponents,
  // more than 19 digits) by std::from_chars over the token, which must match JSON's grammar.
  bool number(double& out) {
    const char* q = p_;
    if (LineParser::plainDecimal(q, end_, out)) {
      p_ = q;
      return true;
    }
    q = p_;
    auto digits = [&] {
      const char* d = q;
      while (q < end_ && *q >= '0' && *q <= '9') ++q;
      return q - d;
    };
    if (q < end_ && *q == '-') ++q;
    const char* int_begin = q;
    const auto int_digits = digits();
    if (int_digits == 0 || (int_digits > 1 && *int_begin == '0')) return false;
    if (q < end_ && *q == '.') {
      ++q;
      if (digits() == 0) return false;
    }
    if (q < end_ && (*q == 'e' || *q == 'E')) {
      ++q;
      if (q < end_ && (*q == '+' || *q == '-')) ++q;
      if (digits() == 0) return false;
    }
    auto [stop, ec] = std::from_chars(p_, q, out);
    if (ec != std::errc() || stop != q) return false;
    p_ = q;
    return true;
  }
  bool pair(double* out) {
    return key("[") && number(out[0]) && key(",") && number(out[1]) && key("]");
  }
  // "..." of printable ASCII without '"' or '\\' (anything else goes to the general path).
  bool stringView(std::string_view& out) {
    if (p_ >= end_ || *p_ != '"') return false;
    const char* first = p_ + 1;
    const char* q = first;
    while (q < end_ && *q != '"') {
      const auto c = static_cast<unsigned char>(*q);
      if (c < 0x20 || c > 0x7e || c == '\\') return false;
      ++q;
    }
    if (q >= end_) return false;
    out = std::string_view(first, static_cast<std::size_t>(q - first));
    p_ = q + 1;
    return true;
  }
  bool string(std::string& out) {
    std::string_view v;
    if (!stringView(v)) return false;
    out.assign(v.data(), v.size());
    return true;
  }
  bool skipString() {
    std::string_view v;
    return stringView(v);
  }
  // The rest of an array after its '[', through its ']': `element(out[i])` reads each element, reusing
  // the vector's existing entries (their strings keep their capacity).
  template <class T, class Element>
  bool list(std::vector<T>& out, Element element) {
    std::size_t n = 0;
    if (!key("]")) {
      do {
        if (n == out.size()) out.emplace_back();
        if (!element(out[n++])) return false;
      } while (key(","));
      if (!key("]")) return false;
    }
    out.resize(n);
    return true;
  }
  bool strings(std::vector<std::string>& out) {
    return list(out, [this](std::string& v) { return string(v); });
  }
  bool fsas(std::vector<RunLogStep::FsaState>& out) {
    return list(out, [this](RunLogStep::FsaState& f) {
      return key("{\"fsa\":") && string(f.fsa) && key(",\"state\":") && string(f.state) && key(",\"task\":") &&
             string(f.task) && key("}");
    });
  }
  bool triggers(std::vector<RunLogStep::TriggerValue>& out) {
    return list(out, [this](RunLogStep::TriggerValue& t) {
      return key("[") && string(t.rule) && key(",") && string(t.trigger) && key(",") && boolean(t.value) && key("]");
    });
  }
  // After `"lm":{"goal":`.
  bool lm(RunLogStep::LmParams& m) {
    return number(m.goal) && key(",\"obstacle\":") && number(m.obstacle) && key(",\"wander\":") && number(m.wander) &&
           key(",\"sphere\":") && number(m.sphere) && key(",\"persistence\":") && count(m.persistence) &&
           key(",\"situation\":") && string(m.situation) && key("}");
  }
  // After `"cbr":{"case":`.
  bool cbr(RunLogStep::CbrParams& c) {
    std::int64_t id = 0;
    if (!(integer(id) && id >= std::numeric_limits<int>::min() && id <= std::numeric_limits<int>::max() &&
          key(",\"outputs\":[")))
      return false;
    c.case_id = static_cast<int>(id);
    for (std::size_t i = 0; i < c.outputs.size(); ++i)
      if (!((i == 0 || key(",")) && number(c.outputs[i]))) return false;
    return key("]}");
  }
  // The rest of a "density" or "distance" array after its '[': exactly n numbers.
  bool features(std::vector<double>& out, int n) {
    out.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      if (!((i == 0 || key(",")) && number(out[static_cast<std::size_t>(i)]))) return false;
    return key("]");
  }
  bool decisions(std::vector<RunLogStep::QDecision>& out) {
    return list(out, [this](RunLogStep::QDecision& d) {
      return key("{\"learner\":") && count(d.learner) && key(",\"state\":") && count(d.state) &&
             key(",\"action\":") && count(d.action) && key(",\"reward\":") && number(d.reward) &&
             key(",\"update\":") && boolean(d.update) && key("}");
    });
  }
  bool events(std::vector<RunLogStep::EventRec>& out) {
    return list(out, [this](RunLogStep::EventRec& e) {
      std::int64_t code = 0;
      if (!(key("{\"kind\":") && string(e.kind) && key(",\"object\":") && idOrNull(e.object) && key(",\"code\":") &&
            integer(code) && code >= std::numeric_limits<int>::min() && code <= std::numeric_limits<int>::max() &&
            key("}")))
        return false;
      e.code = static_cast<int>(code);
      return true;
    });
  }

  const char* p_;
  const char* end_;
};

void parseFooter(LineParser& p, RunLogFooter& f) {
  enum { kOutcome, kCompleted, kSteps, kSimTime, kDistance, kCollisions, kVisited, kTotal, kRobots };
  static constexpr const char* kKeys[] = {"outcome",    "completed",      "steps",
                                          "sim_time",   "distance",       "collisions",
                                          "states_visited", "states_total", "robots"};
  Required req{kKeys};
  f = RunLogFooter{};
  std::string outcome;
  p.fields([&](std::string_view key, od::value& v) {
    if (key == "outcome") {
      const char* at = p.location(v);
      p.string(v, key, outcome);
      if (outcome != "completed" && outcome != "max_steps") {
        p.failAt(at, fmt::format("\"outcome\": \"{}\" is neither \"completed\" nor \"max_steps\"", outcome));
      }
      req.see(kOutcome);
    } else if (key == "completed") {
      f.completed = p.boolean(v, key);
      req.see(kCompleted);
    } else if (key == "steps") {
      f.steps = p.integer(v, key);
      req.see(kSteps);
    } else if (key == "sim_time") {
      f.sim_time = p.number(v, key);
      req.see(kSimTime);
    } else if (key == "distance") {
      f.distance = p.number(v, key);
      req.see(kDistance);
    } else if (key == "collisions") {
      f.collisions = p.integer(v, key);
      req.see(kCollisions);
    } else if (key == "states_visited") {
      f.states_visited = p.smallInt(v, key, 0);
      req.see(kVisited);
    } else if (key == "states_total") {
      f.states_total = p.smallInt(v, key, 0);
      req.see(kTotal);
    } else if (key == "robots") {
      p.forEachElement(v, key, [&](od::value& rv) {
        RunLogFooter::RobotRec& r = f.robots.emplace_back();
        p.forEachObjectField(rv, key, [&](std::string_view k, od::value& x) {
          if (k == "name") p.string(x, k, r.name);
          else if (k == "completed") r.completed = p.boolean(x, k);
          else if (k == "final_state") p.string(x, k, r.final_state);
          else if (k == "steps") r.steps = p.integer(x, k);
          else if (k == "distance") r.distance = p.number(x, k);
          else if (k == "collisions") r.collisions = p.integer(x, k);
          else if (k == "states_visited") r.states_visited = p.smallInt(x, k, 0);
          else if (k == "states_total") r.states_total = p.smallInt(x, k, 0);
        });
      });
      req.see(kRobots);
    }
  });
  req.check(p, "the footer");
  if ((outcome == "completed") != f.completed) p.failAt(nullptr, "footer: \"outcome\" and \"completed\" disagree");
}

constexpr std::size_t kMinBuffer = 4096;

}  // namespace

struct RunLogReader::Impl {
  std::string path;
  RunLogReaderOptions options;
  std::FILE* file = nullptr;
  std::unique_ptr<char[]> buffer;  // options.buffer_bytes + simdjson::SIMDJSON_PADDING
  std::size_t begin = 0;           // unread bytes are [begin, end)
  std::size_t end = 0;
  std::size_t scanned = 0;         // [begin, scanned) holds no newline
  bool eof = false;
  std::int64_t line_no = 0;
  std::uint64_t bytes = 0;
  std::int64_t fast_steps = 0;     // step lines the writer-shape scan read
  od::parser parser;
  LineParser line;
  RunLogHeader header;
  std::optional<RunLogFooter> footer;
  bool done = false;
  std::optional<Error> failure;

  Impl(std::string p, const RunLogReaderOptions& o)
      : path(std::move(p)), options(o), parser(o.buffer_bytes), line(path, parser) {}
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (file) std::fclose(file);
  }

  [[noreturn]] void fail(int line_number, int col, std::string message, ErrorCode code = ErrorCode::kBadInput) {
    throw InputError{Error{code, std::move(message), SourceLocation{path, line_number, col}}};
  }

  // The next line, without its '\n', as [ptr, ptr + len); false at the end of the file.
  bool nextLine(const char*& ptr, std::size_t& len) {
    const std::size_t cap = options.buffer_bytes;
    for (;;) {
      char* base = buffer.get();
      if (void* nl = std::memchr(base + scanned, '\n', end - scanned)) {
        ptr = base + begin;
        len = static_cast<std::size_t>(static_cast<char*>(nl) - ptr);
        begin = scanned = begin + len + 1;
        bytes += len + 1;
        ++line_no;
        return true;
      }
      scanned = end;
      if (eof) {
        if (begin == end) return false;
        fail(lineNumber(line_no + 1), static_cast<int>(end - begin) + 1,
             "the last line has no newline (a truncated log?)");
      }
      if (begin > 0) {
        std::memmove(base, base + begin, end - begin);
        end -= begin;
        scanned -= begin;
        begin = 0;
      }
      if (end == cap) {
        fail(lineNumber(line_no + 1), 1,
             fmt::format("line longer than {} bytes (the reader's buffer size)", cap));
      }
      std::size_t n = std::fread(base + end, 1, cap - end, file);
      if (n == 0) {
        if (std::ferror(file)) fail(0, 0, fmt::format("cannot read: {}", std::strerror(errno)), ErrorCode::kIo);
        eof = true;
      }
      end += n;
    }
  }

  // Parses the next line; returns its type. `step` receives a step record, `footer` a footer.
  bool nextRecord(RecordType& type, RunLogStep& step) {
    const char* ptr = nullptr;
    std::size_t len = 0;
    if (!nextLine(ptr, len)) return false;
    const char* allocated_end = buffer.get() + options.buffer_bytes + simdjson::SIMDJSON_PADDING;
    const auto capacity = static_cast<std::size_t>(allocated_end - ptr);
    // Both field sets: the scan reads every field, which kQLearning's callers may ignore.
    if (options.writer_shape_fast_path && line_no > 1 && WriterShape(ptr, len).step(step, header)) {
      ++fast_steps;
      type = RecordType::kStep;
      return true;
    }
    type = line.start(ptr, len, capacity, line_no);
    switch (type) {
      case RecordType::kHeader:
        if (line_no != 1) line.failAt(ptr, "a second header record");
        parseHeader(line, header);
        break;
      case RecordType::kStep:
        if (line_no == 1) line.failAt(ptr, "the first record must be the header");
        parseStep(line, step, header, options.fields == RunLogFields::kAll);
        break;
      case RecordType::kFooter:
        if (line_no == 1) line.failAt(ptr, "the first record must be the header");
        parseFooter(line, footer.emplace());
        break;
    }
    line.finish();
    return true;
  }

  void readHeader() {
    RecordType type{};
    RunLogStep unused;
    if (!nextRecord(type, unused)) fail(1, 1, "empty file: a run log starts with a header record");
  }

  bool nextStep(RunLogStep& step) {
    RecordType type{};
    if (!nextRecord(type, step)) {
      if (options.require_footer) {
        fail(lineNumber(line_no + 1), 1, "the log ends without a footer (a truncated log?)");
      }
      return false;
    }
    if (type == RecordType::kStep) return true;
    // The footer: nothing may follow it.
    const std::int64_t footer_line = line_no;
    RunLogStep after;
    if (nextRecord(type, after)) {
      fail(lineNumber(line_no), 1, fmt::format("a record after the footer (line {})", footer_line));
    }
    return false;
  }
};

RunLogReader::RunLogReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RunLogReader::RunLogReader(RunLogReader&&) noexcept = default;
RunLogReader& RunLogReader::operator=(RunLogReader&&) noexcept = default;
RunLogReader::~RunLogReader() = default;

Expected<RunLogReader> RunLogReader::open(const std::string& path, const RunLogReaderOptions& options) {
  if (options.buffer_bytes < kMinBuffer || options.buffer_bytes > (std::size_t{1} << 30)) {
    return Error{ErrorCode::kUsage, fmt::format("run log buffer of {} bytes: expected 4 KiB to 1 GiB",
                                                options.buffer_bytes), {}};
  }
  auto impl = std::make_unique<Impl>(path, options);
  impl->file = std::fopen(path.c_str(), "rb");
  if (!impl->file) {
    return Error{ErrorCode::kIo, fmt::format("cannot open: {}", std::strerror(errno)), SourceLocation{path, 0, 0}};
  }
  impl->buffer = std::make_unique<char[]>(options.buffer_bytes + simdjson::SIMDJSON_PADDING);
  if (auto e = impl->parser.allocate(options.buffer_bytes)) {
    return Error{ErrorCode::kInternal, fmt::format("simdjson: {}", simdjson::error_message(e)), {}};
  }
  try {
    impl->readHeader();
  } catch (InputError& e) {
    return std::move(e.error);
  }
  return RunLogReader(std::move(impl));
}

const RunLogHeader& RunLogReader::header() const { return impl_->header; }
const std::optional<RunLogFooter>& RunLogReader::footer() const { return impl_->footer; }
std::int64_t RunLogReader::line() const { return impl_->line_no; }
std::uint64_t RunLogReader::bytesRead() const { return impl_->bytes; }
std::int64_t RunLogReader::writerShapeSteps() const { return impl_->fast_steps; }

Expected<bool> RunLogReader::next(RunLogStep& step) {
  Impl& m = *impl_;
  if (m.failure) return *m.failure;
  if (m.done) return false;
  try {
    if (m.nextStep(step)) return true;
    m.done = true;
    return false;
  } catch (InputError& e) {
    m.failure = e.error;
    return std::move(e.error);
  }
}

Expected<void> readRunLog(const std::string& path, const RunLogVisitor& visitor, const RunLogReaderOptions& options) {
  auto reader = RunLogReader::open(path, options);
  if (!reader) return reader.error();
  if (visitor.on_header) {
    if (auto r = visitor.on_header(reader->header()); !r) return r;
  }
  RunLogStep step;
  for (;;) {
    auto more = reader->next(step);
    if (!more) return more.error();
    if (!*more) break;
    if (visitor.on_step) {
      if (auto r = visitor.on_step(step); !r) return r;
    }
  }
  if (visitor.on_footer && reader->footer()) return visitor.on_footer(*reader->footer());
  return {};
}

}  // namespace mforge::sim
