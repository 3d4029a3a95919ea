// The remeshing pipeline (Lai, Kobbelt & Hu 2010, Fig. 4): the ONLY place that orders the stages.
//
//   M ──features/ReferenceSurface──▶ cross field (§3.1) ──▶ isotropic M' (§3.2, Eq. 1)
//     ──▶ incremental alignment (§3.3, §4) ──▶ quad extraction (§3.4) ──▶ structural
//     post-processing (§3.4.1, §3.4.2) ──▶ smoothing post-processing (§3.4.2 relaxation, ours)
//     ──▶ cage PolyMesh + MeshTags (creases, T-vertices)
//
// remesh(M, options, progress) -> RemeshResult {cage, tags, per-stage stats, timings}
//   M        manifold triangle mesh (e.g. qc::load_trimesh); the result owns all its data.
//   options  per-stage option structs with documented defaults (see each stage's header);
//            remesh_preset() gives the two tuned configurations, with and without post-processing.
//
// Resolution (target_faces = N > 0): a quad-dominant mesh has about as many faces as vertices,
// but the alignment stage merges vertices (collapses of §3.3) and extraction leaves some
// triangles, so the isotropic stage is asked for N / faces_per_isotropic_vertex vertices
// (docs/postprocess.md, "Face-count control"). The structural post-processing adjusts the count
// toward N (adjust_face_count). When the count is still off by more than rerun_tolerance, the
// isotropic → structural post-processing stages are re-run once with the vertex count corrected
// by the count before that adjustment (isotropic_vertices_for_target, face_count.h): the T-vertex
// extension of §3.4.2 adds a share of faces that the extracted count cannot predict. The
// smoothing phases run once, on the final cage.
//
// Features: the reference drops feature chains shorter than isotropic.min_feature_curve_rel_edge
// target edge lengths and makes a curve turn a corner only when it shows at half a target edge
// length (ReferenceOptions::corner_scale_length), as the isotropic stage alone does.
// Deterministic: the same M and options give the same result for any thread count.
#pragma once

#include "remesh/alignment.h"
#include "remesh/cross_field.h"
#include "remesh/denoise.h"
#include "remesh/features.h"
#include "core/mesh_types.h"
#include "core/progress.h"
#include "remesh/projection.h"
#include "remesh/quad_extraction.h"
#include "core/raw_mesh.h"

#include "remesh/post/postprocess.h"
#include "remesh/post/far_points.h"
#include "remesh/post/vertex_offset.h"
#include "remesh/post/t_straightening.h"
#include "remesh/isotropic_remesh.h"
#include "remesh/lattice_snap.h"
#include "remesh/post/chord_quads.h"
#include "remesh/post/t_chains.h"
#include "remesh/post/pure_quad.h"
#include "fit/limit_fit.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace qc {

/// Faces per cage face after the pure-quad split (4 for quads, 5 for T-faces): the mean over the
/// shared test meshes' cages, used to aim the cage at target_faces / this.
inline constexpr double kPureQuadFacesPerFace = 4.05;
/// With pure_quad, the structural phases aim this fraction below the cage's target and the
/// smoothing's fidelity refinement may add faces up to this fraction above it, so that the split
/// count stays within about ±2% of target_faces.
inline constexpr double kPureQuadCountSlack = 0.015;
/// --pure-quad: a cage face thinner than this (Newell area over squared diameter; a 1:9 strip is
/// 0.11, a square 0.5) whose split quads end flipped is collapsed and the split run again.
inline constexpr double kPureQuadThinFace = 0.1;

/// Final faces per isotropic vertex at Table-1 sizes, with and without post-processing (the
/// T-vertex extension of §3.4.2 adds ~30% to the extracted count); docs/postprocess.md,
/// "Face-count control", has the figures per mesh.
inline constexpr double kFacesPerIsotropicVertexPost = 1.3;
inline constexpr double kFacesPerIsotropicVertexNoPost = 0.8;
/// ... and per lattice vertex under lattice snapping (fewer T-vertices to extend: 1.04-1.15 at
/// 1000-2500 faces, 1.12-1.28 at Table-1 sizes on the shared meshes).
inline constexpr double kFacesPerLatticeVertex = 1.15;

/// Options of remesh(). A default-constructed RemeshOptions is remesh_preset(PostMode::Full).
struct RemeshOptions {
  /// Requested number of output faces; 0 = keep the isotropic stage's own resolution
  /// (isotropic.target_vertices, or M's vertex count when that is 0 too).
  int target_faces = 0;
  /// Output faces per isotropic vertex (> 0), used to choose isotropic.target_vertices from
  /// target_faces: kFacesPerIsotropicVertexPost, or kFacesPerIsotropicVertexNoPost in the
  /// preset without post-processing.
  double faces_per_isotropic_vertex = kFacesPerIsotropicVertexPost;
  /// Re-run isotropic → post-processing once when the final face count (after post-processing
  /// and its face-count adjustment, or after extraction with postprocess = false) is off by more
  /// than this fraction of target_faces (0 = never re-run). The re-run's vertex count is corrected
  /// by the face count before the adjustment (isotropic_vertices_for_target). With pure_quad the
  /// tolerance is at most 2 kPureQuadCountSlack: the split multiplies a cage count that is one
  /// face in 250 at 1000 quads, and its T-faces and triangles split into more quads than four.
  double rerun_tolerance = 0.05;
  /// ... or when post-processing had to adjust the count by more than this fraction of
  /// target_faces (the adjustment costs quads; see pipeline.cpp).
  double rerun_adjusted_tolerance = 0.10;
  ReferenceOptions reference;       // feature detection on M (dihedral angle, boundaries, corners)
  CrossFieldOptions field;          // §3.1 (guides for --guide)
  IsotropicOptions isotropic;       // §3.2 (omega for --omega)
  AlignmentOptions alignment;       // §3.3, §4 (iterations for --iterations)
  /// Lattice snapping (remesh/lattice_snap.h, docs/lattice.md; --no-lattice turns it off):
  /// between the isotropic stage and the alignment, M' is made lattice_fine_factor times finer
  /// than the lattice spacing h and collapsed onto the lattice of a position field (h from the
  /// isotropic vertex count: one lattice point per isotropic vertex, A = V h^2). The isotropic
  /// stage then runs a short schedule (lattice_isotropic_iterations) and the alignment
  /// lattice_alignment_iterations: the lattice already follows the field.
  bool lattice = true;
  /// On an input read as noisy (build_reference), the stages work on a copy denoised at its
  /// vertex scale (denoise.h; max_steps 0 = off).
  DenoiseOptions denoise;
  double lattice_fine_factor = 1.5;
  int lattice_isotropic_iterations = 4;
  int lattice_alignment_iterations = 10;
  /// Under lattice snapping every field singularity becomes an irregular vertex: the §3.1 field
  /// is smoothed over at least this many target edge lengths of the cage (CrossFieldOptions::
  /// min_smoothing_length, unless set there; 0 = the field's own λ only; with pure_quad, edges of
  /// the cage before the split, two of the output's). docs/lattice.md.
  double field_smoothing_rel_edge = 12.0;
  /// Output faces per lattice vertex (> 0): faces_per_isotropic_vertex under lattice snapping.
  double faces_per_lattice_vertex = kFacesPerLatticeVertex;
  LatticeOptions lattice_options;
  /// §3.4. Pass 3 (T-quad absorption of leftover triangles) is off with post-processing: its
  /// merging and T-vertex extension (§3.4.1, §3.4.2) treat those triangles better.
  QuadExtractionOptions extraction{.absorb_max_corner_dev_deg = 0};
  bool postprocess = true;          // §3.4.1/§3.4.2 (--no-post turns it off)
  PostprocessOptions post;          // target_faces is set from RemeshOptions::target_faces
  /// Quad-only output (--pure-quad, remesh/post/pure_quad.h): after post-processing every face with n
  /// corners becomes n quads. target_faces then counts the split faces (the cage is aimed at
  /// target_faces / kPureQuadFacesPerFace).
  bool pure_quad = false;
  PureQuadOptions pure;
  /// With pure_quad: before the split, odd faces across an edge merge and even faces with more
  /// than four corners are cut into quads by chords (remesh/post/chord_quads.h).
  bool chord_quads = true;
  ChordQuadOptions chords;
  /// With pure_quad: before the chords, T-vertices' sequences are continued to a T-vertex facing
  /// them, the boundary or a triangle (remesh/post/t_chains.h), so that neither leaves an
  /// irregular vertex in the split; with target_faces, within the count's room (the split count
  /// at most kPureQuadCountSlack above the target).
  bool t_chains = true;
  TChainOptions chains;
  /// With pure_quad and post-processing: the orthogonalization runs again on the split mesh (no
  /// phase that changes the connectivity: the mesh stays all-quad). The split
  /// leaves quads with a 120° corner (triangles) and a flat one (former T-vertices) that nothing
  /// else squares (docs/pure_quad.md).
  bool smooth_pure_quad = true;
  /// The field weight of that orthogonalization (OrthogonalizeOptions::field_weight; the cage's own
  /// is 1): the split edges inherit the cage's alignment, and a full weight there mostly holds the
  /// split quads' corners off 90° (docs/pure_quad.md).
  double pure_quad_field_weight = 0.25;
  /// Its planarity weight (OrthogonalizeOptions::planarity_weight; the cage's own is 0): the split
  /// quads of a curved cage face are twisted, and squaring their corners alone twists them more
  /// (docs/pure_quad.md "Planarity").
  double pure_quad_planarity_weight = 128.0;
  /// After that orthogonalization, the vertices of every face it made sag farther from M than the
  /// larger of pure_quad_sag_rel_diag × M's bounding-box diagonal and pure_quad_sag_rel_edge × the
  /// split mesh's mean edge, and more than pure_quad_sag_growth × the face's sag after the split,
  /// go back to the split's positions (undo_sagging_moves, fold_repair.h; docs/pure_quad.md "Sag").
  double pure_quad_sag_rel_diag = 0.004;
  double pure_quad_sag_rel_edge = 0.5;
  double pure_quad_sag_growth = 1.25;
  /// With post-processing and without the limit fit: the cage's free vertices move off M by half
  /// their faces' sag (remesh/post/vertex_offset.h), so that the cage straddles M (--on-surface
  /// keeps them on M).
  bool offset_vertices = true;
  VertexOffsetOptions offset;
  /// With post-processing, before the vertex offset: free cage vertices slide along M toward the
  /// points of M farthest beyond the cage (remesh/post/far_points.h: thin tips a coarse cage cuts).
  bool reach_far_points = true;
  FarPointOptions far_points;
  /// With post-processing, after the vertex offset (not with the limit fit or --pure-quad):
  /// valence-3 vertices whose corner is a little short of straight slide until it is, so that
  /// their face is a geometric quad as `stats` counts (remesh/post/t_straightening.h).
  bool straighten_t_corners = true;
  TStraightenOptions straighten;
  /// Last stage (--fit-limit, on by default for glTF output): the cage's vertices are fitted so
  /// that its Catmull-Clark limit surface approximates M (fit/limit_fit.h, docs/fitting.md).
  bool fit_limit = false;
  LimitFitOptions fit;
  int threads = 1;                  // worker threads of the alignment and orthogonalization (0 = hardware)
  /// Memory guard: remesh() refuses, with a UsageError naming the estimate, a run whose output
  /// (target_faces, or the isotropic resolution when target_faces is 0) would exceed this many
  /// faces; peak memory is roughly 2 KB per output face. 0 = no limit.
  int max_faces = 5'000'000;
};

/// The two tuned configurations of the pipeline.
enum class PostMode {
  Full,  ///< with post-processing (§3.4.1, §3.4.2): RemeshOptions{}
  None,  ///< without (--no-post): the cage is the quad extraction's result
};

/// The options of a preset. PostMode::None differs from RemeshOptions{} in what makes the
/// extraction's cage final (docs/postprocess.md, "Presets"): postprocess = false;
/// faces_per_isotropic_vertex = kFacesPerIsotropicVertexNoPost; the §3.1 field's
/// weak_anisotropy_exponent 0.3 (umbilic regions keep more of their principal directions);
/// 70 alignment iterations (its error is still converging at 50); extraction pass 3 (T-quad
/// absorption) on at QuadExtractionOptions' default. Set other options on the returned value.
RemeshOptions remesh_preset(PostMode mode);

struct StageTiming {
  std::string stage;
  double seconds = 0;
};

struct RemeshResult {
  PolyMesh cage;                    // quad-dominant cage (props: kFeatureEdge, kCreaseSharpness, ...)
  MeshTags tags;                    // creases of the interior feature edges
  int isotropic_target = 0;         // vertices asked from the isotropic stage (last run)
  int runs = 1;                     // isotropic → extraction runs (2 after a re-run)
  int features = 0, corners = 0;    // of the reference
  bool noisy_input = false;         // the input's noise set the dihedral test's scale (build_reference)
  int denoise_steps = 0;            // Taubin λ|μ pairs applied to the noisy input (denoise.h)
  /// The scale the stages worked at (model units): the target edge length h estimated from the
  /// target count (the feature scale, curve and corner lengths derive from it) and the dihedral
  /// test's radius (0 = between two triangles) with the edges it rejected there.
  double target_edge_length = 0.0;
  double feature_scale_length = 0.0;
  int features_rejected_at_scale = 0;
  /// Feature edges dropped because a stronger crease runs closer than
  /// isotropic.min_crease_spacing_rel_edge × h beside them (ReferenceOptions).
  int creases_thinned = 0;
  /// Whether M read as a machined part (ReferenceOptions::part_edge_length): its crease and corner
  /// spacings were then half a target edge where left to the input.
  bool machined_part = false;
  CrossFieldStats field;
  IsotropicStats isotropic;
  bool lattice_snapped = false;
  LatticeStats lattice;
  AlignmentStats alignment;
  QuadExtractionStats extraction;
  bool postprocessed = false;       // the structural phases ran (postprocess_structure)
  std::vector<StructureStats> structure_runs;  // the structural phases of each run, in order
  bool smoothed = false;            // the smoothing phases ran (postprocess_smoothing)
  SmoothingStats smoothing;         // the smoothing phases, once on the final cage
  bool pure_quad_split = false;     // the cage was split into quads (RemeshOptions::pure_quad)
  PureQuadStats pure_quad;
  bool chords_cut = false;          // cut_by_chords ran before the split (RemeshOptions::chord_quads)
  ChordQuadStats chords;
  bool t_chains_run = false;        // resolve_t_chains ran before the chords (RemeshOptions::t_chains)
  TChainStats chains;
  bool pure_quad_smoothed = false;  // the split mesh was smoothed (RemeshOptions::smooth_pure_quad)
  SmoothingStats pure_quad_smoothing;  // its folds: the moves-only fold repair after it
  int pure_quad_restored = 0;       // vertices put back where the smoothing flipped a face (undo_flipping_moves)
  int pure_quad_unsagged = 0;       // vertices put back where the smoothing made a face sag (undo_sagging_moves)
  int pure_quad_thin_retries = 0;   // splits run again after collapsing thin cage faces (kPureQuadThinFace)
  bool limit_fitted = false;        // the limit fit ran (RemeshOptions::fit_limit)
  bool reached = false;             // the far points were reached for (RemeshOptions::reach_far_points)
  bool reached_cage = false;        // with pure_quad, also on the cage before the split
  FarPointStats far_points_cage;
  FarPointStats far_points;
  bool offset = false;              // the vertex offset ran (RemeshOptions::offset_vertices)
  VertexOffsetStats offset_stats;
  bool straightened = false;        // near-T corners were straightened (RemeshOptions::straighten_t_corners)
  TStraightenStats straighten;
  LimitFitStats fit;
  int repaired_nonmanifold_edges = 0; // safety net: non-manifold cage edges split by repair (should be 0)
  std::vector<StageTiming> timings; // in order; "total" last
};

/// Runs the pipeline. Throws UsageError for invalid options, InputError for unusable input
/// (no faces), qc::Interrupted when check_interrupt() fires.
RemeshResult remesh(const TriMesh& M, const RemeshOptions& options = {}, Progress* progress = nullptr);

/// The cage's face-size histogram in one line, e.g. "1234 faces: 1200 quads, 30 tri, 4 other".
std::string summary(const PolyMesh& cage);

/// JSON report (--report): options that matter, per-stage stats, timings, output counts.
nlohmann::json to_json(const RemeshResult& result, const RemeshOptions& options);

}  // namespace qc
