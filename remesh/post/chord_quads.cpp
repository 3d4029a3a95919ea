// Chords before the all-quad split: odd pairs merged, even faces cut into quads (chord_quads.h).
#include "remesh/post/chord_quads.h"

#include "core/geometry.h"
#include "core/stopwatch.h"
#include "remesh/post/cage_geometry.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace qc {

namespace {

/// Quads of a polygon by loop index and what they cost: Σ |θ − 90°| over their corners (radians).
struct Cut {
  std::vector<std::array<int, 4>> quads;
  double cost = std::numeric_limits<double>::infinity();
};

/// Cost of the quad q of p: Σ |θ − 90°| over its corners, measured in the plane of its own Newell
/// normal; infinite when a corner is reflex or beyond max_dev, or when the quad faces against the
/// polygon's normal n.
double quad_cost(const std::vector<Vec3d>& p, const Vec3d& n, const std::array<int, 4>& q, double max_dev) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Vec3d> corners = {p[q[0]], p[q[1]], p[q[2]], p[q[3]]};
  Vec3d nq = newell_normal(corners);
  const double len = nq.norm();
  if (!(len > 0) || !(OpenMesh::dot(nq, n) > 0)) return inf;
  nq /= len;
  double c = 0;
  for (int s = 0; s < 4; ++s) {
    const double a = CageGeometry::angle_of(corners[(s + 3) % 4], corners[s], corners[(s + 1) % 4], nq);
    const double dev = std::abs(a - 0.5 * std::numbers::pi);
    if (a > std::numbers::pi || dev > max_dev) return inf;
    c += dev;
  }
  return c;
}

/// The cheapest quadrangulation of the even polygon p by diagonals: dynamic programming over the
/// sub-polygons i..j closed by the chord j–i (each split by the quad i, k, l, j into three).
/// Infinite cost when no quadrangulation keeps every corner within max_dev.
Cut best_cut(const std::vector<Vec3d>& p, double max_dev) {
  const int N = static_cast<int>(p.size());
  const Vec3d n = newell_normal(p);
  Cut cut;
  if (N < 4 || N % 2 != 0 || !(n.norm() > 0)) return cut;
  const Vec3d un = n / n.norm();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> best(static_cast<std::size_t>(N * N), inf);
  std::vector<std::array<int, 2>> choice(static_cast<std::size_t>(N * N), {-1, -1});
  auto at = [N](int i, int j) { return static_cast<std::size_t>(i * N + j); };
  for (int i = 0; i + 1 < N; ++i) best[at(i, i + 1)] = 0;
  for (int len = 3; len < N; len += 2)
    for (int i = 0; i + len < N; ++i) {
      const int j = i + len;
      for (int k = i + 1; k < j; k += 2)
        for (int l = k + 1; l < j; l += 2) {
          const double rest = best[at(i, k)] + best[at(k, l)] + best[at(l, j)];
          if (!(rest < best[at(i, j)])) continue;
          const double c = rest + quad_cost(p, un, {i, k, l, j}, max_dev);
          if (c < best[at(i, j)]) best[at(i, j)] = c, choice[at(i, j)] = {k, l};
        }
    }
  if (!(best[at(0, N - 1)] < inf)) return cut;
  cut.cost = best[at(0, N - 1)];
  std::vector<std::array<int, 2>> stack{{0, N - 1}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    if (j - i < 3) continue;
    const auto [k, l] = choice[at(i, j)];
    cut.quads.push_back({i, k, l, j});
    stack.push_back({i, k});
    stack.push_back({k, l});
    stack.push_back({l, j});
  }
  return cut;
}

/// One planned cut: the faces it replaces (one, or an odd pair), their loop and its quads.
struct Planned {
  std::vector<FaceHandle> faces;
  std::vector<VertexHandle> loop;
  Cut cut;
};

/// True when the planned quads are no farther from M than the faces they replace (largest distance
/// of their dense samples, fan_distance): a chord across a bend would cut under the surface.
bool keeps_fidelity(const PolyMesh& cage, const SurfaceIndex& M, const Planned& p) {
  double old = 0;
  for (FaceHandle f : p.faces) old = std::max(old, fan_distance(face_polygon(cage, f), M, 0.0, FaceHandle()));
  const std::vector<Vec3d> pts = loop_polygon(cage, p.loop);
  double size = 0;  // round-off allowance: 1e-9 of the loop's extent
  for (const Vec3d& x : pts) size = std::max(size, (x - pts[0]).norm());
  const double limit = old + 1e-9 * size;
  for (const auto& q : p.cut.quads) {
    const std::vector<Vec3d> quad = {pts[q[0]], pts[q[1]], pts[q[2]], pts[q[3]]};
    if (fan_distance(quad, M, 0.0, FaceHandle(), limit) > limit) return false;
  }
  return true;
}

/// The cuts, odd pairs first (cheapest mean corner deviation first, each face once), then the
/// even faces with more than four corners that no pair took.
std::vector<Planned> plan_cuts(const PolyMesh& cage, const SurfaceIndex* M, const ChordQuadOptions& o) {
  const double max_dev = o.corners.perpendicular_tolerance_deg * std::numbers::pi / 180.0;
  const CageGeometry geo(cage, nullptr);
  std::vector<std::pair<double, Planned>> pairs;
  for (auto e : cage.edges()) {
    if (cage.is_boundary(e) || geo.is_feature(e)) continue;
    const HalfedgeHandle h = cage.halfedge_handle(e, 0);
    const FaceHandle f0 = cage.face_handle(h), f1 = cage.face_handle(cage.opposite_halfedge_handle(h));
    if (cage.valence(f0) % 2 == 0 || cage.valence(f1) % 2 == 0 || !cage.is_simple_link(e)) continue;
    std::vector<VertexHandle> loop = merged_pair_corners(cage, h);
    if (loop.size() < 4) continue;
    Cut cut = best_cut(loop_polygon(cage, loop), max_dev);
    if (cut.quads.empty()) continue;
    const double mean = cut.cost / static_cast<double>(4 * cut.quads.size());
    pairs.push_back({mean, Planned{{f0, f1}, std::move(loop), std::move(cut)}});
  }
  // Cheapest first; the edge order breaks ties (stable sort of edges in index order).
  std::stable_sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<char> used(cage.n_faces(), 0);
  std::vector<Planned> plan;
  for (auto& [mean, p] : pairs) {
    if (used[p.faces[0].idx()] || used[p.faces[1].idx()]) continue;
    if (M && !keeps_fidelity(cage, *M, p)) continue;
    used[p.faces[0].idx()] = used[p.faces[1].idx()] = 1;
    plan.push_back(std::move(p));
  }
  for (auto f : cage.faces()) {
    if (used[f.idx()] || cage.valence(f) <= 4 || cage.valence(f) % 2 != 0) continue;
    std::vector<VertexHandle> loop;
    for (auto v : cage.fv_range(f)) loop.push_back(v);
    Cut cut = best_cut(loop_polygon(cage, loop), max_dev);
    Planned p{{f}, std::move(loop), std::move(cut)};
    if (!p.cut.quads.empty() && (!M || keeps_fidelity(cage, *M, p))) plan.push_back(std::move(p));
  }
  return plan;
}

}  // namespace

ChordQuadStats cut_by_chords(PolyMesh& cage, const SurfaceIndex* M, const ChordQuadOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  ChordQuadStats st;
  st.faces_before = static_cast<int>(cage.n_faces());
  for (auto f : cage.faces()) st.odd_faces_before += cage.valence(f) % 2 != 0 ? 1 : 0;
  const std::vector<Planned> plan = plan_cuts(cage, M, options);
  OpenMesh::VPropHandleT<bool> tvert;
  const bool has_t = cage.get_property_handle(tvert, prop::kTVertex);
  for (const Planned& p : plan) {
    std::vector<std::vector<VertexHandle>> quads;
    for (const auto& q : p.cut.quads) quads.push_back({p.loop[q[0]], p.loop[q[1]], p.loop[q[2]], p.loop[q[3]]});
    if (!replace_faces(cage, p.faces, quads)) continue;
    if (has_t)
      for (VertexHandle v : p.loop)
        if (cage.valence(v) != 3) cage.property(tvert, v) = false;
    ++st.faces_cut;
    st.pairs_merged += p.faces.size() == 2 ? 1 : 0;
    st.chords += static_cast<int>(quads.size()) - 1;
  }
  cage.garbage_collection();
  st.faces_after = static_cast<int>(cage.n_faces());
  st.seconds = seconds_since(t0);
  return st;
}

}  // namespace qc
