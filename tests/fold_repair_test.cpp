// Tests for repair_folds (remesh/post/fold_repair.h) on small planar cages over the plane z = 0.
#include "remesh/post/fold_repair.h"
#include "support/planar_fixtures.h"

#include "core/errors.h"
#include "core/geometry.h"

#include <gtest/gtest.h>

namespace {

using qc::PolyMesh;
using qc::SurfaceIndex;
using qc::Vec3d;
using qc::test::CageBuilder;

int flipped(const PolyMesh& m, const SurfaceIndex& M) {
  int n = 0;
  for (auto f : m.faces()) n += qc::flipped_against(M, qc::face_polygon(m, f)) == 1 ? 1 : 0;
  return n;
}

/// A 2 × 2 grid of unit quads; the centre vertex (1, 1) is returned in `centre`.
CageBuilder grid2(qc::VertexHandle* centre) {
  CageBuilder b;
  b.face({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  b.face({{1, 0}, {2, 0}, {2, 1}, {1, 1}});
  b.face({{1, 1}, {2, 1}, {2, 2}, {1, 2}});
  b.face({{0, 1}, {1, 1}, {1, 2}, {0, 2}});
  *centre = b.v(1, 1);
  return b;
}

/// Triangle A B D = (0, 0), (2, 0), (0, 2) and triangle B C D with C = (0.5, 0.5): the split of the
/// non-convex quad A B C D (reflex at C) along B D, so B C D winds clockwise.
CageBuilder folded_triangle() {
  CageBuilder b;
  b.face({{0, 0}, {2, 0}, {0, 2}});  // A B D
  const auto B = b.v(2, 0), D = b.v(0, 2);
  const auto C = b.mesh.add_vertex(Vec3d(0.5, 0.5, 0));
  b.mesh.add_face(B, C, D);
  return b;
}

TEST(FoldRepair, AFoldedTriangleMergesWithItsNeighbourIntoAQuad) {
  // The non-convex quad A B C D (reflex at C) split along B D: triangle B C D winds clockwise, so
  // it is flipped against the plane, while A B C D is not.
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  CageBuilder b = folded_triangle();
  ASSERT_EQ(flipped(b.mesh, M), 1);
  const qc::FoldRepairStats st = qc::repair_folds(b.mesh, M);
  EXPECT_EQ(st.flipped_before, 1);
  EXPECT_EQ(st.merged, 1);
  EXPECT_EQ(st.moved, 0);
  EXPECT_EQ(st.flipped_after, 0);
  ASSERT_EQ(b.mesh.n_faces(), 1u);
  EXPECT_EQ(b.mesh.valence(*b.mesh.faces().begin()), 4u);
  EXPECT_EQ(flipped(b.mesh, M), 0);
  EXPECT_EQ(b.mesh.n_vertices(), 4u);
}

TEST(FoldRepair, AFoldedTriangleBehindACreaseMergesAcrossItWhenNothingElseUnflipsIt) {
  // The folded triangle B C D of the first test with B D tagged as a crease: no plain merge, its
  // corner C slides along the boundary without unfolding it, collapses are off; the crease edge
  // goes and A B C D is one quad.
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  CageBuilder b = folded_triangle();
  const auto B = b.v(2, 0), D = b.v(0, 2);
  qc::test::tag_one_feature(b.mesh, B, D);
  ASSERT_EQ(flipped(b.mesh, M), 1);
  qc::FoldRepairOptions o;
  o.collapse = o.diagonal_collapse = false;
  const qc::FoldRepairStats st = qc::repair_folds(b.mesh, M, o);
  EXPECT_EQ(st.merged, 0);
  EXPECT_EQ(st.merged_across_creases, 1);
  EXPECT_EQ(st.flipped_after, 0);
  ASSERT_EQ(b.mesh.n_faces(), 1u);
  EXPECT_EQ(b.mesh.valence(*b.mesh.faces().begin()), 4u);
}

TEST(FoldRepair, AVertexDraggedAcrossAnEdgeMovesBackToItsNeighbours) {
  // The centre of a 2 × 2 grid pulled to x = 3.5, beyond the right side: both right quads wind
  // clockwise (their signed area is 3 - x). With merges limited to quads none applies, so the
  // centre goes back to the projected mean of its four neighbours, (1, 1).
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  qc::VertexHandle c;
  CageBuilder b = grid2(&c);
  b.mesh.set_point(c, Vec3d(3.5, 1.0, 0));
  ASSERT_EQ(flipped(b.mesh, M), 2);
  qc::FoldRepairOptions o;
  o.max_merged_vertices = 4;
  const qc::FoldRepairStats st = qc::repair_folds(b.mesh, M, o);
  EXPECT_EQ(st.flipped_before, 2);
  EXPECT_EQ(st.merged, 0);
  EXPECT_EQ(st.moved, 1);
  EXPECT_EQ(st.flipped_after, 0);
  EXPECT_EQ(b.mesh.n_faces(), 4u);
  EXPECT_NEAR(b.mesh.point(c)[0], 1.0, 1e-12);
  EXPECT_NEAR(b.mesh.point(c)[1], 1.0, 1e-12);
}

/// A 2 x 2 grid whose centre c lies on the feature curve y = 1 (tagged edges from x = 0 to x_end,
/// vertex kind `kind` at c, 1 at the others), pulled along it to x = 3.5 beyond the right side:
/// the two right quads are flipped.
CageBuilder grid2_with_curve(qc::VertexHandle* c, int x_end, int kind) {
  CageBuilder b = grid2(c);
  OpenMesh::EPropHandleT<bool> fe;
  OpenMesh::VPropHandleT<int> fv;
  b.mesh.add_property(fe, qc::prop::kFeatureEdge);
  b.mesh.add_property(fv, qc::prop::kFeatureVertex);
  for (auto e : b.mesh.edges()) b.mesh.property(fe, e) = false;
  for (auto v : b.mesh.vertices()) b.mesh.property(fv, v) = 0;
  for (int x = 0; x < x_end; ++x)
    b.mesh.property(fe, b.mesh.edge_handle(b.mesh.find_halfedge(b.v(x, 1), b.v(x + 1, 1)))) = true;
  for (int x = 0; x <= x_end; ++x) b.mesh.property(fv, b.v(x, 1)) = 1;
  b.mesh.property(fv, *c) = kind;
  b.mesh.set_point(*c, Vec3d(3.5, 1.0, 0));
  return b;
}

/// repair_folds with moves only (no merge of quads, no collapse), as on an all-quad mesh.
qc::FoldRepairStats repair_by_moves(PolyMesh& m, const SurfaceIndex& M) {
  qc::FoldRepairOptions o;
  o.max_merged_vertices = 4;
  o.collapse = o.diagonal_collapse = false;
  return qc::repair_folds(m, M, o);
}

TEST(FoldRepair, ARingTurnedOverWithItsFaceIsRelaxedBackTogether) {
  // A 4 × 4 grid of unit quads whose interior columns x = 1 and x = 3 swapped places: the four
  // middle quads are mirrored (flipped) and the quads beside them fold over; no single vertex's
  // move to its neighbours' mean undoes that, the Jacobi relaxation of the ring does.
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  CageBuilder b;
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y) b.face({{x, y}, {x + 1.0, y}, {x + 1.0, y + 1.0}, {x, y + 1.0}});
  for (int y = 1; y <= 3; ++y) {
    b.mesh.set_point(b.v(1, y), Vec3d(3, y, 0));
    b.mesh.set_point(b.v(3, y), Vec3d(1, y, 0));
  }
  ASSERT_GT(flipped(b.mesh, M), 0);
  const qc::FoldRepairStats st = repair_by_moves(b.mesh, M);
  std::printf("flipped %d -> %d: moved %d, untangled %d\n", st.flipped_before, st.flipped_after, st.moved, st.untangled);
  EXPECT_GT(st.untangled, 0);
  EXPECT_EQ(st.flipped_after, 0);
  EXPECT_EQ(flipped(b.mesh, M), 0);
  EXPECT_EQ(b.mesh.n_faces(), 16u);
}

TEST(FoldRepair, AFlippedFaceOnAFeatureCurveSlidesItsCurveVertexAlongTheCurve) {
  // The centre may not leave the curve: it slides along it, half way toward a curve neighbour.
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  qc::VertexHandle c;
  CageBuilder b = grid2_with_curve(&c, /*x_end=*/2, /*kind=*/1);
  ASSERT_EQ(flipped(b.mesh, M), 2);
  const qc::FoldRepairStats st = repair_by_moves(b.mesh, M);
  EXPECT_EQ(st.moved, 1);
  EXPECT_EQ(st.flipped_after, 0);
  EXPECT_EQ(flipped(b.mesh, M), 0);
  EXPECT_EQ(b.mesh.n_faces(), 4u);
  EXPECT_NEAR(b.mesh.point(c)[1], 1.0, 1e-12);  // still on the curve
  // Half way from x = 3.5 toward (2, 1) or (0, 1).
  const double x = b.mesh.point(c)[0];
  EXPECT_TRUE(std::abs(x - 2.75) < 1e-12 || std::abs(x - 1.75) < 1e-12) << x;
}

TEST(FoldRepair, TheEndOfACreaseSlidesAlongItsOneEdgeWhenNothingElseUnflipsTheFace) {
  // The crease ends at the centre (one tagged edge, to (0, 1); a corner): it slides half way
  // along that edge, to x = 1.75.
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  qc::VertexHandle c;
  CageBuilder b = grid2_with_curve(&c, /*x_end=*/1, /*kind=*/2);
  ASSERT_EQ(flipped(b.mesh, M), 2);
  const qc::FoldRepairStats st = repair_by_moves(b.mesh, M);
  EXPECT_GE(st.moved, 1);
  EXPECT_EQ(st.flipped_after, 0);
  EXPECT_NEAR(b.mesh.point(c)[0], 1.75, 1e-12);
  EXPECT_NEAR(b.mesh.point(c)[1], 1.0, 1e-12);
}

TEST(FoldRepair, AThinFaceCollapsesAcrossItsShortEdgesAndOthersStay) {
  // Three columns of unit quads with a row of 1 x 0.05 strips between them: only the middle
  // strip is handed over; it collapses across its two short edges (its neighbours in the row
  // become triangles) and goes, a square listed with it is not thin and stays.
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  CageBuilder b;
  std::vector<qc::FaceHandle> strip, squares;
  for (int x = 0; x < 3; ++x) {
    squares.push_back(b.face({{x, 0}, {x + 1, 0}, {x + 1, 1}, {x, 1}}));
    strip.push_back(b.face({{x, 1}, {x + 1, 1}, {x + 1, 1.05}, {x, 1.05}}));
    b.face({{x, 1.05}, {x + 1, 1.05}, {x + 1, 2.05}, {x, 2.05}});
  }
  const int collapsed = qc::collapse_thin_faces(b.mesh, M, {strip[1], squares[1]}, 0.1);
  EXPECT_EQ(collapsed, 2);
  EXPECT_EQ(b.mesh.n_faces(), 8u);
  EXPECT_EQ(flipped(b.mesh, M), 0);
  int triangles = 0;
  for (auto f : b.mesh.faces()) triangles += b.mesh.valence(f) == 3 ? 1 : 0;
  EXPECT_EQ(triangles, 2);
  EXPECT_TRUE(qc::flipped_faces(b.mesh, M).empty());
  EXPECT_THROW(qc::collapse_thin_faces(b.mesh, M, {}, -1.0), qc::UsageError);
}

/// Six triangles around a free centre v = (1.5, 1.5) whose link is an L (boundary vertices
/// u0..u5, the reflex corner u3 = (0.5, 0.5)).
PolyMesh l_shaped_fan() {
  PolyMesh m;
  const std::vector<Vec3d> link = {{0, 0, 0}, {2, 0, 0}, {2, 0.5, 0}, {0.5, 0.5, 0}, {0.5, 2, 0}, {0, 2, 0}};
  std::vector<qc::VertexHandle> u;
  for (const Vec3d& p : link) u.push_back(m.add_vertex(p));
  const qc::VertexHandle v = m.add_vertex(Vec3d(1.5, 1.5, 0));
  for (std::size_t i = 0; i < u.size(); ++i) EXPECT_TRUE(m.add_face(v, u[i], u[(i + 1) % u.size()]).is_valid());
  return m;
}

TEST(FoldRepair, AFanCentreOutsideItsLShapedLinkCollapsesIntoTheReflexCorner) {
  // v at (1.5, 1.5) flips the two triangles at u3; the mean of its neighbours, (0.83, 0.83), lies
  // in the L's notch too (two flipped again), so no move is kept and merges are off: only the
  // collapse of v into u3, a corner of the L's kernel, leaves the four triangles u3 u_i u_i+1
  // all unflipped.
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  PolyMesh m = l_shaped_fan();
  ASSERT_EQ(flipped(m, M), 2);
  qc::FoldRepairOptions o;
  o.max_merged_vertices = 3;
  const qc::FoldRepairStats st = qc::repair_folds(m, M, o);
  EXPECT_EQ(st.flipped_before, 2);
  EXPECT_EQ(st.merged, 0);
  EXPECT_EQ(st.moved, 0);
  EXPECT_EQ(st.collapsed, 1);
  EXPECT_EQ(st.flipped_after, 0);
  EXPECT_EQ(m.n_vertices(), 6u);
  EXPECT_EQ(m.n_faces(), 4u);
  EXPECT_EQ(flipped(m, M), 0);
  for (auto f : m.faces()) EXPECT_EQ(m.valence(f), 3u);
  // Without the collapse the two faces stay flipped.
  PolyMesh m2 = l_shaped_fan();
  o.collapse = o.diagonal_collapse = false;
  EXPECT_EQ(qc::repair_folds(m2, M, o).flipped_after, 2);
}

TEST(FoldRepair, ACageWithoutFoldsIsLeftAloneAndBadOptionsThrow) {
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  qc::VertexHandle c;
  CageBuilder b = grid2(&c);
  b.mesh.set_point(c, Vec3d(1.3, 0.8, 0));  // off-centre but not folded
  const qc::FoldRepairStats st = qc::repair_folds(b.mesh, M);
  EXPECT_EQ(st.flipped_before, 0);
  EXPECT_EQ(st.merged + st.moved, 0);
  EXPECT_EQ(b.mesh.n_faces(), 4u);
  EXPECT_EQ(b.mesh.point(c), Vec3d(1.3, 0.8, 0));
  qc::FoldRepairOptions bad;
  bad.max_merged_vertices = 2;
  EXPECT_THROW(qc::repair_folds(b.mesh, M, bad), qc::UsageError);
  bad = {};
  bad.max_passes = -1;
  EXPECT_THROW(qc::repair_folds(b.mesh, M, bad), qc::UsageError);
  bad = {};
  bad.threads = -1;
  EXPECT_THROW(qc::repair_folds(b.mesh, M, bad), qc::UsageError);
}

TEST(FoldRepair, FlippedAgainstMatchesTheWindingOnAPlane) {
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  EXPECT_EQ(qc::flipped_against(M, {Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(0, 1, 0)}), 0);
  EXPECT_EQ(qc::flipped_against(M, {Vec3d(0, 0, 0), Vec3d(0, 1, 0), Vec3d(1, 0, 0)}), 1);
  EXPECT_EQ(qc::flipped_against(M, {Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(2, 0, 0)}), -1);  // no area
  EXPECT_EQ(qc::flipped_against(M, {Vec3d(0, 0, 0), Vec3d(1, 0, 0)}), -1);
}

TEST(FoldRepair, UndoFlippingMovesPutsBackOnlyTheVerticesOfNewlyFlippedFaces) {
  // A 2 × 2 grid whose centre moved slightly and whose corner (2, 2) was dragged across the centre,
  // flipping the upper right quad: both its moved vertices go back.
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  qc::VertexHandle c;
  CageBuilder b = grid2(&c);
  std::vector<Vec3d> before = qc::vertex_positions(b.mesh);
  const qc::VertexHandle corner = b.v(2, 2);
  b.mesh.set_point(c, Vec3d(1.1, 0.9, 0));
  b.mesh.set_point(corner, Vec3d(0.5, 0.5, 0));
  ASSERT_GE(flipped(b.mesh, M), 1);
  EXPECT_EQ(qc::undo_flipping_moves(b.mesh, M, before), 2);
  EXPECT_EQ(flipped(b.mesh, M), 0);
  EXPECT_EQ(b.mesh.point(corner), Vec3d(2, 2, 0));
  EXPECT_EQ(b.mesh.point(c), Vec3d(1, 1, 0));
  // Nothing flipped: nothing moves back; a face flipped before stays as it is.
  b.mesh.set_point(c, Vec3d(1.1, 0.9, 0));
  before[c.idx()] = Vec3d(1.1, 0.9, 0);
  EXPECT_EQ(qc::undo_flipping_moves(b.mesh, M, before), 0);
  EXPECT_EQ(b.mesh.point(c), Vec3d(1.1, 0.9, 0));
  b.mesh.set_point(corner, Vec3d(0.5, 0.5, 0));
  before[corner.idx()] = Vec3d(0.5, 0.5, 0);
  EXPECT_EQ(qc::undo_flipping_moves(b.mesh, M, before), 0);
  EXPECT_THROW(qc::undo_flipping_moves(b.mesh, M, std::vector<Vec3d>(2)), std::invalid_argument);
}

TEST(FoldRepair, UndoSaggingMovesPutsBackTheVerticesOfFacesThatNowSagFar) {
  // The 2 × 2 grid on the plane with its centre lifted off it: a lift of 1 makes its four quads
  // sag 0.75 at a quarter of their edges from the centre, beyond the limit of 0.3: it goes back.
  const qc::TriMesh plane = qc::test::plane_square();
  const SurfaceIndex M(plane);
  qc::VertexHandle c;
  CageBuilder b = grid2(&c);
  std::vector<Vec3d> before = qc::vertex_positions(b.mesh);
  b.mesh.set_point(c, Vec3d(1, 1, 1.0));
  EXPECT_EQ(qc::undo_sagging_moves(b.mesh, M, before, 0.3, 1.25), 1);
  EXPECT_EQ(b.mesh.point(c), Vec3d(1, 1, 0));
  // A lift of 0.2 (sag 0.15) stays.
  b.mesh.set_point(c, Vec3d(1, 1, 0.2));
  EXPECT_EQ(qc::undo_sagging_moves(b.mesh, M, before, 0.3, 1.25), 0);
  EXPECT_EQ(b.mesh.point(c), Vec3d(1, 1, 0.2));
  // Sagging 0.45 before and 0.4875 now: beyond the limit but within 1.25 × what it was, it stays;
  // within 1.05 × it does not.
  before[c.idx()] = Vec3d(1, 1, 0.6);
  b.mesh.set_point(c, Vec3d(1, 1, 0.65));
  EXPECT_EQ(qc::undo_sagging_moves(b.mesh, M, before, 0.3, 1.25), 0);
  EXPECT_EQ(qc::undo_sagging_moves(b.mesh, M, before, 0.3, 1.05), 1);
  EXPECT_EQ(b.mesh.point(c), Vec3d(1, 1, 0.6));
  EXPECT_THROW(qc::undo_sagging_moves(b.mesh, M, std::vector<Vec3d>(2), 0.3, 1.25), std::invalid_argument);
}

}  // namespace
