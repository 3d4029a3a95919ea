// Tests for remesh/post/cage_geometry: the corner geometry shared by the post-processing phases.
#include "remesh/post/cage_geometry.h"

#include "core/constants.h"
#include "core/surface_index.h"
#include "testing/shapes.h"

#include <gtest/gtest.h>

#include <vector>

using qc::PolyMesh;
using qc::Vec3d;

TEST(CageGeometry, ClassifiesCornersByTheirTolerances) {
  const qc::CornerOptions o;  // 25° each
  EXPECT_EQ(qc::classify_corner(90 * qc::kDeg, o), qc::CornerKind::Perpendicular);
  EXPECT_EQ(qc::classify_corner(115 * qc::kDeg, o), qc::CornerKind::Perpendicular);
  EXPECT_EQ(qc::classify_corner(130 * qc::kDeg, o), qc::CornerKind::Other);
  EXPECT_EQ(qc::classify_corner(160 * qc::kDeg, o), qc::CornerKind::Flat);
  EXPECT_EQ(qc::classify_corner(205 * qc::kDeg, o), qc::CornerKind::Flat);
  EXPECT_EQ(qc::classify_corner(210 * qc::kDeg, o), qc::CornerKind::NonConvex);
  EXPECT_EQ(qc::classify_corner(30 * qc::kDeg, o), qc::CornerKind::Other);
}

// The T-corner rule of `quadcage stats`: straight beyond 160° either way of 180°, a T-vertex only
// when interior and of valence 3; a quad with one such corner has three geometric corners.
TEST(CageGeometry, TVertexCornersAsStatsCountsThem) {
  EXPECT_TRUE(qc::is_straight_corner(161 * qc::kDeg));
  EXPECT_TRUE(qc::is_straight_corner(199 * qc::kDeg));
  EXPECT_FALSE(qc::is_straight_corner(159 * qc::kDeg));
  EXPECT_FALSE(qc::is_straight_corner(201 * qc::kDeg));
  EXPECT_TRUE(qc::is_t_vertex_corner(false, 3, 175 * qc::kDeg));
  EXPECT_FALSE(qc::is_t_vertex_corner(true, 3, 175 * qc::kDeg));
  EXPECT_FALSE(qc::is_t_vertex_corner(false, 4, 175 * qc::kDeg));
  EXPECT_FALSE(qc::is_t_vertex_corner(false, 3, 150 * qc::kDeg));

  // The 2×1 rectangle (0,0)-(2,0)-(2,1)-(0,1) with (1,0) on its lower side, above two unit
  // squares: (1,0) is interior (its ring is closed), of valence 3, with a 180° corner in the
  // rectangle, which therefore has four geometric corners.
  PolyMesh m;
  auto v = [&](double x, double y) { return m.add_vertex(Vec3d(x, y, 0)); };
  const auto a = v(0, 0), t = v(1, 0), b = v(2, 0), c = v(2, 1), d = v(0, 1), e = v(0, -1), f = v(1, -1), g = v(2, -1);
  const auto rect = m.add_face(std::vector<qc::VertexHandle>{a, t, b, c, d});
  m.add_face(std::vector<qc::VertexHandle>{e, f, t, a});
  m.add_face(std::vector<qc::VertexHandle>{f, g, b, t});
  ASSERT_FALSE(m.is_boundary(t));
  const qc::CageGeometry geo(m, nullptr);
  const auto mesh_valence = [&](qc::VertexHandle u) { return static_cast<int>(m.valence(u)); };
  EXPECT_EQ(qc::geometric_corner_count(m, geo, rect, mesh_valence), 4);
  // Judged with valence 4 at (1,0) (the valence_of of a planned edit that adds an edge there), the
  // corner counts: five.
  const auto t_raised = [&](qc::VertexHandle u) { return u == t ? 4 : mesh_valence(u); };
  EXPECT_EQ(qc::geometric_corner_count(m, geo, rect, t_raised), 5);
}

// CageGeometry starts its walks over M from the cage's prop::kSurfaceLocation when the cage
// carries it (quad extraction copies M''s): the first query per vertex needs no BVH descent, and
// the answers are those of a CageGeometry without the property, also from stale locations.
TEST(CageGeometry, StartsWalksFromTheCagesSurfaceLocations) {
  qc::ShapeOptions so;
  so.samples = 1200;
  so.seed = 3;
  const qc::AnalyticShape s = qc::make_torus(2.0, 0.7, so);
  const qc::SurfaceIndex index(s.mesh);
  PolyMesh plain, tagged;
  for (PolyMesh* c : {&plain, &tagged}) {
    PolyMesh& cage = *c;
    for (auto v : s.mesh.vertices()) cage.add_vertex(s.mesh.point(v));
    for (auto f : s.mesh.faces()) {
      std::vector<qc::VertexHandle> vs;
      for (auto w : s.mesh.fv_range(f)) vs.push_back(qc::VertexHandle(w.idx()));
      cage.add_face(vs);
    }
  }
  OpenMesh::VPropHandleT<qc::SurfaceLocation> loc;
  tagged.add_property(loc, qc::prop::kSurfaceLocation);
  int stale = 0;
  for (auto v : s.mesh.vertices()) {
    // A face of v's 1-ring on M, or (every third vertex) a face two rings away: a stale location.
    auto f = *s.mesh.vf_range(v).begin();
    if (v.idx() % 3 == 0) {
      const auto w = s.mesh.to_vertex_handle(s.mesh.halfedge_handle(f));
      const auto far = s.mesh.to_vertex_handle(s.mesh.halfedge_handle(*s.mesh.vf_range(w).begin()));
      f = *s.mesh.vf_range(far).begin();
      ++stale;
    }
    tagged.property(loc, qc::VertexHandle(v.idx())).face = qc::FaceHandle(f.idx());
  }
  ASSERT_GT(stale, 100);
  const qc::CageGeometry a(plain, &index), b(tagged, &index);
  int checked = 0;
  for (auto v : tagged.vertices()) {
    ASSERT_FALSE(a.surface_face(v).is_valid());
    ASSERT_EQ(b.surface_face(v), tagged.property(loc, v).face);
    const Vec3d na = a.normal(v), nb = b.normal(v);
    ASSERT_LT((na - nb).norm(), 1e-12) << v.idx();
    EXPECT_EQ(a.surface_face(v), b.surface_face(v)) << v.idx();
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(s.mesh.n_vertices()));
  // A face's start: its first corner's (the writers' first corner).
  for (auto f : tagged.faces()) {
    const auto first = tagged.from_vertex_handle(tagged.halfedge_handle(f));
    ASSERT_EQ(b.surface_face(f), b.surface_face(first));
    ASSERT_TRUE(b.surface_face(f).is_valid());
  }
}

// A normal computed again for an unmoved vertex (after invalidate) keeps the closest point it was
// found from: it equals the first bit for bit, and a moved vertex's normal equals the one a fresh
// CageGeometry computes at the new position, also after a projection of the vertex elsewhere.
TEST(CageGeometry, NormalsAfterInvalidationMatchAFreshComputation) {
  qc::ShapeOptions so;
  so.samples = 900;
  so.seed = 7;
  const qc::AnalyticShape s = qc::make_torus(2.0, 0.7, so);
  const qc::SurfaceIndex index(s.mesh);
  PolyMesh cage;
  for (auto v : s.mesh.vertices()) cage.add_vertex(s.mesh.point(v) + 0.01 * s.normal[v.idx()]);
  for (auto f : s.mesh.faces()) {
    std::vector<qc::VertexHandle> vs;
    for (auto w : s.mesh.fv_range(f)) vs.push_back(qc::VertexHandle(w.idx()));
    cage.add_face(vs);
  }
  qc::CageGeometry geo(cage, &index);
  std::vector<Vec3d> first;
  for (auto v : cage.vertices()) first.push_back(geo.normal(v));
  geo.invalidate();
  int moved = 0;
  for (auto v : cage.vertices()) {
    ASSERT_EQ(geo.normal(v), first[v.idx()]) << v.idx();
    if (v.idx() % 5 == 0) {
      // A projection elsewhere moves the walk's start; the vertex then moves a little.
      geo.project(cage.point(v) + Vec3d(0.05, 0.0, 0.0), v);
      cage.point(v) += Vec3d(0.0, 0.003, 0.0);
      ++moved;
    }
  }
  geo.invalidate();
  const qc::CageGeometry fresh(cage, &index);
  for (auto v : cage.vertices()) ASSERT_LT((geo.normal(v) - fresh.normal(v)).norm(), 1e-12) << v.idx();
  EXPECT_GT(moved, 100);
}
