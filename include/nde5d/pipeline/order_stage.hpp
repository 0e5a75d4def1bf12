#pragma once
// `nde5d order`: a toolpath in, the same waypoints in a better order out.

#include <filesystem>

#include "nde5d/order/organizer.hpp"
#include "nde5d/pipeline/job.hpp"

namespace nde5d::pipeline {

struct OrderSummary {
  Toolpath path;
  order::OrderReport report;
};

/// Reads job.toolpath (.npy or .csv), organizes it, and writes the toolpath
/// files job.files names (toolpath.npy, and toolpath.csv for a path a person
/// opens) and `report.json` (every candidate's cost and the chosen one) into
/// `out_dir`, all or none.
OrderSummary run_order(const OrderJob& job, const std::filesystem::path& out_dir);

}  // namespace nde5d::pipeline
