// Learned Q-tables and case libraries in mforge's file formats (learned_files.hpp).
#include "mforge/runtime/learned_files.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace mforge::runtime {
namespace {

// A minimal JSON emitter onto a stdio stream. It places the separators and the indentation (one
// space per level; an inline container keeps its members on one line), and remembers the first
// failure (a non-finite number, a failed write) while going on, so no write needs a check of its own.
class JsonOut {
 public:
  explicit JsonOut(std::FILE* out) : out_(out) {}
  bool ok() const { return ok_ && depth_ == 0 && std::ferror(out_) == 0; }

  void open(char bracket, bool inline_members = false) {
    std::fputc(bracket, out_);
    if (depth_ == kMaxDepth) {
      ok_ = false;
      return;
    }
    level_[depth_++] = Level{bracket == '{' ? '}' : ']', inline_members, 0};
  }
  void close() {
    if (depth_ == 0) {
      ok_ = false;
      return;
    }
    const Level l = level_[--depth_];
    if (!l.inline_members && l.members > 0) newline();
    std::fputc(l.closing, out_);
    if (depth_ == 0) std::fputc('\n', out_);
  }
  // The next member: of an object, with its key; of an array, without.
  void key(const char* name) {
    next();
    string(name);
    std::fputs(": ", out_);
  }
  void item() { next(); }

  template <class T>
  void field(const char* name, const T& value) {
    key(name);
    write(value);
  }
  void write(const char* s) { string(s); }
  void write(bool v) { std::fputs(v ? "true" : "false", out_); }
  void write(int v) { std::fprintf(out_, "%d", v); }
  void write(long long v) { std::fprintf(out_, "%lld", v); }
  void write(double v) {
    if (!std::isfinite(v)) {
      ok_ = false;
      std::fputs("null", out_);
      return;
    }
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    std::fwrite(buf, 1, static_cast<std::size_t>(r.ptr - buf), out_);
  }
  // A double that holds a whole number (a whole-number case output), written as an integer.
  void whole(double v) {
    if (!(std::fabs(v) <= 1e15)) {  // also false for NaN
      ok_ = false;
      std::fputs("null", out_);
      return;
    }
    write(static_cast<long long>(v));
  }

 private:
  struct Level {
    char closing;
    bool inline_members;
    int members;
  };
  static constexpr int kMaxDepth = 8;

  void newline() {
    std::fputc('\n', out_);
    for (int d = 0; d < depth_; ++d) std::fputc(' ', out_);
  }
  void next() {
    if (depth_ == 0) {
      ok_ = false;
      return;
    }
    Level& l = level_[depth_ - 1];
    if (l.members++ > 0) std::fputc(',', out_);
    if (!l.inline_members) newline();
    else if (l.members > 1) std::fputc(' ', out_);
  }
  void string(const char* s) {
    std::fputc('"', out_);
    for (; *s; ++s) {
      const unsigned char c = static_cast<unsigned char>(*s);
      if (c == '"' || c == '\\') {
        std::fputc('\\', out_);
        std::fputc(c, out_);
      } else if (c < 0x20) {
        std::fprintf(out_, "\\u%04x", c);
      } else {
        std::fputc(c, out_);
      }
    }
    std::fputc('"', out_);
  }

  std::FILE* out_;
  Level level_[kMaxDepth] = {};
  int depth_ = 0;
  bool ok_ = true;
};

}  // namespace

bool writeQTableFile(std::FILE* out, const Executor& ex, const char* mission, const char* robot, double gamma,
                     std::int64_t (*trained_runs)(int learner)) {
  const Program& p = ex.program();
  JsonOut j(out);
  j.open('{');
  j.field("format", "mforge-qtable");
  j.field("version", 1);
  j.field("mission", mission);
  j.key("tables");
  j.open('[');
  for (int i = 0; i < ex.numQLearners(); ++i) {
    const QLearnEntry& q = ex.qLearner(i);
    j.item();
    j.open('{');
    j.field("robot", robot);
    j.field("learner", i);
    j.field("states", q.num_states);
    j.field("actions", q.num_actions);
    // The names are informational; a program built without them leaves the lists out.
    auto names = [&](const char* key, const std::vector<std::string>& all, int first, int n) {
      if (first < 0 || n < 0 || static_cast<std::size_t>(first) + static_cast<std::size_t>(n) > all.size()) return;
      j.key(key);
      j.open('[', true);
      for (int k = 0; k < n; ++k) {
        j.item();
        j.write(all[static_cast<std::size_t>(first + k)].c_str());
      }
      j.close();
    };
    names("triggers", p.qlearn_trigger_names, q.first_trigger, q.num_triggers);
    names("assemblages", p.qlearn_action_names, q.first_action, q.num_actions);
    j.field("alpha", q.alpha);
    j.field("epsilon", q.epsilon);
    j.field("gamma", gamma);
    j.field("runs", static_cast<long long>(trained_runs ? trained_runs(i) : 0) + 1);
    j.key("q");
    j.open('[');
    const double* v = ex.qValues(i);
    for (int s = 0; s < q.num_states; ++s) {
      j.item();
      j.open('[', true);
      for (int a = 0; a < q.num_actions; ++a) {
        j.item();
        j.write(v[static_cast<std::size_t>(s) * static_cast<std::size_t>(q.num_actions) + static_cast<std::size_t>(a)]);
      }
      j.close();
    }
    j.close();
    j.close();
  }
  j.close();
  j.close();
  return j.ok();
}

std::string cbrCaseName(const Executor& ex, std::size_t k) {
  const Program& p = ex.program();
  const std::vector<CbrCase>& lib = ex.cbr().library();
  const int id = k < lib.size() ? lib[k].id : 0;
  if (k < p.cbr_cases.size()) {
    if (k < p.cbr_case_names.size() && !p.cbr_case_names[k].empty()) return p.cbr_case_names[k];
    return "DEFAULT*" + std::to_string(id);  // the tool's name for a case it knows no name of
  }
  return "LEARNED*" + std::to_string(id);
}

bool writeCaseLibraryFile(std::FILE* out, const Executor& ex) {
  if (!ex.program().uses_cbr) return false;
  const std::vector<CbrCase>& lib = ex.cbr().library();
  JsonOut j(out);
  j.open('{');
  j.field("format", "mforge-cases");
  j.field("version", 1);
  j.field("modifiable", true);
  j.field("regions", lib.empty() ? 0 : lib.front().features.spatial.num_regions);
  j.key("cases");
  j.open('[');
  for (std::size_t i = 0; i < lib.size(); ++i) {
    const CbrCase& c = lib[i];
    const CbrSpatial& s = c.features.spatial;
    j.item();
    j.open('{');
    j.field("id", c.id);
    j.field("name", cbrCaseName(ex, i).c_str());
    j.field("type", 1);
    j.key("features");
    j.open('{');
    j.field("goal_distance", s.goal_distance);
    j.key("regions");
    j.open('[');
    const int regions = s.num_regions < 0 ? 0 : (s.num_regions > kCbrMaxRegions ? kCbrMaxRegions : s.num_regions);
    for (int r = 0; r < regions; ++r) {
      j.item();
      j.open('{', true);
      j.field("density", s.density[r]);
      j.field("distance", s.distance[r]);
      j.close();
    }
    j.close();
    j.field("short_term", c.features.short_term);
    j.field("long_term", c.features.long_term);
    j.field("case_time", c.features.case_time);
    j.close();
    j.key("outputs");
    j.open('{');
    for (int k = 0; k < kCbrOutputs; ++k) {
      const CbrOutputSpec& spec = cbrOutputSpec(k);
      // Whole-number outputs as integers (the reader requires it); the runtime keeps them whole.
      auto value = [&](const char* key, double v) {
        j.key(key);
        if (spec.is_int) j.whole(v);
        else j.write(v);
      };
      j.key(spec.name);
      j.open('{', true);
      value("value", c.out[k]);
      j.field("adapt", c.adapt[k]);
      if (c.has_adaptation) value("adaptation", c.adaptation[k]);
      j.close();
    }
    j.close();
    j.field("success", c.success);
    j.field("heuristic_threshold", c.heur_thresh);
    j.field("improvement", c.improvement);
    if (c.uses != 0 || c.activation != 0.0) {  // as casebase's writer: the statistics when there are any
      j.field("uses", static_cast<long long>(c.uses));
      j.field("activation", c.activation);
    }
    j.close();
  }
  j.close();
  j.close();
  return j.ok();
}

}  // namespace mforge::runtime
