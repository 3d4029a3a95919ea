// Tests for dissolve_slivers (remesh/post/sliver_removal.h) on small hand-built planar cages.
#include "remesh/post/sliver_removal.h"
#include "remesh/post/cage_geometry.h"
#include "support/planar_fixtures.h"

#include "core/errors.h"
#include "core/raw_mesh.h"

#include <algorithm>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace {

using qc::PolyMesh;
using qc::test::CageBuilder;

int faces_with(const PolyMesh& m, int n) {
  int c = 0;
  for (auto f : m.faces()) c += static_cast<int>(m.valence(f)) == n ? 1 : 0;
  return c;
}

/// A 2 × 2 block: one quad below the segment a = (0, 0) – b = (2, 0), two quads above it sharing
/// v = (1, h), and between them the triangle (a, b, v), a sliver when h is small (its corner at v
/// is 180° − 2 atan(h)). Below the bottom quad and around, a frame of quads keeps every vertex of
/// the segment at valence >= 3.
CageBuilder sliver_block(double h) {
  CageBuilder b;
  b.face({{0, -1}, {2, -1}, {2, 0}, {0, 0}});         // below
  b.face({{0, 0}, {1, h}, {1, 1}, {0, 1}});           // above, left
  b.face({{1, h}, {2, 0}, {2, 1}, {1, 1}});           // above, right
  b.face({{0, 0}, {2, 0}, {1, h}});                   // the sliver
  b.face({{-1, -1}, {0, -1}, {0, 0}, {0, 1}, {-1, 1}});  // left frame (a at valence 4)
  b.face({{2, -1}, {3, -1}, {3, 1}, {2, 1}, {2, 0}});    // right frame (b at valence 4)
  return b;
}

TEST(SliverRemoval, ANearlyCollinearTriangleBecomesAFlatCornerOfItsNeighbour) {
  CageBuilder b = sliver_block(0.02);  // corner at v: 177.7°
  const qc::SliverStats st = qc::dissolve_slivers(b.mesh);
  EXPECT_EQ(st.slivers, 1);
  EXPECT_EQ(st.dissolved, 1);
  EXPECT_EQ(b.mesh.n_faces(), 5u);
  EXPECT_EQ(faces_with(b.mesh, 3), 0);
  // The bottom quad now runs a → v → b along its top: a T-face with five vertices.
  bool found = false;
  for (auto f : b.mesh.faces())
    if (b.mesh.valence(f) == 5) {
      double ymax = -1;
      for (auto v : b.mesh.fv_range(f)) ymax = std::max(ymax, b.mesh.point(v)[1]);
      found = found || ymax == 0.02;
    }
  EXPECT_TRUE(found);
  for (auto v : b.mesh.vertices()) EXPECT_FALSE(b.mesh.is_isolated(v));
}

TEST(SliverRemoval, ProperTrianglesFeaturesAndBadOptionsAreLeftAlone) {
  // A triangle with a 127° corner (h = 0.5) is no sliver at the default 150°.
  CageBuilder fat = sliver_block(0.5);
  EXPECT_EQ(qc::dissolve_slivers(fat.mesh).slivers, 0);
  EXPECT_EQ(fat.mesh.n_faces(), 6u);
  // ... but is at a 120° threshold.
  qc::SliverOptions loose;
  loose.min_corner_deg = 120;
  EXPECT_EQ(qc::dissolve_slivers(fat.mesh, loose).dissolved, 1);

  // A tagged feature edge under the sliver is kept.
  CageBuilder tagged = sliver_block(0.02);
  qc::test::tag_one_feature(tagged.mesh, tagged.v(0, 0), tagged.v(2, 0));
  const qc::SliverStats st = qc::dissolve_slivers(tagged.mesh);
  EXPECT_EQ(st.slivers, 1);
  EXPECT_EQ(st.dissolved, 0);
  EXPECT_EQ(faces_with(tagged.mesh, 3), 1);

  qc::SliverOptions bad;
  bad.min_corner_deg = 180;
  EXPECT_THROW(qc::dissolve_slivers(fat.mesh, bad), qc::UsageError);
  bad.min_corner_deg = 150;
  bad.max_merged_vertices = 3;
  EXPECT_THROW(qc::dissolve_slivers(fat.mesh, bad), qc::UsageError);
}

TEST(SliverRemoval, TheMergedFaceSizeIsCapped) {
  // Merging the sliver into the bottom quad gives a face of 5 vertices, above a cap of 4.
  CageBuilder b = sliver_block(0.02);
  qc::SliverOptions o;
  o.max_merged_vertices = 4;
  const qc::SliverStats st = qc::dissolve_slivers(b.mesh, o);
  EXPECT_EQ(st.slivers, 1);
  EXPECT_EQ(st.dissolved, 0);
  EXPECT_EQ(b.mesh.n_faces(), 6u);
}

/// A triangle t = (1, 0), (x, 0), (1, 1) right of the unit quad q = [0, 1]², with the quad
/// (x, 0), (3, 0), (3, 1), (1, 1) beyond it, a row of quads above and a frame below. (1, 0) has
/// valence 4 with corners of 90° in q and t: merged across the edge (1, 0)-(1, 1), q and t give a
/// pentagon whose corner there is flat (a T-vertex), with corners 90°, 90°, atan(1 / (x - 1)) at
/// (x, 0) and 90° + atan(x - 1) at (1, 1); (1, 1) drops from valence 5 to 4.
CageBuilder triangle_beside_quad(double x) {
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {1, 1}, {0, 1}});               // q
  b.face({{1, 0}, {x, 0}, {1, 1}});                       // t
  b.face({{x, 0}, {3, 0}, {3, 1}, {1, 1}});               // beyond t
  b.face({{0, 1}, {1, 1}, {1, 2}, {0, 2}});               // above
  b.face({{1, 1}, {3, 1}, {3, 2}, {1, 2}});
  b.face({{0, -1}, {1, -1}, {1, 0}, {0, 0}});             // below
  b.face({{1, -1}, {3, -1}, {3, 0}, {x, 0}, {1, 0}});
  return b;
}

TEST(SliverRemoval, ATriangleCompletingAQuadIsAbsorbed) {
  CageBuilder b = triangle_beside_quad(1.7);  // corners 90 / 90 / 55.0 / 125.0 once (1, 0) is flat
  const qc::SliverStats st = qc::absorb_triangles(b.mesh);
  EXPECT_EQ(st.slivers, 0);
  EXPECT_EQ(st.absorbed, 1);
  EXPECT_EQ(b.mesh.n_faces(), 6u);
  EXPECT_EQ(faces_with(b.mesh, 3), 0);
  // q and t are one pentagon through (1, 0), (1.7, 0) and (0, 1); (1, 0) and (1, 1) lost the
  // edge between them.
  int merged = 0;
  for (auto f : b.mesh.faces()) {
    int hits = 0;
    for (auto v : b.mesh.fv_range(f)) hits += (v == b.v(1, 0) || v == b.v(1.7, 0) || v == b.v(0, 1)) ? 1 : 0;
    merged += b.mesh.valence(f) == 5 && hits == 3 ? 1 : 0;
  }
  EXPECT_EQ(merged, 1);
  EXPECT_EQ(b.mesh.valence(b.v(1, 0)), 3u);
  EXPECT_EQ(b.mesh.valence(b.v(1, 1)), 4u);
}

/// The triangles a fan-triangulating reader sees: every face fanned from its written first vertex
/// (to_raw_mesh), each as its sorted vertex positions.
std::set<std::vector<std::pair<double, double>>> written_fans(const PolyMesh& m) {
  const qc::RawMesh raw = qc::to_raw_mesh(m);
  std::set<std::vector<std::pair<double, double>>> fans;
  for (const auto& f : raw.faces)
    for (size_t i = 1; i + 1 < f.size(); ++i) {
      std::vector<std::pair<double, double>> t;
      for (int v : {f[0], f[i], f[i + 1]}) t.push_back({raw.points[v][0], raw.points[v][1]});
      std::sort(t.begin(), t.end());
      fans.insert(t);
    }
  return fans;
}

TEST(SliverRemoval, AnAbsorbedTriangleLeavesTheWrittenSurfaceAsItWas) {
  // Whichever vertex q is written from, the merged face is written so that its fan is t plus
  // q's fan: the same triangles for `stats` and fan-triangulating readers.
  for (int rotation = 0; rotation < 4; ++rotation) {
    CageBuilder b = triangle_beside_quad(1.7);
    const qc::FaceHandle q = qc::FaceHandle(0);
    auto h = b.mesh.halfedge_handle(q);
    for (int r = 0; r < rotation; ++r) h = b.mesh.next_halfedge_handle(h);
    b.mesh.set_halfedge_handle(q, h);
    const auto before = written_fans(b.mesh);
    ASSERT_EQ(qc::absorb_triangles(b.mesh).absorbed, 1) << rotation;
    EXPECT_EQ(written_fans(b.mesh), before) << rotation;
  }
}

TEST(SliverRemoval, AbsorptionKeepsSkewedMergesFeaturesAndChecksItsOptions) {
  // 35° off 90° at (1.7, 0) and (1, 1): above a 30° tolerance.
  CageBuilder skewed = triangle_beside_quad(1.7);
  qc::SliverOptions tight;
  tight.absorb_max_corner_dev_deg = 30;
  EXPECT_EQ(qc::absorb_triangles(skewed.mesh, tight).absorbed, 0);
  EXPECT_EQ(faces_with(skewed.mesh, 3), 1);
  // x = 1.2: 11.3° off, absorbed even at 30°.
  CageBuilder mild = triangle_beside_quad(1.2);
  EXPECT_EQ(qc::absorb_triangles(mild.mesh, tight).absorbed, 1);

  // The edge between q and t tagged as a feature: kept.
  CageBuilder tagged = triangle_beside_quad(1.7);
  qc::test::tag_one_feature(tagged.mesh, tagged.v(1, 0), tagged.v(1, 1));
  EXPECT_EQ(qc::absorb_triangles(tagged.mesh).absorbed, 0);
  EXPECT_EQ(faces_with(tagged.mesh, 3), 1);

  qc::SliverOptions bad;
  bad.absorb_max_corner_dev_deg = 0;
  EXPECT_THROW(qc::absorb_triangles(skewed.mesh, bad), qc::UsageError);
  bad.absorb_max_corner_dev_deg = 91;
  EXPECT_THROW(qc::absorb_triangles(skewed.mesh, bad), qc::UsageError);
}

TEST(SliverRemoval, AbsorptionAddsNoIrregularVertex) {
  // As triangle_beside_quad(1.7), but the face beyond t reaches up to y = 2, so that (1, 1) has
  // valence 4: the merge would leave it an irregular valence-3 vertex with a 125° corner.
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  b.face({{1, 0}, {1.7, 0}, {1, 1}});
  b.face({{1.7, 0}, {3, 0}, {3, 2}, {1, 2}, {1, 1}});
  b.face({{0, 1}, {1, 1}, {1, 2}, {0, 2}});
  b.face({{0, 2}, {1, 2}, {3, 2}, {3, 3}, {0, 3}});
  b.face({{0, -1}, {1, -1}, {1, 0}, {0, 0}});
  b.face({{1, -1}, {3, -1}, {3, 0}, {1.7, 0}, {1, 0}});
  ASSERT_EQ(b.mesh.valence(b.v(1, 1)), 4u);
  ASSERT_FALSE(b.mesh.is_boundary(b.v(1, 1)));
  EXPECT_EQ(qc::absorb_triangles(b.mesh).absorbed, 0);
  EXPECT_EQ(faces_with(b.mesh, 3), 1);
}

TEST(SliverRemoval, TwoTrianglesAcrossAnEdgeBecomeOneQuad) {
  // A 3 × 3 grid whose middle cell is split by its diagonal: both ends of the diagonal have
  // valence 5. The merge leaves a quad, the two vertices regular and the written fans unchanged
  // (both triangles are written from their corner off the diagonal).
  CageBuilder b;
  qc::test::grid_cells(b, 0, 3, 0, 3, [](int x, int y) { return x == 1 && y == 1; });
  b.face({{2, 1}, {2, 2}, {1, 1}});
  b.face({{1, 2}, {1, 1}, {2, 2}});
  ASSERT_EQ(b.mesh.valence(b.v(1, 1)), 5u);
  const auto before = written_fans(b.mesh);
  const qc::SliverStats st = qc::absorb_triangles(b.mesh);
  EXPECT_EQ(st.absorbed, 1);
  EXPECT_EQ(faces_with(b.mesh, 3), 0);
  EXPECT_EQ(b.mesh.n_faces(), 9u);
  EXPECT_EQ(b.mesh.valence(b.v(1, 1)), 4u);
  EXPECT_EQ(b.mesh.valence(b.v(2, 2)), 4u);
  EXPECT_EQ(written_fans(b.mesh), before);
}

TEST(SliverRemoval, AMergeThatMakesAVertexATVertexCompletesTheFaceAcross) {
  // v = (1, 1) has a straight corner in the pentagon P above it but valence 4: below it a thin
  // triangle sits between two quads, so P has five geometric corners. Merging the triangle into a
  // quad beside it leaves v (and the triangle's other end on y = 0) at valence 3 with a straight
  // corner: two T-vertices, and P and the merged face are geometric quads.
  CageBuilder b;
  const qc::FaceHandle P = b.face({{0, 1}, {1, 1}, {2, 1}, {2, 2}, {0, 2}});
  b.face({{0, 0}, {0.8, 0}, {1, 1}, {0, 1}});
  b.face({{0.8, 0}, {1.2, 0}, {1, 1}});
  b.face({{1.2, 0}, {2, 0}, {2, 1}, {1, 1}});
  b.face({{0, -1}, {0.8, -1}, {0.8, 0}, {0, 0}});
  b.face({{0.8, -1}, {1.2, -1}, {1.2, 0}, {0.8, 0}});
  b.face({{1.2, -1}, {2, -1}, {2, 0}, {1.2, 0}});
  ASSERT_EQ(b.mesh.valence(b.v(1, 1)), 4u);
  const qc::SliverStats st = qc::absorb_triangles(b.mesh);
  EXPECT_EQ(st.absorbed, 1);
  EXPECT_EQ(faces_with(b.mesh, 3), 0);
  EXPECT_EQ(b.mesh.valence(b.v(1, 1)), 3u);
  int geometric_quads = 0;
  const qc::CageGeometry geo(b.mesh, nullptr);
  for (auto f : b.mesh.faces()) {
    const int g = qc::geometric_corner_count(b.mesh, geo, f, [&](qc::VertexHandle v) {
      return static_cast<int>(b.mesh.valence(v));
    });
    geometric_quads += g == 4 ? 1 : 0;
  }
  EXPECT_EQ(geometric_quads, 6);  // every face
  EXPECT_EQ(b.mesh.valence(P), 5u);
}

}  // namespace
