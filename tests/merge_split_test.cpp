// Tests for remesh/post/merge_split: merging and splitting (§3.4.1) on hand-built planar cages
// lying on a planar SurfaceIndex mesh.
#include "remesh/post/merge_split.h"
#include "support/planar_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using qc::test::CageBuilder;
using qc::test::plane_square;
using qc::PolyMesh;
using qc::Vec3d;

/// Geometric corner angles (non-flat) of a face, in degrees.
std::vector<double> geometric_angles_deg(const PolyMesh& m, qc::FaceHandle f, const qc::SurfaceIndex& index) {
  qc::CageGeometry geo(m, &index);
  std::vector<double> out;
  for (auto h : m.fh_range(f)) {
    const double a = geo.corner_angle(h) * 180.0 / M_PI;
    if (std::abs(a - 180.0) > 1e-6) out.push_back(a);
  }
  return out;
}

TEST(Merge, TwoTrianglesBecomeARectangle) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {2, 0}, {2, 1}});
  b.face({{0, 0}, {2, 1}, {0, 1}});
  PolyMesh cage = b.mesh;
  const qc::MergeStats st = qc::merge_faces(cage, index, {});
  EXPECT_EQ(st.merges, 1);
  ASSERT_EQ(cage.n_faces(), 1u);
  EXPECT_EQ(cage.valence(*cage.faces().begin()), 4u);
  for (double a : geometric_angles_deg(cage, *cage.faces().begin(), index)) EXPECT_NEAR(a, 90.0, 1e-9);
}

TEST(Merge, DoesNotCreateANonConvexFace) {
  // A dart: triangles (A,B,D) and (B,C,D) merge into a quad with a reflex corner at D.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {2, 1}, {0.5, 1}});
  b.face({{2, 1}, {0, 2}, {0.5, 1}});
  PolyMesh cage = b.mesh;
  const qc::MergeStats st = qc::merge_faces(cage, index, {});
  EXPECT_EQ(st.merges, 0);
  EXPECT_EQ(cage.n_faces(), 2u);
}

TEST(Merge, NeverAcrossACrease) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  for (const char* name : {qc::prop::kFeatureEdge, qc::prop::kCreaseSharpness}) {
    CageBuilder b;
    b.face({{0, 0}, {2, 0}, {2, 1}});
    b.face({{0, 0}, {2, 1}, {0, 1}});
    PolyMesh cage = b.mesh;
    const qc::VertexHandle a = b.v(0, 0), c = b.v(2, 1);
    const qc::EdgeHandle diag = cage.edge_handle(cage.find_halfedge(a, c));
    if (std::string(name) == qc::prop::kFeatureEdge) {
      OpenMesh::EPropHandleT<bool> fe;
      cage.add_property(fe, name);
      for (auto e : cage.edges()) cage.property(fe, e) = false;
      cage.property(fe, diag) = true;
    } else {
      OpenMesh::EPropHandleT<double> cs;
      cage.add_property(cs, name);
      for (auto e : cage.edges()) cage.property(cs, e) = 0.0;
      cage.property(cs, diag) = 2.0;
    }
    const qc::MergeStats st = qc::merge_faces(cage, index, {});
    EXPECT_EQ(st.merges, 0) << name;
    EXPECT_EQ(cage.n_faces(), 2u) << name;
  }
}

TEST(Merge, TwoSquaresStayApart) {
  // Equal quality (both faces and the 2:1 merged rectangle are perfect): no merge.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  b.face({{1, 0}, {2, 0}, {2, 1}, {1, 1}});
  PolyMesh cage = b.mesh;
  EXPECT_EQ(qc::merge_faces(cage, index, {}).merges, 0);
  EXPECT_EQ(cage.n_faces(), 2u);
}

TEST(Split, LShapedHexagonBecomesTwoRectangles) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
  PolyMesh cage = b.mesh;
  const qc::FaceSplitStats st = qc::split_nonconvex_faces(cage, index, {});
  EXPECT_EQ(st.nonconvex_before, 1);
  EXPECT_EQ(st.nonconvex_after, 0);
  EXPECT_EQ(st.splits, 1);
  EXPECT_EQ(st.vertices_added, 1);  // the split point on the opposite edge
  ASSERT_EQ(cage.n_faces(), 2u);
  double area = 0;
  for (auto f : cage.faces()) {
    const std::vector<double> a = geometric_angles_deg(cage, f, index);
    ASSERT_EQ(a.size(), 4u);  // a rectangle (the reflex vertex is now a flat corner of one part)
    for (double x : a) EXPECT_NEAR(x, 90.0, 1e-9);
    Vec3d s(0, 0, 0);
    for (auto h : cage.fh_range(f)) s += OpenMesh::cross(cage.point(cage.from_vertex_handle(h)), cage.point(cage.to_vertex_handle(h)));
    area += 0.5 * s.norm();
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
  // The new vertex lies on the boundary of the L, halfway along an edge of length 2.
  bool found = false;
  for (auto v : cage.vertices()) {
    const Vec3d p = cage.point(v);
    if ((std::abs(p[0] - 1) < 1e-12 && std::abs(p[1]) < 1e-12) || (std::abs(p[0]) < 1e-12 && std::abs(p[1] - 1) < 1e-12))
      found = true;
  }
  EXPECT_TRUE(found);
}

TEST(Split, UsesAnExistingVertexWhenTheChordEndsThere) {
  // L-shaped octagon of grid vertices: the split chord (1,1)-(0,1) needs no new vertex.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}, {0, 1}});
  PolyMesh cage = b.mesh;
  const qc::FaceSplitStats st = qc::split_nonconvex_faces(cage, index, {});
  EXPECT_EQ(st.splits, 1);
  EXPECT_EQ(st.vertices_added, 0);
  EXPECT_EQ(st.nonconvex_after, 0);
  EXPECT_EQ(cage.n_vertices(), 8u);
  for (auto f : cage.faces())
    for (double x : geometric_angles_deg(cage, f, index)) EXPECT_NEAR(x, 90.0, 1e-9);
}

/// n x n unit cells; cells listed in `tri` are split by a diagonal, the L of cells (1,3), (2,3),
/// (1,4) is one octagonal face.

}  // namespace
