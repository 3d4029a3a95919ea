// Incremental alignment of the working mesh M' to the cross field of M (Lai, Kobbelt & Hu 2010,
// §3.3 and §4): the heart of the remesher.
//
// align_to_field(Mp, M, field, index, options) lets the vertices of the triangle mesh M' slide over
// the input mesh M so that (some of) the edges of M' become aligned to the frame field (X = minimum,
// Y = maximum principal direction). Every iteration does, for every vertex v (Jacobi style: all
// vertices read the previous state, so the result does not depend on the order or thread count):
//   1. §4.1 local parameterization: the 1-ring of v is mapped to the plane by the exponential map
//      (edge lengths kept, inner angles scaled to sum 2π, boundary vertices π), rotated so that the
//      frame axes X, Y at v are the x and y axes.
//   2. §4.1 candidate selection: for each of +X, +Y, -X, -Y (axes 0..3) the adjacent edge with the
//      least angle to the axis; candidates more than π/3 off their axis are rejected.
//   3. §4.2 curl compensation: a candidate edge e (3D vector E from v to its neighbour) is replaced
//      by (E·X_e, E·Y_e), where (X_e, Y_e) is the frame at the midpoint of e (by default the end
//      vertices' frames averaged, see "Edge frames" below), permuted (one of the
//      4 rotations of the cross) for maximum consistency X_e·X_v + Y_e·Y_v. Selection stays on the
//      uncompensated parameterization.
//   4. §4.3 re-location: with (x1,y1)..(x4,y4) the compensated candidates for +X,+Y,-X,-Y:
//        collinearity x' = (|y4| x2 + |y2| x4) / (|y2| + |y4|),  snapping x'' = x2 if |x2| <= |x4|
//        else x4,  relaxation x''' = (x1 + x3) / 2, new x = (1-λ)x + λ(αx' + (1-α-β)x'' + βx''')
//      (x = 0: v is the origin), the same for y with the roles of the axes exchanged. Fewer than
//      four candidates (§4.3): a coordinate whose perpendicular axis pair has one candidate gets
//      snapping only; with two candidates but an incomplete other pair, collinearity and snapping
//      without relaxation (weights α and 1-α); no candidate: that coordinate is not updated.
//   5. §4.4 aggregation: an edge is a chain link when it is well aligned (deviation from the nearest
//      axis of its midpoint frame below well_aligned_deg) and it is the candidate of both its end
//      vertices on an axis. Links through a vertex on opposite axes (+X/-X) form rigid chains,
//      rebuilt every iteration. For the coordinate across the chain, a chain vertex uses the virtual
//      edges (Σ x_i + x_{k+1}, y_{k+1}) towards both chain ends (e_{k+1} = the end vertex's candidate
//      continuing the chain) for collinearity and snapping, and the average of the chain vertices'
//      relaxation targets, so that all vertices of a chain get the same update across it.
//   6. The displacement is mapped back to 3D through the piecewise linear 1-ring parameterization,
//      the vertex is projected back onto M (§3.3) and its frame is re-evaluated. The projections
//      (vertices, and the edge midpoints whose frames §4.2/§4.4 use) walk over M's triangles from
//      a nearby known location and fall back to the BVH (SurfaceIndex); the walk reproduces the
//      BVH's (distance, face index) answer except next to inner fold angles below 30° (see
//      core/local_projector.h).
//   7. §3.3 connectivity updates: collapse edges shorter than Θmin, split edges longer than Θmax,
//      flip edges whose adjacent triangle has an inner angle above Φmax = π - ε, never touching
//      feature edges, boundaries or corners (see the choices below). Collapses and flips keep
//      M' near M with the fidelity test of the isotropic stage (remesh/local_updates.h,
//      max_surface_distance*).
//
// Edge frames (AlignmentOptions::project_edge_midpoints, default off): §4.2 evaluates the field
// at each edge's midpoint. Projecting every chord midpoint onto M and interpolating the field
// there was a third of the iteration's time; the default takes the two end vertices' frames
// (already evaluated on M), rotates one to be consistent with the other and uses the normalized
// means of their X and of their Y axes (align_detail::edge_curl). On a smooth field this differs
// from the frame at the projected midpoint at second order in the edge length. Measured (session
// 7, then with CrossField::frame_at's blend of the two): no-post torus / revolution / ellipsoid
// 3.86 / 3.53 / 4.68° -> 3.82 / 3.53 / 4.62°; the issue-6 acceptance models unchanged within
// noise. Session 8 (normalized axis means instead of that blend, one consistent rotation per
// edge): no-post three-seed means torus 97.67% / 3.28° -> 97.67% / 3.39°, revolution 98.01% /
// 2.99° -> 98.39% / 2.86°, ellipsoid 96.30% / 4.29° -> 96.95% / 4.23° (incl. T-quads / error),
// RemeshPaperSize within its margins (rockerarm Hausdorff 0.460% -> 0.358%). The figures
// reported after the last iteration always use frames evaluated on M.
//
// Chain relaxation (default, AlignmentOptions::chain_relaxation): the chains of §4.4 are built
// every iteration with β > 0 (they only weight the relaxation term), but only the last
// paragraph of §4.4 is applied: a chain vertex's relaxation
// target across the chain is replaced by the chain's average, while its collinearity and
// snapping stay per vertex (no virtual edges, no rigid chain moves). Per-vertex relaxation
// moves a vertex of an aligned X chain along Y by its own amount and tilts the chain's edges
// again (torus, 900 faces, no post-processing: mean deviation of the non-diagonal edges 2.6° at
// the end of the α phase, 3.6° after the β phase); averaged, the chain moves in parallel, as
// §4.4 intends. Generated shapes without post-processing: alignment error to the analytic
// directions 5.5° -> 4.5° (docs/alignment.md).
//
// Full aggregation (§4.4) is implemented as described and raises the share of well-aligned edges
// (tests/alignment_test.cpp), but on our generated shapes the rigid chain moves churn the
// connectivity (many §3.3 collapses/splits per iteration) and the extracted quad share drops
// (torus: 0.70 with chains vs 0.81 without, docs/alignment.md). It is therefore off by default
// (AlignmentOptions::aggregation, CLI --aggregation) until that is resolved.
//
// Choices where the paper is vague (each tested in tests/alignment_test.cpp):
//   - Rotation of the exponential map (§4.1): the rotation is the circular mean, weighted by the
//     squared projected lengths, of (tangent-plane angle of each edge in the frame) minus (its
//     exponential-map angle), i.e. the best rotation in the least squares sense.
//   - Candidate conflicts (§4.1): an edge is the candidate of at most one axis; (edge, axis) pairs
//     are assigned greedily by increasing angle, each axis taking the best free edge within π/3.
//   - Chains (§4.4): a chain end without continuation candidate gives the virtual edge
//     (Σ x_i, 0): the chain is anchored there. A closed chain (cycle) has no virtual edges; its
//     across-coordinate gets only the averaged relaxation term λβ·mean(y''').
//     Along the chain, x''' keeps using the actual chain edges (uniform spacing along the chain).
//   - Schedule (§4.3): α decreases linearly from alpha0 to 0 over the first alpha_fraction of the
//     iterations, then β rises linearly to beta_max over beta_fraction of them and stays there.
//     The motion tolerance only stops the iteration once β has reached beta_max.
//   - Θmin, Θmax (§3.3) are relative to a per-vertex target length h (mean incident edge length of
//     the initial M', carried through splits and collapses), so curvature adaptive density from the
//     isotropic stage is kept: Θmin = collapse_ratio·h, Θmax = split_ratio·h (h averaged over the
//     edge's end vertices). split_ratio must stay above √2·0.93 ≈ 1.32: quad diagonals of an
//     aligned isotropic mesh are that long. 1.6 (was 1.8) splits the long diagonals of stretched
//     quads, whose triangles otherwise have no diagonal at all or stay unpaired (generated
//     shapes without post-processing: +1.5% quads; measured with 1.4, 1.5, 1.6, 1.8, 2.0).
//   - Iterations: 50 (was 40; 60 measured similar, +10 s on hand at Table-1 size).
//   - Features: corner vertices (kFeatureVertex = 2) never move. Feature-curve and boundary
//     vertices move only along their feature/boundary edges (1D motion in the parameterization),
//     and are projected back onto the input feature curves. The connectivity updates are the
//     legality-checked ones of remesh/local_updates.h (features and boundaries are never broken).
//     A move that folds a triangle (normal turned by more than ~78° against its previous normal,
//     or near-zero area, or more than acos(reference_fold_min_cos) ≈ 75.5° away from M's normal
//     at one of its moved corners) is undone for the moved vertices of that triangle, in rounds.
//     The test against M catches triangles that turn over in several small steps, which became
//     flipped faces of the cage (rockerarm, 6132 faces, no post-processing: 3 -> 0).
//   - A displacement never leaves the 1-ring: it is clamped so that it stays within half of the
//     parameter triangle it points into.
//
// The per-vertex work is parallel over `threads` std::threads with static partitions; results
// are identical for any thread count. Sums (motion, statistics) are chunked (parallel.h:
// parallel_sum); the fold check and the §3.3 scans run their tests in parallel and apply the
// undo / the operations serially in index order, re-testing only what an operation touched.
// Collapsed elements stay marked deleted until they reach 25% of the vertices (compaction is as
// costly as a whole pass). AlignmentStats::phase_seconds times the phases.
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

struct AlignmentOptions {
  int iterations = 50;              // total iterations of the schedule (§4.3); CLI --iterations
  double lambda = 0.5;              // damping λ (§4.3: ½)
  double alpha0 = 0.3;              // initial collinearity weight α (§4.3: 0.3), decreased to 0
  double beta_max = 0.2;            // final relaxation weight β (§4.3: 0.2)
  double alpha_fraction = 0.5;      // share of the iterations over which α decreases to 0
  double beta_fraction = 0.25;      // share of the iterations over which β rises to beta_max
  double candidate_max_angle_deg = 60.0;  // reject candidates more than π/3 off their axis (§4.1)
  bool curl_compensation = true;    // §4.2 (off only for tests/ablation)
  bool project_edge_midpoints = false;  // §4.2 edge frames evaluated on M at the projected chord
                                        // midpoint; off = interpolated from the end vertices' frames
  bool aggregation = false;         // §4.4 chains; off by default, see "Aggregation" above
  bool chain_relaxation = true;     // §4.4 chain-averaged relaxation only (see above); off = per vertex
  double well_aligned_deg = 5.0;    // §4.4 threshold for "well aligned", degrees
  double chain_max_step = 0.1;      // |across motion of a chain| <= this × its mean link length (0 = off)
  double collapse_ratio = 0.5;      // Θmin = collapse_ratio × local target length (§3.3)
  double split_ratio = 1.6;         // Θmax = split_ratio × local target length (§3.3)
  double flip_epsilon_deg = 10.0;   // Φmax = π − ε (§3.3), ε in degrees
  bool connectivity_updates = true; // §3.3 collapse/split/flip after each iteration
  bool reference_fold_check = true; // also undo moves turning a triangle away from M's normal
  double reference_fold_min_cos = 0.25;  // ... i.e. by more than acos(this) from it
  double max_surface_distance = 0.001;           // §3.3 collapse/flip fidelity: × diagonal of M (0 = off)
  double max_surface_distance_per_length = 0.15; // ... or × mean target length h, the larger
  double motion_tolerance = 1e-4;   // stop when mean motion / mean edge length falls below
  int threads = 1;                  // worker threads for per-vertex work (0 = hardware)
};

/// Per-iteration figures (§4: convergence monitoring).
struct AlignmentIterationStats {
  int iteration = 0;
  double alpha = 0, beta = 0;
  double aligned_share = 0;     // well-aligned edges / non-diagonal edges (deviation < 22.5°)
  double aligned_share_all = 0; // well-aligned edges / all edges
  double mean_error_deg = 0;    // mean deviation of non-diagonal edges from their nearest axis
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
  double moves = 0;          // §4.3 targets and displacements, mapping to 3D, back-projection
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
/// vertices follows the input feature curves (ReferenceSurface::closest_on_features).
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

/// Exponential map of a 1-ring (§4.1). center: position of v; ring: neighbour positions in
/// counter-clockwise order around frame.n; boundary: the wedge between ring.back() and ring[0]
/// is not a face (angles scaled to π instead of 2π). Returns the 2D positions of the neighbours
/// in the frame's axes (x along frame.x).
std::vector<Vec2d> exponential_map(const Vec3d& center, const std::vector<Vec3d>& ring, bool boundary,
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

/// §4.2 with AlignmentOptions::project_edge_midpoints off: the midpoint frame of an edge from its
/// end vertices' frames fa, fb: b's frame rotated to be consistent with a's, then the normalized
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
