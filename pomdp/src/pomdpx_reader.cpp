// Reader for SARSOP's POMDPX (factored XML), flattened into a Model (docs/formats/pomdp.md).
//
// Each <CondProb>/<Func> becomes a dense table over its variables (parents in <Parent> order, then
// the <Var> for CondProb), filled entry by entry in file order so later entries override earlier
// ones. TBL instances use `*` (the entry applies to every value) and `-` (the table enumerates the
// values, the last `-` varying fastest). The flat state is the Cartesian product of the state
// variables, first declared variable most significant; observations likewise. T(s,a,s') is the
// product of the per-variable conditionals, enumerated over their non-zeros only, so the flat
// matrices are built row by row in column order without a dense |S|x|S| anywhere.
//
// Supported: parents of a next-state variable are the action and previous-slice state variables;
// parents of an observation variable are the action and next-slice state variables; rewards may
// depend on action, state, next state and observation. Not supported (reported as errors): DD
// parameters, a <Var> naming several variables, several action variables, intra-slice parents.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>

#include "io_detail.hpp"
#include "mforge/pomdp/io.hpp"
#include "xml.hpp"

namespace mforge::pomdp {
namespace {

// Factor tables up to this many cells are dense (8 bytes each); larger ones are stored sparsely,
// as long as no single entry writes more than kMaxEntryWrites cells and the table holds at most
// kMaxSparseCells non-zeros.
constexpr std::size_t kMaxDenseCells = std::size_t{1} << 25;
constexpr std::size_t kMaxEntryWrites = std::size_t{1} << 24;
constexpr std::size_t kMaxSparseCells = std::size_t{1} << 27;

enum class Role { kPrev, kCurr, kObs, kAction, kReward };

struct Domain {
  std::vector<std::string> values;
  std::unordered_map<std::string, int> index;
};

struct VarInfo {
  std::string name;
  Role role;
  int group;  // index among state variables (kPrev/kCurr) or observation variables; 0 otherwise
  const Domain* domain;  // nullptr for reward variables
};

struct TextToken {
  std::string_view text;
  xml::Position where;
};

std::vector<TextToken> tokensOf(const xml::Element& e) {
  std::vector<TextToken> out;
  const std::string& t = e.text;
  int line = e.text_where.line, col = e.text_where.col;
  std::size_t i = 0;
  while (i < t.size()) {
    char c = t[i];
    if (c == '\n') {
      ++line;
      col = 1;
      ++i;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      ++col;
      ++i;
    } else {
      std::size_t start = i;
      int start_col = col;
      while (i < t.size() && t[i] != ' ' && t[i] != '\t' && t[i] != '\r' && t[i] != '\n') ++i, ++col;
      out.push_back({std::string_view(t).substr(start, i - start), {line, start_col}});
    }
  }
  return out;
}

// A table over `vars` (row-major, last variable fastest). Dense when it has at most
// kMaxDenseCells cells; otherwise (e.g. the flat T of a big model written by writePomdpx) a map
// of the cells that were set. compile() prepares row access: a row is the distribution over the
// last variable for one assignment of the others.
struct Factor {
  bool present = false;
  std::vector<int> vars;  // ids into the variable table
  std::vector<int> sizes;
  std::vector<std::size_t> strides;
  std::size_t total = 0;
  bool sparse = false;
  std::vector<double> cells;                    // dense storage
  std::unordered_map<std::size_t, double> map;  // sparse storage while filling
  std::vector<std::size_t> keys;                // sparse storage after compile(), sorted
  std::vector<double> key_values;
  // Dense tables with few non-zeros also get a CSR view, so row() does not scan zeros.
  std::vector<std::size_t> row_start;
  std::vector<std::pair<int, double>> nonzeros;
  xml::Position where;

  void set(std::size_t cell, double v) {
    if (!sparse) {
      cells[cell] = v;
    } else if (v == 0.0) {
      map.erase(cell);
    } else {
      map[cell] = v;
    }
  }

  double at(std::size_t cell) const {
    if (!sparse) return cells[cell];
    auto it = std::lower_bound(keys.begin(), keys.end(), cell);
    return it != keys.end() && *it == cell ? key_values[static_cast<std::size_t>(it - keys.begin())] : 0.0;
  }

  void compile() {
    const std::size_t width = static_cast<std::size_t>(sizes.empty() ? 1 : sizes.back());
    if (sparse) {
      std::vector<std::pair<std::size_t, double>> entries(map.begin(), map.end());
      std::unordered_map<std::size_t, double>().swap(map);
      std::sort(entries.begin(), entries.end());
      keys.reserve(entries.size());
      key_values.reserve(entries.size());
      for (const auto& [k, v] : entries) {
        keys.push_back(k);
        key_values.push_back(v);
      }
      return;
    }
    std::size_t nnz = 0;
    for (double c : cells) nnz += c != 0.0 ? 1 : 0;
    if (2 * nnz > cells.size()) return;
    const std::size_t rows = cells.size() / width;
    row_start.assign(rows + 1, 0);
    nonzeros.reserve(nnz);
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t v = 0; v < width; ++v) {
        double p = cells[r * width + v];
        if (p != 0.0) nonzeros.emplace_back(static_cast<int>(v), p);
      }
      row_start[r + 1] = nonzeros.size();
    }
  }

  // The non-zeros (value index, probability) of the row starting at cell `base`.
  void row(std::size_t base, std::vector<std::pair<int, double>>& out) const {
    out.clear();
    const std::size_t width = static_cast<std::size_t>(sizes.back());
    if (sparse) {
      auto it = std::lower_bound(keys.begin(), keys.end(), base);
      for (auto i = static_cast<std::size_t>(it - keys.begin()); i < keys.size() && keys[i] < base + width; ++i) {
        out.emplace_back(static_cast<int>(keys[i] - base), key_values[i]);
      }
    } else if (!row_start.empty()) {
      const std::size_t r = base / width;
      out.assign(nonzeros.begin() + static_cast<std::ptrdiff_t>(row_start[r]),
                 nonzeros.begin() + static_cast<std::ptrdiff_t>(row_start[r + 1]));
    } else {
      for (std::size_t v = 0; v < width; ++v)
        if (cells[base + v] != 0.0) out.emplace_back(static_cast<int>(v), cells[base + v]);
    }
  }
};

class PomdpxReader {
 public:
  PomdpxReader(std::string_view text, const std::string& filename, ReadNotes* notes)
      : text_(text), file_(filename), notes_(notes) {}

  Model run() {
    root_ = xml::parse(text_, file_);
    if (root_.name != "pomdpx") fail(root_.where, fmt::format("root element is <{}>, expected <pomdpx>", root_.name));
    const xml::Element* variables = nullptr;
    const xml::Element* discount = nullptr;
    const xml::Element* initial = nullptr;
    const xml::Element* transition = nullptr;
    const xml::Element* observation = nullptr;
    const xml::Element* reward = nullptr;
    for (const auto& c : root_.children) {
      const xml::Element** slot = nullptr;
      if (c.name == "Description") continue;
      if (c.name == "Discount") slot = &discount;
      else if (c.name == "Variable") slot = &variables;
      else if (c.name == "InitialStateBelief") slot = &initial;
      else if (c.name == "StateTransitionFunction") slot = &transition;
      else if (c.name == "ObsFunction") slot = &observation;
      else if (c.name == "RewardFunction") slot = &reward;
      else fail(c.where, fmt::format("unknown element <{}> in <pomdpx>", c.name));
      if (*slot != nullptr) fail(c.where, fmt::format("duplicate <{}>", c.name));
      *slot = &c;
    }
    if (variables == nullptr) fail(root_.where, "missing <Variable>");
    if (transition == nullptr) fail(root_.where, "missing <StateTransitionFunction>");
    parseVariables(*variables);
    if (!obs_vars_.empty() && observation == nullptr) fail(root_.where, "missing <ObsFunction> (there are observation variables)");
    if (obs_vars_.empty() && observation != nullptr) fail(observation->where, "<ObsFunction> without any <ObsVar>");

    Model m;
    if (discount == nullptr) fail(root_.where, "missing <Discount>");
    m.discount = parseDiscount(*discount);
    const xml::Position number_at = tokensOf(*discount).front().where;  // parseDiscount checked there is one
    m.discount_where = SourceLocation{file_, number_at.line, number_at.col};
    computeSizes(*variables);
    m.states = flatNames(state_domains_);
    m.actions = action_domain_->values;
    if (!obs_vars_.empty()) m.observations = flatNames(obs_domains_);

    parseFactors(*transition, "StateTransitionFunction", Role::kCurr, transition_factors_);
    if (observation != nullptr) parseFactors(*observation, "ObsFunction", Role::kObs, obs_factors_);
    if (initial != nullptr) parseFactors(*initial, "InitialStateBelief", Role::kPrev, initial_factors_);
    if (reward != nullptr) parseRewards(*reward);

    for (std::size_t i = 0; i < state_domains_.size(); ++i) {
      if (!transition_factors_[i].present) {
        fail(transition->where, fmt::format("no <CondProb> for next-state variable '{}'", state_curr_names_[i]));
      }
    }
    for (std::size_t j = 0; j < obs_vars_.size(); ++j) {
      if (!obs_factors_[j].present) {
        fail(observation->where, fmt::format("no <CondProb> for observation variable '{}'", vars_[static_cast<std::size_t>(obs_vars_[j])].name));
      }
    }

    buildTransitions(m);
    if (!obs_vars_.empty()) buildObservations(m);
    buildInitialBelief(m, initial);
    buildRewards(m);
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
  [[noreturn]] void fail(xml::Position at, std::string message) const {
    throw InputError{badInput(SourceLocation{file_, at.line, at.col}, std::move(message))};
  }

  void warn(xml::Position at, std::string message) {
    if (notes_ != nullptr) notes_->warnings.push_back(badInput(SourceLocation{file_, at.line, at.col}, std::move(message)));
  }

  const xml::Element& requireChild(const xml::Element& e, const char* name) const {
    const xml::Element* c = e.child(name);
    if (c == nullptr) fail(e.where, fmt::format("<{}> needs a <{}>", e.name, name));
    return *c;
  }

  std::string requireAttribute(const xml::Element& e, const char* name) const {
    const xml::Attribute* a = e.attribute(name);
    if (a == nullptr) fail(e.where, fmt::format("<{}> needs the attribute {}", e.name, name));
    if (a->value.empty()) fail(a->where, fmt::format("attribute {} of <{}> is empty", name, e.name));
    return a->value;
  }

  double parseDiscount(const xml::Element& e) const {
    auto toks = tokensOf(e);
    if (toks.size() != 1) fail(e.where, "<Discount> must hold one number");
    double d = 0.0;
    if (!detail::parseXmlNumber(toks[0].text, d)) fail(toks[0].where, fmt::format("bad number '{}'", toks[0].text));
    if (!(d >= 0.0 && d <= 1.0)) fail(toks[0].where, fmt::format("discount {} is not in [0, 1]", toks[0].text));
    return d;
  }

  // <ValueEnum>a b c</ValueEnum> or <NumValues>n</NumValues> (values named prefix0 .. prefix{n-1}).
  void parseDomain(const xml::Element& var, Domain& d, const char* prefix, std::size_t limit) {
    const xml::Element* en = var.child("ValueEnum");
    const xml::Element* nv = var.child("NumValues");
    if ((en == nullptr) == (nv == nullptr)) fail(var.where, fmt::format("<{}> needs exactly one of <ValueEnum> or <NumValues>", var.name));
    if (en != nullptr) {
      for (const auto& t : tokensOf(*en)) {
        if (t.text == "*" || t.text == "-") fail(t.where, fmt::format("'{}' cannot be a value name", t.text));
        if (d.values.size() >= limit) fail(t.where, fmt::format("more than {} values", limit));
        auto [it, inserted] = d.index.emplace(std::string(t.text), static_cast<int>(d.values.size()));
        if (!inserted) fail(t.where, fmt::format("duplicate value '{}'", t.text));
        d.values.emplace_back(t.text);
      }
      if (d.values.empty()) fail(en->where, "<ValueEnum> is empty");
      return;
    }
    auto toks = tokensOf(*nv);
    if (toks.size() != 1) fail(nv->where, "<NumValues> must hold one integer");
    std::uint64_t n = 0;
    auto [ptr, ec] = std::from_chars(toks[0].text.data(), toks[0].text.data() + toks[0].text.size(), n);
    if (ec != std::errc() || ptr != toks[0].text.data() + toks[0].text.size() || n == 0) {
      fail(toks[0].where, fmt::format("bad <NumValues> '{}'", toks[0].text));
    }
    if (n > limit) fail(toks[0].where, fmt::format("{} values exceed the limit of {}", n, limit));
    for (std::uint64_t i = 0; i < n; ++i) {
      d.values.push_back(fmt::format("{}{}", prefix, i));
      d.index.emplace(d.values.back(), static_cast<int>(i));
    }
  }

  void addVar(const std::string& name, Role role, int group, const Domain* domain, xml::Position at) {
    if (var_index_.count(name) != 0) fail(at, fmt::format("duplicate variable name '{}'", name));
    var_index_.emplace(name, static_cast<int>(vars_.size()));
    vars_.push_back(VarInfo{name, role, group, domain});
  }

  void parseVariables(const xml::Element& e) {
    // Domains live in deques-by-reserve: pointers into them must stay valid.
    std::size_t n_state = 0, n_obs = 0, n_action = 0;
    for (const auto& c : e.children) {
      if (c.name == "StateVar") ++n_state;
      else if (c.name == "ObsVar") ++n_obs;
      else if (c.name == "ActionVar") ++n_action;
      else if (c.name != "RewardVar") fail(c.where, fmt::format("unknown element <{}> in <Variable>", c.name));
    }
    if (n_state == 0) fail(e.where, "no <StateVar>");
    if (n_action == 0) fail(e.where, "no <ActionVar>");
    state_domains_.reserve(n_state);
    obs_domains_.reserve(n_obs);
    for (const auto& c : e.children) {
      if (c.name == "StateVar") {
        const int group = static_cast<int>(state_domains_.size());
        state_domains_.emplace_back();
        parseDomain(c, state_domains_.back(), "s", kMaxStates);
        std::string prev = requireAttribute(c, "vnamePrev");
        std::string curr = requireAttribute(c, "vnameCurr");
        addVar(prev, Role::kPrev, group, &state_domains_.back(), c.where);
        addVar(curr, Role::kCurr, group, &state_domains_.back(), c.where);
        state_prev_.push_back(static_cast<int>(vars_.size()) - 2);
        state_curr_.push_back(static_cast<int>(vars_.size()) - 1);
        state_curr_names_.push_back(curr);
      } else if (c.name == "ObsVar") {
        const int group = static_cast<int>(obs_domains_.size());
        obs_domains_.emplace_back();
        parseDomain(c, obs_domains_.back(), "o", kMaxObservations);
        addVar(requireAttribute(c, "vname"), Role::kObs, group, &obs_domains_.back(), c.where);
        obs_vars_.push_back(static_cast<int>(vars_.size()) - 1);
      } else if (c.name == "ActionVar") {
        if (action_domain_ != nullptr) fail(c.where, "more than one <ActionVar> is not supported");
        parseDomain(c, action_storage_, "a", kMaxActions);
        action_domain_ = &action_storage_;
        addVar(requireAttribute(c, "vname"), Role::kAction, 0, action_domain_, c.where);
      } else {
        addVar(requireAttribute(c, "vname"), Role::kReward, 0, nullptr, c.where);
      }
    }
  }

  static bool mulChecked(std::size_t a, std::size_t b, std::size_t limit, std::size_t& out) {
    if (a != 0 && b > limit / a) return false;
    out = a * b;
    return out <= limit;
  }

  void computeSizes(const xml::Element& variables) {
    std::size_t s = 1, o = 1;
    for (const auto& d : state_domains_) {
      if (!mulChecked(s, d.values.size(), kMaxStates, s)) {
        fail(variables.where, fmt::format("the product of the state variables exceeds the limit of {} states", kMaxStates));
      }
    }
    for (const auto& d : obs_domains_) {
      if (!mulChecked(o, d.values.size(), kMaxObservations, o)) {
        fail(variables.where, fmt::format("the product of the observation variables exceeds the limit of {} observations", kMaxObservations));
      }
    }
    std::size_t sa = 0;
    if (!mulChecked(s, action_domain_->values.size(), kMaxStateActions, sa)) {
      fail(variables.where, fmt::format("{} states x {} actions exceed the limit of {}", s, action_domain_->values.size(), kMaxStateActions));
    }
    S_ = static_cast<int>(s);
    A_ = static_cast<int>(action_domain_->values.size());
    O_ = obs_domains_.empty() ? 0 : static_cast<int>(o);
    state_stride_.assign(state_domains_.size(), 1);
    for (int i = static_cast<int>(state_domains_.size()) - 2; i >= 0; --i)
      state_stride_[static_cast<std::size_t>(i)] = state_stride_[static_cast<std::size_t>(i) + 1] * static_cast<int>(state_domains_[static_cast<std::size_t>(i) + 1].values.size());
    obs_stride_.assign(obs_domains_.size(), 1);
    for (int j = static_cast<int>(obs_domains_.size()) - 2; j >= 0; --j)
      obs_stride_[static_cast<std::size_t>(j)] = obs_stride_[static_cast<std::size_t>(j) + 1] * static_cast<int>(obs_domains_[static_cast<std::size_t>(j) + 1].values.size());
  }

  // Cartesian product names, first variable most significant, joined with '_'.
  static std::vector<std::string> flatNames(const std::vector<Domain>& domains) {
    std::vector<std::string> names{""};
    for (std::size_t i = 0; i < domains.size(); ++i) {
      std::vector<std::string> next;
      next.reserve(names.size() * domains[i].values.size());
      for (const auto& prefix : names)
        for (const auto& v : domains[i].values) next.push_back(i == 0 ? v : prefix + "_" + v);
      names = std::move(next);
    }
    return names;
  }

  int lookupVar(const TextToken& t) const {
    auto it = var_index_.find(std::string(t.text));
    if (it == var_index_.end()) fail(t.where, fmt::format("unknown variable '{}'", t.text));
    return it->second;
  }

  static const char* roleName(Role r) {
    switch (r) {
      case Role::kPrev: return "a previous-slice state variable";
      case Role::kCurr: return "a next-slice state variable";
      case Role::kObs: return "an observation variable";
      case Role::kAction: return "the action variable";
      case Role::kReward: return "a reward variable";
    }
    return "?";
  }

  // Allocates a factor over `vars` after checking its size.
  Factor makeFactor(const std::vector<int>& vars, xml::Position at) const {
    Factor f;
    f.vars = vars;
    f.where = at;
    f.present = true;
    std::size_t cells = 1;
    for (int v : vars) {
      const std::size_t n = vars_[static_cast<std::size_t>(v)].domain->values.size();
      f.sizes.push_back(static_cast<int>(n));
      // Flat indices stay below 2^62, so they fit std::size_t on every platform we target.
      if (!mulChecked(cells, n, std::size_t{1} << 62, cells)) {
        fail(at, fmt::format("this table over {} variables has too many cells", vars.size()));
      }
    }
    f.strides.assign(vars.size(), 1);
    for (int i = static_cast<int>(vars.size()) - 2; i >= 0; --i)
      f.strides[static_cast<std::size_t>(i)] = f.strides[static_cast<std::size_t>(i) + 1] * static_cast<std::size_t>(f.sizes[static_cast<std::size_t>(i) + 1]);
    f.total = cells;
    f.sparse = cells > kMaxDenseCells;
    if (!f.sparse) f.cells.assign(cells, 0.0);
    return f;
  }

  // Reads <Var>, <Parent> and checks each parent's role against `allowed`.
  std::vector<int> factorVars(const xml::Element& cp, bool with_head, Role head_role, int& head,
                              const std::vector<Role>& allowed) const {
    const xml::Element& var_el = requireChild(cp, "Var");
    auto var_toks = tokensOf(var_el);
    if (var_toks.empty()) fail(var_el.where, "<Var> is empty");
    if (var_toks.size() > 1) fail(var_toks[1].where, "a <Var> naming several variables is not supported");
    head = lookupVar(var_toks[0]);
    const VarInfo& hv = vars_[static_cast<std::size_t>(head)];
    const bool head_ok = hv.role == head_role || (head_role == Role::kPrev && hv.role == Role::kCurr);
    if (!head_ok) fail(var_toks[0].where, fmt::format("'{}' is {}, expected {}", hv.name, roleName(hv.role), roleName(head_role)));
    std::vector<int> vars;
    if (const xml::Element* parent = cp.child("Parent")) {
      auto toks = tokensOf(*parent);
      if (!(toks.size() == 1 && toks[0].text == "null")) {
        for (const auto& t : toks) {
          int id = lookupVar(t);
          const VarInfo& pv = vars_[static_cast<std::size_t>(id)];
          if (std::find(allowed.begin(), allowed.end(), pv.role) == allowed.end()) {
            fail(t.where, fmt::format("parent '{}' is {}, which is not supported here", pv.name, roleName(pv.role)));
          }
          if (std::find(vars.begin(), vars.end(), id) != vars.end()) fail(t.where, fmt::format("parent '{}' is listed twice", pv.name));
          vars.push_back(id);
        }
      }
    }
    if (with_head) vars.push_back(head);
    return vars;
  }

  // Fills the factor from the <Parameter type="TBL"> entries, in order.
  void fillFactor(const xml::Element& cp, Factor& f, bool probabilities) const {
    const xml::Element& param = requireChild(cp, "Parameter");
    if (const xml::Attribute* type = param.attribute("type")) {
      if (type->value != "TBL") fail(type->where, fmt::format("parameter type '{}' is not supported (only TBL)", type->value));
    }
    const char* table_name = probabilities ? "ProbTable" : "ValueTable";
    std::vector<std::size_t> dash_offsets, star_offsets;
    std::vector<double> numbers;
    for (const auto& entry : param.children) {
      if (entry.name != "Entry") fail(entry.where, fmt::format("unknown element <{}> in <Parameter>", entry.name));
      const xml::Element& inst = requireChild(entry, "Instance");
      const xml::Element& table = requireChild(entry, table_name);
      auto toks = tokensOf(inst);
      if (toks.size() != f.vars.size()) {
        fail(toks.empty() ? inst.where : toks[0].where,
             fmt::format("<Instance> has {} values, expected {} (one per variable: {})", toks.size(), f.vars.size(),
                         varList(f.vars)));
      }
      std::size_t base = 0;
      std::vector<std::size_t> dash_dims, star_dims;
      for (std::size_t k = 0; k < toks.size(); ++k) {
        if (toks[k].text == "-") {
          dash_dims.push_back(k);
        } else if (toks[k].text == "*") {
          star_dims.push_back(k);
        } else {
          const VarInfo& vi = vars_[static_cast<std::size_t>(f.vars[k])];
          auto it = vi.domain->index.find(std::string(toks[k].text));
          if (it == vi.domain->index.end()) fail(toks[k].where, fmt::format("'{}' is not a value of variable '{}'", toks[k].text, vi.name));
          base += static_cast<std::size_t>(it->second) * f.strides[k];
        }
      }
      offsets(f, dash_dims, dash_offsets);
      offsets(f, star_dims, star_offsets);
      auto vals = tokensOf(table);
      if (vals.empty()) fail(table.where, fmt::format("<{}> is empty", table_name));
      const std::size_t needed = dash_offsets.size();
      numbers.assign(needed, 0.0);
      if (vals.size() == 1 && vals[0].text == "uniform") {
        if (!probabilities) fail(vals[0].where, "'uniform' is only allowed in a <ProbTable>");
        std::fill(numbers.begin(), numbers.end(), 1.0 / f.sizes.back());
      } else if (vals.size() == 1 && vals[0].text == "identity") {
        if (!probabilities) fail(vals[0].where, "'identity' is only allowed in a <ProbTable>");
        if (dash_dims.size() != 2 || f.sizes[dash_dims[0]] != f.sizes[dash_dims[1]]) {
          fail(vals[0].where, "'identity' needs exactly two '-' in the instance, over variables of the same size");
        }
        const std::size_t n = static_cast<std::size_t>(f.sizes[dash_dims[1]]);
        for (std::size_t i = 0; i < n; ++i) numbers[i * n + i] = 1.0;
      } else {
        if (vals.size() != needed) {
          // Point at the first surplus number, or at the table when numbers are missing.
          const xml::Position at = vals.size() > needed ? vals[needed].where : table.text_where;
          fail(at,
               fmt::format("<{}> has {} numbers, the instance needs {}", table_name, vals.size(), needed));
        }
        for (std::size_t i = 0; i < needed; ++i) {
          double v = 0.0;
          if (!detail::parseXmlNumber(vals[i].text, v) || !std::isfinite(v)) {
            fail(vals[i].where, fmt::format("bad number '{}'", vals[i].text));
          }
          if (probabilities && v < 0.0) fail(vals[i].where, fmt::format("negative probability {}", vals[i].text));
          numbers[i] = v;
        }
      }
      if (f.sparse && star_offsets.size() * needed > kMaxEntryWrites) {
        fail(inst.where, fmt::format("this entry covers {} cells of a table too large to store densely; "
                                     "use fewer '*' and '-'", star_offsets.size() * needed));
      }
      for (std::size_t so : star_offsets)
        for (std::size_t d = 0; d < needed; ++d) f.set(base + so + dash_offsets[d], numbers[d]);
      if (f.sparse && f.map.size() > kMaxSparseCells) {
        fail(entry.where, fmt::format("table holds more than {} non-zero cells", kMaxSparseCells));
      }
    }
  }

  // All offsets spanned by `dims` (row-major over dims, the last fastest).
  static void offsets(const Factor& f, const std::vector<std::size_t>& dims, std::vector<std::size_t>& out) {
    out.assign(1, 0);
    for (std::size_t k : dims) {
      std::vector<std::size_t> next;
      next.reserve(out.size() * static_cast<std::size_t>(f.sizes[k]));
      for (std::size_t o : out)
        for (int v = 0; v < f.sizes[k]; ++v) next.push_back(o + static_cast<std::size_t>(v) * f.strides[k]);
      out = std::move(next);
    }
  }

  std::string varList(const std::vector<int>& vars) const {
    std::string s;
    for (int v : vars) {
      if (!s.empty()) s += ' ';
      s += vars_[static_cast<std::size_t>(v)].name;
    }
    return s;
  }

  // Transition (head: next-slice state variables), observation (head: observation variables) or
  // initial belief (head: a state variable, no parents) CondProbs, one per head variable.
  void parseFactors(const xml::Element& section, const char* section_name, Role head_role, std::vector<Factor>& out) {
    const std::size_t heads = head_role == Role::kObs ? obs_vars_.size() : state_domains_.size();
    out.assign(heads, Factor{});
    std::vector<Role> allowed;
    if (head_role == Role::kCurr) allowed = {Role::kAction, Role::kPrev};
    else if (head_role == Role::kObs) allowed = {Role::kAction, Role::kCurr};
    for (const auto& cp : section.children) {
      if (cp.name != "CondProb") fail(cp.where, fmt::format("unknown element <{}> in <{}>", cp.name, section_name));
      int head = 0;
      std::vector<int> vars = factorVars(cp, true, head_role, head, allowed);
      const int group = vars_[static_cast<std::size_t>(head)].group;
      Factor& slot = out[static_cast<std::size_t>(group)];
      if (slot.present) fail(cp.where, fmt::format("a second <CondProb> for '{}'", vars_[static_cast<std::size_t>(head)].name));
      slot = makeFactor(vars, cp.where);
      fillFactor(cp, slot, true);
      slot.compile();
    }
  }

  void parseRewards(const xml::Element& section) {
    for (const auto& fn : section.children) {
      if (fn.name != "Func") fail(fn.where, fmt::format("unknown element <{}> in <RewardFunction>", fn.name));
      int head = 0;
      std::vector<int> vars = factorVars(fn, false, Role::kReward, head, {Role::kAction, Role::kPrev, Role::kCurr, Role::kObs});
      if (vars.empty()) {
        // A constant reward: a one-cell table.
        Factor f;
        f.present = true;
        f.where = fn.where;
        f.total = 1;
        f.cells.assign(1, 0.0);
        fillConstant(fn, f);
        reward_factors_.push_back(std::move(f));
        continue;
      }
      Factor f = makeFactor(vars, fn.where);
      fillFactor(fn, f, false);
      if (f.sparse) f.compile();
      reward_factors_.push_back(std::move(f));
    }
  }

  void fillConstant(const xml::Element& fn, Factor& f) const {
    const xml::Element& param = requireChild(fn, "Parameter");
    for (const auto& entry : param.children) {
      const xml::Element& table = requireChild(entry, "ValueTable");
      auto vals = tokensOf(table);
      if (vals.size() != 1) fail(table.where, "a Func without parents needs one value");
      double v = 0.0;
      if (!detail::parseXmlNumber(vals[0].text, v)) fail(vals[0].where, fmt::format("bad number '{}'", vals[0].text));
      f.cells[0] = v;
    }
  }

  // ----- flattening -----

  // Offset of the factor row selected by the parents (all but the head for CondProbs).
  struct ParentMap {
    std::vector<std::pair<Role, int>> source;  // role and state/obs group of each parent
    std::vector<std::size_t> stride;
  };

  ParentMap parentMap(const Factor& f, bool has_head) const {
    ParentMap pm;
    const std::size_t n = f.vars.size() - (has_head ? 1 : 0);
    for (std::size_t k = 0; k < n; ++k) {
      const VarInfo& v = vars_[static_cast<std::size_t>(f.vars[k])];
      pm.source.emplace_back(v.role, v.group);
      pm.stride.push_back(f.strides[k]);
    }
    return pm;
  }

  // prev/curr: digits of the current and next flat states; obs: digits of the observation.
  static std::size_t offsetOf(const ParentMap& pm, int action, const std::vector<int>& prev, const std::vector<int>& curr,
                              const std::vector<int>& obs) {
    std::size_t off = 0;
    for (std::size_t k = 0; k < pm.source.size(); ++k) {
      int v = 0;
      switch (pm.source[k].first) {
        case Role::kAction: v = action; break;
        case Role::kPrev: v = prev[static_cast<std::size_t>(pm.source[k].second)]; break;
        case Role::kCurr: v = curr[static_cast<std::size_t>(pm.source[k].second)]; break;
        case Role::kObs: v = obs[static_cast<std::size_t>(pm.source[k].second)]; break;
        case Role::kReward: break;
      }
      off += static_cast<std::size_t>(v) * pm.stride[k];
    }
    return off;
  }

  static void increment(std::vector<int>& digits, const std::vector<Domain>& domains) {
    for (int i = static_cast<int>(digits.size()) - 1; i >= 0; --i) {
      if (++digits[static_cast<std::size_t>(i)] < static_cast<int>(domains[static_cast<std::size_t>(i)].values.size())) return;
      digits[static_cast<std::size_t>(i)] = 0;
    }
  }

  // Enumerates the product of per-variable sparse distributions in increasing flat index.
  template <typename Emit>
  static void product(const std::vector<std::vector<std::pair<int, double>>>& lists, const std::vector<int>& stride,
                      Emit&& emit) {
    const std::size_t n = lists.size();
    for (const auto& l : lists)
      if (l.empty()) return;
    std::vector<std::size_t> pos(n, 0);
    for (;;) {
      int index = 0;
      double p = 1.0;
      for (std::size_t i = 0; i < n; ++i) {
        const auto& e = lists[i][pos[i]];
        index += e.first * stride[i];
        p *= e.second;
      }
      if (p != 0.0) emit(index, p);
      std::size_t i = n;
      for (;;) {
        if (i == 0) return;
        --i;
        if (++pos[i] < lists[i].size()) break;
        pos[i] = 0;
      }
    }
  }

  // A flat row of T or O is the product of one row of each factor, so it sums to 1 exactly when every
  // factor row does: a factor row that does not is reported at its <CondProb>.
  void checkRow(const std::vector<std::pair<int, double>>& row, const Factor& f, const char* which,
                const std::string& action, const std::string& state) const {
    double sum = 0.0;
    for (const auto& [value, p] : row) sum += p;
    if (std::abs(sum - 1.0) > detail::kRowTolerance) {
      fail(f.where, fmt::format("{}: action '{}', state '{}': row sums to {:.6g}, not 1 (this <CondProb>)", which,
                                action, state, sum));
    }
  }

  void buildTransitions(Model& m) {
    const std::size_t nv = state_domains_.size();
    std::vector<ParentMap> maps;
    for (const auto& f : transition_factors_) maps.push_back(parentMap(f, true));
    std::vector<std::vector<std::pair<int, double>>> lists(nv);
    const std::vector<int> none;
    m.transition.reserve(static_cast<std::size_t>(A_));
    for (int a = 0; a < A_; ++a) {
      detail::RowMajorBuilder b(S_, S_, static_cast<std::size_t>(S_));
      std::vector<int> digits(nv, 0);
      for (int s = 0; s < S_; ++s) {
        for (std::size_t i = 0; i < nv; ++i) {
          transition_factors_[i].row(offsetOf(maps[i], a, digits, none, none), lists[i]);
          checkRow(lists[i], transition_factors_[i], "T", m.actions[static_cast<std::size_t>(a)],
                   m.states[static_cast<std::size_t>(s)]);
        }
        product(lists, state_stride_, [&](int s2, double p) { b.add(s2, p); });
        b.endRow();
        increment(digits, state_domains_);
      }
      m.transition.push_back(b.finish());
    }
  }

  void buildObservations(Model& m) {
    const std::size_t nv = obs_vars_.size();
    std::vector<ParentMap> maps;
    for (const auto& f : obs_factors_) maps.push_back(parentMap(f, true));
    std::vector<std::vector<std::pair<int, double>>> lists(nv);
    const std::vector<int> none;
    m.observation.reserve(static_cast<std::size_t>(A_));
    for (int a = 0; a < A_; ++a) {
      detail::RowMajorBuilder b(S_, O_, static_cast<std::size_t>(S_));
      std::vector<int> digits(state_domains_.size(), 0);
      for (int s2 = 0; s2 < S_; ++s2) {
        for (std::size_t j = 0; j < nv; ++j) {
          obs_factors_[j].row(offsetOf(maps[j], a, none, digits, none), lists[j]);
          checkRow(lists[j], obs_factors_[j], "O", m.actions[static_cast<std::size_t>(a)],
                   m.states[static_cast<std::size_t>(s2)]);
        }
        product(lists, obs_stride_, [&](int o, double p) { b.add(o, p); });
        b.endRow();
        increment(digits, state_domains_);
      }
      m.observation.push_back(b.finish());
    }
  }

  void buildInitialBelief(Model& m, const xml::Element* initial) {
    const std::size_t nv = state_domains_.size();
    std::vector<std::vector<double>> dist(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      const std::size_t n = state_domains_[i].values.size();
      if (initial_factors_.empty() || !initial_factors_[i].present) {
        warn(initial != nullptr ? initial->where : root_.where,
             fmt::format("no initial belief for state variable '{}': using uniform", state_curr_names_[i]));
        dist[i].assign(n, 1.0 / static_cast<double>(n));
      } else {
        dist[i].assign(n, 0.0);
        for (std::size_t v = 0; v < n; ++v) dist[i][v] = initial_factors_[i].at(v);
      }
    }
    m.initial_belief.resize(S_);
    std::vector<int> digits(nv, 0);
    for (int s = 0; s < S_; ++s) {
      double p = 1.0;
      for (std::size_t i = 0; i < nv; ++i) p *= dist[i][static_cast<std::size_t>(digits[i])];
      m.initial_belief[s] = p;
      increment(digits, state_domains_);
    }
  }

  // Rewards at the coarsest granularity that is exact: (a, s) when no Func depends on the next
  // state or the observation, with (a, *) when the value does not depend on s; otherwise
  // (a, s, s', *), (a, s, *, o) or (a, s, s', o) on the support of T and O. Zero values are
  // omitted (no rule means 0).
  void buildRewards(Model& m) {
    std::vector<RewardRule> rules;
    bool needs_next = false, needs_obs = false;
    std::vector<ParentMap> maps;
    for (const auto& f : reward_factors_) {
      maps.push_back(f.vars.empty() ? ParentMap{} : parentMap(f, false));
      for (int v : f.vars) {
        needs_next = needs_next || vars_[static_cast<std::size_t>(v)].role == Role::kCurr;
        needs_obs = needs_obs || vars_[static_cast<std::size_t>(v)].role == Role::kObs;
      }
    }
    const std::size_t nv = state_domains_.size();
    std::vector<int> obs_digits(obs_domains_.size(), 0);
    auto decode = [&](int index, const std::vector<int>& stride, const std::vector<Domain>& domains, std::vector<int>& out) {
      for (std::size_t i = 0; i < out.size(); ++i)
        out[i] = (index / stride[i]) % static_cast<int>(domains[i].values.size());
    };
    auto value = [&](int a, const std::vector<int>& prev, const std::vector<int>& curr, const std::vector<int>& obs) {
      double r = 0.0;
      for (std::size_t k = 0; k < reward_factors_.size(); ++k) {
        r += reward_factors_[k].at(offsetOf(maps[k], a, prev, curr, obs));
      }
      return r;
    };
    std::vector<int> prev(nv, 0), curr(nv, 0);
    std::vector<double> row(static_cast<std::size_t>(S_));
    for (int a = 0; a < A_ && !reward_factors_.empty(); ++a) {
      std::fill(prev.begin(), prev.end(), 0);
      if (!needs_next && !needs_obs) {
        for (int s = 0; s < S_; ++s) {
          row[static_cast<std::size_t>(s)] = value(a, prev, curr, obs_digits);
          increment(prev, state_domains_);
        }
        const bool constant = std::all_of(row.begin(), row.end(), [&](double v) { return v == row[0]; });
        if (constant) {
          if (row[0] != 0.0) rules.push_back(RewardRule{a, kAny, kAny, kAny, row[0]});
          continue;
        }
        for (int s = 0; s < S_; ++s)
          if (row[static_cast<std::size_t>(s)] != 0.0) rules.push_back(RewardRule{a, s, kAny, kAny, row[static_cast<std::size_t>(s)]});
        continue;
      }
      const SparseMatrix& t = m.transition[static_cast<std::size_t>(a)];
      for (int s = 0; s < S_; ++s) {
        if (!needs_next) {
          for (int o = 0; o < O_; ++o) {
            decode(o, obs_stride_, obs_domains_, obs_digits);
            const double r = value(a, prev, curr, obs_digits);
            if (r != 0.0) rules.push_back(RewardRule{a, s, kAny, o, r});
          }
        } else {
          for (SparseMatrix::InnerIterator it(t, s); it; ++it) {
            const int s2 = static_cast<int>(it.col());
            decode(s2, state_stride_, state_domains_, curr);
            if (!needs_obs) {
              const double r = value(a, prev, curr, obs_digits);
              if (r != 0.0) rules.push_back(RewardRule{a, s, s2, kAny, r});
              continue;
            }
            for (SparseMatrix::InnerIterator ot(m.observation[static_cast<std::size_t>(a)], s2); ot; ++ot) {
              const int o = static_cast<int>(ot.col());
              decode(o, obs_stride_, obs_domains_, obs_digits);
              const double r = value(a, prev, curr, obs_digits);
              if (r != 0.0) rules.push_back(RewardRule{a, s, s2, o, r});
            }
          }
        }
        increment(prev, state_domains_);
      }
    }
    m.full_reward = RewardFunction(std::move(rules), S_, A_);
  }

  std::string_view text_;
  const std::string& file_;
  ReadNotes* notes_;
  xml::Element root_;

  std::vector<VarInfo> vars_;
  std::unordered_map<std::string, int> var_index_;
  std::vector<Domain> state_domains_;
  std::vector<Domain> obs_domains_;
  Domain action_storage_;
  const Domain* action_domain_ = nullptr;
  std::vector<int> state_prev_, state_curr_, obs_vars_;
  std::vector<std::string> state_curr_names_;
  std::vector<int> state_stride_, obs_stride_;
  int S_ = 0, A_ = 0, O_ = 0;

  std::vector<Factor> transition_factors_, obs_factors_, initial_factors_, reward_factors_;
};

}  // namespace

Expected<Model> readPomdpx(std::string_view text, const std::string& filename, ReadNotes* notes) {
  return detail::catchInputErrors(filename, [&] { return PomdpxReader(text, filename, notes).run(); });
}

}  // namespace mforge::pomdp
