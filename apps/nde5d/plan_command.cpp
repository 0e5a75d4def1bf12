#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "job_flags.hpp"
#include "nde5d/core/enum_names.hpp"
#include "nde5d/pipeline/memory_budget.hpp"
#include "nde5d/pipeline/plan_stage.hpp"
#include "nde5d/pipeline/run_stage.hpp"

namespace nde5d::cli {

namespace {

constexpr FieldFlag kPlanFields[] = {
    {"--mesh", "mesh.path", FieldFlag::value},
    {"--units", "mesh.units", FieldFlag::value},
    {"--standoff", "plan.standoff", FieldFlag::value},
    {"--orientation", "plan.orientation", FieldFlag::value},
    {"--order", "plan.order", FieldFlag::value},
    {"--back-faces", "plan.back_faces", FieldFlag::value},
    {"--crease-angle", "plan.crease_angle", FieldFlag::value},
    {"--origin", "plan.approaches[0].origin", FieldFlag::list},
    {"--look-at", "plan.approaches[0].look_at", FieldFlag::list},
    {"--up", "plan.approaches[0].up", FieldFlag::list},
    {"--size", "plan.approaches[0].size", FieldFlag::list},
    {"--resolution", "plan.approaches[0].resolution", FieldFlag::list},
    {"--step", "plan.approaches[0].step", FieldFlag::list},
    {"--max-distance", "plan.approaches[0].max_distance", FieldFlag::value},
    {"--mode", "plan.approaches[0].mode", FieldFlag::value},
    {"--toolpath-csv", "output.toolpath_csv", FieldFlag::value},
    {"--toolpath-json", "output.toolpath_json", FieldFlag::toggle},
};

// The run's own flags: the files of the path it writes.
constexpr FieldFlag kRunFields[] = {
    {"--toolpath-csv", "output.toolpath_csv", FieldFlag::value},
    {"--toolpath-json", "output.toolpath_json", FieldFlag::toggle},
};

// A linked path must be safe, and a plan must reach the coverage its job
// asks for: either failing fails the command (exit 3, with every output
// written to look at), after both are said. An unlinked path only warns.
void judge_plan(const pipeline::PlanSummary& s, const std::string& out) {
  bool failed = false;
  if (s.is_checked && s.violations == 0) {
    spdlog::info("certificate: no violations");
  } else if (s.is_checked && !s.is_linked) {
    spdlog::warn(
        "certificate: {} violations on the unlinked path (row changes and transits are straight "
        "moves); add a motion: section to link and certify it; see {}/certificate.json",
        s.violations, out);
  } else if (s.is_checked) {
    spdlog::error("certificate: {} violations on the linked path; see {}/certificate.json",
                  s.violations, out);
    failed = true;
  }
  if (s.is_coverage_short()) {
    spdlog::error(
        "coverage: {:.2f} % of the region, below plan.coverage.min_coverage {:.2f} %; see "
        "{}/coverage.ply and report.json coverage",
        100.0 * *s.coverage, 100.0 * *s.min_coverage, out);
    failed = true;
  } else if (s.coverage) {
    spdlog::info("coverage: {:.2f} % of the region", 100.0 * *s.coverage);
  }
  if (failed) throw ExitStatus{3};
}

void run_plan(const JobFlags& f) {
  f.check_out();
  const pipeline::PlanJob job = pipeline::load_plan_job(f.job_file(), f.overrides());
  pipeline::check_memory_budget(pipeline::estimate_plan_memory(job),
                                pipeline::parse_memory_budget(f.max_memory));
  const pipeline::PlanSummary s = pipeline::run_plan(job, f.out, terminal_progress().get());
  spdlog::info(
      "{} rays: {} waypoints, {} misses, {} back faces; path {:.6f} m ({:.6f} m on the surface)",
      s.rays, s.path.waypoints.size(), s.misses, s.back_faces, s.length.total_m(),
      s.length.surface_m);
  spdlog::info("wrote {}/{}, {}report.json", f.out,
               fmt::join(job.files.names(s.path.waypoints.size()), ", "),
               s.coverage ? "coverage.ply, " : "");
  for (const std::string& w : s.warnings) spdlog::warn("{}", w);
  judge_plan(s, f.out);
}

}  // namespace

void add_plan_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<JobFlags>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Plan surface waypoints from approach ray grids and order them in rows");
  add_job_flags(*cmd, flags, kPlanFields);
  add_max_memory_flag(*cmd, flags);
  cmd->callback([flags, &action] { action = [flags] { run_plan(*flags); }; });
}

void run_job(const JobFlags& f) {
  f.check_out();
  const pipeline::Job job = pipeline::load_job(f.job_file(), f.overrides());
  // The stages run one after the other: each has its own peak.
  const double budget = pipeline::parse_memory_budget(f.max_memory);
  if (job.plan) pipeline::check_memory_budget(pipeline::estimate_plan_memory(*job.plan), budget);
  if (job.fuse) pipeline::check_memory_budget(pipeline::estimate_fuse_memory(*job.fuse), budget);
  pipeline::RunControl control;
  if (!f.from.empty()) control.from = enum_from_name<pipeline::RunStage>(f.from);
  const pipeline::RunSummary s = pipeline::run_job(job, f.out, terminal_progress().get(), control);
  if (s.reconstruct)
    spdlog::info("reconstructed: {} views used, {} refused; mesh of {} triangles",
                 s.reconstruct->views_used, s.reconstruct->views_refused,
                 s.reconstruct->mesh.triangles.size());
  if (s.plan)
    spdlog::info("planned: {} waypoints, path {:.6f} m ({:.6f} m on the surface)",
                 s.plan->path.waypoints.size(), s.plan->length.total_m(), s.plan->length.surface_m);
  if (s.reconstruct) spdlog::info("wrote {}/mesh.ply, cloud.ply", f.out);
  if (s.plan)
    spdlog::info("wrote {}/{}, certificate.json{}", f.out,
                 fmt::join(job.files.names(s.plan->path.waypoints.size()), ", "),
                 s.plan->coverage ? ", coverage.ply" : "");
  if (s.robot)
    spdlog::info("robot: {} unreachable waypoints; scan time {:.1f} s; wrote {}/joints.csv",
                 s.unreachable, s.scan_time_s, f.out);
  if (s.simulate)
    spdlog::info("simulated {:.1f} s of scanning: {} poses, {} readings, {} defects",
                 s.simulate->duration_s, s.simulate->poses, s.simulate->readings,
                 s.simulate->defects);
  if (s.fuse)
    spdlog::info("NDE image: {} readings, {} imaged, {} set aside; clock offset {:.4f} s ({})",
                 s.fuse->readings_in, s.fuse->imaged, s.fuse->set_aside, s.fuse->clock.offset_s,
                 s.fuse->clock.method);
  if (s.fuse && s.fuse->imaged == 0)
    spdlog::warn("no reading was imaged: every one was set aside (see report.json nde.set_aside)");
  spdlog::info("wrote {}/report.json", f.out);
  if (!f.no_view) write_view(f.out);
  write_report(f.out, f.report);
  for (const std::string& w : s.warnings) spdlog::warn("{}", w);
  if (s.plan) judge_plan(*s.plan, f.out);
}

void add_run_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<JobFlags>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Run a job file: every stage it has a section for, into one folder");
  cmd->add_option("job", flags->job, "Job file (YAML)")->required()->check(CLI::ExistingFile);
  add_job_flags(*cmd, flags, kRunFields, false);
  add_max_memory_flag(*cmd, flags);
  cmd->add_flag("--no-view", flags->no_view, "Do not write scene.html (the run's 3D view)");
  cmd->add_option("--from", flags->from,
                  "Rerun from this stage on; earlier stages unchanged since the last run in the "
                  "folder are reused (by default every unchanged one is)")
      ->check(CLI::IsMember({"reconstruct", "plan", "solve", "post", "simulate", "fuse", "view"}));
  cmd->add_option("--report", flags->report,
                  "The page a person reads: report.md with its pictures, report.html (one file), "
                  "or none")
      ->capture_default_str()
      ->check(CLI::IsMember({"md", "html", "none"}));
  cmd->callback([flags, &action] { action = [flags] { run_job(*flags); }; });
}

}  // namespace nde5d::cli
