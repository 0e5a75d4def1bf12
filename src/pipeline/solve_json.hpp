#pragma once
// Private to pipeline: solve.json as a JSON value, for report.json's robot section.

#include <nlohmann/json.hpp>

#include "nde5d/pipeline/solve_report.hpp"

namespace nde5d::pipeline {

nlohmann::ordered_json solve_json(const Toolpath& path, const kin::RobotModel& robot,
                                  const kin::PathSolution& solution, const kin::ScanTime& time,
                                  const kin::PathSolveOptions& solve,
                                  const kin::TimingOptions& timing);

}  // namespace nde5d::pipeline
