// The §3.3 connectivity updates of the alignment (alignment_updates.h).
#include "remesh/alignment_updates.h"

#include "core/constants.h"
#include "core/parallel.h"
#include "remesh/local_updates.h"

#include <cmath>

namespace qc::align_detail {

namespace {

// A corner of triangle (a, b, c) may exceed the angle whose cosine is cos_limit (< 0). Dot
// products only; the caller passes a limit a little below Φmax, so this never rejects a triangle
// that flip_wanted's atan2 angles would find above Φmax.
// Corner p of (p, q, r) is tested as d = (q - p)·(r - p) < 0 and d² > cos_limit²·|q - p|²·|r - p|².
// The three corners share the side vectors u = b - a, v = c - b, w = a - c: each corner's two
// sides are one of them and the negation of another (exact: c - a = -(a - c) bit for bit), so d
// is the negated dot product of the two (negation commutes with rounding) and the squared
// lengths are theirs, multiplied in the order of the per-corner formula above.
bool may_have_angle_above(const Vec3d& a, const Vec3d& b, const Vec3d& c, double cos_limit) {
  const Vec3d u = b - a, v = c - b, w = a - c;
  const double uu = u.sqrnorm(), vv = v.sqrnorm(), ww = w.sqrnorm();
  const double cl2 = cos_limit * cos_limit;
  auto corner = [cl2](double d, double s1, double s2) { return d < 0 && d * d > cl2 * s1 * s2; };
  return corner(-OpenMesh::dot(u, w), uu, ww)     // a: (b - a)·(c - a), sides u, -w
         || corner(-OpenMesh::dot(v, u), vv, uu)  // b: (c - b)·(a - b), sides v, -u
         || corner(-OpenMesh::dot(w, v), ww, vv); // c: (a - c)·(b - c), sides w, -v
}

}  // namespace

// Flags every live edge passing `test` (in parallel; edges are only re-tested when flagged).
template <class Test>
void LocalUpdater::flag_edges(int ne, const Test& test) {
  flag.assign(ne, 0);
  parallel_for(threads, ne, [&](int i) {
    const EdgeHandle e(i);
    flag[i] = !m.status(e).deleted() && test(e) ? 1 : 0;
  });
}

double LocalUpdater::measure_edge(EdgeHandle e) {
  const HalfedgeHandle hh = m.halfedge_handle(e, 0);
  const VertexHandle a = m.from_vertex_handle(hh), b = m.to_vertex_handle(hh);
  const double len = (m.point(a) - m.point(b)).norm();
  const double ht = h(a, b);
  elen_test[e.idx()] = static_cast<char>((len > o.split_ratio * ht ? kLong : 0) | (len < o.collapse_ratio * ht ? kShort : 0));
  return len;
}

void LocalUpdater::begin_measure() {
  elen_test.assign(m.n_edges(), 0);
}

void LocalUpdater::measure_around(VertexHandle v) {
  elen_test.resize(m.n_edges(), 0);
  for (auto hh : m.voh_range(v)) measure_edge(m.edge_handle(hh));
}

int LocalUpdater::split_long() {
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

int LocalUpdater::collapse_short() {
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

int LocalUpdater::flip_obtuse() {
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

}  // namespace qc::align_detail
