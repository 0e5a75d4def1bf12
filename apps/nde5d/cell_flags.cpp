#include "cell_flags.hpp"

#include <array>

#include "nde5d/core/angles.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"

namespace nde5d::cli {

namespace {

constexpr std::array<FieldToFlag, 4> kCellFields = {{{"robot.base.xyz", "--base-xyz"},
                                                     {"robot.base.rpy", "--base-rpy"},
                                                     {"robot.tool.xyz", "--tool-xyz"},
                                                     {"robot.tool.rpy", "--tool-rpy"}}};

// "a,b,c" through `parse` (units::parse_length or parse_angle), named `flag`.
template <typename Parse>
Eigen::Vector3d triple(const std::string& text, const std::string& flag, Parse parse) {
  Eigen::Vector3d v;
  std::string_view rest = text;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = rest.find(',');
    if ((i < 2) == (comma == std::string_view::npos))
      throw OptionError(flag, "expected three comma-separated values, got '" + text + "'");
    v[i] = parse(rest.substr(0, comma), flag);
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
  }
  return v;
}

Pose frame(const std::string& xyz, const std::string& rpy, const std::string& flag) {
  Pose T = Pose::Identity();
  T.translation() = triple(xyz, flag + "-xyz", units::parse_length);
  T.linear() = angles::from_fanuc_wpr(triple(rpy, flag + "-rpy", units::parse_angle));
  return T;
}

void rename(std::span<const FieldToFlag> fields, const OptionError& e) {
  const std::string_view what = e.what();
  for (const auto& [field, flag] : fields)
    if (what.starts_with(field) && what.substr(field.size(), 2) == ": ")
      throw OptionError(std::string(flag), std::string(what.substr(field.size() + 2)));
}

}  // namespace

kin::CellFrames CellFlags::frames() const {
  kin::CellFrames cell;
  cell.T_world_base = frame(base_xyz, base_rpy, "--base");
  cell.T_flange_tool = frame(tool_xyz, tool_rpy, "--tool");
  with_flag_names({}, [&cell] { cell.validate(); });
  return cell;
}

void add_cell_flags(CLI::App& cmd, CellFlags& f) {
  cmd.add_option("--base-xyz", f.base_xyz,
                 "Robot base_link in the part's frame: x,y,z (m or '500 mm')")
      ->capture_default_str();
  cmd.add_option("--base-rpy", f.base_rpy,
                 "... and roll,pitch,yaw about fixed x,y,z (rad or 'deg')")
      ->capture_default_str();
  cmd.add_option("--tool-xyz", f.tool_xyz, "Probe TCP on the flange (tool0): x,y,z")
      ->capture_default_str();
  cmd.add_option("--tool-rpy", f.tool_rpy, "... and roll,pitch,yaw")->capture_default_str();
}

void with_flag_names(std::span<const FieldToFlag> fields, const std::function<void()>& check) {
  try {
    check();
  } catch (const OptionError& e) {
    rename(fields, e);
    rename(kCellFields, e);
    throw;
  }
}

}  // namespace nde5d::cli
