#include "nde5d/core/angles.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <ostream>
#include <random>
#include <string>
#include <vector>

namespace {

namespace angles = nde5d::angles;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;

// Elementary rotations built with Eigen, independent of the code under test.
Matrix3d rx(double t) { return Eigen::AngleAxisd(t, Vector3d::UnitX()).matrix(); }
Matrix3d ry(double t) { return Eigen::AngleAxisd(t, Vector3d::UnitY()).matrix(); }
Matrix3d rz(double t) { return Eigen::AngleAxisd(t, Vector3d::UnitZ()).matrix(); }

double max_diff(const Matrix3d& a, const Matrix3d& b) { return (a - b).cwiseAbs().maxCoeff(); }

// Distance between quaternions, ignoring the q / -q ambiguity.
double sign_free_diff(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

// Difference of two angles wrapped to [-pi, pi].
double angle_diff(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

// Uniform random rotation (Shoemake, "Uniform random rotations", Graphics Gems III).
Eigen::Quaterniond random_quaternion(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2),
                            b * std::sin(2 * kPi * u3), b * std::cos(2 * kPi * u3));
}

std::vector<Matrix3d> random_rotations(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Matrix3d> out;
  for (int i = 0; i < count; ++i) out.push_back(random_quaternion(rng).toRotationMatrix());
  return out;
}

Vector3d random_axis(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector3d v;
  do v = Vector3d(n(rng), n(rng), n(rng));
  while (v.norm() < 1e-3);
  return v.normalized();
}

// The 24 rotations of the cube: exact signed permutation matrices with det +1.
// They hit every gimbal lock and every axis half turn with no rounding.
std::vector<Matrix3d> cube_rotations() {
  std::vector<Matrix3d> out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Matrix3d m = Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) m(r, p[r]) = (signs >> r) & 1 ? -1.0 : 1.0;
      if (m.determinant() > 0) out.push_back(m);
    }
  return out;
}

// Rotations where naive formulas break: gimbal lock for both Euler orders
// (middle angle exactly +-pi/2), half turns, tiny angles and the identity.
std::vector<Matrix3d> hard_rotations() {
  std::vector<Matrix3d> out = cube_rotations();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 50; ++i) {
    const double a = u(rng), c = u(rng);
    for (double mid : {kPi / 2, -kPi / 2}) {
      out.push_back(rz(a) * ry(mid) * rx(c));
      out.push_back(rx(a) * ry(mid) * rz(c));
    }
    const Vector3d axis = random_axis(rng);
    out.push_back(Eigen::AngleAxisd(kPi, axis).matrix());
    out.push_back(Eigen::AngleAxisd(1e-12, axis).matrix());
    out.push_back(Eigen::AngleAxisd(kPi - 1e-9, axis).matrix());
  }
  out.push_back(Matrix3d::Identity());
  return out;
}

// One convention as a round trip plus a check of the ranges it promises.
struct Convention {
  std::string name;
  Matrix3d (*round_trip)(const Matrix3d&);
  testing::AssertionResult (*in_range)(const Matrix3d&);
};

testing::AssertionResult euler_in_range(const Vector3d& e) {
  if (!(std::abs(e.y()) <= kPi / 2))
    return testing::AssertionFailure() << "middle angle " << e.y() << " outside [-pi/2, pi/2]";
  if (!(std::abs(e.x()) <= kPi && std::abs(e.z()) <= kPi))
    return testing::AssertionFailure() << "outer angles " << e.transpose() << " outside [-pi, pi]";
  return testing::AssertionSuccess();
}

std::vector<Convention> conventions() {
  return {
      {"FanucWpr",
       [](const Matrix3d& R) { return angles::from_fanuc_wpr(angles::to_fanuc_wpr(R)); },
       [](const Matrix3d& R) { return euler_in_range(angles::to_fanuc_wpr(R)); }},
      {"KukaAbc", [](const Matrix3d& R) { return angles::from_kuka_abc(angles::to_kuka_abc(R)); },
       [](const Matrix3d& R) { return euler_in_range(angles::to_kuka_abc(R)); }},
      {"ThesisRxyz",
       [](const Matrix3d& R) { return angles::from_thesis_rxyz(angles::to_thesis_rxyz(R)); },
       [](const Matrix3d& R) { return euler_in_range(angles::to_thesis_rxyz(R)); }},
      {"RotationVector",
       [](const Matrix3d& R) {
         return angles::from_rotation_vector(angles::to_rotation_vector(R));
       },
       [](const Matrix3d& R) {
         const double n = angles::to_rotation_vector(R).norm();
         if (n <= kPi) return testing::AssertionSuccess();
         return testing::AssertionFailure() << "norm " << n << " > pi";
       }},
      {"Quaternion",
       [](const Matrix3d& R) { return angles::from_quaternion(angles::to_quaternion(R)); },
       [](const Matrix3d& R) {
         const Eigen::Quaterniond q = angles::to_quaternion(R);
         if (q.w() < 0) return testing::AssertionFailure() << "w = " << q.w() << " < 0";
         if (std::abs(q.norm() - 1) > 1e-14)
           return testing::AssertionFailure() << "norm " << q.norm() << " != 1";
         return testing::AssertionSuccess();
       }},
  };
}

// Names the convention in failure messages instead of dumping its bytes.
void PrintTo(const Convention& c, std::ostream* os) { *os << c.name; }

class AnglesConvention : public testing::TestWithParam<Convention> {};

TEST_P(AnglesConvention, RoundTripsRandomRotations) {
  for (const Matrix3d& R : random_rotations(500, 12345))
    ASSERT_LT(max_diff(GetParam().round_trip(R), R), 1e-12) << R;
}

TEST_P(AnglesConvention, RoundTripsGimbalLockHalfTurnsAndTinyAngles) {
  for (const Matrix3d& R : hard_rotations())
    ASSERT_LT(max_diff(GetParam().round_trip(R), R), 1e-9) << R;
}

TEST_P(AnglesConvention, RoundTripsNearGimbalLock) {
  // Just outside the lock the outer angles are poorly determined one by one;
  // the matrix must still come back.
  for (double eps : {1e-6, 1e-9, 1e-11, 1e-13, 1e-15})
    for (double mid : {kPi / 2 - eps, -kPi / 2 + eps}) {
      const std::vector<Matrix3d> near_lock = {rz(0.3) * ry(mid) * rx(-1.1),
                                               rx(0.3) * ry(mid) * rz(-1.1)};
      for (const Matrix3d& R : near_lock)
        ASSERT_LT(max_diff(GetParam().round_trip(R), R), 1e-12) << "eps " << eps << "\n" << R;
    }
}

TEST_P(AnglesConvention, ReturnsPromisedRanges) {
  std::vector<Matrix3d> all = random_rotations(500, 999);
  for (const Matrix3d& R : hard_rotations()) all.push_back(R);
  for (const Matrix3d& R : all) ASSERT_TRUE(GetParam().in_range(R)) << R;
}

INSTANTIATE_TEST_SUITE_P(Angles, AnglesConvention, testing::ValuesIn(conventions()),
                         [](const testing::TestParamInfo<Convention>& info) {
                           return info.param.name;
                         });

TEST(AnglesKnown, ThesisDownwardProbeMapsToolZToWorldMinusZ) {
  const Matrix3d R = angles::from_thesis_rxyz(Vector3d(0, kPi, 0));
  EXPECT_LT((R * Vector3d::UnitZ() - Vector3d(0, 0, -1)).norm(), 1e-15);
  EXPECT_LT((R * Vector3d::UnitY() - Vector3d(0, 1, 0)).norm(), 1e-15);
}

TEST(AnglesKnown, FanucRollOfQuarterTurnRotatesXToY) {
  const Matrix3d R = angles::from_fanuc_wpr(Vector3d(0, 0, kPi / 2));
  EXPECT_LT((R * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((R * Vector3d::UnitZ() - Vector3d::UnitZ()).norm(), 1e-15);
  // W and P turn about world X and Y.
  EXPECT_LT(
      (angles::from_fanuc_wpr(Vector3d(kPi / 2, 0, 0)) * Vector3d::UnitY() - Vector3d::UnitZ())
          .norm(),
      1e-15);
  EXPECT_LT(
      (angles::from_fanuc_wpr(Vector3d(0, kPi / 2, 0)) * Vector3d::UnitZ() - Vector3d::UnitX())
          .norm(),
      1e-15);
}

TEST(AnglesKnown, FactorOrdersMatchTheirDefinitions) {
  const double a = 0.4, b = -0.7, c = 1.9;
  EXPECT_LT(max_diff(angles::from_fanuc_wpr(Vector3d(a, b, c)), rz(c) * ry(b) * rx(a)), 1e-15);
  EXPECT_LT(max_diff(angles::from_kuka_abc(Vector3d(a, b, c)), rz(a) * ry(b) * rx(c)), 1e-15);
  EXPECT_LT(max_diff(angles::from_thesis_rxyz(Vector3d(a, b, c)), rx(a) * ry(b) * rz(c)), 1e-15);
  // The two orders really differ, so a swapped order cannot pass the lines above.
  EXPECT_GT(max_diff(rx(a) * ry(b) * rz(c), rz(c) * ry(b) * rx(a)), 0.1);
  // And the inverse: known matrix to known angles.
  const Vector3d abc = angles::to_kuka_abc(rz(a) * ry(b) * rx(c));
  EXPECT_LT((abc - Vector3d(a, b, c)).norm(), 1e-14);
  const Vector3d xyz = angles::to_thesis_rxyz(rx(a) * ry(b) * rz(c));
  EXPECT_LT((xyz - Vector3d(a, b, c)).norm(), 1e-14);
}

TEST(AnglesKnown, KukaAbcAndFanucWprAgreeWithSwappedOrder) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 200; ++i) {
    const Vector3d abc(u(rng), u(rng) / 2, u(rng));
    const Vector3d wpr(abc.z(), abc.y(), abc.x());
    ASSERT_LT(max_diff(angles::from_kuka_abc(abc), angles::from_fanuc_wpr(wpr)), 1e-15);
    const Matrix3d R = angles::from_kuka_abc(abc);
    const Vector3d back_abc = angles::to_kuka_abc(R);
    const Vector3d back_wpr = angles::to_fanuc_wpr(R);
    ASSERT_EQ(back_abc, Vector3d(back_wpr.z(), back_wpr.y(), back_wpr.x()));
    // Off gimbal lock the angles themselves come back.
    ASSERT_LT((back_abc - abc).norm(), 1e-12) << abc.transpose();
  }
}

TEST(AnglesKnown, UrRotationVectorQuarterTurnAboutZ) {
  const Matrix3d R = angles::from_rotation_vector(Vector3d(0, 0, kPi / 2));
  EXPECT_LT((R * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((angles::to_rotation_vector(rz(kPi / 2)) - Vector3d(0, 0, kPi / 2)).norm(), 1e-15);
  const Vector3d rv(0.3, -0.4, 1.2);
  EXPECT_LT(max_diff(angles::from_rotation_vector(rv),
                     Eigen::AngleAxisd(rv.norm(), rv.normalized()).matrix()),
            1e-15);
  EXPECT_EQ(angles::from_rotation_vector(Vector3d::Zero()), Matrix3d::Identity());
  EXPECT_EQ(angles::to_rotation_vector(Matrix3d::Identity()), Vector3d::Zero());
}

TEST(AnglesKnown, QuaternionOfQuarterTurnAboutZ) {
  const Eigen::Quaterniond q = angles::to_quaternion(rz(kPi / 2));
  EXPECT_NEAR(q.w(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(q.x(), 0.0, 1e-15);
  EXPECT_NEAR(q.y(), 0.0, 1e-15);
  EXPECT_NEAR(q.z(), std::sqrt(0.5), 1e-15);
}

TEST(AnglesQuaternion, CanonicalisesSignAndNorm) {
  std::mt19937 rng(3);
  for (int i = 0; i < 300; ++i) {
    Eigen::Quaterniond q = random_quaternion(rng);
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const Eigen::Quaterniond neg(-q.w(), -q.x(), -q.y(), -q.z());
    const Eigen::Quaterniond back = angles::to_quaternion(angles::from_quaternion(neg));
    ASSERT_LT((back.coeffs() - q.coeffs()).norm(), 1e-14);
    // A non-unit input means the same rotation.
    ASSERT_LT(max_diff(angles::from_quaternion(Eigen::Quaterniond(neg.coeffs() * 3.0)),
                       q.toRotationMatrix()),
              1e-14);
  }
}

TEST(AnglesGimbalLock, KukaAbcAndFanucWprPutTheWholeTurnInTheLastFactor) {
  // At b = +pi/2 only c - a is observable, at b = -pi/2 only c + a.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 100; ++i) {
    const double a = u(rng), c = u(rng);
    for (double b : {kPi / 2, -kPi / 2}) {
      const Matrix3d R = angles::from_kuka_abc(Vector3d(a, b, c));
      const Vector3d abc = angles::to_kuka_abc(R);
      ASSERT_EQ(abc.x(), 0.0);
      ASSERT_NEAR(abc.y(), b, 1e-12);
      ASSERT_NEAR(angle_diff(abc.z(), b > 0 ? c - a : c + a), 0.0, 1e-12);
      const Vector3d wpr = angles::to_fanuc_wpr(R);
      ASSERT_EQ(wpr.z(), 0.0);
      ASSERT_EQ(wpr.x(), abc.z());
      ASSERT_LT(max_diff(angles::from_kuka_abc(abc), R), 1e-12);
    }
  }
}

TEST(AnglesGimbalLock, ThesisRxyzPutsTheWholeTurnInTheLastFactor) {
  // At ry = +pi/2 only rx + rz is observable, at ry = -pi/2 only rz - rx.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 100; ++i) {
    const double x = u(rng), z = u(rng);
    for (double y : {kPi / 2, -kPi / 2}) {
      const Matrix3d R = angles::from_thesis_rxyz(Vector3d(x, y, z));
      const Vector3d xyz = angles::to_thesis_rxyz(R);
      ASSERT_EQ(xyz.x(), 0.0);
      ASSERT_NEAR(xyz.y(), y, 1e-12);
      ASSERT_NEAR(angle_diff(xyz.z(), y > 0 ? z + x : z - x), 0.0, 1e-12);
      ASSERT_LT(max_diff(angles::from_thesis_rxyz(xyz), R), 1e-12);
    }
  }
}

TEST(AnglesRotationVector, HalfTurnsHaveNormPiAlongTheAxis) {
  std::mt19937 rng(17);
  for (int i = 0; i < 300; ++i) {
    const Vector3d axis = random_axis(rng);
    const Matrix3d R = Eigen::AngleAxisd(kPi, axis).matrix();
    const Vector3d rv = angles::to_rotation_vector(R);
    ASSERT_NEAR(rv.norm(), kPi, 1e-12);
    // Either sign is the same half turn.
    ASSERT_LT(std::min((rv - kPi * axis).norm(), (rv + kPi * axis).norm()), 1e-12) << axis;
    ASSERT_LT(max_diff(angles::from_rotation_vector(rv), R), 1e-12);
  }
  // An exact half turn has two answers; the sign is fixed, not left to noise.
  const Matrix3d half_x = Vector3d(1, -1, -1).asDiagonal();
  EXPECT_EQ(angles::to_rotation_vector(half_x), Vector3d(kPi, 0, 0));
  EXPECT_EQ(angles::to_rotation_vector(Vector3d(-1, 1, -1).asDiagonal()), Vector3d(0, kPi, 0));
  EXPECT_EQ(angles::to_rotation_vector(Vector3d(-1, -1, 1).asDiagonal()), Vector3d(0, 0, kPi));
  const Eigen::Quaterniond q = angles::to_quaternion(half_x);
  EXPECT_EQ(q.w(), 0.0);
  EXPECT_FALSE(std::signbit(q.w()));
  EXPECT_EQ(q.x(), 1.0);
}

TEST(AnglesRotationVector, AnglesNearPiKeepFullPrecision) {
  // acos(trace) would lose ~half the digits here.
  std::mt19937 rng(19);
  for (double eps : {1e-4, 1e-7, 1e-10}) {
    const Vector3d axis = random_axis(rng);
    const Vector3d rv = angles::to_rotation_vector(Eigen::AngleAxisd(kPi - eps, axis).matrix());
    ASSERT_LT((rv - (kPi - eps) * axis).norm(), 1e-13) << "eps " << eps;
  }
}

TEST(AnglesRotationVector, TinyAnglesKeepRelativePrecision) {
  // A 1e-12 rad turn passes any 1e-9 matrix check even if returned as zero,
  // so compare the vector itself, relative to its length.
  std::mt19937 rng(23);
  for (double angle : {1e-12, 1e-9, 1e-15}) {
    for (int i = 0; i < 50; ++i) {
      const Vector3d rv = angle * random_axis(rng);
      const Vector3d back = angles::to_rotation_vector(angles::from_rotation_vector(rv));
      ASSERT_LT((back - rv).norm(), 1e-9 * angle) << rv.transpose();
      ASSERT_LT(max_diff(angles::from_rotation_vector(back), angles::from_rotation_vector(rv)),
                1e-9);
    }
  }
}

TEST(AnglesCrossConvention, ChainThroughEveryConventionReturnsTheMatrix) {
  for (const Matrix3d& R : random_rotations(500, 2024)) {
    const Matrix3d m1 = angles::from_fanuc_wpr(angles::to_fanuc_wpr(R));
    const Matrix3d m2 = angles::from_quaternion(angles::to_quaternion(m1));
    const Matrix3d m3 = angles::from_rotation_vector(angles::to_rotation_vector(m2));
    const Matrix3d m4 = angles::from_thesis_rxyz(angles::to_thesis_rxyz(m3));
    const Matrix3d m5 = angles::from_kuka_abc(angles::to_kuka_abc(m4));
    ASSERT_LT(max_diff(m5, R), 1e-12) << R;
  }
}

TEST(AnglesCrossConvention, RepresentationsAgreeWithEachOther) {
  for (const Matrix3d& R : random_rotations(500, 77)) {
    const Eigen::Quaterniond q = angles::to_quaternion(R);
    const Vector3d rv = angles::to_rotation_vector(R);
    // The rotation vector is the quaternion's axis times its angle.
    const Eigen::AngleAxisd aa(q);
    ASSERT_LT((rv - aa.axis() * aa.angle()).norm(), 1e-12);
    // Euler angles compose to the same quaternion (up to sign).
    const Vector3d wpr = angles::to_fanuc_wpr(R);
    const Eigen::Quaterniond q_wpr = Eigen::AngleAxisd(wpr.z(), Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(wpr.y(), Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(wpr.x(), Vector3d::UnitX());
    ASSERT_LT(sign_free_diff(q, q_wpr), 1e-12);
    const Vector3d xyz = angles::to_thesis_rxyz(R);
    const Eigen::Quaterniond q_xyz = Eigen::AngleAxisd(xyz.x(), Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(xyz.y(), Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(xyz.z(), Vector3d::UnitZ());
    ASSERT_LT(sign_free_diff(q, q_xyz), 1e-12);
  }
}

}  // namespace
