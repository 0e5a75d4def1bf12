// 16-bit depth TIFFs (OpenNI/PCL grabbers, many lab tools), decoded by libtiff
// from memory.
//
// libtiff prints its errors and warnings on stderr through process-wide
// handlers by default. Each file here is opened with its own handlers
// (TIFFOpenOptions, libtiff >= 4.5): warnings are dropped, the first error is
// kept and becomes the FileError's message, and nothing reaches stderr or the
// global handlers, so concurrent reads do not share any state.
//
// Before anything is allocated for the pixels, the header is checked (one
// 16-bit unsigned sample a pixel, top-left origin, a codec this libtiff has),
// every strip or tile must lie inside the file, and the compressed bytes must
// be able to hold the declared size, so a few hundred bytes cannot ask for
// gigabytes.

#include <tiffio.h>

#include <algorithm>
#include <array>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "depth_frame.hpp"
#include "input_file.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/depth_io.hpp"

namespace nde5d::io {
namespace {

namespace fs = std::filesystem;

/// Larger frames are refused: 2^28 pixels is 512 MiB of depth.
constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 28;
/// libtiff's largest single allocation for one file.
constexpr tmsize_t kMaxSingleAlloc = tmsize_t{1} << 30;

// ---------------------------------------------------------------------------
// The file in memory, as libtiff's client I/O.

struct MemoryFile {
  const unsigned char* data = nullptr;
  std::uint64_t size = 0;
  std::uint64_t pos = 0;
};

tmsize_t memory_read(thandle_t handle, void* buf, tmsize_t n) {
  auto* f = static_cast<MemoryFile*>(handle);
  if (n <= 0 || f->pos >= f->size) return 0;
  const std::uint64_t count =
      std::min<std::uint64_t>(static_cast<std::uint64_t>(n), f->size - f->pos);
  std::memcpy(buf, f->data + f->pos, count);
  f->pos += count;
  return static_cast<tmsize_t>(count);
}

tmsize_t memory_write(thandle_t /*handle*/, void* /*buf*/, tmsize_t /*n*/) { return -1; }

toff_t memory_seek(thandle_t handle, toff_t offset, int whence) {
  auto* f = static_cast<MemoryFile*>(handle);
  if (whence == SEEK_SET) {
    f->pos = offset;  // past the end is allowed; reads there return nothing
    return f->pos;
  }
  if (whence != SEEK_CUR && whence != SEEK_END) return static_cast<toff_t>(-1);
  // A relative offset is a signed number passed as toff_t.
  const auto delta = static_cast<std::int64_t>(offset);
  const std::uint64_t base = whence == SEEK_CUR ? f->pos : f->size;
  if (delta < 0 && static_cast<std::uint64_t>(-(delta + 1)) + 1 > base)
    return static_cast<toff_t>(-1);
  f->pos = base + static_cast<std::uint64_t>(delta);  // modular: adds a negative delta
  return f->pos;
}

int memory_close(thandle_t /*handle*/) { return 0; }

toff_t memory_size(thandle_t handle) { return static_cast<MemoryFile*>(handle)->size; }

int memory_map(thandle_t /*handle*/, void** /*base*/, toff_t* /*size*/) { return 0; }

void memory_unmap(thandle_t /*handle*/, void* /*base*/, toff_t /*size*/) {}

// ---------------------------------------------------------------------------
// libtiff's messages for one file.

struct Messages {
  std::string file;  ///< libtiff names it in many messages; the FileError already does
  std::string first_error;
};

int on_error(TIFF* /*tif*/, void* user_data, const char* module, const char* fmt, va_list ap) {
  auto* messages = static_cast<Messages*>(user_data);
  if (!messages->first_error.empty()) return 1;
  std::array<char, 512> buffer{};
  std::vsnprintf(buffer.data(), buffer.size(), fmt, ap);
  std::string text = buffer.data();
  const std::string named = messages->file + ": ";
  for (size_t at = text.find(named); at != std::string::npos; at = text.find(named, at))
    text.erase(at, named.size());
  if (module && *module && messages->file != module) text = std::string(module) + ": " + text;
  messages->first_error = text;
  return 1;  // handled: libtiff's global handlers are not called
}

int on_warning(TIFF* /*tif*/, void* /*user_data*/, const char* /*module*/, const char* /*fmt*/,
               va_list /*ap*/) {
  return 1;  // dropped
}

struct TiffCloser {
  void operator()(TIFF* tif) const { TIFFClose(tif); }
};
struct OptionsFreer {
  void operator()(TIFFOpenOptions* opts) const { TIFFOpenOptionsFree(opts); }
};

std::string photometric_name(std::uint16_t photometric) {
  switch (photometric) {
    case PHOTOMETRIC_MINISWHITE:
      return "greyscale (min-is-white)";
    case PHOTOMETRIC_MINISBLACK:
      return "greyscale";
    case PHOTOMETRIC_RGB:
      return "RGB";
    case PHOTOMETRIC_PALETTE:
      return "palette (indexed-colour)";
    case PHOTOMETRIC_MASK:
      return "transparency mask";
    case PHOTOMETRIC_SEPARATED:
      return "CMYK (separated)";
    case PHOTOMETRIC_YCBCR:
      return "YCbCr";
    case PHOTOMETRIC_CIELAB:
      return "CIE L*a*b*";
    default:
      return "photometric " + std::to_string(photometric);
  }
}

std::string sample_format_name(std::uint16_t format) {
  switch (format) {
    case SAMPLEFORMAT_UINT:
      return "unsigned";
    case SAMPLEFORMAT_INT:
      return "signed";
    case SAMPLEFORMAT_IEEEFP:
      return "floating-point";
    case SAMPLEFORMAT_VOID:
      return "untyped";
    default:
      return "complex";
  }
}

/// How many times larger than its compressed bytes a strip can decode, with
/// slack; 0 for a codec without a small bound (the pixel limit still holds).
std::uint64_t max_expansion(std::uint16_t compression) {
  switch (compression) {
    case COMPRESSION_NONE:
      return 1;
    case COMPRESSION_PACKBITS:
      return 64;  // 2 bytes repeat one byte 128 times
    case COMPRESSION_ADOBE_DEFLATE:
    case COMPRESSION_DEFLATE:
      return 1100;  // deflate: at most 1032:1
    case COMPRESSION_LZW:
      return 2100;  // 4096 codes of 9-12 bits decode to at most 4096 * 4097 / 2 bytes
    default:
      return 0;
  }
}

constexpr const char* kWanted = "a depth frame is 16-bit unsigned single-channel";

}  // namespace

bool starts_like_tiff(const std::vector<unsigned char>& bytes) {
  // Classic TIFF (42) and BigTIFF (43), little- and big-endian.
  static constexpr std::array<std::array<unsigned char, 4>, 4> kSignatures = {
      {{'I', 'I', 42, 0}, {'I', 'I', 43, 0}, {'M', 'M', 0, 42}, {'M', 'M', 0, 43}}};
  const size_t n = std::min<size_t>(bytes.size(), 4);
  return n > 0 && std::any_of(kSignatures.begin(), kSignatures.end(), [&](const auto& sig) {
           return std::equal(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n),
                             sig.begin());
         });
}

DepthImage decode_depth_tiff(const std::string& file, const std::vector<unsigned char>& bytes,
                             double depth_scale) {
  if (bytes.empty()) throw FileError(file, "file is empty (0 bytes)");
  if (!starts_like_tiff(bytes)) throw FileError(file, "not a TIFF file (bad signature)");
  if (bytes.size() < 8)
    throw FileError(file,
                    "truncated TIFF (" + std::to_string(bytes.size()) + " bytes, header cut off)");

  Messages messages{file, {}};
  const std::unique_ptr<TIFFOpenOptions, OptionsFreer> opts(TIFFOpenOptionsAlloc());
  if (!opts) throw std::bad_alloc();
  TIFFOpenOptionsSetErrorHandlerExtR(opts.get(), on_error, &messages);
  TIFFOpenOptionsSetWarningHandlerExtR(opts.get(), on_warning, nullptr);
  TIFFOpenOptionsSetMaxSingleMemAlloc(opts.get(), kMaxSingleAlloc);
  MemoryFile memory{bytes.data(), bytes.size(), 0};
  // "m": no memory mapping (the client I/O has none).
  const std::unique_ptr<TIFF, TiffCloser> tif(
      TIFFClientOpenExt(file.c_str(), "rm", &memory, memory_read, memory_write, memory_seek,
                        memory_close, memory_size, memory_map, memory_unmap, opts.get()));
  const auto libtiff_says = [&] {
    return messages.first_error.empty() ? std::string("libtiff gave no reason")
                                        : messages.first_error;
  };
  if (!tif) throw FileError(file, "corrupt or truncated TIFF: " + libtiff_says());

  std::uint32_t width = 0, height = 0;
  std::uint16_t bits = 0, samples = 0, format = 0, photometric = 0, compression = 0,
                orientation = 0;
  TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &width);
  TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &height);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &samples);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_COMPRESSION, &compression);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_ORIENTATION, &orientation);
  const bool has_photometric = TIFFGetField(tif.get(), TIFFTAG_PHOTOMETRIC, &photometric) == 1;

  if (samples != 1)
    throw FileError(file, "has " + std::to_string(samples) + " samples per pixel" +
                              (has_photometric ? " (" + photometric_name(photometric) + ")" : "") +
                              "; " + kWanted);
  if (bits != 16 || format != SAMPLEFORMAT_UINT)
    throw FileError(file, "holds " + std::to_string(bits) + "-bit " + sample_format_name(format) +
                              " samples; " + kWanted);
  if (has_photometric && photometric != PHOTOMETRIC_MINISBLACK)
    throw FileError(file, "is a " + photometric_name(photometric) + " TIFF; " + kWanted +
                              " (photometric min-is-black)");
  if (width == 0 || height == 0)
    throw FileError(file, "has zero size (" + std::to_string(width) + "x" + std::to_string(height) +
                              " pixels)");
  const std::uint64_t pixels = std::uint64_t{width} * height;
  if (pixels > kMaxPixels)
    throw FileError(file, "TIFF of " + std::to_string(width) + "x" + std::to_string(height) +
                              " pixels is too large for a depth frame");
  if (orientation != ORIENTATION_TOPLEFT)
    throw FileError(file, "has orientation " + std::to_string(orientation) +
                              "; only top-left (1), the usual row order, is read");
  if (!TIFFIsCODECConfigured(compression))
    throw FileError(file, "uses compression " + std::to_string(compression) +
                              ", which this libtiff cannot decode");
  if (!TIFFLastDirectory(tif.get()))
    throw FileError(file, "holds more than one image (a multi-page TIFF); a depth frame is one");

  // Every strip or tile inside the file, and enough of them for the size.
  const bool tiled = TIFFIsTiled(tif.get()) != 0;
  const char* const piece = tiled ? "tile" : "strip";
  const std::uint32_t pieces = tiled ? TIFFNumberOfTiles(tif.get()) : TIFFNumberOfStrips(tif.get());
  if (pieces == 0) throw FileError(file, "corrupt TIFF: no image data (no strips or tiles)");
  std::uint64_t stored = 0;
  for (std::uint32_t k = 0; k < pieces; ++k) {
    int err = 0;
    const std::uint64_t offset = TIFFGetStrileOffsetWithErr(tif.get(), k, &err);
    const std::uint64_t count = err ? 0 : TIFFGetStrileByteCountWithErr(tif.get(), k, &err);
    if (err) throw FileError(file, "corrupt TIFF: " + libtiff_says());
    if (offset > bytes.size() || count > bytes.size() - offset)
      throw FileError(file, "truncated TIFF: " + std::string(piece) + " " + std::to_string(k) +
                                " (bytes " + std::to_string(offset) + " to " +
                                std::to_string(offset + count) + ") lies past the end of the " +
                                std::to_string(bytes.size()) + "-byte file");
    stored += count;
  }
  const std::uint64_t decoded =
      tiled ? std::uint64_t{pieces} * TIFFTileSize64(tif.get()) : 2 * pixels;
  if (const std::uint64_t ratio = max_expansion(compression);
      ratio != 0 && decoded > stored * ratio + 1024)
    throw FileError(file, "truncated or corrupt TIFF: " + std::to_string(stored) + " bytes of " +
                              std::string(piece) + " data cannot hold " + std::to_string(width) +
                              "x" + std::to_string(height) + " pixels");

  if (!messages.first_error.empty()) throw FileError(file, "corrupt TIFF: " + messages.first_error);

  DepthImage out;
  out.width = static_cast<int>(width);
  out.height = static_cast<int>(height);
  out.depth_scale = depth_scale;
  out.data.resize(pixels);
  // libtiff returns 16-bit samples in host byte order, predictor undone.
  const auto read_failed = [&](std::uint32_t k) {
    return FileError(file, "truncated or corrupt TIFF: " + std::string(piece) + " " +
                               std::to_string(k) + ": " + libtiff_says());
  };
  if (!tiled) {
    std::uint32_t rows_per_strip = 0;
    TIFFGetFieldDefaulted(tif.get(), TIFFTAG_ROWSPERSTRIP, &rows_per_strip);
    rows_per_strip = std::clamp<std::uint32_t>(rows_per_strip, 1, height);
    const std::uint64_t strips_needed =
        (std::uint64_t{height} + rows_per_strip - 1) / rows_per_strip;
    if (pieces < strips_needed)
      throw FileError(file, "corrupt TIFF: " + std::to_string(pieces) + " strips of " +
                                std::to_string(rows_per_strip) + " rows cannot hold " +
                                std::to_string(height) + " rows");
    for (std::uint32_t s = 0; s < strips_needed; ++s) {
      const std::uint32_t row = s * rows_per_strip;
      const std::uint32_t rows = std::min(rows_per_strip, height - row);
      const auto want = static_cast<tmsize_t>(std::uint64_t{rows} * width * 2);
      if (TIFFReadEncodedStrip(tif.get(), s, &out.data[std::size_t{row} * width], want) != want)
        throw read_failed(s);
    }
  } else {
    std::uint32_t tile_w = 0, tile_h = 0;
    TIFFGetField(tif.get(), TIFFTAG_TILEWIDTH, &tile_w);
    TIFFGetField(tif.get(), TIFFTAG_TILELENGTH, &tile_h);
    const std::uint64_t tile_bytes = TIFFTileSize64(tif.get());
    // A tile may overhang the image, but not by much (at most 1024 x 1024 for a small one).
    const std::uint64_t tile_pixels = std::uint64_t{tile_w} * tile_h;
    if (tile_w == 0 || tile_h == 0 || tile_bytes != 2 * tile_pixels ||
        tile_pixels > std::max<std::uint64_t>(pixels, std::uint64_t{1} << 20))
      throw FileError(file, "corrupt TIFF: tiles of " + std::to_string(tile_w) + "x" +
                                std::to_string(tile_h) + " pixels for a " + std::to_string(width) +
                                "x" + std::to_string(height) + " image");
    std::vector<std::uint16_t> tile(std::size_t{tile_w} * tile_h);
    for (std::uint32_t y = 0; y < height; y += tile_h)
      for (std::uint32_t x = 0; x < width; x += tile_w) {
        const std::uint32_t t = TIFFComputeTile(tif.get(), x, y, 0, 0);
        const auto want = static_cast<tmsize_t>(tile_bytes);
        if (t >= pieces || TIFFReadEncodedTile(tif.get(), t, tile.data(), want) != want)
          throw read_failed(t);
        const std::uint32_t cols = std::min(tile_w, width - x);
        const std::uint32_t rows = std::min(tile_h, height - y);
        for (std::uint32_t r = 0; r < rows; ++r)
          std::copy_n(&tile[std::size_t{r} * tile_w], cols,
                      &out.data[(std::size_t{y} + r) * width + x]);
      }
  }
  if (!messages.first_error.empty()) throw FileError(file, "corrupt TIFF: " + messages.first_error);
  return out;
}

DepthImage read_depth_tiff(const fs::path& path, double depth_scale) {
  check_depth_scale(depth_scale);
  const std::string file = path.string();
  try {
    return decode_depth_tiff(file, read_input_bytes(path), depth_scale);
  } catch (const std::bad_alloc&) {
    throw FileError(file, "out of memory while reading the image");
  }
}

}  // namespace nde5d::io
