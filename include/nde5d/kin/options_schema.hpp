#pragma once
// The `robot:` section's options as schemas (nde5d/core/schema.hpp).

#include "nde5d/core/schema.hpp"
#include "nde5d/kin/frames.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/timing.hpp"

namespace nde5d::kin {

/// CellFrames: base, tool (poses). Checked by CellFrames::validate().
const schema::Schema<CellFrames>& cell_frames_schema();
/// PathSolveOptions: wrist_margin, joint_margin, tool_z {free, range, step}.
const schema::Schema<PathSolveOptions>& path_solve_options_schema();
/// TimingOptions: scan_speed, joint_speed_scale.
const schema::Schema<TimingOptions>& timing_options_schema();

}  // namespace nde5d::kin
