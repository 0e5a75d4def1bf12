#include "nde5d/io/staged_output.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace nde5d::io {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("nde5d_staged_" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(StagedOutput, NothingAppearsUntilCommit) {
  const fs::path dir = fresh_dir("commit");
  {
    StagedOutput out(dir);
    out.stage("a.txt", "alpha");
    out.stage("b.txt", "beta");
    EXPECT_FALSE(fs::exists(dir / "a.txt"));
    out.commit();
  }
  std::ifstream in(dir / "b.txt");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "beta");
  EXPECT_TRUE(fs::exists(dir / "a.txt"));
  // No staging folder is left beside the output.
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("nde5d_staged_commit.tmp"), std::string::npos);
}

TEST(StagedOutput, AbandonedStagingLeavesNoFiles) {
  const fs::path dir = fresh_dir("abandon");
  {
    StagedOutput out(dir);
    out.stage("a.txt", "alpha");
  }  // e.g. an exception unwound past it
  EXPECT_FALSE(fs::exists(dir));
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("nde5d_staged_abandon"), std::string::npos);
}

}  // namespace
}  // namespace nde5d::io
