// Small geometric helpers shared by several stages (header-only): the corner angle of a polygon in
// a tangent plane (paper §3.4.1), the median edge length, a cage face's corner polygon in writer order, Newell normals and
// the fewest edges a cage vertex may keep. Angles in radians, lengths in the mesh's units. The two
// Newell forms (Σ p_i × p_{i+1}, and the per-axis (a_y − b_y)(a_z + b_z) sums of the indexed form)
// agree up to rounding only; callers whose results are compared bit for bit keep their form.
#pragma once

#include "core/constants.h"
#include "core/fast_atan2.h"
#include "core/mesh_types.h"

#include <algorithm>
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
  if (ang < 0) ang += 2 * kPi;
  return ang;
}

/// Mean length of M's edges (a TriMesh or a PolyMesh; deleted ones skipped; 0 for a mesh without
/// edges).
template <class Mesh>
double mean_edge_length(const Mesh& M) {
  double sum = 0;
  int n = 0;
  for (auto e : M.edges())
    if (!M.status(e).deleted()) sum += M.calc_edge_length(e), ++n;
  return n > 0 ? sum / n : 0.0;
}

/// Median length of m's edges (a TriMesh or a PolyMesh; 0 for a mesh without edges): the unit of
/// the post-processing phases' `*_rel_edge` options and of the denoising umbrella's radius.
template <class Mesh>
double median_edge_length(const Mesh& m) {
  std::vector<double> l;
  l.reserve(m.n_edges());
  for (auto e : m.edges()) l.push_back(m.calc_edge_length(e));
  if (l.empty()) return 0;
  std::nth_element(l.begin(), l.begin() + static_cast<long>(l.size() / 2), l.end());
  return l[l.size() / 2];
}

/// A cage face's corners in the order the writers list them (to_raw_mesh): from the from-vertex
/// of its halfedge handle. Fan-triangulating readers (`quadcage stats`, most importers) fan from
/// the first of them.
inline std::vector<Vec3d> face_polygon(const PolyMesh& cage, FaceHandle f) {
  std::vector<Vec3d> p;
  for (auto h : cage.fh_range(f)) p.push_back(cage.point(cage.from_vertex_handle(h)));
  return p;
}

/// The positions of a loop of the cage's vertices, in its order.
inline std::vector<Vec3d> loop_polygon(const PolyMesh& cage, const std::vector<VertexHandle>& loop) {
  std::vector<Vec3d> p;
  p.reserve(loop.size());
  for (VertexHandle v : loop) p.push_back(cage.point(v));
  return p;
}

/// Every vertex's position, indexed by vertex index (deleted vertices included).
inline std::vector<Vec3d> vertex_positions(const PolyMesh& cage) {
  std::vector<Vec3d> p;
  p.reserve(cage.n_vertices());
  for (auto v : cage.all_vertices()) p.push_back(cage.point(v));
  return p;
}

/// Newell normal of a closed polygon (its vector area times 2; zero when degenerate).
inline Vec3d newell_normal(const std::vector<Vec3d>& p) {
  Vec3d n(0, 0, 0);
  for (std::size_t i = 0; i < p.size(); ++i) n += OpenMesh::cross(p[i], p[(i + 1) % p.size()]);
  return n;
}

/// Newell normal of the polygon poly (indices into pts): the vector area times 2, computed as
/// Σ (a_y − b_y)(a_z + b_z), … over its edges (a, b) (the readers', the tessellator's and the
/// renderer's form). Zero when degenerate. Index is any integer type.
template <class Index>
inline Vec3d newell_normal(const std::vector<Vec3d>& pts, const std::vector<Index>& poly) {
  Vec3d n(0, 0, 0);
  const std::size_t m = poly.size();
  for (std::size_t i = 0; i < m; ++i) {
    const Vec3d& a = pts[static_cast<std::size_t>(poly[i])];
    const Vec3d& b = pts[static_cast<std::size_t>(poly[(i + 1) % m])];
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  return n;
}

/// Closest point on segment [a,b] to p; *t_out in [0,1] is its parameter (a + t (b-a)); a
/// degenerate segment gives a (t = 0).
inline Vec3d closest_on_segment(const Vec3d& p, const Vec3d& a, const Vec3d& b, double* t_out) {
  const Vec3d ab = b - a;
  const double l2 = ab.sqrnorm();
  double t = 0.0;
  if (l2 > 0.0) t = std::clamp(OpenMesh::dot(p - a, ab) / l2, 0.0, 1.0);
  *t_out = t;
  return a + ab * t;
}

/// The fewest edges a cage vertex may keep when an edge of it is removed: 3 inside, 2 on the
/// boundary (sliver removal, fold repair).
inline int min_valence(const PolyMesh& m, VertexHandle v) { return m.is_boundary(v) ? 2 : 3; }

}  // namespace qc
