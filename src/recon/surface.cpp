#include "nde5d/recon/surface.hpp"

#include "voxel_key.hpp"

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/utility/Logging.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include "nde5d/core/error.hpp"

namespace nde5d::recon {

namespace o3d = open3d::geometry;

namespace {

// Removes connected pieces smaller than `fraction` of the total area.
void remove_small_components(o3d::TriangleMesh& mesh, double fraction, SurfaceReport& r) {
  if (fraction <= 0 || mesh.triangles_.empty()) return;
  const auto [cluster_of, sizes, areas] = mesh.ClusterConnectedTriangles();
  double total = 0;
  for (double a : areas) total += a;
  std::vector<bool> remove(mesh.triangles_.size(), false);
  for (size_t t = 0; t < cluster_of.size(); ++t)
    remove[t] = areas[static_cast<size_t>(cluster_of[t])] < fraction * total;
  for (double a : areas) r.components_removed += a < fraction * total ? 1 : 0;
  for (bool b : remove) r.component_triangles_removed += b ? 1 : 0;
  mesh.RemoveTrianglesByMask(remove);
  mesh.RemoveUnreferencedVertices();
}

// Poisson closes the surface: past the data's edge it carries on and
// curls, and a distance trim loose enough to leave no holes inside the data
// leaves that curl too. Peeling from the border inward removes the vertices
// farther than `limit` from every point, as far as they reach; a sparse
// spot inside the data is not on the border and stays. Marks them in
// `remove` (which holds the earlier trims) and returns how many.
size_t peel_rim(const o3d::TriangleMesh& mesh, const std::vector<double>& distance, double limit,
                std::vector<bool>& remove) {
  const size_t n = mesh.vertices_.size();
  std::vector<std::vector<int>> neighbours(n);
  // An edge of a triangle with a removed vertex, or of one triangle only,
  // is on the border of what is left.
  std::unordered_map<std::uint64_t, int> edge_uses;
  const auto edge_key = [](int a, int b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) |
           static_cast<std::uint32_t>(std::max(a, b));
  };
  std::vector<bool> border(n, false);
  for (const Eigen::Vector3i& t : mesh.triangles_) {
    const bool gone = remove[static_cast<size_t>(t[0])] || remove[static_cast<size_t>(t[1])] ||
                      remove[static_cast<size_t>(t[2])];
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      neighbours[static_cast<size_t>(a)].push_back(b);
      if (gone) {
        border[static_cast<size_t>(a)] = true;
      } else {
        ++edge_uses[edge_key(a, b)];
      }
    }
  }
  for (const auto& [key, uses] : edge_uses)
    if (uses == 1) {
      border[static_cast<size_t>(key >> 32)] = true;
      border[static_cast<size_t>(key & 0xFFFFFFFFu)] = true;
    }
  std::vector<size_t> front;
  for (size_t v = 0; v < n; ++v)
    if (border[v] && !remove[v] && distance[v] > limit) front.push_back(v);
  size_t peeled = 0;
  for (size_t v : front) {
    if (remove[v]) continue;
    remove[v] = true;
    ++peeled;
  }
  while (!front.empty()) {
    std::vector<size_t> next;
    for (size_t v : front)
      for (int w : neighbours[v])
        if (!remove[static_cast<size_t>(w)] && distance[static_cast<size_t>(w)] > limit) {
          remove[static_cast<size_t>(w)] = true;
          ++peeled;
          next.push_back(static_cast<size_t>(w));
        }
    front = std::move(next);
  }
  return peeled;
}

// Bilateral projection (Fleishman et al. 2003, on points): each point moves
// along its normal by the weighted mean offset of its neighbours within
// `radius`, the weights falling with distance (sigma radius / 2) and with
// the offset itself (sigma `range`), so that a step or the far face of an
// edge, whose offsets are large, does not pull the point. Poisson follows
// its points closely; this is where the views' noise is averaged out.
void denoise_along_normals(o3d::PointCloud& cloud, double radius, double range, int iterations) {
  const double s2 = 2.0 * (0.5 * radius) * (0.5 * radius);
  const double r2 = 2.0 * range * range;
  for (int it = 0; it < iterations; ++it) {
    const o3d::KDTreeFlann tree(cloud);
    std::vector<Eigen::Vector3d> moved(cloud.points_.size());
    tbb::parallel_for(size_t{0}, cloud.points_.size(), [&](size_t i) {
      const Eigen::Vector3d& p = cloud.points_[i];
      const Eigen::Vector3d& n = cloud.normals_[i];
      std::vector<int> idx;
      std::vector<double> d2;
      tree.SearchRadius(p, radius, idx, d2);
      double sum = 0, weight = 0;
      for (size_t k = 0; k < idx.size(); ++k) {
        const auto j = static_cast<size_t>(idx[k]);
        const double offset = n.dot(cloud.points_[j] - p);
        // Neighbours facing away (the other side of a thin wall) are not this surface.
        const double facing = n.dot(cloud.normals_[j]);
        if (facing <= 0) continue;
        const double w = facing * std::exp(-d2[k] / s2 - offset * offset / r2);
        sum += w * offset;
        weight += w;
      }
      moved[i] = weight > 0 ? p + (sum / weight) * n : p;
    });
    cloud.points_ = std::move(moved);
  }
}

// How many voxels of side `voxel` the views' points fill: the point count
// VoxelDownSample would give, from sorted integer keys (Open3D's hash map
// took 1.3 s per call on 2.2 million points).
size_t count_voxels(const std::vector<View>& views, double voxel) {
  size_t n = 0;
  for (const View& v : views) n += v.cloud.points.size();
  std::vector<std::uint64_t> keys;
  keys.reserve(n);
  for (const View& v : views)
    for (const Eigen::Vector3d& p : v.cloud.points)
      keys.push_back(voxel_key((p / voxel).array().floor().cast<int>()));
  tbb::parallel_sort(keys.begin(), keys.end());
  return static_cast<size_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
}

}  // namespace

std::vector<bool> supported_points(const std::vector<Eigen::Vector3d>& points,
                                   const std::vector<Eigen::Vector3d>& normals, int neighbours,
                                   int support, double tolerance_m) {
  if (normals.size() != points.size())
    throw InputError("supported_points: " + std::to_string(points.size()) + " points but " +
                     std::to_string(normals.size()) + " normals");
  std::vector<bool> keep(points.size(), true);
  if (neighbours <= 0 || support <= 0 || points.empty()) return keep;
  o3d::PointCloud cloud;
  cloud.points_ = points;
  const o3d::KDTreeFlann tree(cloud);
  std::vector<Eigen::Vector3d> unit(normals.size());
  for (size_t i = 0; i < normals.size(); ++i) unit[i] = normals[i].normalized();
  std::vector<char> kept(points.size(), 0);  // vector<bool> is not safe to write in parallel
  tbb::parallel_for(size_t{0}, points.size(), [&](size_t i) {
    std::vector<int> idx;
    std::vector<double> d2;
    tree.SearchKNN(points[i], neighbours + 1, idx, d2);
    int found = 0;
    for (const int j : idx) {
      const auto q = static_cast<size_t>(j);
      if (q == i) continue;
      if (unit[q].dot(unit[i]) > 0.5 && std::abs(unit[q].dot(points[i] - points[q])) <= tolerance_m)
        ++found;
    }
    kept[i] = found >= support ? 1 : 0;
  });
  for (size_t i = 0; i < points.size(); ++i) keep[i] = kept[i] != 0;
  return keep;
}

Mesh reconstruct_surface(const std::vector<View>& views, const SurfaceOptions& o,
                         SurfaceReport* report, Progress* progress, const DataScale* scale) {
  const size_t steps = views.size() + 4;
  size_t step = 0;
  const auto advance = [&] { report_progress(progress, "surface", ++step, steps); };
  SurfaceReport local;
  SurfaceReport& r = report ? *report : local;
  r = {};
  if (scale) {
    r.scale = *scale;
  } else {
    r.scale = measure_scale(views);
  }
  // Lengths from the data (header); a view too small to measure leaves the
  // grid at the scale of a D435 at half a metre.
  const double spacing = r.scale.spacing_m > 0 ? r.scale.spacing_m : 0.0013;
  const double noise = r.scale.noise_m;
  r.voxel_m = o.voxel_m.value_or(0.75 * spacing);
  if (!o.voxel_m && o.max_points > 0) {
    // Points in voxels of a surface go as 1 / voxel^2 once the voxel is
    // coarser than the spacing, and more slowly below it: grow until they fit.
    for (int grow = 0; grow < 8; ++grow) {
      const size_t filled = count_voxels(views, r.voxel_m);
      if (filled <= o.max_points) break;
      r.voxel_m *= std::max(
          1.05, std::sqrt(static_cast<double>(filled) / static_cast<double>(o.max_points)));
      r.voxel_grown = true;
    }
  }
  const double grain = std::max(r.voxel_m, spacing);
  r.normal_radius_m = o.normal_radius_m.value_or(std::max(5.0 * grain, 8.0 * noise));
  r.max_distance_m = o.max_distance_m.value_or(std::max(2.0 * grain, 3.0 * noise));
  r.rim_distance_m = o.rim_distance_m.value_or(grain);
  open3d::utility::VerbosityContextManager quiet(open3d::utility::VerbosityLevel::Error);
  quiet.Enter();

  // Normals per view, oriented toward the camera that saw the points: the
  // only place where "outside" is known for sure.
  o3d::PointCloud merged;
  for (const View& v : views) {
    report_progress(progress, "surface", step++, steps);
    o3d::PointCloud pcd;
    pcd.points_ = v.cloud.points;
    if (pcd.points_.empty()) continue;
    r.input_points += pcd.points_.size();
    std::shared_ptr<o3d::PointCloud> down =
        r.voxel_m > 0 ? pcd.VoxelDownSample(r.voxel_m) : std::make_shared<o3d::PointCloud>(pcd);
    down->EstimateNormals(o3d::KDTreeSearchParamHybrid(r.normal_radius_m, 30));
    down->OrientNormalsTowardsCameraLocation(v.camera_position);
    merged += *down;
  }
  report_progress(progress, "surface", step, steps);
  if (merged.points_.size() < 100)
    throw InputError("reconstruct: " + std::to_string(merged.points_.size()) +
                     " points in all views; a surface needs at least 100");
  std::shared_ptr<o3d::PointCloud> cloud =
      r.voxel_m > 0 ? merged.VoxelDownSample(r.voxel_m) : std::make_shared<o3d::PointCloud>(merged);
  r.after_voxel = cloud->points_.size();
  for (auto& n : cloud->normals_) n.normalize();
  r.outlier_tolerance_m = o.outlier_tolerance_m.value_or(2.0 * std::max(noise, 0.25 * grain));
  {
    const std::vector<bool> keep =
        supported_points(cloud->points_, cloud->normals_, o.outlier_neighbours, o.outlier_support,
                         r.outlier_tolerance_m);
    std::vector<size_t> kept;
    for (size_t i = 0; i < keep.size(); ++i)
      if (keep[i]) kept.push_back(i);
    if (kept.size() < keep.size()) cloud = cloud->SelectByIndex(kept);
  }
  r.after_outliers = cloud->points_.size();
  if (cloud->points_.size() < 100) throw InputError("reconstruct: nothing left after cleaning");
  r.denoise_radius_m = o.denoise_radius_m.value_or(2.5 * grain);
  if (r.denoise_radius_m > 0)
    denoise_along_normals(*cloud, r.denoise_radius_m, 2.0 * std::max(noise, 0.25 * grain),
                          o.denoise_iterations);
  advance();

  // The octree spans 1.1 times the cloud's largest side; its finest cell
  // is at most the voxel, so that Poisson does not blur what the grid kept.
  const Eigen::Vector3d extent = cloud->GetMaxBound() - cloud->GetMinBound();
  r.poisson_depth = o.poisson_depth.value_or(
      std::clamp(static_cast<int>(std::ceil(std::log2(1.1 * extent.maxCoeff() / grain))), 6, 10));
  // One thread: Open3D 0.16.1's threaded solver sums in a different order on
  // every run, so the same job would not give the same mesh bytes.
  auto [poisson, density] = o3d::TriangleMesh::CreateFromPointCloudPoisson(
      *cloud, static_cast<size_t>(r.poisson_depth), 0.0f, 1.1f, false, 1);
  r.poisson_vertices = poisson->vertices_.size();
  advance();

  // Trim where Poisson extrapolated: low density, or far from any input point.
  std::vector<bool> remove(poisson->vertices_.size(), false);
  if (o.density_quantile > 0 && !density.empty()) {
    std::vector<double> sorted = density;
    const auto k = static_cast<size_t>(o.density_quantile * static_cast<double>(sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(k), sorted.end());
    const double cut = sorted[k];
    for (size_t i = 0; i < density.size(); ++i)
      if (density[i] < cut) {
        remove[i] = true;
        ++r.trimmed_by_density;
      }
  }
  // Each vertex's distance to the nearest point, for both distance trims.
  std::vector<double> distance(poisson->vertices_.size(), 0.0);
  if (r.max_distance_m > 0 || r.rim_distance_m > 0) {
    const o3d::KDTreeFlann tree(*cloud);
    const auto& vertices = poisson->vertices_;  // a binding is not captured by clang 14
    tbb::parallel_for(size_t{0}, vertices.size(), [&](size_t i) {
      std::vector<int> idx(1);
      std::vector<double> d2(1);
      distance[i] = tree.SearchKNN(vertices[i], 1, idx, d2) < 1
                        ? std::numeric_limits<double>::infinity()
                        : std::sqrt(d2[0]);
    });
  }
  if (r.max_distance_m > 0)
    for (size_t i = 0; i < poisson->vertices_.size(); ++i)
      if (!remove[i] && distance[i] > r.max_distance_m) {
        remove[i] = true;
        ++r.trimmed_by_distance;
      }
  if (r.rim_distance_m > 0)
    r.trimmed_at_rim = peel_rim(*poisson, distance, r.rim_distance_m, remove);
  poisson->RemoveVerticesByMask(remove);
  poisson->RemoveUnreferencedVertices();
  advance();
  remove_small_components(*poisson, o.min_component_fraction, r);
  if (o.smoothing == Smoothing::taubin && o.smoothing_iterations > 0)
    poisson = poisson->FilterSmoothTaubin(o.smoothing_iterations);
  if (o.smoothing == Smoothing::laplacian && o.smoothing_iterations > 0)
    poisson = poisson->FilterSmoothLaplacian(o.smoothing_iterations, o.laplacian_lambda);
  if (o.subdivide_iterations > 0) poisson = poisson->SubdivideMidpoint(o.subdivide_iterations);
  r.triangles_before_decimation = poisson->triangles_.size();
  if (o.max_triangles > 0 && poisson->triangles_.size() > o.max_triangles) {
    poisson = poisson->SimplifyQuadricDecimation(static_cast<int>(o.max_triangles),
                                                 std::numeric_limits<double>::infinity(), 1.0);
    poisson->RemoveUnreferencedVertices();
  }
  quiet.Exit();

  Mesh mesh;
  mesh.vertices = poisson->vertices_;
  mesh.triangles = poisson->triangles_;
  if (mesh.triangles.empty()) throw InputError("reconstruct: trimming left no surface");
  compute_vertex_normals(mesh);
  r.triangles = mesh.triangles.size();
  advance();
  return mesh;
}

}  // namespace nde5d::recon
