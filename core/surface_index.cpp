#include "core/surface_index.h"

#include "core/geometry.h"
#include "core/local_projector.h"

#include <algorithm>
#include <limits>
#include <cmath>

namespace qc {

namespace {

inline double sq(double x) { return x * x; }

inline double box_dist2(const Vec3d& p, const float* lo, const float* hi) {
  double d = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double l = lo[k], h = hi[k];
    if (p[k] < l) d += sq(l - p[k]);
    else if (p[k] > h) d += sq(p[k] - h);
  }
  return d;
}

inline float round_down(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
inline float round_up(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

inline double half_area(const Vec3d& lo, const Vec3d& hi) {
  const Vec3d e = hi - lo;
  if (e[0] < 0 || e[1] < 0 || e[2] < 0) return 0.0;
  return e[0] * e[1] + e[1] * e[2] + e[2] * e[0];
}

struct Box {
  Vec3d lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           std::numeric_limits<double>::infinity()};
  Vec3d hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity()};
  void grow(const Vec3d& p) {
    lo.minimize(p);
    hi.maximize(p);
  }
  void grow(const Box& b) {
    lo.minimize(b.lo);
    hi.maximize(b.hi);
  }
};

inline double corner_angle(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  // angle at a between (b-a) and (c-a); atan2 form is accurate for small and large angles
  const Vec3d u = b - a, v = c - a;
  const double s = OpenMesh::cross(u, v).norm();
  const double co = OpenMesh::dot(u, v);
  if (s == 0.0 && co == 0.0) return 0.0;
  return std::atan2(s, co);
}

constexpr int kBins = 16;     // SAH bins per axis
constexpr int kLeafSize = 4;  // a node with at most this many triangles is a leaf

/// Vertex normals: sum of unit face normals weighted by corner angle or triangle area, normalised.
void accumulate_vertex_normals(const std::vector<int>& prims, const std::vector<std::array<Vec3d, 3>>& tris,
                               const std::vector<std::array<int, 3>>& fverts, VertexNormalWeighting weighting,
                               std::vector<Vec3d>& vnormals) {
  for (int fi : prims) {
    const auto& t = tris[fi];
    const Vec3d cr = OpenMesh::cross(t[1] - t[0], t[2] - t[0]);
    const double len = cr.norm();
    if (!(len > 0.0)) continue;
    const Vec3d n = cr / len;
    for (int k = 0; k < 3; ++k) {
      double wgt = weighting == VertexNormalWeighting::Area
                       ? 0.5 * len
                       : corner_angle(t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
      vnormals[fverts[fi][k]] += n * wgt;
    }
  }
  for (auto& n : vnormals) {
    const double l = n.norm();
    n = l > 0.0 ? n / l : Vec3d(0, 0, 0);
  }
}

/// Binned SAH split of prims[first, first + count) (all three axes binned in one pass; the split
/// of least cost wins, ties to the first axis and bin). Partitions the range and returns the first
/// index of the right half, or -1 when no split separates it.
int sah_split(std::vector<int>& prims, int first, int count, const Box& cbounds, const std::vector<Box>& pbox,
              const std::vector<Vec3d>& cent) {
  int mid = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  int best_axis = -1, best_split = -1;
  // One pass over the primitives bins all three axes (the same bins as one pass per axis).
  Box bins3[3][kBins];
  int cnt3[3][kBins] = {};
  double lo3[3], scale3[3];
  bool live[3];
  for (int axis = 0; axis < 3; ++axis) {
    lo3[axis] = cbounds.lo[axis];
    const double ext = cbounds.hi[axis] - lo3[axis];
    live[axis] = ext > 0.0;
    scale3[axis] = live[axis] ? kBins / ext : 0.0;
  }
  for (int i = first; i < first + count; ++i) {
    const int fi = prims[i];
    const Box& pb = pbox[fi];
    const Vec3d& c = cent[fi];
    for (int axis = 0; axis < 3; ++axis) {
      if (!live[axis]) continue;
      const int b = std::min(kBins - 1, static_cast<int>((c[axis] - lo3[axis]) * scale3[axis]));
      bins3[axis][b].grow(pb);
      ++cnt3[axis][b];
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (!live[axis]) continue;
    const Box* bins = bins3[axis];
    const int* cnt = cnt3[axis];
    double right_area[kBins];
    int right_cnt[kBins];
    Box acc;
    int c = 0;
    for (int b = kBins - 1; b > 0; --b) {
      acc.grow(bins[b]);
      c += cnt[b];
      right_area[b] = half_area(acc.lo, acc.hi);
      right_cnt[b] = c;
    }
    Box lacc;
    int lc = 0;
    for (int b = 0; b < kBins - 1; ++b) {  // split between bin b and b+1
      lacc.grow(bins[b]);
      lc += cnt[b];
      if (lc == 0 || right_cnt[b + 1] == 0) continue;
      const double cost = lc * half_area(lacc.lo, lacc.hi) + right_cnt[b + 1] * right_area[b + 1];
      if (cost < best_cost) {
        best_cost = cost;
        best_axis = axis;
        best_split = b;
      }
    }
  }
  if (best_axis >= 0) {
    const double lo = cbounds.lo[best_axis];
    const double scale = kBins / (cbounds.hi[best_axis] - lo);
    auto it = std::partition(prims.begin() + first, prims.begin() + first + count, [&](int fi) {
      const int b = std::min(kBins - 1, static_cast<int>((cent[fi][best_axis] - lo) * scale));
      return b <= best_split;
    });
    mid = static_cast<int>(it - prims.begin());
    if (mid == first || mid == first + count) mid = -1;
  }
  return mid;
}

/// Object median along the widest centroid axis (coincident centroids: split by order); returns
/// the first index of the right half.
int median_split(std::vector<int>& prims, int first, int count, const Box& cbounds, const std::vector<Vec3d>& cent) {
  int mid;
  const Vec3d ext = cbounds.hi - cbounds.lo;
  const int axis = ext[0] >= ext[1] && ext[0] >= ext[2] ? 0 : (ext[1] >= ext[2] ? 1 : 2);
  mid = first + count / 2;
  std::nth_element(prims.begin() + first, prims.begin() + mid, prims.begin() + first + count,
                   [&](int x, int y) {
                     if (cent[x][axis] != cent[y][axis]) return cent[x][axis] < cent[y][axis];
                     return x < y;
                   });
  return mid;
}

}  // namespace

Vec3d closest_point_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, Vec3d* bary) {
  Vec3d local_bary;
  Vec3d& w = bary ? *bary : local_bary;
  const Vec3d ab = b - a, ac = c - a, bc = c - b;
  const double scale2 = std::max({ab.sqrnorm(), ac.sqrnorm(), bc.sqrnorm()});
  const double n2 = OpenMesh::cross(ab, ac).sqrnorm();
  if (!(n2 > 1e-24 * scale2 * scale2)) {
    // Degenerate (collinear or coincident corners): closest point on the union of the edges.
    double t0, t1, t2;
    const Vec3d q0 = closest_on_segment(p, a, b, &t0);
    const Vec3d q1 = closest_on_segment(p, a, c, &t1);
    const Vec3d q2 = closest_on_segment(p, b, c, &t2);
    const double d0 = (p - q0).sqrnorm(), d1 = (p - q1).sqrnorm(), d2 = (p - q2).sqrnorm();
    if (d0 <= d1 && d0 <= d2) {
      w = Vec3d(1.0 - t0, t0, 0.0);
      return q0;
    }
    if (d1 <= d2) {
      w = Vec3d(1.0 - t1, 0.0, t1);
      return q1;
    }
    w = Vec3d(0.0, 1.0 - t2, t2);
    return q2;
  }
  // Ericson, Real-Time Collision Detection, §5.1.5 (Voronoi regions of the triangle).
  const Vec3d ap = p - a;
  const double d1 = OpenMesh::dot(ab, ap), d2 = OpenMesh::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    w = Vec3d(1, 0, 0);
    return a;
  }
  const Vec3d bp = p - b;
  const double d3 = OpenMesh::dot(ab, bp), d4 = OpenMesh::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) {
    w = Vec3d(0, 1, 0);
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    w = Vec3d(1.0 - v, v, 0.0);
    return a + ab * v;
  }
  const Vec3d cp = p - c;
  const double d5 = OpenMesh::dot(ab, cp), d6 = OpenMesh::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) {
    w = Vec3d(0, 0, 1);
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double t = d2 / (d2 - d6);
    w = Vec3d(1.0 - t, 0.0, t);
    return a + ac * t;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    w = Vec3d(0.0, 1.0 - t, t);
    return b + bc * t;
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, t = vc * denom;
  w = Vec3d(1.0 - v - t, v, t);
  return a + ab * v + ac * t;
}

SurfaceIndex::SurfaceIndex(const TriMesh& mesh) : SurfaceIndex(mesh, SurfaceIndexOptions{}) {}

SurfaceIndex::SurfaceIndex(const TriMesh& mesh, const SurfaceIndexOptions& options)
    : mesh_(&mesh), options_(options) {
  build();
}

const std::array<Vec3d, 3> SurfaceIndex::kNoTriangle = {Vec3d(0, 0, 0), Vec3d(0, 0, 0), Vec3d(0, 0, 0)};

void SurfaceIndex::build() {
  const TriMesh& m = *mesh_;
  const size_t nf = m.n_faces();
  // The triangles by face index, for the build only: the index keeps them in leaf order.
  std::vector<std::array<Vec3d, 3>> tris(nf, {Vec3d(0, 0, 0), Vec3d(0, 0, 0), Vec3d(0, 0, 0)});
  std::vector<std::array<int, 3>> fverts(nf, {-1, -1, -1});
  prims_.clear();
  prims_.reserve(nf);
  for (FaceHandle f : m.faces()) {  // skips deleted faces
    int k = 0;
    for (VertexHandle v : m.fv_range(f)) {
      if (k < 3) {
        tris[f.idx()][k] = m.point(v);
        fverts[f.idx()][k] = v.idx();
      }
      ++k;
    }
    if (k == 3) prims_.push_back(f.idx());
  }

  vnormals_.assign(m.n_vertices(), Vec3d(0, 0, 0));
  accumulate_vertex_normals(prims_, tris, fverts, options_.normal_weighting, vnormals_);

  // BVH: binned SAH over centroids.
  nodes_.clear();
  depth_ = 0;
  const int n = static_cast<int>(prims_.size());
  if (n == 0) return;
  std::vector<Box> pbox(nf);
  std::vector<Vec3d> cent(nf);
  for (int fi : prims_) {
    Box b;
    for (const Vec3d& q : tris[fi]) b.grow(q);
    pbox[fi] = b;
    cent[fi] = (b.lo + b.hi) * 0.5;
  }
  nodes_.reserve(2 * static_cast<size_t>(n / 2 + 1));
  nodes_.push_back(Node{});
  nodes_[0].left_or_first = 0;
  nodes_[0].count = n;

  struct Task { int node, depth; };
  std::vector<Task> tasks{{0, 0}};
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    const int first = nodes_[task.node].left_or_first, count = nodes_[task.node].count;
    Box bounds, cbounds;
    for (int i = first; i < first + count; ++i) {
      bounds.grow(pbox[prims_[i]]);
      cbounds.grow(cent[prims_[i]]);
    }
    for (int k = 0; k < 3; ++k) {
      nodes_[task.node].lo[k] = round_down(bounds.lo[k]);
      nodes_[task.node].hi[k] = round_up(bounds.hi[k]);
    }
    if (task.node == 0) {
      bbox_lo_ = bounds.lo;
      bbox_hi_ = bounds.hi;
    }
    depth_ = std::max(depth_, task.depth);
    if (count <= kLeafSize) continue;

    int mid = -1;
    const bool force_median = task.depth >= kMaxDepth - 32;  // median: <= 32 more levels
    if (!force_median) mid = sah_split(prims_, first, count, cbounds, pbox, cent);
    if (mid < 0) mid = median_split(prims_, first, count, cbounds, cent);
    const int left = static_cast<int>(nodes_.size());
    nodes_.push_back(Node{});
    nodes_.push_back(Node{});
    nodes_[left].left_or_first = first;
    nodes_[left].count = mid - first;
    nodes_[left + 1].left_or_first = mid;
    nodes_[left + 1].count = first + count - mid;
    nodes_[task.node].left_or_first = left;
    nodes_[task.node].count = 0;
    tasks.push_back({left + 1, task.depth + 1});
    tasks.push_back({left, task.depth + 1});
  }
  nodes_.shrink_to_fit();  // reserved for leaves of one triangle; ~60% of that is used
  leaf_fv_.resize(prims_.size());
  for (size_t i = 0; i < prims_.size(); ++i) leaf_fv_[i] = fverts[prims_[i]];
  // Parents and the leaf of every face, for the bottom-up searches of within_from.
  parent_.assign(nodes_.size(), -1);
  face_leaf_.assign(nf, -1);
  face_pos_.assign(nf, -1);
  for (int i = 0; i < static_cast<int>(prims_.size()); ++i) face_pos_[prims_[i]] = i;
  for (int i = 0; i < static_cast<int>(nodes_.size()); ++i) {
    const Node& node = nodes_[i];
    if (node.count == 0) {
      parent_[node.left_or_first] = i;
      parent_[node.left_or_first + 1] = i;
    } else {
      for (int k = node.left_or_first; k < node.left_or_first + node.count; ++k) face_leaf_[prims_[k]] = i;
    }
  }
}

// Depth-first BVH descent shared by the queries: nearer child first, boxes pruned against
// bound_d2, which the visitor may shrink while it runs (closest point). visit(i) is called for
// every leaf primitive i (index into leaf_fv_ / prims_) in a box within the bound, with the index
// of its leaf node, and returns true to stop the descent. Returns true when stopped.
template <class Visit>
bool SurfaceIndex::descend(const Vec3d& p, const double& bound_d2, Visit&& visit, int start) const {
  if (nodes_.empty()) return false;
  int stack[kMaxDepth + 4];
  int sp = 0;
  stack[sp++] = start;
  while (sp > 0) {
    const int index = stack[--sp];
    const Node& node = nodes_[index];
    if (box_dist2(p, node.lo, node.hi) > bound_d2) continue;
    if (node.count > 0) {
      for (int i = node.left_or_first; i < node.left_or_first + node.count; ++i)
        if (visit(i, index)) return true;
      continue;
    }
    const int l = node.left_or_first, r = l + 1;
    const double dl = box_dist2(p, nodes_[l].lo, nodes_[l].hi);
    const double dr = box_dist2(p, nodes_[r].lo, nodes_[r].hi);
    // push the farther child first so the nearer one is visited first
    if (dl <= dr) {
      if (dr <= bound_d2) stack[sp++] = r;
      if (dl <= bound_d2) stack[sp++] = l;
    } else {
      if (dl <= bound_d2) stack[sp++] = l;
      if (dr <= bound_d2) stack[sp++] = r;
    }
  }
  return false;
}

ClosestPoint SurfaceIndex::query(const Vec3d& p, double max_d2, int hint_face) const {
  ClosestPoint best;
  double best_d2 = max_d2;
  int best_face = -1;
  // Lexicographic (distance, face index): the answer does not depend on the visiting order, so
  // the hint face and the per-thread leaf cache below (first upper bounds that prune the descent)
  // cannot change it.
  const Vec3d* P = mesh_->points();
  auto consider = [&](int face, const std::array<int, 3>& t) {
    Vec3d bary;
    const Vec3d q = closest_point_on_triangle(p, P[t[0]], P[t[1]], P[t[2]], &bary);
    const double d2 = (p - q).sqrnorm();
    if (d2 > best_d2) return false;
    if (best_face >= 0 && d2 == best_d2 && face >= best_face) return false;
    best_face = face;
    best_d2 = d2;
    best.location.face = FaceHandle(face);
    best.location.bary = bary;
    best.point = q;
    return true;
  };
  const int hint_leaf =
      hint_face >= 0 && hint_face < static_cast<int>(face_leaf_.size()) ? face_leaf_[hint_face] : -1;
  if (hint_leaf >= 0) {
    // Bottom-up from the hint's leaf: the leaf, then the sibling subtree of each ancestor (pruned
    // by the bound found so far). At the root every leaf within the bound has been offered once.
    auto visit = [&](int i, int) {
      consider(prims_[i], leaf_fv_[i]);
      return false;
    };
    descend(p, best_d2, visit, hint_leaf);
    for (int child = hint_leaf, node = parent_[hint_leaf]; node >= 0; child = node, node = parent_[node]) {
      const int l = nodes_[node].left_or_first;
      descend(p, best_d2, visit, child == l ? l + 1 : l);
    }
    if (best_face >= 0) best.distance = std::sqrt(best_d2);
    return best;
  }
  thread_local const SurfaceIndex* owner = nullptr;
  thread_local int leaf = -1;
  if (owner == this && leaf >= 0 && leaf < static_cast<int>(nodes_.size())) {
    const Node& n = nodes_[leaf];
    if (n.count > 0 && box_dist2(p, n.lo, n.hi) <= best_d2)
      for (int i = n.left_or_first; i < n.left_or_first + n.count; ++i) consider(prims_[i], leaf_fv_[i]);
  }
  int best_leaf = -1;
  descend(p, best_d2, [&](int i, int node) {
    if (consider(prims_[i], leaf_fv_[i])) best_leaf = node;
    return false;
  }, 0);
  if (best_face >= 0) {
    best.distance = std::sqrt(best_d2);
    if (best_leaf >= 0) {
      owner = this;
      leaf = best_leaf;
    }
  }
  return best;
}

bool SurfaceIndex::any_within(const Vec3d& p, double max_d2) const {
  const Vec3d* P = mesh_->points();
  auto near = [&](int i) {
    const auto& t = leaf_fv_[i];
    return (p - closest_point_on_triangle(p, P[t[0]], P[t[1]], P[t[2]], nullptr)).sqrnorm() <= max_d2;
  };
  // Coherence cache (per thread): the fidelity tests of local_updates query points a fraction of
  // an edge apart, so the leaf that answered the previous query often answers the next one. Any
  // triangle within the distance is a valid answer, so a stale entry (another index at the same
  // address, another thread's tree) can only cost a few triangle tests, never a wrong result.
  thread_local const SurfaceIndex* owner = nullptr;
  thread_local int leaf = -1;
  if (owner == this && leaf >= 0 && leaf < static_cast<int>(nodes_.size())) {
    const Node& n = nodes_[leaf];
    if (n.count > 0 && box_dist2(p, n.lo, n.hi) <= max_d2)
      for (int i = n.left_or_first; i < n.left_or_first + n.count; ++i)
        if (near(i)) return true;
  }
  return descend(p, max_d2, [&](int i, int node) {
    if (!near(i)) return false;
    owner = this;
    leaf = node;
    return true;
  }, 0);
}

bool SurfaceIndex::within_from(const Vec3d& p, double max_distance, FaceHandle hint) const {
  if (!(max_distance >= 0.0)) return false;
  const int f = hint.is_valid() && hint.idx() < static_cast<int>(face_leaf_.size()) ? face_leaf_[hint.idx()] : -1;
  if (f < 0) return any_within(p, max_distance * max_distance);
  const double max_d2 = max_distance * max_distance;
  const Vec3d* P = mesh_->points();
  auto near = [&](int i, int) {
    const auto& t = leaf_fv_[i];
    return (p - closest_point_on_triangle(p, P[t[0]], P[t[1]], P[t[2]], nullptr)).sqrnorm() <= max_d2;
  };
  // Bottom-up: the hint's leaf, then the sibling subtree of each ancestor in turn. At the root
  // every leaf has been offered, so the answer is that of within(); it only comes sooner when p
  // is near the hint, as it is for the fidelity tests (points of triangles whose corners lie on M).
  if (descend(p, max_d2, near, f)) return true;
  for (int child = f, node = parent_[f]; node >= 0; child = node, node = parent_[node]) {
    const int l = nodes_[node].left_or_first;
    if (descend(p, max_d2, near, child == l ? l + 1 : l)) return true;
  }
  return false;
}

bool SurfaceIndex::within(const Vec3d& p, double max_distance) const {
  if (!(max_distance >= 0.0)) return false;
  return any_within(p, max_distance * max_distance);
}

ClosestPoint SurfaceIndex::closest(const Vec3d& p) const {
  return query(p, std::numeric_limits<double>::infinity(), -1);
}

ClosestPoint SurfaceIndex::closest_from(const Vec3d& p, FaceHandle hint) const {
  return query(p, std::numeric_limits<double>::infinity(), hint.is_valid() ? hint.idx() : -1);
}

SurfaceIndex::LocalCache& SurfaceIndex::LocalCache::operator=(const LocalCache&) {
  delete walk.exchange(nullptr);
  return *this;
}

SurfaceIndex::LocalCache::~LocalCache() { delete walk.load(); }

const LocalProjector& SurfaceIndex::local_projector() const {
  LocalProjector* w = local_.walk.load(std::memory_order_acquire);
  if (w) return *w;
  std::lock_guard<std::mutex> lock(local_.mutex);
  w = local_.walk.load(std::memory_order_relaxed);
  if (!w) {
    w = new LocalProjector(*this);
    local_.walk.store(w, std::memory_order_release);
  }
  return *w;
}

ClosestPoint SurfaceIndex::closest_local(const Vec3d& p, FaceHandle start) const {
  ClosestPoint cp;
  if (start.is_valid() && start.idx() < static_cast<int>(face_pos_.size()) && local_projector().closest(p, start, &cp))
    return cp;
  return closest_from(p, start);
}

ClosestPoint SurfaceIndex::closest_within(const Vec3d& p, double max_distance) const {
  if (!(max_distance >= 0.0)) {
    ClosestPoint none;
    return none;
  }
  return query(p, max_distance * max_distance, -1);
}

ClosestPoint SurfaceIndex::closest_facing(const Vec3d& p, const Vec3d& facing, double max_distance) const {
  ClosestPoint best;
  if (!(max_distance >= 0.0)) return best;
  double best_d2 = max_distance * max_distance;
  int best_face = -1;
  const Vec3d* P = mesh_->points();
  descend(p, best_d2, [&](int i, int) {
    const std::array<int, 3>& t = leaf_fv_[i];
    const int face = prims_[i];
    if (!(OpenMesh::dot(OpenMesh::cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]), facing) > 0)) return false;
    Vec3d bary;
    const Vec3d q = closest_point_on_triangle(p, P[t[0]], P[t[1]], P[t[2]], &bary);
    const double d2 = (p - q).sqrnorm();
    if (d2 > best_d2 || (best_face >= 0 && d2 == best_d2 && face >= best_face)) return false;
    best_face = face, best_d2 = d2;
    best.location.face = FaceHandle(face);
    best.location.bary = bary;
    best.point = q;
    return false;
  }, 0);
  if (best_face >= 0) best.distance = std::sqrt(best_d2);
  return best;
}

Vec3d SurfaceIndex::point_at(const SurfaceLocation& loc) const {
  const std::array<Vec3d, 3> t = triangle(loc.face);
  return t[0] * loc.bary[0] + t[1] * loc.bary[1] + t[2] * loc.bary[2];
}

Vec3d SurfaceIndex::face_normal(FaceHandle f) const {
  const std::array<Vec3d, 3> t = triangle(f);
  const Vec3d cr = OpenMesh::cross(t[1] - t[0], t[2] - t[0]);
  const double l = cr.norm();
  return l > 0.0 ? cr / l : Vec3d(0, 0, 0);
}

Vec3d SurfaceIndex::normal_at(const SurfaceLocation& loc) const {
  const int pos = face_pos_[loc.face.idx()];
  Vec3d n(0, 0, 0);
  if (pos >= 0) {
    const std::array<int, 3>& fv = leaf_fv_[pos];
    for (int k = 0; k < 3; ++k) n += vnormals_[fv[k]] * loc.bary[k];
  }
  const double l = n.norm();
  if (l > 1e-12) return n / l;
  return face_normal(loc.face);
}

Vec3d SurfaceIndex::bbox_min() const {
  if (nodes_.empty()) {
    const double inf = std::numeric_limits<double>::infinity();
    return Vec3d(inf, inf, inf);
  }
  return bbox_lo_;
}
Vec3d SurfaceIndex::bbox_max() const {
  if (nodes_.empty()) {
    const double inf = std::numeric_limits<double>::infinity();
    return Vec3d(-inf, -inf, -inf);
  }
  return bbox_hi_;
}

double orientation_against(const SurfaceIndex& M, const std::vector<Vec3d>& polygon, FaceHandle hint) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (polygon.size() < 3 || M.num_triangles() == 0) return kNaN;
  Vec3d c(0, 0, 0);
  for (const Vec3d& q : polygon) c += q;
  const Vec3d n = newell_normal(polygon);
  if (!(n.norm() > 0)) return kNaN;
  const ClosestPoint cp = M.closest_from(c / static_cast<double>(polygon.size()), hint);
  if (!cp.location.face.is_valid()) return kNaN;
  Vec3d rn = M.face_normal(cp.location.face);
  if (const std::vector<Vec3d>& on = M.orientation_normals(); !on.empty()) {
    rn = Vec3d(0, 0, 0);
    int k = 0;
    for (auto v : M.mesh().fv_range(cp.location.face)) rn += cp.location.bary[k++] * on[v.idx()];
  }
  if (!(rn.sqrnorm() > 0)) return kNaN;
  return OpenMesh::dot(n, rn) / (n.norm() * rn.norm()) - M.orientation_min_cosine();
}

int flipped_against(const SurfaceIndex& M, const std::vector<Vec3d>& polygon, FaceHandle hint) {
  const double c = orientation_against(M, polygon, hint);
  return std::isnan(c) ? -1 : c < 0 ? 1 : 0;
}

}  // namespace qc
