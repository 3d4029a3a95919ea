// Tests of the normal-cycle principal curvature estimator (remesh/curvature.h) against the analytic
// curvatures of generated irregular shapes (testing/shapes.h).
#include "remesh/curvature.h"
#include "testing/shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace {

using qc::Vec3d;

/// Angle between two tangent lines (mod 180°), degrees, in [0, 90].
double line_angle_deg(const Vec3d& a, const Vec3d& b) {
  double c = std::abs(OpenMesh::dot(a, b)) / (a.norm() * b.norm());
  return std::acos(std::clamp(c, 0.0, 1.0)) * 180 / M_PI;
}

struct Errors {
  double kmin_rel = 0, kmax_rel = 0, dir_deg = 0;
  int n = 0;
};

TEST(Curvature, TorusValuesWithinFivePercentAwayFromInnerEquator) {
  const double R = 3, r = 1;
  auto s = qc::make_torus(R, r, {4000, 1, 0.0});
  qc::CurvatureStats st;
  auto pf = qc::estimate_curvature(s.mesh, {}, &st);
  ASSERT_EQ(pf.k_min.size(), s.mesh.n_vertices());
  Errors e;
  double max_kmax_rel = 0;
  for (auto v : s.mesh.vertices()) {
    const int i = v.idx();
    const Vec3d p = s.mesh.point(v);
    // v = angle around the tube; inner equator at cos v = -1. Keep cos v > -0.5 (away from it).
    double cv = (std::sqrt(p[0] * p[0] + p[1] * p[1]) - R) / r;
    if (cv < -0.5) continue;
    ++e.n;
    e.kmax_rel += std::abs(pf.k_max[i] - s.k_max[i]) / std::abs(s.k_max[i]);
    max_kmax_rel = std::max(max_kmax_rel, std::abs(pf.k_max[i] - s.k_max[i]) / std::abs(s.k_max[i]));
    // k_min crosses zero at the top/bottom circles: relative to the curvature scale there.
    e.kmin_rel += std::abs(pf.k_min[i] - s.k_min[i]) / std::max(std::abs(s.k_min[i]), 1.0 / (R + r));
    e.dir_deg += line_angle_deg(pf.dir_min[i], s.dir_min[i]);
  }
  ASSERT_GT(e.n, 2000);
  e.kmin_rel /= e.n, e.kmax_rel /= e.n, e.dir_deg /= e.n;
  RecordProperty("kmax_rel", std::to_string(e.kmax_rel));
  std::printf("torus: mean rel err kmax %.4f (max %.4f) kmin %.4f, dir err %.3f deg, radius %.4f, nbhd %.1f\n",
              e.kmax_rel, max_kmax_rel, e.kmin_rel, e.dir_deg, st.radius, st.mean_neighbourhood_vertices);
  EXPECT_LT(e.kmax_rel, 0.05);
  EXPECT_LT(e.kmin_rel, 0.05);
  EXPECT_LT(e.dir_deg, 3.0);
}

/// Splits the edges of `torus` (R, r) within 0.6 of its top point (R, 0, r) until they are shorter
/// than `max_len`, longest first, the new points projected onto the torus.
void refine_torus_patch(qc::TriMesh& torus, double R, double r, double max_len) {
  const Vec3d top(R, 0.0, r);
  auto inside = [&](const Vec3d& p) { return (p - top).norm() < 0.6; };
  for (int sweep = 0; sweep < 12; ++sweep) {
    std::vector<std::pair<double, int>> edges;
    for (auto e : torus.edges()) {
      auto h = torus.halfedge_handle(e, 0);
      const Vec3d a = torus.point(torus.from_vertex_handle(h)), b = torus.point(torus.to_vertex_handle(h));
      if (inside(a) && inside(b) && (a - b).norm() > max_len) edges.push_back({-(a - b).norm(), e.idx()});
    }
    if (edges.empty()) break;
    std::sort(edges.begin(), edges.end());
    for (const auto& [neg, ei] : edges) {
      const qc::EdgeHandle e(ei);
      auto h = torus.halfedge_handle(e, 0);
      const Vec3d m = 0.5 * (torus.point(torus.from_vertex_handle(h)) + torus.point(torus.to_vertex_handle(h)));
      const double u = std::atan2(m[1], m[0]);
      const Vec3d c(R * std::cos(u), R * std::sin(u), 0.0);
      torus.split(e, c + r * (m - c).normalized());
    }
  }
}

TEST(Curvature, DensePatchCopiesSamplesAndKeepsTheTorusCurvatures) {
  // A patch 12x finer than the rest: its vertices would hold hundreds of vertices per ball; one
  // per disk of radius / 3 is estimated, the others copy it, and the curvatures there stay those
  // of the torus (k_max = 1/r along the tube, dir_min along the big circle).
  const double R = 3, r = 1;
  auto s = qc::make_torus(R, r, {4000, 1, 0.0});
  const double coarse_edge = std::sqrt(4 * M_PI * M_PI * R * r / 4000 * 2 / std::sqrt(3.0));
  refine_torus_patch(s.mesh, R, r, coarse_edge / 12);
  qc::CurvatureStats st;
  auto pf = qc::estimate_curvature(s.mesh, {}, &st);
  int n = 0;
  double kmax_rel = 0, dir = 0;
  for (auto v : s.mesh.vertices()) {
    const Vec3d p = s.mesh.point(v);
    if ((p - Vec3d(R, 0.0, r)).norm() > 0.4) continue;  // well inside the patch
    const double u = std::atan2(p[1], p[0]);
    const Vec3d big_circle(-std::sin(u), std::cos(u), 0.0);
    ++n;
    kmax_rel += std::abs(pf.k_max[v.idx()] - 1.0 / r) * r;
    dir += line_angle_deg(pf.dir_min[v.idx()], big_circle);
  }
  ASSERT_GT(n, 500);
  kmax_rel /= n, dir /= n;
  std::printf("dense patch: %d of %zu vertices copy a sample; in the patch: k_max rel err %.4f, dir err %.3f deg\n",
              st.copied_vertices, s.mesh.n_vertices(), kmax_rel, dir);
  EXPECT_GT(st.copied_vertices, 1000);
  EXPECT_LT(kmax_rel, 0.05);
  EXPECT_LT(dir, 3.0);
  // A mesh of even density: every vertex is estimated.
  qc::CurvatureStats even;
  qc::estimate_curvature(qc::make_torus(R, r, {4000, 1, 0.0}).mesh, {}, &even);
  EXPECT_EQ(even.copied_vertices, 0);
}

TEST(Curvature, CylinderAndSphereLikeEllipsoid) {
  auto c = qc::make_cylinder(1.0, 4.0, {2500, 2, 0.0});
  auto pf = qc::estimate_curvature(c.mesh);
  double kmax = 0, kmin = 0, dir = 0;
  int n = 0;
  for (auto v : c.mesh.vertices()) {
    if (c.mesh.is_boundary(v)) continue;
    Vec3d p = c.mesh.point(v);
    if (p[2] < 0.8 || p[2] > 3.2) continue;  // neighbourhood clipped by the boundary otherwise
    ++n;
    kmax += pf.k_max[v.idx()];
    kmin += std::abs(pf.k_min[v.idx()]);
    dir += line_angle_deg(pf.dir_min[v.idx()], c.dir_min[v.idx()]);
  }
  ASSERT_GT(n, 500);
  std::printf("cylinder: mean kmax %.4f |kmin| %.4f dir %.3f\n", kmax / n, kmin / n, dir / n);
  EXPECT_NEAR(kmax / n, 1.0, 0.05);
  EXPECT_LT(kmin / n, 0.05);
  EXPECT_LT(dir / n, 2.0);

  // Sphere: umbilic, both curvatures 1/R.
  auto s = qc::make_ellipsoid(2.0, 2.0, 2.0, {2000, 3, 0.0});
  auto ps = qc::estimate_curvature(s.mesh);
  double sum = 0;
  for (auto v : s.mesh.vertices()) sum += 0.5 * (ps.k_min[v.idx()] + ps.k_max[v.idx()]);
  EXPECT_NEAR(sum / s.mesh.n_vertices(), 0.5, 0.02);
}

TEST(Curvature, SaddleSignsOnTorusInside) {
  // Inner equator: Gaussian curvature negative, k_min < 0 < k_max.
  const double R = 3, r = 1;
  auto s = qc::make_torus(R, r, {3000, 4, 0.0});
  auto pf = qc::estimate_curvature(s.mesh);
  int n = 0, ok = 0;
  for (auto v : s.mesh.vertices()) {
    Vec3d p = s.mesh.point(v);
    if (std::sqrt(p[0] * p[0] + p[1] * p[1]) > R - 0.9 * r) continue;
    ++n;
    ok += (pf.k_min[v.idx()] < 0 && pf.k_max[v.idx()] > 0) ? 1 : 0;
  }
  ASSERT_GT(n, 20);
  EXPECT_EQ(ok, n);
}

TEST(Curvature, RadiusParameterControlsNeighbourhood) {
  auto s = qc::make_torus(3, 1, {2000, 5, 0.0});
  qc::CurvatureStats a, b;
  qc::CurvatureOptions small, big;
  small.radius_edge_factor = 1.5;
  big.radius_edge_factor = 4.0;
  qc::estimate_curvature(s.mesh, small, &a);
  auto pb = qc::estimate_curvature(s.mesh, big, &b);
  EXPECT_GT(b.mean_neighbourhood_vertices, 3 * a.mean_neighbourhood_vertices);
  EXPECT_NEAR(b.radius / a.radius, 4.0 / 1.5, 1e-9);
  qc::CurvatureOptions abs_opt;
  abs_opt.radius_edge_factor = 0;
  abs_opt.radius = pb.radius;
  auto pc = qc::estimate_curvature(s.mesh, abs_opt);
  EXPECT_EQ(pc.k_max, pb.k_max);
}

}  // namespace

namespace {
TEST(Curvature, ThreadCountDoesNotChangeResults) {
  auto s = qc::make_ellipsoid(2.0, 1.5, 1.0, {5000, 8, 0.001});
  qc::CurvatureOptions one, two;
  one.threads = 1;
  two.threads = 2;
  auto a = qc::estimate_curvature(s.mesh, one);
  auto b = qc::estimate_curvature(s.mesh, two);
  EXPECT_EQ(a.k_min, b.k_min);
  EXPECT_EQ(a.k_max, b.k_max);
  for (size_t i = 0; i < a.dir_min.size(); ++i) ASSERT_EQ(a.dir_min[i], b.dir_min[i]);
}
TEST(Curvature, IgnoredEdgesAndBadSizes) {
  auto m = qc::make_rounded_box(1.0, 1.0, 1.0, 0.0, {1500, 1, 0.0});
  qc::CurvatureOptions o;
  o.ignore_edges.assign(m.n_edges(), 1);  // nothing left: zero curvature everywhere
  auto pf = qc::estimate_curvature(m, o);
  for (size_t i = 0; i < pf.k_max.size(); ++i) EXPECT_EQ(pf.k_max[i], 0.0);
  auto full = qc::estimate_curvature(m);
  double mx = 0;
  for (double k : full.k_max) mx = std::max(mx, k);
  EXPECT_GT(mx, 1.0);  // the 90° creases dominate
  o.ignore_edges.assign(3, 0);
  EXPECT_THROW(qc::estimate_curvature(m, o), std::invalid_argument);
}
}  // namespace
