// Morton order of the working mesh. See spatial_order.h.
#include "remesh/spatial_order.h"

#include "remesh/projection.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <utility>
#include <vector>

namespace qc {

namespace {

// The low 21 bits of x spread to every third bit.
std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

}  // namespace

std::vector<int> morton_order(const std::vector<Vec3d>& points) {
  Vec3d lo(0, 0, 0), hi(0, 0, 0);
  for (size_t i = 0; i < points.size(); ++i) {
    if (i == 0) lo = hi = points[i];
    lo.minimize(points[i]);
    hi.maximize(points[i]);
  }
  const Vec3d ext = hi - lo;
  std::vector<std::pair<std::uint64_t, int>> key(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    std::uint64_t code = 0;
    for (int d = 0; d < 3; ++d) {
      const double t = ext[d] > 0 ? (points[i][d] - lo[d]) / ext[d] : 0.0;
      const auto c = static_cast<std::uint64_t>(std::clamp(t, 0.0, 1.0) * 2097151.0);  // 21 bits
      code |= spread_bits(c) << d;
    }
    key[i] = {code, static_cast<int>(i)};  // ties: index, so the order is deterministic
  }
  std::sort(key.begin(), key.end());
  std::vector<int> order(points.size());
  for (size_t j = 0; j < key.size(); ++j) order[j] = key[j].second;
  return order;
}

TriMesh spatially_ordered(const TriMesh& m) {
  std::vector<VertexHandle> live;
  std::vector<Vec3d> points;
  live.reserve(m.n_vertices());
  points.reserve(m.n_vertices());
  for (auto v : m.vertices()) {
    live.push_back(v);
    points.push_back(m.point(v));
  }
  const std::vector<int> order = morton_order(points);
  std::vector<int> new_index(m.n_vertices(), -1);
  TriMesh out;
  out.reserve(live.size(), m.n_edges(), m.n_faces());
  for (size_t j = 0; j < order.size(); ++j) {
    const VertexHandle v = live[order[j]];
    new_index[v.idx()] = static_cast<int>(j);
    const VertexHandle w = out.add_vertex(m.point(v));
    out.set_normal(w, m.normal(v));
  }
  std::vector<std::array<int, 3>> faces;
  faces.reserve(m.n_faces());
  for (auto f : m.faces()) {
    std::array<int, 3> t{-1, -1, -1};
    int k = 0;
    for (auto v : m.fv_range(f))
      if (k < 3) t[k++] = new_index[v.idx()];
    if (k != 3) continue;
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());  // same orientation
    faces.push_back(t);
  }
  std::sort(faces.begin(), faces.end());
  for (const auto& t : faces)
    if (!out.add_face(VertexHandle(t[0]), VertexHandle(t[1]), VertexHandle(t[2])).is_valid())
      return m;  // a configuration add_face rejects in this order (complex vertex): keep m's order

  if (WorkingMeshProps::present(m)) {
    const WorkingMeshProps S = WorkingMeshProps::get(m);
    const WorkingMeshProps D = WorkingMeshProps::get_or_add(out);
    for (auto v : m.vertices()) {
      const VertexHandle w(new_index[v.idx()]);
      out.property(D.location, w) = m.property(S.location, v);
      out.property(D.feature_vertex, w) = m.property(S.feature_vertex, v);
    }
    for (auto e : out.edges()) out.property(D.feature_edge, e) = false;
    for (auto e : m.edges()) {
      if (!m.property(S.feature_edge, e)) continue;
      const HalfedgeHandle h = m.halfedge_handle(e, 0);
      const HalfedgeHandle g = out.find_halfedge(VertexHandle(new_index[m.from_vertex_handle(h).idx()]),
                                                 VertexHandle(new_index[m.to_vertex_handle(h).idx()]));
      if (g.is_valid()) out.property(D.feature_edge, out.edge_handle(g)) = true;
    }
  }
  return out;
}

double edge_index_spread(const TriMesh& m) {
  if (m.n_vertices() == 0) return 0.0;
  double sum = 0;
  size_t n = 0;
  for (auto e : m.edges()) {
    const HalfedgeHandle h = m.halfedge_handle(e, 0);
    sum += std::abs(m.from_vertex_handle(h).idx() - m.to_vertex_handle(h).idx());
    ++n;
  }
  return n ? sum / n / static_cast<double>(m.n_vertices()) : 0.0;
}

}  // namespace qc
