// 16-bit TIFF depth frames: read_depth_tiff, read_depth_frame's choice of
// PNG or TIFF, and the PCL ImageGrabber frame deprojected against the point
// cloud PCL made from it.

#include <gtest/gtest.h>
#include <tiffio.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "io/depth_io_util.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/depth/deproject.hpp"
#include "nde5d/io/depth_io.hpp"

#include <open3d/geometry/PointCloud.h>
#include <open3d/io/PointCloudIO.h>

namespace fs = std::filesystem;
using nde5d::CameraIntrinsics;
using nde5d::DepthImage;
using nde5d::io_test::DepthIoTest;
using nde5d::io_test::expect_file_error;
using nde5d::io_test::pattern;
using nde5d::io_test::read_file;
using nde5d::io_test::write_file;
namespace io = nde5d::io;

namespace {

// ---------------------------------------------------------------------------
// TIFFs written with libtiff.

struct TiffSpec {
  int width = 1;
  int height = 1;
  std::uint16_t bits = 16;
  std::uint16_t samples = 1;
  std::uint16_t format = SAMPLEFORMAT_UINT;
  std::uint16_t photometric = PHOTOMETRIC_MINISBLACK;
  std::uint16_t compression = COMPRESSION_NONE;
  std::uint16_t predictor = PREDICTOR_NONE;
  std::uint16_t orientation = ORIENTATION_TOPLEFT;
  std::uint32_t rows_per_strip = 0;  ///< 0: the whole image in one strip
  std::uint32_t tile = 0;            ///< > 0: square tiles of this size (a multiple of 16)
  bool big_endian = false;
  int pages = 1;
};

struct TiffCloser {
  void operator()(TIFF* tif) const { TIFFClose(tif); }
};

/// Writes `pixels` (rows of width * samples * bits / 8 bytes, host order).
void write_tiff(const fs::path& path, const TiffSpec& s, const std::vector<unsigned char>& pixels) {
  const size_t row_bytes = static_cast<size_t>(s.width) * s.samples * s.bits / 8;
  ASSERT_EQ(pixels.size(), row_bytes * static_cast<size_t>(s.height));
  const std::unique_ptr<TIFF, TiffCloser> tif(TIFFOpen(path.c_str(), s.big_endian ? "wb" : "wl"));
  ASSERT_TRUE(tif) << path;
  for (int page = 0; page < s.pages; ++page) {
    TIFFSetField(tif.get(), TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(s.width));
    TIFFSetField(tif.get(), TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(s.height));
    TIFFSetField(tif.get(), TIFFTAG_BITSPERSAMPLE, s.bits);
    TIFFSetField(tif.get(), TIFFTAG_SAMPLESPERPIXEL, s.samples);
    TIFFSetField(tif.get(), TIFFTAG_SAMPLEFORMAT, s.format);
    TIFFSetField(tif.get(), TIFFTAG_PHOTOMETRIC, s.photometric);
    TIFFSetField(tif.get(), TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif.get(), TIFFTAG_COMPRESSION, s.compression);
    TIFFSetField(tif.get(), TIFFTAG_ORIENTATION, s.orientation);
    if (s.predictor != PREDICTOR_NONE) TIFFSetField(tif.get(), TIFFTAG_PREDICTOR, s.predictor);
    if (s.photometric == PHOTOMETRIC_PALETTE) {
      std::vector<std::uint16_t> map(std::size_t{1} << s.bits, 0);
      TIFFSetField(tif.get(), TIFFTAG_COLORMAP, map.data(), map.data(), map.data());
    }
    if (s.tile == 0) {
      TIFFSetField(tif.get(), TIFFTAG_ROWSPERSTRIP,
                   s.rows_per_strip ? s.rows_per_strip : static_cast<std::uint32_t>(s.height));
      for (int y = 0; y < s.height; ++y) {
        std::vector<unsigned char> row(pixels.begin() + static_cast<long>(row_bytes * y),
                                       pixels.begin() + static_cast<long>(row_bytes * (y + 1)));
        ASSERT_EQ(TIFFWriteScanline(tif.get(), row.data(), static_cast<std::uint32_t>(y), 0), 1);
      }
    } else {
      TIFFSetField(tif.get(), TIFFTAG_TILEWIDTH, s.tile);
      TIFFSetField(tif.get(), TIFFTAG_TILELENGTH, s.tile);
      const size_t pixel_bytes = static_cast<size_t>(s.samples) * s.bits / 8;
      std::vector<unsigned char> tile(static_cast<size_t>(s.tile) * s.tile * pixel_bytes);
      for (std::uint32_t y0 = 0; y0 < static_cast<std::uint32_t>(s.height); y0 += s.tile)
        for (std::uint32_t x0 = 0; x0 < static_cast<std::uint32_t>(s.width); x0 += s.tile) {
          std::fill(tile.begin(), tile.end(), 0xee);  // padding, never read back
          for (std::uint32_t r = 0; r < s.tile && y0 + r < static_cast<std::uint32_t>(s.height);
               ++r) {
            const std::uint32_t cols =
                std::min<std::uint32_t>(s.tile, static_cast<std::uint32_t>(s.width) - x0);
            std::memcpy(&tile[r * s.tile * pixel_bytes],
                        &pixels[(y0 + r) * row_bytes + x0 * pixel_bytes], cols * pixel_bytes);
          }
          ASSERT_GT(TIFFWriteTile(tif.get(), tile.data(), x0, y0, 0, 0), 0);
        }
    }
    ASSERT_EQ(TIFFWriteDirectory(tif.get()), 1);
  }
}

std::vector<unsigned char> bytes_of(const DepthImage& d) {
  std::vector<unsigned char> out(2 * d.data.size());
  std::memcpy(out.data(), d.data.data(), out.size());
  return out;
}

void write_depth_tiff(const fs::path& path, TiffSpec s, const DepthImage& d) {
  s.width = d.width;
  s.height = d.height;
  write_tiff(path, s, bytes_of(d));
}

/// A little-endian, uncompressed 16-bit TIFF laid out by hand with its
/// directory first and the strips after it, so that cutting the file short
/// cuts pixel data, not the directory (libtiff writes the directory last).
/// `samples` may hold fewer values than width * height: the strips then
/// declare what the size needs and the file ends early. `compression` is
/// only declared (the samples are stored as they are).
std::vector<unsigned char> handmade_tiff(std::uint32_t width, std::uint32_t height,
                                         std::uint32_t rows_per_strip,
                                         const std::vector<std::uint16_t>& samples,
                                         std::uint16_t compression = COMPRESSION_NONE) {
  const auto put16 = [](std::vector<unsigned char>& out, std::uint32_t v) {
    out.push_back(static_cast<unsigned char>(v & 0xff));
    out.push_back(static_cast<unsigned char>((v >> 8) & 0xff));
  };
  const auto put32 = [&](std::vector<unsigned char>& out, std::uint32_t v) {
    put16(out, v & 0xffff);
    put16(out, v >> 16);
  };
  const std::uint32_t strips = height == 0 ? 1 : (height + rows_per_strip - 1) / rows_per_strip;
  constexpr std::uint32_t kEntries = 9;
  const std::uint32_t ifd_end = 8 + 2 + 12 * kEntries + 4;
  const std::uint32_t arrays = strips > 1 ? 8 * strips : 0;
  const std::uint32_t data_begin = ifd_end + arrays;
  std::vector<std::uint32_t> offsets, counts;
  std::uint32_t at = data_begin;
  for (std::uint32_t s = 0; s < strips; ++s) {
    const std::uint32_t rows =
        std::min(rows_per_strip, height - std::min(height, s * rows_per_strip));
    offsets.push_back(at);
    counts.push_back(rows * width * 2);
    at += rows * width * 2;
  }
  std::vector<unsigned char> out = {'I', 'I', 42, 0};
  put32(out, 8);
  put16(out, kEntries);
  const auto entry = [&](std::uint32_t tag, std::uint32_t type, std::uint32_t count,
                         std::uint32_t value) {
    put16(out, tag);
    put16(out, type);
    put32(out, count);
    if (type == 3 && count == 1) {
      put16(out, value);
      put16(out, 0);
    } else {
      put32(out, value);
    }
  };
  constexpr std::uint32_t kShort = 3, kLong = 4;
  entry(256, kLong, 1, width);
  entry(257, kLong, 1, height);
  entry(258, kShort, 1, 16);
  entry(259, kShort, 1, compression);
  entry(262, kShort, 1, 1);  // min-is-black
  entry(273, kLong, strips, strips > 1 ? ifd_end : offsets[0]);
  entry(277, kShort, 1, 1);
  entry(278, kLong, 1, rows_per_strip);
  entry(279, kLong, strips, strips > 1 ? ifd_end + 4 * strips : counts[0]);
  put32(out, 0);  // no next directory
  if (strips > 1) {
    for (std::uint32_t o : offsets) put32(out, o);
    for (std::uint32_t c : counts) put32(out, c);
  }
  for (std::uint16_t v : samples) put16(out, v);
  return out;
}

/// Whatever libtiff would print while `f` runs.
std::string stderr_of(const std::function<void()>& f) {
  ::testing::internal::CaptureStderr();
  f();
  return ::testing::internal::GetCapturedStderr();
}

class DepthIoTiff : public DepthIoTest {};

// ---------------------------------------------------------------------------
// Round trips.

TEST_F(DepthIoTiff, RoundTripIsExactForEveryCompressionStripingAndByteOrder) {
  const std::vector<std::pair<std::uint16_t, const char*>> compressions = {
      {COMPRESSION_NONE, "none"},
      {COMPRESSION_PACKBITS, "packbits"},
      {COMPRESSION_LZW, "lzw"},
      {COMPRESSION_ADOBE_DEFLATE, "deflate"}};
  int files = 0;
  for (const auto& [compression, name] : compressions)
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {7, 5}, {33, 17}, {640, 3}})
      for (const std::uint32_t rows : {1U, 3U, 0U})
        for (const bool big_endian : {false, true}) {
          const DepthImage d = pattern(w, h, static_cast<std::uint32_t>(w * 131 + h + rows));
          TiffSpec s;
          s.compression = compression;
          s.rows_per_strip = rows;
          s.big_endian = big_endian;
          const fs::path p =
              dir_ / (std::string(name) + "_" + std::to_string(w) + "x" + std::to_string(h) + "_r" +
                      std::to_string(rows) + (big_endian ? "_be" : "_le") + ".tiff");
          write_depth_tiff(p, s, d);
          const DepthImage back = io::read_depth_tiff(p, 5000.0);
          ASSERT_EQ(back.width, w) << p;
          ASSERT_EQ(back.height, h) << p;
          EXPECT_EQ(back.depth_scale, 5000.0);
          ASSERT_EQ(back.data, d.data) << p;
          EXPECT_EQ(io::read_depth_frame(p, 5000.0).data, d.data) << p;
          ++files;
        }
  EXPECT_EQ(files, 4 * 4 * 3 * 2);
}

TEST_F(DepthIoTiff, PredictorAndTilesAreDecoded) {
  const DepthImage d = pattern(37, 21, 7);
  for (const std::uint16_t compression :
       {COMPRESSION_NONE, COMPRESSION_LZW, COMPRESSION_ADOBE_DEFLATE}) {
    TiffSpec tiled;
    tiled.compression = compression;
    tiled.tile = 16;  // 3 x 2 tiles, the right and bottom ones padded
    const fs::path t = dir_ / ("tiled_" + std::to_string(compression) + ".tif");
    write_depth_tiff(t, tiled, d);
    EXPECT_EQ(io::read_depth_tiff(t, 1000.0).data, d.data) << t;
    if (compression == COMPRESSION_NONE) continue;
    TiffSpec predicted;
    predicted.compression = compression;
    predicted.predictor = PREDICTOR_HORIZONTAL;
    predicted.rows_per_strip = 4;
    const fs::path p = dir_ / ("predictor_" + std::to_string(compression) + ".tif");
    write_depth_tiff(p, predicted, d);
    EXPECT_EQ(io::read_depth_tiff(p, 1000.0).data, d.data) << p;
  }
}

TEST_F(DepthIoTiff, HandmadeDirectoryFirstFileIsRead) {
  const DepthImage d = pattern(9, 7, 11);
  const fs::path p = dir_ / "handmade.tif";
  write_file(p, handmade_tiff(9, 7, 2, d.data));
  EXPECT_EQ(io::read_depth_tiff(p, 1000.0).data, d.data);
}

TEST_F(DepthIoTiff, ReadDepthFrameChoosesBySignatureNotExtension) {
  const DepthImage d = pattern(6, 4, 13);
  const fs::path png_named_tiff = dir_ / "frame.tiff";
  io::write_depth_png(d, png_named_tiff);
  EXPECT_EQ(io::read_depth_frame(png_named_tiff, 1000.0).data, d.data);
  const fs::path tiff_named_png = dir_ / "frame.png";
  write_depth_tiff(tiff_named_png, TiffSpec{}, d);
  EXPECT_EQ(io::read_depth_frame(tiff_named_png, 1000.0).data, d.data);
  const fs::path png = dir_ / "frame2.png";
  io::write_depth_png(d, png);
  const DepthImage a = io::read_depth_frame(png, 250.0);
  EXPECT_EQ(a.data, io::read_depth_png(png, 250.0).data);
  EXPECT_EQ(a.depth_scale, 250.0);
}

TEST_F(DepthIoTiff, CaptureFramesMayBeTiffOrPng) {
  const DepthImage a = pattern(8, 6, 17), b = pattern(8, 6, 19), c = pattern(8, 6, 23);
  TiffSpec packbits;
  packbits.compression = COMPRESSION_PACKBITS;
  write_depth_tiff(dir_ / "d0.tiff", packbits, a);
  write_depth_tiff(dir_ / "d1.tif", TiffSpec{}, b);
  io::write_depth_png(c, dir_ / "d2.png");
  write_file(dir_ / "capture.yaml", std::string("intrinsics: {width: 8, height: 6, fx: 10, fy: 10, "
                                                "cx: 4, cy: 3}\n"
                                                "depth_scale: 1000\n"
                                                "frames:\n"
                                                "  - depth: d0.tiff\n"
                                                "  - depth: d1.tif\n"
                                                "  - depth: d2.png\n"));
  const io::Capture capture = io::read_capture(dir_);
  ASSERT_EQ(capture.frames.size(), 3U);
  EXPECT_EQ(io::read_depth_frame(capture.frames[0].depth, capture.depth_scale).data, a.data);
  EXPECT_EQ(io::read_depth_frame(capture.frames[1].depth, capture.depth_scale).data, b.data);
  EXPECT_EQ(io::read_depth_frame(capture.frames[2].depth, capture.depth_scale).data, c.data);
}

// ---------------------------------------------------------------------------
// Bad input: a FileError naming the file, and nothing printed by libtiff.

/// Expects read_depth_tiff, and read_depth_frame, to refuse `p` with a
/// FileError naming it and holding `words`, without a line on stderr.
void expect_refused(const fs::path& p, const std::vector<std::string>& words) {
  const std::string printed = stderr_of([&] {
    expect_file_error([&] { (void)io::read_depth_tiff(p, 1000.0); }, p, words);
    expect_file_error([&] { (void)io::read_depth_frame(p, 1000.0); }, p, words);
  });
  EXPECT_EQ(printed, "") << p;
}

TEST_F(DepthIoTiff, WrongSampleKindsAreRefused) {
  const int w = 5, h = 3;
  const auto blank = [&](const TiffSpec& s) {
    return std::vector<unsigned char>(static_cast<size_t>(w) * h * s.samples * s.bits / 8, 7);
  };
  const auto write = [&](const char* name, TiffSpec s) {
    s.width = w;
    s.height = h;
    const fs::path p = dir_ / name;
    write_tiff(p, s, blank(s));
    return p;
  };
  TiffSpec grey8;
  grey8.bits = 8;
  expect_refused(write("grey8.tif", grey8), {"8-bit unsigned", "16-bit unsigned single-channel"});
  TiffSpec rgb;
  rgb.samples = 3;
  rgb.photometric = PHOTOMETRIC_RGB;
  expect_refused(write("rgb16.tif", rgb), {"3 samples per pixel", "RGB"});
  TiffSpec rgb8 = rgb;
  rgb8.bits = 8;
  expect_refused(write("rgb8.tif", rgb8), {"3 samples per pixel", "RGB"});
  TiffSpec grey_alpha;
  grey_alpha.samples = 2;
  expect_refused(write("grey_alpha.tif", grey_alpha), {"2 samples per pixel"});
  TiffSpec float32;
  float32.bits = 32;
  float32.format = SAMPLEFORMAT_IEEEFP;
  expect_refused(write("float32.tif", float32), {"32-bit floating-point"});
  TiffSpec signed16;
  signed16.format = SAMPLEFORMAT_INT;
  expect_refused(write("signed16.tif", signed16), {"16-bit signed"});
  TiffSpec palette;
  palette.bits = 8;
  palette.photometric = PHOTOMETRIC_PALETTE;
  expect_refused(write("palette8.tif", palette), {"8-bit"});
  TiffSpec white;
  white.photometric = PHOTOMETRIC_MINISWHITE;
  expect_refused(write("min_is_white.tif", white), {"min-is-white"});
  TiffSpec flipped;
  flipped.orientation = ORIENTATION_BOTLEFT;
  expect_refused(write("bottom_up.tif", flipped), {"orientation 4"});
  TiffSpec pages;
  pages.pages = 2;
  expect_refused(write("two_pages.tif", pages), {"more than one image"});
}

TEST_F(DepthIoTiff, EmptyMissingAndNonTiffFilesAreRefused) {
  const fs::path empty = dir_ / "empty.tif";
  write_file(empty, std::string());
  expect_refused(empty, {"empty"});
  const fs::path text = dir_ / "text.tif";
  write_file(text, std::string("this is not an image\n"));
  expect_file_error([&] { (void)io::read_depth_tiff(text, 1000.0); }, text, {"not a TIFF"});
  expect_file_error([&] { (void)io::read_depth_frame(text, 1000.0); }, text, {"not a PNG or TIFF"});
  const fs::path png = dir_ / "depth.tif";
  io::write_depth_png(pattern(3, 3, 1), png);
  expect_file_error([&] { (void)io::read_depth_tiff(png, 1000.0); }, png, {"not a TIFF"});
  const fs::path missing = dir_ / "missing.tif";
  expect_refused(missing, {"no such file"});
  expect_refused(dir_, {"directory"});
  EXPECT_THROW((void)io::read_depth_tiff(text, 0.0), nde5d::OptionError);
  EXPECT_THROW((void)io::read_depth_frame(text, -1.0), nde5d::OptionError);
}

TEST_F(DepthIoTiff, ZeroSizeIsRefused) {
  // libtiff itself refuses to open these ("Computed scanline size is zero",
  // "Cannot handle zero number of strips"); its reason is the message.
  const fs::path zero_width = dir_ / "zero_width.tif";
  write_file(zero_width, handmade_tiff(0, 4, 4, {}));
  expect_refused(zero_width, {"zero"});
  const fs::path zero_height = dir_ / "zero_height.tif";
  write_file(zero_height, handmade_tiff(4, 0, 1, {}));
  expect_refused(zero_height, {"zero"});
}

TEST_F(DepthIoTiff, EveryTruncationOfALibtiffFileIsRefused) {
  for (const std::uint16_t compression :
       {COMPRESSION_NONE, COMPRESSION_PACKBITS, COMPRESSION_LZW, COMPRESSION_ADOBE_DEFLATE}) {
    const fs::path good = dir_ / "good.tif";
    TiffSpec s;
    s.compression = compression;
    s.rows_per_strip = 2;
    write_depth_tiff(good, s, pattern(11, 7, 29));
    const std::vector<unsigned char> bytes = read_file(good);
    ASSERT_GT(bytes.size(), 300U);
    const fs::path p = dir_ / "cut.tif";
    // Every length for one codec, every third for the others (the directory,
    // written last by libtiff, is the same for all).
    const size_t step = compression == COMPRESSION_PACKBITS ? 1 : 3;
    const std::string printed = stderr_of([&] {
      for (size_t n = 1; n < bytes.size(); n += step) {
        write_file(p,
                   std::vector<unsigned char>(bytes.begin(), bytes.begin() + static_cast<long>(n)));
        expect_file_error([&] { (void)io::read_depth_tiff(p, 1000.0); }, p, {});
      }
    });
    EXPECT_EQ(printed, "") << "compression " << compression;
  }
  // The header alone, cut short.
  const fs::path p = dir_ / "header.tif";
  write_file(p, std::vector<unsigned char>{'I', 'I', 42});
  expect_refused(p, {"truncated", "header"});
}

TEST_F(DepthIoTiff, TruncatedPixelDataIsRefusedNamingTheStrip) {
  const DepthImage d = pattern(9, 7, 31);
  const std::vector<unsigned char> whole = handmade_tiff(9, 7, 2, d.data);
  const size_t data_begin = whole.size() - 2 * d.data.size();
  const fs::path p = dir_ / "cut.tif";
  int cuts = 0;
  for (size_t n = data_begin; n < whole.size(); n += 5) {
    write_file(p, std::vector<unsigned char>(whole.begin(), whole.begin() + static_cast<long>(n)));
    expect_refused(p, {"truncated", "strip", "past the end"});
    ++cuts;
  }
  EXPECT_GT(cuts, 20);
  // The last byte of the last strip missing.
  write_file(p, std::vector<unsigned char>(whole.begin(), whole.end() - 1));
  expect_refused(p, {"truncated", "strip 3"});
}

TEST_F(DepthIoTiff, HugeDeclaredSizesAreRefusedBeforeAllocating) {
  // 16000 x 16000 pixels (512 MB) in ~200 bytes of PackBits (at most 64:1):
  // the one strip cannot hold them.
  const std::vector<std::uint16_t> few(32, 1);
  std::vector<unsigned char> bytes = handmade_tiff(16000, 16000, 16000, few, COMPRESSION_PACKBITS);
  // Make the strip declare the 64 bytes the file holds rather than 512 MB.
  const std::uint32_t held = 2 * static_cast<std::uint32_t>(few.size());
  const size_t count_value = 8 + 2 + 12 * 8 + 8;  // the 9th entry (StripByteCounts), its value
  for (size_t k = 0; k < 4; ++k)
    bytes[count_value + k] = static_cast<unsigned char>(held >> (8 * k));
  const fs::path big = dir_ / "big.tif";
  write_file(big, bytes);
  expect_refused(big, {"cannot hold", "16000x16000"});
  // 20000 x 20000: more pixels than any depth camera has.
  const fs::path huge = dir_ / "huge.tif";
  write_file(huge, handmade_tiff(20000, 20000, 20000, few));
  expect_refused(huge, {"too large", "20000x20000"});
}

TEST_F(DepthIoTiff, CorruptCompressedDataIsRefused) {
  // LZW checks its codes: garbage in the strips fails cleanly, never crashes.
  TiffSpec s;
  s.compression = COMPRESSION_LZW;
  const fs::path p = dir_ / "lzw.tif";
  write_depth_tiff(p, s, pattern(32, 32, 37));
  std::vector<unsigned char> bytes = read_file(p);
  for (size_t i = 8; i < bytes.size() / 2; i += 3) bytes[i] ^= 0x5a;  // the strip, not the IFD
  write_file(p, bytes);
  expect_refused(p, {"corrupt", "strip 0"});
}

// ---------------------------------------------------------------------------
// The PCL ImageGrabber frame (shared data, skipped when absent): depth TIFF
// deprojected with the frame's intrinsics against the organised cloud PCL
// made from the same frame.

TEST(DepthIoTiffSharedData, PclImageGrabberFrameMatchesItsReferenceCloud) {
  const fs::path dir = fs::path(NDE5D_SHARED_DATA_DIR) / "depth" / "kinect_pcl_imagegrabber";
  const fs::path tiff = dir / "frame_20121214T142255.814212_depth.tiff";
  const fs::path pcd = dir / "frame_20121214T142255.814212.pcd";
  const fs::path json = dir / "intrinsics.json";
  if (!fs::exists(tiff) || !fs::exists(pcd) || !fs::exists(json))
    GTEST_SKIP() << "shared data not present: " << dir;

  const CameraIntrinsics K = io::read_intrinsics(json);
  ASSERT_EQ(K.width, 640);
  ASSERT_EQ(K.height, 480);
  EXPECT_EQ(K.fx, 525.0);
  EXPECT_EQ(K.fy, 525.0);
  EXPECT_EQ(K.cx, 320.0);
  EXPECT_EQ(K.cy, 240.0);
  std::string printed;
  DepthImage d;
  printed = stderr_of([&] { d = io::read_depth_frame(tiff, 1000.0); });
  EXPECT_EQ(printed, "");
  ASSERT_EQ(d.width, 640);
  ASSERT_EQ(d.height, 480);
  EXPECT_EQ(io::read_depth_tiff(tiff, 1000.0).data, d.data);
  // PCL's file cut short: refused, quietly.
  const std::vector<unsigned char> bytes = read_file(tiff);
  const fs::path cut =
      fs::temp_directory_path() / ("nde5d_pcl_cut_" + std::to_string(::getpid()) + "_depth.tiff");
  printed = stderr_of([&] {
    for (const size_t n : {size_t{4}, size_t{100}, bytes.size() / 3, bytes.size() / 2,
                           bytes.size() - 1000, bytes.size() - 1}) {
      write_file(cut,
                 std::vector<unsigned char>(bytes.begin(), bytes.begin() + static_cast<long>(n)));
      expect_file_error([&] { (void)io::read_depth_frame(cut, 1000.0); }, cut, {});
    }
  });
  fs::remove(cut);
  EXPECT_EQ(printed, "");

  const nde5d::PointCloud cloud = nde5d::depth::deproject(d, K);
  open3d::geometry::PointCloud ref;
  open3d::io::ReadPointCloudOption options;
  options.remove_nan_points = false;  // keep it organised: point i is pixel i
  options.remove_infinite_points = false;
  ASSERT_TRUE(open3d::io::ReadPointCloud(pcd.string(), ref, options)) << pcd;
  ASSERT_EQ(ref.points_.size(), static_cast<size_t>(640 * 480));

  // deproject keeps pixel order and drops pixels without depth: the k-th
  // point is the k-th pixel with depth. Each is also checked against the
  // pinhole formula, so a reordering would not go unnoticed.
  size_t with_depth = 0, ref_finite = 0, ref_nan_without_depth = 0;
  double max_to_ref = 0.0, max_to_formula = 0.0;
  for (int v = 0; v < d.height; ++v)
    for (int u = 0; u < d.width; ++u) {
      const Eigen::Vector3d& r = ref.points_[static_cast<size_t>(v) * 640 + static_cast<size_t>(u)];
      const bool finite = r.allFinite();
      ref_finite += finite ? 1 : 0;
      const std::uint16_t raw = d.at(u, v);
      if (raw == 0) {
        EXPECT_TRUE(r.array().isNaN().all()) << "pixel (" << u << ", " << v << ") has no depth";
        ref_nan_without_depth += r.array().isNaN().all() ? 1 : 0;
        continue;
      }
      ASSERT_LT(with_depth, cloud.points.size());
      const Eigen::Vector3d& p = cloud.points[with_depth++];
      const double z = raw / 1000.0;
      const Eigen::Vector3d formula((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z);
      max_to_formula = std::max(max_to_formula, (p - formula).cwiseAbs().maxCoeff());
      ASSERT_TRUE(finite) << "pixel (" << u << ", " << v << ") has depth " << raw;
      max_to_ref = std::max(max_to_ref, (p - r).cwiseAbs().maxCoeff());
    }
  EXPECT_EQ(with_depth, cloud.points.size());
  EXPECT_EQ(with_depth, ref_finite);
  EXPECT_EQ(with_depth + ref_nan_without_depth, ref.points_.size());
  EXPECT_LE(max_to_formula, 1e-12);
  EXPECT_LE(max_to_ref, 1e-6);
  std::cout << "PCL frame: " << with_depth << " pixels with depth, " << ref_finite
            << " finite reference points, " << ref_nan_without_depth
            << " NaN where no depth; max |deproject - reference| = " << max_to_ref
            << " m, max |deproject - formula| = " << max_to_formula << " m\n";
}

}  // namespace
