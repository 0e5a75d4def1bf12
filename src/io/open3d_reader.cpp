#include <exception>
#include <new>
#include <string>
#include <utility>

#include "mesh_readers.hpp"
#include "nde5d/core/error.hpp"
#include "quiet_open3d.hpp"

#include <open3d/geometry/TriangleMesh.h>
#include <open3d/io/TriangleMeshIO.h>

namespace nde5d::io {

RawMesh read_with_open3d(const std::filesystem::path& path, Open3DFormat format) {
  open3d::geometry::TriangleMesh o3d;
  bool ok = false;
  try {
    QuietOpen3D quiet;
    open3d::io::ReadTriangleMeshOptions options;
    options.print_progress = false;
    ok = format == Open3DFormat::Ply
             ? open3d::io::ReadTriangleMeshFromPLY(path.string(), o3d, options)
             : open3d::io::ReadTriangleMeshFromOFF(path.string(), o3d, options);
  } catch (const std::bad_alloc&) {
    throw FileError(path.string(), "out of memory while reading the mesh");
  } catch (const std::exception& e) {
    throw FileError(path.string(), std::string("cannot be parsed: ") + e.what());
  }
  if (!ok) throw FileError(path.string(), "cannot be parsed (malformed file)");
  RawMesh raw;
  raw.vertices = std::move(o3d.vertices_);
  raw.triangles = std::move(o3d.triangles_);
  raw.vertices_in_file = raw.vertices.size();
  return raw;
}

}  // namespace nde5d::io
