// Tests of the analytic test shapes (testing/shapes.h): topology, irregularity, triangle quality,
// analytic normals vs mesh geometry, determinism.
#include "testing/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace {

using qc::AnalyticShape;
using qc::TriMesh;
using qc::Vec3d;

int euler(const TriMesh& m) {
  return static_cast<int>(m.n_vertices()) - static_cast<int>(m.n_edges()) + static_cast<int>(m.n_faces());
}
int boundary_loops(const TriMesh& m) {
  std::set<int> seen;
  int loops = 0;
  for (auto h : m.halfedges()) {
    if (!m.is_boundary(h) || seen.count(h.idx())) continue;
    ++loops;
    auto x = h;
    do {
      seen.insert(x.idx());
      x = m.next_halfedge_handle(x);
    } while (x != h);
  }
  return loops;
}
/// Smallest angle of any triangle, degrees.
double min_angle_deg(const TriMesh& m) {
  double mn = 180;
  for (auto f : m.faces()) {
    Vec3d p[3];
    int i = 0;
    for (auto v : m.fv_range(f)) p[i++] = m.point(v);
    for (int k = 0; k < 3; ++k) {
      Vec3d a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      mn = std::min(mn, std::atan2(OpenMesh::cross(a, b).norm(), OpenMesh::dot(a, b)) * 180 / M_PI);
    }
  }
  return mn;
}
/// Mean angle between analytic normals and mesh (area-weighted) vertex normals, degrees; also
/// checks orientation (all dots positive).
double mean_normal_error_deg(const AnalyticShape& s, double* min_dot) {
  TriMesh m = s.mesh;
  m.update_face_normals();
  m.update_vertex_normals();
  double sum = 0;
  *min_dot = 1;
  for (auto v : m.vertices()) {
    double d = OpenMesh::dot(m.normal(v), s.normal[v.idx()]);
    *min_dot = std::min(*min_dot, d);
    sum += std::acos(std::clamp(d, -1.0, 1.0)) * 180 / M_PI;
  }
  return sum / m.n_vertices();
}
void check_frames(const AnalyticShape& s) {
  ASSERT_EQ(s.dir_min.size(), s.mesh.n_vertices());
  for (size_t i = 0; i < s.dir_min.size(); ++i) {
    EXPECT_NEAR(s.dir_min[i].norm(), 1.0, 1e-9);
    EXPECT_NEAR(OpenMesh::dot(s.dir_min[i], s.normal[i]), 0.0, 1e-9);
    EXPECT_NEAR(OpenMesh::dot(s.dir_max[i], s.dir_min[i]), 0.0, 1e-9);
    EXPECT_LE(s.k_min[i], s.k_max[i] + 1e-12);
  }
}
/// Fraction of vertices whose valence is 6 (a grid-aligned triangulation would be ~100%).
double valence6_fraction(const TriMesh& m) {
  int c = 0, n = 0;
  for (auto v : m.vertices()) {
    if (m.is_boundary(v)) continue;
    ++n;
    c += m.valence(v) == 6 ? 1 : 0;
  }
  return n ? double(c) / n : 0;
}

TEST(Shapes, TorusIsClosedGenusOneIrregularWellShaped) {
  AnalyticShape s = qc::make_torus(3.0, 1.0, {3000, 7, 0.0});
  EXPECT_EQ(euler(s.mesh), 0);
  EXPECT_EQ(boundary_loops(s.mesh), 0);
  EXPECT_GT(s.mesh.n_vertices(), 2700u);
  EXPECT_LE(s.mesh.n_vertices(), 3000u);
  EXPECT_GT(min_angle_deg(s.mesh), 12.0);
  EXPECT_LT(valence6_fraction(s.mesh), 0.6);
  double md = 0;
  EXPECT_LT(mean_normal_error_deg(s, &md), 2.0);
  EXPECT_GT(md, 0.9);
  check_frames(s);
  for (size_t i = 0; i < s.k_max.size(); ++i) EXPECT_NEAR(s.k_max[i], 1.0, 1e-12);
}

TEST(Shapes, CylinderHasTwoBoundaryLoops) {
  AnalyticShape s = qc::make_cylinder(1.0, 3.0, {1500, 3, 0.0});
  EXPECT_EQ(euler(s.mesh), 0);
  EXPECT_EQ(boundary_loops(s.mesh), 2);
  EXPECT_GT(min_angle_deg(s.mesh), 10.0);
  double md = 0;
  EXPECT_LT(mean_normal_error_deg(s, &md), 2.0);
  EXPECT_GT(md, 0.9);
  check_frames(s);
}

TEST(Shapes, RevolutionSurfaceHasTwoBoundaryLoops) {
  AnalyticShape s = qc::make_revolution_surface({2000, 5, 0.0});
  EXPECT_EQ(euler(s.mesh), 0);
  EXPECT_EQ(boundary_loops(s.mesh), 2);
  EXPECT_GT(min_angle_deg(s.mesh), 10.0);
  double md = 0;
  EXPECT_LT(mean_normal_error_deg(s, &md), 2.0);
  EXPECT_GT(md, 0.9);
  check_frames(s);
}

TEST(Shapes, EllipsoidIsClosedSphereTopology) {
  AnalyticShape s = qc::make_ellipsoid(2.0, 1.5, 1.0, {2000, 11, 0.0});
  EXPECT_EQ(euler(s.mesh), 2);
  EXPECT_EQ(boundary_loops(s.mesh), 0);
  EXPECT_GT(min_angle_deg(s.mesh), 8.0);
  double md = 0;
  EXPECT_LT(mean_normal_error_deg(s, &md), 2.0);
  EXPECT_GT(md, 0.9);
  check_frames(s);
  // Points lie on the ellipsoid.
  for (auto v : s.mesh.vertices()) {
    Vec3d p = s.mesh.point(v);
    EXPECT_NEAR(p[0] * p[0] / 4 + p[1] * p[1] / 2.25 + p[2] * p[2], 1.0, 1e-9);
  }
}

TEST(Shapes, BoxSharpAndRounded) {
  for (double radius : {0.0, 0.3}) {
    TriMesh m = qc::make_rounded_box(1.0, 0.8, 0.6, radius, {2000, 2, 0.0});
    EXPECT_EQ(euler(m), 2) << radius;
    EXPECT_EQ(boundary_loops(m), 0) << radius;
    EXPECT_GT(min_angle_deg(m), 8.0) << radius;
    // All points on the (rounded) box surface: distance to the inner box equals the radius.
    for (auto v : m.vertices()) {
      Vec3d p = m.point(v);
      Vec3d in(1.0 - radius, 0.8 - radius, 0.6 - radius);
      Vec3d q(std::max(std::abs(p[0]) - in[0], 0.0), std::max(std::abs(p[1]) - in[1], 0.0),
              std::max(std::abs(p[2]) - in[2], 0.0));
      if (radius > 0) EXPECT_NEAR(q.norm(), radius, 1e-9);
      else EXPECT_NEAR(std::max({std::abs(p[0]) - 1.0, std::abs(p[1]) - 0.8, std::abs(p[2]) - 0.6}), 0.0, 1e-12);
    }
  }
}

TEST(Shapes, DeterministicAndSeedDependent) {
  auto a = qc::make_torus(2.0, 0.7, {800, 5, 0.0});
  auto b = qc::make_torus(2.0, 0.7, {800, 5, 0.0});
  auto c = qc::make_torus(2.0, 0.7, {800, 6, 0.0});
  ASSERT_EQ(a.mesh.n_vertices(), b.mesh.n_vertices());
  ASSERT_EQ(a.mesh.n_faces(), b.mesh.n_faces());
  for (auto v : a.mesh.vertices()) EXPECT_EQ(a.mesh.point(v), b.mesh.point(v));
  EXPECT_NE(a.mesh.point(qc::VertexHandle(0)), c.mesh.point(qc::VertexHandle(0)));
}

TEST(Shapes, NormalNoiseDisplacesAlongNormal) {
  auto clean = qc::make_torus(3.0, 1.0, {1000, 9, 0.0});
  auto noisy = qc::make_torus(3.0, 1.0, {1000, 9, 0.002});
  ASSERT_EQ(clean.mesh.n_vertices(), noisy.mesh.n_vertices());
  const double diag = 2 * std::sqrt(4.0 * 4.0 + 4.0 * 4.0 + 1.0);
  double sum2 = 0;
  for (auto v : clean.mesh.vertices()) {
    Vec3d d = noisy.mesh.point(v) - clean.mesh.point(v);
    EXPECT_LT((d - OpenMesh::dot(d, clean.normal[v.idx()]) * clean.normal[v.idx()]).norm(), 1e-12);
    sum2 += d.sqrnorm();
  }
  double rms = std::sqrt(sum2 / clean.mesh.n_vertices());
  EXPECT_NEAR(rms / diag, 0.002, 0.0003);
}

TEST(Shapes, PortableRandomNumbers) {
  qc::ShapeRng r(42);
  // mt19937_64 is specified by the standard; first output for seed 42, top 53 bits.
  std::mt19937_64 g(42);
  EXPECT_EQ(r.uniform(), static_cast<double>(g() >> 11) / 9007199254740992.0);
  double s = 0, s2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    double x = r.normal();
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.03);
  EXPECT_NEAR(s2 / n, 1.0, 0.04);
}

}  // namespace
