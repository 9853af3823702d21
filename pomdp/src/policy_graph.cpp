// Policy graph construction, minimisation and point-based controller policy iteration.
#include "mforge/pomdp/policy_graph.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

#include "mforge/pomdp/evaluate.hpp"

namespace mforge::pomdp {

namespace {
using Clock = std::chrono::steady_clock;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

int numObs(const Model& m) { return std::max(1, m.numObservations()); }

struct SignatureHash {
  std::size_t operator()(const std::vector<int>& v) const {
    std::uint64_t h = 1469598103934665603ull;
    for (int x : v) {
      h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(x));
      h *= 1099511628211ull;
    }
    return static_cast<std::size_t>(h);
  }
};

double dotRow(const RowMatrix& V, int row, const Belief& b) {
  const double* r = V.data() + static_cast<std::ptrdiff_t>(row) * V.cols();
  double sum = 0.0;
  for (std::size_t i = 0; i < b.index.size(); ++i) sum += b.prob[i] * r[b.index[i]];
  return sum;
}
}  // namespace

Expected<void> ImproveOptions::validate() const {
  if (max_nodes < 0) return Error{ErrorCode::kUsage, "max nodes must be >= 0", {}};
  if (max_iterations < 0) return Error{ErrorCode::kUsage, "max iterations must be >= 0", {}};
  if (!(time_limit_s >= 0)) return Error{ErrorCode::kUsage, "improvement time limit must be >= 0", {}};
  return {};
}

std::vector<std::vector<char>> possibleObservations(const Model& model) {
  const int A = model.numActions(), O = numObs(model);
  std::vector<std::vector<char>> possible(static_cast<std::size_t>(A), std::vector<char>(static_cast<std::size_t>(O), 0));
  for (int a = 0; a < A; ++a) {
    if (model.isMdp()) {
      possible[a][0] = 1;
      continue;
    }
    const SparseMatrix& Om = model.observation[a];
    for (int k = 0; k < Om.outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(Om, k); it; ++it)
        if (it.value() > 0.0) possible[a][it.col()] = 1;
  }
  return possible;
}

Expected<void> checkClosed(const Model& model, const PolicyGraph& graph) {
  const int N = graph.size(), A = model.numActions(), O = numObs(model);
  auto bad = [](std::string m) { return Error{ErrorCode::kBadInput, std::move(m), {}}; };
  if (N == 0) return bad("policy graph has no nodes");
  if (graph.start < 0 || graph.start >= N) return bad(fmt::format("start node {} is not a node", graph.start));
  const auto possible = possibleObservations(model);
  for (int n = 0; n < N; ++n) {
    const PolicyNode& node = graph.nodes[n];
    auto bad_node = [&](std::string m) {
      const bool located = static_cast<std::size_t>(n) < graph.node_where.size();
      return Error{ErrorCode::kBadInput, std::move(m), located ? graph.node_where[static_cast<std::size_t>(n)] : SourceLocation{}};
    };
    if (node.action < 0 || node.action >= A) return bad_node(fmt::format("node {}: action {} is out of range", n, node.action));
    if (static_cast<int>(node.successor.size()) != O) {
      return bad_node(fmt::format("node {}: {} successors, the model has {} observations", n, node.successor.size(), O));
    }
    for (int o = 0; o < O; ++o) {
      const int s = node.successor[o];
      if (possible[node.action][o] && (s < 0 || s >= N)) {
        return bad_node(fmt::format("node {}: no successor for observation {}, which action {} can produce", n,
                               model.isMdp() ? std::string("-") : model.observations[o], model.actions[node.action]));
      }
      if (s >= N) return bad_node(fmt::format("node {}: successor {} is not a node", n, s));
    }
  }
  return {};
}

PolicyGraph graphFromRecords(const Model& model, const std::vector<ControllerRecord>& alphas, int start_alpha) {
  const auto possible = possibleObservations(model);
  const int O = numObs(model);
  // Breadth-first from the start vector, numbering nodes in visit order.
  std::vector<int> id(alphas.size(), -1);
  std::deque<int> queue;
  PolicyGraph g;
  id[start_alpha] = 0;
  queue.push_back(start_alpha);
  std::vector<int> order;
  while (!queue.empty()) {
    int k = queue.front();
    queue.pop_front();
    order.push_back(k);
    for (int o = 0; o < O; ++o) {
      int s = alphas[k].successor[o];
      if (!possible[alphas[k].action][o]) continue;
      if (s < 0) s = alphas[k].action;  // blind vector of the same action (the solver's convention)
      if (id[s] < 0) {
        id[s] = static_cast<int>(order.size() + queue.size());
        queue.push_back(s);
      }
    }
  }
  g.nodes.resize(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    const ControllerRecord& a = alphas[order[i]];
    PolicyNode& node = g.nodes[i];
    node.action = a.action;
    node.successor.assign(static_cast<std::size_t>(O), -1);
    for (int o = 0; o < O; ++o) {
      if (!possible[a.action][o]) continue;
      int s = a.successor[o] < 0 ? a.action : a.successor[o];
      node.successor[o] = id[s];
    }
  }
  g.start = 0;
  return g;
}

PolicyGraph minimise(const Model& model, const PolicyGraph& graph, std::vector<int>* rep_out) {
  const int O = numObs(model);
  const int N = graph.size();
  // 1. Reachable nodes, breadth-first order.
  std::vector<int> order, pos(static_cast<std::size_t>(N), -1);
  std::deque<int> queue{graph.start};
  pos[graph.start] = 0;
  while (!queue.empty()) {
    int n = queue.front();
    queue.pop_front();
    order.push_back(n);
    for (int s : graph.nodes[n].successor) {
      if (s >= 0 && pos[s] < 0) {
        pos[s] = static_cast<int>(order.size() + queue.size());
        queue.push_back(s);
      }
    }
  }
  // 2. Moore refinement: start from classes by action, split by successor classes until stable.
  const int R = static_cast<int>(order.size());
  std::vector<int> cls(static_cast<std::size_t>(R));
  for (int i = 0; i < R; ++i) cls[i] = graph.nodes[order[i]].action;
  int num_classes = -1;
  while (true) {
    std::unordered_map<std::vector<int>, int, SignatureHash> signature_to_class;
    signature_to_class.reserve(static_cast<std::size_t>(R));
    std::vector<int> next(static_cast<std::size_t>(R));
    for (int i = 0; i < R; ++i) {
      const PolicyNode& node = graph.nodes[order[i]];
      std::vector<int> sig;
      sig.reserve(static_cast<std::size_t>(O) + 1);
      sig.push_back(cls[i]);
      for (int s : node.successor) sig.push_back(s < 0 ? -1 : cls[pos[s]]);
      auto [it, inserted] = signature_to_class.emplace(std::move(sig), static_cast<int>(signature_to_class.size()));
      next[i] = it->second;
    }
    const int count = static_cast<int>(signature_to_class.size());
    cls.swap(next);
    if (count == num_classes) break;
    num_classes = count;
  }
  // 3. Number classes in breadth-first order of their first member, from the start.
  std::vector<int> class_id(static_cast<std::size_t>(num_classes), -1);
  std::vector<int> representative;
  for (int i = 0; i < R; ++i) {
    if (class_id[cls[i]] < 0) {
      class_id[cls[i]] = static_cast<int>(representative.size());
      representative.push_back(order[i]);
    }
  }
  PolicyGraph out;
  out.nodes.resize(representative.size());
  for (std::size_t c = 0; c < representative.size(); ++c) {
    const PolicyNode& node = graph.nodes[representative[c]];
    out.nodes[c].action = node.action;
    out.nodes[c].successor.resize(static_cast<std::size_t>(O));
    for (int o = 0; o < O; ++o) {
      int s = node.successor[o];
      out.nodes[c].successor[o] = s < 0 ? -1 : class_id[cls[pos[s]]];
    }
  }
  out.start = class_id[cls[0]];
  // Re-run the BFS numbering so the start is node 0 and ids follow reachability.
  {
    std::vector<int> p2(out.nodes.size(), -1), ord2;
    std::deque<int> q2{out.start};
    p2[out.start] = 0;
    while (!q2.empty()) {
      int n = q2.front();
      q2.pop_front();
      ord2.push_back(n);
      for (int s : out.nodes[n].successor)
        if (s >= 0 && p2[s] < 0) {
          p2[s] = static_cast<int>(ord2.size() + q2.size());
          q2.push_back(s);
        }
    }
    PolicyGraph renumbered;
    renumbered.nodes.resize(ord2.size());
    for (std::size_t i = 0; i < ord2.size(); ++i) {
      renumbered.nodes[i] = out.nodes[ord2[i]];
      for (int& s : renumbered.nodes[i].successor)
        if (s >= 0) s = p2[s];
    }
    renumbered.start = 0;
    out = std::move(renumbered);
    if (rep_out) {
      rep_out->resize(ord2.size());
      for (std::size_t i = 0; i < ord2.size(); ++i) (*rep_out)[i] = representative[ord2[i]];
    }
  }
  return out;
}

namespace {

// A belief the controller reaches, the node it is in there, and its discounted weight.
struct Visit {
  int node;
  Belief belief;
  double weight;
};

std::vector<Visit> controllerBeliefs(const Model& model, const PolicyGraph& g, int depth_limit, int max_beliefs,
                                     BeliefUpdater& updater) {
  std::vector<Visit> visits;
  std::unordered_set<std::uint64_t> seen;
  struct Item {
    int node;
    Belief belief;
    double weight;
    int depth;
  };
  std::deque<Item> queue;
  queue.push_back({g.start, Belief::fromDense(model.initial_belief), 1.0, 0});
  std::vector<Branch> branches;
  while (!queue.empty() && static_cast<int>(visits.size()) < max_beliefs) {
    Item it = std::move(queue.front());
    queue.pop_front();
    std::uint64_t key = it.belief.hash() * 1000003ull + static_cast<std::uint64_t>(it.node);
    if (!seen.insert(key).second) continue;
    visits.push_back({it.node, it.belief, it.weight});
    if (it.depth >= depth_limit) continue;
    updater.expand(it.belief, g.nodes[it.node].action, branches);
    for (const Branch& br : branches) {
      int next = model.isMdp() ? g.nodes[it.node].successor[0] : g.nodes[it.node].successor[br.observation];
      if (next < 0) continue;
      queue.push_back({next, br.belief, it.weight * br.probability * model.discount, it.depth + 1});
    }
  }
  return visits;
}

struct Candidate {
  int action = 0;
  std::vector<int> successor;
  double value = -std::numeric_limits<double>::infinity();
};

// Point-based backup at b using the controller's node values as the alpha set.
Candidate backupAt(const Model& model, const RowMatrix& V, const Belief& b, BeliefUpdater& updater,
                   const std::vector<std::vector<char>>& possible, int fallback_node) {
  const int A = model.numActions(), O = numObs(model), N = static_cast<int>(V.rows());
  Candidate best;
  std::vector<Branch> branches;
  for (int a = 0; a < A; ++a) {
    double v = 0.0;
    for (std::size_t i = 0; i < b.index.size(); ++i) v += b.prob[i] * model.reward(b.index[i], a);
    updater.expand(b, a, branches);
    std::vector<int> succ(static_cast<std::size_t>(O), -1);
    double future = 0.0;
    for (const Branch& br : branches) {
      double bv = -std::numeric_limits<double>::infinity();
      int arg = 0;
      for (int j = 0; j < N; ++j) {
        double x = dotRow(V, j, br.belief);
        if (x > bv) {
          bv = x;
          arg = j;
        }
      }
      future += br.probability * bv;
      succ[br.observation] = arg;
    }
    v += model.discount * future;
    if (v > best.value) {
      best.value = v;
      best.action = a;
      best.successor = succ;
    }
  }
  // Observations impossible from b but possible for the action elsewhere: keep the graph closed.
  for (int o = 0; o < O; ++o)
    if (possible[best.action][o] && best.successor[o] < 0) best.successor[o] = fallback_node;
  return best;
}

// The value vector of a candidate node given the current node values V.
Vector candidateVector(const Model& model, const RowMatrix& V, const Candidate& c) {
  std::vector<const double*> cont(c.successor.size(), nullptr);
  for (std::size_t o = 0; o < c.successor.size(); ++o)
    if (c.successor[o] >= 0) cont[o] = V.data() + static_cast<std::ptrdiff_t>(c.successor[o]) * V.cols();
  return backupVector(model, c.action, cont);
}

// Shrinks g to at most k nodes: keeps the k most visited, redirects every edge into a dropped node to
// the kept node that is best at the beliefs where the dropped node was visited.
PolicyGraph shrink(const Model& model, const PolicyGraph& g, const RowMatrix& V, int k, BeliefUpdater& updater,
                   const ImproveOptions& opt) {
  const int N = g.size(), S = model.numStates();
  auto visits = controllerBeliefs(model, g, opt.belief_depth, opt.max_beliefs, updater);
  std::vector<double> weight(static_cast<std::size_t>(N), 0.0);
  std::vector<Vector> mean_belief(static_cast<std::size_t>(N));
  for (const Visit& v : visits) {
    weight[v.node] += v.weight;
    if (mean_belief[v.node].size() == 0) mean_belief[v.node] = Vector::Zero(S);
    for (std::size_t i = 0; i < v.belief.size(); ++i) mean_belief[v.node][v.belief.index[i]] += v.weight * v.belief.prob[i];
  }
  std::vector<int> by_weight(static_cast<std::size_t>(N));
  for (int n = 0; n < N; ++n) by_weight[n] = n;
  std::stable_sort(by_weight.begin(), by_weight.end(), [&](int a, int b) {
    if (a == g.start) return b != g.start;
    if (b == g.start) return false;
    return weight[a] > weight[b];
  });
  std::vector<char> kept(static_cast<std::size_t>(N), 0);
  for (int i = 0; i < std::min(k, N); ++i) kept[by_weight[i]] = 1;
  std::vector<int> replacement(static_cast<std::size_t>(N), -1);
  for (int d = 0; d < N; ++d) {
    if (kept[d]) {
      replacement[d] = d;
      continue;
    }
    Belief target = mean_belief[d].size() ? Belief::fromDense(mean_belief[d]) : Belief{};
    double best = -std::numeric_limits<double>::infinity();
    int arg = g.start;
    for (int m = 0; m < N; ++m) {
      if (!kept[m]) continue;
      // Never visited: pick the kept node closest in value (max-norm).
      const double x = target.empty() ? -(V.row(m) - V.row(d)).cwiseAbs().maxCoeff() : dotRow(V, m, target);
      if (x > best) {
        best = x;
        arg = m;
      }
    }
    replacement[d] = arg;
  }
  PolicyGraph out = g;
  for (auto& node : out.nodes)
    for (int& s : node.successor)
      if (s >= 0) s = replacement[s];
  return minimise(model, out);
}

}  // namespace

namespace {

// Gauss–Seidel policy evaluation warm-started from `guess`: cheap between improvement steps.
Expected<Eigen::MatrixXd> evaluateIterative(const Model& model, const PolicyGraph& g, const Eigen::MatrixXd& guess) {
  ExactOptions eo;
  eo.method = ExactOptions::Method::kIterative;
  eo.tolerance = 1e-10;
  eo.initial = &guess;
  auto ev = evaluateExact(model, g, eo);
  if (!ev) return ev.error();
  return std::move(ev->values);
}

double startValue(const Model& model, const PolicyGraph& g, const Eigen::MatrixXd& V) {
  return model.initial_belief.dot(V.row(g.start).transpose());
}

// Moves the start to the node best at b0 and drops what it cannot reach; V follows the nodes.
void restart(const Model& model, PolicyGraph& g, Eigen::MatrixXd& V) {
  Vector scores = V * model.initial_belief;
  int best = g.start;
  for (int n = 0; n < g.size(); ++n)
    if (scores[n] > scores[best] + 1e-12) best = n;
  g.start = best;
  std::vector<int> rep;
  g = minimise(model, g, &rep);
  Eigen::MatrixXd W(static_cast<long>(rep.size()), V.cols());
  for (std::size_t i = 0; i < rep.size(); ++i) W.row(static_cast<long>(i)) = V.row(rep[i]);
  V.swap(W);
}

}  // namespace

PolicyGraph improve(const Model& model, const PolicyGraph& input, const ImproveOptions& opt, ImproveSummary* summary) {
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto outOfTime = [&] { return opt.time_limit_s > 0 && elapsed() > opt.time_limit_s; };
  const auto possible = possibleObservations(model);
  BeliefUpdater updater(model);
  ImproveSummary sum;
  std::vector<int> rep;
  PolicyGraph g = minimise(model, input, &rep);
  sum.nodes_before = g.size();
  auto first = evaluateIterative(model, g, Eigen::MatrixXd());
  if (!first) {
    if (summary) *summary = sum;
    return g;
  }
  Eigen::MatrixXd V = std::move(*first);
  // An iteration costs about one evaluation: do not start one that would run past the limit.
  double eval_s = elapsed();
  auto noTimeForIteration = [&] { return opt.time_limit_s > 0 && elapsed() + 1.5 * eval_s > opt.time_limit_s; };
  // Growing the graph past max_improve_pairs would make each evaluation too slow.
  const int max_grow = static_cast<int>(std::min<std::size_t>(
      std::numeric_limits<int>::max(), opt.max_improve_pairs / static_cast<std::size_t>(std::max(1, model.numStates()))));
  sum.initial_value = startValue(model, g, V);
  const bool budget = opt.max_nodes > 0;
  PolicyGraph best = g;
  best.node_where.clear();  // the improved graphs' nodes are not the file's
  double best_value = sum.initial_value;
  PolicyGraph best_in_budget;
  double best_in_budget_value = -std::numeric_limits<double>::infinity();
  if (!budget || g.size() <= opt.max_nodes) {
    best_in_budget = g;
    best_in_budget_value = sum.initial_value;
  }
  const double tol = 1e-9 * std::max(1.0, std::abs(sum.initial_value));
  int stalls = 0;
  for (int iter = 0; iter < opt.max_iterations && !outOfTime() && !noTimeForIteration(); ++iter) {
    if (budget && g.size() > opt.max_nodes) {
      RowMatrix Vr = V;
      g = shrink(model, g, Vr, opt.max_nodes, updater, opt);
      auto e2 = evaluateIterative(model, g, Eigen::MatrixXd());
      if (!e2) break;
      V = std::move(*e2);
      restart(model, g, V);
    }
    const double current_value = startValue(model, g, V);
    RowMatrix Vr = V;
    auto visits = controllerBeliefs(model, g, opt.belief_depth, opt.max_beliefs, updater);
    // Heaviest beliefs first: they matter most for the value at b0.
    std::stable_sort(visits.begin(), visits.end(), [](const Visit& a, const Visit& b) { return a.weight > b.weight; });
    for (const Belief& b : opt.extra_beliefs) {
      int node = 0;
      double bv = -std::numeric_limits<double>::infinity();
      for (int j = 0; j < g.size(); ++j) {
        double x = dotRow(Vr, j, b);
        if (x > bv) {
          bv = x;
          node = j;
        }
      }
      visits.push_back({node, b, 0.0});
    }
    PolicyGraph next = g;
    next.node_where.clear();
    Eigen::MatrixXd guess = V;
    std::vector<char> replaced(static_cast<std::size_t>(g.size()), 0);
    std::vector<Vector> added;
    bool changed = false;
    for (const Visit& v : visits) {
      if (opt.time_limit_s > 0 && elapsed() + eval_s > opt.time_limit_s) break;  // leave time to evaluate
      double current = -std::numeric_limits<double>::infinity();
      for (int j = 0; j < g.size(); ++j) current = std::max(current, dotRow(Vr, j, v.belief));
      Candidate c = backupAt(model, Vr, v.belief, updater, possible, v.node);
      if (c.value <= current + tol) continue;
      Vector nv = candidateVector(model, Vr, c);
      // Hansen's rule: a backup that dominates a node pointwise replaces it (prefer the visited node).
      auto dominates = [&](int n) {
        for (int s = 0; s < Vr.cols(); ++s)
          if (nv[s] < Vr(n, s) - tol) return false;
        return true;
      };
      int dominated = -1;
      if (!replaced[v.node] && dominates(v.node)) dominated = v.node;
      for (int n = 0; dominated < 0 && n < g.size(); ++n)
        if (!replaced[n] && dominates(n)) dominated = n;
      if (dominated >= 0) {
        next.nodes[dominated] = PolicyNode{c.action, c.successor};
        guess.row(dominated) = nv.transpose();
        replaced[dominated] = 1;
        changed = true;
      } else if ((!budget || next.size() < opt.max_nodes) && next.size() < max_grow) {
        next.nodes.push_back(PolicyNode{c.action, c.successor});
        added.push_back(std::move(nv));
        changed = true;
      }
    }
    if (!changed) break;
    Eigen::MatrixXd full_guess(next.size(), V.cols());
    full_guess.topRows(guess.rows()) = guess;
    for (std::size_t k = 0; k < added.size(); ++k) full_guess.row(guess.rows() + static_cast<long>(k)) = added[k].transpose();
    const double eval_start = elapsed();
    auto e2 = evaluateIterative(model, next, full_guess);
    if (!e2) break;
    eval_s = elapsed() - eval_start;
    Eigen::MatrixXd Vn = std::move(*e2);
    restart(model, next, Vn);
    const double value = startValue(model, next, Vn);
    sum.iterations = iter + 1;
    if (value < current_value - tol) break;  // cannot happen in exact arithmetic; guards round-off
    const bool gained = value > current_value + tol;
    g = std::move(next);
    V = std::move(Vn);
    if (value > best_value + tol || (value >= best_value - tol && g.size() < best.size())) {
      best = g;
      best_value = value;
    }
    if ((!budget || g.size() <= opt.max_nodes) && value > best_in_budget_value + tol) {
      best_in_budget = g;
      best_in_budget_value = value;
    }
    stalls = gained ? 0 : stalls + 1;
    if (stalls >= 2) break;
  }
  const bool use_budget = budget && !best_in_budget.nodes.empty();
  PolicyGraph result = use_budget ? best_in_budget : (budget ? g : best);
  sum.final_value = use_budget ? best_in_budget_value : (budget ? startValue(model, g, V) : best_value);
  sum.nodes_after = result.size();
  if (summary) *summary = sum;
  return result;
}

PolicyGraph graphFromWitnesses(const Model& model, const std::vector<AlphaVector>& alphas, int start_alpha) {
  const auto possible = possibleObservations(model);
  const int O = numObs(model), K = static_cast<int>(alphas.size());
  BeliefUpdater updater(model);
  std::vector<Branch> branches;
  // Node of the blind vector of each action (the solver keeps them first), the fallback successor.
  std::vector<int> blind(static_cast<std::size_t>(model.numActions()), -1);
  for (int k = 0; k < K; ++k)
    if (alphas[k].witness.empty() && blind[alphas[k].action] < 0) blind[alphas[k].action] = k;
  PolicyGraph g;
  g.nodes.resize(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) {
    const AlphaVector& a = alphas[k];
    PolicyNode& node = g.nodes[k];
    node.action = a.action;
    node.successor.assign(static_cast<std::size_t>(O), -1);
    if (a.witness.empty()) {
      for (int o = 0; o < O; ++o)
        if (possible[a.action][o]) node.successor[o] = k;
      continue;
    }
    updater.expand(a.witness, a.action, branches);
    for (const Branch& br : branches) {
      int best = -1;
      lowerValue(alphas, br.belief, &best);
      node.successor[br.observation] = best;
    }
    for (int o = 0; o < O; ++o)
      if (possible[a.action][o] && node.successor[o] < 0) node.successor[o] = blind[a.action] >= 0 ? blind[a.action] : k;
  }
  g.start = start_alpha;
  return minimise(model, g);
}

PolicyGraph mergeByValue(const Model& model, const PolicyGraph& g, const Eigen::MatrixXd& V, double delta) {
  const int N = g.size();
  std::vector<int> rep(static_cast<std::size_t>(N), -1);
  std::vector<std::vector<int>> reps_by_action(static_cast<std::size_t>(model.numActions()));
  const RowMatrix Vr = V;
  const long S = Vr.cols();
  auto close = [&](int a, int b) {
    const double* x = Vr.data() + static_cast<std::ptrdiff_t>(a) * S;
    const double* y = Vr.data() + static_cast<std::ptrdiff_t>(b) * S;
    for (long s = 0; s < S; ++s)
      if (std::abs(x[s] - y[s]) > delta) return false;
    return true;
  };
  // The start node is always its own representative, so it keeps its exact behavior.
  std::vector<int> order{g.start};
  for (int n = 0; n < N; ++n)
    if (n != g.start) order.push_back(n);
  for (int n : order) {
    auto& reps = reps_by_action[g.nodes[n].action];
    for (int m : reps)
      if (close(n, m)) {
        rep[n] = m;
        break;
      }
    if (rep[n] < 0) {
      rep[n] = n;
      reps.push_back(n);
    }
  }
  PolicyGraph out = g;
  for (auto& node : out.nodes)
    for (int& s : node.successor)
      if (s >= 0) s = rep[s];
  return minimise(model, out);
}

PolicyGraph mergeDominated(const Model& model, const PolicyGraph& g, const Eigen::MatrixXd& V, double tolerance) {
  const int N = g.size();
  const RowMatrix Vr = V;
  const long S = Vr.cols();
  // dominates(a, b): V(a, s) ≥ V(b, s) − tolerance for every state.
  auto dominates = [&](int a, int b) {
    const double* x = Vr.data() + static_cast<std::ptrdiff_t>(a) * S;
    const double* y = Vr.data() + static_cast<std::ptrdiff_t>(b) * S;
    for (long s = 0; s < S; ++s)
      if (x[s] < y[s] - tolerance) return false;
    return true;
  };
  // Redirect every edge into a node to a node that dominates it (policy improvement: no value is
  // lost). Prefer the dominating node with the largest value sum, so chains collapse in one pass.
  std::vector<int> order(static_cast<std::size_t>(N));
  for (int n = 0; n < N; ++n) order[n] = n;
  Vector sums = Vr.rowwise().sum();
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sums[a] > sums[b]; });
  std::vector<int> target(static_cast<std::size_t>(N));
  std::vector<int> kept;
  for (int n : order) {
    target[n] = n;
    for (int k : kept)
      if (dominates(k, n)) {
        target[n] = k;
        break;
      }
    if (target[n] == n) kept.push_back(n);
  }
  PolicyGraph out = g;
  for (auto& node : out.nodes)
    for (int& s : node.successor)
      if (s >= 0) s = target[s];
  out.start = target[g.start];
  return minimise(model, out);
}

PolicyGraph policyGraphFromSolution(const Model& model, const Solution& solution, const ImproveOptions& options,
                                    ImproveSummary* summary) {
  const auto t0 = Clock::now();
  auto used = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto outOfTime = [&] { return options.time_limit_s > 0 && used() > options.time_limit_s; };
  int start_alpha = 0;
  lowerValue(solution.alphas, solution.start, &start_alpha);

  // Candidates, each with its value at b0 (Gauss–Seidel, accurate to ~1e-10 relative).
  struct Candidate {
    PolicyGraph graph;
    double value;
    const char* origin;
  };
  std::vector<Candidate> candidates;
  // Screening needs only the value from b0: solve just the pairs the start reaches.
  double last_cost = 0.0;  // seconds the last screening took: merged candidates cost about as much
  auto consider = [&](PolicyGraph g, const char* origin, Eigen::MatrixXd* values_out = nullptr) {
    const double begin = used();
    ExactOptions eo;
    eo.method = ExactOptions::Method::kIterative;
    eo.tolerance = 1e-10;
    eo.full_vectors = false;
    auto ev = evaluateExact(model, g, eo);
    if (!ev) return;
    if (values_out) *values_out = ev->values;
    candidates.push_back({std::move(g), ev->start_value, origin});
    last_cost = used() - begin;
  };
  // Screening merged candidates may use half of the time; policy iteration gets the rest.
  auto noTimeToScreen = [&] { return options.time_limit_s > 0 && used() + last_cost > 0.5 * options.time_limit_s; };

  // 1. The record controller (value ≥ the lower bound) and its value-merged quotients: nodes of the
  //    same action whose value vectors agree within δ are merged, for a decreasing series of δ.
  PolicyGraph rec = graphFromRecords(model, solution.records, solution.alpha_record[start_alpha]);
  const std::size_t pairs = static_cast<std::size_t>(rec.size()) * static_cast<std::size_t>(model.numStates());
  if (pairs <= 20'000'000) rec = minimise(model, rec);
  if (pairs <= 200'000 && rec.size() > 50) {
    // Collapse it by pointwise domination, which keeps its guarantee.
    for (int pass = 0; pass < 3 && !outOfTime(); ++pass) {
      auto full = evaluateIterative(model, rec, Eigen::MatrixXd());
      if (!full) break;
      PolicyGraph d = mergeDominated(model, rec, *full, 1e-12);
      if (d.size() >= rec.size()) break;
      rec = std::move(d);
    }
  }
  // Evaluating the record controller is cheap at any size (it is acyclic apart from the blind
  // vectors' loops: evaluateExact solves it by substitution); merging it is not.
  const bool small_record = rec.size() <= options.max_record_nodes &&
                            countReachablePairs(model, rec, options.max_record_pairs + 1) <= options.max_record_pairs;
  {
    Eigen::MatrixXd V;
    consider(rec, "record", &V);
    // 2. The witness controller: one node per live vector (compact; screened before the merges).
    consider(graphFromWitnesses(model, solution.alphas, start_alpha), "witness");
    if (V.size() > 0 && small_record) {
      const double scale = std::max(1e-12, V.cwiseAbs().maxCoeff());
      int last_size = -1;
      for (double f : {0.3, 0.1, 0.03, 0.01, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5}) {
        if (noTimeToScreen()) break;
        PolicyGraph m = mergeByValue(model, rec, V, f * scale);
        if (m.size() >= rec.size()) break;
        if (m.size() == last_size) continue;
        last_size = m.size();
        consider(std::move(m), "merged");
      }
    }
  }

  // Pick the smallest candidate within the node budget whose value is within the compact tolerance
  // of the best one, then improve it by policy iteration with the remaining time.
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& c : candidates)
    if (options.max_nodes == 0 || c.graph.size() <= options.max_nodes) best = std::max(best, c.value);
  const Candidate* pick = nullptr;
  for (const auto& c : candidates) {
    if (options.max_nodes > 0 && c.graph.size() > options.max_nodes) continue;
    if (c.value < best - options.compact_tolerance * std::max(1e-12, std::abs(best))) continue;
    if (!pick || c.graph.size() < pick->graph.size()) pick = &c;
  }
  if (!pick) {  // nothing fits the budget: improve() shrinks the most valuable candidate
    for (const auto& c : candidates)
      if (!pick || c.value > pick->value) pick = &c;
  }
  if (!pick) return graphFromWitnesses(model, solution.alphas, start_alpha);
  ImproveOptions rest = options;
  if (options.time_limit_s > 0) rest.time_limit_s = std::max(0.01, options.time_limit_s - used());
  for (const auto& a : solution.alphas)
    if (!a.witness.empty()) rest.extra_beliefs.push_back(a.witness);
  ImproveSummary s;
  s.initial_value = s.final_value = pick->value;
  s.nodes_before = s.nodes_after = pick->graph.size();
  const std::size_t pick_pairs = static_cast<std::size_t>(pick->graph.size()) * static_cast<std::size_t>(model.numStates());
  // Policy iteration starts with an evaluation of the pick, about as costly as its screening.
  if (pick_pairs > options.max_improve_pairs || outOfTime() ||
      (options.time_limit_s > 0 && used() + last_cost > options.time_limit_s)) {
    if (summary) *summary = s;
    return pick->graph;
  }
  PolicyGraph out = improve(model, pick->graph, rest, &s);
  if (summary) *summary = s;
  return out;
}

}  // namespace mforge::pomdp
