#pragma once
// Toolpath files (docs/formats.md): toolpath.npy, a NumPy structured array
// that any size of path writes and reads at disk speed; CSV for spreadsheets
// and robot tools; JSON on request. Lengths in metres, orientation as a unit
// quaternion.

#include <filesystem>
#include <string>
#include <string_view>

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

/// One record per waypoint, fields in this order (NumPy dtype, packed):
/// x, y, z, qw, qx, qy, qz, nx, ny, nz, u, v ('<f8'), kind ('|u1': 0 surface,
/// 1 approach, 2 retract, 3 transit, 4 home), segment, row, col, face
/// ('<i4'): the CSV's columns without `index`. `np.load` reads it as it is.
std::string toolpath_to_npy(const Toolpath& path);

/// Reads what toolpath_to_npy writes (or NumPy writes for that dtype).
/// Throws FileError naming `source` and the waypoint as toolpath_from_csv does,
/// or for another dtype or shape, or a size that does not match the header.
Toolpath toolpath_from_npy(std::string_view bytes, const std::string& source);

/// Reads a toolpath file by its extension: .npy or .csv. Throws FileError
/// naming it for another extension or a file it cannot read.
Toolpath read_toolpath(const std::filesystem::path& path);

/// Reads a whole file; throws FileError naming it if it cannot.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace nde5d::io
