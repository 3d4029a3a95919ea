// OpenSubdiv bridge and cross-check (see osd_bridge.h).
#include "subdiv/osd_bridge.h"

#include "core/constants.h"
#include "core/errors.h"
#include "subdiv/limit.h"

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>

namespace qc {
namespace {

using namespace OpenSubdiv;

struct P3 {
  double x = 0, y = 0, z = 0;
  void Clear(void* = nullptr) { x = y = z = 0; }
  void AddWithWeight(const P3& s, double w) {
    x += w * s.x;
    y += w * s.y;
    z += w * s.z;
  }
};

std::string g_osd_error;
void osd_error_callback(Far::ErrorType err, const char* message) {
  if (err == Far::FAR_NO_ERROR) return;
  if (g_osd_error.empty()) g_osd_error = message ? message : "unknown OpenSubdiv error";
}

Vec3d to_vec(const P3& p) { return Vec3d(p.x, p.y, p.z); }

struct OsdHandle {
  std::unique_ptr<Far::TopologyRefiner> refiner;
};

OsdHandle create_refiner(const RawMesh& cage, const SchemeOptions& scheme, int levels) {
  const int nv = static_cast<int>(cage.points.size());
  const std::string src = cage.source.empty() ? std::string("cage") : cage.source;
  std::vector<int> nverts;
  std::vector<Far::Index> indices;
  for (size_t f = 0; f < cage.faces.size(); ++f) {
    if (cage.faces[f].size() < 3) throw InputError(src, 0, "face " + std::to_string(f) + " has fewer than 3 vertices");
    for (int v : cage.faces[f]) {
      if (v < 0 || v >= nv) throw InputError(src, 0, "face " + std::to_string(f) + " uses an out-of-range vertex");
      indices.push_back(v);
    }
    nverts.push_back(static_cast<int>(cage.faces[f].size()));
  }
  std::vector<Far::Index> crease_pairs;
  std::vector<float> crease_w;
  for (const auto& c : cage.tags.creases) {
    if (c.v0 < 0 || c.v0 >= nv || c.v1 < 0 || c.v1 >= nv) continue;
    crease_pairs.push_back(c.v0);
    crease_pairs.push_back(c.v1);
    crease_w.push_back(static_cast<float>(std::max(0.0, c.sharpness)));
  }
  std::vector<Far::Index> corner_v;
  std::vector<float> corner_w;
  for (const auto& c : cage.tags.corners) {
    if (c.v < 0 || c.v >= nv) continue;
    corner_v.push_back(c.v);
    corner_w.push_back(static_cast<float>(std::max(0.0, c.sharpness)));
  }
  std::vector<Far::Index> holes;
  for (int h : cage.tags.holes)
    if (h >= 0 && h < static_cast<int>(cage.faces.size())) holes.push_back(h);

  Far::TopologyDescriptor desc;
  desc.numVertices = nv;
  desc.numFaces = static_cast<int>(cage.faces.size());
  desc.numVertsPerFace = nverts.data();
  desc.vertIndicesPerFace = indices.data();
  desc.numCreases = static_cast<int>(crease_w.size());
  desc.creaseVertexIndexPairs = crease_pairs.data();
  desc.creaseWeights = crease_w.data();
  desc.numCorners = static_cast<int>(corner_w.size());
  desc.cornerVertexIndices = corner_v.data();
  desc.cornerWeights = corner_w.data();
  desc.numHoles = static_cast<int>(holes.size());
  desc.holeIndices = holes.data();

  Sdc::Options o;  // defaults differ from ours (VTX_BOUNDARY_NONE): set everything
  switch (scheme.boundary) {
    case BoundaryInterpolation::None: o.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_NONE); break;
    case BoundaryInterpolation::EdgeOnly: o.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY); break;
    case BoundaryInterpolation::EdgeAndCorner:
      o.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
      break;
  }
  o.SetFVarLinearInterpolation(Sdc::Options::FVAR_LINEAR_ALL);
  o.SetCreasingMethod(scheme.crease_method == CreaseMethod::Chaikin ? Sdc::Options::CREASE_CHAIKIN
                                                                    : Sdc::Options::CREASE_UNIFORM);
  o.SetTriangleSubdivision(scheme.smooth_triangles ? Sdc::Options::TRI_SUB_SMOOTH : Sdc::Options::TRI_SUB_CATMARK);

  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  g_osd_error.clear();
  Far::SetErrorCallback(osd_error_callback);
  OsdHandle h;
  h.refiner.reset(Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, o)));
  if (!h.refiner || !g_osd_error.empty())
    throw InputError(src, 0, "OpenSubdiv rejected the cage: " + (g_osd_error.empty() ? std::string("Create failed") : g_osd_error));
  Far::TopologyRefiner::UniformOptions uo(levels);
  uo.fullTopologyInLastLevel = true;  // Limit() needs it
  h.refiner->RefineUniform(uo);
  if (!g_osd_error.empty()) throw InputError(src, 0, "OpenSubdiv refinement failed: " + g_osd_error);
  return h;
}

OsdRefinement run(const OsdHandle& h, const RawMesh& cage, int levels, OsdLimit limit) {
  const Far::TopologyRefiner& R = *h.refiner;
  OsdRefinement out;
  std::vector<P3> cur(cage.points.size());
  for (size_t i = 0; i < cage.points.size(); ++i) cur[i] = {cage.points[i][0], cage.points[i][1], cage.points[i][2]};
  Far::PrimvarRefinerReal<double> pr(R);
  auto push = [&](const std::vector<P3>& v) {
    out.points.emplace_back();
    for (const auto& p : v) out.points.back().push_back(to_vec(p));
  };
  push(cur);
  {
    Far::TopologyLevel const& t = R.GetLevel(levels);
    out.faces.resize(t.GetNumFaces());
    for (int f = 0; f < t.GetNumFaces(); ++f) {
      auto fv = t.GetFaceVertices(f);
      out.faces[f].assign(fv.begin(), fv.end());
    }
  }
  for (int l = 1; l <= levels; ++l) {
    std::vector<P3> next(R.GetLevel(l).GetNumVertices());
    P3* src = cur.data();
    P3* dst = next.data();
    pr.Interpolate(l, src, dst);
    cur.swap(next);
    push(cur);
  }
  if (limit == OsdLimit::Evaluate) {
    // PrimvarRefiner::Limit sizes its mask buffer by the last level's max valence, which Vtr
    // inherits from the base level; with tangents it writes one face weight per incident face and
    // overflows the heap where a refined vertex has more incident components than that (e.g. the
    // edge point of an edge shared by 100 faces, catmark_nonman_edge100). Only positions then.
    int base_valence = 0;
    {
      Far::TopologyLevel const& b = R.GetLevel(0);
      for (int f = 0; f < b.GetNumFaces(); ++f) base_valence = std::max(base_valence, b.GetFaceVertices(f).size());
      for (int v = 0; v < b.GetNumVertices(); ++v)
        base_valence = std::max({base_valence, b.GetVertexFaces(v).size(), b.GetVertexEdges(v).size()});
    }
    int last_valence = 0;
    Far::TopologyLevel const& t = R.GetLevel(levels);
    for (int v = 0; v < t.GetNumVertices(); ++v)
      last_valence = std::max({last_valence, t.GetVertexFaces(v).size(), t.GetVertexEdges(v).size()});
    out.tangents_available = last_valence <= base_valence;
    std::vector<P3> pos(cur.size()), t1(cur.size()), t2(cur.size());
    g_osd_error.clear();
    P3* src = cur.data();
    P3* dp = pos.data();
    P3* d1 = t1.data();
    P3* d2 = t2.data();
    if (out.tangents_available)
      pr.Limit(src, dp, d1, d2);
    else
      pr.Limit(src, dp);
    if (!g_osd_error.empty()) throw InputError(cage.source, 0, "OpenSubdiv limit failed: " + g_osd_error);
    for (size_t i = 0; i < cur.size(); ++i) {
      out.limit_positions.push_back(to_vec(pos[i]));
      out.limit_tangent1.push_back(to_vec(t1[i]));
      out.limit_tangent2.push_back(to_vec(t2[i]));
    }
  }
  return out;
}

double bbox_diagonal(const std::vector<Vec3d>& pts) {
  if (pts.empty()) return 0;
  Vec3d lo = pts[0], hi = pts[0];
  for (const auto& p : pts) lo.minimize(p), hi.maximize(p);
  return (hi - lo).norm();
}

/// Per level, the vertices whose stencil reaches a T-vertex or a face holding one: their rule
/// differs from OpenSubdiv's by design, so they are excluded from the comparison.
std::vector<std::vector<char>> t_influence(const SubdivResult& ours) {
  const int L = static_cast<int>(ours.levels.size());
  std::vector<std::vector<char>> infl(L);
  auto face_differs = [&](const SubdivLevel& lev, const std::vector<char>& inf, int f) {
    for (size_t i = 0; i < lev.faces[f].size(); ++i)
      if (lev.face_t[f][i] || inf[lev.faces[f][i]]) return true;
    return false;
  };
  infl[0].assign(ours.levels[0].num_vertices(), 0);
  for (int f = 0; f < ours.levels[0].num_faces(); ++f) {
    const auto& lev = ours.levels[0];
    bool tf = std::find(lev.face_t[f].begin(), lev.face_t[f].end(), 1) != lev.face_t[f].end();
    if (tf)
      for (int v : lev.faces[f]) infl[0][v] = 1;
  }
  for (int l = 1; l < L; ++l) {
    const SubdivLevel& P = ours.levels[l - 1];
    const SubdivLevel& C = ours.levels[l];
    const auto& ip = infl[l - 1];
    infl[l].assign(C.num_vertices(), 0);
    std::vector<char> fd(P.num_faces());
    for (int f = 0; f < P.num_faces(); ++f) fd[f] = face_differs(P, ip, f) ? 1 : 0;
    for (int v = 0; v < C.num_vertices(); ++v) {
      int k = C.origin_kind[v], p = C.origin_index[v];
      bool x = false;
      if (k == 1) {
        x = fd[p];
      } else if (k == 2) {
        const auto& ev = P.edges[p];
        x = ip[ev[0]] || ip[ev[1]] || P.t_vertex[ev[0]] || P.t_vertex[ev[1]];
        for (int f : P.edge_faces[p]) x = x || fd[f];
      } else {
        x = ip[p] || P.t_vertex[p];
        for (int e : P.vert_edges[p]) x = x || ip[P.edges[e][0]] || ip[P.edges[e][1]];
        for (int f : P.vert_faces[p]) x = x || fd[f];
      }
      infl[l][v] = x ? 1 : 0;
    }
  }
  return infl;
}

/// Maps our vertices to OpenSubdiv's through the hierarchy (child of vertex / face / edge, not by
/// index) and compares the refined points of every level into cmp. Returns the map of the last
/// level's vertices (-1 where there is no counterpart).
std::vector<int> compare_refined_points(const SubdivResult& ours, const OsdRefinement& osd,
                                        const Far::TopologyRefiner& R,
                                        const std::vector<std::vector<char>>& infl, double diag,
                                        OsdComparison& cmp) {
  const int L = static_cast<int>(ours.levels.size());
  std::vector<int> vmap(ours.levels[0].num_vertices()), fmap(ours.levels[0].num_faces());
  for (size_t i = 0; i < vmap.size(); ++i) vmap[i] = static_cast<int>(i);
  for (size_t i = 0; i < fmap.size(); ++i) fmap[i] = static_cast<int>(i);
  auto compare_points = [&](int l, const std::vector<int>& vm) {
    const auto& ourp = ours.levels[l].points;
    for (size_t v = 0; v < ourp.size(); ++v) {
      if (infl[l][v]) {
        ++cmp.excluded_points;
        continue;
      }
      if (vm[v] < 0) {
        ++cmp.unmapped;
        continue;
      }
      double d = (ourp[v] - osd.points[l][vm[v]]).norm() / diag;
      ++cmp.compared_points;
      if (d > cmp.max_refined_deviation) {
        cmp.max_refined_deviation = d;
        cmp.worst_level = l;
        cmp.worst_vertex = static_cast<int>(v);
      }
    }
  };
  compare_points(0, vmap);
  for (int l = 1; l < L; ++l) {
    const SubdivLevel& P = ours.levels[l - 1];
    const SubdivLevel& C = ours.levels[l];
    Far::TopologyLevel const& op = R.GetLevel(l - 1);
    // Edges through the faces (vertex pairs can repeat around degenerate edges), then FindEdge.
    std::vector<int> emap(P.edges.size(), -1);
    std::vector<int> frot(P.num_faces(), 0);  // OSD corner = (our corner + frot) % n
    for (int f = 0; f < P.num_faces(); ++f) {
      if (fmap[f] < 0) continue;
      auto ofv = op.GetFaceVertices(fmap[f]);
      auto ofe = op.GetFaceEdges(fmap[f]);
      const auto& fv = P.faces[f];
      const int n = static_cast<int>(fv.size());
      if (ofv.size() != n) continue;
      for (int r = 0; r < n; ++r) {
        bool ok = true;
        for (int i = 0; i < n && ok; ++i) ok = vmap[fv[i]] == ofv[(i + r) % n];
        if (!ok) continue;
        for (int i = 0; i < n; ++i)
          if (emap[P.face_edges[f][i]] < 0) emap[P.face_edges[f][i]] = ofe[(i + r) % n];
        frot[f] = r;
        break;
      }
    }
    for (size_t e = 0; e < P.edges.size(); ++e) {
      int a = vmap[P.edges[e][0]], b = vmap[P.edges[e][1]];
      if (emap[e] < 0 && a >= 0 && b >= 0) emap[e] = op.FindEdge(a, b);
    }
    std::vector<int> nvmap(C.num_vertices(), -1), nfmap(C.num_faces(), -1);
    for (int v = 0; v < C.num_vertices(); ++v) {
      int k = C.origin_kind[v], p = C.origin_index[v];
      int r = -1;
      if (k == 0 && vmap[p] >= 0) r = op.GetVertexChildVertex(vmap[p]);
      if (k == 1 && fmap[p] >= 0) r = op.GetFaceChildVertex(fmap[p]);
      if (k == 2 && emap[p] >= 0) r = op.GetEdgeChildVertex(emap[p]);
      nvmap[v] = r >= 0 ? r : -1;
    }
    for (int f = 0; f < C.num_faces(); ++f) {  // Vtr orders child faces by parent corner
      int pf = C.face_parent[f];
      int pc = C.face_parent_corner[f];
      if (fmap[pf] < 0) continue;
      auto kids = op.GetFaceChildFaces(fmap[pf]);
      int n = static_cast<int>(P.faces[pf].size());
      int oc = (pc + frot[pf]) % n;
      if (oc < kids.size()) nfmap[f] = kids[oc];
    }
    vmap.swap(nvmap);
    fmap.swap(nfmap);
    compare_points(l, vmap);
  }
  return vmap;
}

/// Back-to-back face pairs (same vertex set, opposite winding) bound a doubly covered sheet whose
/// limit normal has no defined sign; returns a flag per last-level face descending from one.
std::vector<char> back_to_back_faces(const SubdivResult& ours) {
  const int L = static_cast<int>(ours.levels.size());
  std::vector<char> twin(ours.levels[0].num_faces(), 0);
  const auto& L0 = ours.levels[0];
  std::map<std::vector<int>, std::vector<int>> by_set;
  for (int f = 0; f < L0.num_faces(); ++f) {
    std::vector<int> key = L0.faces[f];
    std::sort(key.begin(), key.end());
    by_set[key].push_back(f);
  }
  for (const auto& kv : by_set)
    if (kv.second.size() > 1)
      for (int f : kv.second) twin[f] = 1;
  for (int l = 1; l < L; ++l) {
    std::vector<char> next(ours.levels[l].num_faces());
    for (int f = 0; f < ours.levels[l].num_faces(); ++f) next[f] = twin[ours.levels[l].face_parent[f]];
    twin.swap(next);
  }
  return twin;
}

/// A limit normal is the cross product of two limit tangents, each a stencil sum over points of
/// magnitude up to R (the largest coordinate of the last level). Its direction is known to about
/// delta / p radians, with delta = kStencilRoundOff * eps * R the round-off of such a sum and
/// p = |t1 x t2| / max(|t1|, |t2|) the shorter tangent's component across the longer. Where that
/// bound exceeds kNormalRoundOffRad (well below any normal tolerance) the normal is round-off on
/// both sides and is skipped like an undefined one: a folded or pinched limit surface, a boundary
/// corner whose two edges are collinear.
constexpr double kStencilRoundOff = 4.0;
constexpr double kNormalRoundOffRad = 1e-8;

/// Limit positions and normals on the last level, compared into cmp (vmap: compare_refined_points,
/// il: t_influence of the last level, twin: back_to_back_faces).
void compare_limit(const SubdivResult& ours, const OsdRefinement& osd, const std::vector<char>& il,
                   const std::vector<int>& vmap, const std::vector<char>& twin, double diag,
                   OsdComparison& cmp) {
  const SubdivLevel& last = ours.levels.back();
  LimitResult lim = evaluate_limit(last, ours.scheme);
  double coord = 0;
  for (const Vec3d& p : last.points) coord = std::max(coord, p.max_abs());
  const double round_off = kStencilRoundOff * std::numeric_limits<double>::epsilon() * coord;
  for (int v = 0; v < last.num_vertices(); ++v) {
    bool near_t = il[v] || last.t_vertex[v];
    for (int e : last.vert_edges[v]) near_t = near_t || il[last.edges[e][0]] || il[last.edges[e][1]];
    for (int f : last.vert_faces[v])
      for (size_t i = 0; i < last.faces[f].size(); ++i)
        near_t = near_t || last.face_t[f][i] || il[last.faces[f][i]];
    if (near_t || vmap[v] < 0) {
      ++cmp.skipped_normals;
      continue;
    }
    int o = vmap[v];
    double d = (lim.positions[v] - osd.limit_positions[o]).norm() / diag;
    ++cmp.compared_limit;
    cmp.max_limit_deviation = std::max(cmp.max_limit_deviation, d);
    // Normals: undefined at valence-2 smooth vertices (docs/subdivision.md), non-manifold /
    // isolated ones.
    bool on_twin = false;
    for (int f : last.vert_faces[v]) on_twin = on_twin || twin[f];
    bool skip = !osd.tangents_available || on_twin || !last.vert_ordered[v] || last.vert_nonmanifold[v] ||
                last.vert_edges[v].empty() ||
                ((last.rule[v] == VertexRule::Smooth || last.rule[v] == VertexRule::Dart) &&
                 last.vert_faces[v].size() == 2);
    Vec3d on = OpenMesh::cross(osd.limit_tangent1[o], osd.limit_tangent2[o]);
    double longer = std::max(osd.limit_tangent1[o].norm(), osd.limit_tangent2[o].norm());
    if (!skip && (longer == 0 || on.norm() / longer * kNormalRoundOffRad <= round_off)) skip = true;
    std::vector<Vec3d> cands = skip ? std::vector<Vec3d>{} : limit_normal_candidates(last, v);
    if (cands.empty()) {
      ++cmp.skipped_normals;
      continue;
    }
    on /= on.norm();
    double best = 1e9;
    for (const auto& c : cands) {
      double ang = std::atan2(OpenMesh::cross(c, on).norm(), OpenMesh::dot(c, on)) * 180.0 / kPi;
      best = std::min(best, ang);
    }
    ++cmp.compared_normals;
    cmp.max_normal_angle_deg = std::max(cmp.max_normal_angle_deg, best);
  }
}

}  // namespace

OsdRefinement osd_refine(const RawMesh& cage, const SchemeOptions& scheme, int levels, OsdLimit limit) {
  if (levels < 0 || levels > 10) throw UsageError("levels must be in [0,10]");
  OsdHandle h = create_refiner(cage, scheme, levels);
  return run(h, cage, levels, limit);
}

OsdComparison compare_with_opensubdiv(const RawMesh& cage, const SubdivOptions& options) {
  SubdivResult ours = refine(cage, options);
  const int levels = options.levels;
  OsdHandle h = create_refiner(ours.cage, ours.scheme, levels);
  OsdRefinement osd = run(h, ours.cage, levels, OsdLimit::Evaluate);
  const Far::TopologyRefiner& R = *h.refiner;

  OsdComparison cmp;
  cmp.levels = levels;
  cmp.bbox_diagonal = bbox_diagonal(ours.cage.points);
  const double diag = cmp.bbox_diagonal > 0 ? cmp.bbox_diagonal : 1.0;

  const std::vector<std::vector<char>> infl = t_influence(ours);
  const std::vector<int> vmap = compare_refined_points(ours, osd, R, infl, diag, cmp);
  const std::vector<char> twin = back_to_back_faces(ours);
  cmp.osd_tangents_available = osd.tangents_available;
  compare_limit(ours, osd, infl.back(), vmap, twin, diag, cmp);
  return cmp;
}

}  // namespace qc
