// Fits the vertex positions of a cage so that its level-K limit surface (our T-vertex-aware
// Catmull-Clark, subdiv/catmull_clark.h and subdiv/limit.h) approximates a reference triangle
// mesh M: Hoppe et al. 1994 / Marinov & Kobbelt 2005 style, the limit points of the level-K
// vertices as a sparse linear map of the cage (fit/limit_matrix.h). Method and evidence:
// docs/fitting.md.
//
// Each outer iteration: limit samples p = A x, their closest points q on M with M's normals n
// (core/surface_index.h), and one sparse linear least-squares step on the cage displacement D:
//   mean_i t_i w_i (n_i . (p_i - q_i))^2 + point_weight mean_i t_i |p_i - q_i|^2
//   + reference_weight mean_m t_m e_m |l(m) - m|^2
//   + r (fairness mean_v |umbrella(D)_v|^2 + tangent_weight mean_v |(I - n_v n_v^T) D_v|^2),
// where l(m) is the closest point to the vertex m of M on the current limit mesh (a barycentric
// combination of three limit points, so the term is linear too; point to point, so that tips and
// thin parts of M that no limit sample is near pull the limit out: the Hausdorff distance),
// w_i = 0 for pairs whose normals differ by more than 60 degrees (a limit point closest to the far
// side of a thin part of M), t = 1 + tail_emphasis ((d - d_max/2) / (d_max/2))^2 for the pairs of
// a side beyond half its maximum distance (1 otherwise), e_m = 1 + far_emphasis (d_m / rms)^2
// (off by default: it costs quad angles), r = regularization_decay^k in iteration k. The data
// terms are an operator A^T G (A V) on the displacement rows V (nothing assembled per step),
// solved with the constant terms by Jacobi-preconditioned conjugate gradients. Every term is a
// mean of squared lengths, so the weights are dimensionless and the fit is scale-free. The samples
// are the exact (defined) rows of A; the limit mesh of the reference side and the step guard
// gives level-K T-vertices the mean of the two ends of their long edge.
// Step guard: the cage vertices under a limit face the step flips against M (the face's Newell
// normal against M's normals at its corners' closest points) take half their step back, for up
// to six rounds (the last sends them back to their previous positions); with TVertexGuard::Keep
// also those around an n-gon corner whose T status (subdiv/t_split.h) the step changes; if that
// does not settle the step is halved, and given up after max_backoffs halvings. Faces where M's
// normals at the corners disagree (sharp features, thin parts, spike tips: the corner test
// misjudges) are left to the test after the fit: for K = 1 the level-2 limit faces below them are
// tested as core/metrics.h counts flips, and the cage vertices under a new flip move back by
// halves, kept only if the two-sided maximum distance does not rise. If the fitted cage ends with
// a higher two-sided data energy (sample term plus reference term, point to point) than the
// input, the input is returned.
// Constraints (the choice where the papers differ): vertices with the crease rule (crease and
// boundary curves of the cage) slide along the line through their two crease neighbours, corner
// vertices (corner rule, crease ends, non-manifold) stay put, a T-vertex keeps its place between
// the two ends of its long edge (d_t = (1-s) d_a + s d_b), so crease curves, boundaries and T
// structure keep their topology.
#pragma once

#include "core/raw_mesh.h"
#include "core/surface_index.h"

#include <vector>

namespace qc {

/// Whether the step guard keeps the T-vertices subdiv/t_split.h finds (see the header comment).
enum class TVertexGuard { Keep, Ignore };

struct LimitFitOptions {
  int levels = 1;                     // samples: the limit points of the level-K vertices (1..4; the
                                      // limit surface is the same, level 1 gives 4 per quad)
  int iterations = 3;                 // outer iterations (correspondences, solve, guarded step)
  double fairness = 2.5;              // umbrella term of the displacement (dimensionless weight)
  double point_weight = 0.1;          // point-to-point term (dimensionless weight)
  double tangent_weight = 5.0;        // tangential displacement of cage vertices (dimensionless)
  double reference_weight = 6.0;      // reference side: M's vertices to the limit (dimensionless)
  double regularization_decay = 1.0;  // fairness and tangent terms times this per outer iteration (0..1];
                                      // 0.1 with 10 iterations and reference_weight 1 removes noise
                                      // from a perturbed control mesh (docs/fitting.md), 1 for cages
  double tail_emphasis = 1.5;         // both sides: pairs beyond half the side's maximum distance weigh
                                      // 1 + tail_emphasis ((d - max/2) / (max/2))^2 (dimensionless)
  double far_emphasis = 0.0;          // reference side: extra weight of far pairs, 1 + far_emphasis (d / rms)^2 (<= 101)
  double t_angle_tolerance_deg = 10;  // T-vertex detection (SubdivOptions::t_angle_tolerance_deg)
  TVertexGuard t_vertices = TVertexGuard::Ignore;  // Keep: revert steps that change T-vertices
  int max_backoffs = 5;               // step halvings before a flipping step is given up
  int solver_max_iterations = 400;    // conjugate-gradient iterations per step
  double solver_tolerance = 1e-7;     // relative residual of the conjugate gradients
  double min_rms_gain = -1;           // stop when an iteration lowers the sample RMS by less (relative;
                                      // the default stops only when it doubles: the two-sided
                                      // objective can gain while the samples' RMS rises a little)
};

struct LimitFitStats {
  int cage_vertices = 0, free_vertices = 0, sliding_vertices = 0, fixed_vertices = 0, t_vertices = 0;
  long samples = 0;                     // limit points fitted
  int iterations = 0;                   // accepted steps
  int backoffs = 0;                     // step halvings
  long reverted_vertices = 0;           // cage vertex moves halved or undone by the step guard (flips)
  long t_reverted_vertices = 0;         // the same for T-vertex changes
  long fine_checked = 0;                // level-(K+1) limit faces tested exactly after the fit
  int fine_repairs_undone = 0;          // 1 when moving back under level-(K+1) flips raised the max distance
  int rejected_steps = 0;               // steps given up (still flipping after max_backoffs)
  int solver_iterations = 0;            // conjugate-gradient iterations, all steps
  // One-sided distances of the limit samples to M (% of M's bounding-box diagonal).
  double sample_rms_before_pct = 0, sample_rms_after_pct = 0;
  double sample_max_before_pct = 0, sample_max_after_pct = 0;
  long flipped_before = 0, flipped_after = 0;  // limit faces oriented against M
  int colours = 0, probes = 0;          // of the limit matrix (fit/limit_matrix.h)
  double seconds_matrix = 0, seconds_total = 0;
  double seconds_correspond = 0, seconds_solve = 0, seconds_guard = 0;  // parts of the outer iterations
  double seconds_setup = 0, seconds_repair = 0;  // set-up beside the matrix, level-(K+1) repair
};

struct LimitFitResult {
  std::vector<Vec3d> points;  // fitted cage positions (same order as the cage)
  LimitFitStats stats;
};

/// Fits `cage` (faces and tags unchanged) to `reference`. Throws InputError for an invalid cage,
/// UsageError for options out of range.
LimitFitResult fit_limit(const RawMesh& cage, const SurfaceIndex& reference, const LimitFitOptions& options = {});

}  // namespace qc
