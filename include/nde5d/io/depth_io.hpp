#pragma once
// Depth-camera files: 16-bit depth PNGs and TIFFs, intrinsics, and a capture
// folder's capture.yaml (frames, their poses, the camera model).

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

/// Reads a 16-bit unsigned single-channel TIFF (0 = no data; the OpenNI/PCL
/// grabbers' depth format): any compression this libtiff decodes (none,
/// PackBits, LZW, Deflate, ...), strips or tiles, either byte order, the
/// first and only image, top-left origin. `depth_scale` is raw units per
/// metre. Throws OptionError for a depth_scale that is not positive, and
/// FileError naming the file for a missing, empty, truncated or corrupt file,
/// another format, samples that are not 16-bit unsigned (8-bit, signed,
/// float), more than one sample a pixel (RGB, grey+alpha), a palette, zero
/// size, several pages or another orientation. libtiff prints nothing.
DepthImage read_depth_tiff(const std::filesystem::path& path, double depth_scale);

/// A capture's depth frame: read_depth_png or read_depth_tiff, chosen by the
/// file's signature (not its extension). Throws as they do, and FileError
/// naming the file for one that is neither a PNG nor a TIFF.
DepthImage read_depth_frame(const std::filesystem::path& path, double depth_scale);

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
/// Paths are relative to `dir`. A depth frame is a 16-bit PNG or TIFF, read
/// with read_depth_frame (this function only checks that it exists). Throws
/// FileError naming capture.yaml and the field (frames[2].T_world_camera)
/// for anything missing or malformed, a non-unit quaternion, a matrix that
/// is not a rigid transform, no frames, or a depth file that does not exist.
Capture read_capture(const std::filesystem::path& dir);

}  // namespace nde5d::io
