// Small hand-made meshes shared by the tests (header-only): a cube of quads, grids of quads and
// triangles, a torus of quads, an icosphere, and the RawMesh <-> TriMesh glue the tests use. Each builder is
// deterministic (vertex and face order as documented) so that tests can assert exact numbers.
// Planar reference surfaces and the cage builder of the post-processing tests:
// tests/support/planar_fixtures.h (plane_square, CageBuilder).
#pragma once

#include "core/mesh_types.h"
#include "core/raw_mesh.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <string>
#include <utility>
#include <vector>

namespace qc::test {

/// A RawMesh from points and faces (face_lines all 0), as a reader would give it for `source`.
inline RawMesh raw_mesh(std::vector<Vec3d> points, std::vector<std::vector<int>> faces,
                        const std::string& source = "test") {
  RawMesh m;
  m.points = std::move(points);
  m.faces = std::move(faces);
  m.face_lines.assign(m.faces.size(), 0);
  m.source = source;
  return m;
}

/// Axis-aligned cube of 6 outward-oriented quads with corner `lo` and edge length `size`; vertex i
/// is lo + size·(i&1, (i>>1)&1, (i>>2)&1). Default: the cube [-1, 1]³. Source "cube".
inline RawMesh quad_cube(Vec3d lo = Vec3d(-1, -1, -1), double size = 2.0) {
  std::vector<Vec3d> p;
  for (int i = 0; i < 8; ++i) p.push_back(Vec3d(i & 1, (i >> 1) & 1, (i >> 2) & 1) * size + lo);
  return raw_mesh(p, {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}, "cube");
}

/// n x n quads of size h in the plane z = 0 over [0, n·h]², counter-clockwise seen from +z.
/// Vertex (i, j) (i along x) has index j·(n+1) + i; cells (i, j) listed in `skip` are left out.
inline RawMesh quad_grid(int n, double h = 1.0, const std::vector<std::pair<int, int>>& skip = {}) {
  std::vector<Vec3d> p;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) p.push_back(Vec3d(i * h, j * h, 0));
  std::vector<std::vector<int>> f;
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (std::find(skip.begin(), skip.end(), std::make_pair(i, j)) != skip.end()) continue;
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return raw_mesh(p, f);
}

/// quad_grid(n, h) as a PolyMesh (same vertex and face order).
inline PolyMesh quad_grid_polymesh(int n, double h = 1.0) {
  PolyMesh m;
  std::vector<VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(m.add_vertex(Vec3d(i * h, j * h, 0)));
  auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.add_face({v[id(i, j)], v[id(i + 1, j)], v[id(i + 1, j + 1)], v[id(i, j + 1)]});
  return m;
}

/// quad_grid(n, h) with every cell split into the triangles (i,j) (i+1,j) (i+1,j+1) and
/// (i,j) (i+1,j+1) (i,j+1) (diagonals all in the +x+y direction), as a TriMesh.
inline TriMesh tri_grid(int n, double h = 1.0) {
  TriMesh m;
  std::vector<VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(m.add_vertex(Vec3d(i * h, j * h, 0)));
  auto id = [&](int i, int j) { return v[j * (n + 1) + i]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

/// Torus of n x m quads (major radius R around z, minor radius r): genus 1, every vertex of
/// valence 4. Vertex (i, j) (i around the major circle) has index i·m + j.
inline RawMesh quad_torus(int n, int m, double R = 2.0, double r = 0.5) {
  std::vector<Vec3d> p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      double u = 2 * M_PI * i / n, v = 2 * M_PI * j / m;
      p.push_back(Vec3d((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)));
    }
  std::vector<std::vector<int>> f;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j)
      f.push_back({i * m + j, ((i + 1) % n) * m + j, ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m});
  return raw_mesh(p, f);
}

/// Icosphere of radius r: the icosahedron subdivided `levels` times (each triangle into four),
/// vertices projected to the sphere; outward-oriented triangles. 20·4^levels faces.
inline RawMesh icosphere(int levels, double r = 1.0) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3d> P = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::vector<int>> F = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                     {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                     {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                     {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : P) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      P.push_back(((P[a] + P[b]) * 0.5).normalized());
      return mid[key] = static_cast<int>(P.size()) - 1;
    };
    std::vector<std::vector<int>> G;
    for (auto f : F) {
      int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      G.push_back({f[0], a, c});
      G.push_back({f[1], b, a});
      G.push_back({f[2], c, b});
      G.push_back({a, b, c});
    }
    F = G;
  }
  for (auto& p : P) p *= r;
  return raw_mesh(P, F);
}

/// The faces of m as a TriMesh without repair: vertices in order, each face fanned from its first
/// corner (a face OpenMesh refuses is dropped).
inline TriMesh to_trimesh(const RawMesh& m) {
  TriMesh t;
  std::vector<VertexHandle> vh;
  for (const auto& p : m.points) vh.push_back(t.add_vertex(p));
  for (const auto& f : m.faces)
    for (size_t j = 1; j + 1 < f.size(); ++j) t.add_face(vh[f[0]], vh[f[j]], vh[f[j + 1]]);
  return t;
}

/// n×n quads per cube face, vertices on the unit sphere, faces outward.
inline PolyMesh cube_sphere_cage(int n) {
  PolyMesh m;
  std::map<std::tuple<long, long, long>, VertexHandle> ids;
  auto vertex = [&](Vec3d p) {
    p /= p.norm();
    const auto key = std::make_tuple(std::lround(p[0] * 1e6), std::lround(p[1] * 1e6), std::lround(p[2] * 1e6));
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    return ids[key] = m.add_vertex(p);
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      Vec3d c(0, 0, 0), a(0, 0, 0), b(0, 0, 0);
      c[axis] = sign;
      a[(axis + 1) % 3] = 1;
      b[(axis + 2) % 3] = sign;  // a × b points along +c
      auto at = [&](int i, int j) { return vertex(c + a * (2.0 * i / n - 1) + b * (2.0 * j / n - 1)); };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) m.add_face({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

/// icosphere(levels, r) as a TriMesh.
inline TriMesh icosphere_trimesh(int levels, double r = 1.0) { return to_trimesh(icosphere(levels, r)); }

}  // namespace qc::test
