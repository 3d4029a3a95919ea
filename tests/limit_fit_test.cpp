// Limit fitting (fit/limit_fit.h) on generated shapes: a refined quad cube fitted to a sphere and
// to a rounded box (limit RMS and Hausdorff down, no flipped limit faces), crease and corner
// constraints (corners fixed, crease vertices on their crease line, tags untouched), T-vertices on
// their long edge, determinism, option checks; and the public spot control mesh, perturbed, fitted
// back to spot.obj (RMS and Hausdorff within the control mesh's own).
#include "core/errors.h"
#include "core/io.h"
#include "core/load.h"
#include "fit/limit_deviation.h"
#include "fit/limit_fit.h"
#include "remesh/pipeline.h"
#include "subdiv/catmull_clark.h"
#include "testing/cage_builders.h"
#include "testing/shapes.h"
#include "support/fixtures.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace qc;

namespace {

/// The cube refined `levels` times (plain Catmull-Clark points) as a cage; with creases on the
/// cube's 12 edges when `sharp_edges`.
enum class CubeEdges { Smooth, Creased };
RawMesh refined_cube(int levels, CubeEdges edges, double half = 1.0) {
  RawMesh cube = test::quad_cube(Vec3d(-half, -half, -half), 2 * half);
  if (edges == CubeEdges::Creased)
    cube.tags.creases = {{0, 1, 10}, {1, 3, 10}, {3, 2, 10}, {2, 0, 10}, {4, 5, 10}, {5, 7, 10},
                         {7, 6, 10}, {6, 4, 10}, {0, 4, 10}, {1, 5, 10}, {2, 6, 10}, {3, 7, 10}};
  SubdivOptions o;
  o.levels = levels;
  const SurfaceMesh s = subdivide(cube, o);
  RawMesh out;
  out.points = s.points;
  out.faces = s.faces;
  out.tags.creases = s.tags.creases;
  out.tags.corners = s.tags.corners;
  return out;
}

LimitDeviation deviation(const RawMesh& cage, const SurfaceIndex& ref) {
  LimitDeviationOptions o;
  o.samples = 20000;
  return limit_deviation(cage, ref, o);
}

TEST(LimitFit, CubeCageFittedToSphere) {
  const RawMesh cage = refined_cube(2, CubeEdges::Smooth, 0.62);
  const TriMesh sphere = test::icosphere_trimesh(4, 1.0);
  const SurfaceIndex index(sphere);
  const LimitDeviation before = deviation(cage, index);
  const LimitFitResult fit = fit_limit(cage, index);
  RawMesh fitted = cage;
  fitted.points = fit.points;
  const LimitDeviation after = deviation(fitted, index);
  EXPECT_LE(after.rms_pct, 0.6 * before.rms_pct) << before.rms_pct << " -> " << after.rms_pct;
  EXPECT_LT(after.hausdorff_pct, before.hausdorff_pct);
  EXPECT_EQ(after.flipped_pct, 0.0);
  EXPECT_EQ(fit.stats.flipped_after, 0);
  EXPECT_GE(fit.stats.iterations, 1);
  EXPECT_EQ(fit.stats.free_vertices, static_cast<int>(cage.points.size()));
  EXPECT_LT(fit.stats.sample_rms_after_pct, 0.6 * fit.stats.sample_rms_before_pct);
  // Deterministic.
  const LimitFitResult again = fit_limit(cage, index);
  ASSERT_EQ(again.points.size(), fit.points.size());
  for (size_t i = 0; i < fit.points.size(); ++i) EXPECT_EQ(again.points[i], fit.points[i]);
}

TEST(LimitFit, CreasedCubeKeepsCornersAndCreaseLines) {
  // A creased cube's limit is the cube; its face vertices pushed in and out are fitted back.
  const RawMesh clean = refined_cube(2, CubeEdges::Creased);
  RawMesh cage = clean;
  std::vector<char> on_crease(cage.points.size(), 0);
  for (const auto& c : cage.tags.creases) on_crease[c.v0] = on_crease[c.v1] = 1;
  ShapeRng rng(3);
  for (size_t v = 0; v < cage.points.size(); ++v)
    if (!on_crease[v]) cage.points[v] *= 1.0 + 0.05 * rng.normal();
  ShapeOptions so;
  so.samples = 3000;
  const TriMesh box = make_rounded_box(1, 1, 1, 0, so);
  const SurfaceIndex index(box);
  const LimitDeviation before = deviation(cage, index);
  LimitFitOptions o;
  o.fairness = 0.03;  // the displacement to find is the noise itself (as for spot below)
  o.tangent_weight = 0.03;
  const LimitFitResult fit = fit_limit(cage, index, o);
  RawMesh fitted = cage;
  fitted.points = fit.points;
  const LimitDeviation after = deviation(fitted, index);
  EXPECT_LT(after.rms_pct, 0.6 * before.rms_pct) << before.rms_pct << " -> " << after.rms_pct;
  EXPECT_EQ(after.flipped_pct, 0.0);
  EXPECT_EQ(fit.stats.fixed_vertices, 8);      // the cube's corners (three crease edges each)
  EXPECT_EQ(fit.stats.sliding_vertices, 36);   // 3 interior crease vertices on each of 12 edges
  // Corners stay, crease vertices move along the line of their crease neighbours.
  for (size_t v = 0; v < cage.points.size(); ++v) {
    std::vector<int> ends;
    for (const auto& c : cage.tags.creases)
      if (c.v0 == static_cast<int>(v) || c.v1 == static_cast<int>(v)) ends.push_back(c.v0 == static_cast<int>(v) ? c.v1 : c.v0);
    const Vec3d d = fit.points[v] - cage.points[v];
    if (ends.size() > 2) {
      EXPECT_EQ(d.norm(), 0.0) << v;
    }
    if (ends.size() == 2) {
      const Vec3d line = (cage.points[ends[1]] - cage.points[ends[0]]).normalized();
      EXPECT_LT((d - dot(d, line) * line).norm(), 1e-12) << v;
    }
  }
}

TEST(LimitFit, TVerticesStayOnTheirLongEdge) {
  TGridSpec spec;
  spec.splits = {{2, 1, 2}, {4, 2, 2}};  // one T-vertex per side (longer spans are split first)
  spec.amplitude = 0.0;
  const RawMesh cage = make_t_grid(spec);
  TriMesh ref = test::tri_grid(12, 0.5);
  for (VertexHandle v : ref.vertices()) {
    const Vec3d p = ref.point(v);
    ref.set_point(v, Vec3d(p[0], p[1] * 4.0 / 6.0, 0.2 * std::sin(0.8 * p[0]) * std::cos(0.6 * p[1])));
  }
  const SurfaceIndex index(ref);
  const LimitFitResult fit = fit_limit(cage, index);
  EXPECT_GT(fit.stats.t_vertices, 0);
  EXPECT_LT(fit.stats.sample_rms_after_pct, fit.stats.sample_rms_before_pct);
  // Every added (split) vertex stays collinear with the grid corners of its cell side.
  const int nx = spec.nx;
  for (size_t v = static_cast<size_t>((spec.nx + 1) * (spec.ny + 1)); v < cage.points.size(); ++v) {
    const Vec3d p0 = cage.points[v];
    const int i = static_cast<int>(std::lround(p0[0]));
    const int j = static_cast<int>(std::floor(p0[1]));
    const Vec3d a = fit.points[j * (nx + 1) + i], b = fit.points[(j + 1) * (nx + 1) + i];
    const Vec3d ab = (b - a).normalized(), ap = fit.points[v] - a;
    EXPECT_LT((ap - dot(ap, ab) * ab).norm(), 1e-9) << v;
  }
}

TEST(LimitFit, RejectsBadOptions) {
  const RawMesh cage = test::quad_cube();
  const TriMesh sphere = test::icosphere_trimesh(2);
  const SurfaceIndex index(sphere);
  LimitFitOptions o;
  o.levels = 0;
  EXPECT_THROW(fit_limit(cage, index, o), UsageError);
  o = {};
  o.fairness = -1;
  EXPECT_THROW(fit_limit(cage, index, o), UsageError);
  o = {};
  o.regularization_decay = 0;
  EXPECT_THROW(fit_limit(cage, index, o), UsageError);
  o = {};
  o.iterations = 0;
  const LimitFitResult none = fit_limit(cage, index, o);
  EXPECT_EQ(none.points, cage.points);
}

/// spot_control_mesh.obj, perturbed by 1% of its diagonal (fixed seed), fitted to spot.obj: the
/// limit comes back to within the unperturbed control mesh's own limit deviation.
TEST(LimitFit, RecoversSpotFromNoisyControlMesh) {
  QC_REQUIRE_SHARED(control_path, "meshes/spot_control_mesh.obj");
  QC_REQUIRE_SHARED(spot_path, "meshes/spot.obj");
  const RawMesh control = read_raw_mesh(control_path);
  const TriMesh spot = load_trimesh(spot_path.string());
  const SurfaceIndex index(spot);
  Vec3d lo = control.points[0], hi = lo;
  for (const auto& p : control.points) lo.minimize(p), hi.maximize(p);
  const double sigma = 0.01 * (hi - lo).norm();
  RawMesh noisy = control;
  ShapeRng rng(7);
  for (auto& p : noisy.points) p += sigma * Vec3d(rng.normal(), rng.normal(), rng.normal());
  const LimitDeviation own = deviation(control, index), start = deviation(noisy, index);
  LimitFitOptions o;  // the default fairness and tangent weights, decaying tenfold per iteration
  o.iterations = 10;  // (the displacement to find is the noise itself), and a plain two-sided fit
  o.regularization_decay = 0.1;  // (the noise makes every pair on either side far)
  o.reference_weight = 1;
  const LimitFitResult fit = fit_limit(noisy, index, o);
  RawMesh fitted = noisy;
  fitted.points = fit.points;
  const LimitDeviation after = deviation(fitted, index);
  EXPECT_GT(start.rms_pct, 2 * own.rms_pct);
  EXPECT_LE(after.rms_pct, 0.8 * own.rms_pct) << "own " << own.rms_pct << " noisy " << start.rms_pct;
  EXPECT_LE(after.hausdorff_pct, own.hausdorff_pct) << "own " << own.hausdorff_pct << " noisy " << start.hausdorff_pct;
  EXPECT_LT(after.hausdorff_pct, 0.5 * start.hausdorff_pct);
  EXPECT_EQ(fit.stats.flipped_after, 0);
}

/// kitten remeshed to 1000 faces and fitted with the defaults: the level-2 limit gains no face
/// flipped against the input (where the level-1 step guard leaves one, the level-2 test after the
/// fit moves its cage vertices back), limit RMS under 0.45x, Hausdorff under 0.8x the unfitted
/// limit's (measured 0.41x and 1.39 -> 1.03%; the cage itself is 0.70% off: at the ear tip the
/// fitted limit stays farther than the cage's faces).
TEST(LimitFit, KittenAt1000GainsNoFlippedLevel2Face) {
  QC_REQUIRE_SHARED(kitten_path, "meshes/kitten.obj");
  const TriMesh kitten = load_trimesh(kitten_path.string());
  RemeshOptions ro;
  ro.target_faces = 1000;
  ro.threads = 1;
  const RemeshResult r = remesh(kitten, ro);
  RawMesh cage = to_raw_mesh(r.cage);
  cage.tags = r.tags;
  const SurfaceIndex index(kitten);
  const LimitFitResult fit = fit_limit(cage, index);
  RawMesh fitted = cage;
  fitted.points = fit.points;
  const LimitDeviation before = deviation(cage, index), after = deviation(fitted, index);
  QualityReport q;
  QualityOptions qo;
  qo.samples = 20000;
  compare_to_reference(cage, index, &q, qo);
  EXPECT_GT(fit.stats.fine_checked, 0);  // kitten's ears and paws: faces the corner test misjudges
  EXPECT_LE(std::lround(after.flipped_pct * after.limit_faces / 100), std::lround(before.flipped_pct * before.limit_faces / 100))
      << before.flipped_pct << " -> " << after.flipped_pct;
  EXPECT_LT(after.rms_pct, 0.45 * before.rms_pct) << before.rms_pct << " -> " << after.rms_pct;
  EXPECT_LT(after.hausdorff_pct, 0.8 * before.hausdorff_pct) << before.hausdorff_pct << " -> " << after.hausdorff_pct
                                                           << ", cage " << q.hausdorff_pct;
}

/// `quadcage fit` through the CLI: the fitted cage keeps faces and `t crease` tags, the report
/// holds the limit deviation before and after, and the error contract.
TEST(LimitFitCli, FitsAndKeepsTags) {
  test::TempDir dir;
  RawMesh cage = refined_cube(1, CubeEdges::Creased, 0.7);
  const std::string in = (dir / "cage.obj").string(), ref = (dir / "sphere.obj").string();
  const std::string out = (dir / "fit.obj").string(), report = (dir / "fit.json").string();
  write_mesh(in, cage);
  write_mesh(ref, test::icosphere(3, 1.0));
  auto r = test::run_cli({"fit", in, "--ref", ref, "-o", out, "--report", report, "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RawMesh fitted = read_raw_mesh(out);
  EXPECT_EQ(fitted.faces, cage.faces);
  EXPECT_EQ(fitted.tags.creases.size(), cage.tags.creases.size());
  const auto j = nlohmann::json::parse(test::read_text(report));
  EXPECT_LT(j["limit_after"]["rms_pct"].get<double>(), j["limit_before"]["rms_pct"].get<double>());
  EXPECT_EQ(j["fit"]["fixed_vertices"].get<int>(), 8);
}

TEST(LimitFitCli, ErrorContract) {
  test::TempDir dir;
  const std::string in = (dir / "cage.obj").string();
  write_mesh(in, test::quad_cube());
  EXPECT_EQ(test::run_cli({"fit", in, "-o", (dir / "o.obj").string()}).exit_code, 2);  // no --ref
  EXPECT_EQ(test::run_cli({"fit", in, "--ref", in, "-o", (dir / "o.glb").string()}).exit_code, 2);
  EXPECT_EQ(test::run_cli({"fit", in, "--ref", in, "-o", (dir / "o.obj").string(), "--levels", "9"}).exit_code, 2);
  EXPECT_EQ(test::run_cli({"fit", in, "--ref", in, "-o", (dir / "o.obj").string(), "--regularization-decay", "0"}).exit_code, 2);
  EXPECT_EQ(test::run_cli({"fit", in, "--ref", in, "-o", (dir / "o.obj").string(), "--tail-emphasis", "-1"}).exit_code, 2);
  test::write_text(dir / "bad.obj", "v 0 0 0\nf 1 2 3\n");
  auto r = test::run_cli({"fit", (dir / "bad.obj").string(), "--ref", in, "-o", (dir / "o.obj").string()});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.obj"));
  r = test::run_cli({"fit", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--fairness"), std::string::npos);
  EXPECT_NE(r.out.find("--tail-emphasis"), std::string::npos);
  EXPECT_NE(r.out.find("--regularization-decay"), std::string::npos);
}

/// The pipeline's last stage (RemeshOptions::fit_limit): a remeshed torus, fitted, has a limit
/// surface nearer the input than the unfitted one, with the same faces.
TEST(LimitFit, PipelineStage) {
  ShapeOptions so;
  so.samples = 1500;
  const AnalyticShape torus = make_torus(1.0, 0.35, so);
  RemeshOptions o;
  o.target_faces = 300;
  const RemeshResult plain = remesh(torus.mesh, o);
  o.fit_limit = true;
  const RemeshResult fitted = remesh(torus.mesh, o);
  EXPECT_FALSE(plain.limit_fitted);
  ASSERT_TRUE(fitted.limit_fitted);
  EXPECT_GE(fitted.fit.iterations, 1);
  ASSERT_EQ(fitted.cage.n_faces(), plain.cage.n_faces());
  const SurfaceIndex index(torus.mesh);
  RawMesh a = to_raw_mesh(plain.cage), b = to_raw_mesh(fitted.cage);
  a.tags = plain.tags;
  b.tags = fitted.tags;
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_LT(deviation(b, index).rms_pct, 0.6 * deviation(a, index).rms_pct);
  EXPECT_TRUE(to_json(fitted, o).contains("limit_fit"));
  EXPECT_FALSE(to_json(plain, o).contains("limit_fit"));
}

}  // namespace
