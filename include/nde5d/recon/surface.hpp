#pragma once
// From registered depth views to the part's surface (thesis ch. 3, done
// without a human): per-view normals oriented toward the camera that saw
// them, merge, voxel downsampling, outlier removal, screened Poisson, and the
// trimming the thesis did by hand from a density histogram. Open3D does the
// work inside the .cpp.

#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"

namespace nde5d::recon {

/// One view: its points in the world frame and where its camera was.
struct View {
  PointCloud cloud;
  Eigen::Vector3d camera_position = Eigen::Vector3d::Zero();
};

struct SurfaceOptions {
  double voxel_m = 0.005;         ///< downsampling grid (0: none)
  double normal_radius_m = 0.02;  ///< neighbourhood for normal estimation
  int outlier_neighbours = 20;    ///< statistical outlier removal (0: none)
  double outlier_std_ratio = 2.0;
  int poisson_depth = 9;  ///< octree depth of the Poisson solve
  double density_quantile =
      0.02;  ///< drop vertices whose Poisson density is in this lowest fraction
  double max_distance_m =
      0.01;                   ///< drop vertices farther than this from every input point (0: keep)
  int taubin_iterations = 0;  ///< optional smoothing after trimming
};

/// Counts of what each step kept, for report.json.
struct SurfaceReport {
  size_t input_points = 0;
  size_t after_voxel = 0;
  size_t after_outliers = 0;
  size_t poisson_vertices = 0;
  size_t trimmed_by_density = 0;
  size_t trimmed_by_distance = 0;
  size_t triangles = 0;
};

/// Reconstructs a triangle mesh (outward normals toward the cameras).
/// Throws InputError if the views hold fewer than 100 points or nothing
/// survives cleaning and trimming.
Mesh reconstruct_surface(const std::vector<View>& views, const SurfaceOptions& options,
                         SurfaceReport* report = nullptr);

}  // namespace nde5d::recon
