// Incremental alignment (paper §3.3, §4): the §4.1–§4.3 kernels' public forms and the driver
// class behind align_to_field (alignment.h). One iteration is one call of each Aligner method, in
// the order of the §-numbered steps; every parallel step writes per-vertex/per-edge slots only
// and every serial step runs in index order, so the result is the same for any thread count.
#include "remesh/alignment.h"

#include "core/constants.h"
#include "core/errors.h"
#include "core/local_projector.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/stopwatch.h"
#include "remesh/alignment_kernels.h"
#include "remesh/alignment_updates.h"
#include "remesh/cross_field.h"
#include "remesh/features.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <vector>

namespace qc {

namespace align_detail {

std::vector<Vec2d> exponential_map(const Vec3d& center, const std::vector<Vec3d>& ring, RingKind kind,
                                   const Frame3& frame) {
  const int k = static_cast<int>(ring.size());
  std::vector<Vec3d> e(k);
  for (int i = 0; i < k; ++i) e[i] = ring[i] - center;
  std::vector<Vec2d> out(k);
  std::vector<double> polar(k);
  if (!exponential_map_raw(e.data(), k, kind, frame, out.data(), polar.data())) return {};
  return out;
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

Vec2d curl_compensate(const Vec3d& e, const Frame3& fe, const Frame3& fv) {
  // consistent_frame(fe, fv) without building it.
  return rotate_compensated(OpenMesh::dot(e, fe.x), OpenMesh::dot(e, fe.y), consistent_rotation(fe, fv));
}

// The frame "at the midpoint" of an edge from the frames of its end vertices a and b (§4.2 during
// the iterations), evaluated only as far as curl compensation needs it: b's frame is rotated
// (consistent_rotation) to agree with a's, and the midpoint axes are the normalized means
// X = (x_a + x_b') / |x_a + x_b'|, Y likewise. Against a's frame this mean needs no rotation (the
// mean of a's score 2 and b''s best score beats every other rotation's mean), against b's it
// needs the inverse of b's rotation. X and Y are orthogonal to first order in the angle between
// the end frames; on a smooth field that angle is a few degrees per edge, and the normalization by
// the mean normal and the tangent-plane projection that CrossField::frame_at applies change E·X
// by second-order terms only.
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

using namespace align_detail;

// Deleted (collapsed) vertices are compacted away once they exceed this share of the vertices.
constexpr double kCompactFraction = 0.25;

// Where §4.2 evaluates the frame at an edge's midpoint.
enum class EdgeFrames {
  kFromEndVertices,    // interpolated from the end vertices' frames (edge_curl), the iterations
  kProjectedMidpoint,  // at the chord midpoint projected onto M, the reported final figures
};

struct Props {
  OpenMesh::VPropHandleT<SurfaceLocation> loc;
  OpenMesh::VPropHandleT<int> kind;
  OpenMesh::EPropHandleT<bool> feat;
  OpenMesh::VPropHandleT<double> target;  // internal, removed at the end
  // internal, removed at the end: 1 + face of M holding the edge's midpoint projection in the
  // previous iteration (start of the next walk), 0 = unknown (new edges get OpenMesh's int()).
  OpenMesh::EPropHandleT<int> mid_face;
};

// One §4.4 chain: its end pieces (virtual edges) and the sum of its relaxation targets.
struct ChainInfo {
  bool cycle = false;
  double af = 0, pf = 0, ab = 0, pb = 0;  // end virtual pieces (along, perp)
  double relax_sum = 0;
  int relax_count = 0;
};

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

// Phase timing: lap(&bucket) adds the time since the previous lap to bucket.
struct PhaseClock {
  std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
  void lap(double* bucket) {
    const auto now = std::chrono::steady_clock::now();
    *bucket += std::chrono::duration<double>(now - last).count();
    last = now;
  }
};

void check_options(const AlignmentOptions& o) {
  if (o.iterations < 0) throw UsageError("alignment: iterations must be >= 0");
  if (!(o.lambda > 0 && o.lambda <= 1)) throw UsageError("alignment: lambda must be in (0, 1]");
  if (!(o.split_ratio > 2 * o.collapse_ratio) || !(o.collapse_ratio >= 0))
    throw UsageError("alignment: need 0 <= collapse_ratio < split_ratio / 2");
}

// The iterations of align_to_field on one mesh. Buffers are members, resized (not reallocated
// when sizes shrink) every iteration.
class Aligner {
 public:
  Aligner(TriMesh& m, const CrossField& field, const ReferenceSurface& ref, const AlignmentOptions& o,
          Progress* progress);
  AlignmentStats run();

 private:
  void init_properties();
  void init_fidelity();
  bool iterate(int it);  // one iteration; true when the motion tolerance stops the schedule
  void finish();

  void compute_frames(EdgeFrames edge_frames);
  void evaluate(AlignmentIterationStats& s) const;
  void count_rings(int nv);
  void parameterize(int i);
  void parameterize_rings(int nv);
  void find_links(int nv);
  bool is_link(int vi, int axis) const { return link[4 * vi + axis] >= 0; }
  void follow_link(int vi, int axis, int* w, int* waxis) const;
  void walk_chain(int v, int p, int nv);
  void build_chains(int nv, double beta, AlignmentIterationStats& S);
  void compute_vertex_targets(int nv);
  void chain_move(int i, int p, double alpha, double beta, Vec2d* d) const;
  void compute_displacements(int nv, double alpha, double beta);
  bool map_to_3d(int i, const Vec2d& d, Vec3d* target) const;
  void map_and_project(int nv);
  const Vec3d& normal_of(int w);
  signed char test_fold(int f);
  void prepare_fold_tests(int nv);
  void undo_folds(int nv, AlignmentIterationStats& S);
  void measure_motion(int nv, AlignmentIterationStats& S);
  void update_connectivity(int nv, AlignmentIterationStats& S);

  TriMesh& m;
  const CrossField& field;
  const ReferenceSurface& ref;
  const AlignmentOptions& o;
  Progress* progress;
  const int threads;
  const SurfaceIndex& index;
  const LocalProjector& local;
  const double max_angle;
  const double well;
  const double diagonal;  // kDiagonalDeviationDeg in radians
  Props P;
  WorkingMeshProps W;
  AlignmentStats stats;
  LocalUpdater updater;
  PhaseClock phase;
  // frames_ahead: the vertices [0, frames_ahead) already have their frames at their current
  // locations (evaluated during the previous iteration's §3.3 updates, update_connectivity).
  int frames_ahead = 0;
  int deleted_since_compaction = 0;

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
  std::vector<Targets> targets;
  std::vector<int> chain_of, chain_fwd;  // per vertex×parity
  std::vector<Vec2d> disp;
  std::vector<Vec3d> newpos, oldpos;
  std::vector<SurfaceLocation> newloc, oldloc;
  std::vector<char> ok_ring, moved, alive;
  // Chains
  std::vector<int> ch_off, ch_v, ch_f;
  std::vector<double> ch_len;  // link lengths (per chain element, link to the next)
  std::vector<ChainInfo> chains;
  std::vector<double> ch_cum;   // cumulative link length from the chain start to each element
  std::vector<int> chain_pos;   // per vertex×parity: element index in ch_v
  std::vector<Vec3d> loc_normal;  // per vertex: M's normal at its new location (fold check)
  std::vector<char> have_normal;
  std::vector<int> ftri;            // fold check: corners of each face (-1: deleted)
  std::vector<signed char> fresult; // fold check: last test of each face
  std::vector<int> revert_stamp, ftested;
};

Aligner::Aligner(TriMesh& mesh, const CrossField& f, const ReferenceSurface& r, const AlignmentOptions& options,
                 Progress* prog)
    : m(mesh),
      field(f),
      ref(r),
      o(options),
      progress(prog),
      threads(resolve_threads(options.threads)),
      index(r.surface()),
      local(r.surface().local_projector()),
      max_angle(options.candidate_max_angle_deg * kPi / 180.0),
      well(options.well_aligned_deg * kPi / 180.0),
      diagonal(kDiagonalDeviationDeg * kPi / 180.0),
      updater(mesh, r, W, P.target, options) {
  stats.vertices_before = static_cast<int>(m.n_vertices());
  init_properties();
  updater.target = P.target;
  updater.threads = threads;
  init_fidelity();
}

// The M' properties (missing ones added: locations by closest point, boundaries as the only
// features), normals from M, the per-vertex target lengths h and the midpoint walk hints.
void Aligner::init_properties() {
  const bool had_loc = m.get_property_handle(P.loc, prop::kSurfaceLocation);
  const bool had_kind = m.get_property_handle(P.kind, prop::kFeatureVertex);
  const bool had_feat = m.get_property_handle(P.feat, prop::kFeatureEdge);
  W = WorkingMeshProps::get_or_add(m);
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
}

// §3.3 updates keep M' near M as in the isotropic stage (isotropic_remesh.h): a collapse or flip
// whose new triangles or edges leave M by more than max(d·diagonal, d_h·mean h) is skipped.
void Aligner::init_fidelity() {
  if (!(o.max_surface_distance_rel_diag > 0)) return;
  double hsum = 0;
  for (auto v : m.vertices()) hsum += m.property(P.target, v);
  const double hmean = m.n_vertices() ? hsum / m.n_vertices() : 0.0;
  updater.fidelity =
      std::max(o.max_surface_distance_rel_diag * ref.diagonal(), o.max_surface_distance_rel_edge * hmean);
}

// ------------------------------------------------------------------------- frames, statistics
void Aligner::evaluate(AlignmentIterationStats& s) const {
  const EdgeTally t = parallel_sum<EdgeTally>(threads, static_cast<int>(dev.size()), [&](int i) {
    EdgeTally r;
    const double d = dev[i];  // -1: deleted edge
    if (d < 0) return r;
    r.total = 1;
    if (d <= diagonal) {  // not a diagonal for the quad extraction
      r.nondiag = 1;
      r.err = d;
    }
    if (d < well) r.aligned = 1;
    return r;
  });
  s.aligned_share = t.nondiag ? double(t.aligned) / t.nondiag : 0.0;
  s.aligned_share_all = t.total ? double(t.aligned) / t.total : 0.0;
  s.mean_error_deg = t.nondiag ? t.err / t.nondiag * 180.0 / kPi : 0.0;
}

// Vertex frames at the current locations (except the frames_ahead already evaluated), and per
// edge its curl data (§4.2) and its deviation from the nearest axis.
void Aligner::compute_frames(EdgeFrames edge_frames) {
  const bool projected = edge_frames == EdgeFrames::kProjectedMidpoint;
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
}

// ------------------------------------------------------------------------------- §4.1/§4.2 rings
// The rings are those of m.valence(): the circulation from the vertex's halfedge, which on a
// complex vertex passes through all its fans (OpenMesh links them by their boundary halfedges;
// test Alignment.BowTieVertexRunsWithBothFansInItsRing). Counted in parallel; the offsets are
// their prefix sums.
void Aligner::count_rings(int nv) {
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
}

// §4.1 exponential map and candidates of vertex i, §4.2 curl-compensated candidate coordinates.
void Aligner::parameterize(int i) {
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
  const RingKind kind = boundary ? RingKind::kBoundary : RingKind::kClosed;
  if (!exponential_map_raw(edges, k, kind, vframe[i], out, &ring_polar[ring_off[i]])) return;
  ok_ring[i] = 1;
  const std::array<int, 4> c = select_candidates_polar(&ring_polar[ring_off[i]], k, max_angle);
  for (int a = 0; a < 4; ++a) {
    if (c[a] < 0) continue;
    cand[4 * i + a] = ring_off[i] + c[a];
    // curl_compensate(edges[c[a]], frame at the edge's midpoint, vframe[i]) from ecurl.
    const int hc = ring_heh[ring_off[i] + c[a]];
    const EdgeCurl& ec = ecurl[hc >> 1];
    const int side = hc & 1;  // 0: i is the edge's vertex a (E = b - a), 1: i is b (E = a - b)
    comp[4 * i + a] = side == 0 ? rotate_compensated(ec.ex, ec.ey, ec.rot[0])
                                : rotate_compensated(-ec.ex, -ec.ey, ec.rot[1]);
  }
}

void Aligner::parameterize_rings(int nv) {
  count_rings(nv);
  ring_param.resize(ring_off[nv]);
  ring_polar.resize(ring_off[nv]);
  ring_heh.resize(ring_off[nv]);
  cand.assign(4 * nv, -1);
  comp.assign(4 * nv, Vec2d(0, 0));
  ok_ring.assign(nv, 0);
  parallel_for(threads, nv, [&](int i) { parameterize(i); });
}

// ------------------------------------------------------------------------------------ §4.4 chains
// An edge is a link when it is well aligned and the candidate of both its end vertices (parallel).
void Aligner::find_links(int nv) {
  auto slot_of = [&](int vi, int heh) {
    for (int a = 0; a < 4; ++a)
      if (cand[4 * vi + a] >= 0 && ring_heh[cand[4 * vi + a]] == heh) return a;
    return -1;
  };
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
}

// Follows the link of (vi, axis); waxis = the axis at w towards vi. (No mesh access.)
void Aligner::follow_link(int vi, int axis, int* w, int* waxis) const {
  const int to = link[4 * vi + axis];
  *w = to >> 2;
  *waxis = to & 3;
}

// The chain through vertex v on axis parity p: walks back to its start (or around a cycle), then
// forward, recording its vertices, link lengths and end pieces.
void Aligner::walk_chain(int v, int p, int nv) {
  // Walk backwards to the start (or detect a cycle).
  int s = v, f = p;
  bool cycle = false;
  for (int guard = 0; guard <= nv; ++guard) {
    const int back = (f + 2) & 3;
    if (!is_link(s, back)) break;
    int w, wa;
    follow_link(s, back, &w, &wa);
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
    follow_link(cur, cf, &w, &wa);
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

void Aligner::build_chains(int nv, double beta, AlignmentIterationStats& S) {
  link.assign(4 * nv, -1);
  // Chain relaxation only changes the relaxation term, whose weight β is 0 while α decreases
  // (§4.3 schedule): its chains are built from the first iteration with β > 0.
  const bool build = o.aggregation || (o.chain_relaxation && beta > 0);
  if (build) find_links(nv);
  chain_of.assign(2 * nv, -1);
  chain_fwd.assign(2 * nv, -1);
  ch_off.assign(1, 0);
  ch_v.clear();
  ch_f.clear();
  ch_len.clear();
  chains.clear();
  // The chain walks follow the links found in the parallel pass (no mesh access), serially.
  if (build) {
    for (int v = 0; v < nv; ++v)
      for (int p = 0; p < 2; ++p) {
        if (chain_of[2 * v + p] >= 0) continue;
        if (!is_link(v, p) && !is_link(v, p + 2)) continue;
        walk_chain(v, p, nv);
      }
  }
  S.chains = static_cast<int>(chains.size());
  S.chain_vertices = static_cast<int>(ch_v.size());
}

// ----------------------------------------------------------------------------------- §4.3 targets
// Targets per vertex (parallel), chain relaxation averages (serial, index order), cumulative link
// lengths along each chain (virtual edges of §4.4).
void Aligner::compute_vertex_targets(int nv) {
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
}

// The across-chain coordinate of vertex i's displacement d for its chain on parity p (§4.4).
void Aligner::chain_move(int i, int p, double alpha, double beta, Vec2d* dp) const {
  Vec2d& d = *dp;
  const int c = chain_of[2 * i + p];
  if (c < 0) return;
  const ChainInfo& info = chains[c];
  const int f = chain_fwd[2 * i + p];
  const Vec2d across = axis_unit(f + 1);
  const int coord = (f + 1) & 1;  // 0: x, 1: y
  const double rbar = info.relax_count ? info.relax_sum / info.relax_count : 0.0;
  if (!o.aggregation) {
    // Chain relaxation only (§4.4, last paragraph): the vertex keeps its own collinearity and
    // snapping across the chain, its relaxation target is replaced by the chain average.
    const Targets& t = targets[i];
    if (!(t.n_x == 2 && t.n_y == 2)) return;  // blend_update used no relaxation
    d[coord] += o.lambda * beta * (rbar - dot2(t.relax, across)) * across[coord];
    return;
  }
  double tgt;
  if (info.cycle) {
    tgt = info.relax_count ? beta * rbar : 0.0;
  } else {
    // Virtual edges towards both chain ends (§4.4).
    const int j = chain_pos[2 * i + p];
    if (j < 0) return;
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
  if (o.chain_max_step_rel_link > 0) {
    const int n_links = ch_off[c + 1] - ch_off[c] - (info.cycle ? 0 : 1);
    const double mean_link = n_links > 0 ? (ch_cum[ch_off[c + 1] - 1] + ch_len[ch_off[c + 1] - 1]) / std::max(1, n_links) : 0.0;
    const double lim = o.chain_max_step_rel_link * std::abs(mean_link);
    step = std::clamp(step, -lim, lim);
  }
  d[coord] = step * sign;
}

// The §4.3 displacement per vertex in its parameterization (parallel).
void Aligner::compute_displacements(int nv, double alpha, double beta) {
  disp.assign(nv, Vec2d(0, 0));
  parallel_for(threads, nv, [&](int i) {
    if (!ok_ring[i]) return;
    VertexHandle v(i);
    if (m.property(P.kind, v) == kFeatureCorner) return;
    Vec2d d = blend_update(targets[i], o.lambda, alpha, beta);
    for (int p = 0; p < 2; ++p) chain_move(i, p, alpha, beta, &d);
    disp[i] = d;
  });
}

// ---------------------------------------------------------------------- mapping and projection
// The displacement d of vertex i mapped to 3D through its piecewise linear 1-ring
// parameterization; false: the vertex stays.
bool Aligner::map_to_3d(int i, const Vec2d& d, Vec3d* target) const {
  VertexHandle v(i);
  const int k = ring_off[i + 1] - ring_off[i];
  const Vec2d* p = &ring_param[ring_off[i]];
  const double* polar = &ring_polar[ring_off[i]];
  const Vec3d pv = oldpos[i];
  auto nb = [&](int j) { return m.point(m.to_vertex_handle(HalfedgeHandle(ring_heh[ring_off[i] + j]))); };
  if (m.property(P.kind, v) == kOnFeatureCurve) {
    // 1D motion along the two feature edges.
    int fa = -1, fb = -1;
    for (int j = 0; j < k; ++j)
      if (m.property(P.feat, m.edge_handle(HalfedgeHandle(ring_heh[ring_off[i] + j])))) (fa < 0 ? fa : fb) = j;
    if (fa < 0 || fb < 0) return false;
    Vec2d u = p[fa] - p[fb];
    const double ul = std::sqrt(dot2(u, u));
    if (ul <= 0) return false;
    u = u / ul;
    const double s = dot2(d, u);
    const int j = s > 0 ? fa : fb;
    const double lj = std::sqrt(dot2(p[j], p[j]));
    if (lj <= 0) return false;
    const double t = std::min(std::abs(s) / lj, 0.45);
    *target = pv + t * (nb(j) - pv);
    return true;
  }
  const bool boundary = m.is_boundary(v);
  const double span = boundary ? kPi : 2 * kPi;
  const double theta = fast_atan2(d[1], d[0]);
  // fmod(x, 2π) is x itself for |x| < 2π: called only outside (same values, no division).
  double rel = theta - polar[0];
  if (!(std::abs(rel) < 2 * kPi)) rel = std::fmod(rel, 2 * kPi);
  if (rel < 0) rel += 2 * kPi;
  if (rel > span) return false;  // into the hole of a boundary vertex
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
  if (boundary && j == k - 1) return false;
  // d = a p_j + b p_j2
  const double det = p[j][0] * p[j2][1] - p[j][1] * p[j2][0];
  if (std::abs(det) < 1e-300) return false;
  double a = (d[0] * p[j2][1] - d[1] * p[j2][0]) / det;
  double b = (p[j][0] * d[1] - p[j][1] * d[0]) / det;
  if (a < 0) a = 0;
  if (b < 0) b = 0;
  if (a + b > 0.5) {
    const double s = 0.5 / (a + b);
    a *= s;
    b *= s;
  }
  *target = pv + a * (nb(j) - pv) + b * (nb(j2) - pv);
  return true;
}

// Moves every vertex to its mapped target projected back onto M (§3.3; parallel).
void Aligner::map_and_project(int nv) {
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
    const Vec3d pv = oldpos[i];
    Vec3d target = pv;
    if (!map_to_3d(i, d, &target)) return;
    ClosestPoint cp;
    if (m.property(P.kind, v) == kOnFeatureCurve) {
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
}

// ----------------------------------------------------------------------------------- fold undo
// M's normal at vertex w's new location; writes only for reverted vertices (serial part).
const Vec3d& Aligner::normal_of(int w) {
  if (!have_normal[w]) {
    loc_normal[w] = index.normal_at(newloc[w]);
    have_normal[w] = 1;
  }
  return loc_normal[w];
}

// -1: no moved corner (nothing to test), 1: agrees, 0: folds.
signed char Aligner::test_fold(int f) {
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
  if (agrees)
    for (int c = 0; c < 3; ++c) {
      const SurfaceLocation& l = newloc[vs[c]];
      if (l.face.is_valid() && OpenMesh::dot(n_new, normal_of(vs[c])) <= o.reference_fold_min_cos * ln)
        agrees = false;
    }
  return agrees ? 1 : 0;
}

// The corners of every face, M's normals at the new locations and every face's first test
// (parallel, on the state before the first undo round).
void Aligner::prepare_fold_tests(int nv) {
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
  parallel_for(threads, nf, [&](int f) {
    if (ftri[3 * f] >= 0) fresult[f] = test_fold(f);
  });
}

// Undoes moves that fold triangles (rounds until none). Serial semantics: in each round the faces
// are tested in index order against the current state, and a failing face reverts its moved
// corners at once, which later faces of the round see. A face's test reads only its three
// corners (position, moved flag, new location and M's normal there), so every test is first
// evaluated in parallel on the state before the first round (prepare_fold_tests), and the
// serial rounds re-test only the faces with a corner reverted since their last test (per-vertex
// revert stamps): the same reverts as testing every face serially.
void Aligner::undo_folds(int nv, AlignmentIterationStats& S) {
  prepare_fold_tests(nv);
  const int nf = static_cast<int>(m.n_faces());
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
        fresult[f] = test_fold(f);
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
}

// ---------------------------------------------------------------------------------- statistics
// Commits the new locations and normals, and sets the mean motion relative to the mean edge
// length; the edge pass also measures the lengths for the §3.3 scans (LocalUpdater::measure_edge).
void Aligner::measure_motion(int nv, AlignmentIterationStats& S) {
  alive.assign(nv, 0);
  const SumCount mt = parallel_sum<SumCount>(threads, nv, [&](int i) {
    SumCount r;
    VertexHandle v(i);
    if (m.status(v).deleted()) return r;
    r.count = 1;
    alive[i] = 1;
    m.property(P.loc, v) = newloc[i];
    // (the normals of prepare_fold_tests; reverted vertices get theirs here)
    if (newloc[i].face.is_valid()) m.set_normal(v, normal_of(i));
    r.sum = (m.point(v) - oldpos[i]).norm();
    return r;
  });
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
}

// -------------------------------------------------------------------------------- §3.3 updates
void Aligner::update_connectivity(int nv, AlignmentIterationStats& S) {
  if (threads > 1) {
    // Splits and collapses are serial, and neither moves an existing vertex (a split adds one, a
    // collapse removes one and leaves the survivor where it is): while the calling thread runs
    // them, the other threads evaluate the next iteration's vertex frames at the current
    // locations (newloc, which measure_motion copied into P.loc), the same values compute_frames
    // would get. They read only newloc, alive and the field.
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
  // Collapsed elements stay in the arrays (marked deleted, skipped by every pass) until
  // they exceed kCompactFraction of the vertices: OpenMesh's garbage_collection costs about as
  // much as a whole pass over the mesh, and late iterations collapse only ~0.1%.
  deleted_since_compaction += S.collapses;
  if (deleted_since_compaction > kCompactFraction * static_cast<double>(m.n_vertices())) {
    m.garbage_collection();
    deleted_since_compaction = 0;
    frames_ahead = 0;  // renumbered
  }
}

// ------------------------------------------------------------------------------------- driver
bool Aligner::iterate(int it) {
  check_interrupt();
  const auto [alpha, beta] = schedule(o, it);
  phase.lap(&stats.phase_seconds.frames);
  compute_frames(EdgeFrames::kFromEndVertices);
  if (it > 0) evaluate(stats.iterations.back());
  AlignmentIterationStats S;
  S.iteration = it;
  S.alpha = alpha;
  S.beta = beta;
  phase.lap(&stats.phase_seconds.frames);
  const int nv = static_cast<int>(m.n_vertices());
  parameterize_rings(nv);
  phase.lap(&stats.phase_seconds.parameterize);
  build_chains(nv, beta, S);
  phase.lap(&stats.phase_seconds.chains);
  compute_vertex_targets(nv);
  compute_displacements(nv, alpha, beta);
  map_and_project(nv);
  phase.lap(&stats.phase_seconds.moves);
  undo_folds(nv, S);
  phase.lap(&stats.phase_seconds.fold_check);
  measure_motion(nv, S);
  phase.lap(&stats.phase_seconds.moves);
  update_connectivity(nv, S);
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
    return true;
  }
  return false;
}

// Compaction, the final figures (frames evaluated on M) and the removal of the internal properties.
void Aligner::finish() {
  if (deleted_since_compaction > 0) {
    m.garbage_collection();
    frames_ahead = 0;
  }
  if (!stats.iterations.empty()) {
    phase.lap(&stats.phase_seconds.frames);
    compute_frames(EdgeFrames::kProjectedMidpoint);
    evaluate(stats.iterations.back());
    phase.lap(&stats.phase_seconds.frames);
  }
  m.remove_property(P.target);
  m.remove_property(P.mid_face);
  stats.vertices_after = static_cast<int>(m.n_vertices());
}

AlignmentStats Aligner::run() {
  phase = PhaseClock{};
  progress_stage(progress, "align", o.iterations);
  for (int it = 0; it < o.iterations; ++it)
    if (iterate(it)) break;
  finish();
  return stats;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
std::vector<double> edge_deviations(const TriMesh& Mp, const CrossField& field, const SurfaceIndex& index,
                                    int threads) {
  using namespace align_detail;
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
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  check_options(o);
  AlignmentStats stats = Aligner(m, field, ref, o, progress).run();
  stats.seconds = seconds_since(t0);
  stats.cpu_seconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
  return stats;
}

}  // namespace qc
