#include "nde5d/core/angles.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace nde5d::angles {

namespace {

// Below this cos(middle angle) the first angle is numerically undetermined
// (its error is ~eps / cos, 1e-3 rad here), so it is set to 0 for a
// deterministic answer. Forcing it moves the matrix by at most ~2e-13.
constexpr double kGimbalLockCos = 1e-13;

Eigen::Matrix3d rot_x(double t) { return Eigen::AngleAxisd(t, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d rot_y(double t) { return Eigen::AngleAxisd(t, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d rot_z(double t) { return Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()).matrix(); }

// R = Rz(a) Ry(b) Rx(c). After fixing a, c comes from Rz(-a) R = Ry(b) Rx(c)
// rather than from R alone, so a and c stay consistent near gimbal lock
// (M. Day, "Euler angles from a rotation matrix", 2012). atan2 with hypot
// instead of asin: no domain error for |R(2,0)| slightly above 1, and
// b lands in [-pi/2, pi/2] because the hypot is >= 0.
Eigen::Vector3d to_zyx(const Eigen::Matrix3d& R) {
  const double cos_b = std::hypot(R(0, 0), R(1, 0));
  const double b = std::atan2(-R(2, 0), cos_b);
  const double a = cos_b < kGimbalLockCos ? 0.0 : std::atan2(R(1, 0), R(0, 0));
  const double sa = std::sin(a);
  const double ca = std::cos(a);
  const double c = std::atan2(sa * R(0, 2) - ca * R(1, 2), ca * R(1, 1) - sa * R(0, 1));
  return {a, b, c};
}

// R = Rx(x) Ry(y) Rz(z); the mirror of to_zyx, with z from Rx(-x) R = Ry(y) Rz(z).
Eigen::Vector3d to_xyz(const Eigen::Matrix3d& R) {
  const double cos_y = std::hypot(R(1, 2), R(2, 2));
  const double y = std::atan2(R(0, 2), cos_y);
  const double x = cos_y < kGimbalLockCos ? 0.0 : std::atan2(-R(1, 2), R(2, 2));
  const double sx = std::sin(x);
  const double cx = std::cos(x);
  const double z = std::atan2(cx * R(1, 0) + sx * R(2, 0), cx * R(1, 1) + sx * R(2, 1));
  return {x, y, z};
}

}  // namespace

Eigen::Quaterniond to_quaternion(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  // A half turn has w == 0 and two valid signs; pick the one whose first
  // non-zero vector component is positive so the answer is deterministic.
  if (q.w() == 0.0) {
    const Eigen::Vector3d v = q.vec();
    const double lead = v.x() != 0.0 ? v.x() : (v.y() != 0.0 ? v.y() : v.z());
    if (lead < 0.0) q.coeffs() = -q.coeffs();
    q.w() = 0.0;  // avoid -0.0 after the flip
  }
  return q;
}

Eigen::Matrix3d from_quaternion(const Eigen::Quaterniond& q) {
  return q.normalized().toRotationMatrix();
}

Eigen::Vector3d to_fanuc_wpr(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d abc = to_zyx(R);
  return {abc.z(), abc.y(), abc.x()};
}

Eigen::Matrix3d from_fanuc_wpr(const Eigen::Vector3d& wpr) {
  return rot_z(wpr.z()) * rot_y(wpr.y()) * rot_x(wpr.x());
}

Eigen::Vector3d to_kuka_abc(const Eigen::Matrix3d& R) { return to_zyx(R); }

Eigen::Matrix3d from_kuka_abc(const Eigen::Vector3d& abc) {
  return rot_z(abc.x()) * rot_y(abc.y()) * rot_x(abc.z());
}

Eigen::Vector3d to_rotation_vector(const Eigen::Matrix3d& R) {
  // angle = 2 atan2(|v|, w) stays accurate near pi, where acos of the trace
  // would not; w >= 0 keeps the angle in [0, pi]. atan2(n, w) / n has no
  // cancellation, so tiny angles keep their relative precision.
  const Eigen::Quaterniond q = to_quaternion(R);
  const double n = q.vec().norm();
  if (n == 0.0) return Eigen::Vector3d::Zero();
  Eigen::Vector3d rv = q.vec() * (2.0 * std::atan2(n, q.w()) / n);
  // Rounding can leave |rv| an ulp above pi at a half turn; the contract is
  // |rv| <= pi. Bounded so a non-finite input cannot spin here.
  for (int i = 0; i < 8 && rv.norm() > std::numbers::pi; ++i)
    rv *= 1.0 - std::numeric_limits<double>::epsilon();
  return rv;
}

Eigen::Matrix3d from_rotation_vector(const Eigen::Vector3d& rv) {
  const double angle = rv.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix();
}

Eigen::Vector3d to_thesis_rxyz(const Eigen::Matrix3d& R) { return to_xyz(R); }

Eigen::Matrix3d from_thesis_rxyz(const Eigen::Vector3d& rxyz) {
  return rot_x(rxyz.x()) * rot_y(rxyz.y()) * rot_z(rxyz.z());
}

}  // namespace nde5d::angles
