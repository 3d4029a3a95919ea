#include "remesh/lattice_snap.h"

#include "core/errors.h"
#include "core/parallel.h"
#include "core/stopwatch.h"
#include "remesh/local_updates.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

namespace qc {
namespace {

using OpenMesh::cross;
using OpenMesh::dot;

/// One level of the hierarchy: a graph of surface samples (Jakob et al. 2015, §5).
struct Level {
  std::vector<Vec3d> p, n, q, t;  // position, unit normal, unit lattice axes q and t = n x q
  std::vector<double> area;
  std::vector<int> begin, adj;  // CSR adjacency
  std::vector<double> weight;
  /// Constraints: kind 0 none, 1 a lattice line through co along cq, 2 a lattice point at co.
  std::vector<int> ckind;
  std::vector<Vec3d> co, cq;
  std::vector<Vec3d> o;       // the position field
  std::vector<int> parent;    // index in the next coarser level
  int size() const { return static_cast<int>(p.size()); }
};

Vec3d tangent_unit(const Vec3d& v, const Vec3d& n) {
  Vec3d t = v - dot(v, n) * n;
  const double l = t.norm();
  if (l > 1e-300) return t / l;
  const Vec3d a = std::abs(n[0]) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
  t = cross(n, a);
  return t / t.norm();
}

/// The point between p0 and p1 closest to both tangent planes (Jakob et al. 2015, Eq. 13).
Vec3d middle_point(const Vec3d& p0, const Vec3d& n0, const Vec3d& p1, const Vec3d& n1) {
  const double n0p0 = dot(n0, p0), n0p1 = dot(n0, p1), n1p1 = dot(n1, p1), n1p0 = dot(n1, p0);
  const double n0n1 = dot(n0, n1), denom = 1.0 / (1.0 - n0n1 * n0n1 + 1e-4);
  const double l0 = 2.0 * (n0p1 - n0p0 - n0n1 * (n1p0 - n1p1)) * denom;
  const double l1 = 2.0 * (n1p0 - n1p1 - n0n1 * (n0p1 - n0p0)) * denom;
  return 0.5 * (p0 + p1) - 0.25 * (n0 * l0 + n1 * l1);
}

/// The lattice point of (o, q, t) spacing h nearest to p (t = n x q).
Vec3d lattice_round(const Vec3d& o, const Vec3d& q, const Vec3d& t, const Vec3d& p, double h, double inv_h) {
  const Vec3d d = p - o;
  return o + q * (std::round(dot(q, d) * inv_h) * h) + t * (std::round(dot(t, d) * inv_h) * h);
}

/// The pair of lattice points of sample 0 and sample 1 near their middle point that lie closest
/// together (the extrinsic 4-PoSy compatibility: the lattice cells of both containing the middle
/// point, the best of their 4 x 4 corners; a square lattice is invariant under quarter turns,
/// so the axes need no matching).
std::pair<Vec3d, Vec3d> compat_position(const Vec3d& middle, const Vec3d& q0, const Vec3d& t0, const Vec3d& o0,
                                        const Vec3d& q1, const Vec3d& t1, const Vec3d& o1, double h, double inv_h) {
  const Vec3d d0 = middle - o0, d1 = middle - o1;
  const Vec3d a = o0 + q0 * (std::floor(dot(q0, d0) * inv_h) * h) + t0 * (std::floor(dot(t0, d0) * inv_h) * h);
  const Vec3d b = o1 + q1 * (std::floor(dot(q1, d1) * inv_h) * h) + t1 * (std::floor(dot(t1, d1) * inv_h) * h);
  const Vec3d qa = q0 * h, ta = t0 * h, qb = q1 * h, tb = t1 * h;
  const Vec3d A[4] = {a, a + qa, a + ta, a + qa + ta};
  const Vec3d B[4] = {b, b + qb, b + tb, b + qb + tb};
  double best = std::numeric_limits<double>::infinity();
  int bi = 0, bj = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const double c = (A[i] - B[j]).sqrnorm();
      if (c < best) best = c, bi = i, bj = j;
    }
  return {A[bi], B[bj]};
}

/// The finest level: the vertices of M', the cross field's x direction as lattice axis, feature
/// curves and corners of M' as constraints.
Level finest_level(const TriMesh& Mp, const CrossField& field) {
  const WorkingMeshProps P = WorkingMeshProps::get(Mp);
  Level L;
  const int nv = static_cast<int>(Mp.n_vertices());
  L.p.resize(nv), L.n.resize(nv), L.q.resize(nv), L.area.assign(nv, 0.0);
  L.ckind.assign(nv, 0), L.co.resize(nv), L.cq.assign(nv, Vec3d(0, 0, 0));
  for (VertexHandle v : Mp.vertices()) {
    const int i = v.idx();
    L.p[i] = Mp.point(v);
    Vec3d n = Mp.normal(v);
    const Frame f = field.frame_at(P.loc(Mp, v));
    if (!(n.norm() > 0.5)) n = f.n;
    L.n[i] = n / n.norm();
    L.q[i] = tangent_unit(f.x, L.n[i]);
    L.co[i] = L.p[i];
    const FeatureVertexKind kind = P.kind(Mp, v);
    if (kind == kFeatureCorner) L.ckind[i] = 2;
    if (kind != kOnFeatureCurve) continue;
    std::vector<Vec3d> ends;
    for (auto h : Mp.voh_range(v))
      if (P.is_feature(Mp, Mp.edge_handle(h))) ends.push_back(Mp.point(Mp.to_vertex_handle(h)));
    if (ends.size() == 2 && (ends[1] - ends[0]).norm() > 0) {
      L.ckind[i] = 1;
      L.cq[i] = (ends[1] - ends[0]).normalized();
    } else {
      L.ckind[i] = 2;
    }
  }
  for (FaceHandle f : Mp.faces()) {
    auto it = Mp.cfv_begin(f);
    const VertexHandle a = *it, b = *++it, c = *++it;
    const double A = 0.5 * cross(Mp.point(b) - Mp.point(a), Mp.point(c) - Mp.point(a)).norm() / 3.0;
    L.area[a.idx()] += A, L.area[b.idx()] += A, L.area[c.idx()] += A;
  }
  L.begin.assign(nv + 1, 0);
  for (VertexHandle v : Mp.vertices()) {
    for (VertexHandle u : Mp.vv_range(v)) L.adj.push_back(u.idx()), L.weight.push_back(1.0);
    L.begin[v.idx() + 1] = static_cast<int>(L.adj.size());
  }
  return L;
}

/// The 4-RoSy average of two lattice axes (b turned to the quarter turn closest to a).
Vec3d average_axis(const Vec3d& a, double wa, const Vec3d& b, const Vec3d& nb, double wb, const Vec3d& n) {
  const Vec3d tb = cross(nb, b);
  const Vec3d cand[4] = {b, tb, -b, -tb};
  int best = 0;
  for (int k = 1; k < 4; ++k)
    if (dot(a, cand[k]) > dot(a, cand[best])) best = k;
  return tangent_unit(a * wa + cand[best] * wb, n);
}

/// The links of the coarser level C: each pair of parents joined by fine links, with the sum of
/// their weights (added in fine order), each parent's list sorted by the other parent. Bucketed
/// by parent, then sorted stably within the bucket.
void link_parents(const Level& fine, Level& C) {
  struct Link {
    int b;
    double w;
  };
  std::vector<int> start(C.size() + 1, 0);
  for (int i = 0; i < fine.size(); ++i)
    for (int k = fine.begin[i]; k < fine.begin[i + 1]; ++k)
      if (fine.parent[i] != fine.parent[fine.adj[k]]) ++start[fine.parent[i] + 1];
  for (int c = 0; c < C.size(); ++c) start[c + 1] += start[c];
  std::vector<Link> links(static_cast<std::size_t>(start.back()));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int i = 0; i < fine.size(); ++i)
    for (int k = fine.begin[i]; k < fine.begin[i + 1]; ++k) {
      const int a = fine.parent[i], b = fine.parent[fine.adj[k]];
      if (a != b) links[static_cast<std::size_t>(fill[a]++)] = {b, fine.weight[k]};
    }
  C.begin.assign(C.size() + 1, 0);
  for (int c = 0; c < C.size(); ++c) {
    const auto first = links.begin() + start[c], last = links.begin() + start[c + 1];
    std::stable_sort(first, last, [](const Link& x, const Link& y) { return x.b < y.b; });
    for (auto it = first; it != last;) {
      double w = 0.0;
      const int b = it->b;
      for (; it != last && it->b == b; ++it) w += it->w;
      C.adj.push_back(b), C.weight.push_back(w);
    }
    C.begin[c + 1] = static_cast<int>(C.adj.size());
  }
}

/// Pairs neighbouring samples (greedy matching by normal agreement times area ratio, as Jakob et
/// al.'s downsampling) into the next coarser level; fine.parent is set.
Level coarsen(Level& fine) {
  struct Entry {
    int i, j;
    double order;
  };
  std::vector<Entry> entries;
  for (int i = 0; i < fine.size(); ++i)
    for (int k = fine.begin[i]; k < fine.begin[i + 1]; ++k) {
      const int j = fine.adj[k];
      if (j <= i) continue;
      const double ratio = fine.area[i] > fine.area[j] ? fine.area[i] / std::max(fine.area[j], 1e-300)
                                                       : fine.area[j] / std::max(fine.area[i], 1e-300);
      entries.push_back({i, j, dot(fine.n[i], fine.n[j]) * ratio});
    }
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.order > b.order; });
  fine.parent.assign(fine.size(), -1);
  Level C;
  auto add = [&](int i, int j) {
    const int c = C.size();
    const double wi = fine.area[i], wj = j >= 0 ? fine.area[j] : 0.0, w = std::max(wi + wj, 1e-300);
    Vec3d p = fine.p[i] * wi, n = fine.n[i] * wi;
    if (j >= 0) p += fine.p[j] * wj, n += fine.n[j] * wj;
    p /= w;
    n = n.norm() > 1e-300 ? Vec3d(n / n.norm()) : fine.n[i];
    C.p.push_back(p), C.n.push_back(n), C.area.push_back(wi + wj);
    C.q.push_back(j >= 0 ? average_axis(fine.q[i], wi, fine.q[j], fine.n[j], wj, n) : tangent_unit(fine.q[i], n));
    int s = i;
    if (j >= 0 && fine.ckind[j] > fine.ckind[i]) s = j;
    C.ckind.push_back(fine.ckind[s]), C.co.push_back(fine.co[s]), C.cq.push_back(fine.cq[s]);
    fine.parent[i] = c;
    if (j >= 0) fine.parent[j] = c;
  };
  for (const Entry& e : entries)
    if (fine.parent[e.i] < 0 && fine.parent[e.j] < 0) add(e.i, e.j);
  for (int i = 0; i < fine.size(); ++i)
    if (fine.parent[i] < 0) add(i, -1);
  link_parents(fine, C);
  return C;
}

/// The second lattice axis t = n x q of every sample of a level.
void set_second_axes(Level& L) {
  L.t.resize(L.size());
  for (int i = 0; i < L.size(); ++i) L.t[i] = cross(L.n[i], L.q[i]);
}

/// Gauss-Seidel sweeps of the position field on one level (its second axes set), colour by
/// colour (greedy colouring in index order): an update reads only its neighbours, so the samples of one colour are independent,
/// run in parallel, and the result is the same for any thread count.
void smooth_positions(Level& L, double h, int sweeps, int threads) {
  const double inv_h = 1.0 / h;
  // The middle point of every link, fixed during the sweeps.
  std::vector<Vec3d> middle(L.adj.size());
  for (int i = 0; i < L.size(); ++i)
    for (int k = L.begin[i]; k < L.begin[i + 1]; ++k) middle[k] = middle_point(L.p[i], L.n[i], L.p[L.adj[k]], L.n[L.adj[k]]);
  std::vector<int> order(L.size());
  for (int i = 0; i < L.size(); ++i) order[i] = i;
  const std::vector<std::vector<int>> groups = greedy_colour_classes(L.size(), order, [&L](int i, auto&& visit) {
    for (int k = L.begin[i]; k < L.begin[i + 1]; ++k) visit(L.adj[k]);
  });
  auto update = [&](int i) {
    const Vec3d &pi = L.p[i], &ni = L.n[i], &qi = L.q[i], &ti = L.t[i];
    Vec3d sum = L.o[i];
    double wsum = 0.0;
    for (int k = L.begin[i]; k < L.begin[i + 1]; ++k) {
      const int j = L.adj[k];
      const double w = L.weight[k];
      const auto [a, b] = compat_position(middle[k], qi, ti, sum, L.q[j], L.t[j], L.o[j], h, inv_h);
      sum = (a * wsum + b * w) / (wsum + w);
      wsum += w;
      sum -= dot(ni, sum - pi) * ni;
    }
    if (L.ckind[i] == 1) {
      Vec3d d = L.co[i] - sum;
      d -= dot(L.cq[i], d) * L.cq[i];
      sum += d;
      sum -= dot(ni, sum - pi) * ni;
    } else if (L.ckind[i] == 2) {
      sum = L.co[i];
    }
    if (wsum > 0) L.o[i] = lattice_round(sum, qi, ti, pi, h, inv_h);
  };
  for (int s = 0; s < sweeps; ++s)
    for (const std::vector<int>& g : groups)
      parallel_for(threads, static_cast<int>(g.size()), [&](int k) { update(g[k]); });
}

}  // namespace

std::vector<Vec3d> position_field(const TriMesh& Mp, const CrossField& field, const LatticeOptions& options,
                                  int* levels) {
  const double h = options.spacing_length;
  if (!(h > 0)) throw UsageError("lattice spacing must be > 0");
  std::vector<Level> H;
  H.push_back(finest_level(Mp, field));
  while (H.back().size() > options.coarsest_vertices) {
    Level c = coarsen(H.back());
    if (c.size() > 0.9 * H.back().size()) break;
    H.push_back(std::move(c));
  }
  for (Level& L : H) set_second_axes(L);
  const int threads = resolve_threads(options.threads);
  if (levels) *levels = static_cast<int>(H.size());
  // Coarsest level: start at the samples themselves; then smooth and prolong level by level.
  H.back().o = H.back().p;
  for (int l = static_cast<int>(H.size()) - 1; l >= 0; --l) {
    Level& L = H[l];
    if (l + 1 < static_cast<int>(H.size())) {
      const Level& C = H[l + 1];
      L.o.resize(L.size());
      for (int i = 0; i < L.size(); ++i) {
        Vec3d o = C.o[L.parent[i]];
        o -= dot(L.n[i], o - L.p[i]) * L.n[i];
        L.o[i] = lattice_round(o, L.q[i], L.t[i], L.p[i], h, 1.0 / h);
      }
    }
    smooth_positions(L, h, l < 2 ? options.fine_iterations : options.iterations_per_level, threads);
  }
  return std::move(H.front().o);
}

namespace {

/// Collapses the edges of M' whose two ends have the same lattice point (closer than half a
/// spacing), closest pairs first, until no such edge can be collapsed. Two sides of a part
/// thinner than h share lattice points too: a collapse must keep every normal of the merged
/// vertices (those of M' before snapping) within acos(min_normal_cos) of every other.
void collapse_shared_points(TriMesh& Mp, const WorkingMeshProps& P, const ReferenceSurface& ref,
                            const std::vector<Vec3d>& o, const LatticeOptions& options, LatticeStats& S) {
  const double h = options.spacing_length;
  CollapseOptions co;
  co.max_normal_angle_deg = options.max_normal_angle_deg;
  co.max_surface_distance_length = options.max_surface_distance_length;
  co.surface = &ref;
  std::vector<Vec3d> n0(Mp.n_vertices());
  std::vector<std::vector<int>> members(Mp.n_vertices());
  for (VertexHandle v : Mp.vertices()) n0[v.idx()] = Mp.normal(v), members[v.idx()] = {v.idx()};
  auto cone_ok = [&](int a, int b) {
    for (int m : members[a])
      for (int k : members[b])
        if (dot(n0[m], n0[k]) <= options.min_normal_cos) return false;
    return true;
  };
  for (int pass = 0; pass < options.collapse_passes; ++pass) {
    std::vector<std::pair<double, int>> cand;
    for (EdgeHandle e : Mp.edges()) {
      if (Mp.status(e).deleted()) continue;
      const HalfedgeHandle hh = Mp.halfedge_handle(e, 0);
      const VertexHandle a = Mp.from_vertex_handle(hh), b = Mp.to_vertex_handle(hh);
      const double d = (o[a.idx()] - o[b.idx()]).norm();
      if (d < 0.5 * h) cand.push_back({d + 1e-9 * (Mp.point(a) - Mp.point(b)).norm(), e.idx()});
    }
    std::stable_sort(cand.begin(), cand.end());
    int done = 0, left = 0;
    for (const auto& [d, ei] : cand) {
      const EdgeHandle e(ei);
      if (Mp.status(e).deleted()) continue;
      const HalfedgeHandle hh = Mp.halfedge_handle(e, 0);
      const int a = Mp.from_vertex_handle(hh).idx(), b = Mp.to_vertex_handle(hh).idx();
      if (!cone_ok(a, b)) { ++left; continue; }
      const VertexHandle s = collapse_edge(Mp, P, e, co);
      if (!s.is_valid()) { ++left; continue; }
      const int gone = s.idx() == a ? b : a;
      members[s.idx()].insert(members[s.idx()].end(), members[gone].begin(), members[gone].end());
      members[gone].clear();
      ++done;
    }
    S.collapses += done;
    S.shared_left = left;
    if (done == 0) break;
  }
}

}  // namespace

LatticeStats snap_to_lattice(TriMesh& Mp, const CrossField& field, const ReferenceSurface& ref,
                             const LatticeOptions& options) {
  LatticeStats S;
  S.spacing_length = options.spacing_length;
  auto t0 = std::chrono::steady_clock::now();
  const WorkingMeshProps P = WorkingMeshProps::get(Mp);
  S.vertices_before = static_cast<int>(Mp.n_vertices());
  const std::vector<Vec3d> o = position_field(Mp, field, options, &S.levels);
  S.seconds_field = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  collapse_shared_points(Mp, P, ref, o, options, S);
  RelaxOptions ro;
  ro.max_normal_angle_deg = options.max_normal_angle_deg;
  ro.max_surface_distance_length = options.max_surface_distance_length;
  for (int pass = 0; pass < 2; ++pass)
    for (VertexHandle v : Mp.vertices()) {
      if (Mp.status(v).deleted() || (Mp.point(v) - o[v.idx()]).norm() < 1e-12 * options.spacing_length) continue;
      if (move_vertex(Mp, P, v, o[v.idx()], ref, ro) && pass == 0) ++S.moved;
    }
  Mp.garbage_collection();
  S.vertices_after = static_cast<int>(Mp.n_vertices());
  S.seconds_collapse = seconds_since(t0);
  return S;
}

}  // namespace qc
