#include "nde5d/plan/surface_frame.hpp"

namespace nde5d::plan {

Eigen::Matrix3d tool_rotation(const Eigen::Vector3d& tool_z, const Eigen::Vector3d& row_direction,
                              const Eigen::Vector3d& fallback_x) {
  Eigen::Vector3d x = row_direction - row_direction.dot(tool_z) * tool_z;
  if (x.squaredNorm() < 1e-12) x = fallback_x - fallback_x.dot(tool_z) * tool_z;
  if (x.squaredNorm() < 1e-12) x = tool_z.unitOrthogonal();
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = tool_z.cross(x);
  R.col(2) = tool_z;
  return R;
}

}  // namespace nde5d::plan
