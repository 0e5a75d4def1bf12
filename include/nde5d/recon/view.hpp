#pragma once
// One depth view as the reconstruction sees it.

#include "nde5d/core/mesh.hpp"

namespace nde5d::recon {

/// A view's points in the model (or world) frame and where its camera was.
struct View {
  PointCloud cloud;
  Eigen::Vector3d camera_position = Eigen::Vector3d::Zero();
  /// The camera's optical axis (unit; zero when unknown): what it aimed at.
  Eigen::Vector3d camera_axis = Eigen::Vector3d::Zero();

  /// Depth of `p` along the axis (its distance from the camera when the
  /// axis is unknown).
  [[nodiscard]] double depth_of(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - camera_position;
    return camera_axis.squaredNorm() > 0.25 ? d.dot(camera_axis.normalized()) : d.norm();
  }
};

}  // namespace nde5d::recon
