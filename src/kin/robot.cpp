// Joint limits, configurations and the limit-aware inverse of an OPW arm.

#include "nde5d/kin/robot.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "nde5d/core/error.hpp"

namespace nde5d::kin {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::string indexed(const std::string& field, int i) {
  return field + "[" + std::to_string(i) + "]";
}

// The equivalent of q (by multiples of 2 pi) within [lo, hi] closest to zero,
// or NaN when none is.
double fit_limits(double q, double lo, double hi) {
  if (q >= lo && q <= hi) return q;  // q is already the principal value
  const double up = q + kTwoPi, down = q - kTwoPi;
  if (up >= lo && up <= hi) return up;
  if (down >= lo && down <= hi) return down;
  return std::nan("");
}

}  // namespace

std::string_view to_string(ReachFailure failure) {
  switch (failure) {
    case ReachFailure::none:
      return "none";
    case ReachFailure::workspace:
      return "workspace";
    case ReachFailure::joint_limit:
      return "joint_limit";
    case ReachFailure::configuration:
      return "configuration";
  }
  return "?";
}

void RobotModel::validate(const std::string& prefix) const {
  opw.validate(prefix + ".opw");
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(lower_rad[i]))
      throw OptionError(indexed(prefix + ".joint_limits.lower", i), "must be finite");
    if (!std::isfinite(upper_rad[i]))
      throw OptionError(indexed(prefix + ".joint_limits.upper", i), "must be finite");
    if (!(lower_rad[i] < upper_rad[i]))
      throw OptionError(indexed(prefix + ".joint_limits.upper", i),
                        "must be above the lower limit");
    // The IK enumerates principal values +-2 pi: limits beyond +-540 deg are out of its reach.
    if (lower_rad[i] < -3.0 * kPi)
      throw OptionError(indexed(prefix + ".joint_limits.lower", i), "must be >= -540 deg");
    if (upper_rad[i] > 3.0 * kPi)
      throw OptionError(indexed(prefix + ".joint_limits.upper", i), "must be <= 540 deg");
    if (!(max_velocity_radps[i] > 0.0) || !std::isfinite(max_velocity_radps[i]))
      throw OptionError(indexed(prefix + ".joint_limits.velocity", i), "must be positive");
    if (!(max_acceleration_radps2[i] > 0.0) || !std::isfinite(max_acceleration_radps2[i]))
      throw OptionError(indexed(prefix + ".joint_limits.acceleration", i), "must be positive");
    if (controller.signs[i] != 1.0 && controller.signs[i] != -1.0)
      throw OptionError(indexed(prefix + ".controller.signs", i), "must be 1 or -1");
    if (!std::isfinite(controller.offsets_rad[i]))
      throw OptionError(indexed(prefix + ".controller.offsets", i), "must be finite");
  }
  if (controller.j23_factor != 0.0 && controller.j23_factor != 1.0 && controller.j23_factor != -1.0)
    throw OptionError(prefix + ".controller.j23_factor", "must be -1, 0 or 1");
  if (!T_base_controller.matrix().allFinite())
    throw OptionError(prefix + ".controller.base_to_world", "must be finite");
}

Pose forward(const RobotModel& robot, const Joints& q) { return opw_forward(robot.opw, q); }

void inverse_branches(const RobotModel& robot, const Pose& T_base_flange,
                      std::array<Branch, 8>& branches) {
  std::array<Joints, 8> raw;
  opw_inverse(robot.opw, T_base_flange, raw);
  for (int b = 0; b < 8; ++b) {
    Branch& out = branches[b];
    out.q = raw[b];
    out.limit_joint = -1;
    bool is_finite = true;
    for (double v : raw[b]) is_finite = is_finite && std::isfinite(v);
    if (!is_finite) {
      out.failure = ReachFailure::workspace;
      continue;
    }
    out.failure = ReachFailure::none;
    for (int i = 0; i < 6; ++i) {
      const double fitted = fit_limits(raw[b][i], robot.lower_rad[i], robot.upper_rad[i]);
      if (std::isnan(fitted)) {
        out.failure = ReachFailure::joint_limit;
        out.limit_joint = i;
        break;
      }
      out.q[i] = fitted;
    }
  }
}

void inverse(const RobotModel& robot, const Pose& T_base_flange, IkSolutions& out) {
  std::array<Joints, 8> raw;
  opw_inverse(robot.opw, T_base_flange, raw);
  out.count = 0;
  for (int b = 0; b < 8; ++b) {
    // Per joint, every equivalent within the limits (at most 3 in a 720 deg range).
    std::array<std::array<double, 3>, 6> options;
    std::array<int, 6> n{};
    bool ok = true;
    for (int i = 0; i < 6 && ok; ++i) {
      if (!std::isfinite(raw[b][i])) {
        ok = false;
        break;
      }
      for (int k = -1; k <= 1; ++k) {
        const double v = raw[b][i] + k * kTwoPi;
        if (v >= robot.lower_rad[i] && v <= robot.upper_rad[i]) options[i][n[i]++] = v;
      }
      ok = n[i] > 0;
    }
    if (!ok) continue;
    // The branch structure gives the label configuration_of would compute
    // (opw_inverse: bit 2 = wrist centre behind axis 1, bit 1 = negative elbow
    // angle theta3 + psi3), without its five sines per branch.
    Configuration base;
    base.is_front = (b & 4) == 0;
    base.is_up = ((b & 2) == 0) == base.is_front;
    std::array<int, 6> pick{};
    while (true) {
      if (out.count == kMaxIkSolutions) return;
      Joints& q = out.q[out.count];
      for (int i = 0; i < 6; ++i) q[i] = options[i][pick[i]];
      Configuration c = base;
      c.is_flip = q[4] < 0.0;
      for (int i = 0; i < 6; ++i) c.turns[i] = static_cast<int>(std::ceil((q[i] - kPi) / kTwoPi));
      out.configuration[out.count++] = c;
      int i = 0;  // odometer over the per-joint choices
      while (i < 6 && ++pick[i] == n[i]) pick[i++] = 0;
      if (i == 6) break;
    }
  }
}

Configuration configuration_of(const RobotModel& robot, const Joints& q) {
  const OpwParameters& p = robot.opw;
  const double t2 = q[1] * p.sign_corrections[1] - p.offsets_rad[1];
  const double t3 = q[2] * p.sign_corrections[2] - p.offsets_rad[2];
  // k sin(x + psi3) = c3 sin(x) + a2 cos(x), with k cos(psi3) = c3, k sin(psi3) = a2.
  const double s2 = std::sin(t2), s3 = std::sin(t3), c3 = std::cos(t3);
  const double s23 = std::sin(t2 + t3), c23 = std::cos(t2 + t3);
  Configuration c;
  c.is_front = p.c2_m * s2 + p.c3_m * s23 + p.a2_m * c23 + p.a1_m >= 0.0;
  const bool is_elbow_positive = p.c3_m * s3 + p.a2_m * c3 > 0.0;
  c.is_up = is_elbow_positive == c.is_front;
  c.is_flip = q[4] < 0.0;
  for (int i = 0; i < 6; ++i) c.turns[i] = static_cast<int>(std::ceil((q[i] - kPi) / kTwoPi));
  return c;
}

int configuration_index(const Configuration& c) {
  return (c.is_front ? 0 : 4) + (c.is_up ? 0 : 2) + (c.is_flip ? 1 : 0);
}

double wrist_angle_rad(const RobotModel& robot, const Joints& q) {
  const double t5 = q[4] * robot.opw.sign_corrections[4] - robot.opw.offsets_rad[4];
  return std::abs(std::remainder(t5, kTwoPi));
}

LimitMargin limit_margin(const RobotModel& robot, const Joints& q) {
  LimitMargin m{std::numeric_limits<double>::infinity(), -1};
  for (int i = 0; i < 6; ++i) {
    const double d = std::min(q[i] - robot.lower_rad[i], robot.upper_rad[i] - q[i]);
    if (d < m.margin_rad) m = {d, i};
  }
  return m;
}

}  // namespace nde5d::kin
