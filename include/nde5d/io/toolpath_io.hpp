#pragma once
// Toolpath files: CSV for spreadsheets and robot tools, JSON for the viewer
// and later stages. Lengths in metres, orientation as a unit quaternion.

#include <filesystem>
#include <string>

#include "nde5d/core/toolpath.hpp"

namespace nde5d::io {

/// One row per waypoint:
/// `index,kind,segment,row,col,x,y,z,qw,qx,qy,qz,nx,ny,nz,u,v,face` with x..z the
/// tool origin in metres (world frame), q the tool orientation, n the outward
/// surface normal, u and v the generator coordinates in metres. Numbers use
/// the shortest text that reads back to the same double.
std::string toolpath_to_csv(const Toolpath& path);

/// Reads what toolpath_to_csv writes. Throws FileError naming `source` and the
/// line for a wrong header, a missing or malformed field, an unknown kind, a
/// non-finite number or a quaternion that is not unit length (±1e-6).
Toolpath toolpath_from_csv(const std::string& text, const std::string& source);

/// {"format": "nde5d.toolpath", "version": 1, "units": {"length": "m"},
///  "waypoints": [{"kind", "segment", "row", "col", "position", "quaternion"
///  (w, x, y, z), "normal", "u", "v", "face"}, ...]}
std::string toolpath_to_json(const Toolpath& path);

/// Reads a whole file; throws FileError naming it if it cannot.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace nde5d::io
