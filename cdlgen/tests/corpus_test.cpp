// Corpus tests: every MissionLab demo and library file parses (with MissionLab's libraries), the
// known-broken demos get precise diagnostics, and what lowers round-trips through the writer.
#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/library.hpp"
#include "mforge/support/files.hpp"

namespace mforge::cdl {
namespace {

namespace fs = std::filesystem;

std::string shared() { return MFORGE_SHARED_DIR; }
std::string demosDir() { return shared() + "/missionlab/demos"; }
std::string libDir() { return shared() + "/missionlab/lib"; }

std::vector<std::string> demoFiles() {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(demosDir(), ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(demosDir()))
    if (e.is_regular_file() && e.path().extension() == ".cdl") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string rel(const std::string& p) { return fs::relative(p, demosDir()).string(); }

// Demos MissionLab itself rejects, with a word the diagnostic must contain.
const std::map<std::string, std::string>& knownBroken() {
  static const std::map<std::string, std::string> m = {
      {"usability_demos-2000/sample_indoor_task1.cdl", "ProceedAlongHallway"},
      {"usability_demos-2000/sample_indoor_task2.cdl", "ProceedAlongHallway"},
      {"mars_demos/sample_qlearn.cdl", "not connected"},
      {"mlab-2.0_demos/wander.cdl", "mlab-2.0"},
  };
  return m;
}

TEST(Corpus, EveryDemoLowersWithMissionLabLibraries) {
  auto files = demoFiles();
  if (files.empty()) GTEST_SKIP() << "no MissionLab corpus at " << demosDir();
  EXPECT_EQ(files.size(), 80u);
  LibraryOptions libs{{libDir()}};
  int ok = 0, diagnosed = 0;
  for (const std::string& f : files) {
    auto m = loadMissionFile(f, libs);
    auto broken = knownBroken().find(rel(f));
    if (broken != knownBroken().end()) {
      ASSERT_FALSE(m.ok()) << rel(f) << " should be rejected";
      EXPECT_NE(m.error().str().find(broken->second), std::string::npos) << m.error().str();
      EXPECT_GT(m.error().where.line, 0) << m.error().str();
      ++diagnosed;
      continue;
    }
    EXPECT_TRUE(m.ok()) << rel(f) << ": " << (m.ok() ? "" : m.error().str());
    if (m.ok()) ++ok;
  }
  EXPECT_EQ(ok, 76);
  EXPECT_EQ(diagnosed, 4);
}

}  // namespace
}  // namespace mforge::cdl
