// Tests for core/repair.h on crafted cases with known answers (exact report counts, manifold
// results) and on seeded random polygon soups (never fails, always manifold).
#include "core/load.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/repair.h"
#include "support/fixtures.h"
#include "support/test_support.h"

#include <gmock/gmock.h>

#include <bit>
#include <cmath>
#include <random>

namespace qc {
namespace {

using ::testing::HasSubstr;

RawMesh make(std::vector<Vec3d> pts, std::vector<std::vector<int>> faces) {
  return qc::test::raw_mesh(std::move(pts), std::move(faces), "crafted.obj");
}

int input_index(const PolyMesh& m, VertexHandle v) {
  OpenMesh::VPropHandleT<int> h;
  EXPECT_TRUE(m.get_property_handle(h, prop::kInputIndex));
  return m.property(h, v);
}
int input_index(const TriMesh& m, VertexHandle v) {
  OpenMesh::VPropHandleT<int> h;
  EXPECT_TRUE(m.get_property_handle(h, prop::kInputIndex));
  return m.property(h, v);
}

/// Manifold, no isolated vertices, every point equal (bitwise) to its input point.
template <class Mesh>
void expect_manifold(const Mesh& m, const RawMesh& raw) {
  for (auto v : m.vertices()) {
    EXPECT_TRUE(m.is_manifold(v)) << "vertex " << v.idx();
    EXPECT_FALSE(m.is_isolated(v)) << "vertex " << v.idx();
    const int in = input_index(m, v);
    ASSERT_GE(in, 0);
    ASSERT_LT(in, static_cast<int>(raw.points.size()));
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.point(v)[k], raw.points[static_cast<size_t>(in)][k]);
  }
  for (auto f : m.faces()) EXPECT_GE(m.valence(f), 3u);
}

template <class Mesh>
int boundary_edges(const Mesh& m) {
  int n = 0;
  for (auto e : m.edges()) n += m.is_boundary(e);
  return n;
}

TEST(Repair, CleanMeshIsUnchanged) {
  RawMesh raw = make({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
  RepairReport r;
  PolyMesh m = build_polymesh(raw, &r);
  EXPECT_FALSE(r.changed());
  EXPECT_TRUE(r.lines().empty());
  EXPECT_EQ(r.vertices, 4);
  EXPECT_EQ(r.faces, 2);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(m.n_vertices(), 4u);
  EXPECT_EQ(m.n_faces(), 2u);
  expect_manifold(m, raw);
  // Vertex order preserved, faces as given (up to rotation).
  RawMesh back = to_raw_mesh(m);
  ASSERT_EQ(back.points.size(), 4u);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(back.points[i], raw.points[i]);
  for (size_t f = 0; f < 2; ++f) {
    auto g = back.faces[f];
    std::rotate(g.begin(), std::min_element(g.begin(), g.end()), g.end());
    EXPECT_EQ(g, raw.faces[f]);
  }
}

TEST(Repair, BowTieVertexIsSplitPerFan) {
  RawMesh raw = make({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}}, {{0, 1, 2}, {0, 3, 4}});
  RepairReport r;
  PolyMesh m = build_polymesh(raw, &r);
  EXPECT_EQ(r.nonmanifold_vertices_split, 1);
  EXPECT_EQ(r.duplicated_vertices, 1);
  EXPECT_EQ(r.nonmanifold_edges_split, 0);
  EXPECT_EQ(r.flipped_faces, 0);
  EXPECT_EQ(r.components, 2);
  EXPECT_EQ(m.n_vertices(), 6u);
  EXPECT_EQ(input_index(m, VertexHandle(5)), 0);  // the copy comes last
  expect_manifold(m, raw);
  EXPECT_THAT(r.lines(), ::testing::Contains("1 non-manifold vertices split"));
  // Three fans at one vertex: two copies.
  RawMesh three = make({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {0, 0, 1}, {0, 1, 1}},
                       {{0, 1, 2}, {0, 3, 4}, {0, 5, 6}});
  PolyMesh m3 = build_polymesh(three, &r);
  EXPECT_EQ(r.nonmanifold_vertices_split, 1);
  EXPECT_EQ(r.duplicated_vertices, 2);
  EXPECT_EQ(m3.n_vertices(), 9u);
  expect_manifold(m3, three);
}

TEST(Repair, EdgeWithThreeFacesKeepsConsistentPair) {
  const std::vector<Vec3d> pts = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  // The second face runs 0->1 like the first: the pair kept is the first face and (1,0,3).
  RawMesh raw = make(pts, {{0, 1, 2}, {0, 1, 4}, {1, 0, 3}});
  RepairReport r;
  PolyMesh m = build_polymesh(raw, &r);
  EXPECT_EQ(r.nonmanifold_edges_split, 1);
  EXPECT_EQ(r.nonmanifold_vertices_split, 0);
  EXPECT_EQ(r.duplicated_vertices, 2);
  EXPECT_EQ(r.flipped_faces, 0);
  EXPECT_EQ(r.components, 2);
  EXPECT_EQ(m.n_vertices(), 7u);
  EXPECT_EQ(m.n_faces(), 3u);
  expect_manifold(m, raw);
  // The detached face is the one with vertex 4, on the copies 5 and 6 of vertices 0 and 1.
  for (auto f : m.faces()) {
    std::vector<int> in, idx;
    for (auto v : m.fv_range(f)) {
      in.push_back(input_index(m, v));
      idx.push_back(v.idx());
    }
    const bool detached = std::find(in.begin(), in.end(), 4) != in.end();
    for (int i : idx) {
      if (detached) {
        EXPECT_TRUE(i == 4 || i >= 5);
      } else {
        EXPECT_LT(i, 5);
      }
    }
  }
  // The interior edge between the kept pair.
  EXPECT_EQ(boundary_edges(m), 7);
}

TEST(Repair, TwoTetrahedraSharingAnEdgeBecomeTwoClosedTetrahedra) {
  // Tetrahedron (0,1,2,3) and tetrahedron (0,1,4,5) share edge 0-1 (4 faces on it).
  const std::vector<Vec3d> pts = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0.2}, {0.5, 0.4, 1}, {0.5, -1, 0.2}, {0.5, -0.4, -1}};
  auto tet = [](int a, int b, int c, int d) {
    return std::vector<std::vector<int>>{{a, b, c}, {a, d, b}, {b, d, c}, {a, c, d}};
  };
  auto f1 = tet(0, 1, 2, 3), f2 = tet(0, 1, 4, 5);
  std::vector<std::vector<int>> faces;
  for (size_t i = 0; i < 4; ++i) {
    faces.push_back(f1[i]);
    faces.push_back(f2[i]);
  }
  RawMesh raw = make(pts, faces);
  RepairReport r;
  TriMesh m = build_trimesh(raw, &r);
  EXPECT_EQ(r.nonmanifold_edges_split, 1);
  EXPECT_EQ(r.duplicated_vertices, 2);
  EXPECT_EQ(r.components, 2);
  EXPECT_EQ(r.flipped_faces, 0);
  EXPECT_EQ(m.n_vertices(), 8u);
  EXPECT_EQ(boundary_edges(m), 0);  // both closed
  expect_manifold(m, raw);
}

TEST(Repair, InconsistentOrientationIsFixedWithFewestFlips) {
  const std::vector<Vec3d> pts = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
  // CCW (normal +z) strip, second face flipped.
  RawMesh raw = make(pts, {{0, 1, 4}, {0, 3, 4}, {1, 2, 5}, {1, 5, 4}});
  RepairReport r;
  PolyMesh m = build_polymesh(raw, &r);
  EXPECT_EQ(r.flipped_faces, 1);
  EXPECT_EQ(r.nonorientable_edges_cut, 0);
  EXPECT_EQ(r.duplicated_vertices, 0);
  EXPECT_EQ(boundary_edges(m), 6);
  for (auto f : m.faces()) EXPECT_GT(m.calc_face_normal(f)[2], 0.99);
  expect_manifold(m, raw);
  // Three of four flipped: the majority (-z) wins, one face is flipped.
  RawMesh most = make(pts, {{0, 1, 4}, {0, 3, 4}, {1, 5, 2}, {1, 4, 5}});
  m = build_polymesh(most, &r);
  EXPECT_EQ(r.flipped_faces, 1);
  for (auto f : m.faces()) EXPECT_LT(m.calc_face_normal(f)[2], -0.99);
  // orient_consistently = false: the disagreeing edge is cut instead.
  RepairOptions no;
  no.orient_consistently = false;
  m = build_polymesh(raw, &r, no);
  EXPECT_EQ(r.flipped_faces, 0);
  EXPECT_EQ(r.nonorientable_edges_cut, 1);
  EXPECT_EQ(r.duplicated_vertices, 2);
  EXPECT_EQ(r.nonmanifold_vertices_split, 0);
  EXPECT_EQ(r.components, 2);
  expect_manifold(m, raw);
}

TEST(Repair, MoebiusStripIsCutOnce) {
  // Three quads with a half twist: b_i, t_i at angle 2*pi*i/3, the strip's direction turns by pi/2 per step.
  std::vector<Vec3d> pts;
  for (int i = 0; i < 3; ++i) {
    const double th = 2 * M_PI * i / 3, tw = th / 2;
    const Vec3d c(2 * std::cos(th), 2 * std::sin(th), 0), radial(std::cos(th), std::sin(th), 0);
    const Vec3d d = radial * std::cos(tw) + Vec3d(0, 0, 1) * std::sin(tw);
    pts.push_back(c - d * 0.5);  // b_i = 2i
    pts.push_back(c + d * 0.5);  // t_i = 2i+1
  }
  // Q_i = (b_i, b_i+1, t_i+1, t_i), with b_3 = t_0 and t_3 = b_0.
  RawMesh raw = make(pts, {{0, 2, 3, 1}, {2, 4, 5, 3}, {4, 1, 0, 5}});
  RepairReport r;
  PolyMesh m = build_polymesh(raw, &r);
  EXPECT_EQ(r.nonorientable_edges_cut, 1);
  EXPECT_EQ(r.duplicated_vertices, 2);
  EXPECT_EQ(r.nonmanifold_vertices_split, 0);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(m.n_vertices(), 8u);
  EXPECT_EQ(boundary_edges(m), 8);
  expect_manifold(m, raw);
  TriMesh t = build_trimesh(raw, &r);
  EXPECT_EQ(r.nonorientable_edges_cut, 1);
  EXPECT_EQ(r.triangulated_polygons, 3);
  EXPECT_EQ(t.n_faces(), 6u);
  expect_manifold(t, raw);
}

TEST(Repair, DuplicateDegenerateAndUnused) {
  const std::vector<Vec3d> pts = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {5, 5, 5}};
  RawMesh raw = make(pts, {{0, 1, 2},
                           {0, 2, 3},
                           {2, 1, 0},      // duplicate (reversed) of face 0
                           {0, 2, 3},      // duplicate of face 1
                           {0, 1, 1},      // repeated index
                           {0, 1, 4},      // zero area (collinear)
                           {3, 0, 2, 0}});  // repeated index
  RepairReport r;
  PolyMesh m = build_polymesh(raw, &r);
  EXPECT_EQ(r.duplicate_faces, 2);
  EXPECT_EQ(r.degenerate_faces, 3);
  EXPECT_EQ(r.unused_vertices, 2);  // 5 never used, 4 only by a degenerate face
  EXPECT_EQ(r.welded_vertices, 0);
  EXPECT_EQ(m.n_vertices(), 4u);
  EXPECT_EQ(m.n_faces(), 2u);
  expect_manifold(m, raw);
}

TEST(Repair, ExactDuplicateVerticesAreWelded) {
  // Two triangles of a square with their own copies of the diagonal's vertices (-0 == +0).
  RawMesh raw = make({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-0.0, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 1, 1e-300}},
                     {{0, 1, 2}, {3, 4, 5}, {6, 5, 4}});
  RepairReport r;
  PolyMesh m = build_polymesh(raw, &r);
  EXPECT_EQ(r.welded_vertices, 2);
  EXPECT_EQ(r.unused_vertices, 0);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(m.n_vertices(), 5u);  // 1e-300 differs: not welded
  std::vector<int> in;
  for (auto v : m.vertices()) in.push_back(input_index(m, v));
  EXPECT_EQ(in, (std::vector<int>{0, 1, 2, 5, 6}));
  EXPECT_EQ(boundary_edges(m), 5);
  expect_manifold(m, raw);
  RepairOptions no;
  no.weld_exact_duplicates = false;
  m = build_polymesh(raw, &r, no);
  EXPECT_EQ(r.welded_vertices, 0);
  EXPECT_EQ(r.components, 2);
  EXPECT_EQ(m.n_vertices(), 7u);
}

TEST(Repair, NothingLeftIsAnInputError) {
  RawMesh raw = make({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}, {0, 0, 1}});
  try {
    build_trimesh(raw);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "crafted.obj: no usable faces after repair");
  }
  RawMesh bad = make({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 3}});
  EXPECT_THROW(build_polymesh(bad), InputError);
  RawMesh nan = make({{0, 0, 0}, {1, std::nan(""), 0}, {2, 1, 0}}, {{0, 1, 2}});
  EXPECT_THROW(build_polymesh(nan), InputError);
}

double tri_area_z(const TriMesh& m, FaceHandle f) {
  std::vector<Vec3d> p;
  for (auto v : m.fv_range(f)) p.push_back(m.point(v));
  return 0.5 * OpenMesh::cross(p[1] - p[0], p[2] - p[0])[2];
}

TEST(Repair, TriangulationChoosesGoodDiagonalsAndHandlesNonConvex) {
  const double h = std::sqrt(3.0) / 2;
  // Rhombus with 60/120 degree corners: the short diagonal 1-3 gives two equilateral triangles.
  RawMesh rh = make({{0, 0, 0}, {1, 0, 0}, {1.5, h, 0}, {0.5, h, 0}}, {{0, 1, 2, 3}});
  RepairReport r;
  TriMesh t = build_trimesh(rh, &r);
  EXPECT_EQ(r.triangulated_polygons, 1);
  ASSERT_EQ(t.n_faces(), 2u);
  EXPECT_TRUE(t.find_halfedge(VertexHandle(1), VertexHandle(3)).is_valid());
  EXPECT_FALSE(t.find_halfedge(VertexHandle(0), VertexHandle(2)).is_valid());
  // Non-convex L-shaped hexagon (area 3): 4 triangles, all CCW, areas summing to 3.
  RawMesh l = make({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}}, {{0, 1, 2, 3, 4, 5}});
  t = build_trimesh(l, &r);
  ASSERT_EQ(t.n_faces(), 4u);
  double sum = 0;
  for (auto f : t.faces()) {
    EXPECT_GT(tri_area_z(t, f), 1e-9);
    sum += tri_area_z(t, f);
  }
  EXPECT_NEAR(sum, 3.0, 1e-12);
  // Pentagon with a vertex in the middle of an edge (T-vertex): no zero-area triangle.
  RawMesh p = make({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}}, {{0, 1, 2, 3, 4}});
  t = build_trimesh(p, &r);
  ASSERT_EQ(t.n_faces(), 3u);
  sum = 0;
  for (auto f : t.faces()) {
    EXPECT_GT(tri_area_z(t, f), 1e-9);
    sum += tri_area_z(t, f);
  }
  EXPECT_NEAR(sum, 2.0, 1e-12);
  expect_manifold(t, p);
}

TEST(Repair, QuadCubeAsPolyAndTriMesh) {
  RawMesh cube;
  for (int i = 0; i < 8; ++i) cube.points.push_back(Vec3d(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  cube.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  cube.source = "cube";
  RepairReport r;
  PolyMesh pm = build_polymesh(cube, &r);
  EXPECT_FALSE(r.changed());
  EXPECT_EQ(pm.n_faces(), 6u);
  EXPECT_EQ(boundary_edges(pm), 0);
  // Outward normals (input is consistently outward).
  for (auto f : pm.faces()) {
    Vec3d c(0, 0, 0);
    for (auto v : pm.fv_range(f)) c += pm.point(v) * 0.25;
    EXPECT_GT(OpenMesh::dot(pm.calc_face_normal(f), c - Vec3d(0.5, 0.5, 0.5)), 0.0);
  }
  TriMesh tm = build_trimesh(cube, &r);
  EXPECT_EQ(r.triangulated_polygons, 6);
  EXPECT_FALSE(r.changed());
  EXPECT_EQ(tm.n_faces(), 12u);
  EXPECT_EQ(boundary_edges(tm), 0);
  expect_manifold(tm, cube);
}

TEST(Repair, ToRawMeshSkipsDeletedElementsAndKeepsOrder) {
  RawMesh raw = make({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}}, {{0, 1, 2, 3}, {1, 4, 2}});
  PolyMesh m = build_polymesh(raw);
  m.delete_face(FaceHandle(1), true);  // vertex 4 becomes isolated and is deleted too
  RawMesh back = to_raw_mesh(m);
  ASSERT_EQ(back.points.size(), 4u);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(back.points[i], raw.points[i]);
  ASSERT_EQ(back.faces.size(), 1u);
  auto f = back.faces[0];
  std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
  EXPECT_EQ(f, (std::vector<int>{0, 1, 2, 3}));
  // Deleting a vertex in the middle renumbers the later ones.
  PolyMesh m2 = build_polymesh(raw);
  m2.delete_vertex(VertexHandle(0), true);
  RawMesh b2 = to_raw_mesh(m2);
  ASSERT_EQ(b2.points.size(), 3u);  // 1, 2, 4 (3 lost its only face)
  EXPECT_EQ(b2.points[0], raw.points[1]);
  EXPECT_EQ(b2.points[2], raw.points[4]);
  ASSERT_EQ(b2.faces.size(), 1u);
  f = b2.faces[0];
  std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
  EXPECT_EQ(f, (std::vector<int>{0, 2, 1}));
}

TEST(Repair, LoadFromFile) {
  test::TempDir dir;
  test::write_text(dir / "m.off", "OFF\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n9 9 9\n3 0 1 2\n3 0 2 3\n3 2 1 0\n");
  RepairReport r;
  TriMesh t = load_trimesh((dir / "m.off").string(), &r);
  EXPECT_EQ(t.n_faces(), 2u);
  EXPECT_EQ(r.duplicate_faces, 1);
  EXPECT_EQ(r.unused_vertices, 1);
  PolyMesh p = load_polymesh((dir / "m.off").string(), &r);
  EXPECT_EQ(p.n_vertices(), 4u);
  EXPECT_THROW(load_trimesh((dir / "none.off").string()), InputError);
  // A reference surface: no normal properties.
  EXPECT_FALSE(t.has_vertex_normals());
  EXPECT_FALSE(t.has_face_normals());
  EXPECT_TRUE(p.has_vertex_normals());
}

TEST(Repair, NormalsReleasedOnRequestWithTheSameMesh) {
  RawMesh cube;
  for (int i = 0; i < 8; ++i) cube.points.push_back(Vec3d(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  cube.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  const TriMesh with = build_trimesh(cube);
  RepairOptions o;
  o.normals = MeshNormals::kNone;
  const TriMesh without = build_trimesh(cube, nullptr, o);
  ASSERT_TRUE(with.has_vertex_normals() && with.has_face_normals());
  EXPECT_FALSE(without.has_vertex_normals());
  EXPECT_FALSE(without.has_face_normals());
  ASSERT_EQ(without.n_vertices(), 8u);
  ASSERT_EQ(without.n_edges(), 18u);  // 12 cube edges + 6 diagonals
  ASSERT_EQ(without.n_faces(), 12u);
  for (auto h : with.halfedges()) {
    EXPECT_EQ(without.to_vertex_handle(h), with.to_vertex_handle(h));
    EXPECT_EQ(without.next_halfedge_handle(h), with.next_halfedge_handle(h));
  }
  EXPECT_NEAR(with.normal(FaceHandle(0)).norm(), 1.0, 1e-12);
}

/// Seeded random soups on a small integer grid: many coincident points, shared and non-manifold
/// edges, fans, inconsistent orientations. The repair must never fail and always be manifold.
TEST(Repair, RandomSoupsAlwaysBecomeManifold) {
  int nonmanifold_seen = 0;
  for (uint32_t seed = 0; seed < 400; ++seed) {
    std::mt19937 rng(seed);
    RawMesh raw;
    raw.source = "soup";
    const int nv = 5 + static_cast<int>(rng() % 10);
    for (int i = 0; i < nv; ++i)
      raw.points.push_back(Vec3d(static_cast<double>(rng() % 3), static_cast<double>(rng() % 3),
                                 static_cast<double>(rng() % 3)));
    const int nf = 3 + static_cast<int>(rng() % 30);
    for (int i = 0; i < nf; ++i) {
      const int n = 3 + static_cast<int>(rng() % 3 == 0 ? rng() % 3 : 0);
      std::vector<int> f;
      for (int k = 0; k < n; ++k) f.push_back(static_cast<int>(rng() % static_cast<uint32_t>(nv)));
      raw.faces.push_back(f);
      raw.face_lines.push_back(i + 1);
    }
    RepairReport rp, rt;
    try {
      PolyMesh pm = build_polymesh(raw, &rp);
      EXPECT_EQ(rp.isolated_faces, 0) << seed;
      EXPECT_EQ(static_cast<int>(pm.n_faces()) + rp.degenerate_faces + rp.duplicate_faces, nf) << seed;
      EXPECT_EQ(rp.vertices, static_cast<int>(pm.n_vertices()));
      expect_manifold(pm, raw);
      nonmanifold_seen += rp.nonmanifold_edges_split > 0 || rp.nonmanifold_vertices_split > 0;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("no usable faces")) << seed;
      continue;
    }
    TriMesh tm = build_trimesh(raw, &rt);
    EXPECT_EQ(rt.isolated_faces, 0) << seed;
    expect_manifold(tm, raw);
  }
  EXPECT_GT(nonmanifold_seen, 100);  // the soups do exercise the splitting
}

}  // namespace
}  // namespace qc
