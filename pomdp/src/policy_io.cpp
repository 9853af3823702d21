#include "mforge/pomdp/policy_io.hpp"

#include <cctype>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mforge/support/json.hpp"

#include "mforge/support/files.hpp"
#include "mforge/support/format.hpp"

namespace mforge::pomdp {

namespace {

// Whitespace tokenizer that tracks line and column, for the two line formats.
class LineScanner {
 public:
  LineScanner(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  // Next token on the current line; empty at end of line. Skips blank lines only via nextLine().
  bool atEnd() const { return pos_ >= text_.size(); }
  // Moves to the first non-blank line; false at end of text.
  bool nextNonBlankLine() {
    while (pos_ < text_.size()) {
      skipSpaces();
      if (pos_ < text_.size() && text_[pos_] == '\n') {
        advanceNewline();
        continue;
      }
      return pos_ < text_.size();
    }
    return false;
  }
  std::string_view token(SourceLocation* where) {
    skipSpaces();
    *where = here();
    std::size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      ++pos_;
      ++col_;
    }
    return text_.substr(start, pos_ - start);
  }
  bool endOfLine() {
    skipSpaces();
    return pos_ >= text_.size() || text_[pos_] == '\n';
  }
  void finishLine() {
    skipSpaces();
    if (pos_ < text_.size() && text_[pos_] == '\n') advanceNewline();
  }
  SourceLocation here() const { return {file_, line_, col_}; }

 private:
  void skipSpaces() {
    while (pos_ < text_.size() && text_[pos_] != '\n' && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      ++pos_;
      ++col_;
    }
  }
  void advanceNewline() {
    ++pos_;
    ++line_;
    col_ = 1;
  }
  std::string_view text_;
  std::string file_;
  std::size_t pos_ = 0;
  int line_ = 1, col_ = 1;
};

Expected<long> parseInt(std::string_view tok, const SourceLocation& at, long lo, long hi, const char* what) {
  if (tok.empty()) return badInput(at, fmt::format("expected {}", what));
  long v = 0;
  std::size_t i = 0;
  bool neg = false;
  if (tok[0] == '-') {
    neg = true;
    i = 1;
  }
  if (i >= tok.size()) return badInput(at, fmt::format("expected {}, found '{}'", what, tok));
  for (; i < tok.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(tok[i]))) return badInput(at, fmt::format("expected {}, found '{}'", what, tok));
    v = v * 10 + (tok[i] - '0');
    if (v > 1'000'000'000L) return badInput(at, fmt::format("{} '{}' is too large", what, tok));
  }
  if (neg) v = -v;
  if (v < lo || v > hi) return badInput(at, fmt::format("{} {} is out of range [{}, {}]", what, v, lo, hi));
  return v;
}

Expected<double> parseReal(std::string_view tok, const SourceLocation& at) {
  std::string s(tok);
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) {
    return badInput(at, fmt::format("expected a number, found '{}'", tok));
  }
  return v;
}

}  // namespace

std::string writePg(const PolicyGraph& graph) {
  std::string out;
  for (int n = 0; n < graph.size(); ++n) {
    out += fmt::format("{} {}", n, graph.nodes[n].action);
    for (int s : graph.nodes[n].successor) out += s < 0 ? std::string(" -") : fmt::format(" {}", s);
    out += '\n';
  }
  return out;
}

std::string writeAlpha(const std::vector<int>& actions, const Eigen::MatrixXd& vectors) {
  std::string out;
  for (long k = 0; k < vectors.rows(); ++k) {
    out += fmt::format("{}\n", actions[static_cast<std::size_t>(k)]);
    for (long s = 0; s < vectors.cols(); ++s) {
      if (s) out += ' ';
      out += formatDouble(vectors(k, s));
    }
    out += "\n\n";
  }
  return out;
}

std::string writePolicyJson(const Model& model, const PolicyGraph& graph, const PolicyValues& values) {
  nlohmann::ordered_json j;
  j["format"] = "mforge-policy";
  j["version"] = 1;
  j["model"] = {{"states", model.numStates()},
                {"actions", model.numActions()},
                {"observations", model.numObservations()},
                {"discount", model.discount}};
  j["start_node"] = graph.start;
  j["graph_value"] = values.graph_value;
  if (std::isfinite(values.lower_bound)) j["lower_bound"] = values.lower_bound;
  if (std::isfinite(values.upper_bound)) j["upper_bound"] = values.upper_bound;
  nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
  for (int n = 0; n < graph.size(); ++n) {
    const PolicyNode& node = graph.nodes[n];
    nlohmann::ordered_json jn;
    jn["id"] = n;
    jn["action"] = model.actions[node.action];
    jn["action_index"] = node.action;
    if (values.node_values.rows() == graph.size()) {
      jn["value"] = model.initial_belief.dot(values.node_values.row(n).transpose());
    }
    nlohmann::ordered_json succ = nlohmann::ordered_json::object();
    for (std::size_t o = 0; o < node.successor.size(); ++o) {
      if (node.successor[o] < 0) continue;
      succ[model.isMdp() ? std::string("*") : model.observations[o]] = node.successor[o];
    }
    jn["successors"] = std::move(succ);
    nodes.push_back(std::move(jn));
  }
  j["nodes"] = std::move(nodes);
  return j.dump(2) + "\n";
}

Expected<PolicyGraph> readPg(std::string_view text, const std::string& filename, const Model& model) {
  LineScanner sc(text, filename);
  PolicyGraph g;
  const int O = std::max(1, model.numObservations());
  std::vector<SourceLocation> succ_at;
  while (sc.nextNonBlankLine()) {
    SourceLocation at;
    auto id = parseInt(sc.token(&at), at, 0, 100'000'000, "node id");
    if (!id) return id.error();
    if (*id != g.size()) return badInput(at, fmt::format("node ids must be 0..N-1 in order: expected {}, found {}", g.size(), *id));
    g.node_where.push_back(at);
    auto act = parseInt(sc.token(&at), at, 0, model.numActions() - 1, "action index");
    if (!act) return act.error();
    PolicyNode node;
    node.action = static_cast<int>(*act);
    for (int o = 0; o < O; ++o) {
      if (sc.endOfLine()) return badInput(sc.here(), fmt::format("node {}: expected {} successors, found {}", *id, O, o));
      std::string_view tok = sc.token(&at);
      if (tok == "-" || tok == "X" || tok == "x") {
        node.successor.push_back(-1);
      } else {
        auto s = parseInt(tok, at, 0, 100'000'000, "successor id");
        if (!s) return s.error();
        node.successor.push_back(static_cast<int>(*s));
      }
      succ_at.push_back(at);
    }
    if (!sc.endOfLine()) return badInput(sc.here(), fmt::format("node {}: more than {} successors", *id, O));
    sc.finishLine();
    g.nodes.push_back(std::move(node));
  }
  if (g.nodes.empty()) return badInput({filename, 1, 1}, "policy graph has no nodes");
  for (int n = 0; n < g.size(); ++n)
    for (int o = 0; o < O; ++o)
      if (g.nodes[n].successor[o] >= g.size()) {
        return badInput(succ_at[static_cast<std::size_t>(n) * O + o],
                        fmt::format("successor {} is not a node (the graph has {})", g.nodes[n].successor[o], g.size()));
      }
  return g;
}

Expected<std::pair<std::vector<int>, Eigen::MatrixXd>> readAlpha(std::string_view text, const std::string& filename,
                                                                 const Model& model) {
  // Tokens only: action, then |S| numbers, repeated (blank lines and line breaks are not significant).
  LineScanner sc(text, filename);
  std::vector<int> actions;
  std::vector<double> values;
  const int S = model.numStates();
  while (sc.nextNonBlankLine()) {
    SourceLocation at;
    auto act = parseInt(sc.token(&at), at, 0, model.numActions() - 1, "action index");
    if (!act) return act.error();
    actions.push_back(static_cast<int>(*act));
    int read = 0;
    while (read < S) {
      if (sc.endOfLine()) {
        sc.finishLine();
        if (!sc.nextNonBlankLine()) return badInput(sc.here(), fmt::format("vector {}: expected {} values, found {}", actions.size() - 1, S, read));
        continue;
      }
      auto v = parseReal(sc.token(&at), at);
      if (!v) return v.error();
      values.push_back(*v);
      ++read;
    }
    if (!sc.endOfLine()) return badInput(sc.here(), fmt::format("vector {}: more than {} values", actions.size() - 1, S));
    sc.finishLine();
    if (values.size() > 400'000'000) return badInput(at, "alpha file is too large");
  }
  Eigen::MatrixXd m(static_cast<long>(actions.size()), S);
  for (long k = 0; k < m.rows(); ++k)
    for (int s = 0; s < S; ++s) m(k, s) = values[static_cast<std::size_t>(k) * S + s];
  return std::make_pair(std::move(actions), std::move(m));
}

Expected<PolicyGraph> readPolicyJson(std::string_view text, const std::string& filename, const Model& model) {
  auto parsed = parseJsonDocument(text, filename);
  if (!parsed) return parsed.error();
  const nlohmann::json& j = *parsed;
  // Every member's type is checked before it is read: nlohmann's value()/get() throw on a mismatch.
  // An error points at the value its path names (locationOfJsonPath).
  auto at = [&](const std::string& path) { return locationOfJsonPath(text, path, filename); };
  auto member = [&](const char* key) -> const nlohmann::json* {
    auto it = j.find(key);
    return it == j.end() ? nullptr : &*it;
  };
  const nlohmann::json* format = j.is_object() ? member("format") : nullptr;
  if (!format || !format->is_string() || format->get<std::string>() != "mforge-policy")
    return badInput(at(format ? "format" : ""), "not an mforge policy (\"format\": \"mforge-policy\" expected)");
  const nlohmann::json* version = member("version");
  if (!version || !version->is_number_integer() || version->get<long long>() != 1)
    return badInput(at("version"), "unsupported policy version (1 expected)");
  if (!j.contains("nodes") || !j["nodes"].is_array()) return badInput(at("nodes"), "policy has no \"nodes\" list");
  const auto& jn = j["nodes"];
  const int N = static_cast<int>(jn.size());
  const int O = std::max(1, model.numObservations());
  PolicyGraph g;
  g.nodes.resize(static_cast<std::size_t>(N));
  for (int n = 0; n < N; ++n) {
    const auto& node = jn[static_cast<std::size_t>(n)];
    g.node_where.push_back(at(fmt::format("nodes[{}]", n)));
    if (!node.is_object() || !node.contains("action") || !node["action"].is_string()) {
      return badInput(at(fmt::format("nodes[{}].action", n)), fmt::format("node {}: missing \"action\"", n));
    }
    const std::string action = node["action"];
    auto it = std::find(model.actions.begin(), model.actions.end(), action);
    if (it == model.actions.end())
      return badInput(at(fmt::format("nodes[{}].action", n)), fmt::format("node {}: action '{}' is not in the model", n, action));
    g.nodes[n].action = static_cast<int>(it - model.actions.begin());
    g.nodes[n].successor.assign(static_cast<std::size_t>(O), -1);
    if (node.contains("successors") && node["successors"].is_object()) {
      for (const auto& [obs, target] : node["successors"].items()) {
        int o = 0;
        if (!model.isMdp()) {
          auto ot = std::find(model.observations.begin(), model.observations.end(), obs);
          if (ot == model.observations.end())
            return badInput(at(fmt::format("nodes[{}].successors", n)),
                            fmt::format("node {}: observation '{}' is not in the model", n, obs));
          o = static_cast<int>(ot - model.observations.begin());
        }
        if (!target.is_number_integer() || target.get<long>() < 0 || target.get<long>() >= N) {
          return badInput(at(fmt::format("nodes[{}].successors.{}", n, obs)),
                          fmt::format("node {}: successor for '{}' is not a node", n, obs));
        }
        g.nodes[n].successor[o] = target.get<int>();
      }
    }
  }
  long long start = 0;
  if (const nlohmann::json* s = member("start_node")) {
    if (!s->is_number_integer()) return badInput(at("start_node"), "start_node: expected a node index");
    start = s->get<long long>();
  }
  if (start < 0 || start >= N) return badInput(at("start_node"), fmt::format("start_node {} is not a node", start));
  g.start = static_cast<int>(start);
  return g;
}

Expected<PolicyGraph> readPolicyFile(const std::string& path, const Model& model) {
  auto text = readFile(path);
  if (!text) return text.error();
  auto ends = [&](std::string_view suf) { return path.size() >= suf.size() && path.compare(path.size() - suf.size(), suf.size(), suf) == 0; };
  if (ends(".json")) return readPolicyJson(*text, path, model);
  if (!ends(".pg")) return badInput({path, 0, 0}, "policy must be a .json (mforge) or .pg (pomdp-solve) file");
  auto g = readPg(*text, path, model);
  if (!g) return g;
  std::string alpha_path = path.substr(0, path.size() - 3) + ".alpha";
  auto alpha_text = readFile(alpha_path);
  if (alpha_text) {
    auto alpha = readAlpha(*alpha_text, alpha_path, model);
    if (!alpha) return alpha.error();
    if (alpha->second.rows() != g->size()) {
      return badInput({alpha_path, 0, 0}, fmt::format("{} vectors but the graph has {} nodes", alpha->second.rows(), g->size()));
    }
    Vector scores = alpha->second * model.initial_belief;
    int best = 0;
    for (int n = 1; n < g->size(); ++n)
      if (scores[n] > scores[best]) best = n;
    g->start = best;
  }
  return g;
}

}  // namespace mforge::pomdp

#include <map>

#include "mforge/support/graphviz.hpp"

namespace mforge::pomdp {

std::string policyGraphDot(const Model& model, const PolicyGraph& graph, const Eigen::MatrixXd* node_values) {
  std::string out = "digraph policy {\n  rankdir=LR;\n  node [shape=box, style=rounded, fontname=\"Helvetica\"];\n"
                    "  edge [fontname=\"Helvetica\", fontsize=10];\n";
  out += "  init [shape=point];\n";
  for (int n = 0; n < graph.size(); ++n) {
    std::string label = fmt::format("{}: {}", n, model.actions[graph.nodes[n].action]);
    if (node_values && node_values->rows() == graph.size()) {
      label += fmt::format("\nV(b0) = {}", formatSig(model.initial_belief.dot(node_values->row(n).transpose()), 5));
    }
    out += fmt::format("  n{} [label={}{}];\n", n, dotQuote(label), n == graph.start ? ", penwidth=2" : "");
  }
  out += fmt::format("  init -> n{};\n", graph.start);
  for (int n = 0; n < graph.size(); ++n) {
    std::map<int, std::vector<std::string>> by_target;
    const auto& succ = graph.nodes[n].successor;
    for (std::size_t o = 0; o < succ.size(); ++o) {
      if (succ[o] < 0) continue;
      by_target[succ[o]].push_back(model.isMdp() ? std::string("*") : model.observations[o]);
    }
    for (const auto& [target, labels] : by_target) {
      std::string label;
      if (labels.size() == succ.size() && labels.size() > 1) {
        label = "*";
      } else {
        for (std::size_t i = 0; i < labels.size(); ++i) label += (i ? "\n" : "") + labels[i];
      }
      out += fmt::format("  n{} -> n{} [label={}];\n", n, target, dotQuote(label));
    }
  }
  out += "}\n";
  return out;
}

}  // namespace mforge::pomdp
