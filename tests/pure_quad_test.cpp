// The pure-quad split (remesh/post/pure_quad.h, remesh --pure-quad) on hand-built planar cages: every
// face becomes quads, counts follow V + E + F / Σ valence, T-faces get their face point from the
// geometric corners, crease and feature tags survive on both halves, boundary edge points stay on
// the boundary. The pipeline-level test is in pipeline_test.cpp (RemeshCli.PureQuad...).
#include "remesh/post/pure_quad.h"

#include "remesh/projection.h"
#include "support/fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

namespace qc {
namespace {

/// A planar cage on [0,3]x[0,2]: a T-face [0,2]x[0,1] with the T-vertex (1,1) on its top side,
/// quads, two triangles, and one interior crease (x = 2, y in [0,1]).
struct Cage {
  PolyMesh mesh;
  std::map<std::pair<int, int>, int> id;
  int v(double x, double y) {
    const auto key = std::make_pair(static_cast<int>(std::lround(x * 100)), static_cast<int>(std::lround(y * 100)));
    auto it = id.find(key);
    if (it != id.end()) return it->second;
    return id[key] = mesh.add_vertex(Vec3d(x, y, 0)).idx();
  }
  FaceHandle face(const std::vector<std::pair<double, double>>& pts) {
    std::vector<VertexHandle> vs;
    for (auto [x, y] : pts) vs.push_back(VertexHandle(v(x, y)));
    return mesh.add_face(vs);
  }
};

Cage mixed_cage() {
  Cage c;
  // Bottom row: a coarse T-face [0,2]x[0,1] whose top side holds the T-vertex (1,1), and a quad.
  c.face({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}});
  c.face({{2, 0}, {3, 0}, {3, 1}, {2, 1}});
  // Top row: two fine quads over the T-face, then a triangle and a quad.
  c.face({{0, 1}, {1, 1}, {1, 2}, {0, 2}});
  c.face({{1, 1}, {2, 1}, {2, 2}, {1, 2}});
  c.face({{2, 1}, {3, 1}, {2, 2}});
  c.face({{3, 1}, {3, 2}, {2, 2}});
  OpenMesh::EPropHandleT<double> crease;
  OpenMesh::EPropHandleT<bool> feat;
  c.mesh.add_property(crease, prop::kCreaseSharpness);
  c.mesh.add_property(feat, prop::kFeatureEdge);
  for (auto e : c.mesh.edges()) {
    c.mesh.property(crease, e) = 0;
    c.mesh.property(feat, e) = c.mesh.is_boundary(e);
  }
  // The interior vertical edge x = 2, y in [0,1] is a crease.
  const EdgeHandle e = c.mesh.edge_handle(c.mesh.find_halfedge(VertexHandle(c.v(2, 0)), VertexHandle(c.v(2, 1))));
  c.mesh.property(crease, e) = 3.5;
  c.mesh.property(feat, e) = true;
  return c;
}

/// The reference for mixed_cage: [0,3]x[0,2] in unit cells, with its boundary and the crease
/// x = 2, y in [0,1] as features (the cage's feature edges follow input features, as in the
/// pipeline).
struct Reference {
  TriMesh mesh;
  std::unique_ptr<ReferenceSurface> surface;
};
std::unique_ptr<Reference> reference_for_mixed_cage() {
  auto r = std::make_unique<Reference>();
  auto id = [](int i, int j) { return VertexHandle(j * 4 + i); };
  for (int j = 0; j <= 2; ++j)
    for (int i = 0; i <= 3; ++i) r->mesh.add_vertex(Vec3d(i, j, 0));
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) {
      r->mesh.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      r->mesh.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  Features f;
  f.edge.assign(r->mesh.n_edges(), 0);
  f.boundary.assign(r->mesh.n_edges(), 0);
  f.vertex.assign(r->mesh.n_vertices(), kNotFeature);
  std::vector<int> count(r->mesh.n_vertices(), 0);
  const EdgeHandle crease = r->mesh.edge_handle(r->mesh.find_halfedge(id(2, 0), id(2, 1)));
  for (auto e : r->mesh.edges()) {
    const bool b = r->mesh.is_boundary(e);
    if (!b && e != crease) continue;
    f.edge[e.idx()] = 1;
    f.boundary[e.idx()] = b;
    ++f.num_feature_edges;
    f.num_boundary_edges += b;
    const HalfedgeHandle h = r->mesh.halfedge_handle(e, 0);
    ++count[r->mesh.from_vertex_handle(h).idx()];
    ++count[r->mesh.to_vertex_handle(h).idx()];
  }
  for (std::size_t v = 0; v < count.size(); ++v)
    f.vertex[v] = count[v] == 0 ? kNotFeature : count[v] == 2 ? kOnFeatureCurve : kFeatureCorner;
  ReferenceOptions o;
  o.curve_corner_angle_deg = 180;  // keep the rectangle's corners as the only turns
  r->surface = std::make_unique<ReferenceSurface>(r->mesh, f, o);
  return r;
}

int euler(const PolyMesh& m) {
  return static_cast<int>(m.n_vertices()) - static_cast<int>(m.n_edges()) + static_cast<int>(m.n_faces());
}

TEST(PureQuad, EveryFaceBecomesQuadsWithTheCatmullClarkCounts) {
  Cage c = mixed_cage();
  PolyMesh& m = c.mesh;
  const int V = static_cast<int>(m.n_vertices()), E = static_cast<int>(m.n_edges()), F = static_cast<int>(m.n_faces());
  const long expected_faces = pure_quad_face_count(m);
  EXPECT_EQ(expected_faces, 5 + 4 + 4 + 4 + 3 + 3);
  const int chi = euler(m);
  const auto ref = reference_for_mixed_cage();
  const PureQuadStats st = split_to_quads(m, ref->surface.get());
  EXPECT_EQ(st.faces_before, F);
  EXPECT_EQ(st.non_quads_before, 3);
  EXPECT_EQ(st.faces_after, expected_faces);
  EXPECT_EQ(static_cast<int>(m.n_faces()), expected_faces);
  EXPECT_EQ(static_cast<int>(m.n_vertices()), V + E + F);
  EXPECT_EQ(euler(m), chi);
  for (auto f : m.faces()) EXPECT_EQ(m.valence(f), 4u);
  for (auto e : m.edges()) EXPECT_FALSE(m.status(e).deleted());
  for (auto v : m.vertices()) EXPECT_NEAR(m.point(v)[2], 0.0, 1e-12);
}

TEST(PureQuad, PointsTagsAndBoundary) {
  Cage c = mixed_cage();
  PolyMesh& m = c.mesh;
  const auto ref = reference_for_mixed_cage();
  split_to_quads(m, ref->surface.get());
  std::map<std::pair<int, int>, VertexHandle> at;  // position (×4) -> vertex
  for (auto v : m.vertices())
    at[{static_cast<int>(std::lround(m.point(v)[0] * 4)), static_cast<int>(std::lround(m.point(v)[1] * 4))}] = v;
  auto vertex_at = [&](double x, double y) {
    auto it = at.find({static_cast<int>(std::lround(x * 4)), static_cast<int>(std::lround(y * 4))});
    return it == at.end() ? VertexHandle() : it->second;
  };
  // Edge points at the midpoints, e.g. of the long side (0,0)-(2,0) and of the short sides of the T.
  EXPECT_TRUE(vertex_at(1, 0).is_valid());
  EXPECT_TRUE(vertex_at(0.5, 1).is_valid());
  EXPECT_TRUE(vertex_at(1.5, 1).is_valid());
  // The T-face's point is the centroid of its geometric corners (0,0),(2,0),(2,1),(0,1): (1, 0.5);
  // the centroid of all five vertices would be (1, 0.6).
  EXPECT_TRUE(vertex_at(1, 0.5).is_valid());
  // The crease x = 2, y in [0,1] is split into two creased halves at (2, 0.5).
  OpenMesh::EPropHandleT<double> crease;
  OpenMesh::EPropHandleT<bool> feat;
  ASSERT_TRUE(m.get_property_handle(crease, prop::kCreaseSharpness));
  ASSERT_TRUE(m.get_property_handle(feat, prop::kFeatureEdge));
  const VertexHandle mid = vertex_at(2, 0.5);
  ASSERT_TRUE(mid.is_valid());
  int creased = 0, sharp_edges = 0;
  for (auto e : m.edges()) sharp_edges += m.property(crease, e) > 0;
  for (auto h : m.voh_range(mid)) {
    const EdgeHandle e = m.edge_handle(h);
    if (m.property(crease, e) == 3.5) {
      ++creased;
      EXPECT_TRUE(m.property(feat, e));
    }
  }
  EXPECT_EQ(creased, 2);
  EXPECT_EQ(sharp_edges, 2);
  // Every boundary edge is a feature; boundary length unchanged (10 = perimeter of [0,3]x[0,2]).
  double perimeter = 0;
  for (auto e : m.edges())
    if (m.is_boundary(e)) {
      EXPECT_TRUE(m.property(feat, e));
      perimeter += m.calc_edge_length(e);
    }
  EXPECT_NEAR(perimeter, 10.0, 1e-9);
  // No T-vertex tags survive.
  OpenMesh::VPropHandleT<bool> tv;
  ASSERT_TRUE(m.get_property_handle(tv, prop::kTVertex));
  for (auto v : m.vertices()) EXPECT_FALSE(m.property(tv, v));
}

TEST(PureQuad, ProjectsNewPointsOntoTheSurface) {
  // A cage on the unit sphere: the cube's six quads with vertices on the sphere. Without a
  // reference the edge and face points lie inside; with the sphere as reference they are on it.
  TriMesh sphere;
  {
    // An icosphere-like reference: subdivide an octahedron 4 times and normalise.
    std::vector<Vec3d> P{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    std::vector<std::array<int, 3>> T{{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    for (int level = 0; level < 5; ++level) {
      std::map<std::pair<int, int>, int> mid;
      auto midpoint = [&](int a, int b) {
        auto key = std::minmax(a, b);
        auto it = mid.find(key);
        if (it != mid.end()) return it->second;
        Vec3d p = P[a] + P[b];
        P.push_back(p / p.norm());
        return mid[key] = static_cast<int>(P.size()) - 1;
      };
      std::vector<std::array<int, 3>> T2;
      for (auto t : T) {
        const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
        T2.push_back({t[0], ab, ca});
        T2.push_back({t[1], bc, ab});
        T2.push_back({t[2], ca, bc});
        T2.push_back({ab, bc, ca});
      }
      T = T2;
    }
    std::vector<VertexHandle> vh;
    for (auto p : P) vh.push_back(sphere.add_vertex(p));
    for (auto t : T) sphere.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
  }
  auto cube = [] {
    PolyMesh m;
    const double s = 1 / std::sqrt(3.0);
    std::vector<VertexHandle> v;
    for (int i = 0; i < 8; ++i) v.push_back(m.add_vertex(Vec3d(i & 1 ? s : -s, i & 2 ? s : -s, i & 4 ? s : -s)));
    const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (auto& f : faces) m.add_face(std::vector<VertexHandle>{v[f[0]], v[f[1]], v[f[2]], v[f[3]]});
    return m;
  };
  PolyMesh loose = cube(), projected = cube();
  split_to_quads(loose, nullptr);
  ReferenceOptions ro;
  const ReferenceSurface ref(sphere, ro);
  split_to_quads(projected, &ref);
  ASSERT_EQ(loose.n_faces(), 24u);
  ASSERT_EQ(projected.n_faces(), 24u);
  double loose_min = 2, projected_err = 0;
  for (auto v : loose.vertices()) loose_min = std::min(loose_min, loose.point(v).norm());
  for (auto v : projected.vertices()) projected_err = std::max(projected_err, std::abs(projected.point(v).norm() - 1));
  EXPECT_NEAR(loose_min, 1 / std::sqrt(3.0), 1e-9);  // face points of the unprojected split
  EXPECT_LT(projected_err, 2e-3);                      // chord error of the 8192-triangle sphere
}

TEST(PureQuad, AFacePointStaysOnItsCornersSheetOfAThinShell) {
  // A hollow ball: the unit sphere outward and a sphere of radius 0.99 inward. The face centroids
  // of a 4×4-per-side cube cage on the outer sphere lie deeper than 0.01 under it, nearer the
  // inner sheet, whose normal is against the cage's: those face points are taken on the outer
  // sheet, and their closest points are handed back for undo_flipping_moves.
  RawMesh outer = test::icosphere(4, 1.0), inner = test::icosphere(4, 0.99);
  const int n = static_cast<int>(outer.points.size());
  for (const auto& p : inner.points) outer.points.push_back(p);
  for (auto f : inner.faces) outer.faces.push_back({f[0] + n, f[2] + n, f[1] + n});
  const TriMesh shell = test::to_trimesh(outer);
  const ReferenceSurface ref(shell, ReferenceOptions{});
  PolyMesh cage = test::cube_sphere_cage(4);
  const int faces = static_cast<int>(cage.n_faces());
  std::vector<Vec3d> closest;
  const PureQuadStats st = split_to_quads(cage, &ref, PureQuadOptions{}, &closest);
  EXPECT_GT(st.sheet_points, faces / 2);
  ASSERT_EQ(closest.size(), cage.n_vertices());
  int moved = 0;
  for (auto v : cage.vertices()) {
    if (closest[v.idx()] == cage.point(v)) continue;
    ++moved;
    EXPECT_NEAR(cage.point(v).norm(), 1.0, 2e-3) << v.idx();       // on the corners' sheet
    EXPECT_NEAR(closest[v.idx()].norm(), 0.99, 2e-3) << v.idx();   // the nearer sheet
  }
  EXPECT_EQ(moved, st.sheet_points);
}

}  // namespace
}  // namespace qc
