#pragma once
// A serial joint chain read from a URDF, for forward kinematics only: the
// reference a compiled-in OPW preset is checked against.

#include <string>
#include <vector>

#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/joints.hpp"
#include "nde5d/kin/opw.hpp"

namespace nde5d::kin {

/// A `<collision>` mesh of a link: the file (resolved against the URDF's
/// folder; `package://` URIs are not resolved) and its pose and scale in
/// the link's frame.
struct UrdfCollisionMesh {
  std::string path;
  Pose T_link_mesh = Pose::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
};

/// One joint of the chain, in its parent link's frame.
struct UrdfJoint {
  std::string name;
  Pose T_parent_joint = Pose::Identity();  ///< the joint's <origin>
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  bool is_fixed = false;  ///< fixed joints carry a transform only
  double lower_rad = 0.0, upper_rad = 0.0, max_velocity_radps = 0.0;
  std::string child_link;                       ///< the link the joint moves
  std::vector<UrdfCollisionMesh> child_meshes;  ///< that link's collision meshes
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

/// The chain of an OPW arm built from its seven lengths and joint
/// convention: joint k's frame sits on axis k (axis 4's at the wrist
/// centre, as 5's and 6's), the tip is the flange. An FK computed along it
/// shares no code with the closed-form opw_forward it must agree with.
UrdfChain opw_chain(const OpwParameters& p);

/// T_base_link for each actuated joint's child link (the frame right after
/// the joint turned by q[k]), then the tip: seven poses.
/// Requires actuated_count() == 6 (throws InputError otherwise).
std::vector<Pose> urdf_link_poses(const UrdfChain& chain, const Joints& q);

/// T_base_tip for the chain's actuated joints taking `q` in order (radians).
/// Requires actuated_count() == 6 (throws InputError otherwise).
Pose urdf_forward(const UrdfChain& chain, const Joints& q);

}  // namespace nde5d::kin
