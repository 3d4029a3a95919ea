// Final relaxation with back-projection (paper §3.4.2, last paragraph).
#include "remesh/post/relaxation.h"

#include "core/errors.h"
#include "core/fast_atan2.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/constants.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace qc {

namespace {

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

/// Sum over the non-flat corners of f of |θ - 90°| (radians): the face's rectangularity defect.
double face_defect(const CageGeometry& geo, FaceHandle f, const CornerOptions& o) {
  double s = 0;
  for (auto h : geo.cage().fh_range(f)) {
    const double a = geo.corner_angle(h);
    if (classify_corner(a, o) != CornerKind::Flat) s += std::abs(a - 0.5 * kPi);
  }
  return s;
}

/// fold_state from the corner angles a[0..n) of a face (in fh_range order).
int fold_state_of(const double* a, int n, const CornerOptions& o) {
  int nc = 0;
  double turn = 0;
  for (int i = 0; i < n; ++i) {
    if (classify_corner(a[i], o) == CornerKind::NonConvex) ++nc;
    turn += a[i];
  }
  // A simple polygon traversed counter-clockwise has inner angles summing to (n-2)π; a folded one
  // deviates by multiples of 2π.
  if (std::abs(turn - (n - 2) * kPi) > kPi) return -1;
  return nc;
}

/// Number of non-convex corners of f, or -1 when its signed area (w.r.t. the local normals) is <= 0.
int fold_state(const CageGeometry& geo, FaceHandle f, const CornerOptions& o) {
  double small[16];
  std::vector<double> big;
  const int n = static_cast<int>(geo.cage().valence(f));
  if (n > 16) big.resize(n);
  double* a = n > 16 ? big.data() : small;
  int k = 0;
  for (auto h : geo.cage().fh_range(f)) a[k++] = geo.corner_angle(h);
  return fold_state_of(a, n, o);
}
}  // namespace

namespace {
/// Smallest scaled Jacobian over the corners of f that are not flat (skip[h] = 0 for the halfedge
/// h into the corner): (e_next × e_prev)·n / (|e_next| |e_prev|) with n the face's Newell normal
/// (plain 3D, independent of M). T corners (flat) have a Jacobian near 0 by design.
double min_scaled_jacobian(const PolyMesh& m, FaceHandle f, const std::vector<char>& skip) {
  Vec3d n(0, 0, 0);
  for (auto h : m.fh_range(f)) {
    const Vec3d a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h));
    n += Vec3d((a[1] - b[1]) * (a[2] + b[2]), (a[2] - b[2]) * (a[0] + b[0]), (a[0] - b[0]) * (a[1] + b[1]));
  }
  const double ln = n.norm();
  if (!(ln > 0)) return -1;
  n /= ln;
  double mn = 1;
  for (auto h : m.fh_range(f)) {
    if (skip[h.idx()]) continue;
    const Vec3d c = m.point(m.to_vertex_handle(h));
    const Vec3d u = m.point(m.to_vertex_handle(m.next_halfedge_handle(h))) - c;
    const Vec3d w = m.point(m.from_vertex_handle(h)) - c;
    const double lu = u.norm(), lw = w.norm();
    if (!(lu > 0 && lw > 0)) return -1;
    mn = std::min(mn, OpenMesh::dot(OpenMesh::cross(u, w), n) / (lu * lw));
  }
  return mn;
}

/// Faces with exactly four geometric (non-flat) corners: the faces whose corners count.
bool counted_face(const CageGeometry& geo, FaceHandle f, const CornerOptions& o) {
  int n = 0;
  for (auto h : geo.cage().fh_range(f)) n += classify_corner(geo.corner_angle(h), o) != CornerKind::Flat;
  return n == 4;
}

/// Σ (θ − θ*)² over the corners of f, θ* from the corner's kind at the start (flat: π, else π/2);
/// the corner angles are appended to *angles (fh_range order).
double face_energy(const CageGeometry& geo, FaceHandle f, const std::vector<char>& flat_corner,
                   std::vector<double>* angles) {
  double e = 0;
  for (auto h : geo.cage().fh_range(f)) {
    const double a = geo.corner_angle(h);
    angles->push_back(a);
    const double t = flat_corner[h.idx()] ? kPi : 0.5 * kPi;
    e += (a - t) * (a - t);
  }
  return e;
}
}  // namespace

namespace {
/// Per-thread scratch of one vertex update of orthogonalize_cage (thread_local: each worker of
/// parallel_for keeps its own, so the buffers are not reallocated per vertex). The update resets
/// it first (angles_vertex), so nothing carries over from one vertex, or one call, to the next.
struct OrthogonalizeScratch {
  // The corner angles of v's counted faces from the last energy(v), for the gradient and the
  // fold test at the same position: face_angle_start[k] = first angle of the k-th face of
  // vf_range(v), -1 when not counted.
  std::vector<double> face_angles;
  std::vector<int> face_angle_start;
  VertexHandle angles_vertex;
  Vec3d angles_position{0, 0, 0};
  // Fold state and smallest scaled Jacobian of v's faces before the step (vf_range order).
  std::vector<int> state_before;
  std::vector<double> jacobian_before;
};

OrthogonalizeScratch& orthogonalize_scratch() {
  static thread_local OrthogonalizeScratch s;
  return s;
}

/// Greedy colouring of `vertices` (taken in the given order, vertex index order here) such that
/// no two vertices of one colour lie on a common face: each takes the smallest colour not used by
/// an already coloured vertex of its faces. Returns the vertices per colour, in the given order.
std::vector<std::vector<VertexHandle>> colour_by_faces(const PolyMesh& m, const std::vector<VertexHandle>& vertices) {
  std::vector<int> colour(m.n_vertices(), -1);
  std::vector<std::vector<VertexHandle>> classes;
  std::vector<char> used;
  for (VertexHandle v : vertices) {
    used.assign(classes.size() + 1, 0);
    for (auto f : m.vf_range(v))
      for (auto u : m.fv_range(f))
        if (colour[u.idx()] >= 0) used[colour[u.idx()]] = 1;
    const int c = static_cast<int>(std::find(used.begin(), used.end(), 0) - used.begin());
    if (c == static_cast<int>(classes.size())) classes.emplace_back();
    colour[v.idx()] = c;
    classes[c].push_back(v);
  }
  return classes;
}
}  // namespace

// Parallel schedule (deterministic for any thread count). A vertex update (the body of the
// colour loop below) reads the positions and the cached normals of the vertices of v's faces,
// the frames of v's edges and the Jacobians of v's faces, and writes only v's position, v's
// walk hint in `geo`, the frames of v's edges, the Jacobians of v's faces and moved[v]. Two
// vertices of one colour share no face (hence no edge), so within a colour no update reads what
// another writes: the updates of a colour commute and parallel_for (static partitions) gives the
// same positions as the serial loop, for any thread count. The normals are held fixed within a
// sweep, as in the serial Gauss-Seidel sweep: they are all computed (in parallel, each from the
// positions at the end of the previous sweep) before the sweep starts, so no update computes one
// lazily from positions another thread is moving. The colours run in order, so a vertex sees
// its neighbours' moves of earlier colours of the same sweep (Gauss-Seidel, not Jacobi).
OrthogonalizeStats orthogonalize_cage(PolyMesh& cage, const SurfaceIndex& M, const OrthogonalizeOptions& o) {
  if (o.iterations < 0) throw UsageError("orthogonalization iterations must be >= 0");
  if (!(o.max_step > 0)) throw UsageError("orthogonalization max_step must be > 0");
  if (!(o.field_weight >= 0)) throw UsageError("orthogonalization field_weight must be >= 0");
  if (o.threads < 0) throw UsageError("orthogonalization threads must be >= 0");
  const int threads = resolve_threads(o.threads);
  OrthogonalizeStats st;
  CageGeometry geo(cage, &M);
  const double h = median_edge_length(cage);
  if (!(h > 0)) return st;
  // The vertices whose normals a sweep or mean_deviation reads: those of every face (the free
  // vertices' faces and the counted faces are among them). Computed in parallel up front and
  // after each sweep's invalidation, so that all other reads of the normals are read-only.
  std::vector<VertexHandle> on_faces;
  for (auto v : cage.vertices())
    if (!cage.is_isolated(v)) on_faces.push_back(v);
  auto refresh_normals = [&] {
    parallel_for(threads, static_cast<int>(on_faces.size()), [&](int i) { geo.normal(on_faces[i]); });
  };
  refresh_normals();
  // Counted faces and corner targets, fixed for the whole run (connectivity does not change).
  std::vector<char> counted(cage.n_faces(), 0), flat(cage.n_halfedges(), 0);
  std::vector<int> face_valence(cage.n_faces(), 0);
  for (auto f : cage.faces()) {
    face_valence[f.idx()] = static_cast<int>(cage.valence(f));
    counted[f.idx()] = counted_face(geo, f, o.corners);
    for (auto hh : cage.fh_range(f)) flat[hh.idx()] = classify_corner(geo.corner_angle(hh), o.corners) == CornerKind::Flat;
  }
  auto mean_deviation = [&] {
    double s = 0;
    int n = 0;
    for (auto f : cage.faces()) {
      if (!counted[f.idx()]) continue;
      for (auto hh : cage.fh_range(f)) {
        if (flat[hh.idx()]) continue;
        s += std::abs(geo.corner_angle(hh) - 0.5 * kPi);
        ++n;
      }
    }
    return n ? s / n * 180.0 / kPi : 0.0;
  };
  std::vector<VertexHandle> free_vertices;
  for (auto v : cage.vertices()) {
    if (cage.is_boundary(v) || geo.on_feature(v)) continue;
    bool any = false;
    for (auto f : cage.vf_range(v)) any = any || counted[f.idx()];
    if (any) free_vertices.push_back(v);
  }
  st.free_vertices = static_cast<int>(free_vertices.size());
  const std::vector<std::vector<VertexHandle>> colours = colour_by_faces(cage, free_vertices);
  st.colours = static_cast<int>(colours.size());
  st.mean_deviation_before_deg = st.mean_deviation_after_deg = mean_deviation();
  // Field frames at edge midpoints, refreshed once per sweep (stamp = sweep + 1).
  std::vector<Frame> edge_frame(o.field ? cage.n_edges() : 0);
  std::vector<int> frame_stamp(o.field ? cage.n_edges() : 0, 0);
  int sweep_stamp = 1;
  // The frame at the midpoint of the edge of outgoing halfedge h of v, evaluated at the first
  // request in a sweep and then held (within a sweep only v's trial positions change). Only v
  // touches its edges' entries within a colour.
  auto frame_of = [&](VertexHandle v, HalfedgeHandle h) -> const Frame& {
    const EdgeHandle ed = cage.edge_handle(h);
    if (frame_stamp[ed.idx()] != sweep_stamp) {
      const Vec3d a = cage.point(v), b = cage.point(cage.to_vertex_handle(h));
      edge_frame[ed.idx()] = o.field->frame_at(M.closest_local(0.5 * (a + b), geo.surface_face(v)).location);
      frame_stamp[ed.idx()] = sweep_stamp;
    }
    return edge_frame[ed.idx()];
  };
  auto field_term = [&](VertexHandle v) {
    double e = 0;
    for (auto h : cage.voh_range(v)) {
      const Vec3d a = cage.point(v), b = cage.point(cage.to_vertex_handle(h));
      const Frame& fr = frame_of(v, h);
      const Vec3d E = b - a;
      const double ang = fast_atan2(std::abs(OpenMesh::dot(E, fr.y)), std::abs(OpenMesh::dot(E, fr.x)));
      const double phi = std::min(ang, 0.5 * kPi - ang);
      e += phi * phi;
    }
    return o.field_weight * e;
  };
  // Are the angles of the k-th face of v in s those of v's current position? (Only v moves, and
  // the cached normals do not change within a sweep, so they are exactly what geo would compute.)
  auto angles_current = [&](const OrthogonalizeScratch& s, VertexHandle v, std::size_t k) {
    return v == s.angles_vertex && cage.point(v) == s.angles_position && k < s.face_angle_start.size() &&
           s.face_angle_start[k] >= 0;
  };
  // ∂E(v)/∂v with the corner normals and edge frames held fixed, as energy(v) holds them while v
  // moves. A corner angle θ = atan2(n·(b'×a'), b'·a'), a' and b' the directions to the previous
  // and next corner projected into the plane of n (geometry.h corner_angle_in_plane), turns with
  // a' and against b': ∂θ/∂prev = n × a' / |a'|², ∂θ/∂next = -n × b' / |b'|², ∂θ/∂at = -(their
  // sum); (θ - θ*)² contributes 2(θ - θ*) ∂θ. The field term φ = min(ψ, π/2 - ψ) of an edge
  // E = b - v, ψ = atan2(|E·y|, |E·x|): ∂ψ/∂E = (|E·x| sgn(E·y) y - |E·y| sgn(E·x) x) / |(E·x, E·y)|²,
  // and ∂E/∂v = -I.
  auto gradient = [&](const OrthogonalizeScratch& s, VertexHandle v) {
    Vec3d g(0, 0, 0);
    std::size_t k = 0;
    for (auto f : cage.vf_range(v)) {
      const std::size_t face = k++;
      if (!counted[f.idx()]) continue;
      const bool cached = angles_current(s, v, face);
      int j = 0;
      for (auto hh : cage.fh_range(f)) {
        const int corner = j++;
        const VertexHandle at = cage.to_vertex_handle(hh), prev = cage.from_vertex_handle(hh);
        const VertexHandle next = cage.to_vertex_handle(cage.next_halfedge_handle(hh));
        if (at != v && prev != v && next != v) continue;
        const Vec3d n = geo.normal(at);
        Vec3d a = cage.point(prev) - cage.point(at), b = cage.point(next) - cage.point(at);
        a -= OpenMesh::dot(a, n) * n;
        b -= OpenMesh::dot(b, n) * n;
        const double la = a.sqrnorm(), lb = b.sqrnorm();
        if (!(la > 0 && lb > 0)) continue;
        const Vec3d d_prev = OpenMesh::cross(n, a) / la, d_next = -OpenMesh::cross(n, b) / lb;
        const double theta = cached ? s.face_angles[s.face_angle_start[face] + corner] : geo.corner_angle(hh);
        const double c = 2 * (theta - (flat[hh.idx()] ? kPi : 0.5 * kPi));
        if (prev == v) g += c * d_prev;
        if (next == v) g += c * d_next;
        if (at == v) g -= c * (d_prev + d_next);
      }
    }
    if (o.field && o.field_weight > 0)
      for (auto h : cage.voh_range(v)) {
        const Frame& fr = frame_of(v, h);
        const Vec3d E = cage.point(cage.to_vertex_handle(h)) - cage.point(v);
        const double ex = OpenMesh::dot(E, fr.x), ey = OpenMesh::dot(E, fr.y);
        const double r2 = ex * ex + ey * ey;
        if (!(r2 > 0)) continue;
        const double psi = fast_atan2(std::abs(ey), std::abs(ex));
        const double phi = std::min(psi, 0.5 * kPi - psi);
        const Vec3d dpsi = (std::abs(ex) * (ey < 0 ? -1.0 : 1.0) * fr.y - std::abs(ey) * (ex < 0 ? -1.0 : 1.0) * fr.x) / r2;
        const Vec3d dphi = psi < 0.25 * kPi ? dpsi : -dpsi;
        g -= o.field_weight * 2 * phi * dphi;
      }
    return g;
  };
  auto energy = [&](OrthogonalizeScratch& s, VertexHandle v) {
    double e = 0;
    s.face_angles.clear();
    s.face_angle_start.clear();
    for (auto f : cage.vf_range(v)) {
      s.face_angle_start.push_back(counted[f.idx()] ? static_cast<int>(s.face_angles.size()) : -1);
      if (counted[f.idx()]) e += face_energy(geo, f, flat, &s.face_angles);
    }
    s.angles_vertex = v;
    s.angles_position = cage.point(v);
    if (o.field && o.field_weight > 0) e += field_term(v);
    return e;
  };
  // fold_state of the k-th face f of vf_range(v), from the angles of energy(v) when they are current.
  auto face_fold_state = [&](const OrthogonalizeScratch& s, VertexHandle v, FaceHandle f, std::size_t k) {
    if (angles_current(s, v, k))
      return fold_state_of(&s.face_angles[s.face_angle_start[k]], face_valence[f.idx()], o.corners);
    return fold_state(geo, f, o.corners);
  };
  // A step must not fold an incident face nor give it more non-convex corners (corner angles in
  // the tangent planes of M), nor lower its smallest scaled Jacobian in its own plane (Newell
  // normal) below min(before, kMinJacobian): across creases M's vertex normals and the face's
  // plane disagree.
  constexpr double kMinJacobian = 0.2;
  // Each face's smallest scaled Jacobian as it stands, kept until a corner of the face moves.
  std::vector<double> jacobian_now(cage.n_faces(), 0.0);
  std::vector<char> jacobian_known(cage.n_faces(), 0);
  auto record_states = [&](OrthogonalizeScratch& s, VertexHandle v) {
    s.state_before.clear();
    s.jacobian_before.clear();
    std::size_t k = 0;
    for (auto f : cage.vf_range(v)) {
      s.state_before.push_back(face_fold_state(s, v, f, k++));
      if (!jacobian_known[f.idx()]) {
        jacobian_now[f.idx()] = min_scaled_jacobian(cage, f, flat);
        jacobian_known[f.idx()] = 1;
      }
      s.jacobian_before.push_back(jacobian_now[f.idx()]);
    }
  };
  auto folds = [&](const OrthogonalizeScratch& s, VertexHandle v) {
    std::size_t k = 0;
    for (auto f : cage.vf_range(v)) {
      const int b = s.state_before[k], a = face_fold_state(s, v, f, k);
      const double jb = s.jacobian_before[k++];
      if (a < 0 ? b >= 0 : (b >= 0 && a > b)) return true;
      if (min_scaled_jacobian(cage, f, flat) < std::min(jb, kMinJacobian)) return true;
    }
    return false;
  };
  const double delta = 1e-3 * h, max_move = o.max_step * h;
  // Active set: after the first sweep only vertices with a moved neighbour (or themselves moved)
  // are revisited; a vertex whose corners are all within kSettledDeg of their targets is skipped.
  constexpr double kSettledRad = 0.25 * kPi / 180.0;
  std::vector<char> active(cage.n_vertices(), 1), moved(cage.n_vertices(), 0);
  // One vertex's step (see the schedule above for what it reads and writes).
  auto update = [&](VertexHandle v) {
    OrthogonalizeScratch& s = orthogonalize_scratch();
    s.angles_vertex = VertexHandle();
    const Vec3d p = cage.point(v);
    const Vec3d n = geo.normal(v);
    // Tangent basis.
    Vec3d t1 = std::abs(n[0]) < 0.9 ? OpenMesh::cross(n, Vec3d(1, 0, 0)) : OpenMesh::cross(n, Vec3d(0, 1, 0));
    if (!(t1.norm() > 0)) return;
    t1.normalize();
    const Vec3d t2 = OpenMesh::cross(n, t1);
    const double e0 = energy(s, v);
    int corners = 0;
    for (auto f : cage.vf_range(v))
      if (counted[f.idx()]) corners += face_valence[f.idx()];
    if (!(e0 > corners * kSettledRad * kSettledRad)) return;
    record_states(s, v);
    auto at = [&](const Vec3d& q) {
      cage.point(v) = q;
      return energy(s, v);
    };
    double gx, gy;
    if (o.gradient == OrthogonalizeGradient::Analytic) {
      const Vec3d G = gradient(s, v);
      gx = OpenMesh::dot(G, t1);
      gy = OpenMesh::dot(G, t2);
    } else {
      gx = (at(p + delta * t1) - at(p - delta * t1)) / (2 * delta);
      gy = (at(p + delta * t2) - at(p - delta * t2)) / (2 * delta);
      cage.point(v) = p;
    }
    const double g = std::sqrt(gx * gx + gy * gy);
    if (!(g > 0)) return;
    // Newton-like first guess on the 1D quadratic model e0 - g s + ..., capped, then halving.
    Vec3d dir = -(gx * t1 + gy * t2) / g;
    double step = std::min(max_move, e0 / g);
    bool done = false;
    for (int k = 0; k < 6 && !done; ++k, step *= 0.5) {
      Vec3d q = p + step * dir;
      if (o.back_project) q = geo.project(q, v);
      cage.point(v) = q;
      if (energy(s, v) < e0 && !folds(s, v)) done = true;
    }
    if (!done) {
      cage.point(v) = p;
    } else {
      moved[v.idx()] = 1;
      for (auto f : cage.vf_range(v)) jacobian_known[f.idx()] = 0;
    }
  };
  std::vector<VertexHandle> batch;
  for (int it = 0; it < o.iterations; ++it) {
    check_interrupt();
    std::fill(moved.begin(), moved.end(), 0);
    for (const std::vector<VertexHandle>& colour : colours) {
      batch.clear();
      for (VertexHandle v : colour)
        if (active[v.idx()]) batch.push_back(v);
      parallel_for(threads, static_cast<int>(batch.size()), [&](int i) { update(batch[i]); });
    }
    // Next sweep: the moved vertices and their neighbours.
    // Normals cached for vertices whose 1-ring did not move are still those of their positions:
    // only the moved vertices' neighbourhoods are dropped, then recomputed (the positions are
    // now fixed until the next sweep starts).
    std::fill(active.begin(), active.end(), 0);
    for (auto v : cage.vertices())
      if (moved[v.idx()]) {
        active[v.idx()] = 1;
        for (auto u : cage.vv_range(v)) active[u.idx()] = 1;
        geo.invalidate_around(v);
      }
    refresh_normals();
    ++st.sweeps;
    ++sweep_stamp;
    const double dev = mean_deviation();
    const double gain = st.mean_deviation_after_deg - dev;
    st.mean_deviation_after_deg = dev;
    if (gain < o.tolerance) break;
  }
  return st;
}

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
    std::vector<double> defect_before(cage.n_faces());
    for (auto f : cage.faces()) {
      before[f.idx()] = fold_state(geo, f, o.corners);
      defect_before[f.idx()] = face_defect(geo, f, o.corners);
    }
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
      if (cls[i] != VClass::Fixed && o.back_project) q = geo.project(q, v);
      next[i] = cls[i] == VClass::Fixed ? p : q;
    }
    for (auto v : cage.vertices()) {
      const std::size_t i = static_cast<std::size_t>(v.idx());
      moved[i] = (next[i] - old[i]).sqrnorm() > 0;
      cage.point(v) = next[i];
    }
    // Quality guard (ours): undo the move of a vertex whose incident faces become less rectangular
    // in sum, so that the relaxation never trades corner quality for uniformity.
    if (o.keep_rectangularity) {
      std::vector<double> defect_after(cage.n_faces());
      for (auto f : cage.faces()) defect_after[f.idx()] = face_defect(geo, f, o.corners);
      std::vector<VertexHandle> undo;
      for (auto v : cage.vertices()) {
        if (!moved[v.idx()]) continue;
        double d = 0;
        for (auto f : cage.vf_range(v)) d += defect_after[f.idx()] - defect_before[f.idx()];
        if (d > 1e-12) undo.push_back(v);
      }
      for (auto v : undo) {
        cage.point(v) = old[v.idx()];
        moved[v.idx()] = 0;
        ++st.reverted;
      }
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
    for (auto v : cage.vertices()) {
      max_move = std::max(max_move, (cage.point(v) - old[v.idx()]).norm());
      if (cage.point(v) != old[v.idx()]) geo.invalidate_around(v);  // see orthogonalize_cage
    }
    ++st.iterations;
    if (it == 0) st.first_max_move = max_move;
    st.last_max_move = max_move;
    progress_advance(progress);
    if (max_move <= o.tolerance * h) break;
  }
  return st;
}

}  // namespace qc
