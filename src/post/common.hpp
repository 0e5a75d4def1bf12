#pragma once
// Private to the post module: what every writer and reader shares, so that
// the acquisition-output logic, number formatting and parsing exist once.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "nde5d/core/text.hpp"
#include "nde5d/post/program.hpp"

namespace nde5d::post::detail {

/// One move of the program, in order, with every decision a writer needs.
struct Step {
  const Target* target = nullptr;
  int number = 0;  ///< 1-based position in the program
  MoveType move = MoveType::linear;
  double speed_mps = 0.0;     ///< TCP speed of the move (linear moves; ABB MoveJ too)
  double blend_m = 0.0;       ///< 0: exact stop (forced at acquisition switches)
  int fanuc_cnt = -1;         ///< -1: FINE
  bool is_output_on = false;  ///< acquisition output during the move into the target
  bool set_output_on_after = false;
  bool set_output_off_after = false;
};

/// Validates `options` as if for `format` and every target of `program`,
/// then decides each move. Throws OptionError or InputError (see write_program).
std::vector<Step> plan_steps(const Program& program, const PostOptions& options, Format format);

/// `value` with exactly `decimals` digits after the point, never "-0.000",
/// independent of the locale.
std::string fixed(double value, int decimals);

/// Three fixed numbers joined by `separator`.
std::string fixed3(const Eigen::Vector3d& v, int decimals, std::string_view separator);

/// Position in millimetres and orientation as degrees of `angles_rad`.
Eigen::Vector3d position_mm(const Pose& pose);
Eigen::Vector3d degrees(const Eigen::Vector3d& angles_rad);
Eigen::Vector3d radians(const Eigen::Vector3d& angles_deg);
/// Pose from a position in mm and a rotation matrix.
Pose pose_from_mm(const Eigen::Vector3d& position_mm, const Eigen::Matrix3d& R);

/// The file `name` of `files`, or FileError naming it as missing.
const std::string& file_text(const ProgramFiles& files, const std::string& name);

/// The lines of `text` without their end of line ('\n' or "\r\n").
std::vector<std::string_view> split_lines(std::string_view text);
std::string_view trim(std::string_view text);
bool starts_with(std::string_view text, std::string_view prefix);

/// "file:line", the prefix of every reader error.
std::string where(const std::string& file, std::size_t line_index);

/// Every number in `text`, in order. A number starts at a digit, sign or
/// point that does not continue a name ("E1", "XP3" hold none); a lone sign
/// or point is punctuation. Throws FileError at `at` on a malformed number
/// or one glued to more ("1.2.3", "4e").
std::vector<double> numbers_in(std::string_view text, const std::string& at);

/// Exactly `count` numbers from `text`, or FileError at `at`.
std::vector<double> numbers_exactly(std::string_view text, std::size_t count,
                                    const std::string& at);

/// Integer of `text` (after trimming), or FileError at `at` naming `what`.
int parse_int(std::string_view text, const std::string& at, std::string_view what);

/// The shape of a program whose moves and output switches are one line each,
/// executed in order (ABB, UR, RoboDK).
struct LineSyntax {
  std::string_view joint_move;   ///< prefix of a joint move line ("MoveJ ")
  std::string_view linear_move;  ///< prefix of a linear move line
  std::string_view output;       ///< prefix of an output switch line
  /// Fills the target's pose or joints from a move line.
  std::function<void(std::string_view line, const std::string& at, ReadTarget& target)> target;
  /// The output state a switch line sets.
  std::function<bool(std::string_view line, const std::string& at)> output_state;
  /// Any other line (declarations); may be empty.
  std::function<void(std::string_view line, const std::string& at)> other;
};

/// Reads `file` of `files` line by line with `syntax` (lines trimmed).
/// Throws FileError as the callbacks do, or naming the missing file.
std::vector<ReadTarget> read_line_program(const ProgramFiles& files, const std::string& file,
                                          const LineSyntax& syntax);

}  // namespace nde5d::post::detail
