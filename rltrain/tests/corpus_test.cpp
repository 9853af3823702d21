// The underlying MDP of every POMDP in the shared Cassandra corpus (../shared/pomdp/cassandra):
// VI and PI agree on each (skipped when the corpus is absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "mforge/rltrain/mdp.hpp"
#include "mforge/rltrain/solve.hpp"

namespace mforge::rltrain {
namespace {

TEST(Corpus, ViAndPiAgreeOnEveryUnderlyingMdp) {
  const std::filesystem::path dir = std::filesystem::path(MFORGE_SHARED_DIR) / "pomdp" / "cassandra";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "no corpus at " << dir;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  int solved = 0;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    auto m = readMdpFile(f.string(), /*allow_pomdp=*/true);
    // Files with discount 1, or that the pomdp tests already know to be malformed, are refused.
    if (!m || m->numStates() > 5000) continue;
    ValueIterationOptions vo;
    vo.epsilon = 1e-10;
    auto vi = valueIteration(*m, vo);
    auto pi = policyIteration(*m);
    ASSERT_TRUE(vi.ok()) << vi.error().str();
    ASSERT_TRUE(pi.ok()) << pi.error().str();
    EXPECT_TRUE(vi->converged);
    EXPECT_TRUE(pi->converged);
    const double scale = std::max(1.0, pi->values.cwiseAbs().maxCoeff());
    EXPECT_LE((vi->values - pi->values).cwiseAbs().maxCoeff(), 1e-6 * scale);
    EXPECT_LE(bellmanResidual(*m, pi->values), 1e-9 * scale);
    EXPECT_EQ(vi->policy, pi->policy);
    ++solved;
  }
  EXPECT_GT(solved, 10);
  RecordProperty("solved", solved);
}

}  // namespace
}  // namespace mforge::rltrain
