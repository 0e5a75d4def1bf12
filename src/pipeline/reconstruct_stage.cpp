#include "nde5d/pipeline/reconstruct_stage.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "job_schema.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/depth/deproject.hpp"
#include "nde5d/io/depth_io.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/staged_output.hpp"
#include "nde5d/recon/accuracy.hpp"
#include "nde5d/recon/multi_view.hpp"
#include "report.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace {

struct LoadedView {
  PointCloud cloud;  // world frame (or camera frame when the pose is unknown)
  Pose T_world_camera = Pose::Identity();
  bool has_pose = true;
  std::string name;
};

// The filter chain on one burst of frames from one pose (the temporal filter
// needs several; a single frame passes through it unchanged).
DepthImage filter_burst(const ReconstructJob& job, const std::vector<DepthImage>& burst,
                        CameraIntrinsics& K) {
  std::optional<depth::TemporalFilter> temporal;
  if (job.temporal) temporal.emplace(*job.temporal);
  CameraIntrinsics out_K = K;
  DepthImage last;
  for (const DepthImage& raw : burst) {
    DepthImage img = raw;
    out_K = K;
    if (job.decimation) {
      img = depth::decimate(img, *job.decimation);
      out_K = depth::decimate(K, *job.decimation);
    }
    if (job.threshold) img = depth::threshold(img, *job.threshold);
    if (job.edges.enabled) {
      depth::JumpEdgeOptions edges = job.edges;
      edges.baseline_m = job.baseline_m;
      img = depth::remove_jump_edges(img, out_K, edges);
    }
    if (job.spatial || temporal) {
      const depth::DisparityOptions d{job.baseline_m, out_K.fx};
      DisparityImage disparity = depth::depth_to_disparity(img, d);
      if (job.spatial) disparity = depth::spatial(disparity, *job.spatial);
      if (temporal) disparity = temporal->apply(disparity);
      img = depth::disparity_to_depth(disparity, d, img.depth_scale);
    }
    if (job.hole_fill) img = depth::hole_fill(img, *job.hole_fill);
    last = std::move(img);
  }
  K = out_K;
  return last;
}

std::vector<LoadedView> load_views(const ReconstructJob& job, const std::filesystem::path& dir,
                                   Timings& timings) {
  const io::Capture capture = io::read_capture(dir);
  std::vector<LoadedView> views;
  for (size_t i = 0; i < capture.frames.size();) {
    timings.progress(i, capture.frames.size());
    // Consecutive frames from the same known pose form one burst.
    size_t j = i + 1;
    while (j < capture.frames.size() && capture.frames[i].T_world_camera &&
           capture.frames[j].T_world_camera &&
           capture.frames[j].T_world_camera->isApprox(*capture.frames[i].T_world_camera, 1e-12))
      ++j;
    std::vector<DepthImage> burst;
    for (size_t k = i; k < j; ++k) {
      DepthImage img = io::read_depth_frame(capture.frames[k].depth, capture.depth_scale);
      if (img.width != capture.intrinsics.width || img.height != capture.intrinsics.height)
        throw FileError(capture.frames[k].depth.string(),
                        "is " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                            " but the intrinsics say " + std::to_string(capture.intrinsics.width) +
                            " x " + std::to_string(capture.intrinsics.height));
      burst.push_back(std::move(img));
    }
    CameraIntrinsics K = capture.intrinsics;
    const DepthImage filtered = filter_burst(job, burst, K);
    LoadedView v;
    v.has_pose = capture.frames[i].T_world_camera.has_value();
    v.T_world_camera = capture.frames[i].T_world_camera.value_or(Pose::Identity());
    if (const auto& color_path = capture.frames[i].color) {
      const ColorImage color = io::read_color_image(*color_path);
      // Registered to depth means the same view: the same aspect ratio.
      if (std::abs(static_cast<double>(color.width) * capture.intrinsics.height -
                   static_cast<double>(color.height) * capture.intrinsics.width) >
          0.01 * color.width * capture.intrinsics.height)
        throw FileError(color_path->string(),
                        "is " + std::to_string(color.width) + " x " + std::to_string(color.height) +
                            ", not registered to the " + std::to_string(capture.intrinsics.width) +
                            " x " + std::to_string(capture.intrinsics.height) + " depth frames");
      v.cloud = depth::deproject(filtered, K, v.T_world_camera, color);
    } else {
      v.cloud = depth::deproject(filtered, K, v.T_world_camera);
    }
    v.name = capture.frames[i].depth.filename().string();
    views.push_back(std::move(v));
    i = j;
  }
  return views;
}

// A recon step's progress on the running stage's line.
struct StageProgress final : Progress {
  Timings& timings;
  explicit StageProgress(Timings& t) : timings(t) {}
  void update(std::string_view, size_t done, size_t total) override {
    timings.progress(done, total);
  }
};

recon::RegisterViewsOptions registration_options(const ReconstructJob& job) {
  recon::RegisterViewsOptions o;
  o.refine = job.refine;
  o.min_fitness = job.min_fitness;
  o.icp = job.icp;
  o.max_motion_noise_m = job.max_motion_noise_m;
  o.half_correction_noise_m = job.half_correction_noise_m;
  o.global = job.global;
  return o;
}

nlohmann::json registration_json(const recon::ViewRegistration& r, const std::string& view,
                                 const Pose& T_world_camera) {
  nlohmann::json entry = {{"view", view}, {"known_pose", r.has_pose}};
  if (r.has_pose) {  // as given (the viewer draws the capture's cameras)
    const Eigen::Quaterniond q(T_world_camera.linear());
    const Eigen::Vector3d p = T_world_camera.translation();
    entry["camera"] = {{"position_m", {p.x(), p.y(), p.z()}},
                       {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
  }
  if (r.method == recon::ViewMethod::icp || r.method == recon::ViewMethod::global ||
      r.method == recon::ViewMethod::icp_no_gain || r.method == recon::ViewMethod::joint) {
    entry["fitness"] = r.fitness;
    entry["inlier_rmse_m"] = r.inlier_rmse_m;
  }
  if (r.method == recon::ViewMethod::icp_no_gain)
    entry["note"] = "ICP fitted no better than the pose as given, which is kept";
  if (r.method == recon::ViewMethod::defines_frame)
    entry["note"] = "first view with an unknown pose defines the frame";
  if (r.refusal == recon::ViewRefusal::no_points)
    entry["refused"] = "no points left after cleaning";
  else if (r.refusal == recon::ViewRefusal::low_fitness)
    entry["refused"] = "fitness " + std::to_string(r.fitness) + " below reconstruct.min_fitness";
  return entry;
}

nlohmann::json scale_json(const recon::DataScale& s, const std::vector<std::string>& names) {
  nlohmann::json views = nlohmann::json::array();
  for (size_t v = 0; v < s.views.size(); ++v)
    views.push_back(
        {{"view", names[v]}, {"spacing_m", s.views[v].spacing_m}, {"noise_m", s.views[v].noise_m}});
  return {{"spacing_m", s.spacing_m},
          {"coarse_spacing_m", s.coarse_spacing_m},
          {"noise_m", s.noise_m},
          {"views", views}};
}

nlohmann::json isolation_json(const recon::Isolation& iso, const std::vector<std::string>& names) {
  nlohmann::json planes = nlohmann::json::array();
  for (const recon::PlaneDecision& p : iso.planes)
    planes.push_back({{"view", names[p.view]},
                      {"normal", {p.plane[0], p.plane[1], p.plane[2]}},
                      {"offset_m", p.plane[3]},
                      {"cells", p.cells},
                      {"fraction", p.fraction},
                      {"wall_cells_kept", p.wall_cells},
                      {"cells_beneath", p.cells_beneath},
                      {"removed", p.removed},
                      {"reason", p.reason}});
  // The largest clusters, and every kept one; the rest only counted.
  constexpr size_t kListed = 20;
  nlohmann::json clusters = nlohmann::json::array();
  size_t unlisted = 0, unlisted_points = 0;
  for (size_t k = 0; k < iso.clusters.size(); ++k) {
    const recon::ClusterDecision& c = iso.clusters[k];
    if (k >= kListed && !c.kept) {
      ++unlisted;
      unlisted_points += c.points;
      continue;
    }
    clusters.push_back({{"points", c.points},
                        {"cells", c.cells},
                        {"centroid", {c.centroid.x(), c.centroid.y(), c.centroid.z()}},
                        {"views_aiming_at_it", c.votes},
                        {"kept", c.kept},
                        {"reason", c.reason}});
  }
  return {{"grid_m", iso.grid_m},
          {"plane_band_m", iso.plane_band_m},
          {"cluster_eps_m", iso.cluster_eps_m},
          {"cells", iso.cells},
          {"planes", planes},
          {"clusters", clusters},
          {"smaller_clusters_dropped", {{"count", unlisted}, {"points", unlisted_points}}},
          {"noise_cells_dropped", iso.noise_cells},
          {"low_cells", iso.low_cells},
          {"low_cells_dropped", iso.low_cells_dropped},
          {"points",
           {{"in", iso.points_in},
            {"after_planes", iso.points_after_planes},
            {"out", iso.points_out}}}};
}

nlohmann::json stats_json(const recon::DistanceStats& s) {
  return {{"mean_m", s.mean_m}, {"p95_m", s.p95_m}, {"max_m", s.max_m}, {"samples", s.samples}};
}

}  // namespace

ReconstructOutcome reconstruct_part(const ReconstructJob& job, Timings& timings,
                                    nlohmann::json& report) {
  ReconstructOutcome outcome;
  ReconstructSummary& summary = outcome.summary;
  PointCloud& merged = outcome.cloud;

  timings.start("load_and_filter");
  std::vector<LoadedView> views = load_views(job, job.capture, timings);
  PointCloud empty_scene;
  if (job.empty_scene)
    for (const LoadedView& v : load_views(job, *job.empty_scene, timings))
      empty_scene.points.insert(empty_scene.points.end(), v.cloud.points.begin(),
                                v.cloud.points.end());

  timings.start("clean");
  nlohmann::json cleaning = nlohmann::json::array();
  for (LoadedView& v : views) {
    timings.progress(static_cast<size_t>(&v - views.data()), views.size());
    nlohmann::json kept = {{"view", v.name}, {"deprojected", v.cloud.points.size()}};
    if (v.has_pose) {  // cleaning boxes and scenes are in the world frame
      if (job.crop) {
        v.cloud = recon::crop(v.cloud, job.crop->first, job.crop->second);
        kept["crop"] = v.cloud.points.size();
      }
      if (!empty_scene.points.empty()) {
        v.cloud = recon::subtract_scene(v.cloud, empty_scene, job.empty_scene_epsilon_m);
        kept["empty_scene"] = v.cloud.points.size();
      }
    }
    if (job.outliers) {
      v.cloud = recon::remove_outliers(v.cloud, *job.outliers);
      kept["outliers"] = v.cloud.points.size();
    }
    cleaning.push_back(kept);
  }
  report["cleaning"] = cleaning;

  // Isolation needs one frame. Views with a pose are in the world frame
  // already, off by the hand-eye error at most, so the part is found before
  // registration and only the part is registered: a table would hold most
  // of the points and leave the part's own shape to chance. Views without a
  // pose are isolated after registration instead.
  timings.start("isolate");
  // Each cloud in its own frame (the world's, or the camera's without a
  // pose), with the camera it came from: enough to measure its scale.
  std::vector<recon::View> own;
  std::vector<std::string> names;
  for (LoadedView& v : views) {
    own.push_back(
        {std::move(v.cloud), v.T_world_camera.translation(), v.T_world_camera.linear().col(2)});
    names.push_back(v.name);
  }
  const recon::DataScale scale = recon::measure_scale(own);
  report["scale"] = scale_json(scale, names);
  // An empty-scene capture has taken the supports away already; what is
  // left flat (a box's top) has nothing beneath it and must stay.
  recon::IsolateOptions isolate = job.isolate;
  if (!empty_scene.points.empty()) {
    isolate.planes.enabled = false;
    report["isolation_note"] = "supporting planes not searched: the empty scene removed them";
  }
  const bool all_posed =
      std::all_of(views.begin(), views.end(), [](const LoadedView& v) { return v.has_pose; });
  std::optional<recon::Isolation> isolated;
  std::vector<std::string> isolation_names = names;  // the views isolate_part saw
  if (all_posed) {
    isolated = recon::isolate_part(own, scale, isolate);
    own = std::move(isolated->views);
  }
  for (size_t i = 0; i < views.size(); ++i) views[i].cloud = std::move(own[i].cloud);

  timings.start("register");
  std::vector<recon::CapturedView> captured;
  captured.reserve(views.size());
  for (size_t i = 0; i < views.size(); ++i)
    captured.push_back({std::move(views[i].cloud), views[i].T_world_camera, views[i].has_pose,
                        i < scale.views.size() ? scale.views[i].noise_m : 0.0});
  StageProgress register_progress(timings);
  recon::RegisteredViews registered =
      recon::register_views(captured, registration_options(job), &register_progress);
  nlohmann::json registration = nlohmann::json::array();
  recon::DataScale accepted_scale = scale;
  accepted_scale.views.clear();
  for (const recon::ViewRegistration& r : registered.reports) {
    registration.push_back(
        registration_json(r, views[r.index].name, captured[r.index].T_world_camera));
    if (r.is_accepted()) {
      ++summary.views_used;
      accepted_scale.views.push_back(scale.views[r.index]);
    } else {
      ++summary.views_refused;
    }
  }
  report["registration"] = registration;
  switch (registered.colors) {
    case recon::MergedColors::none:
      report["colors"] = "none (no colour frames)";
      break;
    case recon::MergedColors::dropped:
      report["colors"] =
          "dropped: view " + views[registered.first_uncolored].name + " has no colour frame";
      break;
    case recon::MergedColors::kept:
      report["colors"] = "from the colour frames";
      break;
  }
  if (!all_posed) {
    timings.start("isolate");
    isolated = recon::isolate_part(registered.views, accepted_scale, isolate);
    isolation_names.clear();
    for (const recon::ViewRegistration& r : registered.reports)
      if (r.is_accepted()) isolation_names.push_back(names[r.index]);
    registered.views = std::move(isolated->views);
    // cloud.ply holds what the surface is made from.
    registered.merged = PointCloud{};
    for (const recon::View& v : registered.views) {
      registered.merged.points.insert(registered.merged.points.end(), v.cloud.points.begin(),
                                      v.cloud.points.end());
      registered.merged.colors.insert(registered.merged.colors.end(), v.cloud.colors.begin(),
                                      v.cloud.colors.end());
    }
    if (registered.colors != recon::MergedColors::kept) registered.merged.colors.clear();
  }
  report["isolation"] = isolation_json(*isolated, isolation_names);
  merged = std::move(registered.merged);
  summary.points = merged.points.size();
  if (merged.points.empty())
    throw InputError(
        "reconstruct: no points left in any view after cleaning and isolating the part; set "
        "clean.crop, or switch clean.planes.enabled / clean.clusters.enabled off (see the "
        "cleaning steps in the job)");

  timings.start("surface");
  recon::SurfaceReport surface;
  StageProgress surface_progress(timings);
  summary.mesh = recon::reconstruct_surface(registered.views, job.surface, &surface,
                                            &surface_progress, &accepted_scale);
  report["surface"] = {{"voxel_m", surface.voxel_m},
                       {"voxel_grown_to_max_points", surface.voxel_grown},
                       {"normal_radius_m", surface.normal_radius_m},
                       {"poisson_depth", surface.poisson_depth},
                       {"max_distance_m", surface.max_distance_m},
                       {"rim_distance_m", surface.rim_distance_m},
                       {"denoise_radius_m", surface.denoise_radius_m},
                       {"outlier_tolerance_m", surface.outlier_tolerance_m},
                       {"input_points", surface.input_points},
                       {"after_voxel", surface.after_voxel},
                       {"after_outliers", surface.after_outliers},
                       {"poisson_vertices", surface.poisson_vertices},
                       {"trimmed_by_density", surface.trimmed_by_density},
                       {"trimmed_by_distance", surface.trimmed_by_distance},
                       {"trimmed_at_rim", surface.trimmed_at_rim},
                       {"triangles", surface.triangles}};

  if (job.reference) {
    timings.start("accuracy");
    const Mesh truth = io::read_mesh(*job.reference);
    const recon::Accuracy a = recon::compare(summary.mesh, truth, 100000, 0.01);
    report["accuracy"] = {{"reference", describe_input(*job.reference)},
                          {"accuracy", stats_json(a.accuracy)},
                          {"completeness", stats_json(a.completeness)},
                          {"chamfer_m", a.chamfer_m},
                          {"hausdorff_m", a.hausdorff_m},
                          {"area_fraction_beyond_10mm", a.area_fraction_far}};
  }

  report["views_used"] = summary.views_used;
  report["views_refused"] = summary.views_refused;
  report["points"] = summary.points;
  report["mesh"] = {{"vertices", summary.mesh.vertices.size()},
                    {"triangles", summary.mesh.triangles.size()}};
  return outcome;
}

void stage_reconstruction(io::StagedOutput& out, const ReconstructOutcome& r) {
  out.stage("mesh.ply", io::to_ply(r.summary.mesh));
  out.stage("cloud.ply", io::to_ply(r.cloud));
}

ReconstructSummary run_reconstruct(const ReconstructJob& job, const std::filesystem::path& out_dir,
                                   Progress* progress) {
  Timings timings(progress);
  nlohmann::json report = {
      {"command", "reconstruct"},
      {"software", software()},
      {"options", {{"reconstruct", to_json(reconstruct_section_schema().encode(job))}}}};
  ReconstructOutcome outcome = reconstruct_part(job, timings, report);
  write_outputs(out_dir, report, timings,
                [&](io::StagedOutput& out) { stage_reconstruction(out, outcome); });
  return std::move(outcome.summary);
}

}  // namespace nde5d::pipeline
