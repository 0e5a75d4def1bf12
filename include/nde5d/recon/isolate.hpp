#pragma once
// Finding the part in registered views without a human (issue 11): the
// supporting planes (a table, the floor, a fixture plate: large planes with
// nothing beneath them) are removed, the
// rest is split into connected clusters, and the clusters the cameras aim at
// are kept: a robot's views of a part look at the part, not at the vice
// beside it. Every decision comes back with its reason, for report.json.
//
// The work runs on a grid of the merged views at the data's own scale
// (recon/scale.hpp) and is mapped back to every point.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/recon/scale.hpp"
#include "nde5d/recon/surface.hpp"

namespace nde5d::recon {

struct SupportPlaneOptions {
  bool enabled = true;
  /// Inlier band on each side of a plane (absent: 3 x each view's noise,
  /// at least the analysis grid).
  std::optional<double> distance_m;
  /// A plane holding less of the grid than this is not a support.
  double min_fraction = 0.1;
  int max_planes = 3;
  int iterations = 1000;  ///< RANSAC proposals per plane
  unsigned seed = 1;
};

enum class ClusterSelect {
  aimed,    ///< the clusters in the middle of the views, by their votes
  largest,  ///< the `keep` largest
};

struct PartClusterOptions {
  bool enabled = true;
  ClusterSelect select = ClusterSelect::aimed;  ///< how clusters are chosen
  std::optional<double> eps_m;                  ///< DBSCAN radius (absent: 3 x the analysis grid)
  int min_points = 10;                          ///< grid cells that make a DBSCAN core point
  int keep = 1;                                 ///< `largest` only
  /// `aimed`: a cluster is kept when it has at least this fraction of the
  /// votes of the most aimed-at one.
  double min_vote_fraction = 0.5;
};

struct IsolateOptions {
  SupportPlaneOptions planes;
  PartClusterOptions clusters;
  std::optional<double> grid_m;  ///< analysis grid (absent: 1.5 x the coarse spacing)
};

struct PlaneDecision {
  size_t view = 0;                                  ///< planes are found view by view
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();  ///< unit normal toward the cameras, offset
  size_t cells = 0;                                 ///< the view's grid cells within the band
  double fraction = 0.0;                            ///< of the view's grid cells
  size_t wall_cells = 0;  ///< within the band but facing across it: kept (a part's wall)
  /// Cells beyond its band on the far side from the cameras, within its
  /// outline: a support has (almost) none.
  size_t cells_beneath = 0;
  bool removed = false;
  std::string reason;
};

struct ClusterDecision {
  size_t cells = 0;
  size_t points = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  /// Views aiming at it: each view's one vote shared by the clusters within
  /// 10 degrees of its optical axis, by their cells there.
  double votes = 0.0;
  bool kept = false;
  std::string reason;
};

struct Isolation {
  std::vector<View> views;  ///< the input views with only the part's points
  double grid_m = 0.0;
  double plane_band_m = 0.0;  ///< the median band used (per-view bands vary)
  double cluster_eps_m = 0.0;
  size_t cells = 0;
  size_t aimed_views = 0;  ///< views with a known optical axis that hit the cloud
  std::vector<PlaneDecision> planes;
  std::vector<ClusterDecision> clusters;  ///< largest first; noise not included
  size_t noise_cells = 0;                 ///< DBSCAN noise, dropped
  /// Cells just above a removed support (a wall's foot, the support's noise
  /// tail), left out of the clustering and joined to the cluster next to them.
  size_t low_cells = 0;
  size_t low_cells_dropped = 0;  ///< ... with no cluster within reach
  size_t points_in = 0, points_after_planes = 0, points_out = 0;
};

/// Removes the supporting planes and the clusters the views do not aim at.
/// Throws OptionError for an option out of range (fields named without a
/// prefix, e.g. "planes.min_fraction").
Isolation isolate_part(const std::vector<View>& views, const DataScale& scale,
                       const IsolateOptions& options);

}  // namespace nde5d::recon

template <>
struct nde5d::EnumNames<nde5d::recon::ClusterSelect> {
  static constexpr std::array<std::pair<nde5d::recon::ClusterSelect, std::string_view>, 2> names{
      {{nde5d::recon::ClusterSelect::aimed, "aimed"},
       {nde5d::recon::ClusterSelect::largest, "largest"}}};
};
