#include "core/raw_mesh.h"

namespace qc {

namespace {

template <class Mesh>
RawMesh to_raw(const Mesh& mesh) {
  RawMesh raw;
  std::vector<int> idx(mesh.n_vertices(), -1);
  raw.points.reserve(mesh.n_vertices());
  for (auto v : mesh.vertices()) {  // skips deleted vertices
    idx[static_cast<size_t>(v.idx())] = static_cast<int>(raw.points.size());
    raw.points.push_back(mesh.point(v));
  }
  raw.faces.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    std::vector<int> fv;
    const HalfedgeHandle h0 = mesh.halfedge_handle(f);
    HalfedgeHandle h = h0;
    do {
      fv.push_back(idx[static_cast<size_t>(mesh.from_vertex_handle(h).idx())]);
      h = mesh.next_halfedge_handle(h);
    } while (h != h0 && fv.size() <= mesh.n_vertices());
    raw.faces.push_back(std::move(fv));
    raw.face_lines.push_back(0);
  }
  return raw;
}

}  // namespace

RawMesh to_raw_mesh(const PolyMesh& mesh) { return to_raw<PolyMesh>(mesh); }
RawMesh to_raw_mesh(const TriMesh& mesh) { return to_raw<TriMesh>(mesh); }

}  // namespace qc
