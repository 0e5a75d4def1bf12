#pragma once
// The RealSense post-processing chain (librealsense src/proc/, see
// docs/architecture.md, "RealSense filter chain"), each filter a pure function of a frame and its
// options. Every filter keeps 0 as "no data" and never invents depth outside the range of its
// input's valid values. Recommended order: decimation -> threshold -> depth_to_disparity -> spatial
// -> temporal -> disparity_to_depth -> hole_fill.

#include <array>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include "nde5d/core/depth_image.hpp"
#include "nde5d/core/enum_names.hpp"

namespace nde5d::depth {

// ---- decimation --------------------------------------------------------------
struct DecimationOptions {
  int magnitude = 2;  ///< k in 1..8: k x k blocks; median of valid pixels for k <= 3, mean above
};
/// Output floor(W/k) x floor(H/k), padded with zero columns/rows to a
/// multiple of 4 (as librealsense does); intrinsics divided by k.
DepthImage decimate(const DepthImage& in, const DecimationOptions& options);
CameraIntrinsics decimate(const CameraIntrinsics& in, const DecimationOptions& options);

// ---- threshold ---------------------------------------------------------------
struct ThresholdOptions {
  double min_m = 0.1;  ///< inclusive
  double max_m = 4.0;  ///< inclusive
};
DepthImage threshold(const DepthImage& in, const ThresholdOptions& options);

// ---- disparity transform -----------------------------------------------------
/// K = baseline_m * fx_px * 32 / depth_unit_m; disparity = K / z16.
struct DisparityOptions {
  double baseline_m = 0.050;  ///< D435: 50 mm
  double fx_px = 0.0;         ///< of the frame being converted (after decimation)
};
DisparityImage depth_to_disparity(const DepthImage& in, const DisparityOptions& options);
/// z16 = uint16(K / d + 0.5); `depth_scale` is carried into the result.
DepthImage disparity_to_depth(const DisparityImage& in, const DisparityOptions& options,
                              double depth_scale);

// ---- spatial edge-preserving filter --------------------------------------------
struct SpatialOptions {
  double alpha = 0.5;  ///< 0.25..1, weight of the current pixel
  double delta = 20;   ///< 1..50, edge threshold in the image's value units
  int iterations = 2;  ///< 1..5
  int hole_fill = 0;   ///< 0 off; 1..4 radius 2^mode; 5 unlimited
};
/// Gastal & Oliveira's recursive domain transform as librealsense simplifies
/// it: horizontal passes (left->right, right->left) then vertical ones,
/// blending only across raw neighbour differences below delta.
DisparityImage spatial(const DisparityImage& in, const SpatialOptions& options);
DepthImage spatial(const DepthImage& in, const SpatialOptions& options);

// ---- temporal filter ---------------------------------------------------------
struct TemporalOptions {
  double alpha = 0.4;   ///< 0..1, weight of the current frame
  double delta = 20;    ///< 1..100
  int persistence = 3;  ///< 0..8 (3: valid in 2 of the last 4)
};
/// Keeps per-pixel history: one object per camera stream, frames in order.
class TemporalFilter {
 public:
  explicit TemporalFilter(const TemporalOptions& options);
  DisparityImage apply(const DisparityImage& in);

 private:
  TemporalOptions options_;
  std::vector<float> last_;
  std::vector<std::uint8_t> history_;
  int phase_ = 0;
  int width_ = 0, height_ = 0;
};

// ---- hole filling ------------------------------------------------------------
enum class HoleFill { fill_from_left = 0, farthest_from_around = 1, nearest_from_around = 2 };
/// One raster pass in place; in the depth domain "farthest" is the max value.
DepthImage hole_fill(const DepthImage& in, HoleFill mode);

}  // namespace nde5d::depth

template <>
struct nde5d::EnumNames<nde5d::depth::HoleFill> {
  static constexpr std::array<std::pair<nde5d::depth::HoleFill, std::string_view>, 3> names{
      {{nde5d::depth::HoleFill::fill_from_left, "fill_from_left"},
       {nde5d::depth::HoleFill::farthest_from_around, "farthest_from_around"},
       {nde5d::depth::HoleFill::nearest_from_around, "nearest_from_around"}}};
};
