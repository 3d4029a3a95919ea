// Tests for remesh/post/t_vertices: T-vertex detection, edge-sequence extension and removal (§3.4.2),
// on hand-built planar cages lying on a planar SurfaceIndex mesh.
#include "remesh/post/t_vertices.h"
#include "core/surface_index.h"
#include "support/planar_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <vector>

namespace {

using qc::test::plane_square;
using qc::PolyMesh;
using qc::Vec3d;

/// Builds a PolyMesh from 2D points (z = 0) and faces given as point lists; points are shared by
/// exact coordinates.
class CageBuilder {
 public:
  int v(double x, double y) {
    auto key = std::make_pair(std::llround(x * 1e6), std::llround(y * 1e6));
    auto it = ids_.find(key);
    if (it != ids_.end()) return it->second;
    const int id = static_cast<int>(mesh.add_vertex(Vec3d(x, y, 0)).idx());
    ids_[key] = id;
    return id;
  }
  void face(const std::vector<std::pair<double, double>>& pts) {
    std::vector<qc::VertexHandle> vs;
    for (auto [x, y] : pts) vs.push_back(qc::VertexHandle(v(x, y)));
    ASSERT_TRUE(mesh.add_face(vs).is_valid());
  }
  PolyMesh mesh;

 private:
  std::map<std::pair<long long, long long>, int> ids_;
};

/// Adds an axis-aligned cell [x0,x1]x[y0,y1] whose sides contain the given extra points (T-vertices),
/// counter-clockwise.
void cell(CageBuilder& b, double x0, double y0, double x1, double y1, const std::vector<double>& right_ys = {},
          const std::vector<double>& left_ys = {}, const std::vector<double>& top_xs = {},
          const std::vector<double>& bottom_xs = {}) {
  std::vector<std::pair<double, double>> p;
  p.push_back({x0, y0});
  for (double x : bottom_xs) p.push_back({x, y0});
  p.push_back({x1, y0});
  for (double y : right_ys) p.push_back({x1, y});
  p.push_back({x1, y1});
  for (auto it = top_xs.rbegin(); it != top_xs.rend(); ++it) p.push_back({*it, y1});
  p.push_back({x0, y1});
  for (auto it = left_ys.rbegin(); it != left_ys.rend(); ++it) p.push_back({x0, *it});
  b.face(p);
}

int count_faces_with(const PolyMesh& m, int n) {
  int c = 0;
  for (auto f : m.faces()) c += static_cast<int>(m.valence(f)) == n ? 1 : 0;
  return c;
}

/// 2:1 transition: x in [0,2] coarse 1x1 cells, x in [2,4] cells of height 0.5. The vertices
/// (2, j+0.5) are T-vertices whose flat corner is in the coarse cell on their left.
PolyMesh transition_grid() {
  CageBuilder b;
  for (int j = 0; j < 4; ++j) {
    cell(b, 0, j, 1, j + 1);
    cell(b, 1, j, 2, j + 1, {j + 0.5});
  }
  for (int i = 2; i < 4; ++i)
    for (int j = 0; j < 8; ++j) cell(b, i, 0.5 * j, i + 1, 0.5 * (j + 1));
  return b.mesh;
}

TEST(TVertices, DetectsTransitionTVertices) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = transition_grid();
  qc::CageGeometry geo(cage, &index);
  const auto ts = qc::find_t_vertices(geo, {});
  ASSERT_EQ(ts.size(), 4u);
  for (const auto& t : ts) {
    const Vec3d p = cage.point(t.vertex);
    EXPECT_DOUBLE_EQ(p[0], 2.0);
    EXPECT_DOUBLE_EQ(p[1] - std::floor(p[1]), 0.5);
    // The stem points right, into the fine region.
    const Vec3d s = cage.point(cage.to_vertex_handle(t.stem));
    EXPECT_DOUBLE_EQ(s[0], 3.0);
    EXPECT_NEAR(std::abs(geo.corner_angle(t.flat) - M_PI), 0.0, 1e-12);
  }
  EXPECT_EQ(qc::tag_t_vertices(cage, &index, {}), 4);
}

TEST(TVertices, ExtensionRunsToTheBoundaryAndLeavesAllQuads) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = transition_grid();
  ASSERT_EQ(cage.n_faces(), 24u);
  ASSERT_EQ(count_faces_with(cage, 5), 4);
  const qc::TExtendStats st = qc::extend_t_vertex_sequences(cage, index, {});
  EXPECT_EQ(st.t_vertices_before, 4);
  EXPECT_EQ(st.t_vertices_after, 0);
  EXPECT_EQ(st.sequences_extended, 4);
  EXPECT_EQ(st.sequences_to_boundary, 4);
  EXPECT_EQ(st.faces_added, 8);
  EXPECT_EQ(cage.n_faces(), 32u);
  EXPECT_EQ(count_faces_with(cage, 4), 32);  // every face is a quad now
  EXPECT_EQ(cage.n_vertices(), 45u);         // a regular 5 x 9 vertex grid
  // The new vertices sit exactly on the extended lines y = j + 0.5.
  for (auto v : cage.vertices()) {
    const Vec3d p = cage.point(v);
    EXPECT_NEAR(p[2], 0.0, 1e-12);
    const double fy = 2 * p[1];
    EXPECT_NEAR(fy, std::round(fy), 1e-12);
  }
  for (auto v : cage.vertices()) {
    const int val = static_cast<int>(cage.valence(v));
    if (!cage.is_boundary(v)) {
      EXPECT_EQ(val, 4);
    }
  }
}

TEST(TVertices, OpposingTVertexSequencesMeet) {
  // Columns: fine [0,1], coarse [1,2], fine [2,3]; the coarse cells have T-vertices on both sides.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  for (int j = 0; j < 2; ++j) {
    cell(b, 1, j, 2, j + 1, {j + 0.5}, {j + 0.5});
  }
  for (int j = 0; j < 4; ++j) {
    cell(b, 0, 0.5 * j, 1, 0.5 * (j + 1));
    cell(b, 2, 0.5 * j, 3, 0.5 * (j + 1));
  }
  PolyMesh cage = b.mesh;
  ASSERT_EQ(cage.n_faces(), 10u);
  const qc::TExtendStats st = qc::extend_t_vertex_sequences(cage, index, {});
  EXPECT_EQ(st.t_vertices_before, 4);
  EXPECT_EQ(st.sequences_met, 2);
  EXPECT_EQ(st.faces_added, 2);
  EXPECT_EQ(st.t_vertices_after, 0);
  EXPECT_EQ(cage.n_faces(), 12u);
  EXPECT_EQ(count_faces_with(cage, 4), 12);
  EXPECT_EQ(cage.n_vertices(), 20u);  // no vertex added: the sequences were connected
}

TEST(TVertices, ExtensionStopsNearAParallelSequence) {
  // The T-vertex sits at 15% of its side: the extension would create a sliver next to the corner
  // line, so it must stop immediately (close_fraction = 0.25).
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  cell(b, 0, 0, 1, 1, {0.15});
  cell(b, 1, 0, 2, 0.15);
  cell(b, 1, 0.15, 2, 1);
  PolyMesh cage = b.mesh;
  const qc::TExtendStats st = qc::extend_t_vertex_sequences(cage, index, {});
  EXPECT_EQ(st.t_vertices_before, 1);
  EXPECT_EQ(st.faces_added, 0);
  EXPECT_EQ(st.t_vertices_after, 1);
  EXPECT_EQ(cage.n_faces(), 3u);
  // With a smaller closeness threshold it extends to the boundary.
  qc::TExtendOptions o;
  o.close_fraction = 0.1;
  const qc::TExtendStats st2 = qc::extend_t_vertex_sequences(cage, index, o);
  EXPECT_EQ(st2.faces_added, 1);
  EXPECT_EQ(st2.t_vertices_after, 0);
  EXPECT_EQ(cage.n_faces(), 4u);
}

/// One row of cells: the fine column x in [N, N+1] is split at y = 0.5, so (N, 0.5) is a T-vertex
/// whose sequence runs left through the coarse cells x in [1, N]; the cell x in [0, 1] is a
/// pentagon with five real corners (no quad sides), where the extension has to stop unended.
PolyMesh row_ending_at_an_irregular_face(int N) {
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {1, 1}, {0.5, 1.4}, {0, 1}});
  for (int i = 1; i < N - 1; ++i) cell(b, i, 0, i + 1, 1);
  cell(b, N - 1, 0, N, 1, {0.5});
  cell(b, N, 0, N + 1, 0.5);
  cell(b, N, 0.5, N + 1, 1);
  return b.mesh;
}

TEST(TVertices, UnendedExtensionsLongerThanTheLimitAreUndone) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  const int N = 6;  // the sequence would split the 5 coarse quads x in [1, 6]
  {
    // The paper's rule as written: extend regardless of how the sequence ends.
    PolyMesh cage = row_ending_at_an_irregular_face(N);
    qc::TExtendOptions o;
    o.max_unended_faces = -1;
    const qc::TExtendStats st = qc::extend_t_vertex_sequences(cage, index, o);
    EXPECT_EQ(st.faces_added, N - 1);
    EXPECT_EQ(st.sequences_undone, 0);
    EXPECT_EQ(st.t_vertices_after, 1);  // the T-vertex only moved to (1, 0.5)
    EXPECT_EQ(cage.n_faces(), static_cast<size_t>(N + 2 + N - 1));
  }
  {
    // Shorter than the limit: kept.
    PolyMesh cage = row_ending_at_an_irregular_face(N);
    qc::TExtendOptions o;
    o.max_unended_faces = N - 1;
    const qc::TExtendStats st = qc::extend_t_vertex_sequences(cage, index, o);
    EXPECT_EQ(st.faces_added, N - 1);
    EXPECT_EQ(st.sequences_undone, 0);
  }
  {
    // Longer than the limit: undone, and the cage is the one we started from.
    const PolyMesh before = row_ending_at_an_irregular_face(N);
    PolyMesh cage = before;
    qc::TExtendOptions o;
    o.max_unended_faces = N - 2;
    const qc::TExtendStats st = qc::extend_t_vertex_sequences(cage, index, o);
    EXPECT_EQ(st.faces_added, 0);
    EXPECT_EQ(st.sequences_undone, 1);
    EXPECT_EQ(st.faces_undone, N - 1);
    EXPECT_EQ(st.t_vertices_after, 1);
    ASSERT_EQ(cage.n_faces(), before.n_faces());
    ASSERT_EQ(cage.n_vertices(), before.n_vertices());
    EXPECT_EQ(count_faces_with(cage, 5), 2);  // the pentagon and the T-face
    // Same vertex positions (as a set: garbage collection may renumber).
    std::set<std::pair<long long, long long>> a, b;
    for (auto v : before.vertices())
      a.insert({std::llround(before.point(v)[0] * 1e6), std::llround(before.point(v)[1] * 1e6)});
    for (auto v : cage.vertices())
      b.insert({std::llround(cage.point(v)[0] * 1e6), std::llround(cage.point(v)[1] * 1e6)});
    EXPECT_EQ(a, b);
  }
  {
    // A sequence that reaches the boundary is kept however long it is.
    PolyMesh cage = transition_grid();
    qc::TExtendOptions o;
    o.max_unended_faces = 0;
    const qc::TExtendStats st = qc::extend_t_vertex_sequences(cage, index, o);
    EXPECT_EQ(st.sequences_to_boundary, 4);
    EXPECT_EQ(st.sequences_undone, 0);
    EXPECT_EQ(st.t_vertices_after, 0);
  }
}

TEST(TVertices, ExtensionNeverCrossesAFeatureEdge) {
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  PolyMesh cage = transition_grid();
  OpenMesh::EPropHandleT<bool> fe;
  cage.add_property(fe, qc::prop::kFeatureEdge);
  for (auto e : cage.edges()) {
    const Vec3d a = cage.point(cage.to_vertex_handle(cage.halfedge_handle(e, 0)));
    const Vec3d c = cage.point(cage.from_vertex_handle(cage.halfedge_handle(e, 0)));
    cage.property(fe, e) = a[0] == 1.0 && c[0] == 1.0;  // the vertical line x = 1 is a crease
  }
  const qc::TExtendStats st = qc::extend_t_vertex_sequences(cage, index, {});
  EXPECT_EQ(st.faces_added, 0);  // the first face to split has its opposite side on the crease
  EXPECT_EQ(st.t_vertices_after, 4);
  int crease = 0;
  for (auto e : cage.edges()) crease += cage.property(fe, e) ? 1 : 0;
  EXPECT_EQ(crease, 4);
}

TEST(TVertices, RemovesASingleEdgeSequenceBetweenTwoTVertices) {
  // Bottom cell [0,2]x[0,1] with (1,1) on its top side, two middle cells, top cell [0,2]x[2,3] with
  // (1,2) on its bottom side: the edge (1,1)-(1,2) is a sequence of one edge between two T-vertices.
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  CageBuilder b;
  cell(b, 0, 0, 2, 1, {}, {}, {1.0});
  cell(b, 0, 1, 1, 2);
  cell(b, 1, 1, 2, 2);
  cell(b, 0, 2, 2, 3, {}, {}, {}, {1.0});
  PolyMesh cage = b.mesh;
  qc::CageGeometry geo(cage, &index);
  const auto ts = qc::find_t_vertices(geo, {});
  ASSERT_EQ(ts.size(), 2u);
  const qc::EdgeSequence seq = qc::trace_sequence(geo, ts[0], {});
  EXPECT_EQ(seq.halfedges.size(), 1u);
  EXPECT_TRUE(seq.end_is_t);
  const qc::TRemoveStats st = qc::remove_short_sequences(cage, index, {});
  EXPECT_EQ(st.sequences_found, 1);
  EXPECT_EQ(st.removed_short, 1);
  EXPECT_EQ(st.faces_removed, 1);
  EXPECT_EQ(st.t_vertices_after, 0);
  EXPECT_EQ(cage.n_faces(), 3u);
  EXPECT_EQ(count_faces_with(cage, 4), 3);
  EXPECT_EQ(cage.n_vertices(), 8u);
}

TEST(TVertices, KeepsLongSequencesAndRemovesCrowdedOnes) {
  // Regular 4x4 grid of unit cells except that row y in [1,2] is split at y = 1.1 between x = 1 and
  // x = 3 (a sequence of 2 edges between two T-vertices, 0.1 away from the line y = 1).
  const qc::TriMesh M = plane_square();
  const qc::SurfaceIndex index(M);
  auto build = [](double ysplit) {
    CageBuilder b;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        if (j == 1 && (i == 1 || i == 2)) {
          cell(b, i, 1, i + 1, ysplit);
          cell(b, i, ysplit, i + 1, 2);
        } else if (j == 1 && i == 0) {
          cell(b, 0, 1, 1, 2, {ysplit});
        } else if (j == 1 && i == 3) {
          cell(b, 3, 1, 4, 2, {}, {ysplit});
        } else {
          cell(b, i, j, i + 1, j + 1);
        }
      }
    return b.mesh;
  };
  {
    PolyMesh cage = build(1.5);  // well spaced, 2 edges: kept
    qc::TRemoveOptions o;
    const qc::TRemoveStats st = qc::remove_short_sequences(cage, index, o);
    EXPECT_EQ(st.sequences_found, 1);
    EXPECT_EQ(st.removed_short + st.removed_close, 0);
    EXPECT_EQ(cage.n_faces(), 18u);
  }
  {
    PolyMesh cage = build(1.1);  // 0.1 from its neighbour line: removed as too close
    const qc::TRemoveStats st = qc::remove_short_sequences(cage, index, {});
    EXPECT_EQ(st.sequences_found, 1);
    EXPECT_EQ(st.removed_close, 1);
    EXPECT_EQ(st.faces_removed, 2);
    EXPECT_EQ(st.t_vertices_after, 0);
    EXPECT_EQ(cage.n_faces(), 16u);
    EXPECT_EQ(count_faces_with(cage, 4), 16);
  }
}

}  // namespace
