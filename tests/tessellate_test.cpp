// qc::gltf::tessellate: conforming triangulation (T-vertices included), diagonals, normals.
#include "export/tessellate.h"
#include "gltf_test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

using namespace qc;
using namespace qc::gltf;

namespace {

bool has_edge(const std::vector<std::array<int, 3>>& tris, int a, int b) {
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k)
      if ((t[k] == a && t[(k + 1) % 3] == b) || (t[k] == b && t[(k + 1) % 3] == a)) return true;
  return false;
}

double signed_volume(const TriSurface& s) {
  double v = 0;
  for (const auto& t : s.triangles)
    v += OpenMesh::dot(s.points[t[0]], OpenMesh::cross(s.points[t[1]], s.points[t[2]])) / 6.0;
  return v;
}

}  // namespace

TEST(Tessellate, CubeSphereIsClosedAndKeepsAnalyticNormals) {
  const SurfaceMesh sm = test::cube_sphere(6);
  auto r = tessellate(sm);
  EXPECT_EQ(r.stats.quads, 6 * 36);
  EXPECT_EQ(r.mesh.triangles.size(), 2u * 6 * 36);
  EXPECT_EQ(r.mesh.points.size(), sm.points.size());
  EXPECT_EQ(r.stats.normals_computed, 0);
  EXPECT_EQ(r.stats.bad_triangles, 0);
  auto e = check_edges(r.mesh.triangles);
  EXPECT_EQ(e.boundary_edges, 0);
  EXPECT_EQ(e.nonmanifold_edges, 0);
  EXPECT_EQ(e.inconsistent_edges, 0);
  for (size_t i = 0; i < sm.points.size(); ++i) {
    EXPECT_NEAR(r.mesh.normals[i].norm(), 1.0, 1e-12);
    EXPECT_NEAR((r.mesh.normals[i] - sm.points[i]).norm(), 0.0, 1e-12);
  }
  // Outward orientation: positive volume close to the sphere's (inscribed polyhedron, a bit less).
  const double vol = signed_volume(r.mesh);
  EXPECT_GT(vol, 0.9 * 4.0 / 3.0 * M_PI);
  EXPECT_LT(vol, 4.0 / 3.0 * M_PI);
}

TEST(Tessellate, ComputedNormalsApproximateTheSphere) {
  const SurfaceMesh sm = test::cube_sphere(8, 2.0, /*with_normals=*/false);
  auto r = tessellate(sm);
  EXPECT_EQ(r.stats.normals_computed, static_cast<std::int64_t>(sm.points.size()));
  double worst = 0;
  for (size_t i = 0; i < sm.points.size(); ++i) {
    EXPECT_NEAR(r.mesh.normals[i].norm(), 1.0, 1e-12);
    const double c = std::clamp(OpenMesh::dot(r.mesh.normals[i], sm.points[i] / 2.0), -1.0, 1.0);
    worst = std::max(worst, std::acos(c) * 180.0 / M_PI);
  }
  EXPECT_LT(worst, 3.0);  // degrees, 8x8 per cube face
}

TEST(Tessellate, NonUnitAndInvalidInputNormalsAreRepaired) {
  SurfaceMesh sm = test::cube_sphere(3);
  sm.normals[0] *= 7.0;
  sm.normals[1] = Vec3d(0, 0, 0);
  sm.normals[2] = Vec3d(NAN, 0, 0);
  auto r = tessellate(sm);
  EXPECT_EQ(r.stats.normals_computed, 2);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.mesh.normals[i].norm(), 1.0, 1e-12);
    EXPECT_GT(OpenMesh::dot(r.mesh.normals[i], sm.points[i]), 0.95);
  }
}

TEST(Tessellate, TVertexFacesAreTriangulatedWithTheirTVertices) {
  const SurfaceMesh sm = test::t_vertex_box(true);
  auto r = tessellate(sm);
  EXPECT_EQ(r.stats.ngons, 2);
  EXPECT_EQ(r.stats.t_vertex_faces, 4);  // two top halves and front/back hold 8 or 9
  EXPECT_EQ(r.stats.inserted_t_vertices, 0);
  EXPECT_EQ(r.stats.bad_triangles, 0);
  EXPECT_EQ(r.mesh.triangles.size(), 5u * 2 + 2u * 3);
  auto e = check_edges(r.mesh.triangles);
  EXPECT_EQ(e.boundary_edges, 0);
  EXPECT_EQ(e.nonmanifold_edges, 0);
  EXPECT_EQ(e.inconsistent_edges, 0);
  // The T-vertex splits the long top edges 4-5 and 7-6: those never appear as triangle edges.
  EXPECT_FALSE(has_edge(r.mesh.triangles, 4, 5));
  EXPECT_FALSE(has_edge(r.mesh.triangles, 7, 6));
  EXPECT_NEAR(signed_volume(r.mesh), 1.0, 1e-12);
}

TEST(Tessellate, MissingTVerticesAreInsertedSoTheSurfaceCloses) {
  const SurfaceMesh sm = test::t_vertex_box(false);
  TessellateOptions off;
  off.insert_missing_t_vertices = false;
  auto raw = tessellate(sm, off);
  EXPECT_EQ(check_edges(raw.mesh.triangles).boundary_edges, 6);  // 4-5 | 4-8,8-5 and 7-6 | 7-9,9-6
  auto r = tessellate(sm);
  EXPECT_EQ(r.stats.inserted_t_vertices, 2);
  EXPECT_EQ(check_edges(r.mesh.triangles).boundary_edges, 0);
  EXPECT_NEAR(signed_volume(r.mesh), 1.0, 1e-12);
}

TEST(Tessellate, QuadsUseTheShorterDiagonal) {
  // Planar rhombus: diagonal 0-2 has length 4, diagonal 1-3 length 2.
  std::vector<Vec3d> pts{{-2, 0, 0}, {0, -1, 0}, {2, 0, 0}, {0, 1, 0}};
  std::vector<std::array<int, 3>> tris;
  EXPECT_EQ(triangulate_polygon(pts, {0, 1, 2, 3}, tris), 0);
  ASSERT_EQ(tris.size(), 2u);
  EXPECT_TRUE(has_edge(tris, 1, 3));
  EXPECT_FALSE(has_edge(tris, 0, 2));
  // Rotated start: same choice.
  tris.clear();
  triangulate_polygon(pts, {1, 2, 3, 0}, tris);
  EXPECT_TRUE(has_edge(tris, 1, 3));
}

TEST(Tessellate, ChordsNeverDuplicateAnExistingEdge) {
  // The rhombus again: its shorter diagonal 1-3 is already an edge elsewhere (forbidden), so the
  // longer one is used; a pentagon whose best chords are forbidden routes around them; the chords
  // used are added to the set.
  std::vector<Vec3d> pts{{-2, 0, 0}, {0, -1, 0}, {2, 0, 0}, {0, 1, 0}, {0, 3, 0}};
  std::vector<std::array<int, 3>> tris;
  ChordSet forbidden{chord_key(3, 1)};
  EXPECT_EQ(triangulate_polygon(pts, {0, 1, 2, 3}, tris, 0.02, &forbidden), 0);
  EXPECT_TRUE(has_edge(tris, 0, 2));
  EXPECT_FALSE(has_edge(tris, 1, 3));
  EXPECT_TRUE(forbidden.count(chord_key(2, 0)));
  // Pentagon 0,1,2,4,3... as a convex fan-like polygon: forbid the chords from corner 1.
  std::vector<Vec3d> pent{{0, 0, 0}, {2, 0, 0}, {3, 1.5, 0}, {1, 3, 0}, {-1, 1.5, 0}};
  for (int start = 0; start < 5; ++start) {
    tris.clear();
    ChordSet f{chord_key(start, (start + 2) % 5), chord_key(start, (start + 3) % 5)};
    const ChordSet before = f;
    EXPECT_EQ(triangulate_polygon(pent, {0, 1, 2, 3, 4}, tris, 0.02, &f), 0);
    ASSERT_EQ(tris.size(), 3u);
    for (const auto& key : before) {
      const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
      EXPECT_FALSE(has_edge(tris, a, b)) << "start " << start << ": chord " << a << "-" << b;
    }
  }
  // When every triangulation needs a forbidden chord (a quad with both diagonals forbidden), one
  // is still produced and reported without phantom bad triangles.
  tris.clear();
  ChordSet both{chord_key(0, 2), chord_key(1, 3)};
  EXPECT_EQ(triangulate_polygon(pts, {0, 1, 2, 3}, tris, 0.02, &both), 0);
  EXPECT_EQ(tris.size(), 2u);
}

TEST(Tessellate, NonConvexQuadAvoidsTheFoldingDiagonal) {
  // Arrowhead with reflex corner 2: the short diagonal 1-3 lies outside.
  std::vector<Vec3d> pts{{0, 0, 0}, {3, -0.5, 0}, {2.5, 0, 0}, {3, 0.5, 0}};
  std::vector<std::array<int, 3>> tris;
  EXPECT_EQ(triangulate_polygon(pts, {0, 1, 2, 3}, tris), 0);
  EXPECT_TRUE(has_edge(tris, 0, 2));
  for (const auto& t : tris) {
    const Vec3d n = OpenMesh::cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]);
    EXPECT_GT(n[2], 0.0);
  }
}

TEST(Tessellate, PentagonWithTVertexHasNoSliver) {
  // Unit square with a T-vertex in the middle of the bottom edge: the triangle (0, T, 1) would be
  // degenerate; the programme fans from the T-vertex instead.
  std::vector<Vec3d> pts{{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<std::array<int, 3>> tris;
  EXPECT_EQ(triangulate_polygon(pts, {0, 1, 2, 3, 4}, tris), 0);
  ASSERT_EQ(tris.size(), 3u);
  double area = 0;
  for (const auto& t : tris) {
    const Vec3d n = OpenMesh::cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]);
    EXPECT_GT(n[2], 0.1);
    area += 0.5 * n[2];
  }
  EXPECT_NEAR(area, 1.0, 1e-12);
  EXPECT_TRUE(has_edge(tris, 1, 3));
  EXPECT_TRUE(has_edge(tris, 1, 4));
}

TEST(Tessellate, LargePolygonFallsBackToABestFan) {
  std::vector<Vec3d> pts;
  std::vector<int> poly;
  for (int i = 0; i < 100; ++i) {
    const double a = 2 * M_PI * i / 100;
    pts.emplace_back(std::cos(a), std::sin(a), 0);
    poly.push_back(i);
  }
  std::vector<std::array<int, 3>> tris;
  triangulate_polygon(pts, poly, tris);
  EXPECT_EQ(tris.size(), 98u);
  EXPECT_EQ(check_edges(tris).nonmanifold_edges, 0);
  EXPECT_EQ(check_edges(tris).boundary_edges, 100);
}

TEST(Tessellate, DegenerateFacesAreSkippedAndBadIndicesRejected) {
  SurfaceMesh sm;
  sm.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  sm.faces = {{0, 1, 2}, {0, 0, 1}, {1, 1}};
  auto r = tessellate(sm);
  EXPECT_EQ(r.stats.skipped_faces, 2);
  EXPECT_EQ(r.mesh.triangles.size(), 1u);
  sm.faces = {{0, 1, 3}};
  EXPECT_THROW(tessellate(sm), std::invalid_argument);
  sm.faces = {{0, 1, 2}};
  sm.normals = {{0, 0, 1}};
  EXPECT_THROW(tessellate(sm), std::invalid_argument);
}

TEST(NgonEncode, ConsecutivePolygonsNeverShareTheirFirstIndex) {
  // A fan of quads around vertex 0: each lists 0 first, so every other one must be rotated.
  std::vector<Vec3d> pts{{0, 0, 0}};
  std::vector<std::vector<int>> polys;
  const int k = 6;
  for (int i = 0; i < 2 * k; ++i) {
    const double a = 2 * M_PI * i / (2 * k);
    pts.emplace_back(std::cos(a) * (i % 2 ? 1.0 : 0.6), std::sin(a) * (i % 2 ? 1.0 : 0.6), 0);
  }
  for (int i = 0; i < k; ++i) polys.push_back({0, 1 + 2 * i, 2 + 2 * i, 1 + (2 * i + 2) % (2 * k)});
  polys.push_back({1, 2, 3});  // triangle
  std::vector<std::array<int, 3>> tris;
  EXPECT_EQ(ngon_encode(pts, polys, tris), k + 1);
  ASSERT_EQ(tris.size(), static_cast<size_t>(2 * k + 1));
  // Decode: runs of equal first index = polygons; each run's corner set equals the polygon's.
  std::vector<std::set<int>> decoded;
  int prev = -1;
  for (const auto& t : tris) {
    if (t[0] != prev) decoded.emplace_back();
    prev = t[0];
    decoded.back().insert(t.begin(), t.end());
  }
  ASSERT_EQ(decoded.size(), polys.size());
  for (size_t i = 0; i < polys.size(); ++i)
    EXPECT_EQ(decoded[i], std::set<int>(polys[i].begin(), polys[i].end())) << "polygon " << i;
}

TEST(CheckEdges, CountsBoundaryNonManifoldAndFlippedEdges) {
  std::vector<std::array<int, 3>> tet{{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  auto e = check_edges(tet);
  EXPECT_EQ(e.boundary_edges + e.nonmanifold_edges + e.inconsistent_edges, 0);
  tet[0] = {0, 1, 2};  // flipped face
  EXPECT_EQ(check_edges(tet).inconsistent_edges, 3);
  tet.pop_back();
  EXPECT_EQ(check_edges(tet).boundary_edges, 3);
  tet.push_back({0, 1, 4});
  tet.push_back({0, 1, 5});
  EXPECT_EQ(check_edges(tet).nonmanifold_edges, 1);
}
