#pragma once
// Removing everything that is not the part, without a human: crop to the
// workspace, subtract an empty-scene capture (the thesis' fix for the table
// and vice), remove the dominant plane, keep the part's cluster, drop
// outliers. Each step is a pure function; each says how many points it kept.

#include <optional>
#include <vector>

#include "nde5d/core/mesh.hpp"

namespace nde5d::recon {

/// The points (with their normals and colours) whose `keep` is true, in order.
PointCloud keep_points(const PointCloud& cloud, const std::vector<bool>& keep);

/// Points inside the axis-aligned box [lo, hi] (inclusive).
PointCloud crop(const PointCloud& cloud, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

/// Points farther than `epsilon_m` from every point of `empty_scene` (the same
/// cell captured without the part).
PointCloud subtract_scene(const PointCloud& cloud, const PointCloud& empty_scene, double epsilon_m);

struct OutlierOptions {
  int neighbours = 20;     ///< statistical: mean distance to k neighbours
  double std_ratio = 2.0;  ///< kept if below mean + std_ratio * sigma
  double radius_m = 0.0;   ///< radius outliers (0: off): fewer than min_in_radius within it
  int min_in_radius = 5;
};
PointCloud remove_outliers(const PointCloud& cloud, const OutlierOptions& options);

/// Voxel-grid downsampling (one averaged point per occupied voxel).
PointCloud voxel_downsample(const PointCloud& cloud, double voxel_m);

}  // namespace nde5d::recon
