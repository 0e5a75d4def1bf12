#include "nde5d/nde/image.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "hash_grid.hpp"
#include "median.hpp"
#include "nde5d/core/error.hpp"

namespace nde5d::nde {

void Normalization::validate() const {
  if (!(low_percentile >= 0 && low_percentile < high_percentile && high_percentile <= 100))
    throw OptionError("normalization.percentiles",
                      "must be two percentiles 0 <= low < high <= 100");
  if (limits == Limits::fixed && !(std::isfinite(low) && std::isfinite(high) && low < high))
    throw OptionError("normalization.range", "must be two finite values, low < high");
}

ValueRange value_range(const Normalization& n, std::span<const double> values) {
  if (n.limits == Limits::fixed) return {n.low, n.high};
  std::vector<double> v;
  v.reserve(values.size());
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  if (v.empty()) return {0.0, 0.0};
  if (n.limits == Limits::minmax) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return {*lo, *hi};
  }
  // Nearest-rank percentiles.
  auto at = [&](double pct) {
    const auto k =
        static_cast<size_t>(std::lround(pct / 100.0 * static_cast<double>(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
  };
  const double lo = at(n.low_percentile);
  const double hi = at(n.high_percentile);
  return {lo, hi};
}

namespace {

// matplotlib's viridis and inferno sampled at 0, 0.1, ..., 1.
constexpr std::array<Rgb, 11> kViridis = {{{68, 1, 84},
                                           {72, 36, 117},
                                           {65, 68, 135},
                                           {53, 95, 141},
                                           {42, 120, 142},
                                           {33, 145, 140},
                                           {34, 168, 132},
                                           {68, 191, 112},
                                           {122, 209, 81},
                                           {189, 223, 38},
                                           {253, 231, 37}}};
constexpr std::array<Rgb, 11> kInferno = {{{0, 0, 4},
                                           {22, 11, 57},
                                           {66, 10, 104},
                                           {106, 23, 110},
                                           {147, 38, 103},
                                           {188, 55, 84},
                                           {221, 81, 58},
                                           {243, 120, 25},
                                           {252, 165, 10},
                                           {246, 215, 70},
                                           {252, 255, 164}}};

Rgb table(const std::array<Rgb, 11>& t, double f) {
  const double x = f * 10.0;
  const auto i = static_cast<size_t>(std::min(9.0, std::floor(x)));
  const double w = x - static_cast<double>(i);
  Rgb c{};
  for (size_t k = 0; k < 3; ++k)
    c[k] = static_cast<std::uint8_t>(std::lround((1 - w) * t[i][k] + w * t[i + 1][k]));
  return c;
}

// The classic jet: blue, cyan, yellow, red, each ramp a quarter wide.
Rgb jet(double f) {
  auto ramp = [](double x) { return std::clamp(1.5 - std::abs(4.0 * x), 0.0, 1.0); };
  return {static_cast<std::uint8_t>(std::lround(255 * ramp(f - 0.75))),
          static_cast<std::uint8_t>(std::lround(255 * ramp(f - 0.5))),
          static_cast<std::uint8_t>(std::lround(255 * ramp(f - 0.25)))};
}

}  // namespace

Rgb colour(const Normalization& n, const ValueRange& range, double value) {
  if (!std::isfinite(value)) return n.no_data;
  const double f = range.high > range.low
                       ? std::clamp((value - range.low) / (range.high - range.low), 0.0, 1.0)
                       : 0.5;
  switch (n.colormap) {
    case Colormap::viridis:
      return table(kViridis, f);
    case Colormap::inferno:
      return table(kInferno, f);
    case Colormap::gray: {
      const auto g = static_cast<std::uint8_t>(std::lround(255 * f));
      return {g, g, g};
    }
    case Colormap::jet:
      return jet(f);
    case Colormap::tof:
      // Time of flight: near (early) red, far (late) blue, jet reversed.
      return jet(1.0 - f);
  }
  return n.no_data;
}

std::vector<double> values_on_mesh(const Mesh& mesh, const NdeImage& image, double footprint_m) {
  if (!(footprint_m > 0) || !std::isfinite(footprint_m))
    throw OptionError("footprint", "must be a positive length");
  HashGrid grid(footprint_m);
  for (size_t k = 0; k < image.points.size(); ++k) grid.add(image.points[k].position, k);
  std::vector<double> out(mesh.vertices.size(), std::numeric_limits<double>::quiet_NaN());
  const double r2 = footprint_m * footprint_m;
  tbb::parallel_for(size_t{0}, mesh.vertices.size(), [&](size_t i) {
    const Eigen::Vector3d& p = mesh.vertices[i];
    double sum = 0;
    size_t n = 0;
    grid.near(p, [&](size_t k) {
      if ((image.points[k].position - p).squaredNorm() > r2) return;
      sum += image.points[k].value;
      ++n;
    });
    if (n) out[i] = sum / static_cast<double>(n);
  });
  return out;
}

std::vector<CScan> cscans(const NdeImage& image, const Toolpath& toolpath) {
  // The scan step of each segment: the median u step between rows and v
  // step along a row of its surface waypoints.
  std::map<int, std::vector<double>> du, dv;
  std::map<int, std::map<int, double>> row_u;
  const auto& w = toolpath.waypoints;
  for (size_t k = 0; k < w.size(); ++k) {
    if (w[k].kind != WaypointKind::surface) continue;
    row_u[w[k].segment][w[k].row] = w[k].u;
    if (k > 0 && w[k - 1].kind == WaypointKind::surface && w[k - 1].segment == w[k].segment &&
        w[k - 1].row == w[k].row && w[k - 1].v != w[k].v)
      dv[w[k].segment].push_back(std::abs(w[k].v - w[k - 1].v));
  }
  for (const auto& [segment, rows] : row_u) {
    double previous = std::numeric_limits<double>::quiet_NaN();
    for (const auto& [row, u] : rows) {
      if (std::isfinite(previous) && u != previous) du[segment].push_back(std::abs(u - previous));
      previous = u;
    }
  }
  std::map<int, std::vector<size_t>> by_segment;
  for (size_t k = 0; k < image.points.size(); ++k)
    if (image.points[k].segment >= 0) by_segment[image.points[k].segment].push_back(k);
  std::vector<CScan> out;
  for (const auto& [segment, ks] : by_segment) {
    CScan c;
    c.segment = segment;
    c.dv = dv[segment].empty() ? 0.001 : median(dv[segment]);
    c.du = du[segment].empty() ? c.dv : median(du[segment]);
    double u_lo = std::numeric_limits<double>::infinity(), u_hi = -u_lo, v_lo = u_lo, v_hi = -u_lo;
    for (size_t k : ks) {
      u_lo = std::min(u_lo, image.points[k].u);
      u_hi = std::max(u_hi, image.points[k].u);
      v_lo = std::min(v_lo, image.points[k].v);
      v_hi = std::max(v_hi, image.points[k].v);
    }
    // Cells centred on the scan grid's lines: u0 a row's u, v0 a column's v.
    const double u_ref = row_u[segment].begin()->second;
    c.u0 = u_ref + std::floor((u_lo - u_ref) / c.du + 0.5) * c.du;
    c.v0 = v_lo;
    c.rows = static_cast<int>(std::floor((u_hi - c.u0) / c.du + 0.5)) + 1;
    c.cols = static_cast<int>(std::floor((v_hi - c.v0) / c.dv + 0.5)) + 1;
    constexpr long long kMaxCells = 64LL << 20;
    if (static_cast<long long>(c.rows) * c.cols > kMaxCells)
      throw InputError("fuse: segment " + std::to_string(segment) + "'s C-scan would have " +
                       std::to_string(static_cast<long long>(c.rows) * c.cols) +
                       " cells; its scan step is too fine for its extent");
    std::vector<double> sum(static_cast<size_t>(c.rows) * static_cast<size_t>(c.cols), 0.0);
    std::vector<int> count(sum.size(), 0);
    for (size_t k : ks) {
      const int i = std::clamp(
          static_cast<int>(std::floor((image.points[k].u - c.u0) / c.du + 0.5)), 0, c.rows - 1);
      const int j = std::clamp(
          static_cast<int>(std::floor((image.points[k].v - c.v0) / c.dv + 0.5)), 0, c.cols - 1);
      const size_t at =
          static_cast<size_t>(i) * static_cast<size_t>(c.cols) + static_cast<size_t>(j);
      sum[at] += image.points[k].value;
      ++count[at];
    }
    c.cells.resize(sum.size());
    for (size_t k = 0; k < sum.size(); ++k)
      c.cells[k] = count[k] ? static_cast<float>(sum[k] / count[k])
                            : std::numeric_limits<float>::quiet_NaN();
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace nde5d::nde
