#include "remesh/post/t_chains.h"

#include "core/geometry.h"
#include "core/progress.h"
#include "core/stopwatch.h"
#include "remesh/post/t_vertices.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace qc {

namespace {

enum class ChainEnd { None, Met, Boundary, Triangle };

struct Chain {
  ChainEnd end = ChainEnd::None;
  int added = 0;
  std::vector<SequenceStep> steps;
};

/// Continues t's sequence across convex quads, at most max_faces + 1 splits (one more than
/// allowed, so that a chain over the limit is seen as such).
Chain run_chain(PolyMesh& cage, CageGeometry& geo, const TVertex& t, const TExtendOptions& eo, int max_faces) {
  Chain c;
  bool met = false, boundary = false;
  int blocked = 0;
  c.added = extend_one_sequence(cage, geo, t, eo, max_faces + 1, &met, &boundary, &c.steps, &blocked);
  if (met) c.end = ChainEnd::Met;
  else if (boundary) c.end = ChainEnd::Boundary;
  else if (blocked == 4 && c.added > 0) c.end = ChainEnd::Triangle;  // three corners and the chain's end
  return c;
}

void undo(PolyMesh& cage, CageGeometry& geo, const Chain& c) {
  undo_sequence_steps(cage, c.steps);
  geo.invalidate();
}

/// Does a face the chain split lie flipped against M (a new vertex projected onto another sheet
/// of a thin part)?
bool folds(const PolyMesh& cage, const SurfaceIndex& M, const Chain& c) {
  for (const SequenceStep& s : c.steps) {
    const HalfedgeHandle h = cage.halfedge_handle(s.edge, 0);
    for (const HalfedgeHandle g : {h, cage.opposite_halfedge_handle(h)}) {
      const FaceHandle f = cage.face_handle(g);
      if (f.is_valid() && flipped_against(M, face_polygon(cage, f)) == 1) return true;
    }
  }
  return false;
}

bool acceptable(const PolyMesh& cage, const SurfaceIndex& M, const Chain& c, int max_faces) {
  return c.end != ChainEnd::None && c.added <= max_faces && !folds(cage, M, c);
}
}  // namespace

TChainStats resolve_t_chains(PolyMesh& cage, const SurfaceIndex& M, const TChainOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  TChainStats st;
  cage.garbage_collection();
  CageGeometry geo(cage, &M);
  TExtendOptions eo;
  eo.corners = o.corners;
  eo.through = SequenceFaces::ConvexQuads;
  eo.close_fraction = o.close_fraction;
  const double faces = static_cast<double>(cage.n_faces());
  st.max_faces = std::max(o.min_faces, static_cast<int>(std::lround(o.max_faces_per_sqrt_faces * std::sqrt(faces))));
  const int budget = static_cast<int>(o.max_added_fraction * faces);

  const std::vector<TVertex> ts = find_t_vertices(geo, o.corners);
  st.t_vertices_before = static_cast<int>(ts.size());
  // Each chain measured alone on the cage as it is, then undone: (faces it splits, vertex).
  std::vector<std::pair<int, int>> order;
  for (const TVertex& t0 : ts) {
    check_interrupt();
    TVertex t;  // its halfedges again: an undone chain leaves other handles for its faces
    if (geo.on_feature(t0.vertex) || !is_t_vertex(geo, t0.vertex, o.corners, &t)) continue;
    const Chain c = run_chain(cage, geo, t, eo, st.max_faces);
    const bool acceptable_now = acceptable(cage, M, c, st.max_faces);
    undo(cage, geo, c);
    if (acceptable_now) order.emplace_back(c.added, t.vertex.idx());
  }
  std::sort(order.begin(), order.end());
  for (const auto& [measured, vi] : order) {
    check_interrupt();
    if (st.faces_added + measured > budget) break;
    TVertex t;  // an earlier chain may have met it, or changed its face
    const VertexHandle v = cage.vertex_handle(vi);
    if (!is_t_vertex(geo, v, o.corners, &t)) continue;
    const Chain c = run_chain(cage, geo, t, eo, st.max_faces);
    if (!acceptable(cage, M, c, st.max_faces) || st.faces_added + c.added > budget) {
      undo(cage, geo, c);
      continue;
    }
    ++st.chains;
    st.met += c.end == ChainEnd::Met ? 1 : 0;
    st.to_boundary += c.end == ChainEnd::Boundary ? 1 : 0;
    st.to_triangle += c.end == ChainEnd::Triangle ? 1 : 0;
    st.faces_added += c.added;
  }
  cage.garbage_collection();
  st.t_vertices_after = tag_t_vertices(cage, &M, o.corners);
  st.seconds = seconds_since(start);
  return st;
}

}  // namespace qc
