#pragma once
// Programs the post tests share: a small fixed one (the golden files are
// written from it) and seeded random ones for the contract tests.

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "nde5d/post/program.hpp"

namespace nde5d::post::testing {

inline Pose pose_mm(double x, double y, double z, const Eigen::Matrix3d& R) {
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(x, y, z) / 1000.0;
  return T;
}

inline Eigen::Matrix3d rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).matrix();
}

// Home, two rows of a scan with approach/retract, a transit between them,
// back home. Joints on every target (plausible values, not an IK solution:
// the writers only format them); row 1 is tilted, flipped and behind axis 1
// with turn numbers, so every configuration field is exercised.
inline Program sample_program() {
  constexpr double pi = std::numbers::pi;
  const Eigen::Matrix3d down = rot(pi, Eigen::Vector3d::UnitX());
  const Eigen::Matrix3d tilted = down * rot(0.3, Eigen::Vector3d(1, 2, 0.5));
  Program p;
  const auto add = [&](WaypointKind kind, int row, const Pose& T, kin::Joints q, bool back) {
    Target t;
    t.T_user_tool = T;
    t.kind = kind;
    t.segment = 0;
    t.row = row;
    t.joints_rad = q;
    if (back) {
      t.config.is_front = false;
      t.config.is_up = false;
      t.config.is_flip = true;
      t.config.turns = {1, 0, 0, -1, 0, 1};
    }
    p.targets.push_back(t);
  };
  add(WaypointKind::home, 0, pose_mm(600, 0, 500, down), {0, 0, 0, 0, -pi / 2, 0}, false);
  add(WaypointKind::approach, 0, pose_mm(400, -50, 150, down), {-0.12, 0.3, -0.2, 0, -1.2, -0.1},
      false);
  for (int i = 0; i < 3; ++i)
    add(WaypointKind::surface, 0, pose_mm(400 + 10 * i, -50, 100, down),
        {-0.12 + 0.02 * i, 0.35, -0.25, 0.01, -1.15, -0.1}, false);
  add(WaypointKind::retract, 0, pose_mm(420, -50, 150, down), {-0.08, 0.3, -0.2, 0, -1.2, -0.1},
      false);
  add(WaypointKind::transit, 0, pose_mm(420, 50, 200, down), {0.1, 0.2, -0.1, 0, -1.3, 0.1}, false);
  add(WaypointKind::approach, 1, pose_mm(420.25, 55.5, 150, tilted),
      {2.9, 0.3, -0.2, -3.5, 1.2, 3.3}, true);
  for (int i = 0; i < 2; ++i)
    add(WaypointKind::surface, 1, pose_mm(420.25 - 10 * i, 55.5, 100.125, tilted),
        {2.9 + 0.02 * i, 0.35, -0.25, -3.5, 1.15, 3.3}, true);
  add(WaypointKind::retract, 1, pose_mm(410.25, 55.5, 150, tilted),
      {2.92, 0.3, -0.2, -3.5, 1.2, 3.3}, true);
  add(WaypointKind::home, 0, pose_mm(600, 0, 500, down), {0, 0, 0, 0, -pi / 2, 0}, false);
  return p;
}

inline PostOptions sample_options(Format format) {
  PostOptions o;
  o.format = format;
  o.program_name = format == Format::fanuc_ls ? "NDE_SAMPLE" : "nde_sample";
  o.user_frame = 2;
  o.tool_frame = 3;
  o.T_base_user = pose_mm(800, -200, 50, rot(0.5, Eigen::Vector3d::UnitZ()));
  o.T_flange_tool = pose_mm(0, 10, 150, rot(0.25, Eigen::Vector3d::UnitY()));
  o.digital_output = format == Format::urscript ? 2 : 7;
  return o;
}

// Uniform random rotation (Shoemake).
inline Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t = 2.0 * std::numbers::pi;
  return Eigen::Quaterniond(b * std::cos(t * u3), a * std::sin(t * u2), a * std::cos(t * u2),
                            b * std::sin(t * u3))
      .matrix();
}

// `n` targets of random kinds in runs (rows of 1..5 surface targets), poses
// within 2 m, joints in (-2pi, 2pi) when `with_joints`; a few orientations at
// the Euler angles' gimbal lock.
inline Program random_program(int n, unsigned seed, bool with_joints) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-2.0, 2.0);
  std::uniform_real_distribution<double> joint(-6.2, 6.2);
  std::uniform_int_distribution<int> kind(0, 4), run(1, 5), coin(0, 1);
  Program p;
  int row = 0;
  while (static_cast<int>(p.targets.size()) < n) {
    const auto k = static_cast<WaypointKind>(kind(rng));
    const int count = k == WaypointKind::surface ? run(rng) : 1;
    ++row;
    for (int i = 0; i < count && static_cast<int>(p.targets.size()) < n; ++i) {
      Target t;
      t.kind = k;
      t.row = row;
      t.segment = row % 3;
      t.T_user_tool.translation() = Eigen::Vector3d(pos(rng), pos(rng), pos(rng));
      t.T_user_tool.linear() = p.targets.size() % 7 == 3
                                   ? rot(std::numbers::pi / 2, Eigen::Vector3d::UnitY()) *
                                         rot(pos(rng), Eigen::Vector3d::UnitX())
                                   : random_rotation(rng);
      if (with_joints)
        t.joints_rad =
            kin::Joints{joint(rng), joint(rng), joint(rng), joint(rng), joint(rng), joint(rng)};
      t.config.is_front = coin(rng);
      t.config.is_up = coin(rng);
      t.config.is_flip = coin(rng);
      p.targets.push_back(t);
    }
  }
  return p;
}

}  // namespace nde5d::post::testing
