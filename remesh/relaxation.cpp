// Final relaxation with back-projection (paper §3.4.2, last paragraph).
#include "remesh/relaxation.h"

#include "remesh/errors.h"
#include "remesh/progress.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace qc {

namespace {
constexpr double kPi = 3.14159265358979323846;

enum class VClass : char { Fixed, Regular, T, Slide };

Vec3d closest_on_segment(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d d = b - a;
  const double l2 = d.sqrnorm();
  if (l2 <= 0) return a;
  const double t = std::clamp(OpenMesh::dot(p - a, d) / l2, 0.0, 1.0);
  return a + t * d;
}

double median_edge_length(const PolyMesh& m) {
  std::vector<double> l;
  l.reserve(m.n_edges());
  for (auto e : m.edges()) l.push_back(m.calc_edge_length(e));
  if (l.empty()) return 0;
  std::nth_element(l.begin(), l.begin() + static_cast<long>(l.size() / 2), l.end());
  return l[l.size() / 2];
}

/// Number of non-convex corners of f, or -1 when its signed area (w.r.t. the local normals) is <= 0.
int fold_state(const CageGeometry& geo, FaceHandle f, const CornerOptions& o) {
  const PolyMesh& m = geo.cage();
  int nc = 0;
  double turn = 0;
  int n = 0;
  for (auto h : m.fh_range(f)) {
    const double a = geo.corner_angle(h);
    if (classify_corner(a, o) == CornerKind::NonConvex) ++nc;
    turn += a;
    ++n;
  }
  // A simple polygon traversed counter-clockwise has inner angles summing to (n-2)π; a folded one
  // deviates by multiples of 2π.
  if (std::abs(turn - (n - 2) * kPi) > kPi) return -1;
  return nc;
}
}  // namespace

CageRelaxStats relax_cage(PolyMesh& cage, const SurfaceIndex& M, const CageRelaxOptions& o, Progress* progress) {
  if (!(o.step > 0.0 && o.step <= 1.0)) throw UsageError("relaxation step must be in (0, 1], got " + std::to_string(o.step));
  if (o.iterations < 0) throw UsageError("relaxation iterations must be >= 0");
  CageRelaxStats st;
  CageGeometry geo(cage, &M);
  const std::size_t nv = cage.n_vertices();
  const double h = median_edge_length(cage);
  progress_stage(progress, "relax", o.iterations);

  // Classes are topological + the flat-corner test, fixed for the whole relaxation (connectivity
  // does not change); computing them once keeps T-vertices from flickering between classes.
  std::vector<VClass> cls(nv, VClass::Fixed);
  std::vector<VertexHandle> nb0(nv), nb1(nv);  // T-vertex / sliding: the two neighbours to average
  for (auto v : cage.vertices()) {
    const std::size_t i = static_cast<std::size_t>(v.idx());
    const int fdeg = geo.feature_degree(v);
    if (geo.feature_kind_prop(v) == 2) {  // a feature corner of M (remesh/features.h): never moves
      ++st.fixed;
      continue;
    }
    if (fdeg == 0 && !geo.on_feature(v) && !cage.is_boundary(v)) {
      bool reg = cage.valence(v) == 4;
      for (auto f : cage.vf_range(v))
        if (cage.valence(f) != 4) reg = false;
      if (reg) {
        cls[i] = VClass::Regular;
        ++st.regular;
        continue;
      }
      TVertex t;
      if (is_t_vertex(geo, v, o.corners, &t)) {
        cls[i] = VClass::T;
        nb0[i] = cage.from_vertex_handle(t.flat);
        nb1[i] = cage.to_vertex_handle(cage.next_halfedge_handle(t.flat));
        ++st.t_vertices;
        continue;
      }
    } else if (fdeg == 2 && o.feature_mode == CageRelaxOptions::FeatureMode::Slide) {
      VertexHandle a, b;
      for (auto oh : cage.voh_range(v)) {
        if (!geo.is_feature(cage.edge_handle(oh))) continue;
        (a.is_valid() ? b : a) = cage.to_vertex_handle(oh);
      }
      const double ang = CageGeometry::angle_of(cage.point(a), cage.point(v), cage.point(b), geo.normal(v));
      const double dev = std::abs(std::min(ang, 2 * kPi - ang) - kPi) * 180.0 / kPi;
      // Slide only where the feature polyline is nearly straight and the vertex is not a boundary
      // corner: otherwise the polyline has a kink that must stay.
      if (dev <= o.corners.flat_tolerance_deg && cage.valence(v) <= 4) {
        cls[i] = VClass::Slide;
        nb0[i] = a;
        nb1[i] = b;
        ++st.feature_sliding;
        continue;
      }
    }
    ++st.fixed;
  }

  std::vector<Vec3d> old(nv), next(nv);
  std::vector<char> moved(nv, 0);
  for (int it = 0; it < o.iterations; ++it) {
    check_interrupt();
    for (auto v : cage.vertices()) old[v.idx()] = cage.point(v);
    // Fold state before the move, per face.
    std::vector<int> before(cage.n_faces());
    for (auto f : cage.faces()) before[f.idx()] = fold_state(geo, f, o.corners);
    double max_move = 0;
    for (auto v : cage.vertices()) {
      const std::size_t i = static_cast<std::size_t>(v.idx());
      const Vec3d p = old[i];
      Vec3d target = p;
      switch (cls[i]) {
        case VClass::Fixed: break;
        case VClass::Regular: {
          Vec3d s(0, 0, 0);
          for (auto u : cage.vv_range(v)) s += old[u.idx()];
          target = s / 4.0;
          break;
        }
        case VClass::T:
        case VClass::Slide: target = 0.5 * (old[nb0[i].idx()] + old[nb1[i].idx()]); break;
      }
      Vec3d q = p + o.step * (target - p);
      if (cls[i] == VClass::Slide) {
        // Stay on the feature polyline a - v - b.
        const Vec3d qa = closest_on_segment(q, old[nb0[i].idx()], p);
        const Vec3d qb = closest_on_segment(q, p, old[nb1[i].idx()]);
        q = (qa - q).sqrnorm() <= (qb - q).sqrnorm() ? qa : qb;
      }
      if (cls[i] != VClass::Fixed && o.back_project) q = geo.project(q);
      next[i] = cls[i] == VClass::Fixed ? p : q;
    }
    for (auto v : cage.vertices()) {
      const std::size_t i = static_cast<std::size_t>(v.idx());
      moved[i] = (next[i] - old[i]).sqrnorm() > 0;
      cage.point(v) = next[i];
    }
    // Undo moves that fold a face (angles measured with the normals cached at the old positions).
    for (int round = 0; round < 8; ++round) {
      bool any = false;
      for (auto f : cage.faces()) {
        const int b = before[f.idx()];
        const int a = fold_state(geo, f, o.corners);
        const bool worse = a < 0 ? b >= 0 : (b >= 0 && a > b);
        if (!worse) continue;
        for (auto u : cage.fv_range(f)) {
          if (!moved[u.idx()]) continue;
          cage.point(u) = old[u.idx()];
          moved[u.idx()] = 0;
          ++st.reverted;
          any = true;
        }
      }
      if (!any) break;
    }
    for (auto v : cage.vertices())
      max_move = std::max(max_move, (cage.point(v) - old[v.idx()]).norm());
    geo.invalidate();
    ++st.iterations;
    if (it == 0) st.first_max_move = max_move;
    st.last_max_move = max_move;
    progress_advance(progress);
    if (max_move <= o.tolerance * h) break;
  }
  return st;
}

}  // namespace qc
