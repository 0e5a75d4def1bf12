#pragma once
// Limits up front: a job whose inputs and grid would take more memory than
// the machine gives it is refused before any work, with the estimate and
// the option that controls it (docs/troubleshooting.md, "memory").

#include <string>

#include "nde5d/pipeline/job.hpp"
#include "nde5d/pipeline/nde_stage.hpp"

namespace nde5d::pipeline {

/// Bytes per triangle of a planned part or obstacle at peak (the mesh, its
/// one Embree scene, shading normals and the certificate's fold index), and
/// per grid point (its hit, its waypoint, the coverage readings and the
/// certificate's tallies); both round up the measurements of
/// docs/troubleshooting.md ("Too much memory").
inline constexpr double kBytesPerTriangle = 200.0;
inline constexpr double kBytesPerRay = 400.0;
/// Bytes per row of a text log once parsed, beside 8 per column (its time
/// or index, its line number, and the reading's place on the part).
inline constexpr double kBytesPerLogRow = 64.0;

struct MemoryEstimate {
  double bytes = 0.0;
  std::string
      what;  ///< its parts: "1e+07 triangles of panel.ply ~ 1.7 GB, 1e+06 grid points ~ 250 MB"
};

/// The peak memory of planning `job`: its mesh files' triangles (from their
/// headers, io::mesh_file_triangles) and its approaches' rays. A mesh that
/// comes from a reconstruction is not counted.
MemoryEstimate estimate_plan_memory(const PlanJob& job);

/// The peak memory of fusing `job`'s logs, which are read whole: each log's
/// text, and its rows (counted from the first MiB's lines per byte) once
/// parsed; each .npy's bytes and its values as parsed (A-scans as floats,
/// times as doubles; the value size from its header); the part's
/// triangles. A log that does not exist yet (a simulated scan's) is not
/// counted.
MemoryEstimate estimate_fuse_memory(const FuseJob& job);

/// The machine's memory in bytes.
double machine_memory_bytes();

/// A memory budget: "8 GB", "512 MB", "16 GiB", a plain number of bytes,
/// or "75 %" of the machine's memory. Throws OptionError(`flag`).
double parse_memory_budget(const std::string& text, const std::string& flag = "--max-memory");

/// Throws InputError naming the estimate, the budget and `flag` when the
/// estimate exceeds the budget.
void check_memory_budget(const MemoryEstimate& estimate, double budget_bytes,
                         const std::string& flag = "--max-memory");

}  // namespace nde5d::pipeline
