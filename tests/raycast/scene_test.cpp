#include "nde5d/raycast/scene.hpp"

#include <gtest/gtest.h>

#include <random>

#include "fixtures/shapes.hpp"

namespace nde5d::raycast {
namespace {

TEST(RaycastScene, HitsPlaneAtExpectedDistanceAndBarycentrics) {
  const Mesh plane = fixtures::plane(2.0, 2.0, 4, 4);
  const Scene scene(plane);
  EXPECT_EQ(scene.triangle_count(), 32u);
  Ray ray{{0.3, -0.2, 1.5}, {0, 0, -1}, 10.0};
  Hit hit = scene.intersect(ray);
  ASSERT_TRUE(hit.is_hit());
  EXPECT_NEAR(hit.t, 1.5, 1e-6);
  refine_hit(plane, ray, hit);
  const Eigen::Vector3i& t = plane.triangles[static_cast<size_t>(hit.face)];
  const Eigen::Vector3d p = (1 - hit.u - hit.v) * plane.vertices[static_cast<size_t>(t[0])] +
                            hit.u * plane.vertices[static_cast<size_t>(t[1])] +
                            hit.v * plane.vertices[static_cast<size_t>(t[2])];
  EXPECT_LT((p - Eigen::Vector3d(0.3, -0.2, 0.0)).norm(), 1e-12);
  EXPECT_NEAR(hit.t, 1.5, 1e-12);
}

TEST(RaycastScene, RespectsMaxDistanceAndMisses) {
  const Scene scene(fixtures::plane(2.0, 2.0, 1, 1));
  EXPECT_FALSE(scene.intersect({{0, 0, 1.5}, {0, 0, -1}, 1.4}).is_hit());
  EXPECT_FALSE(scene.intersect({{5, 0, 1.5}, {0, 0, -1}, 10}).is_hit());
  EXPECT_FALSE(scene.intersect({{0, 0, 1.5}, {0, 0, 1}, 10}).is_hit());
}

TEST(RaycastScene, GridAndBatchAgreeWithSingleRays) {
  const Mesh sphere = fixtures::icosphere(1.0, 4);
  const Scene scene(sphere);
  RayGrid grid;
  grid.rows = 37;  // not a multiple of the 4 x 4 tile
  grid.cols = 23;
  grid.corner = {-1.1, -1.1, 3.0};
  grid.step_row = {2.2 / (grid.rows - 1), 0, 0};
  grid.step_col = {0, 2.2 / (grid.cols - 1), 0};
  grid.direction = {0, 0, -1};
  grid.t_max = 10.0;
  std::vector<Hit> grid_hits(static_cast<size_t>(grid.rows * grid.cols));
  scene.intersect_grid(grid, grid_hits);

  std::vector<Ray> rays;
  for (int r = 0; r < grid.rows; ++r)
    for (int c = 0; c < grid.cols; ++c)
      rays.push_back({grid.corner + r * grid.step_row + c * grid.step_col, grid.direction, 10.0});
  std::vector<Hit> batch_hits(rays.size());
  scene.intersect(rays, batch_hits);

  int hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const Hit single = scene.intersect(rays[i]);
    // Faces may differ where a ray meets a shared edge; the distance may not.
    EXPECT_EQ(single.is_hit(), grid_hits[i].is_hit()) << i;
    EXPECT_EQ(single.is_hit(), batch_hits[i].is_hit()) << i;
    if (single.is_hit()) {
      ++hits;
      EXPECT_FLOAT_EQ(static_cast<float>(single.t), static_cast<float>(grid_hits[i].t));
      EXPECT_FLOAT_EQ(static_cast<float>(single.t), static_cast<float>(batch_hits[i].t));
      // The first hit from above is on the upper hemisphere.
      const Eigen::Vector3d p = rays[i].origin + single.t * rays[i].direction;
      EXPECT_GT(p.z(), -1e-6);
      EXPECT_NEAR(p.norm(), 1.0, 2e-3);  // chord error of a level-4 icosphere
    }
  }
  // Rays inside the unit disc hit (the icosphere's silhouette is within 2 mm of it).
  int inside = 0;
  for (const Ray& r : rays) inside += r.origin.head<2>().norm() < 1.0 ? 1 : 0;
  EXPECT_NEAR(hits, inside, 3);
  EXPECT_GT(hits, 400);
}

TEST(RaycastScene, OcclusionOfSegments) {
  const Scene scene(fixtures::box({0, 0, 0}, {1, 1, 1}));
  EXPECT_TRUE(scene.occluded({0.5, 0.5, -1}, {0.5, 0.5, 2}));
  EXPECT_FALSE(scene.occluded({-1, 0.5, 2}, {2, 0.5, 2}));
  // A segment that ends on the surface does not count the contact.
  EXPECT_FALSE(scene.occluded({0.5, 0.5, 2}, {0.5, 0.5, 1.0}, 1e-6));
  EXPECT_TRUE(scene.occluded({0.5, 0.5, 2}, {0.5, 0.5, 0.9}));
}

TEST(RaycastScene, ClosestPointMatchesBruteForce) {
  const Mesh sphere = fixtures::icosphere(0.5, 3, {0.1, 0.2, 0.3});
  const Scene scene(sphere);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double best = kInfinity;
    for (const auto& t : sphere.triangles) {
      const Eigen::Vector3d q = closest_point_on_triangle(
          p, sphere.vertices[static_cast<size_t>(t[0])], sphere.vertices[static_cast<size_t>(t[1])],
          sphere.vertices[static_cast<size_t>(t[2])]);
      best = std::min(best, (q - p).norm());
    }
    const ClosestPoint cp = scene.closest_point(p);
    ASSERT_GE(cp.face, 0);
    EXPECT_NEAR(cp.distance, best, 1e-6) << k;
    EXPECT_NEAR((cp.point - p).norm(), cp.distance, 1e-12);
  }
  // Nothing within a small radius far from the surface.
  EXPECT_EQ(scene.closest_point({5, 5, 5}, 0.1).face, -1);
}

TEST(RaycastScene, ClosestPointOnTriangleRegions) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_LT((closest_point_on_triangle({-1, -1, 1}, a, b, c) - a).norm(), 1e-15);
  EXPECT_LT((closest_point_on_triangle({2, -0.1, 0}, a, b, c) - b).norm(), 1e-15);
  EXPECT_LT((closest_point_on_triangle({0.5, -1, 0}, a, b, c) - Eigen::Vector3d(0.5, 0, 0)).norm(),
            1e-15);
  EXPECT_LT((closest_point_on_triangle({1, 1, 0}, a, b, c) - Eigen::Vector3d(0.5, 0.5, 0)).norm(),
            1e-15);
  EXPECT_LT(
      (closest_point_on_triangle({0.2, 0.3, 4}, a, b, c) - Eigen::Vector3d(0.2, 0.3, 0)).norm(),
      1e-15);
}

TEST(RaycastScene, EmptyMeshNeverHits) {
  const Scene scene(Mesh{});
  EXPECT_FALSE(scene.intersect({{0, 0, 1}, {0, 0, -1}, 10}).is_hit());
  EXPECT_EQ(scene.closest_point({0, 0, 0}).face, -1);
}

}  // namespace
}  // namespace nde5d::raycast
