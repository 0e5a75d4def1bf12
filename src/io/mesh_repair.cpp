#include "nde5d/io/mesh_repair.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "nde5d/core/error.hpp"

namespace nde5d::io {

namespace {

// 32-bit indices keep the tables of a 10M-triangle mesh small.
using Index = std::uint32_t;
constexpr Index kNone = std::numeric_limits<Index>::max();

/// The precondition every repair shares; see the header.
void check_mesh(const Mesh& mesh, const char* function) {
  const size_t nv = mesh.vertices.size();
  // Half-edge ids (3f + k) and packed neighbours (face << 1 | bit) must fit an Index.
  if (nv >= kNone || mesh.triangles.size() > (kNone >> 1) / 3)
    throw InputError(std::string(function) + ": too many vertices or triangles");
  if (!mesh.vertex_normals.empty() && mesh.vertex_normals.size() != nv)
    throw InputError(std::string(function) + ": " + std::to_string(mesh.vertex_normals.size()) +
                     " vertex normals for " + std::to_string(nv) + " vertices");
  for (size_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int idx = mesh.triangles[f][k];
      if (idx < 0 || static_cast<size_t>(idx) >= nv)
        throw InputError(std::string(function) + ": triangle " + std::to_string(f) +
                         " has vertex index " + std::to_string(idx) + " out of range (" +
                         std::to_string(nv) + " vertices)");
    }
}

/// Renumbers vertex i to index[i] (kNone: used by no triangle). New indices
/// rise with i, so the first vertex given an index is the one kept there;
/// a later one with the same index (a welded duplicate) is dropped.
void renumber_vertices(Mesh& mesh, const std::vector<Index>& index) {
  const bool has_normals = !mesh.vertex_normals.empty();
  size_t next = 0;
  for (size_t i = 0; i < index.size(); ++i) {
    if (index[i] != next) continue;
    mesh.vertices[next] = mesh.vertices[i];
    if (has_normals) mesh.vertex_normals[next] = mesh.vertex_normals[i];
    ++next;
  }
  mesh.vertices.resize(next);
  mesh.vertices.shrink_to_fit();
  if (has_normals) {
    mesh.vertex_normals.resize(next);
    mesh.vertex_normals.shrink_to_fit();
  }
  for (Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) t[k] = static_cast<int>(index[static_cast<size_t>(t[k])]);
}

std::uint64_t mix64(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}

std::uint64_t coordinate_bits(double d) {
  d += 0.0;  // -0.0 becomes +0.0, so the two weld (they compare equal)
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

/// For each vertex, the first vertex with exactly the same coordinates.
/// Open addressing on the coordinate bits: O(n), one flat table.
std::vector<Index> weld_exact(const std::vector<Eigen::Vector3d>& v) {
  const size_t n = v.size();
  size_t cap = 16;
  while (cap < 2 * n) cap <<= 1;
  std::vector<Index> table(cap, kNone);
  std::vector<Index> rep(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = v[i];
    std::uint64_t h = mix64(coordinate_bits(p.x()) ^
                            mix64(coordinate_bits(p.y()) ^ mix64(coordinate_bits(p.z()))));
    size_t slot = static_cast<size_t>(h) & (cap - 1);
    while (true) {
      const Index j = table[slot];
      if (j == kNone) {
        table[slot] = static_cast<Index>(i);
        rep[i] = static_cast<Index>(i);
        break;
      }
      if (v[j] == p) {
        rep[i] = j;
        break;
      }
      slot = (slot + 1) & (cap - 1);
    }
  }
  return rep;
}

/// Counting sort of keys by `bucket(key)` in [0, n_buckets): fills `offsets`
/// (n_buckets + 1) and `items` (grouped by bucket, stable).
template <class BucketOf>
void bucket_sort(size_t n_items, size_t n_buckets, BucketOf bucket, std::vector<Index>& offsets,
                 std::vector<Index>& items) {
  offsets.assign(n_buckets + 1, 0);
  for (size_t i = 0; i < n_items; ++i) ++offsets[bucket(i) + 1];
  for (size_t b = 0; b < n_buckets; ++b) offsets[b + 1] += offsets[b];
  items.resize(n_items);
  std::vector<Index> cursor(offsets.begin(), offsets.end() - 1);
  for (size_t i = 0; i < n_items; ++i) items[cursor[bucket(i)]++] = static_cast<Index>(i);
}

Index find_root(std::vector<Index>& parent, Index x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

void unite(std::vector<Index>& parent, Index a, Index b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a == b) return;
  if (a < b) std::swap(a, b);
  parent[a] = b;
}

}  // namespace

size_t weld_vertices(Mesh& mesh) {
  check_mesh(mesh, "weld_vertices");
  // weld_exact gives index[i] <= i, so one pass in order turns it into the
  // new numbering: a first occurrence takes the next index, a duplicate the
  // (already renumbered) index of its first occurrence.
  std::vector<Index> index = weld_exact(mesh.vertices);
  Index kept = 0;
  for (size_t i = 0; i < index.size(); ++i) index[i] = index[i] == i ? kept++ : index[index[i]];
  const size_t welded = index.size() - kept;
  if (welded > 0) renumber_vertices(mesh, index);
  return welded;
}

namespace {

// Keeps `origin` (a face's index in the file) in step with a compaction.
void compact_origin(std::vector<int>* origin, size_t from, size_t to) {
  if (origin != nullptr) (*origin)[to] = (*origin)[from];
}

}  // namespace

size_t remove_degenerate_faces(Mesh& mesh, std::vector<int>* origin) {
  check_mesh(mesh, "remove_degenerate_faces");
  const std::vector<Eigen::Vector3d>& vertices = mesh.vertices;
  std::vector<Eigen::Vector3i>& tris = mesh.triangles;
  size_t kept = 0;
  for (size_t f = 0; f < tris.size(); ++f) {
    const Eigen::Vector3i t = tris[f];
    const bool repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
    const Eigen::Vector3d& p0 = vertices[static_cast<size_t>(t[0])];
    if (repeated ||
        (vertices[static_cast<size_t>(t[1])] - p0)
                .cross(vertices[static_cast<size_t>(t[2])] - p0) == Eigen::Vector3d::Zero())
      continue;
    compact_origin(origin, f, kept);
    tris[kept++] = t;
  }
  const size_t removed = tris.size() - kept;
  tris.resize(kept);
  if (origin != nullptr) origin->resize(kept);
  return removed;
}

size_t remove_duplicate_faces(Mesh& mesh, std::vector<int>* origin) {
  check_mesh(mesh, "remove_duplicate_faces");
  const size_t nv = mesh.vertices.size();
  std::vector<Eigen::Vector3i>& tris = mesh.triangles;
  // Same vertex set: bucket by the smallest vertex, then sort each small
  // bucket by the other two.
  auto sorted = [&](Index f) {
    Eigen::Vector3i t = tris[f];
    if (t[0] > t[1]) std::swap(t[0], t[1]);
    if (t[1] > t[2]) std::swap(t[1], t[2]);
    if (t[0] > t[1]) std::swap(t[0], t[1]);
    return t;
  };
  std::vector<Index> offsets, items;
  bucket_sort(
      tris.size(), nv,
      [&](size_t f) { return static_cast<size_t>(sorted(static_cast<Index>(f))[0]); }, offsets,
      items);
  std::vector<std::uint8_t> duplicate(tris.size(), 0);
  for (size_t b = 0; b < nv; ++b) {
    const auto first = items.begin() + offsets[b], last = items.begin() + offsets[b + 1];
    if (last - first < 2) continue;
    std::sort(first, last, [&](Index x, Index y) {
      const Eigen::Vector3i a = sorted(x), c = sorted(y);
      return std::tie(a[1], a[2], x) < std::tie(c[1], c[2], y);
    });
    for (auto it = first + 1; it != last; ++it)
      if (sorted(*it) == sorted(*(it - 1))) duplicate[*it] = 1;
  }
  size_t kept = 0;
  for (size_t f = 0; f < tris.size(); ++f)
    if (!duplicate[f]) {
      compact_origin(origin, f, kept);
      tris[kept++] = tris[f];
    }
  const size_t removed = tris.size() - kept;
  tris.resize(kept);
  if (origin != nullptr) origin->resize(kept);
  return removed;
}

size_t remove_unreferenced_vertices(Mesh& mesh) {
  check_mesh(mesh, "remove_unreferenced_vertices");
  std::vector<Index> index(mesh.vertices.size(), kNone);
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) index[static_cast<size_t>(t[k])] = 0;
  Index kept = 0;
  for (Index& i : index)
    if (i != kNone) i = kept++;
  const size_t removed = index.size() - kept;
  renumber_vertices(mesh, index);
  return removed;
}

OrientReport orient_faces(Mesh& mesh) {
  check_mesh(mesh, "orient_faces");
  const std::vector<Eigen::Vector3d>& vertices = mesh.vertices;
  std::vector<Eigen::Vector3i>& tris = mesh.triangles;
  const size_t nv = vertices.size();
  const size_t nt = tris.size();
  OrientReport report;

  // Edge adjacency. Half-edge h = 3f + k runs from corner k to corner k+1
  // of face f. A counting sort by the smaller vertex, then a sort of each
  // (small) bucket of packed (larger vertex, h) keys: equal runs are one
  // undirected edge.
  auto from = [&](Index h) { return tris[h / 3][static_cast<int>(h % 3)]; };
  // neighbour[h] = (face across h) << 1 | (1 if it runs the edge the same way), or kNone.
  std::vector<Index> neighbour(3 * nt, kNone);
  std::vector<std::uint8_t> face_open(nt, 0);  // touches a boundary or non-manifold edge
  std::vector<Index> parent(nt);
  for (size_t f = 0; f < nt; ++f) parent[f] = static_cast<Index>(f);
  size_t boundary = 0, non_manifold = 0, same_way = 0;
  {
    std::vector<Index> offsets(nv + 1, 0);
    for (const Eigen::Vector3i& t : tris)
      for (int k = 0; k < 3; ++k)
        ++offsets[static_cast<size_t>(std::min(t[k], t[(k + 1) % 3])) + 1];
    for (size_t b = 0; b < nv; ++b) offsets[b + 1] += offsets[b];
    std::vector<std::uint64_t> keys(3 * nt);
    {
      std::vector<Index> cursor(offsets.begin(), offsets.end() - 1);
      for (size_t f = 0; f < nt; ++f)
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector3i& t = tris[f];
          const auto [a, b] = std::minmax(t[k], t[(k + 1) % 3]);
          keys[cursor[static_cast<size_t>(a)]++] =
              static_cast<std::uint64_t>(b) << 32 |
              static_cast<std::uint64_t>(3 * f + static_cast<size_t>(k));
        }
    }
    auto half_edge = [](std::uint64_t key) { return static_cast<Index>(key & 0xffffffffu); };
    for (size_t b = 0; b < nv; ++b) {
      const auto first = keys.begin() + offsets[b], last = keys.begin() + offsets[b + 1];
      std::sort(first, last);
      for (auto run = first; run != last;) {
        auto run_end = run + 1;
        while (run_end != last && (*run_end >> 32) == (*run >> 32)) ++run_end;
        const auto count = run_end - run;
        if (count == 1) {
          ++boundary;
          face_open[half_edge(*run) / 3] = 1;
        } else if (count == 2) {
          const Index h1 = half_edge(run[0]), h2 = half_edge(run[1]);
          const Index same = from(h1) == from(h2) ? 1 : 0;
          same_way += same;
          neighbour[h1] = (h2 / 3) << 1 | same;
          neighbour[h2] = (h1 / 3) << 1 | same;
          unite(parent, h1 / 3, h2 / 3);
        } else {
          ++non_manifold;
          for (auto it = run; it != run_end; ++it) {
            face_open[half_edge(*it) / 3] = 1;
            unite(parent, half_edge(*run) / 3, half_edge(*it) / 3);
          }
        }
        run = run_end;
      }
    }
  }
  report.boundary_edges = boundary;
  report.non_manifold_edges = non_manifold;
  report.is_closed = boundary == 0 && non_manifold == 0;

  // Consistent winding: BFS over manifold edges. A neighbour that runs the
  // shared edge the same way as its (possibly flipped) parent is flipped.
  // Each patch then keeps the orientation of its majority of faces.
  std::vector<std::uint8_t> flip(nt, 0), seen(nt, 0);
  // With no pair of faces running their shared edge the same way (every
  // mesh nde5d writes, most others) the walk would flip nothing.
  if (same_way > 0) {
    std::vector<Index> queue;
    queue.reserve(nt);
    for (size_t seed = 0; seed < nt; ++seed) {
      if (seen[seed]) continue;
      queue.clear();
      queue.push_back(static_cast<Index>(seed));
      seen[seed] = 1;
      size_t flipped = 0;
      for (size_t q = 0; q < queue.size(); ++q) {
        const Index f = queue[q];
        for (Index k = 0; k < 3; ++k) {
          const Index e = neighbour[3 * f + k];
          if (e == kNone) continue;
          const Index g = e >> 1;
          if (seen[g]) continue;  // a non-orientable patch cannot be fixed
          seen[g] = 1;
          flip[g] = flip[f] ^ static_cast<std::uint8_t>(e & 1);
          flipped += flip[g];
          queue.push_back(g);
        }
      }
      if (2 * flipped > queue.size())
        for (const Index f : queue) flip[f] ^= 1;
    }
  }

  // Components; a closed one is turned outward by its signed volume.
  {
    std::vector<Index> comp_of_root(nt, kNone);
    std::vector<std::uint8_t> comp_open;
    std::vector<double> comp_volume;
    std::vector<Index> comp(nt);
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    if (nv > 0) {
      Eigen::Vector3d mn = vertices[0], mx = vertices[0];
      for (const Eigen::Vector3d& v : vertices) {
        mn = mn.cwiseMin(v);
        mx = mx.cwiseMax(v);
      }
      origin = 0.5 * (mn + mx);
    }
    for (size_t f = 0; f < nt; ++f) {
      const Index r = find_root(parent, static_cast<Index>(f));
      if (comp_of_root[r] == kNone) {
        comp_of_root[r] = static_cast<Index>(comp_open.size());
        comp_open.push_back(0);
        comp_volume.push_back(0.0);
      }
      const Index c = comp_of_root[r];
      comp[f] = c;
      comp_open[c] |= face_open[f];
      const Eigen::Vector3i& t = tris[f];
      const Eigen::Vector3d a = vertices[static_cast<size_t>(t[0])] - origin;
      const Eigen::Vector3d b = vertices[static_cast<size_t>(t[1])] - origin;
      const Eigen::Vector3d d = vertices[static_cast<size_t>(t[2])] - origin;
      const double v6 = a.dot(b.cross(d));
      comp_volume[c] += flip[f] ? -v6 : v6;
    }
    report.components = comp_open.size();
    for (size_t f = 0; f < nt; ++f)
      if (!comp_open[comp[f]] && comp_volume[comp[f]] < 0.0) flip[f] ^= 1;
  }
  size_t flipped = 0;
  for (size_t f = 0; f < nt; ++f)
    if (flip[f]) {
      std::swap(tris[f][1], tris[f][2]);
      ++flipped;
    }
  report.faces_flipped = flipped;
  return report;
}

}  // namespace nde5d::io
