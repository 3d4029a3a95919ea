// Tests for remesh/post/postprocess: the structural and the smoothing phases in their order, on a
// damaged planar grid and on damaged torus cages.
#include "remesh/post/postprocess.h"
#include "support/planar_fixtures.h"

#include "core/errors.h"
#include "testing/shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <vector>

namespace {

using qc::test::CageBuilder;
using qc::test::count_faces_with;
using qc::test::plane_square;
using qc::PolyMesh;
using qc::Vec3d;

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
  const qc::StructureStats st = qc::postprocess_structure(cage, index, {});
  const qc::SmoothingStats sm = qc::postprocess_smoothing(cage, index, {});
  EXPECT_EQ(st.faces_before, 37);
  EXPECT_EQ(st.merge.merges + st.merge.pair_merges, 3);
  EXPECT_EQ(st.split.splits, 1);
  EXPECT_EQ(st.extend.sequences_met, 1);  // the two T-vertices left by the L split are connected
  EXPECT_EQ(st.faces_after, 36);
  EXPECT_EQ(sm.faces_after, 36);
  EXPECT_EQ(sm.quads_after, 36);
  EXPECT_EQ(sm.t_vertices_after, 0);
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

// ---------------------------------------------------------------------------------------------
// Generated curved surfaces (testing/shapes.h): a torus cage damaged like a raw extraction result.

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

/// Mean |corner − 90°| (degrees, 3D) over the quads of m that `counted` admits (all by default).
double mean_quad_angle_deviation(const PolyMesh& m,
                                 const std::function<bool(qc::FaceHandle)>& counted = [](qc::FaceHandle) { return true; }) {
  double s = 0;
  int n = 0;
  for (auto f : m.faces()) {
    if (m.valence(f) != 4 || !counted(f)) continue;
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
  const qc::StructureStats st = qc::postprocess_structure(cage, M, {});
  const qc::SmoothingStats sm = qc::postprocess_smoothing(cage, M, {});
  expect_valid_torus(cage);
  const int merges = st.merge.merges + st.merge.pair_merges;
  EXPECT_GT(merges, 0);
  EXPECT_GT(st.t_vertices_before, 0);
  // Every triangle pair is merged back and every merged pair re-split: the 768 cells return.
  EXPECT_NEAR(sm.faces_after, tc.cells, 0.02 * tc.cells);
  EXPECT_GE(sm.quads_after, 0.98 * sm.faces_after);
  EXPECT_LE(sm.t_vertices_after, st.t_vertices_before / 4);
  EXPECT_EQ(st.split.nonconvex_after, 0);
  const double dev_after = mean_quad_angle_deviation(cage);
  EXPECT_LT(dev_after, dev_before) << dev_before << " -> " << dev_after;
  for (auto vh : cage.vertices()) EXPECT_LE(M.closest(cage.point(vh)).distance, 1e-9);
  std::printf("[ measured ] torus 48x16: faces %d -> %d, quads %d, T %d -> %d, merges %d, mean angle dev %.2f -> %.2f deg\n",
              st.faces_before, sm.faces_after, sm.quads_after, st.t_vertices_before, sm.t_vertices_after, merges,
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
    qc::postprocess_structure(tc.cage, M, o);
    const qc::SmoothingStats st = qc::postprocess_smoothing(tc.cage, M, o);
    SCOPED_TRACE(seed);
    expect_valid_torus(tc.cage);
    EXPECT_LE(std::abs(st.faces_after - o.target_faces), 0.05 * o.target_faces);
    for (auto vh : tc.cage.vertices()) EXPECT_LE(M.closest(tc.cage.point(vh)).distance, 1e-9);
  }
}

TEST(PostprocessCurved, TheOrthogonalizationRunsAgainWhereTheRefinementChangedTheCage) {
  // A coarse torus cage sags up to r (1 − cos(π/8)) = 0.053 (0.7% of the diagonal): the fidelity
  // refinement splits faces, and the vertices it adds or re-connects are squared again; the rest
  // keep the positions the first orthogonalization gave them.
  const qc::AnalyticShape torus = qc::make_torus(2.0, 0.7, {.samples = 6000, .seed = 3});
  const qc::SurfaceIndex M(torus.mesh);
  auto smoothed = [&](bool again, qc::SmoothingStats* st) {
    TorusCage tc = damaged_torus(M, 2.0, 0.7, 24, 8, 0.15, 0.0, 0.0, 7);
    qc::PostprocessOptions o;
    o.orthogonalize_refined = again;
    o.fidelity_options.max_added_fraction = 0.08;
    *st = qc::postprocess_smoothing(tc.cage, M, o);
    return tc.cage;
  };
  qc::SmoothingStats with, without;
  const PolyMesh a = smoothed(true, &with), b = smoothed(false, &without);
  ASSERT_GT(with.fidelity.faces_added, 0);
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  EXPECT_EQ(without.reorthogonalized, 0);
  EXPECT_GT(with.reorthogonalized, 0);
  EXPECT_LT(with.reorthogonalized, static_cast<int>(a.n_vertices()) / 3);
  int moved = 0;
  for (auto v : a.vertices()) moved += a.point(v) != b.point(v) ? 1 : 0;
  EXPECT_GT(moved, 0);
  EXPECT_LE(moved, with.reorthogonalized);
  // Over the quads with a moved corner (the same faces in both: only positions differ).
  auto local_deviation = [&](const PolyMesh& m) {
    return mean_quad_angle_deviation(m, [&](qc::FaceHandle f) {
      for (auto v : m.fv_range(f))
        if (a.point(v) != b.point(v)) return true;
      return false;
    });
  };
  const double dev_with = local_deviation(a), dev_without = local_deviation(b);
  EXPECT_LT(dev_with, dev_without - 0.05);  // measured 5.61 -> 5.54°
  EXPECT_LT(mean_quad_angle_deviation(a), mean_quad_angle_deviation(b));
  for (auto vh : a.vertices()) EXPECT_LE(M.closest(a.point(vh)).distance, 1e-9);
  std::printf("[ measured ] torus 24x8: %d faces added, %d vertices changed, %d moved, angle dev at them %.3f -> %.3f deg\n",
              with.fidelity.faces_added, with.reorthogonalized, moved, dev_without, dev_with);
}

}  // namespace curved

}  // namespace
