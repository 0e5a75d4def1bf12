#include "nde5d/recon/joint_registration.hpp"

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "nde5d/core/error.hpp"
#include "nde5d/recon/registration.hpp"

namespace nde5d::recon {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

constexpr int kNeighbours = 16;
constexpr double kMinNormalAgreement = 0.5;  // cos 60 degrees
constexpr double kCauchyScale = 3.0;         // in units of the pair's noise

void check(const JointOptions& o) {
  IcpOptions icp;
  icp.max_correspondence_m = o.max_correspondence_m;
  icp.max_iterations = o.max_iterations;
  check_icp_options(icp);
  if (!(o.half_correction_noise_m > 0) || !std::isfinite(o.half_correction_noise_m))
    throw OptionError("half_correction_noise", "must be a positive length, got " +
                                                   std::to_string(o.half_correction_noise_m));
}

// All views as placed now, in one cloud, each point labelled with its view.
struct Placed {
  open3d::geometry::PointCloud all;
  std::vector<size_t> view;   ///< per point of `all`
  std::vector<size_t> first;  ///< per view: its first point in `all`, and the end
  /// Per view: the centroid its rotations turn about, and its RMS distance
  /// from it, which makes a rotation a length at the view's scale.
  std::vector<Eigen::Vector3d> centre;
  std::vector<double> radius;
  std::vector<double> reach;  ///< per view: its farthest point from the centroid
};

Placed place(const std::vector<JointView>& views, const std::vector<Pose>& C) {
  Placed p;
  for (size_t i = 0; i < views.size(); ++i) {
    const size_t first = p.all.points_.size();
    p.first.push_back(first);
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < views[i].cloud.points.size(); ++k) {
      p.all.points_.push_back(C[i] * views[i].cloud.points[k]);
      p.all.normals_.push_back(C[i].linear() * views[i].cloud.normals[k]);
      p.view.push_back(i);
      m += p.all.points_.back();
    }
    const auto count = static_cast<double>(std::max<size_t>(1, views[i].cloud.points.size()));
    m /= count;
    double spread = 0;
    double reach = 0;
    for (size_t k = first; k < p.all.points_.size(); ++k) {
      spread += (p.all.points_[k] - m).squaredNorm();
      reach = std::max(reach, (p.all.points_[k] - m).norm());
    }
    p.centre.push_back(m);
    p.radius.push_back(std::max(std::sqrt(spread / count), 1e-6));
    p.reach.push_back(reach);
  }
  p.first.push_back(p.all.points_.size());
  return p;
}

// What one source view contributes to the normal equations: its own block,
// its coupling with each view it matched, and those views' own blocks.
struct Contribution {
  explicit Contribution(size_t views)
      : H_ij(views, Mat6::Zero()),
        H_jj(views, Mat6::Zero()),
        g_j(views, Vec6::Zero()),
        residuals_with(views, 0) {}
  Mat6 H_ii = Mat6::Zero();
  Vec6 g_i = Vec6::Zero();
  std::vector<Mat6> H_ij, H_jj;  ///< per other view j
  std::vector<Vec6> g_j;
  std::vector<size_t> residuals_with;  ///< per other view j: residuals with it
  size_t residuals = 0;
  size_t points_matched = 0;
  double sum_d2 = 0.0;  ///< squared distance of each matched point to its nearest match
};

// Each point's kNeighbours nearest points of the other views, found where
// the views were placed at the search; -1 past the end of a short list.
struct Candidates {
  std::vector<int> index;                  ///< kNeighbours per point of Placed::all
  std::vector<Pose> placed_at;             ///< per view: its correction at the search
  std::vector<Eigen::Vector3d> centre_at;  ///< per view: its centroid then
};

Candidates search(const Placed& p, const std::vector<Pose>& C) {
  const open3d::geometry::KDTreeFlann tree(p.all);
  Candidates out;
  out.index.assign(p.all.points_.size() * kNeighbours, -1);
  out.placed_at = C;
  out.centre_at = p.centre;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, p.all.points_.size(), 1024),
                    [&](const tbb::blocked_range<size_t>& range) {
                      std::vector<int> idx;
                      std::vector<double> d2;
                      for (size_t a = range.begin(); a != range.end(); ++a) {
                        const int found = tree.SearchKNN(p.all.points_[a], kNeighbours, idx, d2);
                        int* kept = &out.index[a * kNeighbours];
                        for (int k = 0; k < found; ++k) {
                          const int b = idx[static_cast<size_t>(k)];
                          if (p.view[static_cast<size_t>(b)] != p.view[a]) *kept++ = b;
                        }
                      }
                    });
  return out;
}

// How far any point may have moved since the candidates were searched: a
// view's correction since then, as a turn about its centroid and a shift,
// bounded over the sphere that holds its points.
double moved_since(const Candidates& c, const Placed& p, const std::vector<Pose>& C) {
  double largest = 0;
  for (size_t i = 0; i < C.size(); ++i) {
    const Pose D = C[i] * c.placed_at[i].inverse();
    const double turn = Eigen::AngleAxisd(D.linear()).angle();
    largest = std::max(largest, (D * c.centre_at[i] - c.centre_at[i]).norm() +
                                    2 * std::sin(turn / 2) * p.reach[i]);
  }
  return largest;
}

// Each point of view i against, in each other view, the nearest (as placed
// now) of its candidates whose normal agrees with its own. Motions are in
// the views' scaled coordinates: a rotation about the view's centroid times
// its radius, then a translation.
Contribution match_view(const Placed& p, const Candidates& cand, size_t i, double distance,
                        const std::vector<double>& noise) {
  Contribution c(noise.size());
  std::vector<int> best(noise.size(), -1);  // per other view: its nearest agreeing candidate
  std::vector<double> best_d2(noise.size());
  std::vector<size_t> touched;
  for (size_t a = p.first[i]; a < p.first[i + 1]; ++a) {
    const Eigen::Vector3d& x = p.all.points_[a];
    const Eigen::Vector3d& nx = p.all.normals_[a];
    touched.clear();
    double nearest = distance * distance;
    for (int k = 0; k < kNeighbours; ++k) {
      const int b = cand.index[a * kNeighbours + static_cast<size_t>(k)];
      if (b < 0) break;
      const auto bb = static_cast<size_t>(b);
      const double d2 = (p.all.points_[bb] - x).squaredNorm();
      if (d2 > distance * distance || nx.dot(p.all.normals_[bb]) < kMinNormalAgreement) continue;
      const size_t j = p.view[bb];
      if (best[j] < 0) {
        touched.push_back(j);
      } else if (d2 >= best_d2[j]) {
        continue;
      }
      best[j] = b;
      best_d2[j] = d2;
      nearest = std::min(nearest, d2);
    }
    std::sort(touched.begin(), touched.end());  // the same sums whatever the candidates' order
    for (size_t j : touched) {
      const auto b = static_cast<size_t>(best[j]);
      best[j] = -1;
      const Eigen::Vector3d& q = p.all.points_[b];
      const Eigen::Vector3d& n = p.all.normals_[b];
      // r = n.(x - q), x on view i, q and n on view j. Moving view j turns
      // n too, so its rotation acts at x, not at q; taken at q, a motion of
      // all views together changed the sum, and the model drifted by
      // millimetres.
      Vec6 Ji, Jj;
      Ji << (x - p.centre[i]).cross(n) / p.radius[i], n;
      Jj << -(x - p.centre[j]).cross(n) / p.radius[j], -n;
      const double r = n.dot(x - q);
      // Cauchy weights: a flying pixel or a normal blurred across an edge
      // must not pull a whole view.
      const double s2 = noise[i] * noise[i] + noise[j] * noise[j];
      const double w = 1.0 / (1.0 + r * r / (kCauchyScale * kCauchyScale * s2));
      c.H_ii += w * Ji * Ji.transpose();
      c.g_i += w * r * Ji;
      c.H_ij[j] += w * Ji * Jj.transpose();
      c.H_jj[j] += w * Jj * Jj.transpose();
      c.g_j[j] += w * r * Jj;
      ++c.residuals_with[j];
      ++c.residuals;
    }
    if (!touched.empty()) {
      c.sum_d2 += nearest;
      ++c.points_matched;
    }
  }
  return c;
}

std::vector<Contribution> match_all(const Placed& p, const Candidates& cand, double distance,
                                    const std::vector<double>& noise) {
  std::vector<Contribution> out(noise.size(), Contribution(0));
  tbb::parallel_for(size_t{0}, noise.size(),
                    [&](size_t i) { out[i] = match_view(p, cand, i, distance, noise); });
  return out;
}

void summarise(const std::vector<JointView>& views, const std::vector<Contribution>& c,
               std::vector<double>& fitness, std::vector<double>& rmse) {
  fitness.assign(views.size(), 0.0);
  rmse.assign(views.size(), 0.0);
  for (size_t i = 0; i < views.size(); ++i) {
    const auto n = static_cast<double>(views[i].cloud.points.size());
    if (n > 0) fitness[i] = static_cast<double>(c[i].points_matched) / n;
    if (c[i].points_matched > 0)
      rmse[i] = std::sqrt(c[i].sum_d2 / static_cast<double>(c[i].points_matched));
  }
}

}  // namespace

JointResult register_jointly(const std::vector<JointView>& views, const JointOptions& options) {
  check(options);
  const size_t n = views.size();
  std::vector<double> noise;
  for (const JointView& v : views) {
    if (v.cloud.normals.size() != v.cloud.points.size())
      throw InputError("register_jointly: every view needs one normal per point");
    noise.push_back(v.noise_m > 0 ? v.noise_m : kUnknownNoiseM);
  }
  JointResult out;
  if (n == 0) return out;
  out.corrections.assign(n, Pose::Identity());
  std::vector<Pose>& C = out.corrections;
  const double finest = options.max_correspondence_m.back();
  const Placed given = place(views, C);
  Candidates cand = search(given, C);
  summarise(views, match_all(given, cand, finest, noise), out.initial_fitness, out.initial_rmse_m);
  // The views' median noise stands for them all in the damping.
  std::vector<double> sorted = noise;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(n / 2), sorted.end());
  const double mu = std::pow(sorted[n / 2] / options.half_correction_noise_m, 2);
  const std::vector<Eigen::Vector3d>& centre_given = given.centre;
  // The views move little between iterations: their nearest points are
  // searched again only once some point may have moved by an eighth of the
  // finest distance, and in between the candidates found are re-measured
  // as placed now (bench_reconstruct's 15 views: 4 searches after the first
  // instead of one per iteration, and register 8.3 s instead of 23.7 s).
  const double research_after = finest / 8;
  const auto dim = static_cast<Eigen::Index>(6 * n);
  for (double distance : options.max_correspondence_m) {
    for (int it = 0; it < options.max_iterations; ++it) {
      const Placed p = place(views, C);
      if (moved_since(cand, p, C) > research_after) cand = search(p, C);
      const std::vector<Contribution> c = match_all(p, cand, distance, noise);
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(dim, dim);
      Eigen::VectorXd g = Eigen::VectorXd::Zero(dim);
      std::vector<double> residuals(n, 0.0);  // each view's, as source or as target
      for (size_t i = 0; i < n; ++i) {        // in order: the same sums on any thread count
        const auto bi = static_cast<Eigen::Index>(6 * i);
        H.block<6, 6>(bi, bi) += c[i].H_ii;
        g.segment<6>(bi) += c[i].g_i;
        residuals[i] += static_cast<double>(c[i].residuals);
        for (size_t j = 0; j < n; ++j) {
          if (c[i].residuals_with[j] == 0) continue;
          const auto bj = static_cast<Eigen::Index>(6 * j);
          H.block<6, 6>(bi, bj) += c[i].H_ij[j];
          H.block<6, 6>(bj, bi) += c[i].H_ij[j].transpose();
          H.block<6, 6>(bj, bj) += c[i].H_jj[j];
          g.segment<6>(bj) += c[i].g_j[j];
          residuals[j] += static_cast<double>(c[i].residuals_with[j]);
        }
      }
      // Scaled by each view's residual count, an eigenvalue of H is the hold
      // of a motion: the mean squared change of the moved views' residuals
      // per unit of it, 1 for a view alone across a plane, 0 for a slide
      // along it and for all views moving together. The damping mu on the
      // whole correction so far (not on the step) makes a motion of hold
      // lambda move lambda / (lambda + mu) of the way the matches pull it:
      // halfway where depth noise / sqrt(lambda) is half_correction_noise_m,
      // hardly at all along slides, and not at all for the model as a whole,
      // which stays where the poses put it.
      Eigen::VectorXd scale(dim);
      Eigen::VectorXd z_so_far(dim);
      for (size_t i = 0; i < n; ++i) {
        const auto bi = static_cast<Eigen::Index>(6 * i);
        const double s = 1.0 / std::sqrt(std::max(residuals[i], 1.0));
        scale.segment<6>(bi).setConstant(s);
        const Eigen::AngleAxisd turned(C[i].linear());
        z_so_far.segment<3>(bi) = p.radius[i] * turned.angle() * turned.axis() / s;
        z_so_far.segment<3>(bi + 3) = (C[i] * centre_given[i] - centre_given[i]) / s;
      }
      Eigen::MatrixXd A = scale.asDiagonal() * H * scale.asDiagonal();
      A.diagonal().array() += mu;
      const Eigen::VectorXd b = scale.cwiseProduct(g) + mu * z_so_far;
      const Eigen::VectorXd x = scale.cwiseProduct(Eigen::VectorXd(A.ldlt().solve(-b)));
      if (!x.allFinite()) break;
      double largest = 0;
      for (size_t i = 0; i < n; ++i) {
        const Vec6 xi = x.segment<6>(static_cast<Eigen::Index>(6 * i));
        const Eigen::Vector3d w = xi.head<3>() / p.radius[i];
        // p -> R (p - m) + m + t: a rotation about the view's centroid.
        Pose step = Pose::Identity();
        if (w.norm() > 0)
          step.linear() = Eigen::AngleAxisd(w.norm(), w / w.norm()).toRotationMatrix();
        step.translation() = p.centre[i] - step.linear() * p.centre[i] + xi.tail<3>();
        C[i] = step * C[i];
        largest = std::max({largest, xi.head<3>().norm(), xi.tail<3>().norm()});
      }
      if (largest < 1e-5) break;  // 10 um at the views' scale: converged
    }
  }
  const Placed last = place(views, C);
  summarise(views, match_all(last, search(last, C), finest, noise), out.fitness, out.rmse_m);
  return out;
}

}  // namespace nde5d::recon
