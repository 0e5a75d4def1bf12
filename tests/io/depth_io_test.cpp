#include "nde5d/io/depth_io.hpp"

#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "io/depth_io_util.hpp"
#include "nde5d/core/error.hpp"

namespace fs = std::filesystem;
using nde5d::CameraIntrinsics;
using nde5d::DepthImage;
using nde5d::FileError;
using nde5d::io_test::DepthIoTest;
using nde5d::io_test::expect_file_error;
using nde5d::io_test::pattern;
using nde5d::io_test::read_file;
using nde5d::io_test::write_file;
namespace io = nde5d::io;

namespace {

// ---------------------------------------------------------------------------
// A minimal PNG encoder (stored deflate blocks), independent of Open3D and
// libpng, so the reader is checked against bytes this test controls: any bit
// depth or colour type, extra chunks, big-endian samples written by hand.

std::uint32_t crc32(const std::vector<unsigned char>& bytes, size_t begin, size_t end) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320U ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xffffffffU;
  for (size_t i = begin; i < end; ++i) c = table[(c ^ bytes[i]) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffU;
}

void put32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>(v >> s));
}

void chunk(std::vector<unsigned char>& out, const char* type,
           const std::vector<unsigned char>& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  put32(out, crc32(out, start, out.size()));
}

std::vector<unsigned char> zlib_stored(const std::vector<unsigned char>& raw) {
  std::vector<unsigned char> z = {0x78, 0x01};
  size_t pos = 0;
  do {
    const size_t n = std::min<size_t>(65535, raw.size() - pos);
    z.push_back(pos + n == raw.size() ? 1 : 0);
    z.push_back(static_cast<unsigned char>(n & 0xff));
    z.push_back(static_cast<unsigned char>(n >> 8));
    z.push_back(static_cast<unsigned char>(~n & 0xff));
    z.push_back(static_cast<unsigned char>((~n >> 8) & 0xff));
    z.insert(z.end(), raw.begin() + static_cast<long>(pos),
             raw.begin() + static_cast<long>(pos + n));
    pos += n;
  } while (pos < raw.size());
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  put32(z, (b << 16) | a);
  return z;
}

struct PngSpec {
  int width = 1;
  int height = 1;
  int bit_depth = 16;
  int colour_type = 0;
  std::vector<unsigned char> samples;  ///< already packed, big-endian, without filter bytes
  std::vector<std::pair<const char*, std::vector<unsigned char>>> extra_chunks;  ///< before IDAT
};

std::vector<unsigned char> encode_png(const PngSpec& s) {
  std::vector<unsigned char> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<unsigned char> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(s.width));
  put32(ihdr, static_cast<std::uint32_t>(s.height));
  ihdr.insert(ihdr.end(), {static_cast<unsigned char>(s.bit_depth),
                           static_cast<unsigned char>(s.colour_type), 0, 0, 0});
  chunk(out, "IHDR", ihdr);
  for (const auto& [type, data] : s.extra_chunks) chunk(out, type, data);
  const size_t row = s.samples.size() / static_cast<size_t>(s.height);
  std::vector<unsigned char> raw;
  for (int y = 0; y < s.height; ++y) {
    raw.push_back(0);  // filter: none
    const auto b = s.samples.begin() + static_cast<long>(row * static_cast<size_t>(y));
    raw.insert(raw.end(), b, b + static_cast<long>(row));
  }
  chunk(out, "IDAT", zlib_stored(raw));
  chunk(out, "IEND", {});
  return out;
}

std::vector<unsigned char> samples16(const std::vector<std::uint16_t>& v) {
  std::vector<unsigned char> out;
  for (std::uint16_t x : v) {
    out.push_back(static_cast<unsigned char>(x >> 8));
    out.push_back(static_cast<unsigned char>(x & 0xff));
  }
  return out;
}

// ---------------------------------------------------------------------------
// PNG round trip and reading.

class DepthIoPng : public DepthIoTest {};

TEST_F(DepthIoPng, RoundTripIsExactForOddSizes) {
  for (const auto& [w, h] :
       std::vector<std::pair<int, int>>{{7, 5}, {1, 1}, {1, 9}, {13, 3}, {641, 3}}) {
    const DepthImage in = pattern(w, h, static_cast<std::uint32_t>(w * 100 + h));
    const fs::path p = dir_ / ("d_" + std::to_string(w) + "x" + std::to_string(h) + ".png");
    io::write_depth_png(in, p);
    const DepthImage out = io::read_depth_png(p, 5000.0);
    EXPECT_EQ(out.width, w);
    EXPECT_EQ(out.height, h);
    EXPECT_EQ(out.depth_scale, 5000.0);
    EXPECT_EQ(out.data, in.data) << w << "x" << h;
  }
  EXPECT_EQ(files_in_dir(), 5U);  // no temporary files left behind
}

TEST_F(DepthIoPng, ReadsBigEndianSamplesFromAnIndependentEncoder) {
  const std::vector<std::uint16_t> values = {0, 1, 255, 256, 0x1234, 0xfedc, 65535, 1000, 4242};
  PngSpec s;
  s.width = 3;
  s.height = 3;
  s.samples = samples16(values);
  const fs::path p = dir_ / "be.png";
  write_file(p, encode_png(s));
  const DepthImage img = io::read_depth_png(p, 1000.0);
  EXPECT_EQ(img.data, values);
  EXPECT_EQ(img.at(1, 1), 0x1234);
  EXPECT_EQ(img.at(0, 2), 65535);
}

TEST_F(DepthIoPng, ColourManagementChunksDoNotChangeTheSamples) {
  // libpng's simplified API would gamma-convert these samples to linear light.
  const std::vector<std::uint16_t> values = {0, 100, 1000, 20000, 32768, 65535};
  PngSpec s;
  s.width = 3;
  s.height = 2;
  s.samples = samples16(values);
  s.extra_chunks = {{"gAMA", {0x00, 0x00, 0xb1, 0x8f}},  // 1/2.2
                    {"sRGB", {0x00}},
                    {"tRNS", {0x00, 0x00}}};  // grey 0 transparent: would add alpha
  const fs::path p = dir_ / "gamma.png";
  write_file(p, encode_png(s));
  EXPECT_EQ(io::read_depth_png(p, 1000.0).data, values);
}

TEST_F(DepthIoPng, OverwritesAnExistingFileWhole) {
  const fs::path p = dir_ / "d.png";
  io::write_depth_png(pattern(9, 4, 1), p);
  const DepthImage second = pattern(5, 6, 2);
  io::write_depth_png(second, p);
  EXPECT_EQ(io::read_depth_png(p, 1000.0).data, second.data);
  EXPECT_EQ(files_in_dir(), 1U);
}

TEST_F(DepthIoPng, WriteIntoAMissingDirectoryFailsAndWritesNothing) {
  const fs::path p = dir_ / "no_such_dir" / "d.png";
  expect_file_error([&] { io::write_depth_png(pattern(3, 3, 1), p); }, p, {"directory"});
  EXPECT_EQ(files_in_dir(), 0U);
}

TEST_F(DepthIoPng, WriteOfAnEmptyImageFails) {
  const fs::path p = dir_ / "d.png";
  expect_file_error([&] { io::write_depth_png(DepthImage{}, p); }, p, {"empty"});
  EXPECT_FALSE(fs::exists(p));
}

TEST_F(DepthIoPng, EightBitPngIsRejected) {
  PngSpec s;
  s.width = 4;
  s.height = 2;
  s.bit_depth = 8;
  s.samples.assign(8, 7);
  const fs::path p = dir_ / "eight.png";
  write_file(p, encode_png(s));
  expect_file_error([&] { (void)io::read_depth_png(p, 1000.0); }, p,
                    {"is an 8-bit PNG; a depth frame is 16-bit single-channel"});
}

TEST_F(DepthIoPng, ColourPngsAreRejected) {
  struct Case {
    int bit_depth, colour_type, bytes_per_pixel;
    const char* word;
  };
  for (const Case& c : {Case{8, 2, 3, "8-bit RGB PNG"}, Case{16, 2, 6, "16-bit RGB PNG"},
                        Case{8, 6, 4, "RGBA"}, Case{16, 4, 4, "greyscale+alpha"}}) {
    PngSpec s;
    s.width = 3;
    s.height = 2;
    s.bit_depth = c.bit_depth;
    s.colour_type = c.colour_type;
    s.samples.assign(static_cast<size_t>(6 * c.bytes_per_pixel), 9);
    const fs::path p = dir_ / ("colour" + std::to_string(c.colour_type) + ".png");
    write_file(p, encode_png(s));
    expect_file_error([&] { (void)io::read_depth_png(p, 1000.0); }, p,
                      {c.word, " PNG; a depth frame is 16-bit single-channel"});
  }
}

// ---- colour frames -----------------------------------------------------------

class ColorIo : public DepthIoTest {};

nde5d::ColorImage color_pattern(int w, int h) {
  nde5d::ColorImage c{w, h, std::vector<std::uint8_t>(3 * static_cast<size_t>(w * h))};
  for (size_t i = 0; i < c.rgb.size(); ++i) c.rgb[i] = static_cast<std::uint8_t>((i * 37) % 256);
  return c;
}

std::vector<unsigned char> encode_jpeg(const nde5d::ColorImage& c, int quality) {
  tjhandle tj = tjInitCompress();
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  const int rc = tjCompress2(tj, c.rgb.data(), c.width, 0, c.height, TJPF_RGB, &buffer, &size,
                             TJSAMP_444, quality, 0);
  std::vector<unsigned char> out(buffer, buffer + size);
  tjFree(buffer);
  tjDestroy(tj);
  EXPECT_EQ(rc, 0);
  return out;
}

TEST_F(ColorIo, PngRoundTripIsExact) {
  const nde5d::ColorImage c = color_pattern(7, 5);
  const fs::path p = dir_ / "c.png";
  io::write_color_png(c, p);
  const nde5d::ColorImage back = io::read_color_image(p);
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  EXPECT_EQ(back.rgb, c.rgb);
}

TEST_F(ColorIo, GreyAndRgbaPngsBecomeRgb) {
  PngSpec grey;
  grey.width = 3;
  grey.height = 2;
  grey.bit_depth = 8;
  grey.colour_type = 0;
  grey.samples = {1, 2, 3, 4, 5, 6};
  write_file(dir_ / "g.png", encode_png(grey));
  const nde5d::ColorImage g = io::read_color_image(dir_ / "g.png");
  ASSERT_EQ(g.rgb.size(), 18u);
  EXPECT_EQ(g.rgb[3 * 4 + 0], 5);
  EXPECT_EQ(g.rgb[3 * 4 + 2], 5);
  PngSpec rgba = grey;
  rgba.colour_type = 6;
  rgba.samples.clear();
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 4; ++k) rgba.samples.push_back(static_cast<unsigned char>(10 * i + k));
  write_file(dir_ / "a.png", encode_png(rgba));
  const nde5d::ColorImage a = io::read_color_image(dir_ / "a.png");
  EXPECT_EQ(a.rgb[3 * 5 + 0], 50);
  EXPECT_EQ(a.rgb[3 * 5 + 1], 51);
  EXPECT_EQ(a.rgb[3 * 5 + 2], 52);
}

TEST_F(ColorIo, JpegDecodesCloseToItsSource) {
  nde5d::ColorImage c{16, 8, std::vector<std::uint8_t>(3 * 128)};
  for (int v = 0; v < 8; ++v)
    for (int u = 0; u < 16; ++u) {
      const size_t i = 3 * static_cast<size_t>(v * 16 + u);
      c.rgb[i] = static_cast<std::uint8_t>(u * 16);
      c.rgb[i + 1] = static_cast<std::uint8_t>(v * 32);
      c.rgb[i + 2] = 128;
    }
  write_file(dir_ / "c.jpg", encode_jpeg(c, 95));
  const nde5d::ColorImage back = io::read_color_image(dir_ / "c.jpg");
  ASSERT_EQ(back.width, 16);
  ASSERT_EQ(back.height, 8);
  for (size_t i = 0; i < c.rgb.size(); ++i) ASSERT_NEAR(back.rgb[i], c.rgb[i], 12) << i;
}

TEST_F(ColorIo, BadColourFramesAreRefusedNamingTheFile) {
  const fs::path empty = dir_ / "empty.jpg", text = dir_ / "text.png", cut = dir_ / "cut.jpg",
                 cut_png = dir_ / "cut.png", deep = dir_ / "deep.png";
  write_file(empty, std::string());
  write_file(text, "hello");
  std::vector<unsigned char> jpeg = encode_jpeg(color_pattern(32, 32), 90);
  jpeg.resize(jpeg.size() / 2);
  write_file(cut, jpeg);
  io::write_color_png(color_pattern(9, 9), cut_png);
  std::vector<unsigned char> png = read_file(cut_png);
  png.resize(png.size() - 20);
  write_file(cut_png, png);
  io::write_depth_png(pattern(4, 4, 1), deep);
  expect_file_error([&] { (void)io::read_color_image(empty); }, empty, {"empty"});
  expect_file_error([&] { (void)io::read_color_image(text); }, text, {"not a PNG or JPEG"});
  expect_file_error([&] { (void)io::read_color_image(cut); }, cut, {"JPEG"});
  expect_file_error([&] { (void)io::read_color_image(cut_png); }, cut_png, {"truncated"});
  expect_file_error([&] { (void)io::read_color_image(deep); }, deep, {"16 bits"});
  expect_file_error([&] { (void)io::read_color_image(dir_ / "none.png"); }, dir_ / "none.png", {});
}

TEST_F(DepthIoPng, EveryTruncationFailsCleanly) {
  const fs::path good = dir_ / "good.png";
  io::write_depth_png(pattern(7, 5, 3), good);
  const std::vector<unsigned char> bytes = read_file(good);
  ASSERT_GT(bytes.size(), 60U);
  const fs::path p = dir_ / "cut.png";
  for (size_t n = 1; n < bytes.size(); ++n) {
    write_file(p, std::vector<unsigned char>(bytes.begin(), bytes.begin() + static_cast<long>(n)));
    expect_file_error([&] { (void)io::read_depth_png(p, 1000.0); }, p, {});
  }
  // Cut in the middle of the image data (IEND is the last 12 bytes): named as truncated.
  write_file(p, std::vector<unsigned char>(bytes.begin(), bytes.end() - 20));
  expect_file_error([&] { (void)io::read_depth_png(p, 1000.0); }, p, {"truncated", "IDAT"});
}

TEST_F(DepthIoPng, CorruptImageDataFailsCleanly) {
  const fs::path p = dir_ / "corrupt.png";
  io::write_depth_png(pattern(32, 32, 4), p);
  std::vector<unsigned char> bytes = read_file(p);
  // The second half of the file is image data, except IEND (the last 12 bytes).
  for (size_t i = bytes.size() / 2; i < bytes.size() - 20; i += 7) bytes[i] ^= 0x5a;
  write_file(p, bytes);
  expect_file_error([&] { (void)io::read_depth_png(p, 1000.0); }, p, {});
}

TEST_F(DepthIoPng, ImageDataTooSmallForTheSizeIsRejectedBeforeDecoding) {
  PngSpec s;
  s.width = 3;
  s.height = 1;
  s.samples = samples16({1, 2, 3});
  std::vector<unsigned char> bytes = encode_png(s);
  // Claim 100000 x 100000 pixels in IHDR (fixing its CRC): 20 GB from ~40 bytes.
  std::vector<unsigned char> ihdr_patch;
  put32(ihdr_patch, 100000);
  put32(ihdr_patch, 100000);
  std::copy(ihdr_patch.begin(), ihdr_patch.end(), bytes.begin() + 16);
  const std::uint32_t crc = crc32(bytes, 12, 29);
  for (int k = 0; k < 4; ++k)
    bytes[29 + static_cast<size_t>(k)] = static_cast<unsigned char>(crc >> (24 - 8 * k));
  const fs::path p = dir_ / "huge.png";
  write_file(p, bytes);
  expect_file_error([&] { (void)io::read_depth_png(p, 1000.0); }, p, {"100000x100000"});
}

TEST_F(DepthIoPng, NonPngMissingAndEmptyFilesAreRejected) {
  const fs::path text = dir_ / "text.png";
  write_file(text, std::string("this is not an image\n"));
  expect_file_error([&] { (void)io::read_depth_png(text, 1000.0); }, text, {"not a PNG"});
  const fs::path jpeg = dir_ / "photo.png";
  write_file(jpeg, std::vector<unsigned char>{0xff, 0xd8, 0xff, 0xe0, 0, 0x10, 'J', 'F', 'I', 'F'});
  expect_file_error([&] { (void)io::read_depth_png(jpeg, 1000.0); }, jpeg, {"not a PNG"});
  const fs::path missing = dir_ / "missing.png";
  expect_file_error([&] { (void)io::read_depth_png(missing, 1000.0); }, missing, {"no such file"});
  const fs::path empty = dir_ / "empty.png";
  write_file(empty, std::string());
  expect_file_error([&] { (void)io::read_depth_png(empty, 1000.0); }, empty, {"empty"});
  expect_file_error([&] { (void)io::read_depth_png(dir_, 1000.0); }, dir_, {"directory"});
}

TEST_F(DepthIoPng, DepthScaleMustBePositive) {
  const fs::path p = dir_ / "d.png";
  io::write_depth_png(pattern(2, 2, 5), p);
  EXPECT_THROW((void)io::read_depth_png(p, 0.0), nde5d::OptionError);
  EXPECT_THROW((void)io::read_depth_png(p, -1000.0), nde5d::OptionError);
}

// ---------------------------------------------------------------------------
// Intrinsics.

class DepthIoIntrinsics : public DepthIoTest {};

void expect_intrinsics(const CameraIntrinsics& K, int w, int h, double fx, double fy, double cx,
                       double cy) {
  EXPECT_EQ(K.width, w);
  EXPECT_EQ(K.height, h);
  EXPECT_DOUBLE_EQ(K.fx, fx);
  EXPECT_DOUBLE_EQ(K.fy, fy);
  EXPECT_DOUBLE_EQ(K.cx, cx);
  EXPECT_DOUBLE_EQ(K.cy, cy);
}

TEST_F(DepthIoIntrinsics, ReadsOpen3DJson) {
  // Open3D writes tabs; the matrix is column-major.
  const fs::path p = dir_ / "camera.json";
  write_file(
      p, std::string("{\n\t\"width\" : 640,\n\t\"height\" : 480,\n\t\"intrinsic_matrix\" :\n\t[\n"
                     "\t\t525.0,\n\t\t0,\n\t\t0,\n\t\t0,\n\t\t526.5,\n\t\t0,\n\t\t319.5,\n"
                     "\t\t239.25,\n\t\t1\n\t]\n}\n"));
  expect_intrinsics(io::read_intrinsics(p), 640, 480, 525.0, 526.5, 319.5, 239.25);
}

TEST_F(DepthIoIntrinsics, ReadsPlainJsonAndYaml) {
  const fs::path json = dir_ / "k.json";
  write_file(json,
             std::string(R"({"width": 1280, "height": 720, "fx": 631.54864502, "fy": 631.20751953,
 "cx": 638.43517329, "cy": 366.49904066, "distortion": null, "note": "extra fields are ignored"})"));
  expect_intrinsics(io::read_intrinsics(json), 1280, 720, 631.54864502, 631.20751953, 638.43517329,
                    366.49904066);
  const fs::path yaml = dir_ / "k.yaml";
  write_file(yaml, std::string("# D435 depth\nwidth: 848\nheight: 480\nfx: 421.5\nfy: 421.25\n"
                               "cx: 424.0\ncy: 2.4e2\n"));
  expect_intrinsics(io::read_intrinsics(yaml), 848, 480, 421.5, 421.25, 424.0, 240.0);
  const fs::path o3d_yaml = dir_ / "o3d.yaml";
  write_file(o3d_yaml,
             std::string("width: 4\nheight: 3\nintrinsic_matrix: [2, 0, 0, 0, 3, 0, 1.5, 1, 1]\n"));
  expect_intrinsics(io::read_intrinsics(o3d_yaml), 4, 3, 2.0, 3.0, 1.5, 1.0);
}

TEST_F(DepthIoIntrinsics, BadFieldsAreNamed) {
  struct Case {
    const char* name;
    const char* text;
    std::vector<std::string> words;
  };
  const std::vector<Case> cases = {
      {"no_fx.json",
       R"({"width": 640, "height": 480, "fy": 525, "cx": 319.5, "cy": 239.5})",
       {"fx", "missing"}},
      {"str_fx.json",
       R"({"width": 640, "height": 480, "fx": "525", "fy": 525, "cx": 1, "cy": 1})",
       {"fx", "string"}},
      {"neg_fy.yaml",
       "width: 640\nheight: 480\nfx: 525\nfy: -525\ncx: 1\ncy: 1\n",
       {"fy", "positive", "line 4"}},
      {"zero_width.yaml",
       "width: 0\nheight: 480\nfx: 525\nfy: 525\ncx: 1\ncy: 1\n",
       {"width", "positive"}},
      {"frac_height.yaml",
       "width: 640\nheight: 480.5\nfx: 525\nfy: 525\ncx: 1\ncy: 1\n",
       {"height", "whole"}},
      {"word_cx.yaml",
       "width: 640\nheight: 480\nfx: 525\nfy: 525\ncx: abc\ncy: 1\n",
       {"cx", "number"}},
      {"no_height.json",
       R"({"width": 640, "intrinsic_matrix": [525,0,0,0,525,0,319.5,239.5,1]})",
       {"height", "missing"}},
      {"short_matrix.json",
       R"({"width": 640, "height": 480, "intrinsic_matrix": [525,0,0,0,525,0]})",
       {"intrinsic_matrix", "9 numbers"}},
      {"row_major.json",
       R"({"width": 640, "height": 480, "intrinsic_matrix": [525,0,319.5,0,525,239.5,0,0,1]})",
       {"intrinsic_matrix[2]", "column-major"}},
      {"not_a_map.json", "[1, 2, 3]", {"mapping"}},
      {"broken.json", "{\n  \"width\": 640,\n  \"height\": 480,\n  \"fx\": [525,\n}\n", {"line"}},
  };
  for (const Case& c : cases) {
    const fs::path p = dir_ / c.name;
    write_file(p, std::string(c.text));
    SCOPED_TRACE(c.name);
    expect_file_error([&] { (void)io::read_intrinsics(p); }, p, c.words);
  }
  const fs::path missing = dir_ / "missing.json";
  expect_file_error([&] { (void)io::read_intrinsics(missing); }, missing, {"no such file"});
}

// ---------------------------------------------------------------------------
// capture.yaml.

class DepthIoCapture : public DepthIoTest {
 protected:
  void SetUp() override {
    DepthIoTest::SetUp();
    for (const char* name : {"d0.png", "d1.png", "d2.png", "c0.png"})
      write_file(dir_ / name, std::string("x"));
  }
  void capture(const std::string& text) { write_file(dir_ / "capture.yaml", text); }
  void expect_capture_error(const std::vector<std::string>& words) {
    expect_file_error([&] { (void)io::read_capture(dir_); }, dir_ / "capture.yaml", words);
  }
};

constexpr const char* kInline =
    "intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}\n";

TEST_F(DepthIoCapture, ReadsInlineIntrinsicsAndAllPoseForms) {
  // 90 degrees about z: quat (cos 45, 0, 0, sin 45).
  capture(std::string(kInline) +
          "depth_scale: 5000\n"
          "frames:\n"
          "  - depth: d0.png\n"
          "    color: c0.png\n"
          "    T_world_camera: {xyz: [1, 2, 3], quat_wxyz: [0.7071067811865476, 0, 0, "
          "0.7071067811865476]}\n"
          "  - depth: d1.png\n"
          "    T_world_camera: [0, -1, 0, 0.5,\n"
          "                     1,  0, 0, -0.25,\n"
          "                     0,  0, 1, 2,\n"
          "                     0,  0, 0, 1]\n"
          "  - depth: d2.png\n");
  const io::Capture c = io::read_capture(dir_);
  expect_intrinsics(c.intrinsics, 640, 480, 525, 525, 319.5, 239.5);
  EXPECT_EQ(c.depth_scale, 5000.0);
  ASSERT_EQ(c.frames.size(), 3U);
  const fs::path base = fs::absolute(dir_).lexically_normal();
  EXPECT_EQ(c.frames[0].depth, base / "d0.png");
  EXPECT_TRUE(c.frames[0].depth.is_absolute());
  ASSERT_TRUE(c.frames[0].color.has_value());
  EXPECT_EQ(*c.frames[0].color, base / "c0.png");
  ASSERT_TRUE(c.frames[0].T_world_camera.has_value());
  const nde5d::Pose& T0 = *c.frames[0].T_world_camera;
  EXPECT_TRUE(T0.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  // Camera x maps to world y.
  EXPECT_NEAR((T0.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0,
              1e-12);
  ASSERT_TRUE(c.frames[1].T_world_camera.has_value());
  const nde5d::Pose& T1 = *c.frames[1].T_world_camera;
  EXPECT_NEAR((T1 * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(0.5, 0.75, 2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((T1.linear() - T0.linear()).norm(), 0.0, 1e-12);
  EXPECT_FALSE(c.frames[1].color.has_value());
  EXPECT_FALSE(c.frames[2].T_world_camera.has_value());
}

TEST_F(DepthIoCapture, ReadsIntrinsicsFromAFileAndDefaultsTheScale) {
  fs::create_directories(dir_ / "cam");
  write_file(
      dir_ / "cam" / "k.json",
      std::string(R"({"width": 4, "height": 3, "intrinsic_matrix": [2,0,0, 0,3,0, 1.5,1,1]})"));
  capture("intrinsics: cam/k.json\nframes:\n  - {depth: d0.png, T_world_camera: ~}\n");
  const io::Capture c = io::read_capture(dir_);
  expect_intrinsics(c.intrinsics, 4, 3, 2, 3, 1.5, 1);
  EXPECT_EQ(c.depth_scale, 1000.0);
  ASSERT_EQ(c.frames.size(), 1U);
  EXPECT_FALSE(c.frames[0].T_world_camera.has_value());
}

TEST_F(DepthIoCapture, ErrorsNameTheField) {
  const std::string one = "frames:\n  - depth: d0.png\n";
  struct Case {
    std::string text;
    std::vector<std::string> words;
  };
  const std::vector<Case> cases = {
      {std::string(kInline) + "frames: []\n", {"frames", "no frames"}},
      {std::string(kInline), {"frames", "missing"}},
      {one, {"intrinsics", "missing"}},
      {std::string(kInline) + "frames:\n  - depth: d0.png\n  - depth: nope.png\n",
       {"frames[1].depth", "nope.png", "line 4"}},
      {std::string(kInline) + "frames:\n  - color: c0.png\n", {"frames[0].depth", "missing"}},
      {std::string(kInline) + "frames:\n  - depth: d0.png\n  - depth: d1.png\n  - depth: d2.png\n"
                              "    T_world_camera: {xyz: [0, 0, 0], quat_wxyz: [1, 0, 0, 0.01]}\n",
       {"frames[2].T_world_camera.quat_wxyz", "unit"}},
      {std::string(kInline) + "frames:\n  - depth: d0.png\n    T_world_camera: {xyz: [0, 0], "
                              "quat_wxyz: [1, 0, 0, 0]}\n",
       {"frames[0].T_world_camera.xyz", "3 numbers"}},
      {std::string(kInline) + "frames:\n  - depth: d0.png\n"
                              "    T_world_camera: [2,0,0,0, 0,2,0,0, 0,0,2,0, 0,0,0,1]\n",
       {"frames[0].T_world_camera", "rigid", "orthonormal"}},
      {std::string(kInline) + "frames:\n  - depth: d0.png\n"
                              "    T_world_camera: [1,0,0,0, 0,1,0,0, 0,0,-1,0, 0,0,0,1]\n",
       {"frames[0].T_world_camera", "rigid", "det"}},
      {std::string(kInline) + "frames:\n  - depth: d0.png\n"
                              "    T_world_camera: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,1,1]\n",
       {"frames[0].T_world_camera", "last row"}},
      {std::string(kInline) + "frames:\n  - depth: d0.png\n    T_world_camera: [1, 0, 0]\n",
       {"frames[0].T_world_camera", "16 numbers"}},
      {std::string(kInline) + "frames:\n  - depth: d0.png\n    T_world_cam: [1, 0, 0]\n",
       {"frames[0].T_world_cam", "unknown field"}},
      {std::string(kInline) + "depth_scale: 0\n" + one, {"depth_scale", "positive"}},
      {"intrinsics: missing.json\n" + one, {"intrinsics", "missing.json", "not found"}},
      {"intrinsics: {width: 640, height: 480, fy: 525, cx: 1, cy: 1}\n" + one,
       {"intrinsics.fx", "missing"}},
      {std::string(kInline) + "frames:\n  - depth: d0.png\n   bad: [indent\n", {"line 4"}},
      {"- just\n- a list\n", {"mapping"}},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("case " + std::to_string(i) + ":\n" + cases[i].text);
    capture(cases[i].text);
    expect_capture_error(cases[i].words);
  }
}

TEST_F(DepthIoCapture, ErrorsInAnIntrinsicsFileNameThatFile) {
  write_file(dir_ / "k.json",
             std::string(R"({"width": 640, "height": 480, "fy": 1, "cx": 1, "cy": 1})"));
  capture("intrinsics: k.json\nframes:\n  - depth: d0.png\n");
  expect_file_error([&] { (void)io::read_capture(dir_); }, dir_ / "k.json", {"fx", "missing"});
}

TEST_F(DepthIoCapture, MissingCaptureYaml) {
  fs::remove(dir_ / "capture.yaml");
  expect_capture_error({"no such file"});
}

// ---------------------------------------------------------------------------
// Real frames from the shared data set (skipped when it is absent).

const fs::path kShared = fs::path(NDE5D_SHARED_DATA_DIR) / "depth";

TEST(DepthIoSharedData, RealSenseD435Frame) {
  const fs::path dir = kShared / "realsense_d435_graspnet";
  if (!fs::exists(dir / "depth.png") || !fs::exists(dir / "intrinsics.json"))
    GTEST_SKIP() << "shared data not present: " << dir;
  const CameraIntrinsics K = io::read_intrinsics(dir / "intrinsics.json");
  expect_intrinsics(K, 1280, 720, 631.54864502, 631.20751953, 638.43517329, 366.49904066);
  const DepthImage d = io::read_depth_png(dir / "depth.png", 1000.0);
  ASSERT_EQ(d.width, 1280);
  ASSERT_EQ(d.height, 720);
  // Figures from an independent decode (Python zlib, PNG unfiltering); the
  // data README gives the valid range as 0.229-1.59 m.
  size_t zeros = 0;
  std::uint16_t lo = 65535, hi = 0;
  std::uint64_t sum = 0;
  for (std::uint16_t v : d.data) {
    sum += v;
    if (v == 0) {
      ++zeros;
      continue;
    }
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_EQ(zeros, 96440U);
  EXPECT_EQ(lo, 229);
  EXPECT_EQ(hi, 1590);
  EXPECT_EQ(sum, 373731637U);
  EXPECT_EQ(d.at(640, 360), 477);
}

TEST(DepthIoSharedData, Open3DPrimeSenseIntrinsicsAndRedwoodFrame) {
  const fs::path cam = kShared / "tum_sun_nyu_open3d" / "camera_primesense.json";
  const fs::path png = kShared / "redwood_livingroom1_synthetic" / "depth" / "00000.png";
  if (!fs::exists(cam) || !fs::exists(png)) GTEST_SKIP() << "shared data not present: " << kShared;
  expect_intrinsics(io::read_intrinsics(cam), 640, 480, 525.0, 525.0, 319.5, 239.5);
  const DepthImage d = io::read_depth_png(png, 1000.0);
  ASSERT_EQ(d.width, 640);
  ASSERT_EQ(d.height, 480);
  EXPECT_EQ(d.at(320, 240), 2195);  // independent decode, millimetres
  // The derived intrinsics.json beside these frames nests its assumed values.
  const fs::path derived = kShared / "tum_sun_nyu_open3d" / "intrinsics.json";
  if (fs::exists(derived))
    expect_intrinsics(io::read_intrinsics(derived), 640, 480, 525.0, 525.0, 319.5, 239.5);
}

}  // namespace
