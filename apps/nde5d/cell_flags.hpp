#pragma once
// Flags `nde5d solve` and `nde5d post` share: where the robot stands and
// what it holds, and the renaming of a job-file field to the flag the user
// typed in an option's error.

#include <CLI/CLI.hpp>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "nde5d/kin/frames.hpp"

namespace nde5d::cli {

struct CellFlags {
  std::string base_xyz = "0,0,0", base_rpy = "0,0,0", tool_xyz = "0,0,0", tool_rpy = "0,0,0";
  /// xyz (lengths, bare = m) and roll, pitch, yaw about fixed x, y, z (angles,
  /// bare = rad), R = Rz Ry Rx as URDF <origin rpy> and Fanuc WPR. Throws
  /// OptionError naming the flag (--base-xyz, ...), including a failed
  /// CellFrames::validate().
  [[nodiscard]] kin::CellFrames frames() const;
};

/// Adds --base-xyz, --base-rpy, --tool-xyz, --tool-rpy.
void add_cell_flags(CLI::App& cmd, CellFlags& flags);

/// A job-file field ("robot.scan_speed") and the flag that sets it.
using FieldToFlag = std::pair<std::string_view, std::string_view>;

/// Runs `check`; an OptionError naming one of `fields` is thrown again naming
/// its flag, and so are the --base/--tool fields of CellFrames.
void with_flag_names(std::span<const FieldToFlag> fields, const std::function<void()>& check);

}  // namespace nde5d::cli
