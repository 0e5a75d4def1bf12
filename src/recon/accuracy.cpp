#include "nde5d/recon/accuracy.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <random>

#include "nde5d/core/error.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::recon {

std::vector<Eigen::Vector3d> sample_surface(const Mesh& mesh, int n, unsigned seed) {
  if (mesh.triangles.empty()) throw InputError("sample_surface: the mesh has no triangles");
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0.0;
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    total += face_normal_area(mesh, static_cast<int>(f)).norm() / 2;
    cumulative[f] = total;
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<size_t>(std::max(n, 0)));
  for (int i = 0; i < n; ++i) {
    const size_t f =
        static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) -
                            cumulative.begin());
    const Eigen::Vector3i& t = mesh.triangles[std::min(f, mesh.triangles.size() - 1)];
    double a = u(rng), b = u(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const Eigen::Vector3d& p0 = mesh.vertices[static_cast<size_t>(t[0])];
    out.push_back(p0 + a * (mesh.vertices[static_cast<size_t>(t[1])] - p0) +
                  b * (mesh.vertices[static_cast<size_t>(t[2])] - p0));
  }
  return out;
}

DistanceStats distances_to(const std::vector<Eigen::Vector3d>& points, const Mesh& surface) {
  if (surface.triangles.empty()) throw InputError("distances_to: the surface has no triangles");
  const raycast::Scene scene(surface);
  std::vector<double> d(points.size());
  tbb::parallel_for(size_t{0}, points.size(),
                    [&](size_t i) { d[i] = scene.closest_point(points[i]).distance; });
  DistanceStats s;
  s.samples = d.size();
  if (d.empty()) return s;
  for (double x : d) s.mean_m += x;
  s.mean_m /= static_cast<double>(d.size());
  std::sort(d.begin(), d.end());
  s.p95_m = d[(d.size() - 1) * 95 / 100];
  s.max_m = d.back();
  return s;
}

Accuracy compare(const Mesh& reconstruction, const Mesh& truth, int samples, double far_m,
                 unsigned seed) {
  if (samples < 1) throw InputError("compare: samples must be >= 1");
  Accuracy a;
  const auto from_reconstruction = sample_surface(reconstruction, samples, seed);
  a.accuracy = distances_to(from_reconstruction, truth);
  a.completeness = distances_to(sample_surface(truth, samples, seed + 1), reconstruction);
  a.chamfer_m = (a.accuracy.mean_m + a.completeness.mean_m) / 2;
  a.hausdorff_m = std::max(a.accuracy.max_m, a.completeness.max_m);
  // Area-weighted samples: the fraction of samples far away is the fraction of area.
  const raycast::Scene scene(truth);
  size_t far = 0;
  for (const auto& p : from_reconstruction) far += scene.closest_point(p).distance > far_m ? 1 : 0;
  a.area_fraction_far = static_cast<double>(far) / static_cast<double>(from_reconstruction.size());
  return a;
}

}  // namespace nde5d::recon
