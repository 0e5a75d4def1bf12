#include "nde5d/depth/deproject.hpp"

#include <algorithm>

#include "nde5d/core/error.hpp"

namespace nde5d::depth {

namespace {

PointCloud deproject_impl(const DepthImage& image, const CameraIntrinsics& K,
                          const Pose& T_world_camera, const ColorImage* color) {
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
  if (color) {
    if (color->width <= 0 || color->height <= 0 ||
        color->rgb.size() !=
            3 * static_cast<size_t>(color->width) * static_cast<size_t>(color->height))
      throw InputError("deproject: the colour frame's data does not match its size");
    cloud.colors.reserve(valid);
  }
  const double sx = color ? static_cast<double>(color->width) / image.width : 0.0;
  const double sy = color ? static_cast<double>(color->height) / image.height : 0.0;
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const std::uint16_t raw = image.at(u, v);
      if (raw == 0) continue;
      const double z = raw / image.depth_scale;
      cloud.points.push_back(T_world_camera *
                             Eigen::Vector3d((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z));
      if (color) {
        const int cu = std::min(static_cast<int>((u + 0.5) * sx), color->width - 1);
        const int cv = std::min(static_cast<int>((v + 0.5) * sy), color->height - 1);
        const std::uint8_t* px =
            &color->rgb[3 * (static_cast<size_t>(cv) * static_cast<size_t>(color->width) +
                             static_cast<size_t>(cu))];
        cloud.colors.emplace_back(px[0] / 255.0, px[1] / 255.0, px[2] / 255.0);
      }
    }
  return cloud;
}

}  // namespace

PointCloud deproject(const DepthImage& image, const CameraIntrinsics& K,
                     const Pose& T_world_camera) {
  return deproject_impl(image, K, T_world_camera, nullptr);
}

PointCloud deproject(const DepthImage& image, const CameraIntrinsics& K, const Pose& T_world_camera,
                     const ColorImage& color) {
  return deproject_impl(image, K, T_world_camera, &color);
}

}  // namespace nde5d::depth
