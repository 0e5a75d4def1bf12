#include "nde5d/nde/fuse.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "clock_offset.hpp"
#include "hash_grid.hpp"
#include "nde5d/core/error.hpp"
#include "pose_interpolation.hpp"

namespace nde5d::nde {

std::string_view to_string(SetAside reason) { return enum_name(reason); }

size_t NdeImage::set_aside_total() const {
  size_t n = 0;
  for (const auto& [reason, count] : set_aside) n += count;
  return n;
}

void FuseOptions::validate() const {
  auto length = [](double v, const char* field, bool zero_ok) {
    if (!std::isfinite(v) || v < 0 || (!zero_ok && v == 0))
      throw OptionError(field, std::string("must be a ") + (zero_ok ? "non-negative" : "positive") +
                                   " length, got " + std::to_string(v));
  };
  length(standoff_m, "standoff", true);
  length(standoff_tolerance_m, "standoff_tolerance", false);
  length(pose_noise_m, "pose_noise", true);
  if (!(max_pose_gap_s > 0) || !std::isfinite(max_pose_gap_s))
    throw OptionError("max_pose_gap", "must be a positive time");
  if (!(timing_jitter_s >= 0) || !std::isfinite(timing_jitter_s))
    throw OptionError("timing_jitter", "must be a non-negative time");
  if (clock_offset_s && !std::isfinite(*clock_offset_s))
    throw OptionError("clock_offset", "must be a time or 'estimate'");
}

PoseLog poses_from_joints(const JointLog& joints, const kin::RobotModel& robot,
                          const kin::CellFrames& cell) {
  PoseLog out;
  out.t_s = joints.t_s;
  out.repeated_rows = joints.repeated_rows;
  out.T_world_tool.reserve(joints.t_s.size());
  for (const auto& q : joints.joints_rad)
    out.T_world_tool.push_back(kin::world_tool_pose(robot, cell, q));
  return out;
}

namespace {

// Where the probe's axis meets the part: cast from a little behind the TCP
// (a contact probe's TCP lies on the surface), and measure from the TCP.
struct AxisHit {
  bool hit = false;
  double standoff_m = 0.0;
  Eigen::Vector3d point, normal;
};

AxisHit cast_axis(const Mesh& mesh, const raycast::Scene& scene, const Pose& T_world_tool,
                  const FuseOptions& o) {
  const Eigen::Vector3d z = T_world_tool.linear().col(2);
  const double back = o.standoff_tolerance_m + 0.001;
  raycast::Ray ray{T_world_tool.translation() - back * z, z,
                   back + o.standoff_m + o.standoff_tolerance_m + 0.05};
  raycast::Hit h = scene.intersect(ray);
  AxisHit a;
  if (!h.is_hit()) return a;
  raycast::refine_hit(mesh, ray, h);
  a.hit = true;
  a.standoff_m = h.t - back;
  a.point = ray.origin + h.t * z;
  const Eigen::Vector3i& f = mesh.triangles[static_cast<size_t>(h.face)];
  if (mesh.vertex_normals.size() == mesh.vertices.size()) {
    a.normal = ((1 - h.u - h.v) * mesh.vertex_normals[static_cast<size_t>(f[0])] +
                h.u * mesh.vertex_normals[static_cast<size_t>(f[1])] +
                h.v * mesh.vertex_normals[static_cast<size_t>(f[2])])
                   .normalized();
  } else {
    const Eigen::Vector3d& p0 = mesh.vertices[static_cast<size_t>(f[0])];
    a.normal = (mesh.vertices[static_cast<size_t>(f[1])] - p0)
                   .cross(mesh.vertices[static_cast<size_t>(f[2])] - p0)
                   .normalized();
  }
  if (a.normal.dot(z) > 0) a.normal = -a.normal;  // outward: against the probe's axis
  return a;
}

// The toolpath's surface waypoints where their axes meet the part, in a
// hash grid, and each segment's map from a surface point to its (u, v):
// the approach plane's projection is affine in the point, fitted by least
// squares (minimum norm, so a flat segment needs no depth).
class SurfaceIndex {
 public:
  SurfaceIndex(const Mesh& mesh, const raycast::Scene& scene, const Toolpath& path,
               const FuseOptions& o) {
    std::vector<double> steps;
    for (size_t k = 0; k < path.waypoints.size(); ++k) {
      const Waypoint& w = path.waypoints[k];
      if (w.kind != WaypointKind::surface) continue;
      const AxisHit a = cast_axis(mesh, scene, w.T_world_tool, o);
      const Eigen::Vector3d p =
          a.hit ? a.point : Eigen::Vector3d(w.T_world_tool * Eigen::Vector3d(0, 0, o.standoff_m));
      if (!points_.empty() && k > 0 && path.waypoints[k - 1].kind == WaypointKind::surface &&
          path.waypoints[k - 1].row == w.row && path.waypoints[k - 1].segment == w.segment)
        steps.push_back((p - points_.back()).norm());
      points_.push_back(p);
      waypoint_.push_back(k);
    }
    if (points_.empty()) throw InputError("fuse: the toolpath has no surface waypoints");
    std::sort(steps.begin(), steps.end());
    const double step = steps.empty() ? 0.005 : steps[steps.size() / 2];
    radius_ = 1.5 * step + o.standoff_tolerance_m;
    grid_.emplace(radius_);
    for (size_t k = 0; k < points_.size(); ++k) grid_->add(points_[k], k);
    fit_segments(path);
  }
  /// The nearest surface waypoint within reach of `p`, or -1.
  [[nodiscard]] long nearest(const Eigen::Vector3d& p) const {
    long best = -1;
    double best_d2 = radius_ * radius_;
    grid_->near(p, [&](size_t k) {
      const double d2 = (points_[k] - p).squaredNorm();
      if (d2 < best_d2 || (d2 == best_d2 && static_cast<long>(k) < best)) {
        best_d2 = d2;
        best = static_cast<long>(k);
      }
    });
    return best < 0 ? -1 : static_cast<long>(waypoint_[static_cast<size_t>(best)]);
  }
  [[nodiscard]] Eigen::Vector2d uv(int segment, const Eigen::Vector3d& p) const {
    const auto it = maps_.find(segment);
    if (it == maps_.end()) return Eigen::Vector2d::Zero();
    return it->second.A * (p - it->second.mean) + it->second.uv_mean;
  }

 private:
  void fit_segments(const Toolpath& path) {
    std::map<int, std::vector<size_t>> by_segment;
    for (size_t k = 0; k < points_.size(); ++k)
      by_segment[path.waypoints[waypoint_[k]].segment].push_back(k);
    for (const auto& [segment, ks] : by_segment) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      Eigen::Vector2d uv_mean = Eigen::Vector2d::Zero();
      for (size_t k : ks) {
        mean += points_[k];
        uv_mean += Eigen::Vector2d(path.waypoints[waypoint_[k]].u, path.waypoints[waypoint_[k]].v);
      }
      mean /= static_cast<double>(ks.size());
      uv_mean /= static_cast<double>(ks.size());
      Eigen::MatrixXd P(ks.size(), 3);
      Eigen::MatrixXd UV(ks.size(), 2);
      for (size_t r = 0; r < ks.size(); ++r) {
        const Waypoint& w = path.waypoints[waypoint_[ks[r]]];
        P.row(static_cast<Eigen::Index>(r)) = (points_[ks[r]] - mean).transpose();
        UV.row(static_cast<Eigen::Index>(r)) = Eigen::RowVector2d(w.u, w.v) - uv_mean.transpose();
      }
      const Eigen::Matrix<double, 3, 2> X = P.completeOrthogonalDecomposition().solve(UV);
      maps_[segment] = {X.transpose(), mean, uv_mean};  // (u, v) = A (p - mean) + uv_mean
    }
  }
  std::vector<Eigen::Vector3d> points_;
  std::vector<size_t> waypoint_;
  std::optional<HashGrid> grid_;
  struct Affine {
    Eigen::Matrix<double, 2, 3> A;
    Eigen::Vector3d mean;
    Eigen::Vector2d uv_mean;
  };
  std::map<int, Affine> maps_;
  double radius_ = 0.0;
};

struct Placed {
  std::optional<SetAside> reason;
  NdePoint point;
};

}  // namespace

NdeImage fuse(const Mesh& mesh, const raycast::Scene& scene, const PoseLog& poses,
              const Readings& readings, const Toolpath* toolpath, const FuseOptions& o) {
  o.validate();
  NdeImage img;
  img.channels = readings.channels;
  if (!o.value.empty()) {
    const auto it = std::find(img.channels.begin(), img.channels.end(), o.value);
    if (it == img.channels.end()) {
      std::string names;
      for (const std::string& c : img.channels) names += (names.empty() ? "" : ", ") + c;
      throw OptionError("value", "no channel '" + o.value + "' in the readings (" + names + ")");
    }
    img.value_channel = static_cast<size_t>(it - img.channels.begin());
  }
  if (readings.is_by_waypoint && !toolpath)
    throw InputError(
        "fuse: readings by waypoint need the toolpath (the job's toolpath:, --toolpath)");
  img.readings_in = readings.size();
  img.pose_rows = poses.t_s.size();
  img.repeated_pose_rows = poses.repeated_rows;
  for (SetAside r : kSetAsideReasons) img.set_aside[r] = 0;

  const PoseInterpolator at(poses);
  if (readings.is_by_waypoint) {
    img.clock = {0.0, 0.0, "none (point by point)", 0.0};
  } else {
    const auto [lo_it, hi_it] = std::minmax_element(readings.t_s.begin(), readings.t_s.end());
    const double lo = *lo_it, last = *hi_it;
    img.clock = o.clock_offset_s
                    ? ClockOffset{*o.clock_offset_s, 0.0, "given", 0.0}
                    : estimate_clock_offset(poses, readings, toolpath, img.value_channel);
    if (lo - img.clock.offset_s > poses.t_s.back() || last - img.clock.offset_s < poses.t_s.front())
      throw InputError("fuse: the readings (t " + std::to_string(lo) + " to " +
                       std::to_string(last) + " s, clock offset " +
                       std::to_string(img.clock.offset_s) + " s) and the pose log (t " +
                       std::to_string(poses.t_s.front()) + " to " +
                       std::to_string(poses.t_s.back()) + " s) do not overlap in time");
  }
  std::optional<SurfaceIndex> index;
  if (toolpath) index.emplace(mesh, scene, *toolpath, o);

  // Times must increase: a reading not after the one before it is set aside
  // (sequential, so it is judged against the last reading kept).
  std::vector<char> out_of_order(readings.size(), 0);
  if (!readings.is_by_waypoint) {
    double previous = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < readings.size(); ++k) {
      if (readings.t_s[k] <= previous) {
        out_of_order[k] = 1;
      } else {
        previous = readings.t_s[k];
      }
    }
  }
  const double timing_sigma = std::hypot(img.clock.uncertainty_s, o.timing_jitter_s);
  std::vector<Placed> placed(readings.size());
  tbb::parallel_for(size_t{0}, readings.size(), [&](size_t k) {
    Placed& r = placed[k];
    const double value = readings.value(k, img.value_channel);
    if (!std::isfinite(value)) {
      r.reason = SetAside::non_finite;
      return;
    }
    Pose T;
    double speed = 0.0;
    if (readings.is_by_waypoint) {
      const auto w = static_cast<size_t>(readings.waypoint[k]);
      if (w >= toolpath->waypoints.size()) {
        r.reason = SetAside::no_waypoint;
        return;
      }
      if (toolpath->waypoints[w].kind != WaypointKind::surface) {
        r.reason = SetAside::transit;
        return;
      }
      T = toolpath->waypoints[w].T_world_tool;
    } else {
      if (out_of_order[k]) {
        r.reason = SetAside::time_not_increasing;
        return;
      }
      const PoseInterpolator::Sample s = at(readings.t_s[k] - img.clock.offset_s);
      if (!s.inside) {
        r.reason = SetAside::outside_pose_log;
        return;
      }
      if (s.gap_s > o.max_pose_gap_s) {
        r.reason = SetAside::pose_gap;
        return;
      }
      T = s.T_world_tool;
      speed = s.speed_mps;
    }
    const AxisHit a = cast_axis(mesh, scene, T, o);
    if (!a.hit) {
      r.reason = SetAside::in_air;
      return;
    }
    if (std::abs(a.standoff_m - o.standoff_m) > o.standoff_tolerance_m) {
      r.reason = SetAside::standoff;
      return;
    }
    NdePoint& p = r.point;
    if (index) {
      const long w = readings.is_by_waypoint ? static_cast<long>(readings.waypoint[k])
                                             : index->nearest(a.point);
      if (w < 0) {
        r.reason = SetAside::transit;
        return;
      }
      const Waypoint& wp = toolpath->waypoints[static_cast<size_t>(w)];
      p.segment = wp.segment;
      p.row = wp.row;
      const Eigen::Vector2d uv = index->uv(wp.segment, a.point);
      p.u = uv.x();
      p.v = uv.y();
    }
    p.reading = k;
    p.t_s = readings.is_by_waypoint ? static_cast<double>(readings.waypoint[k]) : readings.t_s[k];
    p.position = a.point;
    p.normal = a.normal;
    p.beam = T.linear().col(2);
    p.value = value;
    p.measured_standoff_m = a.standoff_m;
    p.uncertainty_m = std::hypot(speed * timing_sigma, o.pose_noise_m);
  });
  const size_t nc = img.channels.size();
  for (size_t k = 0; k < placed.size(); ++k) {
    if (placed[k].reason) {
      ++img.set_aside[*placed[k].reason];
      continue;
    }
    img.points.push_back(placed[k].point);
    for (size_t c = 0; c < nc; ++c) img.channel_values.push_back(readings.value(k, c));
  }
  NDE5D_ASSERT(img.points.size() + img.set_aside_total() == img.readings_in);
  detrend(img, o.detrend);
  return img;
}

}  // namespace nde5d::nde
