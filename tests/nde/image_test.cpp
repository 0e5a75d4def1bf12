// The normalization map, the colormaps, values carried onto the mesh
// through the footprint, and the files of the image.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/nde/formats.hpp"
#include "nde5d/nde/image.hpp"

namespace {

using namespace nde5d;

TEST(NdeImage, LimitsFollowTheNormalization) {
  std::vector<double> v;
  for (int k = 0; k <= 100; ++k) v.push_back(k);
  v.push_back(std::nan(""));
  nde::Normalization n;
  nde::ValueRange r = nde::value_range(n, v);  // percentiles 1 and 99
  EXPECT_DOUBLE_EQ(r.low, 1);
  EXPECT_DOUBLE_EQ(r.high, 99);
  n.limits = nde::Limits::minmax;
  r = nde::value_range(n, v);
  EXPECT_DOUBLE_EQ(r.low, 0);
  EXPECT_DOUBLE_EQ(r.high, 100);
  n.limits = nde::Limits::fixed;
  n.low = -5;
  n.high = 5;
  r = nde::value_range(n, v);
  EXPECT_DOUBLE_EQ(r.low, -5);
  n.low = 6;
  EXPECT_THROW(n.validate(), OptionError);
}

TEST(NdeImage, ColormapsRunFromEndToEndAndNanIsNoData) {
  nde::Normalization n;
  const nde::ValueRange r{0, 1};
  EXPECT_EQ(nde::colour(n, r, 0.0), (nde::Rgb{68, 1, 84}));  // viridis
  EXPECT_EQ(nde::colour(n, r, 1.0), (nde::Rgb{253, 231, 37}));
  EXPECT_EQ(nde::colour(n, r, 7.0), (nde::Rgb{253, 231, 37}));  // clamped
  EXPECT_EQ(nde::colour(n, r, std::nan("")), n.no_data);
  n.colormap = nde::Colormap::gray;
  EXPECT_EQ(nde::colour(n, r, 0.5), (nde::Rgb{128, 128, 128}));
  n.colormap = nde::Colormap::jet;
  const nde::Rgb low = nde::colour(n, r, 0.0), high = nde::colour(n, r, 1.0);
  EXPECT_GT(low[2], 100);           // blue
  EXPECT_GT(high[0], 100);          // red
  n.colormap = nde::Colormap::tof;  // reversed: near red
  EXPECT_EQ(nde::colour(n, r, 0.0), high);
}

nde::NdeImage two_readings() {
  nde::NdeImage img;
  img.channels = {"amp"};
  for (int k = 0; k < 2; ++k) {
    nde::NdePoint p;
    p.position = Eigen::Vector3d(0.01 * k, 0, 0);
    p.normal = Eigen::Vector3d::UnitZ();
    p.value = 1 + k;
    p.segment = 0;
    img.points.push_back(p);
    img.channel_values.push_back(p.value);
  }
  return img;
}

TEST(NdeImage, VerticesTakeTheMeanOfTheReadingsUnderTheFootprint) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {0.0015, 0, 0}, {0.005, 0, 0}, {0.01, 0.001, 0}};
  m.triangles = {{0, 1, 2}, {1, 3, 2}};
  const std::vector<double> v = nde::values_on_mesh(m, two_readings(), 0.002);
  EXPECT_DOUBLE_EQ(v[0], 1);
  EXPECT_DOUBLE_EQ(v[1], 1);
  EXPECT_TRUE(std::isnan(v[2]));
  EXPECT_DOUBLE_EQ(v[3], 2);
  const std::vector<double> wide = nde::values_on_mesh(m, two_readings(), 0.006);
  EXPECT_DOUBLE_EQ(wide[2], 1.5);
}

TEST(NdeImage, FilesHaveTheirHeadersAndSizes) {
  const nde::NdeImage img = two_readings();
  const nde::Normalization n;
  const std::string ply = nde::nde_points_ply(img, n, {1, 2});
  const size_t end = ply.find("end_header\n") + 11;
  EXPECT_NE(ply.find("property float amp"), std::string::npos);
  EXPECT_NE(ply.find("property double t"), std::string::npos);
  // 6 floats, 3 bytes, a double, value, amp, uncertainty, 2 ints.
  EXPECT_EQ(ply.size() - end, 2u * (6 * 4 + 3 + 8 + 4 + 4 + 4 + 8));
  nde::CScan c;
  c.rows = 2;
  c.cols = 3;
  c.cells = {1, 2, 3, 4, std::nanf(""), 6};
  const std::string npy = nde::cscan_npy(c);
  ASSERT_EQ(npy.substr(0, 6), "\x93NUMPY");
  uint16_t header = 0;
  std::memcpy(&header, npy.data() + 8, 2);
  EXPECT_EQ((10 + header) % 64, 0u);
  EXPECT_NE(npy.find("'shape': (2, 3)"), std::string::npos);
  EXPECT_EQ(npy.size(), 10u + header + 6 * 4);
  const std::string png = nde::cscan_png(c, n, {1, 6});
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(png.size() - 8, 4), "IEND");
}

}  // namespace

namespace {

TEST(NdeImage, TheVolumeCloudPlacesReadingsBelowTheSurfaceAlongTheBeam) {
  nde::NdeImage img = two_readings();
  img.channels = {"amp", "echo_depth"};
  img.channel_values = {1, 0.002, 2, std::nan("")};
  for (nde::NdePoint& p : img.points) p.beam = Eigen::Vector3d(0, 0, -2);  // not unit on purpose
  const std::string ply = nde::nde_volume_ply(img, 1, nde::Normalization{}, {1, 2});
  EXPECT_NE(ply.find("element vertex 1\n"), std::string::npos) << "the NaN depth is left out";
  const size_t body = ply.find("end_header\n") + 11;
  ASSERT_EQ(ply.size() - body, 3 * 4 + 3 + 4 + 4 + 8u);
  float z = 0;
  std::memcpy(&z, ply.data() + body + 8, 4);
  EXPECT_NEAR(z, -0.002f, 1e-7f);
}

// The viewer reads the files back: the same points and colours, and a file
// that is not one (cut short, another PLY, text) is refused by name.
TEST(NdeImage, PointAndMeshFilesReadBack) {
  const nde::NdeImage img = two_readings();
  const nde::Normalization n;
  const std::string ply = nde::nde_points_ply(img, n, {1, 2});
  const nde::NdePointsFile f = nde::read_nde_points_ply(ply, "nde_points.ply");
  ASSERT_EQ(f.positions.size(), 2u);
  EXPECT_FLOAT_EQ(f.positions[1].x(), 0.01f);
  EXPECT_FLOAT_EQ(f.values[1], 2.0f);
  EXPECT_EQ(f.colors[1], nde::colour(n, {1, 2}, 2.0));
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  const std::string mesh = nde::nde_mesh_ply(m, {1.0, std::nan(""), 2.0}, n, {1, 2});
  const nde::NdeMeshFile g = nde::read_nde_mesh_ply(mesh, "nde_mesh.ply");
  ASSERT_EQ(g.triangles.size(), 1u);
  EXPECT_EQ(g.triangles[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_TRUE(std::isnan(g.values[1]));
  EXPECT_EQ(g.colors[1], n.no_data);
  auto refusal = [](const std::function<void()>& read) {
    try {
      read();
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  for (const std::string& bad : {ply.substr(0, ply.size() - 5), std::string("x,y\n1,2\n"), mesh,
                                 ply.substr(0, ply.find("end_header"))})
    EXPECT_NE(refusal([&] { (void)nde::read_nde_points_ply(bad, "p.ply"); }).find("p.ply"),
              std::string::npos);
  EXPECT_NE(refusal([&] {
              (void)nde::read_nde_mesh_ply(mesh.substr(0, mesh.size() - 1), "m.ply");
            }).find("m.ply"),
            std::string::npos);
  std::string bad_index = mesh;
  bad_index[bad_index.size() - 4] = 9;  // the last index: vertex 9 of 3
  EXPECT_NE(refusal([&] { (void)nde::read_nde_mesh_ply(bad_index, "m.ply"); }).find("vertex 9"),
            std::string::npos);
}

}  // namespace
