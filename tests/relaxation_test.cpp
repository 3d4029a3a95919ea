// Tests for remesh/post/relaxation: final relaxation with back-projection (§3.4.2) and the
// orthogonalization.
#include "remesh/post/relaxation.h"
#include "support/planar_fixtures.h"
#include "support/fixtures.h"

#include "core/errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdint>
#include <vector>

namespace {

using qc::test::plane_square;
using qc::PolyMesh;
using qc::Vec3d;

/// n x n cells of size h on the plane z = 0; vertex (i,j) has index i*(n+1)+j... (row-major in i).
using qc::test::quad_grid_polymesh;

/// Deterministic LCG in [-1, 1] (not std distributions: their output differs between libraries).
struct Lcg {
  std::uint64_t s;
  double next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) / static_cast<double>(1ULL << 53) * 2.0 - 1.0;
  }
};

/// Mean |θ - 90°| over all corners of all quads, in degrees, using plain 3D angles.
double mean_angle_deviation(const PolyMesh& m) {
  double s = 0;
  int n = 0;
  for (auto f : m.faces()) {
    if (m.valence(f) != 4) continue;
    for (auto h : m.fh_range(f)) {
      const Vec3d p = m.point(m.from_vertex_handle(h)), c = m.point(m.to_vertex_handle(h)),
                  q = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
      const Vec3d a = (p - c).normalized(), b = (q - c).normalized();
      s += std::abs(std::acos(std::clamp(OpenMesh::dot(a, b), -1.0, 1.0)) * 180.0 / M_PI - 90.0);
      ++n;
    }
  }
  return s / n;
}

/// Mean 360° − Σθ over the quads (θ the corners in space, degrees): `stats`' planarity.
double mean_planarity(const PolyMesh& m) {
  double s = 0;
  int n = 0;
  for (auto f : m.faces()) {
    if (m.valence(f) != 4) continue;
    double sum = 0;
    for (auto h : m.fh_range(f)) {
      const Vec3d p = m.point(m.from_vertex_handle(h)), c = m.point(m.to_vertex_handle(h)),
                  q = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
      const Vec3d a = (p - c).normalized(), b = (q - c).normalized();
      sum += std::acos(std::clamp(OpenMesh::dot(a, b), -1.0, 1.0)) * 180.0 / M_PI;
    }
    s += 360.0 - sum;
    ++n;
  }
  return s / n;
}

TEST(Relaxation, RegularGridIsAFixedPoint) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = quad_grid_polymesh(6, 0.5);
  const PolyMesh ref = cage;
  const qc::CageRelaxStats st = qc::relax_cage(cage, index, {});
  EXPECT_EQ(st.regular, 25);          // the 5 x 5 interior vertices
  EXPECT_EQ(st.feature_sliding, 20);  // boundary vertices between corners slide along the boundary
  EXPECT_EQ(st.fixed, 4);             // the four corners
  EXPECT_EQ(st.reverted, 0);
  for (auto v : cage.vertices()) {
    const Vec3d d = cage.point(v) - ref.point(v);
    EXPECT_LE(d.norm(), 1e-12) << "vertex " << v.idx();
  }
  EXPECT_LE(st.last_max_move, 1e-12);
}

TEST(Relaxation, JitteredGridBecomesRectangular) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  const int n = 8;
  const double h = 1.0;
  PolyMesh cage = quad_grid_polymesh(n, h);
  Lcg rng{12345};
  for (auto v : cage.vertices()) {
    if (cage.is_boundary(v)) continue;
    cage.point(v) += Vec3d(0.25 * h * rng.next(), 0.25 * h * rng.next(), 0);
  }
  const double before = mean_angle_deviation(cage);
  qc::CageRelaxOptions o;
  o.iterations = 30;
  const qc::CageRelaxStats st = qc::relax_cage(cage, index, o);
  const double after = mean_angle_deviation(cage);
  EXPECT_GT(before, 8.0);
  EXPECT_LT(after, before / 5.0) << "before " << before << " after " << after;
  EXPECT_GT(st.iterations, 1);
  EXPECT_LT(st.last_max_move, st.first_max_move);
  // Everything stays on the plane and the corners did not move.
  for (auto v : cage.vertices()) EXPECT_NEAR(cage.point(v)[2], 0.0, 1e-12);
  EXPECT_EQ(cage.point(qc::VertexHandle(0)), Vec3d(0, 0, 0));
}

/// An n × n grid of unit cells whose interior vertices are moved by up to `amp` in x and y.
PolyMesh jittered_grid(int n, double amp, unsigned seed) {
  PolyMesh c = quad_grid_polymesh(n, 1.0);
  Lcg rng{seed};
  for (auto v : c.vertices())
    if (!c.is_boundary(v)) c.point(v) += Vec3d(amp * rng.next(), amp * rng.next(), 0);
  return c;
}

TEST(Orthogonalize, RegularGridIsAFixedPoint) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = quad_grid_polymesh(6, 0.5);
  const PolyMesh ref = cage;
  const qc::OrthogonalizeStats st = qc::orthogonalize_cage(cage, index, {});
  EXPECT_EQ(st.free_vertices, 25);
  EXPECT_NEAR(st.mean_deviation_before_deg, 0.0, 1e-9);
  for (auto v : cage.vertices()) EXPECT_LE((cage.point(v) - ref.point(v)).norm(), 1e-12) << v.idx();
}

TEST(Orthogonalize, LowersTheAngleDeviationLeftByTheRelaxation) {
  // The relaxation averages neighbours, which makes cells uniform but not exactly rectangular on a
  // jittered grid; orthogonalization then minimises the corner deviation itself.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  const int n = 8;
  PolyMesh cage = quad_grid_polymesh(n, 1.0);
  Lcg rng{777};
  for (auto v : cage.vertices()) {
    if (cage.is_boundary(v)) continue;
    cage.point(v) += Vec3d(0.3 * rng.next(), 0.3 * rng.next(), 0);
  }
  const double jittered = mean_angle_deviation(cage);
  qc::CageRelaxOptions ro;
  ro.iterations = 3;  // a short relaxation, as in the pipeline when the cage is far from a fixed point
  qc::relax_cage(cage, index, ro);
  const double relaxed = mean_angle_deviation(cage);
  qc::OrthogonalizeOptions oo;
  oo.iterations = 30;
  const qc::OrthogonalizeStats st = qc::orthogonalize_cage(cage, index, oo);
  const double after = mean_angle_deviation(cage);
  EXPECT_GT(jittered, 10.0);
  EXPECT_LT(after, 0.6 * relaxed) << "jittered " << jittered << " relaxed " << relaxed << " after " << after;
  EXPECT_LT(after, 3.0);
  EXPECT_NEAR(st.mean_deviation_after_deg, after, 1e-6);
  EXPECT_GT(st.sweeps, 1);
  for (auto v : cage.vertices()) EXPECT_NEAR(cage.point(v)[2], 0.0, 1e-12);
  // Boundary vertices are not moved by the orthogonalization.
  EXPECT_EQ(cage.point(qc::VertexHandle(0)), Vec3d(0, 0, 0));
  EXPECT_EQ(cage.point(qc::VertexHandle(3)), Vec3d(3, 0, 0));
}

TEST(Orthogonalize, OnlyTheMovableVerticesMove) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  const PolyMesh start = jittered_grid(8, 0.3, 4242);
  PolyMesh cage = start;
  std::vector<char> movable(cage.n_vertices(), 0);
  int interior_movable = 0;
  for (auto v : cage.vertices()) {
    movable[v.idx()] = cage.point(v)[0] < 4.0 ? 1 : 0;  // the left half
    interior_movable += movable[v.idx()] && !cage.is_boundary(v) ? 1 : 0;
  }
  qc::OrthogonalizeOptions oo;
  oo.iterations = 30;
  oo.movable = &movable;
  const qc::OrthogonalizeStats st = qc::orthogonalize_cage(cage, index, oo);
  EXPECT_EQ(st.free_vertices, interior_movable);
  EXPECT_GT(interior_movable, 18);
  int moved = 0;
  for (auto v : cage.vertices()) {
    const bool changed = cage.point(v) != start.point(v);
    if (!movable[v.idx()]) EXPECT_FALSE(changed) << v.idx();
    moved += changed ? 1 : 0;
  }
  EXPECT_GT(moved, 15);
  EXPECT_LT(st.mean_deviation_after_deg, st.mean_deviation_before_deg - 2.0);
  std::vector<char> short_mask(3, 1);
  oo.movable = &short_mask;
  EXPECT_THROW(qc::orthogonalize_cage(cage, index, oo), qc::UsageError);
}

TEST(Orthogonalize, SpatialCornersEndNearerToRightAnglesInSpace) {
  // A coarse cube-sphere cage (valence-3 vertices at the cube's corners), jittered on the sphere:
  // in the tangent plane the corners at a vertex sum to 360°, in space they need not, so the
  // spatial measure reaches corners nearer to 90° as `stats` measures them (between the edges).
  const qc::TriMesh M = qc::test::icosphere_trimesh(5);
  const qc::SurfaceIndex index(M);
  PolyMesh start = qc::test::cube_sphere_cage(4);
  Lcg rng{99};
  for (auto v : start.vertices())
    start.point(v) = index.closest(start.point(v) + 0.02 * Vec3d(rng.next(), rng.next(), rng.next())).point;
  const double before = mean_angle_deviation(start);
  auto run = [&](qc::CornerMeasure measure) {
    PolyMesh cage = start;
    qc::OrthogonalizeOptions o;
    o.measure = measure;
    o.iterations = 30;
    qc::orthogonalize_cage(cage, index, o);
    return mean_angle_deviation(cage);
  };
  const double tangent = run(qc::CornerMeasure::TangentPlane);
  const double spatial = run(qc::CornerMeasure::Spatial);
  EXPECT_GT(before, 9.0);
  EXPECT_LT(tangent, 6.0);
  EXPECT_LT(spatial, tangent - 0.4) << "before " << before << " tangent " << tangent << " spatial " << spatial;
}

TEST(Orthogonalize, RejectsBadOptions) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = quad_grid_polymesh(2, 1.0);
  qc::OrthogonalizeOptions o;
  o.iterations = -1;
  EXPECT_THROW(qc::orthogonalize_cage(cage, index, o), qc::UsageError);
  o = {};
  o.max_step_rel_edge = 0;
  EXPECT_THROW(qc::orthogonalize_cage(cage, index, o), qc::UsageError);
  o = {};
  o.field_weight = -1;
  EXPECT_THROW(qc::orthogonalize_cage(cage, index, o), qc::UsageError);
  o = {};
  o.threads = -1;
  EXPECT_THROW(qc::orthogonalize_cage(cage, index, o), qc::UsageError);
  o = {};
  o.planarity_weight = -1;
  EXPECT_THROW(qc::orthogonalize_cage(cage, index, o), qc::UsageError);
  o = {};
  o.planarity_huber_deg = 0;
  EXPECT_THROW(qc::orthogonalize_cage(cage, index, o), qc::UsageError);
  for (double w : {0.0, 2.0}) {
    o = {};
    o.over_relaxation = w;
    EXPECT_THROW(qc::orthogonalize_cage(cage, index, o), qc::UsageError) << w;
  }
}

TEST(Orthogonalize, OverRelaxedStepsEndLowerInTheSameSweeps) {
  // Each corner is shared by the free vertices of its quad: a vertex that stops at the minimum of
  // its own energy leaves the rest to its neighbours, and a step past it (over-relaxation)
  // converges faster, as on the shared meshes (docs/smoothing.md "Orthogonalization").
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  for (unsigned seed : {4242u, 17u, 901u}) {
    const PolyMesh start = jittered_grid(10, 0.3, seed);
    auto run = [&](double w) {
      PolyMesh cage = start;
      qc::OrthogonalizeOptions o;
      o.iterations = 6;
      o.over_relaxation = w;
      return qc::orthogonalize_cage(cage, index, o);
    };
    const qc::OrthogonalizeStats plain = run(1.0), over = run(1.5);
    EXPECT_GT(plain.mean_deviation_before_deg, 8.0) << seed;
    EXPECT_LT(over.mean_deviation_after_deg, 0.8 * plain.mean_deviation_after_deg)
        << seed << ": plain " << plain.mean_deviation_after_deg << " over " << over.mean_deviation_after_deg;
  }
}

TEST(Orthogonalize, APlanarityTermUntwistsQuadsOffThePrincipalDirections) {
  // A band of 24 × 7 quads around a torus (R 2, r 0.7), each ring sheared by a third of a quad
  // against the last: its quads cross the principal directions. Squaring their corners turns them
  // into rectangles that cross the curvature lines, which twists them (the planarity `stats`
  // reports rises about threefold); the planarity term keeps them flatter.
  const qc::TriMesh M = qc::test::to_trimesh(qc::test::quad_torus(192, 64, 2.0, 0.7));
  const qc::SurfaceIndex index(M);
  const int n = 24, m = 8;
  PolyMesh start;
  std::vector<qc::VertexHandle> vh;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * M_PI * (i + j / 3.0) / n, v = 2 * M_PI * j / m;
      const Vec3d p((2.0 + 0.7 * std::cos(v)) * std::cos(u), (2.0 + 0.7 * std::cos(v)) * std::sin(u), 0.7 * std::sin(v));
      vh.push_back(start.add_vertex(index.closest(p).point));
    }
  // Ring m would be ring 0 turned by m / 3 quads: the band stays open (rings 0 .. m − 1).
  for (int i = 0; i < n; ++i)
    for (int j = 0; j + 1 < m; ++j)
      start.add_face({vh[i * m + j], vh[((i + 1) % n) * m + j], vh[((i + 1) % n) * m + j + 1], vh[i * m + j + 1]});
  auto run = [&](double weight) {
    PolyMesh cage = start;
    qc::OrthogonalizeOptions o;
    o.iterations = 30;
    o.planarity_weight = weight;
    qc::orthogonalize_cage(cage, index, o);
    return cage;
  };
  const PolyMesh plain = run(0.0), flat = run(128.0);
  const double p0 = mean_planarity(start), p_plain = mean_planarity(plain), p_flat = mean_planarity(flat);
  std::printf("[ measured ] sheared torus band: planarity %.3f -> %.3f (corners only) / %.3f (with planarity), "
              "angle %.2f -> %.2f / %.2f deg\n",
              p0, p_plain, p_flat, mean_angle_deviation(start), mean_angle_deviation(plain), mean_angle_deviation(flat));
  EXPECT_GT(p_plain, 2.0 * p0);
  EXPECT_LT(p_flat, 0.7 * p_plain);
  EXPECT_LT(mean_angle_deviation(flat), 0.9 * mean_angle_deviation(start));
}

TEST(Orthogonalize, AFieldTermTurnsEdgesTowardTheField) {
  // 6 × 6 grids with jittered interior vertices (up to 0.25 edge lengths), the interior also
  // turned by 0° or 10° about the centre, under a constant field along x and y: squaring the
  // corners alone leaves the edges off the axes where the fixed boundary and the jitter disagree;
  // with the field term they end closer to the axes. Four grids (two seeds), because on a single
  // one the margin depends on the sweep order: seed 7 unturned gives 0.144° alone and 0.136° with
  // the field.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  std::vector<qc::Frame> frames(M.n_vertices());  // default Frame: x = (1,0,0), y = (0,1,0)
  const qc::CrossField field = qc::CrossField::from_vertex_frames(M, frames);
  auto sheared = [](unsigned seed, double turn_deg) {
    PolyMesh c = jittered_grid(6, 0.25, seed);
    const double a = turn_deg * M_PI / 180, ca = std::cos(a), sa = std::sin(a);
    for (auto v : c.vertices()) {
      if (c.is_boundary(v)) continue;
      const Vec3d p = c.point(v) - Vec3d(3, 3, 0);
      c.point(v) = Vec3d(3 + ca * p[0] - sa * p[1], 3 + sa * p[0] + ca * p[1], 0);
    }
    return c;
  };
  auto mean_error_deg = [](const PolyMesh& c) {
    double s = 0;
    int n = 0;
    for (auto e : c.edges()) {
      const auto h = c.halfedge_handle(e, 0);
      const Vec3d d = c.point(c.to_vertex_handle(h)) - c.point(c.from_vertex_handle(h));
      const double a = std::atan2(std::abs(d[1]), std::abs(d[0]));
      s += std::min(a, M_PI / 2 - a);
      ++n;
    }
    return s / n * 180 / M_PI;
  };
  double sum_without = 0, sum_with = 0;
  for (unsigned seed : {7u, 8u})
    for (double turn : {0.0, 10.0}) {
      PolyMesh plain = sheared(seed, turn), aligned = sheared(seed, turn);
      const double before = mean_error_deg(plain);
      qc::orthogonalize_cage(plain, index, {});
      qc::OrthogonalizeOptions o;
      o.field = &field;
      qc::orthogonalize_cage(aligned, index, o);
      const double without = mean_error_deg(plain), with = mean_error_deg(aligned);
      std::printf("jittered grid (seed %u, turned %.0f deg): edge error %.2f deg, orthogonalized %.3f, with the field %.3f\n",
                  seed, turn, before, without, with);
      EXPECT_LT(without, before) << seed << " " << turn;
      EXPECT_LT(with, without) << seed << " " << turn;
      sum_without += without;
      sum_with += with;
    }
  EXPECT_LT(sum_with, 0.85 * sum_without);  // measured 0.74
}

TEST(Relaxation, BoundaryVerticesStayOnTheBoundaryOrFixed) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = quad_grid_polymesh(4, 1.0);
  // Move one boundary vertex along the boundary: it slides back toward the midpoint.
  const qc::VertexHandle b(2);  // (2, 0)
  cage.point(b) = Vec3d(2.3, 0, 0);
  PolyMesh fixed_cage = cage;
  qc::CageRelaxOptions o;
  o.iterations = 40;
  qc::relax_cage(cage, index, o);
  EXPECT_NEAR(cage.point(b)[1], 0.0, 1e-12);
  EXPECT_NEAR(cage.point(b)[0], 2.0, 0.02);
  o.feature_mode = qc::CageRelaxOptions::FeatureMode::Fixed;
  const qc::CageRelaxStats st = qc::relax_cage(fixed_cage, index, o);
  EXPECT_EQ(st.feature_sliding, 0);
  EXPECT_EQ(fixed_cage.point(b), Vec3d(2.3, 0, 0));
}

TEST(Relaxation, TVertexMovesToTheMidpointAndIrregularStaysFixed) {
  // Two cells [0,1]x[0,1] and [0,1]x[1,2] on the left of a tall cell [1,2]x[0,2] whose left side
  // contains (1,1): a T-vertex. Displace it to (1, 1.3): it must return toward y = 1.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh m;
  auto P = [&](double x, double y) { return m.add_vertex(Vec3d(x, y, 0)); };
  auto v00 = P(0, 0), v10 = P(1, 0), v20 = P(2, 0), v01 = P(0, 1), v11 = P(1, 1.3), v02 = P(0, 2), v12 = P(1, 2),
       v22 = P(2, 2);
  using VL = std::vector<qc::VertexHandle>;
  m.add_face(VL{v00, v10, v11, v01});
  m.add_face(VL{v01, v11, v12, v02});
  m.add_face(VL{v10, v20, v22, v12, v11});
  // (1,1) is interior: its three edges, to (1,0), (1,2) and (0,1), each have two faces.
  ASSERT_FALSE(m.is_boundary(v11));
  qc::CageRelaxOptions o;
  o.iterations = 60;
  o.corners.flat_tolerance_deg = 25;
  const qc::CageRelaxStats st = qc::relax_cage(m, index, o);
  EXPECT_EQ(st.t_vertices, 1);
  EXPECT_NEAR(m.point(v11)[1], 1.0, 0.05);
  EXPECT_NEAR(m.point(v11)[0], 1.0, 1e-12);
}

/// A cylinder x^2 + y^2 = r^2, z in [0, H], finely triangulated (the surface M).
qc::TriMesh cylinder(double r, double H, int nu, int nv) {
  qc::TriMesh m;
  std::vector<qc::VertexHandle> v;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double a = 2 * M_PI * i / nu;
      v.push_back(m.add_vertex(Vec3d(r * std::cos(a), r * std::sin(a), H * j / nv)));
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int i2 = (i + 1) % nu;
      m.add_face(v[j * nu + i], v[j * nu + i2], v[(j + 1) * nu + i2]);
      m.add_face(v[j * nu + i], v[(j + 1) * nu + i2], v[(j + 1) * nu + i]);
    }
  return m;
}

/// A cage of nu × nv quads around the cylinder M (radius r, height H), interior vertices jittered
/// by up to `amp` cells in the tangent directions (Lcg seed), then projected onto M.
PolyMesh jittered_cylinder_cage(const qc::SurfaceIndex& M, double r, double H, int nu, int nv, double amp,
                                std::uint64_t seed) {
  PolyMesh cage;
  std::vector<qc::VertexHandle> v;
  Lcg rng{seed};
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      double a = 2 * M_PI * i / nu, z = H * j / nv;
      if (j > 0 && j < nv) {
        a += amp * (2 * M_PI / nu) * rng.next();
        z += amp * (H / nv) * rng.next();
      }
      v.push_back(cage.add_vertex(M.closest(Vec3d(r * std::cos(a), r * std::sin(a), z)).point));
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int i2 = (i + 1) % nu;
      cage.add_face({v[j * nu + i], v[j * nu + i2], v[(j + 1) * nu + i2], v[(j + 1) * nu + i]});
    }
  return cage;
}

TEST(Relaxation, CurvedSurfaceStaysOnMAndImproves) {
  const double r = 1.0, H = 2.0;
  const qc::TriMesh M = cylinder(r, H, 256, 32);
  const qc::SurfaceIndex index(M);
  // Quad cage: 24 around x 8 up, vertices on the fine cylinder's circles (projected), jittered in
  // the tangent directions then projected back.
  PolyMesh cage = jittered_cylinder_cage(index, r, H, 24, 8, 0.3, 777);
  const double before = mean_angle_deviation(cage);
  qc::CageRelaxOptions o;
  o.iterations = 30;
  qc::relax_cage(cage, index, o);
  const double after = mean_angle_deviation(cage);
  EXPECT_LT(after, before / 3.0) << "before " << before << " after " << after;
  for (auto vh : cage.vertices()) {
    EXPECT_LE(index.closest(cage.point(vh)).distance, 1e-9);
    const Vec3d p = cage.point(vh);
    EXPECT_GE(p[2], -1e-12);
    EXPECT_LE(p[2], H + 1e-12);
  }
}

TEST(Orthogonalize, SameResultForAnyThreadCount) {
  // The colours of the sweep run in parallel (relaxation.cpp): one and two threads must give the
  // same positions bit for bit. The cages are large enough (> 256 free vertices per colour) for
  // parallel_for to split them: a curved one (normals and back-projection onto a cylinder), and
  // a planar grid under a constant field (the per-edge frame cache).
  const qc::TriMesh cyl = cylinder(1.0, 2.0, 256, 64);
  const qc::SurfaceIndex cyl_index(cyl);
  const qc::TriMesh plane = plane_square();
  const qc::SurfaceIndex plane_index(plane);
  std::vector<qc::Frame> frames(plane.n_vertices());
  const qc::CrossField field = qc::CrossField::from_vertex_frames(plane, frames);
  struct Case {
    const char* name;
    PolyMesh cage;
    const qc::SurfaceIndex* M;
    const qc::CrossField* field;
    int colours;  // greedy colouring of the free vertices (-1: not checked)
  };
  std::vector<Case> cases;
  cases.push_back({"cylinder", jittered_cylinder_cage(cyl_index, 1.0, 2.0, 96, 48, 0.3, 4242), &cyl_index, nullptr, -1});
  // Row-major grid: greedy colouring in index order gives the 2 × 2 pattern.
  cases.push_back({"grid with field", jittered_grid(64, 0.25, 5), &plane_index, &field, 4});
  for (const Case& c : cases) {
    PolyMesh one = c.cage, two = c.cage;
    qc::OrthogonalizeOptions o;
    o.field = c.field;
    o.threads = 1;
    const qc::OrthogonalizeStats s1 = qc::orthogonalize_cage(one, *c.M, o);
    o.threads = 2;
    const qc::OrthogonalizeStats s2 = qc::orthogonalize_cage(two, *c.M, o);
    EXPECT_GT(s1.free_vertices, 4 * 256) << c.name;
    if (c.colours > 0) {
      EXPECT_EQ(s1.colours, c.colours) << c.name;
    }
    EXPECT_EQ(s1.colours, s2.colours) << c.name;
    EXPECT_EQ(s1.sweeps, s2.sweeps) << c.name;
    EXPECT_GT(s1.sweeps, 1) << c.name;
    EXPECT_EQ(s1.mean_deviation_after_deg, s2.mean_deviation_after_deg) << c.name;
    EXPECT_LT(s1.mean_deviation_after_deg, 0.7 * s1.mean_deviation_before_deg)
        << c.name << ": " << s1.mean_deviation_before_deg << " -> " << s1.mean_deviation_after_deg;
    int differ = 0, moved = 0;
    for (auto v : one.vertices()) {
      differ += one.point(v) != two.point(v);
      moved += one.point(v) != c.cage.point(v);
    }
    EXPECT_EQ(differ, 0) << c.name;
    EXPECT_GT(moved, s1.free_vertices / 2) << c.name;
    std::printf("%s: %d free vertices, %d colours, %d sweeps, mean deviation %.2f -> %.2f deg\n", c.name,
                s1.free_vertices, s1.colours, s1.sweeps, s1.mean_deviation_before_deg, s1.mean_deviation_after_deg);
  }
}

TEST(Relaxation, SameResultForAnyThreadCount) {
  // The per-face states and the Jacobi steps run in parallel (relaxation.cpp): one and two
  // threads must give the same positions bit for bit, on a cage large enough (> 256 vertices and
  // faces) for parallel_for to split the loops, curved (normals and back-projection onto M).
  const qc::TriMesh cyl = cylinder(1.0, 2.0, 256, 64);
  const qc::SurfaceIndex index(cyl);
  const PolyMesh start = jittered_cylinder_cage(index, 1.0, 2.0, 96, 48, 0.3, 99);
  PolyMesh one = start, two = start;
  qc::CageRelaxOptions o;
  o.threads = 1;
  const qc::CageRelaxStats s1 = qc::relax_cage(one, index, o);
  o.threads = 2;
  const qc::CageRelaxStats s2 = qc::relax_cage(two, index, o);
  EXPECT_GT(start.n_faces(), 4u * 256u);
  EXPECT_EQ(s1.iterations, s2.iterations);
  EXPECT_EQ(s1.reverted, s2.reverted);
  EXPECT_EQ(s1.last_max_move, s2.last_max_move);
  int differ = 0, moved = 0;
  for (auto v : one.vertices()) {
    differ += one.point(v) != two.point(v);
    moved += one.point(v) != start.point(v);
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(moved, static_cast<int>(start.n_vertices()) / 2);
  EXPECT_LT(mean_angle_deviation(one), 0.5 * mean_angle_deviation(start));
}

TEST(Relaxation, RejectsBadOptions) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = quad_grid_polymesh(2, 1.0);
  qc::CageRelaxOptions o;
  o.step = 0.0;
  EXPECT_THROW(qc::relax_cage(cage, index, o), qc::UsageError);
  o.step = 0.5;
  o.iterations = -1;
  EXPECT_THROW(qc::relax_cage(cage, index, o), qc::UsageError);
  o.iterations = 10;
  o.threads = -1;
  EXPECT_THROW(qc::relax_cage(cage, index, o), qc::UsageError);
}

}  // namespace
