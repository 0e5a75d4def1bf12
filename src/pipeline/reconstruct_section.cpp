// The job file's `reconstruct:` section.

#include <cmath>

#include "job_sections.hpp"
#include "yaml_fields.hpp"

namespace nde5d::pipeline {

using namespace yaml;
namespace fs = std::filesystem;

ReconstructJob decode_reconstruct(const YAML::Node& r, const fs::path& base_dir) {
  const std::string f = "reconstruct";
  check_keys(r, f, {"capture", "filters", "registration", "clean", "surface", "reference"});
  ReconstructJob job;
  if (!r["capture"]) throw OptionError(f + ".capture", "is required (a folder with capture.yaml)");
  job.capture = path_in(r["capture"], f + ".capture", base_dir);
  if (r["reference"]) job.reference = path_in(r["reference"], f + ".reference", base_dir);
  if (const YAML::Node x = r["filters"]) {
    const std::string g = f + ".filters";
    check_keys(x, g, {"decimation", "threshold", "spatial", "temporal", "hole_fill", "baseline"});
    if (x["decimation"])
      job.decimation =
          depth::DecimationOptions{static_cast<int>(integer(x["decimation"], g + ".decimation"))};
    if (x["threshold"]) {
      const auto t = sequence<2>(x["threshold"], g + ".threshold", length);
      job.threshold = depth::ThresholdOptions{t[0], t[1]};
    }
    if (const YAML::Node s = x["spatial"]) {
      check_keys(s, g + ".spatial", {"alpha", "delta", "iterations", "hole_fill"});
      depth::SpatialOptions o;
      if (s["alpha"]) o.alpha = number(s["alpha"], g + ".spatial.alpha");
      if (s["delta"]) o.delta = number(s["delta"], g + ".spatial.delta");
      if (s["iterations"])
        o.iterations = static_cast<int>(integer(s["iterations"], g + ".spatial.iterations"));
      if (s["hole_fill"])
        o.hole_fill = static_cast<int>(integer(s["hole_fill"], g + ".spatial.hole_fill"));
      job.spatial = o;
    }
    if (const YAML::Node t = x["temporal"]) {
      check_keys(t, g + ".temporal", {"alpha", "delta", "persistence"});
      depth::TemporalOptions o;
      if (t["alpha"]) o.alpha = number(t["alpha"], g + ".temporal.alpha");
      if (t["delta"]) o.delta = number(t["delta"], g + ".temporal.delta");
      if (t["persistence"])
        o.persistence = static_cast<int>(integer(t["persistence"], g + ".temporal.persistence"));
      job.temporal = o;
    }
    if (x["hole_fill"])
      job.hole_fill =
          choice<depth::HoleFill>(x["hole_fill"], g + ".hole_fill",
                                  {{"fill_from_left", depth::HoleFill::fill_from_left},
                                   {"farthest_from_around", depth::HoleFill::farthest_from_around},
                                   {"nearest_from_around", depth::HoleFill::nearest_from_around}});
    if (x["baseline"]) job.baseline_m = length(x["baseline"], g + ".baseline");
  }
  if (const YAML::Node x = r["registration"]) {
    const std::string g = f + ".registration";
    check_keys(x, g, {"refine", "min_fitness", "icp_distances", "voxel", "seed"});
    if (x["refine"]) job.refine = boolean(x["refine"], g + ".refine");
    if (x["min_fitness"]) job.min_fitness = number(x["min_fitness"], g + ".min_fitness");
    if (x["icp_distances"]) {
      job.icp.max_correspondence_m.clear();
      if (!x["icp_distances"].IsSequence() || x["icp_distances"].size() == 0)
        throw OptionError(g + ".icp_distances", "expected a list of distances, coarse to fine");
      for (size_t i = 0; i < x["icp_distances"].size(); ++i)
        job.icp.max_correspondence_m.push_back(
            length(x["icp_distances"][i], g + ".icp_distances[" + std::to_string(i) + "]"));
    }
    if (x["voxel"]) job.global.voxel_m = length(x["voxel"], g + ".voxel");
    if (x["seed"]) job.global.seed = static_cast<unsigned>(integer(x["seed"], g + ".seed"));
  }
  if (const YAML::Node x = r["clean"]) {
    const std::string g = f + ".clean";
    check_keys(x, g,
               {"crop", "empty_scene", "empty_scene_epsilon", "plane", "clusters", "outliers"});
    if (const YAML::Node c = x["crop"]) {
      check_keys(c, g + ".crop", {"min", "max"});
      if (!c["min"] || !c["max"]) throw OptionError(g + ".crop", "needs min and max corners");
      job.crop = std::pair{point(c["min"], g + ".crop.min"), point(c["max"], g + ".crop.max")};
    }
    if (x["empty_scene"]) job.empty_scene = path_in(x["empty_scene"], g + ".empty_scene", base_dir);
    if (x["empty_scene_epsilon"])
      job.empty_scene_epsilon_m = length(x["empty_scene_epsilon"], g + ".empty_scene_epsilon");
    if (const YAML::Node p = x["plane"]) {
      check_keys(p, g + ".plane", {"distance", "min_fraction", "iterations"});
      recon::PlaneOptions o;
      if (p["distance"]) o.distance_m = length(p["distance"], g + ".plane.distance");
      if (p["min_fraction"]) o.min_fraction = number(p["min_fraction"], g + ".plane.min_fraction");
      if (p["iterations"])
        o.iterations = static_cast<int>(integer(p["iterations"], g + ".plane.iterations"));
      job.plane = o;
    }
    if (const YAML::Node c = x["clusters"]) {
      check_keys(c, g + ".clusters", {"eps", "min_points", "keep"});
      recon::ClusterOptions o;
      if (c["eps"]) o.eps_m = length(c["eps"], g + ".clusters.eps");
      if (c["min_points"])
        o.min_points = static_cast<int>(integer(c["min_points"], g + ".clusters.min_points"));
      if (c["keep"]) o.keep = static_cast<int>(integer(c["keep"], g + ".clusters.keep"));
      job.clusters = o;
    }
    if (const YAML::Node o = x["outliers"]) {
      check_keys(o, g + ".outliers", {"neighbours", "std_ratio", "radius", "min_in_radius"});
      recon::OutlierOptions opt;
      if (o["neighbours"])
        opt.neighbours = static_cast<int>(integer(o["neighbours"], g + ".outliers.neighbours"));
      if (o["std_ratio"]) opt.std_ratio = number(o["std_ratio"], g + ".outliers.std_ratio");
      if (o["radius"]) opt.radius_m = length(o["radius"], g + ".outliers.radius");
      if (o["min_in_radius"])
        opt.min_in_radius =
            static_cast<int>(integer(o["min_in_radius"], g + ".outliers.min_in_radius"));
      job.outliers = opt;
    }
  }
  if (const YAML::Node x = r["surface"]) {
    const std::string g = f + ".surface";
    check_keys(
        x, g,
        {"voxel", "normal_radius", "poisson_depth", "density_quantile", "max_distance",
         "outlier_neighbours", "outlier_std_ratio", "min_component_fraction", "smoothing",
         "smoothing_iterations", "laplacian_lambda", "subdivide_iterations", "max_triangles"});
    recon::SurfaceOptions& o = job.surface;
    if (x["voxel"]) o.voxel_m = length(x["voxel"], g + ".voxel");
    if (x["normal_radius"]) o.normal_radius_m = length(x["normal_radius"], g + ".normal_radius");
    if (x["poisson_depth"])
      o.poisson_depth = static_cast<int>(integer(x["poisson_depth"], g + ".poisson_depth"));
    if (x["density_quantile"])
      o.density_quantile = number(x["density_quantile"], g + ".density_quantile");
    if (x["max_distance"]) o.max_distance_m = length(x["max_distance"], g + ".max_distance");
    if (x["min_component_fraction"])
      o.min_component_fraction = number(x["min_component_fraction"], g + ".min_component_fraction");
    if (x["smoothing"])
      o.smoothing = choice<recon::Smoothing>(x["smoothing"], g + ".smoothing",
                                             {{"none", recon::Smoothing::none},
                                              {"laplacian", recon::Smoothing::laplacian},
                                              {"taubin", recon::Smoothing::taubin}});
    if (x["smoothing_iterations"])
      o.smoothing_iterations =
          static_cast<int>(integer(x["smoothing_iterations"], g + ".smoothing_iterations"));
    if (x["laplacian_lambda"])
      o.laplacian_lambda = number(x["laplacian_lambda"], g + ".laplacian_lambda");
    if (x["subdivide_iterations"])
      o.subdivide_iterations =
          static_cast<int>(integer(x["subdivide_iterations"], g + ".subdivide_iterations"));
    if (x["max_triangles"]) {
      const long long n = integer(x["max_triangles"], g + ".max_triangles");
      if (n < 0 || n > 1'000'000'000)
        throw OptionError(g + ".max_triangles", "must be 0 (no decimation) .. 1e9");
      o.max_triangles = static_cast<size_t>(n);
    }
    if (x["outlier_neighbours"])
      o.outlier_neighbours =
          static_cast<int>(integer(x["outlier_neighbours"], g + ".outlier_neighbours"));
    if (x["outlier_std_ratio"])
      o.outlier_std_ratio = number(x["outlier_std_ratio"], g + ".outlier_std_ratio");
    if (o.poisson_depth < 4 || o.poisson_depth > 12)
      throw OptionError(g + ".poisson_depth", "must be 4 .. 12");
    if (!(o.density_quantile >= 0 && o.density_quantile < 1))
      throw OptionError(g + ".density_quantile", "must be in [0, 1)");
    if (!(o.normal_radius_m > 0)) throw OptionError(g + ".normal_radius", "must be > 0");
    if (!(o.min_component_fraction >= 0 && o.min_component_fraction < 1))
      throw OptionError(g + ".min_component_fraction", "must be in [0, 1)");
    if (o.smoothing_iterations < 0 || o.smoothing_iterations > 1000)
      throw OptionError(g + ".smoothing_iterations", "must be 0 .. 1000");
    if (!(o.laplacian_lambda > 0 && o.laplacian_lambda <= 1))
      throw OptionError(g + ".laplacian_lambda", "must be in (0, 1]");
    if (o.subdivide_iterations < 0 || o.subdivide_iterations > 4)
      throw OptionError(g + ".subdivide_iterations", "must be 0 .. 4 (each one x4 triangles)");
  }
  if (!(job.min_fitness >= 0 && job.min_fitness <= 1))
    throw OptionError(f + ".registration.min_fitness", "must be in [0, 1]");
  return job;
}

nlohmann::json to_json(const ReconstructJob& j) {
  using nlohmann::json;
  const auto vec = [](const Eigen::Vector3d& v) { return json{v.x(), v.y(), v.z()}; };
  json filters = json::object();
  if (j.decimation) filters["decimation"] = {{"magnitude", j.decimation->magnitude}};
  if (j.threshold)
    filters["threshold"] = {{"min_m", j.threshold->min_m}, {"max_m", j.threshold->max_m}};
  if (j.spatial)
    filters["spatial"] = {{"alpha", j.spatial->alpha},
                          {"delta", j.spatial->delta},
                          {"iterations", j.spatial->iterations},
                          {"hole_fill", j.spatial->hole_fill}};
  if (j.temporal)
    filters["temporal"] = {{"alpha", j.temporal->alpha},
                           {"delta", j.temporal->delta},
                           {"persistence", j.temporal->persistence}};
  if (j.hole_fill) {
    static constexpr const char* kHoleFill[] = {"fill_from_left", "farthest_from_around",
                                                "nearest_from_around"};
    filters["hole_fill"] = kHoleFill[static_cast<int>(*j.hole_fill)];
  }
  filters["baseline_m"] = j.baseline_m;
  json clean = json::object();
  if (j.crop) clean["crop"] = {{"min_m", vec(j.crop->first)}, {"max_m", vec(j.crop->second)}};
  if (j.empty_scene)
    clean["empty_scene"] = {{"capture", j.empty_scene->string()},
                            {"epsilon_m", j.empty_scene_epsilon_m}};
  if (j.plane)
    clean["plane"] = {{"distance_m", j.plane->distance_m},
                      {"iterations", j.plane->iterations},
                      {"seed", j.plane->seed},
                      {"min_fraction", j.plane->min_fraction}};
  if (j.clusters)
    clean["clusters"] = {{"eps_m", j.clusters->eps_m},
                         {"min_points", j.clusters->min_points},
                         {"keep", j.clusters->keep}};
  if (j.outliers)
    clean["outliers"] = {{"neighbours", j.outliers->neighbours},
                         {"std_ratio", j.outliers->std_ratio},
                         {"radius_m", j.outliers->radius_m},
                         {"min_in_radius", j.outliers->min_in_radius}};
  static constexpr const char* kSmoothing[] = {"none", "laplacian", "taubin"};
  const recon::SurfaceOptions& s = j.surface;
  return {{"capture", j.capture.string()},
          {"filters", filters},
          {"registration",
           {{"refine", j.refine},
            {"min_fitness", j.min_fitness},
            {"icp",
             {{"max_correspondence_m", j.icp.max_correspondence_m},
              {"max_iterations", j.icp.max_iterations},
              {"normal_radius_m", j.icp.normal_radius_m}}},
            {"global",
             {{"voxel_m", j.global.voxel_m},
              {"ransac_iterations", j.global.ransac_iterations},
              {"ransac_confidence", j.global.ransac_confidence},
              {"seed", j.global.seed}}}}},
          {"clean", clean},
          {"surface",
           {{"voxel_m", s.voxel_m},
            {"normal_radius_m", s.normal_radius_m},
            {"outlier_neighbours", s.outlier_neighbours},
            {"outlier_std_ratio", s.outlier_std_ratio},
            {"poisson_depth", s.poisson_depth},
            {"density_quantile", s.density_quantile},
            {"max_distance_m", s.max_distance_m},
            {"min_component_fraction", s.min_component_fraction},
            {"smoothing", kSmoothing[static_cast<int>(s.smoothing)]},
            {"smoothing_iterations", s.smoothing_iterations},
            {"laplacian_lambda", s.laplacian_lambda},
            {"subdivide_iterations", s.subdivide_iterations},
            {"max_triangles", s.max_triangles}}}};
}

}  // namespace nde5d::pipeline
