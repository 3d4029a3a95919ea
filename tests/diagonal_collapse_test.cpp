// Tests for remesh/post/diagonal_collapse: a quad's opposite corners merged for fewer irregular
// vertices, on hand-built planar cages lying on a planar SurfaceIndex mesh.
#include "remesh/post/diagonal_collapse.h"
#include "support/planar_fixtures.h"

#include "core/errors.h"

#include <gtest/gtest.h>

#include <vector>

namespace {

using qc::PolyMesh;
using qc::test::CageBuilder;
using qc::test::count_faces_with;
using qc::test::grid_cells;
using qc::test::interior_valence_other_than_4;
using qc::test::plane_square;

/// A 6×6 unit grid whose vertex (3, 3) is split into A (2.7, 3) and C (3.3, 3) with the quad
/// A, D (3, 2), C, B (3, 4) between them: A and C get valence 3, B and D valence 5 (cost 4).
CageBuilder split_vertex_grid() {
  CageBuilder b;
  grid_cells(b, 0, 6, 0, 6, [](int x, int y) { return (x == 2 || x == 3) && (y == 2 || y == 3); });
  b.face({{2, 3}, {2.7, 3}, {3, 4}, {2, 4}});
  b.face({{3.3, 3}, {4, 3}, {4, 4}, {3, 4}});
  b.face({{2, 2}, {3, 2}, {2.7, 3}, {2, 3}});
  b.face({{3, 2}, {4, 2}, {4, 3}, {3.3, 3}});
  b.face({{2.7, 3}, {3, 2}, {3.3, 3}, {3, 4}});
  return b;
}

/// Is there a vertex at (x, y)?
bool has_vertex_at(const PolyMesh& m, double x, double y) {
  for (auto v : m.vertices())
    if ((m.point(v) - qc::Vec3d(x, y, 0)).norm() < 1e-9) return true;
  return false;
}

TEST(DiagonalCollapse, TheQuadOfASplitVertexCollapsesBackToTheGrid) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = split_vertex_grid().mesh;
  ASSERT_EQ(cage.n_faces(), 37u);
  EXPECT_EQ(interior_valence_other_than_4(cage), 4);
  const qc::DiagonalCollapseStats st = qc::collapse_diagonals(cage, index);
  EXPECT_EQ(st.collapses, 1);
  EXPECT_EQ(st.cost_before, 4);
  EXPECT_EQ(st.cost_after, 0);
  EXPECT_EQ(st.faces_before, 37);
  EXPECT_EQ(st.faces_after, 36);
  EXPECT_EQ(count_faces_with(cage, 4), 36);
  EXPECT_EQ(cage.n_vertices(), 49u);
  EXPECT_EQ(interior_valence_other_than_4(cage), 0);
  EXPECT_TRUE(has_vertex_at(cage, 3, 3));  // the merged vertex at the midpoint of AC, on M
  EXPECT_FALSE(has_vertex_at(cage, 2.7, 3));
  EXPECT_FALSE(has_vertex_at(cage, 3.3, 3));
}

TEST(DiagonalCollapse, ARegularGridIsLeftAlone) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  grid_cells(b, 0, 5, 0, 5, [](int, int) { return false; });
  PolyMesh cage = b.mesh;
  const qc::DiagonalCollapseStats st = qc::collapse_diagonals(cage, index);
  EXPECT_EQ(st.collapses, 0);
  EXPECT_EQ(cage.n_faces(), 25u);
}

TEST(DiagonalCollapse, ACornerOnAFeatureCurveIsKeptInPlace) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b = split_vertex_grid();
  PolyMesh cage = b.mesh;
  // A feature curve through A: (2, 3) - A - B.
  auto fe = qc::test::tag_one_feature(cage, b.v(2, 3), b.v(2.7, 3));
  cage.property(fe, cage.edge_handle(cage.find_halfedge(b.v(2.7, 3), b.v(3, 4)))) = true;
  const qc::DiagonalCollapseStats st = qc::collapse_diagonals(cage, index);
  EXPECT_EQ(st.collapses, 1);
  EXPECT_TRUE(has_vertex_at(cage, 2.7, 3));  // A stayed on its curve; C merged into it
  EXPECT_FALSE(has_vertex_at(cage, 3.3, 3));
  EXPECT_EQ(interior_valence_other_than_4(cage), 0);
  int tagged = 0;
  for (auto e : cage.edges()) tagged += cage.property(fe, e) ? 1 : 0;
  EXPECT_EQ(tagged, 2);
}

TEST(DiagonalCollapse, TwoCornersOnFeaturesStay) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b = split_vertex_grid();
  PolyMesh cage = b.mesh;
  auto fe = qc::test::tag_one_feature(cage, b.v(2, 3), b.v(2.7, 3));
  cage.property(fe, cage.edge_handle(cage.find_halfedge(b.v(3.3, 3), b.v(4, 3)))) = true;
  EXPECT_EQ(qc::collapse_diagonals(cage, index).collapses, 0);
  EXPECT_EQ(cage.n_faces(), 37u);
}

TEST(DiagonalCollapse, RejectsBadOptions) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = split_vertex_grid().mesh;
  qc::DiagonalCollapseOptions o;
  o.max_passes = -1;
  EXPECT_THROW(qc::collapse_diagonals(cage, index, o), qc::UsageError);
}

/// The quad of split_vertex_grid with A (2.7, 3) as its first found corner, and A.
std::pair<qc::FaceHandle, qc::VertexHandle> split_quad(const PolyMesh& m) {
  for (auto f : m.faces())
    for (auto v : m.fv_range(f))
      if ((m.point(v) - qc::Vec3d(2.7, 3, 0)).norm() < 1e-9 && m.valence(f) == 4) {
        bool has_c = false;
        for (auto w : m.fv_range(f)) has_c = has_c || (m.point(w) - qc::Vec3d(3.3, 3, 0)).norm() < 1e-9;
        if (has_c) return {f, v};
      }
  return {qc::FaceHandle(), qc::VertexHandle()};
}

TEST(DiagonalCollapse, OneQuadsDiagonalCollapsesWhenKeptAndIsRestoredWhenRefused) {
  PolyMesh cage = split_vertex_grid().mesh;
  std::vector<qc::Vec3d> before;
  for (auto v : cage.vertices()) before.push_back(cage.point(v));
  auto [quad, a] = split_quad(cage);
  ASSERT_TRUE(quad.is_valid());
  // Refused: the same faces (under new handles) and positions.
  int asked = 0;
  EXPECT_FALSE(qc::collapse_quad_diagonal(cage, quad, a, qc::Vec3d(3, 3, 0), [&] { return ++asked, false; }));
  EXPECT_EQ(asked, 1);
  cage.garbage_collection();
  EXPECT_EQ(count_faces_with(cage, 4), 37);
  EXPECT_EQ(interior_valence_other_than_4(cage), 4);
  ASSERT_EQ(cage.n_vertices(), before.size());
  for (auto v : cage.vertices()) EXPECT_EQ(cage.point(v), before[static_cast<size_t>(v.idx())]);
  // Kept: A merged into C at (3, 3); the grid is regular again.
  std::tie(quad, a) = split_quad(cage);
  ASSERT_TRUE(quad.is_valid());
  EXPECT_TRUE(qc::collapse_quad_diagonal(cage, quad, a, qc::Vec3d(3, 3, 0), [] { return true; }));
  cage.garbage_collection();
  EXPECT_EQ(count_faces_with(cage, 4), 36);
  EXPECT_EQ(cage.n_vertices(), 49u);
  EXPECT_EQ(interior_valence_other_than_4(cage), 0);
  EXPECT_TRUE(has_vertex_at(cage, 3, 3));
  EXPECT_FALSE(has_vertex_at(cage, 2.7, 3));
  EXPECT_FALSE(has_vertex_at(cage, 3.3, 3));
}

/// A corner and its neighbour along the quad are not opposite corners: no collapse.
TEST(DiagonalCollapse, ACornerNotInTheQuadIsRefused) {
  PolyMesh cage = split_vertex_grid().mesh;
  auto [quad, a] = split_quad(cage);
  ASSERT_TRUE(quad.is_valid());
  qc::VertexHandle outside;
  for (auto v : cage.vertices())
    if ((cage.point(v) - qc::Vec3d(0, 0, 0)).norm() < 1e-9) outside = v;
  ASSERT_TRUE(outside.is_valid());
  EXPECT_FALSE(qc::collapse_quad_diagonal(cage, quad, outside, qc::Vec3d(3, 3, 0), [] { return true; }));
  EXPECT_EQ(count_faces_with(cage, 4), 37);
}

}  // namespace
