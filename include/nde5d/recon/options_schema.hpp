#pragma once
// The reconstruction's options as schemas (nde5d/core/schema.hpp).

#include "nde5d/core/schema.hpp"
#include "nde5d/recon/clean.hpp"
#include "nde5d/recon/isolate.hpp"
#include "nde5d/recon/surface.hpp"

namespace nde5d::recon {

/// OutlierOptions: neighbours, std_ratio, radius, min_in_radius.
const schema::Schema<OutlierOptions>& outlier_options_schema();
/// SurfaceOptions: voxel, normal_radius, poisson_depth, density_quantile, ...
const schema::Schema<SurfaceOptions>& surface_options_schema();

/// SupportPlaneOptions: enabled, distance, min_fraction, max_planes, iterations.
const schema::Schema<SupportPlaneOptions>& support_plane_options_schema();
/// PartClusterOptions: enabled, select, eps, min_points, keep, min_vote_fraction.
const schema::Schema<PartClusterOptions>& part_cluster_options_schema();

}  // namespace nde5d::recon
