// Value iteration and policy iteration on small explicit MDPs: closed-form values (a two-state chain,
// absorbing states), a gridworld with walls, a random sparse MDP with a fixed seed. VI and PI must
// agree (same greedy policy, values within 1e-6), PI's values must satisfy the Bellman optimality
// equation, and no policy may beat them. Malformed MDP files are rejected at line:col.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "mforge/rltrain/mdp.hpp"
#include "mforge/rltrain/policy_io.hpp"
#include "mforge/rltrain/solve.hpp"

namespace mforge::rltrain {
namespace {

const std::string kData = std::string(MFORGE_SOURCE_DIR) + "/rltrain/tests/data/";

Mdp readText(const std::string& text, const std::string& name = "inline.mdp") {
  auto m = readMdpText(text, name);
  EXPECT_TRUE(m.ok()) << m.error().str();
  return m.ok() ? std::move(*m) : Mdp{};
}

int stateIndex(const Mdp& m, const std::string& name) {
  for (int s = 0; s < m.numStates(); ++s) {
    if (m.states[static_cast<std::size_t>(s)] == name) return s;
  }
  ADD_FAILURE() << "no state " << name;
  return 0;
}

int actionIndex(const Mdp& m, const std::string& name) {
  for (int a = 0; a < m.numActions(); ++a) {
    if (m.actions[static_cast<std::size_t>(a)] == name) return a;
  }
  ADD_FAILURE() << "no action " << name;
  return 0;
}

struct Both {
  MdpSolution vi, pi;
};

// Solves with VI (tight ε) and PI and checks everything that must hold on any MDP.
Both solveBoth(const Mdp& m) {
  ValueIterationOptions vo;
  vo.epsilon = 1e-10;
  auto vi = valueIteration(m, vo);
  auto pi = policyIteration(m);
  EXPECT_TRUE(vi.ok()) << vi.error().str();
  EXPECT_TRUE(pi.ok()) << pi.error().str();
  if (!vi.ok() || !pi.ok()) return {};
  EXPECT_TRUE(vi->converged);
  EXPECT_TRUE(pi->converged);
  // Same greedy policy, values within 1e-6.
  EXPECT_EQ(vi->policy, pi->policy);
  EXPECT_LE((vi->values - pi->values).cwiseAbs().maxCoeff(), 1e-6);
  // PI's values satisfy the Bellman optimality equation v = max_a (R + γ T v) ...
  const double scale = std::max(1.0, pi->values.cwiseAbs().maxCoeff());
  EXPECT_LE(bellmanResidual(m, pi->values), 1e-9 * scale);
  EXPECT_EQ(pi->residual, bellmanResidual(m, pi->values));
  // ... and are the values of the policy PI reports.
  auto v = evaluatePolicy(m, pi->policy);
  EXPECT_TRUE(v.ok());
  if (v.ok()) {
    EXPECT_LE((*v - pi->values).cwiseAbs().maxCoeff(), 1e-9 * scale);
  }
  // VI's stopping rule: within ε/2 of v*.
  EXPECT_LE((vi->values - pi->values).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_NEAR(pi->start_value, m.start.dot(pi->values), 1e-12 * scale);
  return {std::move(*vi), std::move(*pi)};
}

// ----- a two-state chain with a closed-form value -----

std::string chainText(double gamma, double q, double wait_reward, double absorb_reward) {
  return fmt::format(
      "discount: {}\nvalues: reward\nstates: s0 s1\nactions: wait go\nstart: s0\n"
      "T: wait : s0 : s0 1\nT: go : s0 : s1 {}\nT: go : s0 : s0 {}\nT: * : s1 : s1 1\n"
      "R: wait : s0 : * : * {}\nR: * : s1 : * : * {}\n",
      gamma, q, 1.0 - q, wait_reward, absorb_reward);
}

TEST(ValueAndPolicyIteration, TwoStateChainMatchesTheClosedForm) {
  struct Case {
    double gamma, q, wait, absorb;
  };
  for (const Case c : {Case{0.9, 0.8, 1.0, 2.0}, Case{0.5, 0.1, 1.0, 2.0}, Case{0.99, 0.25, -1.0, 0.5},
                       Case{0.0, 0.5, 1.0, 3.0}}) {
    SCOPED_TRACE(fmt::format("gamma {} q {}", c.gamma, c.q));
    Mdp m = readText(chainText(c.gamma, c.q, c.wait, c.absorb));
    const Both b = solveBoth(m);
    // v(s1) = r1 / (1−γ); waiting forever is worth r_wait / (1−γ); going is worth
    // γ q v(s1) / (1 − γ(1−q)) (a geometric number of tries).
    const double v1 = c.absorb / (1 - c.gamma);
    const double wait = c.wait / (1 - c.gamma);
    const double go = c.gamma * c.q * v1 / (1 - c.gamma * (1 - c.q));
    EXPECT_NEAR(b.pi.values[1], v1, 1e-9 * std::max(1.0, std::abs(v1)));
    EXPECT_NEAR(b.pi.values[0], std::max(wait, go), 1e-9 * std::max(1.0, std::abs(wait)));
    EXPECT_EQ(b.pi.policy[0], go > wait ? actionIndex(m, "go") : actionIndex(m, "wait"));
    EXPECT_NEAR(b.pi.start_value, b.pi.values[0], 1e-12);  // start: s0
  }
}

TEST(ValueAndPolicyIteration, ChainFileAndJacobiSweeps) {
  auto m = readMdpFile(kData + "chain.mdp");
  ASSERT_TRUE(m.ok()) << m.error().str();
  const Both b = solveBoth(*m);
  EXPECT_NEAR(b.pi.values[0], 14.4 / 0.82, 1e-9);
  EXPECT_NEAR(b.pi.values[1], 20.0, 1e-9);
  ValueIterationOptions jo;
  jo.jacobi = true;
  jo.epsilon = 1e-10;
  auto j = valueIteration(*m, jo);
  ASSERT_TRUE(j.ok());
  EXPECT_EQ(j->policy, b.pi.policy);
  EXPECT_LE((j->values - b.pi.values).cwiseAbs().maxCoeff(), 1e-10);
  // Gauss–Seidel never needs more sweeps than Jacobi here (it uses fresher values).
  EXPECT_LE(b.vi.iterations, j->iterations);
  EXPECT_EQ(j->method, "value-iteration (jacobi)");
}

TEST(ValueAndPolicyIteration, AbsorbingStates) {
  auto m = readMdpFile(kData + "absorbing.mdp");
  ASSERT_TRUE(m.ok()) << m.error().str();
  const Both b = solveBoth(*m);
  const double g = m->discount;
  EXPECT_NEAR(b.pi.values[stateIndex(*m, "done")], 0.0, 1e-12);
  EXPECT_NEAR(b.pi.values[stateIndex(*m, "trap")], -1.0 / (1 - g), 1e-9);
  EXPECT_NEAR(b.pi.values[stateIndex(*m, "mid")], -0.1, 1e-12);
  EXPECT_NEAR(b.pi.values[stateIndex(*m, "entry")], -0.1 - g * 0.1, 1e-12);
  EXPECT_EQ(b.pi.policy[static_cast<std::size_t>(stateIndex(*m, "entry"))], actionIndex(*m, "safe"));
  EXPECT_NEAR(b.pi.start_value, -0.1 - g * 0.1, 1e-12);
}

// ----- a gridworld with walls -----

// Rows top to bottom: '.' free, '#' wall (not a state), 'G' goal (+1 on arrival, then absorbing
// with reward 0), 'P' pit (-1 on arrival, absorbing). Moves N E S W succeed with probability 0.8 and
// slip to either side with 0.1; moving into a wall or off the grid stays. Each other step costs 0.04.
std::string gridText(const std::vector<std::string>& rows, double gamma) {
  const int H = static_cast<int>(rows.size());
  const int W = static_cast<int>(rows[0].size());
  auto name = [](int r, int c) { return fmt::format("c{}_{}", r, c); };
  auto cell = [&](int r, int c) { return rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)]; };
  auto free = [&](int r, int c) { return r >= 0 && r < H && c >= 0 && c < W && cell(r, c) != '#'; };
  std::string states;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c)
      if (free(r, c)) states += fmt::format(" {}", name(r, c));
  std::string t;
  const int dr[4] = {-1, 0, 1, 0};
  const int dc[4] = {0, 1, 0, -1};
  const char* act[4] = {"N", "E", "S", "W"};
  std::string goal, pit;
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      if (!free(r, c)) continue;
      const char kind = cell(r, c);
      if (kind == 'G' || kind == 'P') {
        t += fmt::format("T: * : {} : {} 1\n", name(r, c), name(r, c));
        (kind == 'G' ? goal : pit) = name(r, c);
        continue;
      }
      for (int a = 0; a < 4; ++a) {
        // Accumulate per target (slips into walls and the intended move may land on the same cell).
        std::vector<std::pair<std::string, double>> to;
        for (auto [d, p] : {std::pair{a, 0.8}, std::pair{(a + 1) % 4, 0.1}, std::pair{(a + 3) % 4, 0.1}}) {
          const int r2 = r + dr[d], c2 = c + dc[d];
          const std::string target = free(r2, c2) ? name(r2, c2) : name(r, c);
          bool merged = false;
          for (auto& [n, q] : to) {
            if (n == target) {
              q += p;
              merged = true;
            }
          }
          if (!merged) to.emplace_back(target, p);
        }
        for (const auto& [n, q] : to) t += fmt::format("T: {} : {} : {} {}\n", act[a], name(r, c), n, q);
      }
    }
  }
  std::string text = fmt::format("discount: {}\nvalues: reward\nstates:{}\nactions: N E S W\n", gamma, states);
  text += t;
  text += "R: * : * : * : * -0.04\n";
  text += fmt::format("R: * : * : {} : * 1\nR: * : {} : * : * 0\n", goal, goal);
  text += fmt::format("R: * : * : {} : * -1\nR: * : {} : * : * 0\n", pit, pit);
  return text;
}

TEST(ValueAndPolicyIteration, GridworldWithWalls) {
  const std::vector<std::string> rows = {
      "....#...G",
      ".##.#.##P",
      ".#.....#.",
      ".#.###.#.",
      "........."};
  Mdp m = readText(gridText(rows, 0.95), "grid.mdp");
  const Both b = solveBoth(m);
  const auto v = [&](int r, int c) { return b.pi.values[stateIndex(m, fmt::format("c{}_{}", r, c))]; };
  const auto pol = [&](int r, int c) {
    const auto s = static_cast<std::size_t>(stateIndex(m, fmt::format("c{}_{}", r, c)));
    return m.actions[static_cast<std::size_t>(b.pi.policy[s])];
  };
  EXPECT_NEAR(v(0, 8), 0.0, 1e-12);  // the goal, after arrival
  EXPECT_NEAR(v(1, 8), 0.0, 1e-12);  // the pit
  // Next to the goal, walk into it.
  EXPECT_EQ(pol(0, 7), "E");
  // The wall at column 4 separates the top-left room: its cells must go down and around.
  EXPECT_EQ(pol(0, 3), "S");
  // Farther from the goal along the path is worth less.
  EXPECT_GT(v(0, 7), v(0, 6));
  EXPECT_GT(v(2, 3), v(0, 0));
  EXPECT_GT(v(0, 7), 0.0);
}

// ----- a random sparse MDP -----

std::string randomMdpText(int S, int A, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::string text = fmt::format("discount: 0.95\nvalues: reward\nstates: {}\nactions: {}\n", S, A);
  for (int a = 0; a < A; ++a) {
    for (int s = 0; s < S; ++s) {
      const int k = 1 + static_cast<int>(rng() % 4);
      std::vector<int> to;
      std::vector<double> w;
      for (int i = 0; i < k; ++i) {
        int t = static_cast<int>(rng() % static_cast<unsigned>(S));
        if (std::find(to.begin(), to.end(), t) != to.end()) continue;
        to.push_back(t);
        w.push_back(0.05 + u(rng));
      }
      double total = 0;
      for (double x : w) total += x;
      for (std::size_t i = 0; i < to.size(); ++i) {
        text += fmt::format("T: {} : {} : {} {:.17g}\n", a, s, to[i], w[i] / total);
      }
      text += fmt::format("R: {} : {} : * : * {:.3f}\n", a, s, 2 * u(rng) - 1);
    }
  }
  return text;
}

TEST(ValueAndPolicyIteration, RandomSparseMdp) {
  const int S = 300, A = 4;
  Mdp m = readText(randomMdpText(S, A, 12345), "random.mdp");
  ASSERT_EQ(m.numStates(), S);
  const Both b = solveBoth(m);
  // No policy does better than PI's anywhere: try random ones and one-state deviations.
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<int> p(static_cast<std::size_t>(S));
    for (int& a : p) a = static_cast<int>(rng() % A);
    auto v = evaluatePolicy(m, p);
    ASSERT_TRUE(v.ok());
    EXPECT_LE((*v - b.pi.values).maxCoeff(), 1e-9);
  }
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<int> p = b.pi.policy;
    const auto s = static_cast<std::size_t>(rng() % S);
    p[s] = (p[s] + 1 + static_cast<int>(rng() % (A - 1))) % A;
    auto v = evaluatePolicy(m, p);
    ASSERT_TRUE(v.ok());
    EXPECT_LE((*v - b.pi.values).maxCoeff(), 1e-9);
  }
  // PI needs far fewer iterations than VI sweeps.
  EXPECT_LT(b.pi.iterations, b.vi.iterations);
}

TEST(ValueAndPolicyIteration, IterationBudgetIsReported) {
  Mdp m = readText(randomMdpText(50, 3, 99));
  ValueIterationOptions vo;
  vo.max_iterations = 3;
  auto vi = valueIteration(m, vo);
  ASSERT_TRUE(vi.ok());
  EXPECT_FALSE(vi->converged);
  EXPECT_EQ(vi->iterations, 3);
  EXPECT_GT(vi->residual, 0.0);
  vo.epsilon = -1;
  EXPECT_EQ(valueIteration(m, vo).error().code, ErrorCode::kUsage);
  // PI from the reward-greedy policy needs more than one improvement step here.
  PolicyIterationOptions po;
  po.max_iterations = 1;
  auto pi = policyIteration(m, po);
  ASSERT_TRUE(pi.ok());
  EXPECT_FALSE(pi->converged);
  EXPECT_EQ(pi->iterations, 1);
  EXPECT_GT(pi->residual, 1e-9);
  po.max_iterations = 0;
  EXPECT_EQ(policyIteration(m, po).error().code, ErrorCode::kUsage);
}

TEST(PolicyJson, IsDeterministicAndComplete) {
  auto m = readMdpFile(kData + "chain.mdp");
  ASSERT_TRUE(m.ok());
  auto pi = policyIteration(*m);
  ASSERT_TRUE(pi.ok());
  const std::string a = writePolicyJson(*m, *pi, "pi", "chain.mdp");
  auto again = policyIteration(*m);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(a, writePolicyJson(*m, *again, "pi", "chain.mdp"));
  auto j = nlohmann::json::parse(a);
  EXPECT_EQ(j["format"], kMdpPolicyFormat);
  EXPECT_EQ(j["version"], kMdpPolicyVersion);
  ASSERT_EQ(j["policy"].size(), 2u);
  EXPECT_EQ(j["policy"][0]["state"], "s0");
  EXPECT_EQ(j["policy"][0]["action"], "go");
  EXPECT_EQ(j["policy"][0]["action_index"], 1);
  EXPECT_DOUBLE_EQ(j["policy"][1]["value"].get<double>(), pi->values[1]);
  EXPECT_DOUBLE_EQ(j["start_value"].get<double>(), pi->start_value);
}

// ----- reading -----

TEST(ReadMdp, MalformedFilesAreRejectedAtLineAndColumn) {
  struct Case {
    std::string text, needle, message;
    int line;
  };
  const std::string pre = "discount: 0.9\nstates: a b\nactions: x\n";
  for (const Case& c : {
           Case{pre + "T: x : a : c 1\n", "c 1", "undefined state 'c'", 4},
           Case{pre + "T: y : a : b 1\n", "y :", "undefined action 'y'", 4},
           Case{pre + "T: x : a : b 0.5\nT: x : b : b 1\n", "T: x : a", "row sums to 0.5", 4},
           Case{pre + "T: x : a : b 1.5\nT: x : b : b 1\n", "1.5", "greater than 1", 4},
           Case{pre + "T: x identity\nR: x : a : b : o 1\n", "o 1", "no 'observations:'", 5},
           Case{pre + "T: x : a : b .5\n", ".5", "", 4},
       }) {
    SCOPED_TRACE(c.text);
    auto m = readMdpText(c.text, "bad.mdp");
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.error().code, ErrorCode::kBadInput);
    EXPECT_EQ(m.error().where.file, "bad.mdp");
    EXPECT_EQ(m.error().where.line, c.line) << m.error().str();
    // The column of the offending token on its line.
    std::size_t line_start = 0;
    for (int l = 1; l < c.line; ++l) line_start = c.text.find('\n', line_start) + 1;
    const int col = static_cast<int>(c.text.find(c.needle, line_start) - line_start) + 1;
    EXPECT_EQ(m.error().where.col, col) << m.error().str();
    EXPECT_NE(m.error().message.find(c.message), std::string::npos) << m.error().str();
  }
}

TEST(ReadMdp, DiscountOneAndPomdpsAreRefused) {
  auto one = readMdpText("discount: 1\nstates: 1\nactions: 1\nT: 0 identity\n", "one.mdp");
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.error().where.str(), "one.mdp:1:11");  // at the number in "discount: 1"
  EXPECT_NE(one.error().message.find("discount in [0, 1)"), std::string::npos) << one.error().str();
  const std::string pomdp =
      "discount: 0.9\nstates: 2\nactions: 1\nobservations: 2\nT: 0 identity\nO: 0 uniform\nR: 0 : 1 : * : * 1\n";
  auto refused = readMdpText(pomdp, "p.pomdp");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("POMDP"), std::string::npos);
  // Its underlying MDP: state 1 pays 1 forever.
  auto under = readMdpText(pomdp, "p.pomdp", true);
  ASSERT_TRUE(under.ok()) << under.error().str();
  auto pi = policyIteration(*under);
  ASSERT_TRUE(pi.ok());
  EXPECT_NEAR(pi->values[1], 10.0, 1e-9);
  EXPECT_NEAR(pi->values[0], 0.0, 1e-12);
}

TEST(ReadMdp, ValidateCatchesHandBuiltMistakes) {
  auto m = readMdpFile(kData + "chain.mdp");
  ASSERT_TRUE(m.ok());
  Mdp bad = *m;
  bad.transition[0].coeffRef(0, 0) = 0.5;
  EXPECT_NE(bad.validate().error().message.find("row sums to 0.5"), std::string::npos);
  bad = *m;
  bad.reward(0, 0) = std::nan("");
  EXPECT_FALSE(bad.validate().ok());
  bad = *m;
  bad.start = Vector::Zero(2);
  EXPECT_FALSE(bad.validate().ok());
  EXPECT_FALSE(valueIteration(bad).ok());
}

}  // namespace
}  // namespace mforge::rltrain
