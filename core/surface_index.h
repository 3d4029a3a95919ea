// qc::SurfaceIndex: a BVH over the triangles of the input mesh M with exact closest-point queries.
// Used by metrics (Hausdorff), isotropic remeshing and alignment (back-projection, §3.3),
// relaxation (§3.4.2). Queries are thread-safe (const) and allocation-free. closest_local adds a
// walk over M's triangles (core/local_projector.h) for points a short move from a known one.
//
// Build: binned SAH (16 bins on triangle centroids, all three axes tried), leaves of <= 4
// triangles, O(n log n); deep degenerate splits fall back to an object-median split so the tree
// depth stays bounded (the query stack is a fixed array). Deleted faces are skipped.
// Query: depth-first, nearer child first, pruned by squared point-box distance; the result is the
// exact closest point (closest_point_on_triangle below), ties broken deterministically by
// traversal order.
// Vertex normals (for normal_at) are computed once at build time from the geometry (M's own
// normal properties are not read), angle-weighted by default (Thürmer & Wüthrich 1998).
#pragma once

#include "core/mesh_types.h"

#include <array>
#include <atomic>
#include <limits>
#include <mutex>
#include <vector>

namespace qc {

class LocalProjector;

/// A point on M: a triangle and barycentric coordinates (b0,b1,b2) w.r.t. the triangle's vertices
/// in OpenMesh's face-vertex circulation order (fv_begin order), b0+b1+b2 = 1.
struct SurfaceLocation {
  FaceHandle face;
  Vec3d bary{1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};
};

struct ClosestPoint {
  SurfaceLocation location;
  Vec3d point{0, 0, 0};
  double distance = std::numeric_limits<double>::infinity();
};

/// How per-vertex normals (used by normal_at) are accumulated from the incident triangles.
enum class VertexNormalWeighting {
  Angle,  // unit face normal times the corner angle at the vertex (default; mesh-density independent)
  Area,   // unit face normal times the triangle area
};

struct SurfaceIndexOptions {
  VertexNormalWeighting normal_weighting = VertexNormalWeighting::Angle;
};

class SurfaceIndex {
 public:
  /// Builds the BVH (SAH-binned, leaves of <= 4 triangles). The mesh must outlive the index and
  /// its geometry must not change (rebuild after edits). A mesh without faces gives an empty index.
  explicit SurfaceIndex(const TriMesh& mesh);
  SurfaceIndex(const TriMesh& mesh, const SurfaceIndexOptions& options);

  /// Exact closest point on M to p. Returns distance = inf only when M has no faces.
  ClosestPoint closest(const Vec3d& p) const;
  /// Closest point within max_distance (faster when a bound is known); distance = inf if none.
  /// A point at exactly max_distance counts as within.
  ClosestPoint closest_within(const Vec3d& p, double max_distance) const;
  /// Same answer as closest(p), found faster when triangle `hint` is near p (e.g. the face of a
  /// vertex that moved a short way): its distance prunes the descent from the start. An invalid
  /// or deleted hint is ignored.
  ClosestPoint closest_from(const Vec3d& p, FaceHandle hint) const;
  /// Closest point within max_distance on the triangles of M whose normal has a positive dot
  /// product with `facing` (the sheet of a thin part that faces that way); distance = inf if none.
  ClosestPoint closest_facing(const Vec3d& p, const Vec3d& facing, double max_distance) const;
  /// Closest point by a walk over M from triangle `start` (core/local_projector.h), for p a
  /// short move away from a known point of M in or near `start`; closest_from(p, start) when the
  /// walk gives up or `start` is invalid. The answer is closest(p)'s unless another part of M,
  /// not reachable by descent from `start`, is nearer (a sheet of M nearer to p than the walk's
  /// surface): then it is the local closest point on the walk's side.
  ClosestPoint closest_local(const Vec3d& p, FaceHandle start) const;
  /// The walk behind closest_local, built on first use (thread-safe).
  const LocalProjector& local_projector() const;
  /// True when some triangle of M lies within max_distance of p (inclusive). Stops at the first
  /// such triangle (nearer child first), so it is much cheaper than closest_within for the
  /// fidelity tests of remesh/local_updates.h, and stays cheap on inputs whose triangle boxes
  /// overlap heavily (fans of slivers), where an exact closest-point query visits most leaves.
  bool within(const Vec3d& p, double max_distance) const;
  /// Same answer as within(p, max_distance), searched bottom-up from the leaf of triangle `hint`
  /// (its leaf, then the sibling subtree of each ancestor): much cheaper when p is near the hint,
  /// as for the points of a triangle of M' whose corners lie on M. An invalid hint: within().
  bool within_from(const Vec3d& p, double max_distance, FaceHandle hint) const;

  /// Position and (interpolated vertex) unit normal at a location. normal_at falls back to the
  /// face normal when the interpolated vertex normal vanishes, and returns (0,0,0) only when the
  /// triangle itself is degenerate and its vertex normals vanish as well.
  Vec3d point_at(const SurfaceLocation& loc) const;
  Vec3d normal_at(const SurfaceLocation& loc) const;
  /// Unit normal of face f from its cached corners ((0,0,0) for a degenerate triangle).
  Vec3d face_normal(FaceHandle f) const;
  /// Unit vertex normal computed at build time ((0,0,0) for isolated / only-degenerate vertices).
  const Vec3d& vertex_normal(VertexHandle v) const { return vnormals_[v.idx()]; }
  /// Normals that orientation_against compares with, per vertex of M (unit; interpolated
  /// barycentrically at the closest point), and the cosine below which a polygon counts as
  /// flipped against them: e.g. vertex normals smoothed at the output's scale on a noisy M, whose
  /// triangle normals scatter. Empty (the default): M's triangle normals and cosine 0.
  void set_orientation_normals(std::vector<Vec3d> normals, double min_cosine) {
    onormals_ = std::move(normals);
    omin_cos_ = onormals_.empty() ? 0.0 : min_cosine;
  }
  const std::vector<Vec3d>& orientation_normals() const { return onormals_; }
  double orientation_min_cosine() const { return omin_cos_; }

  const TriMesh& mesh() const { return *mesh_; }
  /// Corner positions of face f in fv order (M's points; zeros for a deleted face).
  std::array<Vec3d, 3> triangle(FaceHandle f) const {
    const size_t i = static_cast<size_t>(f.idx());
    if (!(i < face_pos_.size() && face_pos_[i] >= 0)) return kNoTriangle;
    const std::array<int, 3>& v = leaf_fv_[static_cast<size_t>(face_pos_[i])];
    const Vec3d* P = mesh_->points();
    return {P[v[0]], P[v[1]], P[v[2]]};
  }
  /// Position of face f in the BVH's leaf order (-1 for a deleted or unknown face): faces close in
  /// this order are close in space and in memory, so queries issued in this order hit the cache.
  int spatial_key(FaceHandle f) const {
    return f.is_valid() && f.idx() < static_cast<int>(face_pos_.size()) ? face_pos_[f.idx()] : -1;
  }
  /// Number of indexed (non-deleted) triangles.
  int num_triangles() const { return static_cast<int>(prims_.size()); }
  /// Number of BVH nodes and the maximal depth (root = 0), for reports and benchmarks.
  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  int depth() const { return depth_; }
  /// Bounding box of M's triangles (lo > hi when empty).
  Vec3d bbox_min() const;
  Vec3d bbox_max() const;

 private:
  struct alignas(32) Node {
    float lo[3], hi[3];     // bounds rounded outward to float (conservative; 32-byte nodes)
    int left_or_first = 0;  // internal: index of left child (right = left + 1); leaf: first primitive
    int count = 0;          // 0 for internal nodes
  };
  static constexpr int kMaxDepth = 96;  // depth bound enforced by the build (query stack size)
  const TriMesh* mesh_;
  SurfaceIndexOptions options_;
  static const std::array<Vec3d, 3> kNoTriangle;  // triangle() of a deleted face: zeros
  std::vector<int> prims_;
  // Vertex indices (fv order) of the triangles in prims_ order, contiguous per leaf; face f's are
  // at face_pos_[f]. The corners are read from M's points (a copy of them in leaf order would take
  // 72 bytes per triangle).
  std::vector<std::array<int, 3>> leaf_fv_;
  std::vector<Node> nodes_;
  std::vector<int> parent_;     // parent of each node (-1 for the root)
  std::vector<int> face_leaf_;  // leaf node of each face (-1 for deleted faces)
  std::vector<int> face_pos_;   // index of each face in prims_ / leaf_fv_ (-1 for deleted faces)
  std::vector<Vec3d> vnormals_;
  std::vector<Vec3d> onormals_;  // set_orientation_normals (empty: triangle normals)
  double omin_cos_ = 0.0;
  int depth_ = 0;
  Vec3d bbox_lo_, bbox_hi_;
  // The walk of closest_local, built on first use; a copy (or an assigned index) starts without
  // one, since a walk refers to the index it was built from.
  struct LocalCache {
    LocalCache() = default;
    LocalCache(const LocalCache&) {}
    LocalCache& operator=(const LocalCache&);
    ~LocalCache();
    std::atomic<LocalProjector*> walk{nullptr};
    std::mutex mutex;
  };
  mutable LocalCache local_;
  void build();
  ClosestPoint query(const Vec3d& p, double max_d2, int hint_face) const;
  bool any_within(const Vec3d& p, double max_d2) const;
  template <class Visit>
  bool descend(const Vec3d& p, const double& bound_d2, Visit&& visit, int start) const;
};

/// Closest point on triangle (a,b,c) to p; returns the point and its barycentric coordinates
/// (w.r.t. a,b,c; nonnegative, summing to 1). Exact up to rounding (Ericson, Real-Time Collision
/// Detection §5.1.5); degenerate triangles (collinear or coincident corners) are handled as the
/// union of their three edges. bary may be null.
Vec3d closest_point_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, Vec3d* bary);

/// Orientation of a polygon (its corners in order, no repeats) against M: the flipped-face test of
/// `quadcage stats` (metrics.h) and of the post-processing phases that must not add what it
/// counts. The polygon's Newell normal is compared with the normal of M's triangle closest to its
/// vertex centroid (or, when M has orientation normals, those interpolated at that point).
/// Returns +1 when they disagree (flipped), 0 when they agree, -1 when the test does not apply
/// (fewer than 3 corners, a zero normal on either side, or M empty). hint: a face
/// of M near the polygon (e.g. a corner's location); it speeds the exact closest-point query up
/// (closest_from), the answer does not depend on it.
int flipped_against(const SurfaceIndex& M, const std::vector<Vec3d>& polygon, FaceHandle hint = FaceHandle());
/// The cosine behind that test: between the polygon's Newell normal and M's normal there, minus
/// M's orientation_min_cosine (0 unless set), NaN when the test does not apply. flipped_against
/// is 1 exactly when it is < 0.
double orientation_against(const SurfaceIndex& M, const std::vector<Vec3d>& polygon, FaceHandle hint = FaceHandle());

}  // namespace qc
