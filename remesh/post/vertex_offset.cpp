// Vertex offset (ours, see vertex_offset.h): free cage vertices moved along their normals by half
// their faces' mean sag.
#include "remesh/post/vertex_offset.h"

#include "core/errors.h"
#include "core/geometry.h"
#include "core/parallel.h"
#include "remesh/post/cage_geometry.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace qc {

namespace {

Vec3d face_normal(const PolyMesh& cage, FaceHandle f) { return newell_normal(face_polygon(cage, f)); }

}  // namespace

VertexOffsetStats offset_vertices(PolyMesh& cage, const SurfaceIndex& M, const VertexOffsetOptions& o) {
  if (!(o.fraction >= 0 && o.fraction <= 1) || !(o.max_move_rel_edge >= 0))
    throw UsageError("offset_vertices: fraction must be in [0, 1] and max_move_rel_edge >= 0");
  VertexOffsetStats st;
  if (M.num_triangles() == 0 || o.fraction == 0) return st;
  const int nf = static_cast<int>(cage.n_faces()), nv = static_cast<int>(cage.n_vertices());
  // Per face: unit normal and sag (signed distance from the centroid to M along the normal).
  std::vector<Vec3d> normal(static_cast<size_t>(nf));
  std::vector<double> sag(static_cast<size_t>(nf), 0.0);
  std::vector<char> flipped(static_cast<size_t>(nf), 0);  // against M before the move (as `stats` counts)
  parallel_for(o.threads, nf, [&](int i) {
    const FaceHandle f(i);
    if (cage.status(f).deleted()) return;
    const std::vector<Vec3d> p = face_polygon(cage, f);
    flipped[static_cast<size_t>(i)] = flipped_against(M, p) == 1 ? 1 : 0;
    Vec3d c(0, 0, 0);
    for (const Vec3d& q : p) c += q;
    c /= static_cast<double>(p.size());
    Vec3d n = newell_normal(p);
    const double l = n.norm();
    if (!(l > 0)) return;
    n /= l;
    normal[static_cast<size_t>(i)] = n;
    sag[static_cast<size_t>(i)] = OpenMesh::dot(M.closest(c).point - c, n);
  });
  // Vertices that keep their position: boundary, on a feature edge or crease, a feature curve or
  // corner vertex (cage_geometry.h), isolated.
  const CageGeometry features(cage, nullptr);
  std::vector<Vec3d> before(static_cast<size_t>(nv));
  for (auto v : cage.vertices()) before[static_cast<size_t>(v.idx())] = cage.point(v);
  std::vector<Vec3d> target = before;
  std::vector<char> moving(static_cast<size_t>(nv), 0);
  for (auto v : cage.vertices()) {
    const size_t i = static_cast<size_t>(v.idx());
    if (cage.is_isolated(v) || features.on_feature(v)) continue;
    Vec3d n(0, 0, 0);
    double s = 0, len = 0;
    int k = 0, ke = 0;
    for (auto f : cage.vf_range(v)) {
      n += normal[static_cast<size_t>(f.idx())];
      s += sag[static_cast<size_t>(f.idx())];
      ++k;
    }
    for (auto h : cage.voh_range(v)) len += cage.calc_edge_length(h), ++ke;
    const double nl = n.norm();
    if (k == 0 || ke == 0 || !(nl > 0)) continue;
    const double limit = o.max_move_rel_edge * len / ke;
    const double d = std::clamp(o.fraction * s / k, -limit, limit);
    if (d == 0) continue;
    target[i] = before[i] + (d / nl) * n;
    moving[i] = 1;
  }
  for (auto v : cage.vertices()) cage.set_point(v, target[static_cast<size_t>(v.idx())]);
  // A face that turned against its old normal, or against M where it was not, takes its vertices
  // back (repeated: an undone vertex changes its other faces too, the only ones judged again).
  std::vector<char> check(static_cast<size_t>(nf), 0), bad(static_cast<size_t>(nf), 0);
  for (auto v : cage.vertices())
    if (moving[static_cast<size_t>(v.idx())])
      for (auto f : cage.vf_range(v)) check[static_cast<size_t>(f.idx())] = 1;
  for (bool changed = true; changed;) {
    changed = false;
    parallel_for(o.threads, nf, [&](int i) {
      bad[static_cast<size_t>(i)] = 0;
      if (!check[static_cast<size_t>(i)]) return;
      const FaceHandle f(i);
      const Vec3d& n0 = normal[static_cast<size_t>(i)];
      const bool turned = n0.sqrnorm() > 0 && OpenMesh::dot(face_normal(cage, f), n0) <= 0;
      bad[static_cast<size_t>(i)] = turned || (!flipped[static_cast<size_t>(i)] && flipped_against(M, face_polygon(cage, f)) == 1);
    });
    std::fill(check.begin(), check.end(), 0);
    for (auto f : cage.faces()) {
      if (!bad[static_cast<size_t>(f.idx())]) continue;
      for (auto v : cage.fv_range(f)) {
        const size_t i = static_cast<size_t>(v.idx());
        if (!moving[i]) continue;
        moving[i] = 0;
        cage.set_point(v, before[i]);
        ++st.undone;
        changed = true;
        for (auto g : cage.vf_range(v)) check[static_cast<size_t>(g.idx())] = 1;
      }
    }
  }
  for (auto v : cage.vertices()) {
    const size_t i = static_cast<size_t>(v.idx());
    if (!moving[i]) continue;
    const double d = (cage.point(v) - before[i]).norm();
    ++st.moved;
    st.mean_move += d;
    st.max_move = std::max(st.max_move, d);
  }
  if (st.moved > 0) st.mean_move /= st.moved;
  return st;
}

}  // namespace qc
