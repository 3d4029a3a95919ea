// Legality checks of the local updates (collapse, split, flip, relaxation) on tiny hand-built meshes.
#include "remesh/local_updates.h"
#include "support/test_support.h"

#include <cmath>
#include <set>

using namespace qc;

namespace {

TriMesh build(const std::vector<Vec3d>& pts, const std::vector<std::array<int, 3>>& faces) {
  TriMesh m;
  std::vector<VertexHandle> vh;
  for (const auto& p : pts) vh.push_back(m.add_vertex(p));
  for (const auto& f : faces) {
    auto fh = m.add_face(vh[f[0]], vh[f[1]], vh[f[2]]);
    EXPECT_TRUE(fh.is_valid());
  }
  return m;
}

/// n x n quads in [0,n]^2 (z = 0), each split along the (i,j)-(i+1,j+1) diagonal. If `fold`, the
/// half x > n/2 is rotated up by 90 degrees around the line x = n/2 (a sharp crease).
TriMesh grid(int n, bool fold = false) {
  std::vector<Vec3d> pts;
  std::vector<std::array<int, 3>> faces;
  const double h = n / 2.0;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      if (fold && i > h) pts.push_back(Vec3d(h, j, i - h));
      else pts.push_back(Vec3d(i, j, 0));
    }
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return build(pts, faces);
}

VertexHandle vertex_at(const TriMesh& m, const Vec3d& p) {
  for (auto v : m.vertices())
    if (!m.status(v).deleted() && (m.point(v) - p).norm() < 1e-12) return v;
  return VertexHandle();
}

HalfedgeHandle he(const TriMesh& m, const Vec3d& a, const Vec3d& b) {
  return m.find_halfedge(vertex_at(m, a), vertex_at(m, b));
}

int count_feature_edges(const TriMesh& m, const WorkingMeshProps& P) {
  int n = 0;
  for (auto e : m.edges())
    if (!m.status(e).deleted() && P.is_feature(m, e)) ++n;
  return n;
}

struct Fixture {
  TriMesh input;
  std::unique_ptr<ReferenceSurface> ref;
  TriMesh wm;
  WorkingMeshProps P;
  explicit Fixture(TriMesh in) : input(std::move(in)) {
    ref = std::make_unique<ReferenceSurface>(input);
    wm = make_working_mesh(*ref);
    P = WorkingMeshProps::get(wm);
  }
};

}  // namespace

TEST(EdgeMetric, Eq1CombinesPositionAndNormal) {
  EdgeMetric e0;
  EdgeMetric e1{2.0};
  const Vec3d a(0, 0, 0), b(3, 4, 0), na(0, 0, 1), nb(1, 0, 0);
  EXPECT_DOUBLE_EQ(e0.length(a, na, b, nb), 5.0);
  // |Na - Nb|^2 = 2, omega^2 = 4: sqrt(25 + 8)
  EXPECT_DOUBLE_EQ(e1.length(a, na, b, nb), std::sqrt(33.0));
}

TEST(Collapse, InteriorEdgeOnFlatGridIsLegal) {
  Fixture F(grid(4));
  const size_t nf = F.wm.n_faces();
  auto h = he(F.wm, Vec3d(1, 1, 0), Vec3d(2, 1, 0));
  ASSERT_TRUE(h.is_valid());
  EXPECT_TRUE(collapse(F.wm, F.P, h));
  F.wm.garbage_collection();
  EXPECT_EQ(F.wm.n_faces(), nf - 2);
  EXPECT_EQ(F.wm.n_vertices(), 24u);
}

TEST(Collapse, FoldOverIsRejected) {
  // Fan around v0 = origin whose ring has a dent at a: moving v0 onto v1 flips (v0, a, b).
  TriMesh m = build({{0, 0, 0}, {1, 0, 0}, {0.5, 0.1, 0}, {-1, 1, 0}, {-1, -1, 0}, {0, -1, 0}},
                    {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 1}});
  Fixture F(m);
  auto h = F.wm.find_halfedge(VertexHandle(0), VertexHandle(1));
  EXPECT_FALSE(is_collapse_legal(F.wm, F.P, h));
  EXPECT_FALSE(collapse(F.wm, F.P, h));
  EXPECT_EQ(F.wm.n_faces(), 5u);
  // Without the dent the same collapse is legal.
  TriMesh m2 = build({{0, 0, 0}, {1, 0, 0}, {0.5, 0.8, 0}, {-1, 1, 0}, {-1, -1, 0}, {0, -1, 0}},
                     {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 1}});
  Fixture G(m2);
  EXPECT_TRUE(is_collapse_legal(G.wm, G.P, G.wm.find_halfedge(VertexHandle(0), VertexHandle(1))));
}

TEST(Collapse, MaxEdgeLengthIsEnforced) {
  Fixture F(grid(4));
  auto h = he(F.wm, Vec3d(1, 1, 0), Vec3d(2, 1, 0));
  CollapseOptions o;
  o.max_edge_length = 1.5;  // moving (1,1) to (2,1) creates the edge (2,1)-(0,1) of length 2
  EXPECT_FALSE(is_collapse_legal(F.wm, F.P, h, o));
  o.max_edge_length = 2.5;
  EXPECT_TRUE(is_collapse_legal(F.wm, F.P, h, o));
}

TEST(Collapse, FeatureRules) {
  Fixture F(grid(4, /*fold=*/true));
  // The crease x = 2 (z = 0) is a feature curve; grid corners and crease ends are corners.
  const Vec3d crease(2, 2, 0), crease_up(2, 3, 0), free_left(1, 2, 0), free_right(2, 2, 1);
  ASSERT_EQ(F.P.kind(F.wm, vertex_at(F.wm, crease)), kOnFeatureCurve);
  ASSERT_EQ(F.P.kind(F.wm, vertex_at(F.wm, free_left)), kNotFeature);
  ASSERT_EQ(F.P.kind(F.wm, vertex_at(F.wm, Vec3d(0, 0, 0))), kFeatureCorner);
  // A curve vertex may not leave its curve.
  EXPECT_FALSE(is_collapse_legal(F.wm, F.P, he(F.wm, crease, free_left)));
  EXPECT_FALSE(is_collapse_legal(F.wm, F.P, he(F.wm, crease, free_right)));
  // A free vertex may collapse onto the curve.
  EXPECT_TRUE(is_collapse_legal(F.wm, F.P, he(F.wm, free_left, crease)));
  // Corners never move.
  EXPECT_FALSE(is_collapse_legal(F.wm, F.P, he(F.wm, Vec3d(0, 0, 0), Vec3d(1, 0, 0))));
  EXPECT_FALSE(is_collapse_legal(F.wm, F.P, he(F.wm, Vec3d(2, 0, 0), Vec3d(2, 1, 0))));
  // A boundary vertex may not move into the interior.
  EXPECT_FALSE(is_collapse_legal(F.wm, F.P, he(F.wm, Vec3d(1, 0, 0), Vec3d(1, 1, 0))));
  // Along the crease: legal, and the crease stays a connected feature curve with one edge less.
  const int before = count_feature_edges(F.wm, F.P);
  ASSERT_TRUE(collapse(F.wm, F.P, he(F.wm, crease, crease_up)));
  EXPECT_EQ(count_feature_edges(F.wm, F.P), before - 1);
  const VertexHandle up = vertex_at(F.wm, crease_up), low = vertex_at(F.wm, Vec3d(2, 1, 0));
  const HalfedgeHandle joined = F.wm.find_halfedge(up, low);
  ASSERT_TRUE(joined.is_valid());
  EXPECT_TRUE(F.P.is_feature(F.wm, F.wm.edge_handle(joined)));
  // Along the boundary: legal (the boundary vertex (1,0) slides into the grid corner (0,0)).
  EXPECT_TRUE(is_collapse_legal(F.wm, F.P, he(F.wm, Vec3d(1, 0, 0), Vec3d(0, 0, 0))));
}

TEST(Collapse, BoundaryLoopKeepsThreeEdges) {
  // A single triangle: every collapse would destroy the boundary loop.
  Fixture F(build({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}));
  for (auto h : F.wm.halfedges()) EXPECT_FALSE(is_collapse_legal(F.wm, F.P, h));
}

TEST(Split, InteriorAndFeatureEdges) {
  Fixture F(grid(4, /*fold=*/true));
  // Interior non-feature edge: faces +2, new vertex free, on M.
  const size_t nf = F.wm.n_faces();
  auto e = F.wm.edge_handle(he(F.wm, Vec3d(0, 1, 0), Vec3d(1, 1, 0)));
  VertexHandle v = split(F.wm, F.P, e, *F.ref);
  ASSERT_TRUE(v.is_valid());
  EXPECT_EQ(F.wm.n_faces(), nf + 2);
  EXPECT_EQ(F.P.kind(F.wm, v), kNotFeature);
  EXPECT_NEAR((F.wm.point(v) - Vec3d(0.5, 1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((F.ref->point_at(F.P.loc(F.wm, v)) - F.wm.point(v)).norm(), 0.0, 1e-12);
  for (auto w : F.wm.ve_range(v)) EXPECT_FALSE(F.P.is_feature(F.wm, w));
  // Crease edge: new vertex is a curve vertex, exactly its two halves are feature edges.
  const int before = count_feature_edges(F.wm, F.P);
  e = F.wm.edge_handle(he(F.wm, Vec3d(2, 1, 0), Vec3d(2, 2, 0)));
  v = split(F.wm, F.P, e, *F.ref);
  ASSERT_TRUE(v.is_valid());
  EXPECT_EQ(F.P.kind(F.wm, v), kOnFeatureCurve);
  EXPECT_EQ(count_feature_edges(F.wm, F.P), before + 1);
  int fcount = 0;
  for (auto w : F.wm.ve_range(v)) fcount += F.P.is_feature(F.wm, w);
  EXPECT_EQ(fcount, 2);
  EXPECT_NEAR((F.wm.point(v) - Vec3d(2, 1.5, 0)).norm(), 0.0, 1e-12);
  // Boundary edge: faces +1, new boundary curve vertex.
  const size_t nf2 = F.wm.n_faces();
  e = F.wm.edge_handle(he(F.wm, Vec3d(0, 0, 0), Vec3d(1, 0, 0)));
  v = split(F.wm, F.P, e, *F.ref);
  ASSERT_TRUE(v.is_valid());
  EXPECT_EQ(F.wm.n_faces(), nf2 + 1);
  EXPECT_TRUE(F.wm.is_boundary(v));
  EXPECT_EQ(F.P.kind(F.wm, v), kOnFeatureCurve);
}

TEST(Split, ProjectionThatFoldsIsRejected) {
  // M is the plane z = 0; M' is a triangle pair standing in the plane y = 0 with the shared edge at
  // z = 1 and the apexes at z = 3 and z = 0.5. The edge midpoint projects to z = 0, beyond the
  // lower apex, so the lower triangle's halves would fold over.
  TriMesh input = build({{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}}, {{0, 1, 2}, {0, 2, 3}});
  ReferenceOptions no_boundaries;
  no_boundaries.features.boundaries_are_features = false;
  ReferenceSurface ref(input, no_boundaries);
  TriMesh wm = build({{0, 0, 1}, {1, 0, 1}, {0.5, 0.0, 3}, {0.5, 0.0, 0.5}}, {{0, 1, 2}, {1, 0, 3}});
  auto P = WorkingMeshProps::get_or_add(wm);
  auto e = wm.edge_handle(wm.find_halfedge(VertexHandle(0), VertexHandle(1)));
  EXPECT_FALSE(split(wm, P, e, ref).is_valid());
  EXPECT_EQ(wm.n_vertices(), 4u);
}

TEST(Flip, FeatureBoundaryAndFoldOverRejected) {
  Fixture F(grid(4, /*fold=*/true));
  FlipOptions any;
  any.criterion = FlipCriterion::kAlways;
  // Crease edge (2,1)-(2,2) and boundary edge.
  EXPECT_FALSE(flip(F.wm, F.P, F.wm.edge_handle(he(F.wm, Vec3d(2, 1, 0), Vec3d(2, 2, 0))), any));
  EXPECT_FALSE(flip(F.wm, F.P, F.wm.edge_handle(he(F.wm, Vec3d(0, 0, 0), Vec3d(1, 0, 0))), any));
  // An interior diagonal: legal.
  EXPECT_TRUE(flip(F.wm, F.P, F.wm.edge_handle(he(F.wm, Vec3d(0, 1, 0), Vec3d(1, 2, 0))), any));
  // Non-convex quad (reflex at va): flipping would fold a triangle over.
  TriMesh m = build({{0, 0, 0}, {2, 0, 0}, {-0.5, 1, 0}, {-0.5, -1, 0}, {3, 3, 0}, {3, -3, 0}},
                    {{0, 1, 2}, {1, 0, 3}, {1, 4, 2}, {1, 3, 5}});
  Fixture G(m);
  auto e = G.wm.edge_handle(G.wm.find_halfedge(VertexHandle(0), VertexHandle(1)));
  EXPECT_FALSE(is_flip_legal(G.wm, G.P, e, any));
}

TEST(Flip, ExistingEdgeIsRejected) {
  // Tetrahedron (a,b,c,d) with its faces (a,c,d) and (b,d,c) split 1-to-3: edge (a,b) has opposite
  // vertices c, d that are already connected; all endpoint valences stay >= 3 after a flip.
  TriMesh m = build({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, 0.3, 1}},
                    {{0, 1, 2}, {1, 0, 3}, {0, 2, 3}, {1, 3, 2}});
  const VertexHandle a(0), b(1), c(2), d(3);
  std::vector<FaceHandle> split_faces;
  for (auto f : m.faces()) {
    std::set<int> vs;
    for (auto v : m.fv_range(f)) vs.insert(v.idx());
    if (vs == std::set<int>{0, 2, 3} || vs == std::set<int>{1, 2, 3}) split_faces.push_back(f);
  }
  ASSERT_EQ(split_faces.size(), 2u);
  for (auto f : split_faces) {
    Vec3d c0(0, 0, 0);
    for (auto v : m.fv_range(f)) c0 += m.point(v) / 3.0;
    m.split(f, c0);
  }
  Fixture F(m);
  auto e = F.wm.edge_handle(F.wm.find_halfedge(a, b));
  ASSERT_TRUE(F.wm.find_halfedge(c, d).is_valid());
  EXPECT_GE(F.wm.valence(a), 4u);
  EXPECT_GE(F.wm.valence(b), 4u);
  FlipOptions any;
  any.criterion = FlipCriterion::kAlways;
  any.max_normal_angle_deg = 180.0;
  any.max_dihedral_deg = 180.0;
  EXPECT_FALSE(is_flip_legal(F.wm, F.P, e, any));
}

TEST(Flip, Criteria) {
  Fixture F(grid(6));
  // Regular interior: valence 6 everywhere, a flip would only add deviation.
  auto e = F.wm.edge_handle(he(F.wm, Vec3d(2, 2, 0), Vec3d(3, 3, 0)));
  FlipOptions val;
  EXPECT_FALSE(flip_wanted(F.wm, e, val));
  FlipOptions any;
  any.criterion = FlipCriterion::kAlways;
  ASSERT_TRUE(flip(F.wm, F.P, e, any));
  // After the flip the new edge (3,2)-(2,3) joins two valence-7 vertices: flipping back is wanted.
  EXPECT_TRUE(flip_wanted(F.wm, e, val));
  EXPECT_TRUE(flip(F.wm, F.P, e, val));
  EXPECT_TRUE(F.wm.find_halfedge(vertex_at(F.wm, Vec3d(2, 2, 0)), vertex_at(F.wm, Vec3d(3, 3, 0))).is_valid());
  // Delaunay / max-angle: a flat quad with a very obtuse pair of triangles.
  TriMesh m = build({{0, 0, 0}, {2, 0, 0}, {1, 0.01, 0}, {1, -0.01, 0}}, {{0, 1, 2}, {1, 0, 3}});
  Fixture G(m);
  auto d = G.wm.edge_handle(G.wm.find_halfedge(VertexHandle(0), VertexHandle(1)));
  FlipOptions del;
  del.criterion = FlipCriterion::kDelaunay;
  EXPECT_TRUE(flip_wanted(G.wm, d, del));
  FlipOptions mx;
  mx.criterion = FlipCriterion::kMaxAngle;
  mx.max_angle_deg = 170.0;
  EXPECT_TRUE(flip_wanted(G.wm, d, mx));
  mx.max_angle_deg = 179.5;  // the apex angles are ~178.9 degrees
  EXPECT_FALSE(flip_wanted(G.wm, d, mx));
  // Legal (boundary endpoints keep 2 edges) and the flip removes the obtuse angles.
  ASSERT_TRUE(flip(G.wm, G.P, d, del));
  double max_angle = 0;
  for (auto f : G.wm.faces())
    for (double a : triangle_angles(G.wm, f)) max_angle = std::max(max_angle, a);
  EXPECT_LT(max_angle, M_PI / 2 + 0.05);
}

TEST(Relax, FreeCurveAndCornerVertices) {
  Fixture F(grid(6, /*fold=*/true));  // crease at x = 3
  // Displace a free vertex within the plane; relaxation moves it back to the ring centroid.
  VertexHandle v = vertex_at(F.wm, Vec3d(1, 2, 0));
  F.wm.set_point(v, Vec3d(1.3, 2.2, 0));
  ASSERT_TRUE(project_vertex(F.wm, F.P, v, *F.ref) < 1e-12);
  RelaxOptions o;
  ASSERT_TRUE(relax_vertex(F.wm, F.P, v, *F.ref, o));
  // Ring of (1,2) in this triangulation: (0,1),(1,1),(2,2),(2,3),(1,3),(0,2) -> centroid (1,2)
  // (all in the flat part, so the tangent plane is the plane itself).
  EXPECT_NEAR((F.wm.point(v) - Vec3d(1, 2, 0)).norm(), 0.0, 1e-9);
  // A curve vertex moves only along the crease (x = 3, z = 0).
  VertexHandle c = vertex_at(F.wm, Vec3d(3, 2, 0));
  F.wm.set_point(c, Vec3d(3, 2.4, 0));
  project_vertex(F.wm, F.P, c, *F.ref);
  ASSERT_TRUE(relax_vertex(F.wm, F.P, c, *F.ref, o));
  EXPECT_NEAR(F.wm.point(c)[0], 3.0, 1e-12);
  EXPECT_NEAR(F.wm.point(c)[2], 0.0, 1e-12);
  EXPECT_NEAR(F.wm.point(c)[1], 2.0, 1e-9);
  // Corners never move.
  VertexHandle k = vertex_at(F.wm, Vec3d(0, 0, 0));
  EXPECT_FALSE(relax_vertex(F.wm, F.P, k, *F.ref, o));
  EXPECT_FALSE(move_vertex(F.wm, F.P, k, Vec3d(0.5, 0.5, 0), *F.ref, o));
  EXPECT_EQ(F.wm.point(k), Vec3d(0, 0, 0));
  // A move that folds a triangle is rejected: push (1,2) far across its ring.
  EXPECT_FALSE(move_vertex(F.wm, F.P, v, Vec3d(1, 3.9, 0), *F.ref, o));
  EXPECT_NEAR((F.wm.point(v) - Vec3d(1, 2, 0)).norm(), 0.0, 1e-9);
}

TEST(Relax, MetricWeightsPullTowardsCurvedSide) {
  // With omega > 0 a neighbour whose normal differs weighs more (Eq. 1 stretch), so the target
  // moves towards it; with omega = 0 it is the plain centroid.
  Fixture F(grid(4));
  VertexHandle v = vertex_at(F.wm, Vec3d(2, 2, 0));
  VertexHandle w = vertex_at(F.wm, Vec3d(3, 2, 0));
  F.wm.set_normal(w, Vec3d(0.6, 0, 0.8));
  RelaxOptions o0, o1;
  o1.metric.omega = 1.0;
  const Vec3d t0 = relaxation_target(F.wm, F.P, v, o0), t1 = relaxation_target(F.wm, F.P, v, o1);
  EXPECT_NEAR((t0 - Vec3d(2, 2, 0)).norm(), 0.0, 1e-12);
  EXPECT_GT(t1[0], 2.01);
}
