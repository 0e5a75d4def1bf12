#pragma once
// The job file (docs/architecture.md, "The job file and report.json"): YAML, one section per
// stage. CLI flags are the same options written as dotted overrides
// (`plan.standoff=5 mm`), applied to the YAML tree before the one decode, so
// a flag and a job-file line can never mean different things.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nde5d/core/schema.hpp"
#include "nde5d/motion/link.hpp"
#include "nde5d/order/organizer.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/plan/planner.hpp"

namespace nde5d::pipeline {

struct MeshSource {
  std::filesystem::path path;  ///< resolved against the job file's folder
  std::string units = "m";     ///< m | mm | cm | in | ft
};

/// The `motion:` section: linking moves and the safety rules they keep.
struct MotionJob {
  bool is_linked = true;     ///< motion.link: add home, lead, retract and transit moves
  motion::LinkOptions link;  ///< its `safety` is also what the certificate checks
};

/// Whether toolpath.csv goes beside toolpath.npy (job: output.toolpath_csv).
enum class CsvFile { automatic, always, never };

/// Up to this many waypoints `automatic` writes toolpath.csv: a path a
/// person opens in a spreadsheet (about 25 MB of text). Above it the path is
/// in toolpath.npy only (docs/formats.md, docs/scaling.md).
inline constexpr size_t kCsvMaxWaypoints = 100'000;

/// The `output:` section: which toolpath files a stage that writes a path
/// (plan, order, run) writes. toolpath.npy is always written.
struct ToolpathFiles {
  CsvFile csv = CsvFile::automatic;
  bool json = false;  ///< output.toolpath_json: the JSON form, on request only
  [[nodiscard]] bool writes_csv(size_t waypoints) const {
    return csv == CsvFile::always || (csv == CsvFile::automatic && waypoints <= kCsvMaxWaypoints);
  }
  /// The files for a path of `waypoints`: toolpath.npy, then the others asked for.
  [[nodiscard]] std::vector<std::string> names(size_t waypoints) const {
    std::vector<std::string> out = {"toolpath.npy"};
    if (writes_csv(waypoints)) out.emplace_back("toolpath.csv");
    if (json) out.emplace_back("toolpath.json");
    return out;
  }
};

/// Everything `nde5d plan` needs.
struct PlanJob {
  std::optional<MeshSource> mesh;  ///< absent for gantry-only jobs
  plan::PlanOptions plan;
  order::RowOrder order = order::RowOrder::zigzag;
  /// The job's `order:` section, if any: the planned rows are then organized.
  std::optional<order::OrderOptions> organize;
  std::vector<MeshSource> obstacles;  ///< `obstacles:` table, vice, holder (world frame)
  /// Without it the path is not linked, and is certified with the default
  /// probe (motion::SafetyOptions) at plan.standoff.
  std::optional<MotionJob> motion;
  ToolpathFiles files;  ///< `output:`
};

/// Everything `nde5d order` needs.
struct OrderJob {
  std::filesystem::path toolpath;  ///< the toolpath (.npy or .csv) to reorder (order.toolpath)
  order::OrderOptions options;
  ToolpathFiles files;  ///< `output:`
};

/// One override: a dotted path into the job tree (`plan.approaches[0].size`)
/// and a YAML value (`[2, 2]`, `5 mm`, `zigzag`).
struct Override {
  std::string path;
  std::string value;
  /// A command's own default (`nde5d solve`'s robot): set only where neither
  /// the job file nor an earlier override gives the field.
  bool only_if_absent = false;
};

/// A job given as YAML (or JSON) text instead of a file (the Python
/// module's `run`): each of its sections as an override, so every job loader
/// reads it as it reads a job file, but with relative paths resolved against
/// the working folder. Throws FileError naming `source` for malformed text,
/// OptionError "job" for text that is not a mapping of sections.
std::vector<Override> job_text_overrides(const std::string& text, const std::string& source);

/// Reads the job file (if any), applies the overrides in order, and decodes.
/// Setting `step` removes `resolution` from the same approach and vice
/// versa; `look_at` and `rotation` likewise. Throws FileError for a missing
/// or malformed job file (with its line), OptionError naming the dotted
/// field for an unknown key, a wrong type or a value out of range.
PlanJob load_plan_job(const std::optional<std::filesystem::path>& job_file,
                      const std::vector<Override>& overrides);

/// The same for `nde5d order`: reads the `order:` section (other sections
/// are ignored). Throws like load_plan_job; `order.toolpath` is required.
OrderJob load_order_job(const std::optional<std::filesystem::path>& job_file,
                        const std::vector<Override>& overrides);

/// Every option of the job file, section by section, from the schemas:
/// what docs/job-file.md's tables, `nde5d options` and the flags' help show.
std::vector<std::pair<std::string, std::vector<schema::Doc>>> job_options();

/// The row of one option by its dotted path (`plan.approaches[0].origin`;
/// list indices are ignored; a part of a pose, `robot.base.xyz`, gives the
/// pose's row), or nullptr if there is none.
const schema::Doc* find_option(const std::string& path);

/// One section's options as the markdown table docs/job-file.md holds.
std::string options_markdown(const std::string& section);

}  // namespace nde5d::pipeline

template <>
struct nde5d::EnumNames<nde5d::pipeline::CsvFile> {
  static constexpr std::array<std::pair<nde5d::pipeline::CsvFile, std::string_view>, 3> names{
      {{nde5d::pipeline::CsvFile::automatic, "auto"},
       {nde5d::pipeline::CsvFile::always, "always"},
       {nde5d::pipeline::CsvFile::never, "never"}}};
};
