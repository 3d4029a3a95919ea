// Input repair: RawMesh -> manifold, consistently oriented PolyMesh / TriMesh (see repair.h for the
// exact order of the steps and what each RepairReport count means). All topology decisions are made
// on index lists before OpenMesh sees a face, so add_face never meets a complex edge or vertex.
#include "core/repair.h"

#include "core/errors.h"
#include "core/geometry.h"

#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace qc {

namespace {

struct UnionFind {
  std::vector<int> p;
  explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int x) {
    while (p[static_cast<size_t>(x)] != x) {
      p[static_cast<size_t>(x)] = p[static_cast<size_t>(p[static_cast<size_t>(x)])];
      x = p[static_cast<size_t>(x)];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a > b) std::swap(a, b);
    p[static_cast<size_t>(b)] = a;  // smallest id is the root: deterministic
  }
};

double corner_angle(const Vec3d& a, const Vec3d& b, const Vec3d& c) {  // angle at b
  Vec3d u = a - b, v = c - b;
  double nu = u.norm(), nv = v.norm();
  if (nu == 0 || nv == 0) return 0;
  return std::atan2(OpenMesh::cross(u, v).norm(), OpenMesh::dot(u, v));
}
double min_angle(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  return std::min({corner_angle(c, a, b), corner_angle(a, b, c), corner_angle(b, c, a)});
}

/// Triangulates one polygon (indices into pts). Convex polygons: the fan from the corner that
/// maximises the minimal angle. Non-convex: ear clipping in the plane of the Newell normal, always
/// clipping the ear with the largest minimal angle.
void triangulate(const std::vector<Vec3d>& pts, const std::vector<int>& f, std::vector<std::array<int, 3>>& out) {
  const size_t n = f.size();
  if (n == 3) {
    out.push_back({f[0], f[1], f[2]});
    return;
  }
  if (n > 256) {
    // Huge non-convex polygons (e.g. a 10,000-gon): the searches below are O(n^2)-O(n^3). Fan from the
    // first corner instead: linear, never hangs; such faces are rare and reported as triangulated.
    for (size_t k = 1; k + 1 < n; ++k) out.push_back({f[0], f[k], f[k + 1]});
    return;
  }
  Vec3d nrm = newell_normal(pts, f);
  const double len = nrm.norm();
  nrm = len > 0 ? nrm / len : Vec3d(0, 0, 1);
  // Orthonormal basis of the plane.
  Vec3d ax = std::fabs(nrm[0]) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
  Vec3d e1 = OpenMesh::cross(nrm, ax).normalized();
  Vec3d e2 = OpenMesh::cross(nrm, e1);
  std::vector<Vec2d> q(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3d& p = pts[static_cast<size_t>(f[i])];
    q[i] = Vec2d(OpenMesh::dot(p, e1), OpenMesh::dot(p, e2));
  }
  auto cross2 = [](const Vec2d& a, const Vec2d& b, const Vec2d& c) {
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
  };
  bool convex = true;
  for (size_t i = 0; i < n && convex; ++i)
    if (cross2(q[(i + n - 1) % n], q[i], q[(i + 1) % n]) < 0) convex = false;
  auto P = [&](size_t i) -> const Vec3d& { return pts[static_cast<size_t>(f[i])]; };
  if (convex) {
    size_t best = 0;
    double best_val = -1;
    for (size_t c = 0; c < n; ++c) {
      double m = std::numeric_limits<double>::max();
      for (size_t k = 1; k + 1 < n; ++k) m = std::min(m, min_angle(P(c), P((c + k) % n), P((c + k + 1) % n)));
      if (m > best_val + 1e-12) {
        best_val = m;
        best = c;
      }
    }
    for (size_t k = 1; k + 1 < n; ++k) out.push_back({f[best], f[(best + k) % n], f[(best + k + 1) % n]});
    return;
  }
  std::vector<size_t> ring(n);
  std::iota(ring.begin(), ring.end(), 0);
  while (ring.size() > 3) {
    const size_t m = ring.size();
    size_t best = m;
    double best_val = -1;
    for (size_t i = 0; i < m; ++i) {
      size_t a = ring[(i + m - 1) % m], b = ring[i], c = ring[(i + 1) % m];
      if (cross2(q[a], q[b], q[c]) <= 0) continue;  // reflex or flat corner
      bool inside = false;
      for (size_t j = 0; j < m && !inside; ++j) {
        size_t d = ring[j];
        if (d == a || d == b || d == c) continue;
        inside = cross2(q[a], q[b], q[d]) >= 0 && cross2(q[b], q[c], q[d]) >= 0 && cross2(q[c], q[a], q[d]) >= 0;
      }
      if (inside) continue;
      double val = min_angle(P(a), P(b), P(c));
      if (val > best_val + 1e-12) {
        best_val = val;
        best = i;
      }
    }
    if (best == m) {  // no proper ear (self-intersecting polygon): clip the most convex corner
      double best_c = -std::numeric_limits<double>::max();
      for (size_t i = 0; i < m; ++i) {
        double c = cross2(q[ring[(i + m - 1) % m]], q[ring[i]], q[ring[(i + 1) % m]]);
        if (c > best_c) {
          best_c = c;
          best = i;
        }
      }
    }
    out.push_back({f[ring[(best + m - 1) % m]], f[ring[best]], f[ring[(best + 1) % m]]});
    ring.erase(ring.begin() + static_cast<long>(best));
  }
  out.push_back({f[ring[0]], f[ring[1]], f[ring[2]]});
}

/// The repaired index mesh, ready for OpenMesh.
struct Repaired {
  std::vector<Vec3d> points;
  std::vector<int> input_index;         // per output vertex
  std::vector<std::vector<int>> faces;  // in insertion (BFS) order, oriented
};

/// Whether polygons reach OpenMesh as they are (build_polymesh) or triangulated (build_trimesh).
enum class Polygons { Keep, Triangulate };

/// The steps of repair.h on index lists, one method each, run in that order by run(). Corner c =
/// off[f] + i is vertex faces[f][i]; halfedge c runs faces[f][i] -> faces[f][i+1].
struct Repairer {
  const RawMesh& raw;
  const Polygons polygons;
  const RepairOptions& opt;
  RepairReport& rep;
  size_t nv = 0;
  std::vector<char> referenced;  // per raw vertex: used by a face
  std::vector<int> remap;        // per raw vertex: the vertex it is welded into (itself if none)
  int unreferenced = 0;
  std::vector<std::vector<int>> faces;  // remapped faces that survive steps 3 and 4
  size_t nf = 0, nc = 0;
  std::vector<int> off, corner_face, corner_vertex, corner_next, corner_prev;
  std::vector<int> glue;          // halfedge -> glued partner halfedge
  std::vector<char> cut_vertex;   // vertex at the end of a cut edge (steps 5, 6)
  std::vector<signed char> orient;
  std::vector<int> bfs;           // faces in BFS order: the insertion order
  std::vector<int> cls;           // per corner: its class (fan) root
  std::vector<int> first_class;   // per welded vertex: class root of its first class
  std::vector<int> class_out;     // per class root: output vertex

  Repairer(const RawMesh& r, Polygons p, const RepairOptions& o, RepairReport& report)
      : raw(r), polygons(p), opt(o), rep(report) {}

  int cv(int c) const { return corner_vertex[static_cast<size_t>(c)]; }
  int cnext(int c) const { return corner_next[static_cast<size_t>(c)]; }
  int cprev(int c) const { return corner_prev[static_cast<size_t>(c)]; }

  Repaired run() {
    check_input();
    weld_vertices();
    drop_degenerate_faces();
    drop_duplicate_faces();
    if (polygons == Polygons::Triangulate) triangulate_faces();
    if (faces.empty()) throw InputError(raw.source, 0, "no usable faces after repair");
    index_corners();
    glue_edges();
    orient_components();
    split_fans();
    Repaired out;
    number_vertices(out);
    count_unused_vertices();
    emit_faces(out);
    return out;
  }

  /// NaN/Inf coordinates and bad face sizes or indices are errors.
  void check_input() {
    const std::string& src = raw.source;
    nv = raw.points.size();
    for (size_t i = 0; i < nv; ++i) {
      const Vec3d& p = raw.points[i];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        throw InputError(src, 0, "non-finite coordinate (NaN or Inf) at vertex " + std::to_string(i));
    }
    for (size_t i = 0; i < raw.faces.size(); ++i) {
      const long line = i < raw.face_lines.size() ? raw.face_lines[i] : 0;
      if (raw.faces[i].size() < 3) throw InputError(src, line, "face with fewer than 3 vertices");
      for (int v : raw.faces[i])
        if (v < 0 || static_cast<size_t>(v) >= nv)
          throw InputError(src, line, "vertex index " + std::to_string(v) + " out of range");
    }
  }

  /// Steps 1 (referenced vertices) and 2 (weld exact duplicates among them).
  void weld_vertices() {
    referenced.assign(nv, 0);
    for (const auto& f : raw.faces)
      for (int v : f) referenced[static_cast<size_t>(v)] = 1;
    remap.assign(nv, 0);
    std::iota(remap.begin(), remap.end(), 0);
    unreferenced = 0;
    for (char r : referenced) unreferenced += !r;
    if (opt.weld_exact_duplicates) {
      std::vector<int> order;
      order.reserve(nv);
      for (size_t i = 0; i < nv; ++i)
        if (referenced[i]) order.push_back(static_cast<int>(i));
      auto less = [&](int a, int b) {
        const Vec3d &p = raw.points[static_cast<size_t>(a)], &q = raw.points[static_cast<size_t>(b)];
        if (p[0] != q[0]) return p[0] < q[0];
        if (p[1] != q[1]) return p[1] < q[1];
        if (p[2] != q[2]) return p[2] < q[2];
        return a < b;
      };
      std::sort(order.begin(), order.end(), less);
      for (size_t i = 1; i < order.size(); ++i) {
        const Vec3d &p = raw.points[static_cast<size_t>(order[i])], &q = raw.points[static_cast<size_t>(order[i - 1])];
        if (p == q) {
          remap[static_cast<size_t>(order[i])] = remap[static_cast<size_t>(order[i - 1])];
          ++rep.welded_vertices;
        }
      }
    }
  }

  /// Step 3: degenerate faces (repeated vertex or zero Newell area).
  void drop_degenerate_faces() {
    faces.reserve(raw.faces.size());
    for (const auto& rf : raw.faces) {
      std::vector<int> f(rf.size());
      for (size_t i = 0; i < rf.size(); ++i) f[i] = remap[static_cast<size_t>(rf[i])];
      std::vector<int> s = f;
      std::sort(s.begin(), s.end());
      const Vec3d n = newell_normal(raw.points, f);  // zero area: all components exactly 0 (no underflow issue)
      if (std::adjacent_find(s.begin(), s.end()) != s.end() || (n[0] == 0.0 && n[1] == 0.0 && n[2] == 0.0)) {
        ++rep.degenerate_faces;
        continue;
      }
      faces.push_back(std::move(f));
    }
  }

  /// Step 3: faces with the same vertex set as an earlier one, in either orientation.
  void drop_duplicate_faces() {
    {
      // Sorted vertex sets in one flat array, ordered by (hash, set, index): equal sets are adjacent.
      std::vector<int> koff(faces.size() + 1, 0), kflat;
      for (size_t i = 0; i < faces.size(); ++i) koff[i + 1] = koff[i] + static_cast<int>(faces[i].size());
      kflat.reserve(static_cast<size_t>(koff.back()));
      std::vector<uint64_t> khash(faces.size());
      for (size_t i = 0; i < faces.size(); ++i) {
        const size_t b = kflat.size();
        kflat.insert(kflat.end(), faces[i].begin(), faces[i].end());
        std::sort(kflat.begin() + static_cast<long>(b), kflat.end());
        uint64_t h = 1469598103934665603ull ^ faces[i].size();
        for (size_t j = b; j < kflat.size(); ++j) h = (h ^ static_cast<uint32_t>(kflat[j])) * 1099511628211ull;
        khash[i] = h;
      }
      auto key_cmp = [&](int a, int b) {  // <0, 0, >0 on the sorted vertex sets
        const int na = koff[static_cast<size_t>(a) + 1] - koff[static_cast<size_t>(a)];
        const int nb = koff[static_cast<size_t>(b) + 1] - koff[static_cast<size_t>(b)];
        if (na != nb) return na < nb ? -1 : 1;
        for (int j = 0; j < na; ++j) {
          const int x = kflat[static_cast<size_t>(koff[static_cast<size_t>(a)] + j)];
          const int y = kflat[static_cast<size_t>(koff[static_cast<size_t>(b)] + j)];
          if (x != y) return x < y ? -1 : 1;
        }
        return 0;
      };
      std::vector<int> order(faces.size());
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(), [&](int a, int b) {
        if (khash[static_cast<size_t>(a)] != khash[static_cast<size_t>(b)])
          return khash[static_cast<size_t>(a)] < khash[static_cast<size_t>(b)];
        const int c = key_cmp(a, b);
        return c != 0 ? c < 0 : a < b;
      });
      std::vector<char> drop(faces.size(), 0);
      for (size_t i = 1; i < order.size(); ++i)
        if (key_cmp(order[i], order[i - 1]) == 0) {
          drop[static_cast<size_t>(order[i])] = 1;
          ++rep.duplicate_faces;
        }
      size_t w = 0;
      for (size_t i = 0; i < faces.size(); ++i)
        if (!drop[i]) {
          if (w != i) faces[w] = std::move(faces[i]);
          ++w;
        }
      faces.resize(w);
    }
  }

  /// Step 4 (build_trimesh only).
  void triangulate_faces() {
      std::vector<std::vector<int>> tris;
      tris.reserve(faces.size());
      std::vector<std::array<int, 3>> t;
      for (const auto& f : faces) {
        if (f.size() > 3) ++rep.triangulated_polygons;
        t.clear();
        triangulate(raw.points, f, t);
        for (const auto& x : t) tris.push_back({x[0], x[1], x[2]});
      }
      faces = std::move(tris);
  }

  /// Corner tables of the surviving faces.
  void index_corners() {
    // Corners: corner c = off[f] + i is vertex faces[f][i]; halfedge c runs faces[f][i] -> faces[f][i+1].
    nf = faces.size();
    off.assign(nf + 1, 0);
    for (size_t f = 0; f < nf; ++f) off[f + 1] = off[f] + static_cast<int>(faces[f].size());
    nc = static_cast<size_t>(off[nf]);
    corner_face.assign(nc, 0);
    for (size_t f = 0; f < nf; ++f)
      for (int c = off[f]; c < off[f + 1]; ++c) corner_face[static_cast<size_t>(c)] = static_cast<int>(f);
    corner_vertex.assign(nc, 0);
    corner_next.assign(nc, 0);
    corner_prev.assign(nc, 0);
    for (size_t f = 0; f < nf; ++f) {
      const int b = off[f], e = off[f + 1];
      for (int c = b; c < e; ++c) {
        corner_vertex[static_cast<size_t>(c)] = faces[f][static_cast<size_t>(c - b)];
        corner_next[static_cast<size_t>(c)] = c + 1 < e ? c + 1 : b;
        corner_prev[static_cast<size_t>(c)] = c > b ? c - 1 : e - 1;
      }
    }
  }

  /// Step 5: edge groups (undirected), glue pairs.
  void glue_edges() {
    glue.assign(nc, -1);
    cut_vertex.assign(nv, 0);
    {
      std::vector<std::pair<uint64_t, int>> he(nc);
      for (size_t c = 0; c < nc; ++c) {
        uint64_t a = static_cast<uint32_t>(cv(static_cast<int>(c))), b = static_cast<uint32_t>(cv(cnext(static_cast<int>(c))));
        if (a > b) std::swap(a, b);
        he[c] = {(a << 32) | b, static_cast<int>(c)};
      }
      std::sort(he.begin(), he.end());
      for (size_t i = 0; i < nc;) {
        size_t j = i;
        while (j < nc && he[j].first == he[i].first) ++j;
        const size_t cnt = j - i;
        if (cnt == 2) {
          glue[static_cast<size_t>(he[i].second)] = he[i + 1].second;
          glue[static_cast<size_t>(he[i + 1].second)] = he[i].second;
        } else if (cnt > 2) {
          ++rep.nonmanifold_edges_split;
          // Faces in input order: each unpaired face is glued to the first later unpaired face that
          // runs the other way (consistently oriented); the first pair stays on the edge, later pairs
          // (e.g. a second tetrahedron on the same edge) and unpaired faces are detached from it.
          for (size_t k = i; k < j; ++k) {
            const int c0 = he[k].second;
            if (glue[static_cast<size_t>(c0)] >= 0) continue;
            for (size_t l = k + 1; l < j; ++l) {
              const int c1 = he[l].second;
              if (glue[static_cast<size_t>(c1)] < 0 && cv(c1) != cv(c0)) {
                glue[static_cast<size_t>(c0)] = c1;
                glue[static_cast<size_t>(c1)] = c0;
                break;
              }
            }
          }
          if (glue[static_cast<size_t>(he[i].second)] < 0) {  // no opposite face at all: glue the first two
            glue[static_cast<size_t>(he[i].second)] = he[i + 1].second;
            glue[static_cast<size_t>(he[i + 1].second)] = he[i].second;
          }
          cut_vertex[static_cast<size_t>(he[i].first >> 32)] = 1;
          cut_vertex[static_cast<size_t>(he[i].first & 0xffffffffu)] = 1;
        }
        i = j;
      }
    }
  }

  /// Step 6: orientation by BFS over glued halfedges; BFS order is also the insertion order.
  void orient_components() {
    orient.assign(nf, 0);
    bfs.reserve(nf);
    std::vector<int> comp_of(nf, -1);
    int ncomp = 0;
    auto cut = [&](int c) {
      int d = glue[static_cast<size_t>(c)];
      glue[static_cast<size_t>(c)] = -1;
      glue[static_cast<size_t>(d)] = -1;
      cut_vertex[static_cast<size_t>(cv(c))] = 1;
      cut_vertex[static_cast<size_t>(cv(cnext(c)))] = 1;
      ++rep.nonorientable_edges_cut;
    };
    for (size_t seed = 0; seed < nf; ++seed) {
      if (orient[seed]) continue;
      const size_t start = bfs.size();
      orient[seed] = 1;
      comp_of[seed] = ncomp;
      bfs.push_back(static_cast<int>(seed));
      for (size_t q = start; q < bfs.size(); ++q) {
        const int f = bfs[q];
        for (int c = off[static_cast<size_t>(f)]; c < off[static_cast<size_t>(f) + 1]; ++c) {
          const int d = glue[static_cast<size_t>(c)];
          if (d < 0) continue;
          const int g = corner_face[static_cast<size_t>(d)];
          // Same direction (cv(c) == cv(d)) needs opposite orientations, else equal ones.
          const signed char want = static_cast<signed char>(cv(c) == cv(d) ? -orient[static_cast<size_t>(f)] : orient[static_cast<size_t>(f)]);
          if (!opt.orient_consistently && want != orient[static_cast<size_t>(f)]) {
            cut(c);
            continue;
          }
          if (orient[static_cast<size_t>(g)] == 0) {
            orient[static_cast<size_t>(g)] = want;
            comp_of[static_cast<size_t>(g)] = ncomp;
            bfs.push_back(g);
          } else if (orient[static_cast<size_t>(g)] != want) {
            cut(c);
          }
        }
      }
      size_t flipped = 0;
      for (size_t q = start; q < bfs.size(); ++q) flipped += orient[static_cast<size_t>(bfs[q])] < 0;
      const size_t size = bfs.size() - start;
      if (2 * flipped > size) {  // keep the majority's orientation
        for (size_t q = start; q < bfs.size(); ++q) orient[static_cast<size_t>(bfs[q])] = static_cast<signed char>(-orient[static_cast<size_t>(bfs[q])]);
        flipped = size - flipped;
      }
      rep.flipped_faces += static_cast<int>(flipped);
      ++ncomp;
    }
  }

  /// Step 7: vertex fans. Corners of the same vertex are united across glued halfedges. A face
  /// that ends up on an edge it is not glued to (a fan wrapping around onto a detached face) gets
  /// its corner isolated.
  void split_fans() {
    cls.assign(nc, 0);
    for (int round = 0;; ++round) {
      UnionFind uf(nc);
      for (size_t c = 0; c < nc; ++c) {
        const int d = glue[c];
        if (d < static_cast<int>(c)) continue;
        const int ci = static_cast<int>(c), cn = cnext(ci), dn = cnext(d);
        if (cv(ci) == cv(d)) {
          uf.unite(ci, d);
          uf.unite(cn, dn);
        } else {
          uf.unite(ci, dn);
          uf.unite(cn, d);
        }
      }
      for (size_t c = 0; c < nc; ++c) cls[c] = uf.find(static_cast<int>(c));
      // Check every output edge: at most two halfedges, glued to each other.
      std::vector<std::pair<uint64_t, int>> he(nc);
      for (size_t c = 0; c < nc; ++c) {
        uint64_t a = static_cast<uint32_t>(cls[c]), b = static_cast<uint32_t>(cls[static_cast<size_t>(cnext(static_cast<int>(c)))]);
        if (a > b) std::swap(a, b);
        he[c] = {(a << 32) | b, static_cast<int>(c)};
      }
      std::sort(he.begin(), he.end());
      bool changed = false;
      for (size_t i = 0; i < nc;) {
        size_t j = i;
        while (j < nc && he[j].first == he[i].first) ++j;
        if (j - i > 1) {
          // Keep the first glued pair (if any); isolate the start corner of every other halfedge.
          int keep0 = -1, keep1 = -1;
          for (size_t k = i; k < j && keep0 < 0; ++k) {
            int d = glue[static_cast<size_t>(he[k].second)];
            for (size_t l = k + 1; l < j; ++l)
              if (he[l].second == d) {
                keep0 = he[k].second;
                keep1 = d;
                break;
              }
          }
          if (j - i > 2 || keep0 < 0) {
            for (size_t k = i; k < j; ++k) {
              const int c = he[k].second;
              if (c == keep0 || c == keep1 || (keep0 < 0 && k == i)) continue;
              // Cut both glued halfedges at corner c (the one leaving it and the one entering it).
              for (int h : {c, cprev(c)}) {
                const int d = glue[static_cast<size_t>(h)];
                if (d < 0) continue;
                glue[static_cast<size_t>(h)] = -1;
                glue[static_cast<size_t>(d)] = -1;
              }
              cut_vertex[static_cast<size_t>(cv(c))] = 1;
              changed = true;
            }
          }
        }
        i = j;
      }
      if (!changed) break;
      if (round > 1000000) throw std::logic_error("repair: fan splitting does not converge");
    }
  }

  /// Output vertices: one per corner class; the first class of each input vertex keeps its place in
  /// the input order, further classes (copies) come after all of them.
  void number_vertices(Repaired& out) {
    first_class.assign(nv, -1);
    class_out.assign(nc, -1);
    std::vector<std::pair<int, int>> extra;  // (vertex, class root) in corner order
    std::vector<int> nclasses(nv, 0);
    // Corners in vertex order, then corner order: deterministic.
    std::vector<int> corder(nc), vstart(nv + 1, 0);  // counting sort of the corners by vertex
    for (size_t c = 0; c < nc; ++c) ++vstart[static_cast<size_t>(cv(static_cast<int>(c))) + 1];
    for (size_t v = 0; v < nv; ++v) vstart[v + 1] += vstart[v];
    for (size_t c = 0; c < nc; ++c) corder[static_cast<size_t>(vstart[static_cast<size_t>(cv(static_cast<int>(c)))]++)] = static_cast<int>(c);
    std::vector<char> class_seen(nc, 0);
    for (int c : corder) {
      const int root = cls[static_cast<size_t>(c)];
      if (class_seen[static_cast<size_t>(root)]) continue;
      class_seen[static_cast<size_t>(root)] = 1;
      const int v = cv(c);
      if (first_class[static_cast<size_t>(v)] < 0) first_class[static_cast<size_t>(v)] = root;
      else extra.push_back({v, root});
      ++nclasses[static_cast<size_t>(v)];
    }
    for (size_t v = 0; v < nv; ++v) {
      if (first_class[v] < 0) continue;
      class_out[static_cast<size_t>(first_class[v])] = static_cast<int>(out.points.size());
      out.points.push_back(raw.points[v]);
      out.input_index.push_back(static_cast<int>(v));
    }
    for (auto [v, root] : extra) {
      class_out[static_cast<size_t>(root)] = static_cast<int>(out.points.size());
      out.points.push_back(raw.points[static_cast<size_t>(v)]);
      out.input_index.push_back(v);
    }
    rep.duplicated_vertices = static_cast<int>(extra.size());
    for (size_t v = 0; v < nv; ++v)
      if (nclasses[v] > 1 && !cut_vertex[v]) ++rep.nonmanifold_vertices_split;
  }

  /// Unused: unreferenced in the file, or referenced (and not welded away) but left without faces.
  void count_unused_vertices() {
    int used_reps = 0, reps = 0;
    for (size_t v = 0; v < nv; ++v) {
      if (!referenced[v] || remap[v] != static_cast<int>(v)) continue;
      ++reps;
      used_reps += first_class[v] >= 0;
    }
    rep.unused_vertices = unreferenced + (reps - used_reps);
  }

  /// The faces in BFS order, on the output vertices, each in its component's orientation.
  void emit_faces(Repaired& out) const {
    out.faces.reserve(nf);
    for (int f : bfs) {
      std::vector<int> g;
      g.reserve(faces[static_cast<size_t>(f)].size());
      for (int c = off[static_cast<size_t>(f)]; c < off[static_cast<size_t>(f) + 1]; ++c)
        g.push_back(class_out[static_cast<size_t>(cls[static_cast<size_t>(c)])]);
      if (orient[static_cast<size_t>(f)] < 0) std::reverse(g.begin(), g.end());
      out.faces.push_back(std::move(g));
    }
  }
};

/// Number of distinct edges (unordered vertex pairs) of the faces: what the mesh's edge arrays are
/// reserved for, so that they hold no unused capacity (a bound such as V + 2F leaves ~40% of a
/// triangle mesh's edge and halfedge arrays empty).
size_t count_edges(const Repaired& r) {
  const size_t nv = r.points.size();
  std::vector<int> off(nv + 1, 0);
  auto pairs = [&](auto&& visit) {
    for (const auto& f : r.faces)
      for (size_t i = 0; i < f.size(); ++i) {
        const int a = f[i], b = f[(i + 1) % f.size()];
        visit(std::min(a, b), std::max(a, b));
      }
  };
  pairs([&](int lo, int) { ++off[static_cast<size_t>(lo) + 1]; });
  for (size_t v = 0; v < nv; ++v) off[v + 1] += off[v];
  std::vector<int> fill(off.begin(), off.end() - 1), other(static_cast<size_t>(off[nv]));
  pairs([&](int lo, int hi) { other[static_cast<size_t>(fill[static_cast<size_t>(lo)]++)] = hi; });
  size_t edges = 0;
  for (size_t v = 0; v < nv; ++v) {
    auto b = other.begin() + off[v], e = other.begin() + off[v + 1];
    std::sort(b, e);
    edges += static_cast<size_t>(std::unique(b, e) - b);
  }
  return edges;
}

template <class Mesh>
Mesh build(const RawMesh& raw, Polygons polygons, RepairReport* report, const RepairOptions& opt) {
  RepairReport rep;
  Repaired r = Repairer(raw, polygons, opt, rep).run();
  Mesh mesh;
  if (opt.normals == MeshNormals::kNone) {
    mesh.release_vertex_normals();
    mesh.release_face_normals();
  }
  OpenMesh::VPropHandleT<int> input_index;
  mesh.add_property(input_index, prop::kInputIndex);
  mesh.property(input_index).set_persistent(true);
  mesh.reserve(r.points.size(), count_edges(r), r.faces.size());
  std::vector<VertexHandle> vh(r.points.size());
  for (size_t i = 0; i < r.points.size(); ++i) {
    vh[i] = mesh.add_vertex(r.points[i]);
    mesh.property(input_index, vh[i]) = r.input_index[i];
  }
  // The index mesh is manifold, so add_face has nothing to complain about; silence OpenMesh anyway
  // (a refused face is handled below and counted in the report).
  const bool err_on = ::omerr().is_enabled(), log_on = ::omlog().is_enabled();
  ::omerr().disable();
  ::omlog().disable();
  std::vector<VertexHandle> fv;
  for (const auto& f : r.faces) {
    fv.clear();
    for (int v : f) fv.push_back(vh[static_cast<size_t>(v)]);
    if (!mesh.add_face(fv).is_valid()) {
      // Should not happen (the index mesh is manifold); never fail: give the face its own vertices.
      ++rep.isolated_faces;
      for (auto& h : fv) {
        VertexHandle c = mesh.add_vertex(mesh.point(h));
        mesh.property(input_index, c) = mesh.property(input_index, h);
        h = c;
        ++rep.duplicated_vertices;
      }
      mesh.add_face(fv);
    }
  }
  if (err_on) ::omerr().enable();
  if (log_on) ::omlog().enable();
  // Components of the result (faces sharing vertices).
  UnionFind uf(mesh.n_vertices());
  for (auto f : mesh.faces()) {
    int first = -1;
    for (auto v : mesh.fv_range(f)) {
      if (first < 0) first = v.idx();
      else uf.unite(first, v.idx());
    }
  }
  std::vector<char> root(mesh.n_vertices(), 0);
  for (auto v : mesh.vertices())
    if (!mesh.is_isolated(v)) root[static_cast<size_t>(uf.find(v.idx()))] = 1;
  rep.components = static_cast<int>(std::count(root.begin(), root.end(), 1));
  rep.vertices = static_cast<int>(mesh.n_vertices());
  rep.faces = static_cast<int>(mesh.n_faces());
  if (opt.normals == MeshNormals::kComputed) mesh.update_normals();
  if (report) *report = rep;
  return mesh;
}


}  // namespace

std::vector<std::string> RepairReport::lines() const {
  std::vector<std::string> out;
  auto add = [&](int n, const char* what) {
    if (n) out.push_back(std::to_string(n) + " " + what);
  };
  add(welded_vertices, "duplicate vertices welded");
  add(unused_vertices, "unused vertices dropped");
  add(degenerate_faces, "degenerate faces dropped");
  add(duplicate_faces, "duplicate faces dropped");
  add(nonmanifold_edges_split, "non-manifold edges split");
  add(nonmanifold_vertices_split, "non-manifold vertices split");
  add(nonorientable_edges_cut, "non-orientable edges cut");
  add(duplicated_vertices, "vertex copies created by splitting");
  add(flipped_faces, "faces flipped for consistent orientation");
  add(triangulated_polygons, "polygons triangulated");
  add(isolated_faces, "faces isolated (OpenMesh refused them)");
  return out;
}

PolyMesh build_polymesh(const RawMesh& raw, RepairReport* report, const RepairOptions& options) {
  return build<PolyMesh>(raw, Polygons::Keep, report, options);
}

TriMesh build_trimesh(const RawMesh& raw, RepairReport* report, const RepairOptions& options) {
  return build<TriMesh>(raw, Polygons::Triangulate, report, options);
}


}  // namespace qc
