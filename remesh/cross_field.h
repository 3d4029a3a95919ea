// A smooth 4-symmetric cross field on the input mesh M and its evaluator (paper §3.1).
//
// compute_cross_field(M, features, options) -> CrossField: one orthonormal frame (X, Y = N × X, N)
// per vertex of M, the most consistent of the 4³ = 64 corner permutations per face (§3.1), the
// singular faces; frame_at(SurfaceLocation) interpolates barycentrically. Angles in radians
// unless an option says _deg.
// Steps: principal directions (remesh/curvature.h, accepted creases left out) -> data term u0
// (principal minimum directions, or --guide keys) -> smoothing -> per-vertex frames.
// Choices where the paper is vague or replaced (docs/field.md has the evidence):
//   - Smoothing: instead of the non-linear Hertzmann-Zorin optimisation [16], the globally optimal
//     linear one of Knöppel et al. 2013: u_i = e^{4iψ_i}, minimise
//       E(u) = Σ_ij w_ij |u_j − e^{4iρ_ij} u_i|² + λ Σ_i W_i |u_i − u0_i|²
//     (w_ij cotangent weights clamped positive, ρ_ij the minimal rotation between vertex normals,
//     W_i = vertex area × the normalised anisotropy |k_max − k_min| / median, a^p below the median)
//     by one sparse Hermitian solve, then normalise.
//   - Vertices on accepted feature or boundary curves are hard constraints (the curve tangent);
//     feature corners are cut out of the smoothness term.
//   - Singularity index per face (quarter turns) with the intrinsic corner-angle connection, so
//     that the index sum is exactly 4χ on a closed mesh.
#pragma once

#include "remesh/features.h"
#include "core/mesh_types.h"
#include "remesh/curvature.h"
#include "core/surface_index.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace qc {

/// Orthonormal frame: x (smoothed) minimum-curvature direction, y = n × x, n unit normal.
struct Frame {
  Vec3d x{1, 0, 0}, y{0, 1, 0}, n{0, 0, 1};
};

/// A face whose cross field has non-zero index; index in quarter turns (+1 = +90°).
struct Singularity {
  FaceHandle face;
  int index = 0;
  Vec3d position{0, 0, 0};  // face centroid
};

/// A user key vector (paper Fig. 9): direction (dx,dy,dz) at point (x,y,z), projected onto the
/// tangent plane of the closest vertex.
struct GuideVector {
  Vec3d point{0, 0, 0};
  Vec3d direction{1, 0, 0};
};

enum class CrossFieldSolver {
  kAuto,       // direct up to direct_solver_max_unknowns unknowns or with guides (ill-conditioned:
               // tiny weights away from the keys), else iterative (falls back to direct if CG fails)
  kDirect,     // sparse LDLT (Eigen SimplicialLDLT, AMD ordering): exact, fill grows ~n^1.5
  kIterative,  // conjugate gradients, Jacobi preconditioner, started from an aggregated solve
};

struct CrossFieldOptions {
  CurvatureOptions curvature;          // principal direction estimation (remesh/curvature.h)
  /// λ: weight of the alignment term relative to the smoothness term, dimensionless (the vertex
  /// area is divided by the squared mean edge length, so the smoothing length is ~sqrt(4/λ) edges).
  /// Larger keeps the raw principal directions, smaller smooths more.
  double alignment_weight = 0.1;
  /// When > 0 (model units), λ is lowered so that the smoothing length is at least this long:
  /// the field is smooth at the output's scale on inputs much finer than the output
  /// (RemeshOptions::field_smoothing_rel_edge sets it from the target edge length).
  double min_smoothing_length = 0.0;
  /// Normalised anisotropy |k_max − k_min| / median is clamped to this (one outlier vertex must
  /// not pin its neighbourhood).
  double max_anisotropy_weight = 4.0;
  /// Small alignment weight everywhere (relative to the mean), keeps the system definite on
  /// umbilic surfaces (sphere) where no direction is preferred.
  double min_anisotropy_weight = 1e-3;
  /// Below the median, the normalised anisotropy a = |k_max − k_min| / median enters the weight as
  /// a^p (above it as a). p < 1 keeps weight near umbilics, where p = 1 lets the smoothing split
  /// each umbilic into two singularities; on scanned meshes those weak directions are noise, so
  /// the default is 1 and remesh_preset(PostMode::None) (pipeline.h) uses 0.3, without
  /// post-processing (docs/field.md).
  double weak_anisotropy_exponent = 1.0;
  /// Feature chains (runs of feature edges between corners) with fewer edges are ignored unless
  /// they lie on a boundary: on scans, the dihedral-angle test fires on noise as isolated edges and
  /// short chains (docs/field.md).
  int min_feature_chain_edges = 5;
  /// ... and so are non-boundary chains whose mean turning angle between consecutive edges exceeds
  /// this (degrees): creases are smooth curves, noise chains zigzag.
  double max_feature_chain_turn_deg = 25.0;
  /// Key vectors (--guide). When non-empty they replace the principal directions as the data
  /// term: only the closest vertex of each key gets alignment weight `guide_weight` (features stay
  /// hard constraints).
  std::vector<GuideVector> guides;
  double guide_weight = 100.0;
  /// Linear solver for (L + λW) u = λW u0.
  CrossFieldSolver solver = CrossFieldSolver::kAuto;
  int direct_solver_max_unknowns = 20000;  // CG is faster above (docs/field.md)
  double iterative_tolerance = 1e-7;     // relative residual at which CG stops
  /// CG's budget; a result still above iterative_tolerance then is kept when its relative residual
  /// is below iterative_accept_residual (the directions are then within ~0.3° of the exact
  /// solution's on average, docs/field.md), else the direct solve runs.
  int iterative_max_iterations = 150;
  double iterative_accept_residual = 1e-2;
  /// CG starts from the exact solution on aggregates of 2^aggregation_levels unknowns (greedy
  /// pairings along the strongest couplings, the connection carried over); 0 = from u0.
  int aggregation_levels = 6;
  /// Threads of the iterative solve (0 = all cores); the result is the same for any count.
  int threads = 0;
  /// Whether the field keeps the principal curvatures (CrossField::k_min, k_max; 16 bytes per
  /// vertex of M). The remesher does not read them and turns this off.
  bool keep_principal_curvatures = true;
};

struct CrossFieldStats {
  int singularities = 0;            // faces with non-zero index
  int index_sum = 0;                // quarter turns; == 4χ on closed meshes
  int constrained_vertices = 0;     // fixed by features/boundaries
  int guide_vertices = 0;           // vertices carrying a guide key
  double curvature_radius = 0.0;     // neighbourhood radius of the principal directions (model units)
  double seconds_curvature = 0.0;
  double seconds_smoothing = 0.0;   // connection, assembly, factorisation, solve, normalisation
  double mean_change_deg = 0.0;     // mean angle (mod 90°) between input and smoothed directions
  int unknowns = 0;                 // free vertices in the solve
  int solver_iterations = 0;        // conjugate-gradient iterations (0 = direct solve)
  double solver_residual = 0.0;     // CG's relative residual |b - Au| / |b| at the end (0 = direct)
};

class CrossField {
 public:
  CrossField() = default;

  /// Frames given per vertex of M (x unit tangent to n). Precomputes per face the most consistent
  /// of the 64 corner permutations (§3.1) so frame_at is allocation-free, and the singularities.
  /// x is re-orthogonalised against n and y recomputed as n × x. M must outlive the field.
  static CrossField from_vertex_frames(const TriMesh& M, std::vector<Frame> frames);

  /// §3.1: barycentric blend of the permuted corner directions (corner order = fv_begin order),
  /// interpolated normal n, x projected to n and normalised, y = n × x. The blend averages the
  /// permuted X and the permuted Y rotated by −90° (see cross_field.cpp), which is rotation
  /// covariant, so the two faces of an edge give the same frame on it. Allocation-free, thread-safe.
  Frame frame_at(const SurfaceLocation& loc) const;
  const Frame& vertex_frame(VertexHandle v) const { return frames_[v.idx()]; }
  const std::vector<Frame>& vertex_frames() const { return frames_; }
  const std::vector<Singularity>& singularities() const { return singularities_; }
  /// Sum of all singularity indices (quarter turns).
  int index_sum() const;
  const TriMesh& mesh() const { return *mesh_; }

  /// Per face: which of {x, y, −x, −y} of each corner frame (fv order) is used in frame_at
  /// (code k = rotation by k quarter turns about n: 0 x, 1 y, 2 −x, 3 −y).
  std::array<std::uint8_t, 3> face_permutation(FaceHandle f) const;

  /// Principal curvatures per vertex when the field came from compute_cross_field with
  /// CrossFieldOptions::keep_principal_curvatures (else empty).
  const std::vector<double>& k_min() const { return k_min_; }
  const std::vector<double>& k_max() const { return k_max_; }

 private:
  friend CrossField compute_cross_field(const TriMesh&, const Features&, const CrossFieldOptions&,
                                        CrossFieldStats*);
  const TriMesh* mesh_ = nullptr;
  std::vector<Frame> frames_;
  std::vector<std::array<int, 3>> face_vertices_;  // fv order
  std::vector<std::uint8_t> face_codes_;           // 2 bits per corner
  std::vector<Singularity> singularities_;
  std::vector<double> k_min_, k_max_;
};

/// §3.1: principal directions (remesh/curvature.h) + 4-symmetric smoothing with feature/boundary
/// constraints (Knöppel et al. 2013, see top of file). Normals are the curvature estimator's
/// smoothed vertex normals. `features` of another size than M: no constraints.
CrossField compute_cross_field(const TriMesh& M, const Features& features,
                               const CrossFieldOptions& options = {}, CrossFieldStats* stats = nullptr);

/// Reads key vectors, one per line "x y z dx dy dz" (blank lines and '#' comments skipped).
/// Throws InputError "FILE:LINE: ..." on malformed lines, non-finite or zero directions.
std::vector<GuideVector> read_guide_file(const std::string& path);

}  // namespace qc
