#include "nde5d/depth/virtual_camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <utility>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"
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

TEST(VirtualCamera, FlyingPixelsMixDepthsAtTheSilhouetteOnly) {
  // A 10 cm step: a box top 0.7 m from a camera over a table 0.8 m away. Seen
  // from straight above the box, its walls face away: each pixel is either.
  // (Its edges miss the pixel rays: a ray grazing a wall would see it.)
  Mesh step = fixtures::plane(4.0, 4.0, 4, 4);
  fixtures::append(step, fixtures::box({-0.1037, -0.1037, 0.0}, {0.1037, 0.1037, 0.1}));
  const raycast::Scene scene(step);
  CameraModel cam = d435_848x480();
  cam.is_noisy = false;
  const DepthImage clean = render_depth(scene, step, cam, looking_down(0.8), 5);
  cam.flying_pixel_rate = 1.0;
  const DepthImage flying = render_depth(scene, step, cam, looking_down(0.8), 5);
  const auto is_edge = [&](int u, int v) {
    for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int un = u + du, vn = v + dv;
      if (un >= 0 && vn >= 0 && un < clean.width && vn < clean.height &&
          clean.at(un, vn) != clean.at(u, v))
        return true;
    }
    return false;
  };
  int edges = 0, moved = 0;
  for (int v = 0; v < clean.height; ++v)
    for (int u = 0; u < clean.width; ++u) {
      // Rate 0, the default: no depth but the two surfaces'.
      ASSERT_TRUE(clean.at(u, v) == 700 || clean.at(u, v) == 800) << u << ", " << v;
      const bool edge = is_edge(u, v);
      edges += edge ? 1 : 0;
      const std::uint16_t d = flying.at(u, v);
      if (d == clean.at(u, v)) continue;
      ++moved;
      EXPECT_TRUE(edge) << "a flying pixel off the silhouette at " << u << ", " << v;
      EXPECT_GE(d, 700);  // between the two surfaces
      EXPECT_LE(d, 800);
    }
  // The box's outline is about 4 x 126 pixels long, with a pixel on each side.
  EXPECT_GT(edges, 700);
  // Every edge pixel flies; about 1 % lands within 0.5 mm of where it was.
  EXPECT_GE(moved, edges * 97 / 100);
  cam.flying_pixel_rate = 0.5;
  int half = 0;
  const DepthImage some = render_depth(scene, step, cam, looking_down(0.8), 5);
  for (size_t i = 0; i < some.data.size(); ++i) half += some.data[i] != clean.data[i] ? 1 : 0;
  EXPECT_NEAR(half, edges / 2, edges / 10);
  cam.flying_pixel_rate = 1.5;
  EXPECT_THROW((void)render_depth(scene, step, cam, looking_down(0.8), 5), InputError);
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
