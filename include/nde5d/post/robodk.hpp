#pragma once
// RoboDK Python programs (robodk package: robolink and robomath).

#include <string>
#include <vector>

#include "nde5d/post/program.hpp"

namespace nde5d::post {

/// Writes NAME.py for the RoboDK API: the station's robot
/// (RDK.Item('', ITEM_TYPE_ROBOT)), setPoseFrame/setPoseTool from the
/// options' poses, setSpeed (mm/s, deg/s) and setRounding (mm, -1 for an
/// exact stop) where they change, MoveL/MoveJ with poses given as mm and
/// degrees in RoboDK's TxyzRxyz convention (angles::to_thesis_rxyz), MoveJ
/// with the joint angles in degrees where the target has them, and setDO.
/// Throws as write_program (options validated as robodk).
ProgramFiles write_robodk(const Program& program, const PostOptions& options);

/// Reads NAME.py. Throws FileError naming the file and line of a malformed
/// move or setDO.
std::vector<ReadTarget> read_robodk(const ProgramFiles& files, const std::string& program_name);

}  // namespace nde5d::post
