// T-chains before the all-quad split (remesh/post/t_chains.h) on hand-built planar cages: a
// T-vertex's sequence continued across sheared (convex, not quasi-perpendicular) quads into a
// triangle, two T-vertices facing each other joined, chains that end elsewhere or run too long
// undone with the cage as it was, and the split of the result with fewer irregular vertices.
#include "remesh/post/t_chains.h"

#include "core/surface_index.h"
#include "remesh/post/pure_quad.h"
#include "remesh/post/t_vertices.h"
#include "support/planar_fixtures.h"

#include <gtest/gtest.h>

#include <set>
#include <utility>
#include <vector>

namespace qc {
namespace {

using test::CageBuilder;
using test::count_faces_with;
using test::interior_valence_other_than_4;
using test::plane_square;

/// Shear of the strip's points: corners of 48° and 132°, convex but not quasi-perpendicular.
constexpr double kShear = 0.9;
std::pair<double, double> sheared(double x, double y) { return {x + kShear * y, y}; }

void sheared_face(CageBuilder& b, const std::vector<std::pair<double, double>>& pts) {
  std::vector<std::pair<double, double>> s;
  for (auto [x, y] : pts) s.push_back(sheared(x, y));
  b.face(s);
}

enum class LeftEnd { Triangle, Pentagon };

/// A sheared strip y in [0, 1]: coarse cells x in [i, i+1] for i = 1 … n-1, the last with the
/// T-vertex (n, 0.5) on its right side, a fine column x in [n, n+1] split at y = 0.5, and on the
/// left a triangle (1,0) (1,1) (0,0.5) or a pentagon with five real corners.
PolyMesh sheared_row(int n, LeftEnd end) {
  CageBuilder b;
  if (end == LeftEnd::Triangle) sheared_face(b, {{1, 0}, {1, 1}, {0, 0.5}});
  else sheared_face(b, {{0, 0}, {1, 0}, {1, 1}, {0.5, 1.4}, {0, 1}});
  for (int i = 1; i < n - 1; ++i) sheared_face(b, {{i, 0}, {i + 1, 0}, {i + 1, 1}, {i, 1}});
  sheared_face(b, {{n - 1, 0}, {n, 0}, {n, 0.5}, {n, 1}, {n - 1, 1}});
  sheared_face(b, {{n, 0}, {n + 1, 0}, {n + 1, 0.5}, {n, 0.5}});
  sheared_face(b, {{n, 0.5}, {n + 1, 0.5}, {n + 1, 1}, {n, 1}});
  return b.mesh;
}

std::set<std::pair<long long, long long>> point_set(const PolyMesh& m) {
  std::set<std::pair<long long, long long>> s;
  for (auto v : m.vertices()) s.insert({std::llround(m.point(v)[0] * 1e6), std::llround(m.point(v)[1] * 1e6)});
  return s;
}

/// Interior vertices of valence other than 4 after the all-quad split of a copy of m.
int irregular_after_split(const PolyMesh& m) {
  PolyMesh copy = m;
  split_to_quads(copy, nullptr);
  return interior_valence_other_than_4(copy);
}

TEST(TChains, AChainCrossesShearedQuadsIntoATriangle) {
  const TriMesh M = plane_square();
  const SurfaceIndex index(M);
  const int n = 6;
  PolyMesh cage = sheared_row(n, LeftEnd::Triangle);
  const int faces = static_cast<int>(cage.n_faces());
  const int irregular = irregular_after_split(cage);
  {
    // The paper's extension stays in quasi-perpendicular quads: the T-face already is not one.
    PolyMesh copy = cage;
    EXPECT_EQ(extend_t_vertex_sequences(copy, index, {}).faces_added, 0);
  }
  TChainOptions o;
  o.min_faces = n;
  o.max_added_fraction = 1;  // a cage of eight faces
  const TChainStats st = resolve_t_chains(cage, index, o);
  EXPECT_EQ(st.t_vertices_before, 1);
  EXPECT_EQ(st.chains, 1);
  EXPECT_EQ(st.to_triangle, 1);
  EXPECT_EQ(st.faces_added, n - 1);  // the T-face and the n - 2 quads before the triangle
  EXPECT_EQ(static_cast<int>(cage.n_faces()), faces + n - 1);
  EXPECT_EQ(count_faces_with(cage, 4), faces + n - 1);  // the triangle has the chain's end as a fourth corner
  // The new vertices lie on the line y = 0.5, one per side crossed.
  int on_line = 0;
  for (auto v : cage.vertices()) on_line += std::abs(cage.point(v)[1] - 0.5) < 1e-9 ? 1 : 0;
  EXPECT_EQ(on_line, n + 2);  // (0, .5), (1..n-1, .5) new, the T-vertex (n, .5), the fine column's (n+1, .5)
  // In the split: the T-face's valence-5 centre, the T-vertex and the triangle's valence-3
  // centre become one valence-3 vertex, the chain's end on the triangle.
  EXPECT_EQ(irregular, 3);
  EXPECT_EQ(irregular_after_split(cage), 1);
}

TEST(TChains, TwoTVerticesFacingEachOtherAreJoined) {
  // Sheared columns: fine [0,1], coarse [1,2] with T-vertices on both sides, fine [2,3].
  const TriMesh M = plane_square();
  const SurfaceIndex index(M);
  CageBuilder b;
  for (int j = 0; j < 2; ++j)
    sheared_face(b, {{1, j}, {2, j}, {2, j + 0.5}, {2, j + 1}, {1, j + 1}, {1, j + 0.5}});
  for (int j = 0; j < 4; ++j) {
    sheared_face(b, {{0, 0.5 * j}, {1, 0.5 * j}, {1, 0.5 * (j + 1)}, {0, 0.5 * (j + 1)}});
    sheared_face(b, {{2, 0.5 * j}, {3, 0.5 * j}, {3, 0.5 * (j + 1)}, {2, 0.5 * (j + 1)}});
  }
  PolyMesh cage = b.mesh;
  const std::size_t vertices = cage.n_vertices();
  TChainOptions o;
  o.max_added_fraction = 1;  // a cage of ten faces
  const TChainStats st = resolve_t_chains(cage, index, o);
  EXPECT_EQ(st.t_vertices_before, 4);
  EXPECT_EQ(st.chains, 2);
  EXPECT_EQ(st.met, 2);
  EXPECT_EQ(st.faces_added, 2);
  EXPECT_EQ(st.t_vertices_after, 0);
  EXPECT_EQ(cage.n_faces(), 12u);
  EXPECT_EQ(count_faces_with(cage, 4), 12);
  EXPECT_EQ(cage.n_vertices(), vertices);  // joined by an edge each, no vertex added
  EXPECT_EQ(interior_valence_other_than_4(cage), 0);
}

TEST(TChains, ChainsThatEndElsewhereOrRunTooLongAreUndone) {
  const TriMesh M = plane_square();
  const SurfaceIndex index(M);
  const int n = 6;
  {
    // The sequence ends at a pentagon, which the chain would make a hexagon: undone.
    const PolyMesh before = sheared_row(n, LeftEnd::Pentagon);
    PolyMesh cage = before;
    TChainOptions o;
    o.min_faces = n;
    o.max_added_fraction = 1;
    const TChainStats st = resolve_t_chains(cage, index, o);
    EXPECT_EQ(st.chains, 0);
    EXPECT_EQ(st.faces_added, 0);
    EXPECT_EQ(cage.n_faces(), before.n_faces());
    EXPECT_EQ(point_set(cage), point_set(before));
  }
  {
    // Into the triangle, but longer than the per-chain limit: undone.
    const PolyMesh before = sheared_row(n, LeftEnd::Triangle);
    PolyMesh cage = before;
    TChainOptions o;
    o.max_faces_per_sqrt_faces = 0;
    o.min_faces = n - 2;
    o.max_added_fraction = 1;
    const TChainStats st = resolve_t_chains(cage, index, o);
    EXPECT_EQ(st.max_faces, n - 2);
    EXPECT_EQ(st.chains, 0);
    EXPECT_EQ(cage.n_faces(), before.n_faces());
    EXPECT_EQ(count_faces_with(cage, 5), 1);
    EXPECT_EQ(count_faces_with(cage, 3), 1);
    EXPECT_EQ(point_set(cage), point_set(before));
  }
  {
    // Within the limit but beyond the budget of added faces: left as well.
    PolyMesh cage = sheared_row(n, LeftEnd::Triangle);
    TChainOptions o;
    o.min_faces = n;
    o.max_added_fraction = 0.5 * (n - 1) / static_cast<double>(cage.n_faces());
    EXPECT_EQ(resolve_t_chains(cage, index, o).chains, 0);
  }
}

}  // namespace
}  // namespace qc
