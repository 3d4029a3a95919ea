// T-vertex detection, edge-sequence extension and removal (paper §3.4.2).
#include "remesh/post/t_vertices.h"

#include "core/geometry.h"

#include "core/progress.h"
#include "core/constants.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <utility>

namespace qc {

namespace {

double length(const PolyMesh& m, HalfedgeHandle h) {
  return (m.point(m.to_vertex_handle(h)) - m.point(m.from_vertex_handle(h))).norm();
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// T-vertices

bool is_t_vertex(const CageGeometry& geo, VertexHandle v, const CornerOptions& o, TVertex* out) {
  const PolyMesh& m = geo.cage();
  if (m.status(v).deleted() || m.is_boundary(v) || m.valence(v) != 3) return false;
  HalfedgeHandle flat;
  int nflat = 0;
  for (auto h : m.vih_range(v)) {
    if (classify_corner(geo.corner_angle(h), o) == CornerKind::Flat) {
      ++nflat;
      flat = h;
    }
  }
  if (nflat != 1) return false;
  if (out) {
    out->vertex = v;
    out->flat = flat;
    const HalfedgeHandle nx = m.next_halfedge_handle(flat);
    for (auto oh : m.voh_range(v)) {
      if (oh != nx && m.opposite_halfedge_handle(oh) != flat) out->stem = oh;
    }
  }
  return true;
}

std::vector<TVertex> find_t_vertices(const CageGeometry& geo, const CornerOptions& o) {
  std::vector<TVertex> out;
  for (auto v : geo.cage().vertices()) {
    TVertex t;
    if (is_t_vertex(geo, v, o, &t)) out.push_back(t);
  }
  return out;
}

int tag_t_vertices(PolyMesh& cage, const SurfaceIndex* surface, const CornerOptions& o) {
  OpenMesh::VPropHandleT<bool> tv;
  if (!cage.get_property_handle(tv, prop::kTVertex)) cage.add_property(tv, prop::kTVertex);
  CageGeometry geo(cage, surface);
  int n = 0;
  for (auto v : cage.vertices()) {
    const bool t = is_t_vertex(geo, v, o);
    cage.property(tv, v) = t;
    n += t ? 1 : 0;
  }
  return n;
}

// ---------------------------------------------------------------------------------------------
// Extension (§3.4.2): "the consecutive edge sequences ending at the T-vertex can be extended by
// appropriately splitting a sequence of quads ... terminates when another T-vertex is met or when the
// edge sequence is sufficiently close to nearby edges ... restricted to regular quad regions".

namespace {
/// The four sides of a regular quad face: side k = halfedges from corner k to corner k+1.
struct FaceSides {
  std::vector<HalfedgeHandle> side[4];
  double len[4] = {0, 0, 0, 0};
};

bool face_sides(const CageGeometry& geo, FaceHandle f, const CornerOptions& o, SequenceFaces through,
                FaceSides* s) {
  const bool crossable =
      through == SequenceFaces::ConvexQuads ? is_convex_quad_face(geo, f, o) : is_regular_quad_face(geo, f, o);
  if (!crossable) return false;
  const PolyMesh& m = geo.cage();
  const std::vector<HalfedgeHandle> c = geometric_corners(geo, f, o);
  for (int k = 0; k < 4; ++k) {
    s->side[k].clear();
    s->len[k] = 0;
    HalfedgeHandle h = m.next_halfedge_handle(c[k]);
    for (;;) {
      s->side[k].push_back(h);
      s->len[k] += length(m, h);
      if (h == c[(k + 1) % 4]) break;
      h = m.next_halfedge_handle(h);
    }
  }
  return true;
}
}  // namespace

int extend_one_sequence(PolyMesh& cage, CageGeometry& geo, const TVertex& t, const TExtendOptions& o,
                        int max_faces, bool* met, bool* boundary, std::vector<SequenceStep>* steps,
                        int* blocked_valence) {
  *met = false;
  *boundary = false;
  if (blocked_valence) *blocked_valence = 0;
  int added = 0;
  HalfedgeHandle hin = t.flat;  // halfedge of the face to split, ending at the sequence's end vertex
  const int hard_limit = static_cast<int>(cage.n_faces()) + 1;
  // Faces this sequence split (both parts): a sequence that comes back into one of them closes a
  // loop through itself; it stops there (its steps must stay undoable in reverse order).
  std::set<int> split_faces;
  while ((max_faces <= 0 || added < max_faces) && added < hard_limit) {
    const FaceHandle F = cage.face_handle(hin);
    const VertexHandle v = cage.to_vertex_handle(hin);
    if (!F.is_valid() || geo.on_feature(v) || split_faces.count(F.idx())) break;
    FaceSides s;
    if (!face_sides(geo, F, o.corners, o.through, &s)) {
      if (blocked_valence) *blocked_valence = static_cast<int>(cage.valence(F));
      break;
    }
    int k = -1;
    double sv = 0;
    for (int i = 0; i < 4 && k < 0; ++i) {
      double acc = 0;
      for (std::size_t j = 0; j + 1 < s.side[i].size(); ++j) {
        acc += length(cage, s.side[i][j]);
        if (s.side[i][j] == hin) {
          k = i;
          sv = acc;
          break;
        }
      }
    }
    if (k < 0 || s.len[k] <= 0) break;
    const int k2 = (k + 2) % 4;
    const double L2 = s.len[k2];
    if (L2 <= 0) break;
    const double target = (1.0 - sv / s.len[k]) * L2;  // opposite side runs the other way
    // Vertices of the opposite side with their arclength (corner k2 at 0, corner k2+1 at L2).
    double acc = 0, best = std::numeric_limits<double>::infinity();
    int best_j = -1;  // index into side[k2]: vertex = to_vertex(side[k2][j]); -1 = start corner
    if (std::abs(target) < best) best = std::abs(target);
    for (std::size_t j = 0; j < s.side[k2].size(); ++j) {
      acc += length(cage, s.side[k2][j]);
      if (std::abs(acc - target) < best) {
        best = std::abs(acc - target);
        best_j = static_cast<int>(j);
      }
    }
    if (best < o.close_fraction * L2) {
      const bool interior = best_j >= 0 && best_j + 1 < static_cast<int>(s.side[k2].size());
      if (interior) {
        const VertexHandle w = cage.to_vertex_handle(s.side[k2][best_j]);
        TVertex tw;
        if (is_t_vertex(geo, w, o.corners, &tw) && tw.flat == s.side[k2][best_j] && !geo.on_feature(w)) {
          const HalfedgeHandle next = cage.next_halfedge_handle(s.side[k2][best_j]);
          const HalfedgeHandle nh = cage.insert_edge(hin, next);
          set_new_edge_props(cage, cage.edge_handle(nh));
          if (steps) steps->push_back({cage.edge_handle(nh), VertexHandle()});
          ++added;
          *met = true;
        }
      }
      break;  // met a T-vertex, or too close to a parallel sequence
    }
    // Split the edge of the opposite side that contains the exit point.
    acc = 0;
    HalfedgeHandle he;
    double a0 = 0;
    for (auto h : s.side[k2]) {
      const double l = length(cage, h);
      if (target <= acc + l || h == s.side[k2].back()) {
        he = h;
        a0 = acc;
        break;
      }
      acc += l;
    }
    const EdgeHandle e = cage.edge_handle(he);
    if (geo.is_tagged_feature(e)) break;
    const bool was_boundary = cage.is_boundary(e);
    const double l = length(cage, he);
    const double tt = l > 0 ? std::clamp((target - a0) / l, 0.0, 1.0) : 0.5;
    const Vec3d p = (1.0 - tt) * cage.point(cage.from_vertex_handle(he)) + tt * cage.point(cage.to_vertex_handle(he));
    const VertexHandle u = cage.add_vertex(geo.project(p));
    set_new_vertex_props(cage, u, was_boundary ? 1 : 0);
    cage.split_edge_copy(e, u);
    const HalfedgeHandle uo = outgoing_in_face(cage, F, u);
    const HalfedgeHandle nh = cage.insert_edge(hin, uo);
    set_new_edge_props(cage, cage.edge_handle(nh));
    split_faces.insert(cage.face_handle(nh).idx());
    split_faces.insert(cage.opposite_face_handle(nh).idx());
    if (steps) steps->push_back({cage.edge_handle(nh), u});
    ++added;
    if (was_boundary) {
      *boundary = true;
      break;
    }
    // Continue in the face on the other side of the split edge, where u is now a flat corner.
    HalfedgeHandle next_in;
    for (auto h : cage.vih_range(u)) {
      if (cage.is_boundary(h)) continue;
      if (cage.from_vertex_handle(h) == v) continue;
      if (cage.to_vertex_handle(cage.next_halfedge_handle(h)) == v) continue;
      next_in = h;
    }
    if (!next_in.is_valid()) break;
    hin = next_in;
  }
  return added;
}

void undo_sequence_steps(PolyMesh& cage, const std::vector<SequenceStep>& steps) {
  for (auto it = steps.rbegin(); it != steps.rend(); ++it) {
    cage.remove_edge(it->edge);
    if (it->vertex.is_valid()) cage.collapse(*cage.voh_range(it->vertex).begin());
  }
}

TExtendStats extend_t_vertex_sequences(PolyMesh& cage, const SurfaceIndex& M, const TExtendOptions& o) {
  TExtendStats st;
  CageGeometry geo(cage, &M);
  const std::vector<TVertex> ts = find_t_vertices(geo, o.corners);
  st.t_vertices_before = static_cast<int>(ts.size());
  for (const TVertex& t0 : ts) {
    check_interrupt();
    TVertex t;
    if (!is_t_vertex(geo, t0.vertex, o.corners, &t) || geo.on_feature(t.vertex)) continue;
    const int budget = o.max_faces_per_sequence;
    bool met = false, boundary = false;
    std::vector<SequenceStep> steps;
    const int added = extend_one_sequence(cage, geo, t, o, budget, &met, &boundary, &steps);
    if (o.max_unended_faces >= 0 && added > o.max_unended_faces && !met && !boundary) {
      // A long sequence that ended in a regular region or at an irregular face: the T-vertex
      // would only have moved there, at the price of `added` thinner quads. Undo, newest step
      // first: remove
      // the inserted edge, then the vertex it split the opposite side with (now of valence 2).
      undo_sequence_steps(cage, steps);
      geo.invalidate();
      ++st.sequences_undone;
      st.faces_undone += added;
      continue;
    }
    if (added > 0) ++st.sequences_extended;
    if (met) ++st.sequences_met;
    if (boundary) ++st.sequences_to_boundary;
    st.faces_added += added;
  }
  cage.garbage_collection();
  CageGeometry after(cage, &M);
  st.t_vertices_after = static_cast<int>(find_t_vertices(after, o.corners).size());
  return st;
}

// ---------------------------------------------------------------------------------------------
// Removal (§3.4.2): "edge sequences that are too short or too close to neighboring sequences will
// be removed."

EdgeSequence trace_sequence(const CageGeometry& geo, const TVertex& t, const CornerOptions& o) {
  const PolyMesh& m = geo.cage();
  EdgeSequence seq;
  HalfedgeHandle h = t.stem;
  const std::size_t limit = m.n_edges();
  while (seq.halfedges.size() <= limit) {
    seq.halfedges.push_back(h);
    const VertexHandle w = m.to_vertex_handle(h);
    if (w == t.vertex) break;  // closed on itself
    if (!m.is_boundary(w) && m.valence(w) == 4 && !geo.on_feature(w)) {
      h = m.next_halfedge_handle(m.opposite_halfedge_handle(m.next_halfedge_handle(h)));
      continue;
    }
    TVertex tw;
    if (is_t_vertex(geo, w, o, &tw)) {
      seq.end_is_t = m.edge_handle(tw.stem) == m.edge_handle(h);
    } else if (m.is_boundary(w) && m.valence(w) == 3 && !m.is_boundary(m.edge_handle(h))) {
      double sum = 0;
      for (auto hi : m.vih_range(w))
        if (!m.is_boundary(hi)) sum += geo.corner_angle(hi);
      seq.end_is_boundary = classify_corner(sum, o) == CornerKind::Flat;
    }
    break;
  }
  return seq;
}

namespace {
bool can_dissolve(const PolyMesh& m, const CageGeometry& geo, VertexHandle w, bool allow_boundary,
                  const CornerOptions& o) {
  if (m.status(w).deleted() || m.valence(w) != 2) return false;
  // Only a flat vertex may go: dissolving must not change the shape of the faces.
  for (auto h : m.vih_range(w)) {
    if (m.is_boundary(h)) continue;
    if (classify_corner(geo.corner_angle(h), o) != CornerKind::Flat) return false;
    break;
  }
  if (m.is_boundary(w)) {
    if (!allow_boundary) return false;
    for (auto e : m.ve_range(w))
      if (geo.is_tagged_feature(e)) return false;
  } else if (geo.on_feature(w)) {
    return false;
  }
  VertexHandle nb[2];
  int i = 0;
  for (auto u : m.vv_range(w)) nb[i++] = u;
  if (nb[0] == nb[1]) return false;
  for (auto u : m.vv_range(nb[0]))
    if (u == nb[1]) return false;  // a and b already adjacent: would create a double edge
  for (auto f : m.vf_range(w))
    if (m.valence(f) < 4) return false;
  return true;
}

/// At w = to_vertex(h) (valence 4), are the two edges other than h and its straight continuation
/// nearly collinear (3D angle within the flat tolerance of 180°)?
bool crossing_is_straight_impl(const PolyMesh& m, HalfedgeHandle h, const CornerOptions& o) {
  const VertexHandle w = m.to_vertex_handle(h);
  const Vec3d a = m.point(m.to_vertex_handle(m.next_halfedge_handle(h))) - m.point(w);
  const Vec3d b = m.point(m.from_vertex_handle(m.prev_halfedge_handle(m.opposite_halfedge_handle(h)))) - m.point(w);
  const double la = a.norm(), lb = b.norm();
  if (la <= 0 || lb <= 0) return false;
  const double ang = std::acos(std::clamp(OpenMesh::dot(a, b) / (la * lb), -1.0, 1.0));
  return std::abs(ang / kDeg - 180.0) <= o.flat_tolerance_deg;
}

void dissolve(PolyMesh& m, VertexHandle w) {
  // Collapse w into one neighbour; prefer an interior edge for boundary vertices? Both edges are
  // boundary for a boundary vertex of valence 2, either works.
  HalfedgeHandle h = *m.voh_range(w).begin();
  m.collapse(h);
}
}  // namespace

bool crossing_is_straight(const PolyMesh& cage, HalfedgeHandle h, const CornerOptions& o) {
  return crossing_is_straight_impl(cage, h, o);
}

int dissolve_valence2_vertices(PolyMesh& cage, const CageGeometry& geo, const CornerOptions& o) {
  int n = 0;
  for (auto v : cage.vertices()) {
    if (cage.status(v).deleted() || cage.is_boundary(v) || cage.valence(v) != 2) continue;
    HalfedgeHandle h = *cage.vih_range(v).begin();
    if (cage.is_boundary(h)) continue;
    if (!can_dissolve(cage, geo, v, false, o)) continue;
    dissolve(cage, v);
    ++n;
  }
  return n;
}

int remove_sequence(PolyMesh& cage, CageGeometry& geo, const EdgeSequence& seq, SequenceStart start,
                    const CornerOptions& o) {
  const bool dissolve_start = start == SequenceStart::Dissolve;
  const auto& hs = seq.halfedges;
  if (hs.empty()) return 0;
  std::set<int> faces;
  std::vector<VertexHandle> verts;
  verts.push_back(cage.from_vertex_handle(hs.front()));
  for (auto h : hs) {
    const EdgeHandle e = cage.edge_handle(h);
    if (cage.status(e).deleted() || geo.is_feature(e)) return 0;
    const FaceHandle f0 = cage.face_handle(h), f1 = cage.opposite_face_handle(h);
    if (!f0.is_valid() || !f1.is_valid()) return 0;
    if (!faces.insert(f0.idx()).second || !faces.insert(f1.idx()).second) return 0;
    if (!cage.is_simple_link(e)) return 0;
    verts.push_back(cage.to_vertex_handle(h));
  }
  const bool dissolve_end = seq.end_is_t || seq.end_is_boundary;
  for (std::size_t i = 1; i + 1 < verts.size(); ++i) {
    if (geo.on_feature(verts[i])) return 0;
    // The crossing line through an interior vertex must be straight, so that the vertex can be
    // dissolved without bending the merged faces.
    if (!crossing_is_straight(cage, hs[i - 1], o)) return 0;
  }
  // Ends that will be dissolved: interior ends must be off features; boundary ends are checked by
  // can_dissolve (untagged boundary edges only).
  if (dissolve_start && !cage.is_boundary(verts.front()) && geo.on_feature(verts.front())) return 0;
  if (dissolve_end && !cage.is_boundary(verts.back()) && geo.on_feature(verts.back())) return 0;
  for (auto h : hs) cage.remove_edge(cage.edge_handle(h));
  // Dissolve the vertices left with valence 2: the interior vertices, and the ends when asked.
  for (std::size_t i = 0; i < verts.size(); ++i) {
    if (i == 0 && !dissolve_start) continue;
    if (i + 1 == verts.size() && !dissolve_end) continue;
    const VertexHandle w = verts[i];
    if (can_dissolve(cage, geo, w, true, o)) dissolve(cage, w);
  }
  geo.invalidate();
  return static_cast<int>(hs.size());
}

namespace {
/// Mean lengths of the crossing edges on the left and right of the sequence.
void crossing_widths(const PolyMesh& m, const EdgeSequence& seq, double* left, double* right) {
  double sl = 0, sr = 0;
  int n = 0;
  const HalfedgeHandle s = seq.halfedges.front();
  sl += length(m, m.prev_halfedge_handle(s));
  sr += length(m, m.next_halfedge_handle(m.opposite_halfedge_handle(s)));
  ++n;
  for (auto h : seq.halfedges) {
    if (m.is_boundary(h) || m.is_boundary(m.opposite_halfedge_handle(h))) continue;
    sl += length(m, m.next_halfedge_handle(h));
    sr += length(m, m.prev_halfedge_handle(m.opposite_halfedge_handle(h)));
    ++n;
  }
  *left = sl / n;
  *right = sr / n;
}
}  // namespace

TRemoveStats remove_short_sequences(PolyMesh& cage, const SurfaceIndex& M, const TRemoveOptions& o) {
  TRemoveStats st;
  CageGeometry geo(cage, &M);
  const double h = median_edge_length(cage);
  const std::vector<TVertex> ts = find_t_vertices(geo, o.corners);
  st.t_vertices_before = static_cast<int>(ts.size());
  const int faces_before = static_cast<int>(cage.n_faces());
  std::set<std::pair<int, int>> seen;
  for (const TVertex& t0 : ts) {
    check_interrupt();
    TVertex t;
    if (!is_t_vertex(geo, t0.vertex, o.corners, &t) || geo.on_feature(t.vertex)) continue;
    const EdgeSequence seq = trace_sequence(geo, t, o.corners);
    if (!(seq.end_is_t || seq.end_is_boundary)) continue;
    const int a = t.vertex.idx(), b = cage.to_vertex_handle(seq.halfedges.back()).idx();
    if (!seen.insert({std::min(a, b), std::max(a, b)}).second) continue;
    ++st.sequences_found;
    const bool is_short = static_cast<int>(seq.halfedges.size()) < o.min_sequence_edges;
    double wl = 0, wr = 0;
    crossing_widths(cage, seq, &wl, &wr);
    const bool is_close = std::min(wl, wr) < o.close_fraction * h;
    if (!is_short && !is_close) continue;
    const int removed = remove_sequence(cage, geo, seq, SequenceStart::Dissolve, o.corners);
    if (removed > 0) {
      st.faces_removed += removed;
      if (is_short)
        ++st.removed_short;
      else
        ++st.removed_close;
    }
  }
  cage.garbage_collection();
  CageGeometry after(cage, &M);
  st.t_vertices_after = static_cast<int>(find_t_vertices(after, o.corners).size());
  st.faces_removed = faces_before - static_cast<int>(cage.n_faces());
  return st;
}

}  // namespace qc
