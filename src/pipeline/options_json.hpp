#pragma once
// Private to pipeline: the decoded options as JSON (SI units) for report.json.

#include <nlohmann/json.hpp>

#include "nde5d/pipeline/job.hpp"

namespace nde5d::pipeline {

nlohmann::json to_json(const PlanJob& job);
nlohmann::json to_json(const order::OrderOptions& options);

}  // namespace nde5d::pipeline
