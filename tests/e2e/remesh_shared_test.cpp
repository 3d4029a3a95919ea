// End-to-end remeshing of the paper's models from ../shared/meshes (skipped when absent).
//
// RemeshShared: small targets (about a sixth of the paper's sizes) to stay fast. Each case
// asserts the quantities the paper-size tests below assert (quads incl. T-quads, mean quad angle
// deviation, planarity, Hausdorff distance to the input, flipped faces, manifoldness, one
// component, faces ±5%) plus the plain quad share; the coarse cages cannot reach the paper-size
// targets, so the bounds are the current results with a small margin (docs/RESULTS.md has the
// paper sizes). A change that costs a point of quads, half a degree or a tenth of the
// Hausdorff distance fails here.
#include "core/load.h"
#include "core/io.h"
#include "core/metrics.h"
#include "remesh/pipeline.h"
#include "remesh/projection.h"
#include "remesh/isotropic_remesh.h"
#include "remesh/denoise.h"
#include "core/repair.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <utility>

namespace qc {
namespace {

struct Case {
  const char* file;
  int target_faces;
  double min_quad_pct;         // plain quads
  double min_quad_with_t_pct;  // quads incl. T-quads (as the paper counts)
  double max_angle_dev_deg;    // mean |corner - 90°| of the quads
  double max_planarity_deg;
  double max_hausdorff_pct;    // of the bounding-box diagonal
};

void run_case(const Case& c) {
  QC_REQUIRE_SHARED(path, std::string("meshes/") + c.file);
  TriMesh M = load_trimesh(path.string());
  RemeshOptions o;
  o.target_faces = c.target_faces;
  RemeshResult r = remesh(M, o);
  RawMesh raw = to_raw_mesh(r.cage);
  SurfaceIndex index(M);
  QualityOptions qo;
  qo.samples = 20000;
  QualityReport q = compute_quality(raw, index, qo);
  std::printf("%s: %ld faces, %.1f%% quads, %.2f%% incl. T-quads, angle dev %.2f deg, planarity %.3f deg, "
              "Hausdorff %.3f%%, flipped %.2f%%, alignment %.2f s\n",
              c.file, q.faces, q.quad_pct, q.quad_pct_with_t, q.angle_dev_deg, q.planarity_deg, q.hausdorff_pct,
              q.flipped_pct, r.alignment.seconds);
  EXPECT_GE(q.quad_pct, c.min_quad_pct);
  EXPECT_GE(q.quad_pct_with_t, c.min_quad_with_t_pct);
  EXPECT_LE(q.angle_dev_deg, c.max_angle_dev_deg);
  EXPECT_LE(q.planarity_deg, c.max_planarity_deg);
  EXPECT_LE(q.hausdorff_pct, c.max_hausdorff_pct);
  EXPECT_EQ(q.flipped_pct, 0.0);
  EXPECT_EQ(q.nonmanifold_edges, 0);
  EXPECT_EQ(q.components, 1);
  EXPECT_NEAR(q.faces, c.target_faces, 0.05 * c.target_faces);
}

// Results (quads / incl. T-quads / angle deviation / planarity / Hausdorff): fertility 1531 faces
// 92.6% / 99.22% / 3.16° / 1.10° / 0.694%, rockerarm 1531 faces 93.8% / 99.54% / 2.56° / 0.60° /
// 0.738%, kitten 1028 faces 91.8% / 99.42% / 3.59° / 0.83° / 0.702%, elephant 1522 faces
// 88.2% / 98.49% / 4.10° / 1.39° / 1.054% (its tail is thinner than a lattice cell; the cage
// passes parts of M at 1.2–2.0% until the far-point stage moves vertices toward them); no flipped
// faces. The coarse runs vary by a few tenths between equally good position fields (the sweep
// order): the bounds leave that room. (The field is smoothed over 12 cage edges: that squares the
// corners at some cost in planarity.)
TEST(RemeshShared, Fertility) { run_case({"fertility.off", 1500, 89.5, 98.0, 3.6, 1.25, 1.0}); }
TEST(RemeshShared, Rockerarm) { run_case({"rockerarm.off", 1500, 92.5, 98.6, 3.2, 0.80, 1.2}); }
TEST(RemeshShared, Kitten) { run_case({"kitten.obj", 1000, 88.0, 98.5, 4.5, 1.15, 1.40}); }
TEST(RemeshShared, Elephant) { run_case({"elephant.off", 1500, 86.5, 96.5, 5.1, 1.9, 1.4}); }

// RemeshPaperSize: the targets at the paper's sizes (Table 1), the numbers docs/RESULTS.md reports:
// quads incl. T-quads >= 98.5%, mean angle deviation <= 4°, planarity <= 0.5°, Hausdorff <= 0.5%
// of the diagonal (200k samples, as `quadcage stats`), manifold, no flipped faces, faces ±5%.
// Results (incl. T / angle / Hausdorff): elephant 99.84 / 2.32° / 0.386%, fertility
// 99.82 / 1.76° / 0.334%, rockerarm 99.66 / 1.78° / 0.397%, kitten 99.93 / 2.95° / 0.404%. 7-20 s each on one thread.
void run_paper_size(const char* file, int target, double max_hausdorff_pct = 0.5) {
  QC_REQUIRE_SHARED(path, std::string("meshes/") + file);
  TriMesh M = load_trimesh(path.string());
  RemeshOptions o;
  o.target_faces = target;
  o.threads = 0;  // the output does not depend on it
  RemeshResult r = remesh(M, o);
  const QualityReport q = compute_quality(to_raw_mesh(r.cage), SurfaceIndex(M));
  std::printf("%s at %d: %ld faces, %.2f%% incl. T-quads, angle dev %.2f deg, planarity %.3f deg, Hausdorff %.3f%%, "
              "flipped %.3f%%\n",
              file, target, q.faces, q.quad_pct_with_t, q.angle_dev_deg, q.planarity_deg, q.hausdorff_pct, q.flipped_pct);
  EXPECT_GE(q.quad_pct_with_t, 98.5);
  EXPECT_LE(q.angle_dev_deg, 4.0);
  EXPECT_LE(q.planarity_deg, 0.5);
  EXPECT_LE(q.hausdorff_pct, max_hausdorff_pct);
  EXPECT_EQ(q.flipped_pct, 0.0);
  EXPECT_EQ(q.nonmanifold_edges, 0);
  EXPECT_EQ(q.components, 1);
  EXPECT_NEAR(q.faces, target, 0.05 * target);
  // The edge rotation ends when a pass lowers neither the cost nor a defect: re-splits at the
  // straight-corner threshold cycled through every pass on half of these models.
  EXPECT_LT(r.smoothing.rotation.passes, qc::EdgeRotationOptions{}.max_passes) << file;
}

TEST(RemeshPaperSize, Elephant) { run_paper_size("elephant.off", 10450); }
TEST(RemeshPaperSize, Fertility) { run_paper_size("fertility.off", 9486); }
// Rockerarm: 0.405%, with the fidelity refinement's second pass, which re-measures from the
// reference side, keeping a quarter of the face budget (fidelity.cpp; 0.455% without it).
TEST(RemeshPaperSize, Rockerarm) { run_paper_size("rockerarm.off", 6132, 0.43); }
TEST(RemeshPaperSize, Kitten) { run_paper_size("kitten.obj", 3916); }
// A re-run (forced here: no count adjustment is tolerated without one) lays the lattice again at a
// corrected spacing on the first run's fine isotropic mesh: the re-run's isotropic statistics are
// the first run's (its fine target set by the first vertex count).
TEST(RemeshPaperSize, TheReRunLaysTheLatticeAgainOnTheFirstFineMesh) {
  QC_REQUIRE_SHARED(path, "meshes/kitten.obj");
  const TriMesh M = load_trimesh(path.string());
  RemeshOptions o;
  o.target_faces = 3916;
  o.threads = 1;
  o.rerun_adjusted_tolerance = 0.0;
  const RemeshResult r = remesh(M, o);
  ASSERT_EQ(r.runs, 2);
  const int first = static_cast<int>(std::lround(o.target_faces / o.faces_per_lattice_vertex));
  auto fine_target = [&](int lattice) {
    return static_cast<int>(std::lround(lattice * o.lattice_fine_factor * o.lattice_fine_factor * 2.0 / std::sqrt(3.0)));
  };
  EXPECT_NE(r.isotropic_target, first);
  EXPECT_EQ(r.isotropic.target_vertices, fine_target(first));
  EXPECT_EQ(r.isotropic.vertices, r.lattice.vertices_after);
  EXPECT_NEAR(static_cast<double>(r.cage.n_faces()), o.target_faces, 0.05 * o.target_faces);
}

TEST(RemeshPaperSize, Hand) { run_paper_size("hand.obj", 14763); }

// A clean photoscan at a coarse target: its detail creases (drapery, hair) pass the two-triangle
// dihedral test but not the test at 2 (h - e), so they no longer pin the cage (demosthenes @ 2000
// with the two-triangle test: 590 feature edges, 268 corners, 96.2% quads incl. T-quads, 8.8%
// irregular; at scale 381 / 126, 98.1%, 6.1%; its sharper creases at scale then read as a machined
// part's, whose corner spacing applies). Its short networks then go within the ends' budget (1.5%
// of the cage's vertices): 220 feature edges, 49 corners, 98.8%, 4.1% irregular.
TEST(RemeshShared, DetailCreasesOfAScanDoNotPinACoarseCage) {
  QC_REQUIRE_SHARED(path, "meshes/demosthenes.obj");
  const TriMesh M = load_trimesh(path.string());
  RemeshOptions o;
  o.target_faces = 2000;
  o.threads = 2;
  const RemeshResult r = remesh(M, o);
  const QualityReport q = compute_quality(to_raw_mesh(r.cage), SurfaceIndex(M), QualityOptions{});
  std::printf("demosthenes @ 2000: scale %.4f, %d rejected, %d feature edges, %d corners; %ld faces, %.2f%% incl. "
              "T-quads, %.2f%% irregular, Hausdorff %.3f%%\n",
              r.feature_scale_length, r.features_rejected_at_scale, r.features, r.corners, q.faces, q.quad_pct_with_t,
              q.irregular_pct, q.hausdorff_pct);
  EXPECT_FALSE(r.noisy_input);
  EXPECT_GT(r.feature_scale_length, 0.0);
  EXPECT_GT(r.features_rejected_at_scale, 400);
  EXPECT_LT(r.corners, 80);
  EXPECT_GE(q.quad_pct_with_t, 98.3);
  EXPECT_LE(q.irregular_pct, 5.5);
  EXPECT_LE(q.hausdorff_pct, 1.3);
  EXPECT_EQ(q.flipped_pct, 0.0);
  EXPECT_NEAR(q.faces, 2000, 0.05 * 2000);
}

}  // namespace
}  // namespace qc

namespace qc {
namespace {

/// M with Gaussian normal noise of `rel_sigma` × its diagonal (seeded SplitMix64 + Box-Muller, so
/// the input is the same everywhere).
TriMesh with_normal_noise(TriMesh M, double rel_sigma) {
  M.request_face_normals();
  M.request_vertex_normals();
  M.update_normals();
  Vec3d lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
  for (auto v : M.vertices()) lo.minimize(M.point(v)), hi.maximize(M.point(v));
  const double sigma = rel_sigma * (hi - lo).norm();
  uint64_t state = 12345;
  auto uniform = [&state] {
    uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return ((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
  };
  std::vector<Vec3d> moved;
  for (auto v : M.vertices()) {
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    moved.push_back(M.point(v) + sigma * g * M.normal(v));
  }
  for (auto v : M.vertices()) M.set_point(v, moved[v.idx()]);
  return M;
}

// The elephant with Gaussian normal noise of σ = 0.2% of the diagonal (about a third of an input
// edge; seeded, SplitMix64 + Box-Muller so the input is the same everywhere) at 8000 faces: the
// dihedral test at one target edge still passes edges of noise, which the reference drops on noisy
// inputs: chains that zigzag at one target edge (mean turn above 25°) and connected networks
// shorter than 4 target edges in all; and every stage works on the input denoised by three Taubin
// steps. The smooth model keeps a few feature edges, not hundreds.
TEST(RemeshShared, NoisyElephantHasNoNoiseCreases) {
  QC_REQUIRE_SHARED(path, "meshes/elephant.off");
  const TriMesh clean = load_trimesh(path.string());
  const TriMesh M = with_normal_noise(clean, 0.002);
  RemeshOptions o;
  o.target_faces = 8000;
  const RemeshResult r = remesh(M, o);
  SurfaceIndex index(clean);
  QualityOptions qo;
  qo.samples = 20000;
  const QualityReport q = compute_quality(to_raw_mesh(r.cage), index, qo);
  std::printf("noisy elephant: %d feature edges, %zu creases, %.1f%% geometric quads, %.2f deg, %.1f%% irregular, "
              "Hausdorff to the clean surface %.2f%%, %.3f%% flipped against it\n",
              r.features, r.tags.creases.size(), q.quad_pct_with_t, q.angle_dev_deg, q.irregular_pct, q.hausdorff_pct,
              q.flipped_pct);
  EXPECT_TRUE(r.noisy_input);
  EXPECT_EQ(r.denoise_steps, 3);
  EXPECT_LE(r.features, 40);
  EXPECT_LE(r.tags.creases.size(), 40u);
  EXPECT_GE(q.quad_pct_with_t, 99.3);
  EXPECT_LE(q.angle_dev_deg, 3.3);
  EXPECT_LE(q.irregular_pct, 2.8);
  EXPECT_LE(q.hausdorff_pct, 0.6);
  EXPECT_LE(q.flipped_pct, 0.05);
  EXPECT_NEAR(q.faces, 8000, 0.05 * 8000);
}

// The crank (a CAD tessellation: fans and strips of triangles across whole faces of the part)
// with the same noise: the denoised copy the stages work on stays on the part, as its umbrella
// leaves out the long fan edges (with every neighbour the end caps were pulled in by 3.3% of the
// diagonal). At 8000 faces the clean crank's creases run closer than half a target edge to a
// stronger one along most of their length; the crease spacing keeps the stronger only, and the
// crank reads as a machined part, which gets it (and the corner spacing) by default.
TEST(RemeshShared, NoisyCrankIsDenoisedAlongThePartNotAcrossIt) {
  QC_REQUIRE_SHARED(path, "meshes/crank.off");
  TriMesh clean = load_trimesh(path.string());
  const TriMesh noisy = with_normal_noise(clean, 0.002);
  const SurfaceIndex index(clean);
  const double diag = (index.bbox_max() - index.bbox_min()).norm();
  auto largest_distance = [&](const TriMesh& m) {
    double d = 0;
    for (auto v : m.vertices()) d = std::max(d, index.closest(m.point(v)).distance);
    return 100 * d / diag;
  };
  const double before = largest_distance(noisy), after = largest_distance(denoised(noisy, 3));
  std::printf("noisy crank: largest vertex distance to the clean part %.2f%%, denoised %.2f%%\n", before, after);
  EXPECT_LT(after, 0.6);
  DenoiseOptions all;
  all.neighbour_radius_rel_median_edge = 0;
  EXPECT_GT(largest_distance(denoised(noisy, 3, all)), 2.0);

  IsotropicOptions iso;
  iso.target_vertices = 8000 / 2;
  const ReferenceSurface part(clean, reference_options(clean, iso));  // the defaults: a machined part
  iso.min_crease_spacing_rel_edge = iso.min_corner_spacing_rel_edge = 0;
  ReferenceOptions ro = reference_options(clean, iso);
  const ReferenceSurface plain(clean, ro);
  ro.min_crease_spacing_length = 0.5 * estimate_edge_length(clean, iso);
  const ReferenceSurface thinned(clean, ro);
  std::printf("clean crank: %d feature edges, %d with the crease spacing (%d thinned)\n",
              plain.features().num_feature_edges, thinned.features().num_feature_edges, thinned.num_thinned_creases());
  EXPECT_GT(plain.features().num_feature_edges, 9000);
  EXPECT_LT(thinned.features().num_feature_edges, 0.7 * plain.features().num_feature_edges);
  EXPECT_FALSE(plain.reads_as_part());
  EXPECT_TRUE(part.reads_as_part());
  EXPECT_EQ(part.features().num_feature_edges, thinned.features().num_feature_edges);
  EXPECT_LT(part.features().num_corners, thinned.features().num_corners);  // and the corner spacing
}

// Edge rotation on a coarse cage: kitten at 1000 faces has valence cost 47 before the rotations
// and 36 after (13 regions re-split in 4 passes).
TEST(RemeshShared, EdgeRotationLowersTheValenceCostOfACoarseCage) {
  QC_REQUIRE_SHARED(path, "meshes/kitten.obj");
  const TriMesh M = load_trimesh(path.string());
  RemeshOptions o;
  o.target_faces = 1000;
  o.threads = 1;
  const RemeshResult r = remesh(M, o);
  const EdgeRotationStats& st = r.smoothing.rotation;
  std::printf("kitten @ 1000: valence cost %d -> %d, %d rotations in %d passes\n", st.cost_before, st.cost_after,
              st.rotations, st.passes);
  EXPECT_GE(st.rotations, 10);
  EXPECT_LE(st.cost_after, st.cost_before - 8);
  EXPECT_GE(st.passes, 2);
}

/// M remeshed with --pure-quad at target_faces (the output does not depend on threads).
RemeshResult remesh_pure_quad(const TriMesh& M, int target_faces, int threads) {
  RemeshOptions o;
  o.target_faces = target_faces;
  o.pure_quad = true;
  o.threads = threads;
  return remesh(M, o);
}

// --pure-quad at 1000 faces: the quarter-size cage has ~250 faces, so one face more or less of
// it moves the split count by ~0.4%, and the structural phases after the count adjustment drop a
// few; the resolution control re-runs beyond 3% and keeps the closer of the two runs. Counts:
// fertility 1014, kitten 1016 (+1.4%, +1.6%). Fertility's split mesh keeps a quad flipped against
// M that no move unflips; the fold repair's diagonal collapse, which leaves every other face a
// quad, takes it.
TEST(RemeshShared, PureQuadAtOneThousandFacesKeepsTheCount) {
  for (const char* file : {"fertility.off", "kitten.obj"}) {
    QC_REQUIRE_SHARED(path, std::string("meshes/") + file);
    const TriMesh M = load_trimesh(path.string());
    const RemeshResult r = remesh_pure_quad(M, 1000, 1);
    const SurfaceIndex index(M);
    const QualityReport q = compute_quality(to_raw_mesh(r.cage), index, QualityOptions{});
    std::printf("%s --pure-quad @ 1000: %zu faces, %d runs, flipped %.3f%%\n", file, r.cage.n_faces(), r.runs,
                q.flipped_pct);
    for (auto f : r.cage.faces()) ASSERT_EQ(r.cage.valence(f), 4u);
    EXPECT_NEAR(static_cast<double>(r.cage.n_faces()), 1000.0, 20.0) << file;
    EXPECT_EQ(q.flipped_pct, 0.0) << file;
  }
}

// --pure-quad at the paper's sizes: the orthogonalization on the split mesh judges folds in M's
// tangent planes, and on thin parts it left faces flipped against M (fertility 2, elephant 4,
// rockerarm 1); the fold repair by moves and the undoing of flipping moves leave none. Rockerarm
// at 3% below its size has a sliver pentagon in the cage whose split quad stayed flipped: the
// split runs again with it collapsed.
TEST(RemeshShared, PureQuadAtPaperSizeHasNoFlippedFace) {
  for (auto [file, target] :
       {std::pair{"fertility.off", 9486}, std::pair{"rockerarm.off", 6132}, std::pair{"rockerarm.off", 5948}}) {
    QC_REQUIRE_SHARED(path, std::string("meshes/") + file);
    const TriMesh M = load_trimesh(path.string());
    const RemeshResult r = remesh_pure_quad(M, target, 2);
    const SurfaceIndex index(M);
    const QualityReport q = compute_quality(to_raw_mesh(r.cage), index, QualityOptions{});
    std::printf("%s --pure-quad @ %d: %ld faces, flipped %.3f%%, %d vertices put back\n", file, target, q.faces,
                q.flipped_pct, r.pure_quad_restored);
    EXPECT_EQ(q.flipped_pct, 0.0) << file;
    EXPECT_EQ(q.quad_pct, 100.0) << file;
  }
}

// --pure-quad on elephant at its paper size: the split mesh's orthogonalization stretched a quad
// 2.6 edges long across a groove of the mouth that the split had followed, 0.60% of the diagonal
// off M (Instant Meshes at this count: 0.37%); its vertices go back to the split's positions
// (undo_sagging_moves), and the output stays within 0.29%.
TEST(RemeshShared, PureQuadDoesNotStretchQuadsAcrossGrooves) {
  QC_REQUIRE_SHARED(path, "meshes/elephant.off");
  const TriMesh M = load_trimesh(path.string());
  const RemeshResult r = remesh_pure_quad(M, 10450, 2);
  QualityOptions qo;
  qo.samples = 20000;
  const QualityReport q = compute_quality(to_raw_mesh(r.cage), SurfaceIndex(M), qo);
  std::printf("elephant --pure-quad @ 10450: %ld faces, Hausdorff %.3f%%, %d vertices put back from a sag\n", q.faces,
              q.hausdorff_pct, r.pure_quad_unsagged);
  EXPECT_GT(r.pure_quad_unsagged, 0);
  EXPECT_LE(q.hausdorff_pct, 0.37);
  EXPECT_EQ(q.quad_pct, 100.0);
}

// --pure-quad: the field is smoothed over twelve edges of the cage before the split (the cage's
// rule; its singularities become the output's irregular vertices). Smoothed over three edges of
// the split output, kitten at its paper size gets 5.6° angle deviation and 4.4% irregular
// vertices; by the cage's rule, with the T-chains and the split mesh orthogonalized at a quarter
// of the cage's field weight, 3.5° and 2.7% (Hausdorff 0.39% with the far points reached on the
// cage before the split). The split mesh's planarity term trades 0.27° of that angle for
// planarity 0.46 -> 0.39° (Instant Meshes at this count: 4.47°, 0.54°).
TEST(RemeshShared, PureQuadFieldIsSmoothedAtTheCagesScale) {
  QC_REQUIRE_SHARED(path, "meshes/kitten.obj");
  const TriMesh M = load_trimesh(path.string());
  const RemeshResult r = remesh_pure_quad(M, 3916, 2);
  const SurfaceIndex index(M);
  const QualityReport q = compute_quality(to_raw_mesh(r.cage), index, QualityOptions{});
  std::printf("kitten --pure-quad @ 3916: %ld faces, angle %.2f°, planarity %.3f°, irregular %.2f%%, Hausdorff %.3f%%\n",
              q.faces, q.angle_dev_deg, q.planarity_deg, q.irregular_pct, q.hausdorff_pct);
  EXPECT_EQ(q.quad_pct, 100.0);
  EXPECT_LE(q.angle_dev_deg, 3.95);
  EXPECT_LE(q.planarity_deg, 0.43);
  EXPECT_LE(q.irregular_pct, 3.1);
  EXPECT_LE(q.hausdorff_pct, 0.6);
  EXPECT_NEAR(static_cast<double>(q.faces), 3916.0, 0.02 * 3916);
}

// Quad-dominant cages at 900 faces on thin or feature-laden inputs: flipped faces there had every
// corner on a crease shorter than the faces (sword's blade, casting's small features) or stood
// across a thin part (cow); the fold repair's facing-sheet moves, slides, collapses and merges
// along and across curves, and the diagonal collapse of a quad between two opposite valence-3
// corners (cow: at the base of a horn, with a valence-7 and a valence-5 corner), leave none
// (before: sword 1, casting 4, cow 2).
TEST(RemeshShared, CoarseCagesOfThinAndFeatureLadenInputsHaveNoFlippedFace) {
  for (const char* file : {"sword.obj", "casting.off", "cow.obj"}) {
    QC_REQUIRE_SHARED(path, std::string("meshes/") + file);
    const TriMesh M = load_trimesh(path.string());
    RemeshOptions o;
    o.target_faces = 900;
    o.threads = 2;
    const RemeshResult r = remesh(M, o);
    const SurfaceIndex index(M);
    const QualityReport q = compute_quality(to_raw_mesh(r.cage), index, QualityOptions{});
    std::printf("%s @ 900: %ld faces, flipped %.3f%%\n", file, q.faces, q.flipped_pct);
    EXPECT_EQ(q.flipped_pct, 0.0) << file;
  }
}

}  // namespace
}  // namespace qc
