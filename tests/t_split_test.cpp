// T-vertices (paper §5): detection, splitting to one T-vertex per edge, and the invariants of
// T-aware Catmull-Clark refinement at every level on generated cages: at most one T-vertex per
// edge, watertight (each T-vertex on its long edge, every edge with one or two faces), the T-free
// region equals OpenSubdiv, and the surface near a T-vertex is smoother than OpenSubdiv's n-gon
// interpretation of the same cage (max normal jump across refined edges).
#include "testing/cage_builders.h"
#include "subdiv/catmull_clark.h"
#include "subdiv/limit.h"
#include "subdiv/osd_bridge.h"
#include "subdiv/t_split.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace qc;

namespace {

TGridSpec one_t() {  // cell (0,1) split in two: (0,1.5) is a boundary vertex, (1,1.5) the T-vertex
  TGridSpec s;
  s.splits = {{0, 1, 2}};
  return s;
}

TGridSpec interior_t() {  // cell (2,1) split: T-vertices at (2,1.5) and (3,1.5), away from the boundary
  TGridSpec s;
  s.splits = {{2, 1, 2}};
  return s;
}

TGridSpec two_on_one_edge() {  // cell (2,1) split in three: two T-vertices on each long side
  TGridSpec s;
  s.splits = {{2, 1, 3}};
  return s;
}

TGridSpec t_at_boundary() {  // cell (2,0) split: the long faces touch the boundary y = 0
  TGridSpec s;
  s.splits = {{2, 0, 2}};
  return s;
}

int vid(const TGridSpec& s, int i, int j) { return j * (s.nx + 1) + i; }

/// Invariants of one level: at most one T per geometric span, T on its long edge, edges with one
/// or two faces only (no crack: a T corner is shared by the faces of both sides).
void check_level(const SubdivLevel& L, double diag, const std::string& what) {
  int tcount = 0;
  for (int f = 0; f < L.num_faces(); ++f) {
    const auto& fv = L.faces[f];
    const int n = static_cast<int>(fv.size());
    for (int k = 0; k < n; ++k) {
      if (!L.face_t[f][k]) continue;
      ++tcount;
      ASSERT_FALSE(L.face_t[f][(k + 1) % n]) << what << ": two T-vertices on one edge of face " << f;
      const Vec3d& a = L.points[fv[(k + n - 1) % n]];
      const Vec3d& b = L.points[fv[(k + 1) % n]];
      const Vec3d& t = L.points[fv[k]];
      Vec3d ab = b - a;
      double u = OpenMesh::dot(t - a, ab) / OpenMesh::dot(ab, ab);
      double dist = (t - (a + u * ab)).norm();
      EXPECT_LT(dist, 1e-12 * diag) << what << ": T-vertex " << fv[k] << " off its long edge";
      EXPECT_GT(u, 0.2) << what;
      EXPECT_LT(u, 0.8) << what;
    }
  }
  EXPECT_EQ(tcount, std::count(L.t_vertex.begin(), L.t_vertex.end(), 1)) << what;
  for (size_t e = 0; e < L.edges.size(); ++e) {
    EXPECT_GE(L.edge_faces[e].size(), 1u);
    EXPECT_LE(L.edge_faces[e].size(), 2u) << what << ": edge " << e;
    EXPECT_FALSE(L.edge_nonmanifold[e]) << what << ": edge " << e;
  }
}

double diag_of(const RawMesh& m) {
  Vec3d lo = m.points[0], hi = m.points[0];
  for (const auto& p : m.points) lo.minimize(p), hi.maximize(p);
  return (hi - lo).norm();
}

/// Max normal jump near `center` at `levels`, ours and OpenSubdiv's (the T corner as an n-gon).
std::pair<double, double> jumps(const RawMesh& cage, const Vec3d& center, double radius, int levels) {
  SubdivOptions o;
  o.levels = levels;
  SubdivResult ours = refine(cage, o);
  const auto& L = ours.levels.back();
  std::vector<std::vector<int>> faces = L.faces;
  double mine = max_normal_jump_deg(L.points, faces, center, radius);
  OsdRefinement osd = osd_refine(ours.cage, ours.scheme, levels, OsdLimit::Skip);
  double theirs = max_normal_jump_deg(osd.points.back(), osd.faces, center, radius);
  return {mine, theirs};
}

}  // namespace

TEST(TSplit, DetectsTheTVertexOfAGeneratedCage) {
  TGridSpec s = one_t();
  RawMesh m = make_t_grid(s);
  auto tvs = find_t_vertices(m);
  ASSERT_EQ(tvs.size(), 1u);
  const Vec3d& p = m.points[tvs[0].vertex];
  EXPECT_NEAR(p[0], 1.0, 1e-12);
  EXPECT_NEAR(p[1], 1.5, 1e-12);
  EXPECT_EQ(m.faces[tvs[0].face].size(), 5u);  // the long face lists it as a corner
  EXPECT_EQ(max_t_vertices_per_edge(m, tvs), 1);
}

TEST(TSplit, NoTVerticesInARegularGridOrWhenDisabled) {
  TGridSpec s;
  RawMesh m = make_t_grid(s);
  EXPECT_TRUE(find_t_vertices(m).empty());
  RawMesh t = make_t_grid(interior_t());
  TSplitOptions off;
  off.detect = false;
  EXPECT_TRUE(find_t_vertices(t, off).empty());  // nothing tagged, detection off
  t.tags.t_vertices = {static_cast<int>(t.points.size()) - 1};
  EXPECT_EQ(find_t_vertices(t, off).size(), 1u);  // tagged ones are accepted
}

TEST(TSplit, TwoTVerticesOnOneEdgeAreSplitToOne) {
  RawMesh m = make_t_grid(two_on_one_edge());
  auto before = find_t_vertices(m);
  EXPECT_EQ(before.size(), 4u);
  EXPECT_EQ(max_t_vertices_per_edge(m, before), 2);
  TSplitStats st;
  RawMesh split = split_t_edges(m, {}, &st);
  auto after = find_t_vertices(split);
  EXPECT_EQ(max_t_vertices_per_edge(split, after), 1);
  EXPECT_EQ(st.split_faces, 2);  // one split per long face
  EXPECT_EQ(after.size(), 2u);   // the first T of each span became an ordinary corner
  EXPECT_EQ(split.faces.size(), m.faces.size() + 2);
  EXPECT_EQ(split.points.size(), m.points.size());
  EXPECT_EQ(split.tags.t_vertices.size(), 2u);
  // Every original face corner is still used (no vertex lost) and no face is degenerate.
  for (const auto& f : split.faces) EXPECT_GE(f.size(), 3u);
}

TEST(TSplit, HolesFollowSplitFaces) {
  RawMesh m = make_t_grid(two_on_one_edge());
  auto tvs = find_t_vertices(m);
  int long_face = tvs[0].face;
  m.tags.holes = {long_face};
  RawMesh split = split_t_edges(m);
  EXPECT_EQ(split.tags.holes.size(), 2u);  // the face and its split-off part
  EXPECT_EQ(split.tags.holes[0], long_face);
}

class TInvariants : public ::testing::TestWithParam<int> {};

TEST_P(TInvariants, EveryLevelKeepsOneTPerEdgeAndIsWatertight) {
  std::vector<TGridSpec> specs = {one_t(), interior_t(), two_on_one_edge(), t_at_boundary()};
  TGridSpec crease = interior_t();
  specs.push_back(crease);
  for (size_t c = 0; c < specs.size(); ++c) {
    RawMesh m = make_t_grid(specs[c]);
    if (c == specs.size() - 1) {  // T next to a crease: the grid line y = 1 through the T's corner
      for (int i = 0; i < specs[c].nx; ++i)
        m.tags.creases.push_back({vid(specs[c], i, 1), vid(specs[c], i + 1, 1), 10.0});
    }
    SubdivOptions o;
    o.levels = GetParam();
    SubdivStats stats;
    SubdivResult r = refine(m, o, &stats);
    double diag = diag_of(m);
    ASSERT_GT(stats.t_vertices, 0);
    for (size_t l = 0; l < r.levels.size(); ++l)
      check_level(r.levels[l], diag, "case " + std::to_string(c) + " level " + std::to_string(l));
    // T-vertices persist and double along the long edge at each level.
    EXPECT_EQ(stats.final_t_vertices, stats.t_vertices << GetParam()) << "case " << c;
    // No extraordinary point at the T-vertex: its child is an ordinary valence-4 vertex.
    const auto& L1 = r.levels.size() > 1 ? r.levels[1] : r.levels[0];
    if (r.levels.size() > 1)
      for (int v = 0; v < r.levels[0].num_vertices(); ++v)
        if (r.levels[0].t_vertex[v] && !r.levels[0].vert_boundary[v]) {
          EXPECT_EQ(L1.vert_faces[v].size(), 4u) << "case " << c;
        }
  }
}

INSTANTIATE_TEST_SUITE_P(Levels, TInvariants, ::testing::Values(1, 2, 3));

TEST(TRefine, TFreeRegionEqualsOpenSubdiv) {
  for (const TGridSpec& s : {one_t(), interior_t(), two_on_one_edge(), t_at_boundary()}) {
    RawMesh m = make_t_grid(s);
    SubdivOptions o;
    o.levels = 3;
    OsdComparison c = compare_with_opensubdiv(m, o);
    EXPECT_EQ(c.unmapped, 0);
    EXPECT_GT(c.compared_points, 100);
    EXPECT_GT(c.excluded_points, 0);  // the T neighbourhood is refined differently by design
    EXPECT_LT(c.max_refined_deviation, 1e-12);
    EXPECT_LT(c.max_limit_deviation, 1e-12);
    EXPECT_LT(c.max_normal_angle_deg, 1e-8);
    EXPECT_GT(c.compared_normals, 50);
  }
}

TEST(TRefine, SmootherThanOpenSubdivNgonInterpretation) {
  // Measure: the maximum angle between normals of adjacent refined faces within 0.75 of the
  // T-vertex at level 4 (faces ~1/16 of a cell), taken as the excess over the same measure on the
  // T-free grid the cage approximates (same heights, no split: ours == OpenSubdiv there), so the
  // surface's own curvature cancels. 0 = as smooth as the regular surface.
  struct Case {
    TGridSpec spec;
    Vec3d center;
  };
  std::vector<Case> cases = {{interior_t(), Vec3d(3, 1.5, 0)}, {one_t(), Vec3d(1, 1.5, 0)},
                             {t_at_boundary(), Vec3d(3, 0.5, 0)}, {t_at_boundary(), Vec3d(2, 0.5, 0)}};
  for (auto& c : cases) {
    RawMesh m = make_t_grid(c.spec);
    c.center[2] = 0.5 * (t_grid_height(c.spec, c.center[0], std::floor(c.center[1])) +
                         t_grid_height(c.spec, c.center[0], std::ceil(c.center[1])));
    TGridSpec plain = c.spec;
    plain.splits.clear();
    auto [base, base_osd] = jumps(make_t_grid(plain), c.center, 0.75, 4);
    EXPECT_NEAR(base, base_osd, 1e-9);
    auto [mine, theirs] = jumps(m, c.center, 0.75, 4);
    double ex_mine = std::abs(mine - base), ex_theirs = std::abs(theirs - base);
    std::printf("normal jump near T (%.1f,%.1f): regular %.3f deg, ours %.3f (excess %.3f), "
                "OpenSubdiv n-gon %.3f (excess %.3f)\n",
                c.center[0], c.center[1], base, mine, ex_mine, theirs, ex_theirs);
    EXPECT_LT(ex_mine, 0.75 * ex_theirs) << "at (" << c.center[0] << "," << c.center[1] << ")";
  }
}

TEST(TRefine, LimitAtTVerticesIsOnTheSurface) {
  RawMesh m = make_t_grid(interior_t());
  SubdivOptions o;
  o.levels = 2;
  o.limit = true;
  SurfaceMesh s = subdivide(m, o);
  ASSERT_EQ(s.normals.size(), s.points.size());
  for (const auto& n : s.normals) EXPECT_NEAR(n.norm(), 1.0, 1e-9);
  // Limit points of T-vertices equal those of one more level (limit is refinement invariant).
  o.levels = 3;
  SurfaceMesh s3 = subdivide(m, o);
  for (size_t v = 0; v < s.points.size(); ++v) {
    if (s.t_vertex.empty() || !s.t_vertex[v]) continue;
    EXPECT_LT((s.points[v] - s3.points[v]).norm(), 1e-12);
    EXPECT_GT(OpenMesh::dot(s.normals[v], s3.normals[v]), 1 - 1e-12);
  }
}
