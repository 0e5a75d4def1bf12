#include "nde5d/depth/jump_edges.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <vector>

#include "nde5d/core/error.hpp"

namespace nde5d::depth {

DepthImage remove_jump_edges(const DepthImage& in, const CameraIntrinsics& K,
                             const JumpEdgeOptions& o) {
  if (!o.enabled) return in;
  if (K.width != in.width || K.height != in.height || !(K.fx > 0 && K.fy > 0))
    throw InputError("jump-edge filter: the intrinsics are " + std::to_string(K.width) + " x " +
                     std::to_string(K.height) + ", the frame " + std::to_string(in.width) + " x " +
                     std::to_string(in.height));
  const int w = in.width, h = in.height;
  const auto index = [w](int u, int v) {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
  };
  const auto point = [&](int u, int v) {
    const double z = in.data[index(u, v)] / in.depth_scale;
    return Eigen::Vector3d((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z);
  };
  const double steepest = std::tan(o.max_incidence_rad);
  const double noise_per_z2 = std::sqrt(2.0) * o.subpixel / (K.fx * o.baseline_m);
  // drop[i]: pixel i is the farther end of a jump. Each pair is looked at
  // once, from its left or upper pixel; a pixel is only ever written as
  // true, by the one pass that owns its row pair, so rows are split by
  // parity to keep writers apart.
  std::vector<char> drop(in.data.size(), 0);
  const auto look = [&](int u, int v, int du, int dv) {
    const std::size_t a = index(u, v), b = index(u + du, v + dv);
    if (in.data[a] == 0 || in.data[b] == 0) return;
    const Eigen::Vector3d p = point(u, v), q = point(u + du, v + dv);
    const Eigen::Vector3d d = q - p;
    const Eigen::Vector3d ray = (p + q).normalized();
    const double along = std::abs(d.dot(ray)), across = d.cross(ray).norm();
    if (along <= steepest * across + o.noise_factor * noise_per_z2 * p.z() * q.z()) return;
    drop[q.z() > p.z() ? b : a] = 1;
  };
  for (int parity = 0; parity < 2; ++parity)
    tbb::parallel_for(0, (h + 1) / 2, [&](int k) {
      const int v = 2 * k + parity;
      if (v >= h) return;
      for (int u = 0; u < w; ++u) {
        if (u + 1 < w) look(u, v, 1, 0);
        if (v + 1 < h) look(u, v, 0, 1);
      }
    });
  DepthImage out = in;
  for (std::size_t i = 0; i < drop.size(); ++i)
    if (drop[i]) out.data[i] = 0;
  return out;
}

}  // namespace nde5d::depth
