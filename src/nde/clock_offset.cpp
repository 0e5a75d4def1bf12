#include "clock_offset.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "median.hpp"
#include "nde5d/core/error.hpp"
#include "pose_interpolation.hpp"

namespace nde5d::nde {

namespace {

// One surface row of the toolpath, with the pose-log times at which the
// TCP reached its first and its last waypoint.
struct Row {
  Eigen::Vector3d first, last;            // the TCP at its first and last waypoint
  Eigen::Vector3d first_spot, last_spot;  // the surface under them (standoff along tool z)
  double t_first = 0.0, t_last = 0.0;
};

// The first time from `from` on at which the pose log passes within `reach`
// of `p`, at the nearest point of that pass (on the polyline between rows,
// so a slow log is not off by half its spacing).
std::optional<double> time_of_pass(const PoseLog& log, const Eigen::Vector3d& p, size_t& from,
                                   double reach) {
  double best = reach;
  std::optional<double> t;
  for (size_t i = from; i + 1 < log.t_s.size(); ++i) {
    const Eigen::Vector3d a = log.T_world_tool[i].translation();
    const Eigen::Vector3d d = log.T_world_tool[i + 1].translation() - a;
    const double f =
        d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    const double dist = (a + f * d - p).norm();
    if (dist < best) {
      best = dist;
      t = log.t_s[i] + f * (log.t_s[i + 1] - log.t_s[i]);
      from = i;
    } else if (t && dist > best + reach) {  // NOLINT(bugprone-branch-clone): distinct stop reasons
      // the pass is over
      break;
    } else if (t && dist > best && f == 0.0 && best < 1e-9) {
      break;  // arrived exactly, then moved on
    }
  }
  return t;
}

// The time the pose log is at `end` of a row it runs along between t0 and
// t1: a line through (distance from `end`, time) of the samples within
// kEndReach of it, at distance 0. Nothing with fewer than 3 samples.
std::optional<double> extrapolated_time(const PoseLog& poses, const Eigen::Vector3d& end, double t0,
                                        double t1) {
  constexpr double kEndReach = 0.002;
  double n = 0, sd = 0, st = 0, sdd = 0, sdt = 0;
  const auto begin = static_cast<size_t>(std::upper_bound(poses.t_s.begin(), poses.t_s.end(), t0) -
                                         poses.t_s.begin());
  for (size_t i = begin; i < poses.t_s.size() && poses.t_s[i] < t1; ++i) {
    const double d = (poses.T_world_tool[i].translation() - end).norm();
    if (d > kEndReach) continue;
    n += 1;
    sd += d;
    st += poses.t_s[i];
    sdd += d * d;
    sdt += d * poses.t_s[i];
  }
  const double den = n * sdd - sd * sd;
  if (n < 3 || !(den > 0)) return std::nullopt;
  const double b = (n * sdt - sd * st) / den;
  return (st - b * sd) / n;
}

std::vector<Row> rows_in_pose_log(const PoseLog& poses, const Toolpath& path, double standoff_m) {
  std::vector<Row> rows;
  const auto& w = path.waypoints;
  for (size_t k = 0; k < w.size(); ++k) {
    if (w[k].kind != WaypointKind::surface) continue;
    const bool starts = k == 0 || w[k - 1].kind != WaypointKind::surface ||
                        w[k - 1].row != w[k].row || w[k - 1].segment != w[k].segment;
    const Eigen::Vector3d spot = w[k].T_world_tool * Eigen::Vector3d(0, 0, standoff_m);
    if (starts) rows.push_back({w[k].position(), w[k].position(), spot, spot});
    rows.back().last = w[k].position();
    rows.back().last_spot = spot;
  }
  // A row of one waypoint is never scanned along: no trigger edge, no direction.
  std::erase_if(rows, [](const Row& r) { return r.first == r.last; });
  constexpr double kReach = 0.001;
  size_t from = 0;
  for (size_t r = 0; r < rows.size(); ++r) {
    const auto t0 = time_of_pass(poses, rows[r].first, from, kReach);
    const auto t1 = time_of_pass(poses, rows[r].last, from, kReach);
    if (!t0 || !t1)
      throw InputError(
          "fuse: clock_offset estimate: the pose log never passes within 1 mm of row " +
          std::to_string(r) + "'s " + (t0 ? "last" : "first") +
          " waypoint; is it the log of this toolpath?");
    rows[r].t_first = *t0;
    rows[r].t_last = *t1;
    // The nearest point of a sampled corner is off by up to half a sample;
    // near each end the TCP moves steadily and nearly straight, so the
    // row's samples within kEndReach of it, their times against their
    // distance from it fitted by a line, place the end better (a fit over
    // the whole row would assume the row straight: on a wavy part its
    // chord is not its length).
    rows[r].t_first = extrapolated_time(poses, rows[r].first, *t0, *t1).value_or(*t0);
    rows[r].t_last = extrapolated_time(poses, rows[r].last, *t0, *t1).value_or(*t1);
  }
  return rows;
}

double reading_period(const Readings& r) {
  std::vector<double> d;
  for (size_t k = 1; k < r.t_s.size(); ++k)
    if (r.t_s[k] > r.t_s[k - 1]) d.push_back(r.t_s[k] - r.t_s[k - 1]);
  return d.empty() ? 0.0 : median(d);
}

// The offset from its samples (one per edge or per row): their median, their
// spread (1.4826 MAD, the sigma of a normal spread) as the residual jitter,
// and the median's uncertainty from both, each sample known to within
// `resolution` (uniform: sigma resolution / sqrt 12).
ClockOffset from_samples(const std::vector<double>& samples, double resolution,
                         std::string method) {
  ClockOffset c;
  c.method = std::move(method);
  c.offset_s = median(samples);
  std::vector<double> dev;
  for (double x : samples) dev.push_back(std::abs(x - c.offset_s));
  c.residual_jitter_s = 1.4826 * median(dev);
  c.uncertainty_s = 1.25 * std::hypot(c.residual_jitter_s, resolution / std::sqrt(12.0)) /
                    std::sqrt(static_cast<double>(samples.size()));
  return c;
}

ClockOffset from_trigger(const Readings& r, const std::vector<Row>& rows, double period) {
  std::vector<double> rising, falling;
  for (size_t k = 1; k < r.size(); ++k) {
    if (r.t_s[k] <= r.t_s[k - 1]) continue;
    const double mid = 0.5 * (r.t_s[k] + r.t_s[k - 1]);
    if (r.trigger[k - 1] == 0 && r.trigger[k] == 1) rising.push_back(mid);
    if (r.trigger[k - 1] == 1 && r.trigger[k] == 0) falling.push_back(mid);
  }
  // A log that starts (ends) inside a row saw no edge for that row's start (end).
  const size_t skip_first = r.trigger.front() == 1 ? 1 : 0;
  const size_t skip_last = r.trigger.back() == 1 ? 1 : 0;
  if (rising.size() + skip_first != rows.size() || falling.size() + skip_last != rows.size())
    throw InputError(
        "fuse: clock_offset estimate: the trigger column rises " + std::to_string(rising.size()) +
        " and falls " + std::to_string(falling.size()) + " times" +
        (skip_first ? " (it starts high)" : "") + (skip_last ? " (it ends high)" : "") +
        ", the toolpath has " + std::to_string(rows.size()) + " rows");
  std::vector<double> d;
  for (size_t k = 0; k < rising.size(); ++k) d.push_back(rising[k] - rows[k + skip_first].t_first);
  for (size_t k = 0; k < falling.size(); ++k) d.push_back(falling[k] - rows[k].t_last);
  if (d.empty()) throw InputError("fuse: clock_offset estimate: the trigger column never changes");
  // Each edge is known to within a reading period.
  return from_samples(d, period, "trigger");
}

// How badly rows scanned in opposite directions disagree when the readings
// are placed with offset `delta`: each row's readings binned by their
// distance along it, against the mean of the two rows beside it (scanned
// the other way), which cancels a feature's drift from row to row (a
// diagonal crack) to first order.
class RowMismatch {
 public:
  RowMismatch(const PoseLog& poses, const std::vector<Eigen::Vector3d>& spots, const Readings& r,
              const std::vector<Row>& rows, size_t channel, double bin)
      : poses_(poses), spots_(spots), r_(r), rows_(rows), channel_(channel), bin_(bin) {
    for (size_t k = 1; k + 1 < rows.size(); ++k) {
      const Eigen::Vector3d d = rows[k].last - rows[k].first;
      if (d.dot(rows[k - 1].last - rows[k - 1].first) < 0 &&
          d.dot(rows[k + 1].last - rows[k + 1].first) < 0)
        middles_.push_back(k);
    }
  }
  [[nodiscard]] bool has_rows() const { return !middles_.empty(); }
  /// Per middle row: the sum of squared differences and how many bins.
  using PerRow = std::vector<std::pair<double, size_t>>;
  /// The whole mismatch: mean over every bin of every row.
  static double total(const PerRow& rows) {
    double sum = 0;
    size_t n = 0;
    for (const auto& [s, k] : rows) {
      sum += s;
      n += k;
    }
    return n ? sum / static_cast<double>(n) : std::numeric_limits<double>::infinity();
  }
  PerRow operator()(double delta) const {
    // Each row's bins along the middle row's direction of its triple, from
    // that row's first waypoint: rows k-1 and k+1 are binned in k's frame.
    struct Bins {
      std::vector<double> sum;
      std::vector<int> count;
    };
    std::vector<Bins> bins(middles_.size() * 3);
    std::vector<Eigen::Vector3d> dir(middles_.size());
    std::vector<double> length(middles_.size());
    for (size_t m = 0; m < middles_.size(); ++m) {
      const Row& row = rows_[middles_[m]];
      length[m] = (row.last_spot - row.first_spot).norm();
      dir[m] = (row.last_spot - row.first_spot) / length[m];
      const auto nb = static_cast<size_t>(std::ceil(length[m] / bin_)) + 1;
      for (size_t j = 0; j < 3; ++j)
        bins[3 * m + j] = {std::vector<double>(nb), std::vector<int>(nb)};
    }
    size_t r = 0, p = 0;
    double previous = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < r_.size(); ++k) {
      const double value = r_.value(k, channel_);
      if (!std::isfinite(value) || r_.t_s[k] <= previous) continue;
      previous = r_.t_s[k];
      const double t = r_.t_s[k] - delta;
      while (r < rows_.size() && t > rows_[r].t_last) ++r;
      if (r == rows_.size()) break;
      if (t < rows_[r].t_first) continue;
      while (p + 1 < poses_.t_s.size() && poses_.t_s[p + 1] < t) ++p;
      if (p + 1 >= poses_.t_s.size() || t < poses_.t_s[p]) continue;
      const double f = (t - poses_.t_s[p]) / (poses_.t_s[p + 1] - poses_.t_s[p]);
      const Eigen::Vector3d x = (1 - f) * spots_[p] + f * spots_[p + 1];
      // The triples this row is in: as the middle (j = 1) or beside one.
      for (size_t j = 0; j < 3; ++j) {
        if (r + 1 < j) continue;
        const size_t middle = r + 1 - j;
        const auto it = std::lower_bound(middles_.begin(), middles_.end(), middle);
        if (it == middles_.end() || *it != middle) continue;
        const auto m = static_cast<size_t>(it - middles_.begin());
        const double along = (x - rows_[middle].first_spot).dot(dir[m]);
        if (along < 0 || along > length[m]) continue;
        const auto b = static_cast<size_t>(along / bin_);
        bins[3 * m + j].sum[b] += value;
        ++bins[3 * m + j].count[b];
      }
    }
    PerRow out(middles_.size(), {0.0, 0});
    for (size_t m = 0; m < middles_.size(); ++m) {
      const Bins& a = bins[3 * m + 2];
      const Bins& mid = bins[3 * m + 1];
      const Bins& c = bins[3 * m];
      for (size_t b = 0; b < mid.sum.size(); ++b) {
        if (!mid.count[b] || !a.count[b] || !c.count[b]) continue;
        const double d =
            mid.sum[b] / mid.count[b] - 0.5 * (a.sum[b] / a.count[b] + c.sum[b] / c.count[b]);
        out[m].first += d * d;
        ++out[m].second;
      }
    }
    return out;
  }

 private:
  const PoseLog& poses_;
  const std::vector<Eigen::Vector3d>& spots_;  // per pose row: where its axis met the part
  const Readings& r_;
  const std::vector<Row>& rows_;
  size_t channel_;
  double bin_;
  std::vector<size_t> middles_;  ///< rows whose neighbours both ran the other way
};

ClockOffset from_bidirectional_rows(const PoseLog& poses, const Readings& r,
                                    const std::vector<Row>& rows, size_t channel, double period,
                                    const raycast::Scene* scene, double standoff_m) {
  // Readings are binned where the probe looked, not where the TCP was: on a
  // sloped or rippled part the TCP stands off the surface sideways, by an
  // amount that differs from row to row.
  std::vector<Eigen::Vector3d> spots(poses.t_s.size());
  tbb::parallel_for(size_t{0}, spots.size(), [&](size_t p) {
    const Pose& T = poses.T_world_tool[p];
    const Eigen::Vector3d z = T.linear().col(2);
    spots[p] = T.translation() + standoff_m * z;
    if (!scene) return;
    const double back = 0.01;
    const raycast::Hit h =
        scene->intersect({T.translation() - back * z, z, back + standoff_m + 0.05});
    if (h.is_hit()) spots[p] = T.translation() + (h.t - back) * z;
  });
  // Bins of two reading spacings along a row (at least 0.2 mm).
  std::vector<double> speeds;
  for (const Row& row : rows)
    if (row.t_last > row.t_first)
      speeds.push_back((row.last - row.first).norm() / (row.t_last - row.t_first));
  const double speed = speeds.empty() ? 0.05 : median(speeds);
  const RowMismatch mismatch(poses, spots, r, rows, channel, std::max(2 * speed * period, 0.0002));
  if (!mismatch.has_rows())
    throw InputError(
        "fuse: clock_offset estimate: no trigger column and no three neighbouring rows scanned "
        "in alternating directions; give clock_offset as a time");
  // Coarse (10 ms) over the whole range, all rows together.
  const double coarse = 0.01;
  std::vector<double> offsets, costs;
  for (double d = -kMaxEstimatedOffsetS; d <= kMaxEstimatedOffsetS + 1e-12; d += coarse) {
    offsets.push_back(d);
    costs.push_back(RowMismatch::total(mismatch(d)));
  }
  std::vector<double> finite;
  for (double c : costs)
    if (std::isfinite(c)) finite.push_back(c);
  const auto lowest =
      static_cast<size_t>(std::min_element(costs.begin(), costs.end()) - costs.begin());
  if (finite.empty() || !std::isfinite(costs[lowest]) || median(finite) <= costs[lowest] * 1.2)
    throw InputError(
        "fuse: clock_offset estimate: rows scanned both ways show nothing to align (the image is "
        "flat); give clock_offset as a time");
  // Then each row alone at the reading period around it, and the median of
  // the rows that hold a feature: a feature that changes between rows (a
  // crack's end) misaligns its own rows, not the estimate.
  const double rough = offsets[lowest];
  const double h = std::clamp(period, 1e-4, coarse);
  std::vector<double> fine;
  std::vector<RowMismatch::PerRow> per;
  for (double d = rough - 2 * coarse; d <= rough + 2 * coarse + 1e-12; d += h) {
    fine.push_back(d);
    per.push_back(mismatch(d));
  }
  std::vector<double> found;
  for (size_t m = 0; m < per.front().size(); ++m) {
    std::vector<double> c;
    for (const auto& p : per)
      c.push_back(p[m].second ? p[m].first / static_cast<double>(p[m].second)
                              : std::numeric_limits<double>::infinity());
    const auto best = static_cast<size_t>(std::min_element(c.begin(), c.end()) - c.begin());
    if (best == 0 || best + 1 == c.size() || !std::isfinite(c[best - 1]) ||
        !std::isfinite(c[best + 1]))
      continue;  // no minimum inside the window
    // A row with nothing on it is flat: its ends must lie well above its best.
    if (!(std::min(c.front(), c.back()) > 2.0 * c[best])) continue;
    double at = fine[best];
    const double den = c[best - 1] - 2 * c[best] + c[best + 1];
    if (den > 0) at += 0.5 * h * (c[best - 1] - c[best + 1]) / den;
    found.push_back(at);
  }
  if (found.empty())
    throw InputError(
        "fuse: clock_offset estimate: no row scanned both ways holds a feature to align; give "
        "clock_offset as a time");
  return from_samples(found, h, "bidirectional_rows");
}
}  // namespace

ClockOffset estimate_clock_offset(const PoseLog& poses, const Readings& readings,
                                  const Toolpath* toolpath, size_t value_channel,
                                  const raycast::Scene* scene, double standoff_m) {
  if (!toolpath)
    throw InputError(
        "fuse: clock_offset estimate needs the toolpath (the job's toolpath:, --toolpath) to know "
        "the rows");
  const std::vector<Row> rows = rows_in_pose_log(poses, *toolpath, standoff_m);
  if (rows.empty()) throw InputError("fuse: clock_offset estimate: the toolpath has no rows");
  const double period = reading_period(readings);
  if (!readings.trigger.empty()) return from_trigger(readings, rows, period);
  return from_bidirectional_rows(poses, readings, rows, value_channel, period, scene, standoff_m);
}

}  // namespace nde5d::nde
