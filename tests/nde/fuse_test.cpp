// Simulated scans of known holes, fused back: the image finds the holes
// where they are, each clock estimator recovers the offset, and every
// reading is accounted for (issue 12's "Tests that must hold").

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>

#include <tbb/global_control.h>

#include "nde5d/core/error.hpp"
#include "nde5d/nde/ascan.hpp"
#include "nde5d/nde/fuse.hpp"
#include "nde5d/nde/image.hpp"
#include "scan_case.hpp"

namespace {

using namespace nde5d;
using nde5d::testing::make_scan_case;
using nde5d::testing::ScanCase;

constexpr unsigned kSeeds[] = {1, 2, 3, 4};

struct Fused {
  nde::SimulatedScan scan;
  nde::NdeImage image;
};

Fused simulate_and_fuse(const ScanCase& c, nde::FuseOptions o, bool with_trigger = true) {
  nde::SimulateOptions sim = c.sim;
  sim.has_trigger = with_trigger;
  Fused f{nde::simulate(c.mesh, *c.scene, c.path, sim), {}};
  f.image = nde::fuse(c.mesh, *c.scene, f.scan.poses, f.scan.readings, &c.path, o);
  return f;
}

// The centroid of the readings near a defect that rise above half its peak.
Eigen::Vector3d peak_centroid(const nde::NdeImage& img, const Eigen::Vector3d& at, double reach) {
  double background = 0, peak = -1e300;
  std::vector<const nde::NdePoint*> near;
  for (const nde::NdePoint& p : img.points)
    if ((p.position - at).norm() < reach) {
      near.push_back(&p);
      peak = std::max(peak, p.value);
    }
  std::vector<double> all;
  for (const nde::NdePoint& p : img.points) all.push_back(p.value);
  std::nth_element(all.begin(), all.begin() + static_cast<long>(all.size() / 2), all.end());
  background = all[all.size() / 2];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double w = 0;
  for (const nde::NdePoint* p : near)
    if (p->value > 0.5 * (background + peak)) {
      sum += p->position;
      w += 1;
    }
  return w > 0 ? Eigen::Vector3d(sum / w) : Eigen::Vector3d::Constant(1e9);
}

TEST(NdeFuse, TheImageFindsEachHoleWithinOneScanStep) {
  for (unsigned seed : kSeeds) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ScanCase c = make_scan_case(seed);
    nde::FuseOptions o;
    o.value = "ec_amp";
    o.clock_offset_s = c.sim.clock_offset_s;
    const Fused f = simulate_and_fuse(c, o);
    EXPECT_EQ(f.image.points.size() + f.image.set_aside_total(), f.image.readings_in);
    EXPECT_GT(f.image.points.size(), f.image.readings_in * 9 / 10);
    for (const nde::SimulatedDefect& d : f.scan.defects) {
      const Eigen::Vector3d found = peak_centroid(f.image, d.surface_point, 0.012);
      EXPECT_LT((found - d.surface_point).norm(), c.row_step_m)
          << "hole at " << d.surface_point.transpose();
    }
  }
}

// Half-maximum blobs of a C-scan (4-connected cells), their centroids in (u, v).
std::vector<Eigen::Vector2d> blobs(const nde::CScan& s) {
  std::vector<float> finite;
  float peak = -1e30f;
  for (float v : s.cells)
    if (std::isfinite(v)) {
      finite.push_back(v);
      peak = std::max(peak, v);
    }
  std::nth_element(finite.begin(), finite.begin() + static_cast<long>(finite.size() / 2),
                   finite.end());
  const float cut = 0.5f * (finite[finite.size() / 2] + peak) * 0.5f;
  std::vector<int> label(s.cells.size(), -1);
  std::vector<Eigen::Vector2d> out;
  for (int i0 = 0; i0 < s.rows; ++i0)
    for (int j0 = 0; j0 < s.cols; ++j0) {
      const size_t k0 = static_cast<size_t>(i0 * s.cols + j0);
      if (label[k0] >= 0 || !(s.cells[k0] > cut)) continue;
      std::queue<std::pair<int, int>> q;
      q.push({i0, j0});
      label[k0] = static_cast<int>(out.size());
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      int n = 0;
      while (!q.empty()) {
        const auto [i, j] = q.front();
        q.pop();
        sum += Eigen::Vector2d(s.u0 + i * s.du, s.v0 + j * s.dv);
        ++n;
        for (const auto& [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int a = i + di, b = j + dj;
          if (a < 0 || b < 0 || a >= s.rows || b >= s.cols) continue;
          const size_t k = static_cast<size_t>(a * s.cols + b);
          if (label[k] >= 0 || !(s.cells[k] > cut)) continue;
          label[k] = label[k0];
          q.push({a, b});
        }
      }
      if (n >= 3) out.push_back(sum / n);
    }
  return out;
}

TEST(NdeFuse, TheCScanShowsThreeBlobsWhereTheHolesAre) {
  for (unsigned seed : kSeeds) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ScanCase c = make_scan_case(seed);
    // The approach's (u, v) of a waypoint's surface point is the waypoint's own.
    for (const Waypoint& w : c.path.waypoints) {
      const Eigen::Vector2d uv = c.uv(w.T_world_tool * Eigen::Vector3d(0, 0, 0.005));
      EXPECT_NEAR(uv.x(), w.u, 1e-9);
      EXPECT_NEAR(uv.y(), w.v, 1e-9);
    }
    nde::FuseOptions o;
    o.clock_offset_s = c.sim.clock_offset_s;
    const Fused f = simulate_and_fuse(c, o);
    const std::vector<nde::CScan> scans = nde::cscans(f.image, c.path);
    ASSERT_EQ(scans.size(), 1u);
    EXPECT_NEAR(scans[0].du, c.row_step_m, 1e-9);
    EXPECT_NEAR(scans[0].dv, c.point_step_m, 1e-9);
    const std::vector<Eigen::Vector2d> found = blobs(scans[0]);
    ASSERT_EQ(found.size(), 3u);
    for (const nde::SimulatedDefect& d : f.scan.defects) {
      const Eigen::Vector2d want = c.uv(d.surface_point);
      double best = 1e9;
      for (const Eigen::Vector2d& b : found) best = std::min(best, (b - want).norm());
      EXPECT_LT(best, c.row_step_m) << "hole at (u, v) " << want.transpose();
    }
  }
}

TEST(NdeFuse, EachEstimatorRecoversTheClockOffsetWithinOneReadingPeriod) {
  for (unsigned seed : kSeeds) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ScanCase c = make_scan_case(seed);
    const double period = 1.0 / c.sim.reading_rate_hz;
    nde::FuseOptions o;
    o.clock_offset_s.reset();
    const Fused trig = simulate_and_fuse(c, o, true);
    EXPECT_EQ(trig.image.clock.method, "trigger");
    EXPECT_NEAR(trig.image.clock.offset_s, c.sim.clock_offset_s, period);
    EXPECT_LT(trig.image.clock.uncertainty_s, period);
    const Fused rows = simulate_and_fuse(c, o, false);
    EXPECT_EQ(rows.image.clock.method, "bidirectional_rows");
    EXPECT_NEAR(rows.image.clock.offset_s, c.sim.clock_offset_s, period);
  }
}

// Where rows scanned each way see the first hole: its half-maximum centre
// along v, per direction of travel.
std::pair<double, double> centre_by_direction(const nde::NdeImage& img, const Toolpath& path,
                                              const ScanCase& c, const Eigen::Vector3d& at) {
  std::map<int, bool> forward;  // row -> travels toward +v
  for (size_t k = 1; k < path.waypoints.size(); ++k) {
    const Waypoint &a = path.waypoints[k - 1], &b = path.waypoints[k];
    if (a.row == b.row) forward[a.row] = b.v > a.v;
  }
  const Eigen::Vector2d want = c.uv(at);
  double peak = -1e300;
  for (const nde::NdePoint& p : img.points)
    if ((c.uv(p.position) - want).norm() < 0.01) peak = std::max(peak, p.value);
  double sum[2] = {0, 0}, n[2] = {0, 0};
  for (const nde::NdePoint& p : img.points) {
    const Eigen::Vector2d uv = c.uv(p.position);
    if ((uv - want).norm() > 0.01 || p.value < 0.5 * peak) continue;
    const int k = forward[p.row] ? 0 : 1;
    sum[k] += uv.y();
    n[k] += 1;
  }
  return {sum[0] / n[0], sum[1] / n[1]};
}

TEST(NdeFuse, IgnoringTheOffsetMakesRowsScannedBothWaysDisagree) {
  const ScanCase c = make_scan_case(1);
  nde::FuseOptions ignored;
  ignored.clock_offset_s = 0.0;
  const Fused wrong = simulate_and_fuse(c, ignored);
  nde::FuseOptions estimated;
  estimated.clock_offset_s.reset();
  const Fused right = simulate_and_fuse(c, estimated, false);
  const Eigen::Vector3d at = wrong.scan.defects[0].surface_point;
  const auto [f0, b0] = centre_by_direction(wrong.image, c.path, c, at);
  const auto [f1, b1] = centre_by_direction(right.image, c.path, c, at);
  // Each direction is off by speed x offset, the other way: 2 v dt apart.
  const double expected = 2 * c.sim.scan_speed_mps * c.sim.clock_offset_s;
  EXPECT_NEAR(std::abs(f0 - b0), expected, 0.3 * expected);
  EXPECT_LT(std::abs(f1 - b1), 0.1 * expected);
}

TEST(NdeFuse, CountsReconcileOnDamagedLogs) {
  const ScanCase c = make_scan_case(2);
  nde::SimulateOptions sim = c.sim;
  sim.dropout = 0.01;
  nde::SimulatedScan scan = nde::simulate(c.mesh, *c.scene, c.path, sim);
  // A 0.5 s hole in the pose log.
  nde::PoseLog& poses = scan.poses;
  const double t_gap = 0.5 * poses.t_s.back();
  std::vector<double> t;
  std::vector<Pose> T;
  for (size_t k = 0; k < poses.t_s.size(); ++k)
    if (poses.t_s[k] < t_gap || poses.t_s[k] > t_gap + 0.5) {
      t.push_back(poses.t_s[k]);
      T.push_back(poses.T_world_tool[k]);
    }
  poses.t_s = t;
  poses.T_world_tool = T;
  nde::Readings& r = scan.readings;
  const size_t nc = r.channels.size();
  size_t nan = 0, repeated = 0, early = 0;
  for (size_t k = 100; k < r.size(); k += 997) {
    r.values[k * nc] = std::numeric_limits<double>::quiet_NaN();
    ++nan;
  }
  for (size_t k = 501; k + 1 < r.size(); k += 1999) {
    r.t_s[k + 1] = r.t_s[k];  // a repeated stamp
    ++repeated;
  }
  for (size_t k = 0; k < 5; ++k) {  // before the pose log begins
    r.t_s.insert(r.t_s.begin(), r.t_s.front() - 1.0 - static_cast<double>(k));
    r.values.insert(r.values.begin(), r.values.begin(), r.values.begin() + static_cast<long>(nc));
    r.trigger.insert(r.trigger.begin(), 0);
    r.line.insert(r.line.begin(), 0);
    ++early;
  }
  // And the probe lifted off for a while: poses 3 cm back along the axis.
  for (size_t k = 0; k < poses.t_s.size(); ++k)
    if (poses.t_s[k] > 0.2 * poses.t_s.back() && poses.t_s[k] < 0.25 * poses.t_s.back())
      poses.T_world_tool[k].translation() -= 0.03 * poses.T_world_tool[k].linear().col(2);
  nde::FuseOptions o;
  o.clock_offset_s = sim.clock_offset_s;
  const nde::NdeImage img = nde::fuse(c.mesh, *c.scene, poses, r, &c.path, o);
  EXPECT_EQ(img.readings_in, r.size());
  EXPECT_EQ(img.points.size() + img.set_aside_total(), img.readings_in);
  EXPECT_EQ(img.set_aside.at(nde::SetAside::non_finite), nan);
  EXPECT_GE(img.set_aside.at(nde::SetAside::time_not_increasing), repeated);
  size_t late = 0;  // the last readings, after the last pose
  for (size_t k = 0; k < r.size(); ++k)
    late += r.t_s[k] - o.clock_offset_s.value() > poses.t_s.back() && std::isfinite(r.value(k, 0));
  EXPECT_LT(late, 10u);
  EXPECT_EQ(img.set_aside.at(nde::SetAside::outside_pose_log), early + late);
  EXPECT_GT(img.set_aside.at(nde::SetAside::pose_gap), 400u);  // 0.5 s at 1 kHz
  EXPECT_GT(img.set_aside.at(nde::SetAside::standoff) + img.set_aside.at(nde::SetAside::in_air),
            1000u);
}

TEST(NdeFuse, ReadingsByWaypointArePlacedAtTheirWaypoints) {
  const ScanCase c = make_scan_case(3);
  nde::Readings r;
  r.is_by_waypoint = true;
  r.channels = {"amp"};
  for (size_t k = 0; k < c.path.waypoints.size(); k += 7) {
    r.waypoint.push_back(static_cast<long long>(k));
    r.values.push_back(static_cast<double>(k));
    r.line.push_back(k + 2);
  }
  r.waypoint.push_back(static_cast<long long>(c.path.waypoints.size()));  // not in the toolpath
  r.values.push_back(1.0);
  r.line.push_back(0);
  const nde::PoseLog none{{0.0}, {Pose::Identity()}, 0};
  const nde::NdeImage img = nde::fuse(c.mesh, *c.scene, none, r, &c.path, nde::FuseOptions{});
  EXPECT_EQ(img.set_aside.at(nde::SetAside::no_waypoint), 1u);
  ASSERT_EQ(img.points.size(), r.size() - 1);
  for (const nde::NdePoint& p : img.points) {
    const Waypoint& w = c.path.waypoints[static_cast<size_t>(p.value)];
    const Eigen::Vector3d spot = w.T_world_tool * Eigen::Vector3d(0, 0, 0.005);
    EXPECT_LT((p.position - spot).norm(), 1e-4);
    EXPECT_EQ(p.row, w.row);
  }
  EXPECT_THROW((void)nde::fuse(c.mesh, *c.scene, none, r, nullptr, nde::FuseOptions{}), InputError);
}

TEST(NdeFuse, LogsThatDoNotOverlapAndUnknownChannelsAreRefused) {
  const ScanCase c = make_scan_case(4);
  const nde::SimulatedScan scan = nde::simulate(c.mesh, *c.scene, c.path, c.sim);
  nde::FuseOptions o;
  o.clock_offset_s = 1e4;
  EXPECT_THROW((void)nde::fuse(c.mesh, *c.scene, scan.poses, scan.readings, &c.path, o),
               InputError);
  o.clock_offset_s = 0.0;
  o.value = "no_such_channel";
  try {
    (void)nde::fuse(c.mesh, *c.scene, scan.poses, scan.readings, &c.path, o);
    FAIL() << "an unknown channel was accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "value");
    EXPECT_NE(std::string(e.what()).find("ec_amp"), std::string::npos) << e.what();
  }
}

TEST(NdeSimulate, IsTheSameOnAnyThreadCountAndSeedsDiffer) {
  const ScanCase c = make_scan_case(5);
  const nde::SimulatedScan a = nde::simulate(c.mesh, *c.scene, c.path, c.sim);
  const nde::SimulatedScan b = [&] {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    return nde::simulate(c.mesh, *c.scene, c.path, c.sim);
  }();
  EXPECT_EQ(a.readings.values, b.readings.values);
  EXPECT_EQ(a.readings.t_s, b.readings.t_s);
  nde::SimulateOptions other = c.sim;
  other.seed += 1;
  const nde::SimulatedScan d = nde::simulate(c.mesh, *c.scene, c.path, other);
  EXPECT_NE(a.readings.values, d.readings.values);
}

}  // namespace

namespace {

// Immersion UT: A-scans gated on the front wall and, following it, on the
// defect echo. The image of the defect gate's amplitude finds each hole,
// and its depth from the time of flight is within one sample's path.
TEST(NdeFuse, AScansGatedOnTheFrontWallGiveEachHoleAndItsDepth) {
  for (unsigned seed : {1u, 2u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ScanCase c = make_scan_case(seed);
    nde::SimulateOptions sim = c.sim;
    sim.reading_rate_hz = 250;
    sim.ascans = nde::AScanSimulation{};
    sim.ascans->samples = 768;
    const nde::SimulatedScan scan = nde::simulate(c.mesh, *c.scene, c.path, sim);
    ASSERT_EQ(scan.ascans.size(), scan.readings.size() * 768);
    const std::string npy = nde::npy_bytes(scan.ascans, scan.readings.size(), 768, true);
    const nde::AScans scans = nde::parse_npy(npy, "ascans.npy");
    nde::AScanSetup setup;
    setup.sample_rate_hz = sim.ascans->sample_rate_hz;
    setup.delay_s = sim.ascans->delay_s;
    setup.velocity_mps = sim.ascans->velocity_mps;
    nde::Gate front{"front", 4e-6, 5e-6, 30.0, nde::GateMode::absolute, nde::TimeOfFlight::peak,
                    ""};
    nde::Gate defect{
        "defect", 0.3e-6, 2.0e-6, 10.0, nde::GateMode::absolute, nde::TimeOfFlight::peak, "front"};
    setup.gates = {front, defect};
    const nde::Readings features = nde::gate_features(scans, scan.readings.t_s, setup);
    nde::FuseOptions o;
    o.value = "defect_amp";
    o.clock_offset_s = sim.clock_offset_s;
    const nde::NdeImage img = nde::fuse(c.mesh, *c.scene, scan.poses, features, &c.path, o);
    const size_t depth_channel = static_cast<size_t>(
        std::find(img.channels.begin(), img.channels.end(), "defect_depth") - img.channels.begin());
    ASSERT_LT(depth_channel, img.channels.size());
    const double sample_path = setup.velocity_mps / (2 * setup.sample_rate_hz);
    for (const nde::SimulatedDefect& d : scan.defects) {
      const Eigen::Vector3d found = peak_centroid(img, d.surface_point, 0.012);
      EXPECT_LT((found - d.surface_point).norm(), c.row_step_m);
      // Readings well inside the hole see its bottom.
      std::vector<double> depths;
      for (size_t k = 0; k < img.points.size(); ++k) {
        const double depth = img.channel_values[k * img.channels.size() + depth_channel];
        if ((img.points[k].position - d.surface_point).norm() <
                d.defect.diameter_m / 2 - sim.footprint_m / 2 &&
            std::isfinite(depth))
          depths.push_back(depth);
      }
      ASSERT_GT(depths.size(), 5u);
      std::nth_element(depths.begin(), depths.begin() + static_cast<long>(depths.size() / 2),
                       depths.end());
      EXPECT_NEAR(depths[depths.size() / 2], d.defect.depth_m, sample_path)
          << "hole " << d.defect.depth_m * 1e3 << " mm deep";
    }
  }
}

}  // namespace

namespace {

TEST(NdeSimulate, RefusesAToolpathThatDoesNotMove) {
  const ScanCase c = make_scan_case(6);
  Toolpath still;
  still.waypoints = {c.path.waypoints.front(), c.path.waypoints.front()};
  EXPECT_THROW((void)nde::simulate(c.mesh, *c.scene, still, c.sim), InputError);
  still.waypoints.pop_back();
  EXPECT_THROW((void)nde::simulate(c.mesh, *c.scene, still, c.sim), InputError);
  nde::SimulateOptions far = c.sim;
  far.defects[0].at = Eigen::Vector3d(0, 0, 1);
  try {
    (void)nde::simulate(c.mesh, *c.scene, c.path, far);
    FAIL() << "a defect 1 m away was accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "defects[0].at");
  }
}

}  // namespace

namespace {

double background_spread(const nde::NdeImage& img, const std::vector<nde::SimulatedDefect>& holes) {
  std::vector<double> v;
  for (const nde::NdePoint& p : img.points) {
    bool near = false;
    for (const nde::SimulatedDefect& d : holes)
      near = near || (p.position - d.surface_point).norm() < 0.012;
    if (!near) v.push_back(p.value);
  }
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double var = 0;
  for (double x : v) var += (x - mean) * (x - mean);
  return std::sqrt(var / static_cast<double>(v.size()));
}

// A slow lift-off drift over the scan: detrending along the rows takes it
// out and leaves the holes.
TEST(NdeFuse, DetrendingAlongRowsTakesOutDriftAndKeepsTheHoles) {
  for (unsigned seed : {1u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ScanCase c = make_scan_case(seed);
    nde::SimulatedScan scan = nde::simulate(c.mesh, *c.scene, c.path, c.sim);
    nde::Readings& r = scan.readings;
    for (size_t k = 0; k < r.size(); ++k)
      r.values[k * r.channels.size()] += 0.6 * std::sin(r.t_s[k] / 15.0) + 0.1;
    nde::FuseOptions o;
    o.clock_offset_s = c.sim.clock_offset_s;
    const nde::NdeImage drifting = nde::fuse(c.mesh, *c.scene, scan.poses, r, &c.path, o);
    for (nde::Detrend mode : {nde::Detrend::row_median, nde::Detrend::row_linear}) {
      o.detrend = mode;
      const nde::NdeImage flat = nde::fuse(c.mesh, *c.scene, scan.poses, r, &c.path, o);
      EXPECT_GT(background_spread(drifting, scan.defects), 0.1);
      EXPECT_LT(background_spread(flat, scan.defects), 3 * c.sim.noise) << enum_name(mode);
      for (const nde::SimulatedDefect& d : scan.defects)
        EXPECT_LT((peak_centroid(flat, d.surface_point, 0.012) - d.surface_point).norm(),
                  c.row_step_m)
            << enum_name(mode);
    }
  }
}

// Lift-off that bows along each row (a part sagging between its supports):
// a line along the row leaves it, a cubic takes it out; and a row median
// fitted on a small fixed sample of each row (as nde5d fuse does past
// 65,536 readings a row) gives the same drift as one fitted on all.
TEST(NdeFuse, APolynomialAlongTheRowTakesOutABowedDrift) {
  for (unsigned seed : {1u, 4u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ScanCase c = make_scan_case(seed);
    const nde::SimulatedScan scan = nde::simulate(c.mesh, *c.scene, c.path, c.sim);
    nde::FuseOptions o;
    o.clock_offset_s = c.sim.clock_offset_s;
    nde::NdeImage img = nde::fuse(c.mesh, *c.scene, scan.poses, scan.readings, &c.path, o);
    std::map<int, std::pair<double, double>> v_range;
    for (const nde::NdePoint& p : img.points) {
      auto [it, is_new] = v_range.try_emplace(p.row, p.v, p.v);
      it->second = {std::min(it->second.first, p.v), std::max(it->second.second, p.v)};
    }
    for (nde::NdePoint& p : img.points) {
      const auto [lo, hi] = v_range.at(p.row);
      const double x = (2 * p.v - lo - hi) / (hi - lo);
      const double bow = 0.3 + 0.02 * (p.row % 7);
      p.value += bow * (1 - x * x) + 0.1 * x * x * x;
    }
    nde::NdeImage linear = img, cubic = img;
    nde::detrend(linear, nde::Detrend::row_linear);
    nde::detrend(cubic, nde::Detrend::row_poly, 3);
    EXPECT_GT(background_spread(linear, scan.defects), 5 * c.sim.noise);
    EXPECT_LT(background_spread(cubic, scan.defects), 3 * c.sim.noise);
    for (const nde::SimulatedDefect& d : scan.defects)
      EXPECT_LT((peak_centroid(cubic, d.surface_point, 0.012) - d.surface_point).norm(),
                c.row_step_m);
    nde::DetrendFit sampled(nde::Detrend::row_median, 3, 256), full(nde::Detrend::row_median, 3);
    for (const nde::NdePoint& p : img.points) {
      sampled.add(p);
      full.add(p);
    }
    sampled.fit();
    full.fit();
    double worst = 0;
    // Away from the holes.
    for (const nde::NdePoint& p : img.points) {
      bool near = false;
      for (const nde::SimulatedDefect& d : scan.defects)
        near = near || (p.position - d.surface_point).norm() < 0.012;
      if (!near) worst = std::max(worst, std::abs(sampled.drift(p) - full.drift(p)));
    }
    EXPECT_LT(worst, 3 * c.sim.noise);
    EXPECT_GT(worst, 0.0);  // the sample is a sample: rows hold more than 256
  }
}

// An 8-coil eddy-current array (1 mm pitch across the row, 8 mm wide) on
// rows 7 mm apart: each coil's samples are placed under the coil, so the
// image fills between the rows and finds each hole; a single probe on the
// same rows leaves most of the C-scan empty. A drift common to every coil
// is taken out by subtracting the array's mean (which also takes part of a
// hole wider than the coils it covers: found within half the array).
TEST(NdeFuse, AnArrayProbeImagesBetweenItsRowsAndItsMeanTakesOutCommonDrift) {
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ScanCase c = make_scan_case(seed, false, 0.007);
    nde::SimulateOptions sim = c.sim;
    sim.array = nde::SimulatedArray{8, 0.001};
    nde::SimulatedScan scan = nde::simulate(c.mesh, *c.scene, c.path, sim);
    nde::FuseOptions o;
    o.clock_offset_s = sim.clock_offset_s;
    o.array = nde::ArrayProbe{};
    for (int e = 0; e < 8; ++e)
      o.array->elements.push_back({"ec_" + std::to_string(e), sim.array->at(e)});
    const nde::NdeImage img = nde::fuse(c.mesh, *c.scene, scan.poses, scan.readings, &c.path, o);
    EXPECT_EQ(img.readings_in, 8 * scan.readings.size());
    EXPECT_EQ(img.points.size() + img.set_aside_total(), img.readings_in);
    for (const nde::SimulatedDefect& d : scan.defects)
      EXPECT_LT((peak_centroid(img, d.surface_point, 0.012) - d.surface_point).norm(), 0.002)
          << "hole at " << d.surface_point.transpose();
    // The C-scan, in cells of the pitch, has data between the rows.
    auto empty_inside = [](const nde::CScan& s) {
      size_t empty = 0, all = 0;
      for (int i = s.rows / 5; i < s.rows * 4 / 5; ++i)
        for (int j = s.cols / 5; j < s.cols * 4 / 5; ++j, ++all)
          empty += std::isnan(s.cells[static_cast<size_t>(i * s.cols + j)]);
      return static_cast<double>(empty) / static_cast<double>(all);
    };
    const std::vector<nde::CScan> array_scan = nde::cscans(img, c.path, nde::finest_cell(o));
    ASSERT_EQ(array_scan.size(), 1u);
    EXPECT_NEAR(array_scan[0].du, 0.001, 1e-9);
    EXPECT_LT(empty_inside(array_scan[0]), 0.05);
    EXPECT_EQ(blobs(array_scan[0]).size(), 3u);
    nde::FuseOptions single;
    single.clock_offset_s = sim.clock_offset_s;
    single.value = "ec_amp";
    const nde::NdeImage one =
        nde::fuse(c.mesh, *c.scene, scan.poses, scan.readings, &c.path, single);
    EXPECT_GT(empty_inside(nde::cscans(one, c.path, 0.001)[0]), 0.5);

    // A drift every coil shares.
    nde::Readings& r = scan.readings;
    for (size_t k = 0; k < r.size(); ++k)
      for (size_t ch = 3; ch < r.channels.size(); ++ch)
        r.values[k * r.channels.size() + ch] += 0.5 * std::sin(r.t_s[k] / 5.0);
    const nde::NdeImage drifting = nde::fuse(c.mesh, *c.scene, scan.poses, r, &c.path, o);
    o.array->subtract_mean = true;
    const nde::NdeImage common = nde::fuse(c.mesh, *c.scene, scan.poses, r, &c.path, o);
    EXPECT_GT(background_spread(drifting, scan.defects), 5 * sim.noise);
    EXPECT_LT(background_spread(common, scan.defects), 3 * sim.noise);
    for (const nde::SimulatedDefect& d : scan.defects)
      EXPECT_LT((peak_centroid(common, d.surface_point, 0.012) - d.surface_point).norm(), 0.004);
  }
}

}  // namespace

namespace {

// On a rippled part a row is far from its chord: the ends' times must come
// from the samples near each end, not from a line over the whole row.
TEST(NdeFuse, TheTriggerEstimateHoldsOnARippledPart) {
  for (unsigned seed : {1u, 2u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ScanCase c = make_scan_case(seed, true);
    nde::FuseOptions o;
    o.clock_offset_s.reset();
    const Fused f = simulate_and_fuse(c, o, true);
    EXPECT_NEAR(f.image.clock.offset_s, c.sim.clock_offset_s, 1.0 / c.sim.reading_rate_hz);
  }
}

}  // namespace
