// Tests for remesh/post/edge_rotation: chords of two-face polygons re-chosen for fewer irregular
// vertices, on hand-built planar cages lying on a planar SurfaceIndex mesh.
#include "remesh/post/edge_rotation.h"
#include "support/planar_fixtures.h"

#include "core/errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

namespace {

using qc::PolyMesh;
using qc::test::CageBuilder;
using qc::test::count_faces_with;
using qc::test::grid_cells;
using qc::test::interior_valence_other_than_4;
using qc::test::tag_one_feature;
using qc::test::plane_square;

/// A 4×4 grid whose cells (1,1) and (2,1) are split along the chord (1,1)-(3,2) instead of the
/// edge (2,1)-(2,2): (1,1) and (3,2) get valence 5, (2,1) and (2,2) valence 3 with a straight
/// corner (T-vertices), so the valence cost is 2 and both faces have three geometric corners.
CageBuilder rotated_grid() {
  CageBuilder b;
  grid_cells(b, 0, 4, 0, 4, [](int x, int y) { return y == 1 && (x == 1 || x == 2); });
  b.face({{1, 1}, {2, 1}, {3, 1}, {3, 2}});
  b.face({{3, 2}, {2, 2}, {1, 2}, {1, 1}});
  return b;
}

TEST(EdgeRotation, RestoresTheGridEdge) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b = rotated_grid();
  PolyMesh cage = b.mesh;
  EXPECT_EQ(qc::valence_cost(cage, index), 2);
  EXPECT_EQ(interior_valence_other_than_4(cage), 4);
  const qc::EdgeRotationStats st = qc::rotate_edges(cage, index);
  EXPECT_EQ(st.rotations, 1);
  EXPECT_EQ(st.cost_before, 2);
  EXPECT_EQ(st.cost_after, 0);
  EXPECT_EQ(cage.n_faces(), 16u);
  EXPECT_EQ(count_faces_with(cage, 4), 16);
  EXPECT_EQ(interior_valence_other_than_4(cage), 0);
  EXPECT_TRUE(cage.find_halfedge(b.v(2, 1), b.v(2, 2)).is_valid());
  EXPECT_FALSE(cage.find_halfedge(b.v(1, 1), b.v(3, 2)).is_valid());
  EXPECT_EQ(cage.n_vertices(), 25u);
}

TEST(EdgeRotation, RegularGridIsLeftAlone) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  grid_cells(b, 0, 4, 0, 4, [](int, int) { return false; });
  PolyMesh cage = b.mesh;
  const qc::EdgeRotationStats st = qc::rotate_edges(cage, index);
  EXPECT_EQ(st.rotations, 0);
  EXPECT_EQ(st.cost_before, 0);
  EXPECT_EQ(st.passes, 1);
  EXPECT_EQ(cage.n_faces(), 16u);
}

TEST(EdgeRotation, FeatureEdgeStays) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b = rotated_grid();
  PolyMesh cage = b.mesh;
  tag_one_feature(cage, b.v(1, 1), b.v(3, 2));
  const qc::EdgeRotationStats st = qc::rotate_edges(cage, index);
  EXPECT_EQ(st.rotations, 0);
  EXPECT_EQ(st.cost_after, 2);
  EXPECT_TRUE(cage.find_halfedge(b.v(1, 1), b.v(3, 2)).is_valid());
}

TEST(EdgeRotation, KeepsTagsOfTheUnionsOuterEdges) {
  // The polygon's outer edges are re-created by the rotation: a feature tag on one survives.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b = rotated_grid();
  PolyMesh cage = b.mesh;
  const auto fe = tag_one_feature(cage, b.v(1, 2), b.v(2, 2));
  EXPECT_EQ(qc::rotate_edges(cage, index).rotations, 1);
  const auto h = cage.find_halfedge(b.v(1, 2), b.v(2, 2));
  ASSERT_TRUE(h.is_valid());
  EXPECT_TRUE(cage.property(fe, cage.edge_handle(h)));
  int tagged = 0;
  for (auto e : cage.edges()) tagged += cage.property(fe, e) ? 1 : 0;
  EXPECT_EQ(tagged, 1);
}

TEST(EdgeRotation, BoundaryVerticesKeepTheirValence) {
  // The same chord in the bottom row: restoring the edge (2,0)-(2,1) would change the valence of
  // the boundary vertex (2,0).
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  grid_cells(b, 0, 4, 0, 4, [](int x, int y) { return y == 0 && (x == 1 || x == 2); });
  b.face({{1, 0}, {2, 0}, {3, 0}, {3, 1}});
  b.face({{3, 1}, {2, 1}, {1, 1}, {1, 0}});
  PolyMesh cage = b.mesh;
  EXPECT_EQ(qc::rotate_edges(cage, index).rotations, 0);
  EXPECT_TRUE(cage.find_halfedge(b.v(1, 0), b.v(3, 1)).is_valid());
}

TEST(EdgeRotation, ThreeFaceRegionUndoesAShearedRow) {
  // A 5×4 grid whose cells (1..3, 1) are re-split along (2,1)-(4,2) and (3,2)-(1,1): (1,1) and
  // (4,2) get valence 5, (3,1) and (2,2) become T-vertices. No single edge rotation lowers the cost
  // (each trades one valence 5 for another); the three-face region gives the grid back.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  grid_cells(b, 0, 5, 0, 4, [](int x, int y) { return y == 1 && x >= 1 && x <= 3; });
  b.face({{2, 1}, {3, 1}, {4, 1}, {4, 2}});
  b.face({{4, 2}, {3, 2}, {1, 1}, {2, 1}});
  b.face({{3, 2}, {2, 2}, {1, 2}, {1, 1}});
  PolyMesh two = b.mesh, three = b.mesh;
  EXPECT_EQ(qc::valence_cost(two, index), 2);
  qc::EdgeRotationOptions o;
  o.max_region_faces = 2;
  const qc::EdgeRotationStats s2 = qc::rotate_edges(two, index, o);
  EXPECT_EQ(s2.rotations, 0);
  EXPECT_EQ(s2.cost_after, 2);
  const qc::EdgeRotationStats s3 = qc::rotate_edges(three, index);
  EXPECT_EQ(s3.rotations, 1);
  EXPECT_EQ(s3.cost_after, 0);
  EXPECT_EQ(count_faces_with(three, 4), 20);
  EXPECT_EQ(interior_valence_other_than_4(three), 0);
  EXPECT_TRUE(three.find_halfedge(b.v(2, 1), b.v(2, 2)).is_valid());
  EXPECT_TRUE(three.find_halfedge(b.v(3, 1), b.v(3, 2)).is_valid());
}

TEST(EdgeRotation, SameResultForAnyThreadCount) {
  // A 90×90 grid with the two-cell perturbation of rotated_grid every 6 cells: enough regions for
  // the evaluation to run on several threads.
  const qc::TriMesh M = plane_square(-1, 100);
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  auto perturbed = [](int x, int y) { return x % 6 == 1 && y % 6 == 1 && x < 85 && y < 85; };
  grid_cells(b, 0, 90, 0, 90, [&](int x, int y) { return perturbed(x, y) || (x > 0 && perturbed(x - 1, y)); });
  int perturbations = 0;
  for (int y = 0; y < 90; ++y)
    for (int x = 0; x < 90; ++x)
      if (perturbed(x, y)) {
        b.face({{x, y}, {x + 1, y}, {x + 2, y}, {x + 2, y + 1}});
        b.face({{x + 2, y + 1}, {x + 1, y + 1}, {x, y + 1}, {x, y}});
        ++perturbations;
      }
  PolyMesh one = b.mesh, two = b.mesh;
  qc::EdgeRotationOptions o;
  const qc::EdgeRotationStats s1 = qc::rotate_edges(one, index, o);
  o.threads = 2;
  const qc::EdgeRotationStats s2 = qc::rotate_edges(two, index, o);
  EXPECT_EQ(s1.cost_before, 2 * perturbations);
  EXPECT_EQ(s1.cost_after, 0);
  EXPECT_EQ(s1.rotations, perturbations);
  EXPECT_EQ(s2.rotations, s1.rotations);
  ASSERT_EQ(one.n_faces(), two.n_faces());
  for (auto f : one.faces()) {
    std::vector<int> a, c;
    for (auto v : one.fv_range(f)) a.push_back(v.idx());
    for (auto v : two.fv_range(qc::FaceHandle(f.idx()))) c.push_back(v.idx());
    ASSERT_EQ(a, c) << "face " << f.idx();
  }
}

/// A 4×4 grid whose cells (1,2) and (2,2) are a triangle (1,2)-(2,3)-(1,3) beside a pentagon
/// (1,2)-(2,1.6)-(3,2)-(3,3)-(2,3), the pentagon's corner at (2,1.6) at 136°: two defects. The
/// cell below (2,1.6) on the left is split by its diagonal (1,1)-(2,1.6), so that (2,1.6) has
/// valence 4 and (1,2) valence 5: the grid's edge (2,1.6)-(2,3) brings (1,2) to 4 and (2,1.6) to 5,
/// no change of the valence cost.
CageBuilder defect_pair() {
  CageBuilder b;
  grid_cells(b, 0, 4, 0, 4, [](int x, int y) { return (y == 2 && (x == 1 || x == 2)) || (y == 1 && (x == 1 || x == 2)); });
  b.face({{1, 2}, {2, 3}, {1, 3}});
  b.face({{1, 2}, {2, 1.6}, {3, 2}, {3, 3}, {2, 3}});
  b.face({{1, 1}, {2, 1}, {2, 1.6}});
  b.face({{1, 1}, {2, 1.6}, {1, 2}});
  b.face({{2, 1}, {3, 1}, {3, 2}, {2, 1.6}});
  return b;
}

TEST(EdgeRotation, ATriangleBesideAPentagonBecomesTwoQuadsAtEqualCost) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b = defect_pair();
  ASSERT_EQ(b.mesh.valence(b.v(1, 2)), 5u);
  ASSERT_EQ(b.mesh.valence(b.v(2, 1.6)), 4u);
  // Cost only: nothing lowers the cost here.
  PolyMesh cost_only = b.mesh;
  qc::EdgeRotationOptions o;
  o.min_region_defects = 0;
  qc::rotate_edges(cost_only, index, o);
  EXPECT_FALSE(cost_only.find_halfedge(b.v(2, 1.6), b.v(2, 3)).is_valid());
  EXPECT_EQ(count_faces_with(cost_only, 5), 1);
  // With the defects: the grid's edge, two quads, the same cost.
  PolyMesh cage = b.mesh;
  const qc::EdgeRotationStats st = qc::rotate_edges(cage, index);
  EXPECT_EQ(st.rotations, 1);
  EXPECT_EQ(st.cost_after, st.cost_before);
  EXPECT_TRUE(cage.find_halfedge(b.v(2, 1.6), b.v(2, 3)).is_valid());
  EXPECT_FALSE(cage.find_halfedge(b.v(1, 2), b.v(2, 3)).is_valid());
  EXPECT_EQ(count_faces_with(cage, 5), 0);
  EXPECT_EQ(count_faces_with(cage, 3), 2);  // the two triangles below, outside the pair
  EXPECT_EQ(cage.n_faces(), b.mesh.n_faces());
}

TEST(EdgeRotation, RejectsACornerLimitOutsideTheRange) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = rotated_grid().mesh;
  qc::EdgeRotationOptions o;
  o.max_corner_dev_deg = 0.0;
  EXPECT_THROW(qc::rotate_edges(cage, index, o), qc::UsageError);
  o.max_corner_dev_deg = 91.0;
  EXPECT_THROW(qc::rotate_edges(cage, index, o), qc::UsageError);
  o.max_corner_dev_deg = 60.0;
  o.max_region_faces = 4;
  EXPECT_THROW(qc::rotate_edges(cage, index, o), qc::UsageError);
}

}  // namespace
