#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "mforge/support/files.hpp"
#include "mforge/support/format.hpp"

namespace mforge {
namespace {

TEST(Files, AtomicWriteThenRead) {
  std::string path = ::testing::TempDir() + "/mforge_files_test.txt";
  ASSERT_TRUE(writeFileAtomic(path, "hello\n").ok());
  auto back = readFile(path);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, "hello\n");
  EXPECT_TRUE(sameFile(path, path));
  std::remove(path.c_str());
}

TEST(Files, SizeLimitIsCheckedBeforeReading) {
  std::string path = ::testing::TempDir() + "/mforge_files_big.txt";
  ASSERT_TRUE(writeFileAtomic(path, std::string(100, 'x')).ok());
  auto back = readFile(path, 10);
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().code, ErrorCode::kBadInput);
  std::remove(path.c_str());
}

TEST(Files, MissingFileIsIoError) {
  auto r = readFile("/nonexistent/definitely/not/here");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
}

TEST(Format, ShortestRoundTrip) {
  EXPECT_EQ(formatDouble(0.1), "0.1");
  EXPECT_EQ(formatDouble(19.3), "19.3");
  EXPECT_EQ(std::stod(formatDouble(1.0 / 3.0)), 1.0 / 3.0);
}

}  // namespace
}  // namespace mforge
