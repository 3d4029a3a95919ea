// Tests for qc::SurfaceIndex (core/surface_index.h): BVH closest point vs brute force on generated
// meshes, closest_point_on_triangle vs an independent reference, degenerate and empty inputs.
#include "core/surface_index.h"

#include "support/fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

namespace {

using qc::ClosestPoint;
using qc::FaceHandle;
using qc::SurfaceIndex;
using qc::TriMesh;
using qc::Vec3d;
using qc::VertexHandle;
using qc::test::icosphere_trimesh;

/// Random triangle soup: n independent triangles (3 own vertices each) in the unit cube, of
/// random size; a fraction are made degenerate (collinear or coincident corners).
TriMesh make_soup(int n, unsigned seed, double degenerate_fraction = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TriMesh m;
  for (int i = 0; i < n; ++i) {
    Vec3d c(u(rng), u(rng), u(rng));
    double s = 0.02 + 0.2 * u(rng);
    Vec3d a = c + Vec3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * s;
    Vec3d b = c + Vec3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * s;
    Vec3d d = c + Vec3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * s;
    if (u(rng) < degenerate_fraction) {
      int kind = static_cast<int>(u(rng) * 3);
      if (kind == 0) d = a + (b - a) * u(rng);  // collinear
      else if (kind == 1) d = b;                // two coincident corners
      else b = d = a;                           // all three coincident
    }
    m.add_face(m.add_vertex(a), m.add_vertex(b), m.add_vertex(d));
  }
  return m;
}

/// Independent reference: project onto the plane; if inside (by edge sign tests) that is the
/// answer, else the minimum over the three edges. Returns the squared distance.
double reference_dist2(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  auto seg = [&](const Vec3d& x, const Vec3d& y) {
    Vec3d d = y - x;
    double l2 = d.sqrnorm();
    double t = l2 > 0 ? std::clamp(OpenMesh::dot(p - x, d) / l2, 0.0, 1.0) : 0.0;
    return (p - (x + d * t)).sqrnorm();
  };
  double best = std::min({seg(a, b), seg(b, c), seg(c, a)});
  Vec3d n = OpenMesh::cross(b - a, c - a);
  double nn = n.sqrnorm();
  if (nn > 0) {
    Vec3d q = p - n * (OpenMesh::dot(p - a, n) / nn);
    bool in = OpenMesh::dot(OpenMesh::cross(b - a, q - a), n) >= 0 &&
              OpenMesh::dot(OpenMesh::cross(c - b, q - b), n) >= 0 &&
              OpenMesh::dot(OpenMesh::cross(a - c, q - c), n) >= 0;
    if (in) best = std::min(best, (p - q).sqrnorm());
  }
  return best;
}

double brute_force(const TriMesh& m, const Vec3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (auto f : m.faces()) {
    auto it = m.cfv_iter(f);
    Vec3d a = m.point(*it++), b = m.point(*it++), c = m.point(*it);
    best = std::min(best, reference_dist2(p, a, b, c));
  }
  return std::sqrt(best);
}

void expect_consistent(const SurfaceIndex& idx, const Vec3d& p, const ClosestPoint& cp) {
  ASSERT_TRUE(cp.location.face.is_valid());
  const Vec3d& w = cp.location.bary;
  EXPECT_GE(w[0], -1e-12);
  EXPECT_GE(w[1], -1e-12);
  EXPECT_GE(w[2], -1e-12);
  EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-12);
  // the barycentric coordinates reproduce the returned point, and the distance matches it
  EXPECT_LT((idx.point_at(cp.location) - cp.point).norm(), 1e-12);
  EXPECT_NEAR((p - cp.point).norm(), cp.distance, 1e-12);
}

TEST(ClosestPointOnTriangle, MatchesIndependentReference) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    Vec3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    Vec3d p(2 * u(rng), 2 * u(rng), 2 * u(rng));
    Vec3d w;
    Vec3d q = qc::closest_point_on_triangle(p, a, b, c, &w);
    ASSERT_NEAR((p - q).norm(), std::sqrt(reference_dist2(p, a, b, c)), 1e-12) << i;
    ASSERT_LT((a * w[0] + b * w[1] + c * w[2] - q).norm(), 1e-12);
    ASSERT_GE(std::min({w[0], w[1], w[2]}), -1e-15);
    ASSERT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-14);
  }
}

TEST(ClosestPointOnTriangle, HandComputedRegions) {
  const Vec3d a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  Vec3d w;
  // interior: straight above (0.5, 0.5)
  Vec3d q = qc::closest_point_on_triangle(Vec3d(0.5, 0.5, 3), a, b, c, &w);
  EXPECT_LT((q - Vec3d(0.5, 0.5, 0)).norm(), 1e-15);
  EXPECT_NEAR(w[0], 0.5, 1e-15);
  EXPECT_NEAR(w[1], 0.25, 1e-15);
  EXPECT_NEAR(w[2], 0.25, 1e-15);
  // vertex regions
  q = qc::closest_point_on_triangle(Vec3d(-1, -1, 1), a, b, c, &w);
  EXPECT_EQ(q, a);
  EXPECT_EQ(w, Vec3d(1, 0, 0));
  q = qc::closest_point_on_triangle(Vec3d(5, -1, 0), a, b, c, &w);
  EXPECT_EQ(q, b);
  EXPECT_EQ(w, Vec3d(0, 1, 0));
  q = qc::closest_point_on_triangle(Vec3d(-0.5, 4, 0), a, b, c, &w);
  EXPECT_EQ(q, c);
  // edge regions: below edge ab, left of ac, beyond the hypotenuse bc
  q = qc::closest_point_on_triangle(Vec3d(1.5, -3, 1), a, b, c, &w);
  EXPECT_LT((q - Vec3d(1.5, 0, 0)).norm(), 1e-15);
  EXPECT_NEAR(w[1], 0.75, 1e-15);
  EXPECT_NEAR(w[2], 0.0, 1e-15);
  q = qc::closest_point_on_triangle(Vec3d(-2, 0.5, 0), a, b, c, &w);
  EXPECT_LT((q - Vec3d(0, 0.5, 0)).norm(), 1e-15);
  EXPECT_NEAR(w[2], 0.25, 1e-15);
  q = qc::closest_point_on_triangle(Vec3d(2, 2, 0), a, b, c, &w);
  EXPECT_LT((q - Vec3d(1, 1, 0)).norm(), 1e-15);
  EXPECT_NEAR(w[0], 0.0, 1e-15);
  EXPECT_NEAR(w[1], 0.5, 1e-15);
  EXPECT_NEAR(w[2], 0.5, 1e-15);
}

TEST(ClosestPointOnTriangle, DegenerateTriangles) {
  Vec3d w;
  // collinear: a segment from (0,0,0) to (2,0,0) with the third corner in the middle
  Vec3d q = qc::closest_point_on_triangle(Vec3d(1.5, 1, 0), Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(2, 0, 0), &w);
  EXPECT_LT((q - Vec3d(1.5, 0, 0)).norm(), 1e-15);
  EXPECT_TRUE(std::isfinite(w[0]) && std::isfinite(w[1]) && std::isfinite(w[2]));
  EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-15);
  EXPECT_LT((Vec3d(0, 0, 0) * w[0] + Vec3d(1, 0, 0) * w[1] + Vec3d(2, 0, 0) * w[2] - q).norm(), 1e-15);
  // all corners coincident
  q = qc::closest_point_on_triangle(Vec3d(1, 1, 1), Vec3d(0, 0, 1), Vec3d(0, 0, 1), Vec3d(0, 0, 1), &w);
  EXPECT_EQ(q, Vec3d(0, 0, 1));
  EXPECT_NEAR((Vec3d(1, 1, 1) - q).norm(), std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-15);
  // nearly degenerate sliver: still exact against the reference
  Vec3d a(0, 0, 0), b(1, 0, 0), c(0.5, 1e-13, 0);
  q = qc::closest_point_on_triangle(Vec3d(0.3, 0.2, 0.1), a, b, c, &w);
  EXPECT_NEAR((Vec3d(0.3, 0.2, 0.1) - q).norm(), std::sqrt(reference_dist2(Vec3d(0.3, 0.2, 0.1), a, b, c)), 1e-12);
}

TEST(SurfaceIndex, SphereMatchesBruteForce) {
  TriMesh m = icosphere_trimesh(3);  // 1280 triangles
  SurfaceIndex idx(m);
  EXPECT_EQ(idx.num_triangles(), 1280);
  EXPECT_LE(idx.depth(), 20);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 3000; ++i) {
    Vec3d p(u(rng), u(rng), u(rng));
    ClosestPoint cp = idx.closest(p);
    ASSERT_NEAR(cp.distance, brute_force(m, p), 1e-12) << "query " << i;
    expect_consistent(idx, p, cp);
    // the polyhedral distance is close to the distance to the unit sphere
    EXPECT_NEAR(cp.distance, std::abs(p.norm() - 1.0), 0.02);
  }
}

TEST(SurfaceIndex, SoupMatchesBruteForce) {
  for (unsigned seed : {3u, 4u}) {
    TriMesh m = make_soup(2000, seed, 0.1);
    SurfaceIndex idx(m);
    std::mt19937 rng(seed + 100);
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    for (int i = 0; i < 1500; ++i) {
      Vec3d p(u(rng), u(rng), u(rng));
      ClosestPoint cp = idx.closest(p);
      ASSERT_NEAR(cp.distance, brute_force(m, p), 1e-12) << "seed " << seed << " query " << i;
      expect_consistent(idx, p, cp);
    }
  }
}

TEST(SurfaceIndex, ClosestWithinRespectsBound) {
  TriMesh m = make_soup(1000, 11);
  SurfaceIndex idx(m);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  int hits = 0, misses = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3d p(u(rng), u(rng), u(rng));
    double d = brute_force(m, p);
    double bound = 0.1;
    ClosestPoint cp = idx.closest_within(p, bound);
    if (d <= bound) {
      ++hits;
      ASSERT_NEAR(cp.distance, d, 1e-12);
      expect_consistent(idx, p, cp);
    } else {
      ++misses;
      EXPECT_TRUE(std::isinf(cp.distance));
      EXPECT_FALSE(cp.location.face.is_valid());
    }
  }
  EXPECT_GT(hits, 100);  // the bound splits the queries: both branches exercised
  EXPECT_GT(misses, 100);
  // a point on the surface is within distance 0
  auto f = *m.faces().begin();
  auto it = m.cfv_iter(f);
  Vec3d a = m.point(*it++), b = m.point(*it++), c = m.point(*it);
  Vec3d on = (a + b + c) / 3.0;
  EXPECT_LT(idx.closest_within(on, 1e-12).distance, 1e-15);  // rounding: not exactly 0
  EXPECT_TRUE(std::isinf(idx.closest_within(on, -1.0).distance));
}

TEST(SurfaceIndex, ClosestFacingMatchesBruteForceOverTheFacingTriangles) {
  TriMesh m = make_soup(1000, 21);
  SurfaceIndex idx(m);
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> u(-0.5, 1.5), s(-1.0, 1.0);
  int hits = 0, misses = 0;
  for (int i = 0; i < 1000; ++i) {
    const Vec3d p(u(rng), u(rng), u(rng)), facing(s(rng), s(rng), s(rng));
    double best = std::numeric_limits<double>::infinity();
    for (auto f : m.faces()) {
      auto it = m.cfv_iter(f);
      const Vec3d a = m.point(*it++), b = m.point(*it++), c = m.point(*it);
      if (OpenMesh::dot(OpenMesh::cross(b - a, c - a), facing) > 0) best = std::min(best, reference_dist2(p, a, b, c));
    }
    best = std::sqrt(best);
    const ClosestPoint cp = idx.closest_facing(p, facing, 0.15);
    if (best <= 0.15) {
      ++hits;
      ASSERT_NEAR(cp.distance, best, 1e-12);
      expect_consistent(idx, p, cp);
      EXPECT_GT(OpenMesh::dot(idx.face_normal(cp.location.face), facing), 0.0);
    } else {
      ++misses;
      EXPECT_FALSE(cp.location.face.is_valid());
    }
  }
  EXPECT_GT(hits, 100);
  EXPECT_GT(misses, 100);
}

TEST(SurfaceIndex, WithinAgreesWithBruteForce) {
  TriMesh m = make_soup(1000, 13);
  SurfaceIndex idx(m);
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  int hits = 0, misses = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3d p(u(rng), u(rng), u(rng));
    const double d = brute_force(m, p);
    const double bound = 0.08;
    if (std::abs(d - bound) < 1e-9) continue;  // too close to the bound to call
    const bool in = idx.within(p, bound);
    ASSERT_EQ(in, d <= bound) << "d = " << d;
    (in ? hits : misses)++;
  }
  EXPECT_GT(hits, 100);
  EXPECT_GT(misses, 100);
  EXPECT_FALSE(idx.within(Vec3d(0.5, 0.5, 0.5), -1.0));
  TriMesh empty;
  EXPECT_FALSE(SurfaceIndex(empty).within(Vec3d(0, 0, 0), 10.0));
}

TEST(SurfaceIndex, ExactBarycentricOnVerticesAndFaces) {
  TriMesh m = icosphere_trimesh(2);
  SurfaceIndex idx(m);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.05, 1.0);
  for (auto f : m.faces()) {
    const auto& t = idx.triangle(f);
    double w0 = u(rng), w1 = u(rng), w2 = u(rng), s = w0 + w1 + w2;
    Vec3d w(w0 / s, w1 / s, w2 / s);
    Vec3d p = t[0] * w[0] + t[1] * w[1] + t[2] * w[2];
    // push the point slightly outward along the face normal: the closest point is p itself
    Vec3d q = p + idx.face_normal(f) * 1e-4;
    ClosestPoint cp = idx.closest(q);
    ASSERT_EQ(cp.location.face, f);
    EXPECT_NEAR(cp.location.bary[0], w[0], 1e-9);
    EXPECT_NEAR(cp.location.bary[1], w[1], 1e-9);
    EXPECT_NEAR(cp.location.bary[2], w[2], 1e-9);
    EXPECT_NEAR(cp.distance, 1e-4, 1e-12);
    // the triangle cache is in fv order
    auto it = m.cfv_iter(f);
    EXPECT_EQ(t[0], m.point(*it++));
    EXPECT_EQ(t[1], m.point(*it++));
    EXPECT_EQ(t[2], m.point(*it));
  }
  // at a vertex, the barycentric coordinate of that vertex is 1
  for (auto v : m.vertices()) {
    ClosestPoint cp = idx.closest(m.point(v) * 1.01);
    int k = 0, hit = -1;
    for (auto fv : m.fv_range(cp.location.face)) {
      if (fv == v) hit = k;
      ++k;
    }
    ASSERT_GE(hit, 0);
    EXPECT_NEAR(cp.location.bary[hit], 1.0, 1e-12);
    EXPECT_NEAR(cp.distance, 0.01, 1e-12);
  }
}

TEST(SurfaceIndex, NormalsOnSphere) {
  for (auto w : {qc::VertexNormalWeighting::Angle, qc::VertexNormalWeighting::Area}) {
    TriMesh m = icosphere_trimesh(3);
    SurfaceIndex idx(m, qc::SurfaceIndexOptions{w});
    double max_vertex_err = 0;
    for (auto v : m.vertices()) {
      Vec3d n = idx.vertex_normal(v);
      EXPECT_NEAR(n.norm(), 1.0, 1e-12);
      max_vertex_err = std::max(max_vertex_err, (n - m.point(v).normalized()).norm());
    }
    EXPECT_LT(max_vertex_err, 0.02);  // a sphere's vertex normals are nearly radial
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 500; ++i) {
      Vec3d p = Vec3d(u(rng), u(rng), u(rng)).normalized() * 1.3;
      ClosestPoint cp = idx.closest(p);
      Vec3d n = idx.normal_at(cp.location);
      EXPECT_NEAR(n.norm(), 1.0, 1e-12);
      EXPECT_GT(OpenMesh::dot(n, p.normalized()), 0.99);
    }
  }
  // angle weighting differs from area weighting on an irregular fan: a vertex with one wide and
  // many thin triangles
  TriMesh fan;
  auto c = fan.add_vertex(Vec3d(0, 0, 0));
  auto a = fan.add_vertex(Vec3d(1, 0, 0));
  auto b = fan.add_vertex(Vec3d(0, 1, 0));
  auto d = fan.add_vertex(Vec3d(0, 0, 1));
  fan.add_face(c, a, b);  // normal +z, angle 90 deg at c, area 0.5
  fan.add_face(c, b, d);  // normal +x
  fan.add_face(c, d, a);  // normal +y
  SurfaceIndex ia(fan, {qc::VertexNormalWeighting::Angle});
  Vec3d expected = Vec3d(1, 1, 1).normalized();
  EXPECT_LT((ia.vertex_normal(c) - expected).norm(), 1e-12);
}

TEST(SurfaceIndex, DegenerateTrianglesInMesh) {
  TriMesh m = make_soup(600, 21, 0.5);
  SurfaceIndex idx(m);
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  for (int i = 0; i < 800; ++i) {
    Vec3d p(u(rng), u(rng), u(rng));
    ClosestPoint cp = idx.closest(p);
    ASSERT_NEAR(cp.distance, brute_force(m, p), 1e-12);
    expect_consistent(idx, p, cp);
    Vec3d n = idx.normal_at(cp.location);
    EXPECT_TRUE(std::isfinite(n[0]) && std::isfinite(n[1]) && std::isfinite(n[2]));
  }
}

TEST(SurfaceIndex, CoincidentTrianglesKeepDepthBounded) {
  // 5000 copies of the same triangle: no SAH split exists, the median fallback must terminate
  TriMesh m;
  for (int i = 0; i < 5000; ++i)
    m.add_face(m.add_vertex(Vec3d(0, 0, 0)), m.add_vertex(Vec3d(1, 0, 0)), m.add_vertex(Vec3d(0, 1, 0)));
  SurfaceIndex idx(m);
  EXPECT_LE(idx.depth(), 96);
  ClosestPoint cp = idx.closest(Vec3d(0.25, 0.25, 2));
  EXPECT_NEAR(cp.distance, 2.0, 1e-15);
  EXPECT_TRUE(cp.location.face.is_valid());
}

TEST(SurfaceIndex, EmptyMesh) {
  TriMesh m;
  SurfaceIndex idx(m);
  EXPECT_EQ(idx.num_triangles(), 0);
  ClosestPoint cp = idx.closest(Vec3d(1, 2, 3));
  EXPECT_TRUE(std::isinf(cp.distance));
  EXPECT_FALSE(cp.location.face.is_valid());
  EXPECT_TRUE(std::isinf(idx.closest_within(Vec3d(0, 0, 0), 10.0).distance));
  // vertices but no faces
  m.add_vertex(Vec3d(0, 0, 0));
  SurfaceIndex idx2(m);
  EXPECT_TRUE(std::isinf(idx2.closest(Vec3d(0, 0, 0)).distance));
  EXPECT_EQ(idx2.vertex_normal(VertexHandle(0)), Vec3d(0, 0, 0));
}

TEST(SurfaceIndex, SkipsDeletedFaces) {
  TriMesh m = icosphere_trimesh(1);
  m.request_face_status();
  m.request_edge_status();
  m.request_vertex_status();
  auto f0 = *m.faces().begin();
  const Vec3d c = (m.point(*m.cfv_iter(f0)) + m.point(*++m.cfv_iter(f0)) + m.point(*++(++m.cfv_iter(f0)))) / 3.0;
  m.delete_face(f0, false);
  SurfaceIndex idx(m);
  EXPECT_EQ(idx.num_triangles(), 79);
  ClosestPoint cp = idx.closest(c);
  EXPECT_NE(cp.location.face, f0);
  EXPECT_GT(cp.distance, 0.0);
}

}  // namespace

// flipped_against / orientation_against with a hint face: the same answers as without, for
// hints near and far (the hint only starts the exact query).
TEST(SurfaceIndex, OrientationAgainstDoesNotDependOnTheHint) {
  TriMesh m = icosphere_trimesh(3);
  SurfaceIndex idx(m);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> face(0, static_cast<int>(m.n_faces()) - 1);
  int flipped = 0, agreeing = 0;
  for (int i = 0; i < 500; ++i) {
    // A small triangle near the sphere, either orientation.
    Vec3d c(u(rng), u(rng), u(rng));
    if (!(c.norm() > 0.1)) continue;
    c = c / c.norm() * (1.0 + 0.05 * u(rng));
    const Vec3d t1 = OpenMesh::cross(c, Vec3d(0.3, 0.7, 0.1)).normalized() * 0.05;
    const Vec3d t2 = OpenMesh::cross(c.normalized(), t1);
    std::vector<Vec3d> poly{c, c + t1, c + t2};
    if (i % 2) std::swap(poly[1], poly[2]);
    const int base = qc::flipped_against(idx, poly);
    const double cb = qc::orientation_against(idx, poly);
    for (qc::FaceHandle hint : {qc::FaceHandle(face(rng)), idx.closest(c).location.face, qc::FaceHandle()}) {
      ASSERT_EQ(qc::flipped_against(idx, poly, hint), base) << i;
      ASSERT_EQ(qc::orientation_against(idx, poly, hint), cb) << i;
    }
    (base == 1 ? flipped : agreeing) += base >= 0 ? 1 : 0;
  }
  EXPECT_GT(flipped, 150);
  EXPECT_GT(agreeing, 150);
}
