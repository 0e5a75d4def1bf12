#include "nde5d/order/kd_tree.hpp"

#include <algorithm>
#include <array>
#include <limits>

#include <tbb/parallel_for.h>

namespace nde5d::order {

namespace {

constexpr int kLeafSize = 8;

double box_distance2(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return d.squaredNorm();
}

}  // namespace

KdTree::KdTree(const std::vector<Eigen::Vector3d>& points) : points_(points) {
  const int n = static_cast<int>(points.size());
  order_.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) order_[static_cast<size_t>(i)] = i;
  leaf_of_.assign(static_cast<size_t>(n), -1);
  removed_.assign(static_cast<size_t>(n), 0);
  nodes_.reserve(2 * static_cast<size_t>(n) / static_cast<size_t>(kLeafSize) + 2);
  if (n > 0) build(0, n, 0);
  sorted_.reserve(static_cast<size_t>(n));
  for (int q : order_) sorted_.push_back(points_[static_cast<size_t>(q)]);
  parent_.assign(nodes_.size(), -1);
  remaining_.assign(nodes_.size(), 0);
  for (size_t k = 0; k < nodes_.size(); ++k) {
    const Node& node = nodes_[k];
    remaining_[k] = node.end - node.begin;
    if (node.axis >= 0) {
      parent_[static_cast<size_t>(node.left)] = static_cast<int>(k);
      parent_[static_cast<size_t>(node.right)] = static_cast<int>(k);
    } else {
      for (int i = node.begin; i < node.end; ++i)
        leaf_of_[static_cast<size_t>(order_[static_cast<size_t>(i)])] = static_cast<int>(k);
    }
  }
}

int KdTree::build(int begin, int end, int depth) {
  const int id = static_cast<int>(nodes_.size());
  Node fresh;
  fresh.begin = begin;
  fresh.end = end;
  nodes_.push_back(fresh);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int i = begin; i < end; ++i) {
    lo = lo.cwiseMin(points_[static_cast<size_t>(order_[static_cast<size_t>(i)])]);
    hi = hi.cwiseMax(points_[static_cast<size_t>(order_[static_cast<size_t>(i)])]);
  }
  nodes_[static_cast<size_t>(id)].lo = lo;
  nodes_[static_cast<size_t>(id)].hi = hi;
  if (end - begin <= kLeafSize || depth > 64) return id;
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  if (hi[axis] == lo[axis]) return id;  // all points equal: a leaf of any size
  const int mid = (begin + end) / 2;
  std::nth_element(
      order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int a, int b) {
        return points_[static_cast<size_t>(a)][axis] < points_[static_cast<size_t>(b)][axis];
      });
  const int left = build(begin, mid, depth + 1);
  const int right = build(mid, end, depth + 1);
  Node& node = nodes_[static_cast<size_t>(id)];
  node.axis = axis;
  node.split = points_[static_cast<size_t>(order_[static_cast<size_t>(mid)])][axis];
  node.left = left;
  node.right = right;
  return id;
}

std::vector<int> KdTree::nearest(int i, int k) const {
  if (nodes_.empty() || k <= 0) return {};
  const Eigen::Vector3d& p = points_[static_cast<size_t>(i)];
  // The best k so far, sorted by distance²: k is small (a candidate list),
  // so insertion into a flat array beats a heap, and nothing is allocated
  // but the answer.
  std::vector<std::pair<double, int>> best;
  best.reserve(static_cast<size_t>(k) + 1);
  const auto worst = [&] {
    return static_cast<int>(best.size()) < k ? std::numeric_limits<double>::infinity()
                                             : best.back().first;
  };
  std::array<int, 160> stack;  // depth <= 65, two children a level
  int top = 0;
  stack[static_cast<size_t>(top++)] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<size_t>(stack[static_cast<size_t>(--top)])];
    if (box_distance2(p, node.lo, node.hi) >= worst()) continue;
    if (node.axis < 0) {
      for (int j = node.begin; j < node.end; ++j) {
        const int q = order_[static_cast<size_t>(j)];
        if (q == i) continue;
        const double d2 = (sorted_[static_cast<size_t>(j)] - p).squaredNorm();
        if (d2 >= worst()) continue;
        const auto at = std::upper_bound(best.begin(), best.end(), std::pair{d2, q});
        best.insert(at, {d2, q});
        if (static_cast<int>(best.size()) > k) best.pop_back();
      }
      continue;
    }
    const bool go_left = p[node.axis] < node.split;
    stack[static_cast<size_t>(top++)] = go_left ? node.right : node.left;  // farther child later
    stack[static_cast<size_t>(top++)] = go_left ? node.left : node.right;
  }
  std::vector<int> out;
  out.reserve(best.size());
  for (const auto& [d2, q] : best) out.push_back(q);
  return out;
}

int KdTree::nearest_remaining(const Eigen::Vector3d& p) const {
  if (nodes_.empty() || remaining_[0] == 0) return -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  int best = -1;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    const Node& node = nodes_[static_cast<size_t>(id)];
    if (remaining_[static_cast<size_t>(id)] == 0 || box_distance2(p, node.lo, node.hi) >= best_d2)
      continue;
    if (node.axis < 0) {
      for (int j = node.begin; j < node.end; ++j) {
        const int q = order_[static_cast<size_t>(j)];
        if (removed_[static_cast<size_t>(q)]) continue;
        const double d2 = (sorted_[static_cast<size_t>(j)] - p).squaredNorm();
        if (d2 < best_d2 || (d2 == best_d2 && q < best)) {
          best_d2 = d2;
          best = q;
        }
      }
      continue;
    }
    const bool go_left = p[node.axis] < node.split;
    stack.push_back(go_left ? node.right : node.left);
    stack.push_back(go_left ? node.left : node.right);
  }
  return best;
}

void KdTree::remove(int i) {
  if (removed_[static_cast<size_t>(i)]) return;
  removed_[static_cast<size_t>(i)] = 1;
  for (int node = leaf_of_[static_cast<size_t>(i)]; node >= 0;
       node = parent_[static_cast<size_t>(node)])
    --remaining_[static_cast<size_t>(node)];
}

std::vector<std::vector<int>> neighbour_lists(const std::vector<Eigen::Vector3d>& points, int k) {
  const KdTree tree(points);
  const int n = static_cast<int>(points.size());
  k = std::min(k, n - 1);
  std::vector<std::vector<int>> lists(static_cast<size_t>(n));
  const std::vector<int>& coherent = tree.leaf_order();  // neighbouring queries share cache
  tbb::parallel_for(0, n, [&](int j) {
    const int i = coherent[static_cast<size_t>(j)];
    lists[static_cast<size_t>(i)] = tree.nearest(i, k);
  });
  return lists;
}

}  // namespace nde5d::order
