// End-to-end tests of `mforge sim field | show | info`: exit codes, --json keys, determinism.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
