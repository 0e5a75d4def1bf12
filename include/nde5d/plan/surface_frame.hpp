#pragma once
// The tool frame of a surface waypoint (docs/architecture.md, "Core types and frames"): +z into the
// surface, x along the raster row line, so a row keeps one wrist heading.

#include "nde5d/core/toolpath.hpp"

namespace nde5d::plan {

/// Rotation whose z is `tool_z` (unit) and whose x is `row_direction`
/// projected onto the plane normal to z. When the row direction is (nearly)
/// parallel to z, `fallback_x` is projected instead.
Eigen::Matrix3d tool_rotation(const Eigen::Vector3d& tool_z, const Eigen::Vector3d& row_direction,
                              const Eigen::Vector3d& fallback_x);

}  // namespace nde5d::plan
