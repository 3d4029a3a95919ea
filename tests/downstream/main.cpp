// Downstream use of the installed library: build a tetrahedron, detect its features (all six
// edges are sharp at 35°), print a line the test checks.
#include <quadcage/version.h>
#include <quadcage/pipeline.h>
#include <quadcage/remesh/features.h>
#include <quadcage/remesh/shapes.h>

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
  // The documented API (docs/api.md): the whole pipeline on a generated torus.
  qc::ShapeOptions so;
  so.samples = 1500;
  qc::TriMesh torus = qc::make_torus(1.0, 0.4, so).mesh;
  qc::RemeshOptions o;
  o.target_faces = 300;
  qc::RemeshResult r = qc::remesh(torus, o, nullptr);
  const bool remesh_ok = r.cage.n_faces() > 250 && r.cage.n_faces() < 350;
  std::printf("downstream remesh: %s\n", qc::summary(r.cage).c_str());
  std::printf("downstream ok: %d feature edges, %d corners\n", f.num_feature_edges, f.num_corners);
  return f.num_feature_edges == 6 && f.num_corners == 4 && remesh_ok ? 0 : 1;
}
