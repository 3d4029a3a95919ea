#include "core/local_projector.h"

#include <cmath>

namespace qc {

LocalProjector::LocalProjector(const SurfaceIndex& index) : index_(index) {
  const TriMesh& M = index.mesh();
  const int nf = static_cast<int>(M.n_faces()), nvm = static_cast<int>(M.n_vertices());
  corner_.assign(nf, {-1, -1, -1});
  across_.assign(nf, {-1, -1, -1});
  altitude_.assign(nf, {0.0, 0.0, 0.0});
  deleted_.assign(nf, 0);
  std::vector<int> count(nvm + 1, 0);
  for (int f = 0; f < nf; ++f) {
    const FaceHandle fh(f);
    if (M.status(fh).deleted()) {
      deleted_[f] = 1;
      continue;
    }
    int k = 0;
    for (auto v : M.fv_range(fh)) {
      if (k < 3) corner_[f][k] = v.idx();
      ++k;
    }
    if (k != 3) {
      deleted_[f] = 1;
      continue;
    }
    for (auto h : M.fh_range(fh)) {
      const int a = M.from_vertex_handle(h).idx(), b = M.to_vertex_handle(h).idx();
      const FaceHandle g = M.opposite_face_handle(h);
      for (int i = 0; i < 3; ++i)
        if (corner_[f][i] != a && corner_[f][i] != b) across_[f][i] = g.is_valid() ? g.idx() : -1;
    }
    for (int i = 0; i < 3; ++i) ++count[corner_[f][i] + 1];
    const auto& t = index.triangle(fh);
    const double area2 = OpenMesh::cross(t[1] - t[0], t[2] - t[0]).norm();
    for (int i = 0; i < 3; ++i) {
      const double opp = (t[(i + 2) % 3] - t[(i + 1) % 3]).norm();
      altitude_[f][i] = opp > 0 ? area2 / opp : 0.0;
    }
  }
  for (int v = 0; v < nvm; ++v) count[v + 1] += count[v];
  vf_off_ = count;
  vf_.assign(count[nvm], -1);
  for (int f = 0; f < nf; ++f) {
    if (deleted_[f]) continue;
    for (int i = 0; i < 3; ++i) vf_[count[corner_[f][i]]++] = f;
  }
}

bool LocalProjector::closest(const Vec3d& p, FaceHandle start, ClosestPoint* out) const {
  int f = start.idx();
  if (f < 0 || f >= static_cast<int>(corner_.size()) || deleted_[f]) return false;
  Vec3d bary;
  Vec3d q = eval(p, f, &bary);
  double d2 = (p - q).sqrnorm();
  for (int step = 0;; ++step) {
    const int zeros = int(bary[0] == 0) + int(bary[1] == 0) + int(bary[2] == 0);
    if (step == kMaxSteps) return false;
    int best = -1;
    double best_d2 = d2;
    Vec3d best_q, best_bary;
    auto consider = [&](int g) {
      if (g < 0 || g == f || deleted_[g]) return;
      Vec3d b;
      const Vec3d qg = eval(p, g, &b);
      const double dg = (p - qg).sqrnorm();
      const int cur = best >= 0 ? best : f;
      if (dg < best_d2 || (dg == best_d2 && g < cur)) {
        best = g;
        best_d2 = dg;
        best_q = qg;
        best_bary = b;
      }
    };
    if (zeros == 1) {
      for (int i = 0; i < 3; ++i)
        if (bary[i] == 0) consider(across_[f][i]);
    } else if (zeros >= 2) {
      int c = 0;
      for (int i = 1; i < 3; ++i)
        if (bary[i] > bary[c]) c = i;
      const int v = corner_[f][c];
      for (int j = vf_off_[v]; j < vf_off_[v + 1]; ++j) consider(vf_[j]);
    }
    if (best < 0) {
      // A local minimum among the tried neighbours. Edges of f too near the foot point to
      // exclude a concave neighbour (see near_edges): try the triangles around their ends.
      const int near = near_edges(f, bary, d2);
      const int corners = ((near & 1) ? 6 : 0) | ((near & 2) ? 5 : 0) | ((near & 4) ? 3 : 0);
      int done[3], n_done = 0;
      for (int i = 0; i < 3; ++i) {
        if (!((corners >> i) & 1)) continue;
        const int v = corner_[f][i];
        for (int j = vf_off_[v]; j < vf_off_[v + 1]; ++j) {
          const int g = vf_[j];
          bool seen = false;  // already tried around an earlier corner
          for (int t = 0; t < n_done && !seen; ++t)
            seen = corner_[g][0] == done[t] || corner_[g][1] == done[t] || corner_[g][2] == done[t];
          if (!seen) consider(g);
        }
        done[n_done++] = v;
      }
    }
    if (best < 0) break;
    f = best;
    d2 = best_d2;
    q = best_q;
    bary = best_bary;
  }
  out->location.face = FaceHandle(f);
  out->location.bary = bary;
  out->point = q;
  out->distance = std::sqrt(d2);
  return true;
}

// Bit i: the edge opposite corner i is nearer to the foot point than kFoldRatio·d (or within
// kEdgeMargin in barycentrics); 0 = the foot point on f is certified.
int LocalProjector::near_edges(int f, const Vec3d& bary, double d2) const {
  const double lim2 = kFoldRatio * kFoldRatio * d2;
  int mask = 0;
  for (int i = 0; i < 3; ++i) {
    const double delta = bary[i] * altitude_[f][i];  // distance of q to the edge opposite corner i
    if (!(delta * delta >= lim2) || !(bary[i] > kEdgeMargin)) mask |= 1 << i;
  }
  return mask;
}

Vec3d LocalProjector::eval(const Vec3d& p, int f, Vec3d* bary) const {
  const auto& t = index_.triangle(FaceHandle(f));
  return closest_point_on_triangle(p, t[0], t[1], t[2], bary);
}

}  // namespace qc
