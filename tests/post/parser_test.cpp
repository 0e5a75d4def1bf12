// The readers refuse what they cannot read with the file and line named.

#include <gtest/gtest.h>

#include <string>

#include "nde5d/core/error.hpp"
#include "nde5d/post/program.hpp"
#include "post/sample_program.hpp"

namespace nde5d::post {
namespace {

// The sample program's files with the first `from` in `file` replaced by `to`.
ProgramFiles edited(Format f, const std::string& file, const std::string& from,
                    const std::string& to) {
  ProgramFiles files = write_program(testing::sample_program(), testing::sample_options(f));
  std::string& text = files.at(file);
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return files;
}

std::string read_error(const ProgramFiles& files, Format f) {
  try {
    read_program(files, f, testing::sample_options(f).program_name);
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

void expect_error(const ProgramFiles& files, Format f, const std::string& prefix,
                  const std::string& text) {
  const std::string e = read_error(files, f);
  EXPECT_EQ(e.rfind(prefix, 0), 0u) << e;
  EXPECT_NE(e.find(text), std::string::npos) << e;
}

TEST(PostReaders, MissingFilesAreNamed) {
  for (Format f : all_formats())
    EXPECT_NE(read_error({}, f).find("missing from the program's files"), std::string::npos);
}

TEST(PostReaders, Fanuc) {
  const Format f = Format::fanuc_ls;
  expect_error(edited(f, "NDE_SAMPLE.LS", "P[3]{", "P[30]{"), f,
               "NDE_SAMPLE.LS:", "P[3] has no Cartesian /POS entry");
  expect_error(edited(f, "NDE_SAMPLE.LS", "\tX =   400.000  mm,", "\tX = "), f,
               "NDE_SAMPLE.LS:", "expected 3 numbers, found 2");
  expect_error(edited(f, "NDE_SAMPLE.LS", "DO[7]=ON", "DO[7]=MAYBE"), f,
               "NDE_SAMPLE.LS:", "neither ON nor OFF");
  expect_error(edited(f, "NDE_SAMPLE.LS", "/END", "/FIN"), f, "NDE_SAMPLE.LS", "no /END");
  expect_error(edited(f, "NDE_SAMPLE.LS", "L P[3]", "L Q[3]"), f,
               "NDE_SAMPLE.LS:", "move without P[...]");
  expect_error(edited(f, "NDE_SAMPLE.LS", "W =   180.000", "W = 1.2.3"), f,
               "NDE_SAMPLE.LS:", "malformed number near '1.2.3");
}

TEST(PostReaders, FanucCallsOfMissingOrRecursiveParts) {
  PostOptions o = testing::sample_options(Format::fanuc_ls);
  o.fanuc_max_lines = 12;
  ProgramFiles files = write_program(testing::sample_program(), o);
  files.erase("NDE_SAMPLE_002.LS");
  EXPECT_NE(read_error(files, Format::fanuc_ls).find("NDE_SAMPLE_002.LS: missing"),
            std::string::npos);
  files = write_program(testing::sample_program(), o);
  std::string& part = files.at("NDE_SAMPLE_001.LS");
  part.replace(part.find("  UTOOL_NUM=3 ;"), 15, "  CALL NDE_SAMPLE_001 ;");
  EXPECT_NE(read_error(files, Format::fanuc_ls).find("called twice"), std::string::npos);
}

TEST(PostReaders, Kuka) {
  const Format f = Format::kuka_krl;
  expect_error(edited(f, "nde_sample.src", "LIN XP3", "LIN XP33"), f,
               "nde_sample.src:", "undeclared point 'XP33'");
  expect_error(edited(f, "nde_sample.dat", "{X 400.000,", "{"), f,
               "nde_sample.dat:", "E6POS without X");
  expect_error(edited(f, "nde_sample.dat", "Y -50.000", "Y"), f,
               "nde_sample.dat:", "malformed aggregate item");
  expect_error(edited(f, "nde_sample.src", "$OUT[7]=TRUE", "$OUT[7]=ON"), f,
               "nde_sample.src:", "TRIGGER action");
}

TEST(PostReaders, Abb) {
  const Format f = Format::abb_rapid;
  expect_error(edited(f, "nde_sample.mod", "MoveL p3,", "MoveL p99,"), f,
               "nde_sample.mod:", "undeclared robtarget 'p99'");
  expect_error(edited(f, "nde_sample.mod", "[[400.000,-50.000,100.000],", "[[400.000,-50.000],"), f,
               "nde_sample.mod:", "robtarget needs 17 numbers");
  expect_error(edited(f, "nde_sample.mod", "[0.00000000,1.00000000,", "[0.50000000,1.00000000,"), f,
               "nde_sample.mod:", "not unit length");
  expect_error(edited(f, "nde_sample.mod", "SetDO DO7, 1;", "SetDO DO7, 2;"), f,
               "nde_sample.mod:", "neither 0 nor 1");
}

TEST(PostReaders, UrScript) {
  const Format f = Format::urscript;
  expect_error(edited(f, "nde_sample.script", "p[0.400000, -0.050000, 0.100000,", "p[0.4,"), f,
               "nde_sample.script:", "expected 6 numbers");
  expect_error(edited(f, "nde_sample.script", "set_digital_out(2, True)", "set_digital_out(2, 1)"),
               f, "nde_sample.script:", "neither True nor False");
  expect_error(edited(f, "nde_sample.script", "movej([0.000000,", "movej([zero,"), f,
               "nde_sample.script:", "expected 6 numbers");
}

TEST(PostReaders, RoboDk) {
  const Format f = Format::robodk;
  expect_error(edited(f, "nde_sample.py", "robot.setDO(7, 1)", "robot.setDO(7, 3)"), f,
               "nde_sample.py:", "neither 0 nor 1");
  expect_error(edited(f, "nde_sample.py", "robot.MoveL(pose(", "robot.MoveL(target("), f,
               "nde_sample.py:", "neither pose(...) nor [joints]");
  expect_error(
      edited(f, "nde_sample.py", "robot.MoveL(pose(400.000, -50.000,", "robot.MoveL(pose(400.000,"),
      f, "nde_sample.py:", "expected 6 numbers");
}

TEST(PostReaders, Csv) {
  const Format f = Format::csv;
  expect_error(edited(f, "nde_sample.csv", "index,kind", "idx,kind"), f, "nde_sample.csv:1",
               "expected the header");
  expect_error(edited(f, "nde_sample.csv", "2,surface,0,0,L,0,", "2,surface,0,0,L,"), f,
               "nde_sample.csv:4", "expected 12 fields, found 11");
  expect_error(edited(f, "nde_sample.csv", "2,surface,", "2,floating,"), f, "nde_sample.csv:4",
               "floating");
  expect_error(edited(f, "nde_sample.csv", "2,surface,0,0,L,0,400.000", "2,surface,0,0,L,0,4e"), f,
               "nde_sample.csv:4", "malformed number");
  expect_error(edited(f, "nde_sample.csv", "2,surface,0,0,L,0", "2,surface,0,0,C,0"), f,
               "nde_sample.csv:4", "neither J nor L");
  expect_error(edited(f, "nde_sample.csv", "\n3,", "\n9,"), f, "nde_sample.csv:5",
               "index is not 3");
  ProgramFiles files = write_program(testing::sample_program(), testing::sample_options(f));
  std::string& joints = files.at("nde_sample_joints.csv");
  joints.erase(joints.find("\n11,") + 1);
  expect_error(files, f, "nde_sample_joints.csv", "has 11 rows, nde_sample.csv has 12");
}

}  // namespace
}  // namespace nde5d::post
