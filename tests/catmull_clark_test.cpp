// Catmull-Clark refinement on generated cages: counts, exact rules (face/edge/vertex points,
// crease and corner rules, semi-sharp decay, boundary modes), agreement with OpenSubdiv on every
// tag combination, non-manifold input, bad input, and the `subdivide` command.
#include "core/errors.h"
#include "core/io.h"
#include "testing/cage_builders.h"
#include "subdiv/catmull_clark.h"
#include "subdiv/osd_bridge.h"
#include "support/test_support.h"
#include "support/fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace qc;

namespace {

using qc::test::quad_cube;

RawMesh grid(int n, double bump = 0.2) {  // n x n quads over [0,n]^2, z = bump * x * y / n^2
  TGridSpec s;
  s.nx = s.ny = n;
  s.amplitude = 0;
  RawMesh m = make_t_grid(s);
  for (auto& p : m.points) p[2] = bump * p[0] * p[1] / (n * n) + 0.05 * std::sin(p[0] + 2 * p[1]);
  return m;
}

int gid(int n, int i, int j) { return j * (n + 1) + i; }

double compare(const RawMesh& m, int levels, bool t = false) {
  SubdivOptions o;
  o.levels = levels;
  o.t_vertices = t;
  OsdComparison c = compare_with_opensubdiv(m, o);
  EXPECT_EQ(c.unmapped, 0);
  EXPECT_GT(c.compared_points, 0);
  EXPECT_LT(c.max_limit_deviation, 1e-12);
  EXPECT_LT(c.max_normal_angle_deg, 1e-8);
  return c.max_refined_deviation;
}

}  // namespace

TEST(CatmullClark, CubeCountsAndSymmetry) {
  SubdivOptions o;
  o.levels = 3;
  SubdivStats st;
  SubdivResult r = refine(quad_cube(), o, &st);
  EXPECT_EQ(st.level_vertices, (std::vector<int>{8, 26, 98, 386}));
  EXPECT_EQ(st.level_faces, (std::vector<int>{6, 24, 96, 384}));
  // Level 1 corner: (Q + 2R + (n-3)S)/n with n=3: Q = mean of face points, R = mean of edge midpoints.
  const Vec3d& c = r.levels[1].points[7];  // child of (1,1,1)
  double q = 1.0 / 3.0, rr = 2.0 / 3.0;     // per coordinate
  double expect = (q + 2 * rr) / 3.0;       // S term has weight 0
  EXPECT_NEAR(c[0], expect, 1e-15);
  EXPECT_NEAR(c[1], expect, 1e-15);
  EXPECT_NEAR(c[2], expect, 1e-15);
  // Face point of face 1 (z = 1) is its centroid.
  EXPECT_NEAR((r.levels[1].points[8 + 1] - Vec3d(0, 0, 1)).norm(), 0, 1e-15);
}

TEST(CatmullClark, PlanarGridStaysPlanarAndBoundaryIsBSpline) {
  RawMesh m = grid(4, 0.0);
  for (auto& p : m.points) p[2] = 0;
  SubdivOptions o;
  o.levels = 2;
  SubdivResult r = refine(m, o);
  for (const auto& p : r.levels.back().points) EXPECT_NEAR(p[2], 0.0, 1e-15);
  // Edge-only boundary: a boundary vertex moves by the cubic B-spline rule 1/8 (a + 6v + b); on a
  // straight, uniform boundary it stays put. The corner (0,0) stays with edge-only too (crease rule
  // of its two boundary edges gives 3/4 v + 1/8 (a + b) = v - 1/8 (2v - a - b) ... = (0.125, 0.125)).
  const auto& L1 = r.levels[1];
  EXPECT_NEAR((L1.points[gid(4, 2, 0)] - Vec3d(2, 0, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((L1.points[gid(4, 0, 0)] - Vec3d(0.125, 0.125, 0)).norm(), 0, 1e-15);
  o.boundary = BoundaryInterpolation::EdgeAndCorner;
  SubdivResult rc = refine(m, o);
  EXPECT_NEAR((rc.levels[1].points[gid(4, 0, 0)] - Vec3d(0, 0, 0)).norm(), 0, 1e-15);  // sharpened corner
}

TEST(CatmullClark, InfiniteCreaseUsesCreaseRules) {
  const int n = 4;
  RawMesh m = grid(n);
  for (int i = 0; i < n; ++i) m.tags.creases.push_back({gid(n, i, 2), gid(n, i + 1, 2), 10.0});
  SubdivOptions o;
  o.levels = 1;
  SubdivResult r = refine(m, o);
  const auto& L0 = r.levels[0];
  const auto& L1 = r.levels[1];
  int v = gid(n, 2, 2);
  Vec3d expect = 0.75 * L0.points[v] + 0.125 * (L0.points[gid(n, 1, 2)] + L0.points[gid(n, 3, 2)]);
  EXPECT_LT((L1.points[v] - expect).norm(), 1e-15);
  EXPECT_EQ(L0.rule[v], VertexRule::Crease);
  int e = L0.find_edge(gid(n, 2, 2), gid(n, 3, 2));
  Vec3d mid = 0.5 * (L0.points[gid(n, 2, 2)] + L0.points[gid(n, 3, 2)]);
  EXPECT_LT((L1.points[L0.num_vertices() + L0.num_faces() + e] - mid).norm(), 1e-15);
  // The crease persists: its child edges stay infinitely sharp.
  EXPECT_FLOAT_EQ(L1.edge_sharpness[L1.find_edge(v, L0.num_vertices() + L0.num_faces() + e)], 10.0f);
  EXPECT_LT(compare(m, 3), 1e-12);
}

TEST(CatmullClark, SemiSharpCreaseDecaysBetweenSmoothAndSharp) {
  const int n = 4;
  RawMesh smooth = grid(n), semi = grid(n), sharp = grid(n);
  for (int i = 0; i < n; ++i) {
    semi.tags.creases.push_back({gid(n, i, 2), gid(n, i + 1, 2), 1.5});
    sharp.tags.creases.push_back({gid(n, i, 2), gid(n, i + 1, 2), 10.0});
  }
  SubdivOptions o;
  o.levels = 3;
  auto a = refine(smooth, o).levels.back().points[gid(n, 2, 2)];
  auto b = refine(semi, o).levels.back().points[gid(n, 2, 2)];
  auto c = refine(sharp, o).levels.back().points[gid(n, 2, 2)];
  EXPECT_GT((a - b).norm(), 1e-4);
  EXPECT_GT((c - b).norm(), 1e-4);
  EXPECT_LT((a - b).norm(), (a - c).norm());
  // Sharpness 1.5 -> 0.5 -> 0: the rule goes crease, crease (blended), smooth.
  SubdivResult r = refine(semi, o);
  EXPECT_EQ(r.levels[0].rule[gid(n, 2, 2)], VertexRule::Crease);
  EXPECT_EQ(r.levels[1].rule[gid(n, 2, 2)], VertexRule::Crease);
  EXPECT_EQ(r.levels[2].rule[gid(n, 2, 2)], VertexRule::Smooth);
  EXPECT_LT(compare(semi, 3), 1e-12);
}

TEST(CatmullClark, ChaikinDiffersFromUniformOnVaryingSharpness) {
  const int n = 4;
  RawMesh m = grid(n);
  for (int i = 0; i < n; ++i) m.tags.creases.push_back({gid(n, i, 2), gid(n, i + 1, 2), 0.5 + 0.8 * i});
  SubdivOptions o;
  o.levels = 3;
  auto u = refine(m, o);
  m.tags.crease_method = CreaseMethod::Chaikin;
  auto c = refine(m, o);
  double diff = 0;
  for (size_t v = 0; v < u.levels.back().points.size(); ++v)
    diff = std::max(diff, (u.levels.back().points[v] - c.levels.back().points[v]).norm());
  EXPECT_GT(diff, 1e-4);
  EXPECT_LT(compare(m, 3), 1e-12);
  m.tags.crease_method = CreaseMethod::Uniform;
  EXPECT_LT(compare(m, 3), 1e-12);
}

TEST(CatmullClark, CornersHolesBoundaryModesAgreeWithOpenSubdiv) {
  const int n = 4;
  for (auto b : {BoundaryInterpolation::None, BoundaryInterpolation::EdgeOnly, BoundaryInterpolation::EdgeAndCorner}) {
    RawMesh m = grid(n);
    m.tags.boundary = b;
    m.tags.corners.push_back({gid(n, 2, 2), 2.5});
    m.tags.corners.push_back({gid(n, 1, 3), 10.0});
    m.tags.holes.push_back(5);
    EXPECT_LT(compare(m, 3), 1e-12);
    SubdivOptions o;
    o.levels = 2;
    SurfaceMesh s = subdivide(m, o);
    EXPECT_EQ(s.faces.size(), static_cast<size_t>((n * n - 1) * 16));  // hole children dropped
  }
}

TEST(CatmullClark, NgonsTrianglesAndSmoothTriangles) {
  RawMesh m;
  m.source = "mixed";
  // A pentagon, a triangle and quads around a shared vertex, slightly curved.
  m.points = {Vec3d(0, 0, 0.2), Vec3d(2, 0, 0), Vec3d(3, 1.5, 0.1), Vec3d(1.5, 3, 0), Vec3d(-0.5, 1.8, 0.1),
              Vec3d(4, -0.5, 0.3), Vec3d(4.5, 2.5, 0), Vec3d(2.5, 4.5, 0.2)};
  m.faces = {{0, 1, 2, 3, 4}, {1, 5, 2}, {2, 5, 6}, {2, 6, 7, 3}};
  EXPECT_LT(compare(m, 3), 1e-12);
  SubdivOptions o;
  o.levels = 1;
  SubdivStats st;
  refine(m, o, &st);
  EXPECT_EQ(st.level_faces[1], 5 + 3 + 3 + 4);  // first level splits n-gons into n quads
  auto plain = refine(m, o).levels[1].points;
  m.tags.smooth_triangles = true;
  auto smooth = refine(m, o).levels[1].points;
  double diff = 0;
  for (size_t v = 0; v < plain.size(); ++v) diff = std::max(diff, (plain[v] - smooth[v]).norm());
  EXPECT_GT(diff, 1e-3);  // TRI_SUB_SMOOTH edge weights differ
  EXPECT_LT(compare(m, 3), 1e-12);
}

TEST(CatmullClark, NonManifoldInputLikeOpenSubdiv) {
  // Three quads sharing one edge (a "book"), a bowtie vertex and a degenerate quad.
  RawMesh m;
  m.source = "nonmanifold";
  m.points = {Vec3d(0, 0, 0), Vec3d(0, 1, 0), Vec3d(1, 0, 0), Vec3d(1, 1, 0), Vec3d(-1, 0, 0.2),
              Vec3d(-1, 1, 0.2), Vec3d(0, 0, 1), Vec3d(0, 1, 1), Vec3d(2, 2, 0), Vec3d(2, 1, 0.5), Vec3d(1, 2, 0.3)};
  m.faces = {{0, 2, 3, 1}, {1, 5, 4, 0}, {0, 6, 7, 1}, {3, 9, 8, 10}, {2, 9, 3, 3}};
  SubdivOptions o;
  o.levels = 1;
  SubdivStats st;
  refine(m, o, &st);
  EXPECT_GE(st.nonmanifold_edges, 2);
  EXPECT_GE(st.nonmanifold_vertices, 3);
  EXPECT_LT(compare(m, 3), 1e-12);
}

TEST(CatmullClark, AffineInvariance) {
  RawMesh m = quad_cube();
  m.tags.creases.push_back({0, 1, 1.7});
  RawMesh t = m;
  for (auto& p : t.points) p = Vec3d(2 * p[0] - p[1] + 3, 0.5 * p[1] + 1, p[2] - 0.25 * p[0]);
  SubdivOptions o;
  o.levels = 3;
  auto a = refine(m, o).levels.back().points;
  auto b = refine(t, o).levels.back().points;
  for (size_t v = 0; v < a.size(); ++v) {
    Vec3d p = a[v];
    Vec3d q(2 * p[0] - p[1] + 3, 0.5 * p[1] + 1, p[2] - 0.25 * p[0]);
    EXPECT_LT((q - b[v]).norm(), 1e-12);
  }
}

TEST(CatmullClark, BadInputIsAnInputErrorAndLevelsAreChecked) {
  RawMesh m = quad_cube();
  m.faces.push_back({0, 1});
  SubdivOptions o;
  EXPECT_THROW(refine(m, o), InputError);
  m = quad_cube();
  m.faces[0][0] = 42;
  EXPECT_THROW(refine(m, o), InputError);
  m = quad_cube();
  m.points[3][1] = std::nan("");
  EXPECT_THROW(refine(m, o), InputError);
  o.levels = 11;
  EXPECT_THROW(refine(quad_cube(), o), UsageError);
}

TEST(CatmullClark, SubdivideCommandWritesObjWithNormals) {
  test::TempDir dir;
  RawMesh m = make_t_grid(TGridSpec{});
  write_mesh(dir / "cage.obj", m);
  auto r = test::run_cli({"subdivide", (dir / "cage.obj").string(), "-o", (dir / "out.obj").string(), "--levels",
                          "2", "--limit", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  RawMesh out = read_raw_mesh(dir / "out.obj");
  EXPECT_EQ(out.faces.size(), m.faces.size() * 16);
  std::string text = test::read_text(dir / "out.obj");
  EXPECT_NE(text.find("\nvn "), std::string::npos);
  auto bad = test::run_cli({"subdivide", (dir / "cage.obj").string(), "-o", (dir / "out.obj").string(), "--levels", "99"});
  EXPECT_EQ(bad.exit_code, 2);
  auto bnd = test::run_cli({"subdivide", (dir / "cage.obj").string(), "-o", (dir / "o.obj").string(), "--boundary", "x"});
  EXPECT_EQ(bnd.exit_code, 2);
  test::write_text(dir / "broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  auto br = test::run_cli({"subdivide", (dir / "broken.obj").string(), "-o", (dir / "b.obj").string()});
  EXPECT_EQ(br.exit_code, 3);
  EXPECT_FALSE(std::filesystem::exists(dir / "b.obj"));
}
