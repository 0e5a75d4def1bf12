#include "nde5d/recon/scale.hpp"

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace nde5d::recon {

namespace {

constexpr int kNeighbours = 24;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

}  // namespace

DataScale measure_scale(const std::vector<View>& views, size_t samples_per_view) {
  DataScale out;
  out.views.resize(views.size());
  std::vector<std::vector<double>> spacing(views.size()), noise(views.size()),
      per_depth2(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    const std::vector<Eigen::Vector3d>& pts = views[v].cloud.points;
    if (pts.size() < 30 || samples_per_view == 0) continue;
    open3d::geometry::PointCloud pcd;
    pcd.points_ = pts;
    const open3d::geometry::KDTreeFlann tree(pcd);
    const size_t n = std::min(samples_per_view, pts.size());
    spacing[v].assign(n, 0.0);
    noise[v].assign(n, 0.0);
    per_depth2[v].assign(n, 0.0);
    tbb::parallel_for(size_t{0}, n, [&](size_t s) {
      const Eigen::Vector3d& p = pts[s * pts.size() / n];
      std::vector<int> idx;
      std::vector<double> d2;
      const int found = tree.SearchKNN(p, kNeighbours + 1, idx, d2);
      if (found < 4) return;
      // idx[0] is the point itself (or a duplicate of it at distance 0).
      spacing[v][s] = std::sqrt(d2[1]);
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int k = 0; k < found; ++k) mean += pts[static_cast<size_t>(idx[k])];
      mean /= found;
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int k = 0; k < found; ++k) {
        const Eigen::Vector3d d = pts[static_cast<size_t>(idx[k])] - mean;
        cov += d * d.transpose();
      }
      // The smallest eigenvalue is the scatter about the best plane; a plane
      // fit takes 3 degrees of freedom from the `found` residuals.
      const double lambda =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov, Eigen::EigenvaluesOnly)
              .eigenvalues()[0];
      noise[v][s] = std::sqrt(std::max(lambda, 0.0) / std::max(found - 3, 1));
      const double z = views[v].depth_of(p);
      per_depth2[v][s] = z > 0 ? noise[v][s] / (z * z) : 0.0;
    });
    out.views[v] = {quantile(spacing[v], 0.5), quantile(noise[v], 0.5),
                    quantile(per_depth2[v], 0.5), n};
  }
  std::vector<double> all_spacing, all_noise;
  for (size_t v = 0; v < views.size(); ++v) {
    all_spacing.insert(all_spacing.end(), spacing[v].begin(), spacing[v].end());
    all_noise.insert(all_noise.end(), noise[v].begin(), noise[v].end());
  }
  out.spacing_m = quantile(all_spacing, 0.5);
  out.noise_m = quantile(all_noise, 0.5);
  out.coarse_spacing_m = quantile(all_spacing, 0.8);
  return out;
}

}  // namespace nde5d::recon
