#pragma once
// `nde5d reconstruct`: a capture folder in, the part's mesh out.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "nde5d/core/progress.hpp"
#include "nde5d/depth/filters.hpp"
#include "nde5d/depth/jump_edges.hpp"
#include "nde5d/pipeline/job.hpp"
#include "nde5d/recon/clean.hpp"
#include "nde5d/recon/isolate.hpp"
#include "nde5d/recon/multi_view.hpp"
#include "nde5d/recon/registration.hpp"
#include "nde5d/recon/surface.hpp"

namespace nde5d::pipeline {

/// The `reconstruct:` section. The depth filters (but the jump-edge one), crop, empty scene and
/// per-view outliers are off unless given; the part is isolated and the
/// surface sized from the data unless told otherwise.
struct ReconstructJob {
  std::filesystem::path capture;  ///< folder with capture.yaml
  // Depth filters, in the vendor's order (absent: skipped).
  std::optional<depth::DecimationOptions> decimation;
  std::optional<depth::ThresholdOptions> threshold;
  depth::JumpEdgeOptions edges;  ///< on unless switched off; its baseline is `baseline_m`
  std::optional<depth::SpatialOptions> spatial;  ///< run in the disparity domain
  std::optional<depth::TemporalOptions> temporal;
  std::optional<depth::HoleFill> hole_fill;
  double baseline_m = 0.050;
  // Registration.
  bool refine = true;        ///< correct the poses from the views' overlap
  double min_fitness = 0.3;  ///< a view fitting worse is refused (and reported)
  recon::IcpOptions icp;
  double max_motion_noise_m = recon::kKnownPoseMaxMotionNoiseM;  ///< known poses, one at a time
  double half_correction_noise_m = 0.015;                        ///< every view with a pose
  recon::GlobalOptions global;
  // Cleaning.
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> crop;
  std::optional<std::filesystem::path> empty_scene;  ///< a capture folder without the part
  double empty_scene_epsilon_m = 0.005;
  /// Supporting planes and the part's clusters, automatic unless set.
  recon::IsolateOptions isolate;
  std::optional<recon::OutlierOptions> outliers;
  recon::SurfaceOptions surface;
  std::optional<std::filesystem::path> reference;  ///< truth mesh for accuracy metrics
};

/// Reads the `reconstruct:` section (and overrides) of a job file.
/// Throws like load_plan_job; `reconstruct.capture` is required.
ReconstructJob load_reconstruct_job(const std::optional<std::filesystem::path>& job_file,
                                    const std::vector<Override>& overrides);

struct ReconstructSummary {
  Mesh mesh;
  size_t points = 0;
  size_t views_used = 0;
  size_t views_refused = 0;
};

/// Runs the chain and writes `mesh.ply`, `cloud.ply` and `report.json` into
/// `out_dir`, all or none, reporting each stage (per frame or view where it
/// loops) to `progress`. Throws FileError / OptionError / InputError (an
/// empty cloud after cleaning says which step emptied it).
ReconstructSummary run_reconstruct(const ReconstructJob& job, const std::filesystem::path& out_dir,
                                   Progress* progress = nullptr);

}  // namespace nde5d::pipeline
