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
    throw OptionError("low_percentile",
                      "and high_percentile must be two percentiles 0 <= low < high <= 100");
  if (limits == Limits::fixed && !(std::isfinite(low) && std::isfinite(high) && low < high))
    throw OptionError("low", "and high must be two finite values, low < high (limits: fixed)");
}

size_t reservoir_slot(size_t seen, size_t cap) {
  if (seen < cap) return seen;
  std::uint64_t x = static_cast<std::uint64_t>(seen) + 0x9e3779b97f4a7c15ull;  // splitmix64
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  x ^= x >> 31;
  const auto j = static_cast<size_t>(x % (static_cast<std::uint64_t>(seen) + 1));
  return j < cap ? j : cap;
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

MeshValues::MeshValues(const Mesh& mesh, double footprint_m)
    : mesh_(mesh), footprint_m_(footprint_m) {
  if (!(footprint_m > 0) || !std::isfinite(footprint_m))
    throw OptionError("footprint", "must be a positive length");
  grid_ = std::make_shared<HashGrid>(footprint_m);
  for (size_t i = 0; i < mesh.vertices.size(); ++i) grid_->add(mesh.vertices[i], i);
  sum_.assign(mesh.vertices.size(), 0.0);
  count_.assign(mesh.vertices.size(), 0);
}

void MeshValues::add(const NdeImage& chunk) {
  // The vertices under each point's footprint, found in parallel blocks,
  // then summed in reading order (the same sums on any thread count).
  constexpr size_t kBlock = 4096;
  const size_t blocks = (chunk.points.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<std::pair<std::uint32_t, double>>> hits(blocks);
  const double r2 = footprint_m_ * footprint_m_;
  tbb::parallel_for(size_t{0}, blocks, [&](size_t b) {
    for (size_t k = b * kBlock; k < std::min(chunk.points.size(), (b + 1) * kBlock); ++k) {
      const NdePoint& p = chunk.points[k];
      grid_->near(p.position, [&](size_t i) {
        if ((mesh_.vertices[i] - p.position).squaredNorm() <= r2)
          hits[b].emplace_back(static_cast<std::uint32_t>(i), p.value);
      });
    }
  });
  for (const auto& block : hits)
    for (const auto& [i, value] : block) {
      sum_[i] += value;
      ++count_[i];
    }
}

std::vector<double> MeshValues::values() const {
  std::vector<double> out(sum_.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < out.size(); ++i)
    if (count_[i]) out[i] = sum_[i] / static_cast<double>(count_[i]);
  return out;
}

std::vector<double> values_on_mesh(const Mesh& mesh, const NdeImage& image, double footprint_m) {
  MeshValues m(mesh, footprint_m);
  m.add(image);
  return m.values();
}

double finest_cell(const FuseOptions& options) {
  double finest = std::numeric_limits<double>::infinity();
  if (!options.array) return finest;
  const auto& e = options.array->elements;
  for (size_t i = 0; i < e.size(); ++i)
    for (size_t j = i + 1; j < e.size(); ++j) {
      const double d = (e[i].at - e[j].at).norm();
      if (d > 1e-6) finest = std::min(finest, d);
    }
  return finest;
}

CScanGrids::CScanGrids(const Toolpath& toolpath, double finest_cell_m, bool track_nearest)
    : track_nearest_(track_nearest) {
  // The scan step of each segment: the median u step between rows and v
  // step along a row of its surface waypoints; the grid covers them with
  // a margin, its cells centred on the scan grid's lines.
  std::map<int, std::vector<double>> du, dv;
  std::map<int, std::map<int, double>> row_u;
  std::map<int, std::array<double, 4>> box;  // u_lo, u_hi, v_lo, v_hi
  const auto& w = toolpath.waypoints;
  for (size_t k = 0; k < w.size(); ++k) {
    if (w[k].kind != WaypointKind::surface) continue;
    row_u[w[k].segment][w[k].row] = w[k].u;
    auto [it, is_new] =
        box.try_emplace(w[k].segment, std::array<double, 4>{w[k].u, w[k].u, w[k].v, w[k].v});
    auto& b = it->second;
    b = {std::min(b[0], w[k].u), std::max(b[1], w[k].u), std::min(b[2], w[k].v),
         std::max(b[3], w[k].v)};
    if (is_new) v_ref_[w[k].segment] = w[k].v;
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
    Grid g;
    g.dv = dv[segment].empty() ? 0.001 : median(dv[segment]);
    g.du = du[segment].empty() ? g.dv : median(du[segment]);
    g.du = std::min(g.du, finest_cell_m);
    g.dv = std::min(g.dv, finest_cell_m);
    const double u_ref = rows.begin()->second, v_ref = v_ref_[segment];
    const auto& b = box[segment];
    // A point lies within reach of a waypoint (1.5 steps and the standoff
    // tolerance): a margin of 20 mm, and at least 8 cells, holds it.
    const int mu = std::max(8, static_cast<int>(std::ceil(0.02 / g.du)));
    const int mv = std::max(8, static_cast<int>(std::ceil(0.02 / g.dv)));
    const int i0 = static_cast<int>(std::floor((b[0] - u_ref) / g.du + 0.5)) - mu;
    const int i1 = static_cast<int>(std::floor((b[1] - u_ref) / g.du + 0.5)) + mu;
    const int j0 = static_cast<int>(std::floor((b[2] - v_ref) / g.dv + 0.5)) - mv;
    const int j1 = static_cast<int>(std::floor((b[3] - v_ref) / g.dv + 0.5)) + mv;
    g.u0 = u_ref + i0 * g.du;
    g.v0 = v_ref + j0 * g.dv;
    g.rows = i1 - i0 + 1;
    g.cols = j1 - j0 + 1;
    constexpr long long kMaxCells = 64LL << 20;
    if (static_cast<long long>(g.rows) * g.cols > kMaxCells)
      throw InputError("fuse: segment " + std::to_string(segment) + "'s C-scan would have " +
                       std::to_string(static_cast<long long>(g.rows) * g.cols) +
                       " cells; its scan step is too fine for its extent");
    g.sum.assign(static_cast<size_t>(g.rows) * static_cast<size_t>(g.cols), 0.0);
    g.count.assign(g.sum.size(), 0);
    if (track_nearest_) {
      g.nearest.assign(g.sum.size(), -1);
      g.nearest_d2.assign(g.sum.size(), std::numeric_limits<float>::infinity());
    }
    grids_.emplace(segment, std::move(g));
  }
}

void CScanGrids::add(const NdeImage& chunk) {
  for (const NdePoint& p : chunk.points) {
    const auto it = grids_.find(p.segment);
    if (it == grids_.end()) continue;
    Grid& g = it->second;
    const int i =
        std::clamp(static_cast<int>(std::floor((p.u - g.u0) / g.du + 0.5)), 0, g.rows - 1);
    const int j =
        std::clamp(static_cast<int>(std::floor((p.v - g.v0) / g.dv + 0.5)), 0, g.cols - 1);
    const size_t at = static_cast<size_t>(i) * static_cast<size_t>(g.cols) + static_cast<size_t>(j);
    g.sum[at] += p.value;
    ++g.count[at];
    if (track_nearest_) {
      const double du = p.u - (g.u0 + i * g.du), dv = p.v - (g.v0 + j * g.dv);
      const auto d2 = static_cast<float>(du * du + dv * dv);
      if (d2 < g.nearest_d2[at]) {
        g.nearest_d2[at] = d2;
        g.nearest[at] = static_cast<std::int64_t>(p.reading);
      }
    }
    g.i_lo = std::min(g.i_lo, i);
    g.i_hi = std::max(g.i_hi, i);
    g.j_lo = std::min(g.j_lo, j);
    g.j_hi = std::max(g.j_hi, j);
  }
}

std::vector<CScan> CScanGrids::cscans() const {
  // Each grid cropped to the cells the readings reached.
  std::vector<CScan> out;
  for (const auto& [segment, g] : grids_) {
    if (g.i_lo > g.i_hi) continue;
    CScan c;
    c.segment = segment;
    c.du = g.du;
    c.dv = g.dv;
    c.u0 = g.u0 + g.i_lo * g.du;
    c.v0 = g.v0 + g.j_lo * g.dv;
    c.rows = g.i_hi - g.i_lo + 1;
    c.cols = g.j_hi - g.j_lo + 1;
    c.cells.resize(static_cast<size_t>(c.rows) * static_cast<size_t>(c.cols));
    if (track_nearest_) c.nearest_reading.resize(c.cells.size());
    for (int i = 0; i < c.rows; ++i)
      for (int j = 0; j < c.cols; ++j) {
        const size_t from = static_cast<size_t>(i + g.i_lo) * static_cast<size_t>(g.cols) +
                            static_cast<size_t>(j + g.j_lo);
        const size_t to =
            static_cast<size_t>(i) * static_cast<size_t>(c.cols) + static_cast<size_t>(j);
        c.cells[to] = g.count[from] ? static_cast<float>(g.sum[from] / g.count[from])
                                    : std::numeric_limits<float>::quiet_NaN();
        if (track_nearest_) c.nearest_reading[to] = g.nearest[from];
      }
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<CScan> cscans(const NdeImage& image, const Toolpath& toolpath, double finest_cell_m) {
  CScanGrids grids(toolpath, finest_cell_m);
  grids.add(image);
  return grids.cscans();
}

}  // namespace nde5d::nde
