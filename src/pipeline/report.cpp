#include "report.hpp"
#include "stages.hpp"

#include <xxhash.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <vector>

#include "nde5d/core/error.hpp"
#include "nde5d/io/toolpath_io.hpp"

namespace nde5d::pipeline {

void Timings::start(const std::string& stage) {
  const auto now = Clock::now();
  if (running_.empty() && seconds_.empty()) first_ = now;
  if (!running_.empty()) {
    seconds_[running_] =
        seconds_.value(running_, 0.0) + std::chrono::duration<double>(now - since_).count();
    if (!running_complete_) report_progress(progress_, running_, 1, 1);
  }
  running_ = stage;
  running_complete_ = false;
  since_ = now;
  if (!stage.empty()) report_progress(progress_, stage, 0, 1);
}

void Timings::progress(size_t done, size_t total) {
  if (running_.empty() || total == 0) return;
  report_progress(progress_, running_, done, total);
  running_complete_ = done >= total;
}

nlohmann::json Timings::finish() {
  start("");
  running_.clear();
  nlohmann::json out = seconds_;
  out["total"] = std::chrono::duration<double>(Clock::now() - first_).count();
  return out;
}

void write_outputs(const std::filesystem::path& out_dir, nlohmann::json& report, Timings& timings,
                   const std::function<void(io::StagedOutput&)>& stage) {
  timings.start("write");
  io::StagedOutput out(out_dir);
  stage(out);
  report["timings"] = timings.finish();
  report["manifest"] = out.manifest();
  out.stage("report.json", report.dump(2) + "\n");
  out.commit();
}

void commit_added(io::StagedOutput& out) {
  const std::filesystem::path file = out.dir() / "report.json";
  nlohmann::json report;
  try {
    report = nlohmann::json::parse(io::read_text_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw FileError(file.string(), std::string("is not JSON: ") + e.what());
  }
  report["manifest"] = out.manifest();
  out.stage("report.json", report.dump(2) + "\n");
  out.commit();
}

nlohmann::json describe_input(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string(), "cannot open for reading");
  std::unique_ptr<XXH3_state_t, decltype(&XXH3_freeState)> state(XXH3_createState(),
                                                                 &XXH3_freeState);
  XXH3_64bits_reset(state.get());
  std::uint64_t bytes = 0;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const auto n = static_cast<size_t>(in.gcount());
    XXH3_64bits_update(state.get(), buf.data(), n);
    bytes += n;
  }
  if (in.bad()) throw FileError(path.string(), "read failed");
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(XXH3_64bits_digest(state.get())));
  return {{"path", path.string()}, {"bytes", bytes}, {"xxh3_64", hex}};
}

nlohmann::json order_report_json(const order::OrderReport& report) {
  nlohmann::json candidates = nlohmann::json::array();
  for (const order::Candidate& c : report.candidates)
    candidates.push_back(
        {{"method", order::to_string(c.method)}, {"cost", c.cost}, {"seconds", c.seconds}});
  return {{"chosen", order::to_string(report.chosen)},
          {"cost", report.cost},
          {"candidates", candidates}};
}

nlohmann::json software() { return {{"name", "nde5d"}, {"version", NDE5D_VERSION}}; }

}  // namespace nde5d::pipeline
