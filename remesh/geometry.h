// Small geometric helpers shared by several stages (header-only).
#pragma once

#include "remesh/fast_atan2.h"
#include "remesh/mesh_types.h"

#include <cmath>
#include <vector>

namespace qc {

/// Corner angle (radians, in [0, 2π)) at `at` between the directions to `next` and `prev`,
/// measured counter-clockwise around the unit normal n after projecting both onto its plane
/// (the inner angle of a polygon corner in the tangent plane, paper §3.4.1).
inline double corner_angle_in_plane(const Vec3d& prev, const Vec3d& at, const Vec3d& next, const Vec3d& n) {
  Vec3d a = prev - at, b = next - at;
  a -= OpenMesh::dot(a, n) * n;
  b -= OpenMesh::dot(b, n) * n;
  double ang = fast_atan2(OpenMesh::dot(n, OpenMesh::cross(b, a)), OpenMesh::dot(b, a));
  if (ang < 0) ang += 2 * 3.14159265358979323846;
  return ang;
}

/// A cage face's corners in the order the writers list them (to_raw_mesh): from the from-vertex
/// of its halfedge handle. Fan-triangulating readers (`quadcage stats`, most importers) fan from
/// the first of them.
inline std::vector<Vec3d> face_polygon(const PolyMesh& cage, FaceHandle f) {
  std::vector<Vec3d> p;
  for (auto h : cage.fh_range(f)) p.push_back(cage.point(cage.from_vertex_handle(h)));
  return p;
}

/// Newell normal of a closed polygon (its vector area times 2; zero when degenerate).
inline Vec3d newell_normal(const std::vector<Vec3d>& p) {
  Vec3d n(0, 0, 0);
  for (std::size_t i = 0; i < p.size(); ++i) n += OpenMesh::cross(p[i], p[(i + 1) % p.size()]);
  return n;
}

/// The fewest edges a cage vertex may keep when an edge of it is removed: 3 inside, 2 on the
/// boundary (sliver removal, fold repair).
inline int min_valence(const PolyMesh& m, VertexHandle v) { return m.is_boundary(v) ? 2 : 3; }

}  // namespace qc
