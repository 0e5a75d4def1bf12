#pragma once
// How close a reconstruction is to the truth, both ways: accuracy (the
// reconstruction's points measured against the truth) and completeness (the
// truth's points against the reconstruction). Distances come from our own
// Embree point queries: Debian's Open3D 0.16.1 ComputeDistance can abort on
// an Eigen assertion.

#include <vector>

#include "nde5d/core/mesh.hpp"

namespace nde5d::recon {

struct DistanceStats {
  double mean_m = 0.0;
  double p95_m = 0.0;
  double max_m = 0.0;
  size_t samples = 0;
};

struct Accuracy {
  DistanceStats accuracy;          ///< reconstruction -> truth
  DistanceStats completeness;      ///< truth -> reconstruction
  double chamfer_m = 0.0;          ///< mean of the two means
  double hausdorff_m = 0.0;        ///< larger of the two maxima
  double area_fraction_far = 0.0;  ///< of the reconstruction, farther than `far_m` from the truth
};

/// `n` points on the mesh, area-weighted, deterministic for a seed.
std::vector<Eigen::Vector3d> sample_surface(const Mesh& mesh, int n, unsigned seed);

/// Distances from each point to the nearest point of `surface`.
DistanceStats distances_to(const std::vector<Eigen::Vector3d>& points, const Mesh& surface);

/// Both-way comparison from `samples` points on each mesh. Throws InputError
/// for an empty mesh or samples < 1.
Accuracy compare(const Mesh& reconstruction, const Mesh& truth, int samples, double far_m,
                 unsigned seed = 1);

}  // namespace nde5d::recon
