// Golden files: the sample program through each writer must give exactly the
// bytes in tests/data/post/<format>/. After a deliberate format change,
// regenerate them with NDE5D_UPDATE_GOLDEN=1 build/tests/post_tests
// --gtest_filter='PostGolden*' and review the diff.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "nde5d/post/program.hpp"
#include "post/sample_program.hpp"

namespace nde5d::post {
namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void check_golden(const std::string& dir_name, const ProgramFiles& files) {
  const fs::path dir = fs::path(NDE5D_TEST_DATA_DIR) / "post" / dir_name;
  if (std::getenv("NDE5D_UPDATE_GOLDEN") != nullptr) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const auto& [name, text] : files) std::ofstream(dir / name, std::ios::binary) << text;
  }
  std::set<std::string> on_disk;
  for (const auto& entry : fs::directory_iterator(dir)) on_disk.insert(entry.path().filename());
  std::set<std::string> written;
  for (const auto& [name, text] : files) {
    written.insert(name);
    EXPECT_EQ(text, read_file(dir / name)) << dir / name;
  }
  EXPECT_EQ(written, on_disk) << dir;
}

TEST(PostGolden, EachFormatWritesTheSampleProgramExactly) {
  for (Format f : all_formats())
    check_golden(std::string(to_string(f)),
                 write_program(testing::sample_program(), testing::sample_options(f)));
}

TEST(PostGolden, FanucSplitProgram) {
  PostOptions o = testing::sample_options(Format::fanuc_ls);
  o.fanuc_max_lines = 12;
  check_golden("fanuc-ls-split", write_program(testing::sample_program(), o));
}

}  // namespace
}  // namespace nde5d::post
