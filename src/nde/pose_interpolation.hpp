#pragma once
// Private to nde: the pose log at any time, position linear and rotation
// SLERP between the two rows around it.

#include <algorithm>

#include "nde5d/nde/logs.hpp"

namespace nde5d::nde {

class PoseInterpolator {
 public:
  explicit PoseInterpolator(const PoseLog& log) : log_(log) {}
  struct Sample {
    bool inside = false;  ///< within [first row, last row]
    Pose T_world_tool = Pose::Identity();
    double gap_s = 0.0;      ///< the time between the two rows around it
    double speed_mps = 0.0;  ///< the TCP's speed between them
  };
  Sample operator()(double t) const {
    Sample s;
    const std::vector<double>& ts = log_.t_s;
    if (!(t >= ts.front() && t <= ts.back())) return s;
    s.inside = true;
    if (ts.size() == 1) {
      s.T_world_tool = log_.T_world_tool.front();
      return s;
    }
    const size_t i1 = std::min<size_t>(
        static_cast<size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin()), ts.size() - 1);
    const size_t i0 = i1 - 1;
    const Pose& a = log_.T_world_tool[i0];
    const Pose& b = log_.T_world_tool[i1];
    s.gap_s = ts[i1] - ts[i0];
    const double f = (t - ts[i0]) / s.gap_s;
    const Eigen::Quaterniond qa(a.linear());
    const Eigen::Quaterniond qb(b.linear());
    s.T_world_tool.linear() = qa.slerp(f, qb).toRotationMatrix();
    s.T_world_tool.translation() = (1 - f) * a.translation() + f * b.translation();
    s.speed_mps = (b.translation() - a.translation()).norm() / s.gap_s;
    return s;
  }

 private:
  const PoseLog& log_;
};

}  // namespace nde5d::nde
