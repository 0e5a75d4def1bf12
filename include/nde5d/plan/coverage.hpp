#pragma once
// What an inspector signs: did the planned readings cover the region, and
// how evenly are they spaced on the part. Measured on the mesh itself, not
// on the approach plane, for every planner.

#include <array>
#include <optional>
#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/plan/approach.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::plan {

/// The job's `plan.coverage` section.
struct CoverageOptions {
  /// Radius of the probe's footprint on the surface (m), > 0; unset: 0.75 x
  /// the largest step of the approaches (a square grid needs 0.707 x)
  /// [plan.coverage.footprint].
  std::optional<double> footprint_m;
  /// Or an ellipse (a line array's footprint): semi-axes along tool x (the
  /// row) and tool y (across rows), m, each > 0 [plan.coverage.ellipse].
  std::optional<std::array<double, 2>> ellipse_m;
  /// Fraction of the region's area that must be covered, in [0, 1]; a run
  /// that does not reach it exits 3 with everything written
  /// [plan.coverage.min_coverage].
  std::optional<double> min_fraction;
};

/// Distances between neighbouring readings on the surface.
struct SpacingStats {
  size_t count = 0;  ///< pairs measured
  double mean_m = 0.0;
  double p05_m = 0.0;
  double p95_m = 0.0;
  /// Largest |distance - step| / step over the pairs (0 with no pairs).
  double max_deviation = 0.0;
};

struct CoverageReport {
  double footprint_m = 0.0;  ///< the radius used (an ellipse: its semi-axis along the row)
  std::array<double, 2> footprint_axes_m{};  ///< semi-axes along tool x and y (equal: a circle)
  size_t region_faces = 0;                   ///< faces of the mesh in the region
  double region_area_m2 = 0.0;               ///< their area
  double covered_area_m2 = 0.0;
  double fraction = 0.0;  ///< covered / region area, 0 for an empty region
  /// Diameter of the largest disk of the region no footprint reaches (m):
  /// twice (distance from its centre to the nearest reading - footprint);
  /// for an ellipse, in units of its smaller semi-axis.
  double largest_gap_m = 0.0;
  Eigen::Vector3d largest_gap_at = Eigen::Vector3d::Zero();
  /// Mean share of a footprint's width across the rows that neighbouring
  /// rows overlap: 1 - across / (2 x its semi-axis along tool y), clamped at 0.
  double row_overlap = 0.0;
  SpacingStats along;   ///< consecutive readings of a row (cols one apart)
  SpacingStats across;  ///< each reading to the next row's polyline
  /// Per face of the mesh: -1 outside the region, else its covered share.
  std::vector<float> face_coverage;
};

/// The region of each approach: the parts of faces that project into its
/// rectangle (edge margin included), its region polygon and face set, that face it (or either way
/// with `keep_back_faces`), within its ray length, and that nothing hides from it along its z (no
/// inner or back surfaces of a closed part). Readings are the surface waypoints' surface points
/// (position
/// + standoff along tool z); a reading covers the region's points within the footprint on its side
/// of the surface. Spacing compares each pair with the step of its segment's approach (segment =
/// approach index). Throws OptionError (`plan.coverage.footprint`) for a
/// footprint that is not > 0.
CoverageReport measure_coverage(const Mesh& mesh, const raycast::Scene& scene,
                                const std::vector<Approach>& approaches, const Toolpath& path,
                                double standoff_m, const CoverageOptions& options,
                                bool keep_back_faces = false);

}  // namespace nde5d::plan
