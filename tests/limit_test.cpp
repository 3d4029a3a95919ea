// Limit masks (subdiv/limit.h): refinement invariance of limit positions and normals, closed
// forms on regular / symmetric cages, crease and corner limits, unit normals, and agreement with
// Far::PrimvarRefiner::Limit on generated cages.
#include "testing/cage_builders.h"
#include "subdiv/catmull_clark.h"
#include "subdiv/limit.h"
#include "subdiv/osd_bridge.h"
#include "support/fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace qc;

namespace {

using qc::test::quad_cube;

RawMesh pole(int n) {  // an n-valent interior vertex in a ring of quads, curved
  RawMesh m;
  m.points.push_back(Vec3d(0, 0, 0.3));
  for (int i = 0; i < n; ++i) {
    double a = 2 * M_PI * i / n, b = 2 * M_PI * (i + 0.5) / n;
    m.points.push_back(Vec3d(std::cos(a), std::sin(a), 0.1 * std::cos(2 * a)));
    m.points.push_back(Vec3d(1.6 * std::cos(b), 1.6 * std::sin(b), -0.2));
  }
  for (int i = 0; i < n; ++i) {
    int e0 = 1 + 2 * i, f0 = 2 + 2 * i, e1 = 1 + 2 * ((i + 1) % n);
    m.faces.push_back({0, e0, f0, e1});
  }
  return m;
}

/// Limit at level L of vertex v equals the limit at level L+1 of its child (same index).
void check_invariance(const RawMesh& m, int levels, double tol_pos, double tol_deg) {
  SubdivOptions o;
  o.levels = levels + 1;
  o.t_vertices = false;
  SubdivResult r = refine(m, o);
  LimitResult a = evaluate_limit(r.levels[levels], r.scheme);
  LimitResult b = evaluate_limit(r.levels[levels + 1], r.scheme);
  for (int v = 0; v < r.levels[levels].num_vertices(); ++v) {
    EXPECT_LT((a.positions[v] - b.positions[v]).norm(), tol_pos) << "v" << v;
    if (a.tangent_defined[v] && b.tangent_defined[v] && r.levels[levels].vert_faces[v].size() > 2 &&
        !r.levels[levels].vert_nonmanifold[v] && r.levels[levels].rule[v] != VertexRule::Corner) {
      // (Corner "tangents" are the chords to the first two neighbours, as in OpenSubdiv: they
      // converge with the level but are not refinement invariant.)
      double ang = std::atan2(OpenMesh::cross(a.normals[v], b.normals[v]).norm(),
                              OpenMesh::dot(a.normals[v], b.normals[v])) * 180 / M_PI;
      EXPECT_LT(ang, tol_deg) << "v" << v;
    }
  }
}

}  // namespace

TEST(Limit, CubeLimitIsSymmetricWithRadialCornerNormals) {
  SubdivOptions o;
  o.levels = 1;
  SubdivResult r = refine(quad_cube(), o);
  LimitResult l = evaluate_limit(r.levels[1], r.scheme);
  for (int v = 0; v < 8; ++v) {
    Vec3d p = l.positions[v];
    EXPECT_NEAR(std::abs(p[0]), std::abs(p[1]), 1e-14);
    EXPECT_NEAR(std::abs(p[1]), std::abs(p[2]), 1e-14);
    Vec3d radial = p / p.norm();
    EXPECT_GT(OpenMesh::dot(l.normals[v], radial), 1 - 1e-12);  // outward, along the diagonal
  }
  for (const auto& n : l.normals) EXPECT_NEAR(n.norm(), 1.0, 1e-12);
}

TEST(Limit, PlanarGridLimitIsPlanarWithUpNormals) {
  TGridSpec s;
  s.amplitude = 0;
  SubdivOptions o;
  o.levels = 2;
  SubdivResult r = refine(make_t_grid(s), o);
  LimitResult l = evaluate_limit(r.levels.back(), r.scheme);
  for (size_t v = 0; v < l.positions.size(); ++v) {
    EXPECT_NEAR(l.positions[v][2], 0.0, 1e-15);
    EXPECT_GT(l.normals[v][2], 1 - 1e-12);
  }
}

TEST(Limit, RefinementInvariantAtRegularExtraordinaryCreaseAndCornerVertices) {
  for (int n : {3, 5, 6, 9}) check_invariance(pole(n), 1, 1e-13, 1e-9);
  RawMesh c = quad_cube();
  c.tags.creases = {{0, 1, 10.0}, {1, 3, 10.0}, {3, 2, 10.0}, {2, 0, 10.0}};  // a sharp loop
  c.tags.corners = {{7, 10.0}};
  check_invariance(c, 2, 1e-13, 1e-9);
  TGridSpec s;  // open grid: boundary crease and corner masks
  check_invariance(make_t_grid(s), 2, 1e-13, 1e-9);
  s.splits = {{2, 1, 2}};  // T-vertices (paper §5): limit via one more level, also invariant
  RawMesh t = make_t_grid(s);
  SubdivOptions o;
  o.levels = 2;
  SubdivResult r = refine(t, o);
  LimitResult a = evaluate_limit(r.levels[1], r.scheme);
  LimitResult b = evaluate_limit(r.levels[2], r.scheme);
  int nt = 0;
  for (int v = 0; v < r.levels[1].num_vertices(); ++v) {
    if (!r.levels[1].t_vertex[v]) continue;
    ++nt;
    EXPECT_LT((a.positions[v] - b.positions[v]).norm(), 1e-13);
  }
  EXPECT_EQ(nt, 4);
}

TEST(Limit, SharpCreaseLimitLiesOnTheCreaseCurve) {
  RawMesh c = quad_cube();
  c.tags.creases = {{0, 1, 10.0}, {1, 3, 10.0}, {3, 2, 10.0}, {2, 0, 10.0}};  // the z = -1 face loop
  SubdivOptions o;
  o.levels = 2;
  SubdivResult r = refine(c, o);
  LimitResult l = evaluate_limit(r.levels.back(), r.scheme);
  for (int v = 0; v < 4; ++v) {
    EXPECT_NEAR(l.positions[v][2], -1.0, 1e-14);  // planar crease loop stays in z = -1
    EXPECT_EQ(r.levels.back().rule[v], VertexRule::Crease);
  }
}

TEST(Limit, MasksAgreeWithOpenSubdivOnGeneratedCages) {
  for (const RawMesh& m : {quad_cube(), pole(5), pole(7), make_t_grid(TGridSpec{})}) {
    SubdivOptions o;
    o.levels = 2;
    o.t_vertices = false;
    OsdComparison c = compare_with_opensubdiv(m, o);
    EXPECT_LT(c.max_limit_deviation, 1e-13);
    EXPECT_LT(c.max_normal_angle_deg, 1e-8);
    EXPECT_GT(c.compared_normals, 20);
  }
}

TEST(Limit, NormalJumpMeasure) {
  // Two faces folded by 90 degrees across their shared edge.
  std::vector<Vec3d> p = {Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(1, 1, 0), Vec3d(0, 1, 0), Vec3d(1, 0, -1), Vec3d(1, 1, -1)};
  std::vector<std::vector<int>> f = {{0, 1, 2, 3}, {1, 4, 5, 2}};
  EXPECT_NEAR(max_normal_jump_deg(p, f, Vec3d(1, 0.5, 0), 5.0), 90.0, 1e-9);
  EXPECT_NEAR(max_normal_jump_deg(p, f, Vec3d(10, 10, 10), 1.0), 0.0, 1e-12);  // nothing in range
}
