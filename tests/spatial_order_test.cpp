#include "remesh/spatial_order.h"

#include "remesh/projection.h"
#include "testing/shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <vector>

namespace {

using qc::TriMesh;
using qc::Vec3d;

// Faces as sorted triples of positions: the same surface whatever the vertex order.
std::vector<std::array<Vec3d, 3>> face_set(const TriMesh& m) {
  std::vector<std::array<Vec3d, 3>> out;
  auto less = [](const Vec3d& a, const Vec3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  for (auto f : m.faces()) {
    std::array<Vec3d, 3> t;
    int k = 0;
    for (auto v : m.fv_range(f)) t[k++] = m.point(v);
    std::sort(t.begin(), t.end(), less);
    out.push_back(t);
  }
  std::sort(out.begin(), out.end(), [&](const auto& a, const auto& b) {
    return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(), less);
  });
  return out;
}

TEST(SpatialOrder, SameSurfaceAndPropertiesInACoherentOrder) {
  qc::ShapeOptions so;
  so.samples = 3000;
  so.seed = 3;
  qc::AnalyticShape s = qc::make_revolution_surface(so);  // random sample order, two boundaries
  qc::ReferenceSurface ref(s.mesh);
  TriMesh a = qc::make_working_mesh(ref);
  const qc::WorkingMeshProps PA = qc::WorkingMeshProps::get(a);
  TriMesh b = qc::spatially_ordered(a);
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  ASSERT_EQ(a.n_faces(), b.n_faces());
  ASSERT_EQ(a.n_edges(), b.n_edges());
  EXPECT_TRUE(face_set(a) == face_set(b));
  // Orientation kept: the summed face normals agree.
  Vec3d na(0, 0, 0), nb(0, 0, 0);
  for (auto f : a.faces()) na += a.calc_face_normal(f);
  for (auto f : b.faces()) nb += b.calc_face_normal(f);
  EXPECT_NEAR((na - nb).norm(), 0.0, 1e-9);
  // Properties follow their vertices and edges.
  ASSERT_TRUE(qc::WorkingMeshProps::present(b));
  const qc::WorkingMeshProps PB = qc::WorkingMeshProps::get(b);
  int feat_a = 0, feat_b = 0;
  for (auto e : a.edges()) feat_a += a.property(PA.feature_edge, e);
  for (auto e : b.edges()) {
    if (!b.property(PB.feature_edge, e)) continue;
    ++feat_b;
    EXPECT_TRUE(b.is_boundary(e));  // the only features of this shape are its two boundary loops
  }
  EXPECT_GT(feat_a, 40);
  EXPECT_EQ(feat_a, feat_b);
  for (auto v : b.vertices()) {
    const qc::SurfaceLocation& l = b.property(PB.location, v);
    ASSERT_TRUE(l.face.is_valid());
    EXPECT_NEAR((ref.surface().point_at(l) - b.point(v)).norm(), 0.0, 1e-9);
  }
  int kinds_a[3] = {0, 0, 0}, kinds_b[3] = {0, 0, 0};
  for (auto v : a.vertices()) ++kinds_a[a.property(PA.feature_vertex, v)];
  for (auto v : b.vertices()) ++kinds_b[b.property(PB.feature_vertex, v)];
  for (int k = 0; k < 3; ++k) EXPECT_EQ(kinds_a[k], kinds_b[k]);
  // Locality: neighbours get near indices (random order: ~1/3 of the vertex count).
  const double before = qc::edge_index_spread(a), after = qc::edge_index_spread(b);
  std::printf("edge index spread %.4f -> %.4f\n", before, after);
  EXPECT_GT(before, 0.25);
  EXPECT_LT(after, 0.2 * before);
  // Deterministic.
  TriMesh c = qc::spatially_ordered(a);
  for (auto v : b.vertices()) ASSERT_EQ(b.point(v), c.point(qc::VertexHandle(v.idx())));
}

}  // namespace
