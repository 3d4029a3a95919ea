// T-vertices of a quad-dominant cage (paper §3.4.2) and the corner geometry every post-processing
// operator shares (§3.4.1: inner angles measured in the tangent plane defined by the local normal).
//
// Terms used throughout remesh/postprocess, remesh/t_vertices and remesh/relaxation:
// - corner: a (face, vertex) pair, addressed by the halfedge h of the face with to_vertex(h) = vertex.
//   Its inner angle lies in [0, 2π): the counter-clockwise angle, seen from the local normal, from
//   the next edge to the previous edge of the face.
// - kinds (CornerOptions): quasi-perpendicular |θ-90°| <= perpendicular_tolerance_deg; flat
//   |θ-180°| <= flat_tolerance_deg (a T-vertex corner, never penalised, §3.4.1); non-convex
//   θ > 180° + flat_tolerance_deg; other: everything else.
// - geometric corners of a face: its non-flat corners. A "regular quad" face has exactly four
//   geometric corners, all quasi-perpendicular; its flat vertices lie on its four sides.
// - T-vertex: an interior vertex of valence 3 with exactly one flat corner (the "larger quad" of
//   §3.4.2); its stem is the one incident edge that does not bound the face with the flat corner.
// - edge sequence: the chain of edges that starts at a T-vertex with its stem and continues
//   straight (through the opposite edge) across interior regular vertices (valence 4, four quads).
//
// Features: an edge is a feature when the cage carries the named property prop::kFeatureEdge
// (EPropHandleT<bool>) set to true, or prop::kCreaseSharpness (EPropHandleT<double>) > 0, or when
// it is a boundary edge. No operator removes a feature edge or moves a vertex off its feature.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"

#include <vector>

namespace qc {

/// Corner classification thresholds (§3.4.1). Angles in degrees.
struct CornerOptions {
  double perpendicular_tolerance_deg = 25.0;  // quasi-perpendicular: |θ - 90°| <= this
  double flat_tolerance_deg = 25.0;           // flat (T-vertex corner): |θ - 180°| <= this
};

enum class CornerKind { Perpendicular, Flat, NonConvex, Other };

CornerKind classify_corner(double angle_rad, const CornerOptions& options);

/// Per-vertex local normals, feature flags and back-projection for a cage whose vertices lie on M.
/// The normal of a vertex is M's interpolated normal at the closest point (oriented to agree with
/// the cage's own area-weighted normal); without M (or when M is empty) the cage normal is used.
/// Normals are cached per vertex; call invalidate() after moving vertices.
/// Concurrency: the caches are sized for the cage's vertices at construction, so normal(v),
/// project(p, v) and surface_face(v) may run on several threads at once for different v (each
/// writes only v's entries; a cached normal is only read). Computing a normal reads the positions
/// on v's faces, which must not move meanwhile. Vertices added later grow the caches lazily (not
/// thread-safe).
class CageGeometry {
 public:
  CageGeometry(const PolyMesh& cage, const SurfaceIndex* surface);

  Vec3d normal(VertexHandle v) const;
  /// Inner angle in [0, 2π) of the corner at to_vertex(h) in face(h) (h must not be a boundary halfedge).
  double corner_angle(HalfedgeHandle h) const;
  /// Inner angle of the corner at to_vertex(h) if the face had its vertices at the given positions
  /// (prev, at, next) measured with normal n.
  static double angle_of(const Vec3d& prev, const Vec3d& at, const Vec3d& next, const Vec3d& n);

  /// Tagged feature (prop::kFeatureEdge / prop::kCreaseSharpness) or boundary edge.
  bool is_feature(EdgeHandle e) const;
  /// Tagged feature only (boundary edges without a tag are not).
  bool is_tagged_feature(EdgeHandle e) const;
  /// Number of incident feature edges (boundary edges count as features).
  int feature_degree(VertexHandle v) const;
  /// On a feature: incident feature edge, or prop::kFeatureVertex > 0 when the cage carries it.
  bool on_feature(VertexHandle v) const { return feature_degree(v) > 0 || feature_kind_prop(v) > 0; }
  /// prop::kFeatureVertex of v (0 when the property is absent): 1 on a curve, 2 corner.
  int feature_kind_prop(VertexHandle v) const { return has_fvert_ ? cage_->property(fvert_, v) : 0; }

  /// Closest point on M (identity without M).
  Vec3d project(const Vec3d& p) const;
  /// The closest point found by a walk over M (SurfaceIndex::closest_local) from the face of M
  /// last seen near vertex `near` (its normal or an earlier projection for it), which is then
  /// updated: for p a short move of `near`. The BVH answers when no face is known yet.
  Vec3d project(const Vec3d& p, VertexHandle near) const;
  /// That face of M for v (invalid when none is known yet): a hint for closest_from. A cage that
  /// carries prop::kSurfaceLocation (faces of `surface`) starts with those faces.
  FaceHandle surface_face(VertexHandle v) const;
  /// A face of M near cage face f: surface_face of its first corner (from_vertex of its halfedge,
  /// the writers' first corner). A start for the exact queries of the face's samples.
  FaceHandle surface_face(FaceHandle f) const;
  const SurfaceIndex* surface() const { return surface_; }
  const PolyMesh& cage() const { return *cage_; }

  void invalidate();
  /// Forgets the cached normals of v and of its neighbours (the cage normal at a vertex depends
  /// on its incident faces): call it for every vertex that moved.
  void invalidate_around(VertexHandle v);

 private:
  const PolyMesh* cage_;
  const SurfaceIndex* surface_;
  OpenMesh::EPropHandleT<bool> feature_;
  OpenMesh::EPropHandleT<double> sharp_;
  OpenMesh::VPropHandleT<int> fvert_;
  bool has_feature_ = false, has_sharp_ = false, has_fvert_ = false;
  mutable std::vector<Vec3d> normals_;
  mutable std::vector<char> cached_;
  mutable std::vector<int> hint_;  // per vertex: face of M last found near it, + 1 (0 = none)
  ClosestPoint closest_near(const Vec3d& p, VertexHandle v) const;
};

/// One T-vertex: the vertex, the halfedge of its flat corner (to_vertex(flat) = vertex, face(flat) is
/// the larger face), and its stem (outgoing halfedge of the edge that does not bound that face).
struct TVertex {
  VertexHandle vertex;
  HalfedgeHandle flat;
  HalfedgeHandle stem;
};

/// Is v a T-vertex (see the header comment)? Fills *out when it is.
bool is_t_vertex(const CageGeometry& geo, VertexHandle v, const CornerOptions& options, TVertex* out = nullptr);
/// All T-vertices, ordered by vertex index.
std::vector<TVertex> find_t_vertices(const CageGeometry& geo, const CornerOptions& options);
/// Writes prop::kTVertex (VPropHandleT<bool>, created when absent) and returns the count.
int tag_t_vertices(PolyMesh& cage, const SurfaceIndex* surface, const CornerOptions& options);

/// The geometric corners (halfedges with non-flat corners, in face order) of face f.
std::vector<HalfedgeHandle> geometric_corners(const CageGeometry& geo, FaceHandle f, const CornerOptions& options);
/// True when f has exactly four geometric corners, all quasi-perpendicular.
bool is_regular_quad_face(const CageGeometry& geo, FaceHandle f, const CornerOptions& options);

// ---------------------------------------------------------------------------------------------
// Edge-sequence extension (§3.4.2, first half)

struct TExtendOptions {
  CornerOptions corners;
  /// The extension stops when the exit point on the opposite side of the next face lies closer than
  /// close_fraction × (side length) to a vertex of that side ("sufficiently close to nearby edges");
  /// when that vertex is a T-vertex facing the sequence, the two are connected instead (met).
  double close_fraction = 0.25;
  /// Maximum number of quads split per sequence (0 = no limit other than the face count).
  int max_faces_per_sequence = 0;
  /// Maximum total number of faces added (0 = no limit). Used by adjust_face_count.
  int max_total_faces = 0;
  /// An extension that ends neither at another T-vertex (both resolved) nor at the boundary, but
  /// close to a parallel sequence, at an irregular face or a feature, only moves its T-vertex; when
  /// it split more than this many quads it is undone (a runaway row of thinner quads). Ours: without
  /// it (-1) the hand at 3,800 vertices went from 3,477 to 9,000 faces; 20 kept the best quads at
  /// 3,000 faces on rockerarm and hand (docs/postprocess.md). 0 = keep only extensions
  /// that end; -1 = keep all (the paper's rule as written).
  int max_unended_faces = 20;
};

struct TExtendStats {
  int t_vertices_before = 0, t_vertices_after = 0;
  int sequences_extended = 0;   // T-vertices whose sequence was extended by at least one split
  int sequences_met = 0;        // extensions that ended at another T-vertex (both resolved)
  int sequences_to_boundary = 0;
  int faces_added = 0;          // quads split (kept)
  int sequences_undone = 0;     // extensions undone (max_unended_faces)
  int faces_undone = 0;         // quads split by them and merged again
};

/// Extends the edge sequence ending at each T-vertex through regular quad regions by splitting the
/// quads it crosses, until it meets another T-vertex, the boundary, a feature edge, an irregular face,
/// or gets close to a parallel sequence (§3.4.2). New vertices are back-projected onto M.
TExtendStats extend_t_vertex_sequences(PolyMesh& cage, const SurfaceIndex& M, const TExtendOptions& options = {});

/// One step of an extension: the inserted edge and the vertex it ends at on the split opposite
/// side (invalid when the step connected to an existing T-vertex).
struct SequenceStep {
  EdgeHandle edge;
  VertexHandle vertex;
};

/// Extends one sequence: v must be a T-vertex (flat corner in face(flat)). Returns faces added and
/// sets *met / *boundary; appends the steps to *steps when given (no garbage collection, so the
/// handles stay valid). Exposed for adjust_face_count; max_faces 0 = unlimited.
int extend_one_sequence(PolyMesh& cage, CageGeometry& geo, const TVertex& t, const TExtendOptions& options,
                        int max_faces, bool* met, bool* boundary, std::vector<SequenceStep>* steps = nullptr);

// ---------------------------------------------------------------------------------------------
// Removal of short / crowded sequences (§3.4.2, second half)

struct TRemoveOptions {
  CornerOptions corners;
  /// Sequences with fewer edges than this are removed.
  int min_sequence_edges = 2;
  /// A sequence is removed when its mean distance to the nearest parallel sequence (measured along
  /// the crossing edges) is below close_fraction × the median edge length of the cage.
  double close_fraction = 0.35;
  /// Only sequences whose both ends are T-vertices (or one end on a flat boundary vertex) are removable.
  bool allow_boundary_end = true;
};

struct TRemoveStats {
  int sequences_found = 0;
  int removed_short = 0;
  int removed_close = 0;
  int faces_removed = 0;
  int t_vertices_before = 0, t_vertices_after = 0;
};

/// One edge sequence: halfedges from the start T-vertex along the sequence.
struct EdgeSequence {
  std::vector<HalfedgeHandle> halfedges;
  bool end_is_t = false;         // last vertex is a T-vertex whose stem is the last edge
  bool end_is_boundary = false;  // last vertex is a boundary vertex of valence 3 with a flat angle
};

/// Walks the sequence starting at T-vertex t (stem first).
EdgeSequence trace_sequence(const CageGeometry& geo, const TVertex& t, const CornerOptions& options);

/// Removes removable sequences that are too short or too close to their neighbours; the vertices
/// left with valence 2 are dissolved. Feature edges and feature vertices are never touched.
TRemoveStats remove_short_sequences(PolyMesh& cage, const SurfaceIndex& M, const TRemoveOptions& options = {});

/// Removes the edges of `seq` and dissolves the vertices left with valence 2 (interior vertices; the
/// start when dissolve_start; the end when seq.end_is_t or seq.end_is_boundary). Returns the number of
/// faces removed (0 when the removal is not valid). Does not garbage-collect.
int remove_sequence(PolyMesh& cage, CageGeometry& geo, const EdgeSequence& seq, bool dissolve_start,
                    const CornerOptions& options = {});

/// At w = to_vertex(h), an interior valence-4 vertex, are the two edges crossing the line
/// (h, straight continuation) collinear within the flat tolerance (3D angle)?
bool crossing_is_straight(const PolyMesh& cage, HalfedgeHandle h, const CornerOptions& options);

/// Dissolves interior, non-feature vertices of valence 2 with a flat corner whose two faces keep >= 3
/// vertices (the vertex is collapsed into one neighbour). Returns the number dissolved. No garbage
/// collection. Valence-2 vertices have no defined limit normal in Catmull-Clark (docs/stack.md).
int dissolve_valence2_vertices(PolyMesh& cage, const CageGeometry& geo, const CornerOptions& options);

}  // namespace qc
