#pragma once
// Private to pipeline: what every stage's report.json shares.

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "nde5d/order/organizer.hpp"

namespace nde5d::pipeline {

/// Wall-clock seconds per named stage, in the order they ran.
class Timings {
 public:
  /// Starts timing `stage`, ending the previous one.
  void start(const std::string& stage);
  /// Ends the running stage and returns {stage: seconds, ..., "total": s}.
  nlohmann::json finish();

 private:
  using Clock = std::chrono::steady_clock;
  nlohmann::json seconds_ = nlohmann::json::object();
  std::string running_;
  Clock::time_point since_{};
  Clock::time_point first_{};
};

/// Path, size and 64-bit FNV-1a hash of an input file, so a report says
/// exactly which bytes it was made from.
nlohmann::json describe_input(const std::filesystem::path& path);

/// The organizer's choice and every candidate it weighed, in the weight's unit.
nlohmann::json order_report_json(const order::OrderReport& report);

/// The program and library version.
nlohmann::json software();

}  // namespace nde5d::pipeline
