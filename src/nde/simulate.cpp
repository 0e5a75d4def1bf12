#include "nde5d/nde/simulate.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "nde5d/core/error.hpp"
#include "pose_interpolation.hpp"

namespace nde5d::nde {

void SimulateOptions::validate() const {
  auto positive = [](double v, const char* field) {
    if (!(v > 0) || !std::isfinite(v)) throw OptionError(field, "must be positive");
  };
  auto non_negative = [](double v, const char* field) {
    if (!(v >= 0) || !std::isfinite(v)) throw OptionError(field, "must not be negative");
  };
  positive(scan_speed_mps, "scan_speed");
  positive(transit_speed_mps, "transit_speed");
  positive(pose_rate_hz, "pose_rate");
  positive(reading_rate_hz, "reading_rate");
  non_negative(standoff_m, "standoff");
  positive(footprint_m, "footprint");
  positive(attenuation_m, "attenuation");
  positive(liftoff_m, "liftoff");
  non_negative(noise, "noise");
  non_negative(jitter_s, "jitter");
  non_negative(pose_noise_m, "pose_noise");
  if (!std::isfinite(clock_offset_s)) throw OptionError("clock_offset", "must be finite");
  if (!(dropout >= 0 && dropout < 1)) throw OptionError("dropout", "must be in [0, 1)");
  if (ascans) {
    const AScanSimulation& a = *ascans;
    if (a.samples < 8 || a.samples > 65536)
      throw OptionError("ascans.samples", "must be 8 .. 65536");
    positive(a.sample_rate_hz, "ascans.sample_rate");
    positive(a.frequency_hz, "ascans.frequency");
    positive(a.bandwidth, "ascans.bandwidth");
    positive(a.velocity_mps, "ascans.velocity");
    positive(a.water_velocity_mps, "ascans.water_velocity");
    positive(a.thickness_m, "ascans.thickness");
    if (!std::isfinite(a.delay_s)) throw OptionError("ascans.delay", "must be a time");
  }
  for (size_t k = 0; k < defects.size(); ++k) {
    const Defect& d = defects[k];
    const std::string f = "defects[" + std::to_string(k) + "].";
    if (!d.at.allFinite()) throw OptionError(f + "at", "must be a finite point");
    if (!(d.diameter_m > 0) || !std::isfinite(d.diameter_m))
      throw OptionError(f + "diameter", "must be positive");
    if (!(d.depth_m >= 0) || !std::isfinite(d.depth_m))
      throw OptionError(f + "depth", "must not be negative");
    if (!(d.width_m >= 0) || !(d.width_m <= d.diameter_m))
      throw OptionError(f + "width", "must be between 0 and the diameter");
    if (!(d.length_m > 0) || !std::isfinite(d.length_m))
      throw OptionError(f + "length", "must be positive");
    if (!(d.direction.norm() > 0) || !d.direction.allFinite())
      throw OptionError(f + "direction", "must be a non-zero vector");
  }
}

namespace {

// Counter-based randomness: the same numbers for a sample whatever thread
// draws it (splitmix64 of seed, stream and index).
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}
double uniform(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  const std::uint64_t h = mix(mix(seed ^ (stream * 0xD1B54A32D192ED03ULL)) ^ index);
  return (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53;
}
double gaussian(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  const double a = uniform(seed, 2 * stream, index), b = uniform(seed, 2 * stream + 1, index);
  return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * M_PI * b);
}
enum Stream : std::uint64_t {
  pose_x = 1,
  pose_y,
  pose_z,
  jitter,
  drop,
  ec,
  phase,
  ut,
  ascan,
  array_ec
};

// One A-scan: a Gaussian-windowed pulse (sigma from the -6 dB bandwidth)
// echoed at each of `echoes` (time after the pulse, amplitude as a fraction
// of full scale), with noise, in int16 units.
void write_ascan(const AScanSimulation& a, const std::vector<std::pair<double, double>>& echoes,
                 double noise, std::uint64_t seed, size_t reading, float* out) {
  const double sigma = std::sqrt(2.0 * std::log(2.0)) / (M_PI * a.bandwidth * a.frequency_hz);
  constexpr double kFullScale = 32767.0;
  for (int i = 0; i < a.samples; ++i) {
    const double t = a.delay_s + i / a.sample_rate_hz;
    double v = 0;
    for (const auto& [at, amp] : echoes) {
      const double d = t - at;
      if (std::abs(d) < 6 * sigma)
        v += amp * std::exp(-d * d / (2 * sigma * sigma)) * std::cos(2 * M_PI * a.frequency_hz * d);
    }
    v += 0.05 * noise *
         gaussian(seed, ascan,
                  reading * static_cast<std::uint64_t>(a.samples) + static_cast<std::uint64_t>(i));
    out[i] = static_cast<float>(std::clamp(std::round(v * kFullScale), -32768.0, 32767.0));
  }
}

// Where the tool is at each time: the toolpath's waypoints at the times the
// moves between them take (rows at scan speed, all else at transit speed;
// a turn in place at 1 rad/s).
struct Timeline {
  PoseLog at;                // one row per waypoint
  std::vector<char> on_row;  // per move k (from waypoint k to k+1): within a surface row
};

Timeline timeline(const Toolpath& path, const SimulateOptions& o,
                  const std::vector<double>& move_times_s) {
  Timeline tl;
  const auto& w = path.waypoints;
  double t = 0;
  for (size_t k = 0; k < w.size(); ++k) {
    if (k > 0) {
      const bool row = w[k - 1].kind == WaypointKind::surface &&
                       w[k].kind == WaypointKind::surface && w[k - 1].segment == w[k].segment &&
                       w[k - 1].row == w[k].row;
      tl.on_row.push_back(row ? 1 : 0);
      const double d = (w[k].position() - w[k - 1].position()).norm();
      const double turn =
          Eigen::AngleAxisd(w[k - 1].T_world_tool.linear().transpose() * w[k].T_world_tool.linear())
              .angle();
      double dt = std::max(d / (row ? o.scan_speed_mps : o.transit_speed_mps), turn / 1.0);
      if (k < move_times_s.size() && std::isfinite(move_times_s[k]) && move_times_s[k] > 0)
        dt = move_times_s[k];
      if (!(dt > 0)) {  // a repeated waypoint: no time passes; keep the log increasing
        tl.on_row.pop_back();
        continue;
      }
      t += dt;
    }
    tl.at.t_s.push_back(t);
    tl.at.T_world_tool.push_back(w[k].T_world_tool);
  }
  return tl;
}

struct Snapped {
  SimulatedDefect d;
  Eigen::Vector3d axis_a, axis_b;  // tangent basis: a along `direction`
};

// How much of defect d the probe's spot at p sees: 1 over it, a Gaussian of
// the footprint radius beyond its edge.
double coverage(const Snapped& s, const Eigen::Vector3d& p, double footprint) {
  const Defect& d = s.d.defect;
  const Eigen::Vector3d r = p - s.d.surface_point;
  const double x = r.dot(s.axis_a), y = r.dot(s.axis_b);
  double outside = 0;
  switch (d.kind) {
    case DefectKind::crack: {
      const double half = d.length_m / 2;
      const double along = std::max(0.0, std::abs(x) - half);
      outside = std::hypot(along, y);
      // A crack is narrow: its response is the footprint's, centred on it.
      return std::exp(-outside * outside / (2 * footprint * footprint));
    }
    case DefectKind::delamination: {
      const double a = d.diameter_m / 2, b = (d.width_m > 0 ? d.width_m : d.diameter_m) / 2;
      const double e = std::hypot(x / a, y / b);
      outside = e <= 1 ? 0.0 : std::hypot(x, y) * (1 - 1 / e);
      break;
    }
    case DefectKind::flat_bottom_hole:
    case DefectKind::inclusion:
      outside = std::max(0.0, std::hypot(x, y) - d.diameter_m / 2);
      break;
  }
  return std::exp(-outside * outside / (2 * footprint * footprint));
}

// Each kind's response to eddy current and to ultrasound, for a defect at
// the surface (depth attenuates both).
double ec_strength(DefectKind k) {
  switch (k) {
    case DefectKind::crack:
      return 1.5;
    case DefectKind::flat_bottom_hole:
      return 1.0;
    case DefectKind::delamination:
      return 0.6;
    case DefectKind::inclusion:
      return 0.4;
  }
  return 0;
}
double ut_strength(DefectKind k) {
  switch (k) {
    case DefectKind::crack:
      return 0.2;
    case DefectKind::flat_bottom_hole:
      return 1.0;
    case DefectKind::delamination:
      return 0.9;
    case DefectKind::inclusion:
      return 0.5;
  }
  return 0;
}

std::string number(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

}  // namespace

SimulatedScan simulate(const Mesh& mesh, const raycast::Scene& scene, const Toolpath& toolpath,
                       const SimulateOptions& o, const std::vector<double>& move_times_s) {
  o.validate();
  if (toolpath.waypoints.size() < 2)
    throw InputError("simulate: the toolpath needs at least two waypoints");
  SimulatedScan out;
  std::vector<Snapped> defects;
  for (size_t k = 0; k < o.defects.size(); ++k) {
    const Defect& d = o.defects[k];
    const raycast::ClosestPoint c = scene.closest_point(d.at, 0.05);
    if (c.face < 0)
      throw OptionError("defects[" + std::to_string(k) + "].at",
                        "lies farther than 5 cm from the mesh");
    const Eigen::Vector3i& f = mesh.triangles[static_cast<size_t>(c.face)];
    const Eigen::Vector3d& p0 = mesh.vertices[static_cast<size_t>(f[0])];
    Eigen::Vector3d n = (mesh.vertices[static_cast<size_t>(f[1])] - p0)
                            .cross(mesh.vertices[static_cast<size_t>(f[2])] - p0)
                            .normalized();
    Snapped s;
    s.d = {d, c.point, n, c.distance};
    Eigen::Vector3d a = d.direction - d.direction.dot(n) * n;
    if (a.norm() < 1e-9) a = n.unitOrthogonal();
    s.axis_a = a.normalized();
    s.axis_b = n.cross(s.axis_a);
    defects.push_back(s);
    out.defects.push_back(s.d);
  }
  if (!move_times_s.empty() && move_times_s.size() != toolpath.waypoints.size())
    throw InternalError("simulate: move times for " + std::to_string(move_times_s.size()) +
                        " waypoints, the toolpath has " +
                        std::to_string(toolpath.waypoints.size()));
  const Timeline tl = timeline(toolpath, o, move_times_s);
  if (tl.on_row.empty())
    throw InputError("simulate: the toolpath's waypoints are all one pose: nothing moves");
  const PoseInterpolator at(tl.at);
  out.duration_s = tl.at.t_s.back();

  // The pose log, with its noise.
  const auto pose_count = static_cast<size_t>(std::floor(out.duration_s * o.pose_rate_hz)) + 1;
  out.poses.t_s.resize(pose_count);
  out.poses.T_world_tool.resize(pose_count);
  tbb::parallel_for(size_t{0}, pose_count, [&](size_t k) {
    const double t = static_cast<double>(k) / o.pose_rate_hz;
    Pose T = at(t).T_world_tool;
    if (o.pose_noise_m > 0)
      T.translation() +=
          o.pose_noise_m * Eigen::Vector3d(gaussian(o.seed, pose_x, k), gaussian(o.seed, pose_y, k),
                                           gaussian(o.seed, pose_z, k));
    out.poses.t_s[k] = t;
    out.poses.T_world_tool[k] = T;
  });

  // The readings, at the true pose of the time each was taken.
  const auto count = static_cast<size_t>(std::floor(out.duration_s * o.reading_rate_hz)) + 1;
  const size_t elements = o.array ? static_cast<size_t>(o.array->elements) : 0;
  const size_t channels = 3 + elements;
  std::vector<double> values(count * channels);
  std::vector<double> stamp(count);
  std::vector<signed char> trigger(count), kept(count);
  const size_t per = o.ascans ? static_cast<size_t>(o.ascans->samples) : 0;
  std::vector<float> waves(count * per);
  tbb::parallel_for(size_t{0}, count, [&](size_t k) {
    const double t = static_cast<double>(k) / o.reading_rate_hz;
    kept[k] = uniform(o.seed, drop, k) >= o.dropout;
    stamp[k] = t + o.clock_offset_s + o.jitter_s * gaussian(o.seed, jitter, k);
    const auto move = static_cast<size_t>(std::clamp<long>(
        std::upper_bound(tl.at.t_s.begin(), tl.at.t_s.end(), t) - tl.at.t_s.begin() - 1, 0,
        static_cast<long>(tl.on_row.size()) - 1));
    trigger[k] = tl.on_row[move] ? 1 : 0;
    const Pose T = at(t).T_world_tool;
    const Eigen::Vector3d z = T.linear().col(2);
    const raycast::Hit h =
        scene.intersect({T.translation() - 0.01 * z, z, 0.01 + o.standoff_m + 0.05});
    double ec_sum = 0, ut_sum = 0, phase_sum = 0, lift = 0.0, ut_back = 0.0;
    std::vector<std::pair<double, double>> echoes;
    if (h.is_hit()) {
      const Eigen::Vector3d p = T.translation() + (h.t - 0.01) * z;
      const double standoff = h.t - 0.01;
      lift = std::exp(-std::max(0.0, standoff - o.standoff_m) / o.liftoff_m);
      ut_back = 1.0;
      for (const Snapped& s : defects) {
        const double c = coverage(s, p, o.footprint_m);
        const double depth = std::exp(-s.d.defect.depth_m / o.attenuation_m);
        ec_sum += c * depth * ec_strength(s.d.defect.kind);
        ut_sum += c * depth * ut_strength(s.d.defect.kind);
        phase_sum += c * (s.d.defect.depth_m / o.attenuation_m);
      }
      if (o.ascans) {
        const AScanSimulation& a = *o.ascans;
        const double front = 2 * standoff / a.water_velocity_mps;
        echoes.emplace_back(front, 0.8);
        double shadow = 0;
        for (const Snapped& s : defects) {
          const double c = coverage(s, p, o.footprint_m);
          if (c < 1e-4) continue;
          const double depth = std::exp(-s.d.defect.depth_m / o.attenuation_m);
          echoes.emplace_back(front + 2 * s.d.defect.depth_m / a.velocity_mps,
                              0.6 * c * depth * ut_strength(s.d.defect.kind));
          shadow += c;
        }
        echoes.emplace_back(
            front + 2 * a.thickness_m / a.velocity_mps,
            0.5 * std::max(0.0, 1 - shadow) * std::exp(-a.thickness_m / o.attenuation_m));
      }
    }
    if (o.ascans) write_ascan(*o.ascans, echoes, o.noise, o.seed, k, &waves[k * per]);
    // ec_amp: lift-off scales the coil's coupling (none in the air); ec_phase (degrees) grows
    // with the depth of what it sees; ut_amp (% of full screen height) is a
    // gate on the defect echo over the material's noise, 0 in the air.
    values[k * channels + 0] = lift * (0.1 + ec_sum) + o.noise * gaussian(o.seed, ec, k);
    values[k * channels + 1] = 10.0 + 60.0 * phase_sum + 5.0 * o.noise * gaussian(o.seed, phase, k);
    values[k * channels + 2] =
        ut_back * (5.0 + 75.0 * std::min(ut_sum, 1.2)) + 75.0 * o.noise * gaussian(o.seed, ut, k);
    // An array's coils: each sees what lies under its own axis.
    for (size_t e = 0; e < elements; ++e) {
      const Eigen::Vector3d origin = T * o.array->at(static_cast<int>(e));
      const raycast::Hit he = scene.intersect({origin - 0.01 * z, z, 0.01 + o.standoff_m + 0.05});
      double value = 0.0;
      if (he.is_hit()) {
        const Eigen::Vector3d p = origin + (he.t - 0.01) * z;
        double sum = 0;
        for (const Snapped& s : defects)
          sum += coverage(s, p, o.footprint_m) * std::exp(-s.d.defect.depth_m / o.attenuation_m) *
                 ec_strength(s.d.defect.kind);
        value = std::exp(-std::max(0.0, he.t - 0.01 - o.standoff_m) / o.liftoff_m) * (0.1 + sum);
      }
      values[k * channels + 3 + e] = value + o.noise * gaussian(o.seed, array_ec, k * 1024 + e);
    }
  });
  Readings& r = out.readings;
  r.channels = {"ec_amp", "ec_phase", "ut_amp"};
  for (size_t e = 0; e < elements; ++e) r.channels.push_back("ec_" + std::to_string(e));
  for (size_t k = 0; k < count; ++k) {
    if (!kept[k]) continue;
    r.t_s.push_back(stamp[k]);
    r.values.insert(r.values.end(), values.begin() + static_cast<long>(k * channels),
                    values.begin() + static_cast<long>((k + 1) * channels));
    if (o.has_trigger) r.trigger.push_back(trigger[k]);
    r.line.push_back(r.line.size() + 2);
    out.ascans.insert(out.ascans.end(), waves.begin() + static_cast<long>(k * per),
                      waves.begin() + static_cast<long>((k + 1) * per));
  }
  return out;
}

std::string pose_log_csv(const PoseLog& log) {
  std::string out = "t,x,y,z,qw,qx,qy,qz\n";
  for (size_t k = 0; k < log.t_s.size(); ++k) {
    const Pose& T = log.T_world_tool[k];
    Eigen::Quaterniond q(T.linear());
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    out += number(log.t_s[k]);
    for (double v : {T.translation().x(), T.translation().y(), T.translation().z(), q.w(), q.x(),
                     q.y(), q.z()})
      out.append(",").append(number(v));
    out += "\n";
  }
  return out;
}

std::string readings_csv(const Readings& r) {
  std::string out = r.is_by_waypoint ? "waypoint" : "t";
  for (const std::string& c : r.channels) out.append(",").append(c);
  if (!r.trigger.empty()) out += ",trigger";
  out += "\n";
  for (size_t k = 0; k < r.size(); ++k) {
    out += r.is_by_waypoint ? std::to_string(r.waypoint[k]) : number(r.t_s[k]);
    for (size_t c = 0; c < r.channels.size(); ++c) out.append(",").append(number(r.value(k, c)));
    if (!r.trigger.empty()) out += r.trigger[k] ? ",1" : ",0";
    out += "\n";
  }
  return out;
}

}  // namespace nde5d::nde
