// Downstream use of the installed library: build a tetrahedron, detect its features (all six
// edges are sharp at 35°), print a line the test checks.
#include <quadcage/version.h>
#include <quadcage/remesh/features.h>

#include <cstdio>

int main() {
  qc::TriMesh m;
  qc::VertexHandle v[4] = {m.add_vertex({0, 0, 0}), m.add_vertex({1, 0, 0}), m.add_vertex({0, 1, 0}),
                           m.add_vertex({0, 0, 1})};
  m.add_face(v[0], v[2], v[1]);
  m.add_face(v[0], v[1], v[3]);
  m.add_face(v[0], v[3], v[2]);
  m.add_face(v[1], v[2], v[3]);
  qc::Features f = qc::detect_features(m, {});
  std::printf("downstream ok: %d feature edges, %d corners\n", f.num_feature_edges, f.num_corners);
  return f.num_feature_edges == 6 && f.num_corners == 4 ? 0 : 1;
}
