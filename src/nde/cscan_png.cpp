// A C-scan drawn as a PNG with its axes in millimetres and a colour bar:
// an RGB raster, a 5 x 7 bitmap font for the numbers, and zlib for the
// PNG's deflate stream and CRCs.

#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "nde5d/core/error.hpp"
#include "nde5d/nde/formats.hpp"

namespace nde5d::nde {

namespace {

struct Raster {
  int width, height;
  std::vector<std::uint8_t> rgb;
  Raster(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 255) {}
  void set(int x, int y, const Rgb& c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    std::memcpy(&rgb[(static_cast<size_t>(y) * width + x) * 3], c.data(), 3);
  }
  void fill(int x0, int y0, int w, int h, const Rgb& c) {
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x) set(x, y, c);
  }
};

// 5 x 7 glyphs, one byte per row, bit 4 leftmost.
struct Glyph {
  char c;
  std::uint8_t rows[7];
};
constexpr Glyph kFont[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'.', {0, 0, 0, 0, 0, 0x0C, 0x0C}},
    {'-', {0, 0, 0, 0x1F, 0, 0, 0}},
    {'+', {0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0}},
    {'e', {0, 0, 0x0E, 0x11, 0x1F, 0x10, 0x0E}},
    {'m', {0, 0, 0x1A, 0x15, 0x15, 0x11, 0x11}},
    {'u', {0, 0, 0x11, 0x11, 0x11, 0x13, 0x0D}},
    {'v', {0, 0, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'n', {0, 0, 0x16, 0x19, 0x11, 0x11, 0x11}},
    {'a', {0, 0, 0x0E, 0x01, 0x0F, 0x11, 0x0F}},
    {' ', {0, 0, 0, 0, 0, 0, 0}},
};
constexpr int kScale = 2;  // font pixels per glyph pixel
constexpr int kCharW = 6 * kScale, kCharH = 7 * kScale;

void text(Raster& r, int x, int y, const std::string& s) {
  const Rgb ink = {0, 0, 0};
  for (char ch : s) {
    for (const Glyph& g : kFont) {
      if (g.c != ch) continue;
      for (int row = 0; row < 7; ++row)
        for (int col = 0; col < 5; ++col)
          if (g.rows[row] & (0x10 >> col))
            r.fill(x + col * kScale, y + row * kScale, kScale, kScale, ink);
    }
    x += kCharW;
  }
}

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// A tick step of 1, 2 or 5 times a power of ten giving about five ticks.
double tick_step(double span) {
  if (!(span > 0)) return 1.0;
  const double raw = span / 5;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string png_bytes(const Raster& r) {
  std::vector<std::uint8_t> raw;
  raw.reserve(static_cast<size_t>(r.height) * (r.width * 3 + 1));
  for (int y = 0; y < r.height; ++y) {
    raw.push_back(0);  // filter: none
    const auto* row = &r.rgb[static_cast<size_t>(y) * r.width * 3];
    raw.insert(raw.end(), row, row + static_cast<size_t>(r.width) * 3);
  }
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> z(size);
  if (compress2(z.data(), &size, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw InternalError("cscan_png: zlib failed");
  z.resize(size);
  std::string out = "\x89PNG\r\n\x1a\n";
  auto be32 = [&](std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out += static_cast<char>((v >> s) & 0xFF);
  };
  auto chunk = [&](const char* type, const std::vector<std::uint8_t>& data) {
    be32(static_cast<std::uint32_t>(data.size()));
    const size_t start = out.size();
    out.append(type, 4);
    out.append(reinterpret_cast<const char*>(data.data()), data.size());
    const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(out.data() + start),
                            static_cast<uInt>(out.size() - start));
    be32(static_cast<std::uint32_t>(crc));
  };
  std::vector<std::uint8_t> ihdr(13, 0);
  for (int k = 0; k < 4; ++k) {
    ihdr[static_cast<size_t>(k)] = static_cast<std::uint8_t>((r.width >> (24 - 8 * k)) & 0xFF);
    ihdr[4 + static_cast<size_t>(k)] = static_cast<std::uint8_t>((r.height >> (24 - 8 * k)) & 0xFF);
  }
  ihdr[8] = 8;  // bit depth
  ihdr[9] = 2;  // RGB
  chunk("IHDR", ihdr);
  chunk("IDAT", z);
  chunk("IEND", {});
  return out;
}

}  // namespace

std::string cscan_png(const CScan& c, const Normalization& n, const ValueRange& range) {
  // Cells drawn to scale (the same pixels per millimetre across and down),
  // the longer side about 600 pixels, each cell at least one pixel.
  const double span = std::max(c.cols * c.dv, c.rows * c.du);
  const double per_m = span > 0 ? 600.0 / span : 1.0;
  const int pu = std::max(1, static_cast<int>(std::lround(c.du * per_m)));
  const int pv = std::max(1, static_cast<int>(std::lround(c.dv * per_m)));
  const int plot_w = c.cols * pv, plot_h = c.rows * pu;
  const int left = 8 * kCharW, top = 2 * kCharH, bar_gap = 20, bar_w = 24;
  const int right = bar_gap + bar_w + 9 * kCharW, bottom = 4 * kCharH;
  const int bar_h = std::max(plot_h, 5 * kCharH);
  Raster r(left + plot_w + right, top + bar_h + bottom);
  for (int i = 0; i < c.rows; ++i)
    for (int j = 0; j < c.cols; ++j)
      r.fill(left + j * pv, top + i * pu, pv, pu,
             colour(n, range, c.cells[static_cast<size_t>(i) * c.cols + j]));
  // Axes: v across (along a row), u down (between rows), ticks in mm.
  const Rgb ink = {0, 0, 0};
  r.fill(left - 1, top, 1, plot_h + 1, ink);
  r.fill(left - 1, top + plot_h, plot_w + 1, 1, ink);
  const double v_lo = (c.v0 - c.dv / 2) * 1e3, v_hi = v_lo + c.cols * c.dv * 1e3;
  const double u_lo = (c.u0 - c.du / 2) * 1e3, u_hi = u_lo + c.rows * c.du * 1e3;
  const double sv = tick_step(v_hi - v_lo), su = tick_step(u_hi - u_lo);
  for (double t = std::ceil(v_lo / sv) * sv; t <= v_hi + 1e-9; t += sv) {
    const int x = left + static_cast<int>(std::lround((t - v_lo) / (v_hi - v_lo) * plot_w));
    r.fill(x, top + plot_h, 1, 6, ink);
    const std::string s = number(std::abs(t) < 1e-9 ? 0.0 : t);
    text(r, x - static_cast<int>(s.size()) * kCharW / 2, top + plot_h + 8, s);
  }
  text(r, left + plot_w / 2 - 2 * kCharW, top + plot_h + 12 + kCharH, "v mm");
  for (double t = std::ceil(u_lo / su) * su; t <= u_hi + 1e-9; t += su) {
    const int y = top + static_cast<int>(std::lround((t - u_lo) / (u_hi - u_lo) * plot_h));
    r.fill(left - 7, y, 6, 1, ink);
    const std::string s = number(std::abs(t) < 1e-9 ? 0.0 : t);
    text(r, left - 9 - static_cast<int>(s.size()) * kCharW, y - kCharH / 2, s);
  }
  text(r, 2, 2, "u mm");
  // The colour bar: high at the top.
  const int bar_x = left + plot_w + bar_gap;
  for (int y = 0; y < bar_h; ++y) {
    const double f = 1.0 - static_cast<double>(y) / (bar_h - 1);
    const double value =
        range.high > range.low ? range.low + f * (range.high - range.low) : range.low;
    r.fill(bar_x, top + y, bar_w, 1,
           colour(n, range.high > range.low ? range : ValueRange{0, 1},
                  range.high > range.low ? value : f));
  }
  text(r, bar_x + bar_w + 4, top, number(range.high));
  text(r, bar_x + bar_w + 4, top + bar_h - kCharH, number(range.low));
  return png_bytes(r);
}

}  // namespace nde5d::nde
