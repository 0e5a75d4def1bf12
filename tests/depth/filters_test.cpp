#include "nde5d/depth/filters.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "nde5d/core/error.hpp"

namespace nde5d::depth {
namespace {

// ---------------------------------------------------------------------------
// Fixtures built in code: seeded random frames with holes, planes, steps.

DepthImage random_depth(int w, int h, unsigned seed, std::uint16_t lo, std::uint16_t hi,
                        double hole_fraction) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> value(lo, hi);
  std::bernoulli_distribution hole(hole_fraction);
  DepthImage img;
  img.width = w;
  img.height = h;
  img.data.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  for (auto& z : img.data) z = hole(rng) ? 0 : static_cast<std::uint16_t>(value(rng));
  return img;
}

/// A smooth-ish frame (plane plus noise) with holes: values that a smoothing
/// filter actually blends, unlike white noise over a wide range.
DepthImage noisy_plane_depth(int w, int h, unsigned seed, double hole_fraction) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 5.0);
  std::bernoulli_distribution hole(hole_fraction);
  DepthImage img;
  img.width = w;
  img.height = h;
  img.data.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double z = 800.0 + 3.0 * u + 2.0 * v + noise(rng);
      img.at(u, v) = hole(rng) ? 0 : static_cast<std::uint16_t>(std::lround(z));
    }
  }
  return img;
}

DisparityImage to_float(const DepthImage& d) {
  DisparityImage out;
  out.width = d.width;
  out.height = d.height;
  out.data.assign(d.data.begin(), d.data.end());
  return out;
}

template <typename T>
std::pair<double, double> valid_range(const std::vector<T>& v) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (T x : v) {
    if (x > 0) {
      lo = std::min(lo, static_cast<double>(x));
      hi = std::max(hi, static_cast<double>(x));
    }
  }
  return {lo, hi};
}

double stddev(const std::vector<double>& v) {
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size()));
}

constexpr double kFx = 424.2;
constexpr double kBaseline = 0.05;

// ---------------------------------------------------------------------------
// CONTRACT: every filter keeps the frame size (decimation: its documented
// size), keeps 0 as 0 unless it is a hole-filling mode, and never produces a
// value outside [min, max] of its input's valid values.

struct DepthCase {
  std::string name;
  std::function<DepthImage(const DepthImage&)> run;
  bool fills_holes;
};

std::vector<DepthCase> depth_cases() {
  std::vector<DepthCase> cases;
  cases.push_back({"threshold",
                   [](const DepthImage& in) {
                     return threshold(in, {0.5, 1.2});
                   },
                   false});
  for (int fill : {0, 1, 3, 5}) {
    cases.push_back({"spatial_z16_fill" + std::to_string(fill),
                     [fill](const DepthImage& in) {
                       SpatialOptions o;
                       o.hole_fill = fill;
                       return spatial(in, o);
                     },
                     fill != 0});
  }
  cases.push_back({"spatial_z16_alpha_0.37_iter5",
                   [](const DepthImage& in) {
                     SpatialOptions o;
                     o.alpha = 0.37;
                     o.delta = 50;
                     o.iterations = 5;
                     return spatial(in, o);
                   },
                   false});
  cases.push_back({"hole_fill_left",
                   [](const DepthImage& in) { return hole_fill(in, HoleFill::fill_from_left); },
                   true});
  cases.push_back(
      {"hole_fill_farthest",
       [](const DepthImage& in) { return hole_fill(in, HoleFill::farthest_from_around); }, true});
  cases.push_back(
      {"hole_fill_nearest",
       [](const DepthImage& in) { return hole_fill(in, HoleFill::nearest_from_around); }, true});
  cases.push_back({"disparity_round_trip",
                   [](const DepthImage& in) {
                     const DisparityOptions o{kBaseline, kFx};
                     return disparity_to_depth(depth_to_disparity(in, o), o, in.depth_scale);
                   },
                   false});
  cases.push_back({"chain_disparity_spatial",
                   [](const DepthImage& in) {
                     const DisparityOptions o{kBaseline, kFx};
                     return disparity_to_depth(spatial(depth_to_disparity(in, o), SpatialOptions{}),
                                               o, in.depth_scale);
                   },
                   false});
  return cases;
}

std::vector<DepthImage> contract_frames() {
  std::vector<DepthImage> frames;
  unsigned seed = 1;
  for (auto [w, h] : {std::pair{64, 48}, std::pair{37, 23}, std::pair{1, 9}, std::pair{9, 1}}) {
    frames.push_back(random_depth(w, h, seed++, 300, 3000, 0.2));
    frames.push_back(noisy_plane_depth(w, h, seed++, 0.15));
    frames.push_back(random_depth(w, h, seed++, 900, 1000, 0.6));
  }
  return frames;
}

TEST(DepthFiltersContract, DepthDomainFiltersKeepSizeZerosAndRange) {
  for (const auto& c : depth_cases()) {
    for (const auto& in : contract_frames()) {
      SCOPED_TRACE(c.name + " " + std::to_string(in.width) + "x" + std::to_string(in.height));
      const DepthImage out = c.run(in);
      ASSERT_EQ(out.width, in.width);
      ASSERT_EQ(out.height, in.height);
      ASSERT_EQ(out.data.size(), in.data.size());
      EXPECT_EQ(out.depth_scale, in.depth_scale);
      // The round trip may move a value by one unit (its own test bounds that).
      const double slack = c.name == "disparity_round_trip" || c.name.rfind("chain", 0) == 0;
      const auto [lo, hi] = valid_range(in.data);
      for (size_t i = 0; i < out.data.size(); ++i) {
        if (in.data[i] == 0 && !c.fills_holes) {
          ASSERT_EQ(out.data[i], 0) << "pixel " << i;
        }
        if (out.data[i] != 0) {
          ASSERT_GE(out.data[i], lo - slack) << "pixel " << i;
          ASSERT_LE(out.data[i], hi + slack) << "pixel " << i;
        }
      }
    }
  }
}

TEST(DepthFiltersContract, ThresholdOutputIsSubsetOfInput) {
  for (const auto& in : contract_frames()) {
    const DepthImage out = threshold(in, {0.5, 1.2});
    for (size_t i = 0; i < in.data.size(); ++i) {
      ASSERT_TRUE(out.data[i] == 0 || out.data[i] == in.data[i]) << i;
    }
  }
}

TEST(DepthFiltersContract, DecimationHasDocumentedSizeAndStaysInBlockRange) {
  for (const auto& in : contract_frames()) {
    for (int k = 1; k <= 8; ++k) {
      SCOPED_TRACE("k=" + std::to_string(k) + " " + std::to_string(in.width) + "x" +
                   std::to_string(in.height));
      const DepthImage out = decimate(in, {k});
      const int rw = in.width / k;
      const int rh = in.height / k;
      ASSERT_EQ(out.width, (rw + 3) / 4 * 4);
      ASSERT_EQ(out.height, (rh + 3) / 4 * 4);
      ASSERT_EQ(out.data.size(), static_cast<size_t>(out.width) * out.height);
      for (int y = 0; y < out.height; ++y) {
        for (int x = 0; x < out.width; ++x) {
          const std::uint16_t z = out.at(x, y);
          if (x >= rw || y >= rh) {
            ASSERT_EQ(z, 0) << "padding " << x << "," << y;
            continue;
          }
          // The output is 0 exactly when the block has no valid pixel, and
          // otherwise lies within the block's valid range.
          std::uint16_t lo = std::numeric_limits<std::uint16_t>::max();
          std::uint16_t hi = 0;
          for (int dy = 0; dy < k; ++dy) {
            for (int dx = 0; dx < k; ++dx) {
              const std::uint16_t v = in.at(x * k + dx, y * k + dy);
              if (v == 0) continue;
              lo = std::min(lo, v);
              hi = std::max(hi, v);
            }
          }
          if (hi == 0) {
            ASSERT_EQ(z, 0);
          } else {
            ASSERT_GE(z, lo);
            ASSERT_LE(z, hi);
          }
        }
      }
    }
  }
}

TEST(DepthFiltersContract, DisparityDomainFiltersKeepSizeZerosAndRange) {
  struct DispCase {
    std::string name;
    SpatialOptions options;
  };
  std::vector<DispCase> cases = {{"default", {}},
                                 {"alpha_0.3_delta_50_iter_5", {0.3, 50, 5, 0}},
                                 {"fill_2", {0.5, 20, 2, 1}},
                                 {"fill_unlimited", {0.5, 20, 2, 5}}};
  const DisparityOptions dopt{kBaseline, kFx};
  for (const auto& c : cases) {
    std::vector<DisparityImage> inputs;
    for (const auto& depth : contract_frames()) inputs.push_back(depth_to_disparity(depth, dopt));
    // Values below delta: blending them with a hole would pull them toward 0.
    inputs.push_back(to_float(random_depth(30, 20, 77, 2, 15, 0.3)));
    for (const auto& in : inputs) {
      SCOPED_TRACE(c.name);
      const DisparityImage out = spatial(in, c.options);
      ASSERT_EQ(out.width, in.width);
      ASSERT_EQ(out.height, in.height);
      ASSERT_EQ(out.data.size(), in.data.size());
      const auto [lo, hi] = valid_range(in.data);
      for (size_t i = 0; i < out.data.size(); ++i) {
        if (in.data[i] == 0.0f && c.options.hole_fill == 0) {
          ASSERT_EQ(out.data[i], 0.0f);
        }
        if (out.data[i] != 0.0f) {
          ASSERT_GE(out.data[i], lo);
          ASSERT_LE(out.data[i], hi);
        }
      }
    }
  }
}

TEST(DepthFiltersContract, TemporalKeepsSizeZerosAndRange) {
  for (int persistence : {0, 3, 8}) {
    TemporalFilter filter(TemporalOptions{0.4, 20, persistence});
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (unsigned f = 0; f < 12; ++f) {
      SCOPED_TRACE("persistence " + std::to_string(persistence) + " frame " + std::to_string(f));
      const DisparityImage in = to_float(noisy_plane_depth(40, 30, 100 + f, 0.3));
      const auto [flo, fhi] = valid_range(in.data);
      lo = std::min(lo, flo);  // a filled hole may carry an earlier frame's value
      hi = std::max(hi, fhi);
      const DisparityImage out = filter.apply(in);
      ASSERT_EQ(out.width, in.width);
      ASSERT_EQ(out.height, in.height);
      ASSERT_EQ(out.data.size(), in.data.size());
      for (size_t i = 0; i < out.data.size(); ++i) {
        if (persistence == 0 && in.data[i] == 0.0f) {
          ASSERT_EQ(out.data[i], 0.0f);
        }
        if (out.data[i] != 0.0f) {
          ASSERT_GE(out.data[i], lo);
          ASSERT_LE(out.data[i], hi);
        }
      }
    }
  }
}

TEST(DepthFiltersContract, DisparityRoundTripWithinOneUnitAtD435) {
  const DisparityOptions o{kBaseline, kFx};
  DepthImage in;
  in.width = 4000 - 200 + 2;
  in.height = 1;
  in.data.push_back(0);
  for (int z = 200; z <= 4000; ++z) in.data.push_back(static_cast<std::uint16_t>(z));
  const DisparityImage d = depth_to_disparity(in, o);
  EXPECT_EQ(d.data[0], 0.0f);
  // K = 0.05 * 424.2 * 32 * 1000 = 678720: D(1 m) = 678.72.
  EXPECT_NEAR(d.data[1000 - 200 + 1], 678.72f, 1e-3);
  const DepthImage back = disparity_to_depth(d, o, 1000.0);
  EXPECT_EQ(back.depth_scale, 1000.0);
  EXPECT_EQ(back.data[0], 0);
  for (size_t i = 1; i < in.data.size(); ++i) {
    ASSERT_LE(std::abs(static_cast<int>(back.data[i]) - static_cast<int>(in.data[i])), 1)
        << in.data[i];
  }
}

// ---------------------------------------------------------------------------
// BEHAVIOUR

DepthImage make_depth(int w, int h, std::vector<std::uint16_t> data) {
  DepthImage img;
  img.width = w;
  img.height = h;
  img.data = std::move(data);
  return img;
}

TEST(DepthFiltersDecimation, MedianPicksLowerMiddleForK2) {
  // Four 2x2 blocks: 4 valid, 2 valid, 3 valid, 0 valid.
  const DepthImage in = make_depth(8, 2,
                                   {40, 10, 0, 70, 5, 6, 0, 0,  //
                                    20, 30, 50, 0, 7, 0, 0, 0});
  const DepthImage out = decimate(in, {2});
  ASSERT_EQ(out.width, 4);
  ASSERT_EQ(out.height, 4);     // 1 row padded to 4
  EXPECT_EQ(out.at(0, 0), 20);  // {10,20,30,40}: lower middle
  EXPECT_EQ(out.at(1, 0), 50);  // {50,70}: n = 2 gives the minimum
  EXPECT_EQ(out.at(2, 0), 6);   // {5,6,7}: middle
  EXPECT_EQ(out.at(3, 0), 0);   // no valid pixel
  for (int y = 1; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) EXPECT_EQ(out.at(x, y), 0);
  }
}

TEST(DepthFiltersDecimation, MedianOfNineForK3) {
  const DepthImage in = make_depth(3, 3, {9, 1, 8, 2, 7, 3, 6, 4, 5});
  const DepthImage out = decimate(in, {3});
  EXPECT_EQ(out.at(0, 0), 5);
  const DepthImage in8 = make_depth(3, 3, {9, 1, 8, 2, 0, 3, 6, 4, 5});  // 8 valid
  EXPECT_EQ(decimate(in8, {3}).at(0, 0), 4);  // {1,2,3,4,5,6,8,9}: lower middle 4
}

TEST(DepthFiltersDecimation, IntegerMeanForK4) {
  std::vector<std::uint16_t> data(16, 0);
  data[0] = 100;
  data[5] = 101;
  data[15] = 102;
  EXPECT_EQ(decimate(make_depth(4, 4, data), {4}).at(0, 0), 101);
  data[15] = 0;
  EXPECT_EQ(decimate(make_depth(4, 4, data), {4}).at(0, 0), 100);  // 100.5 truncated
  data[3] = 1000;  // a median would be 101, the mean is 400
  EXPECT_EQ(decimate(make_depth(4, 4, data), {4}).at(0, 0), 400);
}

TEST(DepthFiltersDecimation, PaddingAndIntrinsics) {
  DepthImage in;
  in.width = 1280;
  in.height = 720;
  in.data.assign(1280u * 720u, 1000);
  const DepthImage out = decimate(in, {3});
  EXPECT_EQ(out.width, 428);  // 1280 / 3 = 426 -> 428
  EXPECT_EQ(out.height, 240);
  for (int y = 0; y < out.height; ++y) {
    EXPECT_EQ(out.at(425, y), 1000);
    EXPECT_EQ(out.at(426, y), 0);
    EXPECT_EQ(out.at(427, y), 0);
  }
  const CameraIntrinsics k{1280, 720, 640.0, 641.0, 639.5, 360.5};
  const CameraIntrinsics d = decimate(k, {3});
  EXPECT_EQ(d.width, 428);
  EXPECT_EQ(d.height, 240);
  EXPECT_DOUBLE_EQ(d.fx, 640.0 / 3);
  EXPECT_DOUBLE_EQ(d.fy, 641.0 / 3);
  EXPECT_DOUBLE_EQ(d.cx, 639.5 / 3);
  EXPECT_DOUBLE_EQ(d.cy, 360.5 / 3);
  const CameraIntrinsics d435{848, 480, 424.2, 424.2, 423.4, 240.0};
  EXPECT_EQ(decimate(d435, {2}).width, 424);
  EXPECT_EQ(decimate(d435, {2}).height, 240);
  EXPECT_EQ(decimate(d435, {3}).width, 284);  // 282 -> 284
  EXPECT_EQ(decimate(d435, {3}).height, 160);
}

TEST(DepthFiltersThreshold, InclusiveBothEnds) {
  const DepthImage in = make_depth(7, 1, {0, 499, 500, 750, 1000, 1001, 65535});
  const DepthImage out = threshold(in, {0.5, 1.0});
  EXPECT_EQ(out.data, (std::vector<std::uint16_t>{0, 0, 500, 750, 1000, 0, 0}));
  // Idempotent.
  EXPECT_EQ(threshold(out, {0.5, 1.0}).data, out.data);
  // Default 0.1 m keeps 100 mm; a sub-millimetre scale works too.
  EXPECT_EQ(threshold(make_depth(2, 1, {99, 100}), {}).data, (std::vector<std::uint16_t>{0, 100}));
  DepthImage fine = make_depth(3, 1, {9999, 10000, 10001});
  fine.depth_scale = 10000.0;  // 0.1 mm units
  EXPECT_EQ(threshold(fine, {1.0, 1.0}).data, (std::vector<std::uint16_t>{0, 10000, 0}));
}

TEST(DepthFiltersSpatial, KeepsStepEdgeSharp) {
  const int w = 64;
  const int h = 32;
  DisparityImage in;
  in.width = w;
  in.height = h;
  in.data.resize(static_cast<size_t>(w) * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) in.data[static_cast<size_t>(v * w + u)] = u < w / 2 ? 1000 : 1200;
  }
  const DisparityImage out = spatial(in, SpatialOptions{});
  // Every pixel keeps its side's value, so in particular those 3 or more
  // pixels from the edge; the edge pixels themselves are not blended either.
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float side = u < w / 2 ? 1000.0f : 1200.0f;
      ASSERT_NEAR(out.data[static_cast<size_t>(v * w + u)], side, 1e-3) << u << "," << v;
    }
  }

  // With noise the sides are smoothed but never pulled across the edge.
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 3.0f);
  DisparityImage noisy = in;
  for (auto& d : noisy.data) d += noise(rng);
  const DisparityImage sm = spatial(noisy, SpatialOptions{});
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float d = sm.data[static_cast<size_t>(v * w + u)];
      if (u < w / 2) {
        ASSERT_LT(d, 1020.0f);
      } else {
        ASSERT_GT(d, 1180.0f);
      }
    }
  }
  for (int u : {w / 2 - 4, w / 2 + 3}) {
    double mean = 0.0;
    for (int v = 0; v < h; ++v) mean += sm.data[static_cast<size_t>(v * w + u)];
    mean /= h;
    EXPECT_NEAR(mean, u < w / 2 ? 1000.0 : 1200.0, 2.0) << u;
  }
}

TEST(DepthFiltersSpatial, ReducesNoiseOnPlane) {
  const int w = 80;
  const int h = 60;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 4.0);
  DisparityImage in;
  in.width = w;
  in.height = h;
  in.data.resize(static_cast<size_t>(w) * h);
  DepthImage z16;
  z16.width = w;
  z16.height = h;
  z16.data.resize(in.data.size());
  for (size_t i = 0; i < in.data.size(); ++i) {
    in.data[i] = static_cast<float>(1000.0 + noise(rng));
    z16.data[i] = static_cast<std::uint16_t>(std::lround(in.data[i]));
  }
  const auto interior_std = [&](auto const& data) {
    std::vector<double> v;
    for (int y = 4; y < h - 4; ++y) {
      for (int x = 4; x < w - 4; ++x) v.push_back(data[static_cast<size_t>(y * w + x)]);
    }
    return stddev(v);
  };
  const double before = interior_std(in.data);
  const double after = interior_std(spatial(in, SpatialOptions{}).data);
  EXPECT_GT(before / after, 1.5) << before << " -> " << after;
  const double before16 = interior_std(z16.data);
  const double after16 = interior_std(spatial(z16, SpatialOptions{}).data);
  EXPECT_GT(before16 / after16, 1.5) << before16 << " -> " << after16;
}

TEST(DepthFiltersSpatial, DisparityHoleFillRadius) {
  DisparityImage row;
  row.width = 10;
  row.height = 1;
  row.data = {100, 0, 0, 0, 0, 0, 0, 0, 0, 200};
  // Mode 1: radius 2, one fill from each side.
  EXPECT_EQ(spatial(row, {0.5, 20, 1, 1}).data,
            (std::vector<float>{100, 100, 0, 0, 0, 0, 0, 0, 200, 200}));
  // Mode 2: radius 4, three fills from each side.
  EXPECT_EQ(spatial(row, {0.5, 20, 1, 2}).data,
            (std::vector<float>{100, 100, 100, 100, 0, 0, 200, 200, 200, 200}));
  // Off: the holes stay.
  EXPECT_EQ(spatial(row, {0.5, 20, 1, 0}).data, row.data);
  // Fills stay within their row (the right->left pass starts at column W-2)
  // and a copied hole still counts towards the radius.
  DisparityImage two;
  two.width = 5;
  two.height = 2;
  two.data = {0, 0, 50, 0, 0, 70, 0, 0, 0, 0};
  EXPECT_EQ(spatial(two, {0.5, 20, 1, 1}).data,
            (std::vector<float>{0, 50, 50, 50, 0, 70, 70, 0, 0, 0}));
}

TEST(DepthFiltersTemporal, ConvergesTowardConstantAndReducesNoise) {
  TemporalFilter filter(TemporalOptions{});
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 3.0f);
  std::vector<double> in_samples;
  std::vector<double> out_samples;
  for (int f = 0; f < 40; ++f) {
    DisparityImage in;
    in.width = 16;
    in.height = 16;
    in.data.resize(256);
    for (auto& d : in.data) d = 1000.0f + noise(rng);
    const DisparityImage out = filter.apply(in);
    if (f >= 10) {
      in_samples.insert(in_samples.end(), in.data.begin(), in.data.end());
      out_samples.insert(out_samples.end(), out.data.begin(), out.data.end());
    }
  }
  double mean = 0.0;
  for (double x : out_samples) mean += x;
  mean /= static_cast<double>(out_samples.size());
  EXPECT_NEAR(mean, 1000.0, 0.5);
  EXPECT_GT(stddev(in_samples) / stddev(out_samples), 1.5);
}

TEST(DepthFiltersTemporal, PersistenceFillsOneFrameHole) {
  const auto frame = [](float d) {
    DisparityImage img;
    img.width = 2;
    img.height = 1;
    img.data = {d, 500.0f};
    return img;
  };
  TemporalFilter mode3(TemporalOptions{0.4, 20, 3});
  TemporalFilter mode0(TemporalOptions{0.4, 20, 0});
  for (int f = 0; f < 5; ++f) {
    mode3.apply(frame(1000.0f));
    mode0.apply(frame(1000.0f));
  }
  EXPECT_FLOAT_EQ(mode3.apply(frame(0.0f)).data[0], 1000.0f);
  EXPECT_EQ(mode0.apply(frame(0.0f)).data[0], 0.0f);

  // Only one valid frame of history is not "2 of the last 4".
  TemporalFilter fresh(TemporalOptions{0.4, 20, 3});
  fresh.apply(frame(1000.0f));
  EXPECT_EQ(fresh.apply(frame(0.0f)).data[0], 0.0f);
  // Mode 8 always fills from the last value.
  TemporalFilter always(TemporalOptions{0.4, 20, 8});
  always.apply(frame(1000.0f));
  EXPECT_FLOAT_EQ(always.apply(frame(0.0f)).data[0], 1000.0f);
  // Mode 1 needs 8 of 8: seven valid frames are not enough, eight are.
  TemporalFilter strict(TemporalOptions{0.4, 20, 1});
  for (int f = 0; f < 7; ++f) strict.apply(frame(1000.0f));
  EXPECT_EQ(strict.apply(frame(0.0f)).data[0], 0.0f);
  TemporalFilter strict8(TemporalOptions{0.4, 20, 1});
  for (int f = 0; f < 8; ++f) strict8.apply(frame(1000.0f));
  EXPECT_FLOAT_EQ(strict8.apply(frame(0.0f)).data[0], 1000.0f);
}

TEST(DepthFiltersTemporal, EdgePassesThroughUnchanged) {
  TemporalFilter filter(TemporalOptions{});
  DisparityImage a;
  a.width = 1;
  a.height = 1;
  a.data = {1000.0f};
  filter.apply(a);
  a.data = {1010.0f};
  EXPECT_FLOAT_EQ(filter.apply(a).data[0], 0.4f * 1010.0f + 0.6f * 1000.0f);
  a.data = {1500.0f};  // |diff| >= delta: motion
  EXPECT_FLOAT_EQ(filter.apply(a).data[0], 1500.0f);
}

TEST(DepthFiltersHoleFill, FarthestAndNearestFromAround) {
  // up-left 20, up 10, up-right 80 / left 30, hole, right 90 / down-left 50, down 40, 70.
  const DepthImage in = make_depth(3, 3, {20, 10, 80, 30, 0, 90, 50, 40, 70});
  EXPECT_EQ(hole_fill(in, HoleFill::farthest_from_around).at(1, 1), 50);
  EXPECT_EQ(hole_fill(in, HoleFill::nearest_from_around).at(1, 1), 10);
  // Quirk kept from librealsense: nearest starts from the up neighbour, so a
  // hole under a hole stays a hole; farthest still fills it.
  const DepthImage up_hole = make_depth(3, 3, {20, 0, 80, 30, 0, 90, 50, 40, 70});
  EXPECT_EQ(hole_fill(up_hole, HoleFill::nearest_from_around).at(1, 1), 0);
  EXPECT_EQ(hole_fill(up_hole, HoleFill::farthest_from_around).at(1, 1), 50);
  // Rows 0 and H-1 are never filled by modes 1 and 2.
  const DepthImage top = make_depth(3, 3, {20, 0, 80, 30, 60, 90, 50, 0, 70});
  EXPECT_EQ(hole_fill(top, HoleFill::farthest_from_around).data, top.data);
}

TEST(DepthFiltersHoleFill, FillFromLeftPropagates) {
  const DepthImage in = make_depth(6, 2, {0, 5, 0, 0, 7, 0, 3, 0, 0, 0, 0, 0});
  EXPECT_EQ(hole_fill(in, HoleFill::fill_from_left).data,
            (std::vector<std::uint16_t>{0, 5, 5, 5, 7, 7, 3, 3, 3, 3, 3, 3}));
}

// ---------------------------------------------------------------------------
// Bad input: each option out of range names itself.

template <typename F>
void expect_option_error(F&& f, const std::string& option) {
  try {
    f();
    ADD_FAILURE() << "no OptionError for " << option;
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(option, 0), 0u) << e.what();
  }
}

TEST(DepthFiltersOptions, OutOfRangeOptionsNameTheOption) {
  const DepthImage img = random_depth(8, 8, 3, 500, 1500, 0.1);
  const DisparityImage disp = to_float(img);
  for (int k : {0, 9, -1}) {
    expect_option_error([&] { decimate(img, {k}); }, "depth.decimation.magnitude");
    expect_option_error([&] { decimate(CameraIntrinsics{}, {k}); }, "depth.decimation.magnitude");
  }
  expect_option_error([&] { threshold(img, {-0.1, 4.0}); }, "depth.threshold.min_m");
  expect_option_error([&] { threshold(img, {0.1, -1.0}); }, "depth.threshold.max_m");
  expect_option_error([&] { threshold(img, {2.0, 1.0}); }, "depth.threshold.min_m");
  expect_option_error([&] { depth_to_disparity(img, {0.0, kFx}); }, "depth.disparity.baseline_m");
  expect_option_error([&] { depth_to_disparity(img, {kBaseline, 0.0}); }, "depth.disparity.fx_px");
  expect_option_error(
      [&] {
        disparity_to_depth(disp, {-1.0, kFx}, 1000.0);
      },
      "depth.disparity.baseline_m");
  expect_option_error([&] { depth_to_disparity(img, {kBaseline, -3.0}); }, "depth.disparity.fx_px");
  for (double a : {0.2, 1.1, std::nan("")}) {
    expect_option_error([&] { spatial(disp, {a, 20, 2, 0}); }, "depth.spatial.alpha");
    expect_option_error([&] { spatial(img, {a, 20, 2, 0}); }, "depth.spatial.alpha");
  }
  for (double d : {0.5, 51.0}) {
    expect_option_error([&] { spatial(disp, {0.5, d, 2, 0}); }, "depth.spatial.delta");
  }
  for (int it : {0, 6}) {
    expect_option_error([&] { spatial(img, {0.5, 20, it, 0}); }, "depth.spatial.iterations");
  }
  for (int hf : {-1, 6}) {
    expect_option_error([&] { spatial(disp, {0.5, 20, 2, hf}); }, "depth.spatial.hole_fill");
  }
  expect_option_error(
      [] {
        TemporalFilter f(TemporalOptions{-0.1, 20, 3});
      },
      "depth.temporal.alpha");
  expect_option_error(
      [] {
        TemporalFilter f(TemporalOptions{1.5, 20, 3});
      },
      "depth.temporal.alpha");
  expect_option_error(
      [] {
        TemporalFilter f(TemporalOptions{0.4, 0.5, 3});
      },
      "depth.temporal.delta");
  expect_option_error(
      [] {
        TemporalFilter f(TemporalOptions{0.4, 101, 3});
      },
      "depth.temporal.delta");
  expect_option_error(
      [] {
        TemporalFilter f(TemporalOptions{0.4, 20, 9});
      },
      "depth.temporal.persistence");
  expect_option_error(
      [] {
        TemporalFilter f(TemporalOptions{0.4, 20, -1});
      },
      "depth.temporal.persistence");
  expect_option_error([&] { hole_fill(img, static_cast<HoleFill>(3)); }, "depth.hole_fill.mode");
}

TEST(DepthFiltersOptions, WrongDataSizeIsInputError) {
  DepthImage bad = make_depth(4, 4, std::vector<std::uint16_t>(15, 1000));
  DisparityImage bad_disp;
  bad_disp.width = 4;
  bad_disp.height = 4;
  bad_disp.data.assign(17, 100.0f);
  const DisparityOptions o{kBaseline, kFx};
  EXPECT_THROW(decimate(bad, {2}), InputError);
  EXPECT_THROW(threshold(bad, {}), InputError);
  EXPECT_THROW(depth_to_disparity(bad, o), InputError);
  EXPECT_THROW(disparity_to_depth(bad_disp, o, 1000.0), InputError);
  EXPECT_THROW(spatial(bad, SpatialOptions{}), InputError);
  EXPECT_THROW(spatial(bad_disp, SpatialOptions{}), InputError);
  TemporalFilter t(TemporalOptions{});
  EXPECT_THROW(t.apply(bad_disp), InputError);
  EXPECT_THROW(hole_fill(bad, HoleFill::fill_from_left), InputError);
  // A wrong size is not mistaken for an option error.
  try {
    spatial(bad, SpatialOptions{});
  } catch (const OptionError&) {
    ADD_FAILURE() << "size error reported as OptionError";
  } catch (const InputError&) {
  }
}

}  // namespace
}  // namespace nde5d::depth
