// Final relaxation with back-projection (paper §3.4.2, last paragraph) and the orthogonalization
// (ours), see relaxation.h.
#include "remesh/post/relaxation.h"

#include "core/errors.h"
#include "core/fast_atan2.h"
#include "core/geometry.h"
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

/// Number of non-convex corners of a face from its corner angles a[0..n) (fh_range order), or -1
/// when its signed area (w.r.t. the local normals) is <= 0.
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

/// The corners of a cage whose connectivity stays fixed for a phase, laid out flat: corners of
/// face f (fh_range order; corner = halfedge into its vertex) are [face_off[f], face_off[f + 1])
/// with their halfedge, vertex, previous and next vertex indices; the faces of vertex v
/// (vf_range order) are vf[vf_off[v] ...]; the corners at vertex v are at_c[at_off[v] ...] (in
/// corner order). Deleted faces have no corners.
struct CornerTable {
  std::vector<int> face_off, he, at, prev, next, vf_off, vf, at_off, at_c;

  explicit CornerTable(const PolyMesh& m) {
    const std::size_t nf = m.n_faces(), nv = m.n_vertices();
    face_off.assign(nf + 1, 0);
    for (std::size_t f = 0; f < nf; ++f) {
      const FaceHandle fh(static_cast<int>(f));
      face_off[f + 1] = face_off[f];
      if (m.status(fh).deleted()) continue;
      for (auto h : m.fh_range(fh)) {
        ++face_off[f + 1];
        he.push_back(h.idx());
        at.push_back(m.to_vertex_handle(h).idx());
        prev.push_back(m.from_vertex_handle(h).idx());
        next.push_back(m.to_vertex_handle(m.next_halfedge_handle(h)).idx());
      }
    }
    vf_off.assign(nv + 1, 0);
    for (std::size_t v = 0; v < nv; ++v) {
      vf_off[v + 1] = vf_off[v];
      for (auto f : m.vf_range(VertexHandle(static_cast<int>(v)))) {
        vf.push_back(f.idx());
        ++vf_off[v + 1];
      }
    }
    at_off.assign(nv + 1, 0);
    for (const int a : at) ++at_off[static_cast<std::size_t>(a) + 1];
    for (std::size_t v = 0; v < nv; ++v) at_off[v + 1] += at_off[v];
    at_c.assign(at.size(), 0);
    std::vector<int> fill(at_off.begin(), at_off.end() - 1);
    for (std::size_t c = 0; c < at.size(); ++c) at_c[static_cast<std::size_t>(fill[static_cast<std::size_t>(at[c])]++)] = static_cast<int>(c);
  }
  int corners() const { return static_cast<int>(he.size()); }
  int faces() const { return static_cast<int>(face_off.size()) - 1; }
  bool has(int c, int v) const { return at[c] == v || prev[c] == v || next[c] == v; }
  /// Corner angle as CageGeometry::corner_angle computes it.
  double angle(const PolyMesh& m, const CageGeometry& geo, int c) const {
    return CageGeometry::angle_of(m.point(VertexHandle(prev[c])), m.point(VertexHandle(at[c])),
                                  m.point(VertexHandle(next[c])), geo.normal(VertexHandle(at[c])));
  }
};

/// Per-thread scratch of one vertex update of orthogonalize_cage (thread_local: each worker of
/// parallel_for keeps its own, so the buffers are not reallocated per vertex). The update resets
/// it first, so nothing carries over from one vertex, or one call, to the next.
struct OrthogonalizeScratch {
  // Angles at the trial position of the corners of v's faces that v is part of (the others keep
  // their cached angles): trial[base[k] + j] for corner j of the k-th face of v; trial_known[k]
  // when the k-th face's are computed for the current trial.
  std::vector<double> trial;
  std::vector<int> base;
  std::vector<char> trial_known;
  // Fold state and smallest scaled Jacobian of v's faces before the step (k-th face of v).
  std::vector<int> state_before;
  std::vector<double> jacobian_before;
  std::vector<double> angles;  // one face's angles for fold_state_of
};

OrthogonalizeScratch& orthogonalize_scratch() {
  static thread_local OrthogonalizeScratch s;
  return s;
}

/// Greedy colouring of `vertices` (taken in the given order, vertex index order here) such that
/// no two vertices of one colour lie on a common face (core/parallel.h). Returns the vertices per
/// colour, in the given order.
std::vector<std::vector<VertexHandle>> colour_by_faces(const PolyMesh& m, const std::vector<VertexHandle>& vertices) {
  std::vector<int> order;
  order.reserve(vertices.size());
  for (VertexHandle v : vertices) order.push_back(v.idx());
  const std::vector<std::vector<int>> classes =
      greedy_colour_classes(static_cast<int>(m.n_vertices()), order, [&m](int i, auto&& visit) {
        for (auto f : m.vf_range(VertexHandle(i)))
          for (auto u : m.fv_range(f)) visit(u.idx());
      });
  std::vector<std::vector<VertexHandle>> out(classes.size());
  for (size_t c = 0; c < classes.size(); ++c)
    for (int i : classes[c]) out[c].emplace_back(i);
  return out;
}

// One run of orthogonalize_cage: the state its steps share (pmp style, a private helper class).
//
// Corner tables: the connectivity does not change during the run, so the corners of every face
// (fh_range order, corner = halfedge into its vertex) and the faces of every vertex (vf_range
// order) are laid out flat once. Each corner's angle is cached (angle_, angle_known_) and is
// exactly what CageGeometry::corner_angle would return: it depends on the positions of the
// corner's three vertices and on its vertex's normal, so it is recomputed only after one of those
// vertices moved (an accepted step stores the angles of the trial that was kept) or that normal
// was refreshed (next_active_set forgets the corners at every vertex whose normal it drops).
// A trial position of v recomputes only the corners v is part of.
//
// Parallel schedule (deterministic for any thread count). A vertex update (update_vertex) reads
// the positions and the cached normals of the vertices of v's faces, the frames of v's edges, the
// cached angles of the corners and the Jacobians of v's faces, and writes only v's position, v's
// walk hint in `geo_`, the frames of v's edges, the angles of the corners and the Jacobians of
// v's faces and moved_[v]. Two vertices of one colour share no face (hence no edge), so within a
// colour no update reads what another writes: the updates of a colour commute and parallel_for
// gives the same positions as the serial loop, for any thread count. The normals are held fixed
// within a sweep, as in the serial Gauss-Seidel sweep: they are all computed (in parallel, each
// from the positions at the end of the previous sweep) before the sweep starts, so no update
// computes one lazily from positions another thread is moving. The colours run in order, so a
// vertex sees its neighbours' moves of earlier colours of the same sweep (Gauss-Seidel, not
// Jacobi).
class Orthogonalizer {
 public:
  Orthogonalizer(PolyMesh& cage, const SurfaceIndex& M, const OrthogonalizeOptions& o, double h)
      : cage_(cage), M_(M), o_(o), threads_(resolve_threads(o.threads)), geo_(cage, &M), h_(h), ct_(cage) {}

  /// Requires h > 0 (the median edge length).
  OrthogonalizeStats run();

 private:
  void build_tables();
  void refresh_normals();
  void classify_faces();
  double mean_deviation();
  std::vector<VertexHandle> free_vertices() const;
  const Frame& frame_of(VertexHandle v, HalfedgeHandle h);
  double field_term(VertexHandle v);
  const Vec3d& pos(int v) const { return cage_.point(VertexHandle(v)); }
  bool has(int c, int v) const { return ct_.has(c, v); }
  double target(int c) const { return flat_[ct_.he[c]] ? kPi : 0.5 * kPi; }
  /// The corner angle E(v) holds: tangent-plane (ct_.angle) or, for the spatial corners, the angle
  /// between the edges in space on the same side (2π − it where the tangent-plane corner is reflex).
  double compute_angle(int c) const {
    if (spatial_.empty() || !spatial_[static_cast<std::size_t>(c)]) return ct_.angle(cage_, geo_, c);
    // The tangent-plane corner is reflex where n · (b × a) < 0 (the projection into the plane of
    // n keeps that component of the cross product).
    const Vec3d& p = pos(ct_.at[c]);
    const Vec3d a = pos(ct_.prev[c]) - p, b = pos(ct_.next[c]) - p;
    const Vec3d x = OpenMesh::cross(b, a);
    const double s = fast_atan2(x.norm(), OpenMesh::dot(a, b));
    return OpenMesh::dot(geo_.normal(VertexHandle(ct_.at[c])), x) >= 0 ? s : 2 * kPi - s;
  }
  double angle(int c) {
    if (!angle_known_[c]) {
      angle_[c] = compute_angle(c);
      angle_known_[c] = 1;
    }
    return angle_[c];
  }
  double jacobian(int f) const;
  /// Gauss-Newton normal matrix JᵀJ of E(v)'s residuals in the tangent basis (t1, t2).
  struct TangentNormal {
    double a11 = 0, a12 = 0, a22 = 0;
  };
  Vec3d gradient(VertexHandle v, const Vec3d& t1, const Vec3d& t2, TangentNormal& jtj);
  bool corner_derivatives(int c, Vec3d& d_prev, Vec3d& d_next);
  double energy_at_start(OrthogonalizeScratch& s, VertexHandle v);
  double energy_at_trial(OrthogonalizeScratch& s, VertexHandle v, double bound);
  double trial_angle(OrthogonalizeScratch& s, int v, int k, int c);
  void record_states(OrthogonalizeScratch& s, VertexHandle v);
  bool folds(OrthogonalizeScratch& s, VertexHandle v);
  void keep_trial(const OrthogonalizeScratch& s, VertexHandle v);
  void update_vertex(VertexHandle v);
  void sweep();
  void next_active_set();

  // A step must not fold an incident face nor give it more non-convex corners (corner angles in
  // the tangent planes of M), nor lower its smallest scaled Jacobian in its own plane (Newell
  // normal) below min(before, kMinJacobian): across creases M's vertex normals and the face's
  // plane disagree.
  static constexpr double kMinJacobian = 0.2;
  // Active set: after the first sweep only vertices with a moved neighbour (or themselves moved)
  // are revisited; a vertex whose corners are all within 0.25° of their targets is skipped.
  static constexpr double kSettledRad = 0.25 * kPi / 180.0;

  PolyMesh& cage_;
  const SurfaceIndex& M_;
  const OrthogonalizeOptions& o_;
  const int threads_;
  CageGeometry geo_;
  const double h_;
  // The vertices whose normals a sweep or mean_deviation reads: those of every face.
  std::vector<VertexHandle> on_faces_;
  const CornerTable ct_;  // see above
  std::vector<int> counted_corners_;  // per vertex: corners of its counted faces
  std::vector<double> angle_;
  std::vector<char> angle_known_;
  // Per corner: measured in space (OrthogonalizeOptions::measure); empty = all in the tangent plane.
  std::vector<char> spatial_;
  // Counted faces and corner targets, fixed for the whole run (connectivity does not change).
  std::vector<char> counted_, flat_;
  // Per face: a counted quad whose four corners are spatial, whose planarity 2π − Σθ E(v) holds
  // (with OrthogonalizeOptions::planarity_weight > 0).
  std::vector<char> planar_;
  // The planarity penalty (OrthogonalizeOptions::planarity_huber_deg as δ, radians): huber(r) = r²
  // for |r| <= δ, 2δ|r| − δ² beyond.
  double planarity_huber_ = 0;
  double huber(double r) const {
    const double a = std::abs(r), d = planarity_huber_;
    return a <= d ? r * r : 2 * d * a - d * d;
  }
  void classify_planar_faces();
  /// A counted face's share of E(v): Σ (θ − θ*)² over its corners, plus the planarity term when
  /// the face holds it; angle_of(c) gives corner c's angle (cached, or at v's trial position).
  template <class AngleOf>
  double face_energy(int f, AngleOf&& angle_of) {
    double fe = 0, sum = 0;
    for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c) {
      const double a = angle_of(c), t = target(c);
      fe += (a - t) * (a - t);
      sum += a;
    }
    if (planar_[f]) fe += o_.planarity_weight * huber(sum - 2 * kPi);
    return fe;
  }
  std::vector<std::vector<VertexHandle>> colours_;
  // Field frames at edge midpoints, refreshed once per sweep (stamp = sweep + 1). A frame is a
  // function of the midpoint and of the face of M its query starts from, both kept with it: when
  // neither changed since the frame was computed it is reused rather than queried again.
  std::vector<Frame> edge_frame_;
  std::vector<int> frame_stamp_, frame_start_;
  std::vector<Vec3d> frame_mid_;
  int sweep_stamp_ = 1;
  // Each face's smallest scaled Jacobian as it stands, kept until a corner of the face moves.
  std::vector<double> jacobian_now_;
  std::vector<char> jacobian_known_;
  std::vector<char> active_, moved_;
  std::vector<VertexHandle> batch_;
};

OrthogonalizeStats Orthogonalizer::run() {
  OrthogonalizeStats st;
  build_tables();
  refresh_normals();
  classify_faces();
  if (o_.measure == CornerMeasure::Spatial) {
    // Spatial corners at the free vertices (classify_faces measured the flat corners in the
    // tangent plane; those stay there): the cached angles are computed again.
    spatial_.assign(static_cast<std::size_t>(ct_.corners()), 0);
    for (int c = 0; c < ct_.corners(); ++c) {
      const VertexHandle v(ct_.at[c]);
      spatial_[static_cast<std::size_t>(c)] = !flat_[ct_.he[c]] && !cage_.is_boundary(v) && !geo_.on_feature(v);
    }
    std::fill(angle_known_.begin(), angle_known_.end(), 0);
  }
  classify_planar_faces();
  const std::vector<VertexHandle> free = free_vertices();
  st.free_vertices = static_cast<int>(free.size());
  colours_ = colour_by_faces(cage_, free);
  st.colours = static_cast<int>(colours_.size());
  st.mean_deviation_before_deg = st.mean_deviation_after_deg = mean_deviation();
  edge_frame_.assign(o_.field ? cage_.n_edges() : 0, Frame());
  frame_stamp_.assign(o_.field ? cage_.n_edges() : 0, 0);
  frame_start_.assign(o_.field ? cage_.n_edges() : 0, -2);
  frame_mid_.assign(o_.field ? cage_.n_edges() : 0, Vec3d(0, 0, 0));
  jacobian_now_.assign(cage_.n_faces(), 0.0);
  jacobian_known_.assign(cage_.n_faces(), 0);
  active_.assign(cage_.n_vertices(), 1);
  moved_.assign(cage_.n_vertices(), 0);
  for (int it = 0; it < o_.iterations; ++it) {
    check_interrupt();
    sweep();
    next_active_set();
    ++st.sweeps;
    ++sweep_stamp_;
    const double dev = mean_deviation();
    const double gain = st.mean_deviation_after_deg - dev;
    st.mean_deviation_after_deg = dev;
    if (gain < o_.tolerance_deg) break;
  }
  return st;
}

// The corner tables, and the vertices on faces: the free vertices' faces and the counted faces
// are among the faces of these vertices. Their normals are computed in parallel up front and
// after each sweep's invalidation, so that all other reads of the normals are read-only.
void Orthogonalizer::build_tables() {
  angle_.assign(static_cast<std::size_t>(ct_.corners()), 0.0);
  angle_known_.assign(static_cast<std::size_t>(ct_.corners()), 0);
  for (auto v : cage_.vertices())
    if (!cage_.is_isolated(v)) on_faces_.push_back(v);
}

void Orthogonalizer::refresh_normals() {
  parallel_for(threads_, static_cast<int>(on_faces_.size()), [&](int i) { geo_.normal(on_faces_[i]); });
}

// Counted faces (four geometric corners) and flat corners (target π), from the start positions.
void Orthogonalizer::classify_faces() {
  counted_.assign(cage_.n_faces(), 0);
  flat_.assign(cage_.n_halfedges(), 0);
  for (auto f : cage_.faces()) {
    int geometric = 0;  // non-flat corners: a face counts with exactly four
    for (int c = ct_.face_off[f.idx()]; c < ct_.face_off[f.idx() + 1]; ++c) {
      const bool flat = classify_corner(angle(c), o_.corners) == CornerKind::Flat;
      flat_[ct_.he[c]] = flat;
      geometric += flat ? 0 : 1;
    }
    counted_[f.idx()] = geometric == 4;
  }
  counted_corners_.assign(cage_.n_vertices(), 0);
  for (std::size_t v = 0; v + 1 < ct_.vf_off.size(); ++v)
    for (int k = ct_.vf_off[v]; k < ct_.vf_off[v + 1]; ++k)
      if (counted_[ct_.vf[k]]) counted_corners_[v] += ct_.face_off[ct_.vf[k] + 1] - ct_.face_off[ct_.vf[k]];
}

// The faces whose planarity E(v) holds: counted quads with four spatial corners.
void Orthogonalizer::classify_planar_faces() {
  planar_.assign(cage_.n_faces(), 0);
  planarity_huber_ = o_.planarity_huber_deg * kPi / 180.0;
  if (!(o_.planarity_weight > 0) || spatial_.empty()) return;
  for (int f = 0; f < static_cast<int>(cage_.n_faces()); ++f) {
    if (!counted_[f] || ct_.face_off[f + 1] - ct_.face_off[f] != 4) continue;
    bool all = true;
    for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c) all = all && spatial_[static_cast<std::size_t>(c)];
    planar_[f] = all;
  }
}

// Mean |θ − 90°| (degrees) over the non-flat corners of the counted faces.
double Orthogonalizer::mean_deviation() {
  double s = 0;
  int n = 0;
  for (std::size_t f = 0; f + 1 < ct_.face_off.size(); ++f) {
    if (!counted_[f]) continue;
    for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c) {
      if (flat_[ct_.he[c]]) continue;
      s += std::abs(angle(c) - 0.5 * kPi);
      ++n;
    }
  }
  return n ? s / n * 180.0 / kPi : 0.0;
}

// Interior vertices on no feature with at least one counted face, in vertex order.
std::vector<VertexHandle> Orthogonalizer::free_vertices() const {
  std::vector<VertexHandle> free;
  for (auto v : cage_.vertices()) {
    if (cage_.is_boundary(v) || geo_.on_feature(v)) continue;
    if (o_.movable && !(*o_.movable)[static_cast<std::size_t>(v.idx())]) continue;
    bool any = false;
    for (auto f : cage_.vf_range(v)) any = any || counted_[f.idx()];
    if (any) free.push_back(v);
  }
  return free;
}

// The frame at the midpoint of the edge of outgoing halfedge h of v, evaluated at the first
// request in a sweep and then held (within a sweep only v's trial positions change). Only v
// touches its edges' entries within a colour.
const Frame& Orthogonalizer::frame_of(VertexHandle v, HalfedgeHandle h) {
  const std::size_t ed = static_cast<std::size_t>(cage_.edge_handle(h).idx());
  if (frame_stamp_[ed] != sweep_stamp_) {
    const Vec3d a = cage_.point(v), b = cage_.point(cage_.to_vertex_handle(h));
    const Vec3d mid = 0.5 * (a + b);
    const FaceHandle start = geo_.surface_face(v);
    if (!(frame_start_[ed] == start.idx() && frame_mid_[ed] == mid)) {
      edge_frame_[ed] = o_.field->frame_at(M_.closest_local(mid, start).location);
      frame_start_[ed] = start.idx();
      frame_mid_[ed] = mid;
    }
    frame_stamp_[ed] = sweep_stamp_;
  }
  return edge_frame_[ed];
}

// field_weight · Σ φ² over v's edges (§3.1 cross field).
double Orthogonalizer::field_term(VertexHandle v) {
  double e = 0;
  for (auto h : cage_.voh_range(v)) {
    const Vec3d a = cage_.point(v), b = cage_.point(cage_.to_vertex_handle(h));
    const Frame& fr = frame_of(v, h);
    const Vec3d E = b - a;
    const double ang = fast_atan2(std::abs(OpenMesh::dot(E, fr.y)), std::abs(OpenMesh::dot(E, fr.x)));
    const double phi = std::min(ang, 0.5 * kPi - ang);
    e += phi * phi;
  }
  return o_.field_weight * e;
}

// Smallest scaled Jacobian over the corners of face f that are not flat: (e_next × e_prev)·n /
// (|e_next| |e_prev|) with n the face's Newell normal (plain 3D, independent of M), -1 for a
// degenerate face or corner. T corners (flat) have a Jacobian near 0 by design.
double Orthogonalizer::jacobian(int f) const {
  Vec3d n(0, 0, 0);
  for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c) {
    const Vec3d& a = pos(ct_.prev[c]);
    const Vec3d& b = pos(ct_.at[c]);
    n += Vec3d((a[1] - b[1]) * (a[2] + b[2]), (a[2] - b[2]) * (a[0] + b[0]), (a[0] - b[0]) * (a[1] + b[1]));
  }
  const double ln = n.norm();
  if (!(ln > 0)) return -1;
  n /= ln;
  double mn = 1;
  for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c) {
    if (flat_[ct_.he[c]]) continue;
    const Vec3d& p = pos(ct_.at[c]);
    const Vec3d u = pos(ct_.next[c]) - p;
    const Vec3d w = pos(ct_.prev[c]) - p;
    const double lu = u.norm(), lw = w.norm();
    if (!(lu > 0 && lw > 0)) return -1;
    mn = std::min(mn, OpenMesh::dot(OpenMesh::cross(u, w), n) / (lu * lw));
  }
  return mn;
}

// ∂θ/∂prev and ∂θ/∂next of corner c (∂θ/∂at is minus their sum). A spatial corner θ = angle(a, b)
// of a = prev − at, b = next − at: ∂θ/∂a = (cos θ â − b̂) / (|a| sin θ), ∂θ/∂b alike (negated
// on the reflex branch 2π − θ). A tangent-plane corner: see gradient() below.
bool Orthogonalizer::corner_derivatives(int c, Vec3d& d_prev, Vec3d& d_next) {
  const int at = ct_.at[c], prev = ct_.prev[c], next = ct_.next[c];
  Vec3d a = pos(prev) - pos(at), b = pos(next) - pos(at);
  if (!spatial_.empty() && spatial_[static_cast<std::size_t>(c)]) {
    const double la = a.norm(), lb = b.norm();
    if (!(la > 0 && lb > 0)) return false;
    const Vec3d ua = a / la, ub = b / lb;
    const double cs = OpenMesh::dot(ua, ub), sn = OpenMesh::cross(ua, ub).norm();
    if (!(sn > 1e-9)) return false;
    // The reflex branch (tangent angle beyond π) measures 2π − θ: its derivatives change sign.
    const double sign = angle(c) > kPi ? -1.0 : 1.0;
    d_prev = sign * (cs * ua - ub) / (la * sn);
    d_next = sign * (cs * ub - ua) / (lb * sn);
    return true;
  }
  const Vec3d n = geo_.normal(VertexHandle(at));
  a -= OpenMesh::dot(a, n) * n;
  b -= OpenMesh::dot(b, n) * n;
  const double la = a.sqrnorm(), lb = b.sqrnorm();
  if (!(la > 0 && lb > 0)) return false;
  d_prev = OpenMesh::cross(n, a) / la;
  d_next = -OpenMesh::cross(n, b) / lb;
  return true;
}

// ∂E(v)/∂v with the corner normals and edge frames held fixed, as the energy holds them while v
// moves. A tangent-plane corner angle θ = atan2(n·(b'×a'), b'·a'), a' and b' the directions to the previous
// and next corner projected into the plane of n (geometry.h corner_angle_in_plane), turns with
// a' and against b': ∂θ/∂prev = n × a' / |a'|², ∂θ/∂next = -n × b' / |b'|², ∂θ/∂at = -(their
// sum); (θ - θ*)² contributes 2(θ - θ*) ∂θ. The field term φ = min(ψ, π/2 - ψ) of an edge
// E = b - v, ψ = atan2(|E·y|, |E·x|): ∂ψ/∂E = (|E·x| sgn(E·y) y - |E·y| sgn(E·x) x) / |(E·x, E·y)|²,
// and ∂E/∂v = -I. The angles are the cached ones of v's current position (energy_at_start).
// jtj sums d dᵀ over the residuals r (θ − θ*, √field_weight φ, the planarity's) with derivative d:
// E ≈ E0 + gᵀs + sᵀ(JᵀJ)s near v, the Gauss-Newton model update_vertex sizes its step by.
Vec3d Orthogonalizer::gradient(VertexHandle v, const Vec3d& t1, const Vec3d& t2, TangentNormal& jtj) {
  Vec3d g(0, 0, 0);
  // w d dᵀ of a residual with derivative d (and weight w), in the tangent basis.
  auto add = [&](const Vec3d& d, double w) {
    const double x = OpenMesh::dot(d, t1), y = OpenMesh::dot(d, t2);
    jtj.a11 += w * x * x;
    jtj.a12 += w * x * y;
    jtj.a22 += w * y * y;
  };
  const int vi = v.idx();
  for (int k = ct_.vf_off[vi]; k < ct_.vf_off[vi + 1]; ++k) {
    const int f = ct_.vf[k];
    if (!counted_[f]) continue;
    Vec3d d_sum(0, 0, 0);  // ∂(Σθ)/∂v over the face's corners
    double sum = 0;
    for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c) {
      sum += angle(c);
      const int at = ct_.at[c], prev = ct_.prev[c], next = ct_.next[c];
      if (at != vi && prev != vi && next != vi) continue;
      Vec3d d_prev, d_next;
      if (!corner_derivatives(c, d_prev, d_next)) continue;
      const Vec3d d = prev == vi ? d_prev : next == vi ? d_next : -(d_prev + d_next);
      g += 2 * (angle(c) - target(c)) * d;
      add(d, 1);
      d_sum += d;
    }
    // The planarity term: its derivative clamped at ±δ past the Huber threshold, its Gauss-Newton
    // weight scaled by δ/|r| there (as iteratively reweighted least squares).
    if (planar_[f]) {
      const double r = sum - 2 * kPi;
      g += 2 * o_.planarity_weight * std::clamp(r, -planarity_huber_, planarity_huber_) * d_sum;
      add(d_sum, o_.planarity_weight * std::min(1.0, planarity_huber_ / std::max(std::abs(r), 1e-300)));
    }
  }
  if (o_.field && o_.field_weight > 0)
    for (auto h : cage_.voh_range(v)) {
      const Frame& fr = frame_of(v, h);
      const Vec3d E = cage_.point(cage_.to_vertex_handle(h)) - cage_.point(v);
      const double ex = OpenMesh::dot(E, fr.x), ey = OpenMesh::dot(E, fr.y);
      const double r2 = ex * ex + ey * ey;
      if (!(r2 > 0)) continue;
      const double psi = fast_atan2(std::abs(ey), std::abs(ex));
      const double phi = std::min(psi, 0.5 * kPi - psi);
      const Vec3d dpsi = (std::abs(ex) * (ey < 0 ? -1.0 : 1.0) * fr.y - std::abs(ey) * (ex < 0 ? -1.0 : 1.0) * fr.x) / r2;
      const Vec3d dphi = psi < 0.25 * kPi ? dpsi : -dpsi;
      g -= o_.field_weight * 2 * phi * dphi;
      add(dphi, o_.field_weight);
    }
  return g;
}

// E(v) at v's current position, Σ over v's counted faces of Σ (θ − θ*)² over their corners (in
// face order, each face summed on its own), plus the field term; lays out the scratch for v.
double Orthogonalizer::energy_at_start(OrthogonalizeScratch& s, VertexHandle v) {
  const int vi = v.idx();
  s.base.clear();
  int n = 0;
  double e = 0;
  for (int k = ct_.vf_off[vi]; k < ct_.vf_off[vi + 1]; ++k) {
    const int f = ct_.vf[k];
    s.base.push_back(n);
    n += ct_.face_off[f + 1] - ct_.face_off[f];
    if (!counted_[f]) continue;
    e += face_energy(f, [&](int c) { return angle(c); });
  }
  s.trial.resize(static_cast<std::size_t>(n));
  s.trial_known.assign(s.base.size(), 0);
  if (o_.field && o_.field_weight > 0) e += field_term(v);
  return e;
}

// The angle of corner c (of the k-th face of v) at v's trial position.
double Orthogonalizer::trial_angle(OrthogonalizeScratch& s, int v, int k, int c) {
  if (!has(c, v)) return angle(c);
  const int f = ct_.vf[ct_.vf_off[v] + k];
  double& a = s.trial[static_cast<std::size_t>(s.base[k] + c - ct_.face_off[f])];
  if (!s.trial_known[k]) a = compute_angle(c);
  return a;
}

// E(v) at v's trial position, the same sums in the same order as energy_at_start; returns a
// partial sum >= bound as soon as one reaches it (the terms are >= 0 and rounding is monotone,
// so the full sum would not be below bound either). Marks the counted faces' trial angles known
// only when it ran to the end.
double Orthogonalizer::energy_at_trial(OrthogonalizeScratch& s, VertexHandle v, double bound) {
  const int vi = v.idx();
  std::fill(s.trial_known.begin(), s.trial_known.end(), 0);
  double e = 0;
  const int nk = ct_.vf_off[vi + 1] - ct_.vf_off[vi];
  for (int k = 0; k < nk; ++k) {
    const int f = ct_.vf[ct_.vf_off[vi] + k];
    if (!counted_[f]) continue;
    e += face_energy(f, [&](int c) { return trial_angle(s, vi, k, c); });
    if (e >= bound) return e;
  }
  for (int k = 0; k < nk; ++k) s.trial_known[k] = counted_[ct_.vf[ct_.vf_off[vi] + k]];
  if (o_.field && o_.field_weight > 0) e += field_term(v);
  return e;
}

// Fold states (from the cached angles at v's current position) and smallest scaled Jacobians of
// v's faces before a step.
void Orthogonalizer::record_states(OrthogonalizeScratch& s, VertexHandle v) {
  s.state_before.clear();
  s.jacobian_before.clear();
  const int vi = v.idx();
  for (int k = ct_.vf_off[vi]; k < ct_.vf_off[vi + 1]; ++k) {
    const int f = ct_.vf[k];
    s.angles.clear();
    for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c) s.angles.push_back(angle(c));
    s.state_before.push_back(fold_state_of(s.angles.data(), static_cast<int>(s.angles.size()), o_.corners));
    if (!jacobian_known_[f]) {
      jacobian_now_[f] = jacobian(f);
      jacobian_known_[f] = 1;
    }
    s.jacobian_before.push_back(jacobian_now_[f]);
  }
}

// Does v's trial position fold one of its faces compared with record_states (see
// kMinJacobian)? When it returns false, the trial angles of all of v's faces are known.
bool Orthogonalizer::folds(OrthogonalizeScratch& s, VertexHandle v) {
  const int vi = v.idx();
  const int nk = ct_.vf_off[vi + 1] - ct_.vf_off[vi];
  for (int k = 0; k < nk; ++k) {
    const int f = ct_.vf[ct_.vf_off[vi] + k];
    s.angles.clear();
    for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c) s.angles.push_back(trial_angle(s, vi, k, c));
    s.trial_known[k] = 1;
    const int b = s.state_before[k];
    const int a = fold_state_of(s.angles.data(), static_cast<int>(s.angles.size()), o_.corners);
    if (a < 0 ? b >= 0 : (b >= 0 && a > b)) return true;
    if (jacobian(f) < std::min(s.jacobian_before[k], kMinJacobian)) return true;
  }
  return false;
}

// v keeps its trial position: the trial angles of the corners it is part of become the cached
// ones, and its faces' Jacobians are recomputed on their next use.
void Orthogonalizer::keep_trial(const OrthogonalizeScratch& s, VertexHandle v) {
  const int vi = v.idx();
  for (int k = 0; k < ct_.vf_off[vi + 1] - ct_.vf_off[vi]; ++k) {
    const int f = ct_.vf[ct_.vf_off[vi] + k];
    for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c)
      if (has(c, vi)) {
        angle_[c] = s.trial[static_cast<std::size_t>(s.base[k] + c - ct_.face_off[f])];
        angle_known_[c] = 1;
      }
    jacobian_known_[f] = 0;
  }
}

// One vertex's step (see the schedule above for what it reads and writes): along −∇E(v) in the
// tangent plane, first OrthogonalizeOptions::over_relaxation times the minimiser of the
// Gauss-Newton model on that line (E/|∇E|, the length that zeroes the linear model, where the
// model is flat along it), capped, then halved until E(v) decreases and no face folds;
// back-projected onto M.
void Orthogonalizer::update_vertex(VertexHandle v) {
  OrthogonalizeScratch& s = orthogonalize_scratch();
  const Vec3d p = cage_.point(v);
  const Vec3d n = geo_.normal(v);
  // Tangent basis.
  Vec3d t1 = std::abs(n[0]) < 0.9 ? OpenMesh::cross(n, Vec3d(1, 0, 0)) : OpenMesh::cross(n, Vec3d(0, 1, 0));
  if (!(t1.norm() > 0)) return;
  t1.normalize();
  const Vec3d t2 = OpenMesh::cross(n, t1);
  const double e0 = energy_at_start(s, v);
  const int corners = counted_corners_[static_cast<std::size_t>(v.idx())];
  if (!(e0 > corners * kSettledRad * kSettledRad)) return;
  record_states(s, v);
  TangentNormal jtj;
  const Vec3d G = gradient(v, t1, t2, jtj);
  const double gx = OpenMesh::dot(G, t1);
  const double gy = OpenMesh::dot(G, t2);
  const double g = std::sqrt(gx * gx + gy * gy);
  if (!(g > 0)) return;
  const double max_move = o_.max_step_rel_edge * h_;
  const Vec3d dir = -(gx * t1 + gy * t2) / g;
  // Along −∇E the Gauss-Newton model E0 − t|g| + t² ĝᵀ(JᵀJ)ĝ is least at t* = |g| / (2 ĝᵀ(JᵀJ)ĝ).
  const double ux = gx / g, uy = gy / g;
  const double curvature = jtj.a11 * ux * ux + 2 * jtj.a12 * ux * uy + jtj.a22 * uy * uy;
  double step = curvature > 0 ? o_.over_relaxation * g / (2 * curvature) : e0 / g;
  step = std::min(max_move, step);
  bool done = false;
  for (int k = 0; k < 6 && !done; ++k, step *= 0.5) {
    cage_.point(v) = geo_.project(p + step * dir, v);
    if (energy_at_trial(s, v, e0) < e0 && !folds(s, v)) done = true;
  }
  if (!done) {
    cage_.point(v) = p;
  } else {
    moved_[v.idx()] = 1;
    keep_trial(s, v);
  }
}

// One Gauss-Seidel sweep: the colours in order, the active vertices of one colour in parallel.
void Orthogonalizer::sweep() {
  std::fill(moved_.begin(), moved_.end(), 0);
  for (const std::vector<VertexHandle>& colour : colours_) {
    batch_.clear();
    for (VertexHandle v : colour)
      if (active_[v.idx()]) batch_.push_back(v);
    parallel_for(threads_, static_cast<int>(batch_.size()), [&](int i) { update_vertex(batch_[i]); });
  }
}

// Next sweep: the moved vertices and their neighbours.
// Normals cached for vertices whose 1-ring did not move are still those of their positions:
// only the moved vertices' neighbourhoods are dropped, then recomputed (the positions are
// now fixed until the next sweep starts), and with them the cached angles of the corners at
// those vertices.
void Orthogonalizer::next_active_set() {
  std::fill(active_.begin(), active_.end(), 0);
  auto forget_corners_at = [&](VertexHandle u) {
    for (int k = ct_.at_off[u.idx()]; k < ct_.at_off[u.idx() + 1]; ++k) angle_known_[ct_.at_c[k]] = 0;
  };
  for (auto v : cage_.vertices())
    if (moved_[v.idx()]) {
      active_[v.idx()] = 1;
      forget_corners_at(v);
      for (auto u : cage_.vv_range(v)) {
        active_[u.idx()] = 1;
        forget_corners_at(u);
      }
      geo_.invalidate_around(v);
    }
  refresh_normals();
}
}  // namespace

OrthogonalizeStats orthogonalize_cage(PolyMesh& cage, const SurfaceIndex& M, const OrthogonalizeOptions& o) {
  if (o.iterations < 0) throw UsageError("orthogonalization iterations must be >= 0");
  if (!(o.max_step_rel_edge > 0)) throw UsageError("orthogonalization max_step_rel_edge must be > 0");
  if (!(o.over_relaxation > 0 && o.over_relaxation < 2))
    throw UsageError("orthogonalization over_relaxation must be in (0, 2)");
  if (!(o.field_weight >= 0)) throw UsageError("orthogonalization field_weight must be >= 0");
  if (!(o.planarity_weight >= 0)) throw UsageError("orthogonalization planarity_weight must be >= 0");
  if (!(o.planarity_huber_deg > 0)) throw UsageError("orthogonalization planarity_huber_deg must be > 0");
  if (o.threads < 0) throw UsageError("orthogonalization threads must be >= 0");
  if (o.movable && o.movable->size() != cage.n_vertices())
    throw UsageError("orthogonalization movable mask must have one entry per cage vertex");
  const double h = median_edge_length(cage);
  if (!(h > 0)) return OrthogonalizeStats();
  return Orthogonalizer(cage, M, o, h).run();
}

namespace {
/// The class of every vertex and, for T-vertices and sliding feature vertices, the two
/// neighbours whose midpoint is its target.
struct RelaxClasses {
  std::vector<VClass> cls;
  std::vector<VertexHandle> nb0, nb1;
};

// Classes are topological + the flat-corner test, fixed for the whole relaxation (connectivity
// does not change); computing them once keeps T-vertices from flickering between classes.
RelaxClasses classify_vertices(const PolyMesh& cage, const CageGeometry& geo, const CageRelaxOptions& o,
                               CageRelaxStats& st) {
  const std::size_t nv = cage.n_vertices();
  RelaxClasses rc;
  rc.cls.assign(nv, VClass::Fixed);
  rc.nb0.resize(nv);
  rc.nb1.resize(nv);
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
        rc.cls[i] = VClass::Regular;
        ++st.regular;
        continue;
      }
      TVertex t;
      if (is_t_vertex(geo, v, o.corners, &t)) {
        rc.cls[i] = VClass::T;
        rc.nb0[i] = cage.from_vertex_handle(t.flat);
        rc.nb1[i] = cage.to_vertex_handle(cage.next_halfedge_handle(t.flat));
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
        rc.cls[i] = VClass::Slide;
        rc.nb0[i] = a;
        rc.nb1[i] = b;
        ++st.feature_sliding;
        continue;
      }
    }
    ++st.fixed;
  }
  return rc;
}

// The Jacobi step of vertex v from the positions `old`: toward its target, along its feature
// polyline when it slides, back-projected onto M.
Vec3d relaxed_position(const PolyMesh& cage, const CageGeometry& geo, const RelaxClasses& rc,
                       const std::vector<Vec3d>& old, double step, VertexHandle v) {
  const std::size_t i = static_cast<std::size_t>(v.idx());
  const Vec3d p = old[i];
  Vec3d target = p;
  switch (rc.cls[i]) {
    case VClass::Fixed: break;
    case VClass::Regular: {
      Vec3d s(0, 0, 0);
      for (auto u : cage.vv_range(v)) s += old[u.idx()];
      target = s / 4.0;
      break;
    }
    case VClass::T:
    case VClass::Slide: target = 0.5 * (old[rc.nb0[i].idx()] + old[rc.nb1[i].idx()]); break;
  }
  Vec3d q = p + step * (target - p);
  if (rc.cls[i] == VClass::Slide) {
    // Stay on the feature polyline a - v - b.
    double ta = 0, tb = 0;
    const Vec3d qa = closest_on_segment(q, old[rc.nb0[i].idx()], p, &ta);
    const Vec3d qb = closest_on_segment(q, p, old[rc.nb1[i].idx()], &tb);
    q = (qa - q).sqrnorm() <= (qb - q).sqrnorm() ? qa : qb;
  }
  if (rc.cls[i] != VClass::Fixed) q = geo.project(q, v);
  return rc.cls[i] == VClass::Fixed ? p : q;
}

// One run of relax_cage (Jacobi iterations, see relaxation.h) with the corner angles cached per
// corner (CornerTable): an angle is recomputed only after one of the corner's three vertices
// moved (a step or its undo) or its vertex's normal was dropped, so each value is exactly what
// CageGeometry::corner_angle returns at that moment. The per-face and per-vertex loops run on the
// worker threads: the normals are all computed first (each vertex writes only its own entries
// and walk hint, as the serial face loop computed them lazily), a face's loop writes only its
// own corners' angles and entries, a vertex's step only its own position and hint; the undo
// passes stay serial (each undo changes what the next face sees).
class Relaxer {
 public:
  Relaxer(PolyMesh& cage, const SurfaceIndex& M, const CageRelaxOptions& o)
      : cage_(cage), o_(o), threads_(resolve_threads(o.threads)), geo_(cage, &M), ct_(cage),
        angle_(static_cast<std::size_t>(ct_.corners()), 0.0), known_(static_cast<std::size_t>(ct_.corners()), 0) {
    for (auto v : cage_.vertices())
      if (!cage_.is_isolated(v)) on_faces_.push_back(v);
  }

  CageRelaxStats run(Progress* progress);

 private:
  double angle(int c) {
    if (!known_[c]) {
      angle_[c] = ct_.angle(cage_, geo_, c);
      known_[c] = 1;
    }
    return angle_[c];
  }
  // Fold state (fold_state_of) of face f from its corners' angles.
  int fold(int f) {
    double small[16];
    std::vector<double> big;
    const int n = ct_.face_off[f + 1] - ct_.face_off[f];
    if (n > 16) big.resize(static_cast<std::size_t>(n));
    double* a = n > 16 ? big.data() : small;
    for (int j = 0; j < n; ++j) a[j] = angle(ct_.face_off[f] + j);
    return fold_state_of(a, n, o_.corners);
  }
  // Sum over the non-flat corners of f of |θ - 90°| (radians): the face's rectangularity defect.
  double defect(int f) {
    double s = 0;
    for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c) {
      const double a = angle(c);
      if (classify_corner(a, o_.corners) != CornerKind::Flat) s += std::abs(a - 0.5 * kPi);
    }
    return s;
  }
  // Forgets the angles of the corners v is part of (v moved).
  void forget_around(int v) {
    for (int k = ct_.vf_off[v]; k < ct_.vf_off[v + 1]; ++k) {
      const int f = ct_.vf[k];
      for (int c = ct_.face_off[f]; c < ct_.face_off[f + 1]; ++c)
        if (ct_.has(c, v)) known_[c] = 0;
    }
  }
  // Forgets the angles of the corners at v (its normal was dropped).
  void forget_at(int v) {
    for (int k = ct_.at_off[v]; k < ct_.at_off[v + 1]; ++k) known_[ct_.at_c[k]] = 0;
  }
  void restore(VertexHandle v, CageRelaxStats& st) {
    cage_.point(v) = old_[v.idx()];
    moved_[v.idx()] = 0;
    forget_around(v.idx());
    ++st.reverted;
  }
  void undo_less_rectangular(CageRelaxStats& st);
  void undo_folds(CageRelaxStats& st);
  double iterate(const RelaxClasses& rc, CageRelaxStats& st);

  PolyMesh& cage_;
  const CageRelaxOptions& o_;
  const int threads_;
  CageGeometry geo_;
  const CornerTable ct_;
  std::vector<double> angle_;
  std::vector<char> known_;
  std::vector<VertexHandle> on_faces_;
  std::vector<Vec3d> old_, next_;
  std::vector<char> moved_;
  std::vector<int> before_, touched_;
  std::vector<double> defect_before_, defect_after_;
};

// Quality guard (ours): undo the move of a vertex whose incident faces become less rectangular
// in sum, so that the relaxation never trades corner quality for uniformity.
void Relaxer::undo_less_rectangular(CageRelaxStats& st) {
  parallel_for(threads_, static_cast<int>(touched_.size()), [&](int i) { defect_after_[touched_[i]] = defect(touched_[i]); });
  std::vector<VertexHandle> undo;
  for (auto v : cage_.vertices()) {
    if (!moved_[v.idx()]) continue;
    double d = 0;
    for (auto f : cage_.vf_range(v)) d += defect_after_[f.idx()] - defect_before_[f.idx()];
    if (d > 1e-12) undo.push_back(v);
  }
  for (auto v : undo) restore(v, st);
}

// Undo moves that fold a face (angles measured with the normals cached at the old positions).
void Relaxer::undo_folds(CageRelaxStats& st) {
  for (int round = 0; round < 8; ++round) {
    bool any = false;
    for (const int fi : touched_) {
      const FaceHandle f(fi);
      const int b = before_[fi];
      const int a = fold(fi);
      const bool worse = a < 0 ? b >= 0 : (b >= 0 && a > b);
      if (!worse) continue;
      for (auto u : cage_.fv_range(f)) {
        if (!moved_[u.idx()]) continue;
        restore(u, st);
        any = true;
      }
    }
    if (!any) break;
  }
}

// One Jacobi iteration; returns the largest move.
double Relaxer::iterate(const RelaxClasses& rc, CageRelaxStats& st) {
  for (auto v : cage_.vertices()) old_[v.idx()] = cage_.point(v);
  parallel_for(threads_, static_cast<int>(on_faces_.size()), [&](int i) { geo_.normal(on_faces_[i]); });
  parallel_for(threads_, static_cast<int>(cage_.n_vertices()), [&](int i) {
    const VertexHandle v(i);
    if (!cage_.status(v).deleted()) next_[i] = relaxed_position(cage_, geo_, rc, old_, o_.step, v);
  });
  for (auto v : cage_.vertices()) {
    const std::size_t i = static_cast<std::size_t>(v.idx());
    moved_[i] = (next_[i] - old_[i]).sqrnorm() > 0;
  }
  // The faces with a moving vertex, in face order: the others keep their positions, hence their
  // fold state and defect, and no guard reads them.
  touched_.clear();
  for (auto f : cage_.faces()) {
    bool any = false;
    for (int c = ct_.face_off[f.idx()]; c < ct_.face_off[f.idx() + 1] && !any; ++c) any = moved_[ct_.at[c]] != 0;
    if (any) touched_.push_back(f.idx());
  }
  // Fold state and defect before the move.
  parallel_for(threads_, static_cast<int>(touched_.size()), [&](int i) {
    const int f = touched_[i];
    before_[f] = fold(f);
    defect_before_[f] = defect(f);
  });
  for (auto v : cage_.vertices()) {
    const std::size_t i = static_cast<std::size_t>(v.idx());
    cage_.point(v) = next_[i];
    if (moved_[i]) forget_around(v.idx());
  }
  undo_less_rectangular(st);
  undo_folds(st);
  double max_move = 0;
  for (auto v : cage_.vertices()) {
    max_move = std::max(max_move, (cage_.point(v) - old_[v.idx()]).norm());
    if (cage_.point(v) != old_[v.idx()]) {  // see orthogonalize_cage
      geo_.invalidate_around(v);
      forget_at(v.idx());
      for (auto u : cage_.vv_range(v)) forget_at(u.idx());
    }
  }
  return max_move;
}

CageRelaxStats Relaxer::run(Progress* progress) {
  CageRelaxStats st;
  const std::size_t nv = cage_.n_vertices();
  const double h = median_edge_length(cage_);
  progress_stage(progress, "relax", o_.iterations);
  const RelaxClasses rc = classify_vertices(cage_, geo_, o_, st);
  old_.assign(nv, Vec3d(0, 0, 0));
  next_.assign(nv, Vec3d(0, 0, 0));
  moved_.assign(nv, 0);
  before_.assign(static_cast<std::size_t>(ct_.faces()), 0);
  defect_before_.assign(static_cast<std::size_t>(ct_.faces()), 0.0);
  defect_after_.assign(static_cast<std::size_t>(ct_.faces()), 0.0);
  for (int it = 0; it < o_.iterations; ++it) {
    check_interrupt();
    const double max_move = iterate(rc, st);
    ++st.iterations;
    if (it == 0) st.first_max_move = max_move;
    st.last_max_move = max_move;
    progress_advance(progress);
    if (max_move <= o_.tolerance_rel_edge * h) break;
  }
  return st;
}
}  // namespace

CageRelaxStats relax_cage(PolyMesh& cage, const SurfaceIndex& M, const CageRelaxOptions& o, Progress* progress) {
  if (!(o.step > 0.0 && o.step <= 1.0)) throw UsageError("relaxation step must be in (0, 1], got " + std::to_string(o.step));
  if (o.iterations < 0) throw UsageError("relaxation iterations must be >= 0");
  if (o.threads < 0) throw UsageError("relaxation threads must be >= 0");
  return Relaxer(cage, M, o).run(progress);
}

}  // namespace qc
