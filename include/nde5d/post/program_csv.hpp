#pragma once
// Robot programs as CSV tables, for robot tools that import point lists.

#include <string>
#include <vector>

#include "nde5d/post/program.hpp"

namespace nde5d::post {

/// Writes NAME.csv with the header
/// `index,kind,segment,row,move,output,x_mm,y_mm,z_mm,w_deg,p_deg,r_deg`
/// (tool in the user frame, mm to 3 decimals, Fanuc WPR in degrees to 4;
/// move is J or L, output the acquisition output during the move, 0 or 1)
/// and, when every target has joint angles, NAME_joints.csv with
/// `index,j1_deg,...,j6_deg` (4 decimals).
/// Throws as write_program (options validated as csv).
ProgramFiles write_program_csv(const Program& program, const PostOptions& options);

/// Reads NAME.csv and NAME_joints.csv when present. Throws FileError naming
/// the file and line of a wrong header, field count or number.
std::vector<ReadTarget> read_program_csv(const ProgramFiles& files,
                                         const std::string& program_name);

}  // namespace nde5d::post
