// Denoising of a noisy input before the remesher's stages (ours; the paper assumes clean input,
// its ref. [35] estimates directions robustly instead). On an input read as noisy
// (build_reference, isotropic_remesh.h) the cross field, the curvature, the features and every
// projection work on a copy of M smoothed at its vertex scale: Taubin's λ|μ filter (Taubin 1995,
// "A signal processing approach to fair surface design"; λ = 0.5, μ = −0.53, uniform umbrella
// weights), which removes the vertex-scale noise without the shrinking of plain Laplacian steps.
// The umbrella averages the neighbours within neighbour_radius_rel_median_edge median edge
// lengths of M only: a CAD tessellation's long fan and strip edges are not at the vertex scale,
// and averaging across them slides vertices along the part (a crank's end caps pulled in by 3% of
// its diagonal with every neighbour, 0.5% without the long edges: docs/field.md).
//
// taubin_steps(mean_edge, target_length): the λ|μ pairs, min(max_steps, floor(max_steps (h / e)²)):
//   max_steps where M's edges e are at most the output's edge h, fewer where M is coarser than
//   the output (its noise is then at the output's own scale), 0 where e >= sqrt(max_steps) h.
// denoised(M, steps, options): M with every interior vertex filtered (boundary vertices stay); same
//   connectivity and handles, so features and field unknowns index it as they index M.
#pragma once

#include "core/mesh_types.h"

namespace qc {

struct DenoiseOptions {
  /// λ|μ pairs on an input that resolves the output (edges no longer than the target edge).
  int max_steps = 3;
  /// Neighbours farther than this many median edge lengths of M are left out of the umbrella
  /// (0 = every neighbour counts).
  double neighbour_radius_rel_median_edge = 4.0;
};

int taubin_steps(double mean_edge, double target_length, const DenoiseOptions& options = {});

TriMesh denoised(const TriMesh& M, int steps, const DenoiseOptions& options = {});

}  // namespace qc
