#include "nde5d/pipeline/plan_stage.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <optional>

#include "certificate_json.hpp"
#include "job_schema.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/staged_output.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/motion/cell.hpp"
#include "nde5d/motion/check.hpp"
#include "nde5d/motion/link.hpp"
#include "nde5d/order/organizer.hpp"
#include "nde5d/order/raster_order.hpp"
#include "nde5d/plan/coverage.hpp"
#include "nde5d/plan/planner.hpp"
#include "nde5d/raycast/scene.hpp"
#include "report.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace {

nlohmann::json mesh_json(const io::MeshReport& r, const Mesh& mesh) {
  const auto [lo, hi] = bounding_box(mesh);
  return {{"vertices", r.vertices},
          {"triangles", r.triangles},
          {"vertices_in_file", r.vertices_in_file},
          {"triangles_in_file", r.triangles_in_file},
          {"degenerate_faces_removed", r.degenerate_faces_removed},
          {"duplicate_faces_removed", r.duplicate_faces_removed},
          {"vertices_welded", r.vertices_welded},
          {"faces_flipped", r.faces_flipped},
          {"boundary_edges", r.boundary_edges},
          {"non_manifold_edges", r.non_manifold_edges},
          {"components", r.components},
          {"is_closed", r.is_closed},
          {"bounds_m", {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}}}};
}

nlohmann::json spacing_json(const plan::SpacingStats& s) {
  return {{"pairs", s.count},
          {"mean_m", s.mean_m},
          {"p05_m", s.p05_m},
          {"p95_m", s.p95_m},
          {"max_deviation", s.max_deviation}};
}

nlohmann::json coverage_json(const plan::CoverageReport& c, const plan::CoverageOptions& o) {
  nlohmann::json j = {
      {"fraction", c.fraction},
      {"largest_gap_m", c.largest_gap_m},
      {"largest_gap_at", {c.largest_gap_at.x(), c.largest_gap_at.y(), c.largest_gap_at.z()}},
      {"footprint_m", c.footprint_m},
      {"footprint_axes_m", c.footprint_axes_m},
      {"footprint", o.ellipse_m     ? "plan.coverage.ellipse"
                    : o.footprint_m ? "plan.coverage.footprint"
                                    : "default (0.75 x the largest step)"},
      {"region_faces", c.region_faces},
      {"region_area_m2", c.region_area_m2},
      {"covered_area_m2", c.covered_area_m2},
      {"row_overlap", c.row_overlap},
      {"spacing", {{"along", spacing_json(c.along)}, {"across", spacing_json(c.across)}}}};
  if (o.min_fraction) {
    j["min_coverage"] = *o.min_fraction;
    j["ok"] = c.fraction >= *o.min_fraction;
  }
  return j;
}

// coverage.ply's colours: grey where covered, red to orange where not.
Eigen::Vector3d coverage_colour(float covered) {
  return covered >= 1.0F ? Eigen::Vector3d(0.75, 0.75, 0.75)
                         : Eigen::Vector3d(0.9, 0.15 + 0.6 * covered, 0.15);
}

// The plan's counts and lengths, after it is ordered, linked and (or not) certified.
PlanOutcome finish(PlanOutcome& outcome, const plan::PlanResult& planned, nlohmann::json& report) {
  PlanSummary& summary = outcome.summary;
  summary.length = path_length(summary.path);

  nlohmann::json approaches = nlohmann::json::array();
  for (const plan::ApproachStats& s : planned.approaches) {
    summary.rays += s.rays;
    summary.hits += s.hits;
    summary.misses += s.misses;
    summary.back_faces += s.back_faces;
    approaches.push_back({{"rays", s.rays},
                          {"hits", s.hits},
                          {"misses", s.misses},
                          {"back_faces", s.back_faces},
                          {"grazing_hits", s.grazing_hits},
                          {"claimed_by_other", s.claimed_by_other},
                          {"outside_region", s.outside_region},
                          {"region_faces", s.region_faces},
                          {"misses_per_row", s.misses_per_row}});
  }
  report["rays"] = summary.rays;
  report["hits"] = summary.hits;
  report["misses"] = summary.misses;
  report["back_faces"] = summary.back_faces;
  report["waypoints"] = summary.path.waypoints.size();
  report["path_length_m"] = {{"surface", summary.length.surface_m},
                             {"transit", summary.length.transit_m},
                             {"total", summary.length.total_m()}};
  report["approaches"] = approaches;
  if (summary.back_faces > 0 && summary.hits == 0)
    report["warnings"].push_back(
        "every hit was on a back face: the mesh's normals may face away from the approaches "
        "(set plan.back_faces: keep, or check the winding)");
  return std::move(outcome);
}

// Coverage of the path's readings on the part (when every approach casts
// rays and the options allow measuring it): into report.json and the
// outcome, with each face's covered share for coverage.ply.
void measure_plan_coverage(const PlanJob& job, const plan::PlanOptions& options, const Mesh& part,
                           const raycast::Scene& scene, PlanOutcome& outcome, Timings& timings,
                           nlohmann::json& report) {
  const bool all_raycast =
      std::all_of(job.plan.approaches.begin(), job.plan.approaches.end(),
                  [](const plan::Approach& a) { return a.mode == plan::ApproachMode::raycast; });
  if (!all_raycast || !plan::can_measure_coverage(job.plan)) return;
  timings.start("coverage");
  plan::CoverageReport coverage = plan::measure_coverage(
      part, scene, options.approaches, outcome.summary.path, job.plan.standoff_m, job.plan.coverage,
      job.plan.back_faces == plan::BackFaces::keep);
  report["coverage"] = coverage_json(coverage, job.plan.coverage);
  outcome.summary.coverage = coverage.fraction;
  outcome.summary.min_coverage = job.plan.coverage.min_fraction;
  outcome.face_coverage = std::move(coverage.face_coverage);
}

}  // namespace

PlanOutcome plan_in_cell(const PlanJob& job, const motion::Cell& cell, Timings& timings,
                         nlohmann::json& report) {
  PlanOutcome outcome;
  plan::PlanOptions options = job.plan;
  resolve_face_regions(options, cell.mesh(0), nullptr);
  timings.start("raycast");
  plan::PlanResult planned = plan::plan_toolpath(&cell.mesh(0), &cell.scene(0), options);
  timings.start("order");
  outcome.summary.path = order::order_rows(std::move(planned.path), job.order);
  measure_plan_coverage(job, options, cell.mesh(0), cell.scene(0), outcome, timings, report);
  return finish(outcome, planned, report);
}

void record_certificate(const motion::Certificate& c, const PlanJob& job, PlanOutcome& outcome,
                        nlohmann::json& report) {
  const nlohmann::ordered_json certificate_file = certificate_json(c, safety_of(job));
  outcome.certificate_json = certificate_file.dump(2) + "\n";
  PlanSummary& summary = outcome.summary;
  summary.is_checked = true;
  summary.violations = c.violations.size();
  // Keys sorted like the rest of report.json; certificate.json keeps its
  // order and has every violation and every move's assumed motion.
  nlohmann::json certificate = certificate_file;
  certificate.erase("violations");
  if (certificate.contains("commanded_motion")) {
    certificate["commanded_motion"].erase("move");
    certificate["commanded_motion"].erase("zone");
  }
  certificate["violation_count"] = c.violations.size();
  certificate["probe"] = job.motion ? "motion.probe" : "default (no motion: section)";
  certificate["motion"] = c.arm ? "as commanded, with the arm (robot: and post:)"
                                : "straight moves of the probe (no robot: section)";
  report["certificate"] = std::move(certificate);
  if (!c.ok() && !summary.is_linked)
    report["warnings"].push_back(
        "the path is not linked (no motion: section, or motion.link: false): its row changes "
        "and transits are straight moves, and the certificate lists where they are unsafe");
}

motion::SafetyOptions safety_of(const PlanJob& job) {
  if (job.motion) return job.motion->link.safety;
  motion::SafetyOptions safety;
  safety.standoff_m = job.plan.standoff_m;
  return safety;
}

motion::Cell part_cell(const PlanJob& job, Mesh part, Timings& timings,
                       std::optional<raycast::Scene> part_scene) {
  std::vector<motion::NamedMesh> obstacles;
  if (!job.obstacles.empty()) timings.start("load");
  for (const MeshSource& o : job.obstacles)
    obstacles.push_back(
        {o.path.filename().string(), io::read_mesh(o.path, {units::length_scale(o.units)})});
  timings.start("cell");  // the obstacles' scenes (and the part's, if not given), fold index
  return motion::Cell(std::move(part), std::move(part_scene), std::move(obstacles));
}

Toolpath link_rows(const Toolpath& path, const motion::Cell& cell, const motion::LinkOptions& link,
                   nlohmann::json& report) {
  motion::LinkResult linked = motion::link_toolpath(path, cell, link);
  const motion::LinkReport& l = linked.report;
  report["link"] = {{"rows_entered", l.rows_entered},
                    {"transits_direct", l.transits_direct},
                    {"transits_retracted", l.transits_retracted},
                    {"candidates_checked", l.candidates_checked},
                    {"scan_moves_subdivided", l.scan_moves_subdivided},
                    {"waypoints_inserted", l.waypoints_inserted},
                    {"rows_split", l.rows_split},
                    {"waypoints_unfit", l.waypoints_unfit},
                    {"leads_lengthened", l.leads_lengthened},
                    {"transits_deferred", l.transits_deferred},
                    {"row_gaps", l.row_gaps},
                    {"transit_length_m", l.transit_length_m}};
  if (l.waypoints_unfit > 0)
    report["warnings"].push_back(
        fmt::format("{} surface waypoints left out: the probe body or its lead move does "
                    "not fit there (motion.unfit_waypoints: drop); report.json coverage "
                    "counts the holes",
                    l.waypoints_unfit));
  return std::move(linked.path);
}

PlanOutcome plan_part(const PlanJob& job, std::optional<Mesh> given_mesh,
                      const TimeWeight& time_weight, Timings& timings, nlohmann::json& report,
                      bool certify) {
  timings.start("load");
  PlanOutcome outcome;
  std::optional<Mesh> mesh;
  std::optional<raycast::Scene> scene;
  plan::PlanOptions options = job.plan;
  if (given_mesh) {
    mesh = std::move(given_mesh);
    resolve_face_regions(options, *mesh, nullptr);
  } else if (job.mesh) {
    io::MeshReport mesh_report;
    io::MeshReadOptions read{units::length_scale(job.mesh->units), needs_face_origins(options)};
    mesh = io::read_mesh(job.mesh->path, read, &mesh_report);
    report["inputs"]["mesh"] = describe_input(job.mesh->path);
    report["mesh"] = mesh_json(mesh_report, *mesh);
    resolve_face_regions(options, *mesh, &mesh_report);
  }
  for (const plan::Approach& a : options.approaches)
    if (a.region_mesh)
      report["inputs"]["region_meshes"].push_back(describe_input(a.region_mesh->path));
    else if (!a.faces_file.empty())
      report["inputs"]["faces_files"].push_back(describe_input(a.faces_file));
  if (mesh) {
    timings.start("bvh");
    scene.emplace(*mesh);
  }

  timings.start("raycast");
  plan::PlanResult planned =
      plan::plan_toolpath(mesh ? &*mesh : nullptr, scene ? &*scene : nullptr, options);

  timings.start("order");
  PlanSummary& summary = outcome.summary;
  summary.path = order::order_rows(std::move(planned.path), job.order);
  if (job.organize) {
    order::OrderOptions options = *job.organize;
    if (options.weight == order::Weight::time && time_weight)
      options.time_cost = time_weight(summary.path);
    order::OrderReport order_report;
    summary.path = order::organize(std::move(summary.path), options, &order_report);
    report["order"] = order_report_json(order_report);
  }
  if (mesh) {
    // Link the rows into a path the robot can run, and certify it: the
    // checker re-derives every distance from the meshes.
    for (const MeshSource& o : job.obstacles)
      report["inputs"]["obstacles"].push_back(describe_input(o.path));
    // The planner's scene of the part is the cell's: one BVH for both. The
    // vertex normals were the planner's; nothing after it reads them.
    std::vector<Eigen::Vector3d>().swap(mesh->vertex_normals);
    motion::Cell cell = part_cell(job, std::move(*mesh), timings, std::move(scene));
    const motion::SafetyOptions safety = safety_of(job);
    if (job.motion && job.motion->is_linked) {
      timings.start("link");
      // With a robot (certified after solving), a transit no Cartesian
      // alternative clears is left to the solve's joint-space planner.
      motion::LinkOptions link = job.motion->link;
      link.defer_blocked_transits = !certify;
      summary.path = link_rows(summary.path, cell, link, report);
    }
    summary.is_linked = job.motion && job.motion->is_linked;
    // Coverage of the readings the path takes (after linking, which leaves
    // out waypoints the probe does not fit at and inserts others).
    measure_plan_coverage(job, options, cell.mesh(0), cell.scene(0), outcome, timings, report);
    if (certify) {
      timings.start("check");
      record_certificate(motion::check_path(summary.path, cell, safety), job, outcome, report);
    }
    // The part for coverage.ply; its scene and indices are freed here.
    if (!outcome.face_coverage.empty()) outcome.coverage_part = std::move(cell).release_part();
  }
  return finish(outcome, planned, report);
}

void stage_toolpath_files(io::StagedOutput& out, const Toolpath& path, const ToolpathFiles& files) {
  for (const std::string& name : files.names(path.waypoints.size()))
    out.stage(name, name == "toolpath.npy"   ? io::toolpath_to_npy(path)
                    : name == "toolpath.csv" ? io::toolpath_to_csv(path)
                                             : io::toolpath_to_json(path));
}

void stage_toolpath(io::StagedOutput& out, const PlanOutcome& planned, const ToolpathFiles& files,
                    bool with_certificate) {
  stage_toolpath_files(out, planned.summary.path, files);
  if (with_certificate && !planned.certificate_json.empty())
    out.stage("certificate.json", planned.certificate_json);
  if (planned.coverage_part)
    io::write_face_values_ply(out.stage_path("coverage.ply"), *planned.coverage_part,
                              planned.face_coverage, "coverage", coverage_colour);
}

PlanSummary run_plan(const PlanJob& job, const std::filesystem::path& out_dir, Progress* progress) {
  Timings timings(progress);
  nlohmann::json report = {
      {"command", "plan"}, {"software", software()}, {"options", to_json(encode_plan_job(job))}};
  PlanOutcome outcome = plan_part(job, std::nullopt, {}, timings, report);
  write_outputs(out_dir, report, timings,
                [&](io::StagedOutput& out) { stage_toolpath(out, outcome, job.files); });
  for (const auto& w : report.value("warnings", nlohmann::json::array()))
    outcome.summary.warnings.push_back(w.get<std::string>());
  return std::move(outcome.summary);
}

}  // namespace nde5d::pipeline
