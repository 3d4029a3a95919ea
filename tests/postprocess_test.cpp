// Tests for remesh/postprocess: merging and splitting (§3.4.1), the whole post-processing chain and
// face-count control, on hand-built planar cages lying on a planar SurfaceIndex mesh.
#include "remesh/post/postprocess.h"
#include "support/planar_fixtures.h"

#include "core/errors.h"
#include "testing/shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <vector>

namespace {

using qc::test::CageBuilder;
using qc::test::plane_square;
using qc::PolyMesh;
using qc::Vec3d;

/// Geometric corner angles (non-flat) of a face, in degrees.
std::vector<double> geometric_angles_deg(const PolyMesh& m, qc::FaceHandle f, const qc::SurfaceIndex& index) {
  qc::CageGeometry geo(m, &index);
  std::vector<double> out;
  for (auto h : m.fh_range(f)) {
    const double a = geo.corner_angle(h) * 180.0 / M_PI;
    if (std::abs(a - 180.0) > 1e-6) out.push_back(a);
  }
  return out;
}

int count_faces_with(const PolyMesh& m, int n) {
  int c = 0;
  for (auto f : m.faces()) c += static_cast<int>(m.valence(f)) == n ? 1 : 0;
  return c;
}

TEST(Merge, TwoTrianglesBecomeARectangle) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {2, 0}, {2, 1}});
  b.face({{0, 0}, {2, 1}, {0, 1}});
  PolyMesh cage = b.mesh;
  const qc::MergeStats st = qc::merge_faces(cage, index, {});
  EXPECT_EQ(st.merges, 1);
  ASSERT_EQ(cage.n_faces(), 1u);
  EXPECT_EQ(cage.valence(*cage.faces().begin()), 4u);
  for (double a : geometric_angles_deg(cage, *cage.faces().begin(), index)) EXPECT_NEAR(a, 90.0, 1e-9);
}

TEST(Merge, DoesNotCreateANonConvexFace) {
  // A dart: triangles (A,B,D) and (B,C,D) merge into a quad with a reflex corner at D.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {2, 1}, {0.5, 1}});
  b.face({{2, 1}, {0, 2}, {0.5, 1}});
  PolyMesh cage = b.mesh;
  const qc::MergeStats st = qc::merge_faces(cage, index, {});
  EXPECT_EQ(st.merges, 0);
  EXPECT_EQ(cage.n_faces(), 2u);
}

TEST(Merge, NeverAcrossACrease) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  for (const char* name : {qc::prop::kFeatureEdge, qc::prop::kCreaseSharpness}) {
    CageBuilder b;
    b.face({{0, 0}, {2, 0}, {2, 1}});
    b.face({{0, 0}, {2, 1}, {0, 1}});
    PolyMesh cage = b.mesh;
    const qc::VertexHandle a = b.v(0, 0), c = b.v(2, 1);
    const qc::EdgeHandle diag = cage.edge_handle(cage.find_halfedge(a, c));
    if (std::string(name) == qc::prop::kFeatureEdge) {
      OpenMesh::EPropHandleT<bool> fe;
      cage.add_property(fe, name);
      for (auto e : cage.edges()) cage.property(fe, e) = false;
      cage.property(fe, diag) = true;
    } else {
      OpenMesh::EPropHandleT<double> cs;
      cage.add_property(cs, name);
      for (auto e : cage.edges()) cage.property(cs, e) = 0.0;
      cage.property(cs, diag) = 2.0;
    }
    const qc::MergeStats st = qc::merge_faces(cage, index, {});
    EXPECT_EQ(st.merges, 0) << name;
    EXPECT_EQ(cage.n_faces(), 2u) << name;
  }
}

TEST(Merge, TwoSquaresStayApart) {
  // Equal quality (both faces and the 2:1 merged rectangle are perfect): no merge.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  b.face({{1, 0}, {2, 0}, {2, 1}, {1, 1}});
  PolyMesh cage = b.mesh;
  EXPECT_EQ(qc::merge_faces(cage, index, {}).merges, 0);
  EXPECT_EQ(cage.n_faces(), 2u);
}

TEST(Split, LShapedHexagonBecomesTwoRectangles) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
  PolyMesh cage = b.mesh;
  const qc::FaceSplitStats st = qc::split_nonconvex_faces(cage, index, {});
  EXPECT_EQ(st.nonconvex_before, 1);
  EXPECT_EQ(st.nonconvex_after, 0);
  EXPECT_EQ(st.splits, 1);
  EXPECT_EQ(st.vertices_added, 1);  // the split point on the opposite edge
  ASSERT_EQ(cage.n_faces(), 2u);
  double area = 0;
  for (auto f : cage.faces()) {
    const std::vector<double> a = geometric_angles_deg(cage, f, index);
    ASSERT_EQ(a.size(), 4u);  // a rectangle (the reflex vertex is now a flat corner of one part)
    for (double x : a) EXPECT_NEAR(x, 90.0, 1e-9);
    Vec3d s(0, 0, 0);
    for (auto h : cage.fh_range(f)) s += OpenMesh::cross(cage.point(cage.from_vertex_handle(h)), cage.point(cage.to_vertex_handle(h)));
    area += 0.5 * s.norm();
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
  // The new vertex lies on the boundary of the L, halfway along an edge of length 2.
  bool found = false;
  for (auto v : cage.vertices()) {
    const Vec3d p = cage.point(v);
    if ((std::abs(p[0] - 1) < 1e-12 && std::abs(p[1]) < 1e-12) || (std::abs(p[0]) < 1e-12 && std::abs(p[1] - 1) < 1e-12))
      found = true;
  }
  EXPECT_TRUE(found);
}

TEST(Split, UsesAnExistingVertexWhenTheChordEndsThere) {
  // L-shaped octagon of grid vertices: the split chord (1,1)-(0,1) needs no new vertex.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}, {0, 1}});
  PolyMesh cage = b.mesh;
  const qc::FaceSplitStats st = qc::split_nonconvex_faces(cage, index, {});
  EXPECT_EQ(st.splits, 1);
  EXPECT_EQ(st.vertices_added, 0);
  EXPECT_EQ(st.nonconvex_after, 0);
  EXPECT_EQ(cage.n_vertices(), 8u);
  for (auto f : cage.faces())
    for (double x : geometric_angles_deg(cage, f, index)) EXPECT_NEAR(x, 90.0, 1e-9);
}

/// n x n unit cells; cells listed in `tri` are split by a diagonal, the L of cells (1,3), (2,3),
/// (1,4) is one octagonal face.
PolyMesh damaged_grid(int n) {
  CageBuilder b;
  auto is = [](int i, int j, int a, int c) { return i == a && j == c; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (is(i, j, 1, 3) || is(i, j, 2, 3) || is(i, j, 1, 4)) continue;
      if (is(i, j, 1, 1) || is(i, j, 4, 1)) {
        b.face({{1.0 * i, 1.0 * j}, {i + 1.0, 1.0 * j}, {i + 1.0, j + 1.0}});
        b.face({{1.0 * i, 1.0 * j}, {i + 1.0, j + 1.0}, {1.0 * i, j + 1.0}});
      } else if (is(i, j, 3, 4)) {
        b.face({{1.0 * i, 1.0 * j}, {i + 1.0, 1.0 * j}, {1.0 * i, j + 1.0}});
        b.face({{i + 1.0, 1.0 * j}, {i + 1.0, j + 1.0}, {1.0 * i, j + 1.0}});
      } else {
        b.face({{1.0 * i, 1.0 * j}, {i + 1.0, 1.0 * j}, {i + 1.0, j + 1.0}, {1.0 * i, j + 1.0}});
      }
    }
  b.face({{1, 3}, {2, 3}, {3, 3}, {3, 4}, {2, 4}, {2, 5}, {1, 5}, {1, 4}});
  return b.mesh;
}

TEST(Postprocess, RepairsADamagedGridIntoTheRegularGrid) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = damaged_grid(6);
  ASSERT_EQ(cage.n_faces(), 37u);  // 36 - 3 (L) + 1 (L) + 3 (extra triangles)
  const qc::PostprocessStats st = qc::postprocess(cage, index, {});
  EXPECT_EQ(st.faces_before, 37);
  EXPECT_EQ(st.merges, 3);
  EXPECT_EQ(st.splits, 1);
  EXPECT_EQ(st.t_met, 1);  // the two T-vertices left by the L split are connected
  EXPECT_EQ(st.faces_after, 36);
  EXPECT_EQ(st.quads_after, 36);
  EXPECT_EQ(st.t_vertices_after, 0);
  EXPECT_EQ(count_faces_with(cage, 4), 36);
  EXPECT_EQ(cage.n_vertices(), 49u);
  // Relaxation leaves the regular grid where it is.
  for (auto v : cage.vertices()) {
    const Vec3d p = cage.point(v);
    EXPECT_NEAR(p[0], std::round(p[0]), 1e-9);
    EXPECT_NEAR(p[1], std::round(p[1]), 1e-9);
  }
  OpenMesh::VPropHandleT<bool> tv;
  ASSERT_TRUE(cage.get_property_handle(tv, qc::prop::kTVertex));
  EXPECT_GE(st.seconds_total, 0.0);
}

PolyMesh grid(int n, double h) {
  CageBuilder b;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) b.face({{i * h, j * h}, {(i + 1) * h, j * h}, {(i + 1) * h, (j + 1) * h}, {i * h, (j + 1) * h}});
  return b.mesh;
}

TEST(AdjustFaceCount, InsertsSequencesUpToTheTarget) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = grid(10, 1.0);
  const qc::AdjustStats st = qc::adjust_face_count(cage, index, 120, {});
  EXPECT_EQ(st.faces_before, 100);
  EXPECT_TRUE(st.within_tolerance);
  EXPECT_NEAR(st.faces_after, 120, 1);
  EXPECT_EQ(st.sequences_inserted, 2);  // two full columns of 10 splits each
  EXPECT_EQ(count_faces_with(cage, 4), st.faces_after);
}

TEST(AdjustFaceCount, RemovesChainsDownToTheTarget) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = grid(10, 1.0);
  const qc::AdjustStats st = qc::adjust_face_count(cage, index, 80, {});
  EXPECT_TRUE(st.within_tolerance);
  EXPECT_NEAR(st.faces_after, 80, 1);
  EXPECT_EQ(count_faces_with(cage, 4), st.faces_after);  // boundary-to-boundary chains: all quads
  // Area is preserved.
  double area = 0;
  for (auto f : cage.faces()) {
    Vec3d s(0, 0, 0);
    for (auto h : cage.fh_range(f)) s += OpenMesh::cross(cage.point(cage.from_vertex_handle(h)), cage.point(cage.to_vertex_handle(h)));
    area += 0.5 * s.norm();
  }
  EXPECT_NEAR(area, 100.0, 1e-9);
}

TEST(AdjustFaceCount, SkipBeyondLeavesAFarCountAlone) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  qc::AdjustOptions o;
  o.skip_beyond = 0.1;
  // 100 faces for 80: 25% off, beyond 10% -> untouched.
  PolyMesh cage = grid(10, 1.0);
  const qc::AdjustStats far = qc::adjust_face_count(cage, index, 80, o);
  EXPECT_TRUE(far.skipped);
  EXPECT_FALSE(far.within_tolerance);
  EXPECT_EQ(far.faces_after, 100);
  EXPECT_EQ(cage.n_faces(), 100u);
  // 100 faces for 92: 8.7% off, within 10% -> adjusted as without the option.
  PolyMesh near_cage = grid(10, 1.0);
  const qc::AdjustStats near = qc::adjust_face_count(near_cage, index, 92, o);
  EXPECT_FALSE(near.skipped);
  EXPECT_TRUE(near.within_tolerance);
  EXPECT_NEAR(near.faces_after, 92, 5);
  EXPECT_LT(near.faces_after, 100);
  o.skip_beyond = -1;
  EXPECT_THROW(qc::adjust_face_count(cage, index, 80, o), qc::UsageError);
}

TEST(AdjustFaceCount, IsotropicRatio) {
  EXPECT_EQ(qc::isotropic_vertices_for_target(10000, 8000, 6000), 7500);
  EXPECT_EQ(qc::isotropic_vertices_for_target(10000, 1000, 100000), 80000);  // clamped to 8x
  EXPECT_THROW(qc::isotropic_vertices_for_target(0, 10, 10), qc::UsageError);
}

TEST(Postprocess, TargetFacesWithinFivePercent) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  for (int target : {90, 115, 130}) {
    PolyMesh cage = grid(10, 1.0);
    qc::PostprocessOptions o;
    o.target_faces = target;
    const qc::PostprocessStats st = qc::postprocess(cage, index, o);
    EXPECT_LE(std::abs(st.faces_after - target), 0.05 * target) << target;
    EXPECT_GE(st.quads_after, st.faces_after * 0.9) << target;
  }
}

// ---------------------------------------------------------------------------------------------
// Generated curved surfaces (remesh/shapes.h): a torus cage damaged like a raw extraction result.

namespace curved {

struct TorusCage {
  PolyMesh cage;
  int cells = 0;
};

/// nu x nv cage of the torus (R, r) with vertices jittered tangentially (fraction `jitter` of a cell)
/// and projected onto M; a fraction `tri` of the cells is split into two triangles by a random
/// diagonal and a fraction `pair` of horizontal cell pairs is merged (two T-vertices each).
TorusCage damaged_torus(const qc::SurfaceIndex& M, double R, double r, int nu, int nv, double jitter, double tri,
                        double pair, std::uint64_t seed) {
  qc::ShapeRng rng(seed);
  TorusCage out;
  std::vector<qc::VertexHandle> v(nu * nv);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double u = 2 * M_PI * (i + jitter * rng.uniform(-1, 1)) / nu;
      const double w = 2 * M_PI * (j + jitter * rng.uniform(-1, 1)) / nv;
      const Vec3d p((R + r * std::cos(w)) * std::cos(u), (R + r * std::cos(w)) * std::sin(u), r * std::sin(w));
      v[j * nu + i] = out.cage.add_vertex(M.closest(p).point);
    }
  auto id = [&](int i, int j) { return v[((j + nv) % nv) * nu + ((i + nu) % nu)]; };
  using VL = std::vector<qc::VertexHandle>;
  std::vector<char> used(nu * nv, 0);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      if (used[j * nu + i]) continue;
      const double x = rng.uniform();
      if (x < pair && i + 1 < nu && !used[j * nu + i + 1]) {
        used[j * nu + i] = used[j * nu + i + 1] = 1;
        out.cage.add_face(VL{id(i, j), id(i + 1, j), id(i + 2, j), id(i + 2, j + 1), id(i + 1, j + 1), id(i, j + 1)});
      } else if (x < pair + tri) {
        used[j * nu + i] = 1;
        if (rng.uniform() < 0.5) {
          out.cage.add_face(VL{id(i, j), id(i + 1, j), id(i + 1, j + 1)});
          out.cage.add_face(VL{id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        } else {
          out.cage.add_face(VL{id(i, j), id(i + 1, j), id(i, j + 1)});
          out.cage.add_face(VL{id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
        }
      } else {
        used[j * nu + i] = 1;
        out.cage.add_face(VL{id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  out.cells = nu * nv;
  return out;
}

/// Checks the cage is a valid closed 2-manifold of genus 1 with simple faces (and, after
/// post-processing, no valence-2 vertex).
void expect_valid_torus(const PolyMesh& m, bool check_valence = true) {
  for (auto f : m.faces()) {
    std::vector<int> ids;
    for (auto vh : m.fv_range(f)) ids.push_back(vh.idx());
    ASSERT_GE(ids.size(), 3u);
    std::sort(ids.begin(), ids.end());
    EXPECT_TRUE(std::adjacent_find(ids.begin(), ids.end()) == ids.end()) << "face " << f.idx() << " repeats a vertex";
  }
  for (auto e : m.edges()) EXPECT_FALSE(m.is_boundary(e));
  if (check_valence) {
    for (auto vh : m.vertices()) {
      EXPECT_GE(m.valence(vh), 3u) << "vertex " << vh.idx();
    }
  }
  const long chi = static_cast<long>(m.n_vertices()) - static_cast<long>(m.n_edges()) + static_cast<long>(m.n_faces());
  EXPECT_EQ(chi, 0);
}

double mean_quad_angle_deviation(const PolyMesh& m) {
  double s = 0;
  int n = 0;
  for (auto f : m.faces()) {
    if (m.valence(f) != 4) continue;
    for (auto h : m.fh_range(f)) {
      const Vec3d p = m.point(m.from_vertex_handle(h)), c = m.point(m.to_vertex_handle(h)),
                  q = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
      const double d = OpenMesh::dot((p - c).normalized(), (q - c).normalized());
      s += std::abs(std::acos(std::clamp(d, -1.0, 1.0)) * 180.0 / M_PI - 90.0);
      ++n;
    }
  }
  return n ? s / n : 0.0;
}

TEST(PostprocessCurved, DamagedTorusCageIsRepaired) {
  const qc::AnalyticShape torus = qc::make_torus(2.0, 0.7, {.samples = 6000, .seed = 3});
  const qc::SurfaceIndex M(torus.mesh);
  TorusCage tc = damaged_torus(M, 2.0, 0.7, 48, 16, 0.1, 0.12, 0.04, 11);
  PolyMesh& cage = tc.cage;
  expect_valid_torus(cage, false);  // the generator may leave a valence-2 vertex between two merged pairs
  const double dev_before = mean_quad_angle_deviation(cage);
  const qc::PostprocessStats st = qc::postprocess(cage, M, {});
  expect_valid_torus(cage);
  EXPECT_GT(st.merges, 0);
  EXPECT_GT(st.t_vertices_before, 0);
  // Every triangle pair is merged back and every merged pair re-split: the 768 cells return.
  EXPECT_NEAR(st.faces_after, tc.cells, 0.02 * tc.cells);
  EXPECT_GE(st.quads_after, 0.98 * st.faces_after);
  EXPECT_LE(st.t_vertices_after, st.t_vertices_before / 4);
  EXPECT_EQ(st.split.nonconvex_after, 0);
  const double dev_after = mean_quad_angle_deviation(cage);
  EXPECT_LT(dev_after, dev_before) << dev_before << " -> " << dev_after;
  for (auto vh : cage.vertices()) EXPECT_LE(M.closest(cage.point(vh)).distance, 1e-9);
  std::printf("[ measured ] torus 48x16: faces %d -> %d, quads %d, T %d -> %d, merges %d, mean angle dev %.2f -> %.2f deg\n",
              st.faces_before, st.faces_after, st.quads_after, st.t_vertices_before, st.t_vertices_after, st.merges,
              dev_before, dev_after);
}

TEST(PostprocessCurved, HeavilyDamagedCagesStayManifold) {
  // Robustness: many triangles and merged pairs, strong jitter, several seeds, and a face target.
  const qc::AnalyticShape torus = qc::make_torus(2.0, 0.7, {.samples = 4000, .seed = 5});
  const qc::SurfaceIndex M(torus.mesh);
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    TorusCage tc = damaged_torus(M, 2.0, 0.7, 32, 12, 0.25, 0.35, 0.15, seed);
    qc::PostprocessOptions o;
    o.target_faces = seed % 2 ? 300 : 450;
    const qc::PostprocessStats st = qc::postprocess(tc.cage, M, o);
    SCOPED_TRACE(seed);
    expect_valid_torus(tc.cage);
    EXPECT_LE(std::abs(st.faces_after - o.target_faces), 0.05 * o.target_faces);
    for (auto vh : tc.cage.vertices()) EXPECT_LE(M.closest(tc.cage.point(vh)).distance, 1e-9);
  }
}

}  // namespace curved

}  // namespace

namespace {
/// Open cylinder x² + y² = 1, 0 <= z <= 2, as a triangle mesh (nu × nv cells, two triangles each)
/// or as a quad cage (nu × nv quads) with the same vertex rings.
/// Vertex rings i = 0..nu-1 (around), j = 0..nv (up) of the cylinder, added to m.
template <class Mesh>
std::vector<qc::VertexHandle> cylinder_rings(Mesh& m, int nu, int nv, double height = 2.0) {
  std::vector<qc::VertexHandle> v;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double a = 2 * M_PI * i / nu;
      v.push_back(m.add_vertex(Vec3d(std::cos(a), std::sin(a), height * j / nv)));
    }
  return v;
}
qc::TriMesh cylinder_tris(int nu, int nv, double height = 2.0) {
  qc::TriMesh m;
  const auto v = cylinder_rings(m, nu, nv, height);
  auto id = [&](int i, int j) { return v[static_cast<size_t>(j * nu + (i % nu))]; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}
PolyMesh cylinder_quads(int nu, int nv) {
  PolyMesh m;
  const auto v = cylinder_rings(m, nu, nv);
  auto id = [&](int i, int j) { return v[static_cast<size_t>(j * nu + (i % nu))]; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) m.add_face(std::vector<qc::VertexHandle>{id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return m;
}
}  // namespace

TEST(Fidelity, FarQuadsOnACylinderAreSplitAlongTheAxis) {
  // 8 quads around: each spans 45° of the unit circle, its centre is 1 − cos 22.5° = 0.076 from
  // the surface (2.2% of the diagonal 2√3). Splitting the circumferential sides (the longer
  // ones, 0.77 against 0.25) halves the span: 1 − cos 11.25° = 0.019 = 0.55% < 1%.
  const qc::TriMesh M = cylinder_tris(128, 8);
  const qc::SurfaceIndex index(M);
  PolyMesh cage = cylinder_quads(8, 8);
  qc::FidelityOptions o;
  o.max_distance = 0.01;
  // The face budget: 2% of 64 faces allows no full column; one column takes 8 more faces.
  {
    PolyMesh capped = cylinder_quads(8, 8);
    const qc::FidelityStats c = qc::refine_far_faces(capped, index, o);
    EXPECT_EQ(c.sequences, 0);
    EXPECT_EQ(capped.n_faces(), 64u);
  }
  o.max_added_fraction = 1.0;
  const qc::FidelityStats st = qc::refine_far_faces(cage, index, o);
  EXPECT_EQ(st.faces_over_before, 64);
  EXPECT_EQ(st.faces_over_after, 0);
  EXPECT_EQ(st.sequences, 8);  // one per column: each extends from boundary to boundary
  EXPECT_EQ(cage.n_faces(), 128u);
  EXPECT_EQ(count_faces_with(cage, 4), 128);
  for (auto v : cage.vertices()) {
    const Vec3d p = cage.point(v);
    EXPECT_NEAR(std::hypot(p[0], p[1]), 1.0, 1e-3);  // new vertices are projected onto M
  }
  // Off (0) changes nothing; bad options are rejected.
  PolyMesh same = cylinder_quads(8, 8);
  o.max_distance = 0;
  EXPECT_EQ(qc::refine_far_faces(same, index, o).sequences, 0);
  EXPECT_EQ(same.n_faces(), 64u);
  o.max_distance = -1;
  EXPECT_THROW(qc::refine_far_faces(same, index, o), qc::UsageError);
}

namespace {
/// Cylinder cage of two rows: 8 bottom vertices, then two rings of 16 (z = 0, 0.25, 0.5). The
/// bottom row's faces are T-faces (pentagons): their top side has a flat middle vertex, which
/// has valence 3 (a T-vertex). The top row is 16 quads.
PolyMesh cylinder_t_faces() {
  PolyMesh m;
  std::vector<qc::VertexHandle> bottom, mid, top;
  for (int i = 0; i < 8; ++i) {
    const double a = 2 * M_PI * i / 8;
    bottom.push_back(m.add_vertex(Vec3d(std::cos(a), std::sin(a), 0)));
  }
  for (int i = 0; i < 16; ++i) {
    const double a = 2 * M_PI * i / 16;
    mid.push_back(m.add_vertex(Vec3d(std::cos(a), std::sin(a), 0.25)));
    top.push_back(m.add_vertex(Vec3d(std::cos(a), std::sin(a), 0.5)));
  }
  for (int i = 0; i < 8; ++i)
    m.add_face(std::vector<qc::VertexHandle>{bottom[i], bottom[(i + 1) % 8], mid[(2 * i + 2) % 16], mid[2 * i + 1], mid[2 * i]});
  for (int i = 0; i < 16; ++i)
    m.add_face(std::vector<qc::VertexHandle>{mid[i], mid[(i + 1) % 16], top[(i + 1) % 16], top[i]});
  return m;
}

/// A unit sphere as a fine latitude-longitude triangle mesh (the reference surface).
qc::TriMesh uv_sphere(int nu, int nv) {
  qc::TriMesh m;
  std::vector<qc::VertexHandle> v;
  const auto south = m.add_vertex(Vec3d(0, 0, -1)), north = m.add_vertex(Vec3d(0, 0, 1));
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = M_PI * j / nv - M_PI / 2, ph = 2 * M_PI * i / nu;
      v.push_back(m.add_vertex(Vec3d(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th))));
    }
  auto id = [&](int i, int j) { return v[static_cast<size_t>((j - 1) * nu + (i % nu))]; };
  for (int i = 0; i < nu; ++i) {
    m.add_face(south, id(i + 1, 1), id(i, 1));
    m.add_face(north, id(i, nv - 1), id(i + 1, nv - 1));
    for (int j = 1; j + 1 < nv; ++j) {
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
  return m;
}
}  // namespace

TEST(Fidelity, AMidlineEndsAtTheFlatVertexInTheMiddleOfASide) {
  // The bottom T-faces span 45° (centre 0.076 from the surface, 3.7% of the diagonal 2.06): their
  // longer midline runs from the middle of the bottom arc to the T-vertex on the top side, which
  // then stops being a T-vertex. Every face ends a quad spanning 22.5° (0.019, 0.64% < 1%).
  const qc::TriMesh M = cylinder_tris(128, 4, 0.5);
  const qc::SurfaceIndex index(M);
  PolyMesh cage = cylinder_t_faces();
  qc::FidelityOptions o;
  o.max_distance = 0.01;
  o.max_added_fraction = 1.0;
  const qc::FidelityStats st = qc::refine_far_faces(cage, index, o);
  // The 8 T-faces, and top-row quads that are the closest fans to points of M under the T-faces'
  // top sides (the reference side charges the nearest face); splitting the T-faces clears them.
  EXPECT_GE(st.faces_over_before, 8);
  EXPECT_LE(st.faces_over_before, 16);
  EXPECT_EQ(st.faces_over_after, 0);
  EXPECT_EQ(st.sequences, 8);
  EXPECT_EQ(st.undone, 0);
  EXPECT_EQ(cage.n_faces(), 32u);
  EXPECT_EQ(count_faces_with(cage, 4), 32);
  EXPECT_EQ(cage.n_vertices(), 48u);  // 8 new vertices on the bottom boundary, none on the T side
  for (auto v : cage.vertices())
    if (!cage.is_boundary(v)) {
      EXPECT_EQ(cage.valence(v), 4u);
    }
}

TEST(Fidelity, FarTrianglesAreSplitIntoQuads) {
  // An octahedron inscribed in the unit sphere: each face's centre is 1 − 1/√3 = 0.42 from the
  // sphere (12% of the diagonal 2√3). The first split adds the midpoints of its sides, which are
  // then flat vertices on its neighbours' sides and are reused: 8 triangles → 24 quads around
  // 8 centres, one Catmull-Clark step projected onto the sphere.
  const qc::TriMesh M = uv_sphere(96, 48);
  const qc::SurfaceIndex index(M);
  PolyMesh cage;
  const Vec3d P[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<qc::VertexHandle> v;
  for (const Vec3d& p : P) v.push_back(cage.add_vertex(p));
  const int tris[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const auto& t : tris) ASSERT_TRUE(cage.add_face(v[t[0]], v[t[1]], v[t[2]]).is_valid());
  qc::FidelityOptions o;
  o.max_distance = 0.05;
  o.max_added_fraction = 4.0;
  const qc::FidelityStats st = qc::refine_far_faces(cage, index, o);
  EXPECT_EQ(st.faces_over_before, 8);
  EXPECT_EQ(st.faces_over_after, 0);
  EXPECT_EQ(st.sequences, 8);
  EXPECT_EQ(cage.n_faces(), 24u);
  EXPECT_EQ(count_faces_with(cage, 4), 24);
  EXPECT_EQ(cage.n_vertices(), 26u);  // 6 corners, 12 edge midpoints, 8 centres
  for (auto u : cage.vertices()) EXPECT_NEAR(cage.point(u).norm(), 1.0, 2e-3);  // all on M
}

TEST(Fidelity, AFarQuadIsWrittenWithTheDiagonalCloserToTheSurface) {
  // A non-planar quad over a saddle-free bump: two opposite corners lie on z = 0.2, the other two
  // on z = 0 of the reference "roof" (two planes meeting along the diagonal y = x). The fan from
  // a corner on the ridge follows the roof exactly; the other diagonal cuts 0.1 below the ridge.
  qc::TriMesh roof;
  const auto a = roof.add_vertex(Vec3d(0, 0, 0.2)), b = roof.add_vertex(Vec3d(1, 0, 0)),
             c = roof.add_vertex(Vec3d(1, 1, 0.2)), d = roof.add_vertex(Vec3d(0, 1, 0));
  roof.add_face(a, b, c);
  roof.add_face(a, c, d);
  const qc::SurfaceIndex index(roof);
  PolyMesh cage;
  const auto A = cage.add_vertex(Vec3d(0, 0, 0.2)), B = cage.add_vertex(Vec3d(1, 0, 0)),
             C = cage.add_vertex(Vec3d(1, 1, 0.2)), D = cage.add_vertex(Vec3d(0, 1, 0));
  // Listed from B: the fan (B, C, D), (B, D, A) uses the diagonal B–D, 0.1 below the ridge.
  const auto f = cage.add_face(std::vector<qc::VertexHandle>{B, C, D, A});
  cage.set_halfedge_handle(f, cage.find_halfedge(B, C));
  qc::FidelityOptions o;
  o.max_distance = 0.02;   // of the diagonal 1.43: 0.029; the B–D fan is ~0.1 off
  o.max_added_fraction = 0;  // no splits: only the written fan may change
  const qc::FidelityStats st = qc::refine_far_faces(cage, index, o);
  EXPECT_EQ(st.faces_over_before, 1);
  EXPECT_EQ(st.fans_rotated, 1);  // (the vertex centroid, 0.1 under the ridge, stays far)
  const auto h = cage.halfedge_handle(*cage.faces_begin());
  const auto first = cage.from_vertex_handle(h);
  EXPECT_TRUE(first == A || first == C);  // the fan now runs along the ridge A–C
}

TEST(Fidelity, APartOfTheSurfaceTheCageCutsOffChargesTheFaceNearest) {
  // M: the square [0, 2]² (a 40 × 40 grid) with one vertex at (0.7, 0.7) lifted to z = 0.3, a thin
  // spike. The cage: 2 × 2 flat quads. Every sample of the cage (centroids, edge midpoints, the
  // 1/8 grid of its fans) lies on the flat part of M, so only the reference side sees the spike:
  // its tip is 0.3 (10% of the diagonal) from the cage and charges the quad below it.
  qc::TriMesh M;
  const int n = 40;
  std::vector<qc::VertexHandle> g;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = 2.0 * i / n, y = 2.0 * j / n;
      g.push_back(M.add_vertex(Vec3d(x, y, i == 14 && j == 14 ? 0.3 : 0.0)));
    }
  auto id = [&](int i, int j) { return g[static_cast<size_t>(j * (n + 1) + i)]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      M.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      M.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) b.face({{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}});
  qc::FidelityOptions o;
  o.max_distance = 0.02;
  o.max_added_fraction = 1.0;
  const qc::FidelityStats st = qc::refine_far_faces(b.mesh, index, o);
  EXPECT_EQ(st.faces_charged_from_reference, 1);
  EXPECT_EQ(st.faces_over_before, 1);
  EXPECT_GE(st.sequences, 1);
  EXPECT_GT(b.mesh.n_faces(), 4u);
  // The charged quad is split into four around the spike's tip itself (session 6; a midline split
  // would leave the tip as far as before). The needle is thinner than any face, so the faces to
  // its tip stay far from M by their own samples.
  double nearest = 1e9;
  for (auto v : b.mesh.vertices()) nearest = std::min(nearest, (b.mesh.point(v) - Vec3d(0.7, 0.7, 0.3)).norm());
  EXPECT_LT(nearest, 1e-12);
}
