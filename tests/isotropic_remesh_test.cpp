// Isotropic remeshing (paper §3.2) on generated meshes: vertex count within +-3%, triangle
// quality, two-sided Hausdorff distance, feature and boundary preservation, curvature adaptivity
// with omega > 0 (Eq. 1), M' contract (locations on M), determinism, option validation.
#include "core/errors.h"
#include "core/geometry.h"
#include "remesh/isotropic_remesh.h"
#include "testing/shapes.h"
#include "support/test_support.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>

using namespace qc;

namespace {
}  // namespace
#include "support/isotropic_checks.h"
using namespace qc::isotest;
namespace {

void expect_core_quality(const TriMesh& input, const IsotropicResult& r, int N, const char* what) {
  SCOPED_TRACE(what);
  const ReferenceSurface ref(input);
  const double diag = ref.diagonal();
  EXPECT_NEAR(r.mesh.n_vertices(), N, 0.03 * N);
  EXPECT_EQ(r.stats.vertices, static_cast<int>(r.mesh.n_vertices()));
  EXPECT_LE(fraction_min_angle_below(r.mesh, 30.0), 0.01);
  EXPECT_LT(hausdorff(input, r.mesh), 0.002 * diag);
  EXPECT_EQ(boundary_loops(r.mesh), boundary_loops(input));
  // M' contract: every vertex sits at its SurfaceLocation on M.
  const auto P = WorkingMeshProps::get(r.mesh);
  double worst = 0;
  for (auto v : r.mesh.vertices())
    worst = std::max(worst, (ref.point_at(P.loc(r.mesh, v)) - r.mesh.point(v)).norm());
  EXPECT_LT(worst, 1e-9 * diag);
}

}  // namespace

TEST(IsotropicRemesh, IrregularTorusHitsCountQualityAndDistance) {
  ShapeOptions so;
  so.samples = 3000;
  so.seed = 3;
  const TriMesh torus = make_torus(1.0, 0.35, so).mesh;
  // (At N = 800 the chord error of the coarse triangles alone exceeds 0.2% of the diagonal, so the
  // distance bound is checked from N = 2500 on.)
  for (int N : {800, 2500, 5000}) {
    IsotropicOptions o;
    o.target_vertices = N;
    const IsotropicResult r = isotropic_remesh(torus, o);
    if (N >= 2500) expect_core_quality(torus, r, N, ("torus N=" + std::to_string(N)).c_str());
    EXPECT_NEAR(r.mesh.n_vertices(), N, 0.03 * N);
    EXPECT_LE(fraction_min_angle_below(r.mesh, 30.0), 0.01);
    EXPECT_EQ(r.stats.feature_edges, 0);
    // Closed genus 1: chi = 0.
    EXPECT_EQ(static_cast<int>(r.mesh.n_vertices()) - static_cast<int>(r.mesh.n_edges()) +
                  static_cast<int>(r.mesh.n_faces()),
              0);
    ASSERT_FALSE(r.stats.passes.empty());
    EXPECT_EQ(r.stats.passes.back().vertices, r.stats.vertices);
  }
}

TEST(IsotropicRemesh, SharpBoxKeepsFeatureCurvesAndCorners) {
  ShapeOptions so;
  so.samples = 2500;
  so.seed = 5;
  const TriMesh box = make_rounded_box(1.0, 0.7, 0.5, 0.0, so);
  IsotropicOptions o;
  o.target_vertices = 1500;
  const IsotropicResult r = isotropic_remesh(box, o);
  expect_core_quality(box, r, 1500, "sharp box");
  const ReferenceSurface ref(box);
  ASSERT_EQ(ref.features().num_corners, 8);
  EXPECT_LT(feature_deviation(ref, r.mesh), 0.001 * ref.diagonal());
  EXPECT_EQ(r.stats.corners, 8);
  // The output's feature edges all lie on the box edges (|two coordinates| at their extremes).
  const auto P = WorkingMeshProps::get(r.mesh);
  for (auto e : r.mesh.edges()) {
    if (!P.is_feature(r.mesh, e)) continue;
    auto h = r.mesh.halfedge_handle(e, 0);
    const Vec3d mid = (r.mesh.point(r.mesh.from_vertex_handle(h)) + r.mesh.point(r.mesh.to_vertex_handle(h))) * 0.5;
    int extreme = 0;
    const Vec3d half(1.0, 0.7, 0.5);
    for (int k = 0; k < 3; ++k) extreme += std::abs(std::abs(mid[k]) - half[k]) < 1e-9;
    EXPECT_GE(extreme, 2) << "feature edge off the box edges at " << mid;
  }
}

TEST(IsotropicRemesh, CylinderKeepsBothBoundaryLoops) {
  ShapeOptions so;
  so.samples = 2500;
  so.seed = 9;
  const TriMesh cyl = make_cylinder(0.5, 2.0, so).mesh;
  IsotropicOptions o;
  o.target_vertices = 2500;  // boundary chords of the radius-0.5 circles sag < 0.1% of the diagonal
  const IsotropicResult r = isotropic_remesh(cyl, o);
  expect_core_quality(cyl, r, 2500, "cylinder");
  EXPECT_EQ(boundary_loops(r.mesh), 2);
  // Boundary vertices stay on the boundary circles z = 0 and z = 2 (radius 0.5 chords allowed).
  for (auto v : r.mesh.vertices()) {
    if (!r.mesh.is_boundary(v)) continue;
    const Vec3d p = r.mesh.point(v);
    EXPECT_LT(std::min(std::abs(p[2]), std::abs(p[2] - 2.0)), 1e-9);
  }
  const ReferenceSurface ref(cyl);
  EXPECT_LT(feature_deviation(ref, r.mesh), 0.001 * ref.diagonal());
}

TEST(IsotropicRemesh, OmegaConcentratesVerticesWhereCurved) {
  // Ellipsoid 1.8 x 1 x 0.5: curvature varies strongly. Measure: mean Euclidean edge length of the
  // edges whose midpoint's analytic Gaussian curvature lies in the top quartile, divided by that
  // of the bottom quartile. Uniform (omega = 0) ~ 1; Eq. 1 with omega = 0.1 must be < 0.8.
  ShapeOptions so;
  so.samples = 4000;
  so.seed = 2;
  const AnalyticShape shape = make_ellipsoid(1.8, 1.0, 0.5, so);
  const double a = 1.8, b = 1.0, c = 0.5;
  auto curvature = [&](const Vec3d& p) {
    // Gaussian curvature of the ellipsoid, K = 1 / (a^2 b^2 c^2 q^2), q = x^2/a^4 + y^2/b^4 + z^2/c^4.
    const double q = p[0] * p[0] / std::pow(a, 4) + p[1] * p[1] / std::pow(b, 4) + p[2] * p[2] / std::pow(c, 4);
    return 1.0 / (a * a * b * b * c * c * q * q);
  };
  auto ratio = [&](double omega, double* uniformity) {
    IsotropicOptions o;
    o.target_vertices = 2500;
    o.omega_rel_diag = omega;
    const IsotropicResult r = isotropic_remesh(shape.mesh, o);
    EXPECT_NEAR(r.mesh.n_vertices(), 2500, 0.03 * 2500);
    std::vector<std::pair<double, double>> eh;  // (curvature, length)
    for (auto e : r.mesh.edges()) {
      auto h = r.mesh.halfedge_handle(e, 0);
      const Vec3d p = r.mesh.point(r.mesh.from_vertex_handle(h)), q = r.mesh.point(r.mesh.to_vertex_handle(h));
      eh.push_back({curvature((p + q) * 0.5), (p - q).norm()});
    }
    std::sort(eh.begin(), eh.end());
    const size_t n = eh.size(), k = n / 4;
    double lo = 0, hi = 0;
    for (size_t i = 0; i < k; ++i) lo += eh[i].second;
    for (size_t i = n - k; i < n; ++i) hi += eh[i].second;
    if (uniformity) *uniformity = fraction_min_angle_below(r.mesh, 30.0);
    return hi / lo;
  };
  double bad0 = 0, bad1 = 0;
  const double r0 = ratio(0.0, &bad0), r1 = ratio(0.1, &bad1);
  std::printf("edge length ratio top/bottom curvature quartile: omega 0: %.3f (%.2f%% < 30 deg), omega 0.1: %.3f (%.2f%% < 30 deg)\n",
              r0, 100 * bad0, r1, 100 * bad1);
  EXPECT_GT(r0, 0.85);
  EXPECT_LT(r1, 0.8);
  EXPECT_LT(r1, r0 - 0.1);
  EXPECT_LE(bad0, 0.01);
  EXPECT_LE(bad1, 0.01);
}

TEST(IsotropicRemesh, OmegaOnNoisyNormalsStillHitsTheCount) {
  // Count control with omega > 0 on a noisy surface (the secant gain of the correction rounds).
  // The runaway splitting on bunny is guarded by IsotropicShared.BunnyOmegaCountControl.
  ShapeOptions so;
  so.samples = 6000;
  so.seed = 4;
  so.normal_noise = 0.002;
  AnalyticShape s = make_ellipsoid(1.0, 0.8, 0.6, so);
  IsotropicOptions o;
  o.target_vertices = 1500;
  o.omega_rel_diag = 0.1;
  const IsotropicResult r = isotropic_remesh(s.mesh, o);
  EXPECT_NEAR(r.stats.vertices, 1500, 0.03 * 1500);
  EXPECT_LE(r.stats.passes.size(), 24u);
  int max_vertices = 0;
  for (const auto& p : r.stats.passes) max_vertices = std::max(max_vertices, p.vertices);
  EXPECT_LT(max_vertices, 3 * 1500) << "count control overshoot";
}

/// Remeshes an irregular torus (R 1, r 0.4, `samples` input vertices) to `target` vertices twice,
/// with 1 and with `threads` threads, and checks that both runs give the same mesh.
static IsotropicResult remesh_twice_and_compare(int samples, std::uint64_t seed, int target, int threads) {
  ShapeOptions so;
  so.samples = samples;
  so.seed = seed;
  const TriMesh torus = make_torus(1.0, 0.4, so).mesh;
  IsotropicOptions o;
  o.target_vertices = target;
  o.threads = 1;
  IsotropicResult r1 = isotropic_remesh(torus, o);
  o.threads = threads;
  const IsotropicResult r2 = isotropic_remesh(torus, o);
  EXPECT_EQ(r1.mesh.n_vertices(), r2.mesh.n_vertices());
  EXPECT_EQ(r1.mesh.n_faces(), r2.mesh.n_faces());
  if (r1.mesh.n_vertices() == r2.mesh.n_vertices()) {
    for (auto v : r1.mesh.vertices()) EXPECT_EQ(r1.mesh.point(v), r2.mesh.point(v));
  }
  return r1;
}

TEST(IsotropicRemesh, DeterministicAndStatsConsistent) {
  const IsotropicResult r1 = remesh_twice_and_compare(1500, 4, 900, 1);
  EXPECT_GT(r1.stats.passes.size(), static_cast<size_t>(IsotropicOptions{}.iterations));
  EXPECT_GT(r1.stats.passes.front().collapses + r1.stats.passes.front().splits, 0);
  EXPECT_NEAR(r1.stats.metric_area, 4 * M_PI * M_PI * 0.4, 0.05 * 4 * M_PI * M_PI * 0.4);
  nlohmann::json j = r1.stats;
  EXPECT_EQ(j["vertices"].get<int>(), r1.stats.vertices);
  EXPECT_EQ(j["passes"].size(), r1.stats.passes.size());
}

TEST(IsotropicRemesh, SameResultForAnyThreadCount) {
  // The relaxation moves vertices colour by colour; a colour group of >= 256 vertices is split over
  // the threads (core/parallel.h), so 3000 vertices (~7 colours) take the parallel path.
  remesh_twice_and_compare(4000, 6, 3000, 3);
}

TEST(IsotropicRemesh, RejectsBadOptionsAndEmptyInput) {
  TriMesh empty;
  EXPECT_THROW(isotropic_remesh(empty, IsotropicOptions{}), InputError);
  ShapeOptions so;
  so.samples = 300;
  const TriMesh torus = make_torus(1.0, 0.4, so).mesh;
  IsotropicOptions o;
  o.target_vertices = 2;
  EXPECT_THROW(isotropic_remesh(torus, o), UsageError);
  o.target_vertices = 100;
  o.omega_rel_diag = -1;
  EXPECT_THROW(isotropic_remesh(torus, o), UsageError);
  o.omega_rel_diag = 0;
  o.tolerance = 0;
  EXPECT_THROW(isotropic_remesh(torus, o), UsageError);
}

TEST(IsotropicRemesh, ProgressReportsStagesAndInterruptStops) {
  struct Counter : Progress {
    int stages = 0;
    std::int64_t total = 0, done = 0;
    void stage(const std::string&, std::int64_t t) override {
      ++stages;
      total = t;
    }
    void advance(std::int64_t n) override { done += n; }
  } counter;
  ShapeOptions so;
  so.samples = 600;
  const TriMesh torus = make_torus(1.0, 0.4, so).mesh;
  IsotropicOptions o;
  o.target_vertices = 400;
  isotropic_remesh(torus, o, &counter);
  EXPECT_EQ(counter.stages, 1);
  EXPECT_GT(counter.done, 0);
  EXPECT_LE(counter.done, counter.total);
  interrupt_flag() = true;
  EXPECT_THROW(isotropic_remesh(torus, o), Interrupted);
  interrupt_flag() = false;
}

TEST(IsotropicCli, WritesMeshAndReportAndRejectsBadUsage) {
  qc::test::TempDir dir;
  ShapeOptions so;
  so.samples = 800;
  TriMesh torus = make_torus(1.0, 0.4, so).mesh;
  const auto in = dir / "torus.obj";
  ASSERT_TRUE(OpenMesh::IO::write_mesh(torus, in.string()));
  const auto out = dir / "out.obj", rep = dir / "r.json";
  auto r = qc::test::run_cli({"isotropic", in.string(), "-o", out.string(), "--target-vertices", "500", "--report",
                              rep.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "no progress bar when stderr is not a terminal: " << r.err;
  TriMesh back;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(back, out.string()));
  EXPECT_NEAR(back.n_vertices(), 500, 15);
  const auto j = nlohmann::json::parse(qc::test::read_text(rep));
  EXPECT_EQ(j["stats"]["vertices"].get<int>(), static_cast<int>(back.n_vertices()));
  EXPECT_FALSE(j["stats"]["passes"].empty());
  // Usage errors: missing target, bad omega, bad output extension; bad input file: exit 3.
  EXPECT_EQ(qc::test::run_cli({"isotropic", in.string(), "-o", out.string()}).exit_code, 2);
  EXPECT_EQ(qc::test::run_cli({"isotropic", in.string(), "-o", out.string(), "--target-vertices", "500", "--omega",
                               "abc"})
                .exit_code,
            2);
  EXPECT_EQ(qc::test::run_cli({"isotropic", in.string(), "-o", (dir / "x.stl").string(), "--target-vertices", "500"})
                .exit_code,
            2);
  qc::test::write_text(dir / "bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
  const auto bad = qc::test::run_cli({"isotropic", (dir / "bad.off").string(), "-o", (dir / "b.obj").string(),
                                      "--target-vertices", "500"});
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_FALSE(std::filesystem::exists(dir / "b.obj"));
}

// Coarse targets on a generated torus (tube radius r, target edge length L): with r >= ~2.5 L the
// default fidelity limit max(0.1% diag, 0.05 L) leaves the triangles well shaped; with r ~ L the
// chord error of any isotropic triangle (~L^2 / (6 r) at the centroid) exceeds that limit and only
// a mesh without the limit reaches the same quality (docs/isotropic.md, "Coarse targets").
TEST(IsotropicRemesh, CoarseTargetTriangleQualityOnTori) {
  ShapeOptions so;
  so.samples = 6000;
  {
    const TriMesh torus = make_torus(1.0, 0.35, so).mesh;
    IsotropicOptions o;
    o.target_vertices = 600;
    const IsotropicResult r = isotropic_remesh(torus, o);
    EXPECT_NEAR(r.stats.vertices, 600, 0.03 * 600);
    EXPECT_GT(0.35 / r.stats.final_length, 1.5);
    EXPECT_LE(fraction_min_angle_below(r.mesh, 30.0), 0.01);
  }
  {
    const TriMesh thin = make_torus(1.0, 0.12, so).mesh;
    IsotropicOptions o;
    o.target_vertices = 600;
    o.max_surface_distance_rel_diag = 0;  // no fidelity limit
    const IsotropicResult r = isotropic_remesh(thin, o);
    EXPECT_NEAR(r.stats.vertices, 600, 0.03 * 600);
    EXPECT_LT(0.12 / r.stats.final_length, 1.5);
    EXPECT_LE(fraction_min_angle_below(r.mesh, 30.0), 0.01);
    EXPECT_LT(hausdorff(thin, r.mesh), 0.01 * ReferenceSurface(thin).diagonal());
  }
}

namespace {
/// The torus (R 1, r 0.35) sampled with `samples` points, clean and with Gaussian normal noise of
/// 0.2% of the diagonal (the same samples).
std::pair<TriMesh, TriMesh> clean_and_noisy_torus(int samples) {
  ShapeOptions so;
  so.samples = samples;
  TriMesh clean = make_torus(1.0, 0.35, so).mesh;
  so.normal_noise = 0.002;
  return {std::move(clean), make_torus(1.0, 0.35, so).mesh};
}
}  // namespace

// Noise of about a third of an input edge on a dense torus, measured against the edges (the
// 2-ring fits' curvature bounded by a radian per edge): the input reads as noisy even where no
// fidelity limit is set, the clean torus does not.
TEST(IsotropicRemesh, NoiseOfAThirdOfAnEdgeReadsAsNoisyAgainstTheEdges) {
  const auto [clean, noisy] = clean_and_noisy_torus(40000);
  const ReferenceSurface ref_clean(clean), ref_noisy(noisy);
  const NoiseEstimate a = estimate_surface_noise(ref_clean), b = estimate_surface_noise(ref_noisy);
  std::printf("sigma / diagonal %.5f%% / %.5f%%, per edge %.3f / %.3f\n", 100 * a.sigma / ref_clean.diagonal(),
              100 * b.sigma / ref_noisy.diagonal(), a.sigma_per_edge, b.sigma_per_edge);
  EXPECT_LT(a.sigma_per_edge, 0.02);
  EXPECT_GT(b.sigma_per_edge, 0.15);
  EXPECT_EQ(surface_noise(ref_noisy), b.sigma);
  IsotropicOptions o;
  o.max_surface_distance_rel_diag = 0;  // no fidelity limit: only the noise against the edges decides
  bool noisy_read = false, clean_read = true;
  build_reference(noisy, reference_options(noisy, o), o, 0.05, &noisy_read);
  build_reference(clean, reference_options(clean, o), o, 0.05, &clean_read);
  EXPECT_TRUE(noisy_read);
  EXPECT_FALSE(clean_read);
}

// A clean organic input remeshed coarser than its own edges (a torus with one vertex raised by
// most of an edge, a pit or chisel mark of a scan: its edges' dihedrals pass 35°): the automatic
// dihedral test looks kOrganicFeatureScale × (L − e) around an edge and drops most of them; at
// L below M's mean edge e the two triangles decide. A box reads as a machined part at a coarse
// cage's scale: its 90° creases stay at the triangle test.
TEST(IsotropicRemesh, CleanOrganicInputsTestDihedralsAtTheCoarseningScale) {
  ShapeOptions so;
  so.samples = 2000;
  const AnalyticShape shape = make_torus(1.0, 0.35, so);
  TriMesh torus = shape.mesh;
  const VertexHandle raised(100);
  torus.set_point(raised, torus.point(raised) + 0.6 * mean_edge_length(torus) * shape.normal[100]);
  const double e = mean_edge_length(torus);
  IsotropicOptions o;
  const auto triangle_test = build_reference(torus, reference_options(torus, o), o, 0.5 * e);
  EXPECT_EQ(triangle_test->features().scale_length, 0.0);
  EXPECT_GT(triangle_test->features().num_feature_edges, 0);
  const auto coarse = build_reference(torus, reference_options(torus, o), o, 3.0 * e);
  EXPECT_DOUBLE_EQ(coarse->features().scale_length, kOrganicFeatureScale * 2.0 * e);
  EXPECT_GT(coarse->features().num_rejected_at_scale, 0);
  EXPECT_LT(coarse->features().num_feature_edges, triangle_test->features().num_feature_edges);

  so.samples = 2000;
  const TriMesh box = make_rounded_box(1.0, 1.0, 1.0, 0.0, so);
  const double L = 4.0 * mean_edge_length(box);
  ReferenceOptions ro = reference_options(box, o);
  ro.part_edge_length = L;
  const auto part = build_reference(box, ro, o, L);
  EXPECT_TRUE(part->reads_as_part());
  EXPECT_EQ(part->features().scale_length, 0.0);
  EXPECT_GT(part->features().num_feature_edges, 0);
  EXPECT_EQ(part->features().num_feature_edges, ReferenceSurface(box, ro).features().num_feature_edges);
}

// Normal noise of sigma = 0.2% of the diagonal: surface_noise finds it (lower quartile of the
// 2-ring fit residuals, ~0.85 sigma) and the fidelity limit rises to 3 times that, so a smooth M'
// forms; on the clean torus it finds none and the limit is unchanged.
TEST(IsotropicRemesh, NoisyTorusRaisesTheFidelityLimitAndStaysWellShaped) {
  const auto [clean, noisy] = clean_and_noisy_torus(8000);
  const ReferenceSurface ref_clean(clean), ref_noisy(noisy);
  const double sigma = 0.002 * ref_noisy.diagonal();
  EXPECT_LT(surface_noise(ref_clean), 0.05 * sigma);
  const double found = surface_noise(ref_noisy);
  EXPECT_GT(found, 0.6 * sigma);
  EXPECT_LT(found, 1.1 * sigma);
  IsotropicOptions o;
  o.target_vertices = 2000;
  o.feature_angle_deg = 180;
  const IsotropicResult r = isotropic_remesh(noisy, o);
  EXPECT_NEAR(r.stats.vertices, 2000, 0.03 * 2000);
  EXPECT_NEAR(r.stats.surface_noise, found, 1e-12 * sigma);
  EXPECT_LE(fraction_min_angle_below(r.mesh, 30.0), 0.01);
  EXPECT_LT(hausdorff(clean, r.mesh), 0.01 * ref_clean.diagonal());
}
