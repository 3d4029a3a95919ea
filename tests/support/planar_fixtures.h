// Planar fixtures shared by the post-processing tests (postprocess, relaxation, t_vertices).
#pragma once

#include "core/mesh_types.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace qc::test {

/// A large square [lo, hi]² in the plane z = 0 as two triangles: the reference surface of cages
/// built on that plane (back-projection onto it is exact).
inline TriMesh plane_square(double lo = -100, double hi = 100) {
  TriMesh m;
  auto a = m.add_vertex({lo, lo, 0}), b = m.add_vertex({hi, lo, 0}), c = m.add_vertex({hi, hi, 0}),
       d = m.add_vertex({lo, hi, 0});
  m.add_face(a, b, c);
  m.add_face(a, c, d);
  return m;
}

/// Builds a planar PolyMesh cage from faces given as (x, y) corner lists; equal points share a
/// vertex (rounded to 1e-6). A face OpenMesh refuses fails the test.
class CageBuilder {
 public:
  VertexHandle v(double x, double y) {
    auto key = std::make_pair(std::llround(x * 1e6), std::llround(y * 1e6));
    auto it = ids_.find(key);
    if (it != ids_.end()) return VertexHandle(it->second);
    const VertexHandle h = mesh.add_vertex(Vec3d(x, y, 0));
    ids_[key] = h.idx();
    return h;
  }
  FaceHandle face(const std::vector<std::pair<double, double>>& pts) {
    std::vector<VertexHandle> vs;
    for (auto [x, y] : pts) vs.push_back(v(x, y));
    const FaceHandle f = mesh.add_face(vs);
    EXPECT_TRUE(f.is_valid());
    return f;
  }
  PolyMesh mesh;

 private:
  std::map<std::pair<long long, long long>, int> ids_;
};

/// Unit-square grid cells [x0, x1) × [y0, y1) of b, except those for which skip(x, y) is true.
template <class Skip>
void grid_cells(CageBuilder& b, int x0, int x1, int y0, int y1, Skip skip) {
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      if (!skip(x, y)) b.face({{x, y}, {x + 1, y}, {x + 1, y + 1}, {x, y + 1}});
}

/// Adds prop::kFeatureEdge to m, true on the edge (a, b) only; a missing edge fails the test.
inline OpenMesh::EPropHandleT<bool> tag_one_feature(PolyMesh& m, VertexHandle a, VertexHandle b) {
  OpenMesh::EPropHandleT<bool> fe;
  m.add_property(fe, prop::kFeatureEdge);
  for (auto e : m.edges()) m.property(fe, e) = false;
  const HalfedgeHandle h = m.find_halfedge(a, b);
  EXPECT_TRUE(h.is_valid()) << "no edge to tag";
  if (h.is_valid()) m.property(fe, m.edge_handle(h)) = true;
  return fe;
}

/// Number of interior vertices of m whose valence is not 4.
inline int interior_valence_other_than_4(const PolyMesh& m) {
  int n = 0;
  for (auto v : m.vertices()) n += !m.is_boundary(v) && m.valence(v) != 4 ? 1 : 0;
  return n;
}

/// Number of faces of m with exactly n corners.
inline int count_faces_with(const PolyMesh& m, int n) {
  int c = 0;
  for (auto f : m.faces()) c += static_cast<int>(m.valence(f)) == n ? 1 : 0;
  return c;
}

}  // namespace qc::test
