#include "remesh/curvature.h"

#include "core/stopwatch.h"
#include "remesh/spatial_order.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <utility>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

namespace qc {

namespace {

Vec3d perpendicular(const Vec3d& n) {
  Vec3d a = std::abs(n[0]) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
  Vec3d t = OpenMesh::cross(n, a);
  double l = t.norm();
  return l > 0 ? t / l : Vec3d(1, 0, 0);
}

// Packed per-edge / per-face records: one cache line per access in the inner loops.
struct EdgeRec {
  Vec3d mid, dir, normal;
  double bl;  // beta × length
};
struct FaceRec {
  Vec3d centroid, an;  // an: area-weighted normal
};

// One estimate_curvature call: the per-element inputs of the normal-cycle tensor, then the
// per-vertex estimates. The steps run in the order of the members below.
class CurvatureEstimator {
 public:
  CurvatureEstimator(const TriMesh& M, const CurvatureOptions& options, PrincipalFrames& out)
      : M(M), options(options), out(out), nv(static_cast<int>(M.n_vertices())), ne(static_cast<int>(M.n_edges())),
        nf(static_cast<int>(M.n_faces())) {}

  void face_normals_and_areas();
  void edge_dihedrals();
  void flat_adjacency();
  /// Vertices whose ball holds more than this are heavy (choose_samples).
  static constexpr int kHeavyBallVertices = 300;
  void mark_heavy_range(int begin, int end, std::vector<char>& heavy) const;
  void choose_samples(const std::vector<char>& heavy);
  /// Estimates the vertices order[begin..end) that are their own sample; *inside_count = their
  /// summed neighbourhood sizes.
  void estimate_range(int begin, int end, long* inside_count);
  void copy_from_samples();
  int copied() const { return copied_; }
  double radius() const { return radius_; }

 private:
  const TriMesh& M;
  const CurvatureOptions& options;
  PrincipalFrames& out;
  const int nv, ne, nf;
  std::vector<Vec3d> vn, normal1;
  std::vector<double> varea;
  double cos_sharp = 0;
  std::vector<double> len;
  double radius_ = 0, r2 = 0;
  std::vector<int> off, nb_v, nb_e, nb_f;
  std::vector<Vec3d> pts;
  std::vector<EdgeRec> erec;
  std::vector<FaceRec> frec;
  std::vector<int> order;
  std::vector<int> sample;  // per vertex: -1 = estimated itself, else the vertex it copies
  int copied_ = 0;

  // Depth-first walk over the connected part of the ball B(vi, radius), the 1-ring always included
  // (the radius may be smaller than the local edges): visit(u) for each vertex as it is taken, at
  // most `cap` of them. stamp marks the visited vertices with vi. Returns the vertices visited.
  template <class Visit>
  int walk_ball(int vi, std::vector<int>& stamp, std::vector<int>& stack, int cap, Visit&& visit) const {
    const Vec3d p = pts[vi];
    int count = 0;
    stack.assign(1, vi);
    stamp[vi] = vi;
    while (!stack.empty() && count < cap) {
      const int u = stack.back();
      stack.pop_back();
      visit(u);
      ++count;
      for (int k = off[u]; k < off[u + 1]; ++k) {
        const int w = nb_v[k];
        if (stamp[w] == vi || (u != vi && (pts[w] - p).sqrnorm() > r2)) continue;
        stamp[w] = vi;
        stack.push_back(w);
      }
    }
    return count;
  }

  // Smooth kernel (1 − d²/ρ²)² instead of a hard ball clip: the hard cut makes the estimate
  // jump as edges enter or leave the ball (noise ~1% of k at 25 vertices per ball).
  double kernel(double d2) const {
    double t = 1.0 - d2 / r2;
    return t > 0 ? t * t : 0.0;
  }
};

// Face normals (area-weighted, i.e. twice the area times the unit normal) and vertex areas.
void CurvatureEstimator::face_normals_and_areas() {
  frec.assign(nf, {Vec3d(0, 0, 0), Vec3d(0, 0, 0)});
  varea.assign(nv, 0.0);
  vn.assign(nv, Vec3d(0, 0, 0));
  for (auto f : M.faces()) {
    auto h = M.halfedge_handle(f);
    VertexHandle a = M.from_vertex_handle(h), b = M.to_vertex_handle(h),
                 c = M.to_vertex_handle(M.next_halfedge_handle(h));
    Vec3d n = OpenMesh::cross(M.point(b) - M.point(a), M.point(c) - M.point(a));
    frec[f.idx()].an = n;
    double area = 0.5 * n.norm();
    for (VertexHandle v : {a, b, c}) {
      varea[v.idx()] += area / 3.0;
      vn[v.idx()] += n;
    }
  }
  normal1.resize(nv);
  for (int v = 0; v < nv; ++v) {
    double l = vn[v].norm();
    normal1[v] = out.normal[v] = l > 0 ? vn[v] / l : Vec3d(0, 0, 1);
  }
  std::vector<Vec3d>().swap(vn);
  for (auto f : M.faces()) {
    Vec3d c(0, 0, 0);
    for (auto v : M.fv_range(f)) c += M.point(v);
    frec[f.idx()].centroid = c / 3.0;
  }
  cos_sharp = std::cos(options.max_normal_angle_deg * M_PI / 180.0);
}

// Per edge: signed dihedral angle beta (positive convex), unit direction, length; then the
// neighbourhood radius from the mean edge length.
void CurvatureEstimator::edge_dihedrals() {
  len.assign(ne, 0.0);
  erec.assign(ne, {Vec3d(0, 0, 0), Vec3d(0, 0, 0), Vec3d(0, 0, 1), 0.0});
  double total_len = 0;
  int counted = 0;
  for (auto e : M.edges()) {
    auto h = M.halfedge_handle(e, 0);
    Vec3d d = M.point(M.to_vertex_handle(h)) - M.point(M.from_vertex_handle(h));
    double l = d.norm();
    len[e.idx()] = l;
    total_len += l;
    ++counted;
    EdgeRec& r = erec[e.idx()];
    if (l > 0) r.dir = d / l;
    if (M.is_boundary(e)) continue;
    if (!options.ignore_edges.empty() && options.ignore_edges[e.idx()]) continue;
    Vec3d n1 = frec[M.face_handle(h).idx()].an, n2 = frec[M.face_handle(M.opposite_halfedge_handle(h)).idx()].an;
    double l1 = n1.norm(), l2 = n2.norm();
    if (l1 <= 0 || l2 <= 0 || l <= 0) continue;
    n1 /= l1;
    n2 /= l2;
    Vec3d ns = n1 + n2;
    if (ns.norm() > 1e-12) r.normal = ns / ns.norm();
    Vec3d cr = OpenMesh::cross(n1, n2);
    double s = OpenMesh::dot(cr, r.dir) >= 0 ? 1.0 : -1.0;  // face(h) is left of h
    r.bl = s * std::atan2(cr.norm(), OpenMesh::dot(n1, n2));  // beta; × length in flat_adjacency
  }
  const double mean_edge = counted ? total_len / counted : 0.0;
  radius_ = options.radius_edge_factor > 0 ? options.radius_edge_factor * mean_edge : options.radius;
  out.radius = radius_;
  out.mean_edge_length = mean_edge;
  r2 = radius_ * radius_;
}

// Flat adjacency (CSR) for the neighbourhood walks: per vertex its outgoing halfedges' target
// vertex, edge and face (-1 at a boundary); the packed edge and face records; the visiting order.
void CurvatureEstimator::flat_adjacency() {
  off.assign(nv + 1, 0);
  nb_v.reserve(M.n_halfedges());
  nb_e.reserve(M.n_halfedges());
  nb_f.reserve(M.n_halfedges());
  pts.resize(nv);
  for (int vi = 0; vi < nv; ++vi) {
    pts[vi] = M.point(VertexHandle(vi));
    off[vi] = static_cast<int>(nb_v.size());
    for (auto h : M.voh_range(VertexHandle(vi))) {
      nb_v.push_back(M.to_vertex_handle(h).idx());
      nb_e.push_back(M.edge_handle(h).idx());
      auto f = M.face_handle(h);
      nb_f.push_back(f.is_valid() ? f.idx() : -1);
    }
  }
  off[nv] = static_cast<int>(nb_v.size());
  for (auto e : M.edges()) {
    auto h = M.halfedge_handle(e, 0);
    erec[e.idx()].mid = 0.5 * (M.point(M.from_vertex_handle(h)) + M.point(M.to_vertex_handle(h)));
    erec[e.idx()].bl *= len[e.idx()];  // from here on: beta × length
  }

  // Visit vertices in Morton (Z-curve) order: consecutive neighbourhoods overlap, so the random
  // accesses of the walks hit the cache (scanned meshes often have poorly ordered vertices).
  order = morton_order(pts);
}

// Marks heavy[v] for the vertices of order[begin..end) whose ball holds more than
// kHeavyBallVertices vertices (the walk stops there).
void CurvatureEstimator::mark_heavy_range(int begin, int end, std::vector<char>& heavy) const {
  std::vector<int> stamp(nv, -1), stack;
  for (int oi = begin; oi < end; ++oi) {
    const int vi = order[oi];
    heavy[vi] = walk_ball(vi, stamp, stack, kHeavyBallVertices + 1, [](int) {}) > kHeavyBallVertices ? 1 : 0;
  }
}

// Where a ball holds more than kHeavyBallVertices vertices (the mesh much finer than the radius,
// which is 3 mean edges of the whole mesh: e.g. the fillets of a CAD tessellation whose mean edge
// is set by its large flat triangles), only one of those heavy vertices per disk of radius / 3 is
// estimated (the first in Morton order) and the others of its disk copy its tensor
// (copy_from_samples). Elsewhere every vertex is estimated: meshes of even density (~40 vertices
// per ball) are unaffected.
void CurvatureEstimator::choose_samples(const std::vector<char>& heavy) {
  constexpr double kSampleSpacingFactor = 3.0;
  sample.assign(nv, -1);
  const double s2 = (radius_ / kSampleSpacingFactor) * (radius_ / kSampleSpacingFactor);
  std::vector<char> assigned(nv, 0);
  std::vector<int> stack;
  for (int vi : order) {
    if (!heavy[vi] || assigned[vi]) continue;
    assigned[vi] = 1;  // a sample: estimated itself
    stack.assign(1, vi);
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      for (int k = off[u]; k < off[u + 1]; ++k) {
        const int w = nb_v[k];
        if (assigned[w] || !heavy[w] || (pts[w] - pts[vi]).sqrnorm() > s2) continue;
        assigned[w] = 1;
        sample[w] = vi;
        ++copied_;
        stack.push_back(w);
      }
    }
  }
}

// The vertices that copy a sample: their 1-ring normal, the sample's minimum direction turned
// into their tangent plane, its curvatures.
void CurvatureEstimator::copy_from_samples() {
  for (int v = 0; v < nv; ++v) {
    const int s = sample[v];
    if (s < 0) continue;
    const Vec3d n = normal1[v];
    Vec3d d = out.dir_min[s] - OpenMesh::dot(out.dir_min[s], n) * n;
    const double l = d.norm();
    d = l > 1e-12 ? Vec3d(d / l) : perpendicular(n);
    out.normal[v] = n;
    out.dir_min[v] = d;
    out.dir_max[v] = OpenMesh::cross(n, d);
    out.k_min[v] = out.k_min[s];
    out.k_max[v] = out.k_max[s];
  }
}

// Normal-cycle tensor over the connected part of the ball B(v, radius) (Cohen-Steiner & Morvan),
// per vertex independently (the caller splits the order over threads by ranges: deterministic).
void CurvatureEstimator::estimate_range(int begin, int end, long* inside_count) {
  std::vector<int> stamp_v(nv, -1), stamp_e(ne, -1), stamp_f(nf, -1);
  std::vector<int> inside, stack;
  long total = 0;
  for (int oi = begin; oi < end; ++oi) {
    const int vi = order[oi];
    if (off[vi] == off[vi + 1] || sample[vi] >= 0) continue;  // isolated, or copies a sample
    const Vec3d p = pts[vi];
    inside.clear();
    walk_ball(vi, stamp_v, stack, nv, [&inside](int u) { inside.push_back(u); });
    total += static_cast<long>(inside.size());
    // Smoothed normal: kernel-weighted face normals of the neighbourhood, skipping faces across
    // a sharp feature (more than max_normal_angle_deg from the 1-ring normal) so that normals
    // stay those of their side of a crease.
    Vec3d n = normal1[vi];
    Vec3d acc(0, 0, 0);
    for (int u : inside)
      for (int k = off[u]; k < off[u + 1]; ++k) {
        int f = nb_f[k];
        if (f < 0 || stamp_f[f] == vi) continue;
        stamp_f[f] = vi;
        const FaceRec& fr = frec[f];
        double kw = kernel((fr.centroid - p).sqrnorm());
        if (kw == 0) continue;
        double l = fr.an.norm();
        if (l <= 0 || OpenMesh::dot(fr.an, normal1[vi]) < cos_sharp * l) continue;
        acc += kw * fr.an;
      }
    if (acc.norm() > 0) n = acc / acc.norm();
    out.normal[vi] = n;
    const Vec3d t1 = perpendicular(n), t2 = OpenMesh::cross(n, t1);
    double area = 0, a00 = 0, a01 = 0, a11 = 0;
    for (int u : inside) {
      area += varea[u] * kernel((pts[u] - p).sqrnorm());
      for (int k = off[u]; k < off[u + 1]; ++k) {
        const int ei = nb_e[k];
        if (stamp_e[ei] == vi) continue;
        stamp_e[ei] = vi;
        const EdgeRec& er = erec[ei];
        if (er.bl == 0) continue;
        double w = er.bl * kernel((er.mid - p).sqrnorm());
        if (w == 0) continue;
        // Transport the edge direction from the edge's tangent plane to the one at v (minimal
        // rotation n_e -> n) instead of projecting: projection would shorten edges tilted by
        // the curvature inside the ball and bias the estimate by ~(radius·k)²/4.
        const Vec3d& ne_ = er.normal;
        const Vec3d& ed = er.dir;
        Vec3d axis = OpenMesh::cross(ne_, n);
        double c = OpenMesh::dot(ne_, n);
        Vec3d rd = ed;
        if (c > -0.9) rd = ed * c + OpenMesh::cross(axis, ed) + axis * (OpenMesh::dot(axis, ed) / (1.0 + c));
        double x = OpenMesh::dot(rd, t1), y = OpenMesh::dot(rd, t2);
        a00 += w * x * x;
        a01 += w * x * y;
        a11 += w * y * y;
      }
    }
    if (area <= 0) continue;
    a00 /= area, a01 /= area, a11 /= area;
    // Eigen-decomposition of the symmetric 2x2 tensor.
    double tr = 0.5 * (a00 + a11), df = 0.5 * (a00 - a11);
    double disc = std::sqrt(df * df + a01 * a01);
    double l1 = tr + disc, l2 = tr - disc;               // l1 >= l2
    double ang = 0.5 * std::atan2(2 * a01, a00 - a11);  // direction of the l1 eigenvector
    Vec3d e1 = std::cos(ang) * t1 + std::sin(ang) * t2;
    // Eigenvalues are swapped w.r.t. their directions: curvature along e1 is l2 (the minimum).
    out.dir_min[vi] = e1;
    out.dir_max[vi] = OpenMesh::cross(n, e1);
    out.k_min[vi] = l2;
    out.k_max[vi] = l1;
  }
  *inside_count = total;
}

}  // namespace

PrincipalFrames estimate_curvature(const TriMesh& M, const CurvatureOptions& options, CurvatureStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  const int nv = static_cast<int>(M.n_vertices());
  const int ne = static_cast<int>(M.n_edges());
  if (!options.ignore_edges.empty() && options.ignore_edges.size() != static_cast<size_t>(ne))
    throw std::invalid_argument("estimate_curvature: ignore_edges has " + std::to_string(options.ignore_edges.size()) +
                                " entries for " + std::to_string(ne) + " edges");
  PrincipalFrames out;
  out.dir_min.assign(nv, Vec3d(1, 0, 0));
  out.dir_max.assign(nv, Vec3d(0, 1, 0));
  out.normal.assign(nv, Vec3d(0, 0, 1));
  out.k_min.assign(nv, 0.0);
  out.k_max.assign(nv, 0.0);

  CurvatureEstimator E(M, options, out);
  E.face_normals_and_areas();
  E.edge_dihedrals();
  E.flat_adjacency();
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, std::max(1, nv / 2000));
  // Runs job(begin, end, t) over the Morton order split into `threads` ranges (deterministic).
  auto over_ranges = [&](auto&& job) {
    if (threads == 1) return job(0, nv, 0);
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back(job, static_cast<int>(static_cast<long>(nv) * t / threads),
                        static_cast<int>(static_cast<long>(nv) * (t + 1) / threads), t);
    for (auto& th : pool) th.join();
  };
  {
    std::vector<char> heavy(nv, 0);
    over_ranges([&E, &heavy](int begin, int end, int) { E.mark_heavy_range(begin, end, heavy); });
    E.choose_samples(heavy);
  }
  std::vector<long> counts(threads, 0);
  over_ranges([&E, &counts](int begin, int end, int t) { E.estimate_range(begin, end, &counts[t]); });
  E.copy_from_samples();
  long total_inside = 0;
  for (long c : counts) total_inside += c;

  if (stats) {
    stats->seconds = seconds_since(t0);
    stats->radius = E.radius();
    stats->mean_neighbourhood_vertices = nv ? double(total_inside) / nv : 0.0;
    stats->copied_vertices = E.copied();
  }
  return out;
}

}  // namespace qc
