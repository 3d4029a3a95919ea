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
    EXPECT_EQ(local[i].point, g.point) << i;
  }
  EXPECT_GT(walked, static_cast<int>(0.99 * pts.size()));
}

TEST(LocalProjector, AZeroAreaTriangleIsMeasuredAsItsEdges) {
  // A sliver (a, b, m) with m the midpoint of ab between two fans: the walk takes the BVH's
  // degenerate-triangle rule (closest point on its edges) and agrees with it bit for bit.
  TriMesh m;
  const auto a = m.add_vertex(Vec3d(0, 0, 0)), b = m.add_vertex(Vec3d(2, 0, 0)), mid = m.add_vertex(Vec3d(1, 0, 0));
  const auto c = m.add_vertex(Vec3d(1, 1, 0)), d = m.add_vertex(Vec3d(1, -1, 0));
  m.add_face(a, mid, c);
  m.add_face(mid, b, c);
  const FaceHandle sliver = m.add_face(a, b, mid);
  m.add_face(b, a, d);
  ASSERT_EQ(m.n_faces(), 4u);
  const SurfaceIndex index(m);
  const LocalProjector walk(index);
  const std::vector<Vec3d> pts = {Vec3d(1.0, 0.0, 0.1), Vec3d(0.5, 1e-3, 0.05), Vec3d(1.5, -1e-3, -0.2),
                                  Vec3d(0.2, 0.3, 0.01), Vec3d(1.8, -0.4, 0.3), Vec3d(-0.3, 0.0, 0.0)};
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (auto start : m.faces()) {
      ClosestPoint local;
      ASSERT_TRUE(walk.closest(pts[i], start, &local)) << i;
      const ClosestPoint g = index.closest(pts[i]);
      EXPECT_EQ(local.distance, g.distance) << i << " from " << start.idx();
      EXPECT_EQ(local.point, g.point) << i << " from " << start.idx();
    }
  // From the sliver itself: the closest point on its edges, as closest_point_on_triangle gives it.
  ClosestPoint on;
  ASSERT_TRUE(walk.closest(Vec3d(0.7, 0.0, 0.4), sliver, &on));
  EXPECT_NEAR(on.distance, 0.4, 1e-15);
  EXPECT_EQ(on.point[2], 0.0);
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
