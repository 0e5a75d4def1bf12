#pragma once
// Surface waypoints from approaches: the ray-grid planner and 2D gantry grids.

#include <array>
#include <string_view>
#include <utility>
#include <vector>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/core/mesh.hpp"
#include "nde5d/plan/approach.hpp"
#include "nde5d/plan/coverage.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::plan {

/// Which normal orients the tool (tool +z = -normal).
enum class Orientation {
  interpolated,  ///< blend of corner normals, smooth except across creases (ShadingNormals)
  face,          ///< the hit triangle's normal
  ray,           ///< along the ray, whatever the surface
  fixed,         ///< one rotation for every waypoint (`fixed_R_world_tool`)
};

/// What to do with a hit on a triangle that faces away from the ray.
enum class BackFaces {
  skip,  ///< no waypoint; counted in `back_faces`
  keep,  ///< a waypoint on the side the ray came from (normal flipped)
};

/// How an approach's rectangle becomes rows.
enum class Method {
  ray_grid,  ///< a grid of parallel rays (the thesis' "ray plane")
  slice,     ///< cuts of the mesh by planes across the rows, resampled along the surface
};

/// Where a ray grid's steps are measured.
enum class Spacing {
  plane,    ///< on the approach plane (rows drift apart by 1 / cos(slope) on the part)
  surface,  ///< on the part: rows and points placed so the surface spacing is the step
};

/// Hard cap on rays per job, so a mistyped resolution is refused before any
/// memory is touched (each ray needs ~250 B of hit and waypoint).
inline constexpr double kMaxRaysPerJob = 2e7;

struct PlanOptions {
  std::vector<Approach> approaches;
  Method method = Method::ray_grid;
  Spacing spacing = Spacing::plane;  ///< ray_grid only (slice always spaces on the surface)
  CoverageOptions coverage;
  Orientation orientation = Orientation::interpolated;
  Eigen::Matrix3d fixed_R_world_tool = Eigen::Matrix3d::Identity();
  double standoff_m = 0.0;  ///< tool origin this far back from the surface along tool -z
  /// Interpolated normals do not blend across edges sharper than this.
  double crease_angle_rad = 30.0 * 3.14159265358979323846 / 180.0;
  BackFaces back_faces = BackFaces::skip;
};

/// Throws OptionError naming the field (`<prefix>.approaches[2].resolution`)
/// for: no approach, a non-finite or negative size, both or neither of
/// resolution and step, a zero or negative resolution or step, more than
/// kMaxRaysPerJob rays, a non-positive ray length, a negative or non-finite
/// standoff, a crease angle outside [0, pi], a rotation that is not orthonormal, a raycast approach
/// without a mesh (`has_mesh`), an edge margin beyond half a side, a region polygon of fewer
/// than 3 corners, and a coverage.min_coverage that cannot be measured (gantry approaches, or
/// no footprint and no step).
void validate(const PlanOptions& options, bool has_mesh, const std::string& prefix = "plan");

/// Counts of one approach, for report.json.
struct ApproachStats {
  long rays = 0;
  long hits = 0;          ///< waypoints made and kept (rays or cut points)
  long misses = 0;        ///< rays that hit nothing within max_distance
  long back_faces = 0;    ///< hits on back faces that were skipped
  long grazing_hits = 0;  ///< rays on a boundary edge recovered from a float-precision miss
  /// Waypoints left to another approach that sees their surface point more
  /// squarely (claim_shared_surface; not in `hits`).
  long claimed_by_other = 0;
  /// Waypoints outside the approach's region polygon or face set, left out (not in `hits`).
  long outside_region = 0;
  /// Faces of the mesh in the approach's face set (-1: no face set).
  long region_faces = -1;
  std::vector<int> misses_per_row;
};

struct PlanResult {
  /// Surface waypoints, segment = approach index, rows in order, each row
  /// with ascending col (line by line); order::order_rows re-orders them.
  Toolpath path;
  std::vector<ApproachStats> approaches;
};

/// Whether coverage has a footprint: given, or derived from a step of an
/// approach (a spot check of single points has none).
bool can_measure_coverage(const PlanOptions& options);

/// Plans every approach: gantry approaches as their grid, the others by
/// `options.method` and, for ray_grid, `options.spacing` (plan_ray_grid,
/// plan_ray_grid_surface or plan_slices, slice.hpp). `mesh` and
/// `scene` (built from that mesh) may be null when all approaches are
/// gantry grids. Validates first (throws
/// OptionError, also for a face region without its face_mask); never throws
/// on a miss or a back face: those are counted.
PlanResult plan_toolpath(const Mesh* mesh, const raycast::Scene* scene, const PlanOptions& options);

/// Where several raycast approaches see one surface point, only the one
/// that sees it most squarely (largest normal . approach z; ties to the
/// lower index) keeps its waypoint there, so rows of different approaches do
/// not overlap on a closed part. "Sees" is the coverage region's test: in
/// its rectangle and face set, within its ray length, facing it and not hidden from it.
/// Waypoints are dropped in place (a row keeps its col numbering, so the
/// gap is a gap) and counted in `stats[segment].claimed_by_other`.
void claim_shared_surface(const raycast::Scene& scene, const std::vector<Approach>& approaches,
                          double standoff_m, double epsilon, std::vector<Waypoint>& waypoints,
                          std::vector<ApproachStats>& stats);

/// One raycast approach, rays evenly spaced on the approach plane (spacing:
/// plane; `options.spacing` is not read); appends its waypoints to `out`
/// with `segment`.
ApproachStats plan_ray_grid(const Mesh& mesh, const raycast::Scene& scene, const Approach& approach,
                            const PlanOptions& options, int segment, std::vector<Waypoint>& out);

/// One raycast approach, spaced on the surface (spacing: surface). Rows lie
/// at the approach x of plan_slices' planes (surface_row_positions, slice.hpp),
/// so rows are a row step apart on the part. Along each row a line of rays
/// at most 1/8 of the along step apart, both ends of the rectangle included,
/// is split into runs of consecutive waypoint hits, broken also where two
/// hits lie more than a step apart (a wall steeper than ~83° that the rays
/// cannot see) and where the row leaves the polygon or face set (a run
/// starts and ends there, on its border to the float rays' precision,
/// found by halving between the line rays either side); each run is resampled every along step of
/// 3D arc length from its start, its end added when the remainder exceeds half a step, and a ray is
/// cast at each sample's interpolated approach y. Steps are surface_steps'; an along step of 0
/// gives one point per row at y = 0. Waypoints as plan_ray_grid's (u, v the ray's approach
/// coordinates), but `row` counts only rows that made waypoints, and `col` steps by 1 within a run
/// and by 2 to the next run (or past a sample whose ray makes no waypoint), so no scan move crosses
/// a gap. Stats: rays = line and sample rays cast; hits = waypoints; misses, back_faces and
/// misses_per_row (one per row position) count the line's rays; grazing_hits the boundary rays
/// recovered.
ApproachStats plan_ray_grid_surface(const Mesh& mesh, const raycast::Scene& scene,
                                    const Approach& approach, const PlanOptions& options,
                                    int segment, std::vector<Waypoint>& out);

/// One gantry approach: the rectangle lies on a flat part's surface (its +z
/// the outward normal); waypoints sit `standoff` above its grid points with
/// tool +z along the approach -z and x along the rows.
ApproachStats plan_gantry_grid(const Approach& approach, const PlanOptions& options, int segment,
                               std::vector<Waypoint>& out);

}  // namespace nde5d::plan

template <>
struct nde5d::EnumNames<nde5d::plan::Method> {
  static constexpr std::array<std::pair<nde5d::plan::Method, std::string_view>, 2> names{
      {{nde5d::plan::Method::ray_grid, "ray_grid"}, {nde5d::plan::Method::slice, "slice"}}};
};
template <>
struct nde5d::EnumNames<nde5d::plan::Spacing> {
  static constexpr std::array<std::pair<nde5d::plan::Spacing, std::string_view>, 2> names{
      {{nde5d::plan::Spacing::plane, "plane"}, {nde5d::plan::Spacing::surface, "surface"}}};
};
template <>
struct nde5d::EnumNames<nde5d::plan::Orientation> {
  static constexpr std::array<std::pair<nde5d::plan::Orientation, std::string_view>, 4> names{
      {{nde5d::plan::Orientation::interpolated, "interpolated"},
       {nde5d::plan::Orientation::face, "face"},
       {nde5d::plan::Orientation::ray, "ray"},
       {nde5d::plan::Orientation::fixed, "fixed"}}};
};
template <>
struct nde5d::EnumNames<nde5d::plan::BackFaces> {
  static constexpr std::array<std::pair<nde5d::plan::BackFaces, std::string_view>, 2> names{
      {{nde5d::plan::BackFaces::skip, "skip"}, {nde5d::plan::BackFaces::keep, "keep"}}};
};
