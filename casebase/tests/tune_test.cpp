// casebase::tune (tune.hpp, docs/casebase.md "casebase tune"): tuning never makes the training
// objective worse than the untuned library, outputs stay within the runtime's bounds, shrinking keeps
// the most used cases, the same inputs give the same bytes, and bad options are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "mforge/casebase/tune.hpp"
#include "mforge/runtime/cbr.hpp"

namespace {

namespace rt = mforge::runtime;
using mforge::casebase::Case;
using mforge::casebase::CaseLibrary;
using mforge::casebase::TuneAlgorithm;
using mforge::casebase::TuneOptions;
using mforge::casebase::TuneResult;

// Three cases with MissionLab's default outputs in different situations; `uses` decide which are kept.
CaseLibrary threeCases() {
  CaseLibrary lib;
  for (int i = 0; i < 3; ++i) {
    Case c = mforge::casebase::defaultCase(i + 1, 4);
    c.name = "C" + std::to_string(i + 1);
    c.goal_distance.value = 5.0 + 10.0 * i;
    c.regions[0].density.value = 0.3 * i;
    c.regions[0].distance.value = 2.0 * i;
    c.uses = 10 * (3 - i) + (i == 2 ? 25 : 0);  // uses 30, 20, 35: case 3 first, then case 1
    lib.cases.push_back(c);
  }
  return lib;
}

TuneOptions small() {
  TuneOptions o;
  o.densities = {0.15};
  o.fields = 2;
  o.held_out = 2;
  o.evals = 8;
  o.width = 40.0;
  o.height = 30.0;
  o.max_steps = 600;
  o.seed = 3;
  return o;
}

TEST(Tune, NeverWorseThanUntunedAndWithinBounds) {
  auto r = mforge::casebase::tune(threeCases(), small());
  ASSERT_TRUE(r) << r.error().str();
  ASSERT_EQ(r->rows.size(), 2u);
  EXPECT_FALSE(r->rows[0].tuned);
  EXPECT_TRUE(r->rows[1].tuned);
  EXPECT_LE(r->rows[1].train.objective, r->rows[0].train.objective);
  EXPECT_GE(r->rows[1].evaluations, 2);
  EXPECT_LE(r->rows[1].evaluations, 8);
  ASSERT_EQ(r->library.cases.size(), 3u);
  for (const Case& c : r->library.cases)
    for (int k = 0; k < rt::kCbrOutputs; ++k) {
      const rt::CbrOutputSpec& sp = rt::cbrOutputSpec(k);
      double v = c.outputs[static_cast<std::size_t>(k)].value;
      EXPECT_GE(v, sp.lo) << sp.name;
      EXPECT_LE(v, sp.hi) << sp.name;
      if (sp.is_int) {
        EXPECT_EQ(v, std::floor(v)) << sp.name;
      }
    }
}

// The tuned library is exactly the point whose score was reported: tuning it again starts from there.
TEST(Tune, TheTunedLibraryIsTheBestPointSeen) {
  auto r = mforge::casebase::tune(threeCases(), small());
  ASSERT_TRUE(r) << r.error().str();
  TuneOptions once = small();
  once.evals = 1;
  auto again = mforge::casebase::tune(r->library, once);
  ASSERT_TRUE(again) << again.error().str();
  EXPECT_EQ(again->rows[0].train.objective, r->rows[1].train.objective);
  EXPECT_EQ(again->rows[0].held_out.objective, r->rows[1].held_out.objective);
  EXPECT_EQ(again->rows[1].evaluations, 1);
  EXPECT_EQ(mforge::casebase::writeCasesJson(again->library), mforge::casebase::writeCasesJson(r->library));
}

TEST(Tune, CobylaIsNeverWorseEither) {
  TuneOptions o = small();
  o.algorithm = TuneAlgorithm::kCobyla;
  auto r = mforge::casebase::tune(threeCases(), o);
  ASSERT_TRUE(r) << r.error().str();
  EXPECT_LE(r->rows[1].train.objective, r->rows[0].train.objective);
}

TEST(Tune, OnlyTheBiasVectorIsLeftAlone) {
  std::vector<int> k = mforge::casebase::tunableOutputs();
  EXPECT_EQ(k, (std::vector<int>{rt::kCbrMoveToGoalGain, rt::kCbrNoiseGain, rt::kCbrNoisePersistence,
                                 rt::kCbrObstacleGain, rt::kCbrObstacleSphere}));
}

TEST(Tune, KeepsTheMostUsedCasesInLibraryOrder) {
  CaseLibrary lib = threeCases();
  CaseLibrary two = mforge::casebase::keepMostUsed(lib, 2);
  ASSERT_EQ(two.cases.size(), 2u);
  EXPECT_EQ(two.cases[0].id, 1);  // uses 30
  EXPECT_EQ(two.cases[1].id, 3);  // uses 35
  // Equal uses: the higher activation wins.
  lib.cases[1].uses = lib.cases[2].uses;
  lib.cases[1].activation = 2.0;
  lib.cases[2].activation = 1.0;
  CaseLibrary one = mforge::casebase::keepMostUsed(lib, 1);
  ASSERT_EQ(one.cases.size(), 1u);
  EXPECT_EQ(one.cases[0].id, 2);
}

TEST(Tune, ShrinksAndRetunesEverySize) {
  TuneOptions o = small();
  o.keep = {2, 1};
  auto r = mforge::casebase::tune(threeCases(), o);
  ASSERT_TRUE(r) << r.error().str();
  ASSERT_EQ(r->rows.size(), 6u);
  const int sizes[] = {3, 3, 2, 2, 1, 1};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(r->rows[i].cases, sizes[i]);
    EXPECT_EQ(r->rows[i].tuned, i % 2 == 1);
    EXPECT_EQ(r->rows[i].held_out.runs, 2);
    if (i % 2 == 1) {
      EXPECT_LE(r->rows[i].train.objective, r->rows[i - 1].train.objective);
    }
  }
  ASSERT_EQ(r->library.cases.size(), 1u);
  EXPECT_EQ(r->library.cases[0].id, 3);  // the most used case survives
  EXPECT_EQ(r->library.cases[0].name, "C3");
}

TEST(Tune, SameInputsSameBytes) {
  TuneOptions o = small();
  o.keep = {1};
  auto a = mforge::casebase::tune(threeCases(), o);
  auto b = mforge::casebase::tune(threeCases(), o);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(mforge::casebase::writeCasesJson(a->library), mforge::casebase::writeCasesJson(b->library));
  EXPECT_EQ(mforge::casebase::tuneCsv(*a), mforge::casebase::tuneCsv(*b));
  EXPECT_EQ(mforge::casebase::tuneMarkdown(*a, o, "cmd"), mforge::casebase::tuneMarkdown(*b, o, "cmd"));
  // Another seed means other fields.
  o.seed = 4;
  auto c = mforge::casebase::tune(threeCases(), o);
  ASSERT_TRUE(c);
  EXPECT_NE(mforge::casebase::tuneCsv(*a), mforge::casebase::tuneCsv(*c));
}

TEST(Tune, CsvAndMarkdownHaveARowPerLibrary) {
  auto r = mforge::casebase::tune(threeCases(), small());
  ASSERT_TRUE(r);
  std::string csv = mforge::casebase::tuneCsv(*r);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);  // header + 2 rows
  std::string md = mforge::casebase::tuneMarkdown(*r, small(), "mforge casebase tune X -o Y");
  EXPECT_NE(md.find("| 3 | untuned |"), std::string::npos);
  EXPECT_NE(md.find("| 3 | tuned |"), std::string::npos);
  EXPECT_NE(md.find("mforge casebase tune X -o Y"), std::string::npos);
}

TEST(Tune, BadOptionsAreUsageErrors) {
  auto code = [](const CaseLibrary& lib, const TuneOptions& o) {
    auto r = mforge::casebase::tune(lib, o);
    return r ? mforge::ErrorCode::kInternal : r.error().code;  // success would fail the comparisons
  };
  TuneOptions o = small();
  o.keep = {3};  // not smaller than the library
  EXPECT_EQ(code(threeCases(), o), mforge::ErrorCode::kUsage);
  o.keep = {1, 2};  // not decreasing
  EXPECT_EQ(code(threeCases(), o), mforge::ErrorCode::kUsage);
  o = small();
  o.evals = 0;
  EXPECT_EQ(code(threeCases(), o), mforge::ErrorCode::kUsage);
  o = small();
  o.densities = {0.9};
  EXPECT_EQ(code(threeCases(), o), mforge::ErrorCode::kUsage);
  EXPECT_EQ(code(CaseLibrary{}, small()), mforge::ErrorCode::kUsage);
}

}  // namespace
