#include "nde5d/pipeline/memory_budget.hpp"

#include <spdlog/fmt/fmt.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_size.hpp"
#include "nde5d/nde/ascan.hpp"
#include "nde5d/plan/planner.hpp"

namespace nde5d::pipeline {

namespace {

std::string bytes_text(double b) {
  if (b >= 1e9) return fmt::format("{:.1f} GB", b / 1e9);
  if (b >= 1e6) return fmt::format("{:.0f} MB", b / 1e6);
  return fmt::format("{:.0f} kB", b / 1e3);
}

std::string count_text(double n) {
  if (n >= 1e6) return fmt::format("{:.3g}", n);
  return fmt::format("{:.0f}", n);
}

void add(MemoryEstimate& e, double bytes, const std::string& what) {
  e.bytes += bytes;
  e.what += (e.what.empty() ? "" : ", ") + what + " ~ " + bytes_text(bytes);
}

void mesh_bytes(MemoryEstimate& e, const MeshSource& m) {
  const double triangles = io::mesh_file_triangles(m.path);
  if (triangles > 0.0)
    add(e, triangles * kBytesPerTriangle,
        count_text(triangles) + " triangles of " + m.path.filename().string());
}

/// A text log read whole: its bytes, and its rows parsed. Rows and columns
/// come from the first MiB (a header line and comma-separated fields).
void add_log(MemoryEstimate& e, const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size == 0) return;
  std::ifstream in(path, std::ios::binary);
  std::string head(std::min<std::uintmax_t>(size, std::uintmax_t{1} << 20), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const auto lines = static_cast<double>(std::count(head.begin(), head.end(), '\n'));
  const std::string first = head.substr(0, head.find('\n'));
  const auto columns = static_cast<double>(std::count(first.begin(), first.end(), ',') + 1);
  const double bytes = static_cast<double>(size);
  const double rows =
      head.empty() ? 0.0 : std::max(1.0, lines) * bytes / static_cast<double>(head.size());
  add(e, bytes + rows * (8.0 * columns + kBytesPerLogRow),
      count_text(rows) + " rows of " + path.filename().string());
}

/// A .npy read whole and parsed: its bytes, and each value as
/// `parsed_bytes` (A-scans become floats, times doubles). The value size
/// comes from the header; a header that cannot be read (refused later,
/// when the file is read) counts as 1-byte values, the worst case.
void add_npy(MemoryEstimate& e, const std::filesystem::path& path, double parsed_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size == 0) return;
  std::ifstream in(path, std::ios::binary);
  std::string head(std::min<std::uintmax_t>(size, std::uintmax_t{1} << 16), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  size_t item = 1;
  try {
    item = std::max<size_t>(1, nde::npy_item_bytes(head, path.string()));
  } catch (const InputError&) {
  }
  const double bytes = static_cast<double>(size);
  add(e, bytes * (1.0 + parsed_bytes / static_cast<double>(item)),
      path.filename().string() + " read and parsed");
}

}  // namespace

MemoryEstimate estimate_fuse_memory(const FuseJob& job) {
  MemoryEstimate e;
  mesh_bytes(e, job.mesh);
  add_log(e, job.poses);
  if (job.readings) add_log(e, *job.readings);
  if (job.toolpath) add_log(e, *job.toolpath);
  if (job.ascans) {
    add_npy(e, job.ascans->data, 4.0);
    if (job.ascans->times.extension() == ".npy")
      add_npy(e, job.ascans->times, 8.0);
    else
      add_log(e, job.ascans->times);
  }
  return e;
}

MemoryEstimate estimate_plan_memory(const PlanJob& job) {
  MemoryEstimate e;
  std::vector<const MeshSource*> meshes;
  if (job.mesh) meshes.push_back(&*job.mesh);
  for (const MeshSource& o : job.obstacles) meshes.push_back(&o);
  for (const MeshSource* m : meshes) mesh_bytes(e, *m);
  double rays = 0.0;
  for (const plan::Approach& a : job.plan.approaches) {
    const auto [rows, cols] = plan::grid_counts(a);
    rays += rows * cols;
  }
  if (rays > 0.0) add(e, rays * kBytesPerRay, count_text(rays) + " grid points");
  return e;
}

double machine_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

double parse_memory_budget(const std::string& text, const std::string& flag) {
  std::string t = text;
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  const size_t end = t.find_first_not_of("0123456789.eE+-");
  const std::string number = t.substr(0, end);
  std::string unit = end == std::string::npos ? "" : t.substr(end);
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.front()))) unit.erase(0, 1);
  const double value = units::parse_number(number, flag);
  double scale = 0.0;
  if (unit.empty() || unit == "B")
    scale = 1.0;
  else if (unit == "kB" || unit == "KB")
    scale = 1e3;
  else if (unit == "MB")
    scale = 1e6;
  else if (unit == "GB")
    scale = 1e9;
  else if (unit == "TB")
    scale = 1e12;
  else if (unit == "KiB")
    scale = 1024.0;
  else if (unit == "MiB")
    scale = 1024.0 * 1024.0;
  else if (unit == "GiB")
    scale = 1024.0 * 1024.0 * 1024.0;
  else if (unit == "%")
    scale = machine_memory_bytes() / 100.0;
  else
    throw OptionError(flag, "unknown unit '" + unit +
                                "' (expected B, kB, MB, GB, TB, KiB, MiB, GiB or % of the "
                                "machine's memory)");
  if (!(value > 0.0) || (unit == "%" && value > 100.0))
    throw OptionError(flag, "must be > 0" + std::string(unit == "%" ? " and at most 100 %" : "") +
                                ", got '" + text + "'");
  return value * scale;
}

void check_memory_budget(const MemoryEstimate& estimate, double budget_bytes,
                         const std::string& flag) {
  if (estimate.bytes <= budget_bytes) return;
  throw InputError(fmt::format(
      "this job would take about {} of memory ({}), more than {} {} allows of this machine's {}: "
      "split the job (fewer points, a smaller mesh, shorter logs), or raise {}",
      bytes_text(estimate.bytes), estimate.what, flag, bytes_text(budget_bytes),
      bytes_text(machine_memory_bytes()), flag));
}

}  // namespace nde5d::pipeline
