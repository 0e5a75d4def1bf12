#include "nde5d/depth/virtual_camera.hpp"

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <numbers>

#include "nde5d/core/error.hpp"

namespace nde5d::depth {

namespace {

// Counter-based random numbers: pixel i of frame `seed` always gets the same
// draw, whichever thread renders it.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

double standard_normal(std::uint64_t key) {
  const std::uint64_t a = splitmix64(key), b = splitmix64(key ^ 0xD1B54A32D192ED03ull);
  const double u1 = (static_cast<double>(a >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(b >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace

CameraModel d435_848x480() {
  CameraModel c;
  c.intrinsics = {848, 480, 424.2, 424.2, 423.4, 240.0};
  return c;
}

DepthImage render_depth(const raycast::Scene& scene, const Mesh& mesh, const CameraModel& camera,
                        const Pose& T_world_camera, unsigned seed) {
  const CameraIntrinsics& K = camera.intrinsics;
  if (K.width <= 0 || K.height <= 0 || !(K.fx > 0 && K.fy > 0))
    throw InputError("virtual camera: the intrinsics need a positive size and focal length");
  const size_t n = static_cast<size_t>(K.width) * static_cast<size_t>(K.height);
  // A ray per pixel with camera-z component 1, so the hit's t is the depth z.
  std::vector<raycast::Ray> rays(n);
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d origin = T_world_camera.translation();
  tbb::parallel_for(0, K.height, [&](int v) {
    for (int u = 0; u < K.width; ++u)
      rays[static_cast<size_t>(v) * static_cast<size_t>(K.width) + static_cast<size_t>(u)] = {
          origin, R * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0),
          camera.max_range_m};
  });
  std::vector<raycast::Hit> hits(n);
  scene.intersect(rays, hits);

  DepthImage image;
  image.width = K.width;
  image.height = K.height;
  image.depth_scale = camera.depth_scale;
  image.data.assign(n, 0);
  const double cos_max = std::cos(camera.max_incidence_rad);
  const double sigma_per_z2 = camera.subpixel / (K.fx * camera.baseline_m);
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    const raycast::Hit& h = hits[i];
    if (!h.is_hit()) return;
    const double z = h.t;
    if (z < camera.min_range_m || z > camera.max_range_m) return;
    // Stereo matching fails on surfaces seen edge-on.
    const Eigen::Vector3d normal = face_normal_area(mesh, h.face).normalized();
    const double cos_incidence = std::abs(normal.dot(rays[i].direction.normalized()));
    if (cos_incidence < cos_max) return;
    double measured = z;
    if (camera.is_noisy)
      measured +=
          z * z * sigma_per_z2 *
          standard_normal((static_cast<std::uint64_t>(seed) << 32) ^ static_cast<std::uint64_t>(i));
    const double raw = std::round(measured * camera.depth_scale);
    if (raw >= 1.0 && raw <= 65535.0) image.data[i] = static_cast<std::uint16_t>(raw);
  });
  return image;
}

std::vector<Pose> ellipsoid_views(const Eigen::Vector3d& centre, const Eigen::Vector3d& radii_m,
                                  int count, double elevation_rad) {
  std::vector<Pose> views;
  for (int k = 0; k < count; ++k) {
    const double azimuth = 2.0 * std::numbers::pi * k / std::max(count, 1);
    const Eigen::Vector3d offset(radii_m.x() * std::cos(elevation_rad) * std::cos(azimuth),
                                 radii_m.y() * std::cos(elevation_rad) * std::sin(azimuth),
                                 radii_m.z() * std::sin(elevation_rad));
    const Eigen::Vector3d z = (-offset).normalized();  // forward, toward the centre
    Eigen::Vector3d y = -Eigen::Vector3d::UnitZ() - (-Eigen::Vector3d::UnitZ()).dot(z) * z;
    if (y.norm() < 1e-9) y = -Eigen::Vector3d::UnitY() - (-Eigen::Vector3d::UnitY()).dot(z) * z;
    y.normalize();
    Pose T = Pose::Identity();
    T.linear().col(0) = y.cross(z);
    T.linear().col(1) = y;
    T.linear().col(2) = z;
    T.translation() = centre + offset;
    views.push_back(T);
  }
  return views;
}

}  // namespace nde5d::depth
