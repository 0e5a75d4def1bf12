#pragma once
// A static 3D k-d tree over stop positions: k nearest neighbours (candidate
// lists) and nearest-not-yet-visited (greedy), both O(log n) on average.

#include <vector>

#include <Eigen/Core>

namespace nde5d::order {

class KdTree {
 public:
  explicit KdTree(const std::vector<Eigen::Vector3d>& points);

  /// The k nearest other points of point i, nearest first.
  [[nodiscard]] std::vector<int> nearest(int i, int k) const;

  /// Nearest point to `p` not yet removed, or -1 when all are removed.
  [[nodiscard]] int nearest_remaining(const Eigen::Vector3d& p) const;
  /// Marks point i removed (for nearest_remaining).
  void remove(int i);

  /// The points in the tree's leaf order (spatially coherent), for queries in bulk.
  [[nodiscard]] const std::vector<int>& leaf_order() const { return order_; }

 private:
  struct Node {
    int begin = 0, end = 0;  // range in order_
    int left = -1, right = -1;
    int axis = -1;  // -1 for a leaf
    double split = 0.0;
    Eigen::Vector3d lo = Eigen::Vector3d::Zero();  // bounds of the points below
    Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  };
  int build(int begin, int end, int depth);
  const std::vector<Eigen::Vector3d>& points_;
  std::vector<int> order_;
  std::vector<Eigen::Vector3d> sorted_;  // points_ in order_'s order: leaves read contiguously
  std::vector<Node> nodes_;
  std::vector<int> remaining_;  // per node: points not removed below it
  std::vector<int> leaf_of_;    // per point: its leaf node
  std::vector<int> parent_;     // per node
  std::vector<unsigned char> removed_;
};

/// The k nearest neighbours of every point (k clamped to n - 1), in parallel.
std::vector<std::vector<int>> neighbour_lists(const std::vector<Eigen::Vector3d>& points, int k);

}  // namespace nde5d::order
