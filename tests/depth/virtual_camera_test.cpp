#include "nde5d/depth/virtual_camera.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fixtures/shapes.hpp"
#include "nde5d/depth/deproject.hpp"

namespace nde5d::depth {
namespace {

// A camera at height h above the world origin looking straight down (-z).
Pose looking_down(double h) {
  Pose T = Pose::Identity();
  T.linear().col(0) = Eigen::Vector3d::UnitX();
  T.linear().col(1) = -Eigen::Vector3d::UnitY();
  T.linear().col(2) = -Eigen::Vector3d::UnitZ();
  T.translation() = Eigen::Vector3d(0, 0, h);
  return T;
}

TEST(VirtualCamera, NoiselessPlaneRoundTripsThroughDeprojection) {
  const Mesh plane = fixtures::plane(4.0, 4.0, 4, 4);
  const raycast::Scene scene(plane);
  CameraModel cam = d435_848x480();
  cam.is_noisy = false;
  const Pose T = looking_down(0.8);
  const DepthImage img = render_depth(scene, plane, cam, T, 1);
  ASSERT_EQ(img.width, 848);
  ASSERT_EQ(img.height, 480);
  int valid = 0;
  for (std::uint16_t d : img.data) {
    if (d == 0) continue;
    ++valid;
    EXPECT_EQ(d, 800);  // the plane is square to the optical axis: z = 0.8 m everywhere
  }
  EXPECT_EQ(valid, 848 * 480);
  const PointCloud cloud = deproject(img, cam.intrinsics, T);
  ASSERT_EQ(cloud.points.size(), static_cast<size_t>(valid));
  for (const auto& p : cloud.points) EXPECT_NEAR(p.z(), 0.0, 1e-9);
  // The image's corners land where the pinhole model says.
  const Eigen::Vector3d first = cloud.points.front();
  EXPECT_NEAR(first.x(), (0 - 423.4) * 0.8 / 424.2, 1e-12);
}

TEST(VirtualCamera, NoiseGrowsWithTheSquareOfDistance) {
  const Mesh plane = fixtures::plane(6.0, 6.0, 2, 2);
  const raycast::Scene scene(plane);
  const CameraModel cam = d435_848x480();
  for (const double z : {0.6, 1.2}) {
    const DepthImage img = render_depth(scene, plane, cam, looking_down(z), 7);
    double sum = 0, sum2 = 0;
    int n = 0;
    for (std::uint16_t d : img.data) {
      if (d == 0) continue;
      const double e = d / 1000.0 - z;
      sum += e;
      sum2 += e * e;
      ++n;
    }
    const double rms = std::sqrt(sum2 / n - (sum / n) * (sum / n));
    const double expected = z * z * cam.subpixel / (cam.intrinsics.fx * cam.baseline_m);
    // 0.6 m: ~1.36 mm (the "about 1.4 mm"), plus 1 mm quantisation (0.29 mm RMS).
    EXPECT_NEAR(rms, std::hypot(expected, 0.001 / std::sqrt(12.0)), 0.1 * expected) << z;
    EXPECT_NEAR(sum / n, 0.0, 2e-4) << z;
  }
}

TEST(VirtualCamera, HolesAtGrazingAnglesAndBeyondRange) {
  const Mesh plane = fixtures::plane(20.0, 20.0, 2, 2);
  const raycast::Scene scene(plane);
  CameraModel cam = d435_848x480();
  cam.is_noisy = false;
  // Looking along the plane from just above it: the far field is edge-on.
  Pose T = Pose::Identity();
  const Eigen::Vector3d forward = Eigen::Vector3d(1, 0, -0.15).normalized();
  const Eigen::Vector3d down = (-Eigen::Vector3d::UnitZ() + 0.15 * forward).normalized();
  T.linear().col(2) = forward;
  T.linear().col(1) = (down - down.dot(forward) * forward).normalized();
  T.linear().col(0) = T.linear().col(1).cross(forward);
  T.translation() = Eigen::Vector3d(-9, 0, 0.3);
  const DepthImage img = render_depth(scene, plane, cam, T, 1);
  const PointCloud cloud = deproject(img, cam.intrinsics, T);
  ASSERT_FALSE(cloud.points.empty());
  // The upper image looks over the horizon or meets the plane edge-on: holes.
  EXPECT_LT(cloud.points.size(), 848u * 480u * 9 / 10);
  for (const auto& p : cloud.points) {
    // Seen points are those whose ray meets the plane steeper than 90° - 80.2°.
    const Eigen::Vector3d ray = (p - T.translation()).normalized();
    EXPECT_GE(std::abs(ray.z()), std::cos(cam.max_incidence_rad) - 1e-3);
  }
  cam.max_range_m = 0.5;
  const DepthImage near = render_depth(scene, plane, cam, looking_down(0.8), 1);
  for (std::uint16_t d : near.data) EXPECT_EQ(d, 0);
}

TEST(VirtualCamera, DeterministicForASeed) {
  const Mesh ball = fixtures::icosphere(0.2, 4, {0, 0, 0});
  const raycast::Scene scene(ball);
  const CameraModel cam = d435_848x480();
  const Pose T = ellipsoid_views({0, 0, 0}, {0.7, 0.7, 0.7}, 4, 0.5)[1];
  const DepthImage a = render_depth(scene, ball, cam, T, 3);
  const DepthImage b = render_depth(scene, ball, cam, T, 3);
  const DepthImage c = render_depth(scene, ball, cam, T, 4);
  EXPECT_EQ(a.data, b.data);
  EXPECT_NE(a.data, c.data);
  // Every sensed point lies on the ball within a few noise sigmas (0.5 m: ~1 mm).
  for (const auto& p : deproject(a, cam.intrinsics, T).points) EXPECT_NEAR(p.norm(), 0.2, 0.008);
}

TEST(VirtualCamera, EllipsoidViewsLookAtTheCentre) {
  const Eigen::Vector3d centre(1, 2, 0.1);
  const auto views = ellipsoid_views(centre, {0.8, 0.6, 0.5}, 6, 0.6);
  ASSERT_EQ(views.size(), 6u);
  for (const Pose& T : views) {
    const Eigen::Matrix3d R = T.linear();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_LT((R.col(2) - (centre - T.translation()).normalized()).norm(), 1e-12);
    EXPECT_LT(R.col(1).z(), 0.0);  // image "down" points down in the world
    EXPECT_GT(T.translation().z(), centre.z());
  }
}

}  // namespace
}  // namespace nde5d::depth
