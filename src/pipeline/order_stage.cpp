#include "nde5d/pipeline/order_stage.hpp"

#include "job_schema.hpp"
#include "nde5d/io/staged_output.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "report.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

OrderSummary run_order(const OrderJob& job, const std::filesystem::path& out_dir) {
  Timings timings;
  nlohmann::json report = {{"command", "order"},
                           {"software", software()},
                           {"options",
                            {{"order", to_json(order_section_schema().encode(job))},
                             {"output", to_json(output_section_schema().encode(job.files))}}}};
  timings.start("load");
  Toolpath in = io::read_toolpath(job.toolpath);
  report["inputs"]["toolpath"] = describe_input(job.toolpath);
  const PathLength before = path_length(in);

  timings.start("order");
  OrderSummary summary;
  summary.path = order::organize(std::move(in), job.options, &summary.report);

  timings.start("write");
  io::StagedOutput out(out_dir);
  stage_toolpath_files(out, summary.path, job.files);
  const PathLength after = path_length(summary.path);
  report["waypoints"] = summary.path.waypoints.size();
  report["order"] = order_report_json(summary.report);
  report["path_length_m"] = {{"surface", after.surface_m},
                             {"transit", after.transit_m},
                             {"total", after.total_m()},
                             {"input_total", before.total_m()}};
  report["timings"] = timings.finish();
  report["manifest"] = out.manifest();
  out.stage("report.json", report.dump(2) + "\n");
  out.commit();
  return summary;
}

}  // namespace nde5d::pipeline
