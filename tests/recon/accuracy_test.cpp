#include "nde5d/recon/accuracy.hpp"

#include <gtest/gtest.h>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"

namespace nde5d::recon {
namespace {

TEST(ReconAccuracy, ShiftedPlaneMeasuresTheShiftBothWays) {
  const Mesh truth = fixtures::plane(1.0, 1.0, 4, 4);
  Mesh shifted = truth;
  for (auto& v : shifted.vertices) v.z() += 0.002;
  const Accuracy a = compare(shifted, truth, 2000, 0.001);
  EXPECT_NEAR(a.accuracy.mean_m, 0.002, 1e-9);
  EXPECT_NEAR(a.completeness.p95_m, 0.002, 1e-9);
  EXPECT_NEAR(a.hausdorff_m, 0.002, 1e-9);
  EXPECT_NEAR(a.chamfer_m, 0.002, 1e-9);
  EXPECT_DOUBLE_EQ(a.area_fraction_far, 1.0);
}

TEST(ReconAccuracy, MissingHalfShowsInCompletenessOnly) {
  const Mesh truth = fixtures::plane(1.0, 1.0, 10, 10);
  Mesh half;
  half.vertices = truth.vertices;
  for (const auto& t : truth.triangles)
    if (truth.vertices[static_cast<size_t>(t[0])].x() < -1e-9 ||
        truth.vertices[static_cast<size_t>(t[1])].x() < -1e-9 ||
        truth.vertices[static_cast<size_t>(t[2])].x() < -1e-9)
      half.triangles.push_back(t);
  const Accuracy a = compare(half, truth, 4000, 0.001);
  EXPECT_LT(a.accuracy.max_m, 1e-9);             // all it has is right
  EXPECT_NEAR(a.completeness.max_m, 0.5, 0.02);  // the far edge of the missing half
  EXPECT_GT(a.completeness.mean_m, 0.1);
  EXPECT_EQ(a.area_fraction_far, 0.0);
}

TEST(ReconAccuracy, SamplesLieOnTheSurface) {
  const Mesh ball = fixtures::icosphere(0.3, 3);
  const auto pts = sample_surface(ball, 500, 9);
  ASSERT_EQ(pts.size(), 500u);
  EXPECT_LT(distances_to(pts, ball).max_m, 1e-6);  // the scene stores vertices as float
  EXPECT_THROW(sample_surface(Mesh{}, 10, 1), InputError);
  EXPECT_THROW(compare(ball, ball, 0, 0.1), InputError);
}

}  // namespace
}  // namespace nde5d::recon
