#pragma once
// Depth-camera files: 16-bit depth PNGs, intrinsics, and a capture folder's
// capture.yaml (frames, their poses, the camera model).

#include <filesystem>
#include <optional>
#include <vector>

#include "nde5d/core/depth_image.hpp"
#include "nde5d/core/toolpath.hpp"

namespace nde5d::io {

/// Reads a single-channel 16-bit PNG (0 = no data). Throws FileError naming
/// the file for a missing, unreadable or truncated file, a colour image, or
/// a bit depth other than 16.
DepthImage read_depth_png(const std::filesystem::path& path, double depth_scale);

/// Reads an 8-bit colour (or grey) PNG or JPEG as RGB. Throws FileError
/// naming the file for a missing, empty, truncated or corrupt file, another
/// format, or 16-bit samples.
ColorImage read_color_image(const std::filesystem::path& path);

/// Writes a 16-bit PNG, whole or not at all. Throws FileError.
void write_depth_png(const DepthImage& image, const std::filesystem::path& path);

/// Writes an 8-bit RGB PNG (a colour frame, a C-scan), whole or not at all.
/// Throws FileError.
void write_color_png(const ColorImage& image, const std::filesystem::path& path);

/// Reads intrinsics from Open3D's PinholeCameraIntrinsic JSON
/// ({"width", "height", "intrinsic_matrix": 9 numbers, column-major}) or a
/// plain JSON/YAML mapping {width, height, fx, fy, cx, cy}. Throws FileError
/// naming the file and the missing or bad field.
CameraIntrinsics read_intrinsics(const std::filesystem::path& path);

struct CaptureFrame {
  std::filesystem::path depth;  ///< absolute
  std::optional<std::filesystem::path> color;
  std::optional<Pose> T_world_camera;  ///< absent: unknown pose
};

struct Capture {
  CameraIntrinsics intrinsics;
  double depth_scale = 1000.0;  ///< raw units per metre
  std::vector<CaptureFrame> frames;
};

/// Reads `dir/capture.yaml`:
///   intrinsics: intrinsics.json | {width, height, fx, fy, cx, cy}
///   depth_scale: 1000
///   frames: [{depth: d.png, color: c.png, T_world_camera: {xyz: [..], quat_wxyz: [..]}
///             | [16 numbers, row-major 4x4]}]
/// Paths are relative to `dir`. Throws FileError naming capture.yaml and the
/// field (frames[2].T_world_camera) for anything missing or malformed, a
/// non-unit quaternion, a matrix that is not a rigid transform, no frames,
/// or a depth file that does not exist.
Capture read_capture(const std::filesystem::path& dir);

}  // namespace nde5d::io
