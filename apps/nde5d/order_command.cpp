#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "job_flags.hpp"
#include "nde5d/pipeline/order_stage.hpp"

namespace nde5d::cli {

namespace {

constexpr FieldFlag kOrderFields[] = {
    {"--toolpath", "order.toolpath", FieldFlag::value, "toolpath.csv to reorder"},
    {"--method", "order.method", FieldFlag::value,
     "auto | zigzag | line_by_line | greedy | local_search | exact"},
    {"--weight", "order.weight", FieldFlag::value, "distance | pose"},
    {"--lambda", "order.lambda", FieldFlag::value, "Pose weight: metres per radian of rotation"},
    {"--closed", "order.closed", FieldFlag::toggle, "Return to the first waypoint"},
    {"--keep-end", "order.keep_end", FieldFlag::toggle, "The last waypoint stays last"},
    {"--keep", "order.keep", FieldFlag::value, "nothing | segments | rows: runs kept intact"},
    {"--time", "order.time_limit", FieldFlag::value, "Local-search budget, e.g. 10 or '2 min'"},
    {"--seed", "order.seed", FieldFlag::value, "Random seed of the local search"},
    {"--max-kicks", "order.max_kicks", FieldFlag::value,
     "Kick budget; with it the result is the same on every machine"},
};

void run_order(const JobFlags& f) {
  const pipeline::OrderJob job = pipeline::load_order_job(f.job_file(), f.overrides());
  const pipeline::OrderSummary s = pipeline::run_order(job, f.out);
  for (const order::Candidate& c : s.report.candidates)
    spdlog::info("{:<13} {:.6f} ({:.3f} s)", order::to_string(c.method), c.cost, c.seconds);
  spdlog::info(
      "chose {}: {} waypoints, cost {:.6f}; wrote {}/toolpath.csv, toolpath.json, report.json",
      order::to_string(s.report.chosen), s.path.waypoints.size(), s.report.cost, f.out);
}

}  // namespace

void add_order_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<JobFlags>();
  CLI::App* cmd = app.add_subcommand("order", "Reorder a toolpath's waypoints (TSP organizer)");
  add_job_flags(*cmd, flags, kOrderFields);
  cmd->callback([flags, &action] { action = [flags] { run_order(*flags); }; });
}

}  // namespace nde5d::cli
