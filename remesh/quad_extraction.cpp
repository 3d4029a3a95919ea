// Quad extraction (paper §3.4): the passes of quad_extraction.h as the steps of one Extractor.
#include "remesh/quad_extraction.h"

#include "remesh/face_loop.h"
#include "remesh/features.h"
#include "core/geometry.h"
#include "core/stopwatch.h"
#include "core/surface_index.h"
#include "core/constants.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace qc {

namespace {

Vec3d face_normal(const TriMesh& m, FaceHandle f) {
  auto h = m.halfedge_handle(f);
  const Vec3d a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h));
  const Vec3d c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
  return OpenMesh::cross(b - a, c - a);
}

// The state of one extraction: which edges of M' are removed, the merged faces as a union-find
// over the triangles (with their polygon size), and each vertex's remaining edge count. One
// method per pass, run in the order of extract_quads.
class Extractor {
 public:
  Extractor(const TriMesh& m, const std::vector<double>& deviation, const QuadExtractionOptions& o,
            QuadExtractionStats& S);
  void pair_triangles();      // pass 1
  void augment_pairing();     // augmenting paths
  void t_vertex_pentagons();  // pass 2
  void absorb_triangles();    // pass 3
  void assemble(QuadExtractionResult& R);

 private:
  struct Cand {
    double score;
    int edge;
  };

  const TriMesh& m;
  const std::vector<double>& deviation;
  const QuadExtractionOptions& o;
  QuadExtractionStats& S;
  OpenMesh::EPropHandleT<bool> feat;
  bool has_feat = false;
  std::vector<char> removed;   // per edge
  std::vector<int> parent;     // union-find over faces
  std::vector<int> sides;      // per root: polygon size
  std::vector<int> degree;     // per vertex: non-removed incident edges
  std::vector<int> order;      // the diagonals, most deviating first
  std::vector<HalfedgeHandle> L;
  std::vector<double> ang;
  double max_corner = 0, cos_fold = 0;

  bool is_feature(EdgeHandle e) const { return m.is_boundary(e) || (has_feat && m.property(feat, e)); }

  int find(int f) {
    while (parent[f] != f) f = parent[f] = parent[parent[f]];
    return f;
  }

  // Boundary loop of the (merged) face containing halfedge h (h's edge must not be removed).
  bool loop(HalfedgeHandle h, std::vector<HalfedgeHandle>& out, int max_len = 64) const {
    return merged_face_loop(m, h, [&](HalfedgeHandle n) { return removed[m.edge_handle(n).idx()] != 0; }, max_len,
                            out);
  }

  // Corner angles (radians, in [0, 2π)) of a loop, measured around its Newell normal.
  void corner_angles(const std::vector<HalfedgeHandle>& L, std::vector<double>& ang) const {
    const int n = static_cast<int>(L.size());
    Vec3d N(0, 0, 0);
    for (int i = 0; i < n; ++i) {
      const Vec3d& p = m.point(m.from_vertex_handle(L[i]));
      const Vec3d& q = m.point(m.to_vertex_handle(L[i]));
      N += OpenMesh::cross(p, q);
    }
    const double nl = N.norm();
    if (nl > 0) N /= nl;
    ang.resize(n);
    for (int i = 0; i < n; ++i) {
      // corner at from(L[i]): previous vertex from(L[i-1]), next to(L[i])
      ang[i] = corner_angle_in_plane(m.point(m.from_vertex_handle(L[(i + n - 1) % n])),
                                   m.point(m.from_vertex_handle(L[i])), m.point(m.to_vertex_handle(L[i])), N);
    }
  }

  bool distinct(const std::vector<HalfedgeHandle>& L) const {
    for (size_t i = 0; i < L.size(); ++i)
      for (size_t j = i + 1; j < L.size(); ++j)
        if (m.from_vertex_handle(L[i]) == m.from_vertex_handle(L[j])) return false;
    return true;
  }

  bool valence_ok(VertexHandle v) const {
    return degree[v.idx()] - 1 >= (m.is_boundary(v) ? 2 : 3);
  }

  bool unfolded_pair(EdgeHandle e, Vec3d* normal) const;
  bool quad_score(int ei, double& score);
  bool augmentable(int ei, std::vector<signed char>& allowed) const;
  void set_removed(int ei, bool r);
  void rebuild_partition();
  bool absorbable(int tri, const int* edges, int n, int max_sides, std::vector<HalfedgeHandle>& L,
                  std::vector<double>& ang, double& score);
  void add_cage_faces(QuadExtractionResult& R, const std::vector<int>& vmap);
  void add_creases(QuadExtractionResult& R, const std::vector<int>& vmap) const;
};

Extractor::Extractor(const TriMesh& m, const std::vector<double>& deviation, const QuadExtractionOptions& o,
                     QuadExtractionStats& S)
    : m(m), deviation(deviation), o(o), S(S), removed(m.n_edges(), 0), parent(m.n_faces()), sides(m.n_faces(), 3),
      degree(m.n_vertices(), 0) {
  has_feat = m.get_property_handle(feat, prop::kFeatureEdge);
  std::iota(parent.begin(), parent.end(), 0);
  for (auto e : m.edges()) {
    if (m.status(e).deleted()) continue;
    auto h = m.halfedge_handle(e, 0);
    ++degree[m.from_vertex_handle(h).idx()];
    ++degree[m.to_vertex_handle(h).idx()];
  }
  for (auto f : m.faces()) (void)f, ++S.triangles_in;

  const double diag = o.diagonal_min_deg * kPi / 180.0;
  for (auto e : m.edges()) {
    if (m.status(e).deleted() || is_feature(e)) continue;
    if (deviation[e.idx()] > diag) order.push_back(e.idx());
  }
  S.diagonals = static_cast<int>(order.size());
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return deviation[a] > deviation[b]; });

  max_corner = o.max_corner_deg * kPi / 180.0;
  cos_fold = std::cos(o.max_fold_deg * kPi / 180.0);
}

// The two triangles of interior edge e are non-degenerate and folded by less than max_fold_deg;
// *normal (optional) = the normalised sum of their unit normals.
bool Extractor::unfolded_pair(EdgeHandle e, Vec3d* normal) const {
  const Vec3d n0 = face_normal(m, m.face_handle(m.halfedge_handle(e, 0)));
  const Vec3d n1 = face_normal(m, m.face_handle(m.halfedge_handle(e, 1)));
  const double l0 = n0.norm(), l1 = n1.norm();
  if (l0 <= 0 || l1 <= 0 || OpenMesh::dot(n0, n1) < cos_fold * l0 * l1) return false;
  if (normal) *normal = (n0 / l0 + n1 / l1).normalized();
  return true;
}

// Pass 1 score of removing diagonal ei: the merged quad's largest |corner - 90°| plus how far the
// edge is from a perfect diagonal (45°), weighted 0.5. False when the pair is no valid quad.
bool Extractor::quad_score(int ei, double& score) {
  EdgeHandle e(ei);
  HalfedgeHandle h = m.halfedge_handle(e, 0);
  if (!unfolded_pair(e, nullptr)) return false;
  removed[ei] = 1;
  bool ok = loop(m.next_halfedge_handle(h), L) && L.size() == 4 && distinct(L);
  removed[ei] = 0;
  if (!ok) return false;
  corner_angles(L, ang);
  double worst = 0;
  for (double x : ang) {
    if (x >= max_corner) return false;
    worst = std::max(worst, std::abs(x - kPi / 2));
  }
  const double dev = deviation[ei] >= 0 ? deviation[ei] : 0.0;
  score = worst + 0.5 * (kPi / 4 - std::min(dev, kPi / 4));
  return true;
}

// Pass 1: triangle pairs -> quads, as a greedy maximum-weight matching of the triangle pairs
// across the diagonals. Best-scored pairs are merged first, so a good quad is never blocked by a
// poor neighbour that a most-diagonal-first order would take before it.
void Extractor::pair_triangles() {
  std::vector<Cand> cands;
  for (int ei : order) {
    double sc;
    if (quad_score(ei, sc)) cands.push_back({sc, ei});
  }
  std::stable_sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) {
    return a.score != b.score ? a.score < b.score : a.edge < b.edge;
  });
  for (const Cand& c : cands) {
    const int ei = c.edge;
    EdgeHandle e(ei);
    HalfedgeHandle h = m.halfedge_handle(e, 0), g = m.halfedge_handle(e, 1);
    const int f0 = m.face_handle(h).idx(), f1 = m.face_handle(g).idx();
    const int r0 = find(f0), r1 = find(f1);
    if (r0 == r1 || sides[r0] != 3 || sides[r1] != 3) continue;
    VertexHandle a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
    if (!valence_ok(a) || !valence_ok(b)) continue;
    removed[ei] = 1;
    parent[r1] = r0;
    sides[r0] = 4;
    --degree[a.idx()];
    --degree[b.idx()];
    ++S.removed;
  }
}

// May the augmenting paths remove edge ei? Not a feature, deviating at least
// augment_min_deviation_deg, and the pair's quad has every corner within
// augment_max_corner_dev_deg of 90°. `allowed` caches the answer per edge (-1 = not yet asked).
bool Extractor::augmentable(int ei, std::vector<signed char>& allowed) const {
  const double lim = o.augment_max_corner_dev_deg * kPi / 180.0;
  const double aug_min_dev = o.augment_min_deviation_deg * kPi / 180.0;
  if (allowed[ei] >= 0) return allowed[ei] == 1;
  allowed[ei] = 0;
  EdgeHandle e(ei);
  if (is_feature(e) || deviation[ei] < aug_min_dev) return false;
  Vec3d N;
  if (!unfolded_pair(e, &N)) return false;
  // quad a, d, b, c (c opposite in h's face, d in g's face), counter-clockwise
  HalfedgeHandle h = m.halfedge_handle(e, 0), g = m.halfedge_handle(e, 1);
  const VertexHandle a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
  const VertexHandle c = m.to_vertex_handle(m.next_halfedge_handle(h));
  const VertexHandle d = m.to_vertex_handle(m.next_halfedge_handle(g));
  if (c == d) return false;
  const std::array<Vec3d, 4> q = {m.point(a), m.point(d), m.point(b), m.point(c)};
  for (int i = 0; i < 4; ++i)
    if (std::abs(corner_angle_in_plane(q[(i + 3) % 4], q[i], q[(i + 1) % 4], N) - kPi / 2) > lim) return false;
  allowed[ei] = 1;
  return true;
}

void Extractor::set_removed(int ei, bool r) {
  removed[ei] = r ? 1 : 0;
  HalfedgeHandle h = m.halfedge_handle(EdgeHandle(ei), 0);
  const int dlt = r ? -1 : 1;
  degree[m.from_vertex_handle(h).idx()] += dlt;
  degree[m.to_vertex_handle(h).idx()] += dlt;
}

// Rebuilds the face partition (all pairs) from the removed edges.
void Extractor::rebuild_partition() {
  std::iota(parent.begin(), parent.end(), 0);
  std::fill(sides.begin(), sides.end(), 3);
  for (auto e : m.edges())
    if (!m.status(e).deleted() && removed[e.idx()]) {
      const int f0 = m.face_handle(m.halfedge_handle(e, 0)).idx(), f1 = m.face_handle(m.halfedge_handle(e, 1)).idx();
      parent[find(f1)] = find(f0);
      sides[find(f0)] = 4;
    }
}

// Augmenting paths (our addition to §3.4): the dual graph of a closed triangle mesh is cubic and
// bridgeless, so a perfect matching of its triangles exists (Petersen); the greedy pass leaves
// ~10% of them single because their diagonal partner was taken. From each single triangle a
// breadth-first search over alternating paths (an unmatched edge to a neighbour, that
// neighbour's matched edge to its partner, ...) finds the nearest other single triangle and
// re-pairs the triangles along the path, over augmentable() edges only (the greedy pairs are
// preferred, the path is the shortest); a path that would leave a vertex with too low valence is
// undone. No blossom contraction: paths through odd cycles are missed, never wrong.
void Extractor::augment_pairing() {
  const int nf = static_cast<int>(m.n_faces());
  std::vector<int> mate(nf, -1);  // removed edge of a paired triangle
  for (auto e : m.edges())
    if (!m.status(e).deleted() && removed[e.idx()]) {
      mate[m.face_handle(m.halfedge_handle(e, 0)).idx()] = e.idx();
      mate[m.face_handle(m.halfedge_handle(e, 1)).idx()] = e.idx();
    }
  std::vector<signed char> allowed(m.n_edges(), -1);
  auto other_face = [&](int ei, int f) {
    const int f0 = m.face_handle(m.halfedge_handle(EdgeHandle(ei), 0)).idx();
    return f0 == f ? m.face_handle(m.halfedge_handle(EdgeHandle(ei), 1)).idx() : f0;
  };
  std::vector<int> stamp(nf, -1), via(nf, -1), from(nf, -1), queue;
  std::vector<int> added, dropped;
  for (int s0 = 0; s0 < nf; ++s0) {
    if (mate[s0] >= 0 || m.status(FaceHandle(s0)).deleted()) continue;
    queue.assign(1, s0);
    stamp[s0] = s0;
    int found = -1, found_edge = -1, found_from = -1;
    for (size_t qi = 0; qi < queue.size() && found < 0 && queue.size() < 4096; ++qi) {
      const int t = queue[qi];
      for (auto th : m.fh_range(FaceHandle(t))) {
        const int ei = m.edge_handle(th).idx();
        if (ei == mate[t] || m.is_boundary(m.edge_handle(th))) continue;
        const int u = other_face(ei, t);
        if (stamp[u] == s0 || !augmentable(ei, allowed)) continue;
        if (mate[u] < 0) {
          found = u, found_edge = ei, found_from = t;
          break;
        }
        const int w = other_face(mate[u], u);
        if (stamp[w] == s0) continue;
        stamp[u] = stamp[w] = s0;
        via[u] = ei, from[u] = t;  // u reached from t over ei
        from[w] = u;               // w is u's partner
        queue.push_back(w);
      }
    }
    if (found < 0) continue;
    // Re-pair along the path: found_from–found over found_edge, then back to s0.
    added.clear(), dropped.clear();
    int t = found_from, e = found_edge, u = found;
    for (;;) {
      added.push_back(e);
      const int prev_mate = mate[t];
      mate[u] = e;
      mate[t] = e;
      if (t == s0) break;
      dropped.push_back(prev_mate);
      const int pu = from[t];          // t's old partner
      e = via[pu], u = pu, t = from[pu];
    }
    for (int ei : dropped) set_removed(ei, false);
    for (int ei : added) set_removed(ei, true);
    bool ok = true;
    for (int pass = 0; pass < 2 && ok; ++pass)
      for (int ei : pass ? dropped : added) {
        HalfedgeHandle h = m.halfedge_handle(EdgeHandle(ei), 0);
        for (VertexHandle v : {m.from_vertex_handle(h), m.to_vertex_handle(h)})
          if (degree[v.idx()] < (m.is_boundary(v) ? 2 : 3)) ok = false;
      }
    if (!ok) {  // undo
      for (int ei : added) set_removed(ei, false);
      for (int ei : dropped) set_removed(ei, true);
      for (int ei : dropped) {
        mate[m.face_handle(m.halfedge_handle(EdgeHandle(ei), 0)).idx()] = ei;
        mate[m.face_handle(m.halfedge_handle(EdgeHandle(ei), 1)).idx()] = ei;
      }
      mate[s0] = -1;
      mate[found] = -1;
      continue;
    }
    S.removed += 1;
  }
  rebuild_partition();
}

// Pass 2: triangle + quad -> pentagon with one T-vertex.
void Extractor::t_vertex_pentagons() {
  const double tmin = o.t_vertex_min_deg * kPi / 180.0;
  const double tmax = (180.0 + o.t_vertex_slack_deg) * kPi / 180.0;
  for (int ei : order) {
    if (removed[ei]) continue;
    EdgeHandle e(ei);
    HalfedgeHandle h = m.halfedge_handle(e, 0), g = m.halfedge_handle(e, 1);
    const int r0 = find(m.face_handle(h).idx()), r1 = find(m.face_handle(g).idx());
    if (r0 == r1) continue;
    const int s0 = sides[r0], s1 = sides[r1];
    if (!((s0 == 3 && s1 == 4) || (s0 == 4 && s1 == 3))) continue;
    VertexHandle a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
    if (!valence_ok(a) || !valence_ok(b)) continue;
    removed[ei] = 1;
    bool ok = loop(m.next_halfedge_handle(h), L) && L.size() == 5 && distinct(L);
    if (ok) {
      corner_angles(L, ang);
      int t = 0;
      for (double x : ang) {
        if (x > tmin) ++t;
        if (x > tmax) ok = false;
      }
      ok = ok && t == 1;
    }
    if (!ok) {
      removed[ei] = 0;
      continue;
    }
    parent[r1] = r0;
    sides[r0] = 5;
    --degree[a.idx()];
    --degree[b.idx()];
    ++S.removed;
  }
}

// Pass 3 candidate: is the merged face of triangle `tri` with the faces across `edges` (removed
// tentatively) a quad with T-vertices? Exactly four real corners within absorb_max_corner_dev_deg
// of 90°, every other corner flat (absorb_flat_min_deg .. 180° + t_vertex_slack_deg) at an
// interior vertex left with three edges, 5..max_sides corners. score = the worst real corner's
// |corner - 90°| + 1e-3 per merged face.
bool Extractor::absorbable(int tri, const int* edges, int n, int max_sides, std::vector<HalfedgeHandle>& L,
                           std::vector<double>& ang, double& score) {
  const double lim = o.absorb_max_corner_dev_deg * kPi / 180.0;
  const double flat_min = o.absorb_flat_min_deg * kPi / 180.0;
  const double flat_max = (180.0 + o.t_vertex_slack_deg) * kPi / 180.0;
  for (int k = 0; k < n; ++k) removed[edges[k]] = 1;
  HalfedgeHandle start;
  for (auto h : m.fh_range(FaceHandle(tri)))
    if (!removed[m.edge_handle(h).idx()]) start = h;
  bool ok = start.is_valid() && loop(start, L, max_sides) && static_cast<int>(L.size()) <= max_sides &&
            L.size() >= 5 && distinct(L);
  if (ok) {
    // degree after the merge of each endpoint
    auto degree_after = [&](VertexHandle v) {
      int d = degree[v.idx()];
      for (int k = 0; k < n; ++k) {
        HalfedgeHandle h = m.halfedge_handle(EdgeHandle(edges[k]), 0);
        if (m.from_vertex_handle(h) == v || m.to_vertex_handle(h) == v) --d;
      }
      return d;
    };
    corner_angles(L, ang);
    int real = 0;
    double worst = 0;
    for (size_t i = 0; i < L.size() && ok; ++i) {
      const VertexHandle v = m.from_vertex_handle(L[i]);
      const double a = ang[i];
      const int d = degree_after(v);
      if (d < (m.is_boundary(v) ? 2 : 3)) ok = false;
      else if (std::abs(a - kPi / 2) <= lim) {
        ++real;
        worst = std::max(worst, std::abs(a - kPi / 2));
      } else if (a >= flat_min && a <= flat_max && d == 3 && !m.is_boundary(v)) {
        // a T-vertex: flat corner, its third edge leaves the face
      } else {
        ok = false;
      }
    }
    ok = ok && real == 4;
    score = worst + 1e-3 * n;
  }
  for (int k = 0; k < n; ++k) removed[edges[k]] = 0;
  return ok;
}

// Pass 3 (our addition to §3.4): a triangle left single is merged with one or two of its
// neighbouring faces when the merged face is a quad with T-vertices (§3.4.2, Fig. 1: a T-vertex
// is a corner of ~π on a side of a quad), see absorbable(). The typical case is the wedge where a
// column of quads ends: a triangle whose two sides run ~20-25° off the field from one vertex of
// the narrower row to two of the wider row; it and the two quads beside it are a rectangle with
// three T-vertices (the wedge's corners), it and one of them a quad with one T-vertex when the
// wedge leans to that side. The neighbours may be any faces (quads, earlier T-quads, a triangle
// the pairing left too). Candidates are merged best first (largest |corner - 90°|, then fewer
// merged faces, then triangle index), each triangle and each neighbour at most once.
void Extractor::absorb_triangles() {
  const int max_sides = std::max(5, o.absorb_max_sides);
  struct Option {
    double score;
    int tri, n_edges;
    std::array<int, 2> edges;
  };
  std::vector<HalfedgeHandle> L;
  std::vector<double> ang;
  std::vector<Option> opts;
  const int nf = static_cast<int>(m.n_faces());
  for (int t = 0; t < nf; ++t) {
    if (m.status(FaceHandle(t)).deleted()) continue;
    const int r = find(t);
    if (sides[r] != 3) continue;
    std::array<int, 3> es;
    int ne = 0;
    std::array<int, 3> nb;
    for (auto h : m.fh_range(FaceHandle(t))) {
      const EdgeHandle e = m.edge_handle(h);
      if (is_feature(e) || removed[e.idx()]) continue;
      const int u = find(m.face_handle(m.opposite_halfedge_handle(h)).idx());
      if (u == r) continue;
      es[ne] = e.idx();
      nb[ne] = u;
      ++ne;
    }
    double sc;
    for (int i = 0; i < ne; ++i) {
      if (absorbable(t, &es[i], 1, max_sides, L, ang, sc)) opts.push_back({sc, t, 1, {es[i], -1}});
      for (int j = i + 1; j < ne; ++j) {
        if (nb[i] == nb[j]) continue;
        const int pair[2] = {es[i], es[j]};
        if (absorbable(t, pair, 2, max_sides, L, ang, sc)) opts.push_back({sc, t, 2, {es[i], es[j]}});
      }
    }
  }
  std::stable_sort(opts.begin(), opts.end(), [](const Option& a, const Option& b) {
    return a.score != b.score ? a.score < b.score : a.tri < b.tri;
  });
  std::vector<char> used(m.n_faces(), 0);  // per root: merged in this pass
  // The root of the face across edge e from root r.
  auto root_across = [&](int e, int r) {
    const HalfedgeHandle h = m.halfedge_handle(EdgeHandle(e), 0);
    const int u = find(m.face_handle(h).idx());
    return u == r ? find(m.face_handle(m.opposite_halfedge_handle(h)).idx()) : u;
  };
  for (const Option& op : opts) {
    const int r = find(op.tri);
    if (sides[r] != 3 || used[r]) continue;
    bool free = true;
    for (int k = 0; k < op.n_edges; ++k)
      if (used[root_across(op.edges[k], r)] || removed[op.edges[k]]) free = false;
    double sc;
    if (!free || !absorbable(op.tri, op.edges.data(), op.n_edges, max_sides, L, ang, sc)) continue;  // neighbourhood changed
    int root = r;
    for (int k = 0; k < op.n_edges; ++k) {
      const HalfedgeHandle h = m.halfedge_handle(EdgeHandle(op.edges[k]), 0);
      const int u = root_across(op.edges[k], r);
      removed[op.edges[k]] = 1;
      --degree[m.from_vertex_handle(h).idx()];
      --degree[m.to_vertex_handle(h).idx()];
      parent[u] = root;
      ++S.removed;
    }
    used[root] = 1;
    sides[root] = static_cast<int>(L.size());
    ++S.absorbed;
  }
}

// One cage face per merged face, in the order of its first triangle; face statistics.
void Extractor::add_cage_faces(QuadExtractionResult& R, const std::vector<int>& vmap) {
  PolyMesh& P = R.mesh;
  std::vector<char> emitted(m.n_faces(), 0);
  std::vector<PolyMesh::VertexHandle> fv;
  for (auto f : m.faces()) {
    if (m.status(f).deleted()) continue;
    const int r = find(f.idx());
    if (emitted[r]) continue;
    HalfedgeHandle start;
    for (auto h : m.fh_range(f))
      if (!removed[m.edge_handle(h).idx()]) {
        start = h;
        break;
      }
    if (!start.is_valid()) continue;  // inside its merged face (pass 3): another triangle starts it
    emitted[r] = 1;
    if (!loop(start, L)) throw std::logic_error("extract_quads: broken face loop");
    fv.clear();
    for (auto h : L) fv.push_back(PolyMesh::VertexHandle(vmap[m.from_vertex_handle(h).idx()]));
    if (!P.add_face(fv).is_valid()) throw std::logic_error("extract_quads: non-manifold face");
    const int n = static_cast<int>(fv.size());
    ++S.faces;
    if (n == 4) ++S.quads;
    else if (n == 3) ++S.triangles;
    else if (n == 5) ++S.pentagons;
    else ++S.other;
  }
  S.quad_share = S.faces ? double(S.quads) / S.faces : 0.0;
}

// Features -> creases (interior feature edges) and the cage's feature-edge flags.
void Extractor::add_creases(QuadExtractionResult& R, const std::vector<int>& vmap) const {
  PolyMesh& P = R.mesh;
  OpenMesh::EPropHandleT<double> crease;
  P.add_property(crease, prop::kCreaseSharpness);
  OpenMesh::EPropHandleT<bool> pfeat;
  P.add_property(pfeat, prop::kFeatureEdge);
  for (auto e : P.edges()) {
    P.property(crease, e) = 0.0;
    P.property(pfeat, e) = P.is_boundary(e);
  }
  for (auto e : m.edges()) {
    if (m.status(e).deleted() || !has_feat || !m.property(feat, e)) continue;
    auto h = m.halfedge_handle(e, 0);
    const int a = vmap[m.from_vertex_handle(h).idx()], b = vmap[m.to_vertex_handle(h).idx()];
    if (a < 0 || b < 0) continue;
    auto ph = P.find_halfedge(PolyMesh::VertexHandle(a), PolyMesh::VertexHandle(b));
    if (!ph.is_valid()) continue;
    auto pe = P.edge_handle(ph);
    P.property(pfeat, pe) = true;
    if (P.is_boundary(pe)) continue;
    P.property(crease, pe) = o.crease_sharpness;
    R.tags.creases.push_back(CreaseTag{std::min(a, b), std::max(a, b), o.crease_sharpness});
  }
  std::sort(R.tags.creases.begin(), R.tags.creases.end(),
            [](const CreaseTag& x, const CreaseTag& y) { return x.v0 != y.v0 ? x.v0 < y.v0 : x.v1 < y.v1; });
  S.creases = static_cast<int>(R.tags.creases.size());
}

// The cage: vertices (the used vertices of M' in order), faces, creases, and the vertex
// properties of M' that the post-processing reads.
void Extractor::assemble(QuadExtractionResult& R) {
  PolyMesh& P = R.mesh;
  std::vector<int> vmap(m.n_vertices(), -1);
  for (auto v : m.vertices()) {
    if (m.status(v).deleted() || m.is_isolated(v)) continue;
    vmap[v.idx()] = static_cast<int>(P.n_vertices());
    P.add_vertex(m.point(v));
  }
  add_cage_faces(R, vmap);
  add_creases(R, vmap);

  OpenMesh::VPropHandleT<int> kind;
  if (m.get_property_handle(kind, prop::kFeatureVertex)) {
    OpenMesh::VPropHandleT<int> pk;
    P.add_property(pk, prop::kFeatureVertex);
    for (auto v : m.vertices())
      if (vmap[v.idx()] >= 0) P.property(pk, PolyMesh::VertexHandle(vmap[v.idx()])) = m.property(kind, v);
  }
  OpenMesh::VPropHandleT<SurfaceLocation> loc;
  if (m.get_property_handle(loc, prop::kSurfaceLocation)) {
    OpenMesh::VPropHandleT<SurfaceLocation> pl;
    P.add_property(pl, prop::kSurfaceLocation);
    for (auto v : m.vertices())
      if (vmap[v.idx()] >= 0) P.property(pl, PolyMesh::VertexHandle(vmap[v.idx()])) = m.property(loc, v);
  }
}

}  // namespace

QuadExtractionResult extract_quads(const TriMesh& m, const std::vector<double>& deviation,
                                   const QuadExtractionOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (deviation.size() != m.n_edges())
    throw std::invalid_argument("extract_quads: deviation must have one entry per edge");
  QuadExtractionResult R;
  Extractor X(m, deviation, o, R.stats);
  X.pair_triangles();
  if (o.augment_max_corner_dev_deg > 0) X.augment_pairing();
  if (o.t_vertex_pentagons) X.t_vertex_pentagons();
  if (o.absorb_max_corner_dev_deg > 0) X.absorb_triangles();
  X.assemble(R);
  R.stats.seconds = seconds_since(t0);
  return R;
}

}  // namespace qc
