// The verifier on MissionLab's demos (with MissionLab's libraries) and on a generated 1000-state
// mission. No error may be reported on a demo that MissionLab itself compiles.
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "mission_gen.hpp"
#include "test_util.hpp"

namespace mforge::verify {
namespace {

using namespace testing;
namespace fs = std::filesystem;

// The demos MissionLab's own compiler rejects (docs/cdl.md).
const std::set<std::string> kRejectedByMissionLab = {
    "mars_demos/sample_qlearn.cdl",
    "mlab-2.0_demos/wander.cdl",
    "usability_demos-2000/sample_indoor_task1.cdl",
    "usability_demos-2000/sample_indoor_task2.cdl",
};

std::vector<std::string> demos() {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(missionlabDemos()))
    if (e.is_regular_file() && e.path().extension() == ".cdl")
      out.push_back(fs::relative(e.path(), missionlabDemos()).generic_string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Corpus, NoErrorsOnDemosMissionLabCompiles) {
  if (!haveMissionLab()) GTEST_SKIP() << "no MissionLab corpus at " << sharedDir();
  VerifyRequest req;
  req.libraries.dirs = {missionlabLib()};
  int checked = 0, rejected = 0;
  for (const std::string& rel : demos()) {
    auto r = verifyFile(missionlabDemos() + "/" + rel, req);
    ASSERT_TRUE(r.ok()) << rel << ": " << r.error().str();
    Counts c = count(r->diagnostics);
    if (kRejectedByMissionLab.count(rel)) {
      EXPECT_GT(c.errors, 0) << rel;
      ++rejected;
    } else {
      EXPECT_EQ(c.errors, 0) << rel << "\n" << renderText(r->diagnostics);
      EXPECT_TRUE(r->mission.has_value()) << rel;
      ++checked;
    }
  }
  EXPECT_EQ(rejected, 4);
  EXPECT_GE(checked, 76);
}

TEST(Corpus, DemosWithTheirWorlds) {
  if (!haveMissionLab()) GTEST_SKIP() << "no MissionLab corpus";
  VerifyRequest req;
  req.libraries.dirs = {missionlabLib()};
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"usability_demos-2000/sample_hospital.cdl", "usability_demos-2000/hospital.ovl"},
      {"usability_demos-2000/sample_airport.cdl", "usability_demos-2000/airport.ovl"},
      {"usability_demos-2000/sample_coc.cdl", "usability_demos-2000/gt_campus.ovl"},
      {"usability_demos-2000/sample_camp.cdl", "usability_demos-2000/refugee_camp.ovl"},
      {"mars_demos/sample_lm.cdl", "mars_demos/sample_lm.ovl"},
      {"mars_demos/sample_cbr_behavioral_select.cdl", "mars_demos/sample_cbr_behavioral_select.ovl"},
  };
  for (const auto& [cdl, ovl] : pairs) {
    auto w = sim::readOvlFile(missionlabDemos() + "/" + ovl);
    ASSERT_TRUE(w.ok()) << w.error().str();
    req.world = &w.value();
    auto r = verifyFile(missionlabDemos() + "/" + cdl, req);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(count(r->diagnostics).errors, 0) << cdl << "\n" << renderText(r->diagnostics);
  }
}

TEST(Corpus, GeneratedThousandStateMissionVerifies) {
  std::string text = bench::generateChainMission(1000);
  VerifyResult r = run(text);
  ASSERT_TRUE(r.mission.has_value()) << dump(r);
  ASSERT_EQ(r.mission->allFsas().size(), 1u);
  EXPECT_EQ(r.mission->allFsas()[0]->states.size(), 1000u);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r).substr(0, 2000);
  if (haveMissionLab()) {
    VerifyRequest req;
    req.libraries.dirs = {missionlabLib()};
    VerifyResult m = run(text, req);
    EXPECT_TRUE(m.diagnostics.empty()) << dump(m).substr(0, 2000);
  }
}

}  // namespace
}  // namespace mforge::verify
