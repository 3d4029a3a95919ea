// qc::SurfaceIndex: a BVH over the triangles of the input mesh M with exact closest-point queries.
// Used by metrics (Hausdorff), isotropic remeshing and alignment (back-projection, §3.3),
// relaxation (§3.4.2). Queries are thread-safe (const) and allocation-free.
#pragma once

#include "remesh/mesh_types.h"

#include <array>
#include <limits>
#include <vector>

namespace qc {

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

class SurfaceIndex {
 public:
  /// Builds the BVH (SAH-binned, leaves of <= 4 triangles). The mesh must outlive the index and
  /// its geometry must not change (rebuild after edits).
  explicit SurfaceIndex(const TriMesh& mesh);

  /// Exact closest point on M to p. Returns distance = inf only when M has no faces.
  ClosestPoint closest(const Vec3d& p) const;
  /// Closest point within max_distance (faster when a bound is known); distance = inf if none.
  ClosestPoint closest_within(const Vec3d& p, double max_distance) const;

  /// Position and (interpolated vertex) unit normal at a location.
  Vec3d point_at(const SurfaceLocation& loc) const;
  Vec3d normal_at(const SurfaceLocation& loc) const;

  const TriMesh& mesh() const { return *mesh_; }
  /// Corner positions of face f in fv order (cached).
  const std::array<Vec3d, 3>& triangle(FaceHandle f) const { return tris_[f.idx()]; }

 private:
  struct Node {
    Vec3d lo, hi;
    int left_or_first = 0;  // internal: index of left child; leaf: first primitive
    int count = 0;          // 0 for internal nodes
  };
  const TriMesh* mesh_;
  std::vector<std::array<Vec3d, 3>> tris_;
  std::vector<int> prims_;
  std::vector<Node> nodes_;
  std::vector<Vec3d> vnormals_;
  void build();
};

/// Closest point on triangle (a,b,c) to p; returns the point and its barycentric coordinates.
Vec3d closest_point_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, Vec3d* bary);

}  // namespace qc
