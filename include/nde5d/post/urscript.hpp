#pragma once
// Universal Robots URScript programs (metres and radians, as UR takes them).

#include <string>
#include <vector>

#include "nde5d/post/program.hpp"

namespace nde5d::post {

/// Writes NAME.script: `def NAME():` ... `end` with set_tcp(T_flange_tool),
/// the user frame as a pose variable, `movel(pose_trans(user_frame,
/// p[x,y,z,rx,ry,rz]), a=, v=, r=)` (rotation vector, angles::
/// to_rotation_vector; 6 decimals), `movej([j1..j6], a=, v=, r=)` for joint
/// moves of targets with joints (else movej of the pose, solved by the
/// controller), and set_digital_out(n, True/False). Sent to the controller's
/// port 30002 the definition runs at once.
/// Throws as write_program (options validated as urscript).
ProgramFiles write_urscript(const Program& program, const PostOptions& options);

/// Reads NAME.script. Throws FileError naming the file and line of a
/// malformed move or output.
std::vector<ReadTarget> read_urscript(const ProgramFiles& files, const std::string& program_name);

}  // namespace nde5d::post
