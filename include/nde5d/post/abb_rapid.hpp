#pragma once
// ABB RAPID modules (IRC5 / OmniCore).

#include <string>
#include <vector>

#include "nde5d/post/program.hpp"

namespace nde5d::post {

/// Writes NAME.mod: MODULE NAME with PERS tooldata tNde<tool_frame> and
/// wobjdata wNde<user_frame> (from the options' poses, mm and quaternions),
/// CONST speeddata for scan, approach and transit speeds (mm/s), CONST
/// robtarget pi in mm with quaternion [q1..q4] = [w x y z] to 8 decimals and
/// confdata [cf1, cf4, cf6, cfx] (quadrants of joints 1, 4, 6 from the joint
/// angles; cfx bit 0 joint 5 negative, bit 1 elbow down, bit 2 behind axis
/// 1), and PROC main() with MoveL/MoveJ, zonedata fine or the largest
/// predefined zN not above the blend, and SetDO on the acquisition signal.
/// When a target has no joint angles the quadrants are unknown: they are
/// written as 0 and the program starts with ConfJ \Off and ConfL \Off.
/// Throws as write_program (options validated as abb-rapid).
ProgramFiles write_abb_rapid(const Program& program, const PostOptions& options);

/// Reads NAME.mod. Throws FileError naming the file and line of a malformed
/// robtarget, move or SetDO, or a move to an undeclared robtarget.
std::vector<ReadTarget> read_abb_rapid(const ProgramFiles& files, const std::string& program_name);

}  // namespace nde5d::post
