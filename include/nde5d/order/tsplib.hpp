#pragma once
// TSPLIB 95 instances (symmetric, NODE_COORD_SECTION), so anyone can check the
// organizer against published optima with TSPLIB's own integer rounding.

#include <filesystem>
#include <string>
#include <vector>

#include "nde5d/order/cost.hpp"

namespace nde5d::order {

struct TsplibInstance {
  std::string name;
  std::string edge_weight_type;              ///< EUC_2D, CEIL_2D, ATT or GEO
  std::vector<Eigen::Vector3d> coordinates;  ///< as in the file (x, y, 0)
  /// TSPLIB's distance for the type: nint(euclidean), ceil(euclidean), the
  /// ATT pseudo-Euclidean, or GEO's great-circle kilometres; positions for
  /// neighbour search are the coordinates (GEO: points on a unit sphere).
  Cost cost;
};

/// Reads a .tsp file. Throws FileError naming the file and line for a
/// missing or malformed header, an unsupported TYPE or EDGE_WEIGHT_TYPE,
/// a coordinate line that does not parse, a node count that does not
/// match DIMENSION, or a repeated node number.
TsplibInstance read_tsplib(const std::filesystem::path& path);

/// Reads a .opt.tour file: 0-based node indices. Throws FileError.
std::vector<int> read_tsplib_tour(const std::filesystem::path& path);

}  // namespace nde5d::order
