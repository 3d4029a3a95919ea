// Tests for remesh/post/vertex_offset: free cage vertices moved off M by half their faces' sag, on
// a cube-sphere cage inscribed in a finely tessellated unit sphere.
#include "remesh/post/vertex_offset.h"
#include "support/fixtures.h"

#include "core/errors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

namespace {

using qc::PolyMesh;
using qc::Vec3d;

/// Largest |distance to the unit sphere| over the vertices and the face centroids.
double largest_error(const PolyMesh& m) {
  double e = 0;
  for (auto v : m.vertices()) e = std::max(e, std::abs(m.point(v).norm() - 1.0));
  for (auto f : m.faces()) {
    Vec3d c(0, 0, 0);
    int k = 0;
    for (auto v : m.fv_range(f)) c += m.point(v), ++k;
    e = std::max(e, std::abs((c / k).norm() - 1.0));
  }
  return e;
}

TEST(VertexOffset, HalvesTheErrorOfAnInscribedSphereCage) {
  const qc::TriMesh M = qc::test::icosphere_trimesh(5);
  const qc::SurfaceIndex index(M);
  PolyMesh cage = qc::test::cube_sphere_cage(6);
  const double before = largest_error(cage);
  const qc::VertexOffsetStats st = qc::offset_vertices(cage, index);
  EXPECT_EQ(st.moved, static_cast<int>(cage.n_vertices()));
  EXPECT_EQ(st.undone, 0);
  for (auto v : cage.vertices()) EXPECT_GT(cage.point(v).norm(), 1.0);
  const double after = largest_error(cage);
  // Before: the face centres lie inside by their sag, up to 0.025; after: about half, split
  // between the vertices (outside) and the face centres (inside).
  std::printf("largest error %.4f -> %.4f, largest move %.4f\n", before, after, st.max_move);
  EXPECT_GT(before, 0.02);
  EXPECT_LT(after, 0.65 * before);
  EXPECT_GT(after, 0.35 * before);
  EXPECT_GT(st.max_move, 0.3 * before);
}

TEST(VertexOffset, FeatureVerticesStayAndFractionZeroMovesNothing) {
  const qc::TriMesh M = qc::test::icosphere_trimesh(4);
  const qc::SurfaceIndex index(M);
  PolyMesh cage = qc::test::cube_sphere_cage(4);
  OpenMesh::EPropHandleT<bool> fe;
  cage.add_property(fe, qc::prop::kFeatureEdge);
  for (auto e : cage.edges()) cage.property(fe, e) = false;
  const auto e0 = *cage.edges_begin();
  cage.property(fe, e0) = true;
  const auto h = cage.halfedge_handle(e0, 0);
  const qc::VertexHandle a = cage.from_vertex_handle(h), b = cage.to_vertex_handle(h);
  const Vec3d pa = cage.point(a), pb = cage.point(b);
  PolyMesh still = cage;
  qc::VertexOffsetOptions o;
  o.fraction = 0;
  EXPECT_EQ(qc::offset_vertices(still, index, o).moved, 0);
  for (auto v : still.vertices()) EXPECT_EQ(still.point(v), cage.point(v));
  const qc::VertexOffsetStats st = qc::offset_vertices(cage, index);
  EXPECT_EQ(st.moved, static_cast<int>(cage.n_vertices()) - 2);
  EXPECT_EQ(cage.point(a), pa);
  EXPECT_EQ(cage.point(b), pb);
}

TEST(VertexOffset, MoveIsClampedToAFractionOfTheEdges) {
  // A cube inscribed in the sphere: the sag of its faces (~0.42) is far beyond a quarter of its
  // edge length (1.15 × 0.25 = 0.29): every vertex moves by exactly the clamp.
  const qc::TriMesh M = qc::test::icosphere_trimesh(4);
  const qc::SurfaceIndex index(M);
  PolyMesh cage = qc::test::cube_sphere_cage(1);
  const double edge = 2.0 / std::sqrt(3.0);
  qc::VertexOffsetOptions o;
  o.fraction = 1.0;
  const qc::VertexOffsetStats st = qc::offset_vertices(cage, index, o);
  EXPECT_EQ(st.moved, 8);
  EXPECT_NEAR(st.max_move, 0.25 * edge, 1e-9);
  EXPECT_NEAR(st.mean_move, 0.25 * edge, 1e-9);
  o.fraction = 1.5;
  EXPECT_THROW(qc::offset_vertices(cage, index, o), qc::UsageError);
}

}  // namespace
