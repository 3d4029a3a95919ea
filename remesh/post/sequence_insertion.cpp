// Face splits that insert edge sequences, for face-count control and fidelity refinement.
#include "remesh/post/sequence_insertion.h"

#include "core/constants.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace qc {

bool geometric_sides(const PolyMesh& cage, const CageGeometry& geo, FaceHandle f, const CornerOptions& o,
                     std::vector<std::vector<HalfedgeHandle>>& sides) {
  sides.clear();
  std::vector<HalfedgeHandle> hs;
  std::vector<char> flat;  // flat[i]: the corner at from_vertex(hs[i]) is flat
  for (auto h : cage.fh_range(f)) hs.push_back(h);
  const std::size_t k = hs.size();
  int corners = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const double a = geo.corner_angle(hs[(i + k - 1) % k]);
    if (a > kPi + o.flat_tolerance_deg * kDeg) return false;
    flat.push_back(a >= kPi - o.flat_tolerance_deg * kDeg ? 1 : 0);
    corners += flat.back() ? 0 : 1;
  }
  if (corners < 3) return false;
  std::size_t first = 0;
  while (flat[first]) ++first;
  for (std::size_t j = 0; j < k; ++j) {
    const std::size_t i = (first + j) % k;
    if (!flat[i]) sides.emplace_back();
    sides.back().push_back(hs[i]);
  }
  return true;
}

namespace {
/// End of a midline on one geometric side: the side's flat vertex nearest its middle (arc length)
/// when that lies within the middle `snap` fraction of the side, else the point at the middle of
/// the edge holding it (a new vertex there).
struct MidlineEnd {
  VertexHandle existing;  // valid: end at this flat vertex
  HalfedgeHandle edge;    // else: split this halfedge's edge at parameter t from its from-vertex
  double t = 0.5;
};

MidlineEnd plan_midline_end(const PolyMesh& cage, const std::vector<HalfedgeHandle>& side, double snap) {
  MidlineEnd end;
  double total = 0;
  for (auto h : side) total += cage.calc_edge_length(h);
  double best_off = snap * 0.5 * total, s = 0;
  for (std::size_t i = 0; i + 1 < side.size(); ++i) {
    s += cage.calc_edge_length(side[i]);
    if (std::abs(s - 0.5 * total) <= best_off) {
      best_off = std::abs(s - 0.5 * total);
      end.existing = cage.to_vertex_handle(side[i]);
    }
  }
  if (end.existing.is_valid()) return end;
  s = 0;
  for (auto h : side) {
    const double l = cage.calc_edge_length(h);
    if (s + l >= 0.5 * total || h == side.back()) {
      end.edge = h;
      end.t = side.size() == 1 || l <= 0 ? 0.5 : std::clamp((0.5 * total - s) / l, 0.0, 1.0);
      return end;
    }
    s += l;
  }
  return end;
}

VertexHandle apply_midline_end(PolyMesh& cage, CageGeometry& geo, const MidlineEnd& end) {
  if (end.existing.is_valid()) return end.existing;
  const EdgeHandle e = cage.edge_handle(end.edge);
  const Vec3d a = cage.point(cage.from_vertex_handle(end.edge)), b = cage.point(cage.to_vertex_handle(end.edge));
  const VertexHandle u = cage.add_vertex(geo.project(a + (b - a) * end.t));
  set_new_vertex_props(cage, u, cage.is_boundary(e) ? 1 : 0);
  cage.split_edge_copy(e, u);
  return u;
}

}  // namespace

int insert_sequence_through(PolyMesh& cage, CageGeometry& geo, FaceHandle best, int budget, const AdjustOptions& o) {
  std::vector<std::vector<HalfedgeHandle>> sides;
  if (!geometric_sides(cage, geo, best, o.corners, sides) || sides.size() != 4) return 0;
  auto length = [&](int i) {
    double l = 0;
    for (auto h : sides[i]) l += cage.calc_edge_length(h);
    return l;
  };
  const int a = length(0) + length(2) >= length(1) + length(3) ? 0 : 1;
  constexpr double kSnap = 0.4;  // flat vertices within the middle 40% of a side end the midline
  const MidlineEnd ea = plan_midline_end(cage, sides[a], kSnap), eb = plan_midline_end(cage, sides[a + 2], kSnap);
  for (const MidlineEnd* e : {&ea, &eb})
    if (!e->existing.is_valid() && geo.is_tagged_feature(cage.edge_handle(e->edge))) return 0;
  if (ea.existing.is_valid() && eb.existing.is_valid() && cage.find_halfedge(ea.existing, eb.existing).is_valid())
    return 0;
  const VertexHandle ua = apply_midline_end(cage, geo, ea);
  const VertexHandle ub = apply_midline_end(cage, geo, eb);
  // Halfedge of `best` ending at ua, and the one starting at ub.
  HalfedgeHandle in_a;
  for (auto h : cage.fh_range(best))
    if (cage.to_vertex_handle(h) == ua) in_a = h;
  const HalfedgeHandle out_b = outgoing_in_face(cage, best, ub);
  const HalfedgeHandle nh = cage.insert_edge(in_a, out_b);
  set_new_edge_props(cage, cage.edge_handle(nh));
  int added = 1;
  geo.invalidate();
  for (VertexHandle u : {ua, ub}) {
    if (added >= budget) break;
    TVertex t;
    if (cage.valence(u) != 3 || !is_t_vertex(geo, u, o.corners, &t)) continue;
    bool met = false, boundary = false;
    added += extend_one_sequence(cage, geo, t, o.extend, budget - added, &met, &boundary);
  }
  return added;
}

int split_face_into_quads(PolyMesh& cage, CageGeometry& geo, FaceHandle tri, int budget, const AdjustOptions& o,
                          const Vec3d* centre) {
  std::vector<std::vector<HalfedgeHandle>> sides;
  if (!geometric_sides(cage, geo, tri, o.corners, sides) || (sides.size() == 4 && !centre)) return 0;
  constexpr double kSnap = 0.4;  // as in insert_sequence_through
  std::vector<MidlineEnd> ends;
  for (const auto& side : sides) {
    ends.push_back(plan_midline_end(cage, side, kSnap));
    if (!ends.back().existing.is_valid() && geo.is_tagged_feature(cage.edge_handle(ends.back().edge))) return 0;
  }
  Vec3d centroid(0, 0, 0);
  for (const auto& side : sides)
    centroid += cage.point(cage.from_vertex_handle(side.front())) / static_cast<double>(sides.size());
  std::vector<VertexHandle> mids;
  const int old_vertices = static_cast<int>(cage.n_vertices());
  for (const MidlineEnd& e : ends) mids.push_back(apply_midline_end(cage, geo, e));
  const VertexHandle c = cage.add_vertex(centre ? *centre : geo.project(centroid));
  set_new_vertex_props(cage, c, 0);
  cage.split(tri, c);  // a fan of triangles around c
  std::vector<EdgeHandle> spokes;
  for (auto h : cage.voh_range(c)) {
    set_new_edge_props(cage, cage.edge_handle(h));
    const VertexHandle u = cage.to_vertex_handle(h);
    if (std::find(mids.begin(), mids.end(), u) == mids.end()) spokes.push_back(cage.edge_handle(h));
  }
  for (EdgeHandle e : spokes) cage.remove_edge(e);
  int added = static_cast<int>(sides.size()) - 1;
  geo.invalidate();
  for (VertexHandle u : mids) {
    if (added >= budget) break;
    TVertex t;
    if (u.idx() < old_vertices) continue;  // an existing flat vertex: no longer a T-vertex
    if (cage.valence(u) != 3 || !is_t_vertex(geo, u, o.corners, &t)) continue;
    bool met = false, boundary = false;
    added += extend_one_sequence(cage, geo, t, o.extend, budget - added, &met, &boundary);
  }
  return added;
}

}  // namespace qc
