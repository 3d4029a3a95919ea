// qc::LocalProjector: closest point on M by local descent from a nearby known location (Lai,
// Kobbelt & Hu 2010, §3.3 back-projection; also the frames at edge midpoints of §4.2 and the
// cage's back-projection in post-processing).
//
// The alignment projects every vertex (and edge midpoint) of M' onto M each iteration, each a
// fraction of an edge away from a known location, and the post-processing does the same for cage
// vertices; walking over M's triangles from there replaces most BVH queries. From the start
// triangle, while the closest point lies on an edge (vertex) of the current triangle, the
// neighbour across that edge (the triangles around that vertex) are tried, and the walk moves to
// the best one when it is lexicographically closer in (distance, face index), the order of
// SurfaceIndex::query. A foot point is certified only when it is at least 4·d (d = its distance)
// from every edge of its triangle, which excludes a nearer neighbour unless one is folded onto the
// triangle to an inner angle below 30° (a slit rather than a crease); otherwise the triangles
// around the near edges' ends are tried too. The answer is the BVH's whenever the global closest
// point is this local minimum; otherwise (another sheet of M nearer than the walk's surface, which
// for points a fraction of an edge from M needs a gap narrower than that) it is the nearer local
// one. The walk gives up (the caller falls back to the BVH) after 64 moves or at an invalid start.
//
// Build: O(faces of M) adjacency (faces across each edge, faces around each vertex, altitudes).
// Queries are const and thread-safe.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"

#include <array>
#include <vector>

namespace qc {

class LocalProjector {
 public:
  /// index.mesh() is M; the index must outlive the projector.
  explicit LocalProjector(const SurfaceIndex& index);

  /// Closest point to p by descent from face `start` of M; false when the walk gave up (invalid
  /// or deleted start, or 64 moves).
  bool closest(const Vec3d& p, FaceHandle start, ClosestPoint* out) const;

 private:
  static constexpr int kMaxSteps = 64;
  // A triangle g sharing an edge with f at the inner angle θ (θ = π: flat continuation, θ → 0:
  // folded onto f) comes within |p - q| = d of p only if the foot point q on f is within 2d of
  // their common edge (θ >= π/2) or within 2d / sin θ (θ < π/2). A foot point at least
  // kFoldRatio·d from all edges of f is therefore the answer unless a neighbour is folded onto f
  // to an inner angle below asin(2 / kFoldRatio) = 30°, a slit rather than a crease.
  static constexpr double kFoldRatio = 4.0;
  // Foot points within rounding of an edge (p on an edge of M, e.g. the midpoint of two vertices
  // of M) are never certified: the neighbour across may win the (distance, face index) tie.
  static constexpr double kEdgeMargin = 1e-9;
  int near_edges(int f, const Vec3d& bary, double d2) const;
  Vec3d eval(const Vec3d& p, int f, Vec3d* bary) const;
  const SurfaceIndex& index_;
  std::vector<std::array<int, 3>> corner_;       // M's vertex indices of each face, fv order
  std::vector<std::array<int, 3>> across_;       // face across the edge opposite corner i (-1: none)
  std::vector<std::array<double, 3>> altitude_;  // distance of corner i to the opposite edge
  std::vector<char> deleted_;
  std::vector<int> vf_off_, vf_;                 // faces around each vertex of M (CSR)
};

}  // namespace qc
