// Pipeline tests on generated irregular shapes (random Delaunay triangulations, never grid
// aligned): quad share and edge alignment to the analytic principal directions without
// post-processing, determinism (byte-identical CLI output, any thread count), CLI errors.
#include "remesh/pipeline.h"

#include "core/errors.h"
#include "core/io.h"
#include "core/load.h"
#include "core/metrics.h"
#include "core/repair.h"
#include "testing/shapes.h"
#include "support/test_support.h"
#include "core/constants.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

namespace qc {
namespace {

using qc::kPi;

struct CageQuality {
  double quad_share = 0;
  double mean_error_deg = 0;  // cage edges vs the analytic principal directions at their midpoints
  int faces = 0;
};

CageQuality evaluate(const PolyMesh& cage, const AnalyticShape& s) {
  std::vector<Frame> frames(s.mesh.n_vertices());
  for (size_t i = 0; i < frames.size(); ++i) frames[i] = Frame{s.dir_min[i], s.dir_max[i], s.normal[i]};
  CrossField analytic = CrossField::from_vertex_frames(s.mesh, frames);
  SurfaceIndex index(s.mesh);
  CageQuality q;
  int quads = 0;
  for (auto f : cage.faces()) {
    ++q.faces;
    quads += cage.valence(f) == 4;
  }
  q.quad_share = q.faces ? double(quads) / q.faces : 0;
  double err = 0;
  int n = 0;
  for (auto e : cage.edges()) {
    auto h = cage.halfedge_handle(e, 0);
    const Vec3d a = cage.point(cage.from_vertex_handle(h)), b = cage.point(cage.to_vertex_handle(h));
    const Frame fr = analytic.frame_at(index.closest(0.5 * (a + b)).location);
    const Vec3d E = b - a;
    const double ex = std::abs(OpenMesh::dot(E, fr.x)), ey = std::abs(OpenMesh::dot(E, fr.y));
    const double ang = std::atan2(ey, ex);
    err += std::min(ang, kPi / 2 - ang);
    ++n;
  }
  q.mean_error_deg = n ? err / n * 180 / kPi : 0;
  return q;
}

RemeshOptions no_post(int target_faces) {
  RemeshOptions o = remesh_preset(PostMode::None);
  o.target_faces = target_faces;
  return o;
}

// Targets without post-processing: >= 97% quads and < 4° mean alignment error on an irregular
// torus, a surface of revolution and an ellipsoid (random Delaunay triangulations). One
// triangulation's figures move by ±0.3° and ±0.7 points with any change of the alignment
// (docs/alignment.md), so each shape is remeshed from three triangulations (seeds +0, +10, +20):
// the means must meet the targets, every seed a looser floor. Quads count the paper's way: a
// quad with T-vertices on its sides is a quad (docs/metrics.md). Extraction pass 3 (T-quad
// absorption) carries the share incl. T-quads to ~97–98%. The quad share is bounded by the
// T-vertices a uniform quad size needs: on this torus 72 edges cross the outer equator and 33 the inner one,
// so >= 2·39 columns end, each in a pentagon (>= 8.7% of ~890 faces; docs/alignment.md).
struct NoPostRun {
  double with_t = 0;  // quads incl. T-quads (%)
  CageQuality q;
  int absorbed = 0, boundary_edges = 0;
  size_t iterations = 0;
};

ShapeOptions shape_options(std::uint64_t seed) {
  ShapeOptions so;
  so.samples = 3000;
  so.seed = seed;
  return so;
}

std::vector<NoPostRun> remesh_no_post_seeds(const std::function<AnalyticShape(std::uint64_t)>& make,
                                            std::uint64_t seed, const char* name) {
  std::vector<NoPostRun> runs;
  for (std::uint64_t offset : {0, 10, 20}) {
    const AnalyticShape s = make(seed + offset);
    const RemeshResult r = remesh(s.mesh, no_post(900));
    NoPostRun run;
    run.q = evaluate(r.cage, s);
    run.with_t = compute_quality(to_raw_mesh(r.cage)).quad_pct_with_t;
    run.absorbed = r.extraction.absorbed;
    for (auto e : r.cage.edges()) run.boundary_edges += r.cage.is_boundary(e);
    run.iterations = r.alignment.iterations.size();
    std::printf("%s seed %d: %s, alignment error %.2f deg, %.2f%% quads incl. T-quads\n", name,
                static_cast<int>(seed + offset), summary(r.cage).c_str(), run.q.mean_error_deg, run.with_t);
    runs.push_back(run);
  }
  return runs;
}

// The targets on the means over the seeds (>= 97% quads incl. T-quads, < 4°), a tighter
// bound on the mean error that guards the measured value, and looser floors per seed.
struct NoPostBounds {
  double mean_error_deg;  // < 4
  double seed_with_t, seed_error_deg, seed_quad_share;
};

void expect_no_post_targets(const std::vector<NoPostRun>& runs, const char* name, const NoPostBounds& b) {
  double t = 0, e = 0;
  for (const NoPostRun& r : runs) {
    t += r.with_t;
    e += r.q.mean_error_deg;
    EXPECT_GT(r.with_t, b.seed_with_t) << name;
    EXPECT_LT(r.q.mean_error_deg, b.seed_error_deg) << name;
    EXPECT_GT(r.q.quad_share, b.seed_quad_share) << name;
  }
  t /= runs.size();
  e /= runs.size();
  std::printf("%s: mean %.2f%% quads incl. T-quads, %.2f deg\n", name, t, e);
  EXPECT_GE(t, 97.0) << name;
  EXPECT_LT(e, std::min(4.0, b.mean_error_deg)) << name;
}

TEST(Pipeline, TorusNoPost) {
  const auto runs = remesh_no_post_seeds(
      [](std::uint64_t seed) { return make_torus(2.0, 0.7, shape_options(seed)); },
      2, "torus");
  // After lattice snapping, 70 iterations: mean 99.71% / 1.39° (plain quad share above 0.9, 18-22
  // leftover triangles absorbed into T-quads by extraction pass 3). With --no-lattice: 97.42% /
  // 3.13°.
  expect_no_post_targets(runs, "torus", {.mean_error_deg = 2.0, .seed_with_t = 99.0, .seed_error_deg = 2.0, .seed_quad_share = 0.88});
  for (const NoPostRun& r : runs) {
    EXPECT_GT(r.absorbed, 10);
    EXPECT_NEAR(r.q.faces, 900, 0.35 * 900);
    EXPECT_EQ(r.iterations, 70u);  // remesh_preset(PostMode::None)
  }
}

TEST(Pipeline, TorusWithPostProcessing) {
  // Target: a mean edge alignment error <= 3° after post-processing on the generated torus:
  // 3.94° with the orthogonalization squaring corners only, 2.83° with its cross-field term
  // (OrthogonalizeOptions::field, weight 1; 3.17° at 0.5, 2.44° at 2), 4.95° without any
  // orthogonalization. Defect pairing (defect_pairing.h) costs ~0.01° here.
  // The face count must be within 5% of the target.
  ShapeOptions so;
  so.samples = 3000;
  so.seed = 2;
  AnalyticShape s = make_torus(2.0, 0.7, so);
  RemeshOptions o;
  o.target_faces = 900;
  RemeshResult r = remesh(s.mesh, o);
  CageQuality q = evaluate(r.cage, s);
  std::printf("torus with post: %s, alignment error %.2f deg\n", summary(r.cage).c_str(), q.mean_error_deg);
  EXPECT_NEAR(q.faces, 900, 0.05 * 900);
  EXPECT_GT(q.quad_share, 0.85);
  EXPECT_GT(compute_quality(to_raw_mesh(r.cage)).quad_pct_with_t, 99.0);
  EXPECT_LT(q.mean_error_deg, 3.0);
}

// The vertex offset (vertex_offset.h) on a coarse torus cage: the free vertices move off M by half
// their faces' sag, the two-sided Hausdorff distance drops (0.891% → 0.621% at 300 faces, 316
// vertices moved) and with the offset off (--on-surface) every vertex stays on M.
TEST(Pipeline, VertexOffsetLowersTheHausdorffDistanceOfACoarseCage) {
  ShapeOptions so;
  so.samples = 3000;
  so.seed = 2;
  AnalyticShape s = make_torus(2.0, 0.7, so);
  const SurfaceIndex index(s.mesh);
  QualityOptions qo;
  qo.samples = 20000;
  RemeshOptions o;
  o.target_faces = 300;
  o.threads = 1;
  const RemeshResult off = remesh(s.mesh, o);
  o.offset_vertices = false;
  const RemeshResult on = remesh(s.mesh, o);
  const double h_off = compute_quality(to_raw_mesh(off.cage), index, qo).hausdorff_pct;
  const double h_on = compute_quality(to_raw_mesh(on.cage), index, qo).hausdorff_pct;
  std::printf("torus @ 300: Hausdorff %.3f%% on M, %.3f%% offset (%d vertices moved, %d undone)\n", h_on, h_off,
              off.offset_stats.moved, off.offset_stats.undone);
  EXPECT_TRUE(off.offset);
  EXPECT_FALSE(on.offset);
  EXPECT_GT(off.offset_stats.moved, static_cast<int>(off.cage.n_vertices()) / 2);
  EXPECT_LT(h_off, 0.85 * h_on);
  for (auto v : on.cage.vertices()) EXPECT_LT(index.closest(on.cage.point(v)).distance, 1e-6);
}

// Normal noise of 0.2% of the diagonal at the triangle scale: the dihedral test between two
// triangles marks hundreds of feature edges that pin the cage. The input's noise sets the
// isotropic fidelity limit, so by default (isotropic.feature_scale_rel_edge < 0) the test runs at
// one target edge, where none is left and the cage follows the principal directions again; on
// the clean torus the default keeps the two-triangle test.
TEST(Pipeline, NoisyTorusFeaturesAtTheTargetScale) {
  ShapeOptions so;
  so.samples = 6000;
  so.seed = 7;
  so.normal_noise = 0.002;
  AnalyticShape s = make_torus(1.0, 0.4, so);
  RemeshOptions o;
  o.target_faces = 900;
  const RemeshResult automatic = remesh(s.mesh, o);
  o.isotropic.feature_scale_rel_edge = 0.0;
  const RemeshResult bare = remesh(s.mesh, o);
  const CageQuality qb = evaluate(bare.cage, s), qa = evaluate(automatic.cage, s);
  const double geo_b = compute_quality(to_raw_mesh(bare.cage)).quad_pct_with_t;
  const double geo_a = compute_quality(to_raw_mesh(automatic.cage)).quad_pct_with_t;
  std::printf("noisy torus: features %d -> %d, geometric quads %.1f%% -> %.1f%%, alignment %.2f -> %.2f deg\n",
              bare.features, automatic.features, geo_b, geo_a, qb.mean_error_deg, qa.mean_error_deg);
  EXPECT_TRUE(automatic.noisy_input);
  EXPECT_FALSE(bare.noisy_input);
  // The report's scale: the test ran at one target edge h (about sqrt(2 A / (sqrt(3) V)) for the
  // 900 / 1.15 lattice vertices of the torus' area 4 pi^2 R r), the curvature radius is 3 input
  // edges.
  const double area = 4 * kPi * kPi * 1.0 * 0.4;
  const double h = std::sqrt(2 * area / (std::sqrt(3.0) * std::lround(900 / kFacesPerLatticeVertex)));
  EXPECT_NEAR(automatic.target_edge_length, h, 0.03 * h);
  EXPECT_DOUBLE_EQ(automatic.feature_scale_length, automatic.target_edge_length);
  // The noise exceeds 8% of an input edge: the stages run on the torus denoised by three
  // Taubin steps, where no dihedral passes even the triangle test.
  EXPECT_EQ(automatic.denoise_steps, 3);
  EXPECT_EQ(automatic.features_rejected_at_scale, 0);
  EXPECT_EQ(bare.feature_scale_length, 0.0);
  EXPECT_EQ(bare.features_rejected_at_scale, 0);
  EXPECT_GT(automatic.field.curvature_radius, 0.5 * h);
  EXPECT_LT(automatic.field.curvature_radius, 2.0 * h);
  const auto scale = to_json(automatic, o)["scale"];
  EXPECT_EQ(scale["field_singularities"].get<int>(), automatic.field.singularities);
  EXPECT_TRUE(scale["noisy_input"].get<bool>());
  EXPECT_GT(bare.features, 100);
  EXPECT_LE(automatic.features, 2);
  EXPECT_NEAR(qa.faces, 900, 0.05 * 900);
  EXPECT_GT(geo_a, 99.0);  // 100% (two-triangle test: 89.1%)
  EXPECT_LT(qa.mean_error_deg, 2.5);  // 1.52° (two-triangle test: 7.43°)

  so.normal_noise = 0.0;
  RemeshOptions co;
  co.target_faces = 900;
  const RemeshResult clean = remesh(make_torus(1.0, 0.4, so).mesh, co);
  EXPECT_FALSE(clean.noisy_input);
}

TEST(Pipeline, LatticeSnappingLeavesIrregularVerticesToTheField) {
  // The torus's field has no singularity: on the lattice-snapped cage almost every interior
  // vertex is regular (or a T-vertex); the paper's route leaves valence-3/5 pairs from its local
  // updates, most of which the post-processing pairs away (0.77% and 0.80%). The report names
  // the lattice stage.
  ShapeOptions so;
  so.samples = 3000;
  so.seed = 4;
  const AnalyticShape s = make_torus(2.0, 0.7, so);
  RemeshOptions o;
  o.target_faces = 900;
  const RemeshResult lattice = remesh(s.mesh, o);
  o.lattice = false;
  const RemeshResult paper = remesh(s.mesh, o);
  const QualityReport ql = compute_quality(to_raw_mesh(lattice.cage));
  const QualityReport qp = compute_quality(to_raw_mesh(paper.cage));
  std::printf("torus @ 900: irregular %.2f%% with lattice snapping, %.2f%% without; %d field singularities\n",
              ql.irregular_pct, qp.irregular_pct, lattice.field.singularities);
  EXPECT_TRUE(lattice.lattice_snapped);
  EXPECT_FALSE(paper.lattice_snapped);
  EXPECT_EQ(lattice.field.singularities, 0);
  EXPECT_LT(ql.irregular_pct, 1.0);
  EXPECT_LE(ql.irregular_pct, qp.irregular_pct);
  EXPECT_NEAR(ql.faces, 900, 0.05 * 900);
  const auto j = to_json(lattice, o)["lattice"];
  EXPECT_GT(j["collapses"].get<int>(), 0);
  EXPECT_EQ(j["vertices_after"].get<int>(), lattice.isotropic.vertices);
}

TEST(Pipeline, MergesKeepTheCageNearTheSurface) {
  // Merged faces across the fillets of a rounded box made most of the cage's Hausdorff distance
  // (bundled example at 1200 faces: 1.55% with unchecked merges, 0.97% with the check of
  // MergeOptions::max_surface_distance_rel_diag).
  ShapeOptions so;
  so.samples = 6000;
  so.seed = 3;
  const TriMesh box = make_rounded_box(1.0, 1.0, 1.0, 0.3, so);
  const SurfaceIndex index(box);
  auto hausdorff = [&](const RemeshOptions& o) {
    const RemeshResult r = remesh(box, o);
    return compute_quality(to_raw_mesh(r.cage), index).hausdorff_pct;
  };
  RemeshOptions o;
  o.target_faces = 1200;
  // Without the fidelity refinement, which splits far faces whatever made them (with it: 0.60%
  // checked, 0.57% unchecked; without it 0.89% and 3.77%), and on the paper's route: after lattice
  // snapping the extraction leaves no triangle pairs across the fillets to merge (0.77% either way).
  o.post.refine = false;
  o.lattice = false;
  // The defect pairing's bound at the cage's edge lets its new faces sag as the cage's do: only
  // the merges' bound is tested here.
  o.post.pairing_options.max_surface_distance_rel_edge = 0;
  const double checked = hausdorff(o);
  o.post.merge_options.max_surface_distance_rel_diag = 0;
  const double unchecked = hausdorff(o);
  std::printf("rounded box: Hausdorff %.3f%% with the merge check, %.3f%% without\n", checked, unchecked);
  EXPECT_LT(checked, 1.2);
  EXPECT_LT(checked, unchecked);
}

TEST(Pipeline, RevolutionSurfaceWithBoundariesNoPost) {
  const auto runs = remesh_no_post_seeds(
      [](std::uint64_t seed) { return make_revolution_surface(shape_options(seed)); },
      4, "revolution");
  // At 70 iterations: 98.38% / 2.76° (seeds: 97.36 / 3.13, 98.79 / 2.64, 98.99 / 2.51; plain
  // quad share 0.881, 0.899, 0.895); 50 iterations: 97.64% / 2.97°.
  expect_no_post_targets(runs, "revolution", {.mean_error_deg = 3.0, .seed_with_t = 96.5, .seed_error_deg = 3.4, .seed_quad_share = 0.85});
  for (const NoPostRun& r : runs) EXPECT_GT(r.boundary_edges, 20);  // both boundary loops survive
}

TEST(Pipeline, EllipsoidNoPost) {
  const auto runs = remesh_no_post_seeds(
      [](std::uint64_t seed) { return make_ellipsoid(1.6, 1.0, 0.7, shape_options(seed)); },
      6, "ellipsoid");
  // With the field's default exponent, of 4.37° on seed 6 the computed field was 1.06° off the
  // analytic one at the edge midpoints (10.6° within 0.2 of the 4 umbilics, 0.08° beyond 1.0) and
  // the edges 3.78° off the computed field; with the analytic field the cage would have 3.63°.
  // §3.1's smoothing splits each umbilic into two singularities; the preset's weak-anisotropy
  // exponent (remesh_preset, cross_field.h) narrows that (seed 6: 95.58% / 4.37° -> 97.29% /
  // 3.97°). At 70 iterations: 97.13% / 3.67° (seeds: 96.78 / 3.55, 96.38 / 3.84, 98.23 / 3.62; plain
  // quad share 0.868, 0.847, 0.862); 50 iterations: 97.17% / 3.97° (97.32 / 4.01, 97.15 / 3.85,
  // 97.04 / 4.07). The leftover triangles (15-32 per cage, 2-3.5% of the faces), about half near the umbilics, are what keeps
  // the share near 97%; the post-processing removes them.
  expect_no_post_targets(runs, "ellipsoid", {.mean_error_deg = 3.85, .seed_with_t = 95.8, .seed_error_deg = 4.1, .seed_quad_share = 0.80});
}

TEST(Pipeline, DeterministicAcrossThreadCounts) {
  ShapeOptions so;
  so.samples = 1500;
  so.seed = 9;
  AnalyticShape s = make_torus(2.0, 0.6, so);
  // Without and with post-processing (whose orthogonalization runs over vertex colours in
  // parallel, relaxation.h).
  for (const bool post : {false, true}) {
    RemeshOptions o = remesh_preset(post ? PostMode::Full : PostMode::None);
    o.target_faces = 500;
    o.alignment.iterations = 15;
    o.threads = 1;
    RemeshResult a = remesh(s.mesh, o);
    o.threads = 2;
    RemeshResult b = remesh(s.mesh, o);
    ASSERT_EQ(a.cage.n_vertices(), b.cage.n_vertices()) << post;
    ASSERT_EQ(a.cage.n_faces(), b.cage.n_faces()) << post;
    for (auto v : a.cage.vertices()) ASSERT_EQ(a.cage.point(v), b.cage.point(v)) << post;
    if (post) {
      EXPECT_GT(a.smoothing.orthogonalize.colours, 2);
    }
  }
}

TEST(Pipeline, RejectsEmptyMeshAndBadOptions) {
  TriMesh empty;
  EXPECT_THROW(remesh(empty, {}), InputError);
  ShapeOptions so;
  so.samples = 300;
  AnalyticShape s = make_ellipsoid(1, 1, 1, so);
  RemeshOptions o;
  o.target_faces = -5;
  EXPECT_THROW(remesh(s.mesh, o), UsageError);
  // Memory guard: an absurd target is refused before any work, with the estimate.
  o.target_faces = 50'000'000;
  try {
    remesh(s.mesh, o);
    ADD_FAILURE() << "no UsageError for 5e7 faces";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("max-faces"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("GB"), std::string::npos) << e.what();
  }
  o.max_faces = 100;
  o.target_faces = 101;
  EXPECT_THROW(remesh(s.mesh, o), UsageError);
  o.target_faces = 0;  // the isotropic resolution counts too: 300 vertices -> ~240 faces
  EXPECT_THROW(remesh(s.mesh, o), UsageError);
}

// ------------------------------------------------------------------------------------ CLI
/// Writes an irregular torus (R 2, r 0.7) with `samples` vertices to dir/torus.obj; returns the path.
std::string write_torus(const test::TempDir& dir, int samples, std::uint64_t seed) {
  ShapeOptions so;
  so.samples = samples;
  so.seed = seed;
  write_mesh(dir / "torus.obj", make_torus(2.0, 0.7, so).mesh);
  return (dir / "torus.obj").string();
}

// Without post-processing the alignment runs remesh_preset(PostMode::None)'s 70 iterations
// unless --iterations is given; the report's options show the count that ran.
TEST(RemeshCli, NoPostRunsLongerUnlessIterationsAreGiven) {
  test::TempDir dir;
  const std::string in = write_torus(dir, 1500, 3);
  for (const bool given : {false, true}) {
    std::vector<std::string> args{"remesh", in, "-o", (dir / "a.obj").string(), "--target-faces", "300", "--no-post",
                                  "--report", (dir / "r.json").string(), "--quiet"};
    if (given) args.insert(args.end(), {"--iterations", "12"});
    auto r = test::run_cli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(test::read_text(dir / "r.json"));
    const size_t expected = given ? 12u : 70u;
    EXPECT_EQ(j["alignment"]["iterations"].size(), expected);
    EXPECT_EQ(j["options"]["iterations"].get<int>(), static_cast<int>(expected));
  }
}

// --on-surface: no vertex offset (the report has no "offset" block and every vertex stays on the
// input); without it the report counts the moved vertices.
TEST(RemeshCli, OnSurfaceKeepsTheVerticesOnTheInput) {
  test::TempDir dir;
  const std::string in = write_torus(dir, 1500, 3);
  for (const bool on_surface : {false, true}) {
    std::vector<std::string> args{"remesh", in, "-o", (dir / "a.obj").string(), "--target-faces", "300",
                                  "--report", (dir / "r.json").string(), "--quiet"};
    if (on_surface) args.push_back("--on-surface");
    auto r = test::run_cli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(test::read_text(dir / "r.json"));
    EXPECT_EQ(j.contains("offset"), !on_surface);
    if (!on_surface) {
      EXPECT_GT(j["offset"]["moved"].get<int>(), 100);
    }
    const TriMesh input = load_trimesh(in);
    const SurfaceIndex index(input);
    const RawMesh cage = read_raw_mesh(dir / "a.obj");
    double far = 0;
    for (const Vec3d& p : cage.points) far = std::max(far, index.closest(p).distance);
    if (on_surface) EXPECT_LT(far, 1e-6);
    else EXPECT_GT(far, 1e-4);
  }
}

// A noisy input (normal noise 0.2% of the diagonal) is denoised by three Taubin steps unless
// --no-denoise is given; the report says how many ran.
TEST(RemeshCli, NoDenoiseWorksOnTheInputAsGiven) {
  test::TempDir dir;
  ShapeOptions so;
  so.samples = 3000;
  so.seed = 5;
  so.normal_noise = 0.002;
  write_mesh(dir / "noisy.obj", make_torus(2.0, 0.7, so).mesh);
  for (const bool off : {false, true}) {
    std::vector<std::string> args{"remesh", (dir / "noisy.obj").string(), "-o", (dir / "a.obj").string(),
                                  "--target-faces", "300", "--report", (dir / "r.json").string(), "--quiet"};
    if (off) args.push_back("--no-denoise");
    auto r = test::run_cli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(test::read_text(dir / "r.json"));
    EXPECT_TRUE(j["features"]["noisy_input"].get<bool>());
    EXPECT_EQ(j["features"]["denoise_steps"].get<int>(), off ? 0 : 3);
    EXPECT_EQ(j["scale"]["denoise_steps"].get<int>(), off ? 0 : 3);
  }
}

// --crease-spacing and --corner-spacing act on feature curves only: a torus has none, so its cage
// is the default's byte for byte; out-of-range values are usage errors (exit 2).
TEST(RemeshCli, CreaseAndCornerSpacingLeaveAFeaturelessInputAlone) {
  test::TempDir dir;
  ShapeOptions so;
  so.samples = 1500;
  write_mesh(dir / "torus.obj", make_torus(2.0, 0.7, so).mesh);
  auto run = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args{"remesh", (dir / "torus.obj").string(), "-o", (dir / out).string(),
                                  "--target-faces", "300", "--report", (dir / (out + ".json")).string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::run_cli(args);
  };
  ASSERT_EQ(run("a.obj", {}).exit_code, 0);
  ASSERT_EQ(run("b.obj", {"--crease-spacing", "0.5", "--corner-spacing", "0.5"}).exit_code, 0);
  EXPECT_EQ(test::read_text(dir / "a.obj"), test::read_text(dir / "b.obj"));
  EXPECT_EQ(nlohmann::json::parse(test::read_text(dir / "b.obj.json"))["scale"]["creases_thinned"].get<int>(), 0);
  for (const std::string flag : {"--crease-spacing", "--corner-spacing"}) {
    const auto r = run("c.obj", {flag, "-1"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(flag.substr(2)), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "c.obj"));
  }
}

// The summary line says how the rules read the input: a cube (sharp creases on many of a
// 300-face cage's edges) is a machined part, a noisy torus is noisy and denoised, a clean torus
// neither.
TEST(RemeshCli, SaysHowItReadTheInput) {
  test::TempDir dir;
  test::write_text(dir / "cube.obj",
                   "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
                   "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\n"
                   "f 4 1 5\nf 4 5 8\n");
  ShapeOptions so;
  so.samples = 3000;
  so.seed = 5;
  write_mesh(dir / "torus.obj", make_torus(2.0, 0.7, so).mesh);
  so.normal_noise = 0.002;
  write_mesh(dir / "noisy.obj", make_torus(2.0, 0.7, so).mesh);
  auto read_as = [&](const std::string& in) {
    const auto r = test::run_cli({"remesh", (dir / in).string(), "-o", (dir / "out.obj").string(), "--target-faces", "300"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const size_t at = r.err.find("input read as");
    return at == std::string::npos ? std::string() : r.err.substr(at, r.err.find('\n', at) - at);
  };
  EXPECT_NE(read_as("cube.obj").find("a machined part"), std::string::npos);
  EXPECT_EQ(read_as("noisy.obj"), "input read as noisy (denoised)");
  EXPECT_EQ(read_as("torus.obj"), "");
  // --no-progress turns off the bar only; --quiet the summary too.
  auto err_of = [&](const char* flag) {
    const auto r = test::run_cli({"remesh", (dir / "torus.obj").string(), "-o", (dir / "out.obj").string(),
                                  "--target-faces", "300", flag});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.err;
  };
  EXPECT_NE(err_of("--no-progress").find("remesh: "), std::string::npos);
  EXPECT_EQ(err_of("--quiet").find("remesh: "), std::string::npos);
}

TEST(RemeshCli, ByteIdenticalOutputAndReport) {
  test::TempDir dir;
  const std::string in = write_torus(dir, 1500, 3);
  auto r1 = test::run_cli({"remesh", in, "-o", (dir / "a.obj").string(), "--target-faces", "400", "--iterations",
                           "15", "--report", (dir / "r.json").string(), "--quiet"});
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  auto r2 = test::run_cli({"remesh", in, "-o", (dir / "b.obj").string(), "--target-faces", "400", "--iterations",
                           "15", "--threads", "2", "--quiet"});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const std::string a = test::read_text(dir / "a.obj"), b = test::read_text(dir / "b.obj");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  auto j = nlohmann::json::parse(test::read_text(dir / "r.json"));
  for (const char* stage : {"features", "cross_field", "isotropic", "alignment", "extraction", "postprocess",
                            "far_points", "offset", "total"})
    EXPECT_TRUE(j["timings_seconds"].contains(stage)) << stage;
  // The far points: counted, none left farther than the largest before.
  ASSERT_TRUE(j.contains("far_points"));
  EXPECT_GE(j["far_points"]["candidates"].get<int>(), j["far_points"]["moved"].get<int>());
  EXPECT_LE(j["far_points"]["largest_after_rel_diag"].get<double>(), j["far_points"]["largest_before_rel_diag"].get<double>());
  EXPECT_EQ(j["alignment"]["iterations"].size(), 15u);
  // The alignment's phases add up to (at most) its wall time.
  double phases = 0;
  for (const char* phase : {"frames", "parameterize", "chains", "moves", "fold_check", "updates"}) {
    const double t = j["alignment"]["phase_seconds"][phase].get<double>();
    EXPECT_GE(t, 0.0) << phase;
    phases += t;
  }
  EXPECT_GT(phases, 0.0);
  EXPECT_LE(phases, j["alignment"]["seconds"].get<double>() * 1.001 + 1e-6);
  EXPECT_GT(j["output"]["faces"].get<int>(), 100);
  // One entry of structural post-processing per run, each with its phase seconds.
  const auto& runs = j["postprocess"]["structural_runs"];
  ASSERT_EQ(runs.size(), j["isotropic"]["runs"].get<size_t>());
  for (const auto& run : runs) {
    EXPECT_GT(run["faces_after"].get<int>(), 0);
    for (const char* phase : {"merge", "split", "extend", "remove", "pairing", "adjust", "slivers", "folds", "total"})
      EXPECT_GE(run["seconds"][phase].get<double>(), 0.0) << phase;
  }
  EXPECT_TRUE(j["postprocess"]["folds"].contains("flipped_after"));
}

TEST(RemeshCli, WarnsWhenTheTargetCannotBeReached) {
  // 24 separate octahedra (spheres of 200 triangles each would do too): every piece keeps at least
  // a few faces, so 30 faces for the whole is out of reach; the run succeeds and says so.
  test::TempDir dir;
  std::string obj;
  int base = 1;
  for (int k = 0; k < 24; ++k) {
    const double x = 3.0 * (k % 6), y = 3.0 * (k / 6);
    for (const char* v : {"1 0 0", "-1 0 0", "0 1 0", "0 -1 0", "0 0 1", "0 0 -1"}) {
      double a, b, c;
      std::sscanf(v, "%lf %lf %lf", &a, &b, &c);
      obj += "v " + std::to_string(a + x) + " " + std::to_string(b + y) + " " + std::to_string(c) + "\n";
    }
    static const int kFaces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                     {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    for (const auto& f : kFaces)
      obj += "f " + std::to_string(base + f[0]) + " " + std::to_string(base + f[1]) + " " + std::to_string(base + f[2]) + "\n";
    base += 6;
  }
  test::write_text(dir / "pieces.obj", obj);
  auto r = test::run_cli({"remesh", (dir / "pieces.obj").string(), "-o", (dir / "out.obj").string(), "--target-faces", "30"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("for --target-faces 30 (+"), std::string::npos) << r.err;
  // Within reach: no warning.
  r = test::run_cli({"remesh", write_torus(dir, 1500, 3), "-o", (dir / "t.obj").string(), "--target-faces", "400",
                     "--iterations", "15"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning: "), std::string::npos) << r.err;
}

TEST(RemeshCli, UsageAndInputErrors) {
  test::TempDir dir;
  auto r = test::run_cli({"remesh", "x.obj"});
  EXPECT_EQ(r.exit_code, 2);
  r = test::run_cli({"remesh", "x.obj", "-o", (dir / "out.stl").string()});
  EXPECT_EQ(r.exit_code, 2);
  r = test::run_cli({"remesh", "x.obj", "-o", (dir / "out.obj").string(), "--target-faces", "-3"});
  EXPECT_EQ(r.exit_code, 2);
  // --max-faces: exit 2 (an error line, then the usage hint), nothing written.
  test::write_text(dir / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  r = test::run_cli({"remesh", (dir / "tri.obj").string(), "-o", (dir / "big.obj").string(), "--target-faces",
                     "90000000"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.substr(0, r.err.find('\n')).find("--max-faces"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "big.obj"));
  test::write_text(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  r = test::run_cli({"remesh", (dir / "bad.obj").string(), "-o", (dir / "out.obj").string()});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.obj"));
}

// The split leaves quads with a 120° corner (from triangles) and a flat one (former T-vertices);
// the orthogonalization run again on the split mesh squares them without changing a count, and
// the all-quad result carries no T-vertex (OpenSubdiv and every DCC read it the same way).
TEST(Pipeline, PureQuadSmoothingSquaresTheSplitQuads) {
  ShapeOptions so;
  so.samples = 3000;
  so.seed = 5;
  const TriMesh torus = make_torus(1.0, 0.4, so).mesh;
  RemeshOptions o;
  o.target_faces = 2400;
  o.pure_quad = true;
  const RemeshResult smoothed = remesh(torus, o);
  o.smooth_pure_quad = false;
  const RemeshResult split = remesh(torus, o);
  ASSERT_TRUE(smoothed.pure_quad_smoothed);
  EXPECT_FALSE(split.pure_quad_smoothed);
  const QualityReport qs = compute_quality(to_raw_mesh(smoothed.cage));
  const QualityReport qp = compute_quality(to_raw_mesh(split.cage));
  std::printf("pure quad torus: angle deviation %.2f -> %.2f deg, planarity %.2f -> %.2f deg\n",
              qp.angle_dev_deg, qs.angle_dev_deg, qp.planarity_deg, qs.planarity_deg);
  EXPECT_EQ(smoothed.cage.n_faces(), split.cage.n_faces());
  EXPECT_EQ(qs.quads, static_cast<int>(smoothed.cage.n_faces()));
  EXPECT_TRUE(smoothed.tags.t_vertices.empty());
  EXPECT_LT(qs.angle_dev_deg, qp.angle_dev_deg - 0.5);
  EXPECT_LE(qs.planarity_deg, qp.planarity_deg + 0.05);
}

TEST(RemeshCli, PureQuadGivesOnlyQuadsAtTheTargetCount) {
  // --pure-quad: every face a quad, the face count (of the quads) within 2% of the target (the
  // structural phases aim 1.5% below, the fidelity refinement stops 1.5% above at the cage's own
  // split ratio), manifold and closed like the input torus (χ = 0), and a report with the split's
  // counts.
  test::TempDir dir;
  const std::string in = write_torus(dir, 3000, 5);
  const int target = 2400;
  auto r = test::run_cli({"remesh", in, "-o", (dir / "q.obj").string(), "--target-faces",
                          std::to_string(target), "--iterations", "20", "--pure-quad", "--report",
                          (dir / "r.json").string(), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RawMesh q = read_raw_mesh(dir / "q.obj");
  const int faces = static_cast<int>(q.faces.size());
  std::map<std::pair<int, int>, int> uses;
  for (const auto& f : q.faces) {
    EXPECT_EQ(f.size(), 4u);
    for (std::size_t i = 0; i < f.size(); ++i) ++uses[std::minmax(f[i], f[(i + 1) % f.size()])];
  }
  EXPECT_NEAR(faces, target, 0.02 * target);
  for (const auto& [e, n] : uses) EXPECT_EQ(n, 2) << e.first << "-" << e.second;  // closed, manifold
  EXPECT_EQ(static_cast<int>(q.points.size()) - static_cast<int>(uses.size()) + faces, 0);
  auto j = nlohmann::json::parse(test::read_text(dir / "r.json"));
  EXPECT_TRUE(j["options"]["pure_quad"].get<bool>());
  EXPECT_EQ(j["pure_quad"]["faces_after"].get<int>(), faces);
  EXPECT_GT(j["pure_quad"]["faces_before"].get<int>() * 4, faces * 9 / 10);
  EXPECT_TRUE(j["timings_seconds"].contains("pure_quad"));
}

}  // namespace
}  // namespace qc
