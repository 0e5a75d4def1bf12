#include "nde5d/recon/registration.hpp"

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/CorrespondenceChecker.h>
#include <open3d/pipelines/registration/Feature.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#include <open3d/utility/Logging.h>
#include <open3d/utility/Random.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include "nde5d/core/error.hpp"

namespace nde5d::recon {

namespace {

namespace o3d = open3d::geometry;
namespace reg = open3d::pipelines::registration;

void require_points(const PointCloud& cloud, const char* function, const char* which) {
  if (cloud.points.empty())
    throw InputError(std::string(function) + ": the " + which + " cloud has no points");
}

// Normals are copied only when there is one per point; anything else is
// treated as "no normals" so that they get estimated.
o3d::PointCloud to_open3d(const PointCloud& cloud) {
  o3d::PointCloud out;
  out.points_ = cloud.points;
  if (cloud.normals.size() == cloud.points.size()) out.normals_ = cloud.normals;
  return out;
}

// Open3D's estimators return a 4x4 whose rotation block is orthonormal only
// up to rounding; Pose is an isometry, so project onto SO(3) (nearest
// rotation in the Frobenius norm).
Pose to_pose(const Eigen::Matrix4d& T) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(T.topLeftCorner<3, 3>(),
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1.0;
  Pose pose = Pose::Identity();
  pose.linear() = svd.matrixU() * D * svd.matrixV().transpose();
  pose.translation() = T.topRightCorner<3, 1>();
  return pose;
}

// Point-to-plane ICP (Chen and Medioni), Gauss-Newton on a small rotation
// and translation per iteration. A source point's match is the nearest of
// its 8 nearest target points within the distance whose normal agrees with
// its own within 60 degrees. With normals oriented toward the cameras this
// keeps the two faces of a thin wall apart: Open3D 0.16.1's ICP takes the
// nearest point whatever it faces, and slid a view that saw a bracket's
// outer face onto the inner face 7 mm away. Without normals on the source
// (or with normals estimated here, unoriented) a normal and its opposite
// agree, as in plain ICP.
struct Fit {
  size_t matched = 0;
  double sum_d2 = 0.0;  ///< squared point distances of the matches
  Eigen::Matrix<double, 6, 6> JtJ = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> Jtr = Eigen::Matrix<double, 6, 1>::Zero();
};

constexpr double kMinNormalAgreement = 0.5;  // cos 60 degrees

// Matches under T, summed in fixed chunks and then in order, so that a
// run gives the same pose bit for bit whatever the threads did.
Fit match(const o3d::PointCloud& source, const o3d::PointCloud& target,
          const o3d::KDTreeFlann& tree, const Eigen::Matrix4d& T, double distance, bool oriented) {
  const size_t n = source.points_.size();
  const size_t chunks = std::min<size_t>(64, n);
  std::vector<Fit> part(chunks);
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  const bool source_normals = source.normals_.size() == n;
  tbb::parallel_for(size_t{0}, chunks, [&](size_t c) {
    Fit& f = part[c];
    std::vector<int> idx;
    std::vector<double> d2;
    for (size_t i = c * n / chunks; i < (c + 1) * n / chunks; ++i) {
      const Eigen::Vector3d p = R * source.points_[i] + t;
      // The nearest point mostly faces the same way; the 8 nearest are
      // searched only when it does not.
      int found = tree.SearchHybrid(p, distance, 1, idx, d2);
      const auto agrees = [&](int k) {
        if (!source_normals) return true;
        const double agree =
            (R * source.normals_[i]).dot(target.normals_[static_cast<size_t>(idx[k])]);
        return (oriented ? agree : std::abs(agree)) >= kMinNormalAgreement;
      };
      int best = found > 0 && agrees(0) ? 0 : -1;
      if (found > 0 && best < 0) {
        found = tree.SearchHybrid(p, distance, 8, idx, d2);
        for (int k = 1; k < found && best < 0; ++k)  // nearest first
          if (agrees(k)) best = k;
      }
      if (best < 0) continue;
      const Eigen::Vector3d& q = target.points_[static_cast<size_t>(idx[best])];
      const Eigen::Vector3d& nq = target.normals_[static_cast<size_t>(idx[best])];
      Eigen::Matrix<double, 6, 1> J;
      J << p.cross(nq), nq;
      const double r = nq.dot(p - q);
      f.JtJ += J * J.transpose();
      f.Jtr += J * r;
      f.sum_d2 += d2[static_cast<size_t>(best)];
      ++f.matched;
    }
  });
  Fit total;
  for (const Fit& f : part) {
    total.matched += f.matched;
    total.sum_d2 += f.sum_d2;
    total.JtJ += f.JtJ;
    total.Jtr += f.Jtr;
  }
  return total;
}

// The Gauss-Newton step along only the motions the matches hold (after
// Zhang, Kaess and Singh, "On degeneracy of optimization-based state
// estimation problems", ICRA 2016). The motions are taken as a rotation
// about the source's centroid scaled by its RMS radius L, and a
// translation, so that both are lengths at the cloud's scale; an
// eigenvalue lambda of J^T J / N is then the mean squared change of a
// point-to-plane residual per unit of motion: 1 for a translation across a
// plane, 0 for a slide along it. Where the depth noise over sqrt(lambda)
// exceeds max_motion_noise_m, the noise, not the surface, decides where ICP
// goes (a gently curved panel let a view with an exact pose wander by
// millimetres), and the pose stays as it is.
Eigen::Matrix<double, 6, 1> held_step(const o3d::PointCloud& source, const Fit& f,
                                      const Eigen::Matrix4d& T, const IcpOptions& o) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : source.points_) c += R * p + t;
  c /= static_cast<double>(source.points_.size());
  double spread = 0;
  for (const Eigen::Vector3d& p : source.points_) spread += (R * p + t - c).squaredNorm();
  const double L = std::max(std::sqrt(spread / static_cast<double>(source.points_.size())), 1e-6);
  // x = A y: y = (L w, v) about c; x = (w, v + c x w) about the origin.
  Eigen::Matrix3d cross;
  cross << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  A.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() / L;
  A.bottomLeftCorner<3, 3>() = cross / L;
  A.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity();
  const auto n = static_cast<double>(f.matched);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(A.transpose() * f.JtJ * A /
                                                                         n);
  const Eigen::Matrix<double, 6, 1> g = -A.transpose() * f.Jtr / n;
  const double noise = o.noise_m;
  Eigen::Matrix<double, 6, 1> y = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k = 0; k < 6; ++k) {
    const double lambda = eigen.eigenvalues()[k];
    if (lambda > 0 && noise <= o.max_motion_noise_m * std::sqrt(lambda))
      y += eigen.eigenvectors().col(k) * (eigen.eigenvectors().col(k).dot(g) / lambda);
  }
  return A * y;
}

RegistrationResult icp(const o3d::PointCloud& source, o3d::PointCloud& target,
                       const Eigen::Matrix4d& initial, const IcpOptions& o) {
  const bool oriented = target.HasNormals() && source.HasNormals();
  if (!target.HasNormals())
    target.EstimateNormals(o3d::KDTreeSearchParamHybrid(o.normal_radius_m, 30));
  const o3d::KDTreeFlann tree(target);
  const auto summary = [&](const Fit& f, double& fitness, double& rmse) {
    fitness = static_cast<double>(f.matched) / static_cast<double>(source.points_.size());
    rmse = f.matched > 0 ? std::sqrt(f.sum_d2 / static_cast<double>(f.matched)) : 0.0;
  };
  RegistrationResult r;
  summary(match(source, target, tree, initial, o.max_correspondence_m.back(), oriented),
          r.initial_fitness, r.initial_rmse_m);
  Eigen::Matrix4d T = initial;
  for (double distance : o.max_correspondence_m) {
    for (int it = 0; it < o.max_iterations; ++it) {
      const Fit f = match(source, target, tree, T, distance, oriented);
      if (f.matched < 6) break;
      const Eigen::Matrix<double, 6, 1> x =
          o.max_motion_noise_m > 0 && o.noise_m > 0
              ? Eigen::Matrix<double, 6, 1>(held_step(source, f, T, o))
              : Eigen::Matrix<double, 6, 1>(f.JtJ.ldlt().solve(-f.Jtr));
      if (!x.allFinite()) break;
      Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
      const double angle = x.head<3>().norm();
      if (angle > 0)
        step.topLeftCorner<3, 3>() =
            Eigen::AngleAxisd(angle, x.head<3>() / angle).toRotationMatrix();
      step.topRightCorner<3, 1>() = x.tail<3>();
      T = step * T;
      if (angle < 1e-6 && x.tail<3>().norm() < 1e-6) break;  // 1 um: converged
    }
  }
  summary(match(source, target, tree, T, o.max_correspondence_m.back(), oriented), r.fitness,
          r.inlier_rmse_m);
  r.T_target_source = to_pose(T);
  return r;
}

}  // namespace

void check_icp_options(const IcpOptions& o) {
  if (o.max_correspondence_m.empty())
    throw OptionError("icp.max_correspondence", "needs at least one distance");
  for (double d : o.max_correspondence_m)
    if (!(d > 0) || !std::isfinite(d))
      throw OptionError("icp.max_correspondence",
                        "distances must be positive, got " + std::to_string(d));
  if (o.max_iterations < 1)
    throw OptionError("icp.max_iterations",
                      "must be at least 1, got " + std::to_string(o.max_iterations));
  if (!(o.max_motion_noise_m >= 0) || !std::isfinite(o.max_motion_noise_m))
    throw OptionError("icp.max_motion_noise",
                      "must be a length >= 0, got " + std::to_string(o.max_motion_noise_m));
  if (!(o.noise_m >= 0) || !std::isfinite(o.noise_m))
    throw OptionError("icp.noise", "must be a length >= 0, got " + std::to_string(o.noise_m));
  if (!(o.normal_radius_m > 0))
    throw OptionError("icp.normal_radius",
                      "must be positive, got " + std::to_string(o.normal_radius_m));
}

RegistrationResult refine_icp(const PointCloud& source, const PointCloud& target,
                              const Pose& initial, const IcpOptions& options) {
  require_points(source, "refine_icp", "source");
  require_points(target, "refine_icp", "target");
  check_icp_options(options);
  open3d::utility::VerbosityContextManager quiet(open3d::utility::VerbosityLevel::Error);
  quiet.Enter();
  const o3d::PointCloud src = to_open3d(source);
  o3d::PointCloud tgt = to_open3d(target);
  RegistrationResult r = icp(src, tgt, initial.matrix(), options);
  quiet.Exit();
  return r;
}

RegistrationResult register_global(const PointCloud& source, const PointCloud& target,
                                   const GlobalOptions& global, const IcpOptions& icp_options) {
  require_points(source, "register_global", "source");
  require_points(target, "register_global", "target");
  check_icp_options(icp_options);
  const double voxel = global.voxel_m;
  if (!(voxel > 0) || !std::isfinite(voxel))
    throw OptionError("global.voxel", "must be positive, got " + std::to_string(voxel));
  if (global.ransac_iterations < 1)
    throw OptionError("global.ransac_iterations",
                      "must be at least 1, got " + std::to_string(global.ransac_iterations));
  if (!(global.ransac_confidence > 0 && global.ransac_confidence < 1))
    throw OptionError("global.ransac_confidence",
                      "must be in (0, 1), got " + std::to_string(global.ransac_confidence));

  open3d::utility::VerbosityContextManager quiet(open3d::utility::VerbosityLevel::Error);
  quiet.Enter();
  const o3d::PointCloud src = to_open3d(source);
  o3d::PointCloud tgt = to_open3d(target);

  // Features on a coarse grid: FPFH needs normals and a neighbourhood several
  // voxels wide (docs/architecture.md, "Open3D registration"), not the default 30 nearest
  // neighbours.
  std::shared_ptr<o3d::PointCloud> src_down = src.VoxelDownSample(voxel);
  std::shared_ptr<o3d::PointCloud> tgt_down = tgt.VoxelDownSample(voxel);
  if (src_down->points_.size() < 3 || tgt_down->points_.size() < 3)
    throw InputError("register_global: fewer than 3 points after downsampling at " +
                     std::to_string(voxel) + " m");
  const o3d::KDTreeSearchParamHybrid normal_param(2.0 * voxel, 30);
  src_down->EstimateNormals(normal_param);
  tgt_down->EstimateNormals(normal_param);
  const o3d::KDTreeSearchParamHybrid feature_param(5.0 * voxel, 100);
  const std::shared_ptr<reg::Feature> src_fpfh = reg::ComputeFPFHFeature(*src_down, feature_param);
  const std::shared_ptr<reg::Feature> tgt_fpfh = reg::ComputeFPFHFeature(*tgt_down, feature_param);

  const double max_distance = 1.5 * voxel;
  const reg::CorrespondenceCheckerBasedOnEdgeLength edge_check(0.9);
  const reg::CorrespondenceCheckerBasedOnDistance distance_check(max_distance);
  const std::vector<std::reference_wrapper<const reg::CorrespondenceChecker>> checkers = {
      edge_check, distance_check};
  open3d::utility::random::Seed(static_cast<int>(global.seed));
  // No mutual filter: it keeps only matches that agree both ways, which
  // thins the candidates most where overlap is partial. Both settings
  // registered every case in tests/recon/registration_test.cpp; the
  // checkers prune the wrong matches either way.
  const reg::RegistrationResult coarse = reg::RegistrationRANSACBasedOnFeatureMatching(
      *src_down, *tgt_down, *src_fpfh, *tgt_fpfh, false, max_distance,
      reg::TransformationEstimationPointToPoint(false), 3, checkers,
      reg::RANSACConvergenceCriteria(global.ransac_iterations, global.ransac_confidence));

  RegistrationResult r = icp(src, tgt, coarse.transformation_, icp_options);
  quiet.Exit();
  return r;
}

}  // namespace nde5d::recon
