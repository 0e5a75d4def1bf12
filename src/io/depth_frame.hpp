#pragma once
// Private to io: the depth-frame decoders (PNG in image_io.cpp, TIFF in
// depth_tiff.cpp) and what they share, for read_depth_frame to dispatch on.

#include <string>
#include <vector>

#include "nde5d/core/depth_image.hpp"

namespace nde5d::io {

/// Throws OptionError("depth_scale") unless `depth_scale` is finite and > 0.
void check_depth_scale(double depth_scale);

/// Whether `bytes` is not empty and starts like a TIFF or BigTIFF header
/// (either byte order), as far as it goes.
bool starts_like_tiff(const std::vector<unsigned char>& bytes);

/// Decodes a 16-bit unsigned single-channel TIFF held in `bytes` (the
/// contents of `file`). Throws FileError naming `file`; see read_depth_tiff.
DepthImage decode_depth_tiff(const std::string& file, const std::vector<unsigned char>& bytes,
                             double depth_scale);

}  // namespace nde5d::io
