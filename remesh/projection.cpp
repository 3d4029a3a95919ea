#include "remesh/projection.h"

#include "core/geometry.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace qc {

namespace {

inline double box_dist2(const Vec3d& p, const Vec3d& lo, const Vec3d& hi) {
  double d = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (p[k] < lo[k]) d += (lo[k] - p[k]) * (lo[k] - p[k]);
    else if (p[k] > hi[k]) d += (p[k] - hi[k]) * (p[k] - hi[k]);
  }
  return d;
}

/// Location on face f with weights w0 at vertex a and w1 at vertex b (both vertices of f).
SurfaceLocation location_on_face(const TriMesh& m, FaceHandle f, VertexHandle a, double wa, VertexHandle b,
                                 double wb) {
  SurfaceLocation loc;
  loc.face = f;
  loc.bary = Vec3d(0, 0, 0);
  int k = 0;
  for (auto v : m.fv_range(f)) {
    if (v == a) loc.bary[k] += wa;
    if (v == b) loc.bary[k] += wb;
    ++k;
  }
  return loc;
}

constexpr int kLeafSize = 4;

}  // namespace

// ---------------------------------------------------------------------------------------------
// WorkingMeshProps

WorkingMeshProps WorkingMeshProps::get_or_add(TriMesh& mesh) {
  WorkingMeshProps p;
  if (!mesh.get_property_handle(p.location, prop::kSurfaceLocation)) mesh.add_property(p.location, prop::kSurfaceLocation);
  if (!mesh.get_property_handle(p.feature_vertex, prop::kFeatureVertex)) {
    mesh.add_property(p.feature_vertex, prop::kFeatureVertex);
    for (auto v : mesh.vertices()) mesh.property(p.feature_vertex, v) = kNotFeature;
  }
  if (!mesh.get_property_handle(p.feature_edge, prop::kFeatureEdge)) {
    mesh.add_property(p.feature_edge, prop::kFeatureEdge);
    for (auto e : mesh.edges()) mesh.property(p.feature_edge, e) = false;
  }
  return p;
}

WorkingMeshProps WorkingMeshProps::get(const TriMesh& mesh) {
  WorkingMeshProps p;
  if (!mesh.get_property_handle(p.location, prop::kSurfaceLocation) ||
      !mesh.get_property_handle(p.feature_vertex, prop::kFeatureVertex) ||
      !mesh.get_property_handle(p.feature_edge, prop::kFeatureEdge))
    throw std::logic_error("mesh is not a working mesh M' (missing qc:surface_location/feature properties)");
  return p;
}

bool WorkingMeshProps::present(const TriMesh& mesh) {
  WorkingMeshProps p;
  return mesh.get_property_handle(p.location, prop::kSurfaceLocation) &&
         mesh.get_property_handle(p.feature_vertex, prop::kFeatureVertex) &&
         mesh.get_property_handle(p.feature_edge, prop::kFeatureEdge);
}

// ---------------------------------------------------------------------------------------------
// SegmentIndex: median split on the longest axis of the centroid box, leaves of <= 4 segments.

SegmentIndex::SegmentIndex(std::vector<std::array<Vec3d, 2>> segments) : segs_(std::move(segments)) {
  if (segs_.empty()) return;
  prims_.resize(segs_.size());
  for (size_t i = 0; i < segs_.size(); ++i) prims_[i] = static_cast<int>(i);
  nodes_.reserve(2 * segs_.size() / kLeafSize + 2);
  build(0, static_cast<int>(segs_.size()));
}

int SegmentIndex::build(int first, int count) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  const double inf = std::numeric_limits<double>::infinity();
  Vec3d lo(inf, inf, inf), hi(-inf, -inf, -inf), clo = lo, chi = hi;
  for (int i = first; i < first + count; ++i) {
    const auto& s = segs_[prims_[i]];
    lo.minimize(s[0]);
    lo.minimize(s[1]);
    hi.maximize(s[0]);
    hi.maximize(s[1]);
    const Vec3d c = (s[0] + s[1]) * 0.5;
    clo.minimize(c);
    chi.maximize(c);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (count <= kLeafSize) {
    nodes_[id].first = first;
    nodes_[id].count = count;
    return id;
  }
  const Vec3d ext = chi - clo;
  const int axis = (ext[0] >= ext[1] && ext[0] >= ext[2]) ? 0 : (ext[1] >= ext[2] ? 1 : 2);
  const int mid = first + count / 2;
  std::nth_element(prims_.begin() + first, prims_.begin() + mid, prims_.begin() + first + count,
                   [&](int a, int b) {
                     const double ca = segs_[a][0][axis] + segs_[a][1][axis];
                     const double cb = segs_[b][0][axis] + segs_[b][1][axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  const int left = build(first, mid - first);
  const int right = build(mid, first + count - mid);
  nodes_[id].left = left;
  nodes_[id].right = right;
  nodes_[id].count = 0;
  return id;
}

SegmentIndex::Hit SegmentIndex::closest(const Vec3d& p) const {
  Hit best;
  if (segs_.empty()) return best;
  double best2 = std::numeric_limits<double>::infinity();
  // Depth-first branch and bound, nearer child first (tree depth <= log2(n/4) + 1 < 64).
  struct Item {
    int node;
    double d2;
  };
  Item stack[128];
  int sp = 0;
  stack[sp++] = {0, box_dist2(p, nodes_[0].lo, nodes_[0].hi)};
  while (sp > 0) {
    const Item it = stack[--sp];
    if (it.d2 >= best2) continue;
    const Node& n = nodes_[it.node];
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const int s = prims_[i];
        double t;
        const Vec3d q = closest_on_segment(p, segs_[s][0], segs_[s][1], &t);
        const double d2 = (q - p).sqrnorm();
        if (d2 < best2 || (d2 == best2 && s < best.segment)) {
          best2 = d2;
          best.segment = s;
          best.t = t;
          best.point = q;
        }
      }
      continue;
    }
    const int l = n.left, r = n.right;
    const double dl = box_dist2(p, nodes_[l].lo, nodes_[l].hi);
    const double dr = box_dist2(p, nodes_[r].lo, nodes_[r].hi);
    // Push the farther child first so the nearer one is visited first.
    if (dl <= dr) {
      if (dr < best2 && sp < 128) stack[sp++] = {r, dr};
      if (dl < best2 && sp < 128) stack[sp++] = {l, dl};
    } else {
      if (dl < best2 && sp < 128) stack[sp++] = {l, dl};
      if (dr < best2 && sp < 128) stack[sp++] = {r, dr};
    }
  }
  best.distance = std::sqrt(best2);
  return best;
}

// ---------------------------------------------------------------------------------------------
// ReferenceSurface

ReferenceSurface::ReferenceSurface(const TriMesh& input, const ReferenceOptions& options)
    : mesh_(&input), features_(detect_features(input, options.features)) {
  init(options);
}

ReferenceSurface::ReferenceSurface(std::unique_ptr<ReferenceSurface> from, const ReferenceOptions& options)
    : mesh_(from->mesh_), features_(detect_features(*from->mesh_, options.features)), index_(std::move(from->index_)) {
  from.reset();
  init(options);
}

ReferenceSurface::ReferenceSurface(const TriMesh& input, Features features, const ReferenceOptions& options)
    : mesh_(&input), features_(std::move(features)) {
  if (features_.edge.size() != input.n_edges() || features_.vertex.size() != input.n_vertices())
    throw std::invalid_argument("ReferenceSurface: features do not match the mesh");
  init(options);
}

namespace {
/// Mean turning angle (degrees) of the polyline `pts` sampled every `spacing` of arc length (its
/// ends included; spacing <= 0: at its own vertices): the zigzag of a noisy chain persists at the
/// output's scale, the turns of a coarse model's crease (few, far apart) average out. 0 when
/// fewer than three samples.
double mean_turn_deg(const std::vector<Vec3d>& pts, double spacing) {
  std::vector<Vec3d> q;
  if (spacing <= 0) {
    q = pts;
  } else {
    q.push_back(pts.front());
    double carry = 0;  // arc length since the last sample
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
      const Vec3d d = pts[i + 1] - pts[i];
      const double l = d.norm();
      double t = spacing - carry;
      while (t <= l) {
        q.push_back(pts[i] + d * (t / l));
        t += spacing;
      }
      carry = l - (t - spacing);
    }
    if ((q.back() - pts.back()).norm() > 0.25 * spacing) q.push_back(pts.back());
  }
  double sum = 0;
  int n = 0;
  for (size_t k = 1; k + 1 < q.size(); ++k) {
    const Vec3d u = q[k] - q[k - 1], w = q[k + 1] - q[k];
    if (!(u.norm() > 0 && w.norm() > 0)) continue;
    sum += std::acos(std::clamp(OpenMesh::dot(u, w) / (u.norm() * w.norm()), -1.0, 1.0)) * 180.0 / M_PI;
    ++n;
  }
  return n ? sum / n : 0.0;
}

/// Feature edges at each vertex of m (deleted edges left out).
std::vector<int> feature_edge_counts(const TriMesh& m, const Features& F) {
  std::vector<int> count(m.n_vertices(), 0);
  for (auto e : m.edges())
    if (!m.status(e).deleted() && F.is_feature(e)) {
      auto h = m.halfedge_handle(e, 0);
      ++count[m.from_vertex_handle(h).idx()];
      ++count[m.to_vertex_handle(h).idx()];
    }
  return count;
}

/// Cosine of the dihedral turn across the interior edge e of S's mesh: its two faces' normals.
double normal_cos_across(const SurfaceIndex& S, EdgeHandle e) {
  const TriMesh& m = S.mesh();
  return OpenMesh::dot(S.face_normal(m.face_handle(m.halfedge_handle(e, 0))),
                       S.face_normal(m.face_handle(m.halfedge_handle(e, 1))));
}
}  // namespace

void ReferenceSurface::drop_short_curves(double min_length, double max_turn_deg, double turn_spacing) {
  const TriMesh& m = *mesh_;
  const std::vector<int> count = feature_edge_counts(m, features_);
  std::vector<char> visited(m.n_edges(), 0);
  std::vector<EdgeHandle> chain;
  for (auto e0 : m.edges()) {
    if (m.status(e0).deleted() || !features_.is_feature(e0) || visited[e0.idx()]) continue;
    chain.clear();
    chain.push_back(e0);
    visited[e0.idx()] = 1;
    // Walk from both ends through curve vertices (exactly two feature edges); the vertices of
    // each walk in walk order, for the chain's polyline.
    std::vector<VertexHandle> walk[2];
    for (int dir = 0; dir < 2; ++dir) {
      HalfedgeHandle h = m.halfedge_handle(e0, dir);
      walk[dir].push_back(m.to_vertex_handle(h));
      while (true) {
        const VertexHandle v = m.to_vertex_handle(h);
        if (count[v.idx()] != 2) break;
        HalfedgeHandle next;
        for (auto g : m.voh_range(v)) {
          const EdgeHandle ge = m.edge_handle(g);
          if (ge != m.edge_handle(h) && features_.is_feature(ge)) next = g;
        }
        if (!next.is_valid() || visited[m.edge_handle(next).idx()]) break;  // closed loop done
        visited[m.edge_handle(next).idx()] = 1;
        chain.push_back(m.edge_handle(next));
        walk[dir].push_back(m.to_vertex_handle(next));
        h = next;
      }
    }
    double length = 0;
    bool boundary = false;
    for (auto e : chain) {
      length += m.calc_edge_length(e);
      boundary = boundary || m.is_boundary(e);
    }
    if (boundary) continue;
    bool zigzag = false;
    if (max_turn_deg > 0 && length >= min_length) {
      std::vector<Vec3d> pts;  // walk 1 reversed (it starts at e0's other end), then walk 0
      for (auto it = walk[1].rbegin(); it != walk[1].rend(); ++it) pts.push_back(m.point(*it));
      for (auto v : walk[0]) pts.push_back(m.point(v));
      zigzag = mean_turn_deg(pts, turn_spacing) > max_turn_deg;
    }
    if (length >= min_length && !zigzag) continue;
    for (auto e : chain) features_.edge[e.idx()] = 0;
  }
  recount_feature_vertices();
}

namespace {
/// The connected sets of M's live feature edges (joined at any vertex, junctions included): per
/// vertex its set's root (the smallest vertex index of the set; -1 off the features), and per root
/// the set's total length, whether it holds a boundary edge, and its ends and junctions
/// (vertices with one or three and more feature edges).
struct FeatureNetworks {
  std::vector<int> root;
  std::vector<double> length;
  std::vector<char> boundary;
  std::vector<int> ends;
  int total_ends = 0;
};

FeatureNetworks feature_networks(const TriMesh& m, const Features& features) {
  const std::size_t n = m.n_vertices();
  std::vector<int> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  auto is_live_feature = [&](EdgeHandle e) { return !m.status(e).deleted() && features.is_feature(e); };
  std::vector<int> degree(n, 0);
  for (auto e : m.edges()) {
    if (!is_live_feature(e)) continue;
    const auto h = m.halfedge_handle(e, 0);
    const int u = m.from_vertex_handle(h).idx(), w = m.to_vertex_handle(h).idx();
    ++degree[u], ++degree[w];
    const int a = find(u), b = find(w);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  FeatureNetworks net;
  net.root.assign(n, -1);
  net.length.assign(n, 0.0);
  net.boundary.assign(n, 0);
  net.ends.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v)
    if (degree[v] > 0) net.root[v] = find(static_cast<int>(v));
  for (auto e : m.edges()) {
    if (!is_live_feature(e)) continue;
    const int r = net.root[m.from_vertex_handle(m.halfedge_handle(e, 0)).idx()];
    net.length[r] += m.calc_edge_length(e);
    net.boundary[r] = net.boundary[r] || m.is_boundary(e);
  }
  for (std::size_t v = 0; v < n; ++v)
    if (degree[v] > 0 && degree[v] != 2) ++net.ends[net.root[v]], ++net.total_ends;
  return net;
}
}  // namespace

// Drops the features of the networks `drop` marks (per root), then recounts the vertices.
void ReferenceSurface::drop_networks(const std::vector<int>& root, const std::vector<char>& drop) {
  const TriMesh& m = *mesh_;
  for (auto e : m.edges()) {
    if (m.status(e).deleted() || !features_.is_feature(e)) continue;
    const int r = root[m.from_vertex_handle(m.halfedge_handle(e, 0)).idx()];
    if (drop[r]) features_.edge[e.idx()] = 0;
  }
  recount_feature_vertices();
}

void ReferenceSurface::drop_small_networks(double min_length) {
  const FeatureNetworks net = feature_networks(*mesh_, features_);
  std::vector<char> drop(net.root.size(), 0);
  for (std::size_t r = 0; r < net.root.size(); ++r)
    drop[r] = net.root[r] == static_cast<int>(r) && !net.boundary[r] && net.length[r] < min_length;
  drop_networks(net.root, drop);
}

void ReferenceSurface::drop_short_networks_over_budget(double max_length, int max_ends) {
  const FeatureNetworks net = feature_networks(*mesh_, features_);
  if (net.total_ends <= max_ends) return;
  // Candidates shortest first (then by root index: deterministic).
  std::vector<std::pair<double, int>> order;
  for (std::size_t r = 0; r < net.root.size(); ++r)
    if (net.root[r] == static_cast<int>(r) && !net.boundary[r] && net.length[r] < max_length)
      order.emplace_back(net.length[r], static_cast<int>(r));
  std::sort(order.begin(), order.end());
  std::vector<char> drop(net.root.size(), 0);
  int total = net.total_ends;
  for (const auto& [len, r] : order) {
    if (total <= max_ends) break;
    drop[r] = 1;
    total -= net.ends[r];
  }
  drop_networks(net.root, drop);
}

namespace {

/// A machined part (ReferenceOptions::part_spacing_length): creases on at least this share of a
/// cage's edges, at least half of their length sharper than 60°.
constexpr double kPartCreaseShare = 0.03;
constexpr double kPartSharpCos = 0.5;
/// Its crease and corner spacings, in cage edges.
constexpr double kPartSpacingRelEdge = 0.5;

/// The chains of feature edges through curve vertices (exactly two feature edges): curve id per
/// edge index (-1 off the features), and per curve its length, length-weighted mean dihedral
/// (degrees) and whether it holds a boundary edge.
struct CurveLabels {
  std::vector<int> of_edge;
  std::vector<double> length, dihedral;
  std::vector<char> boundary;
};

CurveLabels label_curves(const SurfaceIndex& S, const Features& F) {
  const TriMesh& m = S.mesh();
  CurveLabels C;
  auto live = [&](EdgeHandle e) { return !m.status(e).deleted() && F.is_feature(e); };
  const std::vector<int> count = feature_edge_counts(m, F);
  C.of_edge.assign(m.n_edges(), -1);
  std::vector<EdgeHandle> stack;
  for (auto e0 : m.edges()) {
    if (!live(e0) || C.of_edge[e0.idx()] >= 0) continue;
    const int id = static_cast<int>(C.length.size());
    C.length.push_back(0), C.dihedral.push_back(0), C.boundary.push_back(0);
    C.of_edge[e0.idx()] = id;
    stack.assign(1, e0);
    while (!stack.empty()) {
      const EdgeHandle e = stack.back();
      stack.pop_back();
      const double l = m.calc_edge_length(e);
      C.length[id] += l;
      if (m.is_boundary(e)) {
        C.boundary[id] = 1;
      } else {
        C.dihedral[id] += l * std::acos(std::clamp(normal_cos_across(S, e), -1.0, 1.0)) * 180.0 / M_PI;
      }
      for (int k = 0; k < 2; ++k) {
        const VertexHandle v = k ? m.to_vertex_handle(m.halfedge_handle(e, 0)) : m.from_vertex_handle(m.halfedge_handle(e, 0));
        if (count[v.idx()] != 2) continue;
        for (auto g : m.ve_range(v))
          if (live(g) && C.of_edge[g.idx()] < 0) C.of_edge[g.idx()] = id, stack.push_back(g);
      }
    }
  }
  for (size_t c = 0; c < C.length.size(); ++c)
    if (C.length[c] > 0) C.dihedral[c] /= C.length[c];
  return C;
}

/// Spatial hash of segments in cells of side `cell`: each segment is listed in the cells of its
/// points every half cell, so a point within 0.8 cell of a segment finds it among the 27 cells
/// around its own (a listed point of the segment lies within sqrt(0.8² + 0.5²) < 1 cell of it).
class SegmentGrid {
 public:
  explicit SegmentGrid(double cell) : cell_(cell) {}
  void add(int id, const Vec3d& a, const Vec3d& b) {
    // (A segment longer than kMaxCells cells is listed at kMaxCells points: it may be missed
    // between them, which only keeps a crease.)
    constexpr double kMaxCells = 1e5;
    const int n = 1 + static_cast<int>(std::ceil(std::min(kMaxCells, 2.0 * (b - a).norm() / cell_)));
    for (int k = 0; k <= n; ++k) {
      std::vector<int>& list = cells_[key(a + (b - a) * (static_cast<double>(k) / n))];
      if (list.empty() || list.back() != id) list.push_back(id);
    }
  }
  /// Calls visit(id) for the segments listed within one cell of p (a segment may come twice).
  template <class F>
  void near(const Vec3d& p, F&& visit) const {
    const auto c = coords(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(pack(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it != cells_.end())
            for (int id : it->second) visit(id);
        }
  }

 private:
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
  std::array<std::int64_t, 3> coords(const Vec3d& p) const {
    return {static_cast<std::int64_t>(std::floor(p[0] / cell_)), static_cast<std::int64_t>(std::floor(p[1] / cell_)),
            static_cast<std::int64_t>(std::floor(p[2] / cell_))};
  }
  static std::int64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    return ((x & 0x1FFFFF) << 42) | ((y & 0x1FFFFF) << 21) | (z & 0x1FFFFF);
  }
  std::int64_t key(const Vec3d& p) const {
    const auto c = coords(p);
    return pack(c[0], c[1], c[2]);
  }
};

}  // namespace

void ReferenceSurface::thin_close_creases(double spacing, double min_curve_length) {
  const TriMesh& m = *mesh_;
  // A spacing below 1e-9 of the extent (a degenerate target) finds nothing and would overflow
  // the grid's cell coordinates.
  if (!(spacing > 1e-9 * diagonal_) || !std::isfinite(spacing)) return;
  const CurveLabels C = label_curves(*index_, features_);
  // (boundary, mean dihedral, length, -id): the stronger of two close curves stays.
  auto stronger = [&](int a, int b) {
    if (C.boundary[a] != C.boundary[b]) return C.boundary[a] > C.boundary[b];
    if (C.dihedral[a] != C.dihedral[b]) return C.dihedral[a] > C.dihedral[b];
    if (C.length[a] != C.length[b]) return C.length[a] > C.length[b];
    return a < b;
  };
  struct Seg {
    EdgeHandle e;
    Vec3d a, b, dir, normal;
    int curve;
  };
  std::vector<Seg> segs;
  SegmentGrid grid(1.25 * spacing);
  for (auto e : m.edges()) {
    const int c = C.of_edge[e.idx()];
    if (c < 0) continue;
    const auto h = m.halfedge_handle(e, 0);
    Seg s{e, m.point(m.from_vertex_handle(h)), m.point(m.to_vertex_handle(h)), {}, {0, 0, 0}, c};
    const double l = (s.b - s.a).norm();
    if (!(l > 0)) continue;
    s.dir = (s.b - s.a) / l;
    for (int k = 0; k < 2; ++k)
      if (m.face_handle(m.halfedge_handle(e, k)).is_valid()) s.normal += index_->face_normal(m.face_handle(m.halfedge_handle(e, k)));
    if (s.normal.norm() > 0) s.normal.normalize();
    grid.add(static_cast<int>(segs.size()), s.a, s.b);
    segs.push_back(s);
  }
  constexpr double kParallelCos = 0.866;  // 30°
  constexpr double kSameSideCos = -0.3;   // edge normals less than ~107° apart
  std::vector<EdgeHandle> drop;
  std::vector<double> dominated_length(C.length.size(), 0.0);
  for (const Seg& s : segs) {
    if (C.boundary[s.curve]) continue;
    const int n = 1 + static_cast<int>(std::floor(std::min(1e5, 2.0 * (s.b - s.a).norm() / spacing)));
    int dominated = 0;
    for (int k = 0; k < n; ++k) {
      const Vec3d p = s.a + (s.b - s.a) * ((k + 0.5) / n);
      bool hit = false;
      grid.near(p, [&](int j) {
        const Seg& t = segs[j];
        if (hit || t.curve == s.curve || !stronger(t.curve, s.curve)) return;
        if (std::abs(OpenMesh::dot(s.dir, t.dir)) < kParallelCos || OpenMesh::dot(s.normal, t.normal) < kSameSideCos) return;
        // Beside t, not beyond its ends (a curve continuing this one through a junction is not close).
        const Vec3d d = t.b - t.a;
        const double u = OpenMesh::dot(p - t.a, d) / d.sqrnorm();
        if (u < 0 || u > 1) return;
        hit = (p - (t.a + d * u)).norm() < spacing;
      });
      dominated += hit ? 1 : 0;
    }
    if (2 * dominated > n) drop.push_back(s.e), dominated_length[s.curve] += (s.b - s.a).norm();
  }
  // A crease beside a stronger one for less than a curve's worth (max(2 spacings, the shortest
  // kept curve)) stays: where two curves only touch (a junction, a passing bend) both are real.
  const double min_run = std::max(2.0 * spacing, min_curve_length);
  drop.erase(std::remove_if(drop.begin(), drop.end(),
                            [&](EdgeHandle e) { return dominated_length[C.of_edge[e.idx()]] < min_run; }),
             drop.end());
  for (EdgeHandle e : drop) features_.edge[e.idx()] = 0;
  num_thinned_ = static_cast<int>(drop.size());
  drop_short_curves(min_curve_length, 0.0, 0.0);
}

void ReferenceSurface::recount_feature_vertices() {
  const TriMesh& m = *mesh_;
  std::vector<int> count(m.n_vertices(), 0);
  // Recount and reclassify the vertices (features.h rule: 2 feature edges = curve, else corner).
  features_.num_feature_edges = 0;
  features_.num_corners = 0;
  for (auto e : m.edges())
    if (!m.status(e).deleted() && features_.is_feature(e)) {
      ++features_.num_feature_edges;
      auto h = m.halfedge_handle(e, 0);
      ++count[m.from_vertex_handle(h).idx()];
      ++count[m.to_vertex_handle(h).idx()];
    }
  for (auto v : m.vertices()) {
    const int c = count[v.idx()];
    features_.vertex[v.idx()] = c == 0 ? kNotFeature : (c == 2 ? kOnFeatureCurve : kFeatureCorner);
    if (c != 0 && c != 2) ++features_.num_corners;
  }
}

namespace {

/// M's vertex normals (SurfaceIndex::vertex_normal) averaged with their 1-ring neighbours' in
/// Jacobi sweeps, floor((radius / mean edge)²) of them (at most 100): a diffusion whose spread is
/// about `radius`. Unit length; a vertex whose sum vanishes keeps its own normal. Empty when M's
/// edges are longer than `radius` (no sweep: its triangles already are at that scale).
std::vector<Vec3d> smoothed_vertex_normals(const SurfaceIndex& index, double radius) {
  const TriMesh& m = index.mesh();
  const double mean_edge = mean_edge_length(m);
  if (!(mean_edge > 0)) return {};
  const double ratio = radius / mean_edge;
  const int sweeps = static_cast<int>(std::min(100.0, std::floor(ratio * ratio)));
  if (sweeps < 1) return {};
  std::vector<Vec3d> n(m.n_vertices());
  for (auto v : m.vertices()) n[v.idx()] = index.vertex_normal(v);
  std::vector<Vec3d> next(n.size());
  for (int s = 0; s < sweeps; ++s) {
    for (auto v : m.vertices()) {
      Vec3d a = n[v.idx()];
      for (auto w : m.vv_range(v)) a += n[w.idx()];
      const double l = a.norm();
      next[v.idx()] = l > 0 ? a / l : n[v.idx()];
    }
    n.swap(next);
  }
  return n;
}

}  // namespace

void ReferenceSurface::keep_sharpest_turns(std::vector<int>& turns, const std::vector<double>& turn_cos,
                                           double spacing) const {
  const TriMesh& m = *mesh_;
  auto sharper = [&](int u, int w) { return turn_cos[u] < turn_cos[w] || (turn_cos[u] == turn_cos[w] && u < w); };
  std::vector<int> kept;
  for (int vi : turns) {
    // Walk both ways along the curve up to `spacing` (to its end, a junction, or once around).
    bool keep = true;
    for (auto h0 : m.voh_range(VertexHandle(vi))) {
      if (!keep) break;
      if (!features_.is_feature(m.edge_handle(h0))) continue;
      VertexHandle prev(vi), cur = m.to_vertex_handle(h0);
      double travelled = (m.point(cur) - m.point(prev)).norm();
      for (int guard = 0; travelled <= spacing && guard < 100000 && cur.idx() != vi; ++guard) {
        if (features_.vertex[cur.idx()] != kOnFeatureCurve) break;
        if (turn_cos[cur.idx()] < 2.0 && sharper(cur.idx(), vi)) {
          keep = false;
          break;
        }
        VertexHandle step;
        for (auto h : m.voh_range(cur))
          if (features_.is_feature(m.edge_handle(h)) && m.to_vertex_handle(h) != prev) step = m.to_vertex_handle(h);
        if (!step.is_valid()) break;
        travelled += (m.point(step) - m.point(cur)).norm();
        prev = cur, cur = step;
      }
    }
    if (keep) kept.push_back(vi);
  }
  turns.swap(kept);
}

bool ReferenceSurface::is_part(double h) const {
  const TriMesh& m = *mesh_;
  double crease = 0, sharp = 0;
  for (auto e : m.edges()) {
    if (m.status(e).deleted() || !features_.is_feature(e) || m.is_boundary(e)) continue;
    const double l = m.calc_edge_length(e);
    crease += l;
    if (normal_cos_across(*index_, e) < kPartSharpCos) sharp += l;
  }
  // A quad cage of edge h has about A / h² faces and 2 A / h² edges: the creases take
  // (crease / h) / (2 A / h²) of them.
  return area_ > 0 && crease * h / (2 * area_) >= kPartCreaseShare && sharp >= 0.5 * crease;
}

void ReferenceSurface::init(const ReferenceOptions& options_in) {
  const TriMesh& m = *mesh_;
  ReferenceOptions options = options_in;
  // M's index (unless handed over), extent and area first: the feature rules below read them.
  if (!index_) index_ = std::make_unique<SurfaceIndex>(m);
  const double inf = std::numeric_limits<double>::infinity();
  Vec3d lo(inf, inf, inf), hi(-inf, -inf, -inf);
  for (auto v : m.vertices()) {
    if (m.status(v).deleted()) continue;
    lo.minimize(m.point(v));
    hi.maximize(m.point(v));
  }
  diagonal_ = m.n_vertices() ? (hi - lo).norm() : 0.0;
  area_ = 0.0;
  for (auto f : m.faces()) {
    if (m.status(f).deleted()) continue;
    const auto& t = index_->triangle(f);
    area_ += 0.5 * OpenMesh::cross(t[1] - t[0], t[2] - t[0]).norm();
  }
  if (options.min_curve_length > 0 || options.max_curve_turn_deg > 0)
    drop_short_curves(options.min_curve_length, options.max_curve_turn_deg, options.curve_turn_spacing_length);
  if (options.min_network_length > 0) drop_small_networks(options.min_network_length);
  if (options.short_network_length > 0 && options.max_network_ends > 0)
    drop_short_networks_over_budget(options.short_network_length, options.max_network_ends);
  if (options.part_edge_length > 0 && (options.crease_spacing_if_part || options.corner_spacing_if_part)) {
    reads_as_part_ = is_part(options.part_edge_length);
    const double spacing = kPartSpacingRelEdge * options.part_edge_length;
    if (reads_as_part_ && options.crease_spacing_if_part && !(options.min_crease_spacing_length > 0))
      options.min_crease_spacing_length = spacing;
    if (reads_as_part_ && options.corner_spacing_if_part && !(options.min_corner_spacing_length > 0))
      options.min_corner_spacing_length = spacing;
  }
  if (options.min_crease_spacing_length > 0)
    thin_close_creases(options.min_crease_spacing_length, options.min_curve_length);
  // Sharp turns of a feature curve are corners (they must not be cut by sliding vertices). With
  // corner_scale_length > 0 the turn must also show at that scale (the directions to the curve
  // points corner_scale_length away on both sides): zigzags of a noisy curve turn sharply at every vertex but
  // not at the scale of the output mesh.
  const double cos_turn = std::cos(options.curve_corner_angle_deg * M_PI / 180.0);
  auto curve_neighbours = [&](VertexHandle v, VertexHandle out[2]) {
    int k = 0;
    for (auto h : m.voh_range(v)) {
      if (!features_.is_feature(m.edge_handle(h))) continue;
      if (k < 2) out[k] = m.to_vertex_handle(h);
      ++k;
    }
    return k;
  };
  // The point at arc length `r` from v along the curve through `next`; nullopt when the curve ends
  // (at a corner or junction) before: a turn that close to a corner need not pin another vertex.
  auto point_along = [&](VertexHandle v, VertexHandle next, double r) -> std::optional<Vec3d> {
    VertexHandle prev = v, cur = next;
    double travelled = (m.point(cur) - m.point(prev)).norm();
    for (int guard = 0; travelled < r && guard < 100000; ++guard) {
      if (features_.vertex[cur.idx()] != kOnFeatureCurve || cur == v) break;
      VertexHandle nb[2];
      if (curve_neighbours(cur, nb) != 2) break;
      const VertexHandle step = nb[0] == prev ? nb[1] : nb[0];
      travelled += (m.point(step) - m.point(cur)).norm();
      prev = cur;
      cur = step;
    }
    if (travelled < r) return std::nullopt;
    return m.point(cur);
  };
  auto turns_more = [&](const Vec3d& a, const Vec3d& b) {  // a: incoming, b: outgoing direction
    const double la = a.norm(), lb = b.norm();
    return la > 0 && lb > 0 && OpenMesh::dot(a, b) / (la * lb) < cos_turn;
  };
  std::vector<int> new_corners;
  std::vector<double> turn_cos(m.n_vertices(), 2.0);  // cosine of a candidate's turn (smaller: sharper; 2 = none)
  for (auto v : m.vertices()) {
    if (m.status(v).deleted() || features_.vertex[v.idx()] != kOnFeatureCurve) continue;
    VertexHandle nb[2];
    if (curve_neighbours(v, nb) != 2) continue;
    const Vec3d p = m.point(v);
    if (!turns_more(p - m.point(nb[0]), m.point(nb[1]) - p)) continue;
    Vec3d a = m.point(nb[0]), b = m.point(nb[1]);
    if (options.corner_scale_length > 0) {
      const auto sa = point_along(v, nb[0], options.corner_scale_length),
                 sb = point_along(v, nb[1], options.corner_scale_length);
      if (!sa || !sb || !turns_more(p - *sa, *sb - p)) continue;
      a = *sa, b = *sb;
    }
    turn_cos[v.idx()] = OpenMesh::dot((p - a).normalized(), (b - p).normalized());
    new_corners.push_back(v.idx());
  }
  if (options.min_corner_spacing_length > 0) keep_sharpest_turns(new_corners, turn_cos, options.min_corner_spacing_length);
  for (int i : new_corners) {
    features_.vertex[i] = kFeatureCorner;
    ++features_.num_corners;
  }
  if (options.orientation_smoothing_length > 0)
    index_->set_orientation_normals(smoothed_vertex_normals(*index_, options.orientation_smoothing_length),
                                    options.orientation_min_cosine);
  std::vector<std::array<Vec3d, 2>> segs;
  for (auto e : m.edges()) {
    if (m.status(e).deleted() || !features_.is_feature(e)) continue;
    auto h = m.halfedge_handle(e, 0);
    segs.push_back({m.point(m.from_vertex_handle(h)), m.point(m.to_vertex_handle(h))});
    segment_edge_.push_back(e);
  }
  segments_ = SegmentIndex(std::move(segs));
}

ClosestPoint ReferenceSurface::closest_on_surface(const Vec3d& p) const { return index_->closest(p); }

ClosestPoint ReferenceSurface::closest_on_surface(const Vec3d& p, double upper_bound) const {
  if (std::isfinite(upper_bound)) {
    ClosestPoint c = index_->closest_within(p, upper_bound * (1.0 + 1e-9) + 1e-300);
    if (std::isfinite(c.distance)) return c;
  }
  return index_->closest(p);
}

ClosestPoint ReferenceSurface::closest_on_features(const Vec3d& p) const {
  if (segments_.empty()) return closest_on_surface(p);
  const SegmentIndex::Hit hit = segments_.closest(p);
  const TriMesh& m = *mesh_;
  const EdgeHandle e = segment_edge_[hit.segment];
  HalfedgeHandle h = m.halfedge_handle(e, 0);
  const VertexHandle a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
  FaceHandle f = m.face_handle(h);
  if (!f.is_valid()) f = m.face_handle(m.opposite_halfedge_handle(h));
  ClosestPoint c;
  c.location = location_on_face(m, f, a, 1.0 - hit.t, b, hit.t);
  c.point = hit.point;
  c.distance = hit.distance;
  return c;
}

SurfaceLocation ReferenceSurface::vertex_location(VertexHandle v) const {
  const TriMesh& m = *mesh_;
  for (auto h : m.voh_range(v)) {
    FaceHandle f = m.face_handle(h);
    if (f.is_valid() && !m.status(f).deleted()) return location_on_face(m, f, v, 1.0, v, 0.0);
  }
  SurfaceLocation none;  // isolated vertex: no location (invalid face)
  return none;
}

// ---------------------------------------------------------------------------------------------

TriMesh make_working_mesh(const ReferenceSurface& ref) {
  const TriMesh& m = ref.mesh();
  bool deleted = false;
  for (auto v : m.all_vertices()) deleted = deleted || m.status(v).deleted();
  for (auto e : m.all_edges()) deleted = deleted || m.status(e).deleted();
  for (auto f : m.all_faces()) deleted = deleted || m.status(f).deleted();
  if (!deleted) {
    // M' takes M's connectivity arrays as they are (handles of M' = handles of M; OpenMesh's
    // add_face, which the general path below calls per face, is most of the copy's cost).
    TriMesh out;
    out.assign_connectivity(m);
    const WorkingMeshProps P = WorkingMeshProps::get_or_add(out);
    const Features& F = ref.features();
    for (auto v : m.vertices()) {
      out.set_point(v, m.point(v));
      const SurfaceLocation loc = ref.vertex_location(v);
      out.property(P.location, v) = loc;
      out.property(P.feature_vertex, v) = F.vertex[v.idx()];
      out.set_normal(v, loc.face.is_valid() ? ref.normal_at(loc) : Vec3d(0, 0, 0));
    }
    for (auto e : m.edges()) out.property(P.feature_edge, e) = F.is_feature(e);
    return out;
  }
  TriMesh out;
  const WorkingMeshProps P = WorkingMeshProps::get_or_add(out);
  std::vector<VertexHandle> map(m.n_vertices());
  for (auto v : m.vertices()) {
    if (m.status(v).deleted()) continue;
    map[v.idx()] = out.add_vertex(m.point(v));
  }
  for (auto f : m.faces()) {
    if (m.status(f).deleted()) continue;
    std::array<VertexHandle, 3> vs;
    int k = 0;
    for (auto v : m.fv_range(f)) vs[k++] = map[v.idx()];
    out.add_face(vs[0], vs[1], vs[2]);
  }
  const Features& F = ref.features();
  for (auto v : m.vertices()) {
    if (m.status(v).deleted()) continue;
    const VertexHandle w = map[v.idx()];
    SurfaceLocation loc = ref.vertex_location(v);
    out.property(P.location, w) = loc;
    out.property(P.feature_vertex, w) = F.vertex[v.idx()];
    out.set_normal(w, loc.face.is_valid() ? ref.normal_at(loc) : Vec3d(0, 0, 0));
  }
  for (auto e : m.edges()) {
    if (m.status(e).deleted()) continue;
    auto h = m.halfedge_handle(e, 0);
    const VertexHandle a = map[m.from_vertex_handle(h).idx()], b = map[m.to_vertex_handle(h).idx()];
    const HalfedgeHandle hh = out.find_halfedge(a, b);
    if (hh.is_valid()) out.property(P.feature_edge, out.edge_handle(hh)) = F.is_feature(e);
  }
  return out;
}

ClosestPoint project_point(const ReferenceSurface& ref, const Vec3d& p, FeatureVertexKind kind,
                           const ProjectionOptions& options) {
  if (kind != kNotFeature && options.slide_on_features) return ref.closest_on_features(p);
  return ref.closest_on_surface(p);
}

double project_vertex(TriMesh& mp, const WorkingMeshProps& P, VertexHandle v, const ReferenceSurface& ref,
                      const ProjectionOptions& options) {
  const FeatureVertexKind kind = P.kind(mp, v);
  SurfaceLocation& loc = mp.property(P.location, v);
  if (kind == kFeatureCorner && loc.face.is_valid()) {
    // Corners stay at their input corner: restore the position if something moved it.
    const Vec3d q = ref.point_at(loc);
    const double d = (q - mp.point(v)).norm();
    mp.set_point(v, q);
    mp.set_normal(v, ref.normal_at(loc));
    return d;
  }
  const Vec3d p = mp.point(v);
  ClosestPoint c;
  if (kind != kNotFeature && options.slide_on_features) {
    c = ref.closest_on_features(p);
  } else {
    // The previous location's face bounds the distance to the closest point (pruned query; the
    // answer is the exact closest point either way).
    c = ref.closest_on_surface_from(p, loc.face);
  }
  if (!c.location.face.is_valid()) return 0.0;
  loc = c.location;
  mp.set_point(v, c.point);
  mp.set_normal(v, ref.normal_at(loc));
  return c.distance;
}

ProjectionStats project_to_surface(TriMesh& mp, const ReferenceSurface& ref, const ProjectionOptions& options) {
  const WorkingMeshProps P = WorkingMeshProps::get_or_add(mp);
  ProjectionStats s;
  double sum = 0.0;
  for (auto v : mp.vertices()) {
    if (mp.status(v).deleted()) continue;
    ++s.vertices;
    const FeatureVertexKind kind = P.kind(mp, v);
    if (kind == kFeatureCorner && mp.property(P.location, v).face.is_valid()) ++s.fixed;
    else if (kind != kNotFeature && options.slide_on_features) ++s.on_features;
    else ++s.on_surface;
    const double d = project_vertex(mp, P, v, ref, options);
    sum += d;
    s.max_distance = std::max(s.max_distance, d);
  }
  s.mean_distance = s.vertices ? sum / s.vertices : 0.0;
  return s;
}

}  // namespace qc
