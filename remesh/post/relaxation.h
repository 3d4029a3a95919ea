// Smoothing of a quad-dominant cage whose vertices lie on the input surface M: the final
// relaxation with back-projection (paper §3.4.2, last paragraph; Fig. 8) and our
// orthogonalization after it. Both change positions only, never the connectivity. Algorithm,
// choices and measurements: docs/smoothing.md.
//
// relax_cage(cage, M, options) -> CageRelaxStats. Vertex classes (paper): regular = interior,
// valence 4, four quads: toward the average of its four neighbours; T-vertex (t_vertices.h):
// toward the midpoint of the edge it lies on (its two neighbours in the face where its corner is
// flat); irregular: fixed. Ours, where the paper is silent on features: a vertex with exactly two
// incident feature edges (feature curve or boundary) on a polyline straight within the flat
// tolerance slides along it toward the midpoint of its two feature neighbours (FeatureMode::Slide);
// feature corners never move. Jacobi iterations: p += step (target − p), then p = closest point
// on M; a move is undone when it folds an incident face, gives it a non-convex corner, or makes
// the vertex's faces less rectangular in sum (ours).
//
// orthogonalize_cage(cage, M, options) -> OrthogonalizeStats (ours): the paper's quality figure
// is the mean |θ − 90°| of quad corners, which averaging neighbours does not minimise. Each free
// vertex (interior, on no feature) takes over-relaxed steepest-descent steps in the tangent plane on
// E(v) = Σ (θ − θ*)² over the corners of its faces with four geometric corners (θ* = π/2, π at
// flat T corners), plus a cross-field term when a field is given and a planarity term when
// asked; θ is measured in space between the corner's edges at free vertices (the angle `stats`
// reports: on a coarse cage it differs from the tangent-plane angle by a few degrees where M
// curves; OrthogonalizeOptions::measure), in the tangent plane at flat corners and fixed
// vertices; kept only when E(v) drops and no face folds, then back-projected. Gauss-Seidel sweeps
// over a colouring of the free vertices (no two of a colour share a face): the same result for
// any thread count.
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
  /// Stop when the largest move is below this multiple of the cage's median edge length.
  double tolerance_rel_edge = 1e-4;
  enum class FeatureMode { Slide, Fixed };
  FeatureMode feature_mode = FeatureMode::Slide;
  int threads = 1;               // worker threads for the per-face and per-vertex loops (0 = hardware)
};

struct CageRelaxStats {
  int iterations = 0;            // iterations run
  int regular = 0, t_vertices = 0, feature_sliding = 0, fixed = 0;  // classes (first iteration)
  int reverted = 0;              // vertex moves undone (a face would fold or lose rectangularity)
  double first_max_move = 0, last_max_move = 0;  // in model units
};

/// How orthogonalize_cage measures the corners at its free vertices: in the tangent plane of M at
/// the corner's vertex (§3.4.1's corner geometry), or in space between the corner's two edges, as
/// `quadcage stats` measures the angle deviation (docs/smoothing.md "Orthogonalization").
enum class CornerMeasure { TangentPlane, Spatial };

struct OrthogonalizeOptions {
  CornerOptions corners;    // which corners are flat (target π) and which faces count
  /// Non-flat corners at free vertices (interior, on no feature); flat corners and those at other
  /// vertices are measured in the tangent plane either way.
  CornerMeasure measure = CornerMeasure::Spatial;
  int iterations = 10;      // sweeps
  /// Largest move per sweep, a multiple of the cage's median edge length.
  double max_step_rel_edge = 0.1;
  /// A vertex's first trial step along −∇E(v) is this multiple of the minimiser of E(v)'s
  /// Gauss-Newton model on that line, in (0, 2): each corner is shared by the free vertices of its
  /// face, so a step past a vertex's own minimum converges faster (successive over-relaxation;
  /// docs/smoothing.md "Orthogonalization").
  double over_relaxation = 1.5;
  /// Stop when the mean |θ − θ*| over the counted corners improves by less than this.
  double tolerance_deg = 1e-3;
  /// Optional cross field on M (§3.1): E(v) then also holds field_weight · Σ φ² over v's edges,
  /// φ the angle between the edge and the nearest of the field's four directions at the edge's
  /// midpoint (frames cached per sweep). Keeps the alignment of §3.3 while squaring corners.
  const CrossField* field = nullptr;
  double field_weight = 1.0;  // dimensionless, against the corner term (both in radians²)
  /// E(v) also holds planarity_weight · huber(2π − Σθ) over v's quads whose four corners are
  /// measured in space (the planarity `stats` reports: a quad's spatial corners sum to 2π only when
  /// it is planar); huber(r) = r² up to planarity_huber_deg, linear beyond, so that a quad which
  /// M's curvature bends at the cage's scale does not buy its planarity with its corners.
  /// Dimensionless, against the corner term (radians²); 0 = off (the default).
  double planarity_weight = 0.0;
  double planarity_huber_deg = 1.0;
  int threads = 1;          // worker threads for the vertices of one colour (0 = hardware)
  /// Optional, per vertex index of the cage: only vertices marked 1 may move (nullptr = all
  /// free vertices). The counted corners and the stopping test stay those of the whole cage.
  const std::vector<char>* movable = nullptr;
};

struct OrthogonalizeStats {
  int sweeps = 0;
  int free_vertices = 0;
  int colours = 0;          // colour classes of the free vertices (sweep phases)
  double mean_deviation_before_deg = 0, mean_deviation_after_deg = 0;  // over the counted corners
};

/// Orthogonalizes `cage` in place (see the header comment). M is the surface the vertices lie on.
OrthogonalizeStats orthogonalize_cage(PolyMesh& cage, const SurfaceIndex& M, const OrthogonalizeOptions& options = {});

/// Relaxes `cage` in place (see the header comment). M is the surface the vertices lie on.
CageRelaxStats relax_cage(PolyMesh& cage, const SurfaceIndex& M, const CageRelaxOptions& options = {},
                      Progress* progress = nullptr);

}  // namespace qc
