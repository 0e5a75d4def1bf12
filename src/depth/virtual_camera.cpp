#include "nde5d/depth/virtual_camera.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>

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

// Uniform in (0, 1). Flying pixels draw from the pixel's key mixed with these
// constants, so they neither repeat nor shift the noise draws.
double uniform_open(std::uint64_t key) {
  return (static_cast<double>(splitmix64(key) >> 11) + 0.5) * 0x1.0p-53;
}
constexpr std::uint64_t kFlyingDraw = 0x8CB92BA72F3D8DD7ull;
constexpr std::uint64_t kFlyingMix = 0xA0761D6478BD642Full;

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
  if (!(camera.flying_pixel_rate >= 0.0 && camera.flying_pixel_rate <= 1.0))
    throw InputError("virtual camera: flying_pixel_rate must be in [0, 1]");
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
  // The depth of the 4-neighbour of pixel i that differs most from z, when it
  // differs by more than max(2 cm, 3 % of z): pixel i then lies on a depth edge.
  // Reads the true hits only, so the result does not depend on the pixel order.
  const auto edge_neighbour_depth = [&](size_t i, double z) -> std::optional<double> {
    const int u = static_cast<int>(i % static_cast<size_t>(K.width));
    const int v = static_cast<int>(i / static_cast<size_t>(K.width));
    std::optional<double> other;
    double largest = std::max(0.02, 0.03 * z);
    constexpr std::array<std::array<int, 2>, 4> kSteps = {{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
    for (const auto& [du, dv] : kSteps) {
      const int un = u + du, vn = v + dv;
      if (un < 0 || vn < 0 || un >= K.width || vn >= K.height) continue;
      const raycast::Hit& nb =
          hits[static_cast<size_t>(vn) * static_cast<size_t>(K.width) + static_cast<size_t>(un)];
      if (nb.is_hit() && std::abs(nb.t - z) > largest) {
        largest = std::abs(nb.t - z);
        other = nb.t;
      }
    }
    return other;
  };
  const double cos_max = std::cos(camera.max_incidence_rad);
  const double sigma_per_z2 = camera.subpixel / (K.fx * camera.baseline_m);
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    const raycast::Hit& h = hits[i];
    if (!h.is_hit()) return;
    double z = h.t;
    if (z < camera.min_range_m || z > camera.max_range_m) return;
    // Stereo matching fails on surfaces seen edge-on.
    const Eigen::Vector3d normal = face_normal_area(mesh, h.face).normalized();
    const double cos_incidence = std::abs(normal.dot(rays[i].direction.normalized()));
    if (cos_incidence < cos_max) return;
    const std::uint64_t key =
        (static_cast<std::uint64_t>(seed) << 32) ^ static_cast<std::uint64_t>(i);
    // A matching window straddling a silhouette sees both surfaces and
    // reports a depth between them.
    if (camera.flying_pixel_rate > 0.0 &&
        uniform_open(key ^ kFlyingDraw) < camera.flying_pixel_rate)
      if (const std::optional<double> z_nb = edge_neighbour_depth(i, z))
        z += uniform_open(key ^ kFlyingMix) * (*z_nb - z);
    double measured = z;
    if (camera.is_noisy) measured += z * z * sigma_per_z2 * standard_normal(key);
    const double raw = std::round(measured * camera.depth_scale);
    if (raw >= 1.0 && raw <= 65535.0) image.data[i] = static_cast<std::uint16_t>(raw);
  });
  return image;
}

Pose camera_pose(const Eigen::Vector3d& eye, const Eigen::Vector3d& forward) {
  if (!(forward.norm() > 0.0)) throw InputError("camera_pose: the viewing direction is zero");
  const Eigen::Vector3d z = forward.normalized();
  Eigen::Vector3d y = -Eigen::Vector3d::UnitZ() - (-Eigen::Vector3d::UnitZ()).dot(z) * z;
  if (y.norm() < 1e-9) y = -Eigen::Vector3d::UnitY() - (-Eigen::Vector3d::UnitY()).dot(z) * z;
  y.normalize();
  Pose T = Pose::Identity();
  T.linear().col(0) = y.cross(z);
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

std::vector<Pose> ellipsoid_views(const Eigen::Vector3d& centre, const Eigen::Vector3d& radii_m,
                                  int count, double elevation_rad) {
  std::vector<Pose> views;
  for (int k = 0; k < count; ++k) {
    const double azimuth = 2.0 * std::numbers::pi * k / std::max(count, 1);
    const Eigen::Vector3d offset(radii_m.x() * std::cos(elevation_rad) * std::cos(azimuth),
                                 radii_m.y() * std::cos(elevation_rad) * std::sin(azimuth),
                                 radii_m.z() * std::sin(elevation_rad));
    views.push_back(camera_pose(centre + offset, -offset));  // looking at the centre
  }
  return views;
}

}  // namespace nde5d::depth
