#include "nde5d/recon/options_schema.hpp"

namespace nde5d::recon {

using schema::Range;
using schema::Schema;

const Schema<OutlierOptions>& outlier_options_schema() {
  static const Schema<OutlierOptions> s = [] {
    Schema<OutlierOptions> t;
    t.integer("neighbours", &OutlierOptions::neighbours, 2, 1'000'000,
              "Statistical: mean distance to this many neighbours");
    t.number("std_ratio", &OutlierOptions::std_ratio, Range::above(0),
             "Kept below mean + std_ratio x sigma");
    t.length("radius", &OutlierOptions::radius_m, Range::at_least(0),
             "Radius outliers (0: off): fewer than min_in_radius within it");
    t.integer("min_in_radius", &OutlierOptions::min_in_radius, 1, 1'000'000,
              "Neighbours needed within radius");
    return t;
  }();
  return s;
}

const Schema<SurfaceOptions>& surface_options_schema() {
  static const Schema<SurfaceOptions> s = [] {
    Schema<SurfaceOptions> t;
    t.length("voxel", &SurfaceOptions::voxel_m, Range::at_least(0),
             "Downsampling grid (absent: 0.75 x the point spacing; 0: none)");
    t.integer("max_points", &SurfaceOptions::max_points, 0, 1'000'000'000,
              "Absent voxel grows until Poisson gets at most this many points (0: no limit)");
    t.length(
        "normal_radius", &SurfaceOptions::normal_radius_m, Range::above(0),
        "Neighbourhood for normals (absent: max(5 G, 8 x the noise); G = max(voxel, spacing))");
    t.integer("poisson_depth", &SurfaceOptions::poisson_depth, 4, 12,
              "Octree depth of Poisson (absent: finest cell at most max(voxel, spacing))");
    t.number("density_quantile", &SurfaceOptions::density_quantile, Range::from_below(0, 1),
             "Trim vertices of the lowest Poisson densities, this fraction");
    t.length("max_distance", &SurfaceOptions::max_distance_m, Range::at_least(0),
             "Trim beyond this from every point (absent: from the data; 0: keep)");
    t.length(
        "rim_distance", &SurfaceOptions::rim_distance_m, Range::at_least(0),
        "Peel the border where farther than this from every point (absent: max(voxel, spacing))");
    t.integer("outlier_neighbours", &SurfaceOptions::outlier_neighbours, 0, 1'000'000,
              "Outliers before Poisson: neighbours asked (0: keep all)");
    t.integer("outlier_support", &SurfaceOptions::outlier_support, 0, 1'000'000,
              "Kept when this many of them have tangent planes passing near it (0: keep all)");
    t.length("outlier_tolerance", &SurfaceOptions::outlier_tolerance_m, Range::above(0),
             "How near (absent: 2 x max(noise, G / 4))");
    t.number("min_component_fraction", &SurfaceOptions::min_component_fraction,
             Range::from_below(0, 1), "Pieces under this fraction of the area are removed");
    t.choice("smoothing", &SurfaceOptions::smoothing, "Mesh smoothing");
    t.integer("smoothing_iterations", &SurfaceOptions::smoothing_iterations, 0, 1000,
              "Smoothing passes");
    t.number("laplacian_lambda", &SurfaceOptions::laplacian_lambda, Range::above_to(0, 1),
             "Step of each Laplacian pass");
    t.integer("subdivide_iterations", &SurfaceOptions::subdivide_iterations, 0, 4,
              "Midpoint subdivisions (x4 triangles each)");
    t.integer("max_triangles", &SurfaceOptions::max_triangles, 0, 1'000'000'000,
              "Quadric decimation budget (0: no decimation)");
    return t;
  }();
  return s;
}

const Schema<SupportPlaneOptions>& support_plane_options_schema() {
  static const Schema<SupportPlaneOptions> s = [] {
    Schema<SupportPlaneOptions> t;
    t.boolean("enabled", &SupportPlaneOptions::enabled, "Remove the supporting planes");
    t.length("distance", &SupportPlaneOptions::distance_m, Range::above(0),
             "Inlier band (absent: 3 x each view's noise, at least the grid)");
    t.number("min_fraction", &SupportPlaneOptions::min_fraction, Range::closed(0, 1),
             "A plane holding less of the cloud is no support");
    t.integer("max_planes", &SupportPlaneOptions::max_planes, 0, 100, "Planes tried at most");
    t.integer("iterations", &SupportPlaneOptions::iterations, 1, 100'000'000,
              "RANSAC proposals per plane");
    return t;
  }();
  return s;
}

const Schema<PartClusterOptions>& part_cluster_options_schema() {
  static const Schema<PartClusterOptions> s = [] {
    Schema<PartClusterOptions> t;
    t.boolean("enabled", &PartClusterOptions::enabled, "Keep only the part's clusters");
    t.choice("select", &PartClusterOptions::select,
             "aimed: what the views aim at; largest: the largest `keep`");
    t.length("eps", &PartClusterOptions::eps_m, Range::above(0),
             "DBSCAN radius (absent: 3 x the analysis grid)");
    t.integer("min_points", &PartClusterOptions::min_points, 1, 1'000'000'000,
              "Grid cells that make a core point");
    t.integer("keep", &PartClusterOptions::keep, 1, 1'000'000, "Clusters kept by `largest`");
    t.number("min_vote_fraction", &PartClusterOptions::min_vote_fraction, Range::closed(0, 1),
             "aimed: kept with this fraction of the top cluster's views");
    return t;
  }();
  return s;
}

}  // namespace nde5d::recon
