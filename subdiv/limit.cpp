// Catmark limit masks (see limit.h).
#include "subdiv/limit.h"

#include "core/constants.h"
#include "core/geometry.h"
#include "subdiv/cage.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace qc {
namespace {


struct Hood {
  Vec3d v;
  std::vector<Vec3d> e;   // other end of each incident edge, ordered
  std::vector<Vec3d> f;   // vertex opposite v in each incident face, ordered
  std::vector<float> s;   // sharpness of each incident edge
};

Vec3d opposite_in_face(const SubdivLevel& L, int f, int v) {
  const auto& fv = L.faces[f];
  if (std::find(L.face_t[f].begin(), L.face_t[f].end(), 1) == L.face_t[f].end()) {  // common case
    int n = static_cast<int>(fv.size());
    int j = static_cast<int>(std::find(fv.begin(), fv.end(), v) - fv.begin());
    return j < n ? L.points[fv[(j + 2) % n]] : L.points[v];
  }
  std::vector<int> g = L.geometric_corners(f);
  int n = static_cast<int>(g.size());
  int j = static_cast<int>(std::find(g.begin(), g.end(), v) - g.begin());
  if (j >= n) return L.points[v];
  return L.points[g[(j + 2) % n]];
}

Hood gather(const SubdivLevel& L, int v, int rotation) {
  Hood h;
  h.v = L.points[v];
  const auto& ve = L.vert_edges[v];
  const auto& vf = L.vert_faces[v];
  const int ne = static_cast<int>(ve.size()), nf = static_cast<int>(vf.size());
  for (int i = 0; i < ne; ++i) {
    int e = ve[(i + rotation) % ne];
    int o = L.edges[e][0] == v ? L.edges[e][1] : L.edges[e][0];
    h.e.push_back(L.points[o]);
    h.s.push_back(L.edge_sharpness[e]);
  }
  for (int i = 0; i < nf; ++i) h.f.push_back(opposite_in_face(L, vf[(i + rotation) % nf], v));
  return h;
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
Vec3d face_normal_fallback(const SubdivLevel& L, int v) {
  Vec3d n(0, 0, 0);
  for (int f : L.vert_faces[v]) {
    const auto& fv = L.faces[f];
    for (size_t i = 0; i < fv.size(); ++i) {
      const Vec3d& a = L.points[fv[i]];
      const Vec3d& b = L.points[fv[(i + 1) % fv.size()]];
      n += Vec3d((a[1] - b[1]) * (a[2] + b[2]), (a[2] - b[2]) * (a[0] + b[0]), (a[0] - b[0]) * (a[1] + b[1]));
    }
  }
  double len = n.norm();
  return len > 0 ? n / len : Vec3d(0, 0, 1);
}

void eval_vertex(const SubdivLevel& L, int v, LimitResult& R, int dst) {
  if (L.vert_edges[v].empty()) {
    R.positions[dst] = L.points[v];
    R.normals[dst] = face_normal_fallback(L, v);
    return;
  }
  Hood h = gather(L, v, 0);
  R.positions[dst] = position(h, L.rule[v]);
  Vec3d t1, t2;
  bool ok = L.vert_ordered[v] && tangents(h, L.rule[v], t1, t2);
  Vec3d n = ok ? OpenMesh::cross(t1, t2) : Vec3d(0, 0, 0);
  double len = n.norm();
  if (ok && len > 1e-300) {
    R.normals[dst] = n / len;
    R.tangent1[dst] = t1;
    R.tangent2[dst] = t2;
    R.tangent_defined[dst] = 1;
  } else {
    R.normals[dst] = face_normal_fallback(L, v);
  }
}

}  // namespace

LimitResult evaluate_limit(const SubdivLevel& L, const SchemeOptions& scheme) {
  const int nv = L.num_vertices();
  LimitResult R;
  R.positions.resize(nv);
  R.normals.resize(nv);
  R.tangent1.assign(nv, Vec3d(0, 0, 0));
  R.tangent2.assign(nv, Vec3d(0, 0, 0));
  R.tangent_defined.assign(nv, 0);
  for (int v = 0; v < nv; ++v) eval_vertex(L, v, R, v);
  if (std::find(L.t_vertex.begin(), L.t_vertex.end(), 1) != L.t_vertex.end()) {
    // Refine only the faces within two edge rings of the T-vertices: the child of a T-vertex and
    // its 1-ring depend on nothing farther (vertex children first: the child of v is v).
    std::vector<char> near(nv, 0), keep(L.num_faces(), 0);
    for (int v = 0; v < nv; ++v) near[v] = L.t_vertex[v] ? 1 : 0;
    for (int ring = 0; ring < 2; ++ring) {
      std::vector<char> next = near;
      for (size_t e = 0; e < L.edges.size(); ++e) {
        int a = L.edges[e][0], b = L.edges[e][1];
        if (near[a] || near[b]) next[a] = next[b] = 1;
      }
      near.swap(next);
    }
    for (int v = 0; v < nv; ++v)
      if (near[v])
        for (int f : L.vert_faces[v]) keep[f] = 1;
    SubdivLevel X = refine_level(extract_faces(L, keep), scheme);
    for (int v = 0; v < nv; ++v)
      if (L.t_vertex[v]) eval_vertex(X, v, R, v);
  }
  return R;
}

std::vector<Vec3d> limit_normal_candidates(const SubdivLevel& L, int v) {
  std::vector<Vec3d> out;
  if (!L.vert_ordered[v] || L.vert_edges[v].empty()) return out;
  VertexRule r = L.rule[v];
  bool rotate = !L.vert_boundary[v] && (r == VertexRule::Crease || r == VertexRule::Corner);
  int nrot = rotate ? static_cast<int>(L.vert_edges[v].size()) : 1;
  for (int k = 0; k < nrot; ++k) {
    Hood h = gather(L, v, k);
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
