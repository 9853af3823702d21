// End-to-end tests of `mforge sim field | show | info | plot-log`: exit codes, --json keys, determinism.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace {

using SimCmd = mforge::testing::CommandResult;
SimCmd runSim(const std::string& args) { return mforge::testing::runMforge("sim " + args, true); }

std::string simTmp(const std::string& name) { return ::testing::TempDir() + "/sim_cli_" + name; }

std::string slurpFile(const std::string& path) { return mforge::testing::readText(path); }

TEST(SimCli, FieldIsDeterministicAndInfoMeasuresIt) {
  std::string a = simTmp("a.ovl"), b = simTmp("b.ovl");
  ASSERT_EQ(runSim("field --density 0.2 --size 40x30 --seed 11 -o " + a).code, 0);
  ASSERT_EQ(runSim("field --density 0.2 --size 40x30 --seed 11 -o " + b).code, 0);
  EXPECT_EQ(slurpFile(a), slurpFile(b));
  SimCmd info = runSim("info --json " + a);
  ASSERT_EQ(info.code, 0) << info.out;
  auto j = nlohmann::json::parse(info.out);
  for (const char* key : {"area", "obstacles", "walls", "objects", "density"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["density"].get<double>(), 0.2, 0.01);
  EXPECT_EQ(j["area"]["width"], 40.0);
}

TEST(SimCli, ShowWritesSvg) {
  std::string w = simTmp("w.ovl"), svg = simTmp("w.svg");
  {
    std::ofstream out(w);
    out << "MISSION-AREA 10 10\nPP StartPlace 1 1 0.2\nOBSTACLE 5 5 1\n";
  }
  ASSERT_EQ(runSim("show " + w + " -o " + svg).code, 0);
  EXPECT_EQ(slurpFile(svg).rfind("<svg ", 0), 0u);
  EXPECT_EQ(runSim("show " + w + " -o " + w).code, 2);  // refuses to overwrite its input
}

TEST(SimCli, ExitCodes) {
  std::string bad = simTmp("bad.ovl");
  {
    std::ofstream out(bad);
    out << "MISSION-AREA 10 10\nOBSTACLE 1 2\n";
  }
  SimCmd r = runSim("info " + bad);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find(bad + ":2:13: error:"), std::string::npos) << r.out;
  EXPECT_EQ(runSim("info " + simTmp("missing.ovl")).code, 3);
  EXPECT_EQ(runSim("field --density 0.2 --size 10by10 --seed 1 -o " + simTmp("x.ovl")).code, 2);
  EXPECT_EQ(runSim("field --density 0.9 --size 10x10 --seed 1 -o " + simTmp("x.ovl")).code, 2);
  EXPECT_EQ(runSim("field --density 0.5 --size 10x10 --seed 1 --clear 20 -o " + simTmp("x.ovl")).code, 3);
}

}  // namespace

// `sim plot-log`: one panel per kind of data the robot's records carry (the goal distance, the
// assemblage running, learning momentum's three, the CBR selector's three, the logged CBR features'
// two, QLEARN's two), the same
// bytes for the same log, and the reader's and the options' errors.
TEST(SimCliPlotLog, PanelsFollowTheLogsDataAndAreDeterministic) {
  const std::string field = simTmp("plot_field.ovl"), lm_log = simTmp("plot_lm.jsonl"), cbr_log = simTmp("plot_cbr.jsonl");
  ASSERT_EQ(runSim("field --density 0.15 --size 60x40 --seed 5 --start 5,20 --goal 55,20 -o " + field).code, 0);
  const std::string missions = std::string(MFORGE_SOURCE_DIR) + "/bench/missions/";
  ASSERT_EQ(mforge::testing::runMforge("run " + missions + "goto_lm.cdl --world " + field +
                                       " --start 5,20 --max-steps 150 --log " + lm_log).code, 0);
  ASSERT_EQ(mforge::testing::runMforge("run " + missions + "goto_cbr.cdl --world " + field + " --start 5,20 --cases " +
                                       std::string(MFORGE_SHARED_DIR) +
                                       "/missionlab/demos/mars_demos/cbr_behavioral_select.cases --max-steps 150 --log " +
                                       cbr_log).code, 0);
  const std::string a = simTmp("plot_a.svg"), b = simTmp("plot_b.svg");
  SimCmd lm = runSim("plot-log " + lm_log + " -o " + a + " --json");
  ASSERT_EQ(lm.code, 0) << lm.out;
  auto j = nlohmann::json::parse(lm.out.substr(lm.out.find('{')));
  EXPECT_EQ(j["robot"], "fieldRobot");
  EXPECT_EQ(j["steps"], 150);
  ASSERT_EQ(j["panels"].size(), 5u);  // goal distance, the assemblage running, three of learning momentum
  EXPECT_EQ(j["panels"][2], "Learning momentum: gains");
  const std::string svg = slurpFile(a);
  std::size_t nested = 0;
  for (std::size_t at = svg.find("<svg "); at != std::string::npos; at = svg.find("<svg ", at + 1)) ++nested;
  EXPECT_EQ(nested, 6u);  // the picture and its five panels
  EXPECT_EQ(svg.find("CBR:"), std::string::npos);
  ASSERT_EQ(runSim("plot-log " + lm_log + " -o " + b).code, 0);
  EXPECT_EQ(slurpFile(b), svg);

  SimCmd cbr = runSim("plot-log " + cbr_log + " -o " + b + " --json");
  ASSERT_EQ(cbr.code, 0) << cbr.out;
  auto jc = nlohmann::json::parse(cbr.out.substr(cbr.out.find('{')));
  ASSERT_EQ(jc["panels"].size(), 5u);
  EXPECT_EQ(jc["panels"][2], "CBR: the case applied");
  EXPECT_EQ(slurpFile(b).find("Learning momentum"), std::string::npos);

  // A log with the CBR features (--log-features, 6 regions): two panels of one line per region.
  const std::string features_log = simTmp("plot_features.jsonl");
  ASSERT_EQ(mforge::testing::runMforge("run " + missions + "goto.cdl --world " + field +
                                       " --start 5,20 --max-steps 150 --log " + features_log +
                                       " --log-features --feature-regions 6").code, 0);
  SimCmd feat = runSim("plot-log " + features_log + " -o " + b + " --json");
  ASSERT_EQ(feat.code, 0) << feat.out;
  auto jf = nlohmann::json::parse(feat.out.substr(feat.out.find('{')));
  ASSERT_EQ(jf["panels"].size(), 4u);
  EXPECT_EQ(jf["panels"][2], "CBR features: obstacle density per region (G, 0 to 1)");
  const std::string features_svg = slurpFile(b);
  std::size_t legends = 0;  // region 0's legend entry, once per panel
  for (std::size_t at = features_svg.find("0 (to the goal)"); at != std::string::npos;
       at = features_svg.find("0 (to the goal)", at + 1))
    ++legends;
  EXPECT_EQ(legends, 2u);

  // A QLEARN robot: the assemblage its FSA runs, the one QLEARN chose, and the decisions' rewards.
  const std::string q_log = simTmp("plot_q.jsonl");
  ASSERT_EQ(mforge::testing::runMforge("run " + std::string(MFORGE_SOURCE_DIR) + "/examples/intercept/intercept_qlearn.cdl"
                                       " --world " + std::string(MFORGE_SOURCE_DIR) + "/examples/intercept/intercept.ovl"
                                       " --max-steps 200 --log " + q_log).code, 0);
  SimCmd q = runSim("plot-log " + q_log + " -o " + b + " --json");
  ASSERT_EQ(q.code, 0) << q.out;
  auto jq = nlohmann::json::parse(q.out.substr(q.out.find('{')));
  ASSERT_EQ(jq["panels"].size(), 3u);
  EXPECT_EQ(jq["panels"][1], "QLEARN: the assemblage chosen (one lane each)");
  EXPECT_NE(slurpFile(b).find("Intercept"), std::string::npos);  // a lane named by the header's assemblages
  // Rewards are sparse: thinning the records keeps every decision's reward while they fit the budget.
  std::size_t decisions = 0;
  {
    const std::string text = slurpFile(q_log);
    for (std::size_t at = text.find("\"q\":[{"); at != std::string::npos; at = text.find("\"q\":[{", at + 1)) ++decisions;
  }
  ASSERT_GE(decisions, 3u);
  SimCmd q_thin = runSim("plot-log " + q_log + " -o " + b + " --max-points " + std::to_string(decisions) + " --json");
  ASSERT_EQ(q_thin.code, 0) << q_thin.out;
  EXPECT_NE(q_thin.out.find("one record in"), std::string::npos) << q_thin.out;  // 200 records thinned
  {
    const std::string thinned = slurpFile(b);
    const std::string reward_panel = thinned.substr(thinned.rfind("<svg "));
    std::size_t markers = 0;
    for (std::size_t at = reward_panel.find("<circle"); at != std::string::npos; at = reward_panel.find("<circle", at + 1))
      ++markers;
    EXPECT_EQ(markers, decisions);
  }
  SimCmd q_fewer = runSim("plot-log " + q_log + " -o " + b + " --max-points 2 --json");
  ASSERT_EQ(q_fewer.code, 0) << q_fewer.out;
  EXPECT_NE(q_fewer.out.find(fmt::format("one decision in {}", (decisions + 1) / 2)), std::string::npos) << q_fewer.out;

  // Thinning: 150 records drawn with at most 10 points per line.
  SimCmd thin = runSim("plot-log " + lm_log + " -o " + b + " --max-points 10 --json");
  ASSERT_EQ(thin.code, 0) << thin.out;
  EXPECT_NE(thin.out.find("one record in 15"), std::string::npos) << thin.out;

  // --all-robots: MissionLab's two-robot airport demo, each robot's panels below the other's, the
  // same panels as each robot's own picture.
  {
    const std::string demo = std::string(MFORGE_SHARED_DIR) + "/missionlab/demos/usability_demos-2000/";
    const std::string two_log = simTmp("plot_two.jsonl");
    ASSERT_EQ(mforge::testing::runMforge("run " + demo + "sample_airport.cdl --world " + demo +
                                         "airport.ovl --max-steps 120 --log " + two_log).code, 0);
    SimCmd all = runSim("plot-log " + two_log + " -o " + b + " --all-robots --json");
    ASSERT_EQ(all.code, 0) << all.out;
    auto ja = nlohmann::json::parse(all.out.substr(all.out.find('{')));
    ASSERT_EQ(ja["robots"].size(), 2u);
    std::vector<std::string> panels;
    std::int64_t steps = 0;
    for (const auto& name : ja["robots"]) {
      SimCmd one = runSim("plot-log " + two_log + " -o " + a + " --robot " + name.get<std::string>() + " --json");
      ASSERT_EQ(one.code, 0) << one.out;
      auto jo = nlohmann::json::parse(one.out.substr(one.out.find('{')));
      EXPECT_EQ(jo["robots"], nlohmann::json::array({name}));
      for (const auto& t : jo["panels"]) panels.push_back(t.get<std::string>());
      steps += jo["steps"].get<std::int64_t>();
    }
    EXPECT_EQ(ja["panels"].get<std::vector<std::string>>(), panels);
    EXPECT_EQ(ja["steps"].get<std::int64_t>(), steps);
    EXPECT_EQ(steps, 240);
    EXPECT_EQ(runSim("plot-log " + two_log + " -o " + b + " --all-robots --robot " + ja["robots"][0].get<std::string>()).code, 2);
  }

  EXPECT_EQ(runSim("plot-log " + lm_log + " -o " + b + " --robot nobody").code, 2);
  EXPECT_EQ(runSim("plot-log " + lm_log + " -o " + b + " --max-points 1").code, 2);
  // A log cut inside a record is bad input at its place.
  const std::string cut = simTmp("plot_cut.jsonl");
  {
    const std::string text = slurpFile(lm_log);
    std::ofstream(cut, std::ios::binary) << text.substr(0, text.find('\n', text.size() / 2) + 40);
  }
  SimCmd bad = runSim("plot-log " + cut + " -o " + b);
  EXPECT_EQ(bad.code, 3) << bad.out;
  EXPECT_NE(bad.out.find(cut + ":"), std::string::npos) << bad.out;
}
