// Shared checks of the isotropic remeshing tests (unit and e2e): surface samples, distances,
// triangle angle statistics, boundary loops. Header-only; used by tests/isotropic_remesh_test.cpp
// and tests/e2e/isotropic_shared_test.cpp.
#pragma once

#include "remesh/isotropic_remesh.h"
#include "remesh/projection.h"
#include "core/surface_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace qc::isotest {
using namespace qc;

/// Sample points of a mesh: vertices, edge midpoints and face centroids.
inline std::vector<Vec3d> samples(const TriMesh& m) {
  std::vector<Vec3d> s;
  for (auto v : m.vertices()) s.push_back(m.point(v));
  for (auto e : m.edges()) {
    auto h = m.halfedge_handle(e, 0);
    s.push_back((m.point(m.from_vertex_handle(h)) + m.point(m.to_vertex_handle(h))) * 0.5);
  }
  for (auto f : m.faces()) {
    Vec3d c(0, 0, 0);
    for (auto v : m.fv_range(f)) c += m.point(v) / 3.0;
    s.push_back(c);
  }
  return s;
}

/// Two-sided Hausdorff distance estimated on the samples of both meshes (exact point-to-surface).
inline double hausdorff(const TriMesh& a, const TriMesh& b) {
  SurfaceIndex ia(a), ib(b);
  double d = 0;
  for (const auto& p : samples(a)) d = std::max(d, ib.closest(p).distance);
  for (const auto& p : samples(b)) d = std::max(d, ia.closest(p).distance);
  return d;
}

inline double fraction_min_angle_below(const TriMesh& m, double deg) {
  int bad = 0;
  for (auto f : m.faces()) {
    const auto a = triangle_angles(m, f);
    if (std::min({a[0], a[1], a[2]}) < deg * M_PI / 180) ++bad;
  }
  return static_cast<double>(bad) / m.n_faces();
}

/// Largest distance from a point of an input feature edge (ends and midpoint) to the nearest
/// output feature edge.
inline double feature_deviation(const ReferenceSurface& ref, const TriMesh& out) {
  const auto P = WorkingMeshProps::get(out);
  std::vector<std::array<Vec3d, 2>> segs;
  for (auto e : out.edges())
    if (P.is_feature(out, e)) {
      auto h = out.halfedge_handle(e, 0);
      segs.push_back({out.point(out.from_vertex_handle(h)), out.point(out.to_vertex_handle(h))});
    }
  SegmentIndex idx(segs);
  const TriMesh& m = ref.mesh();
  double worst = 0;
  for (auto e : m.edges()) {
    if (!ref.features().is_feature(e)) continue;
    auto h = m.halfedge_handle(e, 0);
    const Vec3d a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h));
    for (double t : {0.0, 0.5, 1.0}) worst = std::max(worst, idx.closest(a + (b - a) * t).distance);
  }
  return worst;
}

inline int boundary_loops(const TriMesh& m) {
  std::vector<char> seen(m.n_halfedges(), 0);
  int loops = 0;
  for (auto h : m.halfedges()) {
    if (!m.is_boundary(h) || seen[h.idx()]) continue;
    ++loops;
    auto x = h;
    do {
      seen[x.idx()] = 1;
      x = m.next_halfedge_handle(x);
    } while (x != h);
  }
  return loops;
}
}  // namespace qc::isotest
