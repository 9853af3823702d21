// Corpus tests: every MissionLab demo and library file parses (with MissionLab's libraries), the
// known-broken demos get precise diagnostics, and what lowers round-trips through the writer.
#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <cstdio>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/library.hpp"
#include "mforge/cdlgen/writer.hpp"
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

// Every library file MissionLab ships parses, after the files it builds on.
TEST(Corpus, EveryLibraryFileParses) {
  std::error_code ec;
  if (!fs::is_directory(libDir(), ec)) GTEST_SKIP() << "no MissionLab libraries at " << libDir();
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(libDir())) {
    std::string n = e.path().filename().string();
    bool lib = n.rfind("default.", 0) == 0 || n.rfind("agents.", 0) == 0;
    bool cdl = e.path().extension() == ".cdl" && n != "preload.cdl";
    if ((lib && n != "default.cdl") || cdl) names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  int parsed = 0;
  for (const std::string& n : names) {
    std::string path = libDir() + "/" + n;
    auto text = readFile(path);
    ASSERT_TRUE(text.ok());
    if (n.rfind("default.", 0) == 0 && n != "default.cdl") {
      // default.gen alone; default.<arch> after default.gen.
      SymbolTable sym;
      addBuiltins(sym);
      if (n != "default.gen") {
        auto gen = readFile(libDir() + "/default.gen");
        ASSERT_TRUE(gen.ok());
        sym.setLibrary("default.gen");
        ASSERT_TRUE(parseFile(gen.value(), libDir() + "/default.gen", sym).ok());
        sym.setArch("");
      }
      sym.setLibrary(n);
      auto f = parseFile(text.value(), path, sym);
      EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.error().str());
      parsed += f.ok();
    } else if (n.rfind("agents.", 0) == 0) {
      std::string arch = n == "agents.gen" ? "" : n.substr(7);
      auto sym = loadLibraries(LibraryOptions{{libDir()}}, arch);
      EXPECT_TRUE(sym.ok()) << n << ": " << (sym.ok() ? "" : sym.error().str());
      parsed += sym.ok();
    } else {
      auto f = parseMissionText(text.value(), path, LibraryOptions{{libDir()}});
      if (n == "free_forage.cdl") {
        // Pre-cfgedit file wiring primitives directly: a precise diagnostic is acceptable.
        if (!f.ok()) {
          EXPECT_GT(f.error().where.line, 0) << f.error().str();
          ++parsed;
          continue;
        }
      }
      EXPECT_TRUE(f.ok()) << n << ": " << (f.ok() ? "" : f.error().str());
      parsed += f.ok();
    }
  }
  EXPECT_EQ(parsed, static_cast<int>(names.size()));
  EXPECT_GE(names.size(), 15u);
}

// parse -> write -> parse gives an equal IR, for every demo that lowers, with both libraries.
void roundTrip(const LibraryOptions& libs, int& lowered, int& equal) {
  for (const std::string& f : demoFiles()) {
    auto m = loadMissionFile(f, libs);
    if (!m.ok()) continue;
    ++lowered;
    std::string text = writeCdl(m->mission);
    auto again = loadMissionText(text, f + ".written", libs);
    ASSERT_TRUE(again.ok()) << rel(f) << ": " << again.error().str() << "\n" << text;
    EXPECT_TRUE(again->mission == m->mission) << rel(f) << " does not round-trip:\n" << text;
    if (again->mission == m->mission) ++equal;
    EXPECT_EQ(writeCdl(again->mission), text) << rel(f) << ": writing is not a fixed point";
  }
}

TEST(Corpus, RoundTripWithMissionLabLibraries) {
  if (demoFiles().empty()) GTEST_SKIP() << "no MissionLab corpus";
  int lowered = 0, equal = 0;
  roundTrip(LibraryOptions{{libDir()}}, lowered, equal);
  EXPECT_EQ(lowered, 76);
  EXPECT_EQ(equal, lowered);
}

TEST(Corpus, RoundTripWithOurLibrary) {
  if (demoFiles().empty()) GTEST_SKIP() << "no MissionLab corpus";
  int lowered = 0, equal = 0;
  roundTrip(LibraryOptions{}, lowered, equal);
  EXPECT_GE(lowered, 6);
  EXPECT_EQ(equal, lowered);
  std::printf("[ our library ] %d demos lower, %d round-trip\n", lowered, equal);
}

// The demos issue 3 names lower with mforge's own library too.
TEST(Corpus, NamedDemosLowerWithOurLibrary) {
  if (demoFiles().empty()) GTEST_SKIP() << "no MissionLab corpus";
  for (const char* f : {"tmr_demos/PatrolCar.cdl", "usability_demos-2000/sample_hospital.cdl",
                        "usability_demos-2000/sample_coc.cdl", "usability_demos-2000/sample_airport.cdl",
                        "mars_demos/sample_lm.cdl", "usability_demos-1997/Task1/example.cdl"}) {
    auto m = loadMissionFile(demosDir() + "/" + f);
    EXPECT_TRUE(m.ok()) << f << ": " << (m.ok() ? "" : m.error().str());
  }
}

}  // namespace
}  // namespace mforge::cdl
