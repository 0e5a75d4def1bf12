#pragma once
// Rotation conventions of the robot controllers and of the thesis, all as
// conversions to and from a rotation matrix. Angles in radians. Each pair
// round-trips; tests check every convention against every other.

#include <Eigen/Geometry>

namespace nde5d::angles {

/// Unit quaternion (w, x, y, z), canonicalised to w >= 0.
Eigen::Quaterniond to_quaternion(const Eigen::Matrix3d& R);
Eigen::Matrix3d from_quaternion(const Eigen::Quaterniond& q);

/// Fanuc XYZWPR: W, P, R about the fixed (world) X, Y, Z axes, applied in that
/// order: R = Rz(r) * Ry(p) * Rx(w). Returns (w, p, r), p in [-pi/2, pi/2].
Eigen::Vector3d to_fanuc_wpr(const Eigen::Matrix3d& R);
Eigen::Matrix3d from_fanuc_wpr(const Eigen::Vector3d& wpr);

/// KUKA ABC: intrinsic Z-Y'-X'': R = Rz(a) * Ry(b) * Rx(c). Returns (a, b, c),
/// b in [-pi/2, pi/2]. (The same matrix as Fanuc WPR with w=c, p=b, r=a.)
Eigen::Vector3d to_kuka_abc(const Eigen::Matrix3d& R);
Eigen::Matrix3d from_kuka_abc(const Eigen::Vector3d& abc);

/// UR rotation vector: axis * angle, angle in [0, pi].
Eigen::Vector3d to_rotation_vector(const Eigen::Matrix3d& R);
Eigen::Matrix3d from_rotation_vector(const Eigen::Vector3d& rv);

/// The thesis' R_xyz (RoboDK's `TxyzRxyz` convention, used by its C# tool):
/// intrinsic X-Y'-Z'': R = Rx(rx) * Ry(ry) * Rz(rz). Returns (rx, ry, rz),
/// ry in [-pi/2, pi/2]. The thesis' downward probe is R_xyz = (0, pi, 0).
Eigen::Vector3d to_thesis_rxyz(const Eigen::Matrix3d& R);
Eigen::Matrix3d from_thesis_rxyz(const Eigen::Vector3d& rxyz);

}  // namespace nde5d::angles
