#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "job_flags.hpp"
#include "nde5d/pipeline/reconstruct_stage.hpp"

namespace nde5d::cli {

namespace {

constexpr FieldFlag kReconstructFields[] = {
    {"--capture", "reconstruct.capture", FieldFlag::value},
    {"--reference", "reconstruct.reference", FieldFlag::value},
    {"--empty-scene", "reconstruct.clean.empty_scene", FieldFlag::value},
    {"--poisson-depth", "reconstruct.surface.poisson_depth", FieldFlag::value},
    {"--voxel", "reconstruct.surface.voxel", FieldFlag::value},
};

void run_reconstruct(const JobFlags& f) {
  f.check_out();
  const pipeline::ReconstructJob job = pipeline::load_reconstruct_job(f.job_file(), f.overrides());
  const pipeline::ReconstructSummary s =
      pipeline::run_reconstruct(job, f.out, terminal_progress().get());
  spdlog::info("{} views used, {} refused; {} points; mesh of {} triangles", s.views_used,
               s.views_refused, s.points, s.mesh.triangles.size());
  spdlog::info("wrote {}/mesh.ply, cloud.ply, report.json", f.out);
}

}  // namespace

void add_reconstruct_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<JobFlags>();
  CLI::App* cmd =
      app.add_subcommand("reconstruct",
                         "Reconstruct the part's mesh from depth frames (filters, registration, "
                         "cleaning, Poisson surface)");
  add_job_flags(*cmd, flags, kReconstructFields);
  cmd->callback([flags, &action] { action = [flags] { run_reconstruct(*flags); }; });
}

}  // namespace nde5d::cli
