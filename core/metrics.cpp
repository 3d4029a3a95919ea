#include "core/metrics.h"

#include "core/errors.h"
#include "core/geometry.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <thread>

namespace qc {

namespace {

constexpr double kRadToDeg = 180.0 / kPi;  // degrees per radian

struct Dsu {
  std::vector<int> p;
  explicit Dsu(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int a) {
    int r = a;
    while (p[r] != r) r = p[r];
    while (p[a] != r) {
      const int next = p[a];
      p[a] = r;
      a = next;
    }
    return r;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) p[a] = b;
  }
};

/// Unsigned angle at `at` between (prev - at) and (next - at), radians in [0, pi].
double corner_angle(const Vec3d& prev, const Vec3d& at, const Vec3d& next) {
  const Vec3d u = prev - at, v = next - at;
  const double s = OpenMesh::cross(u, v).norm(), c = OpenMesh::dot(u, v);
  if (s == 0.0 && c == 0.0) return 0.0;
  return std::atan2(s, c);
}

/// Newell vector: for a polygon, twice its vector area (|.| = 2 * area when planar).
Vec3d newell(const RawMesh& m, const std::vector<int>& f) {
  Vec3d n(0, 0, 0);
  const Vec3d& o = m.points[f[0]];
  for (size_t i = 1; i + 1 < f.size(); ++i)
    n += OpenMesh::cross(m.points[f[i]] - o, m.points[f[i + 1]] - o);
  return n;
}

inline std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
inline double unit_double(std::uint64_t& state) { return (splitmix64(state) >> 11) * 0x1.0p-53; }

int thread_count(const QualityOptions& o, size_t work) {
  int t = o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency());
  t = std::max(1, std::min(t, 64));
  if (work < 20000) t = 1;
  return t;
}

/// Distances from each point to the surface of `index`, in parallel over contiguous ranges
/// (each result slot is written by exactly one thread: deterministic).
std::vector<double> distances(const std::vector<Vec3d>& pts, const SurfaceIndex& index, int threads) {
  std::vector<double> d(pts.size());
  auto work = [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) d[i] = index.closest(pts[i]).distance;
  };
  if (threads <= 1) {
    work(0, pts.size());
    return d;
  }
  std::vector<std::thread> pool;
  const size_t chunk = (pts.size() + threads - 1) / threads;
  for (int t = 0; t < threads; ++t) {
    const size_t b = std::min(pts.size(), t * chunk), e = std::min(pts.size(), b + chunk);
    pool.emplace_back(work, b, e);
  }
  for (auto& th : pool) th.join();
  return d;
}

}  // namespace

std::vector<Vec3d> sample_triangles(const std::vector<std::array<Vec3d, 3>>& tris, long n, std::uint64_t seed) {
  std::vector<Vec3d> out;
  if (n <= 0 || tris.empty()) return out;
  std::vector<double> area(tris.size());
  double total = 0;
  for (size_t t = 0; t < tris.size(); ++t) {
    area[t] = 0.5 * OpenMesh::cross(tris[t][1] - tris[t][0], tris[t][2] - tris[t][0]).norm();
    if (!std::isfinite(area[t])) area[t] = 0;
    total += area[t];
  }
  if (!(total > 0)) return out;
  out.reserve(static_cast<size_t>(n));
  double cum = 0;
  long prev = 0;
  const double golden = 0.6180339887498949;
  for (size_t t = 0; t < tris.size(); ++t) {
    cum += area[t];
    long upto = t + 1 == tris.size() ? n : std::min(n, std::lround(static_cast<double>(n) * cum / total));
    const long k = std::max(0L, upto - prev);
    prev = std::max(prev, upto);
    if (k == 0 || area[t] == 0) continue;
    std::uint64_t state = seed * 0xD1B54A32D192ED03ull + static_cast<std::uint64_t>(t);
    const double ru = unit_double(state), rv = unit_double(state);
    const auto& [a, b, c] = tris[t];
    for (long i = 0; i < k; ++i) {
      const double u = (static_cast<double>(i) + ru) / static_cast<double>(k);  // stratified
      double v = rv + golden * static_cast<double>(i);
      v -= std::floor(v);
      const double s = std::sqrt(u);  // area-preserving square -> triangle map
      out.push_back(a * (1.0 - s) + b * (s * (1.0 - v)) + c * (s * v));
    }
  }
  return out;
}

namespace {

/// The steps of compute_quality, one method each, run in order by run(); each reads what the
/// earlier ones left in the members.
struct QualityPass {
  struct Edge { int a, b, count; };
  const RawMesh& m;
  const QualityOptions& options;
  QualityReport& r;
  long nv = 0;
  double area_eps = 0;
  std::vector<std::vector<int>> good;  // faces with repeated indices removed, >= 3 left
  std::vector<Edge> edges;             // undirected edges of the good faces, with face counts
  std::vector<char> used, on_bad_edge, on_boundary;
  std::vector<int> valence;
  Dsu bdsu{0};                         // boundary edges' components (boundary loops)
  std::vector<Vec3d> vnormal;          // per vertex: sum of the incident good faces' Newell vectors
  std::vector<double> max_corner;      // per vertex: its widest tangent-plane corner (degrees)
  std::vector<char> is_t;

  QualityPass(const RawMesh& mesh, const QualityOptions& o, QualityReport& report) : m(mesh), options(o), r(report) {}

  void run() {
    check_indices_and_bbox();
    count_faces();
    count_duplicate_faces();
    build_edges();
    edge_statistics();
    components_and_genus();
    corner_angles();
    classify_vertices();
    count_t_quads();
  }

  /// Indices in range (else InputError); bounding box of all declared vertices.
  void check_indices_and_bbox() {
    nv = static_cast<long>(m.points.size());
    r.vertices = nv;
    r.faces = static_cast<long>(m.faces.size());
    for (size_t fi = 0; fi < m.faces.size(); ++fi)
      for (int v : m.faces[fi])
        if (v < 0 || v >= nv)
          throw InputError(m.source, fi < m.face_lines.size() ? m.face_lines[fi] : 0,
                           "vertex index " + std::to_string(v) + " out of range [0, " + std::to_string(nv) + ")");

    // Bounding box of all declared vertices (mesh_stats.py's "scale" and "diag").
    Vec3d lo(0, 0, 0), hi(0, 0, 0);
    if (nv > 0) {
      lo = hi = m.points[0];
      for (const auto& p : m.points) {
        lo.minimize(p);
        hi.maximize(p);
      }
    }
    r.bbox_diagonal = (hi - lo).norm();
    area_eps = 1e-14 * r.bbox_diagonal * r.bbox_diagonal;
  }

  /// Face sizes, degenerate faces, good faces (repeated indices removed, >= 3 left).
  void count_faces() {
    good.reserve(m.faces.size());
    for (const auto& f : m.faces) {
      const size_t k = f.size();
      if (k == 3) ++r.triangles;
      else if (k == 4) ++r.quads;
      else if (k >= 5) ++r.ngons;
      std::vector<int> g;
      g.reserve(k);
      for (int v : f)
        if (std::find(g.begin(), g.end(), v) == g.end()) g.push_back(v);
      if (g.size() < k || k < 3) {
        ++r.degenerate_faces;  // repeated index (or fewer than 3 indices)
        if (g.size() < 3) continue;
      } else if (newell(m, g).norm() <= area_eps) {
        ++r.degenerate_faces;  // zero area (kept for topology, as mesh_stats.py)
      }
      good.push_back(std::move(g));
    }
    r.quad_pct = r.faces ? 100.0 * static_cast<double>(r.quads) / static_cast<double>(r.faces) : 0.0;
  }

  /// Faces with the same index set as another one.
  void count_duplicate_faces() {
    std::vector<std::vector<int>> keys;
    keys.reserve(m.faces.size());
    for (const auto& f : m.faces) {
      auto s = f;
      std::sort(s.begin(), s.end());
      keys.push_back(std::move(s));
    }
    std::sort(keys.begin(), keys.end());
    r.duplicate_faces = static_cast<long>(keys.size() - (std::unique(keys.begin(), keys.end()) - keys.begin()));
  }

  /// Edge map: sorted (lo, hi) keys of all half-edges of the good faces.
  void build_edges() {
    const std::uint64_t base = static_cast<std::uint64_t>(nv) + 1;
    std::vector<std::uint64_t> he;
    for (const auto& f : good)
      for (size_t j = 0; j < f.size(); ++j) {
        const std::uint64_t a = static_cast<std::uint64_t>(f[j]), b = static_cast<std::uint64_t>(f[(j + 1) % f.size()]);
        he.push_back(std::min(a, b) * base + std::max(a, b));
      }
    std::sort(he.begin(), he.end());
    for (size_t i = 0; i < he.size();) {
      size_t j = i;
      while (j < he.size() && he[j] == he[i]) ++j;
      edges.push_back({static_cast<int>(he[i] / base), static_cast<int>(he[i] % base), static_cast<int>(j - i)});
      i = j;
    }
    r.edges = static_cast<long>(edges.size());
  }

  /// Valences, boundary and non-manifold edges, edge-length variation, unreferenced vertices.
  void edge_statistics() {
    used.assign(static_cast<size_t>(nv), 0);
    on_bad_edge.assign(static_cast<size_t>(nv), 0);
    valence.assign(static_cast<size_t>(nv), 0);
    for (const auto& f : good)
      for (int v : f) used[v] = 1;
    bdsu = Dsu(static_cast<size_t>(nv));
    on_boundary.assign(static_cast<size_t>(nv), 0);
    double len_sum = 0, len_sq = 0;
    for (const Edge& e : edges) {
      ++valence[e.a];
      ++valence[e.b];
      if (e.count != 2) on_bad_edge[e.a] = on_bad_edge[e.b] = 1;
      if (e.count == 1) {
        ++r.boundary_edges;
        bdsu.unite(e.a, e.b);
        on_boundary[e.a] = on_boundary[e.b] = 1;
      }
      if (e.count > 2) ++r.nonmanifold_edges;
      const double l = (m.points[e.a] - m.points[e.b]).norm();
      len_sum += l;
      len_sq += l * l;
    }
    if (!edges.empty()) {
      const double ne = static_cast<double>(edges.size());
      const double mean = len_sum / ne;
      const double var = std::max(0.0, len_sq / ne - mean * mean);
      r.edge_length_cv = mean > 0 ? std::sqrt(var) / mean : QualityReport::kNaN;
    }
    r.unreferenced_vertices = nv - std::count(used.begin(), used.end(), 1);
  }

  /// Components (vertices connected through faces) and per-component Euler characteristic.
  void components_and_genus() {
    Dsu dsu(static_cast<size_t>(nv));
    for (const auto& f : good)
      for (size_t j = 1; j < f.size(); ++j) dsu.unite(f[0], f[j]);
    std::vector<int> comp(static_cast<size_t>(nv), -1);
    std::vector<int> root_comp(static_cast<size_t>(nv), -1);
    int nc = 0;
    for (int v = 0; v < nv; ++v) {
      if (!used[v]) continue;
      const int root = dsu.find(v);
      if (root_comp[root] < 0) root_comp[root] = nc++;
      comp[v] = root_comp[root];
    }
    r.components = nc;
    std::vector<long> cV(nc, 0), cE(nc, 0), cF(nc, 0), cB(nc, 0);
    for (int v = 0; v < nv; ++v)
      if (used[v]) ++cV[comp[v]];
    for (const Edge& e : edges) ++cE[comp[e.a]];
    for (const auto& f : good) ++cF[comp[f[0]]];
    std::vector<char> loop_seen(static_cast<size_t>(nv), 0);
    for (int v = 0; v < nv; ++v) {
      if (!on_boundary[v]) continue;
      const int root = bdsu.find(v);
      if (!loop_seen[root]) {
        loop_seen[root] = 1;
        ++r.boundary_loops;
        ++cB[comp[v]];
      }
    }
    r.genus = 0;
    for (int c = 0; c < nc; ++c) {
      const long chi = cV[c] - cE[c] + cF[c];
      const double g = static_cast<double>(2 - chi - cB[c]) / 2.0;
      r.genus_per_component.push_back(g);
      r.genus += g;
    }
    std::sort(r.genus_per_component.begin(), r.genus_per_component.end(), std::greater<double>());
  }

  /// A corner's angle (degrees, unsigned) for the T-vertex test, measured in the vertex's tangent
  /// plane (normal: sum of the incident faces' Newell vectors), as post-processing does (§3.4.1): a
  /// straight edge chain on a curved surface bends in 3D by about edge length × curvature (a
  /// T-vertex on a 12-segment cylinder has a 3D corner of 150°). No normal: the 3D angle.
  double tangent_corner_deg(int prev, int at, int next) const {
    Vec3d n = vnormal[static_cast<size_t>(at)];
    const double nl = n.norm();
    if (!(nl > 0)) return corner_angle(m.points[prev], m.points[at], m.points[next]) * kRadToDeg;
    const double a = corner_angle_in_plane(m.points[prev], m.points[at], m.points[next], n / nl) * kRadToDeg;
    return std::min(a, 360.0 - a);  // unsigned, as the 3D angle was
  }

  /// Corner angles: per-vertex maximum (T-vertex test) and quad metrics.
  void corner_angles() {
    vnormal.assign(static_cast<size_t>(nv), Vec3d(0, 0, 0));
    for (const auto& f : good) {
      const Vec3d n = newell(m, f);
      for (int v : f) vnormal[static_cast<size_t>(v)] += n;
    }
    max_corner.assign(static_cast<size_t>(nv), 0.0);
    double dev_sum = 0, planar_sum = 0, sj_sum = 0, sj_min = std::numeric_limits<double>::infinity();
    long quad_corners = 0;
    for (const auto& f : good) {
      const size_t k = f.size();
      for (size_t j = 0; j < k; ++j)
        max_corner[f[j]] = std::max(max_corner[f[j]], tangent_corner_deg(f[(j + k - 1) % k], f[j], f[(j + 1) % k]));
    }
    for (const auto& f : m.faces) {
      if (f.size() != 4) continue;
      bool valid = f[0] != f[1] && f[0] != f[2] && f[0] != f[3] && f[1] != f[2] && f[1] != f[3] && f[2] != f[3];
      std::array<Vec3d, 4> p;
      for (int j = 0; j < 4 && valid; ++j) p[j] = m.points[f[j]];
      for (int j = 0; j < 4 && valid; ++j) valid = (p[(j + 1) % 4] - p[j]).sqrnorm() > 0.0;
      if (!valid) continue;
      // average normal: sum of the four corner cross products (the quad's plane normal when planar)
      Vec3d n(0, 0, 0);
      std::array<Vec3d, 4> cr;
      for (int j = 0; j < 4; ++j) {
        cr[j] = OpenMesh::cross(p[(j + 1) % 4] - p[j], p[(j + 3) % 4] - p[j]);
        n += cr[j];
      }
      const double nl = n.norm();
      double angle_sum = 0, sj = std::numeric_limits<double>::infinity();
      for (int j = 0; j < 4; ++j) {
        const double ang = corner_angle(p[(j + 3) % 4], p[j], p[(j + 1) % 4]) * kRadToDeg;
        angle_sum += ang;
        dev_sum += std::abs(ang - 90.0);
        ++quad_corners;
        const double l1 = (p[(j + 1) % 4] - p[j]).norm(), l2 = (p[(j + 3) % 4] - p[j]).norm();
        const double jac = nl > 0 ? OpenMesh::dot(cr[j], n) / (nl * l1 * l2) : 0.0;
        sj = std::min(sj, jac);
      }
      planar_sum += 360.0 - angle_sum;
      sj_sum += sj;
      sj_min = std::min(sj_min, sj);
      ++r.valid_quads;
    }
    if (r.valid_quads > 0) {
      const double q = static_cast<double>(r.valid_quads);
      r.angle_dev_deg = dev_sum / static_cast<double>(quad_corners);
      r.planarity_deg = planar_sum / q;
      r.scaled_jacobian_min = sj_min;
      r.scaled_jacobian_mean = sj_sum / q;
    }
  }

  /// Interior vertices, T-vertices, irregular vertices.
  void classify_vertices() {
    long regular_or_irregular = 0;
    if (options.vertex_classes) r.vertex_class.assign(static_cast<size_t>(nv), kVertexOther);
    is_t.assign(static_cast<size_t>(nv), 0);
    for (int v = 0; v < nv; ++v) {
      if (!used[v] || on_bad_edge[v]) continue;
      ++r.interior_vertices;
      if (valence[v] == 3 && max_corner[v] > options.t_vertex_angle_deg) {
        ++r.t_vertices;
        is_t[v] = 1;
        if (options.vertex_classes) r.vertex_class[v] = kVertexT;
        continue;
      }
      ++regular_or_irregular;
      if (valence[v] != 4) {
        ++r.irregular_vertices;
        if (options.vertex_classes) r.vertex_class[v] = kVertexIrregular;
      }
    }
    r.irregular_pct = regular_or_irregular
                          ? 100.0 * static_cast<double>(r.irregular_vertices) / static_cast<double>(regular_or_irregular)
                          : 0.0;
  }

  /// T-quads: faces of k >= 5 indices whose k - 4 extra corners are T-vertex corners (the vertex is
  /// a T-vertex and this corner is its flat one). Geometrically quads, as the paper counts them.
  void count_t_quads() {
    for (const auto& f : good) {
      const size_t k = f.size();
      if (k < 5) continue;
      size_t flat = 0;
      for (size_t j = 0; j < k; ++j)
        if (is_t[f[j]] && tangent_corner_deg(f[(j + k - 1) % k], f[j], f[(j + 1) % k]) > options.t_vertex_angle_deg)
          ++flat;
      if (k - flat == 4) ++r.t_quads;
    }
    r.quad_pct_with_t =
        r.faces ? 100.0 * static_cast<double>(r.quads + r.t_quads) / static_cast<double>(r.faces) : 0.0;
  }
};

}  // namespace

QualityReport compute_quality(const RawMesh& m, const QualityOptions& options) {
  QualityReport r;
  QualityPass(m, options, r).run();
  return r;
}

namespace {

struct SideStats {
  double max = QualityReport::kNaN, rms = QualityReport::kNaN;
  Vec3d at{QualityReport::kNaN, QualityReport::kNaN, QualityReport::kNaN};  // where max is attained
  long count = 0;
};

/// Distances from the area samples and the vertices of one surface to the other surface's index.
SideStats one_sided(const std::vector<Vec3d>& samples, const std::vector<Vec3d>& verts, const SurfaceIndex& other,
                    int threads) {
  SideStats s;
  if (other.num_triangles() == 0 || (samples.empty() && verts.empty())) return s;
  const auto ds = distances(samples, other, threads);
  const auto dv = distances(verts, other, threads);
  double mx = -1, sq = 0;
  for (size_t i = 0; i < ds.size(); ++i) {
    if (ds[i] > mx) {
      mx = ds[i];
      s.at = samples[i];
    }
    sq += ds[i] * ds[i];
  }
  for (size_t i = 0; i < dv.size(); ++i)
    if (dv[i] > mx) {
      mx = dv[i];
      s.at = verts[i];
    }
  if (ds.empty())  // no area (all degenerate): RMS over the vertices
    for (double d : dv) sq += d * d;
  s.max = mx;
  s.rms = std::sqrt(sq / static_cast<double>(ds.empty() ? dv.size() : ds.size()));
  s.count = static_cast<long>(ds.size() + dv.size());
  return s;
}

}  // namespace

void compare_to_reference(const RawMesh& m, const SurfaceIndex& ref, QualityReport* report,
                          const QualityOptions& options) {
  QualityReport& r = *report;
  r.has_reference = true;
  const long nv = static_cast<long>(m.points.size());
  // The mesh's own surface: fan triangles of every face (repeated indices removed, >= 3 left),
  // as an unconnected triangle soup so that non-manifold input needs no repair.
  std::vector<std::array<Vec3d, 3>> tris;
  std::vector<char> used(static_cast<size_t>(nv), 0);
  TriMesh soup;
  long flipped = 0, oriented = 0;
  for (const auto& f : m.faces) {
    std::vector<int> g;
    for (int v : f)
      if (v >= 0 && v < nv && std::find(g.begin(), g.end(), v) == g.end()) g.push_back(v);
    if (g.size() < 3) continue;
    for (int v : g) used[v] = 1;
    for (size_t j = 1; j + 1 < g.size(); ++j) {
      tris.push_back({m.points[g[0]], m.points[g[j]], m.points[g[j + 1]]});
      soup.add_face(soup.add_vertex(m.points[g[0]]), soup.add_vertex(m.points[g[j]]), soup.add_vertex(m.points[g[j + 1]]));
    }
  }
  std::vector<Vec3d> mesh_verts, ref_verts;
  for (long v = 0; v < nv; ++v)
    if (used[v]) mesh_verts.push_back(m.points[v]);
  const TriMesh& rm = ref.mesh();
  std::vector<std::array<Vec3d, 3>> ref_tris;
  std::vector<char> ref_used(rm.n_vertices(), 0);
  for (FaceHandle f : rm.faces()) {
    ref_tris.push_back(ref.triangle(f));
    for (VertexHandle v : rm.fv_range(f)) ref_used[v.idx()] = 1;
  }
  for (VertexHandle v : rm.vertices())
    if (ref_used[v.idx()]) ref_verts.push_back(rm.point(v));

  const SurfaceIndex mesh_index(soup);
  const auto mesh_samples = sample_triangles(tris, options.samples, options.seed);
  const auto ref_samples = sample_triangles(ref_tris, options.samples, options.seed + 1);
  const int threads = thread_count(options, mesh_samples.size() + ref_samples.size());
  const SideStats to = one_sided(mesh_samples, mesh_verts, ref, threads);
  const SideStats from = one_sided(ref_samples, ref_verts, mesh_index, threads);

  const double diag = (ref.bbox_max() - ref.bbox_min()).norm();
  r.reference_bbox_diagonal = ref.num_triangles() ? diag : QualityReport::kNaN;
  const double scale = diag > 0 ? 100.0 / diag : QualityReport::kNaN;
  r.hausdorff_to_ref_pct = to.max * scale;
  r.hausdorff_from_ref_pct = from.max * scale;
  r.hausdorff_to_ref_at = to.at;
  r.hausdorff_from_ref_at = from.at;
  r.rms_to_ref_pct = to.rms * scale;
  r.rms_from_ref_pct = from.rms * scale;
  r.hausdorff_pct = std::max(r.hausdorff_to_ref_pct, r.hausdorff_from_ref_pct);
  r.rms_pct = std::max(r.rms_to_ref_pct, r.rms_from_ref_pct);
  if (std::isnan(r.hausdorff_to_ref_pct) || std::isnan(r.hausdorff_from_ref_pct)) r.hausdorff_pct = r.rms_pct = QualityReport::kNaN;
  r.samples_mesh = to.count;
  r.samples_reference = from.count;

  // Flipped faces: the face's (Newell) normal against the normal of the reference triangle
  // closest to the face centroid (flipped_against, surface_index.h).
  if (ref.num_triangles() > 0) {
    // per face: -1 not tested, 0 agrees, 1 flipped (parallel over contiguous face ranges)
    std::vector<signed char> state(m.faces.size(), -1);
    auto work = [&](size_t b, size_t e) {
      std::vector<int> g;
      std::vector<Vec3d> p;
      for (size_t fi = b; fi < e; ++fi) {
        g.clear();
        for (int v : m.faces[fi])
          if (v >= 0 && v < nv && std::find(g.begin(), g.end(), v) == g.end()) g.push_back(v);
        p.clear();
        for (int v : g) p.push_back(m.points[v]);
        state[fi] = static_cast<signed char>(flipped_against(ref, p));
      }
    };
    const int ft = thread_count(options, m.faces.size());
    std::vector<std::thread> pool;
    const size_t chunk = (m.faces.size() + ft - 1) / ft;
    for (int t = 0; t < ft; ++t) {
      const size_t b = std::min(m.faces.size(), t * chunk), e = std::min(m.faces.size(), b + chunk);
      pool.emplace_back(work, b, e);
    }
    for (auto& th : pool) th.join();
    for (size_t fi = 0; fi < state.size(); ++fi) {
      oriented += state[fi] >= 0;
      if (state[fi] != 1) continue;
      ++flipped;
      if (static_cast<int>(r.flipped_faces_at.size()) >= QualityReport::kMaxFlippedListed) continue;
      Vec3d c(0, 0, 0);
      for (int v : m.faces[fi]) c += m.points[v];
      r.flipped_faces_at.push_back(c / static_cast<double>(m.faces[fi].size()));
    }
  }
  r.flipped_pct = oriented ? 100.0 * static_cast<double>(flipped) / static_cast<double>(oriented) : QualityReport::kNaN;
}

QualityReport compute_quality(const RawMesh& mesh, const SurfaceIndex& reference, const QualityOptions& options) {
  QualityReport r = compute_quality(mesh, options);
  compare_to_reference(mesh, reference, &r, options);
  return r;
}

namespace {
std::string fmt(double x, int prec) {
  if (!std::isfinite(x)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(prec) << x;
  return s.str();
}
std::string genus_text(const QualityReport& r) {
  std::string s = fmt(r.genus, r.genus == std::floor(r.genus) ? 0 : 1);
  if (r.genus_per_component.size() > 1) {
    // compact per-component list: value x count, in decreasing order
    s += "  (";
    for (size_t i = 0; i < r.genus_per_component.size();) {
      size_t j = i;
      while (j < r.genus_per_component.size() && r.genus_per_component[j] == r.genus_per_component[i]) ++j;
      if (i) s += ", ";
      const double g = r.genus_per_component[i];
      s += fmt(g, g == std::floor(g) ? 0 : 1) + "x" + std::to_string(j - i);
      i = j;
    }
    s += ")";
  }
  return s;
}
}  // namespace

std::string format_table(const QualityReport& r) {
  std::vector<std::pair<std::string, std::string>> rows = {
      {"vertices", std::to_string(r.vertices)},
      {"faces", std::to_string(r.faces)},
      {"quads", std::to_string(r.quads) + "  (" + fmt(r.quad_pct, 2) + " %)"},
      {"triangles", std::to_string(r.triangles)},
      {"ngons", std::to_string(r.ngons)},
      {"t_quads", std::to_string(r.t_quads) + "  (quads incl. T-quads " + fmt(r.quad_pct_with_t, 2) + " %)"},
      {"angle_dev_deg", fmt(r.angle_dev_deg, 3)},
      {"planarity_deg", fmt(r.planarity_deg, 3)},
      {"t_vertices", std::to_string(r.t_vertices)},
      {"irregular_vertices", std::to_string(r.irregular_vertices) + "  (" + fmt(r.irregular_pct, 2) + " %)"},
      {"boundary_loops", std::to_string(r.boundary_loops)},
      {"components", std::to_string(r.components)},
      {"genus", genus_text(r)},
      {"nonmanifold_edges", std::to_string(r.nonmanifold_edges)},
      {"degenerate_faces", std::to_string(r.degenerate_faces)},
      {"edge_length_cv", fmt(r.edge_length_cv, 4)},
      {"scaled_jacobian_min", fmt(r.scaled_jacobian_min, 4)},
      {"scaled_jacobian_mean", fmt(r.scaled_jacobian_mean, 4)},
  };
  if (r.has_reference) {
    rows.push_back({"hausdorff_pct", fmt(r.hausdorff_pct, 4) + "  (to ref " + fmt(r.hausdorff_to_ref_pct, 4) +
                                         ", from ref " + fmt(r.hausdorff_from_ref_pct, 4) + ")"});
    rows.push_back({"rms_pct", fmt(r.rms_pct, 4) + "  (to ref " + fmt(r.rms_to_ref_pct, 4) + ", from ref " +
                                   fmt(r.rms_from_ref_pct, 4) + ")"});
    std::string flipped = fmt(r.flipped_pct, 2);
    if (!r.flipped_faces_at.empty()) {
      const Vec3d& c = r.flipped_faces_at.front();
      std::ostringstream at;
      at << std::setprecision(6) << "  (first at " << c[0] << " " << c[1] << " " << c[2] << ")";
      flipped += at.str();
    }
    rows.push_back({"flipped_pct", flipped});
  }
  size_t w = 0;
  for (const auto& [k, v] : rows) w = std::max(w, k.size());
  std::string out;
  for (const auto& [k, v] : rows) out += k + std::string(w - k.size() + 2, ' ') + v + "\n";
  return out;
}

}  // namespace qc
