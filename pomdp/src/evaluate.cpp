// Exact evaluation of a policy graph (sparse LU with UMFPACK) and Monte-Carlo simulation.
#include "mforge/pomdp/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <unordered_set>

#include <Eigen/SparseCore>
#include <Eigen/UmfPackSupport>
#include <fmt/format.h>

namespace mforge::pomdp {

namespace {

// Largest |N|·|S| for which we allocate the pair-indexed arrays.
constexpr std::size_t kMaxPairs = 400'000'000;
// Blocks up to this size are always factorised (the LU is cheap whatever its fill).
constexpr long kAlwaysDirect = 20'000;

struct PairSystem {
  const Model& m;
  const PolicyGraph& g;
  std::size_t S;

  std::size_t pairId(int n, int s) const { return static_cast<std::size_t>(n) * S + static_cast<std::size_t>(s); }

  // Calls fn(target_pair, coefficient) for each term γ·T·O of the row of pair (n, s).
  template <typename Fn>
  void forEachTerm(int n, int s, Fn&& fn) const {
    const PolicyNode& node = g.nodes[n];
    const int a = node.action;
    for (SparseMatrix::InnerIterator t(m.transition[a], s); t; ++t) {
      const int s2 = t.col();
      if (m.isMdp()) {
        fn(pairId(node.successor.empty() ? n : node.successor[0], s2), t.value());
        continue;
      }
      for (SparseMatrix::InnerIterator o(m.observation[a], s2); o; ++o) {
        int succ = node.successor[o.col()];
        fn(pairId(succ, s2), t.value() * o.value());
      }
    }
  }
};

// Solves x_i = R_i + γ Σ_j P_ij x_j for the pairs in `part` (given values of all other pairs in x).
Expected<void> solvePart(const PairSystem& sys, const std::vector<std::size_t>& part, Vector& x,
                         const ExactOptions& opt, std::string& method) {
  if (part.empty()) return {};
  const double gamma = sys.m.discount;
  // Map pair → local index via a hash-free sorted lookup: part is sorted.
  auto localIndex = [&part](std::size_t pair) -> long {
    auto it = std::lower_bound(part.begin(), part.end(), pair);
    if (it == part.end() || *it != pair) return -1;
    return static_cast<long>(it - part.begin());
  };
  const long n = static_cast<long>(part.size());
  Vector rhs(n);
  std::vector<Eigen::Triplet<double, int>> triplets;
  triplets.reserve(static_cast<std::size_t>(n) * 4);
  for (long i = 0; i < n; ++i) {
    const int node = static_cast<int>(part[i] / sys.S);
    const int s = static_cast<int>(part[i] % sys.S);
    double b = sys.m.reward(s, sys.g.nodes[node].action);
    triplets.emplace_back(static_cast<int>(i), static_cast<int>(i), 1.0);
    sys.forEachTerm(node, s, [&](std::size_t target, double p) {
      long j = localIndex(target);
      if (j < 0) {
        b += gamma * p * x[static_cast<long>(target)];
      } else {
        triplets.emplace_back(static_cast<int>(i), static_cast<int>(j), -gamma * p);
      }
    });
    rhs[i] = b;
  }
  if (triplets.size() == static_cast<std::size_t>(n)) {
    // No pair of the part depends on another: the values are the right-hand side (back
    // substitution; the common case for a node of an acyclic part of the graph).
    for (long i = 0; i < n; ++i) x[static_cast<long>(part[i])] = rhs[i];
    return {};
  }
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> A(n, n);
  A.setFromTriplets(triplets.begin(), triplets.end());
  triplets.clear();
  triplets.shrink_to_fit();

  Vector sol;
  bool solved = false;
  bool direct = opt.method == ExactOptions::Method::kDirect ||
                (opt.method == ExactOptions::Method::kAuto && static_cast<std::size_t>(n) <= opt.max_direct_unknowns);
  // The symmetric strategy with METIS ordering: on controller systems (a few non-zeros per row,
  // long cycles through the graph) it fills in far less than the default unsymmetric COLAMD —
  // measured 2.5 s vs 25 s on a 98-node hallway2 graph, 8.7 s vs 12 s on RockSample[7,8].
  auto configure = [](double* control) {
    control[UMFPACK_STRATEGY] = UMFPACK_STRATEGY_SYMMETRIC;
    control[UMFPACK_ORDERING] = UMFPACK_ORDERING_METIS;
  };
  if (direct && opt.method == ExactOptions::Method::kAuto && n > kAlwaysDirect) {
    // Large blocks: factorise only if UMFPACK's own estimate of the factorisation's flops is below
    // what Gauss–Seidel would spend (sweeps to the tolerance × non-zeros): long cycles through a
    // controller can make the LU fill in badly (measured: 29 s LU vs 8 s Gauss–Seidel on a
    // 2080-node hallway2 controller).
    A.makeCompressed();
    double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
    umfpack_di_defaults(control);
    configure(control);
    void* symbolic = nullptr;
    if (umfpack_di_symbolic(static_cast<int>(n), static_cast<int>(n), A.outerIndexPtr(), A.innerIndexPtr(),
                            A.valuePtr(), &symbolic, control, info) == UMFPACK_OK) {
      const double sweeps = std::log(std::max(1e-300, opt.tolerance)) / std::log(std::max(1e-12, gamma));
      const double gs_flops = 2.0 * static_cast<double>(A.nonZeros()) * std::max(1.0, sweeps);
      if (info[UMFPACK_FLOPS_ESTIMATE] > gs_flops) direct = false;
    }
    if (symbolic) umfpack_di_free_symbolic(&symbolic);
  }
  if (direct) {
    Eigen::UmfPackLU<Eigen::SparseMatrix<double, Eigen::ColMajor, int>> lu;
    configure(lu.umfpackControl().data());
    lu.compute(A);
    if (lu.info() == Eigen::Success) {
      sol = lu.solve(rhs);
      solved = lu.info() == Eigen::Success && sol.allFinite();
      if (solved) method = method.empty() || method == "umfpack" ? "umfpack" : "umfpack+gauss-seidel";
    }
  }
  if (!solved) {
    // Gauss–Seidel on the row-major copy: a contraction with factor γ in the max norm.
    Eigen::SparseMatrix<double, Eigen::RowMajor, int> R = A;
    sol = Vector::Zero(n);
    for (long i = 0; i < n; ++i) sol[i] = x[static_cast<long>(part[i])];  // warm start (zero if none)
    const double scale = std::max(1.0, rhs.cwiseAbs().maxCoeff() / std::max(1e-12, 1.0 - gamma));
    for (int sweep = 0; sweep < 100000; ++sweep) {
      double change = 0.0;
      for (long i = 0; i < n; ++i) {
        double diag = 1.0, acc = rhs[i];
        for (Eigen::SparseMatrix<double, Eigen::RowMajor, int>::InnerIterator it(R, i); it; ++it) {
          if (it.col() == i) diag = it.value();
          else acc -= it.value() * sol[it.col()];
        }
        double v = acc / diag;
        change = std::max(change, std::abs(v - sol[i]));
        sol[i] = v;
      }
      if (change <= opt.tolerance * scale * (1.0 - gamma)) break;
    }
    method = method.empty() || method == "gauss-seidel" ? "gauss-seidel" : "umfpack+gauss-seidel";
  }
  for (long i = 0; i < n; ++i) x[static_cast<long>(part[i])] = sol[i];
  return {};
}

// Strongly connected components of the node graph (edges: node -> its successors), listed so that
// every component comes after all components it can reach (Tarjan's order, iterative). Solving the
// components in this order makes the system block triangular: each block sees only solved values.
std::vector<std::vector<int>> componentsSuccessorsFirst(const Model& m, const PolicyGraph& g) {
  const int N = g.size();
  auto successors = [&](int n) -> std::vector<int> {
    const PolicyNode& node = g.nodes[n];
    if (m.isMdp()) return {node.successor.empty() ? n : node.successor[0]};
    std::vector<int> out;
    for (int s : node.successor)
      if (s >= 0) out.push_back(s);
    return out;
  };
  std::vector<int> index(static_cast<std::size_t>(N), -1), low(static_cast<std::size_t>(N), 0);
  std::vector<char> on_stack(static_cast<std::size_t>(N), 0);
  std::vector<int> stack;
  std::vector<std::vector<int>> components;
  struct Frame {
    int node;
    std::vector<int> next;
    std::size_t pos;
  };
  int counter = 0;
  for (int root = 0; root < N; ++root) {
    if (index[root] >= 0) continue;
    std::vector<Frame> frames;
    auto open = [&](int n) {
      index[n] = low[n] = counter++;
      stack.push_back(n);
      on_stack[n] = 1;
      frames.push_back({n, successors(n), 0});
    };
    open(root);
    while (!frames.empty()) {
      Frame& f = frames.back();
      if (f.pos < f.next.size()) {
        const int w = f.next[f.pos++];
        if (index[w] < 0) {
          open(w);
        } else if (on_stack[w]) {
          low[f.node] = std::min(low[f.node], index[w]);
        }
        continue;
      }
      const int v = f.node;
      frames.pop_back();
      if (!frames.empty()) low[frames.back().node] = std::min(low[frames.back().node], low[v]);
      if (low[v] == index[v]) {
        std::vector<int> comp;
        int w = -1;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[w] = 0;
          comp.push_back(w);
        } while (w != v);
        components.push_back(std::move(comp));
      }
    }
  }
  return components;
}

// Deterministic uniform double in [0, 1) from a 64-bit engine, identical on every platform.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

int sampleRow(const SparseMatrix& m, int row, double u) {
  double acc = 0.0;
  int last = -1;
  for (SparseMatrix::InnerIterator it(m, row); it; ++it) {
    acc += it.value();
    last = static_cast<int>(it.col());
    if (u < acc) return last;
  }
  return last;  // round-off: the last non-zero
}

}  // namespace

Expected<ExactValue> evaluateExact(const Model& model, const PolicyGraph& graph, const ExactOptions& options) {
  if (auto c = checkClosed(model, graph); !c) return c.error();
  if (!(model.discount < 1.0)) {
    return Error{ErrorCode::kBadInput, fmt::format("discount {}: exact evaluation needs a discount below 1", model.discount),
                 model.discount_where};
  }
  const std::size_t S = static_cast<std::size_t>(model.numStates());
  const std::size_t N = static_cast<std::size_t>(graph.size());
  if (N * S > kMaxPairs) {
    return Error{ErrorCode::kBadInput,
                 fmt::format("policy graph of {} nodes over {} states is too large to evaluate exactly", N, S), {}};
  }
  PairSystem sys{model, graph, S};
  // Part 1: closure of (start, supp b0).
  std::vector<char> seen(N * S, 0);
  std::vector<std::size_t> stack, part1;
  for (int s = 0; s < model.numStates(); ++s) {
    if (model.initial_belief[s] > 0.0) {
      std::size_t p = sys.pairId(graph.start, s);
      seen[p] = 1;
      stack.push_back(p);
    }
  }
  while (!stack.empty()) {
    std::size_t p = stack.back();
    stack.pop_back();
    part1.push_back(p);
    sys.forEachTerm(static_cast<int>(p / S), static_cast<int>(p % S), [&](std::size_t q, double) {
      if (!seen[q]) {
        seen[q] = 1;
        stack.push_back(q);
      }
    });
  }
  std::sort(part1.begin(), part1.end());
  ExactValue result;
  result.reachable_pairs = part1.size();
  Vector x = Vector::Zero(static_cast<long>(N * S));
  if (options.initial != nullptr && options.initial->cols() == static_cast<long>(S)) {
    const long rows = std::min<long>(options.initial->rows(), static_cast<long>(N));
    for (long n = 0; n < rows; ++n)
      for (std::size_t s = 0; s < S; ++s) x[static_cast<long>(n * S + s)] = (*options.initial)(n, static_cast<long>(s));
  }
  // Both parts are solved one strongly connected component of the graph at a time, successors
  // first: a controller that is acyclic apart from small loops (the solver's record controller,
  // whose nodes point to older nodes) is solved by back substitution and small blocks.
  const auto components = componentsSuccessorsFirst(model, graph);
  std::size_t unknowns = 0;
  std::vector<std::size_t> part;
  for (int pass = 0; pass < (options.full_vectors ? 2 : 1); ++pass) {
    const char want = pass == 0 ? 1 : 0;  // pass 0: pairs the start reaches; pass 1: the rest
    for (const auto& comp : components) {
      part.clear();
      for (int n : comp)
        for (std::size_t s = 0; s < S; ++s)
          if (seen[sys.pairId(n, static_cast<int>(s))] == want) part.push_back(sys.pairId(n, static_cast<int>(s)));
      std::sort(part.begin(), part.end());
      if (auto r = solvePart(sys, part, x, options, result.method); !r) return r.error();
      unknowns += part.size();
    }
  }
  result.unknowns = unknowns;
  if (result.method.empty()) result.method = "substitution";  // no block needed a factorisation
  result.values.resize(static_cast<long>(N), static_cast<long>(S));
  for (std::size_t n = 0; n < N; ++n)
    for (std::size_t s = 0; s < S; ++s) result.values(static_cast<long>(n), static_cast<long>(s)) = x[static_cast<long>(n * S + s)];
  result.start_value = model.initial_belief.dot(result.values.row(graph.start).transpose());
  // Residual of the Bellman equations over the solved pairs.
  double residual = 0.0;
  for (std::size_t p = 0; p < N * S; ++p) {
    if (!options.full_vectors && !seen[p]) continue;
    const int n = static_cast<int>(p / S), s = static_cast<int>(p % S);
    double v = model.reward(s, graph.nodes[n].action);
    sys.forEachTerm(n, s, [&](std::size_t q, double c) { v += model.discount * c * x[static_cast<long>(q)]; });
    residual = std::max(residual, std::abs(v - x[static_cast<long>(p)]));
  }
  result.residual = residual;
  return result;
}

std::size_t countReachablePairs(const Model& model, const PolicyGraph& graph, std::size_t limit) {
  const std::size_t S = static_cast<std::size_t>(model.numStates());
  PairSystem sys{model, graph, S};
  std::unordered_set<std::size_t> seen;
  std::vector<std::size_t> stack;
  for (int s = 0; s < model.numStates(); ++s)
    if (model.initial_belief[s] > 0.0 && seen.insert(sys.pairId(graph.start, s)).second) stack.push_back(sys.pairId(graph.start, s));
  while (!stack.empty() && seen.size() < limit) {
    std::size_t p = stack.back();
    stack.pop_back();
    sys.forEachTerm(static_cast<int>(p / S), static_cast<int>(p % S), [&](std::size_t q, double) {
      if (seen.insert(q).second) stack.push_back(q);
    });
  }
  return std::min(seen.size(), limit);
}

MonteCarloValue simulate(const Model& model, const PolicyGraph& graph, const MonteCarloOptions& options) {
  MonteCarloValue out;
  out.simulations = std::max(0, options.simulations);
  const double gamma = model.discount;
  int horizon = options.horizon;
  if (horizon <= 0) {
    horizon = gamma < 1.0 ? static_cast<int>(std::ceil(std::log(1e-6 * (1.0 - gamma)) / std::log(gamma))) : 1000;
    horizon = std::clamp(horizon, 1, 100000);
  }
  out.horizon = horizon;
  if (out.simulations == 0) return out;
  std::mt19937_64 rng(options.seed);
  // Start-state sampling from the dense b0.
  std::vector<double> cdf(static_cast<std::size_t>(model.numStates()));
  double acc = 0.0;
  for (int s = 0; s < model.numStates(); ++s) cdf[s] = (acc += model.initial_belief[s]);
  double sum = 0.0, sum_sq = 0.0;
  for (int k = 0; k < out.simulations; ++k) {
    double u = uniform01(rng) * acc;
    int s = static_cast<int>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    s = std::min(s, model.numStates() - 1);
    int n = graph.start;
    double total = 0.0, discount = 1.0;
    for (int t = 0; t < horizon; ++t) {
      const PolicyNode& node = graph.nodes[n];
      const int a = node.action;
      const int s2 = sampleRow(model.transition[a], s, uniform01(rng));
      int o = 0;
      if (!model.isMdp()) o = sampleRow(model.observation[a], s2, uniform01(rng));
      total += discount * model.full_reward(a, s, s2, o);
      discount *= gamma;
      s = s2;
      const int next = model.isMdp() ? (node.successor.empty() ? n : node.successor[0]) : node.successor[o];
      n = next >= 0 ? next : n;
    }
    sum += total;
    sum_sq += total * total;
  }
  const double N = out.simulations;
  out.mean = sum / N;
  double var = N > 1 ? std::max(0.0, (sum_sq - N * out.mean * out.mean) / (N - 1)) : 0.0;
  out.stddev = std::sqrt(var);
  out.ci95 = 1.96 * out.stddev / std::sqrt(N);
  return out;
}

}  // namespace mforge::pomdp
