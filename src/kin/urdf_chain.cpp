// URDF chains through liburdfdom. Only its parser is used; the transforms are
// recomposed here in Eigen so the comparison with OPW is independent of any
// third-party kinematics.

#include "nde5d/kin/urdf_chain.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "nde5d/core/error.hpp"

namespace nde5d::kin {

int UrdfChain::actuated_count() const {
  return static_cast<int>(
      std::count_if(joints.begin(), joints.end(), [](const UrdfJoint& j) { return !j.is_fixed; }));
}

UrdfChain read_urdf_chain(const std::string& path, const std::string& base_link,
                          const std::string& tip_link) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open URDF file");
  std::stringstream text;
  text << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text.str());
  if (!model) throw FileError(path, "not a valid URDF (the parser rejected it)");
  if (!model->getLink(base_link)) throw FileError(path, "no link named '" + base_link + "'");
  urdf::LinkConstSharedPtr link = model->getLink(tip_link);
  if (!link) throw FileError(path, "no link named '" + tip_link + "'");

  UrdfChain chain;
  while (link->name != base_link) {
    const urdf::JointSharedPtr& j = link->parent_joint;
    if (!j) throw FileError(path, "link '" + tip_link + "' is not below '" + base_link + "'");
    UrdfJoint out;
    out.name = j->name;
    const urdf::Pose& o = j->parent_to_joint_origin_transform;
    out.T_parent_joint = Pose::Identity();
    out.T_parent_joint.translation() = Eigen::Vector3d(o.position.x, o.position.y, o.position.z);
    out.T_parent_joint.linear() =
        Eigen::Quaterniond(o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z)
            .normalized()
            .toRotationMatrix();
    out.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
    if (j->type == urdf::Joint::FIXED) {
      out.is_fixed = true;
    } else if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      if (out.axis.norm() < 1e-12) throw FileError(path, "joint '" + j->name + "' has a zero axis");
      out.axis.normalize();
      if (j->limits) {
        out.lower_rad = j->limits->lower;
        out.upper_rad = j->limits->upper;
        out.max_velocity_radps = j->limits->velocity;
      }
    } else {
      throw FileError(path, "joint '" + j->name + "' is neither revolute nor fixed");
    }
    out.child_link = link->name;
    for (const urdf::CollisionSharedPtr& c : link->collision_array) {
      if (!c || !c->geometry || c->geometry->type != urdf::Geometry::MESH) continue;
      const auto& m = static_cast<const urdf::Mesh&>(*c->geometry);
      UrdfCollisionMesh mesh;
      const std::filesystem::path file = m.filename;
      mesh.path = file.is_relative() ? (std::filesystem::path(path).parent_path() / file).string()
                                     : file.string();
      const urdf::Pose& g = c->origin;
      mesh.T_link_mesh.translation() = Eigen::Vector3d(g.position.x, g.position.y, g.position.z);
      mesh.T_link_mesh.linear() =
          Eigen::Quaterniond(g.rotation.w, g.rotation.x, g.rotation.y, g.rotation.z)
              .normalized()
              .toRotationMatrix();
      mesh.scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
      out.child_meshes.push_back(mesh);
    }
    chain.joints.push_back(out);
    link = model->getLink(j->parent_link_name);
    if (!link) throw FileError(path, "joint '" + j->name + "' has no parent link");
  }
  std::reverse(chain.joints.begin(), chain.joints.end());
  return chain;
}

namespace {

void require_six(const UrdfChain& chain) {
  if (chain.actuated_count() != 6)
    throw InputError("URDF chain has " + std::to_string(chain.actuated_count()) +
                     " actuated joints, expected 6");
}

}  // namespace

UrdfChain opw_chain(const OpwParameters& p) {
  // theta = sign * q - offset: turning by sign * q about the axis, then by
  // -offset about the same axis (the two commute).
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), y = Eigen::Vector3d::UnitY();
  const std::array<Eigen::Vector3d, 6> axes = {z, y, y, z, y, z};
  const std::array<Eigen::Vector3d, 6> origins = {
      Eigen::Vector3d::Zero(),       Eigen::Vector3d(p.a1_m, p.b_m, p.c1_m),
      Eigen::Vector3d(0, 0, p.c2_m), Eigen::Vector3d(p.a2_m, 0, p.c3_m),
      Eigen::Vector3d::Zero(),       Eigen::Vector3d::Zero()};
  UrdfChain chain;
  for (int k = 0; k < 6; ++k) {
    UrdfJoint j;
    j.name = "joint_" + std::to_string(k + 1);
    j.T_parent_joint = Pose::Identity();
    j.T_parent_joint.translation() = origins[k];
    j.T_parent_joint.linear() = Eigen::AngleAxisd(-p.offsets_rad[k], axes[k]).toRotationMatrix();
    j.axis = p.sign_corrections[k] * axes[k];
    chain.joints.push_back(j);
  }
  UrdfJoint flange;
  flange.name = "joint_6-flange";
  flange.is_fixed = true;
  flange.T_parent_joint.translation() = Eigen::Vector3d(0, 0, p.c4_m);
  chain.joints.push_back(flange);
  return chain;
}

std::vector<Pose> urdf_link_poses(const UrdfChain& chain, const Joints& q) {
  require_six(chain);
  std::vector<Pose> links;
  links.reserve(7);
  Pose T = Pose::Identity();
  int i = 0;
  for (const UrdfJoint& j : chain.joints) {
    T = T * j.T_parent_joint;
    if (!j.is_fixed) {
      T = T * Eigen::AngleAxisd(q[i++], j.axis);
      links.push_back(T);
    }
  }
  links.push_back(T);
  return links;
}

Pose urdf_forward(const UrdfChain& chain, const Joints& q) {
  require_six(chain);
  Pose T = Pose::Identity();
  int i = 0;
  for (const UrdfJoint& j : chain.joints) {
    T = T * j.T_parent_joint;
    if (!j.is_fixed) T = T * Eigen::AngleAxisd(q[i++], j.axis);
  }
  return T;
}

}  // namespace nde5d::kin
