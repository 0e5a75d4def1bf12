#pragma once
// A depth frame as a camera delivers it, and the pinhole model that maps its
// pixels to rays. Camera axes follow OpenCV/RealSense: x right, y down, z
// forward; pixel (u, v) is 0-based, x = (u - cx) z / fx, y = (v - cy) z / fy.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace nde5d {

struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0;  ///< pixels
  double fy = 0.0;
  double cx = 0.0;  ///< principal point, pixels
  double cy = 0.0;
};

/// Z16 depth: metres = value / depth_scale; 0 means no data.
struct DepthImage {
  int width = 0;
  int height = 0;
  double depth_scale = 1000.0;      ///< raw units per metre (1000: 1 unit = 1 mm)
  std::vector<std::uint16_t> data;  ///< row-major, width * height

  [[nodiscard]] std::uint16_t at(int u, int v) const {
    return data[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(u)];
  }
  std::uint16_t& at(int u, int v) {
    return data[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(u)];
  }
};

/// An 8-bit RGB frame registered to a depth frame (same viewpoint, as
/// RealSense's `align` to depth gives); any resolution, scaled to the depth's.
struct ColorImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< row-major, 3 bytes a pixel
};

/// Disparity in RealSense's units (1/32 pixel) as float; 0 means no data.
struct DisparityImage {
  int width = 0;
  int height = 0;
  std::vector<float> data;
};

}  // namespace nde5d
