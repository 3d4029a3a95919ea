// End-to-end remeshing of the paper's models from ../shared/meshes (skipped when absent), small
// targets to stay fast: quad share, quad angle deviation, Hausdorff distance to the input,
// manifoldness and orientation of the cage (core/metrics.h).
//
// Issue 5 targets: >= 95% quads, mean quad angle deviation <= 6°, Hausdorff <= 0.5% of the
// diagonal, manifold, no flipped faces. NOT reached yet: each case asserts the level the
// implementation currently reaches (docs/alignment.md) with a margin, as a regression guard, and
// prints the measured values next to the issue target.
#include "core/load.h"
#include "core/io.h"
#include "core/metrics.h"
#include "remesh/pipeline.h"
#include "core/repair.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace qc {
namespace {

// Current levels (measured, docs/alignment.md) with a margin; issue targets in the comments.
struct Case {
  const char* file;
  int target_faces;
  double min_quad_pct;       // issue: 95
  double min_quad_with_t_pct;  // quads incl. T-quads (as the paper counts; issue 6: 98.5)
  double max_angle_dev_deg;  // issue: 6
  double max_hausdorff_pct;  // issue: 0.5
  double max_flipped_pct;    // issue: 0
  bool manifold;             // issue: true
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
  EXPECT_LE(q.hausdorff_pct, c.max_hausdorff_pct);
  EXPECT_LE(q.flipped_pct, c.max_flipped_pct);
  if (c.manifold) {
    EXPECT_EQ(q.nonmanifold_edges, 0);
  }
  EXPECT_EQ(q.components, 1);
  EXPECT_NEAR(q.faces, c.target_faces, 0.05 * c.target_faces);  // issue 6: ± 5%
}

// Session 3 levels (feature pruning, final-count re-runs, orthogonalization, merge fidelity),
// measured: fertility 87.1% / 4.86° / 1.05% / 0.27%, rockerarm 87.5% / 3.83° / 1.65% / 0.53%,
// kitten 83.6% / 5.84° / 1.78% / 0.10%, elephant 80.6% / 5.82° / 2.29% / 1.39% (quads / angle
// deviation / Hausdorff / flipped). Session 2: 55-74% quads, 9.5-15.5°.
// Session 4 (defect pairing, fidelity refinement): fertility 86.5% / 95.8% incl. T-quads / 4.88° /
// 1.12% / 0.13%, rockerarm 88.6 / 96.9 / 3.55° / 1.16% / 0.13%, kitten 83.7 / 95.9 / 6.40° /
// 2.10% / 0.30%, elephant 84.1 / 93.2 / 5.95° / 2.21% / 0.91%. At these sizes (a sixth of the
// paper's) the cages are coarse; at the paper's sizes see docs/RESULTS.md.
// Session 6 (fold repair, flipped faces split first by the fidelity refinement): flipped 0 / 0 / 0
// / 0.07% (elephant: one folded hexagon on the trunk, where the coarse cage spans a sharp bend);
// after the alignment changes and the calibrated resolution, elephant 0.00% (1531 faces).
TEST(RemeshShared, Fertility) { run_case({"fertility.off", 1500, 82, 93, 6.0, 1.4, 0.0, true}); }
TEST(RemeshShared, Rockerarm) { run_case({"rockerarm.off", 1500, 82, 94, 5.0, 1.5, 0.0, true}); }
TEST(RemeshShared, Kitten) { run_case({"kitten.obj", 1000, 78, 93, 7.0, 2.6, 0.0, true}); }
TEST(RemeshShared, Elephant) { run_case({"elephant.off", 1500, 75, 90, 7.0, 2.8, 0.1, false}); }

// Issue 6 acceptance at the paper's sizes (Table 1), the numbers docs/RESULTS.md reports:
// quads incl. T-quads >= 98.5%, mean angle deviation <= 4°, planarity <= 0.5°, Hausdorff <= 0.5%
// of the diagonal (200k samples, as `quadcage stats`), manifold, no flipped faces, faces ±5%.
// Measured in session 6 (incl. T / angle / Hausdorff): elephant 99.70 / 2.86° / 0.420%, fertility
// 99.71 / 2.32° / 0.342%, rockerarm 99.71 / 2.58° / 0.382%, kitten 99.47 / 3.49° / 0.377%, hand
// 99.95 / 1.64° / 0.242%. 7-20 s each on one thread.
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
}

TEST(RemeshPaperSize, Elephant) { run_paper_size("elephant.off", 10450); }
TEST(RemeshPaperSize, Fertility) { run_paper_size("fertility.off", 9486); }
// Rockerarm: 0.455% while the fidelity refinement's first pass could spend the whole budget on
// faces just over its limit; the second pass, which re-measures from the reference side, now keeps
// a quarter of it (postprocess.cpp, session 9): 0.405%.
TEST(RemeshPaperSize, Rockerarm) { run_paper_size("rockerarm.off", 6132, 0.43); }
TEST(RemeshPaperSize, Kitten) { run_paper_size("kitten.obj", 3916); }
TEST(RemeshPaperSize, Hand) { run_paper_size("hand.obj", 14763); }

}  // namespace
}  // namespace qc
