#include "nde5d/motion/arm_check.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace nde5d::motion {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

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

namespace {

using Bvh = fcl::BVHModel<fcl::OBBRSSd>;

std::shared_ptr<Bvh> bvh_of(const Mesh& mesh) {
  auto model = std::make_shared<Bvh>();
  std::vector<Eigen::Vector3d> vertices(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  return model;
}

fcl::Transform3d transform_of(const Pose& T) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = T.linear();
  out.translation() = T.translation();
  return out;
}

}  // namespace

struct ArmChecker::Meshes {
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> links;  // per arm link; null for capsules
  std::vector<std::shared_ptr<Bvh>> bodies;                     // per cell body
  std::vector<Eigen::Vector3d> link_lo, link_hi;                // mesh bounds in the link frame
  // A one-capsule link (the probe) as an FCL capsule, and its pose in the link.
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> capsules;
  std::vector<fcl::Transform3d> capsule_in_link;
};

ArmChecker::ArmChecker(const ArmModel& arm, const Cell& cell, const SafetyOptions& options,
                       double spacing_m, bool probe_against_cell)
    : arm_(arm),
      workspace_(options.workspace),
      cell_(cell),
      spacing_m_(spacing_m),
      margin_m_(options.clearance_m + options.report_distance_m),
      probe_against_cell_(probe_against_cell) {
  for (int b = 0; b < cell.body_count(); ++b) boxes_.push_back(bounding_box(cell.mesh(b)));
  const bool has_meshes = std::any_of(arm.links.begin(), arm.links.end(),
                                      [](const ArmLink& l) { return !l.mesh.triangles.empty(); });
  if (!has_meshes) return;
  meshes_ = std::make_unique<Meshes>();
  for (const ArmLink& l : arm.links) {
    meshes_->capsules.push_back(nullptr);
    meshes_->capsule_in_link.push_back(fcl::Transform3d::Identity());
    if (l.mesh.triangles.empty()) {
      meshes_->links.push_back(nullptr);
      meshes_->link_lo.emplace_back(Eigen::Vector3d::Zero());
      meshes_->link_hi.emplace_back(Eigen::Vector3d::Zero());
      if (l.capsules.size() == 1) {
        const Capsule& c = l.capsules.front();
        const Eigen::Vector3d axis = c.b - c.a;
        Pose local = Pose::Identity();
        local.translation() = 0.5 * (c.a + c.b);
        local.linear() =
            Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
        meshes_->capsules.back() = std::make_shared<fcl::Capsuled>(c.radius_m, axis.norm());
        meshes_->capsule_in_link.back() = transform_of(local);
      }
      continue;
    }
    meshes_->links.push_back(bvh_of(l.mesh));
    const auto [lo, hi] = bounding_box(l.mesh);
    meshes_->link_lo.push_back(lo);
    meshes_->link_hi.push_back(hi);
  }
  for (int b = 0; b < cell.body_count(); ++b) meshes_->bodies.push_back(bvh_of(cell.mesh(b)));
}

bool is_joint_move_clear(const ArmModel& arm, const Cell& cell, const SafetyOptions& options,
                         const kin::Joints& a, const kin::Joints& b, double spacing_m) {
  double travel = 0.0;  // the most any point moves
  for (int k = 0; k < 6; ++k) travel += std::abs(b[k] - a[k]) * arm.reach_m[k];
  const int steps = std::max(1, static_cast<int>(std::ceil(travel / spacing_m)));
  const ArmChecker checker(arm, cell, options, spacing_m, true);
  ArmChecker::Memo memo;
  for (int s = 0; s <= steps; ++s) {
    kin::Joints q;
    for (int k = 0; k < 6; ++k) q[k] = a[k] + (b[k] - a[k]) * s / steps;
    if (!checker.is_clear(q, options.clearance_m, &memo)) return false;
  }
  return true;
}

bool ArmChecker::is_clear(const kin::Joints& q, double clearance_m, Memo* memo) const {
  if (workspace_.outside_by(world_tool_pose(arm_, q).translation()) > 0.0) return false;
  std::vector<LinkApproach> cell_a, self_a;
  size_t queries = 0;
  check(q, cell_a, self_a, queries, memo);
  for (size_t l = 0; l < cell_a.size(); ++l)
    if (cell_a[l].is_contact || cell_a[l].clearance_m < clearance_m || self_a[l].is_contact ||
        self_a[l].clearance_m < 0.0)
      return false;
  return true;
}

ArmChecker::~ArmChecker() = default;
ArmChecker::ArmChecker(ArmChecker&&) noexcept = default;

void ArmChecker::check(const kin::Joints& q, std::vector<LinkApproach>& cell_approach,
                       std::vector<LinkApproach>& self_approach, size_t& queries,
                       Memo* memo) const {
  const std::vector<Pose> frames = world_link_poses(arm_, q);
  const size_t n = arm_.links.size();
  const auto bodies = static_cast<size_t>(cell_.body_count());
  // How far each frame's points may have moved since the memo's joints.
  std::array<double, 7> moved{};
  if (memo && memo->has_q)
    for (size_t f = 0; f < moved.size(); ++f)
      for (size_t k = 0; k < 6 && k <= f; ++k)
        moved[f] += std::abs(q[k] - memo->q[k]) * arm_.reach_m[k];
  if (memo && memo->lower.empty()) {
    memo->lower.assign(n * bodies, -kInf);
    memo->moved.assign(n * bodies, 0.0);
    memo->self_lower.assign(arm_.self_pairs.size(), -kInf);
    memo->self_moved.assign(arm_.self_pairs.size(), 0.0);
  }
  cell_approach.assign(n, {});
  self_approach.assign(n, {});
  // Every capsule in the world.
  std::vector<std::vector<Capsule>> world(n);
  for (size_t l = 0; l < n; ++l)
    for (const Capsule& c : arm_.links[l].capsules) {
      const Pose& T = frames[static_cast<size_t>(arm_.links[l].frame)];
      world[l].push_back({T * c.a, T * c.b, c.radius_m});
    }

  // Mesh links: FCL distances to each body within reach of the link's box.
  std::vector<fcl::Transform3d> link_tf(n);
  for (size_t l = 0; l < n; ++l)
    link_tf[l] = transform_of(frames[static_cast<size_t>(arm_.links[l].frame)]);
  for (size_t l = 0; meshes_ && l + 1 < n; ++l) {
    if (!meshes_->links[l]) continue;
    LinkApproach& worst = cell_approach[l];
    const Pose& T = frames[static_cast<size_t>(arm_.links[l].frame)];
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p((corner & 1 ? meshes_->link_hi : meshes_->link_lo)[l].x(),
                              (corner & 2 ? meshes_->link_hi : meshes_->link_lo)[l].y(),
                              (corner & 4 ? meshes_->link_hi : meshes_->link_lo)[l].z());
      lo = lo.cwiseMin(T * p);
      hi = hi.cwiseMax(T * p);
    }
    for (int b = 0; b < cell_.body_count(); ++b) {
      const auto& [box_lo, box_hi] = boxes_[static_cast<size_t>(b)];
      const Eigen::Vector3d gap =
          (box_lo - hi).cwiseMax(lo - box_hi).cwiseMax(Eigen::Vector3d::Zero());
      if (gap.norm() > margin_m_) continue;
      const size_t slot = l * bodies + static_cast<size_t>(b);
      if (memo) {
        memo->moved[slot] += moved[static_cast<size_t>(arm_.links[l].frame)];
        if (memo->lower[slot] - memo->moved[slot] > margin_m_) continue;  // still beyond reach
      }
      fcl::DistanceRequestd request(true);
      fcl::DistanceResultd result;
      fcl::distance(meshes_->links[l].get(), link_tf[l],
                    meshes_->bodies[static_cast<size_t>(b)].get(), fcl::Transform3d::Identity(),
                    request, result);
      ++queries;
      LinkApproach a;
      a.body = b;
      a.clearance_m = std::max(0.0, result.min_distance);
      a.where = 0.5 * (result.nearest_points[0] + result.nearest_points[1]);
      if (result.min_distance <= 0.0) {
        a.is_contact = true;
        a.where = T * arm_.links[l].mesh.vertices.front();
      } else if (cell_.is_inside(b, T * arm_.links[l].mesh.vertices.front(),
                                 Eigen::Vector3d::UnitZ())) {
        a.is_contact = true;  // wholly inside the body
        a.clearance_m = 0.0;
        a.where = T * arm_.links[l].mesh.vertices.front();
      }
      ++queries;
      if (memo) {
        memo->lower[slot] = a.is_contact ? 0.0 : a.clearance_m;
        memo->moved[slot] = 0.0;
      }
      if (a.clearance_m > margin_m_ && !a.is_contact) continue;
      if (a.is_contact ? !worst.is_contact || worst.clearance_m > 0.0
                       : a.clearance_m < worst.clearance_m && !worst.is_contact)
        worst = a;
    }
  }

  // The probe (last) keeps its own rules unless asked for.
  const size_t against_cell = probe_against_cell_ ? n : n - 1;
  for (size_t l = 0; l < against_cell; ++l) {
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
  for (size_t pair = 0; pair < arm_.self_pairs.size(); ++pair) {
    const auto [a, b] = arm_.self_pairs[pair];
    const auto ua = static_cast<size_t>(a), ub = static_cast<size_t>(b);
    if (meshes_ && (meshes_->links[ua] || meshes_->links[ub])) {
      // Two links that were apart by more than both can have moved since
      // cannot touch yet.
      if (memo) {
        memo->self_moved[pair] += moved[static_cast<size_t>(arm_.links[ua].frame)] +
                                  moved[static_cast<size_t>(arm_.links[ub].frame)];
        if (memo->self_lower[pair] - memo->self_moved[pair] > 0.0) continue;
      }
      // A mesh against a mesh or against the probe's capsule, by FCL.
      auto geometry = [&](size_t l, fcl::Transform3d& tf) -> const fcl::CollisionGeometryd* {
        if (meshes_->links[l]) return meshes_->links[l].get();
        tf = tf * meshes_->capsule_in_link[l];  // the probe: one capsule
        return meshes_->capsules[l].get();
      };
      fcl::Transform3d ta = link_tf[ua], tb = link_tf[ub];
      const auto ga = geometry(ua, ta), gb = geometry(ub, tb);
      fcl::DistanceRequestd request(true);
      fcl::DistanceResultd result;
      fcl::distance(ga, ta, gb, tb, request, result);
      const double d = result.min_distance;
      ++queries;
      if (memo) {
        memo->self_lower[pair] = std::max(0.0, d);
        memo->self_moved[pair] = 0.0;
      }
      const Eigen::Vector3d where = 0.5 * (result.nearest_points[0] + result.nearest_points[1]);
      for (const auto& [self, other] : {std::pair(a, b), std::pair(b, a)}) {
        LinkApproach& worst = self_approach[static_cast<size_t>(self)];
        if (d < worst.clearance_m) worst = {std::max(0.0, d), where, -1, other, d <= 0.0};
      }
      continue;
    }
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
  if (memo) {
    memo->q = q;
    memo->has_q = true;
  }
}

}  // namespace nde5d::motion
