// The jump-edge filter drops the veil of flying pixels at a silhouette and
// keeps the object's edge and steep but visible surfaces.

#include "nde5d/depth/jump_edges.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nde5d/core/error.hpp"

namespace nde5d::depth {
namespace {

const CameraIntrinsics kK{64, 48, 424.2, 424.2, 31.5, 23.5};

DepthImage blank() {
  DepthImage img;
  img.width = kK.width;
  img.height = kK.height;
  img.data.assign(static_cast<size_t>(img.width * img.height), 0);
  return img;
}

std::uint16_t mm(double m) { return static_cast<std::uint16_t>(std::lround(m * 1000)); }

// Foreground at 0.5 m for u < 30, background at 1.0 m for u > 31, and two
// columns of flying pixels between them.
TEST(JumpEdges, DropsTheVeilAndTheBackgroundBehindTheEdgeKeepsTheObject) {
  DepthImage img = blank();
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u)
      img.at(u, v) = mm(u < 30 ? 0.5 : u == 30 ? 0.62 : u == 31 ? 0.85 : 1.0);
  const DepthImage out = remove_jump_edges(img, kK, {});
  for (int v = 0; v < img.height; ++v) {
    EXPECT_EQ(out.at(29, v), mm(0.5)) << "the object's edge stays";
    EXPECT_EQ(out.at(30, v), 0) << "flying";
    EXPECT_EQ(out.at(31, v), 0) << "flying";
    EXPECT_EQ(out.at(32, v), 0) << "background just behind the veil";
    EXPECT_EQ(out.at(33, v), mm(1.0));
    EXPECT_EQ(out.at(0, v), mm(0.5));
  }
}

// A plane seen at 75 deg of incidence, 1 m away, with D435 noise: a surface
// the camera does see, so nearly all of it is kept.
TEST(JumpEdges, KeepsASteepNoisySurface) {
  DepthImage img = blank();
  std::mt19937 rng(3);
  const double sigma = 1.0 * 1.0 * 0.08 / (kK.fx * 0.05);
  std::normal_distribution<double> noise(0.0, sigma);
  const double slope = std::tan(75 * M_PI / 180);  // dz per unit of x
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      // z = 1 + slope x with x = (u - cx) z / fx: solve for z.
      const double a = (u - kK.cx) / kK.fx;
      img.at(u, v) = mm(1.0 / (1.0 - slope * a) + noise(rng));
    }
  const DepthImage out = remove_jump_edges(img, kK, {});
  int dropped = 0;
  for (size_t i = 0; i < out.data.size(); ++i) dropped += out.data[i] == 0 ? 1 : 0;
  EXPECT_LT(dropped, static_cast<int>(out.data.size() / 100));
}

TEST(JumpEdges, DisabledIsIdentityAndMismatchedIntrinsicsAreRefused) {
  DepthImage img = blank();
  img.at(3, 3) = mm(0.5);
  img.at(4, 3) = mm(0.9);
  JumpEdgeOptions off;
  off.enabled = false;
  EXPECT_EQ(remove_jump_edges(img, kK, off).data, img.data);
  CameraIntrinsics wrong = kK;
  wrong.width = 10;
  EXPECT_THROW(remove_jump_edges(img, wrong, {}), InputError);
}

}  // namespace
}  // namespace nde5d::depth
