#pragma once
// Private to io: what a format reader hands to the checks and repairs.

#include <cstdint>
#include <filesystem>
#include <limits>
#include <vector>

#include "nde5d/io/mesh_io.hpp"

namespace nde5d::io {

using Index = std::uint32_t;
inline constexpr Index kNone = std::numeric_limits<Index>::max();
inline constexpr std::uint64_t kMaxIndexable =
    static_cast<std::uint64_t>(std::numeric_limits<int>::max());

/// What a reader produced, before any checks or repairs.
struct RawMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  size_t vertices_in_file = 0;
};

/// Throws FileError naming `path` for no triangles, a non-finite vertex or an
/// index out of range (naming the vertex or face).
void check_raw(const std::filesystem::path& path, const RawMesh& raw);

/// Scales to metres, welds exact duplicate vertices, removes degenerate and
/// duplicate faces and unreferenced vertices, makes the winding consistent
/// per component and outward for closed ones, and computes vertex normals;
/// every repair is counted in `report`. Throws FileError if nothing is left.
Mesh repair(RawMesh raw, double scale, MeshReport& report, const std::filesystem::path& path);

}  // namespace nde5d::io
