// Sliver removal before the smoothing phases (ours, see sliver_removal.h).
#include "remesh/post/sliver_removal.h"

#include "core/errors.h"
#include "core/geometry.h"
#include "core/mesh_types.h"
#include "remesh/post/cage_geometry.h"
#include "core/constants.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace qc {

namespace {

/// 3D angle at to_vertex(h) between its two edges in face(h).
double corner_3d(const PolyMesh& m, HalfedgeHandle h) {
  const Vec3d at = m.point(m.to_vertex_handle(h));
  const Vec3d a = m.point(m.from_vertex_handle(h)) - at;
  const Vec3d b = m.point(m.to_vertex_handle(m.next_halfedge_handle(h))) - at;
  return std::atan2(OpenMesh::cross(a, b).norm(), OpenMesh::dot(a, b));
}

}  // namespace

SliverStats dissolve_slivers(PolyMesh& cage, const SliverOptions& o) {
  if (!(o.min_corner_deg > 0 && o.min_corner_deg < 180) || o.max_merged_vertices < 4)
    throw UsageError("dissolve_slivers: min_corner_deg must be in (0, 180) and max_merged_vertices >= 4");
  SliverStats st;
  const CageGeometry geo(cage, nullptr);  // its feature tests only
  const double limit = o.min_corner_deg * kPi / 180.0;
  bool removed = false;
  // One sweep in face order (deterministic); a merge touches only the sliver and its neighbour,
  // and a merged face is no longer a triangle, so no sliver is judged on stale geometry.
  for (auto f : cage.faces()) {
    if (cage.status(f).deleted() || cage.valence(f) != 3) continue;
    HalfedgeHandle obtuse;
    double widest = 0;
    for (auto h : cage.fh_range(f)) {
      const double a = corner_3d(cage, h);
      if (a > widest) {
        widest = a;
        obtuse = h;
      }
    }
    if (widest < limit) continue;
    ++st.slivers;
    // The long edge: the halfedge of f opposite the obtuse corner at to_vertex(obtuse).
    const HalfedgeHandle lh = cage.next_halfedge_handle(cage.next_halfedge_handle(obtuse));
    const EdgeHandle e = cage.edge_handle(lh);
    if (geo.is_feature(e)) continue;  // boundary or tagged feature edge
    const VertexHandle v = cage.to_vertex_handle(obtuse);
    const FaceHandle g = cage.face_handle(cage.opposite_halfedge_handle(lh));
    bool holds_v = false;
    for (auto u : cage.fv_range(g)) holds_v = holds_v || u == v;
    if (holds_v || static_cast<int>(cage.valence(g)) + 1 > o.max_merged_vertices) continue;
    const VertexHandle a = cage.from_vertex_handle(lh), b = cage.to_vertex_handle(lh);
    if (static_cast<int>(cage.valence(a)) - 1 < min_valence(cage, a) ||
        static_cast<int>(cage.valence(b)) - 1 < min_valence(cage, b))
      continue;
    if (!cage.is_simple_link(e)) continue;
    cage.remove_edge(e);
    ++st.dissolved;
    removed = true;
  }
  if (removed) cage.garbage_collection();
  return st;
}

}  // namespace qc
