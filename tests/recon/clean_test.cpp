#include "nde5d/recon/clean.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <string>

#include "nde5d/core/error.hpp"

namespace nde5d::recon {
namespace {

// A robot cell seen from above: a 1 m x 1 m table at z = 0, a box-shaped vice
// at one side, the part (a sphere cap 0.3 m wide whose rim is 5 cm above the
// table) in the middle, and a few points floating far above everything. Each
// point's color is its class, its normal the true surface normal.
const Eigen::Vector3d kTable{1, 0, 0};
const Eigen::Vector3d kVice{0, 1, 0};
const Eigen::Vector3d kPart{0, 0, 1};
const Eigen::Vector3d kOutlier{1, 1, 0};

constexpr int kTablePoints = 20000;
constexpr int kVicePoints = 2000;
constexpr int kPartPoints = 3000;
constexpr int kOutliers = 20;

constexpr double kNoise = 0.001;
const Eigen::Vector3d kViceLo{0.30, -0.10, 0.0};
const Eigen::Vector3d kViceHi{0.45, 0.10, 0.10};
constexpr double kCapRadius = 0.25;  // sphere radius; the cap's rim has radius 0.15
const Eigen::Vector3d kCapCentre{0.0, 0.0, 0.05 - 0.20};  // rim at z = 0.05, apex at 0.10

void add(PointCloud& c, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
         const Eigen::Vector3d& color) {
  c.points.push_back(p);
  c.normals.push_back(n);
  c.colors.push_back(color);
}

void add_table(PointCloud& c, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> noise(0.0, kNoise);
  for (int i = 0; i < kTablePoints; ++i)
    add(c, {u(rng), u(rng), noise(rng)}, Eigen::Vector3d::UnitZ(), kTable);
}

// The top and the four sides of the box, sampled uniformly by area.
void add_vice(PointCloud& c, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, kNoise);
  const Eigen::Vector3d size = kViceHi - kViceLo;
  const std::array<double, 5> area = {size.x() * size.y(), size.y() * size.z(), size.y() * size.z(),
                                      size.x() * size.z(), size.x() * size.z()};
  std::discrete_distribution<int> face(area.begin(), area.end());
  for (int i = 0; i < kVicePoints; ++i) {
    Eigen::Vector3d p = kViceLo + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(size);
    Eigen::Vector3d n;
    switch (face(rng)) {
      case 0:
        p.z() = kViceHi.z(), n = Eigen::Vector3d::UnitZ();
        break;
      case 1:
        p.x() = kViceLo.x(), n = -Eigen::Vector3d::UnitX();
        break;
      case 2:
        p.x() = kViceHi.x(), n = Eigen::Vector3d::UnitX();
        break;
      case 3:
        p.y() = kViceLo.y(), n = -Eigen::Vector3d::UnitY();
        break;
      default:
        p.y() = kViceHi.y(), n = Eigen::Vector3d::UnitY();
        break;
    }
    add(c, p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)), n, kVice);
  }
}

// Uniform on the cap: on a sphere, area is uniform in the height (Archimedes).
void add_part(PointCloud& c, std::mt19937& rng) {
  std::uniform_real_distribution<double> cos_polar(0.8, 1.0);  // 0.8 = 0.20 / 0.25
  std::uniform_real_distribution<double> azimuth(0.0, 2 * std::numbers::pi);
  std::normal_distribution<double> noise(0.0, kNoise);
  for (int i = 0; i < kPartPoints; ++i) {
    const double z = cos_polar(rng), r = std::sqrt(1 - z * z), a = azimuth(rng);
    const Eigen::Vector3d n(r * std::cos(a), r * std::sin(a), z);
    add(c, kCapCentre + kCapRadius * n + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)), n,
        kPart);
  }
}

// Far above everything (the part's apex is at z = 0.1).
void add_outliers(PointCloud& c, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5), z(0.3, 0.8);
  for (int i = 0; i < kOutliers; ++i)
    add(c, {u(rng), u(rng), z(rng)}, Eigen::Vector3d::UnitZ(), kOutlier);
}

PointCloud scene() {
  std::mt19937 rng(7);
  PointCloud c;
  add_table(c, rng);
  add_vice(c, rng);
  add_part(c, rng);
  add_outliers(c, rng);
  return c;
}

// The cell without the part, captured again: the same surfaces, other samples.
PointCloud empty_scene() {
  std::mt19937 rng(1234);
  PointCloud c;
  add_table(c, rng);
  add_vice(c, rng);
  return c;
}

int count(const PointCloud& c, const Eigen::Vector3d& cls) {
  int n = 0;
  for (const Eigen::Vector3d& color : c.colors) n += color == cls ? 1 : 0;
  return n;
}

// Every output point is an input point, and carries that point's normal and
// color: nothing was shuffled between the arrays.
void expect_aligned_subset(const PointCloud& in, const PointCloud& out) {
  ASSERT_EQ(out.normals.size(), out.points.size());
  ASSERT_EQ(out.colors.size(), out.points.size());
  std::map<std::array<double, 3>, std::size_t> index;
  for (std::size_t i = 0; i < in.points.size(); ++i)
    index[{in.points[i].x(), in.points[i].y(), in.points[i].z()}] = i;
  ASSERT_EQ(index.size(), in.points.size()) << "fixture has duplicate points";
  int misaligned = 0, invented = 0;
  for (std::size_t j = 0; j < out.points.size(); ++j) {
    const auto it = index.find({out.points[j].x(), out.points[j].y(), out.points[j].z()});
    if (it == index.end()) {
      ++invented;
      continue;
    }
    misaligned +=
        out.normals[j] != in.normals[it->second] || out.colors[j] != in.colors[it->second] ? 1 : 0;
  }
  EXPECT_EQ(invented, 0);
  EXPECT_EQ(misaligned, 0);
}

void expect_option_error(const std::function<void()>& f, const std::string& option) {
  try {
    f();
    ADD_FAILURE() << "no error for " << option;
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(option + ":", 0), 0u) << e.what();
  }
}

TEST(ReconClean, CropKeepsExactlyTheBoxInclusive) {
  const PointCloud in = scene();
  // The part lies in |x|, |y| <= 0.15 + noise and 0.05 - noise <= z <= 0.1 + noise.
  const Eigen::Vector3d lo(-0.2, -0.2, 0.02), hi(0.2, 0.2, 0.2);
  const PointCloud out = crop(in, lo, hi);
  EXPECT_EQ(out.points.size(), static_cast<std::size_t>(kPartPoints));
  EXPECT_EQ(count(out, kPart), kPartPoints);
  expect_aligned_subset(in, out);
  EXPECT_EQ(crop(out, lo, hi).points.size(), out.points.size());  // idempotent

  // Bounds are inclusive: the corners and face points stay, a hair outside goes.
  PointCloud edge;
  edge.points = {lo, hi, {0.0, 0.2, 0.1}, {-0.2 - 1e-12, 0.0, 0.1}, {0.0, 0.0, 0.2 + 1e-12}};
  const PointCloud kept = crop(edge, lo, hi);
  ASSERT_EQ(kept.points.size(), 3u);
  EXPECT_EQ(kept.points[0], lo);
  EXPECT_EQ(kept.points[1], hi);
  EXPECT_TRUE(kept.normals.empty());
  EXPECT_TRUE(kept.colors.empty());
}

TEST(ReconClean, SubtractSceneRemovesTableAndViceKeepsPart) {
  const PointCloud in = scene();
  const PointCloud out = subtract_scene(in, empty_scene(), 0.015);
  EXPECT_LE(count(out, kTable), kTablePoints / 100);
  EXPECT_LE(count(out, kVice), kVicePoints / 100);
  EXPECT_GE(count(out, kPart), kPartPoints * 98 / 100);
  EXPECT_EQ(count(out, kOutlier), kOutliers);
  expect_aligned_subset(in, out);
  // Nothing of the empty scene is left near its own capture: a second pass is a no-op.
  EXPECT_EQ(subtract_scene(out, empty_scene(), 0.015).points.size(), out.points.size());
  // With no empty-scene capture there is nothing to subtract.
  EXPECT_EQ(subtract_scene(in, PointCloud{}, 0.015).points.size(), in.points.size());
}

TEST(ReconClean, RemoveOutliersDropsFarPoints) {
  const PointCloud in = scene();
  const int rest = static_cast<int>(in.points.size()) - kOutliers;
  const PointCloud stat = remove_outliers(in, OutlierOptions{});
  EXPECT_EQ(count(stat, kOutlier), 0);
  EXPECT_GE(static_cast<int>(stat.points.size()), rest * 95 / 100);
  expect_aligned_subset(in, stat);

  OutlierOptions o;
  o.radius_m = 0.02;
  o.min_in_radius = 5;
  const PointCloud both = remove_outliers(in, o);
  EXPECT_EQ(count(both, kOutlier), 0);
  EXPECT_GE(static_cast<int>(both.points.size()), rest * 95 / 100);
  EXPECT_LE(both.points.size(), stat.points.size());
  expect_aligned_subset(in, both);
}

TEST(ReconClean, RadiusOutliersCountOtherPoints) {
  // Three points 1 cm apart on a line and one far away: with radius 1.5 cm the
  // middle one has two others in reach, the ends one.
  PointCloud c;
  c.points = {{0, 0, 0}, {0.01, 0, 0}, {0.02, 0, 0}, {1, 0, 0}};
  OutlierOptions o;
  o.neighbours = 2;
  o.std_ratio = 100;  // statistical pass keeps all
  o.radius_m = 0.015;
  o.min_in_radius = 2;
  const PointCloud out = remove_outliers(c, o);
  ASSERT_EQ(out.points.size(), 1u);
  EXPECT_EQ(out.points[0], c.points[1]);
}

TEST(ReconClean, VoxelDownsampleStaysInsideTheInput) {
  const PointCloud in = scene();
  const PointCloud out = voxel_downsample(in, 0.03);
  EXPECT_LT(out.points.size(), in.points.size() / 2);
  EXPECT_GT(out.points.size(), 1000u);  // ~1100 table cells plus vice and part
  ASSERT_EQ(out.normals.size(), out.points.size());
  ASSERT_EQ(out.colors.size(), out.points.size());
  Eigen::Vector3d lo = in.points[0], hi = lo;
  for (const auto& p : in.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3d tol = Eigen::Vector3d::Constant(1e-12);
  for (std::size_t i = 0; i < out.points.size(); ++i) {
    EXPECT_TRUE((out.points[i].array() >= (lo - tol).array()).all()) << i;
    EXPECT_TRUE((out.points[i].array() <= (hi + tol).array()).all()) << i;
    EXPECT_NEAR(out.normals[i].norm(), 1.0, 1e-9) << i;
    EXPECT_TRUE((out.colors[i].array() >= 0).all() && (out.colors[i].array() <= 1).all()) << i;
  }
  // Voxels wholly on the table keep the table's color and normal.
  int table_voxels = 0;
  for (std::size_t i = 0; i < out.points.size(); ++i)
    if (out.colors[i] == kTable) {
      ++table_voxels;
      EXPECT_NEAR(out.normals[i].z(), 1.0, 1e-12);
    }
  EXPECT_GT(table_voxels, 500);
}

TEST(ReconClean, EmptyInputGivesEmptyOutput) {
  const PointCloud none;
  EXPECT_TRUE(crop(none, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()).points.empty());
  EXPECT_TRUE(subtract_scene(none, empty_scene(), 0.01).points.empty());
  EXPECT_TRUE(remove_outliers(none, OutlierOptions{}).points.empty());
  EXPECT_TRUE(voxel_downsample(none, 0.01).points.empty());
}

TEST(ReconClean, BadOptionsNameTheOption) {
  PointCloud c;
  c.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::string p = "reconstruct.clean.";
  expect_option_error([&] { crop(c, Eigen::Vector3d::Ones(), Eigen::Vector3d::Zero()); },
                      p + "crop");
  expect_option_error([&] { subtract_scene(c, c, 0.0); }, p + "epsilon_m");
  expect_option_error([&] { subtract_scene(c, c, -1.0); }, p + "epsilon_m");
  expect_option_error([&] { subtract_scene(c, c, std::nan("")); }, p + "epsilon_m");

  OutlierOptions outlier;
  outlier.neighbours = 1;
  expect_option_error([&] { remove_outliers(c, outlier); }, p + "neighbours");
  outlier = {};
  outlier.std_ratio = 0;
  expect_option_error([&] { remove_outliers(c, outlier); }, p + "std_ratio");
  outlier = {};
  outlier.radius_m = -0.1;
  expect_option_error([&] { remove_outliers(c, outlier); }, p + "radius_m");
  outlier = {};
  outlier.radius_m = 0.1;
  outlier.min_in_radius = 0;
  expect_option_error([&] { remove_outliers(c, outlier); }, p + "min_in_radius");

  expect_option_error([&] { voxel_downsample(c, 0); }, p + "voxel_m");
  expect_option_error([&] { voxel_downsample(c, 1e-12); }, p + "voxel_m");
  // Options are checked even when there is nothing to clean.
  expect_option_error([&] { voxel_downsample(PointCloud{}, -1); }, p + "voxel_m");
}

TEST(ReconClean, MisalignedAttributesAreRejected) {
  PointCloud c;
  c.points = {{0, 0, 0}, {1, 0, 0}};
  c.colors = {{1, 0, 0}};
  EXPECT_THROW(voxel_downsample(c, 0.1), InputError);
  EXPECT_THROW(crop(c, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()), InputError);
}

}  // namespace
}  // namespace nde5d::recon
