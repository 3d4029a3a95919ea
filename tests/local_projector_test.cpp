// core/local_projector.h: the walk over M reproduces the BVH's closest point (face, barycentrics,
// distance) for points a fraction of an edge from a known location, and SurfaceIndex::closest_local
// falls back to the BVH where the walk cannot start.
#include "core/local_projector.h"

#include "testing/shapes.h"
#include "core/surface_index.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace qc {
namespace {

TEST(LocalProjector, WalkMatchesBvhClosestPoint) {
  ShapeOptions so;
  so.samples = 1500;
  so.seed = 3;
  so.normal_noise = 0.002;
  AnalyticShape s = make_torus(2.0, 0.7, so);
  SurfaceIndex index(s.mesh);
  double mean_edge = 0;
  for (auto e : s.mesh.edges()) mean_edge += s.mesh.calc_edge_length(e);
  mean_edge /= static_cast<double>(s.mesh.n_edges());
  std::vector<Vec3d> pts;
  std::vector<FaceHandle> starts;
  unsigned state = 12345;
  auto uni = [&] {  // deterministic LCG in [-1, 1)
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / double(1u << 23) - 1.0;
  };
  for (auto v : s.mesh.vertices()) {
    const Vec3d p = s.mesh.point(v);
    const Vec3d q = p + 0.7 * mean_edge * Vec3d(uni(), uni(), uni()) + 0.05 * mean_edge * uni() * s.normal[v.idx()];
    pts.push_back(q);
    starts.push_back(index.closest(p + 0.3 * (q - p)).location.face);
  }
  const LocalProjector walk(index);
  std::vector<ClosestPoint> local(pts.size());
  int walked = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!walk.closest(pts[i], starts[i], &local[i])) continue;
    ++walked;
    const ClosestPoint g = index.closest(pts[i]);
    ASSERT_EQ(local[i].location.face, g.location.face) << i;
    EXPECT_EQ(local[i].location.bary, g.location.bary) << i;
    EXPECT_EQ(local[i].distance, g.distance) << i;
  }
  EXPECT_GT(walked, static_cast<int>(0.99 * pts.size()));
}

TEST(LocalProjector, ClosestLocalFallsBackToTheBvhAndIsSharedByCopies) {
  ShapeOptions so;
  so.samples = 800;
  so.seed = 5;
  AnalyticShape s = make_torus(2.0, 0.7, so);
  SurfaceIndex index(s.mesh);
  const Vec3d p(2.3, 0.4, 0.5);
  const ClosestPoint g = index.closest(p);
  // No start: the BVH's answer; the start next to the answer: the walk's, the same.
  const ClosestPoint a = index.closest_local(p, FaceHandle());
  EXPECT_EQ(a.location.face, g.location.face);
  EXPECT_EQ(a.distance, g.distance);
  const ClosestPoint b = index.closest_local(p, g.location.face);
  EXPECT_EQ(b.location.face, g.location.face);
  EXPECT_EQ(b.distance, g.distance);
  // A copy builds its own walk (over its own triangles) and answers the same.
  const SurfaceIndex copy = index;
  const ClosestPoint c = copy.closest_local(p, g.location.face);
  EXPECT_EQ(c.location.face, g.location.face);
  EXPECT_NE(&copy.local_projector(), &index.local_projector());
}

}  // namespace
}  // namespace qc
