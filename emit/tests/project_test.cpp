// The emitted project's file set and the table writer's output (the end-to-end build and replay test
// is tests/emit_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "mforge/emit/emit.hpp"
#include "mforge/runtime/program.hpp"

namespace rt = mforge::runtime;

namespace {

TEST(EmitProject, HoldsTheRuntimeButNotTheCompiler) {
  rt::Program p;
  p.robot_name = "R\"1\\";
  mforge::emit::EmitInfo info{"m.cdl", "R1", {}};
  auto files = mforge::emit::emitProject(p, info);
  auto has = [&](const std::string& path) {
    return std::any_of(files.begin(), files.end(), [&](const auto& f) { return f.path == path; });
  };
  for (const char* f : {"Makefile", "CMakeLists.txt", "README.md", "main.cpp", "mission_tables.hpp", "mission_tables.cpp",
                        "runtime/src/executor.cpp", "runtime/src/line_protocol.cpp",
                        "runtime/include/mforge/runtime/executor.hpp", "runtime/include/mforge/runtime/line_protocol.hpp"})
    EXPECT_TRUE(has(f)) << f;
  EXPECT_FALSE(has("runtime/src/compile.cpp"));
  auto readme = std::find_if(files.begin(), files.end(), [](const auto& f) { return f.path == "README.md"; });
  EXPECT_NE(readme->content.find("`R1`"), std::string::npos);
  EXPECT_EQ(readme->content.find("@ROBOT@"), std::string::npos);
}

TEST(EmitTables, ListEveryRowAndEscapeStrings) {
  rt::Program p;
  p.robot_name = "quote\" backslash\\ newline\n";
  p.states.resize(3);
  p.states[1].name = "$AN_7";
  p.schemas.resize(2);
  p.schemas[1].weight = 0.1;
  p.schemas[1].goal = rt::Vec2(-0.0, 1e300);
  std::string t = mforge::emit::writeTables(p, {"m.cdl", "R1", {}});
  EXPECT_NE(t.find("\"quote\\\" backslash\\\\ newline\\012\""), std::string::npos) << t;
  EXPECT_NE(t.find("\"$AN_7\""), std::string::npos);
  EXPECT_NE(t.find("Vec2(-0.0, 1.0000000000000001e+300)"), std::string::npos) << t;
  EXPECT_NE(t.find("0.10000000000000001"), std::string::npos);
  EXPECT_NE(t.find("// triggers: no rows"), std::string::npos);
  EXPECT_NE(t.find("program.states.reserve(3)"), std::string::npos);
  EXPECT_EQ(t, mforge::emit::writeTables(p, {"m.cdl", "R1", {}}));  // deterministic
}

TEST(EmitNames, RobotDirectoriesAreSafe) {
  EXPECT_EQ(mforge::emit::robotDirName("PatrolCarRobot1"), "PatrolCarRobot1");
  EXPECT_EQ(mforge::emit::robotDirName("../x y"), ".._x_y");
  EXPECT_EQ(mforge::emit::robotDirName(".."), "robot..");
  EXPECT_EQ(mforge::emit::robotDirName(""), "robot");
}

}  // namespace
