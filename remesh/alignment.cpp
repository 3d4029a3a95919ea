// Incremental alignment (paper §3.3, §4). See alignment.h for the algorithm and the choices made.
#include "remesh/alignment.h"

#include "remesh/cross_field.h"
#include "core/errors.h"
#include "core/fast_atan2.h"
#include "remesh/features.h"
#include "core/local_projector.h"
#include "remesh/local_updates.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/constants.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <limits>
#include <numeric>
#include <thread>

namespace qc {

namespace {
// Deleted (collapsed) vertices are compacted away once they exceed this share of the vertices.
constexpr double kCompactFraction = 0.25;
}  // namespace

namespace align_detail {

namespace {

// The rotation k (the cross turned by k·90° about n: (x,y), (y,-x), (-x,-y), (-y,x)) of frame f
// most consistent with r (§4.2: maximum X_f·X_r + Y_f·Y_r).
int consistent_rotation(const Frame3& f, const Frame3& r) {
  // (the dot products spelled out: OpenMesh::dot's inner_product was not unrolled; same sums)
  auto dot3 = [](const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  const double cxx = dot3(f.x, r.x), cxy = dot3(f.x, r.y);
  const double cyx = dot3(f.y, r.x), cyy = dot3(f.y, r.y);
  const double s0 = cxx + cyy;    // X'=x,  Y'=y
  const double s1 = cyx - cxy;    // X'=y,  Y'=-x
  int k = 0;
  double best = s0;
  if (s1 > best) { best = s1; k = 1; }
  if (-s0 > best) { best = -s0; k = 2; }  // X'=-x, Y'=-y
  if (-s1 > best) { best = -s1; k = 3; }  // X'=-y, Y'=x
  return k;
}
}  // namespace

// (cos, sin) of σ = θ + δ from (cos, sin) θ without trigonometric calls when |δ| <= 0.5: Taylor
// series of sin δ to δ^13 and cos δ to δ^14 (truncation below 1e-16 there), then the angle sum.
inline void rotate_by(double ct, double st, double sigma, double delta, double* cs, double* sn) {
  if (!(std::abs(delta) <= 0.5)) {
    *cs = std::cos(sigma);
    *sn = std::sin(sigma);
    return;
  }
  const double d2 = delta * delta;
  if (d2 < 1e-6) {  // |δ| < 1e-3 (smooth rings, angle sums near 2π): δ^5/120 and δ^6/720 < 1e-17
    const double sd = delta * (1 - d2 * (1.0 / 6)), cd = 1 + d2 * (-0.5 + d2 * (1.0 / 24));
    *cs = ct * cd - st * sd;
    *sn = st * cd + ct * sd;
    return;
  }
  const double sd =
      delta * (1 + d2 * (-1.0 / 6 + d2 * (1.0 / 120 + d2 * (-1.0 / 5040 + d2 * (1.0 / 362880 + d2 * (-1.0 / 39916800 + d2 * (1.0 / 6227020800.0)))))));
  const double cd =
      1 + d2 * (-0.5 + d2 * (1.0 / 24 + d2 * (-1.0 / 720 + d2 * (1.0 / 40320 + d2 * (-1.0 / 3628800 + d2 * (1.0 / 479001600.0 + d2 * (-1.0 / 87178291200.0)))))));
  *cs = ct * cd - st * sd;
  *sn = st * cd + ct * sd;
}

// Core of §4.1 without allocation: edges[i] = neighbour i - center, out[i] its 2D point, polar[i]
// its polar angle in the frame's axes (not wrapped). Returns false for degenerate rings.
// The rotation (alignment.h: circular mean of ψ_i − φ_i weighted by w_i = |E_i projected|²) is
// accumulated as Σ w_i (cos, sin)(ψ_i − φ_i) = Σ √w_i (ex c + ey s, ey c − ex s) with
// (c, s) = (cos, sin)(φ_i), and the final points l_i (cos, sin)(φ_i + offset) reuse (c, s).
// (cos, sin) φ_i are accumulated as products of the scaled wedge rotations, each obtained from
// the wedge's (dot, |cross|) and rotate_by: one atan2 per wedge (for the angle sum) and no
// sin/cos on rings whose angle sum is within a factor 1 ± 0.5/π of 2π (π on the boundary).
static bool exponential_map_raw(const Vec3d* edges, int k, bool boundary, const Frame3& frame, Vec2d* out,
                                double* polar) {
  if (k < 2) return false;
  double total = 0;
  const int wedges = boundary ? k - 1 : k;
  // Per edge: (cos, sin) of its wedge to the next edge, and |edges[i]|.
  double small[3 * 256];
  std::vector<double> big;
  if (k > 256) big.resize(3 * static_cast<size_t>(k));
  double* wc = k > 256 ? big.data() : small;
  double* ws = wc + k;
  double* el = ws + k;
  for (int i = 0; i < k; ++i) {
    const Vec3d& a = edges[i];
    el[i] = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  }
  for (int i = 0; i < wedges; ++i) {
    const int j = i + 1 < k ? i + 1 : 0;
    const Vec3d& a = edges[i];
    const Vec3d& b = edges[j];
    const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2], cz = a[0] * b[1] - a[1] * b[0];
    const double sn = std::sqrt(cx * cx + cy * cy + cz * cz);
    const double cs = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const double t = fast_atan2(sn, cs);
    polar[j] = t;  // temporarily: angle of wedge i stored at i+1
    const double len = el[i] * el[j];  // = |(cs, sn)|
    const double inv = len > 0 ? 1.0 / len : 0.0;
    wc[i] = len > 0 ? cs * inv : 1.0;
    ws[i] = sn * inv;
    total += t;
  }
  if (!(total > 1e-12)) return false;
  const double scale = (boundary ? kPi : 2 * kPi) / total;
  // cumulative scaled angles φ_i and their (cos, sin)
  double cum = 0, c = 1, sn = 0;
  double sx = 0, sy = 0;
  for (int i = 0; i < k; ++i) {
    if (i > 0) {
      const double theta = polar[i];
      const double sigma = theta * scale;
      cum += sigma;
      double cr, sr;
      rotate_by(wc[i - 1], ws[i - 1], sigma, sigma - theta, &cr, &sr);
      const double c2 = c * cr - sn * sr, s2 = sn * cr + c * sr;
      c = c2;
      sn = s2;
    }
    const Vec3d& e = edges[i];
    const double ex = e[0] * frame.x[0] + e[1] * frame.x[1] + e[2] * frame.x[2];
    const double ey = e[0] * frame.y[0] + e[1] * frame.y[1] + e[2] * frame.y[2];
    const double r = std::sqrt(ex * ex + ey * ey);
    sx += r * (ex * c + ey * sn);
    sy += r * (ey * c - ex * sn);
    polar[i] = cum;
    out[i] = Vec2d(c, sn);  // stash (cos, sin) φ_i
  }
  const double offset = (sx == 0 && sy == 0) ? 0.0 : fast_atan2(sy, sx);
  const double so_len = std::sqrt(sx * sx + sy * sy);
  const double co = so_len > 0 ? sx / so_len : 1.0, so = so_len > 0 ? sy / so_len : 0.0;
  for (int i = 0; i < k; ++i) {
    polar[i] += offset;
    const double l = el[i];
    const double ci = out[i][0], si = out[i][1];
    out[i] = Vec2d(l * (ci * co - si * so), l * (si * co + ci * so));
  }
  return true;
}

std::vector<Vec2d> exponential_map(const Vec3d& center, const std::vector<Vec3d>& ring, bool boundary,
                                   const Frame3& frame) {
  const int k = static_cast<int>(ring.size());
  std::vector<Vec3d> e(k);
  for (int i = 0; i < k; ++i) e[i] = ring[i] - center;
  std::vector<Vec2d> out(k);
  std::vector<double> polar(k);
  if (!exponential_map_raw(e.data(), k, boundary, frame, out.data(), polar.data())) return {};
  return out;
}

// Greedy assignment of (edge, axis) pairs by increasing angle (alignment.h: candidate conflicts);
// phi[i] = polar angle of edge i (any range). The pairs within max_angle are taken in the order
// (angle, edge, axis), each when its edge and its axis are both still free. That is the same as
// taking, up to four times, the least (angle, key) pair whose edge and axis are both free: every
// pair the ordered scan skips before the next taken one has a taken edge or axis, and stays so.
// With max_angle <= π/2 an edge has at most two pairs (its nearest axis and the next one), so a
// ring has about 2k of them; four branch-free minimum scans over them replace a sort, whose
// data-dependent compares were a third of the alignment's mispredicted branches; and mostly the
// four axes' least pairs have distinct edges, which is then the answer (one scan).
static std::array<int, 4> select_candidates_polar(const double* phi, int k, double max_angle) {
  std::array<int, 4> cand{-1, -1, -1, -1};
  double small_a[4 * 64];  // every (edge, axis) slot is written; the kept ones are packed
  int small_k[4 * 64];
  std::vector<double> big_a;
  std::vector<int> big_k;
  if (k > 64) {
    big_a.resize(4 * static_cast<size_t>(k));
    big_k.resize(4 * static_cast<size_t>(k));
  }
  double* ang = k > 64 ? big_a.data() : small_a;
  int* key = k > 64 ? big_k.data() : small_k;  // 4 * edge + axis: the tie order
  int n = 0;
  for (int i = 0; i < k; ++i) {
    // wrap to [-π, π) as fmod(phi + π, 2π) - π would, without the division: the subtraction of
    // 2π is exact there (Sterbenz), so the result is bit-identical.
    double x = phi[i] + kPi;
    if (x >= 2 * kPi) x = x < 4 * kPi ? x - 2 * kPi : std::fmod(x, 2 * kPi);
    else if (x < 0) x = x >= -2 * kPi ? x + 2 * kPi : std::fmod(x, 2 * kPi) + 2 * kPi;
    const double p0 = x - kPi;
    for (int a = 0; a < 4; ++a) {
      double d = p0 - a * (kPi / 2);  // [-5π/2, π)
      d = d < -kPi ? d + 2 * kPi : d;
      d = std::abs(d);
      ang[n] = d;
      key[n] = 4 * i + a;
      n += d <= max_angle ? 1 : 0;
    }
  }
  // Fast path: the least pair of each axis. When those are four (or fewer) distinct edges, the
  // greedy order takes exactly them (no pick is ever blocked). Keys grow with t, so a strictly
  // smaller angle decides (ties keep the smaller key).
  {
    constexpr double kNone = std::numeric_limits<double>::infinity();
    double best_a[4] = {kNone, kNone, kNone, kNone};
    int best_k[4] = {-1, -1, -1, -1};
    for (int t = 0; t < n; ++t) {
      const int a = key[t] & 3;
      if (ang[t] < best_a[a]) {
        best_a[a] = ang[t];
        best_k[a] = key[t];
      }
    }
    bool distinct = true;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        distinct = distinct && (best_k[a] < 0 || best_k[b] < 0 || (best_k[a] >> 2) != (best_k[b] >> 2));
    if (distinct) {
      for (int a = 0; a < 4; ++a) cand[a] = best_k[a] < 0 ? -1 : best_k[a] >> 2;
      return cand;
    }
  }
  unsigned edge_used_small = 0;  // edges taken, for k <= 32
  std::vector<char> edge_used_big;
  if (k > 32) edge_used_big.assign(k, 0);
  unsigned axis_used = 0;
  for (int round = 0; round < 4; ++round) {
    int best = -1;
    double best_a = 0;
    int best_k = 0;
    for (int t = 0; t < n; ++t) {
      const int i = key[t] >> 2, a = key[t] & 3;
      const bool edge_free = k > 32 ? edge_used_big[i] == 0 : ((edge_used_small >> i) & 1u) == 0;
      const bool free = edge_free && ((axis_used >> a) & 1u) == 0;
      const bool better = best < 0 || ang[t] < best_a || (ang[t] == best_a && key[t] < best_k);
      if (free && better) {
        best = t;
        best_a = ang[t];
        best_k = key[t];
      }
    }
    if (best < 0) break;
    const int i = best_k >> 2, a = best_k & 3;
    cand[a] = i;
    axis_used |= 1u << a;
    if (k > 32) edge_used_big[i] = 1;
    else edge_used_small |= 1u << i;
  }
  return cand;
}

std::array<int, 4> select_candidates(const std::vector<Vec2d>& param, double max_angle_rad) {
  std::vector<double> phi(param.size());
  for (size_t i = 0; i < param.size(); ++i) phi[i] = std::atan2(param[i][1], param[i][0]);
  return select_candidates_polar(phi.data(), static_cast<int>(param.size()), max_angle_rad);
}

Frame3 consistent_frame(const Frame3& f, const Frame3& r) {
  switch (consistent_rotation(f, r)) {
    case 1: return {f.y, -f.x, f.n};
    case 2: return {-f.x, -f.y, f.n};
    case 3: return {-f.y, f.x, f.n};
    default: return f;
  }
}

// (E·X', E·Y') for the frame rotated by k (consistent_rotation) from (ex, ey) = (E·X, E·Y): the
// rotations only permute and negate the dot products (exactly).
inline Vec2d rotate_compensated(double ex, double ey, int k) {
  switch (k) {
    case 1: return Vec2d(ey, -ex);   // X' = y, Y' = -x
    case 2: return Vec2d(-ex, -ey);  // X' = -x, Y' = -y
    case 3: return Vec2d(-ey, ex);   // X' = -y, Y' = x
    default: return Vec2d(ex, ey);
  }
}

Vec2d curl_compensate(const Vec3d& e, const Frame3& fe, const Frame3& fv) {
  // consistent_frame(fe, fv) without building it.
  return rotate_compensated(OpenMesh::dot(e, fe.x), OpenMesh::dot(e, fe.y), consistent_rotation(fe, fv));
}

// The frame "at the midpoint" of an edge from the frames of its end vertices a and b (§4.2 when
// AlignmentOptions::project_edge_midpoints is off), evaluated only as far as curl compensation
// needs it: b's frame is rotated (consistent_rotation) to agree with a's, and the midpoint axes
// are the normalized means X = (x_a + x_b') / |x_a + x_b'|, Y likewise. Against a's frame this
// mean needs no rotation (the mean of a's score 2 and b''s best score beats every other
// rotation's mean), against b's it needs the inverse of b's rotation. X and Y are orthogonal to
// first order in the angle between the end frames; on a smooth field that angle is a few degrees
// per edge, and the normalization by the mean normal and the tangent-plane projection that
// CrossField::frame_at applies change E·X by second-order terms only.
EdgeCurl edge_curl(const Frame3& fa, const Frame3& fb, const Vec3d& E) {
  const int k = consistent_rotation(fb, fa);
  // b's axes after the rotation k: (x, y), (y, -x), (-x, -y), (-y, x).
  const double sx = k < 2 ? 1.0 : -1.0;              // sign of the x' source
  const double sy = (k == 0 || k == 3) ? 1.0 : -1.0;  // sign of the y' source
  const Vec3d& bx = (k & 1) ? fb.y : fb.x;
  const Vec3d& by = (k & 1) ? fb.x : fb.y;
  double X[3], Y[3];
  for (int c = 0; c < 3; ++c) {
    X[c] = fa.x[c] + sx * bx[c];
    Y[c] = fa.y[c] + sy * by[c];
  }
  const double lx = std::sqrt(X[0] * X[0] + X[1] * X[1] + X[2] * X[2]);
  const double ly = std::sqrt(Y[0] * Y[0] + Y[1] * Y[1] + Y[2] * Y[2]);
  EdgeCurl r;
  if (!(lx > 1e-9) || !(ly > 1e-9)) {  // opposite axes (a singularity between a and b): a's frame
    r.ex = E[0] * fa.x[0] + E[1] * fa.x[1] + E[2] * fa.x[2];
    r.ey = E[0] * fa.y[0] + E[1] * fa.y[1] + E[2] * fa.y[2];
  } else {
    r.ex = (E[0] * X[0] + E[1] * X[1] + E[2] * X[2]) / lx;
    r.ey = (E[0] * Y[0] + E[1] * Y[1] + E[2] * Y[2]) / ly;
  }
  r.rot[0] = 0;
  r.rot[1] = static_cast<signed char>((4 - k) & 3);
  return r;
}

Targets compute_targets(const std::array<Vec2d, 4>& c, const std::array<bool, 4>& present) {
  Targets t;
  t.n_x = int(present[0]) + int(present[2]);
  t.n_y = int(present[1]) + int(present[3]);
  // x from the Y candidates 2 (+Y, axis 1) and 4 (-Y, axis 3).
  if (present[1] && present[3]) {
    const double x2 = c[1][0], y2 = c[1][1], x4 = c[3][0], y4 = c[3][1];
    const double den = std::abs(y2) + std::abs(y4);
    t.collinear[0] = den > 0 ? (std::abs(y4) * x2 + std::abs(y2) * x4) / den : 0.5 * (x2 + x4);
    t.snap[0] = std::abs(x2) <= std::abs(x4) ? x2 : x4;
  } else if (present[1] || present[3]) {
    const double x = present[1] ? c[1][0] : c[3][0];
    t.collinear[0] = x;
    t.snap[0] = x;
  }
  if (present[0] && present[2]) t.relax[0] = 0.5 * (c[0][0] + c[2][0]);
  // y from the X candidates 1 (+X, axis 0) and 3 (-X, axis 2).
  if (present[0] && present[2]) {
    const double x1 = c[0][0], y1 = c[0][1], x3 = c[2][0], y3 = c[2][1];
    const double den = std::abs(x1) + std::abs(x3);
    t.collinear[1] = den > 0 ? (std::abs(x3) * y1 + std::abs(x1) * y3) / den : 0.5 * (y1 + y3);
    t.snap[1] = std::abs(y1) <= std::abs(y3) ? y1 : y3;
  } else if (present[0] || present[2]) {
    const double y = present[0] ? c[0][1] : c[2][1];
    t.collinear[1] = y;
    t.snap[1] = y;
  }
  if (present[1] && present[3]) t.relax[1] = 0.5 * (c[1][1] + c[3][1]);
  return t;
}

// One coordinate of §4.3: n_perp candidates on the perpendicular axis pair (collinearity and
// snapping), all_four: relaxation allowed.
static double blend_coordinate(double coll, double snap, double relax, int n_perp, bool all_four, double alpha,
                               double beta, bool* updated) {
  if (n_perp == 0) {
    *updated = false;
    return 0.0;
  }
  *updated = true;
  if (n_perp == 1) return snap;
  if (all_four) return alpha * coll + (1 - alpha - beta) * snap + beta * relax;
  return alpha * coll + (1 - alpha) * snap;
}

Vec2d blend_update(const Targets& t, double lambda, double alpha, double beta, bool* update_x, bool* update_y) {
  bool ux = false, uy = false;
  const bool four = t.n_x == 2 && t.n_y == 2;
  const double tx = blend_coordinate(t.collinear[0], t.snap[0], t.relax[0], t.n_y, four, alpha, beta, &ux);
  const double ty = blend_coordinate(t.collinear[1], t.snap[1], t.relax[1], t.n_x, four, alpha, beta, &uy);
  if (update_x) *update_x = ux;
  if (update_y) *update_y = uy;
  // (1-λ)x + λ(target) with x = 0 (v at the origin of its parameterization).
  return Vec2d(ux ? lambda * tx : 0.0, uy ? lambda * ty : 0.0);
}

std::pair<double, double> schedule(const AlignmentOptions& o, int i) {
  const int n = std::max(1, o.iterations);
  const int na = std::max(1, static_cast<int>(std::lround(o.alpha_fraction * n)));
  const int nb = std::max(1, static_cast<int>(std::lround(o.beta_fraction * n)));
  if (i < na) return {o.alpha0 * (1.0 - double(i) / na), 0.0};
  const int j = i - na;
  return {0.0, o.beta_max * std::min(1.0, double(j + 1) / nb)};
}

}  // namespace align_detail

// ---------------------------------------------------------------------------------------------
namespace {

using align_detail::Frame3;

inline Frame3 to_frame3(const Frame& f) { return Frame3{f.x, f.y, f.n}; }

inline Vec2d axis_unit(int a) {
  switch (a & 3) {
    case 0: return Vec2d(1, 0);
    case 1: return Vec2d(0, 1);
    case 2: return Vec2d(-1, 0);
    default: return Vec2d(0, -1);
  }
}
inline double dot2(const Vec2d& a, const Vec2d& b) { return a[0] * b[0] + a[1] * b[1]; }

inline Vec3d tri_normal(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  return OpenMesh::cross(b - a, c - a);
}

// Deviation in [0, π/4] from the nearest axis of an edge with (E·X, E·Y) = (ex, ey).
double deviation_of(double ex, double ey) {
  ex = std::abs(ex);
  ey = std::abs(ey);
  if (ex == 0 && ey == 0) return kPi / 4;
  const double a = fast_atan2(ey, ex);  // [0, π/2]
  return std::min(a, kPi / 2 - a);
}

double edge_deviation(const Vec3d& E, const Frame3& f) {
  return deviation_of(OpenMesh::dot(E, f.x), OpenMesh::dot(E, f.y));
}

ClosestPoint project(const SurfaceIndex& index, const Vec3d& p, double radius) {
  ClosestPoint c = index.closest_within(p, radius);
  if (!std::isfinite(c.distance)) c = index.closest(p);
  return c;
}

struct Props {
  OpenMesh::VPropHandleT<SurfaceLocation> loc;
  OpenMesh::VPropHandleT<int> kind;
  OpenMesh::EPropHandleT<bool> feat;
  OpenMesh::VPropHandleT<double> target;  // internal, removed at the end
  // internal, removed at the end: 1 + face of M holding the edge's midpoint projection in the
  // previous iteration (start of the next walk), 0 = unknown (new edges get OpenMesh's int()).
  OpenMesh::EPropHandleT<int> mid_face;
};

// ----------------------------------------------------------------------------------- §3.3 updates
// Collapse < Θmin, split > Θmax, flip when a triangle's largest angle exceeds Φmax, through the
// legality-checked operations of remesh/local_updates.h. Θ are relative to the per-vertex target.
struct LocalUpdater {
  TriMesh& m;
  const ReferenceSurface& ref;
  const WorkingMeshProps& W;
  OpenMesh::VPropHandleT<double> target;
  const AlignmentOptions& o;

  double fidelity = std::numeric_limits<double>::infinity();  // max_surface_distance of collapses/flips

  double h(VertexHandle a, VertexHandle b) const { return 0.5 * (m.property(target, a) + m.property(target, b)); }

  int threads = 1;
  std::vector<char> flag{};  // per edge: still to be visited by the current scan
  std::vector<char> obtuse{};  // per face: may have an angle above Φmax (flip scan)

  // The three scans below visit the edges in index order, as a serial loop testing every edge
  // would; the length / angle tests run first in parallel (the lengths in the motion
  // statistic's edge pass, see below), and an operation re-measures or flags the edges whose
  // test it may change (edges are only re-tested when flagged), so the operations and their
  // order are those of the serial loop.
  template <class Test>
  void flag_edges(int ne, const Test& test) {
    flag.assign(ne, 0);
    parallel_for(threads, ne, [&](int i) {
      const EdgeHandle e(i);
      flag[i] = !m.status(e).deleted() && test(e) ? 1 : 0;
    });
  }

  // Edge length tests, measured once per iteration (measure_edge, in the pass that also sums the
  // lengths for the motion statistic) and re-measured for the edges an operation changes, so
  // that the split and collapse scans need no pass of their own. Exact: a split changes only the edges at its
  // new vertex, a collapse only those at its survivor (the removed vertex's edges now end there,
  // the survivor does not move), and the targets of the old vertices never change; a length and
  // h are symmetric in the end vertices (|a - b| = |b - a| bit for bit, the same squares in the
  // same order), so the halfedge a re-measure starts from does not matter either.
  enum : char { kLong = 1, kShort = 2 };
  std::vector<char> elen_test{};  // per edge: kLong (|e| > Θmax) | kShort (|e| < Θmin)

  // The tests of |e| into elen_test; returns |e|.
  double measure_edge(EdgeHandle e) {
    const HalfedgeHandle hh = m.halfedge_handle(e, 0);
    const VertexHandle a = m.from_vertex_handle(hh), b = m.to_vertex_handle(hh);
    const double len = (m.point(a) - m.point(b)).norm();
    const double ht = h(a, b);
    elen_test[e.idx()] = static_cast<char>((len > o.split_ratio * ht ? kLong : 0) | (len < o.collapse_ratio * ht ? kShort : 0));
    return len;
  }
  // Sizes the arrays for the current edges; measure_edge must then be called for every live edge.
  void begin_measure() {
    elen_test.assign(m.n_edges(), 0);
  }
  void measure_around(VertexHandle v) {
    elen_test.resize(m.n_edges(), 0);
    for (auto hh : m.voh_range(v)) measure_edge(m.edge_handle(hh));
  }

  bool too_short(EdgeHandle e) const { return (elen_test[e.idx()] & kShort) != 0; }

  int split_long() {
    int count = 0;
    const int ne = static_cast<int>(m.n_edges());
    SplitOptions so;
    // A split changes no other old edge's end points: the tests of the measuring pass are final.
    for (int i = 0; i < ne; ++i) {
      if (!(elen_test[i] & kLong)) continue;
      EdgeHandle e(i);
      if (m.status(e).deleted()) continue;
      HalfedgeHandle hh = m.halfedge_handle(e, 0);
      const double ht = h(m.from_vertex_handle(hh), m.to_vertex_handle(hh));
      VertexHandle v = split(m, W, e, ref, so);
      if (!v.is_valid()) continue;
      m.property(target, v) = ht;
      ++count;
      measure_around(v);  // the split edge's halves and the new edges (the collapse scan tests them)
    }
    return count;
  }

  int collapse_short() {
    int count = 0;
    const int ne = static_cast<int>(m.n_edges());
    CollapseOptions co;
    co.max_surface_distance_length = fidelity;
    co.surface = std::isfinite(fidelity) ? &ref : nullptr;
    // A collapse moves the removed vertex's edges onto the survivor: they are re-measured (and
    // re-tested when the scan reaches them).
    for (int i = 0; i < ne; ++i) {
      if (!too_short(EdgeHandle(i))) continue;
      EdgeHandle e(i);
      if (m.status(e).deleted()) continue;
      HalfedgeHandle hh = m.halfedge_handle(e, 0);
      co.max_edge_length = o.split_ratio * h(m.from_vertex_handle(hh), m.to_vertex_handle(hh));
      const VertexHandle survivor = collapse_edge(m, W, e, co);
      if (!survivor.is_valid()) continue;
      ++count;
      measure_around(survivor);
    }
    return count;
  }

  // A corner of triangle (a, b, c) may exceed the angle whose cosine is cos_limit (< 0). Dot
  // products only; the caller passes a limit a little below Φmax, so this never rejects a triangle
  // that flip_wanted's atan2 angles would find above Φmax.
  // Corner p of (p, q, r) is tested as d = (q - p)·(r - p) < 0 and d² > cos_limit²·|q - p|²·|r - p|².
  // The three corners share the side vectors u = b - a, v = c - b, w = a - c: each corner's two
  // sides are one of them and the negation of another (exact: c - a = -(a - c) bit for bit), so d
  // is the negated dot product of the two (negation commutes with rounding) and the squared
  // lengths are theirs, multiplied in the same order as before.
  static bool may_have_angle_above(const Vec3d& a, const Vec3d& b, const Vec3d& c, double cos_limit) {
    const Vec3d u = b - a, v = c - b, w = a - c;
    const double uu = u.sqrnorm(), vv = v.sqrnorm(), ww = w.sqrnorm();
    const double cl2 = cos_limit * cos_limit;
    auto corner = [cl2](double d, double s1, double s2) { return d < 0 && d * d > cl2 * s1 * s2; };
    return corner(-OpenMesh::dot(u, w), uu, ww)     // a: (b - a)·(c - a), sides u, -w
           || corner(-OpenMesh::dot(v, u), vv, uu)  // b: (c - b)·(a - b), sides v, -u
           || corner(-OpenMesh::dot(w, v), ww, vv); // c: (a - c)·(b - c), sides w, -v
  }

  int flip_obtuse() {
    int count = 0;
    FlipOptions fo;
    fo.criterion = FlipCriterion::kMaxAngle;
    fo.max_angle_deg = 180.0 - o.flip_epsilon_deg;
    fo.max_surface_distance_length = fidelity;
    fo.surface = std::isfinite(fidelity) ? &ref : nullptr;
    // §3.3 flips only edges next to a triangle with an inner angle above Φmax; the cheap test below
    // skips the others before the legality checks of flip() (same flips as calling flip() on all).
    const double cos_limit = std::cos((fo.max_angle_deg - 0.5) * kPi / 180.0);
    const bool prefilter = cos_limit < 0;  // the test assumes an obtuse limit
    const int ne = static_cast<int>(m.n_edges()), nf = static_cast<int>(m.n_faces());
    // The test is one of the triangle (its three corners, each symmetric in its two sides), so it
    // runs once per face; a flip re-tests its two faces.
    auto test_face = [&](FaceHandle f) -> char {
      const HalfedgeHandle h = m.halfedge_handle(f);
      return may_have_angle_above(m.point(m.from_vertex_handle(h)), m.point(m.to_vertex_handle(h)),
                                  m.point(m.to_vertex_handle(m.next_halfedge_handle(h))), cos_limit);
    };
    if (prefilter) {
      obtuse.assign(nf, 0);
      parallel_for(threads, nf, [&](int f) {
        const FaceHandle fh(f);
        if (!m.status(fh).deleted()) obtuse[f] = test_face(fh);
      });
    }
    auto candidate = [&](EdgeHandle e) {
      if (m.is_boundary(e)) return false;
      if (!prefilter) return true;
      return obtuse[m.face_handle(m.halfedge_handle(e, 0)).idx()] || obtuse[m.face_handle(m.halfedge_handle(e, 1)).idx()];
    };
    // A flip changes the two triangles next to the four edges around it: they are re-tested.
    if (prefilter) {
      // candidate(e) for every live edge, from the few obtuse faces instead of a pass over the
      // edges: the edges of a live face are live, and an interior edge is a candidate exactly when
      // one of its two faces is obtuse.
      flag.assign(ne, 0);
      for (int f = 0; f < nf; ++f) {
        if (!obtuse[f]) continue;
        for (auto g : m.fh_range(FaceHandle(f))) {
          const EdgeHandle e = m.edge_handle(g);
          if (!m.is_boundary(e)) flag[e.idx()] = 1;
        }
      }
    } else {
      flag_edges(ne, candidate);
    }
    for (int i = 0; i < ne; ++i) {
      if (!flag[i]) continue;
      EdgeHandle e(i);
      if (m.status(e).deleted() || !candidate(e)) continue;
      if (!flip(m, W, e, fo)) continue;
      ++count;
      if (prefilter)
        for (int side = 0; side < 2; ++side) {
          const FaceHandle f = m.face_handle(m.halfedge_handle(e, side));
          obtuse[f.idx()] = test_face(f);
        }
      for (int side = 0; side < 2; ++side) {
        const HalfedgeHandle hs = m.halfedge_handle(e, side);
        for (HalfedgeHandle g = m.next_halfedge_handle(hs); g != hs; g = m.next_halfedge_handle(g)) {
          const int j = m.edge_handle(g).idx();
          if (j < ne) flag[j] = 1;
        }
      }
    }
    return count;
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
std::vector<double> edge_deviations(const TriMesh& Mp, const CrossField& field, const SurfaceIndex& index,
                                    int threads) {
  std::vector<double> dev(Mp.n_edges(), -1.0);
  parallel_for(threads, static_cast<int>(Mp.n_edges()), [&](int i) {
    EdgeHandle e(i);
    if (Mp.status(e).deleted()) return;
    HalfedgeHandle h = Mp.halfedge_handle(e, 0);
    const Vec3d a = Mp.point(Mp.from_vertex_handle(h)), b = Mp.point(Mp.to_vertex_handle(h));
    const double len = (b - a).norm();
    ClosestPoint cp = project(index, 0.5 * (a + b), std::max(0.1 * len, 1e-12));
    dev[i] = edge_deviation(b - a, to_frame3(field.frame_at(cp.location)));
  });
  return dev;
}

AlignmentStats align_to_field(TriMesh& m, const CrossField& field, const ReferenceSurface& ref,
                              const AlignmentOptions& o, Progress* progress) {
  using namespace align_detail;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  if (o.iterations < 0) throw UsageError("alignment: iterations must be >= 0");
  if (!(o.lambda > 0 && o.lambda <= 1)) throw UsageError("alignment: lambda must be in (0, 1]");
  if (!(o.split_ratio > 2 * o.collapse_ratio) || !(o.collapse_ratio >= 0))
    throw UsageError("alignment: need 0 <= collapse_ratio < split_ratio / 2");
  const int threads = resolve_threads(o.threads);

  Props P;
  AlignmentStats stats;
  stats.vertices_before = static_cast<int>(m.n_vertices());
  const SurfaceIndex& index = ref.surface();
  const bool had_loc = m.get_property_handle(P.loc, prop::kSurfaceLocation);
  const bool had_kind = m.get_property_handle(P.kind, prop::kFeatureVertex);
  const bool had_feat = m.get_property_handle(P.feat, prop::kFeatureEdge);
  const WorkingMeshProps W = WorkingMeshProps::get_or_add(m);
  P.loc = W.location;
  P.kind = W.feature_vertex;
  P.feat = W.feature_edge;
  if (!had_loc)
    for (auto v : m.vertices()) m.property(P.loc, v) = index.closest(m.point(v)).location;
  if (!had_feat)
    for (auto e : m.edges()) m.property(P.feat, e) = false;
  for (auto e : m.edges())
    if (m.is_boundary(e)) m.property(P.feat, e) = true;
  for (auto v : m.vertices()) {
    int nf = 0;
    for (auto e : m.ve_range(v)) nf += m.property(P.feat, e) ? 1 : 0;
    const int derived = nf == 0 ? kNotFeature : (nf == 2 ? kOnFeatureCurve : kFeatureCorner);
    m.property(P.kind, v) = had_kind ? std::max(m.property(P.kind, v), derived) : derived;
  }
  for (auto v : m.vertices()) m.set_normal(v, index.normal_at(m.property(P.loc, v)));
  m.add_property(P.target);
  m.add_property(P.mid_face);
  for (auto e : m.edges()) m.property(P.mid_face, e) = 0;
  for (auto v : m.vertices()) {
    double s = 0;
    int c = 0;
    for (auto w : m.vv_range(v)) {
      s += (m.point(w) - m.point(v)).norm();
      ++c;
    }
    m.property(P.target, v) = c ? s / c : 0.0;
  }

  const double max_angle = o.candidate_max_angle_deg * kPi / 180.0;
  const double well = o.well_aligned_deg * kPi / 180.0;
  LocalUpdater updater{m, ref, W, P.target, o};
  updater.threads = threads;
  if (o.max_surface_distance > 0) {
    // §3.3 updates keep M' near M as in the isotropic stage (isotropic_remesh.h): a collapse or
    // flip whose new triangles or edges leave M by more than max(d·diagonal, d_h·mean h) is skipped.
    double hsum = 0;
    for (auto v : m.vertices()) hsum += m.property(P.target, v);
    const double hmean = m.n_vertices() ? hsum / m.n_vertices() : 0.0;
    updater.fidelity = std::max(o.max_surface_distance * ref.diagonal(), o.max_surface_distance_per_length * hmean);
  }
  const LocalProjector& local = index.local_projector();

  // Per-iteration buffers (resized, not reallocated, when sizes shrink).
  std::vector<Frame3> vframe;
  // Per edge (a, b = from and to vertex of its halfedge 0), E = b - a in the frame at its
  // midpoint (§4.2) with the rotations towards both ends' frames: curl compensation then needs
  // no frame (E of the opposite halfedge is -E, whose dot products are the negated ones).
  std::vector<EdgeCurl> ecurl;
  std::vector<double> dev;
  std::vector<int> ring_off;
  std::vector<Vec2d> ring_param;
  std::vector<double> ring_polar;
  std::vector<int> ring_heh;
  std::vector<int> cand;        // per vertex 4 slots: index into the ring (global ring index) or -1
  std::vector<Vec2d> comp;      // compensated candidate coordinates per slot
  std::vector<int> link;        // per slot: -1, or (the candidate edge is a chain link) 4 w + wa for
                                // its other end w and w's slot of the edge (§4.4)
  std::vector<align_detail::Targets> targets;
  std::vector<int> chain_of, chain_fwd;  // per vertex×parity
  std::vector<Vec2d> disp;
  std::vector<Vec3d> newpos, oldpos;
  std::vector<SurfaceLocation> newloc, oldloc;
  std::vector<char> ok_ring, moved, alive;
  // Chains
  std::vector<int> ch_off, ch_v, ch_f;
  std::vector<double> ch_len;  // link lengths (per chain element, link to the next)
  struct ChainInfo {
    bool cycle = false;
    double af = 0, pf = 0, ab = 0, pb = 0;  // end virtual pieces (along, perp)
    double relax_sum = 0;
    int relax_count = 0;
  };
  std::vector<ChainInfo> chains;
  std::vector<double> ch_cum;   // cumulative link length from the chain start to each element
  std::vector<int> chain_pos;   // per vertex×parity: element index in ch_v
  std::vector<Vec3d> loc_normal;  // per vertex: M's normal at its new location (fold check)
  std::vector<char> have_normal;
  std::vector<int> ftri;            // fold check: corners of each face (-1: deleted)
  std::vector<signed char> fresult; // fold check: last test of each face
  std::vector<int> revert_stamp, ftested;

  // Edge statistics as a chunked sum (parallel.h: the same bits for any thread count).
  struct EdgeTally {
    int nondiag = 0, aligned = 0, total = 0;
    double err = 0;
    EdgeTally& operator+=(const EdgeTally& o) {
      nondiag += o.nondiag;
      aligned += o.aligned;
      total += o.total;
      err += o.err;
      return *this;
    }
  };
  auto evaluate = [&](AlignmentIterationStats& s) {
    const EdgeTally t = parallel_sum<EdgeTally>(threads, static_cast<int>(dev.size()), [&](int i) {
      EdgeTally r;
      const double d = dev[i];  // -1: deleted edge
      if (d < 0) return r;
      r.total = 1;
      if (d < kPi / 8) {
        r.nondiag = 1;
        r.err = d;
      }
      if (d < well) r.aligned = 1;
      return r;
    });
    s.aligned_share = t.nondiag ? double(t.aligned) / t.nondiag : 0.0;
    s.aligned_share_all = t.total ? double(t.aligned) / t.total : 0.0;
    s.mean_error_deg = t.nondiag ? t.err / t.nondiag * 180.0 / kPi : 0.0;
  };

  // projected: the frame at each edge midpoint is evaluated on M (the chord midpoint projected
  // onto M); otherwise it is interpolated from the end vertices' frames (edge_curl).
  // frames_ahead: the vertices [0, frames_ahead) already have their frames at their current
  // locations (evaluated during the previous iteration's §3.3 updates, see there).
  int frames_ahead = 0;
  auto compute_frames = [&](bool projected) {
    const int nv = static_cast<int>(m.n_vertices()), ne = static_cast<int>(m.n_edges());
    vframe.resize(nv);
    ecurl.resize(ne);
    dev.assign(ne, -1.0);
    parallel_for(threads, nv, [&](int i) {
      const VertexHandle v(i);
      if (i >= frames_ahead && !m.status(v).deleted()) vframe[i] = to_frame3(field.frame_at(m.property(P.loc, v)));
    });
    frames_ahead = 0;
    parallel_for(threads, ne, [&](int i) {
      EdgeHandle e(i);
      if (m.status(e).deleted()) return;
      HalfedgeHandle h = m.halfedge_handle(e, 0);
      const VertexHandle va = m.from_vertex_handle(h), vb = m.to_vertex_handle(h);
      const Vec3d a = m.point(va), b = m.point(vb);
      if (!projected) {
        ecurl[i] = edge_curl(vframe[va.idx()], vframe[vb.idx()], b - a);
        dev[i] = deviation_of(ecurl[i].ex, ecurl[i].ey);
        return;
      }
      const double len = (b - a).norm();
      const double radius = std::max(0.1 * len, 1e-12);
      const Vec3d mid = 0.5 * (a + b);
      // Walk from last iteration's midpoint location (a split or flip leaves it nearby), else
      // from an endpoint's location.
      const int hint = m.property(P.mid_face, e) - 1;
      const FaceHandle start = hint >= 0 ? FaceHandle(hint) : m.property(P.loc, m.from_vertex_handle(h)).face;
      ClosestPoint cp;
      if (!local.closest(mid, start, &cp) || !(cp.distance <= radius)) cp = project(index, mid, radius);
      m.property(P.mid_face, e) = cp.location.face.is_valid() ? cp.location.face.idx() + 1 : 0;
      const Frame3 fe = to_frame3(field.frame_at(cp.location));
      const Vec3d E = b - a;
      EdgeCurl& c = ecurl[i];
      c.ex = OpenMesh::dot(E, fe.x);
      c.ey = OpenMesh::dot(E, fe.y);
      c.rot[0] = static_cast<signed char>(consistent_rotation(fe, vframe[va.idx()]));
      c.rot[1] = static_cast<signed char>(consistent_rotation(fe, vframe[vb.idx()]));
      dev[i] = deviation_of(c.ex, c.ey);
    });
  };

  // Phase timing: lap(&bucket) adds the time since the previous lap to bucket.
  struct PhaseClock {
    std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
    void lap(double* bucket) {
      const auto now = std::chrono::steady_clock::now();
      *bucket += std::chrono::duration<double>(now - last).count();
      last = now;
    }
  } phase;
  int deleted_since_compaction = 0;
  progress_stage(progress, "align", o.iterations);
  for (int it = 0; it < o.iterations; ++it) {
    check_interrupt();
    const auto [alpha, beta] = schedule(o, it);
    phase.lap(&stats.phase_seconds.frames);
    compute_frames(o.project_edge_midpoints);
    if (it > 0) evaluate(stats.iterations.back());
    AlignmentIterationStats S;
    S.iteration = it;
    S.alpha = alpha;
    S.beta = beta;

    phase.lap(&stats.phase_seconds.frames);
    const int nv = static_cast<int>(m.n_vertices());
    // ---- §4.1/§4.2: ring parameterization, candidates, curl compensation (parallel).
    // The rings are those of m.valence(): the circulation from the vertex's halfedge, which on a
    // complex vertex passes through all its fans (OpenMesh links them by their boundary
    // halfedges; test Alignment.BowTieVertexRunsWithBothFansInItsRing). Counted in parallel; the
    // offsets are their prefix sums.
    ring_off.assign(nv + 1, 0);
    parallel_for(threads, nv, [&](int i) {
      const VertexHandle v(i);
      if (m.status(v).deleted()) return;  // ring_off[i + 1] stays 0
      // m.valence(v), counted with the kernel's inline handle accessors (the library's valence()
      // is an out-of-line checked circulator: ~290 instructions a vertex against ~90 here).
      const HalfedgeHandle h0 = m.halfedge_handle(v);
      if (!h0.is_valid()) return;
      int k = 0;
      HalfedgeHandle h = h0;
      do {
        ++k;
        h = m.ccw_rotated_halfedge_handle(h);
      } while (h != h0);
      ring_off[i + 1] = k;
    });
    for (int i = 0; i < nv; ++i) ring_off[i + 1] += ring_off[i];
    ring_param.resize(ring_off[nv]);
    ring_polar.resize(ring_off[nv]);
    ring_heh.resize(ring_off[nv]);
    cand.assign(4 * nv, -1);
    comp.assign(4 * nv, Vec2d(0, 0));
    ok_ring.assign(nv, 0);
    auto parameterize = [&](int i) {
      VertexHandle v(i);
      const int k = ring_off[i + 1] - ring_off[i];
      if (k < 2) return;
      const bool boundary = m.is_boundary(v);
      // Outgoing halfedges in counter-clockwise order; for boundary vertices the wedge from the
      // last to the first is the hole.
      HalfedgeHandle h0 = m.halfedge_handle(v);
      if (boundary) h0 = m.ccw_rotated_halfedge_handle(h0);
      Vec3d edges[256];
      if (k > 256) return;  // left where it is
      HalfedgeHandle h = h0;
      const Vec3d pv = m.point(v);
      for (int j = 0; j < k; ++j) {  // k = valence: the circulation closes after k steps
        ring_heh[ring_off[i] + j] = h.idx();
        edges[j] = m.point(m.to_vertex_handle(h)) - pv;
        h = m.ccw_rotated_halfedge_handle(h);
      }
      Vec2d* out = &ring_param[ring_off[i]];
      if (!exponential_map_raw(edges, k, boundary, vframe[i], out, &ring_polar[ring_off[i]])) return;
      ok_ring[i] = 1;
      const std::array<int, 4> c = select_candidates_polar(&ring_polar[ring_off[i]], k, max_angle);
      for (int a = 0; a < 4; ++a) {
        if (c[a] < 0) continue;
        cand[4 * i + a] = ring_off[i] + c[a];
        if (!o.curl_compensation) {
          comp[4 * i + a] = out[c[a]];
          continue;
        }
        // curl_compensate(edges[c[a]], frame at the edge's midpoint, vframe[i]) from ecurl.
        const int hc = ring_heh[ring_off[i] + c[a]];
        const EdgeCurl& ec = ecurl[hc >> 1];
        const int side = hc & 1;  // 0: i is the edge's vertex a (E = b - a), 1: i is b (E = a - b)
        comp[4 * i + a] = side == 0 ? rotate_compensated(ec.ex, ec.ey, ec.rot[0])
                                    : rotate_compensated(-ec.ex, -ec.ey, ec.rot[1]);
      }
    };
    parallel_for(threads, nv, parameterize);

    phase.lap(&stats.phase_seconds.parameterize);
    // ---- §4.4: classification and chains.
    auto slot_of = [&](int vi, int heh) {
      for (int a = 0; a < 4; ++a)
        if (cand[4 * vi + a] >= 0 && ring_heh[cand[4 * vi + a]] == heh) return a;
      return -1;
    };
    link.assign(4 * nv, -1);
    // Chain relaxation only changes the relaxation term, whose weight β is 0 while α decreases
    // (§4.3 schedule): its chains are built from the first iteration with β > 0.
    const bool build_chains = o.aggregation || (o.chain_relaxation && beta > 0);
    if (build_chains)
      parallel_for(threads, nv, [&](int i) {
        for (int a = 0; a < 4; ++a) {
          if (cand[4 * i + a] < 0) continue;
          HalfedgeHandle h(ring_heh[cand[4 * i + a]]);
          if (dev[m.edge_handle(h).idx()] >= well) continue;
          const int w = m.to_vertex_handle(h).idx();
          const int wa = slot_of(w, m.opposite_halfedge_handle(h).idx());
          if (wa >= 0) link[4 * i + a] = 4 * w + wa;
        }
      });
    chain_of.assign(2 * nv, -1);
    chain_fwd.assign(2 * nv, -1);
    ch_off.assign(1, 0);
    ch_v.clear();
    ch_f.clear();
    ch_len.clear();
    chains.clear();
    // The chain walks below follow the links found in the parallel pass above (no mesh access).
    auto is_link = [&](int vi, int axis) { return link[4 * vi + axis] >= 0; };
    auto step = [&](int vi, int axis, int* w, int* waxis) {  // follow the link; waxis = axis at w towards vi
      const int to = link[4 * vi + axis];
      *w = to >> 2;
      *waxis = to & 3;
    };
    if (build_chains) {
      for (int v = 0; v < nv; ++v)
        for (int p = 0; p < 2; ++p) {
          if (chain_of[2 * v + p] >= 0) continue;
          if (!is_link(v, p) && !is_link(v, p + 2)) continue;
          // Walk backwards to the start (or detect a cycle).
          int s = v, f = p;
          bool cycle = false;
          for (int guard = 0; guard <= nv; ++guard) {
            const int back = (f + 2) & 3;
            if (!is_link(s, back)) break;
            int w, wa;
            step(s, back, &w, &wa);
            s = w;
            f = wa;  // at w, the axis towards the previous vertex is the forward axis
            if (s == v && (f & 1) == p) {
              cycle = true;
              break;
            }
            if (chain_of[2 * s + (f & 1)] >= 0) break;  // safety (should not happen)
          }
          const int id = static_cast<int>(chains.size());
          ChainInfo info;
          info.cycle = cycle;
          int cur = s, cf = f;
          for (int guard = 0; guard <= nv; ++guard) {
            if (chain_of[2 * cur + (cf & 1)] >= 0) break;
            chain_of[2 * cur + (cf & 1)] = id;
            chain_fwd[2 * cur + (cf & 1)] = cf;
            ch_v.push_back(cur);
            ch_f.push_back(cf);
            if (!is_link(cur, cf)) {
              ch_len.push_back(0.0);
              break;
            }
            int w, wa;
            step(cur, cf, &w, &wa);
            const double along_here = dot2(comp[4 * cur + cf], axis_unit(cf));
            const double along_there = dot2(comp[4 * w + wa], axis_unit(wa));
            ch_len.push_back(0.5 * (along_here + along_there));
            cur = w;
            cf = (wa + 2) & 3;
          }
          const int first = ch_off.back(), last = static_cast<int>(ch_v.size()) - 1;
          if (!cycle) {
            // Forward end: the end vertex's candidate continuing the chain (not a link).
            const int u = ch_v[last], fu = ch_f[last];
            if (cand[4 * u + fu] >= 0 && !is_link(u, fu)) {
              info.af = dot2(comp[4 * u + fu], axis_unit(fu));
              info.pf = dot2(comp[4 * u + fu], axis_unit(fu + 1));
            }
            const int s0 = ch_v[first], bs = (ch_f[first] + 2) & 3;
            if (cand[4 * s0 + bs] >= 0 && !is_link(s0, bs)) {
              info.ab = dot2(comp[4 * s0 + bs], axis_unit(bs));
              info.pb = dot2(comp[4 * s0 + bs], axis_unit(bs + 1));
            }
          }
          chains.push_back(info);
          ch_off.push_back(static_cast<int>(ch_v.size()));
        }
    }
    S.chains = static_cast<int>(chains.size());
    S.chain_vertices = static_cast<int>(ch_v.size());

    phase.lap(&stats.phase_seconds.chains);
    // ---- §4.3 targets per vertex (parallel), chain relaxation averages (serial, index order).
    targets.assign(nv, Targets{});
    parallel_for(threads, nv, [&](int i) {
      if (!ok_ring[i]) return;
      std::array<Vec2d, 4> c;
      std::array<bool, 4> pr;
      for (int a = 0; a < 4; ++a) {
        pr[a] = cand[4 * i + a] >= 0;
        c[a] = comp[4 * i + a];
      }
      targets[i] = compute_targets(c, pr);
    });
    for (size_t c = 0; c < chains.size(); ++c)
      for (int j = ch_off[c]; j < ch_off[c + 1]; ++j) {
        const int v = ch_v[j], f = ch_f[j];
        const Targets& t = targets[v];
        const bool perp_pair = (f & 1) == 0 ? t.n_y == 2 : t.n_x == 2;
        const bool along_pair = (f & 1) == 0 ? t.n_x == 2 : t.n_y == 2;
        if (!perp_pair || !along_pair) continue;
        chains[c].relax_sum += dot2(t.relax, axis_unit(f + 1));
        ++chains[c].relax_count;
      }
    // Cumulative link lengths along each chain (virtual edges of §4.4).
    ch_cum.assign(ch_v.size(), 0.0);
    chain_pos.assign(2 * nv, -1);
    for (size_t c = 0; c < chains.size(); ++c) {
      double acc = 0;
      for (int j = ch_off[c]; j < ch_off[c + 1]; ++j) {
        ch_cum[j] = acc;
        acc += ch_len[j];
        chain_pos[2 * ch_v[j] + (ch_f[j] & 1)] = j;
      }
    }

    // ---- displacement per vertex (parallel)
    disp.assign(nv, Vec2d(0, 0));
    parallel_for(threads, nv, [&](int i) {
      if (!ok_ring[i]) return;
      VertexHandle v(i);
      if (m.property(P.kind, v) == kFeatureCorner) return;
      Vec2d d = blend_update(targets[i], o.lambda, alpha, beta);
      for (int p = 0; p < 2; ++p) {
        const int c = chain_of[2 * i + p];
        if (c < 0) continue;
        const ChainInfo& info = chains[c];
        const int f = chain_fwd[2 * i + p];
        const Vec2d across = axis_unit(f + 1);
        const int coord = (f + 1) & 1;  // 0: x, 1: y
        const double rbar = info.relax_count ? info.relax_sum / info.relax_count : 0.0;
        if (!o.aggregation) {
          // Chain relaxation only (§4.4, last paragraph): the vertex keeps its own collinearity and
          // snapping across the chain, its relaxation target is replaced by the chain average.
          const Targets& t = targets[i];
          if (!(t.n_x == 2 && t.n_y == 2)) continue;  // blend_update used no relaxation
          d[coord] += o.lambda * beta * (rbar - dot2(t.relax, across)) * across[coord];
          continue;
        }
        double tgt;
        if (info.cycle) {
          tgt = info.relax_count ? beta * rbar : 0.0;
        } else {
          // Virtual edges towards both chain ends (§4.4).
          const int j = chain_pos[2 * i + p];
          if (j < 0) continue;
          const int last = ch_off[c + 1] - 1;
          const double sf = info.af + (ch_cum[last] - ch_cum[j]);
          const double sb = info.ab + (ch_cum[j] - ch_cum[ch_off[c]]);
          std::array<Vec2d, 4> cv;
          std::array<bool, 4> pr{false, false, false, false};
          cv[f & 3] = sf * axis_unit(f) + info.pf * axis_unit(f + 1);
          cv[(f + 2) & 3] = sb * axis_unit(f + 2) + info.pb * axis_unit(f + 3);
          pr[f & 3] = pr[(f + 2) & 3] = true;
          const Targets tv = compute_targets(cv, pr);
          const double coll = dot2(tv.collinear, across), snap = dot2(tv.snap, across);
          tgt = info.relax_count ? alpha * coll + (1 - alpha - beta) * snap + beta * rbar
                                 : alpha * coll + (1 - alpha) * snap;
        }
        // Replace the across coordinate: its value along `across` becomes λ·tgt.
        const double sign = across[coord];  // ±1
        double step = o.lambda * tgt;
        if (o.chain_max_step > 0) {
          const int n_links = ch_off[c + 1] - ch_off[c] - (info.cycle ? 0 : 1);
          const double mean_link = n_links > 0 ? (ch_cum[ch_off[c + 1] - 1] + ch_len[ch_off[c + 1] - 1]) / std::max(1, n_links) : 0.0;
          const double lim = o.chain_max_step * std::abs(mean_link);
          step = std::clamp(step, -lim, lim);
        }
        d[coord] = step * sign;
      }
      disp[i] = d;
    });

    // ---- map to 3D through the 1-ring, project back onto M (parallel).
    newpos.resize(nv);
    newloc.resize(nv);
    oldpos.resize(nv);
    oldloc.resize(nv);
    moved.assign(nv, 0);
    parallel_for(threads, nv, [&](int i) {
      VertexHandle v(i);
      oldpos[i] = m.point(v);
      oldloc[i] = m.property(P.loc, v);
      newpos[i] = oldpos[i];
      newloc[i] = oldloc[i];
      const Vec2d d = disp[i];
      if (!ok_ring[i] || (d[0] == 0 && d[1] == 0)) return;
      const int k = ring_off[i + 1] - ring_off[i];
      const Vec2d* p = &ring_param[ring_off[i]];
      const double* polar = &ring_polar[ring_off[i]];
      const Vec3d pv = oldpos[i];
      auto nb = [&](int j) { return m.point(m.to_vertex_handle(HalfedgeHandle(ring_heh[ring_off[i] + j]))); };
      Vec3d target = pv;
      const int kind = m.property(P.kind, v);
      if (kind == kOnFeatureCurve) {
        // 1D motion along the two feature edges.
        int fa = -1, fb = -1;
        for (int j = 0; j < k; ++j)
          if (m.property(P.feat, m.edge_handle(HalfedgeHandle(ring_heh[ring_off[i] + j])))) (fa < 0 ? fa : fb) = j;
        if (fa < 0 || fb < 0) return;
        Vec2d u = p[fa] - p[fb];
        const double ul = std::sqrt(dot2(u, u));
        if (ul <= 0) return;
        u = u / ul;
        const double s = dot2(d, u);
        const int j = s > 0 ? fa : fb;
        const double lj = std::sqrt(dot2(p[j], p[j]));
        if (lj <= 0) return;
        const double t = std::min(std::abs(s) / lj, 0.45);
        target = pv + t * (nb(j) - pv);
      } else {
        const bool boundary = m.is_boundary(v);
        const double span = boundary ? kPi : 2 * kPi;
        const double theta = fast_atan2(d[1], d[0]);
        // fmod(x, 2π) is x itself for |x| < 2π: called only outside (same values, no division).
        double rel = theta - polar[0];
        if (!(std::abs(rel) < 2 * kPi)) rel = std::fmod(rel, 2 * kPi);
        if (rel < 0) rel += 2 * kPi;
        if (rel > span) return;  // into the hole of a boundary vertex
        int j = k - 1;
        for (int q = 0; q + 1 < k; ++q) {
          double rq = polar[q + 1] - polar[0];
          if (!(std::abs(rq) < 2 * kPi)) rq = std::fmod(rq, 2 * kPi);
          if (rq < 0) rq += 2 * kPi;
          if (rel < rq) {
            j = q;
            break;
          }
        }
        const int j2 = (j + 1) % k;
        if (boundary && j == k - 1) return;
        // d = a p_j + b p_j2
        const double det = p[j][0] * p[j2][1] - p[j][1] * p[j2][0];
        if (std::abs(det) < 1e-300) return;
        double a = (d[0] * p[j2][1] - d[1] * p[j2][0]) / det;
        double b = (p[j][0] * d[1] - p[j][1] * d[0]) / det;
        if (a < 0) a = 0;
        if (b < 0) b = 0;
        if (a + b > 0.5) {
          const double s = 0.5 / (a + b);
          a *= s;
          b *= s;
        }
        target = pv + a * (nb(j) - pv) + b * (nb(j2) - pv);
      }
      ClosestPoint cp;
      if (kind == kOnFeatureCurve) {
        cp = project_point(ref, target, kOnFeatureCurve);
      } else {
        const double bound = 2 * (target - pv).norm() + 1e-12;
        if (!local.closest(target, oldloc[i].face, &cp) || !(cp.distance <= bound))
          cp = ref.closest_on_surface(target, bound);
      }
      newpos[i] = cp.point;
      newloc[i] = cp.location;
      moved[i] = 1;
    });
    parallel_for(threads, nv, [&](int i) { m.point(VertexHandle(i)) = newpos[i]; });

    phase.lap(&stats.phase_seconds.moves);
    // ---- undo moves that fold triangles (rounds until none). Serial semantics: in each round the
    // faces are tested in index order against the current state, and a failing face reverts its
    // moved corners at once, which later faces of the round see. A face's test reads only its
    // three corners (position, moved flag, new location and M's normal there), so every test is
    // first evaluated in parallel on the state before round 0, and the serial rounds re-test only
    // the faces with a corner reverted since their last test (per-vertex revert stamps): the
    // same reverts as testing every face serially.
    const int nf = static_cast<int>(m.n_faces());
    ftri.resize(3 * static_cast<size_t>(nf));
    fresult.assign(nf, -1);
    parallel_for(threads, nf, [&](int f) {
      const FaceHandle fh(f);
      ftri[3 * f] = -1;
      if (m.status(fh).deleted()) return;
      // The corners in fv_range's order (to(h), to(next h), to(next next h) from the face's
      // halfedge h), so that the normals below are the same products; M' is a triangle mesh.
      const HalfedgeHandle h0 = m.halfedge_handle(fh), h1 = m.next_halfedge_handle(h0),
                           h2 = m.next_halfedge_handle(h1);
      ftri[3 * f] = m.to_vertex_handle(h0).idx();
      ftri[3 * f + 1] = m.to_vertex_handle(h1).idx();
      ftri[3 * f + 2] = m.to_vertex_handle(h2).idx();
    });
    loc_normal.assign(nv, Vec3d(0, 0, 0));
    have_normal.assign(nv, 0);
    parallel_for(threads, nv, [&](int i) {
      if (!newloc[i].face.is_valid()) return;
      loc_normal[i] = index.normal_at(newloc[i]);
      have_normal[i] = 1;
    });
    auto normal_of = [&](int w) -> const Vec3d& {  // writes only for reverted vertices (serial part)
      if (!have_normal[w]) {
        loc_normal[w] = index.normal_at(newloc[w]);
        have_normal[w] = 1;
      }
      return loc_normal[w];
    };
    // -1: no moved corner (nothing to test), 1: agrees, 0: folds.
    auto test_face = [&](int f) -> signed char {
      const int* vs = &ftri[3 * f];
      if (!moved[vs[0]] && !moved[vs[1]] && !moved[vs[2]]) return -1;
      const Vec3d n_new = tri_normal(m.point(VertexHandle(vs[0])), m.point(VertexHandle(vs[1])),
                                     m.point(VertexHandle(vs[2])));
      const Vec3d n_old = tri_normal(oldpos[vs[0]], oldpos[vs[1]], oldpos[vs[2]]);
      const double ln = n_new.norm(), lo = n_old.norm();
      bool agrees = ln > 1e-3 * lo && OpenMesh::dot(n_new, n_old) > 0.2 * ln * lo;
      // ... and against M: a triangle whose normal points away from M's normal at one of its
      // corners (the previous-normal test alone lets a triangle turn over in several steps)
      // would be a flipped face of the cage.
      if (agrees && o.reference_fold_check)
        for (int c = 0; c < 3; ++c) {
          const SurfaceLocation& l = newloc[vs[c]];
          if (l.face.is_valid() && OpenMesh::dot(n_new, normal_of(vs[c])) <= o.reference_fold_min_cos * ln)
            agrees = false;
        }
      return agrees ? 1 : 0;
    };
    parallel_for(threads, nf, [&](int f) {
      if (ftri[3 * f] >= 0) fresult[f] = test_face(f);
    });
    revert_stamp.assign(nv, 0);
    ftested.assign(nf, 0);
    int stamp = 0;
    for (int round = 0; round < 8; ++round) {
      int bad = 0;
      for (int f = 0; f < nf; ++f) {
        const int* vs = &ftri[3 * f];
        if (vs[0] < 0) continue;
        const int t = ftested[f];
        if (revert_stamp[vs[0]] > t || revert_stamp[vs[1]] > t || revert_stamp[vs[2]] > t) {
          fresult[f] = test_face(f);
          ftested[f] = stamp;
        }
        if (fresult[f] != 0) continue;
        for (int c = 0; c < 3; ++c) {
          const int w = vs[c];
          if (!moved[w]) continue;
          moved[w] = 0;
          m.point(VertexHandle(w)) = oldpos[w];
          newloc[w] = oldloc[w];
          have_normal[w] = 0;
          revert_stamp[w] = ++stamp;
          ++S.reverted;
        }
        ++bad;
      }
      if (!bad) break;
    }
    phase.lap(&stats.phase_seconds.fold_check);
    // Motion of the live vertices, length of the live edges (chunked sums, parallel.h).
    struct SumCount {
      double sum = 0;
      int count = 0;
      SumCount& operator+=(const SumCount& o) {
        sum += o.sum;
        count += o.count;
        return *this;
      }
    };
    alive.assign(nv, 0);
    const SumCount mt = parallel_sum<SumCount>(threads, nv, [&](int i) {
      SumCount r;
      VertexHandle v(i);
      if (m.status(v).deleted()) return r;
      r.count = 1;
      alive[i] = 1;
      m.property(P.loc, v) = newloc[i];
      if (newloc[i].face.is_valid()) m.set_normal(v, normal_of(i));  // computed above for all but reverted
      r.sum = (m.point(v) - oldpos[i]).norm();
      return r;
    });
    // (measure_edge: |e| as calc_edge_length gives it, kept for the §3.3 scans.)
    updater.begin_measure();
    const SumCount lt = parallel_sum<SumCount>(threads, static_cast<int>(m.n_edges()), [&](int i) {
      SumCount r;
      const EdgeHandle e(i);
      if (m.status(e).deleted()) return r;
      r.sum = updater.measure_edge(e);
      r.count = 1;
      return r;
    });
    const double motion = mt.sum, elen = lt.sum;
    const int live = mt.count, ecount = lt.count;
    S.mean_motion = (live && elen > 0) ? (motion / live) / (elen / ecount) : 0.0;

    phase.lap(&stats.phase_seconds.moves);
    // ---- §3.3 connectivity updates.
    if (o.connectivity_updates) {
      if (threads > 1) {
        // Splits and collapses are serial, and neither moves an existing vertex (a split adds
        // one, a collapse removes one and leaves the survivor where it is): while the calling
        // thread runs them, the other threads evaluate the next iteration's vertex frames at the
        // current locations (newloc, which the motion pass copied into P.loc), the same values
        // compute_frames would get. They read only newloc, alive and the field.
        const int nv_now = nv, workers = threads - 1;
        detail::run_partitions(threads, [&](int k) {
          if (k == 0) {
            S.splits = updater.split_long();
            S.collapses = updater.collapse_short();
            return;
          }
          const int lo = static_cast<int>(static_cast<long long>(nv_now) * (k - 1) / workers);
          const int hi = static_cast<int>(static_cast<long long>(nv_now) * k / workers);
          for (int i = lo; i < hi; ++i)
            if (alive[i]) vframe[i] = to_frame3(field.frame_at(newloc[i]));
        });
        frames_ahead = nv_now;
      } else {
        S.splits = updater.split_long();
        S.collapses = updater.collapse_short();
      }
      S.flips = updater.flip_obtuse();
      // Collapsed elements stay in the arrays (marked deleted, skipped by every pass above) until
      // they exceed kCompactFraction of the vertices: OpenMesh's garbage_collection costs about
      // as much as a whole pass over the mesh, and late iterations collapse only ~0.1%.
      deleted_since_compaction += S.collapses;
      if (deleted_since_compaction > kCompactFraction * static_cast<double>(m.n_vertices())) {
        m.garbage_collection();
        deleted_since_compaction = 0;
        frames_ahead = 0;  // renumbered
      }
    }
    phase.lap(&stats.phase_seconds.updates);
    stats.iterations.push_back(S);
    progress_advance(progress);
    if (progress) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "iter %d motion %.2e chains %d", it, S.mean_motion, S.chains);
      progress->detail(buf);
    }
    if (beta >= o.beta_max && S.mean_motion < o.motion_tolerance) {
      stats.converged_by_tolerance = true;
      break;
    }
  }
  if (deleted_since_compaction > 0) {
    m.garbage_collection();
    frames_ahead = 0;
  }
  if (!stats.iterations.empty()) {
    phase.lap(&stats.phase_seconds.frames);
    compute_frames(true);  // the reported final figures always use frames evaluated on M
    evaluate(stats.iterations.back());
    phase.lap(&stats.phase_seconds.frames);
  }
  m.remove_property(P.target);
  m.remove_property(P.mid_face);
  stats.vertices_after = static_cast<int>(m.n_vertices());
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stats.cpu_seconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
  return stats;
}

}  // namespace qc
