#pragma once
// From registered depth views to the part's surface (thesis ch. 3, done
// without a human): per-view normals oriented toward the camera that saw
// them, merge, voxel downsampling, outlier removal, screened Poisson, and the
// trimming the thesis did by hand from a density histogram, then the mesh
// clean-up a user otherwise does in MeshLab: small islands removed,
// smoothing, subdivision, decimation to a face budget. Open3D does the work
// inside the .cpp.

#include <array>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/core/mesh.hpp"
#include "nde5d/core/progress.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/recon/scale.hpp"
#include "nde5d/recon/view.hpp"

namespace nde5d::recon {

enum class Smoothing { none, laplacian, taubin };

/// The options marked "absent: from the data" follow from the measured
/// spacing s and noise n of the views (recon/scale.hpp; docs/reconstruction.md):
/// voxel 0.75 s, and with g = max(voxel, s): normal radius max(5 g, 8 n),
/// outlier tolerance 2 max(n, g / 4), trimming distance max(2 g, 3 n), rim
/// distance g, and the Poisson depth whose finest cell is at most g over
/// the cloud's extent.
struct SurfaceOptions {
  std::optional<double> voxel_m;  ///< downsampling grid (absent: from the data; 0: none)
  /// With the voxel from the data, it grows until the views' points fill at
  /// most this many voxels: Poisson's time grows with its points (0: no
  /// limit).
  size_t max_points = 100'000;
  std::optional<double> normal_radius_m;  ///< normal neighbourhood (absent: from the data)
  /// Outliers before Poisson: a point stays when `outlier_support` of its
  /// `outlier_neighbours` nearest neighbours have tangent planes within
  /// `outlier_tolerance_m` of it (either count 0: keep all; tolerance
  /// absent: from the data).
  int outlier_neighbours = 20;
  int outlier_support = 5;
  std::optional<double> outlier_tolerance_m;
  std::optional<int> poisson_depth;  ///< octree depth of the Poisson solve (absent: from the data)
  double density_quantile =
      0.02;  ///< drop vertices whose Poisson density is in this lowest fraction
  /// Drop vertices farther than this from every input point (absent: from
  /// the data; 0: keep).
  std::optional<double> max_distance_m;
  /// Then the rim is peeled: from the mesh's border inward, vertices farther
  /// than this from every input point go, where Poisson carried the surface
  /// past the data's edge (absent: max(voxel, s); 0: off). Holes inside the data
  /// are not borders and keep the looser max_distance.
  std::optional<double> rim_distance_m;
  /// Points are moved along their normals by the bilateral mean of their
  /// neighbours within this radius before Poisson (absent: 2.5 voxels; 0: off).
  std::optional<double> denoise_radius_m;
  int denoise_iterations = 2;
  /// Drop connected pieces whose area is below this fraction of the whole
  /// mesh's (Poisson's floating islands; 0: keep all).
  double min_component_fraction = 0.01;
  Smoothing smoothing = Smoothing::none;  ///< after trimming
  int smoothing_iterations = 10;
  double laplacian_lambda = 0.5;  ///< step of each Laplacian iteration, (0, 1]
  int subdivide_iterations = 0;   ///< midpoint subdivision, x4 triangles each (0 .. 4)
  size_t max_triangles = 0;       ///< quadric decimation to this face budget (0: none)
};

/// Counts of what each step kept, for report.json.
struct SurfaceReport {
  DataScale scale;  ///< what the views measured
  // The values used, given or from the data.
  double voxel_m = 0.0;
  bool voxel_grown = false;  ///< the voxel from the spacing held more than max_points
  double normal_radius_m = 0.0;
  int poisson_depth = 0;
  double max_distance_m = 0.0;
  double rim_distance_m = 0.0;
  double denoise_radius_m = 0.0;
  double outlier_tolerance_m = 0.0;
  size_t input_points = 0;
  size_t after_voxel = 0;
  size_t after_outliers = 0;
  size_t poisson_vertices = 0;
  size_t trimmed_by_density = 0;
  size_t trimmed_by_distance = 0;
  size_t trimmed_at_rim = 0;
  size_t components_removed = 0;           ///< small pieces dropped
  size_t component_triangles_removed = 0;  ///< their triangles
  size_t triangles_before_decimation = 0;
  size_t triangles = 0;
};

/// The outlier test before Poisson. Flying pixels left at silhouettes lie
/// between two surfaces, on neither. Point i is kept when at least `support`
/// of its `neighbours` nearest points, facing its way (normals within 60
/// degrees), have tangent planes passing within `tolerance_m` of it.
/// Unlike a statistical filter on neighbour distances, this keeps a surface
/// seen sparsely (by one view, at a grazing angle): it is still a surface.
/// Normals need not be unit. `neighbours` or `support` <= 0 keeps all.
/// Throws InputError when the counts of points and normals differ.
std::vector<bool> supported_points(const std::vector<Eigen::Vector3d>& points,
                                   const std::vector<Eigen::Vector3d>& normals, int neighbours,
                                   int support, double tolerance_m);

/// Reconstructs a triangle mesh (outward normals toward the cameras).
/// Steps in order: per-view normals, merge, voxel, outliers, Poisson,
/// density and distance trim, small components, smoothing, subdivision,
/// decimation. Options absent from `options` follow from `scale` (measured
/// here when null). Throws InputError if the views hold fewer than 100
/// points or nothing survives cleaning and trimming.
/// Progress: step "surface", one unit per view's normals and one per step after.
Mesh reconstruct_surface(const std::vector<View>& views, const SurfaceOptions& options,
                         SurfaceReport* report = nullptr, Progress* progress = nullptr,
                         const DataScale* scale = nullptr);

}  // namespace nde5d::recon

template <>
struct nde5d::EnumNames<nde5d::recon::Smoothing> {
  static constexpr std::array<std::pair<nde5d::recon::Smoothing, std::string_view>, 3> names{
      {{nde5d::recon::Smoothing::none, "none"},
       {nde5d::recon::Smoothing::laplacian, "laplacian"},
       {nde5d::recon::Smoothing::taubin, "taubin"}}};
};
