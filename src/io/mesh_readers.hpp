#pragma once
// Private to io: one reader per mesh format, each validating what it parses,
// behind read_mesh's choice by extension (mesh_io.cpp).
//
// Who parses what, and why (measured on Open3D 0.16.1 as packaged by Debian):
//  - PLY and OFF: Open3D, after the reader has checked the header against the
//    file size and walked the body once without allocating. The walk is what
//    keeps Open3D safe: its ear clipping indexes `vertices_` with unchecked
//    face indices and dereferences an empty index list (a face with 0 corners
//    is a segfault), and a PLY cut short inside the face block comes back as
//    "success, 0 faces".
//  - STL: parsed here. Open3D hands STL to assimp, whose vertex joining took
//    96 s and 14.5 GB for a 10M-triangle binary STL.
//  - OBJ: parsed here. Open3D's assimp path silently drops every polygon
//    with more than three corners, and its tinyobjloader path aborts the
//    process ("double free") on an out-of-range index.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <vector>

namespace nde5d::io {

/// A mesh index is an int (Eigen::Vector3i).
inline constexpr std::uint64_t kMaxIndexable =
    static_cast<std::uint64_t>(std::numeric_limits<int>::max());

/// Open3D's ear clipping is cubic in the corner count; no real mesh needs more.
inline constexpr std::uint64_t kMaxPolygonCorners = 1024;

/// What a reader produced, before any checks or repairs, in file units.
struct RawMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  size_t vertices_in_file = 0;
};

// Each reader throws FileError naming `path` and the line, record or index
// at fault for anything its format forbids.
RawMesh read_ply(const std::filesystem::path& path);
RawMesh read_off(const std::filesystem::path& path);
RawMesh read_stl(const std::filesystem::path& path);
RawMesh read_obj(const std::filesystem::path& path);

enum class Open3DFormat { Ply, Off };

/// Open3D's reader, quiet, with every failure a FileError. Only for a file
/// that read_ply or read_off has already walked.
RawMesh read_with_open3d(const std::filesystem::path& path, Open3DFormat format);

// Saturating arithmetic, for the size a header's declared counts need.
inline std::uint64_t sat_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a)
    return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}
inline std::uint64_t sat_add(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a
             ? std::numeric_limits<std::uint64_t>::max()
             : a + b;
}

}  // namespace nde5d::io
