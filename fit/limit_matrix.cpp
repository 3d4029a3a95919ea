#include "fit/limit_matrix.h"

#include "core/errors.h"
#include "subdiv/cage.h"
#include "subdiv/limit.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

namespace qc {
namespace {

/// Compressed lists (CSR): lists[i] = data[offset[i] .. offset[i+1]).
struct Lists {
  std::vector<int> offset{0}, data;
  int size(int i) const { return offset[i + 1] - offset[i]; }
  const int* begin(int i) const { return data.data() + offset[i]; }
  const int* end(int i) const { return data.data() + offset[i + 1]; }
  void close() { offset.push_back(static_cast<int>(data.size())); }
};

/// Candidate sets: the vertices of the faces around the corners of each cage face, grown by
/// `rings - 1` more face rings.
Lists candidate_sets(const SubdivLevel& L, int rings) {
  Lists out;
  std::vector<int> stamp(L.num_vertices(), -1), set, next;
  for (int f = 0; f < L.num_faces(); ++f) {
    set.clear();
    for (int v : L.faces[f])
      if (stamp[v] != f) stamp[v] = f, set.push_back(v);
    for (int r = 0; r < rings; ++r) {
      next = set;
      for (int v : set)
        for (int g : L.vert_faces[v])
          for (int u : L.faces[g])
            if (stamp[u] != f) stamp[u] = f, next.push_back(u);
      set.swap(next);
    }
    std::sort(set.begin(), set.end());
    out.data.insert(out.data.end(), set.begin(), set.end());
    out.close();
  }
  return out;
}

/// Greedy colouring such that no candidate set holds two vertices of the same colour.
std::vector<int> colour_vertices(const Lists& sets, int nv, int* colours) {
  Lists inv;  // sets holding each vertex
  std::vector<int> count(nv, 0);
  for (int v : sets.data) ++count[v];
  inv.offset.assign(nv + 1, 0);
  for (int v = 0; v < nv; ++v) inv.offset[v + 1] = inv.offset[v] + count[v];
  inv.data.resize(sets.data.size());
  std::vector<int> fill(inv.offset.begin(), inv.offset.end() - 1);
  const int nsets = static_cast<int>(sets.offset.size()) - 1;
  for (int f = 0; f < nsets; ++f)
    for (const int* p = sets.begin(f); p != sets.end(f); ++p) inv.data[fill[*p]++] = f;
  std::vector<int> colour(nv, -1), used;
  *colours = 0;
  for (int v = 0; v < nv; ++v) {
    for (const int* f = inv.data.data() + inv.offset[v]; f != inv.data.data() + inv.offset[v + 1]; ++f)
      for (const int* u = sets.begin(*f); u != sets.end(*f); ++u)
        if (colour[*u] >= 0) {
          if (static_cast<int>(used.size()) <= colour[*u]) used.resize(colour[*u] + 1, -1);
          used[colour[*u]] = v;
        }
    int c = 0;
    while (c < static_cast<int>(used.size()) && used[c] == v) ++c;
    colour[v] = c;
    *colours = std::max(*colours, c + 1);
  }
  return colour;
}

using Operator = std::function<std::vector<Vec3d>(std::vector<Vec3d>)>;

/// Compresses the linear operator `op` (n_in points -> one point per candidate list) whose output
/// i depends only on the inputs listed in cand(i). False when an output has weight outside its
/// candidates or op(reference_in) (`reference_out` when known) and the matrix disagree.
bool compress_operator(int n_in, const Lists& cand, const Operator& op, const std::vector<Vec3d>& reference_in,
                       LimitMatrix::Sparse& out, LimitMatrix& M, const std::vector<Vec3d>* reference_out = nullptr) {
  int colours = 0;
  const std::vector<int> colour = colour_vertices(cand, n_in, &colours);
  M.colours = std::max(M.colours, colours);
  const int nprobes = (colours + 2) / 3;
  std::vector<std::vector<Vec3d>> Y(nprobes);
  for (int p = 0; p < nprobes; ++p) {
    std::vector<Vec3d> x(n_in, Vec3d(0, 0, 0));
    for (int v = 0; v < n_in; ++v)
      if (colour[v] / 3 == p) x[v][colour[v] % 3] = 1.0;
    Y[p] = op(std::move(x));
  }
  M.probes += nprobes;
  const int rows = static_cast<int>(cand.offset.size()) - 1;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<size_t>(cand.data.size()));
  for (int i = 0; i < rows; ++i) {
    double total = 0, used = 0;
    for (int p = 0; p < nprobes; ++p) total += std::abs(Y[p][i][0]) + std::abs(Y[p][i][1]) + std::abs(Y[p][i][2]);
    for (const int* u = cand.begin(i); u != cand.end(i); ++u) {
      const double w = Y[colour[*u] / 3][i][colour[*u] % 3];
      if (w == 0.0) continue;
      trip.emplace_back(i, *u, w);
      used += std::abs(w);
    }
    if (total - used > 1e-12 * std::max(1.0, total)) return false;
  }
  out.resize(rows, n_in);
  out.setFromTriplets(trip.begin(), trip.end());
  out.makeCompressed();
  const std::vector<Vec3d> check = apply_limit_matrix(out, reference_in);
  const std::vector<Vec3d> ref = reference_out ? *reference_out : op(reference_in);
  double err = 0, scale = 1e-300;
  for (const auto& p : reference_in) scale = std::max(scale, p.norm());
  for (int i = 0; i < rows; ++i) err = std::max(err, (check[i] - ref[i]).norm());
  M.max_check_error_rel = std::max(M.max_check_error_rel, err / scale);
  return err <= 1e-10 * scale;
}

/// Appends to `set` (deduplicated through stamp == mark) the vertices of the faces around v.
void add_ring(const SubdivLevel& L, int v, std::vector<int>& stamp, int mark, std::vector<int>& set) {
  if (stamp[v] != mark) stamp[v] = mark, set.push_back(v);
  for (int g : L.vert_faces[v])
    for (int u : L.faces[g])
      if (stamp[u] != mark) stamp[u] = mark, set.push_back(u);
}

/// Candidates of one refinement step P -> C: a vertex child depends on the faces around its
/// vertex, a face child on the face's corners, an edge child on its ends and the corners of its
/// faces; near T-vertices (an end is one, or a face holds one: the short edges beside a T-vertex
/// average two vertex children) on the faces around its ends.
Lists refinement_candidates(const SubdivLevel& P, const SubdivLevel& C) {
  Lists out;
  std::vector<int> stamp(P.num_vertices(), -1), set;
  std::vector<char> near_t(P.edges.size(), 0);
  for (int f = 0; f < P.num_faces(); ++f)
    if (std::find(P.face_t[f].begin(), P.face_t[f].end(), 1) != P.face_t[f].end())
      for (int e : P.face_edges[f]) near_t[e] = 1;
  for (int i = 0; i < C.num_vertices(); ++i) {
    set.clear();
    const int k = C.origin_index[i];
    if (C.origin_kind[i] == 0) add_ring(P, k, stamp, i, set);
    else if (C.origin_kind[i] == 1)
      for (int u : P.faces[k]) { if (stamp[u] != i) stamp[u] = i, set.push_back(u); }
    else if (P.t_vertex[P.edges[k][0]] || P.t_vertex[P.edges[k][1]] || near_t[k])
      for (int e : {0, 1}) add_ring(P, P.edges[k][e], stamp, i, set);
    else
      for (int f : P.edge_faces[k])
        for (int u : P.faces[f])
          if (stamp[u] != i) stamp[u] = i, set.push_back(u);
    if (C.origin_kind[i] == 2)
      for (int u : P.edges[k])
        if (stamp[u] != i) stamp[u] = i, set.push_back(u);
    out.data.insert(out.data.end(), set.begin(), set.end());
    out.close();
  }
  return out;
}

/// Vertex opposite v in face f (geometric corners), v itself when there is none (subdiv/limit.cpp).
int opposite_in_face(const SubdivLevel& L, int f, int v) {
  const std::vector<int> g = L.geometric_corners(f);
  const int n = static_cast<int>(g.size());
  const int j = static_cast<int>(std::find(g.begin(), g.end(), v) - g.begin());
  return j < n ? g[(j + 2) % n] : v;
}

/// The limit position mask of an ordinary (non-T) vertex, exactly as subdiv/limit.cpp applies it.
void limit_mask(const SubdivLevel& L, int v, std::vector<Eigen::Triplet<double>>& trip) {
  const auto& ve = L.vert_edges[v];
  const auto& vf = L.vert_faces[v];
  const int ne = static_cast<int>(ve.size()), nf = static_cast<int>(vf.size());
  auto other = [&](int e) { return L.edges[e][0] == v ? L.edges[e][1] : L.edges[e][0]; };
  const VertexRule r = L.rule[v];
  if (r == VertexRule::Smooth || r == VertexRule::Dart) {
    if (nf == 2 || nf == 0 || ne != nf) {
      trip.emplace_back(v, v, 1.0);
      return;
    }
    double fw, ew, vw;
    if (nf == 4) {
      fw = 1.0 / 36.0, ew = 1.0 / 9.0, vw = 4.0 / 9.0;
    } else {
      const double N = nf;
      fw = 1.0 / (N * (N + 5.0));
      ew = 4.0 * fw;
      vw = 1.0 - N * (ew + fw);
    }
    for (int f : vf) trip.emplace_back(v, opposite_in_face(L, f, v), fw);
    for (int e : ve) trip.emplace_back(v, other(e), ew);
    trip.emplace_back(v, v, vw);
    return;
  }
  if (r == VertexRule::Crease) {
    std::vector<float> sh(ne);
    for (int i = 0; i < ne; ++i) sh[i] = L.edge_sharpness[ve[i]];
    int ends[2];
    sdc::crease_ends(sh.data(), ne, ends);
    trip.emplace_back(v, other(ve[ends[0]]), 1.0 / 6.0);
    trip.emplace_back(v, other(ve[ends[1]]), 1.0 / 6.0);
    trip.emplace_back(v, v, 2.0 / 3.0);
    return;
  }
  trip.emplace_back(v, v, 1.0);
}

/// The limit evaluation of level L as a matrix: the masks of the ordinary vertices; the rows of
/// T-vertices stay empty (their limit is the limit of their child one step later).
bool limit_operator(SubdivLevel& L, const SchemeOptions& scheme, LimitMatrix::Sparse& out, LimitMatrix& M) {
  const int nv = L.num_vertices();
  std::vector<Eigen::Triplet<double>> trip;
  M.row_defined.assign(nv, 1);
  for (int v = 0; v < nv; ++v) {
    if (L.t_vertex[v]) M.row_defined[v] = 0;
    else limit_mask(L, v, trip);
  }
  out.resize(nv, nv);
  out.setFromTriplets(trip.begin(), trip.end());
  out.makeCompressed();
  // The reference: subdiv/limit.cpp's own masks at every vertex. Its T-vertex rows (refined once
  // more) are not compared, so the level is evaluated with the T flags cleared for the call.
  std::vector<char> t_flags(L.t_vertex.size(), 0);
  L.t_vertex.swap(t_flags);
  std::vector<Vec3d> ref;
  try {
    ref = evaluate_limit(L, scheme).positions;
  } catch (...) {
    L.t_vertex.swap(t_flags);
    throw;
  }
  L.t_vertex.swap(t_flags);
  const std::vector<Vec3d> check = apply_limit_matrix(out, L.points);
  double err = 0, scale = 1e-300;
  for (const auto& p : L.points) scale = std::max(scale, p.norm());
  for (int i = 0; i < nv; ++i)
    if (M.row_defined[i]) err = std::max(err, (check[i] - ref[i]).norm());
  M.max_check_error_rel = std::max(M.max_check_error_rel, err / scale);
  return err <= 1e-10 * scale;
}

/// A as the product of the compressed refinement steps and the compressed limit evaluation.
bool factorized(LimitMatrix& M) {
  const SubdivResult& R = M.refined;
  const size_t K = R.levels.size() - 1;
  LimitMatrix::Sparse acc, step;
  for (size_t l = 1; l <= K; ++l) {
    const SubdivLevel& P = R.levels[l - 1];
    Operator op = [&](std::vector<Vec3d> x) {  // refines the level's topology with the probe's points
      SubdivLevel& cur = M.refined.levels[l - 1];
      cur.points.swap(x);
      std::vector<Vec3d> out = refine_level(cur, R.scheme).points;
      cur.points.swap(x);
      return out;
    };
    if (!compress_operator(P.num_vertices(), refinement_candidates(P, R.levels[l]), op, P.points, step, M,
                           &R.levels[l].points))
      return false;
    if (l == 1) M.first_step = step;
    acc = l == 1 ? step : LimitMatrix::Sparse(step * acc);
  }
  SubdivLevel& LK = M.refined.levels[K];
  if (!limit_operator(LK, R.scheme, step, M)) return false;
  M.A = K == 0 ? step : LimitMatrix::Sparse(step * acc);
  M.A.prune(0.0);
  M.A.makeCompressed();
  return true;
}

/// For each vertex of the last level: the cage face it descends from (>= 0), or -(v+1) for a
/// descendant of the isolated cage vertex v.
std::vector<int> cage_ancestors(const SubdivResult& R) {
  const SubdivLevel& L0 = R.levels[0];
  std::vector<int> anc(L0.num_vertices()), top(L0.num_faces());
  for (int v = 0; v < L0.num_vertices(); ++v) anc[v] = L0.vert_faces[v].empty() ? -(v + 1) : L0.vert_faces[v][0];
  for (int f = 0; f < L0.num_faces(); ++f) top[f] = f;
  for (size_t l = 1; l < R.levels.size(); ++l) {
    const SubdivLevel& P = R.levels[l - 1];
    const SubdivLevel& C = R.levels[l];
    std::vector<int> a(C.num_vertices()), t(C.num_faces());
    for (int v = 0; v < C.num_vertices(); ++v) {
      const int i = C.origin_index[v];
      if (C.origin_kind[v] == 0) a[v] = anc[i];
      else if (C.origin_kind[v] == 1) a[v] = top[i];
      else a[v] = P.edge_faces[i].empty() ? anc[P.edges[i][0]] : top[P.edge_faces[i][0]];
    }
    for (int f = 0; f < C.num_faces(); ++f) t[f] = top[C.face_parent[f]];
    anc.swap(a);
    top.swap(t);
  }
  return anc;
}

/// Fallback: the whole chain (refinements and limit) compressed at once, candidates `rings`
/// face rings around the cage face each output descends from.
bool whole_chain(LimitMatrix& M, int rings) {
  const SubdivResult& R = M.refined;
  const Lists sets = candidate_sets(R.levels[0], rings);
  const std::vector<int> anc = cage_ancestors(R);
  Lists cand;
  for (int a : anc) {
    if (a < 0) cand.data.push_back(-a - 1);
    else cand.data.insert(cand.data.end(), sets.begin(a), sets.end(a));
    cand.close();
  }
  Operator op = [&](std::vector<Vec3d> x) {
    SubdivLevel cur = R.levels[0];
    cur.points = std::move(x);
    for (size_t l = 1; l < R.levels.size(); ++l) cur = refine_level(cur, R.scheme);
    return evaluate_limit(cur, R.scheme).positions;
  };
  M.rings = rings;
  M.first_step = LimitMatrix::Sparse();
  M.row_defined.assign(anc.size(), 1);
  return compress_operator(R.levels[0].num_vertices(), cand, op, R.levels[0].points, M.A, M);
}

}  // namespace

std::vector<Vec3d> apply_limit_matrix(const LimitMatrix::Sparse& A, const std::vector<Vec3d>& points) {
  std::vector<Vec3d> out(A.rows(), Vec3d(0, 0, 0));
  for (int i = 0; i < A.outerSize(); ++i)
    for (LimitMatrix::Sparse::InnerIterator it(A, i); it; ++it) out[i] += it.value() * points[it.col()];
  return out;
}

LimitMatrix build_limit_matrix(const RawMesh& cage, const LimitMatrixOptions& options) {
  if (options.levels < 0 || options.levels > 6)
    throw UsageError("limit matrix levels must be in [0,6], got " + std::to_string(options.levels));
  LimitMatrix M;
  SubdivOptions so;
  so.levels = options.levels;
  so.t_angle_tolerance_deg = options.t_angle_tolerance_deg;
  M.refined = refine(cage, so);
  if (factorized(M)) return M;
  for (int rings = 2; rings <= 3; ++rings)
    if (whole_chain(M, rings)) return M;
  throw std::runtime_error("limit matrix: the column compression could not be verified (error " +
                           std::to_string(M.max_check_error_rel) + " of the diagonal)");
}

}  // namespace qc
