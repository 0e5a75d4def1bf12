#include "nde5d/depth/deproject.hpp"

#include "nde5d/core/error.hpp"

namespace nde5d::depth {

PointCloud deproject(const DepthImage& image, const CameraIntrinsics& K,
                     const Pose& T_world_camera) {
  if (image.width != K.width || image.height != K.height)
    throw InputError("deproject: a " + std::to_string(image.width) + " x " +
                     std::to_string(image.height) + " depth frame with " + std::to_string(K.width) +
                     " x " + std::to_string(K.height) + " intrinsics");
  if (image.data.size() != static_cast<size_t>(image.width) * static_cast<size_t>(image.height))
    throw InputError("deproject: the depth frame's data does not match its size");
  if (!(K.fx > 0 && K.fy > 0 && image.depth_scale > 0))
    throw InputError("deproject: fx, fy and the depth scale must be > 0");
  PointCloud cloud;
  size_t valid = 0;
  for (std::uint16_t d : image.data) valid += d != 0 ? 1 : 0;
  cloud.points.reserve(valid);
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const std::uint16_t raw = image.at(u, v);
      if (raw == 0) continue;
      const double z = raw / image.depth_scale;
      cloud.points.push_back(T_world_camera *
                             Eigen::Vector3d((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z));
    }
  return cloud;
}

}  // namespace nde5d::depth
