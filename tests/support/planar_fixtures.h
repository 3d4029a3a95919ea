// Planar fixtures shared by the post-processing tests (postprocess, relaxation, t_vertices).
#pragma once

#include "remesh/mesh_types.h"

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

}  // namespace qc::test
