// Fold repair: merges or moves away the faces that are flipped against M (ours, see fold_repair.h).
#include "remesh/post/fold_repair.h"

#include "core/errors.h"
#include "core/geometry.h"
#include "core/parallel.h"
#include "remesh/post/cage_geometry.h"
#include "remesh/post/diagonal_collapse.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace qc {

namespace {

/// flipped_against with the query started at a face of M near f (CageGeometry::surface_face: the
/// cage's prop::kSurfaceLocation, which the quad extraction copies from M'; the answer does not
/// depend on it). Each repair pass tests every face; without a start each test would be a whole
/// BVH descent.
bool is_flipped(const CageGeometry& geo, const SurfaceIndex& M, FaceHandle f) {
  return flipped_against(M, face_polygon(geo.cage(), f), geo.surface_face(f)) == 1;
}

/// The flipped faces of the cage in face order, tested in parallel (each test reads the cage and M).
std::vector<FaceHandle> flipped_faces(const PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M, int threads) {
  std::vector<char> flag(cage.n_faces(), 0);
  parallel_for(threads, static_cast<int>(cage.n_faces()), [&](int i) {
    const FaceHandle f(i);
    flag[static_cast<std::size_t>(i)] = !cage.status(f).deleted() && is_flipped(geo, M, f) ? 1 : 0;
  });
  std::vector<FaceHandle> out;
  for (auto f : cage.faces())
    if (flag[static_cast<std::size_t>(f.idx())]) out.push_back(f);
  return out;
}

/// f's polygon after the collapse of halfedge h (from(h) into to(h)): from(h) replaced by to(h),
/// repeated corners dropped. Empty when a corner would appear twice apart (not simple).
std::vector<Vec3d> collapsed_polygon(const PolyMesh& m, FaceHandle f, HalfedgeHandle h) {
  const VertexHandle a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
  std::vector<VertexHandle> vs;
  for (auto v : m.fv_range(f)) {
    const VertexHandle w = v == a ? b : v;
    if (vs.empty() || vs.back() != w) vs.push_back(w);
  }
  while (vs.size() > 1 && vs.front() == vs.back()) vs.pop_back();
  if (has_repeated_vertex(vs)) return {};
  return loop_polygon(m, vs);
}

/// Collapses halfedge h (from-vertex into to-vertex, which stays) when OpenMesh allows it, a
/// triangle beside the edge (which disappears) leaves its third corner its minimum valence, and no
/// face around the kept vertex is flipped or degenerate afterwards (tested on the polygons first).
bool collapse_if_sound(PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M, HalfedgeHandle h) {
  const VertexHandle a = cage.from_vertex_handle(h), b = cage.to_vertex_handle(h);
  bool ok = cage.is_collapse_ok(h);
  // The faces on either side of the edge lose a corner; a triangle disappears and its third
  // corner loses an edge.
  for (HalfedgeHandle k : {h, cage.opposite_halfedge_handle(h)}) {
    const FaceHandle g = cage.face_handle(k);
    if (!ok || !g.is_valid()) continue;
    if (cage.valence(g) == 3) {
      const VertexHandle c = cage.to_vertex_handle(cage.next_halfedge_handle(k));
      ok = static_cast<int>(cage.valence(c)) - 1 >= min_valence(cage, c);
    }
  }
  if (!ok) return false;
  std::vector<FaceHandle> around;
  for (auto g : cage.vf_range(a)) around.push_back(g);
  for (auto g : cage.vf_range(b)) around.push_back(g);
  std::sort(around.begin(), around.end());
  around.erase(std::unique(around.begin(), around.end()), around.end());
  for (FaceHandle g : around) {
    const bool on_edge = g == cage.face_handle(h) || g == cage.face_handle(cage.opposite_halfedge_handle(h));
    const std::vector<Vec3d> p = collapsed_polygon(cage, g, h);
    if (on_edge && cage.valence(g) == 3 && p.size() == 2) continue;  // the triangle disappears
    if (p.size() < 3 || !(newell_normal(p).norm() > 0) || flipped_against(M, p, geo.surface_face(g)) != 0) {
      ok = false;
      break;
    }
  }
  if (!ok) return false;
  cage.collapse(h);
  return true;
}

/// Which edges collapse_flipped may collapse.
enum class CollapseEdges {
  Free,         // no feature edge, its from-vertex free
  AlongCurves,  // a feature or boundary edge whose from-vertex lies inside that curve (exactly two
                // feature or boundary edges at it, no corner): the curve loses a vertex, keeps its ends
  AlongCurveEnds,  // the same with CurveVertices::AndEnds (a kink or an end of the curve goes)
};

/// Which vertices of a feature or boundary curve may slide along it or collapse into a neighbour.
enum class CurveVertices {
  Inside,    // no corner, exactly two curve edges
  AndEnds,   // also corners and ends with one or two curve edges (a crease kink or end shorter than
             // the cage's faces): only where the inside vertices could not unflip the face
};

/// Whether v, an end of curve edge e, may slide along e or collapse along it under `which`.
bool on_curve(const CageGeometry& geo, VertexHandle v, EdgeHandle e, CurveVertices which) {
  const int degree = geo.feature_degree(v);
  if (which == CurveVertices::Inside ? geo.feature_kind_prop(v) == 2 || degree != 2 : degree < 1 || degree > 2)
    return false;
  return geo.is_feature(e);
}

/// A free vertex: interior and on no feature; the moves of step 2 and the plain collapse take it.
bool is_free(const PolyMesh& cage, const CageGeometry& geo, VertexHandle v) {
  return !cage.is_boundary(v) && geo.feature_kind_prop(v) == 0;
}

/// No T-vertex (prop::kTVertex, when the cage has it).
bool not_t_vertex(const PolyMesh& cage, VertexHandle v) {
  OpenMesh::VPropHandleT<bool> tvert;
  return !cage.get_property_handle(tvert, prop::kTVertex) || !cage.property(tvert, v);
}

/// Whether halfedge h may collapse (from-vertex into to-vertex) under `which`: no T-vertex at
/// either end, and for CollapseEdges::Free no feature edge with a free from-vertex, else a curve
/// edge whose from-vertex on_curve admits.
bool collapsible(const PolyMesh& cage, const CageGeometry& geo, HalfedgeHandle h, CollapseEdges which) {
  const VertexHandle a = cage.from_vertex_handle(h), b = cage.to_vertex_handle(h);
  const EdgeHandle e = cage.edge_handle(h);
  const bool admitted = which == CollapseEdges::Free
                            ? !geo.is_feature(e) && is_free(cage, geo, a)
                            : on_curve(geo, a, e,
                                       which == CollapseEdges::AlongCurves ? CurveVertices::Inside
                                                                           : CurveVertices::AndEnds);
  return admitted && not_t_vertex(cage, a) && not_t_vertex(cage, b);
}

/// 6. Diagonal collapse: f a quad with a free corner a (no T-vertex) opposite a free corner c, its
/// other two corners of valence >= 4: a merges into c at the closest point of M to their midpoint
/// (collapse_quad_diagonal), kept when no face around c is flipped or degenerate. A quad standing
/// between two valence-3 corners across a knot of singularities has no vertex whose move unflips
/// it, and its merge leaves a face across the knot.
bool collapse_flipped_diagonal(PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M, FaceHandle f) {
  if (cage.valence(f) != 4) return false;
  VertexHandle v[4];
  int i = 0;
  for (auto w : cage.fv_range(f)) v[i++] = w;
  for (int s = 0; s < 2; ++s) {
    const VertexHandle a = v[s], c = v[s + 2];
    if (!is_free(cage, geo, a) || !is_free(cage, geo, c) || !not_t_vertex(cage, a) || !not_t_vertex(cage, c) ||
        cage.valence(v[s + 1]) < 4 || cage.valence(v[(s + 3) % 4]) < 4)
      continue;
    const Vec3d p = M.closest_from(0.5 * (cage.point(a) + cage.point(c)), geo.surface_face(c)).point;
    const bool kept = collapse_quad_diagonal(cage, f, a, p, [&] {
      for (auto g : cage.vf_range(c)) {
        const std::vector<Vec3d> poly = face_polygon(cage, g);
        if (!(newell_normal(poly).norm() > 0) || flipped_against(M, poly, geo.surface_face(c)) == 1) return false;
      }
      return true;
    });
    if (kept) return true;
    // Undone: the faces were rebuilt under new handles; the quad is the one at c holding a.
    f = FaceHandle();
    for (auto g : cage.vf_range(c))
      for (auto w : cage.fv_range(g))
        if (w == a && cage.valence(g) == 4) f = g;
    if (!f.is_valid()) return false;
  }
  return false;
}

/// 3. Collapse: an edge of f that collapsible admits goes into its to-vertex, which stays where it
/// is, when collapse_if_sound allows it.
bool collapse_flipped(PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M, FaceHandle f,
                      CollapseEdges which) {
  std::vector<HalfedgeHandle> hs;
  for (auto h : cage.fh_range(f)) hs.push_back(h);
  for (HalfedgeHandle h0 : hs)
    for (HalfedgeHandle h : {h0, cage.opposite_halfedge_handle(h0)})
      if (collapsible(cage, geo, h, which) && collapse_if_sound(cage, geo, M, h)) return true;
  return false;
}

/// Which edges best_merge may remove.
enum class MergeEdges { NotFeatures, AlsoCreases };

/// 1. Merge: the edge of f whose removal merges f with its neighbour into a face that is not
/// flipped, simple, of at most max_vertices vertices, leaving both end vertices their minimum
/// valence; of those, the merged face closest to a quad, then the one agreeing best with M.
/// Boundary edges never; tagged feature edges with MergeEdges::AlsoCreases only. Invalid if none.
HalfedgeHandle best_merge(const PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M, FaceHandle f,
                          int max_vertices, MergeEdges which) {
  HalfedgeHandle best;
  int best_size_dev = 0;
  double best_agree = 0;
  for (auto h : cage.fh_range(f)) {
    const EdgeHandle e = cage.edge_handle(h);
    if (cage.is_boundary(e) || (geo.is_feature(e) && which == MergeEdges::NotFeatures)) continue;
    const VertexHandle a = cage.from_vertex_handle(h), b = cage.to_vertex_handle(h);
    if (static_cast<int>(cage.valence(a)) - 1 < min_valence(cage, a) ||
        static_cast<int>(cage.valence(b)) - 1 < min_valence(cage, b))
      continue;
    const std::vector<VertexHandle> cyc = merged_pair_corners(cage, h);
    if (cyc.size() < 3 || static_cast<int>(cyc.size()) > max_vertices) continue;
    const std::vector<Vec3d> p = loop_polygon(cage, cyc);
    const double agree = orientation_against(M, p, geo.surface_face(f));
    if (!(agree >= 0)) continue;  // flipped, or the test does not apply
    const int size_dev = std::abs(static_cast<int>(cyc.size()) - 4);
    if (!best.is_valid() || size_dev < best_size_dev || (size_dev == best_size_dev && agree > best_agree)) {
      best = h;
      best_size_dev = size_dev;
      best_agree = agree;
    }
  }
  return best;
}

/// Moves the vertices vs to the positions to together when that strictly lowers the number of
/// flipped faces around them, flips none that was not and leaves none degenerate; else puts them
/// back. Returns whether they moved.
bool try_move(PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M, const std::vector<VertexHandle>& vs,
              const std::vector<Vec3d>& to) {
  std::vector<FaceHandle> around;
  for (VertexHandle v : vs)
    for (auto g : cage.vf_range(v)) around.push_back(g);
  std::sort(around.begin(), around.end());
  around.erase(std::unique(around.begin(), around.end()), around.end());
  std::vector<bool> was_flipped;
  int before = 0, after = 0;
  for (FaceHandle g : around) {
    was_flipped.push_back(is_flipped(geo, M, g));
    before += was_flipped.back() ? 1 : 0;
  }
  std::vector<Vec3d> old;
  for (std::size_t i = 0; i < vs.size(); ++i) old.push_back(cage.point(vs[i])), cage.set_point(vs[i], to[i]);
  bool ok = true;
  for (std::size_t i = 0; i < around.size() && ok; ++i) {
    const std::vector<Vec3d> p = face_polygon(cage, around[i]);
    const bool now = flipped_against(M, p, geo.surface_face(around[i])) == 1;
    after += now ? 1 : 0;
    if ((now && !was_flipped[i]) || !(newell_normal(p).norm() > 0)) ok = false;
  }
  if (ok && after < before) return true;
  for (std::size_t i = 0; i < vs.size(); ++i) cage.set_point(vs[i], old[i]);
  return false;
}

/// Whether move_corners may also move all of a face's corners together.
enum class Corners { OneByOne, AlsoTogether };

/// The first movable corner v of f whose move to target(v, to) passes try_move; else, with
/// Corners::AlsoTogether, all movable corners to their targets at once. target returns false
/// where it has no position for v. Returns whether anything moved.
template <class Movable, class Target>
bool move_corners(PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M, FaceHandle f,
                  const Movable& movable, const Target& target, Corners corners) {
  std::vector<VertexHandle> vs;
  std::vector<Vec3d> to;
  for (auto v : cage.fv_range(f)) {
    Vec3d q;
    if (!movable(v) || !target(v, q) || q == cage.point(v)) continue;
    if (try_move(cage, geo, M, {v}, {q})) return true;
    vs.push_back(v), to.push_back(q);
  }
  return corners == Corners::AlsoTogether && vs.size() > 1 && try_move(cage, geo, M, vs, to);
}

/// The slides of move_flipped: a corner of f that `which` admits (and, for AndEnds, that Inside
/// did not) moves along its curve edge to a curve neighbour, half then a quarter of the way,
/// projected onto M, kept by try_move's test.
bool slide_along_curves(PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M, FaceHandle f,
                        CurveVertices which) {
  for (double t : {0.5, 0.25})
    for (int side = 0; side < 2; ++side) {
      // The curve neighbour across v's side-th curve edge, when that edge may be slid along.
      auto curve_neighbour = [&](VertexHandle v, VertexHandle& to) {
        int k = 0;
        for (auto h : cage.voh_range(v)) {
          const EdgeHandle e = cage.edge_handle(h);
          if (!geo.is_feature(e) || k++ != side) continue;
          to = cage.to_vertex_handle(h);
          return on_curve(geo, v, e, which) &&
                 (which == CurveVertices::Inside || !on_curve(geo, v, e, CurveVertices::Inside));
        }
        return false;
      };
      auto any = [](VertexHandle) { return true; };  // target admits the curve vertices
      auto target = [&](VertexHandle v, Vec3d& to) {
        VertexHandle b;
        if (!curve_neighbour(v, b)) return false;
        to = M.closest(cage.point(v) + t * (cage.point(b) - cage.point(v))).point;
        return true;
      };
      if (move_corners(cage, geo, M, f, any, target, Corners::OneByOne)) return true;
    }
  return false;
}

/// 4. Untangle flipped face f: its free corners and their free neighbours move together, Jacobi
/// steps (at most kUntangleSteps) toward the mean of each one's neighbours projected onto M (a
/// ring turned over with the face, which no single vertex's move undoes), kept after the first
/// step that passes try_move.
constexpr int kUntangleSteps = 10;
bool untangle(PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M, FaceHandle f) {
  std::vector<VertexHandle> vs;
  for (auto v : cage.fv_range(f)) {
    if (is_free(cage, geo, v)) vs.push_back(v);
    for (auto u : cage.vv_range(v))
      if (is_free(cage, geo, u)) vs.push_back(u);
  }
  std::sort(vs.begin(), vs.end());
  vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
  if (vs.empty()) return false;
  std::vector<Vec3d> pos(vs.size());
  for (size_t i = 0; i < vs.size(); ++i) pos[i] = cage.point(vs[i]);
  auto at = [&](VertexHandle u) {
    const auto it = std::lower_bound(vs.begin(), vs.end(), u);
    return it != vs.end() && *it == u ? pos[static_cast<size_t>(it - vs.begin())] : cage.point(u);
  };
  for (int step = 0; step < kUntangleSteps; ++step) {
    std::vector<Vec3d> next(vs.size());
    for (size_t i = 0; i < vs.size(); ++i) {
      Vec3d mean(0, 0, 0);
      int k = 0;
      for (auto u : cage.vv_range(vs[i])) mean += at(u), ++k;
      next[i] = k >= 3 ? M.closest(mean / static_cast<double>(k)).point : pos[i];
    }
    pos = next;
    if (try_move(cage, geo, M, vs, pos)) return true;
  }
  return false;
}

/// 2. Move for flipped face f: a free corner to the projected mean of its neighbours; else free
/// corners onto the sheet of M that faces as f does (one, else all together); else a corner on a
/// feature or boundary curve slid along it (slide_along_curves: vertices inside a curve first,
/// then its kinks and ends). Returns whether a vertex moved.
bool move_flipped(PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M, FaceHandle f) {
  auto movable = [&](VertexHandle v) { return is_free(cage, geo, v); };
  if (move_corners(cage, geo, M, f, movable, [&](VertexHandle v, Vec3d& to) {
        Vec3d mean(0, 0, 0);
        int k = 0;
        for (auto u : cage.vv_range(v)) mean += cage.point(u), ++k;
        if (k < 3) return false;
        to = M.closest(mean / static_cast<double>(k)).point;
        return true;
      }, Corners::OneByOne))
    return true;
  const Vec3d n = newell_normal(face_polygon(cage, f));
  double reach = 0;
  for (auto h : cage.fh_range(f)) reach = std::max(reach, cage.calc_edge_length(h));
  if (move_corners(cage, geo, M, f, movable, [&](VertexHandle v, Vec3d& to) {
        const ClosestPoint c = M.closest_facing(cage.point(v), n, reach);
        if (!c.location.face.is_valid()) return false;
        to = c.point;
        return true;
      }, Corners::AlsoTogether))
    return true;
  return slide_along_curves(cage, geo, M, f, CurveVertices::Inside) ||
         slide_along_curves(cage, geo, M, f, CurveVertices::AndEnds);
}

}  // namespace

FoldRepairStats repair_folds(PolyMesh& cage, const SurfaceIndex& M, const FoldRepairOptions& o) {
  if (o.max_merged_vertices < 3 || o.max_passes < 0 || o.threads < 0)
    throw UsageError("repair_folds: max_merged_vertices must be >= 3, max_passes and threads >= 0");
  const int threads = resolve_threads(o.threads);
  FoldRepairStats st;
  if (M.num_triangles() == 0) return st;
  const CageGeometry geo(cage, &M);  // feature tests and surface_face (no vertex normals are used)
  bool removed = false;
  // The flipped faces of the last scan, when nothing changed since (the count is the same after
  // a garbage collection: the test does not depend on handles), else -1.
  int unchanged_count = -1;
  for (int pass = 0; pass < o.max_passes; ++pass) {
    const std::vector<FaceHandle> flipped = flipped_faces(cage, geo, M, threads);
    if (pass == 0) st.flipped_before = static_cast<int>(flipped.size());
    unchanged_count = static_cast<int>(flipped.size());
    bool changed = false;
    for (FaceHandle f : flipped) {
      if (cage.status(f).deleted() || !is_flipped(geo, M, f)) continue;
      // 1. Merge with a neighbour across one of f's edges.
      HalfedgeHandle best = best_merge(cage, geo, M, f, o.max_merged_vertices, MergeEdges::NotFeatures);
      if (best.is_valid() && cage.is_simple_link(cage.edge_handle(best))) {
        cage.remove_edge(cage.edge_handle(best));
        removed = changed = true;
        ++st.merged;
        continue;
      }
      // 2. Move one of its vertices.
      const bool moved = move_flipped(cage, geo, M, f);
      if (moved) {
        ++st.moved;
        changed = true;
      }
      if (!moved && o.collapse &&
          (collapse_flipped(cage, geo, M, f, CollapseEdges::Free) ||
           collapse_flipped(cage, geo, M, f, CollapseEdges::AlongCurves) ||
           collapse_flipped(cage, geo, M, f, CollapseEdges::AlongCurveEnds))) {
        ++st.collapsed;
        removed = changed = true;
        continue;
      }
      if (moved) continue;
      // 4. Relax the free vertices around f together.
      if (untangle(cage, geo, M, f)) {
        ++st.untangled;
        changed = true;
        continue;
      }
      // 5. Merge across a crease edge (the crease loses it) where nothing else unflips f.
      best = best_merge(cage, geo, M, f, o.max_merged_vertices, MergeEdges::AlsoCreases);
      if (best.is_valid() && cage.is_simple_link(cage.edge_handle(best))) {
        cage.remove_edge(cage.edge_handle(best));
        removed = changed = true;
        ++st.merged_across_creases;
        continue;
      }
      // 6. Merge two opposite corners of a flipped quad (an undone try rebuilds f's faces).
      if (o.diagonal_collapse && collapse_flipped_diagonal(cage, geo, M, f)) {
        ++st.diagonals;
        changed = true;
      }
      removed = removed || cage.status(f).deleted();
    }
    if (!changed) break;
    unchanged_count = -1;
  }
  if (removed) cage.garbage_collection();
  st.flipped_after = unchanged_count >= 0 ? unchanged_count : static_cast<int>(flipped_faces(cage, geo, M, threads).size());
  return st;
}

namespace {
/// The vertices of every face bad(f) names go back to `before` where they moved; repeated for the
/// faces that this makes bad, until none or max_passes. Returns the vertices put back.
/// Face f's corner positions, now or (old) as in `before`.
std::vector<Vec3d> corners_at(const PolyMesh& cage, FaceHandle f, const std::vector<Vec3d>& before, bool old) {
  std::vector<Vec3d> p;
  for (auto v : cage.fv_range(f)) p.push_back(old ? before[v.idx()] : cage.point(v));
  return p;
}

template <class Bad>
int put_back(PolyMesh& cage, const std::vector<Vec3d>& before, int max_passes, Bad&& bad) {
  int restored = 0;
  for (int pass = 0; pass < max_passes; ++pass) {
    std::vector<VertexHandle> back;
    for (auto f : cage.faces()) {
      if (!bad(f)) continue;
      for (auto v : cage.fv_range(f))
        if (cage.point(v) != before[v.idx()]) back.push_back(v);
    }
    if (back.empty()) break;
    for (VertexHandle v : back)
      if (cage.point(v) != before[v.idx()]) {
        cage.set_point(v, before[v.idx()]);
        ++restored;
      }
  }
  return restored;
}
}  // namespace

int undo_flipping_moves(PolyMesh& cage, const SurfaceIndex& M, const std::vector<Vec3d>& before, int max_passes) {
  if (before.size() != cage.n_vertices()) throw std::invalid_argument("undo_flipping_moves: one position per vertex");
  auto polygon_at = [&](FaceHandle f, bool old) { return corners_at(cage, f, before, old); };
  // Faces of M near each cage face start the queries (the answer does not depend on them).
  const CageGeometry geo(cage, &M);
  std::vector<char> was_flipped(cage.n_faces(), 0);
  for (auto f : cage.faces())
    was_flipped[f.idx()] = flipped_against(M, polygon_at(f, /*old=*/true), geo.surface_face(f)) == 1;
  return put_back(cage, before, max_passes, [&](FaceHandle f) {
    return !was_flipped[f.idx()] && flipped_against(M, polygon_at(f, /*old=*/false), geo.surface_face(f)) == 1;
  });
}

int undo_sagging_moves(PolyMesh& cage, const SurfaceIndex& M, const std::vector<Vec3d>& before, double max_distance,
                       double max_growth, int max_passes) {
  if (before.size() != cage.n_vertices()) throw std::invalid_argument("undo_sagging_moves: one position per vertex");
  if (!(max_distance > 0) || M.num_triangles() == 0) return 0;
  const CageGeometry geo(cage, &M);
  // Face f's tested points, with the current positions or those of `before`.
  auto points = [&](FaceHandle f, bool old) {
    const std::vector<Vec3d> p = corners_at(cage, f, before, old);
    std::vector<Vec3d> out;
    Vec3d c(0, 0, 0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      c += p[i];
      const Vec3d& a = p[i];
      const Vec3d& b = p[(i + 1) % p.size()];
      for (double t : {0.25, 0.5, 0.75}) out.push_back(a + t * (b - a));
    }
    out.push_back(c / static_cast<double>(p.size()));
    return out;
  };
  // The largest distance to M over those points (the cheap test first: all within max_distance).
  auto sag = [&](FaceHandle f, bool old) {
    const FaceHandle hint = geo.surface_face(f);
    double d = 0;
    for (const Vec3d& q : points(f, old)) d = std::max(d, M.closest_from(q, hint).distance);
    return d;
  };
  auto near = [&](FaceHandle f) {
    const FaceHandle hint = geo.surface_face(f);
    for (const Vec3d& q : points(f, /*old=*/false))
      if (!M.within_from(q, max_distance, hint)) return false;
    return true;
  };
  std::vector<double> sag_before(cage.n_faces(), -1.0);
  return put_back(cage, before, max_passes, [&](FaceHandle f) {
    bool moved = false;
    for (auto v : cage.fv_range(f)) moved = moved || cage.point(v) != before[v.idx()];
    if (!moved || near(f)) return false;
    if (sag_before[f.idx()] < 0) sag_before[f.idx()] = sag(f, /*old=*/true);
    const double now = sag(f, /*old=*/false);
    return now > max_distance && now > max_growth * sag_before[f.idx()];
  });
}

std::vector<FaceHandle> flipped_faces(const PolyMesh& cage, const SurfaceIndex& M, int threads) {
  if (M.num_triangles() == 0) return {};
  const CageGeometry geo(cage, &M);
  return flipped_faces(cage, geo, M, resolve_threads(threads));
}

int collapse_thin_faces(PolyMesh& cage, const SurfaceIndex& M, const std::vector<FaceHandle>& faces,
                        double max_thinness) {
  if (!(max_thinness >= 0)) throw UsageError("collapse_thin_faces: max_thinness must be >= 0");
  if (M.num_triangles() == 0) return 0;
  const CageGeometry geo(cage, &M);
  auto thinness = [&](FaceHandle f) {
    const std::vector<Vec3d> p = face_polygon(cage, f);
    double diameter2 = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) diameter2 = std::max(diameter2, (p[i] - p[j]).sqrnorm());
    return diameter2 > 0 ? 0.5 * newell_normal(p).norm() / diameter2 : 0.0;
  };
  // The from-vertex may go: free, or inside a feature or boundary curve along that curve.
  auto may_go = [&](HalfedgeHandle h) {
    return collapsible(cage, geo, h, CollapseEdges::Free) || collapsible(cage, geo, h, CollapseEdges::AlongCurves);
  };
  std::vector<std::pair<double, int>> thin;
  for (FaceHandle f : faces)
    if (f.is_valid() && !cage.status(f).deleted())
      if (const double t = thinness(f); t < max_thinness) thin.push_back({t, f.idx()});
  std::sort(thin.begin(), thin.end());
  thin.erase(std::unique(thin.begin(), thin.end()), thin.end());
  int collapsed = 0;
  for (const auto& [t0, fi] : thin) {
    const FaceHandle f(fi);
    // Shortest edges first, until the face is gone or no longer thin.
    for (int round = 0; round < 8 && !cage.status(f).deleted() && thinness(f) < max_thinness; ++round) {
      std::vector<std::pair<double, HalfedgeHandle>> hs;
      for (auto h : cage.fh_range(f)) hs.push_back({cage.calc_edge_length(h), h});
      std::stable_sort(hs.begin(), hs.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
      bool done = false;
      for (std::size_t i = 0; i < hs.size() && !done; ++i)
        for (HalfedgeHandle h : {hs[i].second, cage.opposite_halfedge_handle(hs[i].second)})
          if (may_go(h) && collapse_if_sound(cage, geo, M, h)) {
            done = true;
            break;
          }
      if (!done) break;
      ++collapsed;
    }
  }
  if (collapsed > 0) cage.garbage_collection();
  return collapsed;
}

}  // namespace qc
