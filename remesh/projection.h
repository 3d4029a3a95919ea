// Projection of the working mesh M' onto the input mesh M (paper §3.2, §3.3: "we project the
// vertices of M' back to the nearest point of M after every iteration").
//
// The M' contract (used by isotropic_remesh and the alignment stage):
//   - M' is a qc::TriMesh whose vertices carry a SurfaceLocation on M (prop::kSurfaceLocation), so
//     the cross field can be evaluated there; M'.normal(v) is the interpolated normal of M at it.
//   - prop::kFeatureVertex (int, FeatureVertexKind) per vertex of M': 0 free, 1 on an input feature
//     curve or boundary (slides along it), 2 corner (never moves; sits on an input corner).
//   - prop::kFeatureEdge (bool) per edge of M': the edge follows an input feature curve / boundary.
// Use WorkingMeshProps to access these; never re-declare the handles elsewhere.
//
// ReferenceSurface bundles what projection needs about M: the BVH (SurfaceIndex), the detected
// features (remesh/features.h) and a BVH over the feature segments, so that curve vertices of M'
// are projected onto the nearest input feature polyline and free vertices onto the surface. The
// features are cleaned at the output's scale first (ReferenceOptions, in this order): short and
// zigzag curves, small networks, creases closer than a spacing to a stronger one, and corners
// closer than a spacing along a curve (the two spacings also by the machined-part rule).
#pragma once

#include "remesh/features.h"
#include "core/mesh_types.h"
#include "core/surface_index.h"

#include <array>
#include <limits>
#include <memory>
#include <vector>

namespace qc {

/// Handles of the persistent M' properties (see the contract above).
struct WorkingMeshProps {
  OpenMesh::VPropHandleT<SurfaceLocation> location;  // prop::kSurfaceLocation
  OpenMesh::VPropHandleT<int> feature_vertex;        // prop::kFeatureVertex (FeatureVertexKind)
  OpenMesh::EPropHandleT<bool> feature_edge;         // prop::kFeatureEdge

  /// Looks the three properties up by name, adding those that are missing (new values: invalid
  /// location, kNotFeature, false).
  static WorkingMeshProps get_or_add(TriMesh& mesh);
  /// Looks them up; throws std::logic_error when one is missing (mesh is not a working mesh).
  static WorkingMeshProps get(const TriMesh& mesh);
  /// True when the mesh carries all three properties.
  static bool present(const TriMesh& mesh);

  FeatureVertexKind kind(const TriMesh& m, VertexHandle v) const {
    return static_cast<FeatureVertexKind>(m.property(feature_vertex, v));
  }
  bool is_feature(const TriMesh& m, EdgeHandle e) const { return m.property(feature_edge, e); }
  const SurfaceLocation& loc(const TriMesh& m, VertexHandle v) const { return m.property(location, v); }
};

/// Closest point on a set of segments (the feature edges of M): a small median-split AABB tree.
class SegmentIndex {
 public:
  struct Hit {
    int segment = -1;  // index into the segments given to the constructor
    double t = 0.0;    // parameter on the segment, point = a + t (b - a)
    Vec3d point{0, 0, 0};
    double distance = std::numeric_limits<double>::infinity();
  };
  SegmentIndex() = default;
  explicit SegmentIndex(std::vector<std::array<Vec3d, 2>> segments);
  bool empty() const { return segs_.empty(); }
  size_t size() const { return segs_.size(); }
  /// Exact closest point; distance = inf when empty.
  Hit closest(const Vec3d& p) const;

 private:
  struct Node {
    Vec3d lo, hi;
    int left = -1, right = -1;   // children (internal nodes)
    int first = 0, count = 0;    // primitives (leaf when count > 0)
  };
  std::vector<std::array<Vec3d, 2>> segs_;
  std::vector<int> prims_;
  std::vector<Node> nodes_;
  int build(int first, int count);
};

struct ReferenceOptions {
  FeatureOptions features;  // feature detection on M (dihedral angle threshold, boundaries)
  /// A curve vertex of M (two feature edges) where its feature curve turns by more than this angle
  /// (degrees between the two edge directions) is made a corner, so that the corner of e.g. a
  /// square hole is kept exactly instead of being cut by sliding vertices. 180 = never.
  double curve_corner_angle_deg = 20.0;
  /// When > 0 (length units), a turn makes a corner only if the curve also turns by more than
  /// curve_corner_angle_deg between the points this far along it on both sides, so that the
  /// zigzags of noisy curves do not pin vertices; nor does a turn closer than this to a curve end
  /// or junction. The remesher uses half its target edge length.
  double corner_scale_length = 0.0;
  /// Feature curves (chains of feature edges between corners, or closed loops) that contain no
  /// boundary edge and are shorter than this (length units) are ignored: on scanned meshes the
  /// dihedral-angle test marks short noisy chains that would pin M' vertices. 0 = keep all.
  double min_curve_length = 0.0;
  /// When > 0 (degrees), feature curves without a boundary edge whose mean turn exceeds this are
  /// ignored too: creases are smooth curves, noise chains zigzag (the cross field's own rule,
  /// CrossFieldOptions::max_feature_chain_turn_deg). The turn is measured between points
  /// curve_turn_spacing_length apart along the curve (length units; 0 = at its vertices), so that
  /// the few far-apart turns of a coarse model's creases average out at the output's scale while
  /// a noisy zigzag does not. The remesher sets both on noisy inputs only (build_reference,
  /// isotropic_remesh.h: 25° at one target edge).
  double max_curve_turn_deg = 0.0;
  double curve_turn_spacing_length = 0.0;
  /// When > 0 (length units), connected sets of feature edges (joined at any vertex, junctions
  /// included) without a boundary edge whose total length is below this are ignored: noise at
  /// the output's scale leaves isolated short creases on smooth scans, while a real crease runs
  /// on or joins a network. Applied after the curve rules above. The remesher sets it on noisy
  /// inputs only (build_reference, isotropic_remesh.h).
  double min_network_length = 0.0;
  /// When both are > 0: the networks without a boundary edge shorter than short_network_length
  /// (length units) are also ignored, shortest first, while all networks together have more than
  /// max_network_ends ends and junctions (vertices with one or three and more feature edges).
  /// Each end pins a cage vertex and leaves an odd face or an irregular vertex beside it, so a
  /// coarse cage affords only a few; a fine one keeps them all. Applied after min_network_length.
  /// The remesher sets both on organic inputs (build_reference, isotropic_remesh.h).
  double short_network_length = 0.0;
  int max_network_ends = 0;
  /// When > 0 (length units), creases closer together than this are one crease at the output's
  /// scale: an interior feature edge with a parallel feature edge of another, stronger curve
  /// (mean dihedral, then length) within this distance, on the same side of the part (edge
  /// normals less than ~107° apart), is dropped (a chamfer, a fillet's rim, the teeth of a
  /// CAD tessellation's fans: a cage edge h long cannot stand on both), where the curve runs
  /// beside the stronger one for max(2 × this, min_curve_length) or more (where two curves only
  /// touch, at a junction or a passing bend, both stay). Fragments left shorter than
  /// min_curve_length go too. Applied after the curve and network rules; the remesher sets
  /// IsotropicOptions::min_crease_spacing_rel_edge target edges.
  double min_crease_spacing_length = 0.0;
  /// When > 0 (length units), a turn of a curve is a corner only if no sharper turn lies within
  /// this distance along the curve (before the next junction or end): a small hole's rim or a
  /// fillet's end turns past curve_corner_angle_deg at every vertex at corner_scale_length, and
  /// a cage edge about h long cannot stand on corners closer than that. IsotropicOptions::
  /// min_corner_spacing_rel_edge target edges (off by default; docs/field.md).
  double min_corner_spacing_length = 0.0;
  /// When > 0 (length units: the cage's edge h): if M reads as a machined part at this scale
  /// (after the curve and network rules its creases would take at least 3% of the edges of a
  /// quad cage of edge h, and dihedrals above 60° hold at least half of their length), each of
  /// the two spacings above flagged by crease_spacing_if_part / corner_spacing_if_part and still 0
  /// is set to half of it. The remesher sets it where the spacings are left to the input
  /// (IsotropicOptions::min_crease_spacing_rel_edge, min_corner_spacing_rel_edge < 0).
  double part_edge_length = 0.0;
  bool crease_spacing_if_part = false;
  bool corner_spacing_if_part = false;
  /// When > 0 (length units), the flipped-face test against M (orientation_against,
  /// surface_index.h) compares with M's vertex normals smoothed over about this radius instead of
  /// its triangle normals, and a face counts as flipped below orientation_min_cosine: on a noisy
  /// M the triangle normals scatter by tens of degrees, so a cage face standing across the
  /// surface reads as unflipped. The remesher sets one target edge and 0.4 on noisy inputs only
  /// (build_reference, isotropic_remesh.h).
  double orientation_smoothing_length = 0.0;
  double orientation_min_cosine = 0.0;
};

/// What projection needs to know about the input M. M must outlive this object and stay unchanged.
class ReferenceSurface {
 public:
  /// Detects features (options.features) and builds the indices.
  explicit ReferenceSurface(const TriMesh& input, const ReferenceOptions& options = {});
  /// Uses the given features (per edge/vertex index of `input`); short curves are still dropped
  /// and sharp curve turns become corners per `options`.
  ReferenceSurface(const TriMesh& input, Features features, const ReferenceOptions& options = {});
  /// The surface of the same M with features detected anew for `options`, on the BVH of `from`
  /// (consumed; its orientation normals, if any, are kept): M's index is not built again.
  ReferenceSurface(std::unique_ptr<ReferenceSurface> from, const ReferenceOptions& options);
  ReferenceSurface(const ReferenceSurface&) = delete;
  ReferenceSurface& operator=(const ReferenceSurface&) = delete;

  const TriMesh& mesh() const { return *mesh_; }
  const SurfaceIndex& surface() const { return *index_; }
  const Features& features() const { return features_; }
  /// Feature edges dropped by ReferenceOptions::min_crease_spacing_length (before the fragments).
  int num_thinned_creases() const { return num_thinned_; }
  /// Whether M read as a machined part (ReferenceOptions::part_spacing_length).
  bool reads_as_part() const { return reads_as_part_; }
  const SegmentIndex& feature_segments() const { return segments_; }
  /// Bounding-box diagonal of M (length unit of relative tolerances).
  double diagonal() const { return diagonal_; }
  /// Total area of M.
  double area() const { return area_; }

  /// Closest point on the surface M.
  ClosestPoint closest_on_surface(const Vec3d& p) const;
  /// Same, with a known upper bound on the distance (faster); falls back to the exact query.
  ClosestPoint closest_on_surface(const Vec3d& p, double upper_bound) const;
  /// Same answer as closest_on_surface(p), faster when `hint` (e.g. the face of the SurfaceLocation
  /// of a vertex that moved a short way to p) is near p; an invalid hint is ignored.
  ClosestPoint closest_on_surface_from(const Vec3d& p, FaceHandle hint) const { return index_->closest_from(p, hint); }
  /// Closest point on the input feature curves (feature and boundary edges); when M has no feature
  /// edges, the closest point on the surface.
  ClosestPoint closest_on_features(const Vec3d& p) const;
  /// Location of vertex v of M (bary = 1 at v in an incident face).
  SurfaceLocation vertex_location(VertexHandle v) const;
  Vec3d point_at(const SurfaceLocation& loc) const { return index_->point_at(loc); }
  Vec3d normal_at(const SurfaceLocation& loc) const { return index_->normal_at(loc); }

 private:
  void init(const ReferenceOptions& options);
  void drop_short_curves(double min_length, double max_turn_deg, double turn_spacing);
  void drop_small_networks(double min_length);
  void drop_short_networks_over_budget(double max_length, int max_ends);
  void drop_networks(const std::vector<int>& root, const std::vector<char>& drop);
  void thin_close_creases(double spacing, double min_curve_length);
  void keep_sharpest_turns(std::vector<int>& turns, const std::vector<double>& turn_cos, double spacing) const;
  void recount_feature_vertices();
  const TriMesh* mesh_;
  Features features_;
  int num_thinned_ = 0;
  bool reads_as_part_ = false;
  bool is_part(double h) const;
  std::unique_ptr<SurfaceIndex> index_;
  SegmentIndex segments_;
  std::vector<EdgeHandle> segment_edge_;  // input edge of each segment
  double diagonal_ = 0.0, area_ = 0.0;
};

/// A fresh working mesh M' = a copy of M's connectivity and geometry with the M' properties set:
/// every vertex located exactly on its input vertex, feature kinds and feature edges copied from
/// ref.features(), normals from M (interpolated normal at the location).
TriMesh make_working_mesh(const ReferenceSurface& ref);

struct ProjectionOptions {
  /// Curve vertices (kind 1) are projected onto the nearest input feature polyline (true) or onto
  /// the surface like free vertices (false). Corners never move.
  bool slide_on_features = true;
};

struct ProjectionStats {
  int vertices = 0;          // vertices of M' visited
  int on_surface = 0;        // projected onto the surface
  int on_features = 0;       // projected onto a feature curve
  int fixed = 0;             // corners (unchanged)
  double max_distance = 0;   // largest displacement by the projection (length units)
  double mean_distance = 0;
};

/// Where a point p would go for a vertex of the given kind (corner: caller keeps it fixed).
ClosestPoint project_point(const ReferenceSurface& ref, const Vec3d& p, FeatureVertexKind kind,
                           const ProjectionOptions& options = {});
/// Projects one vertex of M': moves it, stores its SurfaceLocation and sets M'.normal(v) to the
/// normal of M there. Corners keep position and location (only the normal is refreshed).
/// Returns the displacement.
double project_vertex(TriMesh& mprime, const WorkingMeshProps& props, VertexHandle v,
                      const ReferenceSurface& ref, const ProjectionOptions& options = {});
/// Projects every (non-deleted) vertex of M' (§3.3 back-projection after every iteration).
ProjectionStats project_to_surface(TriMesh& mprime, const ReferenceSurface& ref,
                                   const ProjectionOptions& options = {});

}  // namespace qc
