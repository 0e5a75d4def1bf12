// The robots nde5d knows by name. Kinematics and limits are transcribed from
// the ROS-Industrial support packages (see each entry); accelerations are not
// published for any of them and are set to reach full speed in
// kRampTime_s, an estimate a robot YAML file can override.

#include "nde5d/kin/presets.hpp"

#include <filesystem>
#include <numbers>

#include "nde5d/core/error.hpp"
#include "nde5d/kin/robot_yaml.hpp"

namespace nde5d::kin {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kRampTime_s = 0.3;

std::array<double, 6> ramp_accelerations(const std::array<double, 6>& v) {
  std::array<double, 6> a{};
  for (int i = 0; i < 6; ++i) a[i] = v[i] / kRampTime_s;
  return a;
}

// FANUC M-6iB = ARC Mate 100iB. ros-industrial/fanuc melodic-devel @ 8fee5e30,
// fanuc_m6ib_support (BSD, TU Delft Robotics Institute): OPW parameters from
// config/opw_parameters_m6ib.yaml, limits and speeds from urdf/m6ib_macro.xacro
// (Maintenance Manual B-81545EN/01, normal range). J23_factor = 1 from
// launch/robot_interface_streaming_m6ib.launch.
RobotModel arcmate100ib() {
  RobotModel r;
  r.name = "arcmate100ib";
  r.opw = {0.150,
           -0.100,
           0.0,
           0.450,
           0.600,
           0.615,
           0.100,
           {0.0, 0.0, -kPi / 2, 0.0, 0.0, kPi},
           {1, 1, -1, -1, -1, -1}};
  r.lower_rad = {-2.9670, -1.5707, -2.9670, -3.3161, -2.4434, -6.2831};
  r.upper_rad = {2.9670, 2.7925, 2.9670, 3.3161, 2.4434, 6.2831};
  r.max_velocity_radps = {2.6179, 2.7925, 2.9670, 6.9813, 6.9813, 9.0757};
  r.max_acceleration_radps2 = ramp_accelerations(r.max_velocity_radps);
  r.controller.j23_factor = 1.0;
  r.T_base_controller = Pose(Eigen::Translation3d(0.0, 0.0, 0.450));  // URDF `base`: J2 height
  return r;
}

// ABB IRB 2400/10. OPW parameters: Jmeyer1292/opw_kinematics @ 8a32bda
// makeIrb2400_10() (Apache-2.0, tested there against IKFast); limits and
// speeds: ros-industrial/abb kinetic-devel @ 77db19bd
// abb_irb2400_support/urdf/irb2400.urdf (Apache-2.0, ABB data sheet).
RobotModel irb2400() {
  RobotModel r;
  r.name = "irb2400";
  r.opw = {0.100,
           -0.135,
           0.0,
           0.615,
           0.705,
           0.755,
           0.085,
           {0.0, 0.0, -kPi / 2, 0.0, 0.0, 0.0},
           {1, 1, 1, 1, 1, 1}};
  r.lower_rad = {-3.1416, -1.7453, -1.0472, -3.49, -2.0944, -6.9813};
  r.upper_rad = {3.1416, 1.9199, 1.1345, 3.49, 2.0944, 6.9813};
  r.max_velocity_radps = {2.618, 2.618, 2.618, 6.2832, 6.2832, 7.854};
  r.max_acceleration_radps2 = ramp_accelerations(r.max_velocity_radps);
  return r;
}

// KUKA KR 6 R700 sixx. ros-industrial/kuka_experimental melodic-devel @
// e78bbd15, kuka_kr6_support (BSD per package.xml, Apache-2.0 LICENSE): OPW
// parameters from config/opw_kinematics_kr6r700sixx.yaml (its J2 offset
// -1.57079632679 written here as exactly -pi/2, as the xacro's radians(90)),
// limits and speeds from urdf/kr6r700sixx_macro.xacro.
RobotModel kr6r700sixx() {
  RobotModel r;
  r.name = "kr6r700sixx";
  r.opw = {0.025,
           -0.035,
           0.0,
           0.400,
           0.315,
           0.365,
           0.080,
           {0.0, -kPi / 2, 0.0, 0.0, 0.0, 0.0},
           {-1, 1, 1, -1, 1, -1}};
  r.lower_rad = {-170 * kDeg, -190 * kDeg, -120 * kDeg, -185 * kDeg, -120 * kDeg, -350 * kDeg};
  r.upper_rad = {170 * kDeg, 45 * kDeg, 156 * kDeg, 185 * kDeg, 120 * kDeg, 350 * kDeg};
  r.max_velocity_radps = {360 * kDeg, 300 * kDeg, 360 * kDeg, 381 * kDeg, 388 * kDeg, 615 * kDeg};
  r.max_acceleration_radps2 = ramp_accelerations(r.max_velocity_radps);
  return r;
}

struct Entry {
  const char* name;
  RobotModel (*make)();
};
constexpr Entry kPresets[] = {
    {"arcmate100ib", arcmate100ib},    {"m6ib", arcmate100ib},
    {"fanuc_m6ib", arcmate100ib},      {"irb2400", irb2400},
    {"abb_irb2400", irb2400},          {"kr6r700sixx", kr6r700sixx},
    {"kuka_kr6r700sixx", kr6r700sixx},
};

}  // namespace

std::vector<std::string> robot_preset_names() {
  std::vector<std::string> names;
  for (const Entry& e : kPresets) names.emplace_back(e.name);
  return names;
}

RobotModel robot_preset(std::string_view name) {
  for (const Entry& e : kPresets)
    if (name == e.name) return e.make();
  std::string known;
  for (const Entry& e : kPresets) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw OptionError("robot", "unknown robot '" + std::string(name) + "'; use one of " + known +
                                 " or a robot YAML file");
}

RobotModel load_robot(const std::string& name_or_path) {
  for (const Entry& e : kPresets)
    if (name_or_path == e.name) return e.make();
  std::error_code ec;
  if (std::filesystem::is_regular_file(name_or_path, ec)) return read_robot_yaml(name_or_path);
  // A path (it has a folder or a file extension) that is not there.
  const std::filesystem::path p = name_or_path;
  if (p.has_parent_path() || p.has_extension())
    throw FileError(name_or_path, "no such robot file (and not a preset name)");
  return robot_preset(name_or_path);  // throws, naming the presets
}

}  // namespace nde5d::kin
