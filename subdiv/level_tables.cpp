// Flat topology tables of a refinement level (see level_tables.h).
#include "subdiv/level_tables.h"

#include "core/parallel.h"
#include "subdiv/cage.h"

#include <algorithm>
#include <cstdint>
#ifdef __linux__
#include <sys/mman.h>
#endif
#include <unordered_map>

namespace qc {

void reserve_large(void* data, size_t bytes) {
#ifdef __linux__
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (data == nullptr || bytes < kHuge) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t lo = (begin + kHuge - 1) & ~(kHuge - 1), hi = (begin + bytes) & ~(kHuge - 1);
  if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // advice only: errors ignored
#else
  (void)data;
  (void)bytes;
#endif
}

int LevelTables::geometric_size(int f) const {
  int n = 0;
  for (int i = face_offset[f]; i < face_offset[f + 1]; ++i) n += face_t[i] ? 0 : 1;
  return n;
}

int LevelTables::find_edge(int a, int b) const {
  if (a < 0 || a >= num_vertices()) return -1;
  for (int e : ve(a)) {
    const auto& ev = edges[e];
    if ((ev[0] == a && ev[1] == b) || (ev[0] == b && ev[1] == a)) return e;
  }
  return -1;
}

void LevelTables::add_face(std::span<const int> corners, std::span<const char> t, std::span<const int> ids) {
  face_verts.insert(face_verts.end(), corners.begin(), corners.end());
  face_t.insert(face_t.end(), t.begin(), t.end());
  if (ids.empty()) face_edges.resize(face_verts.size(), -1);
  else face_edges.insert(face_edges.end(), ids.begin(), ids.end());
  face_offset.push_back(static_cast<int>(face_verts.size()));
}

void build_face_edges(LevelTables& L) {
  const int nf = L.num_faces();
  std::unordered_map<std::uint64_t, int> emap;
  emap.reserve(static_cast<size_t>(nf) * 4);
  L.edges.clear();
  L.face_edges.assign(L.face_verts.size(), -1);
  std::vector<int> last_face;
  std::vector<char> nm;
  for (int f = 0; f < nf; ++f) {
    const int o = L.face_offset[f], n = L.face_size(f);
    for (int i = 0; i < n; ++i) {
      int a = L.face_verts[o + i], b = L.face_verts[o + (i + 1) % n];
      auto key = sdc::edge_key(a, b);
      auto it = a == b ? emap.end() : emap.find(key);
      int e = it == emap.end() ? -1 : it->second;
      if (e >= 0 && last_face[e] == f) {  // edge repeated within a face: a new instance (Vtr)
        nm[e] = 1;
        e = -1;
      }
      if (e < 0) {
        e = L.num_edges();
        if (a != b && it == emap.end()) emap.emplace(key, e);
        L.edges.push_back({a, b});
        last_face.push_back(f);
        nm.push_back(a == b || it != emap.end() ? 1 : 0);
      }
      last_face[e] = f;
      L.face_edges[o + i] = e;
    }
  }
  complete_tables(L, nm, {});
}

namespace {

/// offset[i + 1] += count of i, then prefix sums: offsets of rows with the given sizes.
void prefix(std::vector<int>& offset) {
  for (size_t i = 1; i < offset.size(); ++i) offset[i] += offset[i - 1];
}

/// Scratch of order_fan, reused across vertices.
struct FanScratch {
  std::vector<int> of, oc, oe;
  std::vector<char> used;
};

/// Orders the faces and edges of manifold vertex v counter-clockwise (face i between edge i and
/// i+1, a boundary vertex starting at its leading boundary edge); false when v cannot be ordered.
bool order_fan(LevelTables& L, int v, FanScratch& s) {
  const int fo = L.vert_face_offset[v], n = L.vert_face_offset[v + 1] - fo;
  const int eo = L.vert_edge_offset[v], nve = L.vert_edge_offset[v + 1] - eo;
  auto lead = [&](int i) { return L.face_edges[L.face_offset[L.vert_faces[fo + i]] + L.vert_face_corner[fo + i]]; };
  auto trail = [&](int i) {
    const int f = L.vert_faces[fo + i], fsz = L.face_size(f);
    return L.face_edges[L.face_offset[f] + (L.vert_face_corner[fo + i] + fsz - 1) % fsz];
  };
  auto nfaces = [&](int e) { return L.edge_face_offset[e + 1] - L.edge_face_offset[e]; };
  int start = 0, nboundary = 0;
  for (int k = 0; k < nve; ++k) nboundary += nfaces(L.vert_edges[eo + k]) == 1 ? 1 : 0;
  if (nboundary > 0) {
    if (nboundary != 2) return false;
    start = -1;
    for (int i = 0; i < n; ++i)
      if (nfaces(lead(i)) == 1) {
        start = i;
        break;
      }
    if (start < 0) return false;
  }
  s.of.clear();
  s.oc.clear();
  s.oe.clear();
  s.used.assign(n, 0);
  int cur = start;
  while (true) {
    if (s.used[cur]) return false;
    s.used[cur] = 1;
    s.of.push_back(L.vert_faces[fo + cur]);
    s.oc.push_back(L.vert_face_corner[fo + cur]);
    s.oe.push_back(lead(cur));
    const int t = trail(cur);
    if (nfaces(t) == 1) {
      s.oe.push_back(t);
      break;
    }
    int next = -1;
    for (int j = 0; j < n; ++j)
      if (!s.used[j] && lead(j) == t) {
        next = j;
        break;
      }
    if (next < 0) {
      if (nboundary == 0 && lead(start) == t && static_cast<int>(s.of.size()) == n) break;
      return false;
    }
    cur = next;
  }
  if (static_cast<int>(s.of.size()) != n || static_cast<int>(s.oe.size()) != nve) return false;
  std::copy(s.of.begin(), s.of.end(), L.vert_faces.begin() + fo);
  std::copy(s.oc.begin(), s.oc.end(), L.vert_face_corner.begin() + fo);
  std::copy(s.oe.begin(), s.oe.end(), L.vert_edges.begin() + eo);
  return true;
}

void edge_face_rows(LevelTables& L, const std::vector<char>& inherited_edge_nm) {
  const int nf = L.num_faces(), ne = L.num_edges();
  assign_large(L.edge_face_offset, static_cast<size_t>(ne) + 1, 0);
  for (int e : L.face_edges) ++L.edge_face_offset[e + 1];
  prefix(L.edge_face_offset);
  assign_large(L.edge_faces, L.face_edges.size(), 0);
  std::vector<char> dir;
  assign_large(dir, L.face_edges.size(), char{0});
  std::vector<int> cursor;
  reserve_large(cursor, static_cast<size_t>(ne));
  cursor.assign(L.edge_face_offset.begin(), L.edge_face_offset.end() - 1);
  for (int f = 0; f < nf; ++f)
    for (int c = L.face_offset[f]; c < L.face_offset[f + 1]; ++c) {
      const int e = L.face_edges[c], pos = cursor[e]++;
      L.edge_faces[pos] = f;
      dir[pos] = L.edges[e][0] == L.face_verts[c] ? 1 : 0;
    }
  assign_large(L.edge_nonmanifold, static_cast<size_t>(ne), char{0});
  for (int e = 0; e < ne; ++e) {
    const int o = L.edge_face_offset[e], cnt = L.edge_face_offset[e + 1] - o;
    bool nm = cnt > 2 || L.edges[e][0] == L.edges[e][1];
    if (cnt == 2 && (dir[o] == dir[o + 1] || L.edge_faces[o] == L.edge_faces[o + 1])) nm = true;
    if (!inherited_edge_nm.empty() && inherited_edge_nm[e]) nm = true;
    L.edge_nonmanifold[e] = nm ? 1 : 0;
  }
}

void vertex_rows(LevelTables& L, const std::vector<char>& inherited_vert_nm) {
  const int nv = L.num_vertices(), nf = L.num_faces(), ne = L.num_edges();
  assign_large(L.vert_nonmanifold, static_cast<size_t>(nv), char{0});
  assign_large(L.vert_boundary, static_cast<size_t>(nv), char{0});
  assign_large(L.vert_ordered, static_cast<size_t>(nv), char{0});
  for (int v = 0; v < nv && !inherited_vert_nm.empty(); ++v) L.vert_nonmanifold[v] = inherited_vert_nm[v];
  assign_large(L.vert_face_offset, static_cast<size_t>(nv) + 1, 0);
  for (int v : L.face_verts) ++L.vert_face_offset[v + 1];
  prefix(L.vert_face_offset);
  assign_large(L.vert_faces, L.face_verts.size(), 0);
  assign_large(L.vert_face_corner, L.face_verts.size(), 0);
  std::vector<int> cursor;
  reserve_large(cursor, static_cast<size_t>(nv));
  cursor.assign(L.vert_face_offset.begin(), L.vert_face_offset.end() - 1);
  for (int f = 0; f < nf; ++f) {
    const int o = L.face_offset[f];
    for (int c = o; c < L.face_offset[f + 1]; ++c) {
      const int v = L.face_verts[c], pos = cursor[v]++;
      if (pos > L.vert_face_offset[v] && L.vert_faces[pos - 1] == f) L.vert_nonmanifold[v] = 1;
      L.vert_faces[pos] = f;
      L.vert_face_corner[pos] = c - o;
    }
  }
  assign_large(L.vert_edge_offset, static_cast<size_t>(nv) + 1, 0);
  for (const auto& ev : L.edges) {
    ++L.vert_edge_offset[ev[0] + 1];
    if (ev[1] != ev[0]) ++L.vert_edge_offset[ev[1] + 1];
  }
  prefix(L.vert_edge_offset);
  assign_large(L.vert_edges, static_cast<size_t>(L.vert_edge_offset.back()), 0);
  cursor.assign(L.vert_edge_offset.begin(), L.vert_edge_offset.end() - 1);
  for (int e = 0; e < ne; ++e) {
    const int a = L.edges[e][0], b = L.edges[e][1];
    L.vert_edges[cursor[a]++] = e;
    if (b != a) L.vert_edges[cursor[b]++] = e;
    if (L.edge_face_offset[e + 1] - L.edge_face_offset[e] == 1) L.vert_boundary[a] = L.vert_boundary[b] = 1;
    if (L.edge_nonmanifold[e]) L.vert_nonmanifold[a] = L.vert_nonmanifold[b] = 1;
  }
}

}  // namespace

void complete_tables(LevelTables& L, const std::vector<char>& inherited_edge_nm,
                     const std::vector<char>& inherited_vert_nm, int threads) {
  edge_face_rows(L, inherited_edge_nm);
  vertex_rows(L, inherited_vert_nm);
  // Each vertex rewrites only its own rows and flags.
  parallel_for(resolve_threads(threads), L.num_vertices(), [&](int v) {
    if (L.vert_face_offset[v + 1] == L.vert_face_offset[v] || L.vert_nonmanifold[v]) return;
    thread_local FanScratch scratch;
    if (order_fan(L, v, scratch)) L.vert_ordered[v] = 1;
    else L.vert_nonmanifold[v] = 1;
  });
}

void compute_rules(LevelTables& L, int threads) {
  assign_large(L.rule, static_cast<size_t>(L.num_vertices()), VertexRule::Smooth);
  parallel_for(resolve_threads(threads), L.num_vertices(), [&](int v) {
    int sharp = 0;
    for (int e : L.ve(v)) sharp += sdc::is_sharp(L.edge_sharpness[e]) ? 1 : 0;
    L.rule[v] = sdc::vertex_rule(L.vert_sharpness[v], sharp);
  });
}

void validate_t_vertices(LevelTables& L) {
  const int nv = L.num_vertices();
  assign_large(L.t_vertex, static_cast<size_t>(nv), char{0});
  assign_large(L.t_face, static_cast<size_t>(nv), -1);
  auto other = [&](int e, int f) {
    const int o = L.edge_face_offset[e];
    return L.edge_faces[o] == f ? L.edge_faces[o + 1] : L.edge_faces[o];
  };
  auto manifold_interior = [&](int e) {
    return L.edge_face_offset[e + 1] - L.edge_face_offset[e] == 2 && !L.edge_nonmanifold[e];
  };
  for (int f = 0; f < L.num_faces(); ++f) {
    const int o = L.face_offset[f], n = L.face_size(f);
    char* ft = L.face_t.data() + o;
    for (int k = 0; k < n; ++k) {
      if (!ft[k]) continue;
      const int v = L.face_verts[o + k];
      bool ok = !ft[(k + n - 1) % n] && !ft[(k + 1) % n] && L.geometric_size(f) >= 3;
      const int e1 = L.face_edges[o + (k + n - 1) % n], e2 = L.face_edges[o + k];
      ok = ok && manifold_interior(e1) && manifold_interior(e2) && !L.vert_nonmanifold[v];
      if (ok) {
        const int g1 = other(e1, f), g2 = other(e2, f);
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

namespace {

template <class T>
void flatten(const std::vector<std::vector<T>>& rows, std::vector<int>& offset, std::vector<T>& data) {
  offset.assign(1, 0);
  offset.reserve(rows.size() + 1);
  data.clear();
  for (const auto& r : rows) {
    data.insert(data.end(), r.begin(), r.end());
    offset.push_back(static_cast<int>(data.size()));
  }
}

template <class T>
std::vector<std::vector<T>> unflatten(const std::vector<int>& offset, const std::vector<T>& data) {
  std::vector<std::vector<T>> rows(offset.size() - 1);
  for (size_t i = 0; i + 1 < offset.size(); ++i) rows[i].assign(data.begin() + offset[i], data.begin() + offset[i + 1]);
  return rows;
}

}  // namespace

LevelTables to_tables(const SubdivLevel& S) {
  LevelTables L;
  L.points = S.points;
  flatten(S.faces, L.face_offset, L.face_verts);
  std::vector<int> off;
  flatten(S.face_t, off, L.face_t);
  flatten(S.face_edges, off, L.face_edges);
  L.face_hole = S.face_hole;
  L.face_parent = S.face_parent;
  L.face_parent_corner = S.face_parent_corner;
  L.edges = S.edges;
  flatten(S.edge_faces, L.edge_face_offset, L.edge_faces);
  flatten(S.vert_faces, L.vert_face_offset, L.vert_faces);
  flatten(S.vert_face_corner, off, L.vert_face_corner);
  flatten(S.vert_edges, L.vert_edge_offset, L.vert_edges);
  L.edge_sharpness = S.edge_sharpness;
  L.vert_sharpness = S.vert_sharpness;
  L.rule = S.rule;
  L.edge_nonmanifold = S.edge_nonmanifold;
  L.vert_nonmanifold = S.vert_nonmanifold;
  L.vert_boundary = S.vert_boundary;
  L.vert_ordered = S.vert_ordered;
  L.t_vertex = S.t_vertex;
  L.t_face = S.t_face;
  if (!S.origin_kind.empty()) {
    L.parent_counts = {0, 0, 0};
    for (char k : S.origin_kind) ++L.parent_counts[static_cast<size_t>(k)];
  }
  return L;
}

SubdivLevel to_level(const LevelTables& L) {
  SubdivLevel S;
  S.points = L.points;
  S.faces = unflatten(L.face_offset, L.face_verts);
  S.face_t = unflatten(L.face_offset, L.face_t);
  S.face_edges = unflatten(L.face_offset, L.face_edges);
  S.face_hole = L.face_hole;
  S.edges = L.edges;
  S.edge_faces = unflatten(L.edge_face_offset, L.edge_faces);
  S.vert_faces = unflatten(L.vert_face_offset, L.vert_faces);
  S.vert_face_corner = unflatten(L.vert_face_offset, L.vert_face_corner);
  S.vert_edges = unflatten(L.vert_edge_offset, L.vert_edges);
  S.edge_sharpness = L.edge_sharpness;
  S.vert_sharpness = L.vert_sharpness;
  S.rule = L.rule;
  S.edge_nonmanifold = L.edge_nonmanifold;
  S.vert_nonmanifold = L.vert_nonmanifold;
  S.vert_boundary = L.vert_boundary;
  S.vert_ordered = L.vert_ordered;
  S.t_vertex = L.t_vertex;
  S.t_face = L.t_face;
  S.face_parent = L.face_parent;
  S.face_parent_corner = L.face_parent_corner;
  if (L.parent_counts[0] >= 0) {
    const int nv = L.parent_counts[0], nf = L.parent_counts[1];
    S.origin_kind.resize(L.points.size());
    S.origin_index.resize(L.points.size());
    for (int i = 0; i < L.num_vertices(); ++i) {
      const int kind = i < nv ? 0 : i < nv + nf ? 1 : 2;
      S.origin_kind[i] = static_cast<char>(kind);
      S.origin_index[i] = kind == 0 ? i : kind == 1 ? i - nv : i - nv - nf;
    }
  }
  return S;
}

}  // namespace qc
