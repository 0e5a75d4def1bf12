#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "fixtures/shapes.hpp"
#include "nde5d/io/mesh_io.hpp"

namespace nde5d::io {
namespace {

TEST(PlyWriter, MeshBytesReadBackThroughTheValidatingReader) {
  const Mesh box = fixtures::box({0, 0, 0}, {1, 2, 3});
  const std::filesystem::path path =
      std::filesystem::path(::testing::TempDir()) / "ply_writer_box.ply";
  std::ofstream(path, std::ios::binary) << to_ply(box);
  MeshReport report;
  const Mesh back = read_mesh(path, {}, &report);
  EXPECT_EQ(back.triangles.size(), 12u);
  EXPECT_TRUE(report.is_closed);
  EXPECT_EQ(report.faces_flipped, 0u);
}

TEST(PlyWriter, CloudHasPointsNormalsAndColours) {
  PointCloud c;
  c.points = {{1, 2, 3}, {4, 5, 6}};
  c.normals = {{0, 0, 1}, {1, 0, 0}};
  c.colors = {{1, 0, 0}, {0, 0.5, 2.0}};
  const std::string bytes = to_ply(c);
  const size_t body = bytes.find("end_header\n") + 11;
  ASSERT_NE(bytes.find("element vertex 2"), std::string::npos);
  ASSERT_NE(bytes.find("property uchar red"), std::string::npos);
  EXPECT_EQ(bytes.find("element face"), std::string::npos);
  ASSERT_EQ(bytes.size() - body, 2u * (12 + 12 + 3));
  float x = 0;
  std::memcpy(&x, bytes.data() + body + 27, 4);  // the second point's x
  EXPECT_FLOAT_EQ(x, 4.0f);
  EXPECT_EQ(static_cast<unsigned char>(bytes[body + 27 + 24 + 1]), 128);  // 0.5 -> 128
  EXPECT_EQ(static_cast<unsigned char>(bytes[body + 27 + 24 + 2]), 255);  // clamped
}

}  // namespace
}  // namespace nde5d::io
