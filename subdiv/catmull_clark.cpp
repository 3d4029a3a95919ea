// Uniform Catmull-Clark refinement (see catmull_clark.h; paper §5 for the T-vertex rule).
#include "subdiv/catmull_clark.h"

#include "core/errors.h"
#include "core/parallel.h"
#include "subdiv/cage.h"
#include "subdiv/level_tables.h"
#include "subdiv/limit.h"
#include "subdiv/t_split.h"

#include <algorithm>
#include <cmath>
#include <span>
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

// Masks -----------------------------------------------------------------------------------------
struct VMask {
  double v = 0;
  std::vector<double> e, f;  // sized to the vertex's edges / faces (zeros when absent)
};

void smooth_vertex_mask(int nedges, int nfaces, VMask& m) {
  m.e.assign(nedges, 0.0);
  m.f.assign(nfaces, 0.0);
  if (nfaces == 0) {  // isolated vertex: keep its position
    m.v = 1.0;
    return;
  }
  m.v = static_cast<double>(nfaces - 2) / static_cast<double>(nfaces);
  double w = 1.0 / static_cast<double>(nfaces * nfaces);
  for (auto& x : m.e) x = w;
  for (auto& x : m.f) x = w;
}

void crease_vertex_mask(int nedges, int nfaces, const float* sharp, VMask& m) {
  m.e.assign(nedges, 0.0);
  m.f.assign(nfaces, 0.0);
  m.v = 0.75;
  int ends[2];
  sdc::crease_ends(sharp, nedges, ends);
  m.e[ends[0]] = 0.125;
  m.e[ends[1]] = 0.125;
}

void rule_mask(int nedges, int nfaces, VertexRule r, const float* sharp, VMask& m) {
  if (r == VertexRule::Smooth || r == VertexRule::Dart) {
    smooth_vertex_mask(nedges, nfaces, m);
  } else if (r == VertexRule::Crease) {
    crease_vertex_mask(nedges, nfaces, sharp, m);
  } else {  // corner
    m.e.assign(nedges, 0.0);
    m.f.assign(nfaces, 0.0);
    m.v = 1.0;
  }
}

void check_cage(const RawMesh& cage) {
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
}

/// Far::TopologyRefinerFactoryBase::prepareComponentTagsAndSharpness semantics.
void sharpen_cage(LevelTables& L, const SchemeOptions& scheme) {
  for (int e = 0; e < L.num_edges(); ++e)
    if (L.ef(e).size() < 2 || L.edge_nonmanifold[e]) L.edge_sharpness[e] = sdc::kSharpInfinite;
  for (int v = 0; v < L.num_vertices(); ++v) {
    int nboundary = 0, nnonman = 0;
    for (int e : L.ve(v)) {
      nboundary += L.ef(e).size() < 2 ? 1 : 0;
      nnonman += L.edge_nonmanifold[e] ? 1 : 0;
    }
    const int nfaces = static_cast<int>(L.vf(v).size());
    const int nedges = static_cast<int>(L.ve(v).size());
    bool topo_corner = nfaces == 1 && nedges == 2;
    if (topo_corner && scheme.boundary == BoundaryInterpolation::EdgeAndCorner) {
      L.vert_sharpness[v] = sdc::kSharpInfinite;
    } else if (L.vert_nonmanifold[v]) {
      if (!(nnonman == 2 && nboundary == 0 && nfaces > nedges)) L.vert_sharpness[v] = sdc::kSharpInfinite;
    }
  }
}

LevelTables cage_tables(const RawMesh& cage, const SchemeOptions& scheme,
                        const std::vector<std::array<int, 2>>& t_vertex_faces) {
  check_cage(cage);
  LevelTables L;
  const int nv = static_cast<int>(cage.points.size());
  L.points = cage.points;
  size_t total = 0;
  for (const auto& f : cage.faces) total += f.size();
  L.face_verts.reserve(total);
  L.face_t.reserve(total);
  L.face_edges.reserve(total);
  std::vector<char> t;
  for (const auto& f : cage.faces) {
    t.assign(f.size(), 0);
    L.add_face(f, t, {});
  }
  for (const auto& tf : t_vertex_faces) {
    int v = tf[0], f = tf[1];
    if (f < 0 || f >= L.num_faces()) continue;
    for (int c = L.face_offset[f]; c < L.face_offset[f + 1]; ++c)
      if (L.face_verts[c] == v) L.face_t[c] = 1;
  }
  L.face_hole.assign(L.num_faces(), 0);
  for (int h : cage.tags.holes)
    if (h >= 0 && h < L.num_faces()) L.face_hole[h] = 1;
  build_face_edges(L);
  L.edge_sharpness.assign(L.num_edges(), 0.0f);
  L.vert_sharpness.assign(nv, 0.0f);
  for (const auto& c : cage.tags.creases) {
    int e = L.find_edge(c.v0, c.v1);
    if (e >= 0) L.edge_sharpness[e] = static_cast<float>(std::max(0.0, c.sharpness));
  }
  for (const auto& c : cage.tags.corners)
    if (c.v >= 0 && c.v < nv) L.vert_sharpness[c.v] = static_cast<float>(std::max(0.0, c.sharpness));
  sharpen_cage(L, scheme);
  compute_rules(L);
  validate_t_vertices(L);
  return L;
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
  return to_level(cage_tables(cage, scheme, t_vertex_faces));
}

namespace {

/// refine_level's steps over one parent level P, writing the child level C: face points, child
/// edge sharpness, vertex points, edge points, T-vertex points, child faces and edges, then the
/// child's topology and tags. Members are named as the step code uses them.
class LevelRefiner {
 public:
  LevelRefiner(const LevelTables& parent, const SchemeOptions& scheme_options, int thread_count)
      : P(parent), scheme(scheme_options), nv(P.num_vertices()), nf(P.num_faces()), ne(P.num_edges()),
        threads(resolve_threads(thread_count)) {}

  LevelTables run() {
    C.parent_counts = {nv, nf, ne};
    assign_large(C.points, static_cast<size_t>(nv + nf + ne), Vec3d(0, 0, 0));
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
  int other_face(int e, int f) const {
    const auto ef = P.ef(e);
    return ef[0] == f ? ef[1] : ef[0];
  }

  void face_points();
  void child_edge_sharpness();
  void vertex_points();
  void mask_vertex_point(int v);
  void edge_point(int e);
  void edge_points();
  void t_vertex_points();
  void child_faces();
  void children_of(int f, int first_child, size_t first_corner);
  void child_topology_and_tags();

  const LevelTables& P;
  const SchemeOptions& scheme;
  const int nv, nf, ne;
  const int threads;
  LevelTables C;
  std::vector<std::array<float, 2>> csharp;  // child edge sharpness at edges[e][0], edges[e][1]
  int n_interior = 0;                        // child edges inside parent faces (listed first)
};

// Face points: centroid of the geometric corners.
void LevelRefiner::face_points() {
  parallel_for(threads, nf, [&](int f) {
    Vec3d s(0, 0, 0);
    int n = 0;
    for (int c = P.face_offset[f]; c < P.face_offset[f + 1]; ++c)
      if (!P.face_t[c]) s += P.points[P.face_verts[c]], ++n;
    C.points[fchild(f)] = s / static_cast<double>(n);
  });
}

// Child edge sharpness at both ends.
void LevelRefiner::child_edge_sharpness() {
  reserve_large(csharp, static_cast<size_t>(ne));
  csharp.resize(ne);
  parallel_for(threads, ne, [&](int e) {
    float s = P.edge_sharpness[e];
    for (int i = 0; i < 2; ++i) {
      if (!sdc::is_semi_sharp(s)) {
        csharp[e][i] = s;
        continue;
      }
      std::vector<float> buf;
      for (int ve : P.ve(P.edges[e][i])) buf.push_back(P.edge_sharpness[ve]);
      csharp[e][i] = sdc::subdivide_edge_sharpness_at_vertex(s, static_cast<int>(buf.size()), buf.data(),
                                                             scheme.crease_method);
    }
  });
}

// Vertex points (Sdc::Scheme::ComputeVertexVertexMask). The smooth rule without sharp child
// edges (almost every vertex) sums the same terms in the same order as the general mask.
void LevelRefiner::vertex_points() {
  parallel_for(threads, nv, [&](int v) {
    if (P.t_vertex[v]) return;
    const auto ve = P.ve(v);
    const auto vf = P.vf(v);
    bool smooth = (P.rule[v] == VertexRule::Smooth || P.rule[v] == VertexRule::Dart) && !vf.empty();
    if (!smooth) {
      mask_vertex_point(v);
      return;
    }
    const int n = static_cast<int>(vf.size());
    const double mv = static_cast<double>(n - 2) / static_cast<double>(n);
    const double w = 1.0 / static_cast<double>(n * n);
    Vec3d p(0, 0, 0);
    for (int f : vf) p += w * C.points[fchild(f)];
    for (int e : ve) p += w * P.points[P.edges[e][0] == v ? P.edges[e][1] : P.edges[e][0]];
    p += mv * P.points[v];
    C.points[vchild(v)] = p;
  });
}

void LevelRefiner::mask_vertex_point(int v) {
  const auto ve = P.ve(v);
  const auto vf = P.vf(v);
  const int n = static_cast<int>(ve.size()), nfv = static_cast<int>(vf.size());
  VMask pm, cm;
  std::vector<float> pes(n), ces(n);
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
    smooth_vertex_mask(n, nfv, pm);
  } else {
    rule_mask(n, nfv, pr, pes.data(), pm);
    if (cr != pr) {
      rule_mask(n, nfv, cr, ces.data(), cm);
      double pw = sdc::fractional_weight(P.vert_sharpness[v], cvs, n, pes.data(), ces.data(), scheme.crease_method);
      double cw = 1.0 - pw;
      pm.v = pw * pm.v + cw * cm.v;
      for (size_t i = 0; i < pm.e.size(); ++i) pm.e[i] = pw * pm.e[i] + cw * cm.e[i];
      for (size_t i = 0; i < pm.f.size(); ++i) pm.f[i] = pw * pm.f[i] + cw * cm.f[i];
    }
  }
  Vec3d p(0, 0, 0);
  for (int i = 0; i < nfv; ++i)
    if (pm.f[i] != 0.0) p += pm.f[i] * C.points[fchild(vf[i])];
  for (int i = 0; i < n; ++i) {
    if (pm.e[i] == 0.0) continue;
    int o = P.edges[ve[i]][0] == v ? P.edges[ve[i]][1] : P.edges[ve[i]][0];
    p += pm.e[i] * P.points[o];
  }
  p += pm.v * P.points[v];
  C.points[vchild(v)] = p;
}

// Edge points (Sdc::Scheme::ComputeEdgeVertexMask).
void LevelRefiner::edge_points() {
  parallel_for(threads, ne, [&](int e) { edge_point(e); });
}

void LevelRefiner::edge_point(int e) {
  const auto ef = P.ef(e);
  const int nfe = static_cast<int>(ef.size());
  double fw_small[4];
  std::vector<double> fw_large(nfe > 4 ? nfe : 0);
  const std::span<double> fw(nfe > 4 ? fw_large.data() : fw_small, static_cast<size_t>(nfe));
  std::fill(fw.begin(), fw.end(), 0.0);
  float s = P.edge_sharpness[e];
  int csc = (sdc::is_sharp(csharp[e][0]) ? 1 : 0) + (sdc::is_sharp(csharp[e][1]) ? 1 : 0);
  VertexRule cr = sdc::vertex_rule(0.0f, csc);
  double vw0, vw1;
  auto smooth = [&]() {
    bool tri0 = false, tri1 = false, use_tri = scheme.smooth_triangles && nfe == 2;
    if (use_tri) {
      tri0 = P.geometric_size(ef[0]) == 3;
      tri1 = P.geometric_size(ef[1]) == 3;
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

// T-vertices: the child is the edge point of the long edge (paper §5); the edge points of the
// two short edges become next level's T-vertices at the midpoints of their long edges.
void LevelRefiner::t_vertex_points() {
  auto span_of = [&](int t, int& a, int& b, int& e1, int& e2) {
    const int F = P.t_face[t];
    const auto fv = P.fv(F);
    const auto fe = P.fe(F);
    const int n = static_cast<int>(fv.size());
    const int k = static_cast<int>(std::find(fv.begin(), fv.end(), t) - fv.begin());
    a = fv[(k + n - 1) % n], b = fv[(k + 1) % n];
    e1 = fe[(k + n - 1) % n], e2 = fe[k];
    return F;
  };
  int a, b, e1, e2;
  for (int t = 0; t < nv; ++t) {
    if (!P.t_vertex[t]) continue;
    const int F = span_of(t, a, b, e1, e2);
    const int g1 = other_face(e1, F), g2 = other_face(e2, F);
    Vec3d smooth = 0.25 * (P.points[a] + P.points[b]) + 0.25 * C.points[fchild(F)] +
                   0.125 * (C.points[fchild(g1)] + C.points[fchild(g2)]);
    Vec3d crease = 0.5 * (P.points[a] + P.points[b]);
    double s = std::min(P.edge_sharpness[e1], P.edge_sharpness[e2]);
    double w = std::clamp(s, 0.0, 1.0);
    C.points[vchild(t)] = w * crease + (1.0 - w) * smooth;
  }
  for (int t = 0; t < nv; ++t) {
    if (!P.t_vertex[t]) continue;
    span_of(t, a, b, e1, e2);
    C.points[echild(e1)] = 0.5 * (C.points[vchild(a)] + C.points[vchild(t)]);
    C.points[echild(e2)] = 0.5 * (C.points[vchild(t)] + C.points[vchild(b)]);
  }
}

// Child faces (one per geometric corner) with their edges built structurally like Vtr: parent
// edge e has children 2e (at edges[e][0]) and 2e+1; then one interior edge per geometric span.
// Like Vtr: interior (face) edges first, then the two children of each parent edge.
void LevelRefiner::child_faces() {
  // Parent face f's children are child faces [face_base[f], face_base[f + 1]) (one per geometric
  // corner, in corner order) with their interior edges at the same indices, and corners from
  // corner_base[f]: 4 per child plus 1 per T-vertex on its two spans. So every parent face is
  // written independently, in the order a sequential pass would append them.
  std::vector<int> face_base(static_cast<size_t>(nf) + 1, 0);
  std::vector<size_t> corner_base(static_cast<size_t>(nf) + 1, 0);
  for (int f = 0; f < nf; ++f) {
    const int g = P.geometric_size(f);
    face_base[f + 1] = face_base[f] + g;
    corner_base[f + 1] = corner_base[f] + 4 * static_cast<size_t>(g) + 2 * static_cast<size_t>(P.face_size(f) - g);
  }
  n_interior = face_base[nf];
  const size_t corners = corner_base[nf];
  reserve_large(C.edges, static_cast<size_t>(n_interior + 2 * ne));
  C.edges.resize(static_cast<size_t>(n_interior + 2 * ne));
  parallel_for(threads, ne, [&](int e) {
    C.edges[n_interior + 2 * e] = {vchild(P.edges[e][0]), echild(e)};
    C.edges[n_interior + 2 * e + 1] = {echild(e), vchild(P.edges[e][1])};
  });
  assign_large(C.face_offset, static_cast<size_t>(n_interior) + 1, 0);
  assign_large(C.face_verts, corners, 0);
  assign_large(C.face_t, corners, char{0});
  assign_large(C.face_edges, corners, 0);
  assign_large(C.face_hole, static_cast<size_t>(n_interior), char{0});
  assign_large(C.face_parent, static_cast<size_t>(n_interior), 0);
  assign_large(C.face_parent_corner, static_cast<size_t>(n_interior), 0);
  parallel_for(threads, nf, [&](int f) { children_of(f, face_base[f], corner_base[f]); });
}

void LevelRefiner::children_of(int f, int first_child, size_t first_corner) {
  auto child_half = [&](int c, bool towards_next) {  // child of the edge at corner slot c
    const int e = P.face_edges[c];
    const bool dir = P.edges[e][0] == P.face_verts[c];
    return n_interior + (dir == towards_next ? 2 * e + 1 : 2 * e);
  };
  auto child_from = [&](int c) { return child_half(c, false); };  // touching the corner
  auto child_to = [&](int c) { return child_half(c, true); };     // touching the next corner
  const int o = P.face_offset[f], n = P.face_size(f);
  const int* fv = P.face_verts.data() + o;
  const char* ft = P.face_t.data() + o;
  thread_local std::vector<int> span_edge;
  span_edge.assign(n, -1);
  int next_interior = first_child;
  for (int p = 0; p < n; ++p) {  // interior edge from the face point to each span's midpoint
    if (ft[p]) continue;
    int q = (p + 1) % n;
    int mid = ft[q] ? vchild(fv[q]) : echild(P.face_edges[o + p]);
    span_edge[p] = next_interior;
    C.edges[next_interior++] = {fchild(f), mid};
  }
  int child = first_child;
  size_t at = first_corner;
  for (int p = 0; p < n; ++p) {
    if (ft[p]) continue;
    int k = 0, m = 0;
    int cf[6], ce[6];
    char ct[6];
    const int q = (p + 1) % n, r = (p + n - 1) % n;
    const int rg = ft[r] ? (r + n - 1) % n : r;  // previous geometric corner
    cf[k] = vchild(fv[p]), ct[k++] = 0;
    cf[k] = echild(P.face_edges[o + p]), ct[k++] = ft[q] ? 1 : 0;
    ce[m++] = child_from(o + p);
    if (ft[q]) {  // forward span holds the T-vertex fv[q]
      cf[k] = vchild(fv[q]), ct[k++] = 0;
      ce[m++] = child_to(o + p);
    }
    cf[k] = fchild(f), ct[k++] = 0;
    ce[m++] = span_edge[p];
    if (ft[r]) {  // backward span holds the T-vertex fv[r]
      cf[k] = vchild(fv[r]), ct[k++] = 0;
      ce[m++] = span_edge[rg];
      cf[k] = echild(P.face_edges[o + r]), ct[k++] = 1;
      ce[m++] = child_from(o + r);
      ce[m++] = child_to(o + r);
    } else {
      cf[k] = echild(P.face_edges[o + r]), ct[k++] = 0;
      ce[m++] = span_edge[rg];
      ce[m++] = child_to(o + r);
    }
    for (int i = 0; i < k; ++i) {  // k == m: a face has as many edges as corners
      C.face_verts[at + i] = cf[i];
      C.face_t[at + i] = ct[i];
      C.face_edges[at + i] = ce[i];
    }
    at += static_cast<size_t>(k);
    C.face_offset[child + 1] = static_cast<int>(at);
    C.face_hole[child] = P.face_hole[f];
    C.face_parent[child] = f;
    C.face_parent_corner[child] = p;
    ++child;
  }
}

// Non-manifold tags inherited from the parent, incidences, sharpness, rules, T-vertices.
void LevelRefiner::child_topology_and_tags() {
  std::vector<char> enm, vnm;
  assign_large(enm, C.edges.size(), char{0});
  assign_large(vnm, C.points.size(), char{0});
  for (int e = 0; e < ne; ++e) enm[n_interior + 2 * e] = enm[n_interior + 2 * e + 1] = P.edge_nonmanifold[e];
  for (int v = 0; v < nv; ++v) vnm[vchild(v)] = P.vert_nonmanifold[v];
  for (int e = 0; e < ne; ++e) vnm[echild(e)] = P.edge_nonmanifold[e];
  complete_tables(C, enm, vnm, threads);
  assign_large(C.edge_sharpness, C.edges.size(), 0.0f);
  for (int e = 0; e < ne; ++e) {
    C.edge_sharpness[n_interior + 2 * e] = csharp[e][0];
    C.edge_sharpness[n_interior + 2 * e + 1] = csharp[e][1];
  }
  assign_large(C.vert_sharpness, C.points.size(), 0.0f);
  for (int v = 0; v < nv; ++v) C.vert_sharpness[v] = sdc::decrement(P.vert_sharpness[v]);
  compute_rules(C, threads);
  validate_t_vertices(C);
}

}  // namespace

LevelTables refine_level(const LevelTables& P, const SchemeOptions& scheme, int threads) {
  return LevelRefiner(P, scheme, threads).run();
}

SubdivLevel refine_level(const SubdivLevel& P, const SchemeOptions& scheme) {
  return to_level(refine_level(to_tables(P), scheme));
}

LevelTables extract_faces(const LevelTables& L, const std::vector<char>& keep, std::vector<int>* used_vertices) {
  LevelTables S;
  const int nv = L.num_vertices();
  std::vector<int> local;  // level vertex -> vertex of S
  std::vector<int> global;  // vertex of S -> level vertex
  if (used_vertices) {
    assign_large(local, static_cast<size_t>(nv), -1);
    for (int f = 0; f < L.num_faces(); ++f)
      if (keep[f])
        for (int v : L.fv(f)) local[v] = 0;
    for (int v = 0; v < nv; ++v)
      if (local[v] == 0) local[v] = static_cast<int>(global.size()), global.push_back(v);
    S.points.reserve(global.size());
    for (int v : global) S.points.push_back(L.points[v]);
  } else {
    S.points = L.points;
  }
  auto orig = [&](int v) { return used_vertices ? global[v] : v; };
  size_t total = 0;
  for (int f = 0; f < L.num_faces(); ++f) total += keep[f] ? static_cast<size_t>(L.face_size(f)) : 0;
  S.face_verts.reserve(total);
  S.face_t.reserve(total);
  S.face_edges.reserve(total);
  std::vector<int> corners;
  for (int f = 0; f < L.num_faces(); ++f) {
    if (!keep[f]) continue;
    corners.assign(L.fv(f).begin(), L.fv(f).end());
    if (used_vertices)
      for (int& v : corners) v = local[v];
    S.add_face(corners, L.ft(f), {});
    S.face_hole.push_back(L.face_hole[f]);
  }
  // Without non-manifold edges every vertex pair is one edge of the level: the subset's edges are
  // the level's, numbered by first use in face order as build_face_edges numbers them.
  const bool manifold =
      std::find(L.edge_nonmanifold.begin(), L.edge_nonmanifold.end(), 1) == L.edge_nonmanifold.end();
  std::vector<int> level_edge;  // edge of S -> edge of the level (manifold case)
  if (manifold) {
    std::vector<int> subset_edge;
    assign_large(subset_edge, static_cast<size_t>(L.num_edges()), -1);
    for (int f = 0, c = 0; f < L.num_faces(); ++f) {
      if (!keep[f]) continue;
      const int o = L.face_offset[f], n = L.face_size(f);
      for (int i = 0; i < n; ++i) {
        int& se = subset_edge[L.face_edges[o + i]];
        if (se < 0) {
          se = S.num_edges();
          S.edges.push_back({S.face_verts[c + i], S.face_verts[c + (i + 1) % n]});
          level_edge.push_back(L.face_edges[o + i]);
        }
        S.face_edges[c + i] = se;
      }
      c += n;
    }
    complete_tables(S, {}, {});
  } else {
    build_face_edges(S);
  }
  const int ns = S.num_vertices();
  for (int v = 0; v < ns; ++v) S.vert_nonmanifold[v] = S.vert_nonmanifold[v] || L.vert_nonmanifold[orig(v)];
  S.edge_sharpness.assign(S.edges.size(), 0.0f);
  for (int e = 0; e < S.num_edges(); ++e) {
    int full = manifold ? level_edge[e] : L.find_edge(orig(S.edges[e][0]), orig(S.edges[e][1]));
    if (full >= 0) {
      S.edge_sharpness[e] = L.edge_sharpness[full];
      S.edge_nonmanifold[e] = S.edge_nonmanifold[e] || L.edge_nonmanifold[full];
    }
  }
  S.vert_sharpness.resize(ns);
  S.rule.resize(ns);
  for (int v = 0; v < ns; ++v) {
    S.vert_sharpness[v] = L.vert_sharpness[orig(v)];
    S.rule[v] = S.vf(v).empty() ? VertexRule::Smooth : L.rule[orig(v)];  // unused vertex: kept in place
  }
  validate_t_vertices(S);
  if (used_vertices) *used_vertices = std::move(global);
  return S;
}

SubdivLevel extract_faces(const SubdivLevel& L, const std::vector<char>& keep) {
  return to_level(extract_faces(to_tables(L), keep));
}

namespace {

/// The cage refine() and subdivide() refine: split so that no edge holds two T-vertices, with
/// the (vertex, face) pairs of its T-vertices; the input itself when T-vertices are off.
struct PreparedCage {
  RawMesh split;
  bool is_split = false;
  std::vector<std::array<int, 2>> t_vertex_faces;
  TSplitStats t_stats;
};

PreparedCage prepare_cage(const RawMesh& cage, const SubdivOptions& options) {
  if (options.levels < 0 || options.levels > 10)
    throw UsageError("subdivision levels must be in [0,10], got " + std::to_string(options.levels));
  check_cage(cage);  // before T-vertex detection indexes by its corners
  PreparedCage p;
  if (options.t_vertices) {
    TSplitOptions to;
    to.angle_tolerance_deg = options.t_angle_tolerance_deg;
    p.split = split_t_edges(cage, to, &p.t_stats);
    p.is_split = true;
    // Again on the split cage: its T-vertices are tagged there (relaxed tolerance, quads).
    for (const auto& t : find_t_vertices(p.split, to)) p.t_vertex_faces.push_back({t.vertex, t.face});
  }
  return p;
}

void cage_stats(const RawMesh& cage, const PreparedCage& p, const LevelTables& L0, SubdivStats& st) {
  st.cage_vertices = static_cast<int>(cage.points.size());
  st.cage_faces = static_cast<int>(cage.faces.size());
  st.t_vertices = static_cast<int>(std::count(L0.t_vertex.begin(), L0.t_vertex.end(), 1));
  st.t_split_faces = p.t_stats.split_faces;
  st.nonmanifold_edges = static_cast<int>(std::count(L0.edge_nonmanifold.begin(), L0.edge_nonmanifold.end(), 1));
  st.nonmanifold_vertices = static_cast<int>(std::count(L0.vert_nonmanifold.begin(), L0.vert_nonmanifold.end(), 1));
  st.level_vertices.clear();
  st.level_faces.clear();
}

void level_stats(const LevelTables& L, SubdivStats& st) {
  st.level_vertices.push_back(L.num_vertices());
  st.level_faces.push_back(L.num_faces());
  st.final_t_vertices = static_cast<int>(std::count(L.t_vertex.begin(), L.t_vertex.end(), 1));
}

enum class SurfacePoints { Refined, LeftEmpty };

/// The level as a SurfaceMesh (hole faces dropped, creases as tags); points as refined, or left
/// empty for the caller to fill (the limit).
SurfaceMesh surface_of(const LevelTables& L, const SchemeOptions& scheme, SurfacePoints points) {
  SurfaceMesh S;
  if (points == SurfacePoints::Refined) S.points = L.points;
  S.t_vertex = L.t_vertex;
  S.faces.reserve(L.num_faces());
  for (int f = 0; f < L.num_faces(); ++f)
    if (!L.face_hole[f]) S.faces.emplace_back(L.fv(f).begin(), L.fv(f).end());
  for (int e = 0; e < L.num_edges(); ++e)
    if (L.edge_sharpness[e] > 0.0f && L.ef(e).size() == 2 && !L.edge_nonmanifold[e])
      S.tags.creases.push_back({L.edges[e][0], L.edges[e][1], static_cast<double>(L.edge_sharpness[e])});
  for (int v = 0; v < L.num_vertices(); ++v)
    if (L.vert_sharpness[v] > 0.0f) S.tags.corners.push_back({v, static_cast<double>(L.vert_sharpness[v])});
  S.tags.boundary = scheme.boundary;
  S.tags.crease_method = scheme.crease_method;
  S.tags.smooth_triangles = scheme.smooth_triangles;
  for (int v = 0; v < L.num_vertices(); ++v)
    if (L.t_vertex[v]) S.tags.t_vertices.push_back(v);
  return S;
}

}  // namespace

SubdivResult refine(const RawMesh& cage, const SubdivOptions& options, SubdivStats* stats) {
  PreparedCage p = prepare_cage(cage, options);
  SubdivResult R;
  R.scheme = resolve_scheme(cage.tags, options);
  R.cage = p.is_split ? std::move(p.split) : cage;
  LevelTables L = cage_tables(R.cage, R.scheme, p.t_vertex_faces);
  if (stats) cage_stats(cage, p, L, *stats);
  for (int l = 0;; ++l) {
    if (stats) level_stats(L, *stats);
    R.levels.push_back(to_level(L));
    if (l == options.levels) break;
    L = refine_level(L, R.scheme, options.threads);
  }
  return R;
}

SurfaceMesh to_surface_mesh(const SubdivResult& result) {
  return surface_of(to_tables(result.levels.back()), result.scheme, SurfacePoints::Refined);
}

SurfaceMesh subdivide(const RawMesh& cage, const SubdivOptions& options, SubdivStats* stats) {
  PreparedCage p = prepare_cage(cage, options);
  const SchemeOptions scheme = resolve_scheme(cage.tags, options);
  LevelTables L = cage_tables(p.is_split ? p.split : cage, scheme, p.t_vertex_faces);
  if (stats) cage_stats(cage, p, L, *stats);
  for (int l = 0;; ++l) {
    if (stats) level_stats(L, *stats);
    if (l == options.levels) break;
    L = refine_level(L, scheme, options.threads);
  }
  SurfaceMesh S = surface_of(L, scheme, options.limit ? SurfacePoints::LeftEmpty : SurfacePoints::Refined);
  if (options.limit) {
    evaluate_limit(L, scheme, S.points, S.normals, options.threads);
    S.at_limit = true;
  }
  return S;
}

}  // namespace qc
