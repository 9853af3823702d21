// Round trips: read(write(m)) == m (approxEqual, tolerance 0) in all three formats for every
// Cassandra model and the POMDPX examples up to RockSample_7_8, plus determinism (writing twice,
// and writing what was read back, give the same bytes) and format selection by name.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "mforge/pomdp/io.hpp"
#include "tiny_models.hpp"

namespace mforge::pomdp {
namespace {

namespace fs = std::filesystem;

Expected<Model> readAs(ModelFormat f, const std::string& text) {
  switch (f) {
    case ModelFormat::kCassandra: return readCassandra(text, "rt.pomdp");
    case ModelFormat::kPomdpx: return readPomdpx(text, "rt.pomdpx");
    case ModelFormat::kJson: return readModelJson(text, "rt.json");
  }
  return Error{};
}

const char* name(ModelFormat f) {
  return f == ModelFormat::kCassandra ? "cassandra" : f == ModelFormat::kPomdpx ? "pomdpx" : "json";
}

void expectRoundTrip(const Model& m) {
  for (ModelFormat f : {ModelFormat::kCassandra, ModelFormat::kPomdpx, ModelFormat::kJson}) {
    SCOPED_TRACE(name(f));
    const std::string text = writeModel(m, f);
    EXPECT_TRUE(text == writeModel(m, f)) << "writer is not deterministic";
    auto back = readAs(f, text);
    ASSERT_TRUE(back.ok()) << back.error().str();
    EXPECT_TRUE(approxEqual(m, *back, 0.0));
    // Cassandra and JSON keep the reward rules as they are, so the text is a fixed point at once.
    // The POMDPX reader re-derives the rules at the coarsest exact granularity, so its text is a
    // fixed point from the second generation on.
    std::string again = writeModel(*back, f);
    if (f == ModelFormat::kPomdpx) {
      auto third = readAs(f, again);
      ASSERT_TRUE(third.ok()) << third.error().str();
      EXPECT_TRUE(approxEqual(m, *third, 0.0));
      EXPECT_TRUE(writeModel(*third, f) == again) << "POMDPX text is not a fixed point";
    } else {
      EXPECT_TRUE(again == text) << "write(read(write(m))) differs from write(m)";
    }
  }
}

std::vector<std::string> filesIn(const std::string& dir) {
  std::vector<std::string> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(RoundTrip, EveryCassandraModelInEveryFormat) {
  const auto files = filesIn(std::string(MFORGE_SHARED_DIR) + "/pomdp/cassandra");
  if (files.empty()) GTEST_SKIP() << "no Cassandra corpus";
  for (const auto& path : files) {
    SCOPED_TRACE(path);
    auto m = readModelFile(path);
    ASSERT_TRUE(m.ok()) << m.error().str();
    expectRoundTrip(*m);
  }
}

TEST(RoundTrip, PomdpxExamplesInEveryFormat) {
  const std::string dir = std::string(MFORGE_SHARED_DIR) + "/pomdp/pomdpx";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no POMDPX corpus";
  for (const char* file : {"Tiger", "Hallway", "Hallway2", "TagAvoid", "RockSample_7_8"}) {
    SCOPED_TRACE(file);
    auto m = readModelFile(dir + "/" + file + ".pomdpx");
    ASSERT_TRUE(m.ok()) << m.error().str();
    expectRoundTrip(*m);
  }
}

TEST(RoundTrip, ModelsBuiltInCode) {
  expectRoundTrip(testing::tiger());
  // A full-reward model (rules on s' and o) and an MDP.
  Model m = testing::tiger();
  m.full_reward = RewardFunction({{kAny, kAny, kAny, kAny, -1.0}, {1, 0, 1, kAny, 3.5}, {2, kAny, 0, 1, -0.25}}, 2, 3);
  m.computeExpectedReward();
  expectRoundTrip(m);
  Model mdp = testing::tiger();
  mdp.observations.clear();
  mdp.observation.clear();
  mdp.full_reward = RewardFunction({{0, kAny, kAny, kAny, -1.0}, {1, 1, 0, kAny, 2.0}}, 2, 3);
  mdp.computeExpectedReward();
  expectRoundTrip(mdp);
}

TEST(RoundTrip, JsonCarriesFormatAndVersion) {
  const std::string text = writeModelJson(testing::tiger());
  EXPECT_NE(text.find("\"format\": \"mforge-pomdp\""), std::string::npos);
  EXPECT_NE(text.find("\"version\": 1"), std::string::npos);
}

TEST(FormatSelection, NamesAndExtensions) {
  EXPECT_EQ(*formatFromName("pomdp"), ModelFormat::kCassandra);
  EXPECT_EQ(*formatFromName("cassandra"), ModelFormat::kCassandra);
  EXPECT_EQ(*formatFromName("POMDPX"), ModelFormat::kPomdpx);
  EXPECT_EQ(*formatFromName("json"), ModelFormat::kJson);
  EXPECT_EQ(*formatFromName("dir.v2/tiger.95.POMDP"), ModelFormat::kCassandra);
  EXPECT_EQ(*formatFromName("a/b.xml"), ModelFormat::kPomdpx);
  EXPECT_EQ(*formatFromName("m.pomdpx"), ModelFormat::kPomdpx);
  EXPECT_EQ(*formatFromName("m.json"), ModelFormat::kJson);
  EXPECT_FALSE(formatFromName("m.txt").ok());
  EXPECT_FALSE(formatFromName("").ok());
}

TEST(FormatSelection, UnknownExtensionIsSniffed) {
  const fs::path dir = fs::temp_directory_path() / ("mforge_io_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (ModelFormat f : {ModelFormat::kCassandra, ModelFormat::kPomdpx, ModelFormat::kJson}) {
    const fs::path p = dir / (std::string("model_") + name(f) + ".txt");
    {
      std::FILE* out = std::fopen(p.c_str(), "wb");
      ASSERT_NE(out, nullptr);
      const std::string text = writeModel(testing::tiger(), f);
      std::fwrite(text.data(), 1, text.size(), out);
      std::fclose(out);
    }
    auto m = readModelFile(p.string());
    ASSERT_TRUE(m.ok()) << m.error().str();
    EXPECT_TRUE(approxEqual(*m, testing::tiger(), 0.0)) << name(f);
  }
  fs::remove_all(dir);
}

TEST(FormatSelection, MissingFileIsAnIoError) {
  auto m = readModelFile("/nonexistent/model.pomdp");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kIo);
}

}  // namespace
}  // namespace mforge::pomdp
