// The corner geometry every post-processing phase shares (paper §3.4.1: inner angles measured in
// the tangent plane defined by the local normal) and the cage edits they have in common.
//
// Terms used throughout remesh/post/:
// - corner: a (face, vertex) pair, addressed by the halfedge h of the face with to_vertex(h) = vertex.
//   Its inner angle lies in [0, 2π): the counter-clockwise angle, seen from the local normal, from
//   the next edge to the previous edge of the face.
// - kinds (CornerOptions): quasi-perpendicular |θ-90°| <= perpendicular_tolerance_deg; flat
//   |θ-180°| <= flat_tolerance_deg (a T-vertex corner, never penalised, §3.4.1); non-convex
//   θ > 180° + flat_tolerance_deg; other: everything else.
// - geometric corners of a face: its non-flat corners. A "regular quad" face has exactly four
//   geometric corners, all quasi-perpendicular; its flat vertices lie on its four sides.
//
// Features: an edge is a feature when the cage carries the named property prop::kFeatureEdge
// (EPropHandleT<bool>) set to true, or prop::kCreaseSharpness (EPropHandleT<double>) > 0, or when
// it is a boundary edge. No operator removes a feature edge or moves a vertex off its feature.
#pragma once

#include "core/geometry.h"
#include "core/mesh_types.h"
#include "core/surface_index.h"

#include <limits>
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
/// Normals are cached per vertex; call invalidate() after moving vertices. A normal computed again
/// for a vertex that has not moved (nor been projected elsewhere) since reuses the closest point
/// on M it was found from: the walk from there would return it unchanged.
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
  // Per vertex: the last closest point a normal was computed from (face -1: none), see
  // surface_normal.
  struct Found {
    int face = -1;
    Vec3d point{0, 0, 0};
    Vec3d normal{0, 0, 0};
  };
  mutable std::vector<Found> found_;
  ClosestPoint closest_near(const Vec3d& p, VertexHandle v) const;
  Vec3d surface_normal(VertexHandle v) const;
};

/// A straight corner as `quadcage stats` counts it (core/metrics.h): inner angle (radians) more
/// than kStraightCornerDeg, i.e. within 180° − kStraightCornerDeg of 180°.
bool is_straight_corner(double angle_rad);
/// The corner of a T-vertex as `stats` counts it: an interior vertex of valence 3 (`valence`: its
/// valence in the mesh being judged, which may be one after a planned edit) with a straight corner.
bool is_t_vertex_corner(bool on_boundary, int valence, double angle_rad);
/// The irregularity `quadcage stats` counts at an interior vertex of this valence: |valence − 4|,
/// 0 for a T-vertex (valence 3 with a straight corner).
int irregularity_of(int valence, bool has_straight_corner);
/// irregularity_of at v as it stands; 0 on the boundary and at an isolated vertex.
int irregularity_cost(const PolyMesh& m, const CageGeometry& geo, VertexHandle v);
/// A vertex whose valence no connectivity edit may change: on the boundary, a feature corner
/// (prop::kFeatureVertex 2) or a junction of more than two feature edges.
bool valence_is_fixed(const PolyMesh& m, const CageGeometry& geo, VertexHandle v);
/// Corners of f that are not T-vertex corners, with each vertex's valence from valence_of(v): the
/// faces of four are the geometric quads `stats` counts (others are defects).
template <class ValenceOf>
int geometric_corner_count(const PolyMesh& m, const CageGeometry& geo, FaceHandle f, const ValenceOf& valence_of) {
  int g = 0;
  for (auto h : m.fh_range(f)) {
    const VertexHandle v = m.to_vertex_handle(h);
    g += is_t_vertex_corner(m.is_boundary(v), valence_of(v), geo.corner_angle(h)) ? 0 : 1;
  }
  return g;
}

/// Is f a defect as `quadcage stats` counts faces: a triangle, or five or more listed corners of
/// which not exactly four are geometric (valence_of as for geometric_corner_count)? A face of four
/// listed corners is a quad whatever its corners.
template <class ValenceOf>
bool is_geometric_defect(const PolyMesh& m, const CageGeometry& geo, FaceHandle f, const ValenceOf& valence_of) {
  const int n = static_cast<int>(m.valence(f));
  return n == 3 || (n > 4 && geometric_corner_count(m, geo, f, valence_of) != 4);
}

/// The faces among `faces` that are defects (is_geometric_defect with the valences as they stand).
int count_geometric_defects(const PolyMesh& m, const CageGeometry& geo, const std::vector<FaceHandle>& faces);
/// The faces incident to any of `vertices`, each once, in the order first met.
std::vector<FaceHandle> faces_of_vertices(const PolyMesh& m, const std::vector<VertexHandle>& vertices);

/// The geometric corners (halfedges with non-flat corners, in face order) of face f.
std::vector<HalfedgeHandle> geometric_corners(const CageGeometry& geo, FaceHandle f, const CornerOptions& options);
/// True when f has exactly four geometric corners, all quasi-perpendicular.
bool is_regular_quad_face(const CageGeometry& geo, FaceHandle f, const CornerOptions& options);
/// True when f has exactly four geometric (non-flat) corners and no reflex corner.
bool is_convex_quad_face(const CageGeometry& geo, FaceHandle f, const CornerOptions& options);

// ---------------------------------------------------------------------------------------------
// Cage edits shared by the phases

/// A vertex created by a phase: prop::kFeatureVertex = feature_kind (0 interior, 1 on a feature
/// curve), no input index (prop::kInputIndex = -1), no corner sharpness, not a T-vertex (each
/// property only when the cage carries it).
void set_new_vertex_props(PolyMesh& m, VertexHandle v, int feature_kind);
/// An edge created by a phase: not a feature, no crease sharpness (when the cage carries them).
void set_new_edge_props(PolyMesh& m, EdgeHandle e);
/// Halfedge of face f starting at vertex v (invalid if v is not on f).
HalfedgeHandle outgoing_in_face(const PolyMesh& m, FaceHandle f, VertexHandle v);

/// True when a vertex appears twice in the loop (the polygon would not be simple).
bool has_repeated_vertex(const std::vector<VertexHandle>& loop);

/// The corners of the polygon left when the interior edge of halfedge h (inside face f) is
/// removed (face_loop.h's walk across that one edge): f's corners from to(h) round to from(h),
/// then the opposite face's corners after from(h) up to to(h). Empty when the two faces share more
/// than the edge's two vertices (the merged face would not be simple).
std::vector<VertexHandle> merged_pair_corners(const PolyMesh& m, HalfedgeHandle h);

/// Replaces the faces `region` by `new_faces` (vertex loops over existing vertices); edges that
/// keep their vertex pair keep prop::kFeatureEdge / prop::kCreaseSharpness, new edges get none.
/// False, with the mesh as before, when OpenMesh refuses a new face (non-manifold).
bool replace_faces(PolyMesh& m, const std::vector<FaceHandle>& region,
                   const std::vector<std::vector<VertexHandle>>& new_faces);

/// Largest distance to M over the sample points of the polygon p (in order): its vertex centroid,
/// its edge midpoints and the centroids of its fan triangles from p[0]. When that estimate exceeds
/// `dense_above`, each fan triangle is also sampled on a barycentric grid of step 1/8 (42 points
/// per triangle): on a curved n-gon the largest distance is often off the centroids.
/// `start`: a face of M near the polygon (or invalid) for the first sample's query. The samples
/// are taken in this order; once their largest distance reaches `stop_at` it is returned (a
/// value >= stop_at then, not the full maximum).
double fan_distance(const std::vector<Vec3d>& p, const SurfaceIndex& M, double dense_above, FaceHandle start,
                    double stop_at = std::numeric_limits<double>::infinity());

}  // namespace qc
