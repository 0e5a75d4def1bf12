#include "nde5d/depth/deproject.hpp"

#include <gtest/gtest.h>

#include "nde5d/core/error.hpp"

namespace nde5d::depth {
namespace {

CameraIntrinsics intrinsics(int w, int h) { return {w, h, 100.0, 100.0, w / 2.0, h / 2.0}; }

DepthImage constant_depth(int w, int h, std::uint16_t value) {
  DepthImage d;
  d.width = w;
  d.height = h;
  d.data.assign(static_cast<size_t>(w * h), value);
  return d;
}

// Colour (u, v) -> (u, v, 7) as bytes, so each point names the pixel it came from.
ColorImage index_colors(int w, int h) {
  ColorImage c{w, h, std::vector<std::uint8_t>(3 * static_cast<size_t>(w * h))};
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const size_t i = 3 * static_cast<size_t>(v * w + u);
      c.rgb[i] = static_cast<std::uint8_t>(u);
      c.rgb[i + 1] = static_cast<std::uint8_t>(v);
      c.rgb[i + 2] = 7;
    }
  return c;
}

TEST(Deproject, PinholeModelAndPose) {
  DepthImage d = constant_depth(4, 2, 0);
  d.at(3, 1) = 2000;  // 2 m
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  const PointCloud c = deproject(d, intrinsics(4, 2), T);
  ASSERT_EQ(c.points.size(), 1u);
  EXPECT_TRUE(c.points[0].isApprox(Eigen::Vector3d(1 + (3 - 2) * 2.0 / 100, 2 + 0.0, 5), 1e-12));
  EXPECT_TRUE(c.colors.empty());
}

TEST(Deproject, ColoursComeFromTheSamePixel) {
  DepthImage d = constant_depth(6, 4, 1000);
  d.at(2, 1) = 0;  // no point, so no colour either
  const PointCloud c = deproject(d, intrinsics(6, 4), Pose::Identity(), index_colors(6, 4));
  ASSERT_EQ(c.points.size(), 23u);
  ASSERT_EQ(c.colors.size(), 23u);
  for (size_t i = 0; i < c.points.size(); ++i) {
    const double u = c.points[i].x() * 100 + 3, v = c.points[i].y() * 100 + 2;
    EXPECT_NEAR(c.colors[i].x() * 255, u, 1e-9);
    EXPECT_NEAR(c.colors[i].y() * 255, v, 1e-9);
    EXPECT_NEAR(c.colors[i].z() * 255, 7, 1e-9);
  }
}

TEST(Deproject, ADecimatedFrameSamplesTheColourAtItsPixelCentre) {
  // A 3 x 2 depth frame (decimated by 2) over a 6 x 4 colour frame: depth
  // pixel (u, v) covers colour pixels 2u..2u+1, its centre at 2u + 1.
  const PointCloud c =
      deproject(constant_depth(3, 2, 1000), intrinsics(3, 2), Pose::Identity(), index_colors(6, 4));
  ASSERT_EQ(c.colors.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    const int u = static_cast<int>(i % 3), v = static_cast<int>(i / 3);
    EXPECT_NEAR(c.colors[i].x() * 255, 2 * u + 1, 1e-9);
    EXPECT_NEAR(c.colors[i].y() * 255, 2 * v + 1, 1e-9);
  }
}

TEST(Deproject, MismatchedSizesAreRefused) {
  EXPECT_THROW((void)deproject(constant_depth(4, 4, 1), intrinsics(4, 3)), InputError);
  ColorImage broken = index_colors(4, 4);
  broken.rgb.pop_back();
  EXPECT_THROW((void)deproject(constant_depth(4, 4, 1), intrinsics(4, 4), Pose::Identity(), broken),
               InputError);
}

}  // namespace
}  // namespace nde5d::depth
