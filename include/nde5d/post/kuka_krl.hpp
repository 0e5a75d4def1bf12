#pragma once
// KUKA KRL programs (KR C4 / KSS 8): a .src with the moves and a .dat with
// the positions.

#include <string>
#include <vector>

#include "nde5d/post/program.hpp"

namespace nde5d::post {

/// Writes NAME.src (DEF NAME( ) ... END: BAS(#INITMOV,0), $TOOL and $BASE
/// from FRAMEs in the .dat, $VEL.CP in m/s, BAS(#VEL_PTP, percent),
/// $APO.CDIS in mm, PTP/LIN with C_PTP/C_DIS when blending, and the
/// acquisition output switched by `TRIGGER WHEN DISTANCE=1 DELAY=0 DO
/// $OUT[n]=TRUE|FALSE` at the end of the move into a row's first/last target,
/// synchronous with the motion, not the advance run) and NAME.dat (DEFDAT
/// with `DECL FRAME NDE_TOOL`, `NDE_BASE` and `DECL E6POS XPi` in mm and
/// degrees A B C = angles::to_kuka_abc, with S = bit 0 overhead (not
/// is_front), bit 1 A3 >= phi (is_up), bit 2 A5 < 0 (is_flip), and T with bit
/// i set when joint i+1 is negative — T only when the target has joints).
/// Throws as write_program (options validated as kuka-krl).
ProgramFiles write_kuka_krl(const Program& program, const PostOptions& options);

/// Reads NAME.src and NAME.dat. Throws FileError naming the file and line of
/// a malformed declaration or move, or a move to an undeclared point.
std::vector<ReadTarget> read_kuka_krl(const ProgramFiles& files, const std::string& program_name);

}  // namespace nde5d::post
