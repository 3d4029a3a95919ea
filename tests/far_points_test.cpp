// Tests for remesh/post/far_points: cage vertices slide along M toward the points of M farthest
// beyond the cage, on a 4×4 unit grid cage over a plane with a cone over one cell.
#include "remesh/post/far_points.h"
#include "support/planar_fixtures.h"

#include "core/geometry.h"
#include "core/surface_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using qc::PolyMesh;
using qc::TriMesh;
using qc::Vec3d;

/// The square [0, 4]² in z = 0 on a 0.05 grid, with a cone of height `height` and base radius 0.5
/// over the centre (1.5, 1.5) of the cage's cell [1, 2]² (none when height is 0).
TriMesh plane_with_cone(double height) {
  TriMesh m;
  constexpr int n = 80;
  std::vector<qc::VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = 4.0 * i / n, y = 4.0 * j / n;
      const double r = std::hypot(x - 1.5, y - 1.5);
      v.push_back(m.add_vertex(Vec3d(x, y, height * std::max(0.0, 1.0 - r / 0.5))));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = v[j * (n + 1) + i], b = v[j * (n + 1) + i + 1], c = v[(j + 1) * (n + 1) + i + 1],
                 d = v[(j + 1) * (n + 1) + i];
      m.add_face(a, b, c);
      m.add_face(a, c, d);
    }
  return m;
}

PolyMesh grid_cage() {
  qc::test::CageBuilder b;
  qc::test::grid_cells(b, 0, 4, 0, 4, [](int, int) { return false; });
  return b.mesh;
}

TEST(FarPoints, TheCageReachesTowardTheConeTip) {
  const TriMesh M = plane_with_cone(0.5);
  const qc::SurfaceIndex index(M);
  PolyMesh cage = grid_cage();
  const std::vector<Vec3d> before = qc::vertex_positions(cage);
  const qc::FarPointStats st = qc::reach_far_points(cage, index);
  // The tip lies 0.5 above the cell's face: the farthest point of M.
  EXPECT_NEAR(st.largest_before, 0.5, 1e-9);
  EXPECT_GT(st.candidates, 0);
  EXPECT_GE(st.moved, 1);
  EXPECT_LT(st.largest_after, 0.6 * st.largest_before) << st.moved;
  int moved = 0;
  for (auto v : cage.vertices()) {
    const Vec3d p = cage.point(v);
    if ((p - before[v.idx()]).norm() == 0) continue;
    ++moved;
    EXPECT_FALSE(cage.is_boundary(v));
    EXPECT_LT(index.closest(p).distance, 1e-9) << "a moved vertex stays on M";
  }
  EXPECT_EQ(moved, st.moved);
  for (auto f : cage.faces()) EXPECT_EQ(qc::flipped_against(index, qc::face_polygon(cage, f)), 0);
  // largest_after is the largest distance of an M vertex from the moved cage's written fans.
  TriMesh fans;
  for (auto f : cage.faces()) {
    const std::vector<Vec3d> p = qc::face_polygon(cage, f);
    for (size_t i = 1; i + 1 < p.size(); ++i) fans.add_face(fans.add_vertex(p[0]), fans.add_vertex(p[i]), fans.add_vertex(p[i + 1]));
  }
  const qc::SurfaceIndex fan_index(fans);
  double largest = 0;
  for (auto v : M.vertices()) largest = std::max(largest, fan_index.closest(M.point(v)).distance);
  EXPECT_DOUBLE_EQ(st.largest_after, largest);
}

TEST(FarPoints, NothingMovesWhereMIsWithinTheLimit) {
  const TriMesh M = plane_with_cone(0.0);
  const qc::SurfaceIndex index(M);
  PolyMesh cage = grid_cage();
  const std::vector<Vec3d> before = qc::vertex_positions(cage);
  const qc::FarPointStats st = qc::reach_far_points(cage, index);
  EXPECT_EQ(st.candidates, 0);
  EXPECT_EQ(st.moved, 0);
  EXPECT_EQ(qc::vertex_positions(cage), before);
}

TEST(FarPoints, TheLimitIsTheSmallerOfTheDiagonalAndTheCageEdgeRule) {
  // The tip lies 0.5 beyond the cage, whose edges are 1: with the diagonal rule out of the way
  // (100% of the diagonal), 0.4 edges queue it and 0.6 edges do not; and with the edge rule out of
  // the way, the default 0.4% of the diagonal does.
  const TriMesh M = plane_with_cone(0.5);
  const qc::SurfaceIndex index(M);
  auto run = [&](double rel_diag, double rel_edge) {
    PolyMesh cage = grid_cage();
    qc::FarPointOptions o;
    o.min_distance_rel_diag = rel_diag;
    o.min_distance_rel_edge = rel_edge;
    return qc::reach_far_points(cage, index, o);
  };
  const qc::FarPointStats near = run(1.0, 0.4), beyond = run(1.0, 0.6), by_diag = run(0.004, 100.0);
  EXPECT_GT(near.candidates, 0);
  EXPECT_GE(near.moved, 1);
  EXPECT_EQ(beyond.candidates, 0);
  EXPECT_EQ(beyond.moved, 0);
  EXPECT_GT(by_diag.candidates, near.candidates);  // 0.4% of the diagonal (0.023) is below 0.4 edges
}

TEST(FarPoints, NoBudgetNoFreeVertexOrNoiseLeavesTheCage) {
  const TriMesh M = plane_with_cone(0.5);
  const qc::SurfaceIndex index(M);
  {
    PolyMesh cage = grid_cage();
    const std::vector<Vec3d> before = qc::vertex_positions(cage);
    qc::FarPointOptions o;
    o.max_moved_fraction = 0;
    const qc::FarPointStats st = qc::reach_far_points(cage, index, o);
    EXPECT_GT(st.candidates, 0);
    EXPECT_EQ(st.moved, 0);
    EXPECT_EQ(qc::vertex_positions(cage), before);
  }
  {
    // The corners of the cell under the cone lie on a feature curve: they stay, and the stage stops
    // at the tip it cannot reach rather than moving vertices elsewhere.
    PolyMesh cage = grid_cage();
    OpenMesh::VPropHandleT<int> kind;
    cage.add_property(kind, qc::prop::kFeatureVertex);
    for (auto v : cage.vertices()) {
      const Vec3d p = cage.point(v);
      cage.property(kind, v) = p[0] >= 1 && p[0] <= 2 && p[1] >= 1 && p[1] <= 2 ? 1 : 0;
    }
    const std::vector<Vec3d> before = qc::vertex_positions(cage);
    EXPECT_EQ(qc::reach_far_points(cage, index).moved, 0);
    EXPECT_EQ(qc::vertex_positions(cage), before);
  }
  {
    // Noise of 0.2 (model units) at five sigmas: the 0.5 tip is within the noise.
    PolyMesh cage = grid_cage();
    qc::FarPointOptions o;
    o.noise = 0.2;
    const qc::FarPointStats st = qc::reach_far_points(cage, index, o);
    EXPECT_EQ(st.candidates, 0);
    EXPECT_EQ(st.moved, 0);
  }
}

TEST(FarPoints, TheCageIsMeasuredByTheFansItIsWrittenWith) {
  // A saddle quad, and M = its fan from the first corner face_polygon lists (as the writers list
  // it and `stats` fans it), finely triangulated: nothing of M lies beyond that fan, while the
  // fan across the other diagonal passes 0.5 from M's ridge along the first.
  PolyMesh cage;
  const std::vector<Vec3d> corners = {Vec3d(0, 0, 0), Vec3d(1, 0, 1), Vec3d(1, 1, 0), Vec3d(0, 1, 1)};
  std::vector<qc::VertexHandle> loop;
  for (const Vec3d& p : corners) loop.push_back(cage.add_vertex(p));
  cage.add_face(loop);
  const std::vector<Vec3d> q = qc::face_polygon(cage, *cage.faces_begin());
  TriMesh M;
  constexpr int n = 16;
  for (int t = 1; t <= 2; ++t) {  // triangles (q0, q1, q2) and (q0, q2, q3), each split n × n
    const Vec3d a = q[0], b = q[t], c = q[t + 1];
    std::vector<std::vector<qc::VertexHandle>> row(n + 1);
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n - i; ++j) row[i].push_back(M.add_vertex(a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n)));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n - i; ++j) {
        M.add_face(row[i][j], row[i + 1][j], row[i][j + 1]);
        if (j + 1 < n - i) M.add_face(row[i + 1][j], row[i + 1][j + 1], row[i][j + 1]);
      }
  }
  const qc::SurfaceIndex index(M);
  const qc::FarPointStats st = qc::reach_far_points(cage, index);
  EXPECT_EQ(st.candidates, 0);
  EXPECT_LT(st.largest_before, 1e-9);
}

TEST(FarPoints, SameResultForAnyThreadCount) {
  const TriMesh M = plane_with_cone(0.5);
  const qc::SurfaceIndex index(M);
  PolyMesh one = grid_cage(), two = grid_cage();
  qc::FarPointOptions o;
  o.threads = 1;
  qc::reach_far_points(one, index, o);
  o.threads = 2;
  qc::reach_far_points(two, index, o);
  EXPECT_EQ(qc::vertex_positions(one), qc::vertex_positions(two));
}

}  // namespace
