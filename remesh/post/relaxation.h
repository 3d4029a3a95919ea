// Final relaxation of a quad-dominant cage with back-projection onto the input surface M
// (paper §3.4.2, last paragraph; Fig. 8).
//
// Vertex classes (paper): regular = interior, valence 4, all four faces quads (4 vertices): moved
// toward the average of its four neighbours; T-vertex (t_vertices.h): moved toward the midpoint of
// the edge it lies on (its two neighbours in the face where its corner is flat); irregular (all the
// rest): fixed. Features (our addition, documented in docs/postprocess.md): a vertex with exactly two
// incident feature edges (a feature curve or the boundary) whose two non-feature sides are regular
// (valence 3 or 4) slides along its feature polyline toward the midpoint of its two feature
// neighbours when feature_mode = Slide; feature corners (1 or >= 3 feature edges) never move.
//
// One iteration (Jacobi, deterministic): targets from the current positions, p += step (target - p),
// back-projection p = closest point on M. A vertex move that would make an incident face non-convex
// or flip it (relative to its local normal) is undone, and so is a move that makes the vertex's faces
// less rectangular in sum (keep_rectangularity). Stops early when the largest move is below
// tolerance × the median edge length.
#pragma once

#include "remesh/cross_field.h"
#include "core/mesh_types.h"
#include "core/surface_index.h"
#include "remesh/post/t_vertices.h"

namespace qc {

class Progress;

struct CageRelaxOptions {
  CornerOptions corners;         // T-vertex detection thresholds (degrees)
  int iterations = 10;           // maximum number of smoothing iterations (paper: "iterating")
  double step = 0.5;             // fraction of the way to the target per iteration, in (0, 1]
  double tolerance = 1e-4;       // stop when max move < tolerance × median edge length
  enum class FeatureMode { Slide, Fixed };
  FeatureMode feature_mode = FeatureMode::Slide;
  bool back_project = true;      // project every moved vertex onto M (paper: "back-projection")
  /// Undo a vertex move when the summed |θ - 90°| of its faces' non-flat corners grows (ours: keeps
  /// the relaxation from trading rectangularity for uniformity on irregular cages).
  bool keep_rectangularity = true;
};

struct CageRelaxStats {
  int iterations = 0;            // iterations run
  int regular = 0, t_vertices = 0, feature_sliding = 0, fixed = 0;  // classes (first iteration)
  int reverted = 0;              // vertex moves undone because a face would fold
  double first_max_move = 0, last_max_move = 0;  // in model units
};

/// How orthogonalize_cage gets ∇E(v): analytically (default), or by central differences with a
/// step of 1e-3 median edge lengths (four more evaluations of E per vertex and sweep; sessions
/// before 8, kept for tests and ablation).
enum class OrthogonalizeGradient { Analytic, CentralDifference };

/// Orthogonalization (ours, after the relaxation of §3.4.2): the paper's quality measure is the
/// mean deviation of quad corners from π/2, which averaging neighbours does not minimise (and it
/// keeps irregular vertices fixed). Each free vertex (interior, not on a feature) takes gradient
/// steps in its tangent plane on E(v) = Σ (θ − θ*)² over all corners of its incident faces that
/// have four geometric corners (quads and T-quads), θ* = π/2, or π for flat (T) corners;
/// a step is kept only when E(v) decreases and no incident face folds or gains a non-convex
/// corner, then back-projected onto M. Gauss-Seidel sweeps over a colouring of the free vertices
/// (no two vertices of a colour share a face; greedy in vertex order): the colours run in order,
/// the vertices of one colour in parallel, and the result is the same for any thread count.
struct OrthogonalizeOptions {
  CornerOptions corners;    // which corners are flat (target π) and which faces count
  OrthogonalizeGradient gradient = OrthogonalizeGradient::Analytic;
  int iterations = 10;      // sweeps
  double max_step = 0.1;    // largest move per sweep, fraction of the median edge length
  double tolerance = 1e-3;  // stop when the mean |θ − θ*| improves by less than this (degrees)
  bool back_project = true;
  /// Optional cross field on M (§3.1): E(v) then also holds field_weight · Σ φ² over v's edges,
  /// φ the angle between the edge and the nearest of the field's four directions at the edge's
  /// midpoint (frames cached per sweep). Keeps the alignment of §3.3 while squaring corners.
  const CrossField* field = nullptr;
  double field_weight = 1.0;
  int threads = 1;          // worker threads for the vertices of one colour (0 = hardware)
};

struct OrthogonalizeStats {
  int sweeps = 0;
  int free_vertices = 0;
  int colours = 0;          // colour classes of the free vertices (sweep phases)
  double mean_deviation_before_deg = 0, mean_deviation_after_deg = 0;  // over the counted corners
};

/// Orthogonalizes `cage` in place (see above). M is the input surface the vertices lie on.
OrthogonalizeStats orthogonalize_cage(PolyMesh& cage, const SurfaceIndex& M, const OrthogonalizeOptions& options = {});

/// Relaxes `cage` in place. M is the input surface the vertices lie on.
CageRelaxStats relax_cage(PolyMesh& cage, const SurfaceIndex& M, const CageRelaxOptions& options = {},
                      Progress* progress = nullptr);

}  // namespace qc
