#pragma once
// Depth pixels to points: the pinhole model, then the frame's pose.

#include "nde5d/core/depth_image.hpp"
#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"

namespace nde5d::depth {

/// Every valid pixel as a point x = (u - cx) z / fx, y = (v - cy) z / fy,
/// z = value / depth_scale, in the camera frame (x right, y down, z forward),
/// then mapped by T_world_camera. Throws InputError if the image and the
/// intrinsics differ in size.
PointCloud deproject(const DepthImage& image, const CameraIntrinsics& K,
                     const Pose& T_world_camera = Pose::Identity());

/// The same, each point coloured by the registered colour frame's pixel at
/// the depth pixel's centre (scaled when the sizes differ, e.g. after
/// decimation), as RGB in [0, 1].
PointCloud deproject(const DepthImage& image, const CameraIntrinsics& K, const Pose& T_world_camera,
                     const ColorImage& color);

}  // namespace nde5d::depth
