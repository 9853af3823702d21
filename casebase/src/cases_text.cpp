// MissionLab's `.cases` text format (docs/formats/cases.md): one "value - Label" entry per line.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <string>

#include <fmt/format.h>

#include "mforge/casebase/case_library.hpp"

namespace mforge::casebase {
namespace {

namespace rt = mforge::runtime;

// One entry: its first token (the value) and the label after " - ", with their positions.
struct Entry {
  std::string_view value;
  std::string_view label;
  int line = 0, value_col = 0, label_col = 0;
};

class Reader {
 public:
  Reader(std::string_view text, const std::string& file) : text_(text), file_(file) {}
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(int line, int col, std::string message) const {
    throw InputError{badInput(SourceLocation{file_, line, col}, std::move(message))};
  }

  // The next non-blank line, split into its first token and the rest; false at the end of the text.
  bool next(Entry& e) {
    while (pos_ < text_.size()) {
      std::size_t end = text_.find('\n', pos_);
      if (end == std::string_view::npos) end = text_.size();
      std::string_view line = text_.substr(pos_, end - pos_);
      int number = ++line_;
      pos_ = end + 1;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      std::size_t b = line.find_first_not_of(" \t");
      if (b == std::string_view::npos) continue;
      std::size_t t = line.find_first_of(" \t", b);
      if (t == std::string_view::npos) t = line.size();
      e.value = line.substr(b, t - b);
      e.line = number;
      e.value_col = static_cast<int>(b) + 1;
      std::size_t l = line.find_first_not_of(" \t", t);
      if (l == std::string_view::npos) {
        e.label = {};
        e.label_col = static_cast<int>(line.size()) + 1;
      } else {
        std::size_t r = line.find_last_not_of(" \t");
        e.label = line.substr(l, r - l + 1);
        e.label_col = static_cast<int>(l) + 1;
      }
      return true;
    }
    return false;
  }

  // The next entry, which must carry `label` ("- Case ID"; "" for a line that is only a value).
  Entry expect(std::string_view label) {
    Entry e;
    if (!next(e))
      fail(line_ + 1, 1, label.empty() ? std::string("unexpected end of file")
                                       : fmt::format("unexpected end of file: expected '... {}'", label));
    if (e.label != label) {
      if (label.empty()) fail(e.line, e.label_col, fmt::format("unexpected '{}' after the value", e.label));
      fail(e.line, e.label_col,
           e.label.empty() ? fmt::format("expected '{}' after '{}'", label, e.value)
                           : fmt::format("expected '{}', found '{}'", label, e.label));
    }
    return e;
  }

  // "Adaptation:" stands alone on its line.
  void expectWord(std::string_view word) {
    Entry e;
    if (!next(e)) fail(line_ + 1, 1, fmt::format("unexpected end of file: expected '{}'", word));
    if (e.value != word || !e.label.empty()) fail(e.line, e.value_col, fmt::format("expected '{}'", word));
  }

  double number(const Entry& e) const {
    std::string s(e.value);
    char* end = nullptr;
    errno = 0;
    double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(v))
      fail(e.line, e.value_col, fmt::format("'{}' is not a finite number", e.value));
    return v;
  }

  long integer(const Entry& e, long lo, long hi) const {
    std::string s(e.value);
    char* end = nullptr;
    errno = 0;
    long v = std::strtol(s.c_str(), &end, 10);
    if (end == s.c_str() || *end != '\0' || errno == ERANGE)
      fail(e.line, e.value_col, fmt::format("'{}' is not a whole number", e.value));
    if (v < lo || v > hi) fail(e.line, e.value_col, fmt::format("{} is outside [{}, {}]", v, lo, hi));
    return v;
  }

  bool atEnd() {
    Entry e;
    std::size_t save_pos = pos_;
    int save_line = line_;
    bool more = next(e);
    if (more) {
      extra_ = e;
      return false;
    }
    pos_ = save_pos;
    line_ = save_line;
    return true;
  }
  const Entry& extra() const { return extra_; }

 private:
  std::string_view text_;
  std::string file_;
  std::size_t pos_ = 0;
  int line_ = 0;
  Entry extra_;
};

// Feature names and ids in the order MissionLab writes them.
constexpr const char* kGoal = "Goal_Distance";
constexpr const char* kDensity = "Region_Density";
constexpr const char* kDistance = "Region_Distance";
constexpr const char* kShort = "ShortTerm_Motion";
constexpr const char* kLong = "LongTerm_Motion";
constexpr const char* kTime = "Case_Time";

Feature readFeature(Reader& r, const char* name, int id) {
  Entry n = r.expect("- Name");
  if (n.value != name) r.fail(n.line, n.value_col, fmt::format("expected feature '{}', found '{}'", name, n.value));
  Feature f;
  f.value = r.number(r.expect("- Value"));
  f.prob = r.number(r.expect("- Prob"));
  f.importance = r.number(r.expect("- ImportDegree"));
  f.membership = r.number(r.expect("- Membership Degree"));
  Entry i = r.expect("- Feature ID");
  if (r.integer(i, -1000000, 1000000) != id)
    r.fail(i.line, i.value_col, fmt::format("feature '{}' must have ID {}, found {}", name, id, i.value));
  return f;
}

// `ids`: the ids read so far (they are unique); `regions` > 0: the first case's number of regions.
// Reads one case; `*at` is where it starts (its CaseType line).
Case readCase(Reader& r, std::set<int>& ids, std::size_t regions, SourceLocation* at) {
  Case c;
  Entry case_type = r.expect("- CaseType");
  *at = SourceLocation{r.file(), case_type.line, case_type.value_col};
  c.type = static_cast<int>(r.integer(case_type, -1000000, 1000000));
  Entry id = r.expect("- Case ID");
  c.id = static_cast<int>(r.integer(id, 0, 1000000000));
  if (!ids.insert(c.id).second) r.fail(id.line, id.value_col, fmt::format("case ID {} is used twice", c.id));
  c.name = std::string(r.expect("- CaseName").value);
  Entry size = r.expect("- Features Vector Size");
  long n = r.integer(size, 0, 1000000);
  if (n < 6 || n % 2 != 0 || (n - 4) / 2 > kMaxRegions)
    r.fail(size.line, size.value_col,
           fmt::format("a feature vector has 4 + 2N entries for N in [1, {}] regions; found {}", kMaxRegions, n));
  if (regions > 0 && static_cast<std::size_t>((n - 4) / 2) != regions)
    r.fail(size.line, size.value_col,
           fmt::format("this case has {} regions, the cases before it {}", (n - 4) / 2, regions));
  c.goal_distance = readFeature(r, kGoal, 0);
  c.regions.resize(static_cast<std::size_t>((n - 4) / 2));
  for (Region& g : c.regions) {
    g.density = readFeature(r, kDensity, 1);
    g.distance = readFeature(r, kDistance, 1);
  }
  c.short_term = readFeature(r, kShort, 2);
  c.long_term = readFeature(r, kLong, 3);
  c.case_time = readFeature(r, kTime, 4);
  Entry outs = r.expect("- Output Vector Size");
  if (r.integer(outs, 0, 1000000) != rt::kCbrOutputs)
    r.fail(outs.line, outs.value_col, fmt::format("a case has {} outputs, found {}", rt::kCbrOutputs, outs.value));
  bool seen[rt::kCbrOutputs] = {};
  for (int k = 0; k < rt::kCbrOutputs; ++k) {
    Entry key = r.expect("- StringID");
    std::string name(key.value);
    int index = rt::cbrOutputIndex(name.c_str());
    if (index < 0) r.fail(key.line, key.value_col, fmt::format("unknown case output '{}'", name));
    if (seen[index]) r.fail(key.line, key.value_col, fmt::format("case output '{}' given twice", name));
    seen[index] = true;
    const rt::CbrOutputSpec& spec = rt::cbrOutputSpec(index);
    Entry type = r.expect("- Value Type");
    long t = r.integer(type, 0, 2);
    if (t != (spec.is_int ? 2 : 0))
      r.fail(type.line, type.value_col,
             fmt::format("'{}' has value type {} (0 = real, 2 = integer), found {}", name, spec.is_int ? 2 : 0, t));
    Output& o = c.outputs[static_cast<std::size_t>(index)];
    Entry value = r.expect("- Value");
    o.value = spec.is_int ? static_cast<double>(r.integer(value, -1000000000, 1000000000)) : r.number(value);
    o.adapt = r.integer(r.expect("- Adapt"), 0, 1) != 0;
    r.expectWord("Adaptation:");
    Entry adaptation = r.expect("- Value");
    o.adaptation =
        spec.is_int ? static_cast<double>(r.integer(adaptation, -1000000000, 1000000000)) : r.number(adaptation);
    o.has_adaptation = true;
  }
  c.success = r.number(r.expect("- CaseSuccess"));
  c.heur_thresh = r.number(r.expect("- Heuristics Threshold"));
  c.improvement = r.number(r.expect("- Improvement"));
  return c;
}

void writeFeature(std::string& out, const char* name, const Feature& f, int id) {
  out += fmt::format("{} - Name\n{:.6f} - Value\n{:.6f} - Prob\n{:.6f} - ImportDegree\n{:.6f} - Membership Degree\n"
                     "{} - Feature ID\n",
                     name, f.value, f.prob, f.importance, f.membership, id);
}

std::string number(double v, bool is_int) {
  return is_int ? fmt::format("{}", static_cast<long long>(v)) : fmt::format("{:.6f}", v);
}

}  // namespace

Expected<CaseLibrary> readCasesText(std::string_view text, const std::string& file) {
  try {
    Reader r(text, file);
    CaseLibrary lib;
    Entry count = r.expect("");
    long n = r.integer(count, 0, kMaxCases);
    lib.modifiable = r.integer(r.expect("- modifiable library"), 0, 1) != 0;
    // No reserve(n): a short file may claim many cases; each is allocated only once it has been read.
    std::set<int> ids;
    std::vector<SourceLocation> starts;
    for (long i = 0; i < n; ++i) {
      starts.emplace_back();
      lib.cases.push_back(readCase(r, ids, lib.cases.empty() ? 0 : lib.cases.front().regions.size(), &starts.back()));
    }
    if (!r.atEnd())
      r.fail(r.extra().line, r.extra().value_col,
             fmt::format("unexpected '{}' after the last case (the file says {} case(s))", r.extra().value, n));
    if (auto v = validate(lib, file, [&](std::size_t i) { return starts[i]; }); !v) return v.error();
    return lib;
  } catch (const InputError& e) {
    return e.error;
  }
}

Expected<std::string> writeCasesText(const CaseLibrary& lib) {
  if (auto v = validate(lib); !v) return v.error();
  std::string out = fmt::format("{}\n{} - modifiable library\n", lib.cases.size(), lib.modifiable ? 1 : 0);
  for (const Case& c : lib.cases) {
    out += fmt::format("{} - CaseType\n{} - Case ID\n{} - CaseName\n{} - Features Vector Size\n", c.type, c.id, c.name,
                       4 + 2 * c.regions.size());
    writeFeature(out, kGoal, c.goal_distance, 0);
    for (const Region& g : c.regions) {
      writeFeature(out, kDensity, g.density, 1);
      writeFeature(out, kDistance, g.distance, 1);
    }
    writeFeature(out, kShort, c.short_term, 2);
    writeFeature(out, kLong, c.long_term, 3);
    writeFeature(out, kTime, c.case_time, 4);
    out += fmt::format("{} - Output Vector Size\n", rt::kCbrOutputs);
    for (int k = 0; k < rt::kCbrOutputs; ++k) {
      const rt::CbrOutputSpec& spec = rt::cbrOutputSpec(k);
      const Output& o = c.outputs[static_cast<std::size_t>(k)];
      out += fmt::format("{} - StringID\n{} - Value Type\n{} - Value\n{} - Adapt\nAdaptation:\n{} - Value\n", spec.name,
                         spec.is_int ? 2 : 0, number(o.value, spec.is_int), o.adapt ? 1 : 0,
                         number(o.has_adaptation ? o.adaptation : 0.0, spec.is_int));
    }
    out += fmt::format("{:.6f} - CaseSuccess\n{:.6f} - Heuristics Threshold\n{:.6f} - Improvement\n\n", c.success,
                       c.heur_thresh, c.improvement);
  }
  return out;
}

}  // namespace mforge::casebase
