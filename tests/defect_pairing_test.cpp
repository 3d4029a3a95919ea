// Tests for remesh/post/defect_pairing: re-quadrangulation of regions holding two non-quad faces, on
// hand-built planar cages lying on a planar SurfaceIndex mesh.
#include "remesh/post/defect_pairing.h"
#include "support/planar_fixtures.h"

#include "core/errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

namespace {

using qc::PolyMesh;
using qc::test::CageBuilder;
using qc::test::plane_square;
using qc::test::grid_cells;
using Pts = std::vector<std::pair<double, double>>;

/// Mean |θ − 90°| over the geometric (non-flat) corners of all faces, degrees.
double mean_corner_deviation(const PolyMesh& m, const qc::SurfaceIndex& M) {
  const qc::CageGeometry geo(m, &M);
  double s = 0;
  int n = 0;
  for (auto f : m.faces())
    for (auto h : m.fh_range(f)) {
      const double a = geo.corner_angle(h) * 180.0 / M_PI;
      if (std::abs(a - 180.0) < 25.0) continue;
      s += std::abs(a - 90.0);
      ++n;
    }
  return n ? s / n : 0.0;
}

int count_valence(const PolyMesh& m, unsigned k) {
  int c = 0;
  for (auto f : m.faces()) c += m.valence(f) == k ? 1 : 0;
  return c;
}

/// A 4×3 grid whose cells (1,1) and (2,1) are cut by the slanted edge (2,1)-(1,2) into a triangle
/// and a trapezoid with a T-vertex at (2,2) (a T-quad, not a defect).
PolyMesh triangle_beside_a_t_quad() {
  CageBuilder b;
  grid_cells(b, 0, 4, 0, 3, [](int x, int y) { return y == 1 && (x == 1 || x == 2); });
  b.face({{1, 1}, {2, 1}, {1, 2}});
  b.face({{2, 1}, {3, 1}, {3, 2}, {2, 2}, {1, 2}});
  return b.mesh;
}

TEST(DefectPairing, TriangleNextToATQuadBecomesTwoSquares) {
  // The chord (2,1)-(2,2) restores two unit squares and removes the T-vertex.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = triangle_beside_a_t_quad();
  EXPECT_EQ(qc::count_defects(cage, index), 1);
  const qc::DefectPairingStats st = qc::pair_defects(cage, index);
  EXPECT_EQ(st.defects_before, 1);
  EXPECT_EQ(st.defects_after, 0);
  EXPECT_EQ(st.regions, 1);
  EXPECT_EQ(cage.n_faces(), 12u);
  EXPECT_EQ(count_valence(cage, 4), 12);
  EXPECT_NEAR(mean_corner_deviation(cage, index), 0.0, 1e-9);
  EXPECT_EQ(cage.n_vertices(), 20u);
}

/// Faces of m as index lists, in face order.
std::vector<std::vector<int>> face_lists(const PolyMesh& m) {
  std::vector<std::vector<int>> out;
  for (auto f : m.faces()) {
    out.emplace_back();
    for (auto v : m.fv_range(f)) out.back().push_back(v.idx());
  }
  return out;
}

TEST(DefectPairing, TheRegionsArePlannedOnThreadsWithTheSerialResult) {
  // 10 × 4 blocks of 4 × 3 cells, each holding the triangle beside a T-quad: enough regions for
  // two threads, and each pattern pairs on its own.
  CageBuilder b;
  for (int by = 0; by < 4; ++by)
    for (int bx = 0; bx < 10; ++bx) {
      const int x0 = 4 * bx, y0 = 3 * by;
      grid_cells(b, x0, x0 + 4, y0, y0 + 3, [&](int x, int y) { return y == y0 + 1 && (x == x0 + 1 || x == x0 + 2); });
      b.face({{x0 + 1, y0 + 1}, {x0 + 2, y0 + 1}, {x0 + 1, y0 + 2}});
      b.face({{x0 + 2, y0 + 1}, {x0 + 3, y0 + 1}, {x0 + 3, y0 + 2}, {x0 + 2, y0 + 2}, {x0 + 1, y0 + 2}});
    }
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh serial = b.mesh, threaded = b.mesh;
  qc::DefectPairingOptions o;
  const qc::DefectPairingStats s1 = qc::pair_defects(serial, index, o);
  o.threads = 2;
  const qc::DefectPairingStats s2 = qc::pair_defects(threaded, index, o);
  EXPECT_EQ(s1.defects_before, 40);
  EXPECT_EQ(s1.defects_after, 0);
  EXPECT_EQ(s1.regions, 40);
  EXPECT_EQ(s2.defects_after, s1.defects_after);
  EXPECT_EQ(s2.regions, s1.regions);
  EXPECT_EQ(face_lists(threaded), face_lists(serial));
  EXPECT_EQ(serial.n_faces(), 480u);
}

TEST(DefectPairing, NewFacesMaySagAsFarAsAQuarterOfTheCagesEdge) {
  // The triangle beside a T-quad 0.1 above its plane: every new face's centroid is 0.1 from M, more
  // than 0.25% of M's diagonal (0.035) but less than a quarter of the cage's mean edge (~1).
  const qc::TriMesh M = plane_square(-5, 5);
  const qc::SurfaceIndex index(M);
  PolyMesh lifted = triangle_beside_a_t_quad();
  for (auto v : lifted.vertices()) lifted.set_point(v, lifted.point(v) + qc::Vec3d(0, 0, 0.1));
  PolyMesh cage = lifted;
  EXPECT_EQ(qc::pair_defects(cage, index).defects_after, 0);
  // The diagonal term alone refuses the region.
  qc::DefectPairingOptions o;
  o.max_surface_distance_rel_edge = 0;
  PolyMesh cage0 = lifted;
  EXPECT_EQ(qc::pair_defects(cage0, index, o).defects_after, 1);
  EXPECT_EQ(cage0.n_faces(), lifted.n_faces());
  // A twentieth of the mean edge is below the lift: refused too.
  o.max_surface_distance_rel_edge = 0.05;
  PolyMesh cage1 = lifted;
  EXPECT_EQ(qc::pair_defects(cage1, index, o).defects_after, 1);
}

TEST(DefectPairing, TrianglePairsWithATQuadThroughTheQuadBetween) {
  // Row y = 1, cells 1..3: triangle, a parallelogram with 45° corners, a T-quad trapezoid.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  grid_cells(b, 0, 5, 0, 3, [](int x, int y) { return y == 1 && x >= 1 && x <= 3; });
  b.face({{1, 1}, {2, 1}, {1, 2}});
  b.face({{2, 1}, {3, 1}, {2, 2}, {1, 2}});
  b.face({{3, 1}, {4, 1}, {4, 2}, {3, 2}, {2, 2}});
  PolyMesh cage = b.mesh;
  const qc::DefectPairingStats st = qc::pair_defects(cage, index);
  EXPECT_EQ(st.defects_after, 0);
  EXPECT_EQ(cage.n_faces(), 15u);
  EXPECT_EQ(count_valence(cage, 4), 15);
  EXPECT_NEAR(mean_corner_deviation(cage, index), 0.0, 1e-9);

  // With regions of two faces only the triangle + parallelogram (or a grid square) is tried, and
  // the one face it could become has 45° corners, beyond a 40° limit.
  PolyMesh cage0 = b.mesh;
  qc::DefectPairingOptions o;
  o.max_region_faces = 2;
  o.max_corner_dev_deg = 40;
  EXPECT_EQ(qc::pair_defects(cage0, index, o).defects_after, 1);
  EXPECT_EQ(cage0.n_faces(), b.mesh.n_faces());
}

TEST(DefectPairing, HexagonSplitsIntoTwoQuads) {
  // A 2×1 rectangle with its two long sides bent outwards by 0.5: a convex hexagon (corners 117°
  // and 127°).
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {1, -0.5}, {2, 0}, {2, 1}, {1, 1.5}, {0, 1}});
  PolyMesh cage = b.mesh;
  const qc::DefectPairingStats st = qc::pair_defects(cage, index);
  EXPECT_EQ(st.defects_before, 1);
  EXPECT_EQ(st.defects_after, 0);
  ASSERT_EQ(cage.n_faces(), 2u);
  EXPECT_EQ(count_valence(cage, 4), 2);
  // The chord is the middle one, (1,-0.5)-(1,1.5): every corner is 90° ± 26.6°.
  EXPECT_NEAR(mean_corner_deviation(cage, index), 26.57, 0.01);
  EXPECT_TRUE(cage.find_halfedge(b.v(1, -0.5), b.v(1, 1.5)).is_valid());
}

TEST(DefectPairing, LeavesALonelyTriangleAndBadRegionsAlone) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  {  // One triangle in a grid (its partner would be far away): nothing to pair.
    CageBuilder b;
    grid_cells(b, 0, 4, 0, 3, [](int x, int y) { return y == 1 && x == 1; });
    b.face({{1, 1}, {2, 1}, {2, 2}});
    b.face({{1, 1}, {2, 2}, {1, 2}});
    PolyMesh cage = b.mesh;
    // Two triangles: a pair, merged into the unit square.
    EXPECT_EQ(qc::pair_defects(cage, index).defects_after, 0);
    EXPECT_EQ(cage.n_faces(), 12u);
  }
  {  // Triangle and pentagon separated by a feature edge stay as they are.
    CageBuilder b;
    grid_cells(b, 0, 4, 0, 3, [](int x, int y) { return y == 1 && (x == 1 || x == 2); });
    b.face({{1, 1}, {2, 1}, {1, 2}});
    b.face({{2, 1}, {3, 1}, {3, 2}, {2, 2}, {1, 2}});
    PolyMesh cage = b.mesh;
    qc::test::tag_one_feature(cage, b.v(2, 1), b.v(1, 2));
    qc::DefectPairingOptions o;
    o.max_corner_dev_deg = 40;  // at 60° the triangle would join a grid square into a 45° trapezoid
    const qc::DefectPairingStats st = qc::pair_defects(cage, index, o);
    EXPECT_EQ(st.defects_after, 1);
    EXPECT_EQ(st.regions, 0);
    EXPECT_EQ(cage.n_faces(), 12u);
  }
  {  // A thin triangle + pentagon pair whose only quads would be 50° off: refused at 40°.
    CageBuilder b;
    b.face({{0, 0}, {1, 0}, {-2, 1}});
    b.face({{1, 0}, {2, 0}, {2, 1}, {1, 1}, {-2, 1}});
    PolyMesh cage = b.mesh;
    EXPECT_EQ(qc::pair_defects(cage, index).defects_after, 2);
    EXPECT_EQ(cage.n_faces(), 2u);
  }
}

TEST(DefectPairing, KeepsFeatureTagsOfTheRegionBoundary) {
  // The pair sits on the boundary of the cage: its boundary edges are deleted and re-created with
  // the faces, and their tags must survive.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  grid_cells(b, 0, 4, 0, 2, [](int x, int y) { return y == 0 && (x == 1 || x == 2); });
  b.face({{1, 0}, {2, 0}, {1, 1}});
  b.face({{2, 0}, {3, 0}, {3, 1}, {2, 1}, {1, 1}});
  PolyMesh cage = b.mesh;
  OpenMesh::EPropHandleT<double> cs;
  cage.add_property(cs, qc::prop::kCreaseSharpness);
  for (auto e : cage.edges()) cage.property(cs, e) = cage.is_boundary(e) ? 3.0 : 0.0;
  const qc::DefectPairingStats st = qc::pair_defects(cage, index);
  EXPECT_EQ(st.defects_after, 0);
  for (auto e : cage.edges()) EXPECT_EQ(cage.property(cs, e), cage.is_boundary(e) ? 3.0 : 0.0);
}

TEST(DefectPairing, RejectsBadOptions) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage;
  qc::DefectPairingOptions o;
  o.max_region_faces = 0;
  EXPECT_THROW(qc::pair_defects(cage, index, o), qc::UsageError);
  o = {};
  o.max_corner_dev_deg = 0;
  EXPECT_THROW(qc::pair_defects(cage, index, o), qc::UsageError);
  o = {};
  o.max_surface_distance_rel_edge = -1;
  EXPECT_THROW(qc::pair_defects(cage, index, o), qc::UsageError);
}

}  // namespace
