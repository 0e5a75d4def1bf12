#include <tbb/parallel_for.h>

#include <algorithm>

#include "nde5d/plan/planner.hpp"

namespace nde5d::plan {

namespace {

// How squarely approach `b` sees surface point `p` with outward normal `n`:
// n . z_b when p (on `face`) is in b's rectangle and face set, within its reach and not hidden from
// it, else -1 (not seen).
double squareness(const Approach& b, const raycast::Scene& scene, const Eigen::Vector3d& p,
                  const Eigen::Vector3d& n, int face, double epsilon) {
  const Eigen::Vector3d z = b.T_world_approach.linear().col(2);
  const double facing = n.dot(z);
  if (facing <= 0.0 || !in_face_region(b, face)) return -1.0;
  const Eigen::Vector3d q = b.T_world_approach.inverse() * p;
  if (!in_region(inside_margin(b), q.x(), q.y())) return -1.0;
  const double d = -q.z();
  if (!(d > 0.0 && d <= b.max_distance_m)) return -1.0;
  if (scene.occluded(p + epsilon * n, p + d * z, epsilon)) return -1.0;
  return facing;
}

}  // namespace

void claim_shared_surface(const raycast::Scene& scene, const std::vector<Approach>& approaches,
                          double standoff_m, double epsilon, std::vector<Waypoint>& waypoints,
                          std::vector<ApproachStats>& stats) {
  std::vector<size_t> raycast;
  for (size_t a = 0; a < approaches.size(); ++a)
    if (approaches[a].mode == ApproachMode::raycast) raycast.push_back(a);
  if (raycast.size() < 2) return;
  std::vector<char> drop(waypoints.size(), 0);
  tbb::parallel_for(size_t{0}, waypoints.size(), [&](size_t i) {
    const Waypoint& w = waypoints[i];
    const auto own = static_cast<size_t>(w.segment);
    if (w.kind != WaypointKind::surface || own >= approaches.size() ||
        approaches[own].mode != ApproachMode::raycast)
      return;
    const Eigen::Vector3d z = w.T_world_tool.linear().col(2);
    const Eigen::Vector3d p = w.T_world_tool.translation() + standoff_m * z;
    const Eigen::Vector3d n =
        w.normal.squaredNorm() > 0.0 ? w.normal.normalized() : Eigen::Vector3d(-z);
    const double mine = n.dot(approaches[own].T_world_approach.linear().col(2));
    for (const size_t b : raycast) {
      if (b == own) continue;
      const double theirs = squareness(approaches[b], scene, p, n, w.face, epsilon);
      // Ties go to the lower-numbered approach, so exactly one keeps a point.
      if (theirs > mine + 1e-12 || (std::abs(theirs - mine) <= 1e-12 && b < own)) {
        drop[i] = 1;
        return;
      }
    }
  });
  size_t kept = 0;
  for (size_t i = 0; i < waypoints.size(); ++i) {
    if (drop[i] != 0) {
      ApproachStats& st = stats[static_cast<size_t>(waypoints[i].segment)];
      ++st.claimed_by_other;
      --st.hits;  // hits counts the waypoints an approach keeps
      continue;
    }
    waypoints[kept++] = waypoints[i];
  }
  waypoints.resize(kept);
}

}  // namespace nde5d::plan
