// `nde5d fuse`: the logs of a scan into the NDE image. Writes nde_points.ply,
// nde_mesh.ply, the C-scans and report.json, all or none.
// `nde5d simulate`: the logs of a simulated scan over known defects.

#include <spdlog/spdlog.h>

#include <memory>

#include "commands.hpp"
#include "job_flags.hpp"
#include "nde5d/pipeline/memory_budget.hpp"
#include "nde5d/pipeline/nde_stage.hpp"

namespace nde5d::cli {

namespace {

constexpr FieldFlag kFuseFields[] = {
    {"--mesh", "mesh.path", FieldFlag::value},
    {"--units", "mesh.units", FieldFlag::value},
    {"--toolpath", "toolpath", FieldFlag::value},
    {"--poses", "fuse.poses", FieldFlag::value},
    {"--readings", "fuse.readings", FieldFlag::value},
    {"--value", "fuse.value", FieldFlag::value},
    {"--clock-offset", "fuse.clock_offset", FieldFlag::value},
    {"--standoff", "fuse.standoff", FieldFlag::value},
    {"--standoff-tolerance", "fuse.standoff_tolerance", FieldFlag::value},
    {"--footprint", "fuse.footprint", FieldFlag::value},
    {"--colormap", "fuse.normalization.colormap", FieldFlag::value},
    {"--limits", "fuse.normalization.limits", FieldFlag::value},
};

constexpr FieldFlag kSimulateFields[] = {
    {"--mesh", "mesh.path", FieldFlag::value},
    {"--units", "mesh.units", FieldFlag::value},
    {"--toolpath", "toolpath", FieldFlag::value},
    {"--scan-speed", "simulate.scan_speed", FieldFlag::value},
    {"--reading-rate", "simulate.reading_rate", FieldFlag::value},
    {"--pose-rate", "simulate.pose_rate", FieldFlag::value},
    {"--clock-offset", "simulate.clock_offset", FieldFlag::value},
    {"--seed", "simulate.seed", FieldFlag::value},
};

void run_fuse(const JobFlags& f) {
  f.check_out();
  const pipeline::FuseJob job =
      f.naming_flags([&] { return pipeline::load_fuse_job(f.job_file(), f.overrides()); });
  pipeline::check_memory_budget(pipeline::estimate_fuse_memory(job),
                                pipeline::parse_memory_budget(f.max_memory));
  // A channel or defect the files contradict is found only once they are read.
  const pipeline::FuseSummary s =
      f.naming_flags([&] { return pipeline::run_fuse(job, f.out, terminal_progress().get()); });
  std::string aside;
  for (const auto& [reason, count] : s.set_aside_by_reason)
    aside += (aside.empty() ? "" : ", ") + std::to_string(count) + " " + reason;
  spdlog::info("{} readings: {} imaged, {} set aside{}{}{}", s.readings_in, s.imaged, s.set_aside,
               aside.empty() ? "" : " (", aside, aside.empty() ? "" : ")");
  spdlog::info("clock offset {:.4f} s ± {:.4f} s ({}); values {:.4g} .. {:.4g}; {} C-scan(s)",
               s.clock.offset_s, s.clock.uncertainty_s, s.clock.method, s.range.low, s.range.high,
               s.cscans);
  spdlog::info("wrote {} files to {}", s.files.size(), f.out);
  if (s.imaged == 0)
    spdlog::warn("no reading was imaged: every one was set aside (see report.json nde.set_aside)");
}

void run_simulate(const JobFlags& f) {
  f.check_out();
  const pipeline::SimulateJob job =
      f.naming_flags([&] { return pipeline::load_simulate_job(f.job_file(), f.overrides()); });
  const pipeline::SimulateSummary s = pipeline::run_simulate(job, f.out, terminal_progress().get());
  spdlog::info("simulated {:.1f} s of scanning: {} poses, {} readings, {} defects", s.duration_s,
               s.poses, s.readings, s.defects);
  spdlog::info("wrote {}/poses.csv, readings.csv, truth.json, report.json", f.out);
}

}  // namespace

void add_fuse_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<JobFlags>();
  CLI::App* cmd = app.add_subcommand(
      "fuse", "The NDE image: readings placed on the part from a pose log and a readings log");
  add_job_flags(*cmd, flags, kFuseFields);
  add_max_memory_flag(*cmd, flags);
  cmd->callback([flags, &action] { action = [flags] { run_fuse(*flags); }; });
}

void add_simulate_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<JobFlags>();
  CLI::App* cmd =
      app.add_subcommand("simulate", "Logs of a simulated scan of a toolpath over known defects");
  add_job_flags(*cmd, flags, kSimulateFields);
  cmd->callback([flags, &action] { action = [flags] { run_simulate(*flags); }; });
}

}  // namespace nde5d::cli
