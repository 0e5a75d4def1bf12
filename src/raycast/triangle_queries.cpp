#include <cmath>

#include "nde5d/raycast/scene.hpp"

namespace nde5d::raycast {

void refine_hit(const Mesh& mesh, const Ray& ray, Hit& hit) {
  if (!hit.is_hit()) return;
  const Eigen::Vector3i& tri = mesh.triangles[static_cast<size_t>(hit.face)];
  const Eigen::Vector3d& p0 = mesh.vertices[static_cast<size_t>(tri[0])];
  const Eigen::Vector3d e1 = mesh.vertices[static_cast<size_t>(tri[1])] - p0;
  const Eigen::Vector3d e2 = mesh.vertices[static_cast<size_t>(tri[2])] - p0;
  const Eigen::Vector3d pvec = ray.direction.cross(e2);
  const double det = e1.dot(pvec);
  if (std::abs(det) <= 1e-300) return;
  const Eigen::Vector3d tvec = ray.origin - p0;
  const Eigen::Vector3d qvec = tvec.cross(e1);
  hit.u = tvec.dot(pvec) / det;
  hit.v = ray.direction.dot(qvec) / det;
  hit.t = e2.dot(qvec) / det;
}

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Voronoi regions of the vertices, then the edges, then the face.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace nde5d::raycast
