// Incremental alignment of the working mesh M' to the cross field of M (Lai, Kobbelt & Hu 2010,
// §3.3 and §4): the vertices of the triangle mesh M' slide over M until (some of) its edges follow
// the frame field (X = minimum, Y = maximum principal direction). Each iteration, Jacobi style (all
// vertices read the previous state; the result is the same for any thread count):
//   §4.1  the 1-ring of v is mapped to the plane by the exponential map (lengths kept, angles
//         scaled to 2π, π at the boundary), rotated so that v's frame axes are the x and y axes;
//         per axis +X, +Y, -X, -Y (0..3) the edge of least angle to it is the candidate.
//   §4.2  curl compensation: a candidate E becomes (E·X_e, E·Y_e) in the frame at its midpoint.
//   §4.4  chains of well-aligned candidate edges (candidate of both end vertices).
//   §4.3  targets: collinearity, snapping, relaxation, blended with the schedule's α, β, damped by λ.
//         The displacement is mapped back to 3D through the 1-ring and projected onto M (§3.3).
//   §3.3  collapse below Θmin, split above Θmax, flip above Φmax; folding moves are undone.
// Choices where the paper is vague (evidence in docs/alignment.md, tests in alignment_test.cpp):
//   - §4.1 rotation of the exponential map: the least-squares one (circular mean of the frame
//     angle minus the map angle, weighted by the squared projected edge lengths).
//   - §4.1 candidate conflicts: an edge serves at most one axis; (edge, axis) pairs are assigned
//     greedily by increasing angle; a candidate more than candidate_max_angle_deg off is rejected.
//   - §4.2 edge frames: during the iterations the normalized means of the end vertices' axes
//     (align_detail::edge_curl); the reported final figures use frames at the projected midpoints.
//   - §4.3 fewer than four candidates: a coordinate whose perpendicular pair has one candidate
//     snaps only; two but an incomplete other pair: collinearity and snapping (α, 1-α); none: the
//     coordinate is not updated. A move stays within half of the ring triangle it points into.
//   - §4.3 schedule: α falls linearly from alpha0 to 0 over alpha_fraction of the iterations, then
//     β rises to beta_max over beta_fraction; the motion tolerance stops only once β = beta_max.
//   - §4.4 by default only the chain-averaged relaxation (last paragraph) is applied, from the
//     first iteration with β > 0; the rigid chain moves with virtual edges are `aggregation`.
//     A chain end without continuation anchors it (virtual edge (Σ x_i, 0)); a cycle gets only
//     the averaged relaxation.
//   - §3.3 Θmin, Θmax are relative to a per-vertex target length h (mean incident edge length of
//     the initial M', carried through splits and collapses), which keeps the isotropic stage's
//     curvature-adaptive density. Features: corners never move, curve and boundary vertices move
//     along their edges and are projected onto the input curves; updates never break features.
//   - Folds: a move turning a triangle by more than ~78° against its previous normal, to near-zero
//     area, or more than acos(reference_fold_min_cos) from M's normal at a moved corner is undone.
// Units: lengths and positions in M's units, option angles in degrees. Parallel over `threads`
// (per-element writes, sums in fixed chunks); the serial steps (chain walks, fold undo rounds,
// §3.3 operations) run in index order, so any thread count gives the same bits.
#pragma once

#include "core/mesh_types.h"
#include "remesh/projection.h"

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace qc {

class CrossField;
class Progress;

/// Defaults are the paper's values where it gives one (§4.3: λ, α, β; §4.1: π/3).
struct AlignmentOptions {
  int iterations = 50;              // total iterations of the schedule (§4.3); CLI --iterations
  double lambda = 0.5;              // damping λ in (0, 1] (§4.3)
  double alpha0 = 0.3;              // initial collinearity weight α (§4.3), decreased to 0
  double beta_max = 0.2;            // final relaxation weight β (§4.3)
  double alpha_fraction = 0.5;      // share of the iterations over which α decreases to 0
  double beta_fraction = 0.25;      // share of the iterations over which β rises to beta_max
  double candidate_max_angle_deg = 60.0;  // §4.1: candidates further off their axis are rejected
  bool aggregation = false;         // §4.4 rigid chains with virtual edges (CLI --aggregation)
  bool chain_relaxation = true;     // §4.4 chain-averaged relaxation; off = per-vertex relaxation
  double well_aligned_deg = 5.0;    // §4.4: an edge this close to an axis is well aligned
  double chain_max_step_rel_link = 0.1;  // aggregation: |chain step across| <= this × mean link
                                         // length of the chain (0 = unlimited)
  double collapse_ratio = 0.5;      // §3.3 Θmin = collapse_ratio × target length h
  double split_ratio = 1.6;         // §3.3 Θmax = split_ratio × h; > 2·collapse_ratio
  double flip_epsilon_deg = 10.0;   // §3.3 Φmax = 180° − flip_epsilon_deg
  double reference_fold_min_cos = 0.25;  // undo a move leaving a triangle's normal more than
                                         // acos(this) from M's normal at a moved corner
  double max_surface_distance_rel_diag = 0.001;  // collapses/flips stay this × diagonal of M
                                                 // near M, or (the larger) ... (0 = no limit)
  double max_surface_distance_rel_edge = 0.15;   // ... this × the mean target length h
  double motion_tolerance = 1e-4;   // stop when mean motion / mean edge length falls below
  int threads = 1;                  // worker threads for the per-vertex work (0 = hardware)
};

/// Per-iteration figures (§4: convergence monitoring).
struct AlignmentIterationStats {
  int iteration = 0;
  double alpha = 0, beta = 0;
  // Non-diagonal: deviation from the nearest axis at most kDiagonalDeviationDeg (core/constants.h),
  // the edges the quad extraction keeps; well aligned: below well_aligned_deg.
  double aligned_share = 0;     // well-aligned edges / non-diagonal edges
  double aligned_share_all = 0; // well-aligned edges / all edges
  double mean_error_deg = 0;    // mean deviation of the non-diagonal edges, degrees
  double mean_motion = 0;       // mean vertex displacement / mean edge length
  int chains = 0;               // number of aggregated chains (§4.4; 0 while β = 0 unless aggregation is on)
  int chain_vertices = 0;
  int collapses = 0, splits = 0, flips = 0, reverted = 0;
};

/// Wall-clock seconds of align_to_field by phase, summed over the iterations (benchmarks and the
/// --report JSON; they add up to AlignmentStats::seconds minus the set-up).
struct AlignmentPhaseSeconds {
  double frames = 0;         // frames at vertices and edge midpoints, per-iteration statistics
  double parameterize = 0;   // §4.1 exponential maps, candidates, §4.2 curl compensation
  double chains = 0;         // §4.4 classification and chains
  double moves = 0;          // §4.3 targets and displacements, mapping to 3D, back-projection,
                             // the motion statistic
  double fold_check = 0;     // undoing folding moves
  double updates = 0;        // §3.3 collapses, splits, flips and the compaction after them
};

struct AlignmentStats {
  std::vector<AlignmentIterationStats> iterations;
  AlignmentPhaseSeconds phase_seconds;
  int vertices_before = 0, vertices_after = 0;
  bool converged_by_tolerance = false;
  double seconds = 0;      // wall clock of align_to_field
  double cpu_seconds = 0;  // CPU time of the calling process during align_to_field (all threads)
};

/// Runs the incremental alignment of §4 on the working mesh Mp (modified in place: positions,
/// connectivity, normals and the M' properties of remesh/projection.h). Mp should carry the M'
/// properties (prop::kSurfaceLocation, prop::kFeatureVertex, prop::kFeatureEdge); missing ones
/// are added (locations by closest point, boundaries as the only features). Boundary edges are
/// always treated as features. `field` and `ref` refer to the input mesh M. Projection of curve
/// vertices follows the input feature curves (ReferenceSurface::closest_on_features). Throws
/// UsageError for iterations < 0, λ outside (0, 1] or not 0 <= collapse_ratio < split_ratio / 2.
AlignmentStats align_to_field(TriMesh& Mp, const CrossField& field, const ReferenceSurface& ref,
                              const AlignmentOptions& options = {}, Progress* progress = nullptr);

/// Deviation (radians, in [0, π/4]) of every edge of Mp from the nearest axis of the frame at its
/// midpoint (projected onto M). Indexed by edge index; deleted edges get -1.
std::vector<double> edge_deviations(const TriMesh& Mp, const CrossField& field, const SurfaceIndex& index,
                                    int threads = 1);

/// The local geometry of §4.1–§4.3 on one 1-ring, exposed for tests. Axes: 0 = +X, 1 = +Y,
/// 2 = -X, 3 = -Y.
namespace align_detail {

struct Frame3 {  // an orthonormal tangent frame: x (min), y (max), n (normal)
  Vec3d x, y, n;
};

/// Whether the wedge between the last and the first neighbour of a 1-ring is a face.
enum class RingKind { kClosed, kBoundary };

/// Exponential map of a 1-ring (§4.1). center: position of v; ring: neighbour positions in
/// counter-clockwise order around frame.n; kBoundary: the wedge between ring.back() and ring[0]
/// is not a face (angles scaled to π instead of 2π). Returns the 2D positions of the neighbours
/// in the frame's axes (x along frame.x), empty for a degenerate ring.
std::vector<Vec2d> exponential_map(const Vec3d& center, const std::vector<Vec3d>& ring, RingKind kind,
                                   const Frame3& frame);

/// Candidate selection (§4.1): cand[a] = index into param of the edge chosen for axis a, or -1.
std::array<int, 4> select_candidates(const std::vector<Vec2d>& param, double max_angle_rad);

/// Frame permuted (rotation of the cross by k·90° about n) for maximum consistency
/// X_e·X_v + Y_e·Y_v with the reference frame (§4.2).
Frame3 consistent_frame(const Frame3& f, const Frame3& reference);

/// Curl-compensated coordinates (E·X_e, E·Y_e) of the edge vector E (§4.2).
Vec2d curl_compensate(const Vec3d& edge_vector, const Frame3& edge_frame, const Frame3& vertex_frame);

/// An edge vector E = b - a in the frame at the edge's midpoint, (ex, ey) = (E·X_e, E·Y_e), and
/// rot[s] = the rotation (as in consistent_frame) of that frame most consistent with the frame of
/// end s (0 = a, 1 = b).
struct EdgeCurl {
  double ex = 0, ey = 0;
  signed char rot[2] = {0, 0};
};

/// §4.2 during the iterations: the midpoint frame of an edge from its end vertices' frames fa, fb: b's frame rotated to be consistent with a's, then the normalized
/// means of the two X and of the two Y axes (a's frame when a mean vanishes).
EdgeCurl edge_curl(const Frame3& fa, const Frame3& fb, const Vec3d& E);

/// The three targets of §4.3 for both coordinates, from the candidate endpoints c[a] (present[a]).
struct Targets {
  Vec2d collinear{0, 0}, snap{0, 0}, relax{0, 0};
  int n_x = 0, n_y = 0;  // number of candidates on the X axes (0, 2) and on the Y axes (1, 3)
};
Targets compute_targets(const std::array<Vec2d, 4>& c, const std::array<bool, 4>& present);

/// The blended update of §4.3 including the rules for fewer than four candidates. relax_override
/// replaces the relaxation targets (used for chain averages); nullptr = use t.relax.
/// update_x/update_y false: coordinate not updated (no candidate on the perpendicular pair).
Vec2d blend_update(const Targets& t, double lambda, double alpha, double beta, bool* update_x = nullptr,
                   bool* update_y = nullptr);

/// (α, β) of iteration i of n under the schedule of §4.3.
std::pair<double, double> schedule(const AlignmentOptions& o, int i);

}  // namespace align_detail

}  // namespace qc
