#pragma once
// The whole arm as the certificate sees it, and the motion a solved program
// commands it to make (docs/motion.md, "The arm and the motion as
// commanded").
//
// Links are posed along a joint chain (kin::UrdfChain: read from the
// robot's URDF, or built from its OPW lengths), never through the inverse
// kinematics that made the joints, so an IK error cannot hide a collision.
// Each checked link is a set of capsules in its frame; the probe (the tool
// link) is the capsule of safety.hpp and keeps its own rules.
//
// Sampling: consecutive samples of a move are taken so that no point of
// any link or of the probe moves more than the arm's sampling bound between
// them. A joint step dq moves a point by at most sum_k |dq_k| * reach_k,
// where reach_k bounds the distance of every point beyond joint k from its
// axis in any configuration (the sum of the chain's link offsets beyond k
// plus the largest extent of a body from its own frame).

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/kin/frames.hpp"
#include "nde5d/kin/robot.hpp"
#include "nde5d/kin/urdf_chain.hpp"
#include "nde5d/motion/commanded.hpp"
#include "nde5d/motion/safety.hpp"

namespace nde5d::motion {

/// The segment a-b swept by a ball: metres, in its link's frame.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

/// A checked body of the arm: capsules, or a collision mesh (checked with
/// FCL), in its frame.
struct ArmLink {
  std::string name;  ///< as reports name it: "link_2", ..., "probe"
  int frame = 0;     ///< index into kin::urdf_link_poses (0..5 after joints 1..6, 6 the flange)
  std::vector<Capsule> capsules;
  Mesh mesh;  ///< empty for a link of capsules
};

/// The arm standing in the cell.
struct ArmModel {
  kin::UrdfChain chain;
  kin::CellFrames frames;
  /// The links, then the probe last (its capsule around the tool's -z axis,
  /// from the face to the flange end).
  std::vector<ArmLink> links;
  /// Index pairs into `links` checked against each other (self-collision):
  /// every pair at least three joints apart, minus the allowed ones.
  std::vector<std::pair<int, int>> self_pairs;
  /// Per joint: the farthest any point of the bodies beyond it can be from
  /// its axis (m).
  std::array<double, 6> reach_m{};
  /// How the links were made, for the report.
  std::string geometry;

  [[nodiscard]] int probe() const { return static_cast<int>(links.size()) - 1; }
};

/// Capsules from an OPW arm's lengths, for a model without collision
/// meshes: the shoulder (axis 1 to axis 2), the upper arm (axis 2 to 3), the
/// forearm with its elbow offset (axis 3 to the wrist centre) and the wrist
/// (the wrist centre to the flange). Radii: 12 % of the upper arm's length
/// for the shoulder and upper arm, 10 % of the forearm's for the forearm,
/// 60 % of that for the wrist; the report states them. `allowed` names link
/// pairs never to check against each other ("link_3", "probe").
/// Throws OptionError naming "robot.allowed_collisions" for an unknown link.
ArmModel arm_from_kinematics(const kin::RobotModel& robot, const kin::CellFrames& frames,
                             const ProbeModel& probe,
                             const std::vector<std::pair<std::string, std::string>>& allowed = {});

/// The arm of a URDF chain with its links' collision meshes (`meshes[k]`:
/// the mesh of joint k's child link, in that link's frame, or empty), and
/// the probe. Links are named as the URDF names them. Throws OptionError
/// naming "robot.allowed_collisions" for an unknown link.
ArmModel arm_from_meshes(const kin::UrdfChain& chain, const std::vector<Mesh>& meshes,
                         const kin::CellFrames& frames, const ProbeModel& probe,
                         const std::vector<std::pair<std::string, std::string>>& allowed = {});

/// Whether `name` is one of the links arm_from_kinematics makes (link_1,
/// link_2, link_3, link_5, probe).
bool is_arm_link_name(const std::string& name);

/// World poses of the chain's frames (kin::urdf_link_poses, then placed by
/// the base): seven poses, the flange last.
std::vector<Pose> world_link_poses(const ArmModel& arm, const kin::Joints& q);

/// The tool pose in the world for joints `q`, along the chain.
Pose world_tool_pose(const ArmModel& arm, const kin::Joints& q);

/// A solved path as the program commands it.
struct CommandedPath {
  ArmModel arm;
  kin::RobotModel robot;  ///< inverse kinematics along linear moves
  /// Per waypoint: the solved joints (model convention), absent where the
  /// waypoint is unreachable.
  std::vector<std::optional<kin::Joints>> q;
  std::vector<CommandedMove> moves;  ///< per waypoint, the move into it
  /// The links' sampling bound (m), > 0 (robot.arm_sample_spacing).
  double arm_spacing_m = 0.005;
};

/// One move of a commanded path, sampled; `failure` says why it could not
/// be (empty when it was).
struct SampledMove {
  MoveSamples samples;
  /// The first (last) sample is waypoint i (i + 1) itself: no blend there.
  bool starts_at_waypoint = true, ends_at_waypoint = true;
  std::string failure;  ///< "waypoint 12 is unreachable", "the arm cannot follow ..."
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
};

/// Samples the move from waypoint i to i + 1 as commanded: from the middle
/// of the corner at i (its blend) to the middle of the corner at i + 1,
/// linear moves by inverse kinematics in the branch of the move's start,
/// joint moves linear in joint space, so that between consecutive samples
/// no point of a link moves more than `c.arm_spacing_m` and no point of the
/// probe's axis more than `probe_spacing_m`. The samples include both ends
/// (the first sample is where the move starts, not waypoint i when i is
/// blended).
SampledMove sample_commanded_move(const CommandedPath& c, size_t i, double probe_spacing_m,
                                  const ProbeModel& probe);

}  // namespace nde5d::motion
