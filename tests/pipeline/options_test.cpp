// The schemas are the one source of every option: each option's default
// decodes, a value just outside its range is refused naming the dotted
// field, docs/job-file.md's tables are the schemas', and report.json's
// options decode back to the same job.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "nde5d/core/error.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/nde_stage.hpp"
#include "nde5d/pipeline/run_stage.hpp"

namespace {

namespace fs = std::filesystem;
using nde5d::OptionError;
using nde5d::pipeline::Override;

const fs::path kCell = fs::path(NDE5D_SOURCE_DIR) / "examples" / "cell" / "job.yaml";

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `plan.approaches[].size` -> `plan.approaches[0].size`
std::string concrete(const std::string& key) {
  std::string out;
  for (size_t i = 0; i < key.size(); ++i) {
    out += key[i];
    if (key[i] == '[' && i + 1 < key.size() && key[i + 1] == ']') out += '0';
  }
  return out;
}

// The field an option error names, or "" when the job loads: through the
// loader of the command that reads the section, with what it requires.
std::string refused_field(std::vector<Override> overrides) {
  const std::string first = overrides.front().path;
  try {
    if (first.starts_with("fuse.ascans")) {
      std::vector<Override> needed = {
          {"fuse.poses", "p.csv"}, {"fuse.ascans.data", "a.npy"}, {"fuse.ascans.times", "t.csv"}};
      if (first != "fuse.ascans.gates[0].name")
        needed.push_back({"fuse.ascans.gates[0].name", "g"});
      overrides.insert(overrides.begin(), needed.begin(), needed.end());
      (void)nde5d::pipeline::load_fuse_job(kCell, overrides);
    } else if (first.starts_with("fuse.")) {
      overrides.insert(overrides.begin(),
                       {{"fuse.poses", "poses.csv"}, {"fuse.readings", "r.csv"}});
      if (first.starts_with("fuse.array.") && !first.starts_with("fuse.array.elements"))
        overrides.insert(overrides.begin() + 2, {"fuse.array.elements[0].channel", "c"});
      if (first.starts_with("fuse.array.elements[0]") && first != "fuse.array.elements[0].channel")
        overrides.insert(overrides.begin() + 2, {"fuse.array.elements[0].channel", "c"});
      if (first.starts_with("fuse.array.") && first != "fuse.array.elements[0].at")
        overrides.insert(overrides.begin() + 2, {"fuse.array.elements[0].at", "[0, 0, 0]"});
      (void)nde5d::pipeline::load_fuse_job(kCell, overrides);
    } else if (first.starts_with("simulate.")) {
      overrides.insert(overrides.begin(), {"toolpath", "toolpath.csv"});
      if (first.starts_with("simulate.defects[0]") && first != "simulate.defects[0].at")
        overrides.insert(overrides.begin() + 1, {"simulate.defects[0].at", "[0, 0, 0]"});
      (void)nde5d::pipeline::load_simulate_job(kCell, overrides);
    } else {
      (void)nde5d::pipeline::load_job(kCell, overrides);
    }
  } catch (const OptionError& e) {
    return e.field();
  }
  return "";
}

std::string number_text(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

TEST(Options, EveryOptionHasAKindAndHelpAndEveryKeyIsUnique) {
  std::set<std::string> keys;
  size_t rows = 0;
  for (const auto& [section, docs] : nde5d::pipeline::job_options())
    for (const nde5d::schema::Doc& d : docs) {
      ++rows;
      EXPECT_FALSE(d.kind.empty()) << d.key;
      EXPECT_FALSE(d.help.empty()) << d.key;
      EXPECT_TRUE(d.key.starts_with(section)) << d.key;
      EXPECT_TRUE(keys.insert(d.key).second) << d.key << " twice";
      const nde5d::schema::Doc* found = nde5d::pipeline::find_option(concrete(d.key));
      ASSERT_NE(found, nullptr) << d.key;
      EXPECT_EQ(found->key, d.key);
    }
  EXPECT_GT(rows, 120u);
}

// Each option given its own default, written as the docs show it, loads.
TEST(Options, EveryDefaultWrittenOutIsAccepted) {
  size_t tried = 0;
  for (const auto& [section, docs] : nde5d::pipeline::job_options())
    for (const nde5d::schema::Doc& d : docs) {
      if (d.default_text.empty() || d.kind == "section" || d.kind == "list") continue;
      std::vector<Override> o = {{concrete(d.key), d.default_text}};
      if (section == "reconstruct") o.push_back({"reconstruct.capture", "."});  // required
      if (const size_t at = d.key.find(".region_mesh."); at != std::string::npos)
        o.push_back({concrete(d.key.substr(0, at)) + ".region_mesh.path", "patch.ply"});
      EXPECT_EQ(refused_field(o), "")
          << d.key << ": its default '" << d.default_text << "' is refused";
      ++tried;
    }
  EXPECT_GT(tried, 110u);
}

// Each bounded number or integer, set just outside its range, is refused
// naming exactly its dotted field.
TEST(Options, EveryValueJustOutsideItsRangeIsRefusedNamingItsField) {
  size_t tried = 0;
  for (const auto& [section, docs] : nde5d::pipeline::job_options())
    for (const nde5d::schema::Doc& d : docs) {
      const nde5d::schema::Range& r = d.bounds;
      const bool is_integer = d.kind == "integer";
      std::vector<double> outside;
      if (std::isfinite(r.lo))
        outside.push_back(r.is_lo_open ? r.lo
                          : is_integer ? r.lo - 1
                                       : std::nextafter(r.lo, -1e300));
      if (std::isfinite(r.hi))
        outside.push_back(r.is_hi_open ? r.hi
                          : is_integer ? r.hi + 1
                                       : std::nextafter(r.hi, 1e300));
      for (double x : outside) {
        const std::string path = concrete(d.key);
        std::vector<Override> o = {{path, number_text(x)}};
        if (section == "reconstruct") o.push_back({"reconstruct.capture", "."});
        EXPECT_EQ(refused_field(o), path)
            << d.key << " = " << number_text(x) << " (" << d.range << ")";
        ++tried;
      }
    }
  EXPECT_GT(tried, 60u);
}

TEST(Options, EveryChoiceRefusesAnUnknownName) {
  for (const auto& [section, docs] : nde5d::pipeline::job_options())
    for (const nde5d::schema::Doc& d : docs) {
      if (d.kind.find(" | ") == std::string::npos || d.kind.find('[') != std::string::npos)
        continue;
      const std::string path = concrete(d.key);
      std::vector<Override> o = {{path, "no_such_choice"}};
      if (section == "reconstruct") o.push_back({"reconstruct.capture", "."});
      EXPECT_EQ(refused_field(o), path) << d.key;
    }
}

// docs/job-file.md holds each section's table between markers, exactly as
// the schema writes it (`build/nde5d options --markdown` prints them).
TEST(Options, DocsTablesAreTheSchemas) {
  const std::string docs = read(fs::path(NDE5D_SOURCE_DIR) / "docs" / "job-file.md");
  for (const auto& [section, rows] : nde5d::pipeline::job_options()) {
    const std::string begin = "<!-- options: " + section + " -->\n";
    const std::string end = "<!-- /options -->";
    const size_t a = docs.find(begin);
    ASSERT_NE(a, std::string::npos) << "docs/job-file.md has no table for " << section;
    const size_t b = docs.find(end, a);
    ASSERT_NE(b, std::string::npos);
    EXPECT_EQ(docs.substr(a + begin.size(), b - a - begin.size()),
              nde5d::pipeline::options_markdown(section))
        << "docs/job-file.md's " << section << " table differs from the schema; replace it with "
        << "the output of `build/nde5d options " << section << " --markdown`";
  }
}

TEST(Options, PlainNumbersRefuseUnitsAndIntegersAreRangeCheckedBeforeNarrowing) {
  EXPECT_EQ(refused_field({{"motion.sample_fraction", "30 cm"}}), "motion.sample_fraction");
  EXPECT_EQ(refused_field({{"order.seed", "4294967298"}}), "order.seed");
  EXPECT_EQ(refused_field({{"robot.joint_speed_scale", "1abc"}}), "robot.joint_speed_scale");
  EXPECT_EQ(refused_field({{"plan.standoff", "1abc"}}), "plan.standoff");
  EXPECT_EQ(refused_field({{"post.digital_output", "1.5"}}), "post.digital_output");
}

TEST(Options, ModuleChecksNameTheJobField) {
  EXPECT_EQ(
      refused_field({{"reconstruct.capture", "."}, {"reconstruct.filters.spatial.alpha", "0.1"}}),
      "reconstruct.filters.spatial.alpha");
  EXPECT_EQ(refused_field({{"motion.blend_radius", "0.5"}}), "motion.blend_radius");
  EXPECT_EQ(refused_field({{"robot.tool.rpy", "[0, 0, nan]"}}).rfind("robot.tool", 0), 0u);
  // A check across two keys names the first of them, once.
  EXPECT_EQ(refused_field({{"fuse.normalization.low_percentile", "99.5"}}),
            "fuse.normalization.low_percentile");
  EXPECT_EQ(refused_field({{"fuse.normalization.limits", "fixed"},
                           {"fuse.normalization.low", "2"},
                           {"fuse.normalization.high", "1"}}),
            "fuse.normalization.low");
}

TEST(Options, ErrorsCarryTheirFileAndFieldApart) {
  try {
    (void)nde5d::pipeline::load_job(kCell, {{"plan.standoff", "-1"}});
    FAIL() << "a negative standoff loaded";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "plan.standoff");
    EXPECT_EQ(e.file(), kCell.string());
    EXPECT_EQ(std::string(e.what()), e.file() + ": " + e.field() + ": " + e.message());
  }
}

}  // namespace
