#include <algorithm>
#include <bit>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>

#include "nde5d/core/error.hpp"
#include "nde5d/io/mesh_io.hpp"

namespace nde5d::io {

namespace {

// Appends little-endian binary values to a string.
class PlyBody {
 public:
  explicit PlyBody(std::string& out) : out_(out) {}
  void f32(double d) {
    const auto f = static_cast<float>(d);
    raw(&f, 4);
  }
  void i32(std::int32_t i) { raw(&i, 4); }
  void u8(std::uint8_t b) { out_.push_back(static_cast<char>(b)); }

 private:
  void raw(const void* p, size_t n) {
    const char* c = static_cast<const char*>(p);
    if constexpr (std::endian::native == std::endian::big) {
      for (size_t i = n; i-- > 0;) out_.push_back(c[i]);
    } else {
      out_.append(c, n);
    }
  }
  std::string& out_;
};

std::string header(size_t vertices, bool normals, bool colors, std::optional<size_t> faces) {
  std::string h =
      "ply\nformat binary_little_endian 1.0\ncomment written by nde5d\nelement vertex " +
      std::to_string(vertices) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) h += "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (faces)
    h += "element face " + std::to_string(*faces) + "\nproperty list uchar int vertex_indices\n";
  return h + "end_header\n";
}

}  // namespace

std::string to_ply(const Mesh& mesh) {
  const size_t nv = mesh.vertices.size();
  NDE5D_ASSERT(mesh.vertex_normals.empty() || mesh.vertex_normals.size() == nv);
  const bool normals = !mesh.vertex_normals.empty();
  std::string out = header(nv, normals, false, mesh.triangles.size());
  out.reserve(out.size() + nv * (normals ? 24 : 12) + mesh.triangles.size() * 13);
  PlyBody body(out);
  for (size_t i = 0; i < nv; ++i) {
    for (int k = 0; k < 3; ++k) body.f32(mesh.vertices[i][k]);
    if (normals)
      for (int k = 0; k < 3; ++k) body.f32(mesh.vertex_normals[i][k]);
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    body.u8(3);
    for (int k = 0; k < 3; ++k) body.i32(t[k]);
  }
  return out;
}

void write_face_values_ply(const std::filesystem::path& path, const Mesh& mesh,
                           std::span<const float> face_values, const std::string& value_name,
                           const std::function<Eigen::Vector3d(float)>& colour_of) {
  NDE5D_ASSERT(face_values.size() == mesh.triangles.size());
  const size_t nf = static_cast<size_t>(
      std::count_if(face_values.begin(), face_values.end(), [](float v) { return v >= 0.0F; }));
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw FileError(path.string(), "cannot open for writing");
  // Three vertices of its own per face, so each face keeps its colour in
  // every viewer (most colour by vertex).
  std::string out = header(3 * nf, false, true, nf);
  out.insert(out.find("element face"), "property float " + value_name + "\n");
  // A few MB at a time: a 10M-face region is 630 MB of file.
  constexpr size_t kFlushBytes = size_t{4} << 20;
  const auto flush = [&] {
    file.write(out.data(), static_cast<std::streamsize>(out.size()));
    out.clear();
  };
  PlyBody body(out);
  for (size_t f = 0; f < face_values.size(); ++f) {
    if (face_values[f] < 0.0F) continue;
    const Eigen::Vector3d colour = colour_of(face_values[f]);
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c)
        body.f32(mesh.vertices[static_cast<size_t>(mesh.triangles[f][k])][c]);
      for (int c = 0; c < 3; ++c)
        // NOLINTNEXTLINE(bugprone-incorrect-roundings): clamped >= 0; keeps golden-file rounding
        body.u8(static_cast<std::uint8_t>(std::clamp(colour[c], 0.0, 1.0) * 255.0 + 0.5));
      body.f32(face_values[f]);
    }
    if (out.size() > kFlushBytes) flush();
  }
  for (size_t f = 0; f < nf; ++f) {
    body.u8(3);
    for (int k = 0; k < 3; ++k) body.i32(static_cast<std::int32_t>(3 * f + static_cast<size_t>(k)));
    if (out.size() > kFlushBytes) flush();
  }
  flush();
  if (!file.flush()) throw FileError(path.string(), "write failed");
}

std::string to_ply(const PointCloud& cloud) {
  const size_t n = cloud.points.size();
  NDE5D_ASSERT(cloud.normals.empty() || cloud.normals.size() == n);
  NDE5D_ASSERT(cloud.colors.empty() || cloud.colors.size() == n);
  const bool normals = !cloud.normals.empty(), colors = !cloud.colors.empty();
  std::string out = header(n, normals, colors, std::nullopt);
  out.reserve(out.size() + n * (12 + (normals ? 12 : 0) + (colors ? 3 : 0)));
  PlyBody body(out);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) body.f32(cloud.points[i][k]);
    if (normals)
      for (int k = 0; k < 3; ++k) body.f32(cloud.normals[i][k]);
    if (colors)
      for (int k = 0; k < 3; ++k)
        // NOLINTNEXTLINE(bugprone-incorrect-roundings): clamped >= 0; keeps golden-file rounding
        body.u8(static_cast<std::uint8_t>(std::clamp(cloud.colors[i][k], 0.0, 1.0) * 255.0 + 0.5));
  }
  return out;
}

}  // namespace nde5d::io
