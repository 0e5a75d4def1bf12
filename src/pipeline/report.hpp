#pragma once
// Private to pipeline: what every stage's report.json shares.

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "nde5d/core/progress.hpp"
#include "nde5d/io/staged_output.hpp"
#include "nde5d/order/organizer.hpp"

namespace nde5d::pipeline {

/// Wall-clock seconds per named stage, in the order they ran; each stage is
/// also a step of the optional progress display.
class Timings {
 public:
  explicit Timings(Progress* progress = nullptr) : progress_(progress) {}
  /// Starts timing `stage`, ending (and completing the progress of) the previous one.
  void start(const std::string& stage);
  /// The running stage is `done` of `total` units through.
  void progress(size_t done, size_t total);
  /// Ends the running stage and returns {stage: seconds, ..., "total": s}.
  nlohmann::json finish();

 private:
  using Clock = std::chrono::steady_clock;
  nlohmann::json seconds_ = nlohmann::json::object();
  std::string running_;
  Progress* progress_ = nullptr;
  bool running_complete_ = false;  // its progress reached total already
  Clock::time_point since_{};
  Clock::time_point first_{};
};

/// Path, size and 64-bit XXH3 hash (`xxh3_64`) of an input file, so a report says
/// exactly which bytes it was made from.
nlohmann::json describe_input(const std::filesystem::path& path);

/// Commits files added to an output folder (`out` in OutputMode::add: the
/// view, the report page) with the folder's report.json staged again, its
/// `manifest` listing them too. Throws FileError if report.json is not JSON.
void commit_added(io::StagedOutput& out);

/// The organizer's choice and every candidate it weighed, in the weight's unit.
nlohmann::json order_report_json(const order::OrderReport& report);

/// The program and library version.
nlohmann::json software();

}  // namespace nde5d::pipeline
