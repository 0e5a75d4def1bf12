#pragma once
// Fanuc TP programs as ASCII .LS files (compile on the controller or with
// WinOLPC's maketp).

#include <string>
#include <vector>

#include "nde5d/post/program.hpp"

namespace nde5d::post {

/// Writes NAME.LS: /PROG, /ATTR, /MN with `J P[i] n% FINE|CNTn` and
/// `L P[i] nmm/sec FINE|CNTn` moves (speeds rounded to whole mm/s and
/// percent, as TP takes them), `UFRAME_NUM`/`UTOOL_NUM` and `DO[n]=ON/OFF`,
/// and /POS with `GP1: UF, UT, CONFIG : 'F U T, t1, t4, t6'` (flip N/F, elbow
/// U/D, front T/back B, then the turn numbers of joints 1, 4 and 6) and
/// X Y Z in mm, W P R in degrees (angles::to_fanuc_wpr), three decimals.
/// The user and tool frames are used by number: teach UFRAME/UTOOL to
/// options.T_base_user and options.T_flange_tool.
/// When /MN would exceed options.fanuc_max_lines, the moves go into
/// NAME_001.LS, NAME_002.LS, ... (each sets its own UFRAME/UTOOL and numbers
/// its own P[]) and NAME.LS only CALLs them in order; a part ends before a
/// surface row when it can, so the arm does not pause mid-row.
/// Throws as write_program (options validated as fanuc-ls).
ProgramFiles write_fanuc_ls(const Program& program, const PostOptions& options);

/// Reads NAME.LS (following its CALLs into NAME_NNN.LS). Throws FileError
/// naming the file and line of a malformed move, position or DO, or a P[]
/// without a /POS entry.
std::vector<ReadTarget> read_fanuc_ls(const ProgramFiles& files, const std::string& program_name);

}  // namespace nde5d::post
