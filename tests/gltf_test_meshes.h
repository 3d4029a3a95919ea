// Generated SurfaceMeshes and cages for the export/ tests (tessellate, gltf_writer, gltf_reader,
// e2e validator and Blender tests): no shared data needed.
#pragma once

#include "core/raw_mesh.h"
#include "subdiv/surface_mesh.h"

#include <cmath>
#include <map>
#include <tuple>
#include <vector>

namespace qc::test {

/// A closed quad "cube sphere": each cube face split into n x n quads, points projected on the
/// sphere of the given radius, analytic unit normals (point / radius). 6 n^2 faces, 6 n^2 + 2 vertices.
inline SurfaceMesh cube_sphere(int n, double radius = 1.0, bool with_normals = true) {
  SurfaceMesh m;
  std::map<std::tuple<int, int, int>, int> ids;  // integer lattice point on the cube [-n, n]^3
  auto vid = [&](int x, int y, int z) {
    auto key = std::make_tuple(x, y, z);
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    Vec3d p(x, y, z);
    p *= radius / p.norm();
    m.points.push_back(p);
    if (with_normals) m.normals.push_back(p / radius);
    const int id = static_cast<int>(m.points.size() - 1);
    ids.emplace(key, id);
    return id;
  };
  // For each axis and sign, a face with (u, v) in-plane axes chosen so that the quads are CCW
  // seen from outside.
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto corner = [&](int a, int b) {
            int c[3];
            c[axis] = sign * n;
            c[ua] = -n + 2 * a;
            c[va] = -n + 2 * b;
            return vid(c[0], c[1], c[2]);
          };
          std::vector<int> f{corner(i, j), corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1)};
          if (sign < 0) std::swap(f[1], f[3]);
          m.faces.push_back(f);
        }
    }
  m.at_limit = true;
  return m;
}

/// Unit cube [0,1]^3 as a 6-quad cage (CCW from outside).
inline RawMesh cube_cage() {
  RawMesh r;
  r.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  r.faces = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  r.face_lines.assign(r.faces.size(), 0);
  r.source = "cube";
  return r;
}

/// Closed cube whose top face is split in two by a segment between the midpoints of its front
/// and back edges: the front and back faces hold a T-vertex each (pentagons). Vertices 8 and 9 are
/// the T-vertices. 7 faces: 5 quads and 2 pentagons (front, back); with list_t_vertices = false the
/// front and back are quads that do not list the T-vertices (a non-conforming mesh).
inline SurfaceMesh t_vertex_box(bool list_t_vertices = true) {
  SurfaceMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1},
              {1, 1, 1}, {0, 1, 1}, {0.5, 0, 1}, {0.5, 1, 1}};
  m.faces = {{0, 3, 2, 1},                 // bottom
             {4, 8, 9, 7},                 // top left half
             {8, 5, 6, 9},                 // top right half
             {1, 2, 6, 5},                 // right
             {3, 0, 4, 7}};                // left
  if (list_t_vertices) {
    m.faces.push_back({0, 1, 5, 8, 4});    // front (y = 0) with T-vertex 8
    m.faces.push_back({2, 3, 7, 9, 6});    // back (y = 1) with T-vertex 9
  } else {
    m.faces.push_back({0, 1, 5, 4});
    m.faces.push_back({2, 3, 7, 6});
  }
  m.t_vertex.assign(m.points.size(), 0);
  m.t_vertex[8] = m.t_vertex[9] = 1;
  return m;
}

/// Cage with an n-gon, a triangle and crease/corner/T-vertex tags: a closed "house" (cube with a
/// roof ridge): pentagonal front and back faces.
inline RawMesh house_cage() {
  RawMesh r;
  r.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1},
              {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {0.5, 0, 1.5}, {0.5, 1, 1.5}};
  r.faces = {{0, 3, 2, 1}, {0, 1, 5, 8, 4}, {2, 3, 7, 9, 6}, {1, 2, 6, 5},
             {3, 0, 4, 7}, {4, 8, 9, 7}, {8, 5, 6, 9}};
  r.face_lines.assign(r.faces.size(), 0);
  r.tags.creases = {{8, 9, 10.0}, {0, 1, 2.5}};
  r.tags.corners = {{0, 10.0}};
  r.source = "house";
  return r;
}

}  // namespace qc::test
