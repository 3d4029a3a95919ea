// Quad extraction (§3.4) on hand-built meshes with known answers.
#include "remesh/quad_extraction.h"

#include "core/metrics.h"
#include "core/repair.h"
#include "core/constants.h"

#include <gtest/gtest.h>

#include <cmath>

namespace qc {
namespace {

using qc::kPi;

// n x n grid of unit squares in the plane, each split by its (i+j)-dependent diagonal.
TriMesh grid(int n, bool alternate) {
  TriMesh m;
  std::vector<VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(m.add_vertex(Vec3d(i, j, 0)));
  auto id = [&](int i, int j) { return v[j * (n + 1) + i]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (!alternate || (i + j) % 2 == 0) {
        m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
        m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
      } else {
        m.add_face(id(i, j), id(i + 1, j), id(i, j + 1));
        m.add_face(id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
      }
    }
  return m;
}

// Deviation of each edge from the world x/y axes.
std::vector<double> axis_deviation(const TriMesh& m) {
  std::vector<double> d(m.n_edges());
  for (auto e : m.edges()) {
    auto h = m.halfedge_handle(e, 0);
    Vec3d E = m.point(m.to_vertex_handle(h)) - m.point(m.from_vertex_handle(h));
    double a = std::atan2(std::abs(E[1]), std::abs(E[0]));
    d[e.idx()] = std::min(a, kPi / 2 - a);
  }
  return d;
}

TEST(QuadExtraction, AlignedGridBecomesAllQuads) {
  for (bool alt : {false, true}) {
    TriMesh m = grid(6, alt);
    auto r = extract_quads(m, axis_deviation(m));
    EXPECT_EQ(r.stats.faces, 36);
    EXPECT_EQ(r.stats.quads, 36);
    EXPECT_EQ(r.stats.removed, 36);
    EXPECT_DOUBLE_EQ(r.stats.quad_share, 1.0);
    EXPECT_EQ(r.mesh.n_vertices(), 49u);
    for (auto f : r.mesh.faces()) EXPECT_EQ(r.mesh.valence(f), 4u);
  }
}

// Two unit squares side by side, split by (0,0)-(1,1) and (1,0)-(2,1). The deviations call only
// the middle edge (1,0)-(1,1) a diagonal, so the greedy pass merges across it (a parallelogram)
// and leaves two single triangles; the augmenting path T2-T1, T1-T4 (undone), T4-T3 re-pairs
// them into the two squares.
TEST(QuadExtraction, AugmentingPathRepairsAGreedyPairing) {
  TriMesh m;
  std::vector<VertexHandle> v;
  for (int j = 0; j <= 1; ++j)
    for (int i = 0; i <= 2; ++i) v.push_back(m.add_vertex(Vec3d(i, j, 0)));
  auto id = [&](int i, int j) { return v[j * 3 + i]; };
  m.add_face(id(0, 0), id(1, 0), id(1, 1));  // T1
  m.add_face(id(0, 0), id(1, 1), id(0, 1));  // T2
  m.add_face(id(1, 0), id(2, 0), id(2, 1));  // T3
  m.add_face(id(1, 0), id(2, 1), id(1, 1));  // T4
  std::vector<double> dev(m.n_edges(), 0.0);
  auto e_of = [&](VertexHandle a, VertexHandle b) { return m.edge_handle(m.find_halfedge(a, b)).idx(); };
  dev[e_of(id(1, 0), id(1, 1))] = 40 * kPi / 180;  // the "diagonal"
  dev[e_of(id(0, 0), id(1, 1))] = 20 * kPi / 180;  // the true diagonals, classified aligned
  dev[e_of(id(1, 0), id(2, 1))] = 20 * kPi / 180;
  QuadExtractionOptions off;
  off.augment_max_corner_dev_deg = 0;
  off.t_vertex_pentagons = false;
  auto greedy = extract_quads(m, dev, off);
  EXPECT_EQ(greedy.stats.quads, 1);
  EXPECT_EQ(greedy.stats.triangles, 2);
  QuadExtractionOptions on = off;
  on.augment_max_corner_dev_deg = 45.0 + 1e-9;  // the parallelogram's corners are 45° off
  auto aug = extract_quads(m, dev, on);
  EXPECT_EQ(aug.stats.quads, 2);
  EXPECT_EQ(aug.stats.triangles, 0);
  for (auto f : aug.mesh.faces()) {  // both faces are the unit squares
    Vec3d lo(1e9, 1e9, 0), hi(-1e9, -1e9, 0);
    for (auto w : aug.mesh.fv_range(f))
      for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], aug.mesh.point(w)[k]), hi[k] = std::max(hi[k], aug.mesh.point(w)[k]);
    EXPECT_DOUBLE_EQ(hi[0] - lo[0], 1.0);
    EXPECT_DOUBLE_EQ(hi[1] - lo[1], 1.0);
  }
  // Tighter than the squares allow: the path is not taken.
  on.augment_max_corner_dev_deg = 1e-6;
  EXPECT_EQ(extract_quads(m, dev, on).stats.quads, 2) << "squares have exact right corners";
}

TEST(QuadExtraction, FeatureEdgesAreKeptAndBecomeCreases) {
  TriMesh m = grid(4, false);
  OpenMesh::EPropHandleT<bool> feat;
  m.add_property(feat, prop::kFeatureEdge);
  int marked = 0;
  for (auto e : m.edges()) {
    auto h = m.halfedge_handle(e, 0);
    Vec3d a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h));
    // the diagonal of the square (1,1)-(2,2) and the interior line x = 2 are features
    const bool diag = (a == Vec3d(1, 1, 0) && b == Vec3d(2, 2, 0)) || (b == Vec3d(1, 1, 0) && a == Vec3d(2, 2, 0));
    const bool line = a[0] == 2 && b[0] == 2 && !m.is_boundary(e);
    m.property(feat, e) = diag || line;
    marked += diag || line;
  }
  ASSERT_EQ(marked, 5);  // 4 unit segments on x = 2 (interior edges) + 1 diagonal
  auto r = extract_quads(m, axis_deviation(m));
  EXPECT_EQ(r.stats.quads, 15);      // the square with the feature diagonal stays two triangles
  EXPECT_EQ(r.stats.triangles, 2);
  EXPECT_EQ(r.stats.creases, 5);
  ASSERT_EQ(r.tags.creases.size(), 5u);
  for (const auto& c : r.tags.creases) {
    EXPECT_LT(c.v0, c.v1);
    EXPECT_DOUBLE_EQ(c.sharpness, 10.0);
  }
  OpenMesh::EPropHandleT<double> crease;
  ASSERT_TRUE(r.mesh.get_property_handle(crease, prop::kCreaseSharpness));
  int sharp = 0;
  for (auto e : r.mesh.edges()) sharp += r.mesh.property(crease, e) > 0;
  EXPECT_EQ(sharp, 5);
}

TEST(QuadExtraction, NonConvexPairIsNotMerged) {
  // Two triangles forming a dart (non-convex quad): removing the shared edge gives a reflex corner.
  TriMesh m;
  auto a = m.add_vertex(Vec3d(0, 0, 0)), b = m.add_vertex(Vec3d(2, 0, 0)), c = m.add_vertex(Vec3d(1, 0.3, 0)),
       d = m.add_vertex(Vec3d(1, 2, 0));
  m.add_face(a, b, c);
  m.add_face(a, c, d);
  std::vector<double> dev(m.n_edges(), 0.0);
  for (auto e : m.edges())
    if (!m.is_boundary(e)) dev[e.idx()] = kPi / 4;  // the shared edge a-c is "diagonal"
  auto r = extract_quads(m, dev);
  EXPECT_EQ(r.stats.diagonals, 1);
  EXPECT_EQ(r.stats.removed, 0);
  EXPECT_EQ(r.stats.triangles, 2);
}

TEST(QuadExtraction, FanPairsIntoQuadsAndDegenerateQuadsAreRejected) {
  // A fan of 6 triangles: every spoke is a "diagonal"; three alternate spokes can go (three
  // quads, centre valence 3). A fan of 4 around a centre on the quads' diagonals would give
  // quads with a 180° corner at the centre: rejected (max_corner_deg).
  for (int n : {6, 4}) {
    TriMesh m;
    auto o = m.add_vertex(Vec3d(0, 0, 0));
    std::vector<VertexHandle> r;
    for (int k = 0; k < n; ++k) r.push_back(m.add_vertex(Vec3d(std::cos(2 * k * kPi / n), std::sin(2 * k * kPi / n), 0)));
    for (int k = 0; k < n; ++k) m.add_face(o, r[k], r[(k + 1) % n]);
    std::vector<double> dev(m.n_edges(), 0.0);
    for (auto e : m.edges())
      if (!m.is_boundary(e)) dev[e.idx()] = kPi / 4;
    auto res = extract_quads(m, dev);
    if (n == 6) {
      EXPECT_EQ(res.stats.removed, 3);
      EXPECT_EQ(res.stats.quads, 3);
      EXPECT_EQ(res.mesh.valence(PolyMesh::VertexHandle(0)), 3u);
    } else {
      EXPECT_EQ(res.stats.removed, 0);
      EXPECT_EQ(res.stats.triangles, 4);
    }
  }
}

// Where a column of quads ends (pass 3): rows of 2 cells (y -1..0), then the wedge row (y 0..1.5)
// with the cells (0..1.5 below, 0..1 above), the wedge triangle (1.5,0)-(2,1.5)-(1,1.5) and
// (1.5..3 below, 2..3 above), then 3 cells (y 1.5..2.5). The wedge's sides are 18.4° off the
// axes: no diagonals, so passes 1-2 leave it single (15 triangles: one must stay single). With
// both wedge sides removed, it and the two cells beside it are the rectangle 0..3 x 0..1.5 with
// three T-vertices (the wedge's corners): all faces are quads or T-quads.
TEST(QuadExtraction, WedgeWhereAColumnEndsBecomesAQuadWithTVertices) {
  TriMesh m;
  auto V = [&](double x, double y) { return m.add_vertex(Vec3d(x, y, 0)); };
  auto b0 = V(0, -1), b1 = V(1.5, -1), b2 = V(3, -1);
  auto d = V(0, 0), e = V(1.5, 0), g = V(3, 0);
  auto a = V(0, 1.5), b = V(1, 1.5), c = V(2, 1.5), f = V(3, 1.5);
  auto t0 = V(0, 2.5), t1 = V(1, 2.5), t2 = V(2, 2.5), t3 = V(3, 2.5);
  auto quad = [&](VertexHandle p, VertexHandle q, VertexHandle r, VertexHandle s) {  // ccw, split p-r
    m.add_face(p, q, r);
    m.add_face(p, r, s);
  };
  quad(b0, b1, e, d);
  quad(b1, b2, g, e);
  quad(d, e, b, a);
  m.add_face(e, c, b);  // the wedge
  quad(e, g, f, c);
  quad(a, b, t1, t0);
  quad(b, c, t2, t1);
  quad(c, f, t3, t2);
  QuadExtractionOptions off;
  off.absorb_max_corner_dev_deg = 0;
  const auto before = extract_quads(m, axis_deviation(m), off);
  EXPECT_EQ(before.stats.triangles, 1);
  EXPECT_EQ(before.stats.quads, 7);
  EXPECT_EQ(before.stats.absorbed, 0);

  const auto r = extract_quads(m, axis_deviation(m));  // default: pass 3 on, 35°
  EXPECT_EQ(r.stats.absorbed, 1);
  EXPECT_EQ(r.stats.triangles, 0);
  EXPECT_EQ(r.stats.faces, 6);
  EXPECT_EQ(r.stats.quads, 5);
  EXPECT_EQ(r.stats.other, 1);  // the 7-gon 0..3 x 0..1.5 (the wedge leaning to neither side)
  const QualityReport q = compute_quality(to_raw_mesh(r.mesh));
  EXPECT_EQ(q.t_vertices, 3);
  EXPECT_EQ(q.t_quads, 1);
  EXPECT_DOUBLE_EQ(q.quad_pct_with_t, 100.0);

}

TEST(QuadExtraction, AlignedEdgesAreNotRemoved) {
  TriMesh m = grid(3, false);
  std::vector<double> dev(m.n_edges(), 0.0);  // nothing is diagonal
  auto r = extract_quads(m, dev);
  EXPECT_EQ(r.stats.removed, 0);
  EXPECT_EQ(r.stats.triangles, 18);
  EXPECT_THROW(extract_quads(m, std::vector<double>(3, 0.0)), std::invalid_argument);
}

}  // namespace
}  // namespace qc
