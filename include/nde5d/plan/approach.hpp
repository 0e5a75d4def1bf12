#pragma once
// An approach: a rectangle in space, sampled on a grid, from which rays are
// cast onto the part (the thesis' "ray plane", §4.1.2.1) or which is itself
// the toolpath (a 2D gantry raster, Algorithms 4.1 and 4.2).

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/core/toolpath.hpp"

namespace nde5d::plan {

enum class ApproachMode {
  raycast,  ///< cast rays from the rectangle onto the mesh
  gantry,   ///< the rectangle is the path itself (flat part, no mesh needed)
};

/// A region drawn on the part itself: a mesh lying on the surface to scan
/// (a patch cut from the part in CloudCompare or MeshLab, or a CAD face).
struct RegionMesh {
  std::filesystem::path path;  ///< PLY, OBJ, STL or OFF
  std::string units = "m";     ///< m | mm | cm | in | ft
  /// A face of the part is in the region when its centroid lies this close
  /// to the region mesh (m, > 0).
  double tolerance_m = 1e-3;
};

/// The rectangle's frame: origin at its centre, x and y along its sides.
/// Rays leave along the frame's -z (so +z points back toward the probe's
/// side). Rows run along y and follow one another along x.
struct Approach {
  Pose T_world_approach = Pose::Identity();
  double width_m = 0.0;   ///< along approach x (across rows)
  double height_m = 0.0;  ///< along approach y (along a row)
  /// Exactly one of `resolution` or `step` is set.
  /// resolution = {rows, points per row}; both edges are included, so rows
  /// span the full width and the points of a row span the full height.
  std::optional<std::array<int, 2>> resolution;
  /// step = {between rows, between points} in metres; the grid has
  /// floor(size / step) + 1 points per axis and is centred on the origin.
  std::optional<std::array<double, 2>> step_m;
  double max_distance_m = 10.0;  ///< ray length (raycast mode)
  ApproachMode mode = ApproachMode::raycast;
  /// The first and last rows and each row's ends lie this far inside the
  /// rectangle's edges (m), >= 0 and at most half of each side.
  double edge_margin_m = 0.0;
  /// A polygon on the approach plane, (x, y) in the rectangle's frame (m),
  /// at least 3 corners: only surface points whose projection lies inside
  /// it are scanned and measured (empty: the whole rectangle).
  std::vector<Eigen::Vector2d> region;
  /// A region as a set of the part's faces, numbered as the mesh file's
  /// triangles (0-based): listed, or in a text file, or near a region mesh
  /// (at most one of the three; the polygon and rectangle still apply).
  std::vector<long long> faces;
  std::filesystem::path faces_file;
  std::optional<RegionMesh> region_mesh;
  /// Per face of the mesh planned on, whether it is in that face set: set
  /// before planning from the three above (the pipeline has the files and
  /// the mesh: pipeline/face_region.cpp); null for every face.
  std::shared_ptr<const std::vector<char>> face_mask;
  [[nodiscard]] bool has_face_region() const {
    return !faces.empty() || !faces_file.empty() || region_mesh.has_value();
  }
};

/// Whether `face` of the mesh is in the approach's face set (always, with none).
inline bool in_face_region(const Approach& a, int face) {
  if (!a.face_mask) return true;
  return face >= 0 && static_cast<size_t>(face) < a.face_mask->size() &&
         (*a.face_mask)[static_cast<size_t>(face)] != 0;
}

/// Whether (x, y) in the approach's frame lies in its rectangle and, when
/// it has one, in its region polygon (crossing rule; points on an edge of
/// the rectangle count as inside).
bool in_region(const Approach& a, double x, double y);

/// The approach as its planner samples it: the rectangle shrunk by the edge
/// margin on every side (the region polygon is unchanged).
Approach inside_margin(const Approach& a);

/// The frame of an approach at `origin` looking toward `look_at`: z points
/// from look_at back to origin (rays travel along -z), y is `up` made
/// orthogonal to z, x = y × z. Throws OptionError (naming `field`) if
/// origin == look_at or up is parallel to the viewing direction.
Pose look_at_frame(const Eigen::Vector3d& origin, const Eigen::Vector3d& look_at,
                   const Eigen::Vector3d& up, const std::string& field);

/// Coordinates of the samples along one side of length `size_m`, centred on
/// 0: `count` points with both ends at ±size/2, or a step.
std::vector<double> axis_samples(double size_m, std::optional<int> count,
                                 std::optional<double> step_m);

/// Number of rows and points per row of an approach (no validation).
std::array<double, 2> grid_counts(const Approach& a);

}  // namespace nde5d::plan

template <>
struct nde5d::EnumNames<nde5d::plan::ApproachMode> {
  static constexpr std::array<std::pair<nde5d::plan::ApproachMode, std::string_view>, 2> names{
      {{nde5d::plan::ApproachMode::raycast, "raycast"},
       {nde5d::plan::ApproachMode::gantry, "gantry"}}};
};
