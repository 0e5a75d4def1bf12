// Drift out of the NDE image: eddy-current lift-off and coupling change
// slowly along a row, a defect does not. Each fit is robust (least squares,
// refitted without the points beyond 3 MAD), so a defect stays in.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>

#include "median.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/nde/fuse.hpp"
#include "nde5d/nde/image.hpp"

namespace nde5d::nde {

namespace {

// value ~ basis(sample) . c by least squares, refitted without the samples
// beyond 3 MAD of the last fit until that set stops changing (at most 8
// fits): a defect covering a good part of a row does not pull a flexible
// fit up into itself. Returns c.
Eigen::VectorXd robust_fit(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const Eigen::Index n = A.rows(), m = A.cols();
  std::vector<Eigen::Index> keep(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) keep[static_cast<size_t>(i)] = i;
  Eigen::VectorXd c = A.colPivHouseholderQr().solve(b);
  std::vector<double> r(static_cast<size_t>(n));
  for (int fit = 1; fit < 8; ++fit) {
    for (Eigen::Index i = 0; i < n; ++i)
      r[static_cast<size_t>(i)] = std::abs(b(i) - A.row(i).dot(c));
    std::vector<double> kept_r;
    for (Eigen::Index i : keep) kept_r.push_back(r[static_cast<size_t>(i)]);
    const double limit = 3.0 * 1.4826 * median(kept_r);
    std::vector<Eigen::Index> next;
    for (Eigen::Index i = 0; i < n; ++i)
      if (r[static_cast<size_t>(i)] <= limit) next.push_back(i);
    if (next == keep || static_cast<Eigen::Index>(next.size()) <= m) break;
    keep = std::move(next);
    Eigen::MatrixXd A2(static_cast<Eigen::Index>(keep.size()), m);
    Eigen::VectorXd b2(static_cast<Eigen::Index>(keep.size()));
    for (size_t k = 0; k < keep.size(); ++k) {
      A2.row(static_cast<Eigen::Index>(k)) = A.row(keep[k]);
      b2(static_cast<Eigen::Index>(k)) = b(keep[k]);
    }
    c = A2.colPivHouseholderQr().solve(b2);
  }
  return c;
}

}  // namespace

DetrendFit::DetrendFit(Detrend mode, int degree, size_t samples_per_group)
    : mode_(mode),
      degree_(std::clamp(degree, 1, 6)),
      cap_(std::max<size_t>(samples_per_group, 8)) {}

void DetrendFit::add(const NdePoint& p) {
  if (mode_ == Detrend::none) return;
  if (p.segment < 0)
    throw InputError("fuse: detrend needs the toolpath's rows (the job's toolpath:, --toolpath)");
  Group& g = groups_[{p.segment, mode_ == Detrend::plane ? 0 : p.row}];
  const Sample s{p.u, p.v, p.value};
  const size_t slot = reservoir_slot(g.seen++, cap_);
  if (slot == g.samples.size())
    g.samples.push_back(s);
  else if (slot < cap_)
    g.samples[slot] = s;
}

void DetrendFit::fit() {
  for (auto& [key, g] : groups_) {
    if (mode_ == Detrend::row_median) {
      std::vector<double> v;
      for (const Sample& s : g.samples) v.push_back(s.value);
      g.c = Eigen::VectorXd::Constant(1, median(v));
      continue;
    }
    const auto n = static_cast<Eigen::Index>(g.samples.size());
    if (mode_ == Detrend::row_poly && n > 0) {
      const auto [lo, hi] =
          std::minmax_element(g.samples.begin(), g.samples.end(),
                              [](const Sample& a, const Sample& b) { return a.v < b.v; });
      g.v_mid = 0.5 * (lo->v + hi->v);
      g.v_half = std::max(0.5 * (hi->v - lo->v), 1e-9);
    }
    const Eigen::Index m = n > 0 ? basis(g, 0.0, 0.0).size() : 0;
    if (n <= m) continue;  // too few to fit: left as it is
    Eigen::MatrixXd A(n, m);
    Eigen::VectorXd b(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      A.row(i) = basis(g, g.samples[static_cast<size_t>(i)].u, g.samples[static_cast<size_t>(i)].v);
      b(i) = g.samples[static_cast<size_t>(i)].value;
    }
    g.c = robust_fit(A, b);
  }
}

Eigen::RowVectorXd DetrendFit::basis(const Group& g, double u, double v) const {
  if (mode_ == Detrend::row_median) return Eigen::RowVectorXd::Ones(1);
  if (mode_ == Detrend::row_linear) return Eigen::RowVector2d(1.0, v);
  if (mode_ == Detrend::row_poly) {
    // Legendre polynomials in v on [-1, 1]: well conditioned at any degree.
    const double x = (v - g.v_mid) / g.v_half;
    Eigen::RowVectorXd b(degree_ + 1);
    b(0) = 1.0;
    b(1) = x;
    for (int k = 2; k <= degree_; ++k) b(k) = ((2 * k - 1) * x * b(k - 1) - (k - 1) * b(k - 2)) / k;
    return b;
  }
  return Eigen::RowVector3d(1.0, u, v);
}

double DetrendFit::drift(const NdePoint& p) const {
  if (mode_ == Detrend::none) return 0.0;
  const auto it = groups_.find({p.segment, mode_ == Detrend::plane ? 0 : p.row});
  if (it == groups_.end() || it->second.c.size() == 0) return 0.0;
  return basis(it->second, p.u, p.v).dot(it->second.c);
}

void detrend(NdeImage& image, Detrend mode, int degree) {
  if (mode == Detrend::none || image.points.empty()) return;
  DetrendFit fit(mode, degree, std::numeric_limits<size_t>::max());
  for (const NdePoint& p : image.points) fit.add(p);
  fit.fit();
  for (NdePoint& p : image.points) p.value -= fit.drift(p);
}

}  // namespace nde5d::nde
