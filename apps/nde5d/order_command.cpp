#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "job_flags.hpp"
#include "nde5d/pipeline/order_stage.hpp"

namespace nde5d::cli {

namespace {

constexpr FieldFlag kOrderFields[] = {
    {"--toolpath", "order.toolpath", FieldFlag::value},
    {"--method", "order.method", FieldFlag::value},
    {"--weight", "order.weight", FieldFlag::value},
    {"--lambda", "order.lambda", FieldFlag::value},
    {"--closed", "order.closed", FieldFlag::toggle},
    {"--keep-end", "order.keep_end", FieldFlag::toggle},
    {"--keep", "order.keep", FieldFlag::value},
    {"--time", "order.time_limit", FieldFlag::value},
    {"--seed", "order.seed", FieldFlag::value},
    {"--max-kicks", "order.max_kicks", FieldFlag::value},
    {"--toolpath-csv", "output.toolpath_csv", FieldFlag::value},
    {"--toolpath-json", "output.toolpath_json", FieldFlag::toggle},
};

void run_order(const JobFlags& f) {
  f.check_out();
  const pipeline::OrderJob job = pipeline::load_order_job(f.job_file(), f.overrides());
  const pipeline::OrderSummary s = pipeline::run_order(job, f.out);
  for (const order::Candidate& c : s.report.candidates)
    spdlog::info("{:<13} {:.6f} ({:.3f} s)", order::to_string(c.method), c.cost, c.seconds);
  spdlog::info("chose {}: {} waypoints, cost {:.6f}; wrote {}/{}, report.json",
               order::to_string(s.report.chosen), s.path.waypoints.size(), s.report.cost, f.out,
               fmt::join(job.files.names(s.path.waypoints.size()), ", "));
}

}  // namespace

void add_order_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<JobFlags>();
  CLI::App* cmd = app.add_subcommand("order", "Reorder a toolpath's waypoints (TSP organizer)");
  add_job_flags(*cmd, flags, kOrderFields);
  cmd->callback([flags, &action] { action = [flags] { run_order(*flags); }; });
}

}  // namespace nde5d::cli
