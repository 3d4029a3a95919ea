// Tests for straighten_t_corners (remesh/post/t_straightening.h) on hand-built planar cages lying
// on a planar SurfaceIndex mesh.
#include "remesh/post/t_straightening.h"
#include "support/planar_fixtures.h"

#include "remesh/post/cage_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using qc::PolyMesh;
using qc::test::CageBuilder;
using qc::test::plane_square;

/// A pentagon P = (0,1), v = (1, 1 - e), (2,1), (2,2), (0,2) above two quads that meet at v, so that
/// v has valence 3 and its corner in P is 180° − 2 atan(e).
CageBuilder near_t(double e) {
  CageBuilder b;
  b.face({{0, 1}, {1, 1 - e}, {2, 1}, {2, 2}, {0, 2}});
  b.face({{0, 0}, {1, 0}, {1, 1 - e}, {0, 1}});
  b.face({{1, 0}, {2, 0}, {2, 1}, {1, 1 - e}});
  return b;
}

int geometric_quads(const PolyMesh& m) {
  const qc::CageGeometry geo(m, nullptr);
  int n = 0;
  for (auto f : m.faces())
    n += m.valence(f) == 4 ||
                 qc::geometric_corner_count(m, geo, f, [&](qc::VertexHandle v) { return static_cast<int>(m.valence(v)); }) == 4
             ? 1
             : 0;
  return n;
}

TEST(TStraightening, ANearTCornerIsMadeStraight) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b = near_t(std::tan(15.0 * M_PI / 180.0));  // corner 150°
  const qc::VertexHandle v = b.v(1, 1 - std::tan(15.0 * M_PI / 180.0));
  ASSERT_EQ(b.mesh.valence(v), 3u);
  EXPECT_EQ(geometric_quads(b.mesh), 2);
  const qc::TStraightenStats st = qc::straighten_t_corners(b.mesh, index);
  EXPECT_EQ(st.candidates, 1);
  EXPECT_EQ(st.straightened, 1);
  // Three quarters of the way to the chord y = 1: the first trial at 165° or more.
  EXPECT_NEAR(b.mesh.point(v)[1], 1 - 0.25 * std::tan(15.0 * M_PI / 180.0), 1e-9);
  EXPECT_NEAR(b.mesh.point(v)[0], 1.0, 1e-12);
  EXPECT_EQ(b.mesh.point(v)[2], 0.0);
  EXPECT_EQ(geometric_quads(b.mesh), 3);
}

TEST(TStraightening, CornersBelowTheStartAndStraightOnesAreLeftAlone) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  for (double deg : {110.0, 170.0}) {
    CageBuilder b = near_t(std::tan((180.0 - deg) / 2 * M_PI / 180.0));
    const PolyMesh before = b.mesh;
    const qc::TStraightenStats st = qc::straighten_t_corners(b.mesh, index);
    EXPECT_EQ(st.candidates, 0) << deg;
    for (auto u : b.mesh.vertices()) EXPECT_EQ(b.mesh.point(u), before.point(u)) << deg;
  }
}

TEST(TStraightening, AMoveThatLeavesAFaceAgainstMIsUndone) {
  // M's plane facing -z: v's faces are against M at every trial, so v stays where it was.
  qc::TriMesh M;
  auto a = M.add_vertex({-100, -100, 0}), b = M.add_vertex({100, -100, 0}), c = M.add_vertex({100, 100, 0}),
       d = M.add_vertex({-100, 100, 0});
  M.add_face(a, c, b);
  M.add_face(a, d, c);
  const qc::SurfaceIndex index(M);
  CageBuilder cage = near_t(std::tan(15.0 * M_PI / 180.0));
  const qc::VertexHandle v = cage.v(1, 1 - std::tan(15.0 * M_PI / 180.0));
  const qc::Vec3d p = cage.mesh.point(v);
  const qc::TStraightenStats st = qc::straighten_t_corners(cage.mesh, index);
  EXPECT_EQ(st.candidates, 1);
  EXPECT_EQ(st.straightened, 0);
  EXPECT_EQ(cage.mesh.point(v), p);
}

}  // namespace
