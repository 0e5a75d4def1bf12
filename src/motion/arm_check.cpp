#include "nde5d/motion/arm_check.hpp"

#include <algorithm>
#include <cmath>

namespace nde5d::motion {

double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& q0, const Eigen::Vector3d& q1,
                        Eigen::Vector3d& where) {
  // Ericson, Real-Time Collision Detection, 5.1.9.
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  constexpr double kTiny = 1e-18;
  if (a <= kTiny && e <= kTiny) {
    s = t = 0.0;
  } else if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kTiny ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  const Eigen::Vector3d cp = p0 + d1 * s, cq = q0 + d2 * t;
  where = 0.5 * (cp + cq);
  return (cp - cq).norm();
}

ArmChecker::ArmChecker(const ArmModel& arm, const Cell& cell, const SafetyOptions& options,
                       double spacing_m)
    : arm_(arm),
      cell_(cell),
      spacing_m_(spacing_m),
      margin_m_(options.clearance_m + options.report_distance_m) {
  for (int b = 0; b < cell.body_count(); ++b) boxes_.push_back(bounding_box(cell.mesh(b)));
}

void ArmChecker::check(const kin::Joints& q, std::vector<LinkApproach>& cell_approach,
                       std::vector<LinkApproach>& self_approach, size_t& queries) const {
  const std::vector<Pose> frames = world_link_poses(arm_, q);
  const size_t n = arm_.links.size();
  cell_approach.assign(n, {});
  self_approach.assign(n, {});
  // Every capsule in the world.
  std::vector<std::vector<Capsule>> world(n);
  for (size_t l = 0; l < n; ++l)
    for (const Capsule& c : arm_.links[l].capsules) {
      const Pose& T = frames[static_cast<size_t>(arm_.links[l].frame)];
      world[l].push_back({T * c.a, T * c.b, c.radius_m});
    }

  for (size_t l = 0; l + 1 < n; ++l) {  // the probe (last) keeps its own rules
    LinkApproach& worst = cell_approach[l];
    for (const Capsule& c : world[l]) {
      const double reach = c.radius_m + margin_m_;
      const Eigen::Vector3d lo = c.a.cwiseMin(c.b), hi = c.a.cwiseMax(c.b);
      for (int b = 0; b < cell_.body_count(); ++b) {
        // Far from the body's box: nothing to measure.
        const auto& [box_lo, box_hi] = boxes_[static_cast<size_t>(b)];
        const Eigen::Vector3d gap =
            (box_lo - hi).cwiseMax(lo - box_hi).cwiseMax(Eigen::Vector3d::Zero());
        if (gap.norm() > reach) continue;
        const Eigen::Vector3d axis = c.b - c.a;
        const double length = axis.norm();
        const int steps = std::max(1, static_cast<int>(std::ceil(length / spacing_m_)));
        const Eigen::Vector3d direction =
            length > 0.0 ? Eigen::Vector3d(axis / length) : Eigen::Vector3d::UnitZ();
        // The side at the first sample by a ray; then each closest face's
        // side where it is known, else carried (samples are closer than
        // the query radius, so no face lies unseen between them).
        bool inside = cell_.is_inside(b, c.a, -direction);
        ++queries;
        double radius = reach;
        const double step = length / steps;
        for (int k = 0; k <= steps; ++k) {
          const Eigen::Vector3d x = c.a + axis * (static_cast<double>(k) / steps);
          // 1-Lipschitz: the nearest face is at most the last distance plus
          // the step away, so a smaller ball finds it (fewer triangles).
          SignedDistance sd = cell_.signed_distance(b, x, radius);
          ++queries;
          if (!sd.is_near && radius < reach) {  // round-off at the rim
            sd = cell_.signed_distance(b, x, reach);
            ++queries;
          }
          radius = sd.is_near ? std::min(reach, sd.distance_m + step + 1e-6) : reach;
          if (sd.side != 0) inside = sd.side < 0;
          const double magnitude = sd.is_near ? sd.distance_m : reach;
          const double clearance = (inside ? -magnitude : magnitude) - c.radius_m;
          if ((sd.is_near || inside) && clearance < worst.clearance_m)
            worst = {clearance, x, b, -1};
        }
      }
    }
  }
  for (const auto& [a, b] : arm_.self_pairs)
    for (const Capsule& ca : world[static_cast<size_t>(a)])
      for (const Capsule& cb : world[static_cast<size_t>(b)]) {
        Eigen::Vector3d where;
        const double d =
            segment_distance(ca.a, ca.b, cb.a, cb.b, where) - ca.radius_m - cb.radius_m;
        for (const auto& [self, other] : {std::pair(a, b), std::pair(b, a)}) {
          LinkApproach& worst = self_approach[static_cast<size_t>(self)];
          if (d < worst.clearance_m) worst = {d, where, -1, other};
        }
      }
}

}  // namespace nde5d::motion
