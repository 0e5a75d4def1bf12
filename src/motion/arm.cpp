#include "nde5d/motion/arm.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "nde5d/core/error.hpp"

namespace nde5d::motion {

namespace {

// The joint a body sits beyond, for the "three joints apart" rule: link_k
// is joint k's, the probe beyond the last (7).
int joint_of(const ArmLink& link) { return link.frame + 1; }

// The self-collision pairs and each joint's reach, once the links are made.
void finish(ArmModel& arm, const std::vector<std::pair<std::string, std::string>>& allowed) {
  auto index_of = [&](const std::string& name) {
    for (size_t k = 0; k < arm.links.size(); ++k)
      if (arm.links[k].name == name) return static_cast<int>(k);
    std::string names;
    for (const ArmLink& l : arm.links) names += (names.empty() ? "" : ", ") + l.name;
    throw OptionError("robot.allowed_collisions", "no link '" + name + "' (" + names + ")");
  };
  std::vector<std::pair<int, int>> skip;
  for (const auto& [a, b] : allowed) skip.emplace_back(std::minmax(index_of(a), index_of(b)));
  for (int a = 0; a < static_cast<int>(arm.links.size()); ++a)
    for (int b = a + 1; b < static_cast<int>(arm.links.size()); ++b)
      if (joint_of(arm.links[b]) - joint_of(arm.links[a]) >= 3 &&
          std::find(skip.begin(), skip.end(), std::make_pair(a, b)) == skip.end())
        arm.self_pairs.emplace_back(a, b);

  // reach_k: offsets of the chain beyond joint k to a body's frame, plus the
  // body's extent from its frame.
  std::vector<double> offset;  // |origin of chain joint i| in its parent
  for (const kin::UrdfJoint& j : arm.chain.joints)
    offset.push_back(j.T_parent_joint.translation().norm());
  for (int k = 0; k < 6; ++k) {
    double reach = 0.0;
    for (const ArmLink& link : arm.links) {
      if (link.frame < k) continue;
      double extent = 0.0;
      for (const Capsule& c : link.capsules)
        extent = std::max({extent, c.a.norm() + c.radius_m, c.b.norm() + c.radius_m});
      for (const Eigen::Vector3d& v : link.mesh.vertices) extent = std::max(extent, v.norm());
      double along = 0.0;
      for (int i = k + 1; i <= link.frame; ++i) along += offset[i];
      reach = std::max(reach, along + extent);
    }
    arm.reach_m[k] = reach;
  }
}

// The probe in the flange frame: its axis from the face to the flange end.
ArmLink probe_link(const kin::CellFrames& frames, const ProbeModel& probe) {
  const Pose& T = frames.T_flange_tool;
  return {"probe",
          6,
          {{T * Eigen::Vector3d(0, 0, -probe.tcp_offset_m),
            T * Eigen::Vector3d(0, 0, -(probe.tcp_offset_m + probe.length_m)), probe.radius_m}},
          {}};
}

}  // namespace

ArmModel arm_from_kinematics(const kin::RobotModel& robot, const kin::CellFrames& frames,
                             const ProbeModel& probe,
                             const std::vector<std::pair<std::string, std::string>>& allowed) {
  const kin::OpwParameters& p = robot.opw;
  ArmModel arm;
  arm.chain = kin::opw_chain(p);
  arm.frames = frames;
  const double r_upper = 0.12 * p.c2_m, r_fore = 0.10 * p.c3_m, r_wrist = 0.6 * r_fore;
  using V = Eigen::Vector3d;
  // Frames as kin::opw_chain places them: 0 on axis 1 at the base, 1 on
  // axis 2, 2 on axis 3, 3..5 at the wrist centre, 6 the flange.
  arm.links.push_back(
      {"link_1", 0, {{V(0, 0, 0.5 * p.c1_m), V(p.a1_m, p.b_m, p.c1_m), r_upper}}, {}});
  arm.links.push_back({"link_2", 1, {{V::Zero(), V(0, 0, p.c2_m), r_upper}}, {}});
  arm.links.push_back({"link_3",
                       2,
                       {{V::Zero(), V(p.a2_m, 0, 0), r_fore},
                        {V(p.a2_m, 0, 0), V(p.a2_m, 0, std::max(0.0, p.c3_m - r_wrist)), r_fore}},
                       {}});
  arm.links.push_back({"link_5", 4, {{V::Zero(), V(0, 0, p.c4_m), r_wrist}}, {}});
  arm.links.push_back(probe_link(frames, probe));
  char text[200];
  std::snprintf(text, sizeof text,
                "capsules from the kinematics (no collision meshes): shoulder and upper arm "
                "%.0f mm, forearm %.0f mm, wrist %.0f mm radius",
                r_upper * 1e3, r_fore * 1e3, r_wrist * 1e3);
  arm.geometry = text;

  finish(arm, allowed);
  return arm;
}

ArmModel arm_from_meshes(const kin::UrdfChain& chain, const std::vector<Mesh>& meshes,
                         const kin::CellFrames& frames, const ProbeModel& probe,
                         const std::vector<std::pair<std::string, std::string>>& allowed) {
  ArmModel arm;
  arm.chain = chain;
  arm.frames = frames;
  int frame = 0;
  size_t triangles = 0;
  for (const kin::UrdfJoint& j : chain.joints) {
    if (j.is_fixed) continue;
    const Mesh& mesh = meshes[static_cast<size_t>(frame)];
    if (!mesh.triangles.empty()) {
      arm.links.push_back({j.child_link, frame, {}, mesh});
      triangles += mesh.triangles.size();
    }
    ++frame;
  }
  arm.links.push_back(probe_link(frames, probe));
  arm.geometry = "collision meshes from the URDF (" + std::to_string(arm.links.size() - 1) +
                 " links, " + std::to_string(triangles) + " triangles), checked with FCL";
  finish(arm, allowed);
  return arm;
}

bool is_arm_link_name(const std::string& name) {
  for (const char* link : {"link_1", "link_2", "link_3", "link_5", "probe"})
    if (name == link) return true;
  return false;
}

std::vector<Pose> world_link_poses(const ArmModel& arm, const kin::Joints& q) {
  std::vector<Pose> poses = kin::urdf_link_poses(arm.chain, q);
  for (Pose& T : poses) T = arm.frames.T_world_base * T;
  return poses;
}

Pose world_tool_pose(const ArmModel& arm, const kin::Joints& q) {
  return arm.frames.T_world_base * kin::urdf_forward(arm.chain, q) * arm.frames.T_flange_tool;
}

namespace {

// A point of a commanded move: the tool's pose and the arm's joints.
struct State {
  Pose T = Pose::Identity();
  kin::Joints q{};
};

double joint_distance(const kin::Joints& a, const kin::Joints& b) {
  double d = 0.0;
  for (int k = 0; k < 6; ++k) d = std::max(d, std::abs(a[k] - b[k]));
  return d;
}

class MoveSampler {
 public:
  MoveSampler(const CommandedPath& c, double probe_spacing_m, const ProbeModel& probe)
      : c_(c), h_probe_(probe_spacing_m), lever_(probe.tcp_offset_m + probe.length_m) {
    poses_.reserve(4);  // references into it stay valid
  }

  SampledMove sample(size_t i) {
    SampledMove out;
    for (size_t k : {i, i + 1})
      if (!c_.q[k]) {
        out.failure = "waypoint " + std::to_string(k) + " is unreachable";
        return out;
      }
    // The pieces of the move: the second half of the corner at i, the
    // straight part, the first half of the corner at i + 1.
    std::vector<std::function<bool(double, const kin::Joints&, State&)>> pieces;
    const double z0 = corner_zone(i), z1 = corner_zone(i + 1);
    out.starts_at_waypoint = z0 <= 0.0;
    out.ends_at_waypoint = z1 <= 0.0;
    const double length = tcp_length(i);
    if (z0 > 0.0)
      pieces.push_back([this, i](double s, const kin::Joints& seed, State& x) {
        return corner(i, 0.5 + 0.5 * s, seed, x);
      });
    const double f0 = z0 > 0.0 ? z0 / length : 0.0, f1 = z1 > 0.0 ? 1.0 - z1 / length : 1.0;
    pieces.push_back([this, i, f0, f1](double s, const kin::Joints& seed, State& x) {
      return on_move(i, f0 + (f1 - f0) * s, seed, x);
    });
    if (z1 > 0.0)
      pieces.push_back([this, i](double s, const kin::Joints& seed, State& x) {
        return corner(i + 1, 0.5 * s, seed, x);
      });
    State start;
    if (!pieces.front()(0.0, *c_.q[i], start)) {
      fail(out, start);
      return out;
    }
    push(out, start);
    for (const auto& piece : pieces)
      if (!march(piece, start, out)) return out;
    return out;
  }

 private:
  [[nodiscard]] double tcp_length(size_t i) const {
    return std::max(1e-12, (pose(i + 1).translation() - pose(i).translation()).norm());
  }
  // The commanded target of waypoint k: the solved joints' tool pose (a
  // move needs the poses of i - 1 .. i + 2 only, each many times).
  [[nodiscard]] const Pose& pose(size_t k) const {
    for (const auto& [index, T] : poses_)
      if (index == k) return T;
    poses_.emplace_back(k, world_tool_pose(c_.arm, *c_.q[k]));
    return poses_.back().second;
  }

  // The zone at waypoint k when both its neighbours can be reached.
  [[nodiscard]] double corner_zone(size_t k) const {
    if (k == 0 || k + 1 >= c_.q.size() || !c_.q[k - 1] || !c_.q[k + 1]) return 0.0;
    return c_.moves[k].zone_m;
  }

  // Fraction f of the move from waypoint k to k + 1, as its type commands.
  bool on_move(size_t k, double f, const kin::Joints& seed, State& x) const {
    const kin::Joints &qa = *c_.q[k], &qb = *c_.q[k + 1];
    if (c_.moves[k + 1].move == MoveType::joint) {
      for (int j = 0; j < 6; ++j) x.q[j] = qa[j] + f * (qb[j] - qa[j]);
      x.T = world_tool_pose(c_.arm, x.q);
      return true;
    }
    x.T = interpolate(pose(k), pose(k + 1), f);
    return solve(x.T, seed, x.q);
  }

  // Parameter t of the blend at waypoint k: a quadratic Bezier from the
  // point `zone` before k to the point `zone` after it, with k as control
  // point; in Cartesian space between two linear moves, in joint space
  // otherwise.
  bool corner(size_t k, double t, const kin::Joints& seed, State& x) const {
    const double z = c_.moves[k].zone_m;
    State p0, p1;
    const kin::Joints& qk = *c_.q[k];
    if (!on_move(k - 1, 1.0 - z / tcp_length(k - 1), qk, p0) ||
        !on_move(k, z / tcp_length(k), qk, p1)) {
      x = p0;
      return false;
    }
    const double w0 = (1 - t) * (1 - t), wk = 2 * t * (1 - t), w1 = t * t;
    if (c_.moves[k].move == MoveType::linear && c_.moves[k + 1].move == MoveType::linear) {
      x.T = Pose::Identity();
      x.T.translation() =
          w0 * p0.T.translation() + wk * pose(k).translation() + w1 * p1.T.translation();
      x.T.linear() = interpolate(p0.T, p1.T, t).linear();
      return solve(x.T, seed, x.q);
    }
    for (int j = 0; j < 6; ++j) x.q[j] = w0 * p0.q[j] + wk * qk[j] + w1 * p1.q[j];
    x.T = world_tool_pose(c_.arm, x.q);
    return true;
  }

  // The inverse-kinematics solution nearest `seed`: the controller keeps
  // its branch and turns along a linear move.
  bool solve(const Pose& T_world_tool, const kin::Joints& seed, kin::Joints& q) const {
    kin::IkSolutions solutions;
    kin::inverse(c_.robot, kin::base_flange_target(c_.arm.frames, T_world_tool), solutions);
    double best = std::numeric_limits<double>::infinity();
    for (int s = 0; s < solutions.count; ++s) {
      const double d = joint_distance(solutions.q[s], seed);
      if (d < best) {
        best = d;
        q = solutions.q[s];
      }
    }
    return solutions.count > 0;
  }

  // How far any point of a link (and of the probe's axis) moves from a to b.
  [[nodiscard]] bool is_close(const State& a, const State& b) const {
    double arm = 0.0;
    for (int k = 0; k < 6; ++k) arm += std::abs(b.q[k] - a.q[k]) * c_.arm.reach_m[k];
    const double angle = Eigen::AngleAxisd(a.T.linear().transpose() * b.T.linear()).angle();
    const double probe = (b.T.translation() - a.T.translation()).norm() + angle * lever_;
    return arm <= c_.arm_spacing_m && probe <= h_probe_;
  }

  // Walks `piece` from s = 0 (state `a`, already sampled) to 1 with the
  // longest steps that stay close, each state solved from the last (the
  // controller's continuity), appending every sample.
  template <typename Piece>
  bool march(const Piece& piece, State& a, SampledMove& out) {
    double s = 0.0, ds = 1.0;
    while (s < 1.0) {
      const double t = std::min(1.0, s + ds);
      State b;
      if (!piece(t, a.q, b)) {
        fail(out, b);
        return false;
      }
      if (is_close(a, b)) {
        push(out, b);
        a = b;
        s = t;
        ds *= 2.0;
      } else {
        ds *= 0.5;
      }
      if (ds < 1e-9) {
        out.failure =
            "the arm cannot follow the move here (its joints jump: a branch change or a "
            "singularity)";
        out.where = a.T.translation();
        return false;
      }
      if (out.samples.q.size() > kMaxSamples) {
        out.failure = "the move needs more than " + std::to_string(kMaxSamples) +
                      " samples (far outside the cell)";
        out.where = a.T.translation();
        return false;
      }
    }
    return true;
  }

  static void push(SampledMove& out, const State& x) {
    out.samples.T_world_tool.push_back(x.T);
    out.samples.q.push_back(x.q);
  }
  static void fail(SampledMove& out, const State& x) {
    out.failure = "the arm cannot reach the commanded motion here (no inverse kinematics)";
    out.where = x.T.translation();
  }

  static constexpr size_t kMaxSamples = 200000;
  const CommandedPath& c_;
  double h_probe_;
  double lever_;
  mutable std::vector<std::pair<size_t, Pose>> poses_;
};

}  // namespace

SampledMove sample_commanded_move(const CommandedPath& c, size_t i, double probe_spacing_m,
                                  const ProbeModel& probe) {
  return MoveSampler(c, probe_spacing_m, probe).sample(i);
}

}  // namespace nde5d::motion
