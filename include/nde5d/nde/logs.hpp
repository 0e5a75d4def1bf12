#pragma once
// The logs of a scan (docs/nde.md, "Inputs"): where the probe was (a pose
// log, or a joint log turned into poses by the robot's forward kinematics)
// and what the instrument read (one column per channel). Read whole from
// bytes in memory, or a block at a time from a file by the readers at the
// end, which fusion streams (memory bounded by the block, not the log).

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "nde5d/core/toolpath.hpp"

namespace nde5d::nde {

/// T_world_tool of the probe's TCP over time, strictly increasing in t.
struct PoseLog {
  std::vector<double> t_s;
  std::vector<Pose> T_world_tool;
  /// Rows that repeated the row before them exactly (time and pose), dropped.
  size_t repeated_rows = 0;
};

/// `t,j1..j6`: joint angles in radians (read as degrees), strictly increasing in t.
struct JointLog {
  std::vector<double> t_s;
  std::vector<std::array<double, 6>> joints_rad;
  size_t repeated_rows = 0;
};

/// What a pose-log file holds, by its header.
enum class PoseLogKind { poses, joints };

/// `poses` for a header with t,x,y,z,qw,qx,qy,qz; `joints` for t,j1..j6.
/// Throws FileError naming `source` (line 1) for any other header.
PoseLogKind pose_log_kind(std::string_view text, const std::string& source);

/// Reads `t,x,y,z,qw,qx,qy,qz` (s, m, unit quaternion w first; columns in
/// any order, others ignored). Throws FileError naming `source` and the
/// line for a missing column, a row with too few fields or a bad number, a
/// quaternion whose norm is not 1 to 1e-3 (it is normalised otherwise), a
/// time not after the row before it (both lines named), or no rows.
PoseLog parse_pose_log(std::string_view text, const std::string& source);

/// Reads `t,j1..j6` (s, degrees) like parse_pose_log.
JointLog parse_joint_log(std::string_view text, const std::string& source);

/// The instrument's readings: one row per reading, one value per channel.
struct Readings {
  std::vector<std::string> channels;  ///< the header's names, in file order
  /// Per reading: its time (s), or, point by point, its toolpath index.
  std::vector<double> t_s;
  std::vector<long long> waypoint;
  bool is_by_waypoint = false;
  std::vector<double> values;        ///< readings x channels, row-major (NaN allowed)
  std::vector<signed char> trigger;  ///< per reading 0/1 when the file has a trigger column
  std::vector<size_t> line;          ///< per reading: its line in the file
  [[nodiscard]] size_t size() const { return line.size(); }
  [[nodiscard]] double value(size_t reading, size_t channel) const {
    return values[reading * channels.size() + channel];
  }
};

/// Reads a readings CSV: a header with `t` or `waypoint`, an optional
/// `trigger` (0/1) and at least one channel column, any names. Values may be
/// `nan` (set aside later, and counted). Throws FileError naming `source`
/// and the line for a header with neither `t` nor `waypoint` or with both,
/// no channel, a repeated name, a row with the wrong number of fields, a
/// bad number, a non-finite time or a negative or fractional waypoint, a
/// trigger other than 0 or 1, or no rows. Times need not be sorted here:
/// fusion sets aside a reading whose time is not after the one before it.
Readings parse_readings(std::string_view text, const std::string& source);

/// The `t` column (s) of a CSV with a header (other columns ignored), in
/// file order. Throws FileError naming `source` and the line for no `t`
/// column, a bad or non-finite time, or no rows.
std::vector<double> parse_times_csv(std::string_view text, const std::string& source);

/// How much of a log a reader holds at a time (whole lines).
inline constexpr size_t kLogBlockBytes = size_t{8} << 20;

/// A pose or joint log read a block at a time, from a file or from bytes,
/// its rows parsed on every core and checked as parse_pose_log checks them
/// (time order across blocks too). Throws FileError as it does.
class PoseLogReader {
 public:
  explicit PoseLogReader(const std::filesystem::path& file, size_t block_bytes = kLogBlockBytes);
  PoseLogReader(std::string_view text, std::string source, size_t block_bytes = kLogBlockBytes);
  ~PoseLogReader();
  /// By the header; throws FileError for a header that is neither.
  [[nodiscard]] PoseLogKind kind() const;
  /// Replaces `chunk` with the next rows; false when the log is over.
  bool next(PoseLog& chunk);
  bool next(JointLog& chunk);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A readings CSV read a block at a time, as parse_readings reads it whole.
class ReadingsReader {
 public:
  explicit ReadingsReader(const std::filesystem::path& file, size_t block_bytes = kLogBlockBytes);
  ReadingsReader(std::string_view text, std::string source, size_t block_bytes = kLogBlockBytes);
  ~ReadingsReader();
  [[nodiscard]] const std::vector<std::string>& channels() const;
  [[nodiscard]] bool is_by_waypoint() const;
  /// Replaces `chunk` with the next readings; false when the file is over.
  bool next(Readings& chunk);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nde5d::nde
