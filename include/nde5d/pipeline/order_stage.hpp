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

/// Reads job.toolpath (toolpath.csv), organizes it, and writes
/// `toolpath.csv`, `toolpath.json` and `report.json` (every candidate's
/// cost and the chosen one) into `out_dir`, all or none.
OrderSummary run_order(const OrderJob& job, const std::filesystem::path& out_dir);

}  // namespace nde5d::pipeline
