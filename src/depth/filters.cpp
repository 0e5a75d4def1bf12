// The RealSense post-processing chain, re-implemented from librealsense src/proc/
// (docs/architecture.md, "RealSense filter chain"). Each filter copies its input once and works in
// place on the copy, as librealsense does; nothing allocates inside a per-pixel loop.
//
// Where librealsense has a quirk we either reproduce it (said so at the spot) or
// deliberately do not, because reproducing it would break the contract of
// filters.hpp ("0 stays 0, nothing outside the input's range"):
//  - spatial, Z16 path: librealsense's top->bottom pass skips the validity check
//    and can blend values below delta into holes; we check validity in every pass.
//  - spatial, Z16 path: librealsense tests the edge against the *filtered*
//    neighbour and uses `<= delta` there; we use the raw neighbour and `< delta`
//    in both paths, as its float path does.
//  - hole fill modes 1/2 read a uint16 pixel through an `int*` (so in Z16 a hole
//    with a non-zero right neighbour is never filled, and the last pixel reads out
//    of bounds); we test the uint16 pixel itself.
//  - the disparity-path inertial fill's right->left pass starts one pixel too far
//    right (it copies the next row's first pixel into the last column); ours runs
//    from column W-2 down to 0, copying the right neighbour.
//  - blends are clamped to [min, max] of their two operands, so float rounding
//    can never push a value (by one ulp) outside the input's range.

#include "nde5d/depth/filters.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include "nde5d/core/error.hpp"

namespace nde5d::depth {
namespace {

// ---- validation ------------------------------------------------------------------

template <typename Image>
void check_image(const Image& in, const char* what) {
  if (in.width < 0 || in.height < 0 ||
      in.data.size() != static_cast<size_t>(in.width) * static_cast<size_t>(in.height)) {
    throw InputError(std::string(what) + ": data has " + std::to_string(in.data.size()) +
                     " pixels, expected width*height = " + std::to_string(in.width) + "*" +
                     std::to_string(in.height));
  }
}

void check_depth_scale(double depth_scale) {
  if (!(depth_scale > 0.0) || !std::isfinite(depth_scale)) {
    throw InputError("depth image: depth_scale must be finite and > 0, got " +
                     std::to_string(depth_scale));
  }
}

/// Inclusive range check that also rejects NaN.
void check_range(double value, double lo, double hi, const char* option) {
  if (!(value >= lo && value <= hi)) {
    throw OptionError(option, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                  "], got " + std::to_string(value));
  }
}

void check_range(int value, int lo, int hi, const char* option) {
  if (value < lo || value > hi) {
    throw OptionError(option, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                  "], got " + std::to_string(value));
  }
}

void check_disparity_options(const DisparityOptions& options) {
  if (!(options.baseline_m > 0.0) || !std::isfinite(options.baseline_m)) {
    throw OptionError("depth.disparity.baseline_m",
                      "must be finite and > 0, got " + std::to_string(options.baseline_m));
  }
  if (!(options.fx_px > 0.0) || !std::isfinite(options.fx_px)) {
    throw OptionError("depth.disparity.fx_px",
                      "must be finite and > 0, got " + std::to_string(options.fx_px));
  }
}

void check_spatial_options(const SpatialOptions& options) {
  check_range(options.alpha, 0.25, 1.0, "depth.spatial.alpha");
  check_range(options.delta, 1.0, 50.0, "depth.spatial.delta");
  check_range(options.iterations, 1, 5, "depth.spatial.iterations");
  check_range(options.hole_fill, 0, 5, "depth.spatial.hole_fill");
}

// ---- pixel helpers ---------------------------------------------------------------

/// librealsense's float validity test: the bit pattern as int is > 0, i.e. a
/// positive float (NaN with the sign bit clear counts, -0 and negatives do not).
inline bool is_valid(float v) { return std::bit_cast<std::int32_t>(v) > 0; }
inline bool is_valid(std::uint16_t v) { return v != 0; }

/// alpha * x + (1 - alpha) * state in float, as librealsense computes it, then
/// clamped to the operands' range and (for uint16) rounded by +0.5.
inline float blend(float x, float state, float alpha, float one_minus_alpha) {
  const float f = x * alpha + state * one_minus_alpha;
  return std::clamp(f, std::min(x, state), std::max(x, state));
}
inline std::uint16_t blend(std::uint16_t x, std::uint16_t state, float alpha,
                           float one_minus_alpha) {
  const float xf = static_cast<float>(x);
  const float sf = static_cast<float>(state);
  const float f = std::clamp(xf * alpha + sf * one_minus_alpha, std::min(xf, sf), std::max(xf, sf));
  // NOLINTNEXTLINE(bugprone-incorrect-roundings): f >= 0; bit-exact with librealsense
  return static_cast<std::uint16_t>(f + 0.5f);
}

inline size_t pixel_count(int width, int height) {
  return static_cast<size_t>(width) * static_cast<size_t>(height);
}

inline int pad4(int n) { return (n + 3) / 4 * 4; }

// ---- decimation --------------------------------------------------------------------

/// Lower-middle element of v[0..n): for even n the smaller of the two middles,
/// as librealsense's sorting networks pick it (n = 2 gives the minimum).
std::uint16_t lower_median(std::array<std::uint16_t, 9>& v, int n) {
  for (int i = 1; i < n; ++i) {  // insertion sort, n <= 9
    auto j = static_cast<size_t>(i);
    const std::uint16_t key = v[j];
    while (j > 0 && v[j - 1] > key) {
      v[j] = v[j - 1];
      --j;
    }
    v[j] = key;
  }
  return v[static_cast<size_t>((n - 1) / 2)];
}

// ---- spatial -----------------------------------------------------------------------

/// One recursive pass along a scan line of n samples p[0], p[step], ...
/// Blends a sample with the running state only when it and the previous raw
/// sample are both valid and differ by less than delta; an invalid sample
/// breaks the chain. With fill_radius > 0 (the Z16 path's inline hole fill) a
/// hole after a valid output takes that output's value, at most
/// fill_radius - 1 consecutive times.
template <typename T>
void smooth_line(T* p, std::ptrdiff_t step, int n, float alpha, float delta, int fill_radius) {
  if (n < 2) return;
  const float one_minus_alpha = 1.0f - alpha;
  T prev = p[0];   // previous raw sample (a filled sample counts as raw)
  T state = p[0];  // previous output sample
  int fill = 0;
  for (int j = 1; j < n; ++j) {
    T& slot = p[static_cast<std::ptrdiff_t>(j) * step];
    const T x = slot;
    if (is_valid(x)) {
      fill = 0;
      const float diff = static_cast<float>(prev) - static_cast<float>(x);
      if (is_valid(prev) && diff < delta && diff > -delta) {
        state = blend(x, state, alpha, one_minus_alpha);
        slot = state;
      } else {
        state = x;
      }
      prev = x;
    } else if (fill_radius > 0 && is_valid(state) && ++fill < fill_radius) {
      slot = state;  // state is still the previous output: copy it forward
      prev = state;
    } else {
      prev = x;
      state = x;
    }
  }
}

template <typename T>
void spatial_in_place(T* data, int width, int height, const SpatialOptions& options,
                      int inline_fill_radius) {
  const auto alpha = static_cast<float>(options.alpha);
  const auto delta = static_cast<float>(options.delta);
  const auto w = static_cast<std::ptrdiff_t>(width);
  for (int it = 0; it < options.iterations; ++it) {
    for (int v = 0; v < height; ++v) {
      T* row = data + static_cast<std::ptrdiff_t>(v) * w;
      smooth_line(row, 1, width, alpha, delta, inline_fill_radius);                 // left->right
      smooth_line(row + (width - 1), -1, width, alpha, delta, inline_fill_radius);  // right->left
    }
    for (int u = 0; u < width; ++u) {
      smooth_line(data + u, w, height, alpha, delta, 0);                      // top->bottom
      smooth_line(data + (height - 1) * w + u, -w, height, alpha, delta, 0);  // bottom->top
    }
  }
}

int spatial_fill_radius(int mode) { return mode == 0 ? 0 : (mode == 5 ? 255 : 1 << mode); }

/// librealsense's intertial_holes_fill for the float path: per row, left->right
/// copies the left neighbour into holes, right->left the right neighbour, each
/// at most radius - 1 consecutive pixels. "Empty" is a zero bit pattern.
void inertial_fill(float* data, int width, int height, int radius) {
  for (int v = 0; v < height; ++v) {
    float* row = data + static_cast<std::ptrdiff_t>(v) * width;
    int fill = 0;
    for (int u = 1; u < width; ++u) {
      if (std::bit_cast<std::int32_t>(row[u]) == 0) {
        if (++fill < radius) row[u] = row[u - 1];
      } else {
        fill = 0;
      }
    }
    fill = 0;
    for (int u = width - 2; u >= 0; --u) {
      if (std::bit_cast<std::int32_t>(row[u]) == 0) {
        if (++fill < radius) row[u] = row[u + 1];
      } else {
        fill = 0;
      }
    }
  }
}

// ---- temporal ----------------------------------------------------------------------

struct PersistenceRule {
  int frames;     ///< look at the last `frames` frames (before the current one)
  int min_valid;  ///< credible if valid in at least this many of them
};

/// docs/architecture.md, "Temporal filter persistence" / librealsense recalc_persistence_map: mode
/// -> "valid in N of the last M frames". Mode 0 never fills; mode 8 always fills.
constexpr std::array<PersistenceRule, 9> kPersistence{{
    {0, 1},  // 0 off (never credible)
    {8, 8},  // 1 valid in 8/8
    {3, 2},  // 2 valid in 2 of last 3
    {4, 2},  // 3 valid in 2 of last 4
    {8, 2},  // 4 valid in 2/8
    {2, 1},  // 5 valid in 1 of last 2
    {5, 1},  // 6 valid in 1 of last 5
    {8, 1},  // 7 valid in 1/8
    {8, 0},  // 8 always
}};

}  // namespace

// ---- decimation ----------------------------------------------------------------------

DepthImage decimate(const DepthImage& in, const DecimationOptions& options) {
  check_range(options.magnitude, 1, 8, "depth.decimation.magnitude");
  check_image(in, "depth image");
  const int k = options.magnitude;
  const int real_w = in.width / k;
  const int real_h = in.height / k;

  DepthImage out;
  out.width = pad4(real_w);
  out.height = pad4(real_h);
  out.depth_scale = in.depth_scale;
  out.data.assign(pixel_count(out.width, out.height), 0);

  std::array<std::uint16_t, 9> block{};
  for (int y = 0; y < real_h; ++y) {
    for (int x = 0; x < real_w; ++x) {
      int n = 0;
      std::uint64_t sum = 0;
      for (int dy = 0; dy < k; ++dy) {
        const std::uint16_t* src =
            in.data.data() + pixel_count(in.width, y * k + dy) + static_cast<size_t>(x * k);
        for (int dx = 0; dx < k; ++dx) {
          const std::uint16_t z = src[dx];
          if (z == 0) continue;
          if (k <= 3) {
            block[static_cast<size_t>(n)] = z;
          } else {
            sum += z;
          }
          ++n;
        }
      }
      if (n == 0) continue;
      out.data[pixel_count(out.width, y) + static_cast<size_t>(x)] =
          k <= 3 ? lower_median(block, n)
                 : static_cast<std::uint16_t>(sum / static_cast<std::uint64_t>(n));
    }
  }
  return out;
}

CameraIntrinsics decimate(const CameraIntrinsics& in, const DecimationOptions& options) {
  check_range(options.magnitude, 1, 8, "depth.decimation.magnitude");
  const int k = options.magnitude;
  if (in.width < 0 || in.height < 0) {
    throw InputError("camera intrinsics: negative size " + std::to_string(in.width) + "x" +
                     std::to_string(in.height));
  }
  CameraIntrinsics out;
  out.width = pad4(in.width / k);
  out.height = pad4(in.height / k);
  // librealsense divides the principal point too (no half-pixel correction).
  out.fx = in.fx / k;
  out.fy = in.fy / k;
  out.cx = in.cx / k;
  out.cy = in.cy / k;
  return out;
}

// ---- threshold -----------------------------------------------------------------------

DepthImage threshold(const DepthImage& in, const ThresholdOptions& options) {
  if (!(options.min_m >= 0.0) || !std::isfinite(options.min_m)) {
    throw OptionError("depth.threshold.min_m",
                      "must be finite and >= 0, got " + std::to_string(options.min_m));
  }
  if (!(options.max_m >= 0.0) || !std::isfinite(options.max_m)) {
    throw OptionError("depth.threshold.max_m",
                      "must be finite and >= 0, got " + std::to_string(options.max_m));
  }
  if (options.min_m > options.max_m) {
    throw OptionError("depth.threshold.min_m", "must not exceed depth.threshold.max_m (" +
                                                   std::to_string(options.min_m) + " > " +
                                                   std::to_string(options.max_m) + ")");
  }
  check_image(in, "depth image");
  check_depth_scale(in.depth_scale);

  // Turn the metric bounds into raw bounds once, using the exact per-pixel
  // predicate raw / depth_scale in [min, max] so both ends stay inclusive.
  const double scale = in.depth_scale;
  const auto keep = [&](double raw) {
    const double m = raw / scale;
    return m >= options.min_m && m <= options.max_m;
  };
  constexpr double kMaxRaw = std::numeric_limits<std::uint16_t>::max();
  double lo = std::clamp(std::ceil(options.min_m * scale), 1.0, kMaxRaw + 1.0);
  while (lo > 1.0 && (lo - 1.0) / scale >= options.min_m) lo -= 1.0;
  while (lo <= kMaxRaw && lo / scale < options.min_m) lo += 1.0;
  double hi = std::clamp(std::floor(options.max_m * scale), 0.0, kMaxRaw);
  while (hi < kMaxRaw && (hi + 1.0) / scale <= options.max_m) hi += 1.0;
  while (hi >= 1.0 && hi / scale > options.max_m) hi -= 1.0;
  const bool any = lo <= hi && keep(lo);

  DepthImage out = in;
  const auto lo_raw = static_cast<std::uint32_t>(std::min(lo, kMaxRaw));
  const auto hi_raw = static_cast<std::uint32_t>(std::max(hi, 0.0));
  for (std::uint16_t& z : out.data) {
    if (!any || z < lo_raw || z > hi_raw) z = 0;
  }
  return out;
}

// ---- disparity -----------------------------------------------------------------------

DisparityImage depth_to_disparity(const DepthImage& in, const DisparityOptions& options) {
  check_disparity_options(options);
  check_image(in, "depth image");
  check_depth_scale(in.depth_scale);
  // depth_unit_m = 1 / depth_scale, so K = B * fx * 32 / depth_unit = B * fx * 32 * scale.
  const double k = options.baseline_m * options.fx_px * 32.0 * in.depth_scale;
  DisparityImage out;
  out.width = in.width;
  out.height = in.height;
  out.data.resize(in.data.size());
  for (size_t i = 0; i < in.data.size(); ++i) {
    const std::uint16_t z = in.data[i];
    out.data[i] = z == 0 ? 0.0f : static_cast<float>(k / static_cast<double>(z));
  }
  return out;
}

DepthImage disparity_to_depth(const DisparityImage& in, const DisparityOptions& options,
                              double depth_scale) {
  check_disparity_options(options);
  check_image(in, "disparity image");
  check_depth_scale(depth_scale);
  const double k = options.baseline_m * options.fx_px * 32.0 * depth_scale;
  constexpr double kMaxRaw = std::numeric_limits<std::uint16_t>::max();
  DepthImage out;
  out.width = in.width;
  out.height = in.height;
  out.depth_scale = depth_scale;
  out.data.resize(in.data.size());
  for (size_t i = 0; i < in.data.size(); ++i) {
    const float d = in.data[i];
    // Invalid (<= 0, -0, NaN, inf) or a depth beyond uint16: no data rather
    // than a wrapped or saturated value.
    std::uint16_t z = 0;
    if (is_valid(d) && std::isfinite(d)) {
      const double zf = k / static_cast<double>(d) + 0.5;
      if (zf < kMaxRaw + 1.0) z = static_cast<std::uint16_t>(zf);
    }
    out.data[i] = z;
  }
  return out;
}

// ---- spatial -------------------------------------------------------------------------

DisparityImage spatial(const DisparityImage& in, const SpatialOptions& options) {
  check_spatial_options(options);
  check_image(in, "disparity image");
  DisparityImage out = in;
  if (out.data.empty()) return out;
  spatial_in_place(out.data.data(), out.width, out.height, options, 0);
  // The float path fills holes in one extra pass after all iterations.
  if (options.hole_fill != 0) {
    inertial_fill(out.data.data(), out.width, out.height, spatial_fill_radius(options.hole_fill));
  }
  return out;
}

DepthImage spatial(const DepthImage& in, const SpatialOptions& options) {
  check_spatial_options(options);
  check_image(in, "depth image");
  DepthImage out = in;
  if (out.data.empty()) return out;
  // The Z16 path fills inline during every horizontal pass (as librealsense
  // does), so with several iterations a hole can close wider than radius - 1.
  spatial_in_place(out.data.data(), out.width, out.height, options,
                   spatial_fill_radius(options.hole_fill));
  return out;
}

// ---- temporal ------------------------------------------------------------------------

TemporalFilter::TemporalFilter(const TemporalOptions& options) : options_(options) {
  check_range(options.alpha, 0.0, 1.0, "depth.temporal.alpha");
  check_range(options.delta, 1.0, 100.0, "depth.temporal.delta");
  check_range(options.persistence, 0, 8, "depth.temporal.persistence");
}

DisparityImage TemporalFilter::apply(const DisparityImage& in) {
  check_image(in, "disparity image");
  if (in.width != width_ || in.height != height_ || last_.size() != in.data.size()) {
    // A new frame size is a new stream profile: forget the history.
    width_ = in.width;
    height_ = in.height;
    last_.assign(in.data.size(), 0.0f);
    history_.assign(in.data.size(), 0);
    phase_ = 0;
  }

  // Credibility of each 8-bit history at this phase. Bit b of the history is
  // the frame whose phase was b; before this frame updates it, bit (phase - i)
  // mod 8 holds frame t - i for i = 1..8. "Valid in N of the last M" counts the
  // bits for t-1 .. t-M (the current frame is the invalid one being filled).
  const PersistenceRule rule = kPersistence[static_cast<size_t>(options_.persistence)];
  unsigned window = 0;
  for (int i = 1; i <= rule.frames; ++i)
    window |= 1u << static_cast<unsigned>((phase_ - i + 8) % 8);
  std::array<bool, 256> credible{};
  for (unsigned h = 0; h < 256; ++h) {
    credible[h] = options_.persistence != 0 && std::popcount(h & window) >= rule.min_valid;
  }

  const auto mask = static_cast<std::uint8_t>(1u << static_cast<unsigned>(phase_));
  const auto alpha = static_cast<float>(options_.alpha);
  const float one_minus_alpha = 1.0f - alpha;
  const auto delta = static_cast<float>(options_.delta);

  DisparityImage out = in;
  for (size_t i = 0; i < out.data.size(); ++i) {
    const float cur = out.data[i];
    const float prev = last_[i];
    if (is_valid(cur)) {
      if (is_valid(prev) && std::fabs(cur - prev) < delta) {
        const float f = blend(cur, prev, alpha, one_minus_alpha);
        out.data[i] = f;
        last_[i] = f;
        history_[i] = static_cast<std::uint8_t>(history_[i] | mask);
      } else {  // no previous value, or an edge or motion: pass through and restart the history
        last_[i] = cur;
        history_[i] = mask;
      }
    } else {
      if (is_valid(prev) && credible[history_[i]]) out.data[i] = prev;
      history_[i] = static_cast<std::uint8_t>(history_[i] & ~mask);
    }
  }
  phase_ = (phase_ + 1) % 8;
  return out;
}

// ---- hole filling --------------------------------------------------------------------

DepthImage hole_fill(const DepthImage& in, HoleFill mode) {
  const int mode_int = static_cast<int>(mode);
  check_range(mode_int, 0, 2, "depth.hole_fill.mode");
  check_image(in, "depth image");
  DepthImage out = in;
  const int w = out.width;
  const int h = out.height;
  std::uint16_t* d = out.data.data();

  if (mode == HoleFill::fill_from_left) {
    for (int v = 0; v < h; ++v) {
      std::uint16_t* row = d + pixel_count(w, v);
      for (int u = 1; u < w; ++u) {
        if (row[u] == 0) row[u] = row[u - 1];
      }
    }
    return out;
  }

  // Rows 1..H-2, columns 1..W-1; one raster pass in place, so up, up-left and
  // left are already-filled values while down-left and down are the input's.
  const auto ws = static_cast<std::ptrdiff_t>(w);
  for (int v = 1; v < h - 1; ++v) {
    std::uint16_t* row = d + pixel_count(w, v);
    for (int u = 1; u < w; ++u) {
      std::uint16_t* p = row + u;
      if (*p != 0) continue;
      const std::array<std::uint16_t, 4> others{p[-ws - 1], p[-1], p[ws - 1], p[ws]};
      std::uint16_t best = p[-ws];  // librealsense starts from the up neighbour
      if (mode == HoleFill::farthest_from_around) {
        for (std::uint16_t q : others) best = std::max(best, q);
      } else {
        // Quirk reproduced: the start value is the up neighbour even when it is
        // 0, and nothing non-zero is below 0, so a hole under a hole stays 0.
        for (std::uint16_t q : others) {
          if (q != 0 && q < best) best = q;
        }
      }
      *p = best;
    }
  }
  return out;
}

}  // namespace nde5d::depth
