// Downstream use of the installed library: build a tetrahedron, detect its features (all six
// edges are sharp at 35°), print a line the test checks.
#include <quadcage/version.h>
#include <quadcage/pipeline.h>
#include <quadcage/remesh/features.h>

#include <cmath>
#include <cstdio>
#include <vector>

// A torus (R = 1, r = 0.4) sampled on an nu x nv grid, each cell split into two triangles.
static qc::TriMesh torus(int nu, int nv) {
  qc::TriMesh m;
  std::vector<qc::VertexHandle> v;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2 * M_PI * i / nu, b = 2 * M_PI * j / nv;
      v.push_back(m.add_vertex({(1 + 0.4 * std::cos(b)) * std::cos(a), (1 + 0.4 * std::cos(b)) * std::sin(a),
                                0.4 * std::sin(b)}));
    }
  auto at = [&](int i, int j) { return v[(i % nu) * nv + j % nv]; };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return m;
}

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
  qc::RemeshOptions o;
  o.target_faces = 300;
  qc::RemeshResult r = qc::remesh(torus(48, 20), o, nullptr);
  const bool remesh_ok = r.cage.n_faces() > 250 && r.cage.n_faces() < 350;
  std::printf("downstream remesh: %s\n", qc::summary(r.cage).c_str());
  std::printf("downstream ok: %d feature edges, %d corners\n", f.num_feature_edges, f.num_corners);
  return f.num_feature_edges == 6 && f.num_corners == 4 && remesh_ok ? 0 : 1;
}
