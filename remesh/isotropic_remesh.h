// Curvature-adaptive isotropic remeshing with exact resolution control (paper §3.2): builds the
// starting mesh M' of the incremental optimisation.
//
// isotropic_remesh(M, options) -> M' (a working mesh, remesh/projection.h: its SurfaceLocations
// refer to the faces of the M passed in, or of ref.mesh(), which must be kept to use them) with
// target_vertices ± tolerance vertices. Lengths are Eq. 1 lengths,
//   dist(Vi,Ni,Vj,Nj) = sqrt(|Vi - Vj|^2 + omega^2 |Ni - Nj|^2),
// N the normals of M at each vertex's SurfaceLocation, so the density grows with curvature.
// Choices (the paper places particles and triangulates them, Lai et al. 2007; docs/isotropic.md):
//   - Instead, the incremental scheme of Botsch & Kobbelt 2004 in the Eq. 1 metric: split above
//     4/3 L, collapse below 4/5 L, flip towards valence 6 (4 on the boundary), tangential
//     relaxation, projection onto M. Features and boundaries are kept (corners fixed, curve
//     vertices slide along the input feature polylines).
//   - Resolution control: L from the metric area (A = (sqrt(3)/2) N L^2), corrected by
//     L *= sqrt(V/N) in short rounds; a count-fixing pass collapses the shortest / splits the
//     longest edges until |V - N| <= 1% N; then flip/relax iterations that keep the count.
#pragma once

#include "remesh/local_updates.h"
#include "core/progress.h"

#include <nlohmann/json_fwd.hpp>

#include <functional>
#include <memory>
#include <vector>

namespace qc {

struct IsotropicOptions {
  /// Requested vertex count N (result within +-tolerance). 0: keep M's vertex count.
  int target_vertices = 0;
  /// omega of Eq. 1 as a fraction of the bounding-box diagonal (omega_abs = omega_rel_diag * diag).
  /// 0 = uniform density; the paper's feature-sensitive examples use 0.1.
  double omega_rel_diag = 0.0;
  /// Botsch-Kobbelt iterations at the initial target length.
  int iterations = 8;
  /// Correction rounds of L *= sqrt(V/N) (stop early once within tolerance), and iterations per round.
  int correction_rounds = 4;
  int correction_iterations = 3;
  /// Relative vertex-count tolerance the result must meet.
  double tolerance = 0.03;
  /// Flip/relax iterations after the count-fixing pass (the vertex count no longer changes).
  int final_iterations = 3;
  /// Feature detection on M (dihedral angle in degrees, as FeatureOptions) and the turn angle
  /// above which a curve vertex is a corner (see ReferenceOptions).
  double feature_angle_deg = 35.0;
  double curve_corner_angle_deg = 20.0;
  bool boundaries_are_features = true;
  /// Non-boundary feature curves shorter than this many target edge lengths are ignored (noise on
  /// scanned meshes; see ReferenceOptions::min_curve_length). 0 = keep all.
  double min_feature_curve_rel_edge = 1.5;
  /// Scale of the corner test of curve turns, in target edge lengths
  /// (ReferenceOptions::corner_scale_length).
  /// 0 = adjacent input edges only.
  double corner_scale_rel_edge = 0.5;
  /// Creases closer together than this many target edge lengths count as one (the stronger
  /// stays; ReferenceOptions::min_crease_spacing_length). 0 = keep all. Negative (the default) =
  /// decided from the input: half a target edge on inputs whose noise exceeds 8% of their edges
  /// (build_reference; the noise frays a crease into parallel pieces) and on machined parts
  /// (ReferenceOptions::part_edge_length), else 0 (on organic models the few close creases are
  /// real folds, and dropping them costs Hausdorff; docs/field.md).
  double min_crease_spacing_rel_edge = -1.0;
  /// Turns of a curve closer together than this many target edge lengths make one corner, the
  /// sharpest (ReferenceOptions::min_corner_spacing_length). 0 = every turn. Negative (the
  /// default) = half a target edge on machined parts (small holes, fillet ends), else 0.
  double min_corner_spacing_rel_edge = -1.0;
  /// Scale of the dihedral test, in target edge lengths (FeatureOptions::scale_length): an edge is
  /// a feature only if the surface turns by more than feature_angle_deg within this distance of
  /// it (noise at the triangle scale does not). 0 = the two incident triangles only. Negative
  /// (the default) = decided from the input (build_reference): one target edge when the input's
  /// noise sets the fidelity limit; on a clean input that is no machined part,
  /// kOrganicFeatureScale × (h − e) where the target edge h exceeds M's mean edge e; else the two
  /// triangles (docs/field.md).
  double feature_scale_rel_edge = -1.0;
  /// Output vertices per vertex of the cage this stage aims at (4 with --pure-quad's split): the
  /// budget of feature-network ends (kOrganicNetworkEndsPerCageVertex) is a share of the output's.
  double output_vertices_per_cage_vertex = 1.0;
  /// Worker threads of the tangential relaxation (0 = all hardware threads). The result does not
  /// depend on it (moves go by vertex colour).
  int threads = 1;
  /// Tangential relaxation damping lambda in (0, 1].
  double relax_damping = 1.0;
  /// Fold-over limit of every local update (degrees of normal rotation).
  double max_normal_angle_deg = 60.0;
  /// Fidelity limit of collapses, flips and relaxation moves: changed triangles' centroids and new
  /// edges' midpoints stay this close to M, and the removed/moved vertex's old position stays this
  /// close to the new triangles (two-sided, half of a 0.2% Hausdorff target). _rel_diag: fraction
  /// of the bounding-box diagonal (0 = no limit); _rel_edge: multiple of L. The limit used is
  /// max(max_surface_distance_rel_diag * diag, max_surface_distance_rel_edge * L,
  /// 3 * surface_noise(M)) (a smooth M' cannot come closer than ~3 sigma to a surface with
  /// Gaussian noise sigma; surface_noise is ~0 on clean meshes): at coarse resolutions
  /// the chord error of any mesh with edge length L exceeds the first term everywhere, so only
  /// regions with a curvature radius below ~L (thin tips, tight fillets) are protected.
  double max_surface_distance_rel_diag = 0.001;
  double max_surface_distance_rel_edge = 0.05;
};

/// Statistics of one pass (one iteration of split/collapse/flip/relax/project).
struct IsotropicPassStats {
  int round = 0;        // 0 = main round, 1.. = correction rounds, -1 = count fix / final iterations
  int iteration = 0;
  double target_length = 0;  // Eq. 1 target length L (length units)
  int vertices = 0, faces = 0;
  int splits = 0, collapses = 0, flips = 0, relaxed = 0;
  double min_angle_deg = 0;       // smallest inner angle over all triangles
  double mean_min_angle_deg = 0;  // mean over triangles of their smallest inner angle
  double seconds = 0;
};

struct IsotropicStats {
  std::vector<IsotropicPassStats> passes;
  int input_vertices = 0, input_faces = 0;
  int target_vertices = 0;             // N actually aimed at
  int vertices = 0, faces = 0;         // result
  double diagonal = 0;                 // of M
  double omega_abs = 0;                // omega_rel_diag * diagonal
  double metric_area = 0;              // Eq. 1 area of M (= area for omega = 0)
  double initial_length = 0, final_length = 0;
  int feature_edges = 0, corners = 0;  // of the result
  double min_angle_deg = 0, mean_min_angle_deg = 0;
  double fraction_below_30deg = 0;     // triangles whose min angle is below 30 degrees
  double surface_noise = 0;            // surface_noise(M), length units
  double seconds = 0;
};

struct IsotropicResult {
  TriMesh mesh;  // M' (working mesh properties set; locations refer to the input M's faces)
  IsotropicStats stats;
};

/// Remeshes `input` (features detected with options.feature_angle_deg). Throws UsageError for
/// invalid options, InputError for an input without faces. Polls check_interrupt().
IsotropicResult isotropic_remesh(const TriMesh& input, const IsotropicOptions& options = {},
                                 Progress* progress = nullptr);
/// Same on a prepared reference (its features are used; the feature options are ignored).
IsotropicResult isotropic_remesh(const ReferenceSurface& ref, const IsotropicOptions& options = {},
                                 Progress* progress = nullptr);

/// Euclidean estimate of the target edge length L for `options` on `input` (from the area and
/// target_vertices or M's vertex count), A = (sqrt(3)/2) N L^2.
double estimate_edge_length(const TriMesh& input, const IsotropicOptions& options);

/// `ro` with the lengths that scale with the target edge length L filled in where they are 0:
/// the shortest kept feature chain (min_feature_curve_rel_edge), the corner scale, the crease and
/// corner spacings where `options` sets them, the machined-part test's scale where it leaves them
/// to the input. The dihedral test's scale is decided by build_reference.
ReferenceOptions reference_at_scale(ReferenceOptions ro, const IsotropicOptions& options, double L);

/// The reference-surface options the isotropic stage uses on `input`: its feature angle, corner
/// turn angle and boundaries, and the lengths of reference_at_scale at the estimated L (noisy
/// short feature chains are dropped at the scale of the output).
ReferenceOptions reference_options(const TriMesh& input, const IsotropicOptions& options);

/// The reference surface of `input` for target edge length L with the dihedral test's scale
/// decided: ro.features.scale_length when it is > 0; else options.feature_scale_rel_edge * L when
/// that is >= 0; else (auto) the test between two triangles, at kOrganicFeatureScale × (L − e)
/// on a clean input that does not read as a machined part (ReferenceSurface::reads_as_part, e
/// M's mean edge length, when L > e and M has interior feature edges; its short networks then go
/// within the budget kOrganicNetworkEndsPerCageVertex), unless the input is noisy: when
/// 3 * surface_noise exceeds the diagonal and edge terms of the fidelity limit (the noise sets
/// the limit), or the noise exceeds 0.08 of M's own edges (NoiseEstimate::sigma_per_edge), the
/// triangle-scale dihedrals are noise as well, and the surface is rebuilt with the
/// test at one target edge and without the feature curves that zigzag at that scale (mean turn
/// between points one target edge apart above 25°, ReferenceOptions::max_curve_turn_deg: the
/// cross field's own rule for accepting a chain) and the connected feature networks shorter than
/// 4 target edges in all (ReferenceOptions::min_network_length); where the noise exceeds 0.08
/// of M's edges, its flipped-face test compares with M's normals smoothed over one target edge,
/// flipped below cosine 0.4 (ReferenceOptions::orientation_smoothing_length). *noisy (optional)
/// says which.
struct NoiseEstimate;
/// On a noisy input, the mesh to build the noisy surface on instead of `input` (nullptr: input),
/// given the input's noise figures: e.g. a denoised copy (denoise.h), with the same connectivity
/// and handles, that outlives the surface.
using NoisyInputMesh = std::function<const TriMesh*(const NoiseEstimate&)>;
std::unique_ptr<ReferenceSurface> build_reference(const TriMesh& input, ReferenceOptions ro,
                                                  const IsotropicOptions& options, double L,
                                                  bool* noisy = nullptr, const NoisyInputMesh& noisy_mesh = {});

/// Noise level of M (length units): the lower quartile over sampled interior vertices of the
/// residual standard deviation of a quadratic height fit z(x, y) over the vertex's 2-ring in its
/// tangent frame, less the facets' own chord error e^2 kappa / 8. ~0 on clean meshes (the fit
/// explains curvature; creases and narrow fillets miss it only in parts of the surface),
/// ~0.85 sigma for Gaussian normal noise of standard deviation sigma. The fidelity limit of the
/// remesher is at least 3 times this (a smooth M' cannot come closer to a noisy M).
double surface_noise(const ReferenceSurface& ref);

/// An input whose noise exceeds this fraction of its own edges is noisy whatever the fidelity
/// limit (NoiseEstimate::sigma_per_edge): Gaussian noise of 0.08 edge tilts the triangle normals by
/// ~11° rms, and a few percent of the dihedrals pass a 35° test. The clean shared meshes stay
/// below 0.07 (cow 0.068) but the coarse ones that the fidelity rule reads as noisy anyway
/// (tweety 0.27, rockerarm_800 0.09); their noisy variants (σ 0.2% of the diagonal) are at
/// 0.09–0.28, a 1.6M-triangle input with σ half its edge at 0.20 (its surface_noise reads 0).
inline constexpr double kNoisePerEdge = 0.08;
/// Clean organic inputs (no noise, not read as a machined part): the dihedral test looks this
/// many times (h − e) around an edge, h the target edge, e M's mean edge. Where the output is
/// as fine as M the two triangles decide, as before; as it coarsens, a detail crease of a scan
/// (a fold, a chisel mark) must persist over the output's faces to pin them (docs/field.md).
inline constexpr double kOrganicFeatureScale = 2.0;
/// Clean organic inputs at the cage's scale (as above): each end or junction of a feature network
/// pins a cage vertex and leaves an odd face or an irregular vertex beside it. While the networks
/// have more ends than this share of the output's vertices (about M's area / h², times
/// IsotropicOptions::output_vertices_per_cage_vertex), those shorter than
/// kOrganicShortNetworkRelEdge target edges go, shortest first (docs/field.md).
inline constexpr double kOrganicNetworkEndsPerCageVertex = 0.015;
inline constexpr double kOrganicShortNetworkRelEdge = 6.0;
struct NoiseEstimate {
  double sigma = 0;           // surface_noise (length units)
  /// The same quartile per input edge length (dimensionless), the fit's chord error taken with
  /// its curvature bounded by one radian per edge: noise of half an edge makes the fit's
  /// curvature arbitrarily large, and the unbounded chord error would swallow the residual.
  double sigma_per_edge = 0;
};
/// Both noise figures in one pass over the samples.
NoiseEstimate estimate_surface_noise(const ReferenceSurface& ref);

/// JSON of the statistics (for --report): every field, passes as an array of objects.
void to_json(nlohmann::json& j, const IsotropicPassStats& s);
void to_json(nlohmann::json& j, const IsotropicStats& s);

/// Eq. 1 area of M: sum over triangles of the area of the triangle (p_i, omega_abs n_i) in R^6
/// (n_i = vertex normals of the SurfaceIndex). Equals the area for omega_abs = 0.
double metric_area(const ReferenceSurface& ref, double omega_abs);

}  // namespace qc
