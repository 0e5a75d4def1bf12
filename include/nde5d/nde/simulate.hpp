#pragma once
// The scan simulator (docs/nde.md, "Scan simulator"): the probe moved along
// a toolpath on the mesh, its pose logged and its readings sampled, with the
// defects of the job under the surface. It writes the logs a real scan
// writes, so fusion is tested on logs whose truth is known.

#include <optional>
#include <string>
#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/nde/logs.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::nde {

enum class DefectKind { flat_bottom_hole, delamination, inclusion, crack };

struct Defect {
  DefectKind kind = DefectKind::flat_bottom_hole;
  Eigen::Vector3d at = Eigen::Vector3d::Zero();  ///< near the surface; snapped onto it
  double diameter_m = 0.006;                     ///< hole, inclusion; a delamination's major axis
  double width_m = 0.0;                          ///< delamination: its minor axis (0: a circle)
  double depth_m = 0.002;                        ///< below the surface, along the inward normal
  double length_m = 0.01;                        ///< crack: its length on the surface
  /// Crack: along it; delamination: its major axis (projected on the surface).
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
};

/// Ultrasonic A-scans in immersion (docs/nde.md, "Signal model"): a
/// Gaussian-windowed pulse echoed by the front wall (after the water path,
/// the measured standoff), by each defect under the probe (at its depth) and
/// by the back wall (shadowed by the defects).
struct AScanSimulation {
  int samples = 512;
  double sample_rate_hz = 100e6;
  double delay_s = 4e-6;  ///< the first sample's time after the pulse
  double frequency_hz = 5e6;
  double bandwidth = 0.6;  ///< -6 dB width over the centre frequency
  double velocity_mps = 2950.0;
  double water_velocity_mps = 1480.0;
  double thickness_m = 0.004;
};

/// An eddy-current array: `elements` coils `pitch` apart along tool y
/// (across the row), centred on the TCP; channels ec_0 ... ec_<n-1>.
struct SimulatedArray {
  int elements = 8;
  double pitch_m = 0.001;
  /// Element k's place on the probe face, in the tool frame.
  [[nodiscard]] Eigen::Vector3d at(int k) const {
    return {0.0, (k - 0.5 * (elements - 1)) * pitch_m, 0.0};
  }
};

/// The signal model (docs/nde.md, "Signal model"): a defect's response is 1
/// while the probe's spot lies over it and falls off as a Gaussian of the
/// footprint radius beyond its edge, attenuated with depth.
struct SimulateOptions {
  double scan_speed_mps = 0.05;     ///< along a row
  double transit_speed_mps = 0.25;  ///< every other move
  double pose_rate_hz = 250.0;      ///< the pose log's rate
  double reading_rate_hz = 1000.0;  ///< the instrument's rate
  double standoff_m = 0.005;        ///< the toolpath's planned standoff
  double footprint_m = 0.002;       ///< the probe's footprint radius
  double attenuation_m = 0.01;      ///< depth at which a response falls to 1/e
  double liftoff_m = 0.002;         ///< eddy current: lift-off at which the signal falls to 1/e
  double noise = 0.02;              ///< 1 sigma, in units of a full defect response
  double clock_offset_s = 0.0;      ///< readings' clock ahead of the poses'
  double jitter_s = 0.0;            ///< 1 sigma on each reading's stamp
  double pose_noise_m = 0.0;        ///< 1 sigma on each logged position
  double dropout = 0.0;             ///< fraction of readings lost (0..1)
  bool has_trigger = true;          ///< write the acquisition trigger column
  unsigned long long seed = 1;
  std::vector<Defect> defects;
  std::optional<AScanSimulation> ascans;  ///< set: A-scans are written too
  std::optional<SimulatedArray> array;    ///< set: an array's channels are written too
  /// Throws OptionError naming the field.
  void validate() const;
};

struct SimulatedDefect {
  Defect defect;
  Eigen::Vector3d surface_point = Eigen::Vector3d::Zero();  ///< where it was snapped to
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();         ///< outward there
  double snapped_m = 0.0;                                   ///< how far `at` moved
};

struct SimulatedScan {
  PoseLog poses;
  /// Channels ec_amp, ec_phase, ut_amp (and ec_0 ... with an array);
  /// trigger when asked.
  Readings readings;
  std::vector<SimulatedDefect> defects;
  double duration_s = 0.0;
  /// With SimulateOptions::ascans: one int16-scaled waveform per reading,
  /// in the readings' order (stamped with readings.t_s).
  std::vector<float> ascans;
};

/// Simulates the scan of `toolpath` on `mesh`. Seeded and the same on any
/// number of threads. `move_times_s`, when given (one per waypoint), is the
/// time of the move into each waypoint (a robot's kinematic timing); a
/// value that is not positive and finite, or no vector, falls back to the
/// TCP speeds. Throws InputError for a toolpath with fewer than two
/// waypoints and for a defect farther than 5 cm from the mesh.
SimulatedScan simulate(const Mesh& mesh, const raycast::Scene& scene, const Toolpath& toolpath,
                       const SimulateOptions& options,
                       const std::vector<double>& move_times_s = {});

/// The logs as the files fuse reads: t,x,y,z,qw,qx,qy,qz and t,<channels>[,trigger].
std::string pose_log_csv(const PoseLog& log);
std::string readings_csv(const Readings& readings);

}  // namespace nde5d::nde

template <>
struct nde5d::EnumNames<nde5d::nde::DefectKind> {
  static constexpr std::array<std::pair<nde5d::nde::DefectKind, std::string_view>, 4> names{
      {{nde5d::nde::DefectKind::flat_bottom_hole, "flat_bottom_hole"},
       {nde5d::nde::DefectKind::delamination, "delamination"},
       {nde5d::nde::DefectKind::inclusion, "inclusion"},
       {nde5d::nde::DefectKind::crack, "crack"}}};
};
