#include "nde5d/io/mesh_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"

namespace fs = std::filesystem;
using nde5d::Mesh;
using nde5d::io::MeshReadOptions;
using nde5d::io::MeshReport;
using nde5d::io::read_mesh;
using nde5d::io::write_mesh_ply;

namespace {

// ---------------------------------------------------------------------------
// Helpers: a private temp directory, writers for each format, properties.

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = fs::path(::testing::TempDir()) /
            ("nde5d_mesh_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] fs::path operator/(const std::string& name) const { return path_ / name; }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << p;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string ascii_ply(const Mesh& m) {
  std::ostringstream s;
  s.precision(17);
  s << "ply\nformat ascii 1.0\ncomment test\nelement vertex " << m.vertices.size()
    << "\nproperty double x\nproperty double y\nproperty double z\nelement face "
    << m.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : m.vertices) s << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : m.triangles) s << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  return s.str();
}

std::string obj(const Mesh& m) {
  std::ostringstream s;
  s.precision(17);
  s << "# test\no part\n";
  for (const auto& v : m.vertices) s << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : m.triangles)
    s << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  return s.str();
}

std::string off(const Mesh& m) {
  std::ostringstream s;
  s.precision(17);
  s << "OFF\n# comment\n" << m.vertices.size() << ' ' << m.triangles.size() << " 0\n";
  for (const auto& v : m.vertices) s << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : m.triangles) s << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  return s.str();
}

std::string ascii_stl(const Mesh& m) {
  std::ostringstream s;
  s.precision(17);
  s << "solid test\n";
  for (const auto& t : m.triangles) {
    s << "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& v = m.vertices[static_cast<size_t>(t[k])];
      s << "      vertex " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    }
    s << "    endloop\n  endfacet\n";
  }
  s << "endsolid test\n";
  return s.str();
}

std::string binary_stl(const Mesh& m) {
  std::string s(80, ' ');
  s.replace(0, 17, "solid binary test");  // many binary writers start like this
  const auto n = static_cast<std::uint32_t>(m.triangles.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : m.triangles) {
    float rec[12] = {};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c)
        rec[3 + 3 * k + c] = static_cast<float>(m.vertices[static_cast<size_t>(t[k])][c]);
    s.append(reinterpret_cast<const char*>(rec), sizeof rec);
    s.append(2, '\0');
  }
  return s;
}

double signed_volume(const Mesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles)
    v += m.vertices[static_cast<size_t>(t[0])].dot(
             m.vertices[static_cast<size_t>(t[1])].cross(m.vertices[static_cast<size_t>(t[2])])) /
         6.0;
  return v;
}

/// Consistent winding: no directed edge is used twice.
bool consistently_wound(const Mesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      if (++directed[{t[k], t[(k + 1) % 3]}] > 1) return false;
  return true;
}

Mesh flipped(Mesh m, const std::vector<int>& faces) {
  for (int f : faces)
    std::swap(m.triangles[static_cast<size_t>(f)][1], m.triangles[static_cast<size_t>(f)][2]);
  return m;
}

/// Expects read_mesh(path) to throw FileError whose message names the file
/// and contains every one of `words`.
void expect_file_error(const fs::path& path, const std::vector<std::string>& words,
                       const MeshReadOptions& options = {}) {
  try {
    read_mesh(path, options);
    ADD_FAILURE() << "read_mesh(" << path << ") did not throw";
  } catch (const nde5d::FileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.filename().string()), std::string::npos) << what;
    for (const auto& w : words)
      EXPECT_NE(what.find(w), std::string::npos) << "'" << w << "' not in: " << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "read_mesh(" << path << ") threw something other than FileError: " << e.what();
  }
}

std::string random_bytes(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng() & 0xff);
  return s;
}

const Eigen::Vector3d kLo(0, 0, 0), kHi(1, 2, 3);

void expect_clean_box(const Mesh& m, const MeshReport& r) {
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(r.vertices, 8u);
  EXPECT_EQ(r.triangles, 12u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.non_manifold_edges, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_TRUE(r.is_closed);
  EXPECT_TRUE(consistently_wound(m));
  EXPECT_NEAR(signed_volume(m), 6.0, 1e-9);
}

// ---------------------------------------------------------------------------
// Reading each format.

TEST(MeshIoRead, BinaryPlyWrittenByWriteMeshPly) {
  TempDir dir;
  write_mesh_ply(nde5d::fixtures::box(kLo, kHi), dir / "box.ply");
  MeshReport r;
  const Mesh m = read_mesh(dir / "box.ply", {}, &r);
  expect_clean_box(m, r);
  EXPECT_EQ(r.faces_flipped, 0u);
  EXPECT_EQ(r.vertices_welded, 0u);
}

TEST(MeshIoRead, AsciiPly) {
  TempDir dir;
  write_bytes(dir / "box.ply", ascii_ply(nde5d::fixtures::box(kLo, kHi)));
  MeshReport r;
  const Mesh m = read_mesh(dir / "box.ply", {}, &r);
  expect_clean_box(m, r);
  EXPECT_EQ(r.vertices_in_file, 8u);
  EXPECT_EQ(r.triangles_in_file, 12u);
}

TEST(MeshIoRead, BigEndianPlyWithQuads) {
  // A unit square as one quad, big-endian, with an extra per-vertex property.
  std::string s =
      "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty float x\nproperty float "
      "y\nproperty float z\nproperty uchar red\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n";
  auto put_be = [&s](const void* p, size_t n) {
    const char* c = static_cast<const char*>(p);
    for (size_t i = n; i-- > 0;) s.push_back(c[i]);
  };
  const float xy[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (const auto& v : xy) {
    const float z = 0.0f;
    put_be(&v[0], 4);
    put_be(&v[1], 4);
    put_be(&z, 4);
    s.push_back('\x7f');
  }
  s.push_back(4);
  for (std::int32_t i = 0; i < 4; ++i) put_be(&i, 4);
  TempDir dir;
  write_bytes(dir / "quad.ply", s);
  MeshReport r;
  const Mesh m = read_mesh(dir / "quad.ply", {}, &r);
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(r.boundary_edges, 4u);
  double area = 0.0;
  for (size_t f = 0; f < m.triangles.size(); ++f)
    area += 0.5 * nde5d::face_normal_area(m, static_cast<int>(f)).norm();
  EXPECT_NEAR(area, 1.0, 1e-12);
}

TEST(MeshIoRead, Obj) {
  TempDir dir;
  write_bytes(dir / "box.obj", obj(nde5d::fixtures::box(kLo, kHi)));
  MeshReport r;
  const Mesh m = read_mesh(dir / "box.obj", {}, &r);
  expect_clean_box(m, r);
}

TEST(MeshIoRead, ObjPolygonsSlashesAndNegativeIndices) {
  // A quad given as v/vt/vn with relative indices, then a triangle as v//vn.
  TempDir dir;
  write_bytes(dir / "quad.OBJ",
              "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nusemtl x\ns off\n"
              "f -4/1/1 -3/1/1 -2/1/1 -1/1/1\nv 2 0 0\nf 2//1 5//1 3//1\n");
  MeshReport r;
  const Mesh m = read_mesh(dir / "quad.OBJ", {}, &r);
  EXPECT_EQ(r.triangles_in_file, 3u);
  EXPECT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.vertices.size(), 5u);
  EXPECT_TRUE(consistently_wound(m));
  for (const auto& n : m.vertex_normals) EXPECT_NEAR(n.z(), 1.0, 1e-12);
}

TEST(MeshIoRead, Off) {
  TempDir dir;
  write_bytes(dir / "box.off", off(nde5d::fixtures::box(kLo, kHi)));
  MeshReport r;
  const Mesh m = read_mesh(dir / "box.off", {}, &r);
  expect_clean_box(m, r);
}

TEST(MeshIoRead, OffPolygonIsTriangulated) {
  TempDir dir;
  write_bytes(dir / "quad.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const Mesh m = read_mesh(dir / "quad.off");
  EXPECT_EQ(m.triangles.size(), 2u);
  for (const auto& n : m.vertex_normals) EXPECT_NEAR(n.z(), 1.0, 1e-12);
}

TEST(MeshIoRead, BinaryStlSoupIsWelded) {
  TempDir dir;
  write_bytes(dir / "box.stl", binary_stl(nde5d::fixtures::box(kLo, kHi)));
  MeshReport r;
  const Mesh m = read_mesh(dir / "box.stl", {}, &r);
  EXPECT_EQ(r.triangles_in_file, 12u);
  EXPECT_EQ(r.vertices_in_file, 36u);
  EXPECT_EQ(r.vertices_welded, 28u);
  expect_clean_box(m, r);
}

TEST(MeshIoRead, AsciiStlUpperCaseExtension) {
  TempDir dir;
  write_bytes(dir / "BOX.STL", ascii_stl(nde5d::fixtures::box(kLo, kHi)));
  MeshReport r;
  const Mesh m = read_mesh(dir / "BOX.STL", {}, &r);
  EXPECT_EQ(r.vertices_in_file, 36u);
  expect_clean_box(m, r);
}

TEST(MeshIoRead, MillimetresAreScaledToMetres) {
  TempDir dir;
  write_bytes(dir / "box_mm.stl", binary_stl(nde5d::fixtures::box(kLo, 1000.0 * kHi)));
  MeshReadOptions options;
  options.scale_to_m = 1e-3;
  const Mesh m = read_mesh(dir / "box_mm.stl", options);
  const auto [lo, hi] = nde5d::bounding_box(m);
  EXPECT_NEAR(lo.norm(), 0.0, 1e-12);
  EXPECT_NEAR(hi.x(), 1.0, 1e-12);
  EXPECT_NEAR(hi.y(), 2.0, 1e-12);
  EXPECT_NEAR(hi.z(), 3.0, 1e-12);
  EXPECT_NEAR(signed_volume(m), 6.0, 1e-9);
}

TEST(MeshIoRead, BadScaleIsAnOptionError) {
  TempDir dir;
  write_mesh_ply(nde5d::fixtures::box(kLo, kHi), dir / "box.ply");
  MeshReadOptions options;
  options.scale_to_m = 0.0;
  EXPECT_THROW(read_mesh(dir / "box.ply", options), nde5d::OptionError);
}

TEST(MeshIoRead, NormalsAreUnitAndOutward) {
  TempDir dir;
  write_mesh_ply(nde5d::fixtures::icosphere(0.5, 2), dir / "sphere.ply");
  const Mesh m = read_mesh(dir / "sphere.ply");
  ASSERT_EQ(m.vertex_normals.size(), m.vertices.size());
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    EXPECT_NEAR(m.vertex_normals[i].norm(), 1.0, 1e-9);
    EXPECT_GT(m.vertex_normals[i].dot(m.vertices[i].normalized()), 0.99);
  }
}

// ---------------------------------------------------------------------------
// write_mesh_ply.

TEST(MeshIoWrite, RoundTrip) {
  TempDir dir;
  const Mesh sphere = nde5d::fixtures::icosphere(0.25, 3, Eigen::Vector3d(1, -2, 0.5));
  write_mesh_ply(sphere, dir / "sphere.ply");
  MeshReport r;
  const Mesh back = read_mesh(dir / "sphere.ply", {}, &r);
  ASSERT_EQ(back.vertices.size(), sphere.vertices.size());
  ASSERT_EQ(back.triangles.size(), sphere.triangles.size());
  EXPECT_EQ(r.faces_flipped, 0u);
  EXPECT_EQ(r.degenerate_faces_removed + r.duplicate_faces_removed + r.vertices_welded, 0u);
  EXPECT_TRUE(r.is_closed);
  for (size_t i = 0; i < sphere.vertices.size(); ++i)
    EXPECT_LT((back.vertices[i] - sphere.vertices[i]).norm(), 1e-6);  // float precision
  for (size_t f = 0; f < sphere.triangles.size(); ++f)
    EXPECT_EQ(back.triangles[f], sphere.triangles[f]);
  // Normals are written (nx ny nz) and recomputed on reading.
  const std::string bytes = read_bytes(dir / "sphere.ply");
  EXPECT_NE(bytes.find("property float nx"), std::string::npos);
  EXPECT_NE(bytes.find("format binary_little_endian 1.0"), std::string::npos);
}

TEST(MeshIoWrite, WithoutNormalsAndReplacingAFileLeavesNoTemporary) {
  TempDir dir;
  Mesh box = nde5d::fixtures::box(kLo, kHi);
  box.vertex_normals.clear();
  write_bytes(dir / "out.ply", "old contents");
  write_mesh_ply(box, dir / "out.ply");
  const std::string bytes = read_bytes(dir / "out.ply");
  EXPECT_EQ(bytes.find("property float nx"), std::string::npos);
  const std::string header_end = "end_header\n";
  const size_t body = bytes.find(header_end) + header_end.size();
  EXPECT_EQ(bytes.size() - body, 8u * 12u + 12u * 13u);
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1u);
  EXPECT_EQ(read_mesh(dir / "out.ply").triangles.size(), 12u);
}

TEST(MeshIoWrite, MissingDirectoryThrowsFileError) {
  TempDir dir;
  const fs::path target = dir / "no/such/dir/out.ply";
  try {
    write_mesh_ply(nde5d::fixtures::box(kLo, kHi), target);
    ADD_FAILURE() << "no throw";
  } catch (const nde5d::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("out.ply"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(target));
}

// ---------------------------------------------------------------------------
// Repairs.

TEST(MeshIoRepair, DegenerateAndDuplicateFacesAreRemoved) {
  Mesh m = nde5d::fixtures::plane(1.0, 1.0, 2, 2);  // 9 vertices, 8 triangles
  ASSERT_EQ(m.triangles.size(), 8u);
  m.triangles.emplace_back(0, 0, 4);  // repeated index
  m.triangles.emplace_back(0, 1, 2);  // collinear: zero area
  const Eigen::Vector3i t = m.triangles[3];
  m.triangles.emplace_back(t[1], t[2], t[0]);  // same face, rotated
  m.triangles.emplace_back(t[0], t[2], t[1]);  // same face, reversed
  m.vertices.emplace_back(5, 5, 5);            // unreferenced
  TempDir dir;
  write_bytes(dir / "dirty.ply", ascii_ply(m));
  MeshReport r;
  const Mesh clean = read_mesh(dir / "dirty.ply", {}, &r);
  EXPECT_EQ(r.triangles_in_file, 12u);
  EXPECT_EQ(r.vertices_in_file, 10u);
  EXPECT_EQ(r.degenerate_faces_removed, 2u);
  EXPECT_EQ(r.duplicate_faces_removed, 2u);
  EXPECT_EQ(r.triangles, 8u);
  EXPECT_EQ(r.vertices, 9u);
  EXPECT_EQ(clean.triangles.size(), 8u);
  EXPECT_EQ(clean.vertices.size(), 9u);
  EXPECT_EQ(r.boundary_edges, 8u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_FALSE(r.is_closed);
  EXPECT_TRUE(consistently_wound(clean));
}

TEST(MeshIoRepair, InconsistentWindingIsFixedAndOutward) {
  const Mesh bad = flipped(nde5d::fixtures::box(kLo, kHi), {0, 5, 9});
  ASSERT_FALSE(consistently_wound(bad));
  TempDir dir;
  write_bytes(dir / "bad.off", off(bad));
  MeshReport r;
  const Mesh m = read_mesh(dir / "bad.off", {}, &r);
  EXPECT_EQ(r.faces_flipped, 3u);
  EXPECT_TRUE(consistently_wound(m));
  EXPECT_GT(signed_volume(m), 0.0);
  EXPECT_NEAR(signed_volume(m), 6.0, 1e-9);
}

TEST(MeshIoRepair, InwardClosedBoxIsTurnedOutward) {
  const Mesh inward =
      flipped(nde5d::fixtures::box(kLo, kHi), {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  ASSERT_LT(signed_volume(inward), 0.0);
  TempDir dir;
  write_bytes(dir / "inward.stl", binary_stl(inward));
  MeshReport r;
  const Mesh m = read_mesh(dir / "inward.stl", {}, &r);
  EXPECT_EQ(r.faces_flipped, 12u);
  EXPECT_NEAR(signed_volume(m), 6.0, 1e-9);
  // Outward normals: away from the box centre.
  const Eigen::Vector3d centre = 0.5 * (kLo + kHi);
  for (size_t i = 0; i < m.vertices.size(); ++i)
    EXPECT_GT(m.vertex_normals[i].dot(m.vertices[i] - centre), 0.0);
}

TEST(MeshIoRepair, OpenSheetKeepsItsMajorityWinding) {
  const Mesh sheet = nde5d::fixtures::plane(2.0, 1.0, 4, 4);  // 32 triangles, normal +z
  const Mesh bad = flipped(sheet, {1, 6, 7, 20, 31});
  TempDir dir;
  write_bytes(dir / "sheet.obj", obj(bad));
  MeshReport r;
  const Mesh m = read_mesh(dir / "sheet.obj", {}, &r);
  EXPECT_EQ(r.faces_flipped, 5u);
  EXPECT_TRUE(consistently_wound(m));
  EXPECT_FALSE(r.is_closed);
  EXPECT_EQ(r.boundary_edges, 16u);
  EXPECT_EQ(r.components, 1u);
  for (const auto& n : m.vertex_normals) EXPECT_NEAR(n.z(), 1.0, 1e-12);
}

TEST(MeshIoRepair, ComponentsAreOrientedIndependently) {
  const Mesh a = nde5d::fixtures::box(kLo, kHi);
  const Mesh b = flipped(nde5d::fixtures::box(Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(6, 1, 1)),
                         {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  Mesh both = a;
  for (const auto& v : b.vertices) both.vertices.push_back(v);
  for (const auto& t : b.triangles) both.triangles.push_back(t + Eigen::Vector3i::Constant(8));
  TempDir dir;
  write_bytes(dir / "two.ply", ascii_ply(both));
  MeshReport r;
  const Mesh m = read_mesh(dir / "two.ply", {}, &r);
  EXPECT_EQ(r.components, 2u);
  EXPECT_TRUE(r.is_closed);
  EXPECT_EQ(r.faces_flipped, 12u);
  EXPECT_NEAR(signed_volume(m), 7.0, 1e-9);
}

TEST(MeshIoRepair, NonManifoldEdgeIsCounted) {
  // Three triangles on the edge (0,1): a "book" with three pages.
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  TempDir dir;
  write_bytes(dir / "book.off", off(m));
  MeshReport r;
  const Mesh out = read_mesh(dir / "book.off", {}, &r);
  EXPECT_EQ(r.non_manifold_edges, 1u);
  EXPECT_EQ(r.boundary_edges, 6u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_FALSE(r.is_closed);
  EXPECT_EQ(out.triangles.size(), 3u);
}

// ---------------------------------------------------------------------------
// Bad input: each gives a FileError naming the file.

TEST(MeshIoBadInput, NonexistentFile) {
  TempDir dir;
  expect_file_error(dir / "missing.ply", {"no such file"});
}

TEST(MeshIoBadInput, Directory) {
  TempDir dir;
  fs::create_directories(dir / "folder.ply");
  expect_file_error(dir / "folder.ply", {"directory"});
}

TEST(MeshIoBadInput, ZeroBytePly) {
  TempDir dir;
  write_bytes(dir / "empty.ply", "");
  expect_file_error(dir / "empty.ply", {"empty"});
}

TEST(MeshIoBadInput, RandomBytesAsPly) {
  TempDir dir;
  write_bytes(dir / "noise.ply", random_bytes(4096, 1));
  expect_file_error(dir / "noise.ply", {"not a PLY"});
}

TEST(MeshIoBadInput, RandomBytesAsStl) {
  TempDir dir;
  write_bytes(dir / "noise.stl", random_bytes(4096, 2));
  expect_file_error(dir / "noise.stl", {"STL"});
}

TEST(MeshIoBadInput, RandomBytesAsObj) {
  TempDir dir;
  write_bytes(dir / "noise.obj", random_bytes(4096, 3));
  expect_file_error(dir / "noise.obj", {"not an OBJ"});
}

TEST(MeshIoBadInput, RandomBytesAsOff) {
  TempDir dir;
  write_bytes(dir / "noise.off", random_bytes(4096, 4));
  expect_file_error(dir / "noise.off", {"not an OFF"});
}

TEST(MeshIoBadInput, UnsupportedExtension) {
  TempDir dir;
  write_bytes(dir / "mesh.xyz", "0 0 0\n");
  expect_file_error(dir / "mesh.xyz", {"unsupported", ".xyz"});
}

TEST(MeshIoBadInput, PlyTruncatedInVertexBlock) {
  TempDir dir;
  write_mesh_ply(nde5d::fixtures::icosphere(1.0, 2), dir / "full.ply");
  const std::string bytes = read_bytes(dir / "full.ply");
  const size_t body = bytes.find("end_header\n") + 11;
  write_bytes(dir / "cut.ply", bytes.substr(0, body + 100));
  expect_file_error(dir / "cut.ply", {"truncated", "vertex block"});
}

TEST(MeshIoBadInput, PlyTruncatedInFaceBlock) {
  TempDir dir;
  write_mesh_ply(nde5d::fixtures::icosphere(1.0, 2), dir / "full.ply");
  const std::string bytes = read_bytes(dir / "full.ply");
  write_bytes(dir / "cut.ply", bytes.substr(0, bytes.size() - 20));
  expect_file_error(dir / "cut.ply", {"truncated", "face block"});
}

TEST(MeshIoBadInput, AsciiPlyTruncatedInFaceBlock) {
  TempDir dir;
  const std::string full = ascii_ply(nde5d::fixtures::icosphere(1.0, 1));
  // Cut the last face line and a half, keeping plenty of bytes.
  write_bytes(dir / "cut.ply", full.substr(0, full.size() - 15));
  expect_file_error(dir / "cut.ply", {"truncated", "face block"});
}

TEST(MeshIoBadInput, BinaryStlTruncated) {
  TempDir dir;
  const std::string full = binary_stl(nde5d::fixtures::box(kLo, kHi));
  write_bytes(dir / "cut.stl", full.substr(0, full.size() - 30));
  expect_file_error(dir / "cut.stl", {"truncated", "12 triangles"});
}

TEST(MeshIoBadInput, AsciiPlyFaceIndexPastVertexCount) {
  TempDir dir;
  write_bytes(
      dir / "index.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 7\n");
  expect_file_error(dir / "index.ply", {"face 1", "7", "out of range"});
}

TEST(MeshIoBadInput, PlyQuadWithNegativeIndex) {
  // Open3D's ear clipping would index its vertex array with this.
  TempDir dir;
  write_bytes(
      dir / "quad.ply",
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 -5 3\n");
  expect_file_error(dir / "quad.ply", {"face 0", "-5"});
}

TEST(MeshIoBadInput, PlyFaceWithNoCorners) {
  // An empty index list makes Open3D dereference an empty vector.
  TempDir dir;
  write_bytes(
      dir / "empty_face.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0.00 0.00 0.00\n1.00 0.00 0.00\n0.00 1.00 0.00\n3 0 1 2\n0\n");
  expect_file_error(dir / "empty_face.ply", {"face 1", "0 vertices"});
}

TEST(MeshIoBadInput, AsciiPlyNanCoordinate) {
  TempDir dir;
  write_bytes(
      dir / "nan.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n");
  expect_file_error(dir / "nan.ply", {"vertex 1", "non-finite"});
}

TEST(MeshIoBadInput, AsciiStlNanCoordinate) {
  Mesh m = nde5d::fixtures::box(kLo, kHi);
  std::string text = ascii_stl(m);
  // The fourth vertex line written is vertex 3 (facet 1, corner 0).
  size_t pos = 0;
  for (int i = 0; i < 4; ++i) pos = text.find("vertex ", pos) + 7;
  text.replace(pos, text.find('\n', pos) - pos, "0 nan 0");
  TempDir dir;
  write_bytes(dir / "nan.stl", text);
  expect_file_error(dir / "nan.stl", {"vertex 3", "non-finite"});
}

TEST(MeshIoBadInput, BinaryStlInfiniteCoordinate) {
  std::string bytes = binary_stl(nde5d::fixtures::box(kLo, kHi));
  const float inf = std::numeric_limits<float>::infinity();
  std::memcpy(&bytes[84 + 50 * 2 + 12 + 12 * 1 + 4], &inf, 4);  // facet 2, corner 1, y
  TempDir dir;
  write_bytes(dir / "inf.stl", bytes);
  expect_file_error(dir / "inf.stl", {"vertex 7", "non-finite"});
}

TEST(MeshIoBadInput, PlyDeclaringTwoBillionVerticesFailsFast) {
  TempDir dir;
  write_bytes(dir / "huge.ply",
              "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float x\n"
              "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
              "vertex_indices\nend_header\n" +
                  std::string(200, '\0'));
  const auto t0 = std::chrono::steady_clock::now();
  expect_file_error(dir / "huge.ply", {"2000000000", "truncated"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

TEST(MeshIoBadInput, PlyWithoutFacesIsAPointCloud) {
  TempDir dir;
  write_bytes(dir / "cloud.ply",
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
              "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n");
  expect_file_error(dir / "cloud.ply", {"no face element", "point cloud"});
}

TEST(MeshIoBadInput, ObjFaceIndexPastVertexCount) {
  TempDir dir;
  write_bytes(dir / "index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  expect_file_error(dir / "index.obj", {"face 1", "9", "out of range"});
}

TEST(MeshIoBadInput, OffFaceIndexPastVertexCount) {
  TempDir dir;
  write_bytes(dir / "index.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 40\n");
  expect_file_error(dir / "index.off", {"face 0", "40", "out of range"});
}

TEST(MeshIoBadInput, OffDeclaringMoreThanTheFileHolds) {
  TempDir dir;
  write_bytes(dir / "huge.off", "OFF\n4000000000 1 0\n0 0 0\n");
  expect_file_error(dir / "huge.off", {"too many"});
  write_bytes(dir / "short.off", "OFF\n300000000 1 0\n0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n");
  expect_file_error(dir / "short.off", {"truncated"});
}

TEST(MeshIoBadInput, AllFacesDegenerate) {
  TempDir dir;
  write_bytes(dir / "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n");
  expect_file_error(dir / "flat.obj", {"degenerate"});
}

TEST(MeshIoBadInput, ObjWithVerticesOnly) {
  TempDir dir;
  write_bytes(dir / "points.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\n");
  expect_file_error(dir / "points.obj", {"no triangles"});
}

// ---------------------------------------------------------------------------
// The shared data set beside the checkout, when present.

fs::path shared_mesh(const std::string& name) {
  return fs::path(NDE5D_SHARED_DATA_DIR) / "meshes" / "industrial" / name;
}

TEST(MeshIoSharedData, ReachDemoPart) {
  const fs::path p = shared_mesh("reach_demo_part.ply");
  if (!fs::exists(p)) GTEST_SKIP() << p << " not present";
  MeshReport r;
  const Mesh m = read_mesh(p, {}, &r);
  EXPECT_EQ(r.vertices_in_file, 2085u);
  EXPECT_EQ(r.triangles_in_file, 4049u);
  EXPECT_EQ(m.triangles.size(), 4049u - r.degenerate_faces_removed - r.duplicate_faces_removed);
  EXPECT_LE(m.vertices.size(), 2085u);
  EXPECT_GT(m.triangles.size(), 4000u);
  EXPECT_FALSE(r.is_closed);
  EXPECT_GT(r.boundary_edges, 0u);
  EXPECT_TRUE(consistently_wound(m));
  const auto [lo, hi] = nde5d::bounding_box(m);
  EXPECT_NEAR((hi - lo).x(), 1.32, 0.05);  // README: 1.32 x 1.59 x 0.29 m
  EXPECT_NEAR((hi - lo).y(), 1.59, 0.05);
}

TEST(MeshIoSharedData, NoetherRawScanPanel) {
  const fs::path p = shared_mesh("noether_raw_scan_panel.ply");
  if (!fs::exists(p)) GTEST_SKIP() << p << " not present";
  MeshReport r;
  const Mesh m = read_mesh(p, {}, &r);
  EXPECT_EQ(r.vertices_in_file, 29768u);
  EXPECT_EQ(r.triangles_in_file, 56884u);
  EXPECT_EQ(m.triangles.size(), 56884u - r.degenerate_faces_removed - r.duplicate_faces_removed);
  EXPECT_GT(m.triangles.size(), 50000u);
  EXPECT_GT(r.boundary_edges, 1000u);  // ragged borders and a hole
  EXPECT_FALSE(r.is_closed);
  EXPECT_EQ(m.vertex_normals.size(), m.vertices.size());
}

TEST(MeshIoSharedData, TurbineBladeStlIsWelded) {
  const fs::path p = shared_mesh("turbine_blade_viewpointgen.stl");
  if (!fs::exists(p)) GTEST_SKIP() << p << " not present";
  MeshReadOptions mm;
  mm.scale_to_m = 1e-3;
  MeshReport r;
  const Mesh m = read_mesh(p, mm, &r);
  EXPECT_EQ(r.triangles_in_file, 16614u);
  EXPECT_EQ(r.vertices_in_file, 3u * 16614u);
  EXPECT_LT(m.vertices.size(), 3u * 16614u / 4u);  // a closed mesh has about tris / 2
  EXPECT_LE(r.vertices_welded + m.vertices.size(), 3u * 16614u);
  EXPECT_TRUE(consistently_wound(m));
  const auto [lo, hi] = nde5d::bounding_box(m);
  EXPECT_NEAR((hi - lo).z(), 0.1208, 0.002);  // README: 57.5 x 47.6 x 120.8 mm
  if (r.is_closed) {
    EXPECT_GT(signed_volume(m), 0.0);
  }
}

}  // namespace
