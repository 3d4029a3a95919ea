// Catmark limit masks (see limit.h).
#include "subdiv/limit.h"

#include "core/constants.h"
#include "core/geometry.h"
#include "core/parallel.h"
#include "subdiv/cage.h"
#include "subdiv/level_tables.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <unordered_map>

namespace qc {
namespace {


struct Hood {
  Vec3d v;
  std::vector<Vec3d> e;   // other end of each incident edge, ordered
  std::vector<Vec3d> f;   // vertex opposite v in each incident face, ordered
  std::vector<float> s;   // sharpness of each incident edge
};

// The same incidences from either level form (per-face vectors or flat tables).
std::span<const int> vert_edges(const SubdivLevel& L, int v) { return L.vert_edges[v]; }
std::span<const int> vert_edges(const LevelTables& L, int v) { return L.ve(v); }
std::span<const int> vert_faces(const SubdivLevel& L, int v) { return L.vert_faces[v]; }
std::span<const int> vert_faces(const LevelTables& L, int v) { return L.vf(v); }
std::span<const int> face_verts(const SubdivLevel& L, int f) { return L.faces[f]; }
std::span<const int> face_verts(const LevelTables& L, int f) { return L.fv(f); }
std::span<const char> face_t(const SubdivLevel& L, int f) { return L.face_t[f]; }
std::span<const char> face_t(const LevelTables& L, int f) { return L.ft(f); }

template <class Level>
Vec3d opposite_in_face(const Level& L, int f, int v) {
  const auto fv = face_verts(L, f);
  const auto ft = face_t(L, f);
  if (std::find(ft.begin(), ft.end(), 1) == ft.end()) {  // common case
    int n = static_cast<int>(fv.size());
    int j = static_cast<int>(std::find(fv.begin(), fv.end(), v) - fv.begin());
    return j < n ? L.points[fv[(j + 2) % n]] : L.points[v];
  }
  std::vector<int> g;
  for (size_t i = 0; i < fv.size(); ++i)
    if (!ft[i]) g.push_back(fv[i]);
  int n = static_cast<int>(g.size());
  int j = static_cast<int>(std::find(g.begin(), g.end(), v) - g.begin());
  if (j >= n) return L.points[v];
  return L.points[g[(j + 2) % n]];
}

/// Fills h (its vectors reused) with v's neighbourhood, starting at incident edge/face `rotation`.
template <class Level>
void gather(const Level& L, int v, int rotation, Hood& h) {
  h.v = L.points[v];
  h.e.clear();
  h.f.clear();
  h.s.clear();
  const auto ve = vert_edges(L, v);
  const auto vf = vert_faces(L, v);
  const int ne = static_cast<int>(ve.size()), nf = static_cast<int>(vf.size());
  for (int i = 0; i < ne; ++i) {
    int e = ve[(i + rotation) % ne];
    int o = L.edges[e][0] == v ? L.edges[e][1] : L.edges[e][0];
    h.e.push_back(L.points[o]);
    h.s.push_back(L.edge_sharpness[e]);
  }
  for (int i = 0; i < nf; ++i) h.f.push_back(opposite_in_face(L, vf[(i + rotation) % nf], v));
}

Vec3d position(const Hood& h, VertexRule r) {
  const int ne = static_cast<int>(h.e.size()), nf = static_cast<int>(h.f.size());
  if (r == VertexRule::Smooth || r == VertexRule::Dart) {
    const int n = nf;
    if (n == 2 || n == 0 || ne != nf) return h.v;
    double fw, ew, vw;
    if (n == 4) {
      fw = 1.0 / 36.0, ew = 1.0 / 9.0, vw = 4.0 / 9.0;
    } else {
      double N = n;
      fw = 1.0 / (N * (N + 5.0));
      ew = 4.0 * fw;
      vw = 1.0 - N * (ew + fw);
    }
    Vec3d p(0, 0, 0);
    for (int i = 0; i < n; ++i) p += fw * h.f[i];
    for (int i = 0; i < n; ++i) p += ew * h.e[i];
    return p + vw * h.v;
  }
  if (r == VertexRule::Crease) {
    int ends[2];
    sdc::crease_ends(h.s.data(), ne, ends);
    return (1.0 / 6.0) * h.e[ends[0]] + (1.0 / 6.0) * h.e[ends[1]] + (2.0 / 3.0) * h.v;
  }
  return h.v;
}

bool tangents(const Hood& h, VertexRule r, Vec3d& t1, Vec3d& t2) {
  const int ne = static_cast<int>(h.e.size()), nf = static_cast<int>(h.f.size());
  t1 = t2 = Vec3d(0, 0, 0);
  auto corner = [&]() {
    if (ne < 2) return false;
    t1 = h.e[0] - h.v;
    t2 = h.e[1] - h.v;
    return true;
  };
  if (r == VertexRule::Smooth || r == VertexRule::Dart) {
    const int n = nf;
    if (n == 2) return corner();
    if (n < 3 || ne != nf) return false;
    if (n == 4) {
      t1 = 4.0 * (h.e[0] - h.e[2]) + (h.f[0] - h.f[1] - h.f[2] + h.f[3]);
      t2 = 4.0 * (h.e[1] - h.e[3]) + (h.f[0] + h.f[1] - h.f[2] - h.f[3]);
      return true;
    }
    double theta = 2.0 * kPi / n;
    double ct = std::cos(theta), ch = std::cos(theta * 0.5);
    double lambda = (5.0 / 16.0) + (1.0 / 16.0) * (ct + ch * std::sqrt(2.0 * (9.0 + ct)));
    double fscale = 1.0 / (4.0 * lambda - 1.0);
    std::vector<double> ew(n), fw(n);
    for (int i = 0; i < n; ++i) {
      double ci = std::cos(i * theta), ci1 = std::cos((i + 1) * theta);
      ew[i] = 4.0 * ci;
      fw[i] = fscale * (ci + ci1);
    }
    for (int i = 0; i < n; ++i) {
      t1 += ew[i] * h.e[i] + fw[i] * h.f[i];
      int j = (i + n - 1) % n;  // tan2 is tan1 rotated by one
      t2 += ew[j] * h.e[i] + fw[j] * h.f[i];
    }
    return true;
  }
  if (r == VertexRule::Crease) {
    int c[2];
    sdc::crease_ends(h.s.data(), ne, c);
    t1 = 0.5 * (h.e[c[0]] - h.e[c[1]]);
    int interior = c[1] - c[0] - 1;
    if (interior == 1) {
      t2 = (-4.0 / 6.0) * h.v + (-1.0 / 6.0) * h.e[c[0]] + (4.0 / 6.0) * h.e[c[0] + 1] +
           (-1.0 / 6.0) * h.e[c[1]];
      if (c[0] + 1 < nf) t2 += (1.0 / 6.0) * (h.f[c[0]] + h.f[c[0] + 1]);
    } else if (interior > 1) {
      double k = interior + 1;
      double theta = kPi / k;
      double ct = std::cos(theta), st = std::sin(theta);
      double denom = 1.0 / (k * (3.0 + ct));
      double R = (ct + 1.0) / st;
      double vw = 4.0 * R * (ct - 1.0);
      double cw = -R * (1.0 + 2.0 * ct);
      t2 = (vw * denom) * h.v + (cw * denom) * (h.e[c[0]] + h.e[c[1]]);
      if (c[0] < nf) t2 += (st * denom) * h.f[c[0]];
      double si = 0.0, si1 = st;
      for (int i = 1; i < k; ++i) {
        si = si1;
        si1 = std::sin((i + 1) * theta);
        t2 += (4.0 * si * denom) * h.e[c[0] + i];
        if (c[0] + i < nf) t2 += ((si + si1) * denom) * h.f[c[0] + i];
      }
    } else {
      t2 = -6.0 * h.v + 3.0 * (h.e[c[0]] + h.e[c[1]]);
    }
    return true;
  }
  return corner();
}

/// The unit Newell normal of v's whole fan. The terms of newell_normal (core/geometry.h) are
/// accumulated edge by edge into one sum over all faces; a sum of per-face newell_normal calls
/// would round differently.
template <class Level>
Vec3d face_normal_fallback(const Level& L, int v) {
  Vec3d n(0, 0, 0);
  for (int f : vert_faces(L, v)) {
    const auto fv = face_verts(L, f);
    for (size_t i = 0; i < fv.size(); ++i) {
      const Vec3d& a = L.points[fv[i]];
      const Vec3d& b = L.points[fv[(i + 1) % fv.size()]];
      n += Vec3d((a[1] - b[1]) * (a[2] + b[2]), (a[2] - b[2]) * (a[0] + b[0]), (a[0] - b[0]) * (a[1] + b[1]));
    }
  }
  double len = n.norm();
  return len > 0 ? n / len : Vec3d(0, 0, 1);
}

struct VertexLimit {
  Vec3d position, normal, t1{0, 0, 0}, t2{0, 0, 0};
  bool defined = false;  // normal from the limit tangents
};

template <class Level>
VertexLimit eval_vertex(const Level& L, int v, Hood& h) {
  VertexLimit out;
  if (vert_edges(L, v).empty()) {
    out.position = L.points[v];
    out.normal = face_normal_fallback(L, v);
    return out;
  }
  gather(L, v, 0, h);
  out.position = position(h, L.rule[v]);
  Vec3d t1, t2;
  bool ok = L.vert_ordered[v] && tangents(h, L.rule[v], t1, t2);
  Vec3d n = ok ? OpenMesh::cross(t1, t2) : Vec3d(0, 0, 0);
  double len = n.norm();
  if (ok && len > 1e-300) {
    out.normal = n / len;
    out.t1 = t1;
    out.t2 = t2;
    out.defined = true;
  } else {
    out.normal = face_normal_fallback(L, v);
  }
  return out;
}

/// Where the limit goes: positions and normals always, tangents when `full` is set.
struct LimitSink {
  std::vector<Vec3d>& positions;
  std::vector<Vec3d>& normals;
  LimitResult* full = nullptr;
  void put(int v, const VertexLimit& x) const {
    positions[v] = x.position;
    normals[v] = x.normal;
    if (full && x.defined) {
      full->tangent1[v] = x.t1;
      full->tangent2[v] = x.t2;
      full->tangent_defined[v] = 1;
    }
  }
};

const LevelTables& as_tables(const LevelTables& L, LevelTables&) { return L; }
const LevelTables& as_tables(const SubdivLevel& L, LevelTables& storage) {
  storage = to_tables(L);
  return storage;
}

template <class Level>
void evaluate_into(const Level& L, const SchemeOptions& scheme, const LimitSink& sink, int threads) {
  const int nv = static_cast<int>(L.points.size());
  reserve_large(sink.positions, static_cast<size_t>(nv));
  reserve_large(sink.normals, static_cast<size_t>(nv));
  sink.positions.resize(nv);
  sink.normals.resize(nv);
  parallel_for(resolve_threads(threads), nv, [&](int v) {  // each vertex writes its own entries
    thread_local Hood h;
    sink.put(v, eval_vertex(L, v, h));
  });
  if (std::find(L.t_vertex.begin(), L.t_vertex.end(), 1) == L.t_vertex.end()) return;
  // Refine only the faces at the corners of the faces at the T-vertices: the child of a T-vertex
  // and its 1-ring depend on nothing farther (vertex children first: the child of v is v).
  std::vector<char> near, keep;
  assign_large(near, static_cast<size_t>(nv), char{0});
  assign_large(keep, L.face_hole.size(), char{0});
  for (int v = 0; v < nv; ++v)
    if (L.t_vertex[v])
      for (int f : vert_faces(L, v))
        for (int u : face_verts(L, f)) near[u] = 1;
  for (int v = 0; v < nv; ++v)
    if (near[v])
      for (int f : vert_faces(L, v)) keep[f] = 1;
  LevelTables storage;
  std::vector<int> used;  // the subset's vertices, increasing: a T-vertex's child is its index there
  const LevelTables X = refine_level(extract_faces(as_tables(L, storage), keep, &used), scheme, threads);
  Hood h;
  for (int i = 0; i < static_cast<int>(used.size()); ++i)
    if (L.t_vertex[used[i]]) sink.put(used[i], eval_vertex(X, i, h));
}

}  // namespace

LimitResult evaluate_limit(const SubdivLevel& L, const SchemeOptions& scheme) {
  const int nv = L.num_vertices();
  LimitResult R;
  R.tangent1.assign(nv, Vec3d(0, 0, 0));
  R.tangent2.assign(nv, Vec3d(0, 0, 0));
  R.tangent_defined.assign(nv, 0);
  evaluate_into(L, scheme, LimitSink{R.positions, R.normals, &R}, 1);
  return R;
}

void evaluate_limit(const LevelTables& L, const SchemeOptions& scheme, std::vector<Vec3d>& positions,
                    std::vector<Vec3d>& normals, int threads) {
  evaluate_into(L, scheme, LimitSink{positions, normals, nullptr}, threads);
}

std::vector<Vec3d> limit_normal_candidates(const SubdivLevel& L, int v) {
  std::vector<Vec3d> out;
  if (!L.vert_ordered[v] || L.vert_edges[v].empty()) return out;
  VertexRule r = L.rule[v];
  bool rotate = !L.vert_boundary[v] && (r == VertexRule::Crease || r == VertexRule::Corner);
  int nrot = rotate ? static_cast<int>(L.vert_edges[v].size()) : 1;
  Hood h;
  for (int k = 0; k < nrot; ++k) {
    gather(L, v, k, h);
    Vec3d t1, t2;
    if (!tangents(h, r, t1, t2)) continue;
    Vec3d n = OpenMesh::cross(t1, t2);
    double len = n.norm();
    if (len > 1e-300) out.push_back(n / len);
  }
  return out;
}

}  // namespace qc

namespace qc {

double max_normal_jump_deg(const std::vector<Vec3d>& pts, const std::vector<std::vector<int>>& faces,
                           const Vec3d& center, double radius) {
  std::vector<Vec3d> fn(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    const Vec3d n = newell_normal(pts, faces[f]);
    double len = n.norm();
    fn[f] = len > 0 ? n / len : n;
  }
  std::unordered_map<std::uint64_t, int> first;
  double worst = 0;
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& fv = faces[f];
    for (size_t i = 0; i < fv.size(); ++i) {
      int a = fv[i], b = fv[(i + 1) % fv.size()];
      if ((pts[a] - center).norm() > radius || (pts[b] - center).norm() > radius) continue;
      auto key = sdc::edge_key(a, b);
      auto it = first.find(key);
      if (it == first.end()) {
        first.emplace(key, static_cast<int>(f));
        continue;
      }
      const Vec3d& n0 = fn[it->second];
      const Vec3d& n1 = fn[f];
      double ang = std::atan2(OpenMesh::cross(n0, n1).norm(), OpenMesh::dot(n0, n1)) * 180.0 / kPi;
      worst = std::max(worst, ang);
    }
  }
  return worst;
}

}  // namespace qc
