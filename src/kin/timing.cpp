// Time estimates. Joint moves are synchronized rest-to-rest trapezoids (as a
// controller's joint interpolation does); blending at row ends is ignored, so
// the estimate errs long.

#include "nde5d/kin/timing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "nde5d/core/error.hpp"

namespace nde5d::kin {

namespace {

bool is_scan_move(const Waypoint& a, const Waypoint& b) {
  return a.kind == WaypointKind::surface && b.kind == WaypointKind::surface &&
         a.segment == b.segment && a.row == b.row;
}

// One move's time, from whatever the two ends have.
double move_time(const RobotModel& robot, const Waypoint& a, const Waypoint& b,
                 const WaypointJoints& ja, const WaypointJoints& jb, const TimingOptions& o,
                 bool* is_estimated) {
  *is_estimated = !ja.is_reachable || !jb.is_reachable;
  if (*is_estimated) return (b.position() - a.position()).norm() / o.scan_speed_mps;
  if (is_scan_move(a, b)) return scan_move_time_s(robot, a.position(), b.position(), ja.q, jb.q, o);
  return joint_move_time_s(robot, ja.q, jb.q, o.joint_speed_scale);
}

}  // namespace

void TimingOptions::validate() const {
  if (!(scan_speed_mps > 0.0) || !std::isfinite(scan_speed_mps))
    throw OptionError("robot.scan_speed", "must be a positive speed");
  if (!(joint_speed_scale > 0.0) || joint_speed_scale > 1.0)
    throw OptionError("robot.joint_speed_scale", "must be in (0, 1]");
}

double trapezoid_time_s(double d, double v, double a) {
  if (d <= 0.0) return 0.0;
  if (d >= v * v / a) return d / v + v / a;
  return 2.0 * std::sqrt(d / a);
}

double joint_move_time_s(const RobotModel& robot, const Joints& from, const Joints& to,
                         double speed_scale) {
  double t = 0.0;
  for (int j = 0; j < 6; ++j)
    t = std::max(
        t, trapezoid_time_s(std::abs(to[j] - from[j]), speed_scale * robot.max_velocity_radps[j],
                            speed_scale * robot.max_acceleration_radps2[j]));
  return t;
}

double scan_move_time_s(const RobotModel& robot, const Eigen::Vector3d& p_from,
                        const Eigen::Vector3d& p_to, const Joints& q_from, const Joints& q_to,
                        const TimingOptions& options) {
  double t = (p_to - p_from).norm() / options.scan_speed_mps;
  for (int j = 0; j < 6; ++j)
    t = std::max(t, std::abs(q_to[j] - q_from[j]) / robot.max_velocity_radps[j]);
  return t;
}

ScanTime estimate_time(const RobotModel& robot, const Toolpath& path, const PathSolution& solution,
                       const TimingOptions& options) {
  options.validate();
  const auto& w = path.waypoints;
  if (solution.waypoints.size() != w.size())
    throw InputError("estimate_time: the solution has " +
                     std::to_string(solution.waypoints.size()) + " waypoints, the path " +
                     std::to_string(w.size()));
  ScanTime out;
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    bool is_estimated = false;
    const double t = move_time(robot, w[i], w[i + 1], solution.waypoints[i],
                               solution.waypoints[i + 1], options, &is_estimated);
    out.moves_estimated += is_estimated;
    const bool is_scan = is_scan_move(w[i], w[i + 1]);
    (is_scan ? out.scan_s : out.move_s) += t;
    const int seg = w[i + 1].segment;
    auto it = std::find_if(out.segments.begin(), out.segments.end(),
                           [&](const SegmentTime& s) { return s.segment == seg; });
    if (it == out.segments.end()) it = out.segments.insert(out.segments.end(), SegmentTime{seg});
    (is_scan ? it->scan_s : it->move_s) += t;
  }
  return out;
}

std::vector<double> move_times_s(const RobotModel& robot, const Toolpath& path,
                                 const PathSolution& solution, const TimingOptions& options) {
  options.validate();
  const auto& w = path.waypoints;
  if (solution.waypoints.size() != w.size())
    throw InputError("move_times_s: the solution has " + std::to_string(solution.waypoints.size()) +
                     " waypoints, the path " + std::to_string(w.size()));
  std::vector<double> out(w.size(), 0.0);
  for (std::size_t i = 1; i < w.size(); ++i) {
    bool is_estimated = false;
    out[i] = move_time(robot, w[i - 1], w[i], solution.waypoints[i - 1], solution.waypoints[i],
                       options, &is_estimated);
    if (is_estimated) out[i] = std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

std::function<double(int i, int j)> time_weight(const RobotModel& robot, const CellFrames& cell,
                                                const Toolpath& path,
                                                const PathSolveOptions& solve_options,
                                                const TimingOptions& options) {
  options.validate();
  struct Data {
    RobotModel robot;
    Toolpath path;
    PathSolution solution;
    TimingOptions options;
  };
  auto data = std::make_shared<const Data>(
      Data{robot, path, solve_path(robot, cell, path, solve_options), options});
  return [data](int i, int j) {
    bool is_estimated = false;
    const auto& w = data->path.waypoints;
    const auto& s = data->solution.waypoints;
    return move_time(data->robot, w[i], w[j], s[i], s[j], data->options, &is_estimated);
  };
}

}  // namespace nde5d::kin
