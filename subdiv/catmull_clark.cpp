// Uniform Catmull-Clark refinement (see catmull_clark.h; paper §5 for the T-vertex rule).
#include "subdiv/catmull_clark.h"

#include "core/errors.h"
#include "subdiv/cage.h"
#include "subdiv/limit.h"
#include "subdiv/t_split.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

namespace qc {

// ---------------------------------------------------------------------------------------------
// Sdc::Crease equivalents (float arithmetic as in OpenSubdiv).
namespace sdc {

float subdivide_edge_sharpness_at_vertex(float s, int count, const float* inc, CreaseMethod method) {
  if (method == CreaseMethod::Uniform || count < 2) return decrement(s);
  if (is_smooth(s)) return kSharpSmooth;
  if (is_infinite(s)) return kSharpInfinite;
  float sum = 0.0f;
  int n = 0;
  for (int i = 0; i < count; ++i) {
    if (is_semi_sharp(inc[i])) {
      ++n;
      sum += inc[i];
    }
  }
  if (n > 1) {
    float avg = (sum - s) / static_cast<float>(n - 1);
    s = (0.75f * s) + (0.25f * avg);
  }
  s -= 1.0f;
  return is_sharp(s) ? s : kSharpSmooth;
}

float fractional_weight(float pv, float cv, int count, const float* pe, const float* ce,
                        CreaseMethod method) {
  int n = 0;
  float sum = 0.0f;
  if (is_sharp(pv) && is_smooth(cv)) {
    n = 1;
    sum = pv;
  }
  if (method == CreaseMethod::Uniform || ce == nullptr) {
    for (int i = 0; i < count; ++i) {
      if (is_sharp(pe[i]) && pe[i] <= 1.0f) {
        sum += pe[i];
        ++n;
      }
    }
  } else {
    for (int i = 0; i < count; ++i) {
      if (is_sharp(pe[i]) && is_smooth(ce[i])) {
        sum += pe[i];
        ++n;
      }
    }
  }
  if (n == 0) return 0.0f;
  float w = sum / static_cast<float>(n);
  return w > 1.0f ? 1.0f : w;
}

void crease_ends(const float* s, int count, int ends[2]) {
  ends[0] = 0;
  while (ends[0] < count - 1 && is_smooth(s[ends[0]])) ++ends[0];
  ends[1] = count - 1;
  while (ends[1] > 0 && is_smooth(s[ends[1]])) --ends[1];
}

}  // namespace sdc

// ---------------------------------------------------------------------------------------------
int SubdivLevel::find_edge(int a, int b) const {
  if (a < 0 || a >= num_vertices()) return -1;
  for (int e : vert_edges[a]) {
    const auto& ev = edges[e];
    if ((ev[0] == a && ev[1] == b) || (ev[0] == b && ev[1] == a)) return e;
  }
  return -1;
}

std::vector<int> SubdivLevel::geometric_corners(int f) const {
  std::vector<int> g;
  const auto& fv = faces[f];
  g.reserve(fv.size());
  for (size_t i = 0; i < fv.size(); ++i)
    if (face_t.empty() || !face_t[f][i]) g.push_back(fv[i]);
  return g;
}

namespace {

int face_size_geometric(const SubdivLevel& L, int f) {
  int n = 0;
  for (size_t i = 0; i < L.faces[f].size(); ++i) n += L.face_t[f][i] ? 0 : 1;
  return n;
}

/// Incidences, non-manifold tags and the counter-clockwise ordering of vertex neighbours from
/// L.edges / L.face_edges (Vtr::Level::completeTopologyFromFaceVertices + orderVertexFacesAndEdges
/// semantics, own code). `inherited_edge_nm` / `inherited_vert_nm` (may be empty) are OR-ed in:
/// Vtr propagates non-manifold tags to child components.
void complete_topology(SubdivLevel& L, const std::vector<char>& inherited_edge_nm,
                       const std::vector<char>& inherited_vert_nm) {
  const int nv = L.num_vertices(), nf = L.num_faces();
  const int ne = static_cast<int>(L.edges.size());
  L.edge_faces.assign(ne, {});
  std::vector<std::vector<char>> edge_dir(ne);
  for (int f = 0; f < nf; ++f) {
    const auto& fv = L.faces[f];
    for (size_t i = 0; i < fv.size(); ++i) {
      int e = L.face_edges[f][i];
      L.edge_faces[e].push_back(f);
      edge_dir[e].push_back(L.edges[e][0] == fv[i] ? 1 : 0);
    }
  }
  L.edge_nonmanifold.assign(ne, 0);
  for (int e = 0; e < ne; ++e) {
    const auto& ef = L.edge_faces[e];
    bool nm = ef.size() > 2 || L.edges[e][0] == L.edges[e][1];
    if (ef.size() == 2 && (edge_dir[e][0] == edge_dir[e][1] || ef[0] == ef[1])) nm = true;
    if (!inherited_edge_nm.empty() && inherited_edge_nm[e]) nm = true;
    L.edge_nonmanifold[e] = nm ? 1 : 0;
  }
  L.vert_faces.assign(nv, {});
  L.vert_face_corner.assign(nv, {});
  L.vert_edges.assign(nv, {});
  L.vert_nonmanifold.assign(nv, 0);
  L.vert_boundary.assign(nv, 0);
  L.vert_ordered.assign(nv, 0);
  for (int v = 0; v < nv && !inherited_vert_nm.empty(); ++v) L.vert_nonmanifold[v] = inherited_vert_nm[v];
  for (int f = 0; f < nf; ++f) {
    const auto& fv = L.faces[f];
    for (size_t i = 0; i < fv.size(); ++i) {
      int v = fv[i];
      if (!L.vert_faces[v].empty() && L.vert_faces[v].back() == f) L.vert_nonmanifold[v] = 1;
      L.vert_faces[v].push_back(f);
      L.vert_face_corner[v].push_back(static_cast<int>(i));
    }
  }
  for (int e = 0; e < ne; ++e) {
    int a = L.edges[e][0], b = L.edges[e][1];
    L.vert_edges[a].push_back(e);
    if (b != a) L.vert_edges[b].push_back(e);
    if (L.edge_faces[e].size() == 1) L.vert_boundary[a] = L.vert_boundary[b] = 1;
    if (L.edge_nonmanifold[e]) L.vert_nonmanifold[a] = L.vert_nonmanifold[b] = 1;
  }
  // Order manifold fans.
  std::vector<int> of, oc, oe;
  for (int v = 0; v < nv; ++v) {
    const auto& vf = L.vert_faces[v];
    if (vf.empty() || L.vert_nonmanifold[v]) continue;
    const int n = static_cast<int>(vf.size());
    auto lead = [&](int i) { return L.face_edges[vf[i]][L.vert_face_corner[v][i]]; };
    auto trail = [&](int i) {
      int fsz = static_cast<int>(L.faces[vf[i]].size());
      return L.face_edges[vf[i]][(L.vert_face_corner[v][i] + fsz - 1) % fsz];
    };
    int start = 0;
    int nboundary = 0;
    for (int e : L.vert_edges[v]) nboundary += L.edge_faces[e].size() == 1 ? 1 : 0;
    bool ok = true;
    if (nboundary > 0) {
      if (nboundary != 2) ok = false;
      start = -1;
      for (int i = 0; i < n && ok; ++i)
        if (L.edge_faces[lead(i)].size() == 1) {
          start = i;
          break;
        }
      if (start < 0) ok = false;
    }
    if (ok) {
      of.clear();
      oc.clear();
      oe.clear();
      std::vector<char> used(n, 0);
      int cur = start;
      while (true) {
        if (used[cur]) {
          ok = false;
          break;
        }
        used[cur] = 1;
        of.push_back(vf[cur]);
        oc.push_back(L.vert_face_corner[v][cur]);
        oe.push_back(lead(cur));
        int t = trail(cur);
        if (L.edge_faces[t].size() == 1) {
          oe.push_back(t);
          break;
        }
        int next = -1;
        for (int j = 0; j < n; ++j)
          if (!used[j] && lead(j) == t) {
            next = j;
            break;
          }
        if (next < 0) {
          if (nboundary == 0 && lead(start) == t && static_cast<int>(of.size()) == n) break;
          ok = false;
          break;
        }
        cur = next;
      }
      if (ok && (static_cast<int>(of.size()) != n || oe.size() != L.vert_edges[v].size())) ok = false;
    }
    if (!ok) {
      L.vert_nonmanifold[v] = 1;
      continue;
    }
    L.vert_faces[v] = of;
    L.vert_face_corner[v] = oc;
    L.vert_edges[v] = oe;
    L.vert_ordered[v] = 1;
  }
}


/// Level-0 edges: one per distinct vertex pair in face order (degenerate edges never shared).
void build_topology(SubdivLevel& L) {
  const int nf = L.num_faces();
  std::unordered_map<std::uint64_t, int> emap;
  emap.reserve(static_cast<size_t>(nf) * 4);
  L.edges.clear();
  L.face_edges.assign(nf, {});
  std::vector<int> last_face;
  std::vector<char> nm;
  for (int f = 0; f < nf; ++f) {
    const auto& fv = L.faces[f];
    const int n = static_cast<int>(fv.size());
    L.face_edges[f].resize(n);
    for (int i = 0; i < n; ++i) {
      int a = fv[i], b = fv[(i + 1) % n];
      auto key = sdc::edge_key(a, b);
      auto it = a == b ? emap.end() : emap.find(key);
      int e = it == emap.end() ? -1 : it->second;
      if (e >= 0 && last_face[e] == f) {  // edge repeated within a face: a new instance (Vtr)
        nm[e] = 1;
        e = -1;
      }
      if (e < 0) {
        e = static_cast<int>(L.edges.size());
        if (a != b && it == emap.end()) emap.emplace(key, e);
        L.edges.push_back({a, b});
        last_face.push_back(f);
        nm.push_back(a == b || it != emap.end() ? 1 : 0);
      }
      last_face[e] = f;
      L.face_edges[f][i] = e;
    }
  }
  complete_topology(L, nm, {});
}

void compute_rules(SubdivLevel& L) {
  const int nv = L.num_vertices();
  L.rule.assign(nv, VertexRule::Smooth);
  for (int v = 0; v < nv; ++v) {
    int sharp = 0;
    for (int e : L.vert_edges[v]) sharp += sdc::is_sharp(L.edge_sharpness[e]) ? 1 : 0;
    L.rule[v] = sdc::vertex_rule(L.vert_sharpness[v], sharp);
  }
}

/// Keeps a T-vertex only where its structure is valid: at most one T per geometric span, two
/// interior manifold short edges whose faces across are distinct.
void validate_t_vertices(SubdivLevel& L) {
  const int nv = L.num_vertices();
  L.t_vertex.assign(nv, 0);
  L.t_face.assign(nv, -1);
  for (int f = 0; f < L.num_faces(); ++f) {
    auto& ft = L.face_t[f];
    const int n = static_cast<int>(ft.size());
    for (int k = 0; k < n; ++k) {
      if (!ft[k]) continue;
      int v = L.faces[f][k];
      bool ok = !ft[(k + n - 1) % n] && !ft[(k + 1) % n] && face_size_geometric(L, f) >= 3;
      int e1 = L.face_edges[f][(k + n - 1) % n], e2 = L.face_edges[f][k];
      ok = ok && L.edge_faces[e1].size() == 2 && L.edge_faces[e2].size() == 2 &&
           !L.edge_nonmanifold[e1] && !L.edge_nonmanifold[e2] && !L.vert_nonmanifold[v];
      if (ok) {
        int g1 = L.edge_faces[e1][0] == f ? L.edge_faces[e1][1] : L.edge_faces[e1][0];
        int g2 = L.edge_faces[e2][0] == f ? L.edge_faces[e2][1] : L.edge_faces[e2][0];
        ok = g1 != g2 && g1 != f && g2 != f && L.t_face[v] < 0;
      }
      if (!ok) {
        ft[k] = 0;
        continue;
      }
      L.t_vertex[v] = 1;
      L.t_face[v] = f;
    }
  }
}

// Masks -----------------------------------------------------------------------------------------
struct VMask {
  double v = 0;
  std::vector<double> e, f;  // sized to the vertex's edges / faces (zeros when absent)
};

void smooth_vertex_mask(const SubdivLevel& L, int v, VMask& m) {
  const int n = static_cast<int>(L.vert_faces[v].size());
  m.e.assign(L.vert_edges[v].size(), 0.0);
  m.f.assign(n, 0.0);
  if (n == 0) {  // isolated vertex: keep its position
    m.v = 1.0;
    return;
  }
  m.v = static_cast<double>(n - 2) / static_cast<double>(n);
  double w = 1.0 / static_cast<double>(n * n);
  for (auto& x : m.e) x = w;
  for (auto& x : m.f) x = w;
}

void crease_vertex_mask(const SubdivLevel& L, int v, const float* sharp, VMask& m) {
  const int n = static_cast<int>(L.vert_edges[v].size());
  m.e.assign(n, 0.0);
  m.f.assign(L.vert_faces[v].size(), 0.0);
  m.v = 0.75;
  int ends[2];
  sdc::crease_ends(sharp, n, ends);
  m.e[ends[0]] = 0.125;
  m.e[ends[1]] = 0.125;
}

void corner_vertex_mask(const SubdivLevel& L, int v, VMask& m) {
  m.e.assign(L.vert_edges[v].size(), 0.0);
  m.f.assign(L.vert_faces[v].size(), 0.0);
  m.v = 1.0;
}

void rule_mask(const SubdivLevel& L, int v, VertexRule r, const float* sharp, VMask& m) {
  if (r == VertexRule::Smooth || r == VertexRule::Dart)
    smooth_vertex_mask(L, v, m);
  else if (r == VertexRule::Crease)
    crease_vertex_mask(L, v, sharp, m);
  else
    corner_vertex_mask(L, v, m);
}

}  // namespace

SchemeOptions resolve_scheme(const MeshTags& tags, const SubdivOptions& o) {
  SchemeOptions s;
  s.boundary = o.boundary ? *o.boundary : tags.boundary;
  s.crease_method = o.crease_method ? *o.crease_method : tags.crease_method;
  s.smooth_triangles = o.smooth_triangles ? *o.smooth_triangles : tags.smooth_triangles;
  return s;
}

SubdivLevel build_cage_level(const RawMesh& cage, const SchemeOptions& scheme,
                             const std::vector<std::array<int, 2>>& t_vertex_faces) {
  SubdivLevel L;
  const int nv = static_cast<int>(cage.points.size());
  const std::string src = cage.source.empty() ? std::string("cage") : cage.source;
  for (size_t f = 0; f < cage.faces.size(); ++f) {
    long line = f < cage.face_lines.size() ? cage.face_lines[f] : 0;
    if (cage.faces[f].size() < 3)
      throw InputError(src, line, "face " + std::to_string(f) + " has fewer than 3 vertices");
    for (int v : cage.faces[f])
      if (v < 0 || v >= nv)
        throw InputError(src, line, "face " + std::to_string(f) + " uses vertex index " +
                                        std::to_string(v) + " out of range [0," + std::to_string(nv) + ")");
  }
  for (const auto& p : cage.points)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw InputError(src, 0, "non-finite vertex coordinate");
  L.points = cage.points;
  L.faces = cage.faces;
  L.face_t.resize(L.faces.size());
  for (size_t f = 0; f < L.faces.size(); ++f) L.face_t[f].assign(L.faces[f].size(), 0);
  for (const auto& tf : t_vertex_faces) {
    int v = tf[0], f = tf[1];
    if (f < 0 || f >= L.num_faces()) continue;
    for (size_t i = 0; i < L.faces[f].size(); ++i)
      if (L.faces[f][i] == v) L.face_t[f][i] = 1;
  }
  L.face_hole.assign(L.faces.size(), 0);
  for (int h : cage.tags.holes)
    if (h >= 0 && h < L.num_faces()) L.face_hole[h] = 1;
  build_topology(L);
  const int ne = static_cast<int>(L.edges.size());
  L.edge_sharpness.assign(ne, 0.0f);
  L.vert_sharpness.assign(nv, 0.0f);
  for (const auto& c : cage.tags.creases) {
    int e = L.find_edge(c.v0, c.v1);
    if (e >= 0) L.edge_sharpness[e] = static_cast<float>(std::max(0.0, c.sharpness));
  }
  for (const auto& c : cage.tags.corners)
    if (c.v >= 0 && c.v < nv) L.vert_sharpness[c.v] = static_cast<float>(std::max(0.0, c.sharpness));
  // Far::TopologyRefinerFactoryBase::prepareComponentTagsAndSharpness semantics.
  for (int e = 0; e < ne; ++e)
    if (L.edge_faces[e].size() < 2 || L.edge_nonmanifold[e]) L.edge_sharpness[e] = sdc::kSharpInfinite;
  for (int v = 0; v < nv; ++v) {
    int nboundary = 0, nnonman = 0;
    for (int e : L.vert_edges[v]) {
      nboundary += L.edge_faces[e].size() < 2 ? 1 : 0;
      nnonman += L.edge_nonmanifold[e] ? 1 : 0;
    }
    const int nfaces = static_cast<int>(L.vert_faces[v].size());
    const int nedges = static_cast<int>(L.vert_edges[v].size());
    bool topo_corner = nfaces == 1 && nedges == 2;
    if (topo_corner && scheme.boundary == BoundaryInterpolation::EdgeAndCorner) {
      L.vert_sharpness[v] = sdc::kSharpInfinite;
    } else if (L.vert_nonmanifold[v]) {
      if (!(nnonman == 2 && nboundary == 0 && nfaces > nedges)) L.vert_sharpness[v] = sdc::kSharpInfinite;
    }
  }
  compute_rules(L);
  validate_t_vertices(L);
  return L;
}

namespace {

/// refine_level's steps over one parent level P, writing the child level C: provenance, face
/// points, child edge sharpness, vertex points, edge points, T-vertex points, child faces and
/// edges, then the child's topology and tags. Members are named as the step code uses them.
class LevelRefiner {
 public:
  LevelRefiner(const SubdivLevel& parent, const SchemeOptions& scheme_options)
      : P(parent), scheme(scheme_options), nv(P.num_vertices()), nf(P.num_faces()),
        ne(static_cast<int>(P.edges.size())) {}

  SubdivLevel run() {
    provenance();
    face_points();
    child_edge_sharpness();
    vertex_points();
    edge_points();
    t_vertex_points();
    child_faces();
    child_topology_and_tags();
    return std::move(C);
  }

 private:
  // Child indices "vertex children first" (see SubdivLevel).
  int vchild(int v) const { return v; }
  int fchild(int f) const { return nv + f; }
  int echild(int e) const { return nv + nf + e; }
  float child_sharp_at(int e, int v) const { return P.edges[e][0] == v ? csharp[e][0] : csharp[e][1]; }

  void provenance();
  void face_points();
  void child_edge_sharpness();
  void vertex_points();
  void edge_points();
  void t_vertex_points();
  void child_faces();
  void child_topology_and_tags();

  const SubdivLevel& P;
  const SchemeOptions& scheme;
  const int nv, nf, ne;
  SubdivLevel C;
  std::vector<std::array<float, 2>> csharp;  // child edge sharpness at edges[e][0], edges[e][1]
  int n_interior = 0;                        // child edges inside parent faces (listed first)
};

void LevelRefiner::provenance() {
  C.points.assign(static_cast<size_t>(nv + nf + ne), Vec3d(0, 0, 0));
  C.origin_kind.resize(C.points.size());
  C.origin_index.resize(C.points.size());
  for (int v = 0; v < nv; ++v) C.origin_kind[v] = 0, C.origin_index[v] = v;
  for (int f = 0; f < nf; ++f) C.origin_kind[fchild(f)] = 1, C.origin_index[fchild(f)] = f;
  for (int e = 0; e < ne; ++e) C.origin_kind[echild(e)] = 2, C.origin_index[echild(e)] = e;
}

// Face points: centroid of the geometric corners.
void LevelRefiner::face_points() {
  for (int f = 0; f < nf; ++f) {
    Vec3d s(0, 0, 0);
    int n = 0;
    for (size_t i = 0; i < P.faces[f].size(); ++i)
      if (!P.face_t[f][i]) s += P.points[P.faces[f][i]], ++n;
    C.points[fchild(f)] = s / static_cast<double>(n);
  }
}

// Child edge sharpness at both ends.
void LevelRefiner::child_edge_sharpness() {
  csharp.resize(ne);
  std::vector<float> buf;
  for (int e = 0; e < ne; ++e) {
    float s = P.edge_sharpness[e];
    for (int i = 0; i < 2; ++i) {
      if (!sdc::is_semi_sharp(s)) {
        csharp[e][i] = s;
        continue;
      }
      int v = P.edges[e][i];
      buf.clear();
      for (int ve : P.vert_edges[v]) buf.push_back(P.edge_sharpness[ve]);
      csharp[e][i] = sdc::subdivide_edge_sharpness_at_vertex(s, static_cast<int>(buf.size()), buf.data(),
                                                             scheme.crease_method);
    }
  }
}

// Vertex points (Sdc::Scheme::ComputeVertexVertexMask).
void LevelRefiner::vertex_points() {
  std::vector<float> pes, ces;
  VMask pm, cm;
  for (int v = 0; v < nv; ++v) {
    if (P.t_vertex[v]) continue;
    const auto& ve = P.vert_edges[v];
    const int n = static_cast<int>(ve.size());
    pes.resize(n);
    ces.resize(n);
    int csharp_count = 0;
    for (int i = 0; i < n; ++i) {
      pes[i] = P.edge_sharpness[ve[i]];
      ces[i] = child_sharp_at(ve[i], v);
      csharp_count += sdc::is_sharp(ces[i]) ? 1 : 0;
    }
    float cvs = sdc::decrement(P.vert_sharpness[v]);
    VertexRule pr = P.rule[v];
    VertexRule cr = sdc::vertex_rule(cvs, csharp_count);
    if (pr == VertexRule::Smooth || pr == VertexRule::Dart) {
      smooth_vertex_mask(P, v, pm);
    } else {
      rule_mask(P, v, pr, pes.data(), pm);
      if (cr != pr) {
        rule_mask(P, v, cr, ces.data(), cm);
        double pw = sdc::fractional_weight(P.vert_sharpness[v], cvs, n, pes.data(), ces.data(),
                                           scheme.crease_method);
        double cw = 1.0 - pw;
        pm.v = pw * pm.v + cw * cm.v;
        for (size_t i = 0; i < pm.e.size(); ++i) pm.e[i] = pw * pm.e[i] + cw * cm.e[i];
        for (size_t i = 0; i < pm.f.size(); ++i) pm.f[i] = pw * pm.f[i] + cw * cm.f[i];
      }
    }
    Vec3d p(0, 0, 0);
    const auto& vf = P.vert_faces[v];
    for (size_t i = 0; i < vf.size(); ++i)
      if (pm.f[i] != 0.0) p += pm.f[i] * C.points[fchild(vf[i])];
    for (int i = 0; i < n; ++i) {
      if (pm.e[i] == 0.0) continue;
      int o = P.edges[ve[i]][0] == v ? P.edges[ve[i]][1] : P.edges[ve[i]][0];
      p += pm.e[i] * P.points[o];
    }
    p += pm.v * P.points[v];
    C.points[vchild(v)] = p;
  }
}

// Edge points (Sdc::Scheme::ComputeEdgeVertexMask).
void LevelRefiner::edge_points() {
  for (int e = 0; e < ne; ++e) {
    const auto& ef = P.edge_faces[e];
    const int nfe = static_cast<int>(ef.size());
    float s = P.edge_sharpness[e];
    int csc = (sdc::is_sharp(csharp[e][0]) ? 1 : 0) + (sdc::is_sharp(csharp[e][1]) ? 1 : 0);
    VertexRule cr = sdc::vertex_rule(0.0f, csc);
    double vw0, vw1;
    std::vector<double> fw(nfe, 0.0);
    auto smooth = [&]() {
      bool tri0 = false, tri1 = false, use_tri = scheme.smooth_triangles && nfe == 2;
      if (use_tri) {
        tri0 = face_size_geometric(P, ef[0]) == 3;
        tri1 = face_size_geometric(P, ef[1]) == 3;
        use_tri = tri0 || tri1;
      }
      if (!use_tri) {
        vw0 = vw1 = 0.25;
        double w = nfe == 2 ? 0.25 : 0.5 / static_cast<double>(nfe);
        for (auto& x : fw) x = w;
      } else {
        const double kTri = 0.470;  // CATMARK_SMOOTH_TRI_EDGE_WEIGHT
        double f0 = tri0 ? kTri : 0.25, f1 = tri1 ? kTri : 0.25;
        double fwt = 0.5 * (f0 + f1);
        vw0 = vw1 = 0.5 * (1.0 - 2.0 * fwt);
        fw[0] = fw[1] = fwt;
      }
    };
    if (!(s > 0.0f)) {
      smooth();
    } else if (cr == VertexRule::Crease) {
      vw0 = vw1 = 0.5;
      std::fill(fw.begin(), fw.end(), 0.0);
    } else {
      smooth();
      double pw = s, cw = 1.0 - pw;
      vw0 = pw * 0.5 + cw * vw0;
      vw1 = pw * 0.5 + cw * vw1;
      for (auto& x : fw) x *= cw;
    }
    Vec3d p = vw0 * P.points[P.edges[e][0]] + vw1 * P.points[P.edges[e][1]];
    for (int i = 0; i < nfe; ++i)
      if (fw[i] != 0.0) p += fw[i] * C.points[fchild(ef[i])];
    C.points[echild(e)] = p;
  }
}

// T-vertices: the child is the edge point of the long edge (paper §5); the edge points of the
// two short edges become next level's T-vertices at the midpoints of their long edges.
void LevelRefiner::t_vertex_points() {
  for (int t = 0; t < nv; ++t) {
    if (!P.t_vertex[t]) continue;
    int F = P.t_face[t];
    const auto& fv = P.faces[F];
    const int n = static_cast<int>(fv.size());
    int k = static_cast<int>(std::find(fv.begin(), fv.end(), t) - fv.begin());
    int a = fv[(k + n - 1) % n], b = fv[(k + 1) % n];
    int e1 = P.face_edges[F][(k + n - 1) % n], e2 = P.face_edges[F][k];
    int g1 = P.edge_faces[e1][0] == F ? P.edge_faces[e1][1] : P.edge_faces[e1][0];
    int g2 = P.edge_faces[e2][0] == F ? P.edge_faces[e2][1] : P.edge_faces[e2][0];
    Vec3d smooth = 0.25 * (P.points[a] + P.points[b]) + 0.25 * C.points[fchild(F)] +
                   0.125 * (C.points[fchild(g1)] + C.points[fchild(g2)]);
    Vec3d crease = 0.5 * (P.points[a] + P.points[b]);
    double s = std::min(P.edge_sharpness[e1], P.edge_sharpness[e2]);
    double w = std::clamp(s, 0.0, 1.0);
    C.points[vchild(t)] = w * crease + (1.0 - w) * smooth;
  }
  for (int t = 0; t < nv; ++t) {
    if (!P.t_vertex[t]) continue;
    int F = P.t_face[t];
    const auto& fv = P.faces[F];
    const int n = static_cast<int>(fv.size());
    int k = static_cast<int>(std::find(fv.begin(), fv.end(), t) - fv.begin());
    int a = fv[(k + n - 1) % n], b = fv[(k + 1) % n];
    int e1 = P.face_edges[F][(k + n - 1) % n], e2 = P.face_edges[F][k];
    C.points[echild(e1)] = 0.5 * (C.points[vchild(a)] + C.points[vchild(t)]);
    C.points[echild(e2)] = 0.5 * (C.points[vchild(t)] + C.points[vchild(b)]);
  }
}

// Child faces (one per geometric corner) with their edges built structurally like Vtr: parent
// edge e has children 2e (at edges[e][0]) and 2e+1; then one interior edge per geometric span.
// Like Vtr: interior (face) edges first, then the two children of each parent edge.
void LevelRefiner::child_faces() {
  for (int f = 0; f < nf; ++f) n_interior += face_size_geometric(P, f);
  C.edges.resize(static_cast<size_t>(n_interior + 2 * ne));
  for (int e = 0; e < ne; ++e) {
    C.edges[n_interior + 2 * e] = {vchild(P.edges[e][0]), echild(e)};
    C.edges[n_interior + 2 * e + 1] = {echild(e), vchild(P.edges[e][1])};
  }
  auto child_from = [&](int f, int i) {  // child of face edge i touching corner i
    int e = P.face_edges[f][i];
    bool dir = P.edges[e][0] == P.faces[f][i];
    return n_interior + (dir ? 2 * e : 2 * e + 1);
  };
  auto child_to = [&](int f, int i) {  // child of face edge i touching corner i+1
    int e = P.face_edges[f][i];
    bool dir = P.edges[e][0] == P.faces[f][i];
    return n_interior + (dir ? 2 * e + 1 : 2 * e);
  };
  int next_interior = 0;
  C.faces.reserve(static_cast<size_t>(nf) * 4);
  std::vector<int> span_edge;
  for (int f = 0; f < nf; ++f) {
    const auto& fv = P.faces[f];
    const auto& ft = P.face_t[f];
    const int n = static_cast<int>(fv.size());
    span_edge.assign(n, -1);
    for (int p = 0; p < n; ++p) {  // interior edge from the face point to each span's midpoint
      if (ft[p]) continue;
      int q = (p + 1) % n;
      int mid = ft[q] ? vchild(fv[q]) : echild(P.face_edges[f][p]);
      span_edge[p] = next_interior;
      C.edges[next_interior++] = {fchild(f), mid};
    }
    for (int p = 0; p < n; ++p) {
      if (ft[p]) continue;
      std::vector<int> cf, ce;
      std::vector<char> ct;
      int q = (p + 1) % n;
      int r = (p + n - 1) % n;
      int rg = ft[r] ? (r + n - 1) % n : r;  // previous geometric corner
      cf.push_back(vchild(fv[p]));
      ct.push_back(0);
      if (ft[q]) {  // forward span holds the T-vertex fv[q]
        cf.push_back(echild(P.face_edges[f][p]));
        ct.push_back(1);
        ce.push_back(child_from(f, p));
        cf.push_back(vchild(fv[q]));
        ct.push_back(0);
        ce.push_back(child_to(f, p));
      } else {
        cf.push_back(echild(P.face_edges[f][p]));
        ct.push_back(0);
        ce.push_back(child_from(f, p));
      }
      cf.push_back(fchild(f));
      ct.push_back(0);
      ce.push_back(span_edge[p]);
      if (ft[r]) {  // backward span holds the T-vertex fv[r]
        cf.push_back(vchild(fv[r]));
        ct.push_back(0);
        ce.push_back(span_edge[rg]);
        cf.push_back(echild(P.face_edges[f][r]));
        ct.push_back(1);
        ce.push_back(child_from(f, r));
        ce.push_back(child_to(f, r));
      } else {
        cf.push_back(echild(P.face_edges[f][r]));
        ct.push_back(0);
        ce.push_back(span_edge[rg]);
        ce.push_back(child_to(f, r));
      }
      C.faces.push_back(std::move(cf));
      C.face_t.push_back(std::move(ct));
      C.face_edges.push_back(std::move(ce));
      C.face_hole.push_back(P.face_hole[f]);
      C.face_parent.push_back(f);
      C.face_parent_corner.push_back(p);
    }
  }
}

// Non-manifold tags inherited from the parent, incidences, sharpness, rules, T-vertices.
void LevelRefiner::child_topology_and_tags() {
  std::vector<char> enm(C.edges.size(), 0), vnm(C.points.size(), 0);
  for (int e = 0; e < ne; ++e) enm[n_interior + 2 * e] = enm[n_interior + 2 * e + 1] = P.edge_nonmanifold[e];
  for (int v = 0; v < nv; ++v) vnm[vchild(v)] = P.vert_nonmanifold[v];
  for (int e = 0; e < ne; ++e) vnm[echild(e)] = P.edge_nonmanifold[e];
  complete_topology(C, enm, vnm);
  C.edge_sharpness.assign(C.edges.size(), 0.0f);
  for (int e = 0; e < ne; ++e) {
    C.edge_sharpness[n_interior + 2 * e] = csharp[e][0];
    C.edge_sharpness[n_interior + 2 * e + 1] = csharp[e][1];
  }
  C.vert_sharpness.assign(C.points.size(), 0.0f);
  for (int v = 0; v < nv; ++v) C.vert_sharpness[v] = sdc::decrement(P.vert_sharpness[v]);
  compute_rules(C);
  validate_t_vertices(C);
}

}  // namespace

SubdivLevel refine_level(const SubdivLevel& P, const SchemeOptions& scheme) {
  return LevelRefiner(P, scheme).run();
}

SubdivLevel extract_faces(const SubdivLevel& L, const std::vector<char>& keep) {
  SubdivLevel S;
  S.points = L.points;
  for (int f = 0; f < L.num_faces(); ++f) {
    if (!keep[f]) continue;
    S.faces.push_back(L.faces[f]);
    S.face_t.push_back(L.face_t[f]);
    S.face_hole.push_back(L.face_hole[f]);
  }
  build_topology(S);
  for (int v = 0; v < S.num_vertices(); ++v) S.vert_nonmanifold[v] = S.vert_nonmanifold[v] || L.vert_nonmanifold[v];
  S.edge_sharpness.assign(S.edges.size(), 0.0f);
  for (size_t e = 0; e < S.edges.size(); ++e) {
    int full = L.find_edge(S.edges[e][0], S.edges[e][1]);
    if (full >= 0) {
      S.edge_sharpness[e] = L.edge_sharpness[full];
      S.edge_nonmanifold[e] = S.edge_nonmanifold[e] || L.edge_nonmanifold[full];
    }
  }
  S.vert_sharpness = L.vert_sharpness;
  S.rule = L.rule;
  for (int v = 0; v < S.num_vertices(); ++v)
    if (S.vert_faces[v].empty()) S.rule[v] = VertexRule::Smooth;  // unused vertex: kept in place
  validate_t_vertices(S);
  return S;
}

SubdivResult refine(const RawMesh& cage, const SubdivOptions& options, SubdivStats* stats) {
  if (options.levels < 0 || options.levels > 10)
    throw UsageError("subdivision levels must be in [0,10], got " + std::to_string(options.levels));
  SubdivResult R;
  R.scheme = resolve_scheme(cage.tags, options);
  std::vector<std::array<int, 2>> tvf;
  TSplitStats ts;
  const RawMesh* base = &cage;
  RawMesh split;
  if (options.t_vertices) {
    TSplitOptions to;
    to.angle_tolerance_deg = options.t_angle_tolerance_deg;
    split = split_t_edges(cage, to, &ts);
    base = &split;
    for (const auto& t : find_t_vertices(split, to)) tvf.push_back({t.vertex, t.face});
  }
  R.cage = *base;
  R.levels.push_back(build_cage_level(*base, R.scheme, tvf));
  for (int l = 0; l < options.levels; ++l) R.levels.push_back(refine_level(R.levels.back(), R.scheme));
  if (stats) {
    const auto& L0 = R.levels[0];
    stats->cage_vertices = static_cast<int>(cage.points.size());
    stats->cage_faces = static_cast<int>(cage.faces.size());
    stats->t_vertices = static_cast<int>(std::count(L0.t_vertex.begin(), L0.t_vertex.end(), 1));
    stats->t_split_faces = ts.split_faces;
    stats->nonmanifold_edges = static_cast<int>(std::count(L0.edge_nonmanifold.begin(), L0.edge_nonmanifold.end(), 1));
    stats->nonmanifold_vertices = static_cast<int>(std::count(L0.vert_nonmanifold.begin(), L0.vert_nonmanifold.end(), 1));
    stats->level_vertices.clear();
    stats->level_faces.clear();
    for (const auto& L : R.levels) {
      stats->level_vertices.push_back(L.num_vertices());
      stats->level_faces.push_back(L.num_faces());
    }
    stats->final_t_vertices =
        static_cast<int>(std::count(R.levels.back().t_vertex.begin(), R.levels.back().t_vertex.end(), 1));
  }
  return R;
}

SurfaceMesh to_surface_mesh(const SubdivResult& result) {
  const SubdivLevel& L = result.levels.back();
  SurfaceMesh S;
  S.points = L.points;
  S.t_vertex = L.t_vertex;
  for (int f = 0; f < L.num_faces(); ++f)
    if (!L.face_hole[f]) S.faces.push_back(L.faces[f]);
  for (size_t e = 0; e < L.edges.size(); ++e)
    if (L.edge_sharpness[e] > 0.0f && L.edge_faces[e].size() == 2 && !L.edge_nonmanifold[e])
      S.tags.creases.push_back({L.edges[e][0], L.edges[e][1], static_cast<double>(L.edge_sharpness[e])});
  for (int v = 0; v < L.num_vertices(); ++v)
    if (L.vert_sharpness[v] > 0.0f) S.tags.corners.push_back({v, static_cast<double>(L.vert_sharpness[v])});
  S.tags.boundary = result.scheme.boundary;
  S.tags.crease_method = result.scheme.crease_method;
  S.tags.smooth_triangles = result.scheme.smooth_triangles;
  for (int v = 0; v < L.num_vertices(); ++v)
    if (L.t_vertex[v]) S.tags.t_vertices.push_back(v);
  return S;
}

SurfaceMesh subdivide(const RawMesh& cage, const SubdivOptions& options, SubdivStats* stats) {
  SubdivResult R = refine(cage, options, stats);
  SurfaceMesh S = to_surface_mesh(R);
  if (options.limit) {
    LimitResult lim = evaluate_limit(R.levels.back(), R.scheme);
    S.points = lim.positions;
    S.normals = lim.normals;
    S.at_limit = true;
  }
  return S;
}

}  // namespace qc
