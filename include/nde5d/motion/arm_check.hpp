#pragma once
// The arm's links against the cell and against each other at one joint
// state (arm.hpp has the links, check.hpp runs this along every move).
//
// A link capsule's axis is sampled at the arm's spacing h; each sample's
// signed distance to a body (the part or an obstacle) comes from the same
// Embree queries as the probe's, its side carried along the axis from a ray
// test at the first sample. The signed distance is 1-Lipschitz, so the true
// clearance is at least the sampled one minus h / 2 along the axis (and the
// move sampling adds h between poses). Links are checked against each other
// as capsules, exactly (segment to segment).

#include <limits>
#include <string>
#include <vector>

#include "nde5d/motion/arm.hpp"
#include "nde5d/motion/cell.hpp"

namespace nde5d::motion {

/// A link's nearest approach at one joint state.
struct LinkApproach {
  double clearance_m = std::numeric_limits<double>::infinity();  ///< negative: penetration
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  int body = -1;   ///< the cell body (0 the part), or -1
  int other = -1;  ///< the other link (self-collision), or -1
};

class ArmChecker {
 public:
  /// `spacing_m` samples the capsules' axes; distances are exact up to
  /// `options.clearance_m + options.report_distance_m` beyond a capsule.
  ArmChecker(const ArmModel& arm, const Cell& cell, const SafetyOptions& options, double spacing_m);

  /// Per link of the arm (arm.links; the probe's entry only from
  /// self-collision, since its own rules check it against the cell): the
  /// nearest approach to the cell and, separately, to the links it is
  /// paired with. Adds the distance queries made to `queries`.
  void check(const kin::Joints& q, std::vector<LinkApproach>& cell_approach,
             std::vector<LinkApproach>& self_approach, size_t& queries) const;

 private:
  const ArmModel& arm_;
  const Cell& cell_;
  double spacing_m_;
  double margin_m_;                                                 // clearance + report distance
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes_;  // per cell body
};

/// Closest points of segments p0-p1 and q0-q1: their distance, and the
/// midpoint between the two closest points in `where`.
double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& q0, const Eigen::Vector3d& q1,
                        Eigen::Vector3d& where);

}  // namespace nde5d::motion
