#include "nde5d/core/mesh.hpp"

#include <gtest/gtest.h>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"

namespace nde5d {
namespace {

TEST(CoreMesh, AngleWeightedNormalsIgnoreHowAFlatRegionIsSplit) {
  // A vertex shared by one big and several thin triangles of the same plane.
  Mesh m = fixtures::plane(1.0, 1.0, 3, 5);
  for (const auto& n : angle_weighted_vertex_normals(m))
    EXPECT_LT((n - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
}

TEST(CoreMesh, SphereNormalsApproachTheRadial) {
  Mesh m = fixtures::icosphere(2.0, 4, {1, 2, 3});
  compute_vertex_normals(m);
  ASSERT_EQ(m.vertex_normals.size(), m.vertices.size());
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3d radial = (m.vertices[i] - Eigen::Vector3d(1, 2, 3)).normalized();
    EXPECT_GT(m.vertex_normals[i].dot(radial), std::cos(0.01)) << i;
  }
}

TEST(CoreMesh, FaceNormalAreaIsTwiceTheAreaAlongTheWinding) {
  const Mesh box = fixtures::box({0, 0, 0}, {1, 2, 3});
  double area = 0.0;
  for (int f = 0; f < static_cast<int>(box.triangles.size()); ++f)
    area += face_normal_area(box, f).norm() / 2;
  EXPECT_NEAR(area, 2 * (1 * 2 + 2 * 3 + 1 * 3), 1e-12);
  const auto [lo, hi] = bounding_box(box);
  EXPECT_EQ(lo, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(hi, Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW(bounding_box(Mesh{}), InputError);
}

TEST(CoreMesh, UnreferencedVertexGetsZeroNormal) {
  Mesh m = fixtures::plane(1.0, 1.0, 1, 1);
  m.vertices.emplace_back(5, 5, 5);
  compute_vertex_normals(m);
  EXPECT_EQ(m.vertex_normals.back(), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace nde5d
