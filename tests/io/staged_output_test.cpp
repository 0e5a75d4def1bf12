#include "nde5d/io/staged_output.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "nde5d/core/error.hpp"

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

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// A command's commit: its files, then report.json listing them all.
void commit_run(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& files,
                OutputMode mode = OutputMode::replace) {
  StagedOutput out(dir, mode);
  for (const auto& [name, text] : files) out.stage(name, text);
  out.stage("report.json", nlohmann::json{{"manifest", out.manifest()}}.dump());
  out.commit();
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// A run replaces the previous run's outputs, and only those: a stale file
// of the last run goes, the user's own file and folder stay.
TEST(StagedOutput, ARunReplacesExactlyThePreviousRunsFiles) {
  const fs::path dir = fresh_dir("replace");
  commit_run(dir, {{"toolpath.csv", "old"}, {"certificate.json", "old"}});
  write(dir / "notes.txt", "mine");
  fs::create_directories(dir / "photos");
  write(dir / "photos" / "part.jpg", "jpeg");
  commit_run(dir, {{"toolpath.csv", "new"}});
  EXPECT_EQ(entries(dir),
            (std::vector<std::string>{"notes.txt", "photos", "report.json", "toolpath.csv"}));
  EXPECT_EQ(read(dir / "toolpath.csv"), "new");
  EXPECT_EQ(read(dir / "notes.txt"), "mine");
  EXPECT_EQ(read(dir / "photos" / "part.jpg"), "jpeg");
  EXPECT_EQ(*read_manifest(dir), (std::vector<std::string>{"report.json", "toolpath.csv"}));
  // Nothing is left beside the folder.
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("nde5d_staged_replace."), std::string::npos);
  // Added files join the outputs; the manifest lists them too.
  commit_run(dir, {{"scene.html", "view"}}, OutputMode::add);
  EXPECT_EQ(*read_manifest(dir),
            (std::vector<std::string>{"report.json", "scene.html", "toolpath.csv"}));
  EXPECT_EQ(read(dir / "toolpath.csv"), "new");
  commit_run(dir, {{"toolpath.csv", "newer"}});
  EXPECT_FALSE(fs::exists(dir / "scene.html"));  // the last run's view of an older path
  EXPECT_EQ(read(dir / "notes.txt"), "mine");
}

// Scratch files (a stage's work folder) stay behind with the staging.
TEST(StagedOutput, ScratchFilesAreNotCommitted) {
  const fs::path dir = fresh_dir("scratch");
  {
    StagedOutput out(dir);
    fs::create_directories(out.scratch_path("work") / "fuse");
    write(out.scratch_path("work") / "fuse" / "report.json", "{}");
    out.stage("a.txt", "alpha");
    out.commit();
  }
  EXPECT_EQ(entries(dir), std::vector<std::string>{"a.txt"});
}

// `--out .` from inside the folder: staged beside it, not in it.
TEST(StagedOutput, TheCurrentFolderIsCommittedInPlace) {
  const fs::path dir = fresh_dir("dot");
  commit_run(dir, {{"toolpath.csv", "old"}});
  write(dir / "notes.txt", "mine");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  commit_run(".", {{"toolpath.csv", "new"}});
  EXPECT_TRUE(fs::equivalent(fs::current_path(), dir));  // in the new folder, not the removed one
  commit_run(".", {{"scene.html", "view"}}, OutputMode::add);
  fs::current_path(cwd);
  EXPECT_TRUE(fs::exists(dir / "scene.html"));
  EXPECT_EQ(read(dir / "toolpath.csv"), "new");
  EXPECT_EQ(read(dir / "notes.txt"), "mine");
  EXPECT_EQ(entries(dir),
            (std::vector<std::string>{"notes.txt", "report.json", "scene.html", "toolpath.csv"}));
}

// A staged name that is a file of the user's in an nde5d folder is
// refused, and the folder is left as it was.
TEST(StagedOutput, AUsersFileIsNeverReplaced) {
  const fs::path dir = fresh_dir("users");
  commit_run(dir, {{"toolpath.csv", "old"}});
  write(dir / "coverage.ply", "the user's own");
  EXPECT_THROW(commit_run(dir, {{"toolpath.csv", "new"}, {"coverage.ply", "ours"}}), FileError);
  EXPECT_EQ(read(dir / "coverage.ply"), "the user's own");
  EXPECT_EQ(read(dir / "toolpath.csv"), "old");
}

TEST(StagedOutput, AFolderThatIsNotNde5dsIsRefusedUnlessForced) {
  const fs::path dir = fresh_dir("foreign");
  EXPECT_NO_THROW(check_output_folder(dir, false));  // absent
  fs::create_directories(dir);
  EXPECT_NO_THROW(check_output_folder(dir, false));  // empty
  write(dir / "thesis.tex", "\\documentclass");
  EXPECT_THROW(check_output_folder(dir, false), FileError);
  EXPECT_NO_THROW(check_output_folder(dir, true));
  commit_run(dir, {{"toolpath.csv", "a"}});  // as --force would: the file stays
  EXPECT_EQ(read(dir / "thesis.tex"), "\\documentclass");
  EXPECT_NO_THROW(check_output_folder(dir, false));  // now it has a manifest
  write(dir.parent_path() / "nde5d_staged_a_file", "x");
  EXPECT_THROW(check_output_folder(dir.parent_path() / "nde5d_staged_a_file", true), FileError);
}

// A killed run's staging folder is removed by the next; an output folder
// a killed two-rename commit left aside is put back.
TEST(StagedOutput, AKilledRunsLeftoversAreRecovered) {
  const fs::path dir = fresh_dir("leftover");
  commit_run(dir, {{"toolpath.csv", "a"}});
  // A pid that cannot be alive: beyond the kernel's pid_max (4194304).
  const fs::path staging = dir.parent_path() / "nde5d_staged_leftover.tmp-99999999-1";
  fs::create_directories(staging);
  write(staging / "toolpath.csv", "half");
  check_output_folder(dir, false);
  EXPECT_FALSE(fs::exists(staging));
  const fs::path aside = dir.parent_path() / "nde5d_staged_leftover.aside-99999999-2";
  fs::rename(dir, aside);
  check_output_folder(dir, false);
  EXPECT_EQ(read(dir / "toolpath.csv"), "a");
  EXPECT_FALSE(fs::exists(aside));
  // A live run's staging is left alone.
  const fs::path live =
      dir.parent_path() / ("nde5d_staged_leftover.tmp-" + std::to_string(::getpid()) + "-3");
  fs::create_directories(live);
  check_output_folder(dir, false);
  EXPECT_TRUE(fs::exists(live));
  fs::remove_all(live);
}

}  // namespace
}  // namespace nde5d::io
