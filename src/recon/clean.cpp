#include "nde5d/recon/clean.hpp"

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/utility/Logging.h>
#include <open3d/utility/Random.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "nde5d/core/error.hpp"

namespace nde5d::recon {

namespace {

namespace o3d = open3d::geometry;

const std::string kPrefix = "reconstruct.clean.";

// Open3D logs through its own logger; errors still throw, but its warnings
// and progress bars are not ours to print.
struct Quiet {
  open3d::utility::VerbosityContextManager manager{open3d::utility::VerbosityLevel::Error};
  Quiet() { manager.Enter(); }
  ~Quiet() { manager.Exit(); }
  Quiet(const Quiet&) = delete;
  Quiet& operator=(const Quiet&) = delete;
};

// `!(x > 0)` rather than `x <= 0` so that NaN is refused too.
void require_positive(double value, const std::string& name) {
  if (!(value > 0) || !std::isfinite(value))
    throw OptionError(kPrefix + name,
                      "must be a positive number of metres, got " + std::to_string(value));
}

void require_at_least(int value, int minimum, const std::string& name) {
  if (value < minimum)
    throw OptionError(kPrefix + name, "must be at least " + std::to_string(minimum) + ", got " +
                                          std::to_string(value));
}

// Normals and colors are optional, but when present they are per point; a
// cloud that breaks this cannot be filtered without misaligning them.
void check_cloud(const PointCloud& cloud, const char* what) {
  const std::size_t n = cloud.points.size();
  if (!cloud.normals.empty() && cloud.normals.size() != n)
    throw InputError(std::string(what) + ": " + std::to_string(cloud.normals.size()) +
                     " normals for " + std::to_string(n) + " points");
  if (!cloud.colors.empty() && cloud.colors.size() != n)
    throw InputError(std::string(what) + ": " + std::to_string(cloud.colors.size()) +
                     " colors for " + std::to_string(n) + " points");
}

// Only the points go to Open3D: every step but voxel_downsample answers with
// indices, and selecting by index from our own cloud keeps normals and colors
// exactly as they were.
o3d::PointCloud to_open3d(const PointCloud& cloud) {
  o3d::PointCloud out;
  out.points_ = cloud.points;
  return out;
}

// `indices` must be increasing so that the kept points stay in input order.
PointCloud select(const PointCloud& cloud, const std::vector<std::size_t>& indices) {
  PointCloud out;
  out.points.reserve(indices.size());
  if (!cloud.normals.empty()) out.normals.reserve(indices.size());
  if (!cloud.colors.empty()) out.colors.reserve(indices.size());
  for (std::size_t i : indices) {
    NDE5D_ASSERT(i < cloud.points.size());
    out.points.push_back(cloud.points[i]);
    if (!cloud.normals.empty()) out.normals.push_back(cloud.normals[i]);
    if (!cloud.colors.empty()) out.colors.push_back(cloud.colors[i]);
  }
  return out;
}

std::vector<std::size_t> sorted(std::vector<std::size_t> indices) {
  std::sort(indices.begin(), indices.end());
  return indices;
}

}  // namespace

PointCloud keep_points(const PointCloud& cloud, const std::vector<bool>& keep) {
  NDE5D_ASSERT(keep.size() == cloud.points.size());
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) indices.push_back(i);
  return select(cloud, indices);
}

PointCloud crop(const PointCloud& cloud, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  if (!lo.allFinite() || !hi.allFinite())
    throw OptionError(kPrefix + "crop", "bounds must be finite");
  if ((lo.array() > hi.array()).any())
    throw OptionError(kPrefix + "crop", "lower bound exceeds upper bound");
  check_cloud(cloud, "crop");
  // A plain comparison: the bounds are inclusive by contract, and that is
  // easier to guarantee here than through Open3D's bounding-box types.
  std::vector<bool> keep(cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    keep[i] = (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
  return keep_points(cloud, keep);
}

PointCloud subtract_scene(const PointCloud& cloud, const PointCloud& empty_scene,
                          double epsilon_m) {
  require_positive(epsilon_m, "epsilon_m");
  check_cloud(cloud, "subtract_scene");
  if (cloud.points.empty()) return {};
  if (empty_scene.points.empty()) return cloud;
  const Quiet quiet;
  const o3d::PointCloud scene = to_open3d(empty_scene);
  const o3d::KDTreeFlann tree(scene);
  const double eps2 = epsilon_m * epsilon_m;
  std::vector<bool> keep(cloud.points.size());
  std::vector<int> idx(1);
  std::vector<double> d2(1);
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    keep[i] = tree.SearchKNN(cloud.points[i], 1, idx, d2) < 1 || d2[0] > eps2;
  return keep_points(cloud, keep);
}

PointCloud remove_outliers(const PointCloud& cloud, const OutlierOptions& o) {
  // Open3D's neighbour set includes the point itself (distance 0), and a
  // point whose mean distance is 0 is never kept: k = 1 would drop everything.
  require_at_least(o.neighbours, 2, "neighbours");
  if (!(o.std_ratio > 0) || !std::isfinite(o.std_ratio))
    throw OptionError(kPrefix + "std_ratio",
                      "must be a positive number, got " + std::to_string(o.std_ratio));
  if (!(o.radius_m >= 0) || !std::isfinite(o.radius_m))
    throw OptionError(kPrefix + "radius_m", "must be 0 (off) or a positive number of metres, got " +
                                                std::to_string(o.radius_m));
  if (o.radius_m > 0) require_at_least(o.min_in_radius, 1, "min_in_radius");
  check_cloud(cloud, "remove_outliers");
  if (cloud.points.empty()) return {};

  const Quiet quiet;
  PointCloud out;
  {
    const o3d::PointCloud pcd = to_open3d(cloud);
    const auto [kept_cloud, kept] =
        pcd.RemoveStatisticalOutliers(static_cast<std::size_t>(o.neighbours), o.std_ratio);
    out = select(cloud, sorted(kept));
  }
  if (o.radius_m > 0 && !out.points.empty()) {
    // Kept: at least min_in_radius *other* points within the radius, as
    // Open3D's RemoveRadiusOutliers keeps them; not that call itself, which
    // fills a std::vector<bool> from an OpenMP loop (a data race on shared
    // words: a sanitized run once lost every point of a four-point cloud).
    const o3d::PointCloud pcd = to_open3d(out);
    const o3d::KDTreeFlann tree(pcd);
    std::vector<size_t> kept;
    std::vector<int> idx;
    std::vector<double> d2;
    for (size_t i = 0; i < out.points.size(); ++i)
      if (tree.SearchRadius(out.points[i], o.radius_m, idx, d2) > o.min_in_radius)  // i among them
        kept.push_back(i);
    out = select(out, kept);
  }
  return out;
}

PointCloud voxel_downsample(const PointCloud& cloud, double voxel_m) {
  require_positive(voxel_m, "voxel_m");
  check_cloud(cloud, "voxel_downsample");
  if (cloud.points.empty()) return {};

  Eigen::Vector3d lo = cloud.points.front(), hi = lo;
  for (const Eigen::Vector3d& p : cloud.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Open3D refuses a grid whose voxel index would overflow an int; say so in
  // terms of the option rather than an Open3D message.
  if (((hi - lo) / voxel_m).maxCoeff() >= static_cast<double>(std::numeric_limits<int>::max()))
    throw OptionError(kPrefix + "voxel_m", "too small for the cloud's extent");

  const Quiet quiet;
  o3d::PointCloud pcd = to_open3d(cloud);
  pcd.normals_ = cloud.normals;
  pcd.colors_ = cloud.colors;
  const std::shared_ptr<o3d::PointCloud> down = pcd.VoxelDownSample(voxel_m);
  NDE5D_ASSERT(down != nullptr);

  PointCloud out;
  out.points = std::move(down->points_);
  // Averaged normals are shorter than unit where they disagree; averaged
  // colors stay in [0, 1] as they are convex combinations.
  if (!cloud.normals.empty()) {
    NDE5D_ASSERT(down->normals_.size() == out.points.size());
    out.normals = std::move(down->normals_);
    for (Eigen::Vector3d& n : out.normals) {
      const double len = n.norm();
      if (len > 0) n /= len;
    }
  }
  if (!cloud.colors.empty()) {
    NDE5D_ASSERT(down->colors_.size() == out.points.size());
    out.colors = std::move(down->colors_);
  }
  return out;
}

}  // namespace nde5d::recon
