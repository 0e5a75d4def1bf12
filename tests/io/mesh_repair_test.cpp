#include "nde5d/io/mesh_repair.hpp"

#include <gtest/gtest.h>

#include <utility>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"

namespace nde5d::io {
namespace {

const Eigen::Vector3d kLo(0, 0, 0), kHi(1, 2, 3);

/// Every repair once more: a repaired mesh has nothing left to repair.
void expect_nothing_left(Mesh mesh) {
  EXPECT_EQ(weld_vertices(mesh), 0u);
  EXPECT_EQ(remove_degenerate_faces(mesh), 0u);
  EXPECT_EQ(remove_duplicate_faces(mesh), 0u);
  EXPECT_EQ(remove_unreferenced_vertices(mesh), 0u);
  EXPECT_EQ(orient_faces(mesh).faces_flipped, 0u);
}

TEST(MeshRepair, WeldVerticesMergesATriangleSoup) {
  // Two triangles over a shared edge, as an STL stores them: 6 corners, 4 points.
  Mesh soup;
  soup.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, -0.0}};
  soup.triangles = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_EQ(weld_vertices(soup), 2u);  // -0 welds with +0
  ASSERT_EQ(soup.vertices.size(), 4u);
  EXPECT_EQ(soup.vertices[3], Eigen::Vector3d(1, 1, 0));  // first occurrences, in order
  EXPECT_EQ(soup.triangles[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(soup.triangles[1], Eigen::Vector3i(1, 3, 2));
  expect_nothing_left(soup);
}

TEST(MeshRepair, WeldVerticesKeepsTheNormalsOfTheVerticesItKeeps) {
  Mesh box = fixtures::box(kLo, kHi);
  const Mesh original = box;
  box.vertices.push_back(box.vertices[5]);
  box.vertex_normals.push_back(Eigen::Vector3d::UnitZ());
  box.triangles[2] = {4, 8, 7};  // uses the copy of vertex 5
  EXPECT_EQ(weld_vertices(box), 1u);
  EXPECT_EQ(box.vertices, original.vertices);
  EXPECT_EQ(box.vertex_normals, original.vertex_normals);
  EXPECT_EQ(box.triangles, original.triangles);
}

TEST(MeshRepair, RemoveDuplicateFacesRemovesTheLaterCopy) {
  Mesh box = fixtures::box(kLo, kHi);
  const Mesh original = box;
  const Eigen::Vector3i t = box.triangles[4];
  box.triangles.emplace_back(t[2], t[1], t[0]);  // same face, the other winding
  EXPECT_EQ(remove_duplicate_faces(box), 1u);
  EXPECT_EQ(box.triangles, original.triangles);
}

TEST(MeshRepair, RemoveDegenerateFacesRemovesRepeatedCornersAndZeroArea) {
  Mesh box = fixtures::box(kLo, kHi);
  const Mesh original = box;
  box.vertices.push_back(0.5 * (box.vertices[0] + box.vertices[1]));  // on edge 0-1
  box.vertex_normals.push_back(Eigen::Vector3d::UnitX());
  box.triangles.emplace_back(0, 8, 1);  // collinear: exactly zero area
  box.triangles.emplace_back(3, 3, 6);  // a repeated corner
  EXPECT_EQ(remove_degenerate_faces(box), 2u);
  EXPECT_EQ(box.triangles, original.triangles);
  // The midpoint is now used by no face.
  EXPECT_EQ(remove_unreferenced_vertices(box), 1u);
  EXPECT_EQ(box.vertices, original.vertices);
  EXPECT_EQ(box.vertex_normals, original.vertex_normals);
}

/// Flips `face` of `mesh`, then orient_faces must flip exactly it back.
OrientReport flip_and_orient(const Mesh& mesh, int face) {
  Mesh flipped = mesh;
  std::swap(flipped.triangles[static_cast<size_t>(face)][1],
            flipped.triangles[static_cast<size_t>(face)][2]);
  const OrientReport r = orient_faces(flipped);
  EXPECT_EQ(r.faces_flipped, 1u);
  EXPECT_EQ(flipped.triangles, mesh.triangles);
  expect_nothing_left(flipped);
  return r;
}

TEST(MeshRepair, OrientFacesFlipsOneFlippedFaceOfAClosedBoxBack) {
  const OrientReport r = flip_and_orient(fixtures::box(kLo, kHi), 7);
  EXPECT_TRUE(r.is_closed);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.non_manifold_edges, 0u);
}

TEST(MeshRepair, OrientFacesTurnsAnInsideOutBoxOutward) {
  Mesh box = fixtures::box(kLo, kHi);
  const Mesh original = box;
  for (Eigen::Vector3i& t : box.triangles) std::swap(t[1], t[2]);
  EXPECT_EQ(orient_faces(box).faces_flipped, 12u);
  EXPECT_EQ(box.triangles, original.triangles);
}

TEST(MeshRepair, OrientFacesMakesAnOpenPatchConsistentByMajority) {
  // 8 triangles, normal +z; the flipped one is outvoted by the other 7.
  const OrientReport r = flip_and_orient(fixtures::plane(1.0, 1.0, 2, 2), 5);
  EXPECT_FALSE(r.is_closed);
  EXPECT_EQ(r.boundary_edges, 8u);
  EXPECT_EQ(r.components, 1u);
}

TEST(MeshRepair, AnIndexOutOfRangeIsAnInputErrorNamingTheRepair) {
  Mesh box = fixtures::box(kLo, kHi);
  box.triangles.emplace_back(0, 1, 8);
  for (auto repair : {+[](Mesh& m) { weld_vertices(m); }, +[](Mesh& m) { orient_faces(m); }}) {
    Mesh copy = box;
    EXPECT_THROW(repair(copy), InputError);
  }
  try {
    remove_duplicate_faces(box);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("remove_duplicate_faces: triangle 12"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace nde5d::io
