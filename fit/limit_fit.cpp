#include "fit/limit_fit.h"

#include "core/errors.h"
#include "core/geometry.h"
#include "core/stopwatch.h"
#include "fit/limit_matrix.h"
#include "subdiv/limit.h"
#include "subdiv/t_split.h"

#include <Eigen/Sparse>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>

namespace qc {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Trip = Eigen::Triplet<double>;

/// The displacement of every cage vertex as a linear function of the free variables:
/// d_v = sum_k dir_k * y_k (3n x m matrix P), by the constraint classes of the header.
SpMat parametrization(const SubdivLevel& L, LimitFitStats& st) {
  const int n = L.num_vertices();
  std::vector<std::vector<std::pair<int, Vec3d>>> terms(n);
  int vars = 0;
  for (int v = 0; v < n; ++v) {
    if (L.t_vertex[v] || L.vert_faces[v].empty() || L.vert_nonmanifold[v]) continue;
    if (L.rule[v] == VertexRule::Smooth || L.rule[v] == VertexRule::Dart) {
      for (int c = 0; c < 3; ++c) {
        Vec3d e(0, 0, 0);
        e[c] = 1;
        terms[v].push_back({vars++, e});
      }
      ++st.free_vertices;
      continue;
    }
    std::vector<int> ends;
    for (int e : L.vert_edges[v])
      if (L.edge_sharpness[e] > 0.0f) ends.push_back(L.edges[e][0] == v ? L.edges[e][1] : L.edges[e][0]);
    const Vec3d dir = ends.size() == 2 ? L.points[ends[1]] - L.points[ends[0]] : Vec3d(0, 0, 0);
    if (L.rule[v] == VertexRule::Crease && dir.norm() > 0) {
      terms[v].push_back({vars++, dir / dir.norm()});
      ++st.sliding_vertices;
    }
  }
  for (int t = 0; t < n; ++t) {
    if (!L.t_vertex[t]) continue;
    const auto& fv = L.faces[L.t_face[t]];
    const int k = static_cast<int>(std::find(fv.begin(), fv.end(), t) - fv.begin()), m = static_cast<int>(fv.size());
    const int a = fv[(k + m - 1) % m], b = fv[(k + 1) % m];
    if (L.t_vertex[a] || L.t_vertex[b]) continue;
    const Vec3d ab = L.points[b] - L.points[a];
    const double s = ab.sqrnorm() > 0 ? std::clamp(dot(L.points[t] - L.points[a], ab) / ab.sqrnorm(), 0.0, 1.0) : 0.5;
    for (const auto& [k2, d] : terms[a]) terms[t].push_back({k2, (1 - s) * d});
    for (const auto& [k2, d] : terms[b]) terms[t].push_back({k2, s * d});
    ++st.t_vertices;
  }
  st.cage_vertices = n;
  st.fixed_vertices = n - st.free_vertices - st.sliding_vertices - st.t_vertices;
  std::vector<Trip> trip;
  for (int v = 0; v < n; ++v)
    for (const auto& [k, d] : terms[v])
      for (int c = 0; c < 3; ++c)
        if (d[c] != 0) trip.emplace_back(3 * v + c, k, d[c]);
  SpMat P(3 * n, vars);
  P.setFromTriplets(trip.begin(), trip.end());
  return P;
}

/// n x n -> 3n x 3n, M (x) I3 with unknowns interleaved (3v + c).
SpMat kron3(const SpMat& M) {
  std::vector<Trip> trip;
  trip.reserve(static_cast<size_t>(M.nonZeros()) * 3);
  for (int j = 0; j < M.outerSize(); ++j)
    for (SpMat::InnerIterator it(M, j); it; ++it)
      for (int c = 0; c < 3; ++c) trip.emplace_back(3 * it.row() + c, 3 * it.col() + c, it.value());
  SpMat K(3 * M.rows(), 3 * M.cols());
  K.setFromTriplets(trip.begin(), trip.end());
  return K;
}

/// Umbrella operator of the cage (edges of the level), rows of isolated vertices empty.
SpMat umbrella(const SubdivLevel& L) {
  const int n = L.num_vertices();
  std::vector<Trip> trip;
  for (int v = 0; v < n; ++v) {
    const auto& ve = L.vert_edges[v];
    if (ve.empty()) continue;
    trip.emplace_back(v, v, 1.0);
    for (int e : ve) trip.emplace_back(v, L.edges[e][0] == v ? L.edges[e][1] : L.edges[e][0], -1.0 / ve.size());
  }
  SpMat U(n, n);
  U.setFromTriplets(trip.begin(), trip.end());
  return U;
}

/// Block diagonal of the tangent projectors I - n n^T at the cage vertices (area-weighted
/// Newell normals of the incident faces).
SpMat tangent_projectors(const SubdivLevel& L) {
  const int n = L.num_vertices();
  std::vector<Trip> trip;
  for (int v = 0; v < n; ++v) {
    Vec3d nv(0, 0, 0);
    for (int f : L.vert_faces[v]) nv += newell_normal(L.points, L.faces[f]);
    if (nv.norm() == 0) continue;
    nv /= nv.norm();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) trip.emplace_back(3 * v + r, 3 * v + c, (r == c ? 1.0 : 0.0) - nv[r] * nv[c]);
  }
  SpMat T(3 * n, 3 * n);
  T.setFromTriplets(trip.begin(), trip.end());
  return T;
}

/// Pairs whose normals are farther apart than this (cos 60 degrees) get no weight: a limit point
/// near a thin part of M may be closest to the wrong side of it.
constexpr double kCompatibleNormalCos = 0.5;
/// The level-(K+1) repair after the fit is kept when it raises the two-sided maximum distance by
/// at most this factor (kitten@1000: 1.01; where it would cost the Hausdorff distance, 1.4-1.5).
constexpr double kRepairMaxRise = 1.02;
/// Cap of the extra weight of far pairs (LimitFitOptions::far_emphasis).
constexpr double kMaxEmphasis = 100.0;

/// Unit normals of the limit points (sum of the Newell normals of the sampled faces around them).
std::vector<Vec3d> limit_normals(const std::vector<std::vector<int>>& faces, const std::vector<Vec3d>& p) {
  std::vector<Vec3d> n(p.size(), Vec3d(0, 0, 0));
  for (const auto& f : faces) {
    const Vec3d fn = newell_normal(p, f);
    for (int v : f) n[v] += fn;
  }
  for (auto& x : n)
    if (x.norm() > 0) x /= x.norm();
  return n;
}

/// Closest points on M of the sampled limit points, M's normals there, the pair weights
/// (normal compatibility), distance statistics.
struct Correspondence {
  std::vector<Vec3d> q, n;
  std::vector<double> w;
  std::vector<FaceHandle> hint;
  double rms = 0, max = 0;
};

void correspond(const SurfaceIndex& M, const std::vector<Vec3d>& p, const std::vector<int>& rows,
                const std::vector<std::vector<int>>& faces, Correspondence& c) {
  const std::vector<Vec3d> nl = limit_normals(faces, p);
  c.q.assign(p.size(), Vec3d(0, 0, 0));
  c.n.assign(p.size(), Vec3d(0, 0, 0));
  c.w.assign(p.size(), 0.0);
  c.hint.resize(p.size());
  double sum = 0;
  c.max = 0;
  for (int i : rows) {
    const ClosestPoint cp = M.closest_from(p[i], c.hint[i]);
    c.hint[i] = cp.location.face;
    c.q[i] = cp.point;
    c.n[i] = M.normal_at(cp.location);
    c.w[i] = nl[i].norm() == 0 || dot(nl[i], c.n[i]) >= kCompatibleNormalCos ? 1.0 : 0.0;
    sum += cp.distance * cp.distance;
    c.max = std::max(c.max, cp.distance);
  }
  c.rms = rows.empty() ? 0 : std::sqrt(sum / rows.size());
}

/// Reference side: each vertex m of M, its closest point on the current limit mesh (fan
/// triangles of the sampled faces) as barycentric weights of three limit rows.
struct ReverseCorrespondence {
  std::vector<std::array<int, 3>> rows;
  std::vector<Vec3d> bary, m;
};

/// The fan triangles of the sampled faces as a triangle soup (three vertices of its own each),
/// built once: each reverse correspondence only moves its points.
struct LimitSoup {
  TriMesh mesh;
  std::vector<std::array<int, 3>> tri;  // limit rows of each triangle's corners
};

LimitSoup make_soup(const std::vector<std::vector<int>>& faces) {
  LimitSoup s;
  for (const auto& f : faces)
    for (size_t j = 1; j + 1 < f.size(); ++j) {
      const VertexHandle a = s.mesh.add_vertex(Vec3d(0, 0, 0));  // handles 3k, 3k+1, 3k+2 in order
      const VertexHandle b = s.mesh.add_vertex(Vec3d(0, 0, 0));
      const VertexHandle c = s.mesh.add_vertex(Vec3d(0, 0, 0));
      s.mesh.add_face(a, b, c);
      s.tri.push_back({f[0], f[j], f[j + 1]});
    }
  return s;
}

ReverseCorrespondence correspond_reverse(const SurfaceIndex& M, LimitSoup& soup, const std::vector<Vec3d>& p) {
  const auto& tri = soup.tri;
  for (size_t k = 0; k < tri.size(); ++k)
    for (int j = 0; j < 3; ++j) soup.mesh.set_point(VertexHandle(static_cast<int>(3 * k + j)), p[tri[k][j]]);
  ReverseCorrespondence rc;
  if (tri.empty()) return rc;
  const SurfaceIndex limit(soup.mesh);
  const TriMesh& mesh = M.mesh();
  FaceHandle hint;
  for (VertexHandle v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    const Vec3d m = mesh.point(v);
    const ClosestPoint cp = limit.closest_from(m, hint);
    hint = cp.location.face;
    if (!cp.location.face.is_valid()) continue;
    rc.rows.push_back(tri[cp.location.face.idx()]);
    rc.bary.push_back(cp.location.bary);
    rc.m.push_back(m);
  }
  return rc;
}

/// The largest distance of a vertex of M to its point of the limit mesh in `rc` (the pairs of an
/// earlier limit, moved with it: an upper bound of its distance to the limit mesh).
double reverse_max(const ReverseCorrespondence& rc, const std::vector<Vec3d>& p) {
  double out = 0;
  for (size_t k = 0; k < rc.m.size(); ++k) {
    Vec3d q(0, 0, 0);
    for (int j = 0; j < 3; ++j) q += rc.bary[k][j] * p[rc.rows[k][j]];
    out = std::max(out, (q - rc.m[k]).norm());
  }
  return out;
}

/// Limit faces whose Newell normal points against M's normals at their corners.
std::vector<char> flipped_faces(const std::vector<std::vector<int>>& faces, const std::vector<Vec3d>& p,
                                const Correspondence& c) {
  std::vector<char> out(faces.size(), 0);
  for (size_t f = 0; f < faces.size(); ++f) {
    Vec3d m(0, 0, 0);
    for (int v : faces[f]) m += c.n[v];
    out[f] = dot(newell_normal(p, faces[f]), m) < 0 ? 1 : 0;
  }
  return out;
}

/// The fit's fixed data: the limit matrix, the sampled rows, the parametrization and the
/// constant normal-equation terms in the free variables.
struct Problem {
  LimitMatrix lm;
  std::vector<int> rows;                    // sampled rows (defined, on non-hole last-level faces)
  std::vector<std::vector<int>> faces;      // non-hole last-level faces with defined rows
  std::vector<int> face_ids;                // their indices in the last level
  SpMat P;                                  // displacement = P * variables (3n x m)
  SpMat fixed_y;                            // P^T (fairness + tangent terms) P
  SpMat fair_tangent;                       // fairness + tangent terms (3n x 3n), for the right side
  std::vector<int> t_face;                  // per cage vertex: face of the T-vertex refine() finds, -1
};

/// Fills the empty rows of the level-K T-vertices with the mean of the rows of the two ends of
/// their long edge (the T-vertex sits at its midpoint; its limit is taken a step later and differs
/// by O(h^2)), so that the limit mesh used for the reference side and the step guard has no
/// holes. The fitted samples stay the exact rows. Returns which rows are filled now.
std::vector<char> approximate_t_rows(LimitMatrix& lm) {
  const SubdivLevel& L = lm.last_level();
  std::vector<char> has(lm.row_defined.begin(), lm.row_defined.end());
  std::vector<Trip> trip;
  for (int i = 0; i < lm.A.outerSize(); ++i)
    for (LimitMatrix::Sparse::InnerIterator it(lm.A, i); it; ++it) trip.emplace_back(i, it.col(), it.value());
  for (int t = 0; t < L.num_vertices(); ++t) {
    if (has[t] || !L.t_vertex[t]) continue;
    const auto& fv = L.faces[L.t_face[t]];
    const int n = static_cast<int>(fv.size());
    const int k = static_cast<int>(std::find(fv.begin(), fv.end(), t) - fv.begin());
    const int a = fv[(k + n - 1) % n], b = fv[(k + 1) % n];
    if (!lm.row_defined[a] || !lm.row_defined[b]) continue;
    for (int e : {a, b})
      for (LimitMatrix::Sparse::InnerIterator it(lm.A, e); it; ++it) trip.emplace_back(t, it.col(), 0.5 * it.value());
    has[t] = 1;
  }
  lm.A.setFromTriplets(trip.begin(), trip.end());
  return has;
}

Problem set_up(const RawMesh& cage, const LimitFitOptions& o, LimitFitStats& st) {
  Problem pr;
  const auto t0 = std::chrono::steady_clock::now();
  pr.lm = build_limit_matrix(cage, {o.levels, o.t_angle_tolerance_deg});
  st.seconds_matrix = seconds_since(t0);
  st.colours = pr.lm.colours;
  st.probes = pr.lm.probes;
  const SubdivLevel& L0 = pr.lm.refined.levels[0];
  const SubdivLevel& LK = pr.lm.last_level();
  const std::vector<char> has_row = approximate_t_rows(pr.lm);
  std::vector<char> used(LK.num_vertices(), 0);
  for (int f = 0; f < LK.num_faces(); ++f) {
    if (LK.face_hole[f]) continue;
    bool defined = true;
    for (int v : LK.faces[f]) used[v] = 1, defined = defined && has_row[v];
    if (defined) pr.faces.push_back(LK.faces[f]), pr.face_ids.push_back(f);
  }
  for (int i = 0; i < LK.num_vertices(); ++i)
    if (used[i] && pr.lm.row_defined[i]) pr.rows.push_back(i);
  st.samples = static_cast<long>(pr.rows.size());
  pr.P = parametrization(L0, st);
  pr.t_face.assign(L0.num_vertices(), -1);
  TSplitOptions to;
  to.angle_tolerance_deg = o.t_angle_tolerance_deg;
  for (const TVertex& t : find_t_vertices(pr.lm.refined.cage, to)) pr.t_face[t.vertex] = t.face;
  const double n = std::max(1, L0.num_vertices());
  const SpMat U = umbrella(L0);
  pr.fair_tangent = kron3(SpMat(U.transpose() * U)) * (o.fairness / n) + tangent_projectors(L0) * (o.tangent_weight / n);
  const SpMat& fixed = pr.fair_tangent;
  pr.fixed_y = pr.P.transpose() * fixed * pr.P;
  return pr;
}

/// The data terms of one step as an operator on cage displacements (n x 3, one row per cage
/// vertex): per sampled row i (limit point p_i = A_i x) the point-to-plane weight w_i n_i n_i^T plus
/// point_weight I, per vertex m of M the squared weight of its barycentric limit point; all over s.
/// H(V) = A^T G(A V), never multiplied out: no assembly per step, one sparse product each way.
struct DataOperator {
  using Rows3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
  const Problem& pr;
  const Correspondence& c;
  const ReverseCorrespondence& rc;
  std::vector<double> wref;     // squared weight of each reference pair
  std::vector<double> wsample;  // weight of each sampled row (per row of A; tail_emphasis)
  double s = 1, point_weight = 0;

  Rows3 gradient_rows(const Rows3& S) const {  // G(S): rows of A x 3
    Rows3 G = Rows3::Zero(S.rows(), 3);
    for (int i : pr.rows) {
      const Eigen::Vector3d n(c.n[i][0], c.n[i][1], c.n[i][2]);
      const Eigen::Vector3d si = S.row(i).transpose();
      G.row(i) += (wsample[i] / s) * ((c.w[i] * n.dot(si)) * n + point_weight * si).transpose();
    }
    for (size_t k = 0; k < rc.m.size(); ++k) {
      Eigen::RowVector3d q = Eigen::RowVector3d::Zero();
      for (int j = 0; j < 3; ++j) q += rc.bary[k][j] * S.row(rc.rows[k][j]);
      for (int j = 0; j < 3; ++j) G.row(rc.rows[k][j]) += (wref[k] * rc.bary[k][j] / s) * q;
    }
    return G;
  }
  Rows3 apply(const Rows3& V) const {
    const Rows3 S = pr.lm.A * V;
    return pr.lm.A.transpose() * gradient_rows(S);
  }
  /// Per cage vertex the diagonal 3x3 block of H (Jacobi preconditioner).
  std::vector<Eigen::Matrix3d> blocks() const {
    const auto& A = pr.lm.A;
    std::vector<Eigen::Matrix3d> B(A.cols(), Eigen::Matrix3d::Zero());
    for (int i : pr.rows) {
      const Eigen::Vector3d n(c.n[i][0], c.n[i][1], c.n[i][2]);
      const Eigen::Matrix3d h = (wsample[i] / s) * (c.w[i] * n * n.transpose() + point_weight * Eigen::Matrix3d::Identity());
      for (LimitMatrix::Sparse::InnerIterator it(A, i); it; ++it) B[it.col()] += (it.value() * it.value()) * h;
    }
    std::vector<double> acc(A.cols(), 0.0);
    std::vector<int> touched;
    for (size_t k = 0; k < rc.m.size(); ++k) {
      touched.clear();
      for (int j = 0; j < 3; ++j)
        for (LimitMatrix::Sparse::InnerIterator it(A, rc.rows[k][j]); it; ++it) {
          if (acc[it.col()] == 0.0) touched.push_back(static_cast<int>(it.col()));
          acc[it.col()] += rc.bary[k][j] * it.value();
        }
      for (int v : touched) B[v] += Eigen::Matrix3d::Identity() * (wref[k] * acc[v] * acc[v] / s), acc[v] = 0.0;
    }
    return B;
  }
};

using Rows3 = DataOperator::Rows3;

Rows3 as_rows(const Eigen::VectorXd& v) { return Eigen::Map<const Rows3>(v.data(), v.size() / 3, 3); }
Eigen::VectorXd as_vector(const Rows3& r) { return Eigen::Map<const Eigen::VectorXd>(r.data(), r.size()); }

/// Jacobi-preconditioned conjugate gradients on (P^T H P + F) y = rhs.
Eigen::VectorXd pcg(const DataOperator& H, const SpMat& P, const SpMat& F, const Eigen::VectorXd& rhs,
                    const LimitFitOptions& o, int* iterations) {
  Eigen::VectorXd diag = F.diagonal();
  const std::vector<Eigen::Matrix3d> B = H.blocks();
  for (int k = 0; k < P.outerSize(); ++k) {
    // The column's entries per cage vertex (3v + c): the direction of variable k at v.
    int v = -1;
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    auto flush = [&] { if (v >= 0) diag[k] += d.dot(B[v] * d); };
    for (SpMat::InnerIterator it(P, k); it; ++it) {
      const int u = static_cast<int>(it.row() / 3);
      if (u != v) flush(), v = u, d.setZero();
      d[it.row() % 3] = it.value();
    }
    flush();
  }
  const double eps = 1e-9 * std::max(1e-300, diag.cwiseAbs().mean());
  auto apply = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
    return P.transpose() * as_vector(H.apply(as_rows(P * y))) + F * y + eps * y;
  };
  const Eigen::VectorXd inv = (diag.array() + eps).inverse().matrix();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(rhs.size()), r = rhs, z = inv.cwiseProduct(r), d = z;
  double rz = r.dot(z);
  const double stop = o.solver_tolerance * o.solver_tolerance * rhs.squaredNorm();
  int it = 0;
  for (; it < o.solver_max_iterations && r.squaredNorm() > stop; ++it) {
    const Eigen::VectorXd q = apply(d);
    const double alpha = rz / d.dot(q);
    y += alpha * d;
    r -= alpha * q;
    z = inv.cwiseProduct(r);
    const double rz1 = r.dot(z);
    d = z + (rz1 / rz) * d;
    rz = rz1;
  }
  *iterations += it;
  return y;
}

/// One least-squares step: the increment of the cage positions (3n, interleaved); `reg` scales the
/// fairness and tangent terms (LimitFitOptions::regularization_decay).
Eigen::VectorXd solve_step(const Problem& pr, const std::vector<Vec3d>& p, const Correspondence& c,
                           const ReverseCorrespondence& rc, const Eigen::VectorXd& D, const LimitFitOptions& o,
                           double reg, LimitFitStats& st) {
  DataOperator H{pr, c, rc, {}, std::vector<double>(pr.lm.A.rows(), 1.0), std::max<double>(1, pr.rows.size()), o.point_weight};
  // The pairs of either side farther than half that side's maximum: 1 + tail_emphasis t^2, t the
  // excess over the half maximum in units of the half maximum (the Hausdorff distance's tips).
  auto tail = [&](double d, double dmax) {
    return d > 0.5 * dmax && dmax > 0 ? 1 + o.tail_emphasis * std::pow((d - 0.5 * dmax) / (0.5 * dmax), 2) : 1.0;
  };
  for (int i : pr.rows) H.wsample[i] = tail((p[i] - c.q[i]).norm(), c.max);
  const double s = H.s;
  // Reference-side pairs, scaled so that their mean enters with reference_weight; pairs farther
  // than the RMS get more weight (1 + far_emphasis (d / rms)^2, at most kMaxEmphasis): parts of M
  // the limit does not reach (tips, thin features) set the Hausdorff distance.
  const double wr2 = rc.m.empty() ? 0.0 : o.reference_weight * s / rc.m.size();
  std::vector<Vec3d> q(rc.m.size(), Vec3d(0, 0, 0));
  double ms = 0;
  for (size_t k = 0; k < rc.m.size(); ++k) {
    for (int j = 0; j < 3; ++j) q[k] += rc.bary[k][j] * p[rc.rows[k][j]];
    ms += (q[k] - rc.m[k]).sqrnorm();
  }
  ms = rc.m.empty() ? 0 : ms / rc.m.size();
  H.wref.resize(rc.m.size());
  double rmax = 0;
  for (size_t k = 0; k < rc.m.size(); ++k) rmax = std::max(rmax, (q[k] - rc.m[k]).norm());
  for (size_t k = 0; k < rc.m.size(); ++k) {
    const double far = ms > 0 ? (q[k] - rc.m[k]).sqrnorm() / ms : 0;
    H.wref[k] = wr2 * (1 + std::min(kMaxEmphasis, o.far_emphasis * far)) * tail((q[k] - rc.m[k]).norm(), rmax);
  }
  // Gradient rows of the data terms at the current limit points (the point-to-point share of a
  // sample only where its pair counts, w_i = 1).
  Rows3 G = Rows3::Zero(pr.lm.A.rows(), 3);
  for (int i : pr.rows) {
    if (c.w[i] == 0) continue;
    const Vec3d r = p[i] - c.q[i];
    const Vec3d g = (H.wsample[i] / s) * (dot(c.n[i], r) * c.n[i] + o.point_weight * r);
    G.row(i) += Eigen::RowVector3d(g[0], g[1], g[2]);
  }
  for (size_t k = 0; k < rc.m.size(); ++k) {
    const Vec3d e = q[k] - rc.m[k];
    for (int j = 0; j < 3; ++j)
      G.row(rc.rows[k][j]) += (H.wref[k] * rc.bary[k][j] / s) * Eigen::RowVector3d(e[0], e[1], e[2]);
  }
  Eigen::VectorXd b = as_vector(Rows3(pr.lm.A.transpose() * G));
  b += reg * (pr.fair_tangent * D);
  const Eigen::VectorXd y = pcg(H, pr.P, SpMat(reg * pr.fixed_y), -(pr.P.transpose() * b), o, &st.solver_iterations);
  return pr.P * y;
}

/// Keeps the T-vertices refine() finds (on the split cage of the matrix) those of the cage: where a
/// step turns an n-gon corner straight (or a T corner bent), the corners of the faces around that
/// vertex go back to their previous positions, until the T-vertices agree (false if they do
/// not after a few rounds). The matrix describes the scheme of the original T-vertices only.
bool keep_t_structure(const Problem& pr, const std::vector<Vec3d>& previous, std::vector<Vec3d>& x, double angle_deg,
                      long* reverted) {
  RawMesh cage = pr.lm.refined.cage;
  TSplitOptions o;
  o.angle_tolerance_deg = angle_deg;
  const SubdivLevel& L0 = pr.lm.refined.levels[0];
  for (int round = 0; round < 4; ++round) {
    cage.points = x;
    std::vector<char> is_t(x.size(), 0);
    bool same = true;
    auto revert = [&](int, int v) {  // the T test reads the corners of every face around v
      for (int g : L0.vert_faces[v])
        for (int u : L0.faces[g]) {
          if (x[u] != previous[u]) ++*reverted;
          x[u] = previous[u];
        }
      same = false;
    };
    for (const TVertex& t : find_t_vertices(cage, o)) {
      is_t[t.vertex] = 1;
      if (pr.t_face[t.vertex] != t.face) revert(t.face, t.vertex);
    }
    for (size_t v = 0; v < x.size(); ++v)
      if (pr.t_face[v] >= 0 && !is_t[v]) revert(pr.t_face[v], static_cast<int>(v));
    if (same) return true;
  }
  return false;
}

/// Faces the corner test (flipped_faces) may misjudge one level finer: the Newell normal more than
/// 60 degrees from the sum of M's normals at the sampled corners' closest points, or those normals
/// disagreeing (|sum| < 0.8 per corner: sharp features, thin parts of M).
void mark_ambiguous(const std::vector<std::vector<int>>& faces, const std::vector<Vec3d>& p, const Correspondence& c,
                    std::vector<char>& mark) {
  for (size_t f = 0; f < faces.size(); ++f) {
    Vec3d m(0, 0, 0);
    int k = 0;
    for (int v : faces[f])
      if (c.n[v].sqrnorm() > 0) m += c.n[v], ++k;
    const Vec3d n = newell_normal(p, faces[f]);
    const double nm = n.norm() * m.norm();
    if (!(nm > 0) || dot(n, m) < 0.5 * nm || m.norm() < 0.8 * k) mark[f] = 1;
  }
}

/// The level-(K+1) limit faces below the sampled faces flagged in `cand` (indices of pr.faces),
/// tested as core/metrics.h counts flipped faces (orientation_against: the Newell normal against
/// M's triangle closest to the centroid). Evaluated on the level-K faces two rings around the
/// candidates (extract_faces), refined once and moved to the limit: exact for the candidates'
/// children. Per checked child face: its parent (index of pr.faces) and whether it flips.
std::vector<std::pair<int, char>> fine_flips(const SurfaceIndex& M, const Problem& pr, const std::vector<Vec3d>& x,
                                             const std::vector<char>& cand) {
  std::vector<std::pair<int, char>> out;
  const SubdivLevel& L = pr.lm.last_level();
  std::vector<char> keep(L.num_faces(), 0), vmark(L.num_vertices(), 0);
  std::vector<int> parent_of(L.num_faces(), -1);
  for (size_t f = 0; f < cand.size(); ++f)
    if (cand[f]) keep[pr.face_ids[f]] = 1, parent_of[pr.face_ids[f]] = static_cast<int>(f);
  if (std::find(keep.begin(), keep.end(), 1) == keep.end()) return out;
  for (int ring = 0; ring < 2; ++ring) {
    for (int f = 0; f < L.num_faces(); ++f)
      if (keep[f])
        for (int v : L.faces[f]) vmark[v] = 1;
    for (int v = 0; v < L.num_vertices(); ++v)
      if (vmark[v])
        for (int g : L.vert_faces[v]) keep[g] = 1;
  }
  SubdivLevel S = extract_faces(L, keep);
  S.points = apply_limit_matrix(pr.lm.first_step, x);
  std::vector<int> level_face;  // extract_faces keeps the kept faces in order
  for (int f = 0; f < L.num_faces(); ++f)
    if (keep[f]) level_face.push_back(f);
  const SubdivLevel C = refine_level(S, pr.lm.refined.scheme);
  const std::vector<Vec3d> lp = evaluate_limit(C, pr.lm.refined.scheme).positions;
  std::vector<Vec3d> poly;
  std::vector<int> corners;
  for (int g = 0; g < C.num_faces(); ++g) {
    const int parent = parent_of[level_face[C.face_parent[g]]];
    if (parent < 0 || C.face_hole[g]) continue;
    corners.clear();
    for (int v : C.faces[g])
      if (std::find(corners.begin(), corners.end(), v) == corners.end()) corners.push_back(v);
    poly.clear();
    for (int v : corners) poly.push_back(lp[v]);
    out.push_back({parent, static_cast<char>(flipped_against(M, poly) == 1)});
  }
  return out;
}

/// The step guard: cage vertices under limit faces that the step flips against M (flipped_faces;
/// not the `ambiguous` faces, where that test misjudges and the test one level finer after the fit
/// decides) take half of their step back, round after round (the last round sends them back
/// entirely), the T-vertices are kept with TVertexGuard::Keep (keep_t_structure). False when flips
/// or T changes remain.
bool guard_step(const Problem& pr, const Correspondence& c, const std::vector<char>& flipped0,
                const std::vector<char>& ambiguous, const std::vector<Vec3d>& x, std::vector<Vec3d>& xn, const LimitFitOptions& o, LimitFitStats& st) {
  constexpr int kRounds = 6;
  std::vector<int> stamp(x.size(), -1);
  for (int round = 0; round <= kRounds; ++round) {
    if (o.t_vertices == TVertexGuard::Keep && !keep_t_structure(pr, x, xn, o.t_angle_tolerance_deg, &st.t_reverted_vertices))
      return false;
    const std::vector<Vec3d> pn = apply_limit_matrix(pr.lm.A, xn);
    std::vector<char> bad = flipped_faces(pr.faces, pn, c);
    bool clean = true;
    for (size_t f = 0; f < bad.size(); ++f) bad[f] = bad[f] && !flipped0[f] && !ambiguous[f], clean = clean && !bad[f];
    for (size_t f = 0; f < bad.size(); ++f) {
      if (!bad[f]) continue;
      if (round == kRounds) return false;
      for (int i : pr.faces[f])
        for (LimitMatrix::Sparse::InnerIterator it(pr.lm.A, i); it; ++it) {
          const int v = static_cast<int>(it.col());
          if (stamp[v] == round) continue;
          stamp[v] = round;
          if (xn[v] != x[v]) ++st.reverted_vertices;
          xn[v] = round + 1 == kRounds ? x[v] : 0.5 * (x[v] + xn[v]);
        }
    }
    if (clean) return true;
  }
  return false;
}

/// The fitted cage against the input one level finer than the samples (level K+1, where the
/// corner test of the step guard may misjudge, core/metrics.h's test on the candidates of
/// mark_ambiguous): the cage vertices under a limit face that flips there and did not on the input
/// take half their displacement back, round after round (the last sends them back to the input).
/// Updates x, p and c; returns the vertices moved back.
long repair_fine_flips(const SurfaceIndex& M, const Problem& pr, const std::vector<Vec3d>& x0,
                       const std::vector<Vec3d>& p0, const Correspondence& c0, std::vector<Vec3d>& x,
                       std::vector<Vec3d>& p, Correspondence& c, LimitFitStats& st) {
  constexpr int kRounds = 6;
  long moved_back = 0;
  std::vector<char> cand(pr.faces.size(), 0);
  mark_ambiguous(pr.faces, p0, c0, cand);
  mark_ambiguous(pr.faces, p, c, cand);
  const auto before = fine_flips(M, pr, x0, cand);
  std::vector<int> stamp(x.size(), -1);
  for (int round = 0; round < kRounds; ++round) {
    const auto now = fine_flips(M, pr, x, cand);
    st.fine_checked += static_cast<long>(now.size());
    bool clean = true;
    for (size_t k = 0; k < now.size(); ++k) {
      if (!now[k].second || before[k].second) continue;
      clean = false;
      for (int i : pr.faces[now[k].first])
        for (LimitMatrix::Sparse::InnerIterator it(pr.lm.A, i); it; ++it) {
          const int v = static_cast<int>(it.col());
          if (stamp[v] == round || x[v] == x0[v]) continue;
          stamp[v] = round;
          ++moved_back;
          x[v] = round + 1 == kRounds ? x0[v] : 0.5 * (x0[v] + x[v]);
        }
    }
    if (clean) break;
  }
  if (moved_back > 0) {
    p = apply_limit_matrix(pr.lm.A, x);
    correspond(M, p, pr.rows, pr.faces, c);
  }
  return moved_back;
}

std::vector<Vec3d> moved(const std::vector<Vec3d>& x, const Eigen::VectorXd& delta, double alpha) {
  std::vector<Vec3d> out = x;
  for (size_t v = 0; v < x.size(); ++v)
    for (int c = 0; c < 3; ++c) out[v][c] += alpha * delta[3 * v + c];
  return out;
}

/// The two-sided data energy the fit lowers: mean squared sample distance plus reference_weight
/// times the mean squared distance of M's vertices to the limit mesh.
double data_energy(const ReverseCorrespondence& rc, const std::vector<Vec3d>& p, const Correspondence& c,
                   const LimitFitOptions& o) {
  double e = c.rms * c.rms;
  if (o.reference_weight <= 0) return e;
  double sum = 0;
  for (size_t k = 0; k < rc.m.size(); ++k) {
    Vec3d q(0, 0, 0);
    for (int j = 0; j < 3; ++j) q += rc.bary[k][j] * p[rc.rows[k][j]];
    sum += (q - rc.m[k]).sqrnorm();
  }
  return e + (rc.m.empty() ? 0.0 : o.reference_weight * sum / rc.m.size());
}

void check_options(const LimitFitOptions& o) {
  auto bad = [](const std::string& what) { throw UsageError("limit fit: " + what); };
  if (o.levels < 1 || o.levels > 4) bad("levels must be in [1,4], got " + std::to_string(o.levels));
  if (o.iterations < 0 || o.iterations > 100) bad("iterations must be in [0,100]");
  if (!(o.fairness >= 0) || !(o.point_weight >= 0) || !(o.tangent_weight >= 0) || !(o.reference_weight >= 0) ||
      !(o.far_emphasis >= 0) || !std::isfinite(o.far_emphasis) || !(o.tail_emphasis >= 0) ||
      !std::isfinite(o.tail_emphasis) ||
      !std::isfinite(o.fairness) || !std::isfinite(o.point_weight) || !std::isfinite(o.tangent_weight) ||
      !std::isfinite(o.reference_weight))
    bad("weights must be finite and >= 0");
  if (!(o.regularization_decay > 0) || !(o.regularization_decay <= 1)) bad("regularization decay must be in (0,1]");
  if (o.max_backoffs < 0 || o.solver_max_iterations < 1 || !(o.solver_tolerance > 0)) bad("solver settings out of range");
}

}  // namespace

LimitFitResult fit_limit(const RawMesh& cage, const SurfaceIndex& M, const LimitFitOptions& o) {
  check_options(o);
  const auto t0 = std::chrono::steady_clock::now();
  LimitFitResult res;
  LimitFitStats& st = res.stats;
  res.points = cage.points;
  if (cage.faces.empty() || M.num_triangles() == 0) return res;
  const Problem pr = set_up(cage, o, st);
  st.seconds_setup = seconds_since(t0) - st.seconds_matrix;
  const double diag = (M.bbox_max() - M.bbox_min()).norm();
  const double pct = diag > 0 ? 100.0 / diag : 0.0;
  std::vector<Vec3d> x = pr.lm.refined.levels[0].points;
  Eigen::VectorXd D = Eigen::VectorXd::Zero(3 * static_cast<long>(x.size()));
  Correspondence c;
  std::vector<Vec3d> p = apply_limit_matrix(pr.lm.A, x);
  correspond(M, p, pr.rows, pr.faces, c);
  st.sample_rms_before_pct = c.rms * pct;
  st.sample_max_before_pct = c.max * pct;
  auto count = [](const std::vector<char>& v) { return static_cast<long>(std::count(v.begin(), v.end(), 1)); };
  st.flipped_before = count(flipped_faces(pr.faces, p, c));
  const Correspondence c0 = c;
  const std::vector<Vec3d> p0 = p;
  double e0 = 0;
  LimitSoup soup = make_soup(pr.faces);
  ReverseCorrespondence rc;  // of the last iteration
  for (int it = 0; it < o.iterations && pr.P.cols() > 0; ++it) {
    const std::vector<char> flipped0 = flipped_faces(pr.faces, p, c);
    std::vector<char> ambiguous(pr.faces.size(), 0);  // left to the level-(K+1) test after the fit
    mark_ambiguous(pr.faces, p, c, ambiguous);
    auto tc = std::chrono::steady_clock::now();
    rc = o.reference_weight > 0 ? correspond_reverse(M, soup, p) : ReverseCorrespondence();
    st.seconds_correspond += seconds_since(tc);
    if (it == 0) e0 = data_energy(rc, p, c, o);
    tc = std::chrono::steady_clock::now();
    const double reg = std::pow(o.regularization_decay, it);
    const Eigen::VectorXd delta = solve_step(pr, p, c, rc, D, o, reg, st);
    st.seconds_solve += seconds_since(tc);
    tc = std::chrono::steady_clock::now();
    double alpha = 1;
    bool accepted = false;
    std::vector<Vec3d> xn;
    for (int k = 0; k <= o.max_backoffs && !accepted; ++k, alpha *= 0.5) {
      xn = moved(x, delta, alpha);
      accepted = guard_step(pr, c, flipped0, ambiguous, x, xn, o, st);
      if (!accepted) ++st.backoffs;
    }
    st.seconds_guard += seconds_since(tc);
    if (!accepted) {
      ++st.rejected_steps;
      break;
    }
    for (size_t v = 0; v < x.size(); ++v)
      for (int k = 0; k < 3; ++k) D[3 * v + k] += xn[v][k] - x[v][k];
    x = xn;
    ++st.iterations;
    const double before = c.rms;
    p = apply_limit_matrix(pr.lm.A, x);
    tc = std::chrono::steady_clock::now();
    correspond(M, p, pr.rows, pr.faces, c);
    st.seconds_correspond += seconds_since(tc);
    if (before - c.rms < o.min_rms_gain * before) break;
  }
  // One level finer than the samples: kept only when it does not raise the two-sided maximum
  // distance by more than 2% (the Hausdorff distance goes first; the reference side through the
  // last pairs).
  if (st.iterations > 0 && pr.lm.refined.levels.size() == 2 && pr.lm.first_step.rows() > 0) {
    const auto tr = std::chrono::steady_clock::now();
    const std::vector<Vec3d> xs = x, ps = p;
    const Correspondence cs = c;
    const long back = repair_fine_flips(M, pr, pr.lm.refined.levels[0].points, p0, c0, x, p, c, st);
    if (back > 0 && std::max(c.max, reverse_max(rc, p)) > kRepairMaxRise * std::max(cs.max, reverse_max(rc, ps))) {
      x = xs, p = ps, c = cs;
      ++st.fine_repairs_undone;
    } else {
      st.reverted_vertices += back;
    }
    st.seconds_repair = seconds_since(tr);
  }
  // Safety net for inputs where the steps did not pay off (e.g. a coarse reference whose few
  // vertices dominate the reference side): the fit never returns a higher data energy. The last
  // iteration's reference pairs, moved with the limit, bound the energy from above (a closest
  // point is no farther than any point of the limit mesh); new pairs only when that bound fails.
  if (st.iterations > 0 && data_energy(rc, p, c, o) > e0 &&
      data_energy(o.reference_weight > 0 ? correspond_reverse(M, soup, p) : ReverseCorrespondence(), p, c, o) > e0) {
    x = pr.lm.refined.levels[0].points;
    p = p0;
    c = c0;
    st.iterations = 0;
    ++st.rejected_steps;
  }
  st.sample_rms_after_pct = c.rms * pct;
  st.sample_max_after_pct = c.max * pct;
  st.flipped_after = count(flipped_faces(pr.faces, p, c));
  res.points = x;
  st.seconds_total = seconds_since(t0);
  return res;
}

}  // namespace qc
