#include "export/tessellate.h"

#include "core/geometry.h"
#include "subdiv/level_tables.h"  // reserve_large

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>

namespace qc::gltf {
namespace {

bool finite(const Vec3d& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

/// Cost of a (partial) triangulation, compared lexicographically: chords that duplicate an
/// existing edge (ChordSet), bad triangles, total perimeter.
struct Cost {
  int bad = 0;
  double length = 0.0;
  int chords = 0;
  bool operator<(const Cost& o) const {
    if (chords != o.chords) return chords < o.chords;
    return bad != o.bad ? bad < o.bad : length < o.length;
  }
  Cost operator+(const Cost& o) const { return {bad + o.bad, length + o.length, chords + o.chords}; }
};

Cost triangle_cost(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& poly_normal,
                   double min_quality) {
  const Vec3d ab = b - a, bc = c - b, ca = a - c;
  const double l2 = ab.sqrnorm() + bc.sqrnorm() + ca.sqrnorm();
  const Vec3d cr = OpenMesh::cross(ab, c - a);
  const double area = 0.5 * cr.norm();
  const double q = l2 > 0 ? 4.0 * std::sqrt(3.0) * area / l2 : 0.0;
  const bool folded = OpenMesh::dot(cr, poly_normal) <= 0.0;
  Cost cost;
  cost.bad = (folded || q < min_quality) ? 1 : 0;
  cost.length = ab.norm() + bc.norm() + ca.norm();
  return cost;
}

// Polygons larger than this are fanned from their best corner instead of the O(n^3) programme.
constexpr size_t kMaxDpCorners = 48;

/// An open-addressing set of 64-bit keys (edge keys; all ones is never a key): the edge sets of
/// refined meshes hold millions of keys, which std::unordered_set allocates one node each for.
class KeySet {
 public:
  explicit KeySet(size_t expected) {
    size_t cap = 64;
    while (cap < 2 * expected) cap <<= 1;
    assign_large(slots_, cap, kEmpty);
  }
  bool contains(std::uint64_t k) const {
    for (size_t i = slot(k);; i = (i + 1) & (slots_.size() - 1)) {
      if (slots_[i] == k) return true;
      if (slots_[i] == kEmpty) return false;
    }
  }
  void insert(std::uint64_t k) {
    size_t i = slot(k);
    for (; slots_[i] != kEmpty; i = (i + 1) & (slots_.size() - 1))
      if (slots_[i] == k) return;
    slots_[i] = k;
    if (2 * ++size_ > slots_.size()) grow();
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  size_t slot(std::uint64_t k) const {
    return static_cast<size_t>((k * 0x9E3779B97F4A7C15ull) >> 17) & (slots_.size() - 1);
  }
  void grow() {
    std::vector<std::uint64_t> old(2 * slots_.size(), kEmpty);
    old.swap(slots_);
    size_ = 0;
    for (std::uint64_t k : old)
      if (k != kEmpty) insert(k);
  }
  std::vector<std::uint64_t> slots_;
  size_t size_ = 0;
};

bool contains(const ChordSet& s, std::uint64_t k) { return s.count(k) != 0; }

/// newell_normal (core/geometry.h) of a polygon given as a span, the same sums.
Vec3d newell(const std::vector<Vec3d>& pts, std::span<const int> poly) {
  Vec3d n(0, 0, 0);
  const size_t m = poly.size();
  for (size_t i = 0; i < m; ++i) {
    const Vec3d& a = pts[static_cast<size_t>(poly[i])];
    const Vec3d& b = pts[static_cast<size_t>(poly[(i + 1) % m])];
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  return n;
}

/// triangulate_polygon with any chord set (ChordSet or ChordIndex).
template <class Set>
int triangulate(const std::vector<Vec3d>& points, std::span<const int> polygon,
                std::vector<std::array<int, 3>>& out, double min_quality, Set* forbidden) {
  const size_t n = polygon.size();
  if (n < 3) return 0;
  auto P = [&](size_t i) -> const Vec3d& { return points[static_cast<size_t>(polygon[i])]; };
  const Vec3d N = newell(points, polygon);
  auto chord = [&](size_t i, size_t j) {  // cost of the chord between corners i and j
    return forbidden && contains(*forbidden, chord_key(polygon[i], polygon[j])) ? Cost{0, 0.0, 1} : Cost{};
  };
  const size_t first_out = out.size();
  auto finish = [&](int bad) {  // record the chords used
    if (forbidden)
      for (size_t t = first_out; t < out.size(); ++t)
        for (int k = 0; k < 3; ++k) forbidden->insert(chord_key(out[t][k], out[t][(k + 1) % 3]));
    return bad;
  };
  if (n == 3) {
    out.push_back({polygon[0], polygon[1], polygon[2]});
    return finish(triangle_cost(P(0), P(1), P(2), N, min_quality).bad);
  }
  if (n == 4) {
    // Shorter diagonal unless it is bad (cost = (bad triangles, perimeters) as in the programme).
    const Cost a = triangle_cost(P(0), P(1), P(2), N, min_quality) + triangle_cost(P(0), P(2), P(3), N, min_quality) +
                   chord(0, 2);
    const Cost b = triangle_cost(P(0), P(1), P(3), N, min_quality) + triangle_cost(P(1), P(2), P(3), N, min_quality) +
                   chord(1, 3);
    if (b < a) {
      out.push_back({polygon[0], polygon[1], polygon[3]});
      out.push_back({polygon[1], polygon[2], polygon[3]});
      return finish(b.bad);
    }
    out.push_back({polygon[0], polygon[1], polygon[2]});
    out.push_back({polygon[0], polygon[2], polygon[3]});
    return finish(a.bad);
  }
  if (n > kMaxDpCorners) {
    // Fan from the corner whose fan is best (lexicographic cost), deterministic first minimum.
    size_t best = 0;
    Cost best_cost{std::numeric_limits<int>::max(), 0.0, std::numeric_limits<int>::max()};
    for (size_t s = 0; s < n; ++s) {
      Cost c;
      for (size_t k = 1; k + 1 < n; ++k) {
        c = c + triangle_cost(P(s), P((s + k) % n), P((s + k + 1) % n), N, min_quality);
        if (k >= 2) c = c + chord(s, (s + k) % n);
      }
      if (c < best_cost) best_cost = c, best = s;
    }
    for (size_t k = 1; k + 1 < n; ++k)
      out.push_back({polygon[best], polygon[(best + k) % n], polygon[(best + k + 1) % n]});
    return finish(best_cost.bad);
  }
  // cost[i][j]: best triangulation of the sub-polygon i..j (closed by the chord i-j).
  std::vector<Cost> cost(n * n);
  std::vector<int> split(n * n, -1);
  for (size_t gap = 2; gap < n; ++gap) {
    for (size_t i = 0; i + gap < n; ++i) {
      const size_t j = i + gap;
      Cost best{std::numeric_limits<int>::max(), 0.0, std::numeric_limits<int>::max()};
      int best_k = -1;
      for (size_t k = i + 1; k < j; ++k) {
        Cost c = cost[i * n + k] + cost[k * n + j] + triangle_cost(P(i), P(k), P(j), N, min_quality);
        if (best_k < 0 || c < best) best = c, best_k = static_cast<int>(k);
      }
      if (!(i == 0 && j == n - 1)) best = best + chord(i, j);  // i-j closes this sub-polygon
      cost[i * n + j] = best;
      split[i * n + j] = best_k;
    }
  }
  // Reconstruct without recursion.
  std::vector<std::pair<size_t, size_t>> stack{{0, n - 1}};
  while (!stack.empty()) {
    auto [i, j] = stack.back();
    stack.pop_back();
    if (j < i + 2) continue;
    const size_t k = static_cast<size_t>(split[i * n + j]);
    out.push_back({polygon[i], polygon[k], polygon[j]});
    stack.push_back({k, j});
    stack.push_back({i, k});
  }
  return finish(cost[n - 1].bad);
}

}  // namespace

int triangulate_polygon(const std::vector<Vec3d>& points, const std::vector<int>& polygon,
                        std::vector<std::array<int, 3>>& out, double min_quality, ChordSet* forbidden) {
  return triangulate(points, std::span<const int>(polygon), out, min_quality, forbidden);
}

std::vector<Vec3d> vertex_normals(const std::vector<Vec3d>& points,
                                  const std::vector<std::array<int, 3>>& triangles) {
  std::vector<Vec3d> acc(points.size(), Vec3d(0, 0, 0));
  for (const auto& t : triangles) {
    const Vec3d& a = points[static_cast<size_t>(t[0])];
    const Vec3d& b = points[static_cast<size_t>(t[1])];
    const Vec3d& c = points[static_cast<size_t>(t[2])];
    Vec3d fn = OpenMesh::cross(b - a, c - a);
    const double len = fn.norm();
    if (!(len > 0) || !std::isfinite(len)) continue;
    fn /= len;
    const Vec3d* p[3] = {&a, &b, &c};
    for (int k = 0; k < 3; ++k) {
      Vec3d e1 = *p[(k + 1) % 3] - *p[k], e2 = *p[(k + 2) % 3] - *p[k];
      const double l1 = e1.norm(), l2 = e2.norm();
      if (!(l1 > 0) || !(l2 > 0)) continue;
      const double cosang = std::clamp(OpenMesh::dot(e1, e2) / (l1 * l2), -1.0, 1.0);
      acc[static_cast<size_t>(t[k])] += std::acos(cosang) * fn;
    }
  }
  for (auto& n : acc) {
    const double len = n.norm();
    n = (len > 0 && std::isfinite(len)) ? n / len : Vec3d(0, 0, 1);
  }
  return acc;
}

namespace {

/// check_edges over vertex indices in [lo, lo + nb), with bucket entries of type Entry (room for
/// 2 * nb values).
template <class Entry>
EdgeCheck count_edges(const std::vector<std::array<int, 3>>& triangles, int lo, size_t nb) {
  std::vector<size_t> offset;
  assign_large(offset, nb + 1, size_t{0});
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) ++offset[static_cast<size_t>(std::int64_t{std::min(t[k], t[(k + 1) % 3])} - lo) + 1];
  for (size_t i = 1; i <= nb; ++i) offset[i] += offset[i - 1];
  std::vector<size_t> cursor;
  reserve_large(cursor, nb);
  cursor.assign(offset.begin(), offset.end() - 1);
  std::vector<Entry> entry;  // (larger vertex - lo) * 2 + direction
  assign_large(entry, offset[nb], Entry{0});
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const Entry mx = static_cast<Entry>(std::int64_t{std::max(a, b)} - lo);
      entry[cursor[static_cast<size_t>(std::int64_t{std::min(a, b)} - lo)]++] = static_cast<Entry>(mx * 2 + (a < b ? 1 : 0));
    }
  EdgeCheck check;
  for (size_t b = 0; b < nb; ++b) {
    const auto first = entry.begin() + static_cast<std::ptrdiff_t>(offset[b]);
    const auto last = entry.begin() + static_cast<std::ptrdiff_t>(offset[b + 1]);
    std::sort(first, last);
    for (auto i = first; i != last;) {
      auto j = i;
      int fwd = 0;
      while (j != last && (*j >> 1) == (*i >> 1)) fwd += static_cast<int>(*j++ & 1);
      const auto count = j - i;
      if (count == 1) ++check.boundary_edges;
      else if (count > 2) ++check.nonmanifold_edges;
      else if (fwd != 1) ++check.inconsistent_edges;
      i = j;
    }
  }
  return check;
}

}  // namespace

EdgeCheck check_edges(const std::vector<std::array<int, 3>>& triangles) {
  // Undirected edges bucketed by their smaller vertex (a counting sort), each bucket sorted by
  // (larger vertex, direction: 1 if traversed smaller -> larger).
  if (triangles.empty()) return {};
  int lo = triangles[0][0], hi = lo;
  for (const auto& t : triangles)
    for (int v : t) lo = std::min(lo, v), hi = std::max(hi, v);
  const size_t nb = static_cast<size_t>(static_cast<std::int64_t>(hi) - lo) + 1;
  return nb < (size_t{1} << 31) ? count_edges<std::uint32_t>(triangles, lo, nb)
                                : count_edges<std::uint64_t>(triangles, lo, nb);
}

namespace {

/// Polygons as offset + index rows.
struct Polygons {
  std::vector<size_t> offset{0};
  std::vector<int> corners;
  size_t size() const { return offset.size() - 1; }
  std::span<const int> operator[](size_t f) const { return {corners.data() + offset[f], offset[f + 1] - offset[f]}; }
  void close() { offset.push_back(corners.size()); }
};

std::uint64_t directed_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

/// The half-edges of polygons as rows of end vertices by start vertex (a counting sort).
class HalfEdges {
 public:
  HalfEdges(const Polygons& faces, size_t num_vertices) {
    assign_large(offset_, num_vertices + 1, 0);
    assign_large(to_, faces.corners.size(), 0);
    if (faces.corners.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
      throw std::invalid_argument("tessellate: more than 2^31 corners");
    for (int v : faces.corners) ++offset_[static_cast<size_t>(v) + 1];
    for (size_t i = 1; i < offset_.size(); ++i) offset_[i] += offset_[i - 1];
    std::vector<int> cursor(offset_.begin(), offset_.end() - 1);
    for (size_t f = 0; f < faces.size(); ++f) {
      const auto fv = faces[f];
      for (size_t i = 0; i < fv.size(); ++i) to_[cursor[static_cast<size_t>(fv[i])]++] = fv[(i + 1) % fv.size()];
    }
  }
  bool has(int a, int b) const {
    const auto first = to_.begin() + static_cast<std::ptrdiff_t>(offset_[static_cast<size_t>(a)]);
    const auto last = to_.begin() + static_cast<std::ptrdiff_t>(offset_[static_cast<size_t>(a) + 1]);
    return std::find(first, last, b) != last;
  }

 private:
  std::vector<int> offset_;
  std::vector<int> to_;
};

/// The chord set of tessellate: the polygon edges (HalfEdges, either direction) plus the chords
/// the triangulations added (KeySet).
class ChordIndex {
 public:
  ChordIndex(HalfEdges edges, size_t num_faces) : edges_(std::move(edges)), added_(num_faces) {}
  bool contains(std::uint64_t k) const {
    const int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
    return edges_.has(a, b) || edges_.has(b, a) || added_.contains(k);
  }
  void insert(std::uint64_t k) {
    if (!contains(k)) added_.insert(k);
  }

 private:
  HalfEdges edges_;
  KeySet added_;
};
bool contains(const ChordIndex& s, std::uint64_t k) { return s.contains(k); }

/// The chain b -> t1 -> ... -> a of twinless half-edges (`open`, from their start vertex) whose
/// inner vertices lie along the segment a-b (projection strictly inside, distance below a quarter
/// of |ab|, half of it when flagged as T-vertex): b, t1, ..., tm; empty if none.
std::vector<int> t_chain(const std::vector<Vec3d>& pts, const std::vector<char>& t_flag,
                         const std::map<int, std::vector<int>>& open, int a, int b) {
  const Vec3d pa = pts[static_cast<size_t>(a)], pb = pts[static_cast<size_t>(b)];
  const Vec3d ab = pb - pa;
  const double len2 = ab.sqrnorm();
  if (!(len2 > 0)) return {};
  auto on_segment = [&](int v) {
    const Vec3d pv = pts[static_cast<size_t>(v)] - pa;
    const double s = OpenMesh::dot(pv, ab) / len2;
    if (!(s > 0.0 && s < 1.0)) return false;
    const double d2 = (pv - s * ab).sqrnorm();
    const bool flagged = !t_flag.empty() && t_flag[static_cast<size_t>(v)];
    return d2 <= (flagged ? 0.25 : 0.0625) * len2;
  };
  constexpr int kMaxChain = 8;
  std::vector<int> path{b};
  std::vector<size_t> next_child{0};
  while (!path.empty()) {  // depth-first
    const int x = path.back();
    auto it = open.find(x);
    size_t& c = next_child.back();
    if (it == open.end() || c >= it->second.size() || static_cast<int>(path.size()) > kMaxChain) {
      path.pop_back();
      next_child.pop_back();
      continue;
    }
    const int y = it->second[c++];
    if (y == a && path.size() >= 2) return path;
    if (y == a || y == b || std::find(path.begin(), path.end(), y) != path.end() || !on_segment(y)) continue;
    path.push_back(y);
    next_child.push_back(0);
  }
  return {};
}

/// Inserts, into faces whose directed edge a->b has no twin b->a, the vertices of a chain
/// b->t1->...->a of twinless half-edges of other faces lying along the segment a-b.
/// `directed`: the half-edges of `faces`.
std::int64_t insert_t_junctions(const std::vector<Vec3d>& pts, const std::vector<char>& t_flag, Polygons& faces,
                                const HalfEdges& directed) {
  // Twinless half-edges, as adjacency from their start vertex (increasing end vertex).
  std::vector<std::uint64_t> twinless;
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto fv = faces[f];
    for (size_t i = 0; i < fv.size(); ++i) {
      const int a = fv[i], b = fv[(i + 1) % fv.size()];
      if (!directed.has(b, a)) twinless.push_back(directed_key(a, b));
    }
  }
  if (twinless.empty()) return 0;
  std::sort(twinless.begin(), twinless.end());
  std::map<int, std::vector<int>> open;
  for (std::uint64_t k : twinless) open[static_cast<int>(k >> 32)].push_back(static_cast<int>(k & 0xffffffffu));

  std::int64_t inserted = 0;
  Polygons out;
  reserve_large(out.corners, faces.corners.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto fv = faces[f];
    for (size_t i = 0; i < fv.size(); ++i) {
      const int a = fv[i], b = fv[(i + 1) % fv.size()];
      out.corners.push_back(a);
      if (directed.has(b, a)) continue;
      const std::vector<int> found = t_chain(pts, t_flag, open, a, b);
      if (found.empty()) continue;
      // found = b, t1, ..., tm; the face runs a -> tm -> ... -> t1 -> b.
      for (size_t k = found.size() - 1; k >= 1; --k) out.corners.push_back(found[k]);
      inserted += static_cast<std::int64_t>(found.size() - 1);
    }
    out.close();
  }
  faces = std::move(out);
  return inserted;
}

/// The faces with consecutive duplicate corners removed; faces left with < 3 corners dropped.
Polygons clean_faces(const SurfaceMesh& surface, TessellateStats& st) {
  const size_t nv = surface.points.size();
  Polygons faces;
  size_t corners = 0;
  for (const auto& f : surface.faces) corners += f.size();
  reserve_large(faces.corners, corners);
  reserve_large(faces.offset, surface.faces.size() + 1);
  for (size_t fi = 0; fi < surface.faces.size(); ++fi) {
    const size_t start = faces.corners.size();
    for (int v : surface.faces[fi]) {
      if (v < 0 || static_cast<size_t>(v) >= nv)
        throw std::invalid_argument("tessellate: face " + std::to_string(fi) + " has vertex index " +
                                    std::to_string(v) + " out of range [0, " + std::to_string(nv) + ")");
      if (faces.corners.size() == start || faces.corners.back() != v) faces.corners.push_back(v);
    }
    while (faces.corners.size() > start + 1 && faces.corners[start] == faces.corners.back()) faces.corners.pop_back();
    if (faces.corners.size() < start + 3) {
      faces.corners.resize(start);
      ++st.skipped_faces;
      continue;
    }
    faces.close();
  }
  return faces;
}

}  // namespace

TessellateResult tessellate(const SurfaceMesh& surface, const TessellateOptions& options) {
  const size_t nv = surface.points.size();
  if (!surface.normals.empty() && surface.normals.size() != nv)
    throw std::invalid_argument("tessellate: " + std::to_string(surface.normals.size()) +
                                " normals for " + std::to_string(nv) + " points");
  if (!surface.t_vertex.empty() && surface.t_vertex.size() != nv)
    throw std::invalid_argument("tessellate: t_vertex flags do not match the point count");
  for (size_t i = 0; i < nv; ++i)
    if (!finite(surface.points[i]))
      throw std::invalid_argument("tessellate: point " + std::to_string(i) + " is not finite");

  TessellateResult result;
  TessellateStats& st = result.stats;
  st.input_faces = static_cast<std::int64_t>(surface.faces.size());
  Polygons faces = clean_faces(surface, st);
  for (size_t f = 0; f < faces.size(); ++f) {
    const size_t n = faces[f].size();
    if (n == 3) ++st.triangles_in;
    else if (n == 4) ++st.quads;
    else ++st.ngons;
  }
  HalfEdges half_edges(faces, nv);
  if (options.insert_missing_t_vertices) {
    st.inserted_t_vertices = insert_t_junctions(surface.points, surface.t_vertex, faces, half_edges);
    if (st.inserted_t_vertices > 0) half_edges = HalfEdges(faces, nv);
  }

  TriSurface& mesh = result.mesh;
  reserve_large(mesh.points, nv);
  mesh.points.assign(surface.points.begin(), surface.points.end());
  reserve_large(mesh.triangles, faces.corners.size() - 2 * faces.size());
  ChordIndex edges(std::move(half_edges), faces.size());  // every polygon edge: no chord may duplicate one
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto fv = faces[f];
    if (!surface.t_vertex.empty() &&
        std::any_of(fv.begin(), fv.end(), [&](int v) { return surface.t_vertex[static_cast<size_t>(v)] != 0; }))
      ++st.t_vertex_faces;
    st.bad_triangles += triangulate(mesh.points, fv, mesh.triangles, kMinTriangleQuality, &edges);
  }

  // Normals: input (re-normalised) where valid, angle-weighted from the triangles otherwise.
  const bool have_input = surface.normals.size() == nv;
  std::vector<Vec3d> computed;
  reserve_large(mesh.normals, nv);
  mesh.normals.resize(nv);
  for (size_t i = 0; i < nv; ++i) {
    if (have_input) {
      const Vec3d& n = surface.normals[i];
      const double len = n.norm();
      if (finite(n) && len > 1e-300) {
        mesh.normals[i] = n / len;
        continue;
      }
    }
    if (computed.empty()) computed = vertex_normals(mesh.points, mesh.triangles);
    mesh.normals[i] = computed[i];
    ++st.normals_computed;
  }
  return result;
}

}  // namespace qc::gltf

namespace qc::gltf {

std::int64_t ngon_encode(const std::vector<Vec3d>& points, const std::vector<std::vector<int>>& polygons,
                         std::vector<std::array<int, 3>>& out) {
  std::int64_t encoded = 0;
  int prev_first = -1;
  for (const auto& raw : polygons) {
    std::vector<int> poly;
    for (int v : raw)
      if (poly.empty() || poly.back() != v) poly.push_back(v);
    while (poly.size() > 1 && poly.front() == poly.back()) poly.pop_back();
    const size_t n = poly.size();
    if (n < 3) continue;
    const Vec3d N = newell_normal(points, poly);
    size_t best = n;
    Cost best_cost;
    for (size_t s = 0; s < n; ++s) {
      if (poly[s] == prev_first) continue;
      Cost c;
      for (size_t k = 1; k + 1 < n; ++k)
        c = c + triangle_cost(points[static_cast<size_t>(poly[s])],
                              points[static_cast<size_t>(poly[(s + k) % n])],
                              points[static_cast<size_t>(poly[(s + k + 1) % n])], N, 0.02);
      // Prefer the polygon's own first corner unless another start removes bad triangles.
      if (best == n || c.bad < best_cost.bad) best = s, best_cost = c;
    }
    for (size_t k = 1; k + 1 < n; ++k)
      out.push_back({poly[best], poly[(best + k) % n], poly[(best + k + 1) % n]});
    prev_first = poly[best];
    ++encoded;
  }
  return encoded;
}

}  // namespace qc::gltf
