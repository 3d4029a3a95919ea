// Tests for remesh/post/fidelity: refine_far_faces on cylinders, spheres and planar cages.
#include "remesh/post/fidelity.h"
#include "support/planar_fixtures.h"

#include "core/errors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using qc::test::CageBuilder;
using qc::test::count_faces_with;
using qc::test::plane_square;
using qc::PolyMesh;
using qc::Vec3d;

}  // namespace

namespace {
/// Open cylinder x² + y² = 1, 0 <= z <= 2, as a triangle mesh (nu × nv cells, two triangles each)
/// or as a quad cage (nu × nv quads) with the same vertex rings.
/// Vertex rings i = 0..nu-1 (around), j = 0..nv (up) of the cylinder, added to m.
template <class Mesh>
std::vector<qc::VertexHandle> cylinder_rings(Mesh& m, int nu, int nv, double height = 2.0) {
  std::vector<qc::VertexHandle> v;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double a = 2 * M_PI * i / nu;
      v.push_back(m.add_vertex(Vec3d(std::cos(a), std::sin(a), height * j / nv)));
    }
  return v;
}
qc::TriMesh cylinder_tris(int nu, int nv, double height = 2.0) {
  qc::TriMesh m;
  const auto v = cylinder_rings(m, nu, nv, height);
  auto id = [&](int i, int j) { return v[static_cast<size_t>(j * nu + (i % nu))]; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}
PolyMesh cylinder_quads(int nu, int nv) {
  PolyMesh m;
  const auto v = cylinder_rings(m, nu, nv);
  auto id = [&](int i, int j) { return v[static_cast<size_t>(j * nu + (i % nu))]; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) m.add_face(std::vector<qc::VertexHandle>{id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return m;
}
}  // namespace

TEST(Fidelity, FarQuadsOnACylinderAreSplitAlongTheAxis) {
  // 8 quads around: each spans 45° of the unit circle, its centre is 1 − cos 22.5° = 0.076 from
  // the surface (2.2% of the diagonal 2√3). Splitting the circumferential sides (the longer
  // ones, 0.77 against 0.25) halves the span: 1 − cos 11.25° = 0.019 = 0.55% < 1%.
  const qc::TriMesh M = cylinder_tris(128, 8);
  const qc::SurfaceIndex index(M);
  PolyMesh cage = cylinder_quads(8, 8);
  qc::FidelityOptions o;
  o.max_distance_rel_diag = 0.01;
  // The face budget: 2% of 64 faces allows no full column; one column takes 8 more faces.
  {
    PolyMesh capped = cylinder_quads(8, 8);
    const qc::FidelityStats c = qc::refine_far_faces(capped, index, o);
    EXPECT_EQ(c.sequences, 0);
    EXPECT_EQ(capped.n_faces(), 64u);
  }
  o.max_added_fraction = 1.0;
  const qc::FidelityStats st = qc::refine_far_faces(cage, index, o);
  EXPECT_EQ(st.faces_over_before, 64);
  EXPECT_EQ(st.faces_over_after, 0);
  EXPECT_EQ(st.sequences, 8);  // one per column: each extends from boundary to boundary
  EXPECT_EQ(cage.n_faces(), 128u);
  EXPECT_EQ(count_faces_with(cage, 4), 128);
  for (auto v : cage.vertices()) {
    const Vec3d p = cage.point(v);
    EXPECT_NEAR(std::hypot(p[0], p[1]), 1.0, 1e-3);  // new vertices are projected onto M
  }
  // Off (0) changes nothing; bad options are rejected.
  PolyMesh same = cylinder_quads(8, 8);
  o.max_distance_rel_diag = 0;
  EXPECT_EQ(qc::refine_far_faces(same, index, o).sequences, 0);
  EXPECT_EQ(same.n_faces(), 64u);
  o.max_distance_rel_diag = -1;
  EXPECT_THROW(qc::refine_far_faces(same, index, o), qc::UsageError);
}

namespace {
/// Cylinder cage of two rows: 8 bottom vertices, then two rings of 16 (z = 0, 0.25, 0.5). The
/// bottom row's faces are T-faces (pentagons): their top side has a flat middle vertex, which
/// has valence 3 (a T-vertex). The top row is 16 quads.
PolyMesh cylinder_t_faces() {
  PolyMesh m;
  std::vector<qc::VertexHandle> bottom, mid, top;
  for (int i = 0; i < 8; ++i) {
    const double a = 2 * M_PI * i / 8;
    bottom.push_back(m.add_vertex(Vec3d(std::cos(a), std::sin(a), 0)));
  }
  for (int i = 0; i < 16; ++i) {
    const double a = 2 * M_PI * i / 16;
    mid.push_back(m.add_vertex(Vec3d(std::cos(a), std::sin(a), 0.25)));
    top.push_back(m.add_vertex(Vec3d(std::cos(a), std::sin(a), 0.5)));
  }
  for (int i = 0; i < 8; ++i)
    m.add_face(std::vector<qc::VertexHandle>{bottom[i], bottom[(i + 1) % 8], mid[(2 * i + 2) % 16], mid[2 * i + 1], mid[2 * i]});
  for (int i = 0; i < 16; ++i)
    m.add_face(std::vector<qc::VertexHandle>{mid[i], mid[(i + 1) % 16], top[(i + 1) % 16], top[i]});
  return m;
}

/// A unit sphere as a fine latitude-longitude triangle mesh (the reference surface).
qc::TriMesh uv_sphere(int nu, int nv) {
  qc::TriMesh m;
  std::vector<qc::VertexHandle> v;
  const auto south = m.add_vertex(Vec3d(0, 0, -1)), north = m.add_vertex(Vec3d(0, 0, 1));
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = M_PI * j / nv - M_PI / 2, ph = 2 * M_PI * i / nu;
      v.push_back(m.add_vertex(Vec3d(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th))));
    }
  auto id = [&](int i, int j) { return v[static_cast<size_t>((j - 1) * nu + (i % nu))]; };
  for (int i = 0; i < nu; ++i) {
    m.add_face(south, id(i + 1, 1), id(i, 1));
    m.add_face(north, id(i, nv - 1), id(i + 1, nv - 1));
    for (int j = 1; j + 1 < nv; ++j) {
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
  return m;
}
}  // namespace

TEST(Fidelity, AMidlineEndsAtTheFlatVertexInTheMiddleOfASide) {
  // The bottom T-faces span 45° (centre 0.076 from the surface, 3.7% of the diagonal 2.06): their
  // longer midline runs from the middle of the bottom arc to the T-vertex on the top side, which
  // then stops being a T-vertex. Every face ends a quad spanning 22.5° (0.019, 0.64% < 1%).
  const qc::TriMesh M = cylinder_tris(128, 4, 0.5);
  const qc::SurfaceIndex index(M);
  PolyMesh cage = cylinder_t_faces();
  qc::FidelityOptions o;
  o.max_distance_rel_diag = 0.01;
  o.max_added_fraction = 1.0;
  const qc::FidelityStats st = qc::refine_far_faces(cage, index, o);
  // The 8 T-faces, and top-row quads that are the closest fans to points of M under the T-faces'
  // top sides (the reference side charges the nearest face); splitting the T-faces clears them.
  EXPECT_GE(st.faces_over_before, 8);
  EXPECT_LE(st.faces_over_before, 16);
  EXPECT_EQ(st.faces_over_after, 0);
  EXPECT_EQ(st.sequences, 8);
  EXPECT_EQ(st.undone, 0);
  EXPECT_EQ(cage.n_faces(), 32u);
  EXPECT_EQ(count_faces_with(cage, 4), 32);
  EXPECT_EQ(cage.n_vertices(), 48u);  // 8 new vertices on the bottom boundary, none on the T side
  for (auto v : cage.vertices())
    if (!cage.is_boundary(v)) {
      EXPECT_EQ(cage.valence(v), 4u);
    }
}

TEST(Fidelity, FarTrianglesAreSplitIntoQuads) {
  // An octahedron inscribed in the unit sphere: each face's centre is 1 − 1/√3 = 0.42 from the
  // sphere (12% of the diagonal 2√3). The first split adds the midpoints of its sides, which are
  // then flat vertices on its neighbours' sides and are reused: 8 triangles → 24 quads around
  // 8 centres, one Catmull-Clark step projected onto the sphere.
  const qc::TriMesh M = uv_sphere(96, 48);
  const qc::SurfaceIndex index(M);
  PolyMesh cage;
  const Vec3d P[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<qc::VertexHandle> v;
  for (const Vec3d& p : P) v.push_back(cage.add_vertex(p));
  const int tris[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const auto& t : tris) ASSERT_TRUE(cage.add_face(v[t[0]], v[t[1]], v[t[2]]).is_valid());
  qc::FidelityOptions o;
  o.max_distance_rel_diag = 0.05;
  o.max_added_fraction = 4.0;
  const qc::FidelityStats st = qc::refine_far_faces(cage, index, o);
  EXPECT_EQ(st.faces_over_before, 8);
  EXPECT_EQ(st.faces_over_after, 0);
  EXPECT_EQ(st.sequences, 8);
  EXPECT_EQ(cage.n_faces(), 24u);
  EXPECT_EQ(count_faces_with(cage, 4), 24);
  EXPECT_EQ(cage.n_vertices(), 26u);  // 6 corners, 12 edge midpoints, 8 centres
  for (auto u : cage.vertices()) EXPECT_NEAR(cage.point(u).norm(), 1.0, 2e-3);  // all on M
}

TEST(Fidelity, AFarQuadIsWrittenWithTheDiagonalCloserToTheSurface) {
  // A non-planar quad over a saddle-free bump: two opposite corners lie on z = 0.2, the other two
  // on z = 0 of the reference "roof" (two planes meeting along the diagonal y = x). The fan from
  // a corner on the ridge follows the roof exactly; the other diagonal cuts 0.1 below the ridge.
  qc::TriMesh roof;
  const auto a = roof.add_vertex(Vec3d(0, 0, 0.2)), b = roof.add_vertex(Vec3d(1, 0, 0)),
             c = roof.add_vertex(Vec3d(1, 1, 0.2)), d = roof.add_vertex(Vec3d(0, 1, 0));
  roof.add_face(a, b, c);
  roof.add_face(a, c, d);
  const qc::SurfaceIndex index(roof);
  PolyMesh cage;
  const auto A = cage.add_vertex(Vec3d(0, 0, 0.2)), B = cage.add_vertex(Vec3d(1, 0, 0)),
             C = cage.add_vertex(Vec3d(1, 1, 0.2)), D = cage.add_vertex(Vec3d(0, 1, 0));
  // Listed from B: the fan (B, C, D), (B, D, A) uses the diagonal B–D, 0.1 below the ridge.
  const auto f = cage.add_face(std::vector<qc::VertexHandle>{B, C, D, A});
  cage.set_halfedge_handle(f, cage.find_halfedge(B, C));
  qc::FidelityOptions o;
  o.max_distance_rel_diag = 0.02;   // of the diagonal 1.43: 0.029; the B–D fan is ~0.1 off
  o.max_added_fraction = 0;  // no splits: only the written fan may change
  const qc::FidelityStats st = qc::refine_far_faces(cage, index, o);
  EXPECT_EQ(st.faces_over_before, 1);
  EXPECT_EQ(st.fans_rotated, 1);  // (the vertex centroid, 0.1 under the ridge, stays far)
  const auto h = cage.halfedge_handle(*cage.faces_begin());
  const auto first = cage.from_vertex_handle(h);
  EXPECT_TRUE(first == A || first == C);  // the fan now runs along the ridge A–C
}

TEST(Fidelity, APartOfTheSurfaceTheCageCutsOffChargesTheFaceNearest) {
  // M: the square [0, 2]² (a 40 × 40 grid) with one vertex at (0.7, 0.7) lifted to z = 0.3, a thin
  // spike. The cage: 2 × 2 flat quads. Every sample of the cage (centroids, edge midpoints, the
  // 1/8 grid of its fans) lies on the flat part of M, so only the reference side sees the spike:
  // its tip is 0.3 (10% of the diagonal) from the cage and charges the quad below it.
  qc::TriMesh M;
  const int n = 40;
  std::vector<qc::VertexHandle> g;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = 2.0 * i / n, y = 2.0 * j / n;
      g.push_back(M.add_vertex(Vec3d(x, y, i == 14 && j == 14 ? 0.3 : 0.0)));
    }
  auto id = [&](int i, int j) { return g[static_cast<size_t>(j * (n + 1) + i)]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      M.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      M.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) b.face({{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}});
  qc::FidelityOptions o;
  o.max_distance_rel_diag = 0.02;
  o.max_added_fraction = 1.0;
  const qc::FidelityStats st = qc::refine_far_faces(b.mesh, index, o);
  EXPECT_EQ(st.faces_charged_from_reference, 1);
  EXPECT_EQ(st.faces_over_before, 1);
  EXPECT_GE(st.sequences, 1);
  EXPECT_GT(b.mesh.n_faces(), 4u);
  // The charged quad is split into four around the spike's tip itself (a midline split would
  // leave the tip as far as before). The needle is thinner than any face, so the faces to
  // its tip stay far from M by their own samples.
  double nearest = 1e9;
  for (auto v : b.mesh.vertices()) nearest = std::min(nearest, (b.mesh.point(v) - Vec3d(0.7, 0.7, 0.3)).norm());
  EXPECT_LT(nearest, 1e-12);
}

TEST(Fidelity, SameResultForAnyThreadCount) {
  // The per-face errors, the reference-side queries and the fan rotation run in parallel
  // (fidelity.cpp): one and two threads must give the same cage. 16 × 48 quads (each spanning
  // 22.5° of the circle, 0.019 from M at its centre) over a fine cylinder: with the limit at 0.4%
  // of the diagonal (0.011) every face is too far; at 1.2% (0.034) every one is within a quarter
  // of the limit, so no face is split.
  const qc::TriMesh M = cylinder_tris(256, 48);
  const qc::SurfaceIndex index(M);
  for (const double limit : {0.004, 0.012}) {
    PolyMesh one = cylinder_quads(16, 48), two = cylinder_quads(16, 48);
    qc::FidelityOptions o;
    o.max_distance_rel_diag = limit;
    o.max_added_fraction = 0.25;
    o.threads = 1;
    const qc::FidelityStats s1 = qc::refine_far_faces(one, index, o);
    o.threads = 2;
    const qc::FidelityStats s2 = qc::refine_far_faces(two, index, o);
    EXPECT_EQ(s1.faces_over_before, limit < 0.01 ? 768 : 0) << limit;
    EXPECT_EQ(s1.faces_over_before, s2.faces_over_before) << limit;
    EXPECT_EQ(s1.faces_over_after, s2.faces_over_after) << limit;
    EXPECT_EQ(s1.sequences, s2.sequences) << limit;
    EXPECT_EQ(s1.fans_rotated, s2.fans_rotated) << limit;
    EXPECT_EQ(s1.sequences > 0, limit < 0.01) << limit;
    ASSERT_EQ(one.n_faces(), two.n_faces()) << limit;
    ASSERT_EQ(one.n_vertices(), two.n_vertices()) << limit;
    int differ = 0;
    for (auto v : one.vertices()) differ += one.point(v) != two.point(v);
    for (auto f : one.faces())
      differ += one.from_vertex_handle(one.halfedge_handle(f)) != two.from_vertex_handle(two.halfedge_handle(f));
    EXPECT_EQ(differ, 0) << limit;
  }
  qc::FidelityOptions bad;
  bad.threads = -1;
  PolyMesh cage = cylinder_quads(8, 8);
  EXPECT_THROW(qc::refine_far_faces(cage, index, bad), qc::UsageError);
}
