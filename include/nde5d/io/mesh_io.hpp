#pragma once
// Mesh files in, validated; mesh files out. PLY and OFF are parsed by Open3D
// after the .cpp has checked the header and walked the body (docs/architecture.md, "Open3D mesh
// readers on bad input": Open3D lets empty, truncated, out-of-range and non-finite files through,
// and crashes on some); STL and OBJ are parsed in the .cpp, because Open3D 0.16.1 hands STL to
// assimp (96 s and 14.5 GB for 10M triangles) and drops OBJ polygons.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "nde5d/core/mesh.hpp"

namespace nde5d::io {

struct MeshReadOptions {
  /// Metres per file unit: 1 for `units: m`, 1e-3 for `mm`, 0.0254 for `in`
  /// (see units::length_scale). Not finite and positive: OptionError.
  double scale_to_m = 1.0;
  /// Fill MeshReport::face_in_file (4 bytes a face; off by default).
  bool keep_face_origins = false;
};

/// What reading found and repaired, for report.json.
struct MeshReport {
  size_t vertices_in_file = 0;
  size_t triangles_in_file = 0;
  size_t vertices = 0;                  ///< after welding and dropping unreferenced vertices
  size_t triangles = 0;                 ///< after removing degenerate and duplicate faces
  size_t degenerate_faces_removed = 0;  ///< repeated index or zero area
  size_t duplicate_faces_removed = 0;   ///< same three vertices as an earlier face
  size_t vertices_welded = 0;           ///< exact duplicates merged (STL soups)
  size_t faces_flipped = 0;             ///< to make the winding consistent (and outward)
  size_t boundary_edges = 0;
  size_t non_manifold_edges = 0;  ///< edges shared by more than two faces
  size_t components = 0;          ///< edge-connected components
  bool is_closed = false;         ///< no boundary and no non-manifold edge
  /// With keep_face_origins: for each triangle of the mesh read, its index
  /// among the file's triangles (polygons are fanned into triangles in file
  /// order), so face numbers from another tool can be mapped onto it.
  std::vector<int> face_in_file;
};

/// Reads a PLY, OBJ, STL or OFF triangle mesh (chosen by extension, any case)
/// and returns it in metres with consistent winding and angle-weighted vertex
/// normals (compute_vertex_normals).
///
/// Repairs, each counted in `report`: exact duplicate vertices are welded;
/// degenerate and duplicate faces are removed; within each edge-connected
/// component the winding is made consistent, and a closed component is
/// oriented outward (positive signed volume).
///
/// Throws FileError naming the file for: a missing, unreadable, zero-byte or
/// unsupported file; a header whose declared counts do not fit the file size;
/// a file that parses to no triangles; a non-finite vertex or an index out of
/// range (the message names the vertex or face index); running out of memory.
Mesh read_mesh(const std::filesystem::path& path, const MeshReadOptions& options = {},
               MeshReport* report = nullptr);

/// Writes a binary little-endian PLY with vertex normals when present. The
/// file appears whole or not at all (temporary file, then rename).
/// Throws FileError if it cannot be written.
void write_mesh_ply(const Mesh& mesh, const std::filesystem::path& path);

/// The bytes of that PLY (float x y z, nx ny nz when present; int faces),
/// for io::StagedOutput.
std::string to_ply(const Mesh& mesh);

/// The faces of `mesh` that have a value (`face_values[f] >= 0`, one per
/// face), written to `path` as binary PLY a block at a time, each with a
/// colour and its value: three vertices of its own per face (float x y z,
/// uchar red green blue from `colour_of(value)`, RGB in [0, 1], float
/// `value_name`), then the faces. Throws FileError if it cannot write.
void write_face_values_ply(const std::filesystem::path& path, const Mesh& mesh,
                           std::span<const float> face_values, const std::string& value_name,
                           const std::function<Eigen::Vector3d(float)>& colour_of);

/// A point cloud as binary PLY: float x y z, nx ny nz and uchar red green
/// blue when present.
std::string to_ply(const PointCloud& cloud);

}  // namespace nde5d::io
