#pragma once
// How big a mesh file is, before reading it: for memory budgets.

#include <filesystem>

namespace nde5d::io {

/// The triangles a mesh file holds: from its header where the format has
/// one (PLY and OFF: their face count, polygons counted as one each; binary
/// STL: exact), else estimated from the size (ASCII STL: 250 bytes a facet,
/// OBJ: 35 bytes a triangle with its share of the vertex lines). 0 when the
/// file cannot be read; never throws (read_mesh reports bad files).
double mesh_file_triangles(const std::filesystem::path& path);

}  // namespace nde5d::io
