// Tests for cut_by_chords (remesh/post/chord_quads.h) on small planar cages over the plane z = 0.
#include "remesh/post/chord_quads.h"
#include "support/planar_fixtures.h"

#include "core/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace {

using qc::PolyMesh;
using qc::Vec3d;
using qc::test::CageBuilder;

/// Largest |corner − 90°| over the faces of a planar cage (degrees).
double max_corner_dev(const PolyMesh& m) {
  double worst = 0;
  for (auto f : m.faces()) {
    const std::vector<Vec3d> p = qc::face_polygon(m, f);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3d a = p[(i + p.size() - 1) % p.size()] - p[i], b = p[(i + 1) % p.size()] - p[i];
      const double ang = std::acos(OpenMesh::dot(a, b) / (a.norm() * b.norm())) * 180.0 / std::numbers::pi;
      worst = std::max(worst, std::abs(ang - 90.0));
    }
  }
  return worst;
}

TEST(ChordQuads, TwoTrianglesAcrossAnEdgeBecomeOneQuad) {
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {1, 1}});
  b.face({{0, 0}, {1, 1}, {0, 1}});
  const qc::ChordQuadStats st = qc::cut_by_chords(b.mesh, nullptr);
  EXPECT_EQ(st.odd_faces_before, 2);
  EXPECT_EQ(st.pairs_merged, 1);
  EXPECT_EQ(st.faces_cut, 1);
  EXPECT_EQ(st.chords, 0);
  ASSERT_EQ(b.mesh.n_faces(), 1u);
  EXPECT_EQ(b.mesh.valence(*b.mesh.faces().begin()), 4u);
  EXPECT_EQ(b.mesh.n_edges(), 4u);
}

TEST(ChordQuads, AQuadWithTwoFacingTVerticesIsCutBetweenThem) {
  // A 2 × 1 rectangle with a vertex in the middle of its bottom and top sides (two T-vertices):
  // the chord between them gives two unit squares, every corner 90°.
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}});
  const auto bottom = b.v(1, 0), top = b.v(1, 1);
  const qc::ChordQuadStats st = qc::cut_by_chords(b.mesh, nullptr);
  EXPECT_EQ(st.pairs_merged, 0);
  EXPECT_EQ(st.faces_cut, 1);
  EXPECT_EQ(st.chords, 1);
  ASSERT_EQ(b.mesh.n_faces(), 2u);
  for (auto f : b.mesh.faces()) EXPECT_EQ(b.mesh.valence(f), 4u);
  EXPECT_TRUE(b.mesh.find_halfedge(bottom, top).is_valid());
  EXPECT_NEAR(max_corner_dev(b.mesh), 0.0, 1e-9);
}

TEST(ChordQuads, ATriangleBesideATFaceBecomeTwoQuadsWithAChordFromTheTVertex) {
  // The 2 × 1 rectangle cut along (1,0)–(0,1): the triangle (0,0) (1,0) (0,1) and the T-face
  // (1,0) (2,0) (2,1) t=(1,1) (0,1), t flat on its top side. Merged, the hexagon is cut by the
  // chord (1,0)–t into two unit squares: t gets a fourth edge instead of a flat corner.
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {0, 1}});
  b.face({{1, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}});
  const auto t = b.v(1, 1);
  const qc::ChordQuadStats st = qc::cut_by_chords(b.mesh, nullptr);
  EXPECT_EQ(st.odd_faces_before, 2);
  EXPECT_EQ(st.pairs_merged, 1);
  EXPECT_EQ(st.chords, 1);
  ASSERT_EQ(b.mesh.n_faces(), 2u);
  for (auto f : b.mesh.faces()) EXPECT_EQ(b.mesh.valence(f), 4u);
  EXPECT_TRUE(b.mesh.find_halfedge(t, b.v(1, 0)).is_valid());
  EXPECT_FALSE(b.mesh.find_halfedge(b.v(1, 0), b.v(0, 1)).is_valid());  // the merged edge is gone
  EXPECT_NEAR(max_corner_dev(b.mesh), 0.0, 1e-9);
}

TEST(ChordQuads, NoCutWhoseQuadsWouldBendTooFarAndNoMergeAcrossAFeature) {
  // A regular hexagon: its best cut has 60° and 120° corners (30° off); with the default 25°
  // tolerance it stays.
  CageBuilder b;
  std::vector<std::pair<double, double>> hex;
  for (int k = 0; k < 6; ++k) hex.push_back({std::cos(k * std::numbers::pi / 3), std::sin(k * std::numbers::pi / 3)});
  b.face(hex);
  qc::ChordQuadOptions o;
  EXPECT_EQ(qc::cut_by_chords(b.mesh, nullptr, o).faces_cut, 0);
  EXPECT_EQ(b.mesh.n_faces(), 1u);
  o.corners.perpendicular_tolerance_deg = 35.0;
  EXPECT_EQ(qc::cut_by_chords(b.mesh, nullptr, o).faces_cut, 1);
  EXPECT_EQ(b.mesh.n_faces(), 2u);
  EXPECT_NEAR(max_corner_dev(b.mesh), 30.0, 1e-9);
  // Two triangles across a tagged feature edge stay two triangles.
  CageBuilder c;
  c.face({{0, 0}, {1, 0}, {1, 1}});
  c.face({{0, 0}, {1, 1}, {0, 1}});
  qc::test::tag_one_feature(c.mesh, c.v(0, 0), c.v(1, 1));
  EXPECT_EQ(qc::cut_by_chords(c.mesh, nullptr).pairs_merged, 0);
  EXPECT_EQ(c.mesh.n_faces(), 2u);
}

TEST(ChordQuads, OnAPlaneTheQuadsKeepTheFacesFidelity) {
  // With M: the plane under the cage; every polygon lies on it, so the cuts are kept.
  const qc::TriMesh plane = qc::test::plane_square();
  const qc::SurfaceIndex M(plane);
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}});
  b.face({{2, 0}, {3, 0}, {3, 1}, {2, 1}});
  const qc::ChordQuadStats st = qc::cut_by_chords(b.mesh, &M);
  EXPECT_EQ(st.faces_cut, 1);
  EXPECT_EQ(st.faces_after, 3);
}

}  // namespace
