#pragma once
// Private to pipeline: solve.json as a JSON value, also report.json's robot section.

#include <nlohmann/json.hpp>

#include "nde5d/pipeline/solve_report.hpp"

namespace nde5d::pipeline {

/// Reachability, the lists, configuration per segment and the scan time
/// (the options are report.json's `options.robot`).
nlohmann::ordered_json solve_json(const Toolpath& path, const kin::RobotModel& robot,
                                  const kin::PathSolution& solution, const kin::ScanTime& time);

}  // namespace nde5d::pipeline
