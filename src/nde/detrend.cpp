// Drift out of the NDE image: eddy-current lift-off and coupling change
// slowly along a row, a defect does not. Each fit is robust (least squares,
// then again without the points beyond 3 MAD), so a defect stays in.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "median.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/nde/fuse.hpp"

namespace nde5d::nde {

namespace {

// value ~ basis(point) . c, fitted twice: all points, then those within 3
// MAD of the first fit. Returns c.
Eigen::VectorXd robust_fit(const std::vector<const NdePoint*>& pts,
                           const std::function<Eigen::VectorXd(const NdePoint&)>& basis) {
  const auto n = static_cast<Eigen::Index>(pts.size());
  const Eigen::Index m = basis(*pts.front()).size();
  Eigen::MatrixXd A(n, m);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    A.row(i) = basis(*pts[static_cast<size_t>(i)]).transpose();
    b(i) = pts[static_cast<size_t>(i)]->value;
  }
  Eigen::VectorXd c = A.colPivHouseholderQr().solve(b);
  std::vector<double> r(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) r[static_cast<size_t>(i)] = std::abs(b(i) - A.row(i).dot(c));
  const double limit = 3.0 * 1.4826 * median(r);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < n; ++i)
    if (r[static_cast<size_t>(i)] <= limit) keep.push_back(i);
  if (static_cast<Eigen::Index>(keep.size()) <= m) return c;
  Eigen::MatrixXd A2(static_cast<Eigen::Index>(keep.size()), m);
  Eigen::VectorXd b2(static_cast<Eigen::Index>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) {
    A2.row(static_cast<Eigen::Index>(k)) = A.row(keep[k]);
    b2(static_cast<Eigen::Index>(k)) = b(keep[k]);
  }
  return A2.colPivHouseholderQr().solve(b2);
}

}  // namespace

void detrend(NdeImage& image, Detrend mode) {
  if (mode == Detrend::none || image.points.empty()) return;
  std::map<std::pair<int, int>, std::vector<NdePoint*>> groups;  // (segment, row) or (segment, 0)
  for (NdePoint& p : image.points) {
    if (p.segment < 0)
      throw InputError("fuse: detrend needs the toolpath's rows (the job's toolpath:, --toolpath)");
    groups[{p.segment, mode == Detrend::plane ? 0 : p.row}].push_back(&p);
  }
  for (auto& [key, pts] : groups) {
    if (mode == Detrend::row_median) {
      std::vector<double> v;
      for (const NdePoint* p : pts) v.push_back(p->value);
      const double m = median(v);
      for (NdePoint* p : pts) p->value -= m;
      continue;
    }
    const std::vector<const NdePoint*> view(pts.begin(), pts.end());
    std::function<Eigen::VectorXd(const NdePoint&)> basis;
    if (mode == Detrend::row_linear)
      basis = [](const NdePoint& p) { return Eigen::Vector2d(1.0, p.v); };
    else
      basis = [](const NdePoint& p) { return Eigen::Vector3d(1.0, p.u, p.v); };
    if (view.size() <= static_cast<size_t>(basis(*view.front()).size())) continue;
    const Eigen::VectorXd c = robust_fit(view, basis);
    for (NdePoint* p : pts) p->value -= basis(*p).dot(c);
  }
}

}  // namespace nde5d::nde
