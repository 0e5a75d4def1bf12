#pragma once
// Mesh repairs, one function each, so that a reconstructed mesh can be
// repaired the way read_mesh repairs a file: read_mesh runs weld_vertices,
// remove_degenerate_faces, remove_duplicate_faces,
// remove_unreferenced_vertices and orient_faces, in that order.
//
// Each takes a mesh whose triangles index its vertices and whose
// vertex_normals are empty or one per vertex; anything else throws
// InputError naming the function and the triangle at fault. Coordinates are
// compared exactly, so the units do not matter.

#include <cstddef>
#include <vector>

#include "nde5d/core/mesh.hpp"

namespace nde5d::io {

/// Merges each vertex into the first vertex with exactly the same
/// coordinates (-0 and +0 are the same) and renumbers the triangles. The
/// merged-away vertices (and their normals) are removed; the others keep
/// their order. Returns the number of vertices merged away.
size_t weld_vertices(Mesh& mesh);

/// Removes the triangles with a repeated vertex index or exactly zero area.
/// Returns the number removed. `origin`, when given, holds one entry per
/// triangle and is compacted with them (a face's index in the file).
size_t remove_degenerate_faces(Mesh& mesh, std::vector<int>* origin = nullptr);

/// Removes each triangle over the same three vertices as an earlier one, in
/// whatever order or winding. Returns the number removed; `origin` as for
/// remove_degenerate_faces.
size_t remove_duplicate_faces(Mesh& mesh, std::vector<int>* origin = nullptr);

/// Removes the vertices (and their normals) that no triangle uses; the others
/// keep their order. Returns the number removed.
size_t remove_unreferenced_vertices(Mesh& mesh);

/// What orient_faces found and changed.
struct OrientReport {
  size_t faces_flipped = 0;
  size_t boundary_edges = 0;      ///< edges of one face
  size_t non_manifold_edges = 0;  ///< edges shared by more than two faces
  size_t components = 0;          ///< edge-connected components
  bool is_closed = false;         ///< no boundary and no non-manifold edge
};

/// Makes the winding consistent across the manifold edges of each
/// edge-connected patch (a patch keeps the winding of most of its faces) and
/// turns each closed component outward (positive signed volume). Flips a
/// face by swapping its last two corners; vertex normals are left as they
/// are (compute_vertex_normals after it).
OrientReport orient_faces(Mesh& mesh);

}  // namespace nde5d::io
