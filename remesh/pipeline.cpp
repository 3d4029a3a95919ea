// The remeshing pipeline: the only code that orders the stages (see pipeline.h).
#include "remesh/pipeline.h"

#include "core/geometry.h"

#include "fit/fit_json.h"

#include "core/errors.h"
#include "core/repair.h"
#include "remesh/spatial_order.h"

#include <algorithm>
#include <optional>
#include <utility>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

namespace qc {

namespace {

class Clock {
 public:
  Clock() : t0_(std::chrono::steady_clock::now()) {}
  double lap() {
    const auto t = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(t - t0_).count();
    t0_ = t;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point t0_;
};

void add_time(RemeshResult& r, const std::string& stage, double s) {
  for (auto& t : r.timings)
    if (t.stage == stage) {
      t.seconds += s;
      return;
    }
  r.timings.push_back({stage, s});
}

/// The creases and T-vertices of R.cage (its prop::kCreaseSharpness / prop::kTVertex) into R.tags.
void collect_tags(RemeshResult& R) {
  R.tags.creases.clear();
  OpenMesh::EPropHandleT<double> crease;
  if (R.cage.get_property_handle(crease, prop::kCreaseSharpness))
    for (auto e : R.cage.edges()) {
      const double s = R.cage.property(crease, e);
      if (s <= 0 || R.cage.is_boundary(e)) continue;
      auto h = R.cage.halfedge_handle(e, 0);
      const int a = R.cage.from_vertex_handle(h).idx(), b = R.cage.to_vertex_handle(h).idx();
      R.tags.creases.push_back(CreaseTag{std::min(a, b), std::max(a, b), s});
    }
  std::sort(R.tags.creases.begin(), R.tags.creases.end(),
            [](const CreaseTag& x, const CreaseTag& y) { return x.v0 != y.v0 ? x.v0 < y.v0 : x.v1 < y.v1; });
  OpenMesh::VPropHandleT<bool> tv;
  R.tags.t_vertices.clear();
  if (R.cage.get_property_handle(tv, prop::kTVertex))
    for (auto v : R.cage.vertices())
      if (R.cage.property(tv, v)) R.tags.t_vertices.push_back(v.idx());
}

}  // namespace

namespace {
// Safety net (the output is a manifold cage or an error): the local updates should keep the cage
// manifold, but if an index-level non-manifold edge (two faces using the same vertex pair twice, e.g. after
// a collapse created a multi-edge) reaches the output, the cage goes through input repair
// (core/repair.h), which splits it into manifold pieces. Crease and T-vertex tags follow the
// vertices through prop::kInputIndex. Counted in RemeshResult::repaired_nonmanifold_edges.
void ensure_manifold_output(RemeshResult& R) {
  std::map<std::pair<int, int>, int> uses;
  for (auto f : R.cage.faces()) {
    std::vector<int> vs;
    for (auto v : R.cage.fv_range(f)) vs.push_back(v.idx());
    for (size_t i = 0; i < vs.size(); ++i) {
      int a = vs[i], b = vs[(i + 1) % vs.size()];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  int bad = 0;
  for (const auto& [e, n] : uses) bad += n > 2;
  if (bad == 0) return;
  RawMesh raw = to_raw_mesh(R.cage);
  RepairOptions ro;
  ro.weld_exact_duplicates = false;
  PolyMesh fixed = build_polymesh(raw, nullptr, ro);
  OpenMesh::VPropHandleT<int> in;
  std::vector<int> first(R.cage.n_vertices(), -1);
  if (fixed.get_property_handle(in, prop::kInputIndex))
    for (auto v : fixed.vertices()) {
      int old = fixed.property(in, v);
      if (old >= 0 && old < static_cast<int>(first.size()) && first[old] < 0) first[old] = v.idx();
    }
  MeshTags tags = R.tags;
  tags.creases.clear();
  for (const auto& c : R.tags.creases)
    if (first[c.v0] >= 0 && first[c.v1] >= 0) tags.creases.push_back({first[c.v0], first[c.v1], c.sharpness});
  tags.t_vertices.clear();
  for (int t : R.tags.t_vertices)
    if (first[t] >= 0) tags.t_vertices.push_back(first[t]);
  R.cage = std::move(fixed);
  R.tags = std::move(tags);
  R.repaired_nonmanifold_edges = bad;
}
}  // namespace

RemeshOptions remesh_preset(PostMode mode) {
  RemeshOptions o;
  if (mode == PostMode::None) {
    o.postprocess = false;
    o.faces_per_isotropic_vertex = kFacesPerIsotropicVertexNoPost;
    o.field.weak_anisotropy_exponent = 0.3;
    o.alignment.iterations = 70;
    o.lattice_alignment_iterations = 70;
    o.extraction.absorb_max_corner_dev_deg = QuadExtractionOptions{}.absorb_max_corner_dev_deg;
  }
  return o;
}

namespace {

/// Memory guard: a UsageError naming the estimate when the output (target_faces, or the isotropic
/// stage's own resolution) would exceed RemeshOptions::max_faces (roughly 2 KB per output face).
void refuse_beyond_max_faces(const TriMesh& M, const RemeshOptions& o) {
  if (o.max_faces <= 0) return;
  const double faces_per_vertex = o.lattice ? o.faces_per_lattice_vertex : o.faces_per_isotropic_vertex;
  // Estimated output faces: the target, or the isotropic stage's own resolution.
  const double faces = o.target_faces > 0 ? double(o.target_faces)
                       : o.isotropic.target_vertices > 0
                           ? o.isotropic.target_vertices * faces_per_vertex
                           : double(M.n_vertices()) * faces_per_vertex;
  if (faces > o.max_faces) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "about %.0f output faces requested (roughly %.1f GB of memory), above the limit of %d; "
                  "raise --max-faces to allow it",
                  faces, faces * 2048.0 / 1e9, o.max_faces);
    throw UsageError(buf);
  }
}

/// Vertices of the isotropic M' under lattice snapping: edges `factor` times shorter than the
/// lattice spacing h, where h gives one lattice point per isotropic vertex of the plain run
/// (A = (sqrt(3)/2) N L^2 for the triangles, A = V h^2 for the lattice).
int lattice_fine_vertices(int lattice_vertices, double factor) {
  return std::max(4, static_cast<int>(std::lround(lattice_vertices * factor * factor * 2.0 / std::sqrt(3.0))));
}

/// The isotropic stage's options for the fine M' of lattice snapping: lattice_fine_factor times
/// shorter edges than the lattice spacing, and a short schedule (lattice_isotropic_iterations, no
/// correction rounds, one final iteration, 10% count tolerance): the fine mesh only samples the
/// surface evenly for the position field; the lattice sets the cage's vertices.
IsotropicOptions lattice_isotropic_options(const IsotropicOptions& iso, const RemeshOptions& o) {
  IsotropicOptions fine = iso;
  fine.target_vertices = lattice_fine_vertices(iso.target_vertices, o.lattice_fine_factor);
  fine.iterations = o.lattice_isotropic_iterations;
  fine.correction_rounds = 0;
  fine.final_iterations = 1;
  fine.tolerance = std::max(fine.tolerance, 0.1);
  return fine;
}

/// M' for the alignment: §3.2 isotropic, and with RemeshOptions::lattice a fine M' snapped onto
/// the lattice of a position field (lattice_snap.h), in Morton order for the alignment's
/// neighbourhood reads (spatial_order.h). R.isotropic (its vertex count the lattice's) and
/// R.lattice are set. `fine` keeps the fine M' (and its statistics) of the first run for the
/// re-run of the resolution control, which lays the lattice again at its corrected spacing on it:
/// the fine mesh only samples M evenly, and the correction moves its edges' ratio to the lattice
/// by a few percent (docs/postprocess.md, "Face-count control"). Not with pure_quad, which keeps
/// the better of its two runs: there the re-run starts from a fine mesh of its own.
using FineMesh = std::optional<std::pair<TriMesh, IsotropicStats>>;
TriMesh starting_mesh(RemeshResult& R, const ReferenceSurface& ref, const CrossField& field, const IsotropicOptions& iso,
                      const RemeshOptions& o, FineMesh& fine, Progress* progress) {
  if (!o.lattice) {
    IsotropicResult I = isotropic_remesh(ref, iso, progress);
    R.isotropic = I.stats;
    return spatially_ordered(I.mesh);
  }
  const bool reused = fine.has_value();
  if (!reused) {
    IsotropicResult I = isotropic_remesh(ref, lattice_isotropic_options(iso, o), progress);
    fine.emplace(std::move(I.mesh), I.stats);
  }
  R.isotropic = fine->second;
  // The lattice replaces Mp: the first quad-dominant run keeps a copy for the re-run; the re-run
  // and pure_quad take the fine mesh itself.
  TriMesh Mp = reused || o.pure_quad ? std::move(fine->first) : fine->first;
  if (reused || o.pure_quad) fine.reset();
  LatticeOptions lo = o.lattice_options;
  lo.spacing_length = std::sqrt(ref.area() / std::max(1, iso.target_vertices));
  lo.threads = o.threads;
  R.lattice = snap_to_lattice(Mp, field, ref, lo);
  R.lattice_snapped = true;
  R.isotropic.vertices = R.lattice.vertices_after;
  return spatially_ordered(Mp);
}

/// The structural phases' options for a cage aimed at cage_target faces. With pure_quad the
/// smoothing's fidelity refinement adds faces after this count (up to its max_added_fraction) and
/// the split multiplies every one: the count is aimed kPureQuadCountSlack below the target, with
/// that tolerance (limit_refinement_to_slack gives the refinement the room above).
PostprocessOptions structure_options(const RemeshOptions& o, int cage_target) {
  PostprocessOptions structure = o.post;
  structure.target_faces = cage_target;
  structure.threads = o.threads;
  if (o.pure_quad) structure.pairing_options.max_surface_distance_rel_edge = 0.0;  // see smoothing_options
  if (o.pure_quad && o.target_faces > 0) {
    structure.target_faces = std::max(1, static_cast<int>(std::lround(cage_target * (1.0 - kPureQuadCountSlack))));
    structure.adjust_options.tolerance = std::min(structure.adjust_options.tolerance, kPureQuadCountSlack);
    structure.adjust_options.aim = std::min(structure.adjust_options.aim, 0.5 * kPureQuadCountSlack);
  }
  return structure;
}

/// With pure_quad: the fidelity refinement may add faces until the split count, at this cage's own
/// split ratio (T-faces split into five quads, triangles three), is kPureQuadCountSlack above
/// target_faces.
void limit_refinement_to_slack(PostprocessOptions& smoothing, const PolyMesh& cage, int target_faces) {
  const double faces = std::max<double>(1, cage.n_faces());
  const double split = std::max(1L, pure_quad_face_count(cage)) / faces;
  const double room = (target_faces * (1.0 + kPureQuadCountSlack) / split - faces) / faces;
  smoothing.fidelity_options.max_added_fraction = std::clamp(room, 0.0, smoothing.fidelity_options.max_added_fraction);
}

/// The options of the smoothing phases: the post-processing's, with the orthogonalization keeping
/// the cage's edges on the cross field and running on the pipeline's threads (relaxation.h).
/// --pure-quad absorbs triangles by the geometric-quad rule, each corner within this of 90°.
constexpr double kPureQuadAbsorbMaxCornerDevDeg = 45.0;
PostprocessOptions smoothing_options(const RemeshOptions& o, const CrossField& field) {
  PostprocessOptions smoothing = o.post;
  smoothing.orthogonalize_options.field = &field;
  smoothing.threads = o.threads;
  // --pure-quad: the split counts corners, so a triangle is absorbed only into a geometric quad
  // (a merge into a pentagon would drop the count by two quads, sliver_removal.h).
  // The split turns a defect into a centre vertex anyway: its pairing keeps the diagonal bound
  // alone (the quarter cage's faces are large, the bound at their edge would move the split off M).
  if (o.pure_quad) {
    smoothing.pairing_options.max_surface_distance_rel_edge = 0.0;
    smoothing.sliver_options.absorb_rule = AbsorbRule::GeometricQuad;
    smoothing.sliver_options.absorb_max_corner_dev_deg = kPureQuadAbsorbMaxCornerDevDeg;
  }
  return smoothing;
}

/// |faces - target| as a fraction of target (target > 0).
double count_miss(long faces, int target) { return std::abs(faces - target) / double(target); }

/// Resolution control after a run whose cage has `faces` faces (natural_faces before
/// adjust_face_count): whether to re-run, the run's count miss (after the quad split with
/// pure_quad: one face per corner), and the re-run's cage target and isotropic vertex count.
struct RerunPlan {
  bool needed = false;
  double off = 0;  // |final count - target| / target
  int cage_target = 0, isotropic_vertices = 0;
};

RerunPlan plan_rerun(const RemeshResult& R, const RemeshOptions& o, int faces, int natural_faces, int cage_target) {
  RerunPlan plan;
  const long final_faces = o.pure_quad ? pure_quad_face_count(R.cage) : faces;
  const long natural_final = o.pure_quad ? std::lround(natural_faces * double(final_faces) / std::max(1, faces))
                                         : natural_faces;
  plan.off = count_miss(final_faces, o.target_faces);
  const double natural_off = count_miss(natural_final, o.target_faces);
  const double tolerance = o.pure_quad ? std::min(o.rerun_tolerance, 2.0 * kPureQuadCountSlack) : o.rerun_tolerance;
  // adjust_face_count removes or inserts whole sequences and merges quad pairs: fine for a few
  // percent, but it costs quads beyond (tweety: 10% removed, 84% -> 80% quads).
  plan.needed = !(plan.off <= tolerance && natural_off <= o.rerun_adjusted_tolerance);
  // The cage face count that would give target_faces, and the vertices for it. With pure_quad
  // the structural aim is scaled by the miss: the phases after the count adjustment (defect
  // pairing, fold merges) remove a few faces of a small cage, and the split multiplies them.
  const double want = o.pure_quad ? cage_target * double(o.target_faces) / double(std::max(1L, final_faces))
                                  : o.target_faces * double(std::max(1, faces)) / double(std::max(1L, final_faces));
  plan.cage_target = std::max(1, static_cast<int>(std::lround(want)));
  plan.isotropic_vertices = static_cast<int>(isotropic_vertices_for_target(
      std::max(1, R.isotropic.vertices), std::max(1, natural_faces), plan.cage_target));
  return plan;
}

/// pure_quad: the first run's result replaces the re-run's when the re-run's split count is
/// farther from target_faces (timings and the run count stay the re-run's).
void keep_closer_run(RemeshResult& R, RemeshResult first, double first_off, int target_faces) {
  if (count_miss(pure_quad_face_count(R.cage), target_faces) <= first_off) return;
  std::vector<StageTiming> timings = std::move(R.timings);
  const int runs = R.runs;
  R = std::move(first);
  R.timings = std::move(timings);
  R.runs = runs;
}

/// --pure-quad, after the structural phases: T-vertices chained to their partners (t_chains.h),
/// odd pairs and big even faces cut by chords (chord_quads.h) now, so that the smoothing squares
/// their quads and the re-run test counts the split's faces.
void prepare_split(RemeshResult& R, const SurfaceIndex& M, const RemeshOptions& o) {
  if (o.t_chains) {
    TChainOptions co = o.chains;
    co.corners = o.post.corners;
    // Within the count's room, up to kPureQuadCountSlack above the target: a quad split in two
    // adds about four split faces, and a count beyond the re-run tolerance would cost a second run.
    if (o.target_faces > 0) {
      const double faces = std::max<double>(1, R.cage.n_faces());
      const double room = o.target_faces * (1.0 + kPureQuadCountSlack) - pure_quad_face_count(R.cage);
      co.max_added_fraction = std::clamp(room / 4.0 / faces, 0.0, co.max_added_fraction);
    }
    R.chains = resolve_t_chains(R.cage, M, co);
    R.t_chains_run = true;
  }
  if (o.chord_quads) {
    R.chords = cut_by_chords(R.cage, &M, o.chords);
    R.chords_cut = true;
  }
}

/// --pure-quad: the split (pure_quad.h) and, with post-processing, the orthogonalization once
/// more on the split mesh (RemeshOptions::smooth_pure_quad), then the fold repair by moves only and
/// the undoing of the moves that left a face flipped against M (fold_repair.h).
void split_and_smooth(RemeshResult& R, const ReferenceSurface& ref, const CrossField& field, const RemeshOptions& o,
                      Progress* progress) {
  std::vector<Vec3d> closest;
  R.pure_quad = split_to_quads(R.cage, &ref, o.pure, &closest);
  R.pure_quad_split = true;
  if (!(o.postprocess && o.smooth_pure_quad && o.post.orthogonalize)) return;
  // The smoothing phases that keep the connectivity: pairing, slivers, refinement and fold
  // repair would bring back non-quad faces or T-vertices.
  PostprocessOptions smoothing = smoothing_options(o, field);
  smoothing.pair_defects = smoothing.dissolve_slivers = smoothing.refine = smoothing.repair_folds = false;
  // Edge rotation keeps an all-quad mesh all-quad but finds nothing to do on the split mesh (its
  // irregular vertices are the split faces' centres, surrounded by regular ones).
  smoothing.rotate_edges = false;
  // The orthogonalization alone: the relaxation before it changes nothing measurable here.
  smoothing.relax = false;
  smoothing.orthogonalize_options.field_weight = o.pure_quad_field_weight;
  smoothing.orthogonalize_options.planarity_weight = o.pure_quad_planarity_weight;
  R.pure_quad_smoothing = postprocess_smoothing(R.cage, ref.surface(), smoothing, progress);
  R.pure_quad_smoothed = true;
  // The orthogonalization may stretch a quad across a groove of M the split had followed.
  if (o.pure_quad_sag_rel_diag > 0 || o.pure_quad_sag_rel_edge > 0) {
    const double diagonal = (ref.surface().bbox_max() - ref.surface().bbox_min()).norm();
    const double limit = std::max(o.pure_quad_sag_rel_diag * diagonal, o.pure_quad_sag_rel_edge * mean_edge_length(R.cage));
    R.pure_quad_unsagged = undo_sagging_moves(R.cage, ref.surface(), closest, limit, o.pure_quad_sag_growth);
  }
  // The orthogonalization's fold test is in M's tangent planes; on thin parts a face can still end
  // flipped against M (as `stats` counts). Moves only: a merge or an edge collapse would leave the
  // mesh all-quad no more, and the vertices keep their indices for the undoing below.
  FoldRepairOptions folds = smoothing.fold_options;
  folds.max_merged_vertices = 4;
  folds.collapse = folds.diagonal_collapse = false;
  folds.threads = o.threads;
  R.pure_quad_smoothing.folds = repair_folds(R.cage, ref.surface(), folds);
  // Faces flipped now go back to the split with every face point at M's closest point.
  R.pure_quad_restored = undo_flipping_moves(R.cage, ref.surface(), closest);
  // What is still flipped (tiny or folded quads at crease corners and thin parts): the repair once
  // more with the diagonal collapse, which keeps every other face a quad.
  if (R.pure_quad_smoothing.folds.flipped_after > 0 || R.pure_quad_restored > 0) {
    folds.diagonal_collapse = true;
    const FoldRepairStats last = repair_folds(R.cage, ref.surface(), folds);
    R.pure_quad_smoothing.folds.diagonals += last.diagonals;
    R.pure_quad_smoothing.folds.flipped_after = last.flipped_after;
  }
  // The smoothing tags flat valence-3 corners as T-vertices; an all-quad mesh has none (every
  // tool, OpenSubdiv included, subdivides it with the plain rules).
  OpenMesh::VPropHandleT<bool> tv;
  if (R.cage.get_property_handle(tv, prop::kTVertex))
    for (auto v : R.cage.vertices()) R.cage.property(tv, v) = false;
}

/// The cage's faces whose split quads are among `flipped` (split_to_quads gives face f of the
/// cage, in face order, one quad per corner).
std::vector<FaceHandle> parents_of(const PolyMesh& cage, const std::vector<FaceHandle>& flipped) {
  std::vector<int> parent;
  for (auto f : cage.faces()) parent.insert(parent.end(), cage.valence(f), f.idx());
  std::vector<FaceHandle> out;
  for (FaceHandle g : flipped)
    if (g.idx() < static_cast<int>(parent.size())) out.push_back(FaceHandle(parent[g.idx()]));
  return out;
}

/// --pure-quad: split_and_smooth; where split quads of a thin cage face end flipped (the face is a
/// sliver or folded, kPureQuadThinFace), that face is collapsed in the cage and the split runs
/// again, kept when it leaves fewer flipped faces (docs/pure_quad.md).
void split_to_all_quads(RemeshResult& R, const ReferenceSurface& ref, const CrossField& field, const RemeshOptions& o,
                        Progress* progress) {
  PolyMesh cage = R.cage;
  split_and_smooth(R, ref, field, o, progress);
  if (!o.postprocess) return;
  const std::vector<FaceHandle> flipped = flipped_faces(R.cage, ref.surface(), o.threads);
  if (flipped.empty() || collapse_thin_faces(cage, ref.surface(), parents_of(cage, flipped), kPureQuadThinFace) == 0)
    return;
  RemeshResult first_split;
  first_split.cage = std::move(R.cage);
  std::swap(first_split.pure_quad, R.pure_quad);
  std::swap(first_split.pure_quad_smoothing, R.pure_quad_smoothing);
  std::swap(first_split.pure_quad_restored, R.pure_quad_restored);
  std::swap(first_split.pure_quad_unsagged, R.pure_quad_unsagged);
  R.cage = std::move(cage);
  split_and_smooth(R, ref, field, o, progress);
  if (flipped_faces(R.cage, ref.surface(), o.threads).size() < flipped.size()) {
    ++R.pure_quad_thin_retries;
    return;
  }
  R.cage = std::move(first_split.cage);
  std::swap(first_split.pure_quad, R.pure_quad);
  std::swap(first_split.pure_quad_smoothing, R.pure_quad_smoothing);
  std::swap(first_split.pure_quad_restored, R.pure_quad_restored);
  std::swap(first_split.pure_quad_unsagged, R.pure_quad_unsagged);
}

/// The vertex offset (vertex_offset.h) on the final cage, on the pipeline's threads.
void offset_cage(RemeshResult& R, const ReferenceSurface& ref, const RemeshOptions& o) {
  VertexOffsetOptions vo = o.offset;
  vo.threads = o.threads;
  R.offset_stats = offset_vertices(R.cage, ref.surface(), vo);
  R.offset = true;
}

/// The far-point stage (far_points.h) on R.cage with the pipeline's threads and M's noise.
FarPointStats far_points_on_cage(RemeshResult& R, const ReferenceSurface& ref, const RemeshOptions& o) {
  FarPointOptions fo = o.far_points;
  fo.threads = o.threads;
  fo.noise = R.isotropic.surface_noise;
  return reach_far_points(R.cage, ref.surface(), fo);
}

/// The stages that move the final cage's vertices only: reaching the far points of M
/// (far_points.h), then the vertex offset (vertex_offset.h) or the limit fit (fit/limit_fit.h).
void place_vertices(RemeshResult& R, const ReferenceSurface& ref, const RemeshOptions& o, Clock& clock,
                    Progress* progress) {
  if (o.postprocess && o.reach_far_points) {
    R.far_points = far_points_on_cage(R, ref, o);
    R.reached = true;
    add_time(R, "far_points", clock.lap());
  }
  if (o.postprocess && o.offset_vertices && !o.fit_limit) {
    offset_cage(R, ref, o);
    add_time(R, "offset", clock.lap());
  }
  // Near-T corners straightened last, on the written positions (t_straightening.h): the offset
  // changes the corners a little, and `stats` judges T-vertices at kStraightCornerDeg.
  if (o.postprocess && o.straighten_t_corners && !o.fit_limit && !o.pure_quad) {
    R.straighten = straighten_t_corners(R.cage, ref.surface(), o.straighten);
    R.straightened = true;
    if (R.straighten.straightened > 0) collect_tags(R);  // the new T-vertex tags
  }
  if (o.fit_limit) {
    progress_stage(progress, "limit fit", 0);
    RawMesh cage = to_raw_mesh(R.cage);
    cage.tags = R.tags;
    const LimitFitResult fitted = fit_limit(cage, ref.surface(), o.fit);
    size_t i = 0;
    for (VertexHandle v : R.cage.vertices()) R.cage.set_point(v, fitted.points[i++]);
    R.fit = fitted.stats;
    R.limit_fitted = true;
    add_time(R, "limit_fit", clock.lap());
  }
}

}  // namespace

namespace {

/// The reference surface for target edge length h (build_reference decides whether M is noisy).
/// Noise of more than kNoisePerEdge of M's own edges: `denoised_input` becomes M denoised at its
/// vertex scale (denoise.h, R.denoise_steps > 0) and the noisy surface is built on it. Detail at
/// the vertex scale that only the fidelity rule reads as noise (an armadillo's skin) stays.
std::unique_ptr<ReferenceSurface> reference_surface(const TriMesh& M, const RemeshOptions& o, const IsotropicOptions& iso,
                                                    double target_length, RemeshResult& R, TriMesh& denoised_input) {
  auto denoise = [&](const NoiseEstimate& noise) -> const TriMesh* {
    if (!(noise.sigma_per_edge > kNoisePerEdge)) return nullptr;
    R.denoise_steps = taubin_steps(mean_edge_length(M), target_length, o.denoise);
    if (R.denoise_steps <= 0) return nullptr;
    denoised_input = denoised(M, R.denoise_steps, o.denoise);
    return &denoised_input;
  };
  return build_reference(M, reference_at_scale(o.reference, iso, target_length), iso, target_length, &R.noisy_input,
                         denoise);
}

}  // namespace

namespace {
/// The options remesh reads itself (each stage checks its own).
void check_options(const RemeshOptions& o) {
  if (o.target_faces < 0) throw UsageError("target_faces must be >= 0");
  if (!(o.faces_per_isotropic_vertex > 0)) throw UsageError("faces_per_isotropic_vertex must be > 0");
  if (!(o.pure_quad_field_weight >= 0)) throw UsageError("pure_quad_field_weight must be >= 0");
  if (!(o.pure_quad_planarity_weight >= 0)) throw UsageError("pure_quad_planarity_weight must be >= 0");
  if (!(o.pure_quad_sag_rel_diag >= 0 && o.pure_quad_sag_rel_edge >= 0 && o.pure_quad_sag_growth >= 0))
    throw UsageError("pure_quad_sag_rel_diag, pure_quad_sag_rel_edge and pure_quad_sag_growth must be >= 0");
}
}  // namespace

RemeshResult remesh(const TriMesh& M, const RemeshOptions& o, Progress* progress) {
  if (M.n_faces() == 0) throw InputError("input mesh has no faces");
  check_options(o);
  const double faces_per_vertex = o.lattice ? o.faces_per_lattice_vertex : o.faces_per_isotropic_vertex;
  refuse_beyond_max_faces(M, o);
  RemeshResult R;
  Clock clock, total;

  IsotropicOptions iso = o.isotropic;
  iso.feature_angle_deg = o.reference.features.angle_deg;
  iso.boundaries_are_features = o.reference.features.boundaries_are_features;
  iso.threads = o.threads;
  // With pure_quad the cage is split into ~4 quads per face at the end: aim the cage at a quarter.
  int cage_target = o.target_faces;
  if (o.pure_quad && o.target_faces > 0)
    cage_target = std::max(1, static_cast<int>(std::lround(o.target_faces / kPureQuadFacesPerFace)));
  if (o.pure_quad) iso.output_vertices_per_cage_vertex = kPureQuadFacesPerFace;
  if (o.target_faces > 0)
    iso.target_vertices = std::max(4, static_cast<int>(std::lround(cage_target / faces_per_vertex)));

  // Reference surface: BVH, features (with sharp turns as corners), feature-segment BVH. Feature
  // chains shorter than isotropic.min_feature_curve_rel_edge target edges are dropped, as in the
  // isotropic stage alone: the dihedral test marks many short noisy chains on scans and fine
  // tessellations (rockerarm at 35°: 639 feature edges, 699 corners), each pinning M' vertices.
  progress_stage(progress, "features", 0);
  const double target_length = estimate_edge_length(M, iso);
  TriMesh denoised_input;  // the input every stage works on when M is denoised (else M itself)
  const auto reference = reference_surface(M, o, iso, target_length, R, denoised_input);
  const TriMesh& input = R.denoise_steps > 0 ? denoised_input : M;
  const ReferenceSurface& ref = *reference;
  R.features = ref.features().num_feature_edges;
  R.target_edge_length = target_length;
  R.feature_scale_length = ref.features().scale_length;
  R.features_rejected_at_scale = ref.features().num_rejected_at_scale;
  R.creases_thinned = ref.num_thinned_creases();
  R.machined_part = ref.reads_as_part();
  R.corners = 0;
  for (int k : ref.features().vertex) R.corners += k == kFeatureCorner ? 1 : 0;
  add_time(R, "features", clock.lap());

  // §3.1 cross field on M.
  progress_stage(progress, "cross field", 0);
  CrossFieldOptions field_options = o.field;
  // (--pure-quad: target_length is the cage's edge, the split output's is half of it; the
  // singularities are made in the cage, so the rule is the cage's.)
  if (o.lattice && field_options.min_smoothing_length <= 0)
    field_options.min_smoothing_length = o.field_smoothing_rel_edge * target_length;
  field_options.threads = field_options.curvature.threads = o.threads;
  field_options.keep_principal_curvatures = false;
  CrossField field = compute_cross_field(input, ref.features(), field_options, &R.field);
  add_time(R, "cross_field", clock.lap());

  AlignmentOptions align = o.alignment;
  align.threads = o.threads;
  if (o.lattice) align.iterations = o.lattice_alignment_iterations;

  TriMesh Mp;
  QuadExtractionResult Q;
  // pure_quad: the first run, kept when the re-run's split count lands farther from the target.
  std::optional<RemeshResult> first;
  double first_off = 0;
  FineMesh fine;
  for (int run = 0; run < 2; ++run) {
    R.runs = run + 1;
    R.isotropic_target = iso.target_vertices;
    // §3.2 isotropic, curvature adaptive M'.
    Mp = starting_mesh(R, ref, field, iso, o, fine, progress);
    add_time(R, "isotropic", clock.lap());

    // §3.3 + §4 incremental alignment.
    R.alignment = align_to_field(Mp, field, ref, align, progress);
    add_time(R, "alignment", clock.lap());

    // §3.4 quad extraction.
    progress_stage(progress, "extract", 0);
    Q = extract_quads(Mp, edge_deviations(Mp, field, ref.surface(), align.threads), o.extraction);
    R.extraction = Q.stats;
    add_time(R, "extraction", clock.lap());

    R.cage = std::move(Q.mesh);
    R.tags = std::move(Q.tags);
    int faces = Q.stats.faces, natural_faces = Q.stats.faces;

    // §3.4.1, §3.4.2 post-processing: the structural phases, on every run (the re-run repeats
    // them on its own cage). The smoothing phases change no count: they run once on the final
    // cage below.
    if (o.postprocess) {
      PostprocessOptions structure = structure_options(o, cage_target);
      // A first run whose count is off by more than rerun_adjusted_tolerance is re-run whatever
      // the adjustment does (below): skip it; the output does not change. (With pure_quad the
      // re-run test scales the count by the quad split, so the skip is left out there.)
      if (run == 0 && o.target_faces > 0 && o.rerun_tolerance > 0 && !o.pure_quad)
        structure.adjust_options.skip_beyond = o.rerun_adjusted_tolerance;
      const StructureStats& S = R.structure_runs.emplace_back(
          postprocess_structure(R.cage, ref.surface(), structure, progress));
      R.postprocessed = true;
      if (o.pure_quad) prepare_split(R, ref.surface(), o);
      collect_tags(R);
      add_time(R, "postprocess", clock.lap());
      faces = static_cast<int>(R.cage.n_faces());  // after the chords, with --pure-quad
      // The count before adjust_face_count: what this resolution gives by itself (the T-vertex
      // extension of §3.4.2 adds up to ~30% to the extracted count).
      natural_faces = S.adjust.faces_before > 0 ? S.adjust.faces_before : faces;
    }

    // Resolution control: re-run once with the vertex count corrected by the final face count
    // (after the quad split with pure_quad: one face per corner).
    if (o.target_faces <= 0 || o.rerun_tolerance <= 0 || run == 1) break;
    const RerunPlan plan = plan_rerun(R, o, faces, natural_faces, cage_target);
    if (!plan.needed) break;
    if (o.pure_quad) first = R, first_off = plan.off;
    cage_target = plan.cage_target;
    iso.target_vertices = plan.isotropic_vertices;
  }

  if (first) keep_closer_run(R, std::move(*first), first_off, o.target_faces);

  // §3.4.2 final relaxation, our orthogonalization and fidelity refinement, on the final cage
  // only. Defect pairing, sliver removal and fold repair run here a second time: the smoothing
  // moves vertices, and their statistics are kept apart from the structural runs'.
  if (o.postprocess && (o.post.relax || o.post.orthogonalize)) {
    PostprocessOptions smoothing = smoothing_options(o, field);
    if (o.pure_quad && o.target_faces > 0) limit_refinement_to_slack(smoothing, R.cage, o.target_faces);
    R.smoothing = postprocess_smoothing(R.cage, ref.surface(), smoothing, progress);
    R.smoothed = true;
    collect_tags(R);
    add_time(R, "postprocess", clock.lap());
  }

  // Quad-only output (--pure-quad): one Catmull-Clark topology step with cage positions.
  if (o.pure_quad) {
    progress_stage(progress, "pure quad", 0);
    // The cage's faces are four times the split's: the far points it cuts off are reached there
    // (the split mesh's small faces reach them one vertex at a time, docs/pure_quad.md).
    if (o.postprocess && o.reach_far_points) {
      R.far_points_cage = far_points_on_cage(R, ref, o);
      R.reached_cage = true;
    }
    split_to_all_quads(R, ref, field, o, progress);
    collect_tags(R);
    add_time(R, "pure_quad", clock.lap());
  }
  ensure_manifold_output(R);
  place_vertices(R, ref, o, clock, progress);
  R.timings.push_back({"total", total.lap()});
  return R;
}

std::string summary(const PolyMesh& cage) {
  int q = 0, t = 0, other = 0;
  for (auto f : cage.faces()) {
    const size_t n = cage.valence(f);
    if (n == 4) ++q;
    else if (n == 3) ++t;
    else ++other;
  }
  const int nf = q + t + other;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%d faces: %d quads (%.1f%%), %d triangles, %d other", nf, q,
                nf ? 100.0 * q / nf : 0.0, t, other);
  return buf;
}

namespace {
nlohmann::json structure_seconds(const StructureStats& p) {
  return {{"merge", p.seconds_merge},     {"split", p.seconds_split},   {"extend", p.seconds_extend},
          {"remove", p.seconds_remove},   {"pairing", p.seconds_pairing}, {"adjust", p.seconds_adjust},
          {"slivers", p.seconds_slivers}, {"folds", p.seconds_folds},   {"total", p.seconds_total}};
}

nlohmann::json smoothing_seconds(const SmoothingStats& p) {
  return {{"pairing", p.seconds_pairing}, {"slivers", p.seconds_slivers},
          {"relax", p.seconds_relax},     {"rotation", p.seconds_rotation},
          {"collapse", p.seconds_collapse}, {"orthogonalize", p.seconds_orthogonalize},
          {"fidelity", p.seconds_fidelity}, {"folds", p.seconds_folds},
          {"total", p.seconds_total}};
}

nlohmann::json pairing_json(const DefectPairingStats& p) {
  return {{"defects_before", p.defects_before}, {"defects_after", p.defects_after}, {"regions", p.regions}};
}

nlohmann::json rotation_json(const EdgeRotationStats& p) {
  return {{"rotations", p.rotations}, {"passes", p.passes}, {"valence_cost_before", p.cost_before},
          {"valence_cost_after", p.cost_after}};
}

nlohmann::json slivers_json(const SliverStats& p) {
  return {{"found", p.slivers}, {"dissolved", p.dissolved}, {"absorbed", p.absorbed}};
}

nlohmann::json folds_json(const FoldRepairStats& p) {
  return {{"flipped_before", p.flipped_before}, {"merged", p.merged}, {"moved", p.moved}, {"collapsed", p.collapsed},
          {"untangled", p.untangled}, {"merged_across_creases", p.merged_across_creases}, {"diagonals", p.diagonals},
          {"flipped_after", p.flipped_after}};
}

nlohmann::json fidelity_json(const FidelityStats& p) {
  return {{"faces_over_before", p.faces_over_before}, {"faces_over_after", p.faces_over_after},
          {"sequences", p.sequences},                 {"faces_added", p.faces_added},
          {"undone", p.undone},                       {"fans_rotated", p.fans_rotated},
          {"charged_from_reference", p.faces_charged_from_reference}};
}

/// One run of the structural phases, every phase's figures.
nlohmann::json structure_json(const StructureStats& s) {
  return {{"faces_before", s.faces_before},
          {"faces_after", s.faces_after},
          {"quads_before", s.quads_before},
          {"quads_after", s.quads_after},
          {"t_vertices_before", s.t_vertices_before},
          {"t_vertices_after", s.t_vertices_after},
          {"merges", s.merge.merges + s.merge.pair_merges},
          {"splits", s.split.splits},
          {"t_extended", s.extend.sequences_extended},
          {"t_extensions_undone", s.extend.sequences_undone},
          {"t_removed", s.remove.removed_short + s.remove.removed_close},
          {"defect_pairing", pairing_json(s.pairing)},
          {"adjust", {{"faces_before", s.adjust.faces_before}, {"faces_after", s.adjust.faces_after},
                      {"target", s.adjust.target}, {"within_tolerance", s.adjust.within_tolerance},
                      {"skipped", s.adjust.skipped}}},
          {"slivers", slivers_json(s.slivers)},
          {"folds", folds_json(s.folds)},
          {"seconds", structure_seconds(s)}};
}

nlohmann::json collapse_json(const DiagonalCollapseStats& c) {
  return {{"collapses", c.collapses}, {"cost_before", c.cost_before}, {"cost_after", c.cost_after}};
}

/// The smoothing phases' figures.
nlohmann::json smoothing_json(const SmoothingStats& s) {
  return {{"faces_before", s.faces_before},
          {"faces_after", s.faces_after},
          {"relax_iterations", s.relax.iterations},
          {"restored_vertices", s.restored},
          {"reorthogonalized_vertices", s.reorthogonalized},
          {"defect_pairing", pairing_json(s.pairing)},
          {"edge_rotation", rotation_json(s.rotation)},
          {"diagonal_collapse", collapse_json(s.collapse)},
          {"slivers", slivers_json(s.slivers)},
          {"fidelity", fidelity_json(s.fidelity)},
          {"folds", folds_json(s.folds)},
          {"mean_angle_deviation_deg", {{"before_orthogonalize", s.orthogonalize.mean_deviation_before_deg},
                                        {"after", s.orthogonalize.mean_deviation_after_deg}}},
          {"seconds", smoothing_seconds(s)}};
}

/// The "postprocess" summary: the last structural run followed by the smoothing; counts of the
/// phases that ran in both are summed, before/after figures span both.
nlohmann::json postprocess_json(const RemeshResult& r) {
  const StructureStats& p = r.structure_runs.back();
  const SmoothingStats none;
  const SmoothingStats& m = r.smoothed ? r.smoothing : none;
  const bool sm = r.smoothed;
  FoldRepairStats folds = p.folds;
  folds.merged += m.folds.merged;
  folds.moved += m.folds.moved;
  if (sm) folds.flipped_after = m.folds.flipped_after;
  SliverStats slivers = p.slivers;
  slivers.slivers += m.slivers.slivers;
  slivers.dissolved += m.slivers.dissolved;
  slivers.absorbed += m.slivers.absorbed;
  nlohmann::json pairing = pairing_json(p.pairing);
  pairing["after_relaxation"] = pairing_json(m.pairing);
  nlohmann::json j = {
      {"faces_before", p.faces_before},
      {"faces_after", sm ? m.faces_after : p.faces_after},
      {"quads_before", p.quads_before},
      {"quads_after", sm ? m.quads_after : p.quads_after},
      {"t_vertices_before", p.t_vertices_before},
      {"t_vertices_after", sm ? m.t_vertices_after : p.t_vertices_after},
      {"merges", p.merge.merges + p.merge.pair_merges},
      {"splits", p.split.splits},
      {"t_extended", p.extend.sequences_extended},
      {"t_removed", p.remove.removed_short + p.remove.removed_close},
      {"relax_iterations", m.relax.iterations},
      {"target_within_tolerance", p.adjust.within_tolerance},
      {"t_extensions_undone", p.extend.sequences_undone},
      {"runs", r.runs},
      {"fidelity", fidelity_json(m.fidelity)},
      {"slivers", slivers_json(slivers)},
      {"folds", folds_json(folds)},
      {"defect_pairing", pairing},
      {"edge_rotation", rotation_json(m.rotation)},
      {"diagonal_collapse", collapse_json(m.collapse)},
      {"mean_angle_deviation_deg", {{"before_orthogonalize", m.orthogonalize.mean_deviation_before_deg},
                                    {"after", m.orthogonalize.mean_deviation_after_deg}}},
      {"seconds", {{"merge", p.seconds_merge},
                   {"split", p.seconds_split},
                   {"extend", p.seconds_extend},
                   {"remove", p.seconds_remove},
                   {"pairing", p.seconds_pairing + m.seconds_pairing},
                   {"adjust", p.seconds_adjust},
                   {"slivers", p.seconds_slivers + m.seconds_slivers},
                   {"relax", m.seconds_relax},
                   {"rotation", m.seconds_rotation},
                   {"collapse", m.seconds_collapse},
                   {"orthogonalize", m.seconds_orthogonalize},
                   {"fidelity", m.seconds_fidelity},
                   {"folds", p.seconds_folds + m.seconds_folds},
                   {"total", p.seconds_total + m.seconds_total}}}};
  nlohmann::json runs = nlohmann::json::array();
  for (const StructureStats& s : r.structure_runs) runs.push_back(structure_json(s));
  j["structural_runs"] = runs;
  if (sm) j["smoothing"] = smoothing_json(r.smoothing);
  return j;
}
}  // namespace

nlohmann::json to_json(const RemeshResult& r, const RemeshOptions& o) {
  using nlohmann::json;
  json j;
  j["options"] = {{"target_faces", o.target_faces},
                  {"faces_per_isotropic_vertex", o.faces_per_isotropic_vertex},
                  {"feature_angle_deg", o.reference.features.angle_deg},
                  {"omega", o.isotropic.omega_rel_diag},
                  {"iterations", o.alignment.iterations},
                  {"postprocess", o.postprocess},
                  {"pure_quad", o.pure_quad},
                  {"guides", o.field.guides.size()},
                  {"threads", o.threads}};
  json timings = json::object();
  for (const auto& t : r.timings) timings[t.stage] = t.seconds;
  j["timings_seconds"] = timings;
  const double diag = r.isotropic.diagonal > 0 ? r.isotropic.diagonal : 1.0;
  if (r.reached)
    j["far_points"] = {{"candidates", r.far_points.candidates},
                       {"moved", r.far_points.moved},
                       {"largest_before_rel_diag", r.far_points.largest_before / diag},
                       {"largest_after_rel_diag", r.far_points.largest_after / diag},
                       {"seconds", r.far_points.seconds}};
  if (r.straightened)
    j["straighten"] = {{"candidates", r.straighten.candidates}, {"straightened", r.straighten.straightened}};
  if (r.offset)
    j["offset"] = {{"moved", r.offset_stats.moved},
                   {"undone", r.offset_stats.undone},
                   {"mean_move_rel_diag", r.offset_stats.mean_move / diag},
                   {"max_move_rel_diag", r.offset_stats.max_move / diag}};
  if (r.limit_fitted) {
    const LimitFitStats& f = r.fit;
    j["limit_fit"] = to_json(f);
    j["limit_fit"]["levels"] = o.fit.levels;
  }
  j["features"] = {{"feature_edges", r.features}, {"corners", r.corners}, {"noisy_input", r.noisy_input},
                   {"denoise_steps", r.denoise_steps}};
  // The scale each stage worked at, in one place (docs/field.md): why a cage looks as it does.
  j["scale"] = {{"target_edge_length", r.target_edge_length},
                {"target_edge_rel_diag", r.target_edge_length / diag},
                {"final_edge_length", r.isotropic.final_length},
                {"curvature_radius", r.field.curvature_radius},
                {"feature_scale_length", r.feature_scale_length},
                {"features_rejected_at_scale", r.features_rejected_at_scale},
                {"creases_thinned", r.creases_thinned},
                {"machined_part", r.machined_part},
                {"feature_edges", r.features},
                {"feature_corners", r.corners},
                {"noisy_input", r.noisy_input},
                {"denoise_steps", r.denoise_steps},
                {"surface_noise", r.isotropic.surface_noise},
                {"field_singularities", r.field.singularities}};
  j["repaired_nonmanifold_edges"] = r.repaired_nonmanifold_edges;
  j["cross_field"] = {{"singularities", r.field.singularities},
                      {"index_sum", r.field.index_sum},
                      {"constrained_vertices", r.field.constrained_vertices},
                      {"guide_vertices", r.field.guide_vertices},
                      {"mean_change_deg", r.field.mean_change_deg},
                      {"unknowns", r.field.unknowns},
                      {"solver_iterations", r.field.solver_iterations},
                      {"solver_residual", r.field.solver_residual},
                      {"seconds_curvature", r.field.seconds_curvature},
                      {"seconds_smoothing", r.field.seconds_smoothing}};
  json iso;
  to_json(iso, r.isotropic);
  iso["target_vertices_requested"] = r.isotropic_target;
  iso["runs"] = r.runs;
  j["isotropic"] = iso;
  json al;
  al["vertices_before"] = r.alignment.vertices_before;
  al["vertices_after"] = r.alignment.vertices_after;
  al["converged_by_tolerance"] = r.alignment.converged_by_tolerance;
  al["seconds"] = r.alignment.seconds;
  const AlignmentPhaseSeconds& ph = r.alignment.phase_seconds;
  al["phase_seconds"] = {{"frames", ph.frames},         {"parameterize", ph.parameterize},
                         {"chains", ph.chains},         {"moves", ph.moves},
                         {"fold_check", ph.fold_check}, {"updates", ph.updates}};
  json its = json::array();
  for (const auto& s : r.alignment.iterations)
    its.push_back({{"iteration", s.iteration},
                   {"alpha", s.alpha},
                   {"beta", s.beta},
                   {"aligned_share", s.aligned_share},
                   {"aligned_share_all", s.aligned_share_all},
                   {"mean_error_deg", s.mean_error_deg},
                   {"mean_motion", s.mean_motion},
                   {"chains", s.chains},
                   {"chain_vertices", s.chain_vertices},
                   {"collapses", s.collapses},
                   {"splits", s.splits},
                   {"flips", s.flips},
                   {"reverted", s.reverted}});
  al["iterations"] = its;
  j["alignment"] = al;
  if (r.lattice_snapped) {
    const LatticeStats& l = r.lattice;
    j["lattice"] = {{"levels", l.levels},           {"vertices_before", l.vertices_before},
                    {"vertices_after", l.vertices_after}, {"collapses", l.collapses},
                    {"shared_left", l.shared_left}, {"moved", l.moved},
                    {"spacing_length", l.spacing_length},
                    {"seconds", {{"field", l.seconds_field}, {"collapse", l.seconds_collapse}}}};
  }
  const auto& e = r.extraction;
  j["extraction"] = {{"triangles_in", e.triangles_in}, {"diagonals", e.diagonals}, {"removed", e.removed},
                     {"faces", e.faces},               {"quads", e.quads},         {"triangles", e.triangles},
                     {"pentagons", e.pentagons},       {"other", e.other},         {"quad_share", e.quad_share},
                     {"creases", e.creases}};
  if (r.postprocessed && !r.structure_runs.empty()) j["postprocess"] = postprocess_json(r);
  if (r.pure_quad_split) {
    const auto& p = r.pure_quad;
    j["pure_quad"] = {{"faces_before", p.faces_before}, {"faces_after", p.faces_after},
                      {"vertices_before", p.vertices_before}, {"vertices_after", p.vertices_after},
                      {"non_quads_before", p.non_quads_before}, {"sheet_points", p.sheet_points},
                      {"thin_retries", r.pure_quad_thin_retries}};
    if (r.t_chains_run) {
      const TChainStats& c = r.chains;
      j["pure_quad"]["t_chains"] = {{"t_vertices_before", c.t_vertices_before}, {"t_vertices_after", c.t_vertices_after},
                                    {"chains", c.chains}, {"met", c.met}, {"to_boundary", c.to_boundary},
                                    {"to_triangle", c.to_triangle}, {"faces_added", c.faces_added},
                                    {"max_faces", c.max_faces}, {"seconds", c.seconds}};
    }
    if (r.chords_cut) {
      const auto& c = r.chords;
      j["pure_quad"]["chords"] = {{"odd_faces_before", c.odd_faces_before}, {"pairs_merged", c.pairs_merged},
                                  {"faces_cut", c.faces_cut}, {"chords", c.chords}, {"faces_before", c.faces_before},
                                  {"faces_after", c.faces_after}, {"seconds", c.seconds}};
    }
    if (r.pure_quad_smoothed) {
      j["pure_quad"]["smoothing"] = smoothing_json(r.pure_quad_smoothing);
      j["pure_quad"]["restored_vertices"] = r.pure_quad_restored;
      j["pure_quad"]["unsagged_vertices"] = r.pure_quad_unsagged;
    }
    if (r.reached_cage)
      j["pure_quad"]["far_points_cage"] = {{"candidates", r.far_points_cage.candidates},
                                           {"moved", r.far_points_cage.moved},
                                           {"seconds", r.far_points_cage.seconds}};
  }
  int q = 0, t = 0, other = 0;
  for (auto f : r.cage.faces()) {
    const size_t n = r.cage.valence(f);
    (n == 4 ? q : n == 3 ? t : other)++;
  }
  j["output"] = {{"vertices", r.cage.n_vertices()}, {"faces", r.cage.n_faces()}, {"quads", q},
                 {"triangles", t}, {"other", other}, {"creases", r.tags.creases.size()},
                 {"t_vertices", r.tags.t_vertices.size()}};
  return j;
}

}  // namespace qc
