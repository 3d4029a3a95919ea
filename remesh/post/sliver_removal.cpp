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

/// Interior vertex irregular as the stats count it (1) or not (0): irregularity_of > 0.
int irregular(int valence, bool straight) { return irregularity_of(valence, straight) > 0 ? 1 : 0; }

/// The merge of triangle f into the face across halfedge h of f, judged by SliverOptions::
/// absorb_rule (sliver_removal.h) with the merged face's geometric corners within max_dev_deg of
/// 90° (FewerDefects: straight ones excepted, which make a defect the count sees).
struct Candidate {
  bool ok = false;
  /// The rule's cost change, < 0 or <= 0 when ok: AbsorbRule::FewerDefects, (defect faces +
  /// irregular vertices) after - before; GeometricQuad, irregular vertices at the edge's ends.
  int change = 0;
  double deviation_deg = 0;
  HalfedgeHandle h;  // of the triangle, on the removed edge
};

/// Defect faces (not a geometric quad: a triangle, or five or more listed corners of which the
/// T-vertex corners are not all but four) plus irregular interior vertices among the faces at a
/// and b and the two vertices, before (valence_drop 0) or after (1) the edge a-b goes; the merged
/// face is judged by the caller.
int defects_at_ends(const PolyMesh& cage, const CageGeometry& geo, VertexHandle a, VertexHandle b,
                    FaceHandle f, FaceHandle g, int valence_drop, double merged_a, double merged_b) {
  auto valence_of = [&](VertexHandle v) {
    return static_cast<int>(cage.valence(v)) - (v == a || v == b ? valence_drop : 0);
  };
  int defects = 0;
  std::vector<FaceHandle> seen;
  for (VertexHandle v : {a, b}) {
    bool straight = valence_drop && is_straight_corner(v == a ? merged_a : merged_b);
    for (auto hv : cage.vih_range(v)) {
      const FaceHandle k = cage.face_handle(hv);
      if (!k.is_valid()) continue;
      const bool merged = k == f || k == g;
      if (!(valence_drop && merged)) straight = straight || is_straight_corner(geo.corner_angle(hv));
      if (merged && valence_drop) continue;  // the merged face: the caller's
      if (std::find(seen.begin(), seen.end(), k) != seen.end()) continue;
      seen.push_back(k);
      defects += is_geometric_defect(cage, geo, k, valence_of) ? 1 : 0;
    }
    if (!cage.is_boundary(v)) defects += irregular(valence_of(v), straight);
  }
  return defects;
}

Candidate judge_absorption(const PolyMesh& cage, const CageGeometry& geo, HalfedgeHandle h, const SliverOptions& o) {
  const double max_dev_deg = o.absorb_max_corner_dev_deg;
  const int max_merged_vertices = o.max_merged_vertices;
  const bool fewer_defects = o.absorb_rule == AbsorbRule::FewerDefects;
  Candidate c;
  const EdgeHandle e = cage.edge_handle(h);
  const HalfedgeHandle ho = cage.opposite_halfedge_handle(h);
  if (geo.is_feature(e) || cage.is_boundary(ho)) return c;
  const FaceHandle f = cage.face_handle(h), g = cage.face_handle(ho);
  const VertexHandle a = cage.from_vertex_handle(h), b = cage.to_vertex_handle(h);
  const VertexHandle apex = cage.to_vertex_handle(cage.next_halfedge_handle(h));
  for (auto u : cage.fv_range(g))
    if (u == apex) return c;
  if (static_cast<int>(cage.valence(g)) + 1 > max_merged_vertices) return c;
  for (auto v : {a, b})
    if (static_cast<int>(cage.valence(v)) - 1 < min_valence(cage, v)) return c;
  if (!cage.is_simple_link(e)) return c;
  const double deg = 180.0 / kPi;
  // Merged corners: at a and b the sums of the two faces' corners, elsewhere the faces' own.
  const double at_a = geo.corner_angle(cage.prev_halfedge_handle(h)) + geo.corner_angle(ho);
  const double at_b = geo.corner_angle(h) + geo.corner_angle(cage.prev_halfedge_handle(ho));
  std::vector<std::pair<VertexHandle, double>> corners;
  corners.push_back({a, at_a * deg});
  corners.push_back({apex, geo.corner_angle(cage.next_halfedge_handle(h)) * deg});
  corners.push_back({b, at_b * deg});
  for (HalfedgeHandle k = cage.next_halfedge_handle(ho); k != cage.prev_halfedge_handle(ho);
       k = cage.next_halfedge_handle(k))
    corners.push_back({cage.to_vertex_handle(k), geo.corner_angle(k) * deg});
  int geometric = 0;
  for (const auto& [v, angle] : corners) {
    const int valence = static_cast<int>(cage.valence(v)) - (v == a || v == b ? 1 : 0);
    const bool flat = is_t_vertex_corner(cage.is_boundary(v), valence, angle * kDeg);
    if (flat) continue;
    ++geometric;
    // A straight corner at a vertex that is no T-vertex is a fifth corner: a defect, counted below.
    if (std::abs(angle - 90.0) > max_dev_deg && !(fewer_defects && is_straight_corner(angle * kDeg))) return c;
    c.deviation_deg += std::abs(angle - 90.0);
  }
  c.h = h;
  if (fewer_defects) {
    // `stats` counts a face of four listed corners as a quad whatever its corners.
    const int merged_defect = corners.size() == 4 ? 0 : geometric != 4 ? 1 : 0;
    c.change = merged_defect + defects_at_ends(cage, geo, a, b, f, g, 1, at_a, at_b) -
               defects_at_ends(cage, geo, a, b, f, g, 0, 0, 0);
    c.ok = c.change < 0;
    return c;
  }
  if (geometric != 4) return c;
  // Only a and b change valence (the edge goes).
  for (const auto& [v, angle] : corners) {
    if (!(v == a || v == b) || cage.is_boundary(v)) continue;
    const int val = static_cast<int>(cage.valence(v));
    c.change += irregular(val - 1, is_straight_corner(angle * kDeg)) - irregular(val, false);
  }
  c.ok = c.change <= 0;
  return c;
}

/// The vertex to write the merged face from (`to_raw_mesh` lists a face from the from-vertex of its
/// halfedge handle; fan-triangulating readers and `stats` fan it from there) so that its fan is the
/// triangle of h plus the fan the face across h was written with: one end of h's edge, chosen by
/// that face's start vertex (a quad b, a, x, y written from x has the diagonal x-b, so b). Invalid
/// when no end of the edge gives that fan.
VertexHandle fan_preserving_start(const PolyMesh& cage, HalfedgeHandle h, AbsorbRule rule) {
  const HalfedgeHandle ho = cage.opposite_halfedge_handle(h);
  const FaceHandle g = cage.face_handle(ho);
  const VertexHandle a = cage.from_vertex_handle(h), b = cage.to_vertex_handle(h);
  const VertexHandle start = cage.from_vertex_handle(cage.halfedge_handle(g));
  if (start == a || start == b) return start;
  // Two triangles: the quad's fan from a has their diagonal.
  if (cage.valence(g) == 3 && rule == AbsorbRule::FewerDefects) return a;
  if (cage.valence(g) != 4) return VertexHandle();
  // g = (b, a, x, y): x = to_vertex(next(ho)) pairs with b, y with a.
  return start == cage.to_vertex_handle(cage.next_halfedge_handle(ho)) ? b : a;
}

/// Removes the edge of h (h in a triangle), writing the merged face from fan_preserving_start.
void remove_keeping_fan(PolyMesh& cage, HalfedgeHandle h, AbsorbRule rule) {
  const VertexHandle start = fan_preserving_start(cage, h, rule);
  const HalfedgeHandle kept = cage.prev_halfedge_handle(h);  // survives in the merged face
  cage.remove_edge(cage.edge_handle(h));
  if (!start.is_valid()) return;
  const FaceHandle merged = cage.face_handle(kept);
  for (auto k : cage.fh_range(merged))
    if (cage.from_vertex_handle(k) == start) cage.set_halfedge_handle(merged, k);
}

/// Merges triangles into a neighbour when the merged face is a geometric quad (SliverOptions::
/// absorb_max_corner_dev_deg) without more irregular vertices; returns the number merged.
int absorb_sweep(PolyMesh& cage, const CageGeometry& geo, const SliverOptions& o) {
  int absorbed = 0;
  for (auto f : cage.faces()) {
    if (cage.status(f).deleted() || cage.valence(f) != 3) continue;
    Candidate best;
    for (auto h : cage.fh_range(f)) {
      const Candidate c = judge_absorption(cage, geo, h, o);
      if (!c.ok || !fan_preserving_start(cage, h, o.absorb_rule).is_valid()) continue;
      if (!best.ok || std::make_pair(c.change, c.deviation_deg) < std::make_pair(best.change, best.deviation_deg))
        best = c;
    }
    if (!best.ok) continue;
    // The cached normals stay valid: the merged face's Newell vector is the sum of the two faces'.
    remove_keeping_fan(cage, best.h, o.absorb_rule);
    ++absorbed;
  }
  return absorbed;
}

/// How a sliver merge writes the merged face: as OpenMesh leaves it, or from
/// fan_preserving_start.
enum class MergedFan { AsLeft, Preserved };

SliverStats sliver_sweep(PolyMesh& cage, const SliverOptions& o, MergedFan fan) {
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
    if (fan == MergedFan::Preserved) {
      if (!fan_preserving_start(cage, lh, o.absorb_rule).is_valid()) continue;
      remove_keeping_fan(cage, lh, o.absorb_rule);
    } else {
      cage.remove_edge(e);
    }
    ++st.dissolved;
    removed = true;
  }
  if (removed) cage.garbage_collection();
  return st;
}
}  // namespace

SliverStats dissolve_slivers(PolyMesh& cage, const SliverOptions& o) {
  return sliver_sweep(cage, o, MergedFan::AsLeft);
}

SliverStats absorb_triangles(PolyMesh& cage, const SliverOptions& o) {
  if (!(o.absorb_max_corner_dev_deg > 0 && o.absorb_max_corner_dev_deg <= 90))
    throw UsageError("absorb_triangles: absorb_max_corner_dev_deg must be in (0, 90]");
  // The cage is final here: merged faces are written with the fan they had (the same surface for
  // `stats` and fan-triangulating readers).
  SliverStats st = sliver_sweep(cage, o, MergedFan::Preserved);  // garbage-collected
  const CageGeometry geo(cage, nullptr);  // the cage's own normals, as `stats` measures corners
  st.absorbed = absorb_sweep(cage, geo, o);
  if (st.absorbed > 0) cage.garbage_collection();
  return st;
}

}  // namespace qc
