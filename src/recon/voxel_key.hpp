#pragma once
// One 64-bit key per integer cell, for hashing and sorting grid cells
// (isolate's analysis grid, surface's voxel count).

#include <Eigen/Core>
#include <cstdint>

namespace nde5d::recon {

/// 21 bits per axis: 2 million cells across, kilometres at millimetre cells.
inline std::uint64_t voxel_key(const Eigen::Vector3i& c) {
  const auto axis = [](int x) { return static_cast<std::uint64_t>(x + (1 << 20)) & 0x1FFFFFu; };
  return axis(c.x()) | (axis(c.y()) << 21) | (axis(c.z()) << 42);
}

}  // namespace nde5d::recon
