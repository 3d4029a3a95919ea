// Internal header of the alignment stage (remesh/alignment.cpp only; not installed API): the
// allocation-free kernels of one vertex's §4.1/§4.2 work and the small vector helpers.
//
// exponential_map_raw and select_candidates_polar are the arrays-in, arrays-out forms of
// align_detail::exponential_map and select_candidates (alignment.h, which define the contract);
// consistent_rotation and rotate_compensated are consistent_frame and curl_compensate without
// building the rotated frame. Angles in radians; 2D coordinates in the units of M'.
#pragma once

#include "core/constants.h"
#include "core/fast_atan2.h"
#include "core/surface_index.h"
#include "remesh/alignment.h"
#include "remesh/cross_field.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace qc::align_detail {

// The rotation k (the cross turned by k·90° about n: (x,y), (y,-x), (-x,-y), (-y,x)) of frame f
// most consistent with r (§4.2: maximum X_f·X_r + Y_f·Y_r).
inline int consistent_rotation(const Frame3& f, const Frame3& r) {
  // (the dot products spelled out and unrolled, which OpenMesh::dot's inner_product is not; same sums)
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
inline bool exponential_map_raw(const Vec3d* edges, int k, RingKind kind, const Frame3& frame, Vec2d* out,
                               double* polar) {
  if (k < 2) return false;
  const bool boundary = kind == RingKind::kBoundary;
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

// Greedy assignment of (edge, axis) pairs by increasing angle (alignment.h: candidate conflicts);
// phi[i] = polar angle of edge i (any range). The pairs within max_angle are taken in the order
// (angle, edge, axis), each when its edge and its axis are both still free. That is the same as
// taking, up to four times, the least (angle, key) pair whose edge and axis are both free: every
// pair the ordered scan skips before the next taken one has a taken edge or axis, and stays so.
// With max_angle <= π/2 an edge has at most two pairs (its nearest axis and the next one), so a
// ring has about 2k of them; they are searched by four branch-free minimum scans, not sorted (a
// sort's data-dependent compares would be a third of the alignment's mispredicted branches);
// mostly the four axes' least pairs have distinct edges, which is then the answer (one scan).
inline std::array<int, 4> select_candidates_polar(const double* phi, int k, double max_angle) {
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
inline double deviation_of(double ex, double ey) {
  ex = std::abs(ex);
  ey = std::abs(ey);
  if (ex == 0 && ey == 0) return kPi / 4;
  const double a = fast_atan2(ey, ex);  // [0, π/2]
  return std::min(a, kPi / 2 - a);
}

inline double edge_deviation(const Vec3d& E, const Frame3& f) {
  return deviation_of(OpenMesh::dot(E, f.x), OpenMesh::dot(E, f.y));
}

// The closest point of M within radius of p, else the closest point anywhere.
inline ClosestPoint project(const SurfaceIndex& index, const Vec3d& p, double radius) {
  ClosestPoint c = index.closest_within(p, radius);
  if (!std::isfinite(c.distance)) c = index.closest(p);
  return c;
}

}  // namespace qc::align_detail
