#pragma once
// Fusion (docs/nde.md, "Processing"): each reading placed where the probe's
// axis met the part at the time it was taken. The probe's pose is the pose
// log interpolated at the reading's time on the poses' clock (position
// linear, rotation SLERP); the reading sits where tool +z from the TCP hits
// the mesh. Nothing is dropped unseen: a reading that cannot be placed is
// set aside by reason and counted, and readings in = imaged + set aside.

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/frames.hpp"
#include "nde5d/nde/logs.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::nde {

/// Why a reading is not in the image.
enum class SetAside {
  non_finite,           ///< the imaged value is NaN or infinite
  time_not_increasing,  ///< its time is not after the reading before it
  outside_pose_log,     ///< taken before the first or after the last pose
  pose_gap,             ///< inside a gap of the pose log longer than max_pose_gap
  no_waypoint,          ///< point by point: its waypoint index is not in the toolpath
  transit,              ///< the probe was on no surface row (toolpath given)
  in_air,               ///< the probe's axis misses the part within reach
  standoff,             ///< the axis meets the part farther than standoff_tolerance from plan
};
inline constexpr std::array<SetAside, 8> kSetAsideReasons = {
    SetAside::non_finite,       SetAside::time_not_increasing,
    SetAside::outside_pose_log, SetAside::pose_gap,
    SetAside::no_waypoint,      SetAside::transit,
    SetAside::in_air,           SetAside::standoff};
std::string_view to_string(SetAside reason);

/// Slow drift taken out of the imaged value (eddy-current lift-off, coupling):
/// per row the median, or a robust line or polynomial along the row, or
/// over each segment a robust plane in (u, v). Needs the toolpath's rows.
enum class Detrend { none, row_median, row_linear, row_poly, plane };

/// One element of an array probe: its channel in the readings and where it
/// sits on the probe face, in the tool frame (tool z the probe's axis; for
/// the planner's rasters tool x runs along the row and tool y across it).
struct ArrayElement {
  std::string channel;
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
};

/// An array probe (eddy-current arrays, up to 32 and more elements): every
/// element's sample is a reading of its own, placed where the probe's axis
/// through that element meets the part.
struct ArrayProbe {
  std::vector<ArrayElement> elements;
  /// Subtract, from each element's sample, the mean of the reading's
  /// elements (those finite): common-mode lift-off and drift out.
  bool subtract_mean = false;
};

struct FuseOptions {
  std::string value;  ///< the channel imaged (empty: the readings' first channel)
  /// Set: the array's elements are imaged (`value` must be empty).
  std::optional<ArrayProbe> array;
  /// The readings' clock runs this far ahead of the poses': a reading
  /// stamped t was taken at pose time t - clock_offset. Unset: estimated.
  std::optional<double> clock_offset_s = 0.0;
  double standoff_m = 0.005;            ///< planned distance from TCP to surface along tool +z
  double standoff_tolerance_m = 0.002;  ///< a reading farther than this from plan is in the air
  double max_pose_gap_s = 0.1;          ///< a longer gap between poses sets its readings aside
  double pose_noise_m = 0.0001;         ///< the pose log's own position noise (1 sigma)
  double timing_jitter_s = 0.0005;      ///< the clocks' jitter (1 sigma)
  Detrend detrend = Detrend::none;
  int detrend_degree = 3;  ///< row_poly's degree along the row (1..6)

  /// Throws OptionError naming the field (`standoff`, ...).
  void validate() const;
};

/// One imaged reading.
struct NdePoint {
  size_t reading = 0;                                  ///< its index in the readings
  double t_s = 0.0;                                    ///< on the readings' clock
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< where the axis met the mesh
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();    ///< outward, at that point
  Eigen::Vector3d beam = Eigen::Vector3d::Zero();  ///< the probe's axis (tool +z), into the part
  double value = 0.0;                              ///< the imaged channel
  /// 1-sigma position error: speed x timing uncertainty, with the pose noise.
  double uncertainty_m = 0.0;
  double measured_standoff_m = 0.0;
  int segment = -1, row = -1;  ///< of the nearest surface waypoint (-1 without a toolpath)
  int element = -1;            ///< its array element (-1 without an array)
  double u = 0.0, v = 0.0;     ///< on that segment's approach plane (m)
};

struct ClockOffset {
  double offset_s = 0.0;
  double uncertainty_s = 0.0;
  std::string method;              ///< "given", "trigger" or "bidirectional_rows"
  double residual_jitter_s = 0.0;  ///< the spread the estimate left (0 when given)
};

struct NdeImage {
  std::vector<std::string> channels;
  size_t value_channel = 0;  ///< with an array: its first element's
  bool is_array = false;     ///< the points are an array's elements' samples
  std::vector<NdePoint> points;
  std::vector<double> channel_values;  ///< points x channels, row-major
  /// Readings (rows of the readings), times the elements with an array.
  size_t readings_in = 0;
  std::map<SetAside, size_t> set_aside;  ///< every reason, 0 included
  ClockOffset clock;
  size_t pose_rows = 0;
  size_t repeated_pose_rows = 0;
  [[nodiscard]] size_t set_aside_total() const;
};

/// Takes the drift out of each point's value (the channels keep the raw
/// readings). The fits are robust: a line or plane is fitted, points
/// farther than 3 MAD from it are left out, and it is fitted again, so a
/// defect does not bend it. Throws InputError for a mode other than none on
/// an image without rows (no toolpath).
void detrend(NdeImage& image, Detrend mode, int degree = 3);

/// The drift of an image's value (see detrend), fitted on up to
/// `samples_per_group` points of each row (or segment, for plane) drawn
/// uniformly from a stream of any length by a fixed reservoir draw (all of
/// them below that): add every point, fit, then subtract drift(point).
class DetrendFit {
 public:
  static constexpr size_t kSamplesPerGroup = 65536;
  /// `degree`: row_poly's (1..6).
  explicit DetrendFit(Detrend mode, int degree = 3, size_t samples_per_group = kSamplesPerGroup);
  /// Throws InputError for a point without a row (mode other than none).
  void add(const NdePoint& p);
  void fit();
  /// The fitted drift at `p` (0 where there is none).
  [[nodiscard]] double drift(const NdePoint& p) const;

 private:
  struct Sample {
    double u, v, value;
  };
  struct Group {
    std::vector<Sample> samples;
    size_t seen = 0;
    Eigen::VectorXd c;
    double v_mid = 0.0, v_half = 1.0;  // row_poly: v mapped onto [-1, 1]
  };
  [[nodiscard]] Eigen::RowVectorXd basis(const Group& g, double u, double v) const;
  Detrend mode_;
  int degree_;
  size_t cap_;
  std::map<std::pair<int, int>, Group> groups_;  // (segment, row) or (segment, 0)
};

/// A joint log turned into tool poses in the part's frame.
PoseLog poses_from_joints(const JointLog& joints, const kin::RobotModel& robot,
                          const kin::CellFrames& cell);

/// The clock offset fusion uses: none point by point, the given one, or
/// estimated from the logs (see fuse; with `scene`, rows scanned both ways
/// are compared where the probe looked on the part). Throws as fuse does.
ClockOffset clock_offset(const PoseLog& poses, const Readings& readings, const Toolpath* toolpath,
                         const FuseOptions& options, const raycast::Scene* scene = nullptr);

/// The next chunk of a log, in time order; nullptr at its end. A pose
/// chunk's pointer stays valid until the next call; a readings chunk's until
/// the call after that (fusion reads the next chunk, on another thread,
/// while it places this one), so a reader alternates two buffers.
using PoseChunks = std::function<const PoseLog*()>;
using ReadingChunks = std::function<const Readings*()>;
/// Receives the image a chunk of readings at a time, in reading order: the
/// points imaged and their channel values.
using ImageChunks = std::function<void(NdeImage&& chunk)>;

/// The most pose rows fusion holds at a time (about 136 MB).
inline constexpr size_t kMaxPoseWindow = size_t{1} << 20;

/// fuse() over logs of any length: pose and reading chunks are pulled in
/// time order and the points are pushed to `sink` as each chunk of
/// readings is placed, so memory is bounded by the chunks and at most
/// `max_pose_window` poses, not by the logs. The clock offset is given (see
/// clock_offset); no drift is taken out (see DetrendFit). Returns the
/// counts, without points. Throws as fuse does; the sink may have been
/// called before a throw.
NdeImage fuse_stream(const Mesh& mesh, const raycast::Scene& scene, const PoseChunks& poses,
                     const ReadingChunks& readings, const Toolpath* toolpath,
                     const FuseOptions& options, const ClockOffset& clock, const ImageChunks& sink,
                     size_t max_pose_window = kMaxPoseWindow);

/// Fuses `readings` with `poses` on `mesh` (`scene` built from it). With a
/// toolpath, each reading takes the segment, row and (u, v) of the surface
/// waypoints nearest to it, and a reading near none is on a transit move;
/// point by point (readings by waypoint) the toolpath is required. Throws
/// OptionError for an unknown `value` channel, InputError when the logs do
/// not overlap in time, when readings by waypoint come without a toolpath,
/// or when the offset must be estimated and cannot be (no trigger column
/// and no rows scanned both ways).
NdeImage fuse(const Mesh& mesh, const raycast::Scene& scene, const PoseLog& poses,
              const Readings& readings, const Toolpath* toolpath, const FuseOptions& options);

}  // namespace nde5d::nde

template <>
struct nde5d::EnumNames<nde5d::nde::Detrend> {
  static constexpr std::array<std::pair<nde5d::nde::Detrend, std::string_view>, 5> names{
      {{nde5d::nde::Detrend::none, "none"},
       {nde5d::nde::Detrend::row_median, "row_median"},
       {nde5d::nde::Detrend::row_linear, "row_linear"},
       {nde5d::nde::Detrend::row_poly, "row_poly"},
       {nde5d::nde::Detrend::plane, "plane"}}};
};
template <>
struct nde5d::EnumNames<nde5d::nde::SetAside> {
  static constexpr std::array<std::pair<nde5d::nde::SetAside, std::string_view>, 8> names{
      {{nde5d::nde::SetAside::non_finite, "non_finite"},
       {nde5d::nde::SetAside::time_not_increasing, "time_not_increasing"},
       {nde5d::nde::SetAside::outside_pose_log, "outside_pose_log"},
       {nde5d::nde::SetAside::pose_gap, "pose_gap"},
       {nde5d::nde::SetAside::no_waypoint, "no_waypoint"},
       {nde5d::nde::SetAside::transit, "transit"},
       {nde5d::nde::SetAside::in_air, "in_air"},
       {nde5d::nde::SetAside::standoff, "standoff"}}};
};
