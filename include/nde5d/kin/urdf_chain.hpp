#pragma once
// A serial joint chain read from a URDF, for forward kinematics only: the
// reference a compiled-in OPW preset is checked against.

#include <string>
#include <vector>

#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/joints.hpp"

namespace nde5d::kin {

/// One joint of the chain, in its parent link's frame.
struct UrdfJoint {
  std::string name;
  Pose T_parent_joint = Pose::Identity();  ///< the joint's <origin>
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  bool is_fixed = false;  ///< fixed joints carry a transform only
  double lower_rad = 0.0, upper_rad = 0.0, max_velocity_radps = 0.0;
};

/// The joints from `base_link` down to `tip_link`, root first.
struct UrdfChain {
  std::vector<UrdfJoint> joints;
  [[nodiscard]] int actuated_count() const;
};

/// Reads `path` and extracts the chain from `base_link` to `tip_link`.
/// Throws FileError naming the path when the file cannot be read or parsed,
/// a link is missing, the tip is not below the base, or a joint on the way is
/// not revolute or fixed.
UrdfChain read_urdf_chain(const std::string& path, const std::string& base_link = "base_link",
                          const std::string& tip_link = "tool0");

/// T_base_tip for the chain's actuated joints taking `q` in order (radians).
/// Requires actuated_count() == 6 (throws InputError otherwise).
Pose urdf_forward(const UrdfChain& chain, const Joints& q);

}  // namespace nde5d::kin
