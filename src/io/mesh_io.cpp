#include "nde5d/io/mesh_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <new>
#include <numeric>
#include <string>
#include <system_error>
#include <utility>

#include "atomic_write.hpp"
#include "mesh_readers.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/mesh_repair.hpp"

// Chooses a reader by extension (one file per format: read_ply.cpp, ...),
// checks what it read, converts to metres and runs the repairs.

namespace nde5d::io {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// Throws FileError naming `path` for no triangles, a non-finite vertex or an
/// index out of range (naming the vertex or face).
void check_raw(const std::filesystem::path& path, const RawMesh& raw) {
  const std::string file = path.string();
  if (raw.triangles.empty()) throw FileError(file, "no triangles in the file");
  if (raw.vertices.size() > kMaxIndexable) throw FileError(file, "too many vertices");
  for (size_t i = 0; i < raw.vertices.size(); ++i)
    if (!raw.vertices[i].allFinite())
      throw FileError(file, "vertex " + std::to_string(i) + " has a non-finite coordinate");
  const auto n = static_cast<long long>(raw.vertices.size());
  for (size_t f = 0; f < raw.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const long long idx = raw.triangles[f][k];
      if (idx < 0 || idx >= n)
        throw FileError(file, "face " + std::to_string(f) + " has vertex index " +
                                  std::to_string(idx) + " out of range (the file has " +
                                  std::to_string(n) + " vertices)");
    }
}

/// Scales to metres and runs every repair, counting each in `report`.
Mesh repair(RawMesh raw, double scale, bool keep_face_origins, MeshReport& report,
            const std::filesystem::path& path) {
  report.vertices_in_file = raw.vertices_in_file;
  report.triangles_in_file = raw.triangles.size();
  Mesh mesh;
  mesh.vertices = std::move(raw.vertices);
  mesh.triangles = std::move(raw.triangles);
  if (scale != 1.0)
    for (Eigen::Vector3d& v : mesh.vertices) v *= scale;
  report.vertices_welded = weld_vertices(mesh);
  std::vector<int>* origin = nullptr;
  if (keep_face_origins) {
    report.face_in_file.resize(mesh.triangles.size());
    std::iota(report.face_in_file.begin(), report.face_in_file.end(), 0);
    origin = &report.face_in_file;
  }
  report.degenerate_faces_removed = remove_degenerate_faces(mesh, origin);
  if (mesh.triangles.empty())
    throw FileError(path.string(), "all " + std::to_string(report.triangles_in_file) +
                                       " triangles are degenerate: no triangles left");
  report.duplicate_faces_removed = remove_duplicate_faces(mesh, origin);
  remove_unreferenced_vertices(mesh);
  report.vertices = mesh.vertices.size();
  report.triangles = mesh.triangles.size();
  const OrientReport orient = orient_faces(mesh);
  report.faces_flipped = orient.faces_flipped;
  report.boundary_edges = orient.boundary_edges;
  report.non_manifold_edges = orient.non_manifold_edges;
  report.components = orient.components;
  report.is_closed = orient.is_closed;
  compute_vertex_normals(mesh);
  return mesh;
}

}  // namespace

Mesh read_mesh(const std::filesystem::path& path, const MeshReadOptions& options,
               MeshReport* report) {
  const std::string file = path.string();
  if (!(std::isfinite(options.scale_to_m) && options.scale_to_m > 0.0))
    throw OptionError("scale_to_m",
                      "must be a positive finite number of metres per file unit, got " +
                          std::to_string(options.scale_to_m));
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) throw FileError(file, "no such file");
  if (ec) throw FileError(file, "cannot access: " + ec.message());
  if (std::filesystem::is_directory(status))
    throw FileError(file, "is a directory, not a mesh file");
  if (!std::filesystem::is_regular_file(status)) throw FileError(file, "not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw FileError(file, "cannot read the file size: " + ec.message());
  if (size == 0) throw FileError(file, "file is empty (0 bytes)");

  const std::string ext = lower_extension(path);
  MeshReport local;
  MeshReport& rep = report ? *report : local;
  rep = MeshReport{};
  try {
    RawMesh raw;
    if (ext == ".ply")
      raw = read_ply(path);
    else if (ext == ".off")
      raw = read_off(path);
    else if (ext == ".stl")
      raw = read_stl(path);
    else if (ext == ".obj")
      raw = read_obj(path);
    else
      throw FileError(
          file, (ext.empty() ? std::string("no file extension")
                             : "unsupported mesh format '" + path.extension().string() + "'") +
                    " (expected .ply, .obj, .stl or .off)");
    check_raw(path, raw);
    return repair(std::move(raw), options.scale_to_m, options.keep_face_origins, rep, path);
  } catch (const std::bad_alloc&) {
    throw FileError(file, "out of memory while reading the mesh");
  }
}

void write_mesh_ply(const Mesh& mesh, const std::filesystem::path& path) {
  write_file_atomically(path, to_ply(mesh));
}

}  // namespace nde5d::io
