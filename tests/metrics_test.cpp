// Tests for the quality report (core/metrics.h) on hand-made meshes with hand-computed answers.
#include "core/metrics.h"
#include "remesh/quality_json.h"

#include "core/errors.h"
#include "support/fixtures.h"

#include <algorithm>
#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace {

using qc::QualityOptions;
using qc::QualityReport;
using qc::RawMesh;
using qc::Vec3d;
using qc::test::icosphere;
using qc::test::quad_cube;
using qc::test::quad_grid;
using qc::test::quad_torus;
using qc::test::raw_mesh;
using qc::test::to_trimesh;

RawMesh append(RawMesh a, const RawMesh& b) {
  const int off = static_cast<int>(a.points.size());
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  for (auto f : b.faces) {
    for (int& v : f) v += off;
    a.faces.push_back(f);
  }
  a.face_lines.assign(a.faces.size(), 0);
  return a;
}

TEST(Metrics, UnitCubeOfQuads) {
  QualityReport r = qc::compute_quality(quad_cube(Vec3d(0, 0, 0), 1.0));
  EXPECT_EQ(r.vertices, 8);
  EXPECT_EQ(r.faces, 6);
  EXPECT_EQ(r.quads, 6);
  EXPECT_DOUBLE_EQ(r.quad_pct, 100.0);
  EXPECT_EQ(r.triangles, 0);
  EXPECT_EQ(r.ngons, 0);
  EXPECT_NEAR(r.angle_dev_deg, 0.0, 1e-12);
  EXPECT_NEAR(r.planarity_deg, 0.0, 1e-12);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.boundary_loops, 0);
  EXPECT_EQ(r.genus, 0.0);
  EXPECT_EQ(r.nonmanifold_edges, 0);
  EXPECT_EQ(r.degenerate_faces, 0);
  EXPECT_EQ(r.edges, 12);
  EXPECT_NEAR(r.edge_length_cv, 0.0, 1e-12);
  EXPECT_NEAR(r.scaled_jacobian_min, 1.0, 1e-12);
  EXPECT_NEAR(r.scaled_jacobian_mean, 1.0, 1e-12);
  // 8 interior vertices of valence 3 with 90 degree corners: irregular, not T-vertices
  EXPECT_EQ(r.interior_vertices, 8);
  EXPECT_EQ(r.t_vertices, 0);
  EXPECT_EQ(r.irregular_vertices, 8);
  EXPECT_DOUBLE_EQ(r.irregular_pct, 100.0);
  EXPECT_FALSE(r.has_reference);
}

TEST(Metrics, ParallelogramSixtyDegrees) {
  // corners 60, 120, 60, 120 degrees: |angle - 90| = 30 at every corner; planar; scaled Jacobian
  // = sin(60) at the 60 and 120 degree corners alike
  const double h = std::sqrt(3.0) / 2.0;
  QualityReport r = qc::compute_quality(raw_mesh({{0, 0, 0}, {1, 0, 0}, {1.5, h, 0}, {0.5, h, 0}}, {{0, 1, 2, 3}}));
  EXPECT_NEAR(r.angle_dev_deg, 30.0, 1e-9);
  EXPECT_NEAR(r.planarity_deg, 0.0, 1e-9);
  EXPECT_NEAR(r.scaled_jacobian_min, h, 1e-12);
  EXPECT_NEAR(r.scaled_jacobian_mean, h, 1e-12);
  EXPECT_EQ(r.boundary_loops, 1);
  EXPECT_EQ(r.genus, 0.0);  // V - E + F = 4 - 4 + 1 = 1, b = 1
  EXPECT_EQ(r.interior_vertices, 0);
  EXPECT_NEAR(r.edge_length_cv, 0.0, 1e-12);  // rhombus: all edges of length 1
}

TEST(Metrics, RectangleEdgeLengthCv) {
  // edges 2, 1, 2, 1: mean 1.5, population standard deviation 0.5
  QualityReport r = qc::compute_quality(raw_mesh({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}}, {{0, 1, 2, 3}}));
  EXPECT_NEAR(r.edge_length_cv, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.angle_dev_deg, 0.0, 1e-12);
  EXPECT_NEAR(r.scaled_jacobian_min, 1.0, 1e-12);
}

TEST(Metrics, NonPlanarQuad) {
  // (0,0,0) (1,0,0) (1,1,h) (0,1,0): corners 90, 90, acos(h^2/(1+h^2)), 90 (hand computation:
  // at (1,1,h) the edges are (0,-1,-h) and (-1,0,-h)). h = 1: 60 degrees, so planarity
  // 360 - 330 = 30 and angle deviation (0 + 0 + 30 + 0) / 4 = 7.5.
  QualityReport r = qc::compute_quality(raw_mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 1}, {0, 1, 0}}, {{0, 1, 2, 3}}));
  EXPECT_NEAR(r.planarity_deg, 30.0, 1e-9);
  EXPECT_NEAR(r.angle_dev_deg, 7.5, 1e-9);
  // h = 0.5: acos(0.25 / 1.25) = acos(0.2) = 78.463 degrees
  QualityReport r2 = qc::compute_quality(raw_mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 1, 0}}, {{0, 1, 2, 3}}));
  const double a = std::acos(0.2) * 180.0 / M_PI;
  EXPECT_NEAR(r2.planarity_deg, 90.0 - a, 1e-9);
  EXPECT_NEAR(r2.angle_dev_deg, (90.0 - a) / 4.0, 1e-9);
  EXPECT_GT(r2.scaled_jacobian_min, 0.0);
  EXPECT_LT(r2.scaled_jacobian_min, 1.0);
}

TEST(Metrics, MeanOverSeveralQuads) {
  // a unit square and the 60-degree rhombus side by side (disjoint): angle deviation averaged over
  // the 8 corners = (0 * 4 + 30 * 4) / 8 = 15; scaled Jacobian mean = (1 + sin 60) / 2
  const double h = std::sqrt(3.0) / 2.0;
  RawMesh m = raw_mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {6.5, h, 0}, {5.5, h, 0}},
                       {{0, 1, 2, 3}, {4, 5, 6, 7}});
  QualityReport r = qc::compute_quality(m);
  EXPECT_NEAR(r.angle_dev_deg, 15.0, 1e-9);
  EXPECT_NEAR(r.scaled_jacobian_mean, (1.0 + h) / 2.0, 1e-12);
  EXPECT_NEAR(r.scaled_jacobian_min, h, 1e-12);
  EXPECT_EQ(r.components, 2);
  EXPECT_EQ(r.boundary_loops, 2);
}

TEST(Metrics, NonConvexQuadHasNegativeJacobian) {
  // dart (0,0) (2,0) (0.5,0.5) (0,2): the reflex corner at (0.5,0.5) gives a negative Jacobian
  QualityReport r = qc::compute_quality(raw_mesh({{0, 0, 0}, {2, 0, 0}, {0.5, 0.5, 0}, {0, 2, 0}}, {{0, 1, 2, 3}}));
  EXPECT_LT(r.scaled_jacobian_min, 0.0);
  EXPECT_GE(r.scaled_jacobian_min, -1.0);
}

/// 4 x 4 grid where cells (1,1) and (1,2) are merged into one hexagon: the vertices (1,2) and (2,2)
/// (midpoints of its long sides) are interior, of valence 3, with a 180-degree corner.
RawMesh t_vertex_grid(double x_of_22) {
  RawMesh g = quad_grid(4, 1.0, {{1, 1}, {1, 2}});
  auto id = [](int i, int j) { return j * 5 + i; };
  g.faces.push_back({id(1, 1), id(2, 1), id(2, 2), id(2, 3), id(1, 3), id(1, 2)});
  g.face_lines.assign(g.faces.size(), 0);
  g.points[id(2, 2)][0] = x_of_22;
  return g;
}

TEST(Metrics, TVertices) {
  QualityReport r = qc::compute_quality(t_vertex_grid(2.0));
  EXPECT_EQ(r.faces, 15);
  EXPECT_EQ(r.quads, 14);
  EXPECT_EQ(r.ngons, 1);
  EXPECT_EQ(r.interior_vertices, 9);
  EXPECT_EQ(r.t_vertices, 2);
  EXPECT_EQ(r.irregular_vertices, 0);  // the other 7 interior vertices have valence 4
  EXPECT_DOUBLE_EQ(r.irregular_pct, 0.0);
  EXPECT_EQ(r.boundary_loops, 1);
  EXPECT_EQ(r.genus, 0.0);
  // the hexagon is a quad with two T-vertices on its sides: a T-quad
  EXPECT_EQ(r.t_quads, 1);
  EXPECT_DOUBLE_EQ(r.quad_pct_with_t, 100.0);
  EXPECT_NEAR(r.quad_pct, 100.0 * 14 / 15, 1e-12);
  // moved by 0.1: the corner is 180 - 2 atan(0.1) = 168.6 > 160, still a T-vertex
  EXPECT_EQ(qc::compute_quality(t_vertex_grid(2.1)).t_vertices, 2);
  // moved by 0.5: 180 - 2 atan(0.5) = 126.9 degrees: an ordinary irregular valence-3 vertex
  QualityReport r3 = qc::compute_quality(t_vertex_grid(2.5));
  EXPECT_EQ(r3.t_vertices, 1);
  EXPECT_EQ(r3.irregular_vertices, 1);
  EXPECT_EQ(r3.t_quads, 0);  // five real corners: a pentagon, not a T-quad
  EXPECT_NEAR(r3.quad_pct_with_t, 100.0 * 14 / 15, 1e-12);
  EXPECT_NEAR(r3.irregular_pct, 100.0 / 8.0, 1e-12);
  // the threshold is an option
  QualityOptions o;
  o.t_vertex_angle_deg = 120.0;
  EXPECT_EQ(qc::compute_quality(t_vertex_grid(2.5), o).t_vertices, 2);
  // per-vertex classes (used by `quadcage render`) agree with the counts
  EXPECT_TRUE(r3.vertex_class.empty());
  QualityOptions c;
  c.vertex_classes = true;
  QualityReport r4 = qc::compute_quality(t_vertex_grid(2.5), c);
  ASSERT_EQ(r4.vertex_class.size(), static_cast<size_t>(r4.vertices));
  EXPECT_EQ(std::count(r4.vertex_class.begin(), r4.vertex_class.end(), qc::kVertexT), r4.t_vertices);
  EXPECT_EQ(std::count(r4.vertex_class.begin(), r4.vertex_class.end(), qc::kVertexIrregular), r4.irregular_vertices);
}

TEST(Metrics, TVertexOnACurvedSurfaceIsMeasuredInTheTangentPlane) {
  // The T-vertex grid rolled onto a cylinder of radius 1.5 about the x axis: the side of the
  // hexagon through the T-vertex (2,2) runs around the cylinder and bends by 1/1.5 rad = 38° in
  // 3D (a 3D corner of 142°), but it is straight on the surface: the corner in the tangent plane
  // is 180°, so (2,2) is still a T-vertex and the hexagon a T-quad.
  RawMesh g = t_vertex_grid(2.0);
  const double R = 1.5;
  for (auto& p : g.points) {
    const double y = p[1];
    p = Vec3d(p[0], R * std::sin(y / R), R * std::cos(y / R));
  }
  const QualityReport r = qc::compute_quality(g);
  EXPECT_EQ(r.t_vertices, 2);
  EXPECT_EQ(r.t_quads, 1);
  EXPECT_DOUBLE_EQ(r.quad_pct_with_t, 100.0);
  // Bent within the surface (moved by 0.5 along x, as above) it is an irregular vertex again.
  RawMesh h = t_vertex_grid(2.5);
  for (auto& p : h.points) {
    const double y = p[1];
    p = Vec3d(p[0], R * std::sin(y / R), R * std::cos(y / R));
  }
  EXPECT_EQ(qc::compute_quality(h).t_quads, 0);
}

TEST(Metrics, TorusGenusOne) {
  QualityReport r = qc::compute_quality(quad_torus(12, 8));
  EXPECT_EQ(r.genus, 1.0);
  EXPECT_EQ(r.boundary_loops, 0);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.irregular_vertices, 0);
  EXPECT_EQ(r.interior_vertices, 96);
  ASSERT_EQ(r.genus_per_component.size(), 1u);
}

TEST(Metrics, HolesAndLoops) {
  // closed cube without one face: a single boundary loop, genus 0
  RawMesh open_cube = quad_cube(Vec3d(0, 0, 0), 1.0);
  open_cube.faces.pop_back();
  open_cube.face_lines.pop_back();
  QualityReport r = qc::compute_quality(open_cube);
  EXPECT_EQ(r.boundary_loops, 1);
  EXPECT_EQ(r.genus, 0.0);
  EXPECT_EQ(r.boundary_edges, 4);
  EXPECT_EQ(r.interior_vertices, 4);
  // 3 x 3 grid with the centre cell removed: an annulus, outer loop + hole = 2 loops, genus 0
  QualityReport a = qc::compute_quality(quad_grid(3, 1.0, {{1, 1}}));
  EXPECT_EQ(a.boundary_loops, 2);
  EXPECT_EQ(a.genus, 0.0);
  EXPECT_EQ(a.components, 1);
  EXPECT_EQ(a.interior_vertices, 0);
  // a plain grid: one loop, and its interior vertices are regular
  QualityReport g = qc::compute_quality(quad_grid(4));
  EXPECT_EQ(g.boundary_loops, 1);
  EXPECT_EQ(g.interior_vertices, 9);
  EXPECT_EQ(g.irregular_vertices, 0);
}

TEST(Metrics, TwoComponents) {
  QualityReport r = qc::compute_quality(append(quad_cube(Vec3d(0, 0, 0), 1.0), quad_cube(Vec3d(3, 0, 0), 1.0)));
  EXPECT_EQ(r.components, 2);
  EXPECT_EQ(r.genus, 0.0);
  EXPECT_EQ(r.genus_per_component, (std::vector<double>{0.0, 0.0}));
  // cube + torus: genus list sorted decreasing, sum 1
  QualityReport t = qc::compute_quality(append(quad_cube(Vec3d(0, 0, 0), 1.0), quad_torus(8, 6)));
  EXPECT_EQ(t.components, 2);
  EXPECT_EQ(t.genus, 1.0);
  EXPECT_EQ(t.genus_per_component, (std::vector<double>{1.0, 0.0}));
  auto j = qc::to_json(t);
  EXPECT_EQ(j["genus_per_component"], nlohmann::json::parse("[1, 0]"));
  EXPECT_EQ(j["components"], 2);
}

TEST(Metrics, NonManifoldAndDegenerate) {
  // three quads sharing the edge (0,1) (a "book"): one non-manifold edge; the boundary edges
  // form one connected graph through vertices 0 and 1, hence one loop.
  RawMesh book = raw_mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 0, 1}, {0, 0, 1}, {1, -1, 0}, {0, -1, 0}},
                          {{0, 1, 2, 3}, {1, 0, 5, 4}, {0, 1, 6, 7}});
  QualityReport r = qc::compute_quality(book);
  EXPECT_EQ(r.nonmanifold_edges, 1);
  EXPECT_EQ(r.boundary_loops, 1);
  EXPECT_EQ(r.edges, 10);
  EXPECT_EQ(r.components, 1);
  // V - E + F = 8 - 10 + 3 = 1, b = 1: genus (2 - 1 - 1) / 2 = 0
  EXPECT_EQ(r.genus, 0.0);
  // repeated index (counted, kept as triangle 0,1,2) and a zero-area triangle (counted, kept)
  // plus a duplicate of face {0,1,2} in another rotation (duplicates are not degenerate)
  RawMesh d = raw_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}}, {{0, 1, 1, 2}, {0, 1, 3}, {0, 1, 2}, {2, 0, 1}});
  QualityReport rd = qc::compute_quality(d);
  EXPECT_EQ(rd.degenerate_faces, 2);
  EXPECT_EQ(rd.duplicate_faces, 1);  // sorted index lists: {0,1,2} twice; {0,1,1,2} differs
  EXPECT_EQ(rd.quads, 1);
  // a face with fewer than 3 distinct indices is degenerate and contributes no edges
  QualityReport rl = qc::compute_quality(raw_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 0, 1}}));
  EXPECT_EQ(rl.degenerate_faces, 1);
  EXPECT_EQ(rl.edges, 3);
  EXPECT_EQ(rl.faces, 2);
}

TEST(Metrics, FractionalGenusForPinchedVertex) {
  // two closed tetrahedra sharing one vertex: V = 7, E = 12, F = 8, chi = 3, one component:
  // genus (2 - 3) / 2 = -0.5 (mesh_stats.py's definition; meaningless for non-manifold input)
  RawMesh m = raw_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}},
                       {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 4, 5}, {0, 6, 4}, {0, 5, 6}, {4, 6, 5}});
  QualityReport r = qc::compute_quality(m);
  EXPECT_EQ(r.components, 1);
  EXPECT_DOUBLE_EQ(r.genus, -0.5);
  EXPECT_EQ(qc::to_json(r)["genus"].get<double>(), -0.5);
}

TEST(Metrics, UnreferencedVerticesAndEmpty) {
  RawMesh m = quad_cube(Vec3d(0, 0, 0), 1.0);
  m.points.push_back(Vec3d(10, 10, 10));
  QualityReport r = qc::compute_quality(m);
  EXPECT_EQ(r.vertices, 9);  // declared count, as MANIFEST
  EXPECT_EQ(r.unreferenced_vertices, 1);
  EXPECT_EQ(r.components, 1);  // components count referenced vertices only
  QualityReport e = qc::compute_quality(RawMesh{});
  EXPECT_EQ(e.faces, 0);
  EXPECT_EQ(e.components, 0);
  EXPECT_TRUE(std::isnan(e.angle_dev_deg));
  EXPECT_TRUE(qc::to_json(e)["angle_dev_deg"].is_null());
}

TEST(Metrics, OutOfRangeIndexIsInputError) {
  RawMesh m = raw_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 3}});
  m.face_lines = {7};
  m.source = "bad.obj";
  try {
    qc::compute_quality(m);
    FAIL() << "expected InputError";
  } catch (const qc::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.obj:7:"), std::string::npos) << e.what();
  }
}

TEST(Sampling, CountsAreaProportionalDeterministic) {
  std::vector<std::array<Vec3d, 3>> tris = {{Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(0, 2, 0)},   // area 1
                                            {Vec3d(0, 0, 1), Vec3d(3, 0, 1), Vec3d(0, 2, 1)},   // area 3
                                            {Vec3d(0, 0, 2), Vec3d(1, 0, 2), Vec3d(2, 0, 2)}};  // area 0
  auto s = qc::sample_triangles(tris, 100, 9);
  ASSERT_EQ(s.size(), 100u);
  int on0 = 0, on1 = 0;
  for (const auto& p : s) {
    if (p[2] < 0.5) {
      ++on0;
      EXPECT_GE(p[0], -1e-15);
      EXPECT_GE(p[1], -1e-15);
      EXPECT_LE(p[0] + p[1] / 2.0, 1.0 + 1e-12);  // inside triangle 0
    } else {
      EXPECT_NEAR(p[2], 1.0, 1e-15);
      EXPECT_LE(p[0] / 3.0 + p[1] / 2.0, 1.0 + 1e-12);
      ++on1;
    }
  }
  EXPECT_EQ(on0, 25);
  EXPECT_EQ(on1, 75);
  EXPECT_EQ(qc::sample_triangles(tris, 100, 9), s);
  EXPECT_NE(qc::sample_triangles(tris, 100, 10), s);
  // uniform density: the mean of many samples on a triangle is its centroid
  auto many = qc::sample_triangles({tris[0]}, 20000, 3);
  Vec3d mean(0, 0, 0);
  for (const auto& p : many) mean += p;
  mean /= static_cast<double>(many.size());
  EXPECT_LT((mean - Vec3d(1.0 / 3.0, 2.0 / 3.0, 0)).norm(), 2e-3);
  EXPECT_TRUE(qc::sample_triangles(tris, 0, 1).empty());
}

TEST(Reference, MeshVersusItselfIsZero) {
  RawMesh s = icosphere(2);
  qc::TriMesh t = to_trimesh(s);
  qc::SurfaceIndex idx(t);
  QualityOptions o;
  o.samples = 20000;
  QualityReport r = qc::compute_quality(s, idx, o);
  EXPECT_TRUE(r.has_reference);
  EXPECT_LT(r.hausdorff_pct, 1e-12);
  EXPECT_LT(r.rms_pct, 1e-12);
  EXPECT_EQ(r.flipped_pct, 0.0);
  EXPECT_EQ(r.samples_mesh, 20000 + 162);
  EXPECT_EQ(r.samples_reference, 20000 + 162);
  // a quad grid against its own triangulation: the same surface
  RawMesh g = quad_grid(5);
  qc::TriMesh gt = to_trimesh(g);
  qc::SurfaceIndex gi(gt);
  QualityReport rg = qc::compute_quality(g, gi, o);
  EXPECT_LT(rg.hausdorff_pct, 1e-12);
  EXPECT_EQ(rg.flipped_pct, 0.0);
}

TEST(Reference, SphereVersusScaledSphere) {
  // mesh = the icosphere scaled by 1.1, reference = the icosphere. Both are convex polyhedra with
  // the same face normals; for a face at plane distance (1 - s) from the origin, every point
  // 1.1 q (q on the reference) lies at distance in [0.1 (1 - s), 0.1] from the reference, and
  // every reference point q is within 0.1 |q| <= 0.1 of 1.1 q. So both one-sided distances (max
  // and RMS) lie in [0.1 (1 - s_max), 0.1], s_max = 1 - min plane distance (the largest sagitta).
  RawMesh ref = icosphere(3), mesh = icosphere(3, 1.1);
  double min_plane = 1.0;
  for (const auto& f : ref.faces) {
    const Vec3d& a = ref.points[f[0]];
    Vec3d n = OpenMesh::cross(ref.points[f[1]] - a, ref.points[f[2]] - a).normalized();
    min_plane = std::min(min_plane, std::abs(OpenMesh::dot(n, a)));
  }
  const double s_max = 1.0 - min_plane;
  ASSERT_LT(s_max, 0.01);
  qc::TriMesh t = to_trimesh(ref);
  qc::SurfaceIndex idx(t);
  const double diag = (idx.bbox_max() - idx.bbox_min()).norm();
  QualityOptions o;
  o.samples = 30000;
  QualityReport r = qc::compute_quality(mesh, idx, o);
  const double lo = 100.0 * 0.1 * (1.0 - s_max) / diag, hi = 100.0 * 0.1 / diag + 1e-12;
  EXPECT_GE(r.hausdorff_pct, lo);
  EXPECT_LE(r.hausdorff_pct, hi);
  EXPECT_GE(r.rms_pct, lo);
  EXPECT_LE(r.rms_pct, hi);
  EXPECT_GE(r.hausdorff_to_ref_pct, lo);
  EXPECT_GE(r.hausdorff_from_ref_pct, lo);
  EXPECT_NEAR(r.hausdorff_pct, 100 * 0.1 / (2 * std::sqrt(3.0)), 0.1);  // diag is about 2 sqrt 3
  EXPECT_EQ(r.flipped_pct, 0.0);
}

TEST(Reference, ReportsWhereTheLargestDistanceIs) {
  // The icosphere with one vertex pulled out to radius 1.5: the mesh point farthest from the
  // reference is that vertex, and the reference point farthest from the mesh lies on the
  // reference (radius 1).
  RawMesh ref = icosphere(2), mesh = icosphere(2);
  mesh.points[0] *= 1.5;
  qc::TriMesh t = to_trimesh(ref);
  qc::SurfaceIndex idx(t);
  QualityOptions o;
  o.samples = 20000;
  const QualityReport r = qc::compute_quality(mesh, idx, o);
  EXPECT_NEAR((r.hausdorff_to_ref_at - mesh.points[0]).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.hausdorff_to_ref_pct * r.reference_bbox_diagonal / 100.0, 0.5, 1e-9);
  EXPECT_LE(r.hausdorff_from_ref_at.norm(), 1.0 + 1e-9);
  EXPECT_GT(r.hausdorff_from_ref_at.norm(), 0.9);
  const auto j = qc::to_json(r);
  ASSERT_TRUE(j.contains("hausdorff_to_ref_at"));
  EXPECT_DOUBLE_EQ(j["hausdorff_to_ref_at"][0].get<double>(), r.hausdorff_to_ref_at[0]);
}

TEST(Reference, FlippedFaces) {
  RawMesh s = icosphere(2);
  qc::TriMesh t = to_trimesh(s);
  qc::SurfaceIndex idx(t);
  QualityOptions o;
  o.samples = 2000;
  RawMesh flipped = s;
  for (auto& f : flipped.faces) std::reverse(f.begin(), f.end());
  EXPECT_EQ(qc::compute_quality(flipped, idx, o).flipped_pct, 100.0);
  RawMesh half = s;
  for (size_t i = 0; i < half.faces.size(); i += 2) std::reverse(half.faces[i].begin(), half.faces[i].end());
  const QualityReport h = qc::compute_quality(half, idx, o);
  EXPECT_NEAR(h.flipped_pct, 50.0, 1e-12);  // 320 faces, 160 reversed
  // The first ten flipped faces are located (faces 0, 2, ..., 18).
  ASSERT_EQ(h.flipped_faces_at.size(), 10u);
  Vec3d c18(0, 0, 0);
  for (int v : half.faces[18]) c18 += half.points[v] / 3.0;
  EXPECT_NEAR((h.flipped_faces_at[9] - c18).norm(), 0.0, 1e-12);
  EXPECT_EQ(qc::to_json(h)["flipped_faces_at"].size(), 10u);
  EXPECT_NE(qc::format_table(h).find("(first at "), std::string::npos);
  EXPECT_TRUE(qc::compute_quality(s, idx, o).flipped_faces_at.empty());
}

TEST(Reference, ThreadCountDoesNotChangeResults) {
  RawMesh ref = icosphere(3), mesh = icosphere(2, 1.05);
  qc::TriMesh t = to_trimesh(ref);
  qc::SurfaceIndex idx(t);
  QualityOptions o1, o2;
  o1.samples = o2.samples = 50000;
  o1.threads = 1;
  o2.threads = 3;
  QualityReport a = qc::compute_quality(mesh, idx, o1), b = qc::compute_quality(mesh, idx, o2);
  EXPECT_EQ(a.hausdorff_pct, b.hausdorff_pct);
  EXPECT_EQ(a.rms_pct, b.rms_pct);
  EXPECT_EQ(qc::to_json(a).dump(), qc::to_json(b).dump());
}

TEST(Report, JsonHasExactlyTheIssueKeys) {
  const std::vector<std::string> keys = {
      "vertices", "faces", "quads", "quad_pct", "triangles", "ngons", "angle_dev_deg", "planarity_deg",
      "t_vertices", "irregular_vertices", "irregular_pct", "boundary_loops", "components", "genus",
      "nonmanifold_edges", "degenerate_faces", "edge_length_cv", "scaled_jacobian_min", "scaled_jacobian_mean"};
  auto j = qc::to_json(qc::compute_quality(quad_cube(Vec3d(0, 0, 0), 1.0)));
  for (const auto& k : keys) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_FALSE(j.contains("hausdorff_pct"));
  EXPECT_EQ(j["quads"], 6);
  EXPECT_EQ(j["angle_dev_deg"].get<double>(), 0.0);
  std::string table = qc::format_table(qc::compute_quality(quad_cube(Vec3d(0, 0, 0), 1.0)));
  // aligned: every value starts in the same column
  size_t col = std::string::npos;
  std::istringstream in(table);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    size_t key_end = line.find(' ');
    size_t value = line.find_first_not_of(' ', key_end);
    if (col == std::string::npos) col = value;
    EXPECT_EQ(value, col) << line;
    ++lines;
  }
  EXPECT_EQ(lines, 18);
  EXPECT_NE(table.find("genus"), std::string::npos);
}

}  // namespace
