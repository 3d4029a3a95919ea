// Defect pairing (ours, see defect_pairing.h): re-quadrangulation of small face paths
// starting at a non-quad face, by chords chosen with a dynamic programme over the path's polygon.
#include "remesh/post/defect_pairing.h"

#include "core/geometry.h"

#include "core/errors.h"
#include "remesh/face_loop.h"
#include "core/progress.h"
#include "core/constants.h"
#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

namespace qc {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Geometric corners of f (cage_geometry.h), valences as they are.
int geometric_count(const PolyMesh& m, const CageGeometry& geo, FaceHandle f) {
  return geometric_corner_count(m, geo, f, [&](VertexHandle v) { return static_cast<int>(m.valence(v)); });
}

bool contains(const std::vector<FaceHandle>& s, FaceHandle f) { return std::find(s.begin(), s.end(), f) != s.end(); }

/// A re-quadrangulation of one region: the faces it replaces and the new faces' vertex loops.
struct Plan {
  std::vector<FaceHandle> region;
  std::vector<std::vector<VertexHandle>> faces;
  std::vector<std::pair<VertexHandle, VertexHandle>> chords;
  double cost = kInf;  // mean squared corner deviation (degrees²) of the new faces
  int defects = 0;     // faces of the region with g != 4 (all of them are removed)
};

/// Boundary loop of the union of `region` (halfedges of region faces, in face orientation).
/// False unless it is one simple loop through every vertex of the region (a disk, no interior
/// vertex).
bool union_loop(const PolyMesh& m, const std::vector<FaceHandle>& region, std::vector<HalfedgeHandle>& loop) {
  static thread_local std::vector<VertexHandle> verts, lv;  // scratch, cleared before use
  loop.clear();
  auto inside = [&](HalfedgeHandle n) {  // n's edge is interior to the region
    const FaceHandle o = m.face_handle(m.opposite_halfedge_handle(n));
    return o.is_valid() && contains(region, o);
  };
  int boundary = 0;
  HalfedgeHandle start;
  verts.clear();
  for (auto f : region)
    for (auto h : m.fh_range(f)) {
      verts.push_back(m.to_vertex_handle(h));
      if (!inside(h)) {
        ++boundary;
        if (!start.is_valid()) start = h;
      }
    }
  if (!start.is_valid()) return false;
  if (!merged_face_loop(m, start, inside, boundary, loop)) return false;
  if (static_cast<int>(loop.size()) != boundary) return false;
  lv.clear();
  for (auto x : loop) lv.push_back(m.from_vertex_handle(x));
  std::sort(lv.begin(), lv.end());
  if (std::adjacent_find(lv.begin(), lv.end()) != lv.end()) return false;
  for (auto v : verts)
    if (!std::binary_search(lv.begin(), lv.end(), v)) return false;
  return true;
}

/// Edges with both faces in the region.
void interior_edges(const PolyMesh& m, const std::vector<FaceHandle>& region, std::vector<EdgeHandle>& out) {
  out.clear();
  for (auto f : region)
    for (auto h : m.fh_range(f)) {
      const FaceHandle o = m.face_handle(m.opposite_halfedge_handle(h));
      if (o.is_valid() && contains(region, o) && f.idx() < o.idx()) out.push_back(m.edge_handle(h));
    }
}

/// Would an edge a-b duplicate an edge that stays (one not among the region's interior edges)?
bool duplicates_kept_edge(const PolyMesh& m, VertexHandle a, VertexHandle b, const std::vector<EdgeHandle>& interior) {
  const HalfedgeHandle h = m.find_halfedge(a, b);
  return h.is_valid() && std::find(interior.begin(), interior.end(), m.edge_handle(h)) == interior.end();
}

/// The same, as a new vector.
std::vector<EdgeHandle> interior_edges(const PolyMesh& m, const std::vector<FaceHandle>& region) {
  std::vector<EdgeHandle> out;
  interior_edges(m, region, out);
  return out;
}

/// Vertex index -> number of the given edges incident to it.
std::map<int, int> edge_degree(const PolyMesh& m, const std::vector<EdgeHandle>& edges) {
  std::map<int, int> d;
  for (auto e : edges) {
    ++d[m.from_vertex_handle(m.halfedge_handle(e, 0)).idx()];
    ++d[m.to_vertex_handle(m.halfedge_handle(e, 0)).idx()];
  }
  return d;
}

/// New faces' bound on their centroid's distance to M: the larger of the diagonal term and the
/// cage-edge term of the options; 0 when the diagonal term is off.
double surface_distance_bound(const PolyMesh& cage, const SurfaceIndex& M, const DefectPairingOptions& o) {
  if (!(o.max_surface_distance_rel_diag > 0) || M.num_triangles() == 0) return 0.0;
  double bound = o.max_surface_distance_rel_diag * (M.bbox_max() - M.bbox_min()).norm();
  if (o.max_surface_distance_rel_edge > 0)
    bound = std::max(bound, o.max_surface_distance_rel_edge * mean_edge_length(cage));
  return bound;
}

class Planner {
 public:
  /// max_dist: the bound on new faces' centroid distance to M (0 = no test).
  Planner(const PolyMesh& m, const CageGeometry& geo, const SurfaceIndex& M, const DefectPairingOptions& o,
          double max_dist)
      : m_(m), geo_(geo), M_(M), o_(o), max_dist_(max_dist) {}

  /// The best re-quadrangulation of the region, or cost = inf.
  Plan plan(const std::vector<FaceHandle>& region) {
    Plan best;
    std::vector<HalfedgeHandle>& loop = loop_;
    if (!union_loop(m_, region, loop)) return best;
    interior_edges(m_, region, interior_);
    for (auto e : interior_)
      if (geo_.is_feature(e)) return best;
    const int n = static_cast<int>(loop.size());
    if (n < 4 || n > o_.max_loop_vertices) return best;
    count_removed();
    std::vector<VertexHandle>& vs = vs_;
    std::vector<double>& ang = ang_;
    vs.resize(n);
    ang.resize(n);
    for (int t = 0; t < n; ++t) vs[t] = m_.from_vertex_handle(loop[t]);
    for (int t = 0; t < n; ++t)
      ang[t] = CageGeometry::angle_of(m_.point(vs[(t + n - 1) % n]), m_.point(vs[t]), m_.point(vs[(t + 1) % n]),
                                      geo_.normal(vs[t]));
    // Rotate so that vertex 0 is a geometric corner: it is then a corner of the face holding the
    // loop edge (n-1, 0), and the top level of the programme closes with a side through n-1.
    int r0 = -1;
    for (int t = 0; t < n && r0 < 0; ++t)
      if (!is_flat(vs[t], ang[t])) r0 = t;
    if (r0 < 0) return best;
    n_ = n;
    V_.resize(n);
    P_.resize(n);
    flat_.resize(n);
    flat_dev_.resize(n);
    for (int t = 0; t < n; ++t) {
      const int u = (t + r0) % n;
      V_[t] = vs[u];
      P_[t] = m_.point(vs[u]);
      flat_[t] = is_flat(vs[u], ang[u]);
      flat_dev_[t] = std::abs(180.0 - ang[u] / kDeg);
    }
    // run_[a][b]: every loop vertex strictly between a and b (a < b, b may be n for vertex 0) is flat.
    run_.assign(static_cast<size_t>(n * (n + 1)), 0);
    for (int a = 0; a < n; ++a) {
      bool ok = true;
      for (int b = a + 1; b <= n; ++b) {
        run_[ridx(a, b)] = ok;
        if (b < n) ok = ok && flat_[b];
      }
    }
    corner_memo_.assign(static_cast<size_t>(n * n * n), std::numeric_limits<double>::quiet_NaN());
    cost_.assign(static_cast<size_t>(n * n), kInf);
    choice_.assign(static_cast<size_t>(n * n), Choice{});
    for (int i = 0; i + 1 < n; ++i) cost_[cidx(i, i + 1)] = 0;
    for (int len = 3; len < n; ++len)
      for (int i = 0; i + len < n; ++i) {
        const int j = i + len;
        if (chord_blocked(i, j)) continue;
        solve(i, j, Closing::Chord);
      }
    // Top level: the face holding the loop edge (n-1, 0) has corners 0 < k < l < j and closes with
    // the run j .. n-1, 0.
    double top = kInf;
    Choice top_choice;
    int top_j = -1;
    for (int j = 3; j < n; ++j) {
      if (!run_[ridx(j, n)]) continue;
      const auto [c, ch] = best_face(0, j, Closing::Run);
      if (c < top) {
        top = c;
        top_choice = ch;
        top_j = j;
      }
    }
    if (top == kInf) return best;
    collect(0, top_j, top_choice, Closing::Run, best);
    best.cost = top / (4.0 * static_cast<double>(best.faces.size()));
    best.region = region;
    return best;
  }

  /// Topological and surface checks on the current mesh (other regions may have changed it).
  bool still_valid(const Plan& p) const {
    const auto inner = interior_edges(m_, p.region);
    for (const auto& [a, b] : p.chords)
      if (duplicates_kept_edge(m_, a, b, inner)) return false;
    std::map<int, int> delta = edge_degree(m_, inner);  // edges removed at each vertex...
    for (auto& [vi, d] : delta) d = -d;
    for (const auto& [a, b] : p.chords) {  // ... and chords added
      ++delta[a.idx()];
      ++delta[b.idx()];
    }
    for (const auto& [vi, d] : delta) {
      const VertexHandle v(vi);
      if (!m_.is_boundary(v) && static_cast<int>(m_.valence(v)) + d < 3) return false;
    }
    if (max_dist_ > 0)
      for (const auto& f : p.faces) {
        Vec3d c(0, 0, 0);
        for (auto v : f) c += m_.point(v);
        c /= static_cast<double>(f.size());
        if (!M_.within(c, max_dist_)) return false;
      }
    // No new face turned against M (the test `quadcage stats` counts flipped faces by).
    std::vector<Vec3d>& polygon = polygon_;
    for (const auto& f : p.faces) {
      polygon.clear();
      for (auto v : f) polygon.push_back(m_.point(v));
      if (flipped_against(M_, polygon) == 1) return false;
    }
    return true;
  }

 private:
  /// The side j -> i that closes a face over the sub-polygon i..j: a chord, or (only at the top
  /// level, the face holding the loop edge n-1 -> 0) the boundary run j .. n-1, 0.
  enum class Closing { Chord, Run };

  /// A vertex may stay on a side of a new face (not as a corner) when it is a T-vertex corner
  /// there: interior, valence 3 once the region's interior edges are gone, and flat.
  bool is_flat(VertexHandle v, double angle) const {
    int removed = 0;
    for (const auto& [vi, d] : removed_)
      if (vi == v.idx()) removed = d;
    const int keep = static_cast<int>(m_.valence(v)) - removed;
    return is_t_vertex_corner(m_.is_boundary(v), keep, angle);
  }

  struct Choice {
    int k = -1, l = -1;
    unsigned runs = 0;  // bit s: side s of (i,k), (k,l), (l,j) is a boundary run
  };
  size_t cidx(int i, int j) const { return static_cast<size_t>(i * n_ + j); }
  size_t ridx(int a, int b) const { return static_cast<size_t>(a * (n_ + 1) + b); }

  /// Cost of a side a -> b filled as a chord (sub-polygon a..b) or inf.
  double chord_cost(int a, int b) const { return b == a + 1 ? kInf : cost_[cidx(a, b)]; }

  void solve(int i, int j, Closing closing) {
    const auto [c, ch] = best_face(i, j, closing);
    cost_[cidx(i, j)] = c;
    choice_[cidx(i, j)] = ch;
  }

  std::pair<double, Choice> best_face(int i, int j, Closing closing) const {
    double bc = kInf;
    Choice bch;
    for (int k = i + 1; k < j; ++k) {
      const bool r1 = run_[ridx(i, k)];
      const double c1 = chord_cost(i, k);
      if (!r1 && c1 == kInf) continue;
      for (int l = k + 1; l < j; ++l) {
        const bool r2 = run_[ridx(k, l)], r3 = run_[ridx(l, j)];
        const double c2 = chord_cost(k, l), c3 = chord_cost(l, j);
        if ((!r2 && c2 == kInf) || (!r3 && c3 == kInf)) continue;
        for (unsigned runs = 0; runs < 8; ++runs) {
          const bool s1 = runs & 1u, s2 = runs & 2u, s3 = runs & 4u;
          if ((s1 && !r1) || (!s1 && c1 == kInf) || (s2 && !r2) || (!s2 && c2 == kInf) || (s3 && !r3) ||
              (!s3 && c3 == kInf))
            continue;
          const double base = (s1 ? 0 : c1) + (s2 ? 0 : c2) + (s3 ? 0 : c3);
          if (base >= bc) continue;
          const double fc = face_cost(i, k, l, j, runs | (closing == Closing::Run ? 8u : 0u));
          if (base + fc < bc) {
            bc = base + fc;
            bch = {k, l, runs};
          }
        }
      }
    }
    return {bc, bch};
  }

  /// Loop index after / before x (index n stands for vertex 0 at the end of the top-level run).
  int wrap(int x) const { return ((x % n_) + n_) % n_; }

  /// Σ(θ − 90°)² over the corners of face (a, b, c, d) with the given side kinds (bit t of runs:
  /// side t is a boundary run; side d -> a is a run only at the top level), plus a penalty for the
  /// flat vertices left on its sides; inf when the face is not allowed.
  double face_cost(int a, int b, int c, int d, unsigned runs) const {
    const int q[4] = {a, b, c, d};
    const bool run[4] = {bool(runs & 1u), bool(runs & 2u), bool(runs & 4u), bool(runs & 8u)};
    double s = 0, sum = 0, flat_slack = 0;
    int flats = 0;
    for (int t = 0; t < 4; ++t) {
      const int x = q[t];
      const int w = q[(t + 3) % 4], y = q[(t + 1) % 4];
      const double th = corner_deg(run[(t + 3) % 4] ? wrap(x - 1) : w, x, run[t] ? wrap(x + 1) : y);
      const double dev = th - 90.0;
      if (std::abs(dev) > o_.max_corner_dev_deg) return kInf;
      s += dev * dev;
      sum += th;
      if (run[t]) {
        const int end = t == 3 ? n_ : y;
        for (int u = x + 1; u < end; ++u) {
          flat_slack += flat_dev_[u];
          ++flats;
        }
      }
    }
    if (std::abs(sum - 360.0) > 30.0 + flat_slack) return kInf;
    return s + kFlatPenalty * flats;
  }

  /// Inner angle (degrees) at loop vertex x between loop vertices prev and next, computed once per
  /// plan: the programme meets the same corner in many candidate faces.
  double corner_deg(int prev, int x, int next) const {
    double& th = corner_memo_[static_cast<size_t>((prev * n_ + x) * n_ + next)];
    if (std::isnan(th)) th = CageGeometry::angle_of(P_[prev], P_[x], P_[next], geo_.normal(V_[x])) / kDeg;
    return th;
  }

  /// A chord may not duplicate an edge that stays (edges interior to the region are removed).
  bool chord_blocked(int s, int t) const { return duplicates_kept_edge(m_, V_[s], V_[t], interior_); }

  void collect(int i, int j, const Choice& ch, Closing closing, Plan& out) const {
    const int q[4] = {i, ch.k, ch.l, j};
    const bool run[4] = {bool(ch.runs & 1u), bool(ch.runs & 2u), bool(ch.runs & 4u), closing == Closing::Run};
    std::vector<VertexHandle> face;
    for (int t = 0; t < 4; ++t) {
      const int x = q[t], y = q[(t + 1) % 4];
      face.push_back(V_[x]);
      if (run[t]) {
        const int end = t == 3 ? n_ : y;
        for (int u = x + 1; u < end; ++u) face.push_back(V_[u]);
      } else if (t < 3) {
        out.chords.emplace_back(V_[x], V_[y]);
      }
    }
    out.faces.push_back(std::move(face));
    for (int t = 0; t < 3; ++t)
      if (!run[t]) collect(q[t], q[t + 1], choice_[cidx(q[t], q[t + 1])], Closing::Chord, out);
  }

  static constexpr double kFlatPenalty = 100.0;  // (10°)² per flat vertex left on a side

  const PolyMesh& m_;
  const CageGeometry& geo_;
  const SurfaceIndex& M_;
  const DefectPairingOptions& o_;
  const double max_dist_;
  int n_ = 0;
  std::vector<Vec3d> P_;
  std::vector<VertexHandle> V_;
  std::vector<char> flat_, run_;
  std::vector<double> flat_dev_;
  std::vector<double> cost_;
  mutable std::vector<double> corner_memo_;  // corner_deg by (prev, x, next), NaN = not yet
  std::vector<Choice> choice_;
  std::vector<EdgeHandle> interior_;
  // (vertex index, interior edges of the region at it), one entry per vertex (count_removed).
  std::vector<std::pair<int, int>> removed_;
  // Scratch of plan() and still_valid(), kept across calls.
  mutable std::vector<Vec3d> polygon_;
  std::vector<HalfedgeHandle> loop_;
  std::vector<VertexHandle> vs_;
  std::vector<double> ang_;

  void count_removed() {
    removed_.clear();
    for (auto e : interior_)
      for (const VertexHandle v : {m_.from_vertex_handle(m_.halfedge_handle(e, 0)), m_.to_vertex_handle(m_.halfedge_handle(e, 0))}) {
        bool found = false;
        for (auto& [vi, d] : removed_)
          if (vi == v.idx()) {
            ++d;
            found = true;
          }
        if (!found) removed_.emplace_back(v.idx(), 1);
      }
  }

};

}  // namespace

int count_defects(const PolyMesh& cage, const SurfaceIndex& M) {
  const CageGeometry geo(cage, &M);
  int n = 0;
  for (auto f : cage.faces())
    if (geometric_count(cage, geo, f) != 4) ++n;
  return n;
}

namespace {
/// Per face of the cage, its geometric_count g. A face's g depends only on its corners' positions,
/// normals (M's normal at the vertex, oriented by the vertex's faces), valences and boundary
/// flags, which a pass changes only at the vertices of the regions it re-quadrangulates (their
/// faces and edges; vertices never move or disappear): after a pass only the faces at those
/// vertices are measured again, the others keep theirs through the garbage collection.
class GeometricCounts {
 public:
  /// g of every face of `cage` (garbage-collected) with `geo` (fresh on it).
  void measure_all(const PolyMesh& cage, const CageGeometry& geo) {
    g_.assign(cage.n_faces(), 4);
    for (auto f : cage.faces()) g_[static_cast<size_t>(f.idx())] = geometric_count(cage, geo, f);
  }
  /// Marks the vertices of a re-quadrangulated region.
  void touch(const PolyMesh& cage, const std::vector<std::vector<VertexHandle>>& faces) {
    touched_.resize(cage.n_vertices(), 0);
    for (const auto& f : faces)
      for (auto v : f) touched_[static_cast<size_t>(v.idx())] = 1;
  }
  /// Garbage-collects `cage`, carrying each kept face's g to its new index.
  void collect(PolyMesh& cage) {
    std::vector<FaceHandle> handle(cage.n_faces());
    std::vector<FaceHandle*> track;
    track.reserve(handle.size());
    for (size_t i = 0; i < handle.size(); ++i) {
      handle[i] = FaceHandle(static_cast<int>(i));
      track.push_back(&handle[i]);
    }
    std::vector<VertexHandle*> no_vertices;
    std::vector<HalfedgeHandle*> no_halfedges;
    cage.garbage_collection(no_vertices, no_halfedges, track);
    std::vector<int> g(cage.n_faces(), 4);
    for (size_t i = 0; i < handle.size(); ++i)
      if (handle[i].is_valid() && i < g_.size()) g[static_cast<size_t>(handle[i].idx())] = g_[i];
    g_ = std::move(g);
  }
  /// After collect: g of the faces at touched vertices from `geo` (fresh on the collected cage).
  void remeasure(const PolyMesh& cage, const CageGeometry& geo) {
    g_.resize(cage.n_faces(), 4);
    std::vector<char> done(cage.n_faces(), 0);
    for (size_t v = 0; v < touched_.size() && v < cage.n_vertices(); ++v) {
      if (!touched_[v]) continue;
      for (auto f : cage.vf_range(VertexHandle(static_cast<int>(v)))) {
        if (done[static_cast<size_t>(f.idx())]) continue;
        done[static_cast<size_t>(f.idx())] = 1;
        g_[static_cast<size_t>(f.idx())] = geometric_count(cage, geo, f);
      }
    }
    touched_.assign(cage.n_vertices(), 0);
  }
  const std::vector<int>& g() const { return g_; }
  int defects(const PolyMesh& cage) const {
    int n = 0;
    for (auto f : cage.faces()) n += g_[static_cast<size_t>(f.idx())] != 4 ? 1 : 0;
    return n;
  }

 private:
  std::vector<int> g_;
  std::vector<char> touched_;
};
}  // namespace

namespace {
/// The regions of a pass in the order the programme meets them: face paths D0, F1, .., Fk
/// (k < max_faces) starting at a defect D0 (faces in index order), across non-feature edges,
/// depth first; a region holding two defects is found from the one with the smaller index.
std::vector<std::vector<FaceHandle>> enumerate_regions(const PolyMesh& cage, const CageGeometry& geo,
                                                       const std::vector<int>& g, int max_faces) {
  std::vector<std::vector<FaceHandle>> out;
  std::vector<FaceHandle> path;
  auto dfs = [&](auto&& self) -> void {
    out.push_back(path);
    if (static_cast<int>(path.size()) >= max_faces) return;
    const FaceHandle f = path.back();
    for (auto h : cage.fh_range(f)) {
      if (geo.is_feature(cage.edge_handle(h))) continue;
      const FaceHandle n = cage.face_handle(cage.opposite_halfedge_handle(h));
      if (!n.is_valid() || contains(path, n)) continue;
      if (g[static_cast<size_t>(n.idx())] != 4 && n.idx() < path.front().idx()) continue;
      path.push_back(n);
      self(self);
      path.pop_back();
    }
  };
  for (auto f : cage.faces()) {
    if (g[static_cast<size_t>(f.idx())] == 4) continue;
    path.assign(1, f);
    dfs(dfs);
  }
  return out;
}
}  // namespace

DefectPairingStats pair_defects(PolyMesh& cage, const SurfaceIndex& M, const DefectPairingOptions& o) {
  if (o.max_region_faces < 1 || !(o.max_corner_dev_deg > 0) || o.max_loop_vertices < 4 ||
      !(o.max_surface_distance_rel_edge >= 0))
    throw UsageError("pair_defects: max_region_faces must be >= 1, max_corner_dev_deg > 0, max_loop_vertices >= 4, "
                     "max_surface_distance_rel_edge >= 0");
  DefectPairingStats st;
  cage.garbage_collection();
  st.faces_before = static_cast<int>(cage.n_faces());
  const double max_dist = surface_distance_bound(cage, M, o);
  GeometricCounts counts;
  bool settled = false;  // the last pass changed nothing: its counts are the cage's
  if (o.max_passes <= 0) st.defects_before = count_defects(cage, M);
  for (int pass = 0; pass < o.max_passes; ++pass) {
    check_interrupt();
    CageGeometry geo(cage, &M);
    if (pass == 0) {
      counts.measure_all(cage, geo);
      st.defects_before = counts.defects(cage);  // count_defects on the same cage
    } else {
      counts.remeasure(cage, geo);
    }
    const std::vector<int>& g = counts.g();
    const std::vector<std::vector<FaceHandle>> regions = enumerate_regions(cage, geo, g, o.max_region_faces);
    // Every normal a programme reads, computed before the threads share geo (each from M without
    // a hint, the same in any order: geo is fresh and vertices do not move).
    for (const auto& region : regions)
      for (auto f : region)
        for (auto v : cage.fv_range(f)) geo.normal(v);
    std::vector<Plan> planned(regions.size());
    const int threads = std::min<int>(resolve_threads(o.threads), std::max<int>(1, static_cast<int>(regions.size()) / 64));
    std::vector<Planner> planners(static_cast<std::size_t>(threads), Planner(cage, geo, M, o, max_dist));
    std::atomic<int> next{0};
    auto work = [&](int k) {
      constexpr int kChunk = 16;
      for (int lo = next.fetch_add(kChunk); lo < static_cast<int>(regions.size()); lo = next.fetch_add(kChunk))
        for (int i = lo; i < std::min<int>(lo + kChunk, static_cast<int>(regions.size())); ++i)
          planned[static_cast<std::size_t>(i)] = planners[static_cast<std::size_t>(k)].plan(regions[static_cast<std::size_t>(i)]);
    };
    if (threads > 1) detail::run_partitions(threads, work);
    else work(0);
    Planner& planner = planners.front();
    std::vector<Plan> plans;
    for (std::size_t i = 0; i < regions.size(); ++i) {
      Plan& p = planned[i];
      if (p.cost == kInf) continue;
      for (auto f : regions[i]) p.defects += g[static_cast<size_t>(f.idx())] != 4 ? 1 : 0;
      plans.push_back(std::move(p));
    }
    // Best first: most defects removed, then rectangularity, then fewest faces changed.
    std::stable_sort(plans.begin(), plans.end(), [](const Plan& a, const Plan& b) {
      if (a.defects != b.defects) return a.defects > b.defects;
      if (a.cost != b.cost) return a.cost < b.cost;
      return a.region.size() < b.region.size();
    });
    std::vector<char> used(cage.n_faces(), 0);
    int applied = 0;
    for (const Plan& p : plans) {
      bool free = true;
      for (auto f : p.region) free = free && !used[static_cast<size_t>(f.idx())];
      if (!free || !planner.still_valid(p)) continue;
      counts.touch(cage, p.faces);  // the region's vertices, also when apply restores its faces
      if (!replace_faces(cage, p.region, p.faces)) continue;
      for (auto f : p.region) used[static_cast<size_t>(f.idx())] = 1;
      ++applied;
    }
    st.passes = pass + 1;
    st.regions += applied;
    counts.collect(cage);
    if (applied == 0) {
      settled = true;
      break;
    }
  }
  st.faces_after = static_cast<int>(cage.n_faces());
  st.defects_after = settled ? counts.defects(cage) : count_defects(cage, M);
  return st;
}

}  // namespace qc
