// Projection of M' onto M: property accessors, the feature segment index (vs brute force),
// surface / feature-curve / corner projection on generated meshes.
#include "remesh/projection.h"
#include "remesh/isotropic_remesh.h"
#include "testing/shapes.h"
#include "support/test_support.h"

#include <algorithm>
#include <cmath>
#include <random>

using namespace qc;

namespace {

/// Axis-aligned box [0,2]x[0,1]x[0,1], each face an n x n grid: 8 corners, 12 sharp feature curves.
TriMesh box(int n) {
  TriMesh m;
  std::map<std::array<long, 3>, VertexHandle> ids;
  auto vert = [&](const Vec3d& p) {
    std::array<long, 3> k{std::lround(p[0] * 1e6), std::lround(p[1] * 1e6), std::lround(p[2] * 1e6)};
    auto it = ids.find(k);
    if (it != ids.end()) return it->second;
    return ids[k] = m.add_vertex(p);
  };
  const Vec3d size(2, 1, 1);
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          auto P = [&](int a, int b) {
            Vec3d p;
            p[axis] = side * size[axis];
            p[u] = size[u] * a / n;
            p[w] = size[w] * b / n;
            return vert(p);
          };
          VertexHandle q[4] = {P(i, j), P(i + 1, j), P(i + 1, j + 1), P(i, j + 1)};
          if (side == 1) {
            m.add_face(q[0], q[1], q[2]);
            m.add_face(q[0], q[2], q[3]);
          } else {
            m.add_face(q[0], q[2], q[1]);
            m.add_face(q[0], q[3], q[2]);
          }
        }
    }
  return m;
}

double dist_to_box_edges(const Vec3d& p) {
  // Distance to the 12 edges of [0,2]x[0,1]x[0,1].
  const Vec3d size(2, 1, 1);
  double best = 1e300;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        const double t = std::clamp(p[axis], 0.0, size[axis]);
        const double du = p[u] - a * size[u], dw = p[w] - b * size[w];
        const double dt = p[axis] - t;
        best = std::min(best, std::sqrt(du * du + dw * dw + dt * dt));
      }
  }
  return best;
}

}  // namespace

TEST(WorkingMeshProps, GetOrAddIsIdempotentAndGetChecks) {
  TriMesh m;
  EXPECT_FALSE(WorkingMeshProps::present(m));
  EXPECT_THROW(WorkingMeshProps::get(m), std::logic_error);
  auto a = WorkingMeshProps::get_or_add(m);
  auto b = WorkingMeshProps::get_or_add(m);
  EXPECT_TRUE(WorkingMeshProps::present(m));
  EXPECT_EQ(a.location, b.location);
  EXPECT_EQ(a.feature_vertex, b.feature_vertex);
  EXPECT_EQ(a.feature_edge, b.feature_edge);
  auto c = WorkingMeshProps::get(m);
  EXPECT_EQ(c.location, a.location);
  // Properties survive a copy of the mesh (the alignment stage copies M').
  auto v = m.add_vertex(Vec3d(0, 0, 0));
  m.property(a.feature_vertex, v) = kFeatureCorner;
  TriMesh copy = m;
  auto d = WorkingMeshProps::get(copy);
  EXPECT_EQ(d.kind(copy, v), kFeatureCorner);
}

TEST(SegmentIndex, MatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<std::array<Vec3d, 2>> segs;
  for (int i = 0; i < 700; ++i) {
    Vec3d a(U(rng), U(rng), U(rng));
    segs.push_back({a, a + Vec3d(U(rng), U(rng), U(rng)) * 0.1});
  }
  SegmentIndex idx(segs);
  EXPECT_EQ(idx.size(), 700u);
  for (int q = 0; q < 300; ++q) {
    const Vec3d p(1.5 * U(rng), 1.5 * U(rng), 1.5 * U(rng));
    double best = 1e300;
    for (const auto& s : segs) {
      const Vec3d ab = s[1] - s[0];
      const double t = std::clamp(OpenMesh::dot(p - s[0], ab) / ab.sqrnorm(), 0.0, 1.0);
      best = std::min(best, (s[0] + ab * t - p).norm());
    }
    const auto hit = idx.closest(p);
    ASSERT_GE(hit.segment, 0);
    EXPECT_NEAR(hit.distance, best, 1e-12);
    const auto& s = segs[hit.segment];
    EXPECT_NEAR((s[0] + (s[1] - s[0]) * hit.t - hit.point).norm(), 0.0, 1e-12);
  }
  EXPECT_FALSE(std::isfinite(SegmentIndex().closest(Vec3d(0, 0, 0)).distance));
}

TEST(ReferenceSurface, BoxFeaturesAndWorkingMesh) {
  TriMesh in = box(4);
  ReferenceSurface ref(in);
  EXPECT_EQ(ref.features().num_corners, 8);
  EXPECT_EQ(ref.features().num_feature_edges, 12 * 4);  // every box edge has 4 segments
  EXPECT_NEAR(ref.diagonal(), std::sqrt(6.0), 1e-12);
  EXPECT_NEAR(ref.area(), 2 * (2 + 2 + 1), 1e-9);
  TriMesh wm = make_working_mesh(ref);
  auto P = WorkingMeshProps::get(wm);
  EXPECT_EQ(wm.n_vertices(), in.n_vertices());
  int corners = 0, curve = 0, fe = 0;
  for (auto v : wm.vertices()) {
    corners += P.kind(wm, v) == kFeatureCorner;
    curve += P.kind(wm, v) == kOnFeatureCurve;
    EXPECT_NEAR((ref.point_at(P.loc(wm, v)) - wm.point(v)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(wm.normal(v).norm(), 1.0, 1e-9);
  }
  for (auto e : wm.edges()) fe += P.is_feature(wm, e);
  EXPECT_EQ(corners, 8);
  EXPECT_EQ(fe, ref.features().num_feature_edges);
  EXPECT_EQ(curve, fe - 12);  // each of 12 curves with k segments has k-1 interior vertices
}

/// A flat n x n grid (unit cells, diagonal (i,j)-(i+1,j+1)) with two marked feature paths: a
/// staircase (diagonal, horizontal, diagonal, ...: a 45° turn at every vertex, straight on
/// average) and an L (5 edges right, then 5 up: one real corner).
struct FlatFeaturePaths {
  TriMesh mesh;
  Features features;
  VertexHandle knee;
};
FlatFeaturePaths flat_feature_paths() {
  FlatFeaturePaths r;
  const int n = 14;
  auto id = [&](int i, int j) { return VertexHandle(j * (n + 1) + i); };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) r.mesh.add_vertex(Vec3d(i, j, 0));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      r.mesh.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      r.mesh.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  r.features.edge.assign(r.mesh.n_edges(), 0);
  r.features.boundary.assign(r.mesh.n_edges(), 0);
  r.features.vertex.assign(r.mesh.n_vertices(), kNotFeature);
  auto mark = [&](VertexHandle a, VertexHandle b) {
    const HalfedgeHandle h = r.mesh.find_halfedge(a, b);
    ASSERT_TRUE(h.is_valid());
    r.features.edge[r.mesh.edge_handle(h).idx()] = 1;
    ++r.features.num_feature_edges;
  };
  // Staircase from (1,1): 6 diagonal + 6 horizontal steps, ending at (13,7).
  int i = 1, j = 1;
  for (int k = 0; k < 12; ++k) {
    const int i2 = i + 1, j2 = k % 2 == 0 ? j + 1 : j;
    mark(id(i, j), id(i2, j2));
    i = i2;
    j = j2;
  }
  // L from (2,9): right to (7,9), up to (7,14) is the boundary, so stop at (7,13).
  for (int k = 2; k < 7; ++k) mark(id(k, 9), id(k + 1, 9));
  for (int k = 9; k < 13; ++k) mark(id(7, k), id(7, k + 1));
  r.knee = id(7, 9);
  std::vector<int> count(r.mesh.n_vertices(), 0);
  for (auto e : r.mesh.edges())
    if (r.features.edge[e.idx()]) {
      const HalfedgeHandle h = r.mesh.halfedge_handle(e, 0);
      ++count[r.mesh.from_vertex_handle(h).idx()];
      ++count[r.mesh.to_vertex_handle(h).idx()];
    }
  for (std::size_t v = 0; v < count.size(); ++v) {
    r.features.vertex[v] = count[v] == 0 ? kNotFeature : (count[v] == 2 ? kOnFeatureCurve : kFeatureCorner);
    r.features.num_corners += r.features.vertex[v] == kFeatureCorner;
  }
  return r;
}

TEST(ReferenceSurface, CornerScaleIgnoresZigzagsButKeepsRealCorners) {
  FlatFeaturePaths a = flat_feature_paths();
  ASSERT_EQ(a.features.num_corners, 4);  // the four path ends
  ReferenceOptions o;
  o.features.boundaries_are_features = false;
  {
    // Adjacent edges only: every inner vertex of the staircase turns by 45° and is a corner.
    o.corner_scale_length = 0;
    ReferenceSurface ref(a.mesh, a.features, o);
    EXPECT_EQ(ref.features().num_corners, 4 + 11 + 1);
    EXPECT_EQ(ref.features().vertex[a.knee.idx()], kFeatureCorner);
  }
  {
    // At the scale of three edges the staircase is straight (slope 1/2); the knee of the L stays.
    o.corner_scale_length = 3.0;
    ReferenceSurface ref(a.mesh, a.features, o);
    EXPECT_EQ(ref.features().num_corners, 4 + 1);
    EXPECT_EQ(ref.features().vertex[a.knee.idx()], kFeatureCorner);
  }
}

// Noisy inputs (build_reference): chains whose mean turn exceeds max_curve_turn_deg are noise.
// At its vertices the staircase turns 45° at each of its 11 inner vertices; the L turns 90° once
// over 8 inner vertices (11.25° on average) and stays.
TEST(ReferenceSurface, CurveTurnDropsZigzagChainsAndKeepsStraightOnes) {
  FlatFeaturePaths a = flat_feature_paths();
  ReferenceOptions o;
  o.features.boundaries_are_features = false;
  o.max_curve_turn_deg = 25.0;
  ReferenceSurface ref(a.mesh, a.features, o);
  EXPECT_EQ(ref.features().num_feature_edges, 9);  // the L's 5 + 4 edges
  EXPECT_EQ(ref.features().vertex[a.knee.idx()], kFeatureCorner);  // a sharp turn: a corner (init)
  o.max_curve_turn_deg = 50.0;
  ReferenceSurface both(a.mesh, a.features, o);
  EXPECT_EQ(both.features().num_feature_edges, 12 + 9);
  // Between points 3 units apart the staircase (slope 1/2) is nearly straight and stays; the L,
  // only three such steps long, turns 27° and 63° at its two inner samples and goes: a short
  // chain with one sharp knee reads as a zigzag at that scale (on noisy inputs only).
  o.max_curve_turn_deg = 25.0;
  o.curve_turn_spacing_length = 3.0;
  ReferenceSurface at_scale(a.mesh, a.features, o);
  EXPECT_EQ(at_scale.features().num_feature_edges, 12);
}

TEST(ReferenceSurface, SmallFeatureNetworksAreDroppedAndJunctionsJoinANetwork) {
  FlatFeaturePaths a = flat_feature_paths();
  ReferenceOptions o;
  o.features.boundaries_are_features = false;
  // Staircase 6 sqrt(2) + 6 = 14.49 long, the L 9: below 10 only the L goes, below 15 both.
  o.min_network_length = 10.0;
  EXPECT_EQ(ReferenceSurface(a.mesh, a.features, o).features().num_feature_edges, 12);
  o.min_network_length = 15.0;
  EXPECT_EQ(ReferenceSurface(a.mesh, a.features, o).features().num_feature_edges, 0);
  o.min_network_length = 8.5;
  EXPECT_EQ(ReferenceSurface(a.mesh, a.features, o).features().num_feature_edges, 21);
  // A spur (4,9)-(4,10) makes (4,9) a junction: the L's chains are then 2, 7 and the spur's 1
  // edge long. The chain rule at 3.5 drops the two short ones; as one network of 10 they stay.
  const int n = 14;
  const HalfedgeHandle spur = a.mesh.find_halfedge(VertexHandle(9 * (n + 1) + 4), VertexHandle(10 * (n + 1) + 4));
  ASSERT_TRUE(spur.is_valid());
  a.features.edge[a.mesh.edge_handle(spur).idx()] = 1;
  a.features.vertex[9 * (n + 1) + 4] = kFeatureCorner;
  a.features.vertex[10 * (n + 1) + 4] = kFeatureCorner;
  ReferenceOptions chains;
  chains.features.boundaries_are_features = false;
  chains.min_curve_length = 3.5;
  EXPECT_EQ(ReferenceSurface(a.mesh, a.features, chains).features().num_feature_edges, 12 + 7);
  o.min_network_length = 9.5;
  const ReferenceSurface net(a.mesh, a.features, o);
  EXPECT_EQ(net.features().num_feature_edges, 12 + 10);
  EXPECT_EQ(net.features().vertex[9 * (n + 1) + 4], kFeatureCorner);
  o.min_network_length = 10.5;
  EXPECT_EQ(ReferenceSurface(a.mesh, a.features, o).features().num_feature_edges, 12);
}

TEST(ReferenceSurface, ShortNetworksGoShortestFirstWhileTheirEndsExceedTheBudget) {
  FlatFeaturePaths a = flat_feature_paths();
  ReferenceOptions o;
  o.features.boundaries_are_features = false;
  auto edges_with = [&](double short_length, int max_ends) {
    o.short_network_length = short_length;
    o.max_network_ends = max_ends;
    return ReferenceSurface(a.mesh, a.features, o).features().num_feature_edges;
  };
  // The staircase (14.49 long) and the L (9) have two ends each: four in all.
  EXPECT_EQ(edges_with(15.0, 4), 21);  // within the budget: both stay
  EXPECT_EQ(edges_with(15.0, 3), 12);  // the shorter goes first, and that is enough
  EXPECT_EQ(edges_with(15.0, 2), 12);
  EXPECT_EQ(edges_with(15.0, 1), 0);   // then the staircase as well
  EXPECT_EQ(edges_with(10.0, 1), 12);  // the staircase is no candidate below 14.49
  EXPECT_EQ(edges_with(0.0, 1), 21);   // off
}

namespace {

/// The closed polygon `profile` (in z = 0, counter-clockwise) extruded to z = 2 in n rows of
/// triangles, both ends capped by a fan around (0.45, 0.45).
TriMesh extruded_prism(const std::vector<Vec3d>& profile, int n) {
  TriMesh m;
  const int k = static_cast<int>(profile.size());
  std::vector<std::vector<VertexHandle>> v(n + 1);
  for (int r = 0; r <= n; ++r)
    for (const Vec3d& p : profile) v[r].push_back(m.add_vertex(p + Vec3d(0, 0, 2.0 * r / n)));
  for (int r = 0; r < n; ++r)
    for (int i = 0; i < k; ++i) {
      const int j = (i + 1) % k;
      m.add_face(v[r][i], v[r][j], v[r + 1][j]);
      m.add_face(v[r][i], v[r + 1][j], v[r + 1][i]);
    }
  const VertexHandle bottom = m.add_vertex(Vec3d(0.45, 0.45, 0)), top = m.add_vertex(Vec3d(0.45, 0.45, 2));
  for (int i = 0; i < k; ++i) {
    const int j = (i + 1) % k;
    m.add_face(bottom, v[0][j], v[0][i]);
    m.add_face(top, v[n][i], v[n][j]);
  }
  return m;
}

/// The unit square with its (1, 1) corner chamfered (width `w` along each side), extruded in n
/// rows: five creases along z (three of 90°, the chamfer's two of 45°, w·√2 apart) and the two
/// caps' rims.
TriMesh chamfered_prism(double w, int n) {
  return extruded_prism({{0, 0, 0}, {1, 0, 0}, {1, 1 - w, 0}, {1 - w, 1, 0}, {0, 1, 0}}, n);
}

}  // namespace

TEST(ReferenceSurface, CreasesCloserThanTheSpacingAreOne) {
  const int n = 8;
  const TriMesh m = chamfered_prism(0.1, n);
  const int rims = 2 * 5;
  ReferenceOptions o;
  const ReferenceSurface all(m, o);
  EXPECT_EQ(all.features().num_feature_edges, 5 * n + rims);
  EXPECT_EQ(all.num_thinned_creases(), 0);
  // The chamfer's creases are 0.14 apart: at a spacing of 0.3 one of them stays.
  o.min_crease_spacing_length = 0.3;
  const ReferenceSurface thinned(m, o);
  EXPECT_EQ(thinned.num_thinned_creases(), n);
  EXPECT_EQ(thinned.features().num_feature_edges, 4 * n + rims);
  int chamfer = 0;
  for (auto e : m.edges()) {
    if (!thinned.features().is_feature(e)) continue;
    const auto h = m.halfedge_handle(e, 0);
    const Vec3d a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h));
    if (std::abs(a[2] - b[2]) > 0 && a[0] + a[1] > 1.5) ++chamfer;  // along z, on the chamfer
  }
  EXPECT_EQ(chamfer, n);
  // The 90° creases are 0.9 and more apart from each other: a spacing below that keeps them all.
  o.min_crease_spacing_length = 0.8;
  EXPECT_EQ(ReferenceSurface(m, o).features().num_feature_edges, 4 * n + rims);
  // The isotropic stage's reference: the spacing in target edges.
  IsotropicOptions iso;
  iso.target_vertices = 500;
  iso.min_crease_spacing_rel_edge = 0.5;
  EXPECT_DOUBLE_EQ(reference_options(m, iso).min_crease_spacing_length,
                   iso.min_crease_spacing_rel_edge * estimate_edge_length(m, iso));
}

namespace {

/// The unit square with its (1, 1) corner rounded by a quarter circle of radius 0.1 in 4 segments,
/// extruded in 4 rows: the side is smooth across the arc (22.5° between its facets), the caps'
/// rims turn by 22.5° at each of the arc's 3 inner vertices.
TriMesh rounded_prism() {
  std::vector<Vec3d> profile = {{0, 0, 0}, {1, 0, 0}};
  for (int k = 0; k <= 4; ++k) {
    const double a = (M_PI / 2) * k / 4;
    profile.push_back(Vec3d(0.9 + 0.1 * std::cos(a), 0.9 + 0.1 * std::sin(a), 0));
  }
  profile.push_back({0, 1, 0});
  return extruded_prism(profile, 4);
}

}  // namespace

TEST(ReferenceSurface, TurnsCloserThanTheCornerSpacingMakeOneCorner) {
  const TriMesh m = rounded_prism();
  ReferenceOptions o;
  o.corner_scale_length = 0.05;  // the rims turn by 34–45° between points 0.05 apart on the arc
  auto arc_corners = [&](const ReferenceSurface& ref) {
    int n = 0;
    for (auto v : m.vertices()) {
      const Vec3d p = m.point(v);
      if (ref.features().vertex[v.idx()] == kFeatureCorner && p[0] > 0.9 + 1e-9 && p[1] > 0.9 + 1e-9) ++n;
    }
    return n;
  };
  const ReferenceSurface every(m, o);
  EXPECT_EQ(arc_corners(every), 2 * 3);  // each rim's 3 inner arc vertices
  o.min_corner_spacing_length = 0.2;     // longer than the arc (0.157): one corner per rim
  const ReferenceSurface one(m, o);
  EXPECT_EQ(arc_corners(one), 2);
  // The corners where the rims meet the side's three creases are junctions and stay.
  EXPECT_EQ(one.features().num_corners, every.features().num_corners - arc_corners(every) + 2);
  EXPECT_EQ(one.features().num_feature_edges, every.features().num_feature_edges);
  IsotropicOptions iso;
  iso.target_vertices = 500;
  iso.min_corner_spacing_rel_edge = 0.5;
  EXPECT_DOUBLE_EQ(reference_options(m, iso).min_corner_spacing_length, 0.5 * estimate_edge_length(m, iso));
}

// Features detected anew on the BVH of an earlier surface of the same M: the same surface as one
// built from scratch with those options.
TEST(ReferenceSurface, FeaturesDetectedAgainOnAnEarlierBVHMatchAFreshSurface) {
  const TriMesh m = chamfered_prism(0.1, 8);
  ReferenceOptions first, second;
  second.features.angle_deg = 50.0;  // the chamfer's 45° creases go
  auto earlier = std::make_unique<ReferenceSurface>(m, first);
  const SurfaceIndex* bvh = &earlier->surface();
  const ReferenceSurface again(std::move(earlier), second);
  const ReferenceSurface fresh(m, second);
  EXPECT_EQ(&again.surface(), bvh);
  EXPECT_EQ(again.features().edge, fresh.features().edge);
  EXPECT_EQ(again.features().vertex, fresh.features().vertex);
  EXPECT_LT(again.features().num_feature_edges, ReferenceSurface(m, first).features().num_feature_edges);
  EXPECT_EQ(again.area(), fresh.area());
  EXPECT_EQ(again.diagonal(), fresh.diagonal());
}

// The chamfered prism is a machined part at a coarse cage's scale (its creases, mostly 90°, take
// (17.8 × 0.3) / (2 × 9.9) = 27% of a cage's edges of length 0.3) but not at a fine one (0.9% at
// 0.01): there its creases keep their own spacing.
TEST(ReferenceSurface, AMachinedPartGetsItsSpacingsAtTheCagesScale) {
  const int n = 8;
  const TriMesh m = chamfered_prism(0.1, n);
  ReferenceOptions o;
  o.crease_spacing_if_part = o.corner_spacing_if_part = true;
  o.part_edge_length = 0.3;
  const ReferenceSurface coarse(m, o);
  EXPECT_TRUE(coarse.reads_as_part());
  EXPECT_EQ(coarse.num_thinned_creases(), n);  // the spacing is 0.15, the chamfer's creases 0.14 apart
  o.part_edge_length = 0.01;
  const ReferenceSurface fine(m, o);
  EXPECT_FALSE(fine.reads_as_part());
  EXPECT_EQ(fine.num_thinned_creases(), 0);
  // Without the flags the rule only reports.
  o.part_edge_length = 0.3;
  o.crease_spacing_if_part = o.corner_spacing_if_part = false;
  EXPECT_EQ(ReferenceSurface(m, o).num_thinned_creases(), 0);
  // A torus has no creases: no part at any scale.
  ShapeOptions so;
  so.samples = 1500;
  ReferenceOptions t;
  t.crease_spacing_if_part = t.corner_spacing_if_part = true;
  t.part_edge_length = 0.5;
  EXPECT_FALSE(ReferenceSurface(make_torus(2.0, 0.7, so).mesh, t).reads_as_part());
}

TEST(ReferenceSurface, OrientationNormalsAreSmoothedAtTheGivenScale) {
  // A unit grid in z = 0 with seeded height noise (σ 0.15 edge): its triangle normals scatter.
  const int n = 30;
  TriMesh m;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.15);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.add_vertex(Vec3d(i, j, noise(rng)));
  auto id = [&](int i, int j) { return VertexHandle(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  ReferenceOptions o;
  o.features.angle_deg = 180.0;
  o.features.boundaries_are_features = false;
  const ReferenceSurface plain(m, o);
  EXPECT_TRUE(plain.surface().orientation_normals().empty());
  double worst_triangle = 0;
  for (auto f : m.faces()) worst_triangle = std::max(worst_triangle, std::acos(plain.surface().face_normal(f)[2]));
  EXPECT_GT(worst_triangle * 180 / M_PI, 20.0);
  o.orientation_smoothing_length = 4.0;  // 12 sweeps (mean edge 1.14 with the diagonals)
  o.orientation_min_cosine = 0.4;
  const ReferenceSurface smooth(m, o);
  const std::vector<Vec3d>& on = smooth.surface().orientation_normals();
  ASSERT_EQ(on.size(), m.n_vertices());
  double worst_vertex = 0;
  for (int j = 5; j <= n - 5; ++j)
    for (int i = 5; i <= n - 5; ++i) worst_vertex = std::max(worst_vertex, std::acos(on[id(i, j).idx()][2]));
  EXPECT_LT(worst_vertex * 180 / M_PI, 8.0);
  // A square standing at 70° to the plane is flipped below cosine 0.4 (cos 70° = 0.34), one at
  // 45° is not; lying flat, either way up decides.
  auto tilted = [](double deg) {
    const double c = std::cos(deg * M_PI / 180), s = std::sin(deg * M_PI / 180);
    const Vec3d o(15, 15, 0), u(1, 0, 0), v(0, c, s);
    return std::vector<Vec3d>{o, o + u, o + u + v, o + v};
  };
  EXPECT_EQ(flipped_against(smooth.surface(), tilted(70)), 1);
  EXPECT_EQ(flipped_against(smooth.surface(), tilted(45)), 0);
  EXPECT_NEAR(orientation_against(smooth.surface(), tilted(0)), 1.0 - 0.4, 0.02);
  std::vector<Vec3d> down = tilted(0);
  std::reverse(down.begin(), down.end());
  EXPECT_EQ(flipped_against(smooth.surface(), down), 1);
  // Radius below the mean edge: no sweep, the triangle normals stay.
  o.orientation_smoothing_length = 0.9;
  EXPECT_TRUE(ReferenceSurface(m, o).surface().orientation_normals().empty());
}

TEST(Projection, FreeCurveAndCornerVertices) {
  TriMesh in = box(6);
  ReferenceSurface ref(in);
  TriMesh wm = make_working_mesh(ref);
  auto P = WorkingMeshProps::get(wm);
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0.0, 0.02);
  std::vector<Vec3d> original;
  for (auto v : wm.vertices()) {
    original.push_back(wm.point(v));
    wm.set_point(v, wm.point(v) + Vec3d(N(rng), N(rng), N(rng)));
  }
  const ProjectionStats s = project_to_surface(wm, ref);
  EXPECT_EQ(s.vertices, static_cast<int>(wm.n_vertices()));
  EXPECT_EQ(s.fixed, 8);
  EXPECT_GT(s.on_features, 0);
  EXPECT_GT(s.max_distance, 0.0);
  for (auto v : wm.vertices()) {
    const Vec3d p = wm.point(v);
    // On M: the location reproduces the point, and the BVH finds no closer point.
    EXPECT_NEAR((ref.point_at(P.loc(wm, v)) - p).norm(), 0.0, 1e-12);
    EXPECT_NEAR(ref.closest_on_surface(p).distance, 0.0, 1e-12);
    switch (P.kind(wm, v)) {
      case kFeatureCorner:
        // Corners did not follow the perturbation: still at the input corner.
        EXPECT_NEAR((p - original[v.idx()]).norm(), 0.0, 1e-15);
        break;
      case kOnFeatureCurve:
        EXPECT_NEAR(dist_to_box_edges(p), 0.0, 1e-12);
        break;
      default:
        break;
    }
  }
  // Without feature sliding, curve vertices go to the nearest surface point instead.
  const Vec3d off(1.0, -0.05, 0.5);  // outside the face y = 0, away from edges
  const ClosestPoint a = project_point(ref, off, kOnFeatureCurve);
  ProjectionOptions free;
  free.slide_on_features = false;
  const ClosestPoint b = project_point(ref, off, kOnFeatureCurve, free);
  EXPECT_NEAR(dist_to_box_edges(a.point), 0.0, 1e-12);
  EXPECT_NEAR((b.point - Vec3d(1.0, 0.0, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ref.point_at(a.location) - a.point).norm(), 0.0, 1e-12);
}

TEST(Projection, SmoothSurfaceWithoutFeatures) {
  // A coarse UV sphere as M: no features; projected points land on M (distance to the BVH's
  // closest point 0), displacement is reported.
  TriMesh m;
  const int nu = 24, nv = 12;
  std::vector<VertexHandle> vh;
  VertexHandle top = m.add_vertex(Vec3d(0, 0, 1)), bottom = m.add_vertex(Vec3d(0, 0, -1));
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = M_PI * j / nv, ph = 2 * M_PI * i / nu;
      vh.push_back(m.add_vertex(Vec3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th))));
    }
  auto id = [&](int i, int j) { return vh[(j - 1) * nu + (i % nu)]; };
  for (int i = 0; i < nu; ++i) {
    m.add_face(top, id(i, 1), id(i + 1, 1));
    m.add_face(bottom, id(i + 1, nv - 1), id(i, nv - 1));
    for (int j = 1; j < nv - 1; ++j) {
      m.add_face(id(i, j), id(i, j + 1), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i + 1, j));
    }
  }
  ReferenceSurface ref(m);
  EXPECT_EQ(ref.features().num_feature_edges, 0);
  TriMesh wm = make_working_mesh(ref);
  for (auto v : wm.vertices()) wm.set_point(v, wm.point(v) * 1.1);
  const auto s = project_to_surface(wm, ref);
  EXPECT_NEAR(s.max_distance, 0.1, 0.02);
  auto P = WorkingMeshProps::get(wm);
  for (auto v : wm.vertices()) {
    EXPECT_NEAR(ref.closest_on_surface(wm.point(v)).distance, 0.0, 1e-12);
    EXPECT_NEAR(OpenMesh::dot(wm.normal(v), wm.point(v).normalized()), 1.0, 0.05);
    (void)P;
  }
}
