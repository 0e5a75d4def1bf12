#include "nde5d/motion/cell.hpp"

#include <cmath>
#include <utility>

#include "nde5d/core/error.hpp"

namespace nde5d::motion {

struct Cell::Impl {
  std::vector<std::string> names;
  std::vector<Mesh> meshes;
  std::vector<raycast::Scene> scenes;
};

Cell::Cell(Mesh part, std::vector<NamedMesh> obstacles) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.names.push_back("part");
  s.meshes.push_back(std::move(part));
  for (NamedMesh& o : obstacles) {
    s.names.push_back(o.name);
    s.meshes.push_back(std::move(o.mesh));
  }
  for (size_t i = 0; i < s.meshes.size(); ++i) {
    if (s.meshes[i].empty()) throw InputError(s.names[i] + ": mesh has no triangles");
    s.scenes.emplace_back(s.meshes[i]);
  }
}

Cell::~Cell() = default;
Cell::Cell(Cell&&) noexcept = default;
Cell& Cell::operator=(Cell&&) noexcept = default;

int Cell::body_count() const { return static_cast<int>(impl_->meshes.size()); }
const std::string& Cell::name(int body) const { return impl_->names.at(body); }
const Mesh& Cell::mesh(int body) const { return impl_->meshes.at(body); }
const raycast::Scene& Cell::scene(int body) const { return impl_->scenes.at(body); }

SignedDistance Cell::signed_distance(int body, const Eigen::Vector3d& p, double radius_m) const {
  const raycast::ClosestPoint c = impl_->scenes[body].closest_point(p, radius_m);
  SignedDistance out;
  if (c.face < 0) return out;
  out.is_near = true;
  out.point = c.point;
  out.distance_m = c.distance;
  // The closest point lies inside a face exactly when p - q is along the
  // face's normal; then the normal tells the side. At an edge or a vertex
  // (or when p is on the surface) it does not, and the side stays unknown.
  // The tolerance covers the single-precision copy of the mesh in the scene.
  const Eigen::Vector3d n = face_normal_area(impl_->meshes[body], c.face).normalized();
  const double along = (p - c.point).dot(n);
  if (c.distance > 1e-7 && std::abs(along) >= (1.0 - 1e-4) * c.distance)
    out.side = along < 0.0 ? -1 : 1;
  return out;
}

bool Cell::is_inside(int body, const Eigen::Vector3d& p, const Eigen::Vector3d& direction) const {
  raycast::Ray ray;
  ray.origin = p;
  ray.direction = direction;
  const raycast::Hit hit = impl_->scenes[body].intersect(ray);
  if (!hit.is_hit()) return false;
  return direction.dot(face_normal_area(impl_->meshes[body], hit.face)) > 0.0;
}

}  // namespace nde5d::motion
