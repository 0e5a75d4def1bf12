// Depth and colour frames: 16-bit depth PNGs, 8-bit colour PNGs and JPEGs, and the
// choice between a PNG and a TIFF depth frame (depth_tiff.cpp).

#include <turbojpeg.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "atomic_write.hpp"
#include "depth_frame.hpp"
#include "input_file.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/depth_io.hpp"
#include "quiet_open3d.hpp"

#include <open3d/geometry/Image.h>
#include <open3d/io/ImageIO.h>

// PNG: this file reads the signature and walks every chunk itself before
// handing the bytes to Open3D (libpng's simplified API), for three reasons:
//  - Open3D accepts any PNG and converts nothing, so an 8-bit or colour image
//    would come back "successfully" with 1 byte or 3 channels per pixel; the
//    IHDR check gives the precise message instead.
//  - libpng's simplified API applies colour management: a 16-bit PNG carrying
//    gAMA/sRGB/iCCP/cHRM is converted to linear light, and tRNS adds an alpha
//    channel. Depth samples are numbers, not light, so those chunks are dropped
//    and the bytes are decoded from memory.
//  - A file cut short at a chunk boundary, or whose IDAT is far too small for
//    its size, is rejected before Open3D allocates width * height pixels.

namespace nde5d::io {

namespace fs = std::filesystem;

void check_depth_scale(double depth_scale) {
  if (!(std::isfinite(depth_scale) && depth_scale > 0.0))
    throw OptionError("depth_scale", "must be a positive number of raw units per metre, got " +
                                         std::to_string(depth_scale));
}

namespace {

// ---------------------------------------------------------------------------
// PNG structure.

constexpr std::array<unsigned char, 8> kPngSignature = {0x89, 'P',  'N',  'G',
                                                        '\r', '\n', 0x1a, '\n'};
/// Deflate cannot expand data by more than 1032:1; a little slack on top.
constexpr std::uint64_t kMaxInflateRatio = 1100;

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

std::string colour_type_name(unsigned colour_type) {
  switch (colour_type) {
    case 0:
      return "greyscale";
    case 2:
      return "RGB";
    case 3:
      return "palette (indexed-colour)";
    case 4:
      return "greyscale+alpha";
    case 6:
      return "RGBA";
    default:
      return "colour type " + std::to_string(colour_type);
  }
}

/// "an 8-bit", "a 16-bit".
std::string a_bits(unsigned bit_depth) {
  return (bit_depth == 8 || bit_depth == 11 || bit_depth == 18 ? "an " : "a ") +
         std::to_string(bit_depth) + "-bit";
}

bool is_dropped_chunk(std::string_view type) {
  return type == "gAMA" || type == "sRGB" || type == "iCCP" || type == "cHRM" || type == "tRNS";
}

struct PngLayout {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> decodable;  ///< the file without the dropped chunks
};

/// What a PNG must hold: a depth frame, or a colour frame (8-bit grey, RGB or RGBA).
enum class PngKind { depth16, color8 };

/// Validates the structure of a PNG held in `bytes`; see the comment at the top.
PngLayout check_png(const fs::path& path, std::vector<unsigned char> bytes,
                    PngKind kind = PngKind::depth16) {
  const std::string file = path.string();
  const size_t size = bytes.size();
  if (size == 0) throw FileError(file, "file is empty (0 bytes)");
  const size_t sig = std::min(size, kPngSignature.size());
  if (!std::equal(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(sig),
                  kPngSignature.begin()))
    throw FileError(file, "not a PNG file (bad signature)");
  if (size < kPngSignature.size())
    throw FileError(file, "truncated PNG (" + std::to_string(size) + " bytes, signature cut off)");

  PngLayout out;
  std::uint64_t bytes_per_pixel = 2;
  bool has_ihdr = false, has_iend = false, dropped = false;
  std::uint64_t idat_bytes = 0;
  std::vector<std::pair<size_t, size_t>> kept;  // [begin, end) byte ranges
  kept.emplace_back(0, kPngSignature.size());
  size_t p = kPngSignature.size();
  while (!has_iend) {
    if (size - p < 8)
      throw FileError(file, "truncated PNG: " + std::string(p == size ? "ends" : "cut off") +
                                " at byte " + std::to_string(p) + " before the IEND chunk");
    const std::uint32_t length = be32(&bytes[p]);
    const std::string type(reinterpret_cast<const char*>(&bytes[p + 4]), 4);
    if (!std::all_of(type.begin(), type.end(),
                     [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }))
      throw FileError(file, "corrupt PNG: invalid chunk type at byte " + std::to_string(p));
    if (length > 0x7fffffffU)
      throw FileError(file, "corrupt PNG: chunk " + type + " at byte " + std::to_string(p) +
                                " declares " + std::to_string(length) + " bytes");
    if (size - p - 8 < std::uint64_t{length} + 4)
      throw FileError(file, "truncated PNG: the " + type + " chunk at byte " + std::to_string(p) +
                                " is cut off (" + std::to_string(length) +
                                " data bytes declared, " + std::to_string(size - p - 8) +
                                " left in the file)");
    const unsigned char* data = &bytes[p + 8];
    if (!has_ihdr) {
      if (type != "IHDR" || length != 13)
        throw FileError(file, "corrupt PNG: the first chunk is not a 13-byte IHDR");
      has_ihdr = true;
      const std::uint32_t w = be32(data), h = be32(data + 4);
      const unsigned bit_depth = data[8], colour_type = data[9];
      if (w == 0 || h == 0 || w > 0x7fffffffU || h > 0x7fffffffU)
        throw FileError(file,
                        "corrupt PNG: invalid size " + std::to_string(w) + "x" + std::to_string(h));
      if (kind == PngKind::depth16) {
        if (colour_type != 0)
          throw FileError(file, "is " + a_bits(bit_depth) + " " + colour_type_name(colour_type) +
                                    " PNG; a depth frame is 16-bit single-channel");
        if (bit_depth != 16)
          throw FileError(
              file, "is " + a_bits(bit_depth) + " PNG; a depth frame is 16-bit single-channel");
      } else {
        if (bit_depth != 8 || (colour_type != 0 && colour_type != 2 && colour_type != 6))
          throw FileError(file, "is " + a_bits(bit_depth) + " " + colour_type_name(colour_type) +
                                    " PNG; a colour frame is 8-bit grey, RGB or RGBA (16 bits "
                                    "and palettes are not read)");
        bytes_per_pixel = colour_type == 0 ? 1 : colour_type == 2 ? 3 : 4;
      }
      out.width = static_cast<int>(w);
      out.height = static_cast<int>(h);
    } else if (type == "IHDR") {
      throw FileError(file, "corrupt PNG: a second IHDR chunk at byte " + std::to_string(p));
    }
    if (type == "IDAT") idat_bytes += length;
    if (type == "IEND") has_iend = true;
    const size_t next = p + 12 + length;
    if (is_dropped_chunk(type))
      dropped = true;
    else if (kept.back().second == p)
      kept.back().second = next;
    else
      kept.emplace_back(p, next);
    p = next;
  }
  // Bytes after IEND are ignored, as libpng does.
  if (idat_bytes == 0) throw FileError(file, "corrupt PNG: no image data (IDAT chunk)");
  const auto w = static_cast<std::uint64_t>(out.width);
  const auto h = static_cast<std::uint64_t>(out.height);
  const std::uint64_t raw_bytes = h * (1 + bytes_per_pixel * w);  // a filter byte per row
  if (raw_bytes > idat_bytes * kMaxInflateRatio + 1024)
    throw FileError(file, "truncated or corrupt PNG: " + std::to_string(idat_bytes) +
                              " bytes of image data cannot hold " + std::to_string(w) + "x" +
                              std::to_string(h) + " pixels");
  if (raw_bytes > static_cast<std::uint64_t>(std::numeric_limits<std::ptrdiff_t>::max() / 2))
    throw FileError(file, "PNG is too large to read");
  if (!dropped) {
    out.decodable = std::move(bytes);
  } else {
    for (const auto& [b, e] : kept)
      out.decodable.insert(out.decodable.end(), bytes.begin() + static_cast<std::ptrdiff_t>(b),
                           bytes.begin() + static_cast<std::ptrdiff_t>(e));
  }
  return out;
}

// Decodes a PNG that check_png accepted.
open3d::geometry::Image decode_png(const PngLayout& png, const std::string& file) {
  open3d::geometry::Image img;
  bool ok = false;
  try {
    QuietOpen3D quiet;
    ok = open3d::io::ReadImageFromMemory("png", png.decodable.data(), png.decodable.size(), img);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    throw FileError(file, std::string("cannot be decoded: ") + e.what());
  }
  if (!ok) throw FileError(file, "cannot be decoded (corrupt or truncated image data)");
  return img;
}

/// Whether `bytes` is not empty and starts like a PNG signature, as far as it
/// goes (check_png names a cut-off signature as truncated).
bool starts_like_png(const std::vector<unsigned char>& bytes) {
  const size_t n = std::min(bytes.size(), kPngSignature.size());
  return n > 0 && std::equal(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n),
                             kPngSignature.begin());
}

DepthImage decode_depth_png(const fs::path& path, std::vector<unsigned char> bytes,
                            double depth_scale) {
  const std::string file = path.string();
  PngLayout png = check_png(path, std::move(bytes));
  const open3d::geometry::Image img = decode_png(png, file);
  if (img.bytes_per_channel_ != 2 || img.num_of_channels_ != 1)
    throw FileError(file, "decoded as " + std::to_string(img.num_of_channels_) + " channel(s) of " +
                              std::to_string(8 * img.bytes_per_channel_) +
                              " bits; a depth frame is 16-bit single-channel");
  const size_t n = static_cast<size_t>(png.width) * static_cast<size_t>(png.height);
  if (img.width_ != png.width || img.height_ != png.height || img.data_.size() != 2 * n)
    throw FileError(file, "decoded as " + std::to_string(img.width_) + "x" +
                              std::to_string(img.height_) + ", but IHDR says " +
                              std::to_string(png.width) + "x" + std::to_string(png.height));
  DepthImage out;
  out.width = png.width;
  out.height = png.height;
  out.depth_scale = depth_scale;
  out.data.resize(n);
  std::memcpy(out.data.data(), img.data_.data(), 2 * n);  // libpng gives host order
  return out;
}

}  // namespace

DepthImage read_depth_png(const fs::path& path, double depth_scale) {
  check_depth_scale(depth_scale);
  try {
    return decode_depth_png(path, read_input_bytes(path), depth_scale);
  } catch (const std::bad_alloc&) {
    throw FileError(path.string(), "out of memory while reading the image");
  }
}

DepthImage read_depth_frame(const fs::path& path, double depth_scale) {
  check_depth_scale(depth_scale);
  const std::string file = path.string();
  try {
    std::vector<unsigned char> bytes = read_input_bytes(path);
    if (bytes.empty()) throw FileError(file, "file is empty (0 bytes)");
    if (starts_like_png(bytes)) return decode_depth_png(path, std::move(bytes), depth_scale);
    if (starts_like_tiff(bytes)) return decode_depth_tiff(file, bytes, depth_scale);
    throw FileError(file, "not a PNG or TIFF depth frame");
  } catch (const std::bad_alloc&) {
    throw FileError(file, "out of memory while reading the image");
  }
}

namespace {

ColorImage decode_color_png(const fs::path& path, std::vector<unsigned char> bytes) {
  const std::string file = path.string();
  PngLayout png = check_png(path, std::move(bytes), PngKind::color8);
  const open3d::geometry::Image img = decode_png(png, file);
  const int channels = img.num_of_channels_;
  if (img.bytes_per_channel_ != 1 || (channels != 1 && channels != 3 && channels != 4))
    throw FileError(file, "decoded as " + std::to_string(channels) + " channel(s) of " +
                              std::to_string(8 * img.bytes_per_channel_) +
                              " bits; a colour frame is 8-bit grey, RGB or RGBA");
  const size_t n = static_cast<size_t>(img.width_) * static_cast<size_t>(img.height_);
  if (img.width_ != png.width || img.height_ != png.height ||
      img.data_.size() != n * static_cast<size_t>(channels))
    throw FileError(file, "decoded size does not match its IHDR chunk");
  ColorImage out{img.width_, img.height_, std::vector<std::uint8_t>(3 * n)};
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < 3; ++k)
      out.rgb[3 * i + k] = img.data_[i * static_cast<size_t>(channels) + (channels == 1 ? 0 : k)];
  return out;
}

// libjpeg's own error handler exits the process on a corrupt file (Open3D
// uses it); TurboJPEG's API returns errors instead.
ColorImage decode_color_jpeg(const fs::path& path, const std::vector<unsigned char>& bytes) {
  const std::string file = path.string();
  const std::unique_ptr<void, int (*)(tjhandle)> tj(tjInitDecompress(), tjDestroy);
  if (!tj) throw FileError(file, "cannot start the JPEG decoder");
  int width = 0, height = 0, subsampling = 0, colorspace = 0;
  if (tjDecompressHeader3(tj.get(), bytes.data(), static_cast<unsigned long>(bytes.size()), &width,
                          &height, &subsampling, &colorspace) != 0)
    throw FileError(file, std::string("corrupt JPEG header: ") + tjGetErrorStr2(tj.get()));
  if (width <= 0 || height <= 0 || static_cast<std::uint64_t>(width) * height > (1ULL << 28))
    throw FileError(file, "JPEG of " + std::to_string(width) + " x " + std::to_string(height) +
                              " pixels is not a camera frame");
  ColorImage out{width, height, std::vector<std::uint8_t>(3 * static_cast<size_t>(width) * height)};
  // A warning too (a truncated file decodes with grey rows) is refused.
  if (tjDecompress2(tj.get(), bytes.data(), static_cast<unsigned long>(bytes.size()),
                    out.rgb.data(), width, 0, height, TJPF_RGB, 0) != 0)
    throw FileError(file, std::string("corrupt or truncated JPEG: ") + tjGetErrorStr2(tj.get()));
  return out;
}

}  // namespace

ColorImage read_color_image(const fs::path& path) {
  const std::string file = path.string();
  try {
    std::vector<unsigned char> bytes = read_input_bytes(path);
    if (bytes.empty()) throw FileError(file, "file is empty (0 bytes)");
    if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF)
      return decode_color_jpeg(path, bytes);
    if (starts_like_png(bytes)) return decode_color_png(path, std::move(bytes));
    throw FileError(file, "not a PNG or JPEG colour frame");
  } catch (const std::bad_alloc&) {
    throw FileError(file, "out of memory while reading the image");
  }
}

namespace {

void write_png(const open3d::geometry::Image& img, const fs::path& path) {
  const std::string file = path.string();
  replace_file(path, [&](const fs::path& tmp) {
    bool ok = false;
    try {
      QuietOpen3D quiet;
      ok = open3d::io::WriteImageToPNG(tmp.string(), img);
    } catch (const std::exception& e) {
      throw FileError(file, std::string("cannot write the PNG: ") + e.what());
    }
    if (!ok) throw FileError(file, "cannot write the PNG (permission denied or disk full?)");
  });
}

}  // namespace

void write_depth_png(const DepthImage& image, const fs::path& path) {
  if (image.width <= 0 || image.height <= 0)
    throw FileError(path.string(), "cannot write an empty depth image (" +
                                       std::to_string(image.width) + "x" +
                                       std::to_string(image.height) + ")");
  const size_t n = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
  NDE5D_ASSERT(image.data.size() == n);
  open3d::geometry::Image img;
  img.Prepare(image.width, image.height, 1, 2);
  std::memcpy(img.data_.data(), image.data.data(), 2 * n);  // host order, as libpng expects
  write_png(img, path);
}

void write_color_png(const ColorImage& image, const fs::path& path) {
  if (image.width <= 0 || image.height <= 0)
    throw FileError(path.string(), "cannot write an empty colour image (" +
                                       std::to_string(image.width) + "x" +
                                       std::to_string(image.height) + ")");
  const size_t n = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
  NDE5D_ASSERT(image.rgb.size() == 3 * n);
  open3d::geometry::Image img;
  img.Prepare(image.width, image.height, 3, 1);
  std::memcpy(img.data_.data(), image.rgb.data(), 3 * n);
  write_png(img, path);
}
}  // namespace nde5d::io
