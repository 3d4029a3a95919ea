// Face-count control (ours): edge sequences inserted or removed toward a target face count.
#include "remesh/post/face_count.h"

#include "core/errors.h"
#include "core/progress.h"
#include "core/constants.h"
#include "remesh/post/sequence_insertion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace qc {

long isotropic_vertices_for_target(long vertices_used, long faces_obtained, long target_faces) {
  if (vertices_used <= 0 || faces_obtained <= 0 || target_faces <= 0)
    throw UsageError("isotropic_vertices_for_target: counts must be positive");
  const double r = std::clamp(static_cast<double>(target_faces) / static_cast<double>(faces_obtained), 0.125, 8.0);
  return std::max(4L, std::lround(static_cast<double>(vertices_used) * r));
}

namespace {
double face_area(const PolyMesh& m, FaceHandle f) {
  Vec3d s(0, 0, 0);
  for (auto h : m.fh_range(f)) s += OpenMesh::cross(m.point(m.from_vertex_handle(h)), m.point(m.to_vertex_handle(h)));
  return 0.5 * s.norm();
}
int insert_sequence_once(PolyMesh& cage, CageGeometry& geo, int budget, const AdjustOptions& o, std::vector<char>& tried) {
  FaceHandle best;
  double best_area = -1;
  for (auto f : cage.faces()) {
    if (cage.valence(f) != 4 || (f.idx() < static_cast<int>(tried.size()) && tried[f.idx()])) continue;
    const double a = face_area(cage, f);
    if (a > best_area && is_regular_quad_face(geo, f, o.corners)) {
      best_area = a;
      best = f;
    }
  }
  if (!best.is_valid()) return -1;
  if (tried.size() < cage.n_faces()) tried.resize(cage.n_faces(), 0);
  tried[best.idx()] = 1;
  return insert_sequence_through(cage, geo, best, budget, o);
}

/// Removes one straight chain of edges through the smallest regular quad (merging the quad pairs
/// along it). Returns faces removed.
/// Returns -1 when no candidate face is left.
int remove_chain_once(PolyMesh& cage, CageGeometry& geo, int budget, const AdjustOptions& o, std::vector<char>& tried) {
  FaceHandle best;
  double best_area = std::numeric_limits<double>::infinity();
  for (auto f : cage.faces()) {
    if (cage.valence(f) != 4 || (f.idx() < static_cast<int>(tried.size()) && tried[f.idx()])) continue;
    const double a = face_area(cage, f);
    if (a < best_area && is_regular_quad_face(geo, f, o.corners)) {
      best_area = a;
      best = f;
    }
  }
  if (!best.is_valid()) return -1;
  if (tried.size() < cage.n_faces()) tried.resize(cage.n_faces(), 0);
  tried[best.idx()] = 1;
  std::vector<HalfedgeHandle> hs;
  for (auto h : cage.fh_range(best)) hs.push_back(h);
  // Merge across the long sides: the chain runs along them.
  const double l02 = cage.calc_edge_length(hs[0]) + cage.calc_edge_length(hs[2]);
  const double l13 = cage.calc_edge_length(hs[1]) + cage.calc_edge_length(hs[3]);
  HalfedgeHandle start = l02 >= l13 ? hs[0] : hs[1];
  auto usable_edge = [&](HalfedgeHandle h) {
    const EdgeHandle e = cage.edge_handle(h);
    if (geo.is_feature(e)) return false;
    return cage.valence(cage.face_handle(h)) == 4 && cage.valence(cage.opposite_face_handle(h)) == 4;
  };
  auto pass_through = [&](HalfedgeHandle in) {
    const VertexHandle w = cage.to_vertex_handle(in);
    return !cage.is_boundary(w) && cage.valence(w) == 4 && !geo.on_feature(w) &&
           crossing_is_straight(cage, in, o.corners);
  };
  if (!usable_edge(start)) return 0;
  std::vector<HalfedgeHandle> chain{start};
  // Forward.
  HalfedgeHandle h = start;
  while (static_cast<int>(chain.size()) < budget && pass_through(h)) {
    const HalfedgeHandle nx = cage.next_halfedge_handle(cage.opposite_halfedge_handle(cage.next_halfedge_handle(h)));
    if (!usable_edge(nx) || std::find(chain.begin(), chain.end(), nx) != chain.end()) break;
    chain.push_back(nx);
    h = nx;
  }
  // Backward (prepend): walk from the start's origin against the direction.
  h = cage.opposite_halfedge_handle(start);
  while (static_cast<int>(chain.size()) < budget && pass_through(h)) {
    const HalfedgeHandle nx = cage.next_halfedge_handle(cage.opposite_halfedge_handle(cage.next_halfedge_handle(h)));
    const HalfedgeHandle fw = cage.opposite_halfedge_handle(nx);
    if (!usable_edge(nx) || std::find(chain.begin(), chain.end(), fw) != chain.end()) break;
    chain.insert(chain.begin(), fw);
    h = nx;
  }
  // Chain ends: a vertex of valence 3 (boundary or interior) is left with two edges, which must be
  // straight so that it can be dissolved; otherwise the chain is shortened. Valence >= 4 ends keep
  // their vertex (interior ones become T-vertices).
  auto remaining_straight = [&](VertexHandle w, EdgeHandle removed) {
    std::vector<Vec3d> d;
    for (auto oh : cage.voh_range(w))
      if (cage.edge_handle(oh) != removed) d.push_back(cage.point(cage.to_vertex_handle(oh)) - cage.point(w));
    if (d.size() != 2 || d[0].norm() <= 0 || d[1].norm() <= 0) return false;
    const double ang = std::acos(std::clamp(OpenMesh::dot(d[0], d[1]) / (d[0].norm() * d[1].norm()), -1.0, 1.0));
    return std::abs(ang / kDeg - 180.0) <= o.corners.flat_tolerance_deg;
  };
  bool dissolve_start = false, dissolve_end = false;
  while (!chain.empty()) {
    const VertexHandle w = cage.to_vertex_handle(chain.back());
    if (cage.valence(w) != 3) break;
    if (remaining_straight(w, cage.edge_handle(chain.back()))) {
      dissolve_end = true;
      break;
    }
    chain.pop_back();
  }
  while (!chain.empty()) {
    const VertexHandle w = cage.from_vertex_handle(chain.front());
    if (cage.valence(w) != 3) break;
    if (remaining_straight(w, cage.edge_handle(chain.front()))) {
      dissolve_start = true;
      break;
    }
    chain.erase(chain.begin());
  }
  if (chain.empty()) return 0;
  EdgeSequence seq;
  seq.halfedges = chain;
  seq.end_is_boundary = dissolve_end;  // "dissolve the end": remove_sequence checks flatness again
  const SequenceStart first = dissolve_start ? SequenceStart::Dissolve : SequenceStart::Keep;
  return remove_sequence(cage, geo, seq, first, o.corners);
}
int insert_sequence(PolyMesh& cage, CageGeometry& geo, int budget, const AdjustOptions& o, std::vector<char>& tried) {
  for (;;) {
    const int r = insert_sequence_once(cage, geo, budget, o, tried);
    if (r != 0) return std::max(r, 0);
  }
}

int remove_chain(PolyMesh& cage, CageGeometry& geo, int budget, const AdjustOptions& o, std::vector<char>& tried) {
  for (;;) {
    const int r = remove_chain_once(cage, geo, budget, o, tried);
    if (r != 0) return std::max(r, 0);
  }
}
}  // namespace

AdjustStats adjust_face_count(PolyMesh& cage, const SurfaceIndex& M, int target, const AdjustOptions& o) {
  AdjustStats st;
  st.target = target;
  st.faces_before = st.faces_after = static_cast<int>(cage.n_faces());
  if (target <= 0) return st;
  if (!(o.skip_beyond >= 0)) throw UsageError("adjust_face_count: skip_beyond must be >= 0");
  if (o.skip_beyond > 0 && std::abs(st.faces_before - target) > o.skip_beyond * target) {
    st.skipped = true;
    st.within_tolerance = std::abs(st.faces_before - target) <= o.tolerance * target;
    return st;
  }
  CageGeometry geo(cage, &M);
  const int max_change = std::max(1, static_cast<int>(o.max_adjust_fraction * st.faces_before));
  const int aim = static_cast<int>(std::floor(o.aim * target));
  std::vector<char> tried;
  int changed = 0;
  for (int guard = 0; guard < 100000; ++guard) {
    check_interrupt();
    int live = 0;  // n_faces() counts deleted faces until garbage collection
    for (auto f : cage.faces()) live += cage.status(f).deleted() ? 0 : 1;
    const int diff = target - live;
    if (std::abs(diff) <= aim || changed >= max_change) break;
    const int budget = std::min(std::abs(diff), max_change - changed);
    int delta = 0;
    if (diff > 0) {
      delta = insert_sequence(cage, geo, budget, o, tried);
      if (delta > 0) ++st.sequences_inserted;
    } else {
      // Prefer removing existing T-vertex sequences (shortest first); then chains of small quads.
      std::vector<std::pair<int, int>> seqs;  // (length, start vertex)
      for (const TVertex& t : find_t_vertices(geo, o.corners)) {
        if (geo.on_feature(t.vertex)) continue;
        const EdgeSequence s = trace_sequence(geo, t, o.corners);
        if (s.end_is_t && static_cast<int>(s.halfedges.size()) <= budget)
          seqs.push_back({static_cast<int>(s.halfedges.size()), t.vertex.idx()});
      }
      std::sort(seqs.begin(), seqs.end());
      for (const auto& [len, vi] : seqs) {
        TVertex t;
        if (!is_t_vertex(geo, VertexHandle(vi), o.corners, &t)) continue;
        const EdgeSequence s = trace_sequence(geo, t, o.corners);
        if (!s.end_is_t) continue;
        delta = remove_sequence(cage, geo, s, SequenceStart::Dissolve, o.corners);
        if (delta > 0) {
          ++st.sequences_removed;
          break;
        }
      }
      if (delta == 0) {
        delta = remove_chain(cage, geo, budget, o, tried);
        if (delta > 0) ++st.pairs_merged;
      }
    }
    if (delta == 0) break;
    changed += delta;
    geo.invalidate();
  }
  dissolve_valence2_vertices(cage, geo, o.corners);
  cage.garbage_collection();
  st.faces_after = static_cast<int>(cage.n_faces());
  st.within_tolerance = std::abs(st.faces_after - target) <= o.tolerance * target;
  return st;
}

}  // namespace qc
