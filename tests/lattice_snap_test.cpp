// Tests of the lattice snapping stage: the position field is one consistent square lattice on a
// surface whose cross field has no singularity, snapping turns a fine mesh into lattice cells,
// the two sides of a part thinner than the spacing are kept apart, features stay exact, and bad
// options are refused.
#include "remesh/lattice_snap.h"

#include "core/errors.h"
#include "core/metrics.h"
#include "remesh/isotropic_remesh.h"
#include "remesh/pipeline.h"
#include "testing/shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace qc {
namespace {

/// A fine working mesh of `input` (isotropic, `vertices` vertices), its reference and cross field.
struct FineMesh {
  std::unique_ptr<ReferenceSurface> ref;
  CrossField field;
  TriMesh fine;
};

FineMesh make_setup(const TriMesh& input, int vertices) {
  FineMesh s;
  s.ref = std::make_unique<ReferenceSurface>(input);
  s.field = compute_cross_field(input, s.ref->features());
  IsotropicOptions io;
  io.target_vertices = vertices;
  s.fine = isotropic_remesh(*s.ref, io).mesh;
  return s;
}

/// The torus of radii 2 and 0.7 sampled with 4000 vertices.
TriMesh torus_input(std::uint64_t seed) {
  ShapeOptions so;
  so.samples = 4000;
  so.seed = seed;
  return make_torus(2.0, 0.7, so).mesh;
}

/// Distance of `d` from the nearest multiple of h.
double off_lattice(double d, double h) { return std::abs(d - h * std::round(d / h)); }

TEST(PositionField, TorusGetsOneConsistentLatticeNearEveryVertex) {
  // The torus's principal directions have no singularity: the field is regular, and the position
  // field must be one lattice, every edge of M' a whole number of cells along the field's axes
  // (within a small fraction of h where the tube bends the tangent planes) and every lattice
  // point within half a cell diagonal of its vertex.
  const TriMesh torus = torus_input(5);
  FineMesh s = make_setup(torus, 6000);
  LatticeOptions lo;
  lo.spacing_length = 0.25;
  int levels = 0;
  const std::vector<Vec3d> o = position_field(s.fine, s.field, lo, &levels);
  ASSERT_EQ(o.size(), s.fine.n_vertices());
  EXPECT_GE(levels, 5);
  const WorkingMeshProps P = WorkingMeshProps::get(s.fine);
  double worst_near = 0;
  int consistent = 0, edges = 0;
  for (VertexHandle v : s.fine.vertices()) {
    worst_near = std::max(worst_near, (o[v.idx()] - s.fine.point(v)).norm());
  }
  for (EdgeHandle e : s.fine.edges()) {
    const VertexHandle a = s.fine.from_vertex_handle(s.fine.halfedge_handle(e, 0));
    const VertexHandle b = s.fine.to_vertex_handle(s.fine.halfedge_handle(e, 0));
    const Frame f = s.field.frame_at(P.loc(s.fine, a));
    const Vec3d d = o[b.idx()] - o[a.idx()];
    ++edges;
    if (off_lattice(OpenMesh::dot(d, f.x), lo.spacing_length) < 0.15 * lo.spacing_length &&
        off_lattice(OpenMesh::dot(d, f.y), lo.spacing_length) < 0.15 * lo.spacing_length)
      ++consistent;
  }
  std::printf("torus position field: %d levels, %.4f of edges consistent, worst |o - p| %.3f h\n", levels,
              double(consistent) / edges, worst_near / lo.spacing_length);
  EXPECT_GT(double(consistent) / edges, 0.95);
  EXPECT_LT(worst_near, 0.75 * lo.spacing_length);
}

TEST(PositionField, SameForAnyThreadCount) {
  // The sweeps run colour by colour in parallel: one thread and three give the same lattice points.
  const TriMesh torus = torus_input(5);
  FineMesh s = make_setup(torus, 6000);
  LatticeOptions lo;
  lo.spacing_length = 0.25;
  lo.threads = 1;
  const std::vector<Vec3d> one = position_field(s.fine, s.field, lo);
  lo.threads = 3;
  const std::vector<Vec3d> three = position_field(s.fine, s.field, lo);
  ASSERT_EQ(one.size(), three.size());
  int differ = 0;
  for (size_t i = 0; i < one.size(); ++i) differ += one[i] != three[i] ? 1 : 0;
  EXPECT_EQ(differ, 0);
}

TEST(SnapToLattice, TorusBecomesCellsOfTheSpacing) {
  // After snapping, the edges are lattice steps (length h) and cell diagonals (h sqrt 2), and the
  // vertex count is the lattice's: area / h^2.
  const TriMesh torus = torus_input(6);
  FineMesh s = make_setup(torus, 6000);
  LatticeOptions lo;
  lo.spacing_length = 0.25;
  const LatticeStats st = snap_to_lattice(s.fine, s.field, *s.ref, lo);
  const double area = 4 * M_PI * M_PI * 2.0 * 0.7;
  std::printf("torus snapped: %d -> %d vertices (lattice %.0f), %d collapses, %d left\n", st.vertices_before,
              st.vertices_after, area / (lo.spacing_length * lo.spacing_length), st.collapses, st.shared_left);
  EXPECT_NEAR(st.vertices_after, area / (lo.spacing_length * lo.spacing_length), 0.08 * area / 0.0625);
  int steps = 0, diagonals = 0;
  for (EdgeHandle e : s.fine.edges()) {
    const double l = s.fine.calc_edge_length(e) / lo.spacing_length;
    if (std::abs(l - 1.0) < 0.2) ++steps;
    else if (std::abs(l - std::sqrt(2.0)) < 0.2) ++diagonals;
  }
  const double n = static_cast<double>(s.fine.n_edges());
  std::printf("edges: %.3f steps, %.3f diagonals\n", steps / n, diagonals / n);
  EXPECT_GT((steps + diagonals) / n, 0.9);
  EXPECT_GT(steps / n, 0.6);  // two steps per diagonal in a cell pair
  // Still a closed torus.
  const QualityReport q = compute_quality(to_raw_mesh(s.fine));
  EXPECT_EQ(q.genus, 1);
  EXPECT_EQ(q.boundary_loops, 0);
  EXPECT_EQ(q.nonmanifold_edges, 0);
}

TEST(SnapToLattice, ThinRodKeepsItsCrossSection) {
  // A rod 0.2 thick snapped with spacing 0.4 (10 lattice steps long): all around its
  // circumference the vertices share lattice points, but a collapse may not merge vertices whose
  // normals are more than ~100° apart, so about six lattice points stay around it (64 vertices);
  // without that rule the cross-section shrinks to three (33).
  ShapeOptions so;
  so.samples = 4000;
  so.seed = 7;
  const TriMesh rod = make_rounded_box(2.0, 0.1, 0.1, 0.05, so);
  int kept[2] = {0, 0};
  for (int rule = 0; rule < 2; ++rule) {
    FineMesh s = make_setup(rod, 6000);
    LatticeOptions lo;
    lo.spacing_length = 0.4;
    if (rule == 0) lo.min_normal_cos = -1.1;  // every pair allowed
    kept[rule] = snap_to_lattice(s.fine, s.field, *s.ref, lo).vertices_after;
    const QualityReport q = compute_quality(to_raw_mesh(s.fine));
    EXPECT_EQ(q.genus, 0);
    EXPECT_EQ(q.nonmanifold_edges, 0);
  }
  std::printf("rod: %d vertices with the normal rule, %d without\n", kept[1], kept[0]);
  EXPECT_GT(kept[1], 5 * 10);
  EXPECT_GT(kept[1], 1.5 * kept[0]);
}

TEST(SnapToLattice, BoxKeepsCornersAndCreases) {
  // Corners never move or disappear; curve vertices stay on their feature curve.
  ShapeOptions so;
  so.samples = 3000;
  so.seed = 8;
  const TriMesh box = make_rounded_box(1.0, 0.8, 0.6, 0.0, so);
  FineMesh s = make_setup(box, 5000);
  LatticeOptions lo;
  lo.spacing_length = 0.2;
  snap_to_lattice(s.fine, s.field, *s.ref, lo);
  const WorkingMeshProps P = WorkingMeshProps::get(s.fine);
  int corners = 0;
  double worst_curve = 0;
  for (VertexHandle v : s.fine.vertices()) {
    const Vec3d p = s.fine.point(v);
    const int at_extreme = (std::abs(std::abs(p[0]) - 1.0) < 1e-9) + (std::abs(std::abs(p[1]) - 0.8) < 1e-9) +
                           (std::abs(std::abs(p[2]) - 0.6) < 1e-9);
    if (P.kind(s.fine, v) == kFeatureCorner) {
      ++corners;
      EXPECT_EQ(at_extreme, 3);
    } else if (P.kind(s.fine, v) == kOnFeatureCurve) {
      worst_curve = std::max(worst_curve, at_extreme >= 2 ? 0.0 : 1.0);
    }
  }
  EXPECT_EQ(corners, 8);
  EXPECT_EQ(worst_curve, 0.0);
}

TEST(SnapToLattice, RefusesANonPositiveSpacing) {
  const AnalyticShape t = make_torus(2.0, 0.7, {});
  FineMesh s = make_setup(t.mesh, 1000);
  LatticeOptions lo;
  EXPECT_THROW(position_field(s.fine, s.field, lo), UsageError);
  lo.spacing_length = -1;
  EXPECT_THROW(snap_to_lattice(s.fine, s.field, *s.ref, lo), UsageError);
}

}  // namespace
}  // namespace qc
