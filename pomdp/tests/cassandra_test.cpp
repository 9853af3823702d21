// Cassandra reader: an oracle test over the 62 public models (sizes and discount re-derived by an
// independent scan of each preamble, stochastic rows), the 4 known-invalid files, and the grammar
// corners of ALGORITHMS §5 on small inline models.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "mforge/pomdp/io.hpp"
#include "mforge/support/files.hpp"

namespace mforge::pomdp {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> filesIn(const std::string& dir) {
  std::vector<std::string> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

const std::string kCassandraDir = std::string(MFORGE_SHARED_DIR) + "/pomdp/cassandra";
const std::string kInvalidDir = std::string(MFORGE_SHARED_DIR) + "/pomdp/invalid";

// The oracle: what the preamble declares, found without the reader. Comments stripped, ':' split
// off, then `kw :` followed by an integer (a count) or by the names up to the next `word :`.
struct Declared {
  int states = -1, actions = -1, observations = 0;
  double discount = -1.0;
};

Declared scanPreamble(const std::string& text) {
  std::vector<std::string> toks;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    line = line.substr(0, line.find('#'));
    std::string spaced;
    for (char c : line) {
      if (c == ':') spaced += " : ";
      else spaced += c;
    }
    std::istringstream ws(spaced);
    std::string t;
    while (ws >> t) toks.push_back(t);
  }
  auto isStatement = [&](std::size_t i) {
    return (i + 1 < toks.size() && toks[i + 1] == ":") || toks[i] == "start";
  };
  Declared d;
  for (std::size_t i = 0; i + 2 < toks.size(); ++i) {
    if (toks[i + 1] != ":") continue;
    const std::string& kw = toks[i];
    if (kw == "T" || kw == "O" || kw == "R") break;
    if (kw == "discount") d.discount = std::stod(toks[i + 2]);
    int* target = kw == "states" ? &d.states : kw == "actions" ? &d.actions : kw == "observations" ? &d.observations : nullptr;
    if (target == nullptr) continue;
    if (std::isdigit(static_cast<unsigned char>(toks[i + 2][0]))) {
      *target = std::stoi(toks[i + 2]);
    } else {
      int n = 0;
      for (std::size_t j = i + 2; j < toks.size() && !isStatement(j); ++j) ++n;
      *target = n;
    }
  }
  return d;
}

void expectStochasticRows(const SparseMatrix& m, const std::string& what) {
  for (int r = 0; r < m.outerSize(); ++r) {
    double sum = 0.0;
    for (SparseMatrix::InnerIterator it(m, r); it; ++it) {
      ASSERT_GE(it.value(), 0.0) << what << " row " << r;
      sum += it.value();
    }
    ASSERT_NEAR(sum, 1.0, 1e-5) << what << " row " << r;
  }
}

TEST(CassandraCorpus, EveryFileMatchesItsPreambleAndIsStochastic) {
  const auto files = filesIn(kCassandraDir);
  if (files.empty()) GTEST_SKIP() << "no corpus at " << kCassandraDir;
  EXPECT_EQ(files.size(), 62u);
  for (const auto& path : files) {
    SCOPED_TRACE(path);
    auto text = readFile(path);
    ASSERT_TRUE(text.ok());
    const Declared d = scanPreamble(*text);
    auto m = readModelFile(path);
    ASSERT_TRUE(m.ok()) << m.error().str();
    EXPECT_EQ(m->numStates(), d.states);
    EXPECT_EQ(m->numActions(), d.actions);
    EXPECT_EQ(m->numObservations(), d.observations);
    EXPECT_DOUBLE_EQ(m->discount, d.discount);
    ASSERT_EQ(static_cast<int>(m->transition.size()), m->numActions());
    for (int a = 0; a < m->numActions(); ++a) {
      expectStochasticRows(m->transition[static_cast<std::size_t>(a)], "T");
      if (!m->isMdp()) expectStochasticRows(m->observation[static_cast<std::size_t>(a)], "O");
    }
    EXPECT_NEAR(m->initial_belief.sum(), 1.0, 1e-5);
    EXPECT_EQ(m->reward.rows(), m->numStates());
    EXPECT_EQ(m->reward.cols(), m->numActions());
  }
}

TEST(CassandraCorpus, InvalidFilesAreRejectedWithAPlace) {
  struct Case {
    const char* file;
    const char* message;
    int line;
  };
  // Expected places read off the files: parr95 line 12 is the second `start`; pomdp-ex line 11
  // names an undefined state; ejs7's `O : 1` block starts at line 21; mini-hall2 never sets
  // T for state 12 (the place is its `states: 13` on line 11, the message names action and state).
  const Case cases[] = {
      {"parr95.95.pomdp", "duplicate 'start'", 12},
      {"pomdp-ex.pomdp", "undefined state 'second-state'", 11},
      {"ejs7.POMDP", "O: action '1', state '1': row sums to 1.1", 21},
      {"mini-hall2.pomdp", "T: action '0', state '12': row sums to 0", 11},
  };
  if (filesIn(kInvalidDir).empty()) GTEST_SKIP() << "no corpus at " << kInvalidDir;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string path = kInvalidDir + "/" + c.file;
    auto m = readModelFile(path);
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.error().code, ErrorCode::kBadInput);
    EXPECT_NE(m.error().message.find(c.message), std::string::npos) << m.error().str();
    EXPECT_EQ(m.error().where.file, path);
    EXPECT_EQ(m.error().where.line, c.line) << m.error().str();
  }
}

// ----- grammar corners -----

Model read(const std::string& text, ReadNotes* notes = nullptr) {
  auto m = readCassandra(text, "inline.pomdp", notes);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().str());
  return m.ok() ? std::move(m).value() : Model{};
}

double t(const Model& m, int a, int s, int s2) { return m.transition[static_cast<std::size_t>(a)].coeff(s, s2); }
double o(const Model& m, int a, int s2, int z) { return m.observation[static_cast<std::size_t>(a)].coeff(s2, z); }

TEST(CassandraGrammar, PreambleInAnyOrderWithOddSpacing) {
  Model m = read("observations: yes no\n  actions:go stay\nstates : a b c\n values: reward\ndiscount   :   0.5\n"
                 "T: * identity\nO: * uniform\n");
  EXPECT_EQ(m.states, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(m.actions, (std::vector<std::string>{"go", "stay"}));
  EXPECT_EQ(m.discount, 0.5);
  EXPECT_EQ(t(m, 1, 2, 2), 1.0);
  EXPECT_EQ(o(m, 0, 1, 1), 0.5);
  // Uniform start by default.
  EXPECT_DOUBLE_EQ(m.initial_belief[1], 1.0 / 3);
}

TEST(CassandraGrammar, CountsGiveIndexNamesAndNoObservationsIsAnMdp) {
  Model m = read("discount: 1\nvalues: reward\nstates: 2\nactions: 1\nT: 0 : 0 : 1 1\nT: 0 : 1 : 1 1.\n"
                 "R: 0 : 0 : * : * 5.\n");
  EXPECT_TRUE(m.isMdp());
  EXPECT_TRUE(m.observation.empty());
  EXPECT_EQ(m.states, (std::vector<std::string>{"0", "1"}));
  EXPECT_EQ(m.reward(0, 0), 5.0);
}

TEST(CassandraGrammar, LastSpecificationWinsBothWays) {
  Model m = read(
      "discount: 0.9\nvalues: reward\nstates: 3\nactions: 2\nobservations: 1\n"
      "T: * : * : 0 1.0\n"        // everything to state 0
      "T: 0 : 1 : 0 0.0\n"        // erase one entry...
      "T: 0 : 1 : 2 1e0\n"        // ...and move it
      "T: 1 : * \n 0 0 1\n"       // a wildcard row overwrites earlier specific entries
      "T: 1 : 2 : 2 0\nT: 1 : 2 : 1 1\n"
      "O: * : * : * 1\n");
  EXPECT_EQ(t(m, 0, 0, 0), 1.0);
  EXPECT_EQ(t(m, 0, 1, 0), 0.0);
  EXPECT_EQ(t(m, 0, 1, 2), 1.0);
  EXPECT_EQ(t(m, 1, 0, 0), 0.0);
  EXPECT_EQ(t(m, 1, 0, 2), 1.0);
  EXPECT_EQ(t(m, 1, 2, 1), 1.0);
  EXPECT_EQ(m.transition[1].nonZeros(), 3);  // zeros are not stored
}

TEST(CassandraGrammar, StartForms) {
  const std::string pre = "discount: 0.9\nvalues: reward\nstates: a b c d\nactions: x\nobservations: z\n";
  const std::string body = "T: x identity\nO: x uniform\n";
  EXPECT_EQ(read(pre + "start:\n\n 0.25 0.25\n0.5 0\n" + body).initial_belief[2], 0.5);
  EXPECT_EQ(read(pre + "start: uniform\n" + body).initial_belief[3], 0.25);
  EXPECT_EQ(read(pre + "start: c\n" + body).initial_belief[2], 1.0);
  EXPECT_EQ(read(pre + "start: 3\n" + body).initial_belief[3], 1.0);  // a lone integer is an index
  Model inc = read(pre + "start include: a 2\n" + body);
  EXPECT_EQ(inc.initial_belief[0], 0.5);
  EXPECT_EQ(inc.initial_belief[1], 0.0);
  Model exc = read(pre + "start exclude: d\n" + body);
  EXPECT_DOUBLE_EQ(exc.initial_belief[0], 1.0 / 3);
  EXPECT_EQ(exc.initial_belief[3], 0.0);
  EXPECT_EQ(read(pre + "start include: *\n" + body).initial_belief[1], 0.25);
}

TEST(CassandraGrammar, ResetUsesTheStartBelief) {
  Model m = read("discount: 0.9\nvalues: reward\nstates: 3\nactions: 1\nobservations: 1\nstart: 0.5 0.5 0\n"
                 "T: 0 : * : 2 1\nT: 0 : 2 reset\nO: 0 : * uniform\n");
  EXPECT_EQ(t(m, 0, 2, 0), 0.5);
  EXPECT_EQ(t(m, 0, 2, 2), 0.0);
  EXPECT_EQ(t(m, 0, 0, 2), 1.0);
}

TEST(CassandraGrammar, RewardFormsAndCostNegation) {
  Model m = read(
      "discount: 0.9\nvalues: cost\nstates: 2\nactions: 1\nobservations: 2\n"
      "T: 0 uniform\nO: 0\n1 0\n0 1\n"
      "R: 0 : 0 : * : * 4\n"
      "R: 0 : 1 : 0 \n 2 6\n"           // row form: one value per observation
      "R: 0 : 1\n 1 2\n 3 4\n");         // matrix form overrides it
  const auto& rules = m.full_reward.rules();
  ASSERT_EQ(rules.size(), 1u + 2u + 4u);
  EXPECT_EQ(rules[0].value, -4.0);
  EXPECT_EQ(m.full_reward(0, 1, 0, 1), -2.0);
  EXPECT_EQ(m.full_reward(0, 1, 1, 1), -4.0);
  EXPECT_DOUBLE_EQ(m.reward(0, 0), -4.0);
  // s=1: T uniform, O identity -> 0.5 * (-1) + 0.5 * (-4).
  EXPECT_DOUBLE_EQ(m.reward(1, 0), -2.5);
}

TEST(CassandraGrammar, ValuesRewardsIsAcceptedWithAWarning) {
  ReadNotes notes;
  Model m = read("discount: 0.9\nvalues: rewards\nstates: 1\nactions: 1\nobservations: 1\nT: 0 identity\nO: 0 uniform\n",
                 &notes);
  ASSERT_EQ(notes.warnings.size(), 1u);
  EXPECT_EQ(notes.warnings[0].where.line, 2);
  EXPECT_NE(notes.warnings[0].message.find("rewards"), std::string::npos);
}

TEST(CassandraGrammar, WildcardObservationRowsAndMatrices) {
  Model m = read("discount: 0.9\nvalues: reward\nstates: 2\nactions: a b\nobservations: u v w\n"
                 "T: * identity\nO: a\n1 0 0\n0 1 0\nO: b : * \n0.2 0.3 0.5\nO: b : 1 : w 0.7\nO: b : 1 : v 0.1\n");
  EXPECT_EQ(o(m, 0, 1, 1), 1.0);
  EXPECT_EQ(o(m, 1, 0, 2), 0.5);
  EXPECT_EQ(o(m, 1, 1, 2), 0.7);
}

}  // namespace
}  // namespace mforge::pomdp
