// Tests for remesh/postprocess: merging and splitting (§3.4.1), the whole post-processing chain and
// face-count control, on hand-built planar cages lying on a planar SurfaceIndex mesh.
#include "remesh/postprocess.h"

#include "remesh/errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

namespace {

using qc::PolyMesh;
using qc::Vec3d;

qc::TriMesh plane(double lo = -100, double hi = 100) {
  qc::TriMesh m;
  auto a = m.add_vertex({lo, lo, 0}), b = m.add_vertex({hi, lo, 0}), c = m.add_vertex({hi, hi, 0}),
       d = m.add_vertex({lo, hi, 0});
  m.add_face(a, b, c);
  m.add_face(a, c, d);
  return m;
}

class CageBuilder {
 public:
  qc::VertexHandle v(double x, double y) {
    auto key = std::make_pair(std::llround(x * 1e6), std::llround(y * 1e6));
    auto it = ids_.find(key);
    if (it != ids_.end()) return qc::VertexHandle(it->second);
    const qc::VertexHandle h = mesh.add_vertex(Vec3d(x, y, 0));
    ids_[key] = h.idx();
    return h;
  }
  qc::FaceHandle face(const std::vector<std::pair<double, double>>& pts) {
    std::vector<qc::VertexHandle> vs;
    for (auto [x, y] : pts) vs.push_back(v(x, y));
    const qc::FaceHandle f = mesh.add_face(vs);
    EXPECT_TRUE(f.is_valid());
    return f;
  }
  PolyMesh mesh;

 private:
  std::map<std::pair<long long, long long>, int> ids_;
};

/// Geometric corner angles (non-flat) of a face, in degrees.
std::vector<double> geometric_angles_deg(const PolyMesh& m, qc::FaceHandle f, const qc::SurfaceIndex& index) {
  qc::CageGeometry geo(m, &index);
  std::vector<double> out;
  for (auto h : m.fh_range(f)) {
    const double a = geo.corner_angle(h) * 180.0 / M_PI;
    if (std::abs(a - 180.0) > 1e-6) out.push_back(a);
  }
  return out;
}

int count_faces_with(const PolyMesh& m, int n) {
  int c = 0;
  for (auto f : m.faces()) c += static_cast<int>(m.valence(f)) == n ? 1 : 0;
  return c;
}

TEST(Merge, TwoTrianglesBecomeARectangle) {
  const qc::TriMesh M = plane();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {2, 0}, {2, 1}});
  b.face({{0, 0}, {2, 1}, {0, 1}});
  PolyMesh cage = b.mesh;
  const qc::MergeStats st = qc::merge_faces(cage, index, {});
  EXPECT_EQ(st.merges, 1);
  ASSERT_EQ(cage.n_faces(), 1u);
  EXPECT_EQ(cage.valence(*cage.faces().begin()), 4u);
  for (double a : geometric_angles_deg(cage, *cage.faces().begin(), index)) EXPECT_NEAR(a, 90.0, 1e-9);
}

TEST(Merge, DoesNotCreateANonConvexFace) {
  // A dart: triangles (A,B,D) and (B,C,D) merge into a quad with a reflex corner at D.
  const qc::TriMesh M = plane();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {2, 1}, {0.5, 1}});
  b.face({{2, 1}, {0, 2}, {0.5, 1}});
  PolyMesh cage = b.mesh;
  const qc::MergeStats st = qc::merge_faces(cage, index, {});
  EXPECT_EQ(st.merges, 0);
  EXPECT_EQ(cage.n_faces(), 2u);
}

TEST(Merge, NeverAcrossACrease) {
  const qc::TriMesh M = plane();
  const qc::SurfaceIndex index(M);
  for (const char* name : {qc::prop::kFeatureEdge, qc::prop::kCreaseSharpness}) {
    CageBuilder b;
    b.face({{0, 0}, {2, 0}, {2, 1}});
    b.face({{0, 0}, {2, 1}, {0, 1}});
    PolyMesh cage = b.mesh;
    const qc::VertexHandle a = b.v(0, 0), c = b.v(2, 1);
    const qc::EdgeHandle diag = cage.edge_handle(cage.find_halfedge(a, c));
    if (std::string(name) == qc::prop::kFeatureEdge) {
      OpenMesh::EPropHandleT<bool> fe;
      cage.add_property(fe, name);
      for (auto e : cage.edges()) cage.property(fe, e) = false;
      cage.property(fe, diag) = true;
    } else {
      OpenMesh::EPropHandleT<double> cs;
      cage.add_property(cs, name);
      for (auto e : cage.edges()) cage.property(cs, e) = 0.0;
      cage.property(cs, diag) = 2.0;
    }
    const qc::MergeStats st = qc::merge_faces(cage, index, {});
    EXPECT_EQ(st.merges, 0) << name;
    EXPECT_EQ(cage.n_faces(), 2u) << name;
  }
}

TEST(Merge, TwoSquaresStayApart) {
  // Equal quality (both faces and the 2:1 merged rectangle are perfect): no merge.
  const qc::TriMesh M = plane();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  b.face({{1, 0}, {2, 0}, {2, 1}, {1, 1}});
  PolyMesh cage = b.mesh;
  EXPECT_EQ(qc::merge_faces(cage, index, {}).merges, 0);
  EXPECT_EQ(cage.n_faces(), 2u);
}

TEST(Split, LShapedHexagonBecomesTwoRectangles) {
  const qc::TriMesh M = plane();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
  PolyMesh cage = b.mesh;
  const qc::SplitStats st = qc::split_nonconvex_faces(cage, index, {});
  EXPECT_EQ(st.nonconvex_before, 1);
  EXPECT_EQ(st.nonconvex_after, 0);
  EXPECT_EQ(st.splits, 1);
  EXPECT_EQ(st.vertices_added, 1);  // the split point on the opposite edge
  ASSERT_EQ(cage.n_faces(), 2u);
  double area = 0;
  for (auto f : cage.faces()) {
    const std::vector<double> a = geometric_angles_deg(cage, f, index);
    ASSERT_EQ(a.size(), 4u);  // a rectangle (the reflex vertex is now a flat corner of one part)
    for (double x : a) EXPECT_NEAR(x, 90.0, 1e-9);
    Vec3d s(0, 0, 0);
    for (auto h : cage.fh_range(f)) s += OpenMesh::cross(cage.point(cage.from_vertex_handle(h)), cage.point(cage.to_vertex_handle(h)));
    area += 0.5 * s.norm();
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
  // The new vertex lies on the boundary of the L, halfway along an edge of length 2.
  bool found = false;
  for (auto v : cage.vertices()) {
    const Vec3d p = cage.point(v);
    if ((std::abs(p[0] - 1) < 1e-12 && std::abs(p[1]) < 1e-12) || (std::abs(p[0]) < 1e-12 && std::abs(p[1] - 1) < 1e-12))
      found = true;
  }
  EXPECT_TRUE(found);
}

TEST(Split, UsesAnExistingVertexWhenTheChordEndsThere) {
  // L-shaped octagon of grid vertices: the split chord (1,1)-(0,1) needs no new vertex.
  const qc::TriMesh M = plane();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}, {0, 1}});
  PolyMesh cage = b.mesh;
  const qc::SplitStats st = qc::split_nonconvex_faces(cage, index, {});
  EXPECT_EQ(st.splits, 1);
  EXPECT_EQ(st.vertices_added, 0);
  EXPECT_EQ(st.nonconvex_after, 0);
  EXPECT_EQ(cage.n_vertices(), 8u);
  for (auto f : cage.faces())
    for (double x : geometric_angles_deg(cage, f, index)) EXPECT_NEAR(x, 90.0, 1e-9);
}

/// n x n unit cells; cells listed in `tri` are split by a diagonal, the L of cells (1,3), (2,3),
/// (1,4) is one octagonal face.
PolyMesh damaged_grid(int n) {
  CageBuilder b;
  auto is = [](int i, int j, int a, int c) { return i == a && j == c; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (is(i, j, 1, 3) || is(i, j, 2, 3) || is(i, j, 1, 4)) continue;
      if (is(i, j, 1, 1) || is(i, j, 4, 1)) {
        b.face({{1.0 * i, 1.0 * j}, {i + 1.0, 1.0 * j}, {i + 1.0, j + 1.0}});
        b.face({{1.0 * i, 1.0 * j}, {i + 1.0, j + 1.0}, {1.0 * i, j + 1.0}});
      } else if (is(i, j, 3, 4)) {
        b.face({{1.0 * i, 1.0 * j}, {i + 1.0, 1.0 * j}, {1.0 * i, j + 1.0}});
        b.face({{i + 1.0, 1.0 * j}, {i + 1.0, j + 1.0}, {1.0 * i, j + 1.0}});
      } else {
        b.face({{1.0 * i, 1.0 * j}, {i + 1.0, 1.0 * j}, {i + 1.0, j + 1.0}, {1.0 * i, j + 1.0}});
      }
    }
  b.face({{1, 3}, {2, 3}, {3, 3}, {3, 4}, {2, 4}, {2, 5}, {1, 5}, {1, 4}});
  return b.mesh;
}

TEST(Postprocess, RepairsADamagedGridIntoTheRegularGrid) {
  const qc::TriMesh M = plane();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = damaged_grid(6);
  ASSERT_EQ(cage.n_faces(), 37u);  // 36 - 3 (L) + 1 (L) + 3 (extra triangles)
  const qc::PostprocessStats st = qc::postprocess(cage, index, {});
  EXPECT_EQ(st.faces_before, 37);
  EXPECT_EQ(st.merges, 3);
  EXPECT_EQ(st.splits, 1);
  EXPECT_EQ(st.t_met, 1);  // the two T-vertices left by the L split are connected
  EXPECT_EQ(st.faces_after, 36);
  EXPECT_EQ(st.quads_after, 36);
  EXPECT_EQ(st.t_vertices_after, 0);
  EXPECT_EQ(count_faces_with(cage, 4), 36);
  EXPECT_EQ(cage.n_vertices(), 49u);
  // Relaxation leaves the regular grid where it is.
  for (auto v : cage.vertices()) {
    const Vec3d p = cage.point(v);
    EXPECT_NEAR(p[0], std::round(p[0]), 1e-9);
    EXPECT_NEAR(p[1], std::round(p[1]), 1e-9);
  }
  OpenMesh::VPropHandleT<bool> tv;
  ASSERT_TRUE(cage.get_property_handle(tv, qc::prop::kTVertex));
  EXPECT_GE(st.seconds_total, 0.0);
}

PolyMesh grid(int n, double h) {
  CageBuilder b;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) b.face({{i * h, j * h}, {(i + 1) * h, j * h}, {(i + 1) * h, (j + 1) * h}, {i * h, (j + 1) * h}});
  return b.mesh;
}

TEST(AdjustFaceCount, InsertsSequencesUpToTheTarget) {
  const qc::TriMesh M = plane();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = grid(10, 1.0);
  const qc::AdjustStats st = qc::adjust_face_count(cage, index, 120, {});
  EXPECT_EQ(st.faces_before, 100);
  EXPECT_TRUE(st.within_tolerance);
  EXPECT_NEAR(st.faces_after, 120, 1);
  EXPECT_EQ(st.sequences_inserted, 2);  // two full columns of 10 splits each
  EXPECT_EQ(count_faces_with(cage, 4), st.faces_after);
}

TEST(AdjustFaceCount, RemovesChainsDownToTheTarget) {
  const qc::TriMesh M = plane();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = grid(10, 1.0);
  const qc::AdjustStats st = qc::adjust_face_count(cage, index, 80, {});
  EXPECT_TRUE(st.within_tolerance);
  EXPECT_NEAR(st.faces_after, 80, 1);
  EXPECT_EQ(count_faces_with(cage, 4), st.faces_after);  // boundary-to-boundary chains: all quads
  // Area is preserved.
  double area = 0;
  for (auto f : cage.faces()) {
    Vec3d s(0, 0, 0);
    for (auto h : cage.fh_range(f)) s += OpenMesh::cross(cage.point(cage.from_vertex_handle(h)), cage.point(cage.to_vertex_handle(h)));
    area += 0.5 * s.norm();
  }
  EXPECT_NEAR(area, 100.0, 1e-9);
}

TEST(AdjustFaceCount, IsotropicRatio) {
  EXPECT_EQ(qc::isotropic_vertices_for_target(10000, 8000, 6000), 7500);
  EXPECT_EQ(qc::isotropic_vertices_for_target(10000, 1000, 100000), 80000);  // clamped to 8x
  EXPECT_THROW(qc::isotropic_vertices_for_target(0, 10, 10), qc::UsageError);
}

TEST(Postprocess, TargetFacesWithinFivePercent) {
  const qc::TriMesh M = plane();
  const qc::SurfaceIndex index(M);
  for (int target : {90, 115, 130}) {
    PolyMesh cage = grid(10, 1.0);
    qc::PostprocessOptions o;
    o.target_faces = target;
    const qc::PostprocessStats st = qc::postprocess(cage, index, o);
    EXPECT_LE(std::abs(st.faces_after - target), 0.05 * target) << target;
    EXPECT_GE(st.quads_after, st.faces_after * 0.9) << target;
  }
}

}  // namespace
