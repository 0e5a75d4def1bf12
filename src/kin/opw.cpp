// OPW forward and inverse kinematics (Brandstötter et al. 2014), written out
// in scalars: the hot path of `kin` (one call per waypoint and tool-z trial),
// so no Eigen temporaries beyond the 3x3 rotation and no allocation.

#include "nde5d/kin/opw.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "nde5d/core/error.hpp"

namespace nde5d::kin {

namespace {

constexpr double kPi = std::numbers::pi;

// (-pi, pi]. The IK's angles are within a few turns of it, so two compares
// beat std::remainder (which showed as a third of the IK's time).
double wrap_pi(double a) {
  if (std::abs(a) > 8.0 * kPi) a = std::remainder(a, 2.0 * kPi);  // never loop long
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;  // NaN passes through
}

}  // namespace

void OpwParameters::validate(const std::string& field_prefix) const {
  const std::array<std::pair<const char*, double>, 7> lengths = {{{"a1", a1_m},
                                                                  {"a2", a2_m},
                                                                  {"b", b_m},
                                                                  {"c1", c1_m},
                                                                  {"c2", c2_m},
                                                                  {"c3", c3_m},
                                                                  {"c4", c4_m}}};
  for (const auto& [name, v] : lengths)
    if (!std::isfinite(v)) throw OptionError(field_prefix + "." + name, "must be a finite length");
  if (c2_m <= 0.0) throw OptionError(field_prefix + ".c2", "must be positive (upper arm length)");
  if (c3_m <= 0.0 && a2_m == 0.0)
    throw OptionError(field_prefix + ".c3", "forearm length sqrt(a2^2 + c3^2) must be positive");
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(offsets_rad[i]))
      throw OptionError(field_prefix + ".offsets[" + std::to_string(i) + "]", "must be finite");
    if (sign_corrections[i] != 1.0 && sign_corrections[i] != -1.0)
      throw OptionError(field_prefix + ".sign_corrections[" + std::to_string(i) + "]",
                        "must be 1 or -1");
  }
}

Pose opw_forward(const OpwParameters& p, const Joints& qs) {
  double q[6];
  for (int i = 0; i < 6; ++i) q[i] = qs[i] * p.sign_corrections[i] - p.offsets_rad[i];
  const double psi3 = std::atan2(p.a2_m, p.c3_m);
  const double k = std::hypot(p.a2_m, p.c3_m);
  const double cx1 = p.c2_m * std::sin(q[1]) + k * std::sin(q[1] + q[2] + psi3) + p.a1_m;
  const double cy1 = p.b_m;
  const double cz1 = p.c2_m * std::cos(q[1]) + k * std::cos(q[1] + q[2] + psi3);
  const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
  const Eigen::Vector3d wrist_centre(cx1 * c1 - cy1 * s1, cx1 * s1 + cy1 * c1, cz1 + p.c1_m);

  const double s23 = std::sin(q[1] + q[2]), c23 = std::cos(q[1] + q[2]);
  const double s4 = std::sin(q[3]), c4 = std::cos(q[3]);
  const double s5 = std::sin(q[4]), c5 = std::cos(q[4]);
  const double s6 = std::sin(q[5]), c6 = std::cos(q[5]);
  Eigen::Matrix3d R_0c;  // Rz(q1) * Ry(q2 + q3)
  R_0c << c1 * c23, -s1, c1 * s23, s1 * c23, c1, s1 * s23, -s23, 0.0, c23;
  Eigen::Matrix3d R_ce;  // Rz(q4) * Ry(q5) * Rz(q6)
  R_ce << c4 * c5 * c6 - s4 * s6, -c4 * c5 * s6 - s4 * c6, c4 * s5, s4 * c5 * c6 + c4 * s6,
      -s4 * c5 * s6 + c4 * c6, s4 * s5, -s5 * c6, s5 * s6, c5;
  Pose T = Pose::Identity();
  T.linear() = R_0c * R_ce;
  T.translation() = wrist_centre + p.c4_m * T.linear().col(2);
  return T;
}

void opw_inverse(const OpwParameters& p, const Pose& T, std::array<Joints, 8>& out) {
  const Eigen::Matrix3d& R = T.linear();
  const Eigen::Vector3d c = T.translation() - p.c4_m * R.col(2);
  const double nx1 = std::sqrt(c.x() * c.x() + c.y() * c.y() - p.b_m * p.b_m) - p.a1_m;

  const double tmp1 = std::atan2(c.y(), c.x());
  const double tmp2 = std::atan2(p.b_m, nx1 + p.a1_m);
  const double theta1_i = tmp1 - tmp2;
  const double theta1_ii = tmp1 + tmp2 - kPi;

  const double tmp3 = c.z() - p.c1_m;
  const double s1_2 = nx1 * nx1 + tmp3 * tmp3;
  const double tmp4 = nx1 + 2.0 * p.a1_m;
  const double s2_2 = tmp4 * tmp4 + tmp3 * tmp3;
  const double kappa_2 = p.a2_m * p.a2_m + p.c3_m * p.c3_m;
  const double c2_2 = p.c2_m * p.c2_m;
  const double s1 = std::sqrt(s1_2);
  const double s2 = std::sqrt(s2_2);

  // acos of a value outside [-1, 1] is NaN: that branch is out of reach.
  const double tmp13 = std::acos((s1_2 + c2_2 - kappa_2) / (2.0 * s1 * p.c2_m));
  const double tmp14 = std::atan2(nx1, tmp3);
  const double tmp15 = std::acos((s2_2 + c2_2 - kappa_2) / (2.0 * s2 * p.c2_m));
  const double tmp16 = std::atan2(tmp4, tmp3);
  const double theta2[4] = {-tmp13 + tmp14, tmp13 + tmp14, -tmp15 - tmp16, tmp15 - tmp16};

  const double tmp9 = 2.0 * p.c2_m * std::sqrt(kappa_2);
  const double tmp10 = std::atan2(p.a2_m, p.c3_m);
  const double tmp11 = std::acos((s1_2 - c2_2 - kappa_2) / tmp9);
  const double tmp12 = std::acos((s2_2 - c2_2 - kappa_2) / tmp9);
  const double theta3[4] = {tmp11 - tmp10, -tmp11 - tmp10, tmp12 - tmp10, -tmp12 - tmp10};
  const double theta1[4] = {theta1_i, theta1_i, theta1_ii, theta1_ii};

  const double r11 = R(0, 0), r12 = R(0, 1), r13 = R(0, 2);
  const double r21 = R(1, 0), r22 = R(1, 1), r23 = R(1, 2);
  const double r31 = R(2, 0), r32 = R(2, 1), r33 = R(2, 2);

  for (std::size_t arm = 0; arm < 4; ++arm) {
    const double sn1 = std::sin(theta1[arm]), cs1 = std::cos(theta1[arm]);
    const double s23 = std::sin(theta2[arm] + theta3[arm]);
    const double c23 = std::cos(theta2[arm] + theta3[arm]);
    // The wrist's z axis in the forearm frame; m = cos(theta5).
    const double m = std::clamp(r13 * s23 * cs1 + r23 * s23 * sn1 + r33 * c23, -1.0, 1.0);
    const double theta5 = std::atan2(std::sqrt(1.0 - m * m), m);
    const double theta4 =
        std::atan2(r23 * cs1 - r13 * sn1, r13 * c23 * cs1 + r23 * c23 * sn1 - r33 * s23);
    const double theta6 = std::atan2(r12 * s23 * cs1 + r22 * s23 * sn1 + r32 * c23,
                                     -r11 * s23 * cs1 - r21 * s23 * sn1 - r31 * c23);
    const double wrist[2][3] = {{theta4, theta5, theta6}, {theta4 + kPi, -theta5, theta6 - kPi}};
    for (std::size_t w = 0; w < 2; ++w) {
      const double th[6] = {theta1[arm], theta2[arm], theta3[arm],
                            wrist[w][0], wrist[w][1], wrist[w][2]};
      Joints& q = out[arm * 2 + w];
      for (int i = 0; i < 6; ++i)
        q[i] = wrap_pi((th[i] + p.offsets_rad[i]) * p.sign_corrections[i]);
    }
  }
}

}  // namespace nde5d::kin
