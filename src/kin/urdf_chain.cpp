// URDF chains through liburdfdom. Only its parser is used; the transforms are
// recomposed here in Eigen so the comparison with OPW is independent of any
// third-party kinematics.

#include "nde5d/kin/urdf_chain.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "nde5d/core/error.hpp"

namespace nde5d::kin {

int UrdfChain::actuated_count() const {
  return static_cast<int>(
      std::count_if(joints.begin(), joints.end(), [](const UrdfJoint& j) { return !j.is_fixed; }));
}

namespace {

// Where `text` stops being UTF-8 (its size when it is). TinyXML 2.6, under
// liburdfdom, steps over a multi-byte character by its lead byte alone, so a
// stray lead byte walks it past the end of the text (a heap overflow in
// TiXmlComment::Parse, fuzz/regressions/urdf/crash-2de1fc45...).
size_t utf8_end(std::string_view text) {
  size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    const size_t n = c < 0x80             ? 1
                     : (c & 0xE0) == 0xC0 ? 2
                     : (c & 0xF0) == 0xE0 ? 3
                     : (c & 0xF8) == 0xF0 ? 4
                                          : 0;
    if (n == 0 || (n == 2 && c < 0xC2) || i + n > text.size()) return i;
    for (size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return i;
    i += n;
  }
  return i;
}

}  // namespace

UrdfChain read_urdf_chain(const std::string& path, const std::string& base_link,
                          const std::string& tip_link) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open URDF file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (const size_t bad = utf8_end(text); bad != text.size())
    throw FileError(
        path, "line " +
                  std::to_string(
                      1 + std::count(text.begin(), text.begin() + static_cast<long>(bad), '\n')) +
                  ": not UTF-8 (byte " + std::to_string(bad) + ")");
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  if (!model) throw FileError(path, "not a valid URDF (the parser rejected it)");
  // liburdfdom accepts joints that form a loop (a link that is its own
  // ancestor); its links then own each other through child_links, so the
  // model would never be freed. Drop those links when leaving.
  struct BreakCycles {
    urdf::ModelInterface& model;
    ~BreakCycles() {
      for (auto& entry : model.links_)
        if (entry.second) entry.second->child_links.clear();
    }
  } break_cycles{*model};
  if (!model->getLink(base_link)) throw FileError(path, "no link named '" + base_link + "'");
  urdf::LinkConstSharedPtr link = model->getLink(tip_link);
  if (!link) throw FileError(path, "no link named '" + tip_link + "'");

  UrdfChain chain;
  while (link->name != base_link) {
    const urdf::JointSharedPtr& j = link->parent_joint;
    if (!j) throw FileError(path, "link '" + tip_link + "' is not below '" + base_link + "'");
    // A walk longer than the model has links has come round a loop.
    if (chain.joints.size() >= model->links_.size())
      throw FileError(path, "the joints above link '" + tip_link + "' form a loop (through '" +
                                link->name + "'), never reaching '" + base_link + "'");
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
