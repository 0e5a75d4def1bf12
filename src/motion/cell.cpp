#include "nde5d/motion/cell.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "nde5d/core/error.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::motion {

// The faces around each vertex, as one array in vertex order (a CSR index:
// a vector per vertex costs an allocation each on a 10M-triangle part).
// Kept, after the folds are found, only for the vertices of folded faces
// (`vertices`, sorted), the only ones signed_distance asks about.
struct VertexFaces {
  bool is_every_vertex = true;
  std::vector<int> vertices;  // with !is_every_vertex: the vertices kept, sorted
  std::vector<size_t> start;  // faces of the i-th vertex: faces[start[i] .. start[i + 1])
  std::vector<int> faces;
  [[nodiscard]] std::span<const int> of(int v) const {
    size_t i = static_cast<size_t>(v);
    if (!is_every_vertex) {
      const auto it = std::lower_bound(vertices.begin(), vertices.end(), v);
      NDE5D_ASSERT(it != vertices.end() && *it == v);
      i = static_cast<size_t>(it - vertices.begin());
    }
    return {faces.data() + start[i], start[i + 1] - start[i]};
  }
};

struct Cell::Impl {
  std::vector<std::string> names;
  std::vector<Mesh> meshes;
  std::vector<raycast::Scene> scenes;
  // Per body: the faces around each vertex, and per face whether a face
  // sharing a vertex with it faces the other way (normals more than 90
  // degrees apart: a sharp crease or a face folded back over its neighbour).
  std::vector<VertexFaces> vertex_faces;
  std::vector<std::vector<char>> folded;
  double round_off_m = 0.0;
};

namespace {

void index_folds(const Mesh& mesh, VertexFaces& vf, std::vector<char>& folded) {
  const size_t faces = mesh.triangles.size();
  vf.start.assign(mesh.vertices.size() + 1, 0);
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++vf.start[static_cast<size_t>(t[k]) + 1];
  for (size_t v = 0; v < mesh.vertices.size(); ++v) vf.start[v + 1] += vf.start[v];
  vf.faces.resize(3 * faces);
  std::vector<size_t> next(vf.start.begin(), vf.start.end() - 1);
  for (size_t f = 0; f < faces; ++f)
    for (int k = 0; k < 3; ++k)
      vf.faces[next[static_cast<size_t>(mesh.triangles[f][k])]++] = static_cast<int>(f);
  std::vector<Eigen::Vector3d> normal(faces);
  tbb::parallel_for(size_t{0}, faces, [&](size_t f) {
    normal[f] = face_normal_area(mesh, static_cast<int>(f)).normalized();
  });
  folded.assign(faces, 0);
  tbb::parallel_for(size_t{0}, faces, [&](size_t f) {
    for (int k = 0; k < 3 && folded[f] == 0; ++k)
      for (const int g : vf.of(mesh.triangles[f][k]))
        if (normal[f].dot(normal[static_cast<size_t>(g)]) < 0.0) {
          folded[f] = 1;
          break;
        }
  });
  // Only the folded faces' vertices are looked up later (160 MB less at
  // the peak of a 10M-triangle part with no fold).
  VertexFaces kept;
  kept.is_every_vertex = false;
  for (size_t f = 0; f < faces; ++f)
    if (folded[f] != 0)
      for (int k = 0; k < 3; ++k) kept.vertices.push_back(mesh.triangles[f][k]);
  std::sort(kept.vertices.begin(), kept.vertices.end());
  kept.vertices.erase(std::unique(kept.vertices.begin(), kept.vertices.end()), kept.vertices.end());
  kept.start.push_back(0);
  for (const int v : kept.vertices) {
    const std::span<const int> around = vf.of(v);
    kept.faces.insert(kept.faces.end(), around.begin(), around.end());
    kept.start.push_back(kept.faces.size());
  }
  vf = std::move(kept);
}

}  // namespace

Cell::Cell(Mesh part, std::vector<NamedMesh> obstacles)
    : Cell(std::move(part), std::nullopt, std::move(obstacles)) {}

Cell::Cell(Mesh part, std::optional<raycast::Scene> part_scene, std::vector<NamedMesh> obstacles)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.names.push_back("part");
  s.meshes.push_back(std::move(part));
  for (NamedMesh& o : obstacles) {
    s.names.push_back(o.name);
    s.meshes.push_back(std::move(o.mesh));
  }
  for (size_t i = 0; i < s.meshes.size(); ++i) {
    if (s.meshes[i].empty()) throw InputError(s.names[i] + ": mesh has no triangles");
    if (i == 0) {
      // Float round-off at the part's size, with a margin (Embree casts in float).
      const auto [lo, hi] = bounding_box(s.meshes[0]);
      s.round_off_m = 64.0 * std::numeric_limits<float>::epsilon() *
                      std::max({lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff(), 1.0});
    }
    if (i == 0 && part_scene) {
      NDE5D_ASSERT(part_scene->triangle_count() == s.meshes[0].triangles.size());
      s.scenes.push_back(std::move(*part_scene));
    } else {
      s.scenes.emplace_back(s.meshes[i]);
    }
    s.vertex_faces.emplace_back();
    s.folded.emplace_back();
    index_folds(s.meshes[i], s.vertex_faces.back(), s.folded.back());
  }
}

Cell::~Cell() = default;
Cell::Cell(Cell&&) noexcept = default;
Cell& Cell::operator=(Cell&&) noexcept = default;

int Cell::body_count() const { return static_cast<int>(impl_->meshes.size()); }
const std::string& Cell::name(int body) const { return impl_->names.at(body); }
const Mesh& Cell::mesh(int body) const { return impl_->meshes.at(body); }
const raycast::Scene& Cell::scene(int body) const { return impl_->scenes.at(body); }
double Cell::round_off_m() const { return impl_->round_off_m; }

Mesh Cell::release_part() && {
  Mesh part = std::move(impl_->meshes.at(0));
  impl_.reset();
  return part;
}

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
  const Mesh& mesh = impl_->meshes[body];
  const auto side_of = [&](int face, const Eigen::Vector3d& q, double distance) {
    const double along = (p - q).dot(face_normal_area(mesh, face).normalized());
    if (distance > 1e-7 && std::abs(along) >= (1.0 - 1e-4) * distance) return along < 0.0 ? -1 : 1;
    return 0;
  };
  out.side = side_of(c.face, c.point, c.distance);
  // A face folded back over its neighbour (a sliver a mesh simplifier turned
  // over) puts two faces at the same closest point with opposite normals;
  // which one the query returns is arbitrary, so the side is unknown there
  // and left to the caller like at an edge.
  if (out.side != 0 && impl_->folded[body][c.face] != 0) {
    const double tolerance_m = 1e-6 + 1e-4 * c.distance;
    for (int k = 0; k < 3 && out.side != 0; ++k)
      for (const int g : impl_->vertex_faces[body].of(mesh.triangles[c.face][k])) {
        if (g == c.face) continue;
        const Eigen::Vector3i& t = mesh.triangles[g];
        const Eigen::Vector3d q = raycast::closest_point_on_triangle(
            p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
        const double d = (p - q).norm();
        if (d <= c.distance + tolerance_m && side_of(g, q, d) == -out.side) {
          out.side = 0;
          break;
        }
      }
  }
  // At an edge or a vertex (a ridge's crest, a fold) the sample itself
  // decides, by a ray from it away from its closest point: from inside it
  // runs through the solid and meets a face from behind. (A side carried
  // along a chain of samples goes wrong where the chain leaves the part
  // through a convex ridge.)
  if (out.side == 0 && c.distance > 1e-7)
    out.side = is_inside(body, p, (p - c.point) / c.distance) ? -1 : 1;
  return out;
}

LineDepth Cell::line_depth(const Eigen::Vector3d& p, const Eigen::Vector3d& q, double limit,
                           const Eigen::Vector3d& back, double radius_m, double min_span_m) const {
  LineDepth out;
  const auto signed_at = [&](const Eigen::Vector3d& x) {
    const SignedDistance sd = signed_distance(0, x, radius_m);
    ++out.queries;
    int side = sd.side;
    if (side == 0) {  // on the surface, or farther than the radius
      if (sd.is_near) return sd.distance_m;
      side = is_inside(0, x, back) ? -1 : 1;
      ++out.queries;
    }
    return side * (sd.is_near ? sd.distance_m : radius_m);
  };
  struct Span {
    Eigen::Vector3d a, b;
    double sa, sb;
  };
  std::vector<Span> spans = {{p, q, signed_at(p), signed_at(q)}};
  out.where = p;
  while (!spans.empty()) {
    const Span sp = spans.back();
    spans.pop_back();
    const double length = (sp.b - sp.a).norm();
    const double bound = 0.5 * (sp.sa + sp.sb - length);
    if (bound >= limit) continue;
    const double end = std::min(sp.sa, sp.sb);
    if (end < limit || length <= min_span_m) {
      const double depth = end < limit ? end : bound;
      if (depth < out.depth_m) {
        out.depth_m = depth;
        out.where = sp.sa <= sp.sb ? sp.a : sp.b;
      }
      continue;
    }
    const Eigen::Vector3d m = 0.5 * (sp.a + sp.b);
    const double sm = signed_at(m);
    spans.push_back({sp.a, m, sp.sa, sm});
    spans.push_back({m, sp.b, sm, sp.sb});
  }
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
