// The limit matrix (fit/limit_matrix.h): A * cage equals the limit of the cage's refined level
// (subdiv/limit.h) on cages with creases, semi-sharp creases, boundaries and T-vertices; rows sum
// to one; T-vertex rows are the empty ones; the compression runs a few refinements per level.
#include "core/errors.h"
#include "fit/limit_matrix.h"
#include "subdiv/limit.h"
#include "testing/cage_builders.h"
#include "support/fixtures.h"

#include <gtest/gtest.h>

using namespace qc;

namespace {

/// Largest |A x - limit(x)| over the defined rows, for cage positions x (a random-ish warp of the
/// cage, so that the check does not only hold at the positions the matrix was built from).
double max_error(const RawMesh& cage, int levels) {
  const LimitMatrix M = build_limit_matrix(cage, {levels, 10});
  RawMesh warped = cage;
  for (size_t i = 0; i < warped.points.size(); ++i)
    warped.points[i] += Vec3d(0.01 * std::sin(3.0 * i), 0.02 * std::cos(5.0 * i), 0.015 * std::sin(7.0 * i));
  // The same topology refined from the warped positions.
  SubdivLevel cur = M.refined.levels[0];
  cur.points = warped.points;
  for (int l = 0; l < levels; ++l) cur = refine_level(cur, M.refined.scheme);
  const std::vector<Vec3d> ref = evaluate_limit(cur, M.refined.scheme).positions;
  const std::vector<Vec3d> got = apply_limit_matrix(M.A, warped.points);
  double err = 0;
  for (size_t i = 0; i < ref.size(); ++i)
    if (M.row_defined[i]) err = std::max(err, (got[i] - ref[i]).norm());
  return err;
}

TEST(LimitMatrix, CubeMatchesTheLimitAtEveryLevel) {
  const RawMesh cube = test::quad_cube();
  for (int levels = 0; levels <= 3; ++levels) EXPECT_LT(max_error(cube, levels), 1e-12) << levels;
  const LimitMatrix M = build_limit_matrix(cube, {2, 10});
  EXPECT_EQ(M.A.rows(), 98);  // level 2 of the cube: 8 + 6*4 ... = 98 vertices
  EXPECT_EQ(M.A.cols(), 8);
  for (int i = 0; i < M.A.rows(); ++i) EXPECT_NEAR(M.A.row(i).sum(), 1.0, 1e-12);
}

TEST(LimitMatrix, CreasesCornersAndSemiSharpEdges) {
  RawMesh cube = test::quad_cube();
  cube.tags.creases = {{0, 1, 10.0}, {1, 3, 10.0}, {3, 2, 10.0}, {2, 0, 10.0}, {4, 5, 1.5}};
  cube.tags.corners = {{7, 10.0}};
  EXPECT_LT(max_error(cube, 2), 1e-12);
  const RawMesh grid = test::quad_grid(4);  // open: boundary (edge-only) rules
  EXPECT_LT(max_error(grid, 2), 1e-12);
}

TEST(LimitMatrix, TVerticesRowsEmptyOthersExact) {
  TGridSpec spec;
  spec.splits = {{2, 1, 2}, {4, 2, 3}};
  const RawMesh cage = make_t_grid(spec);
  EXPECT_LT(max_error(cage, 2), 1e-12);
  const LimitMatrix M = build_limit_matrix(cage, {2, 10});
  const SubdivLevel& L = M.last_level();
  int empty = 0;
  for (int i = 0; i < M.A.rows(); ++i) {
    EXPECT_EQ(M.row_defined[i], L.t_vertex[i] ? 0 : 1);
    if (!M.row_defined[i]) {
      EXPECT_EQ(M.A.row(i).nonZeros(), 0);
      ++empty;
    } else {
      EXPECT_NEAR(M.A.row(i).sum(), 1.0, 1e-12);
    }
  }
  EXPECT_GT(empty, 0);
  // R_1: the level-1 points (not at the limit) of any positions with this topology.
  ASSERT_EQ(M.first_step.rows(), M.refined.levels[1].num_vertices());
  SubdivLevel warped = M.refined.levels[0];
  for (size_t i = 0; i < warped.points.size(); ++i) warped.points[i] += Vec3d(0.02 * std::sin(3.0 * i), 0.01 * std::cos(2.0 * i), 0.03);
  const std::vector<Vec3d> l1 = refine_level(warped, M.refined.scheme).points, got = apply_limit_matrix(M.first_step, warped.points);
  for (size_t i = 0; i < l1.size(); ++i) EXPECT_LT((l1[i] - got[i]).norm(), 1e-12) << i;
  // Column compression: a handful of refinements per level, not one per cage vertex.
  EXPECT_LE(M.probes, 2 * ((M.colours + 2) / 3));
  EXPECT_LT(M.probes, static_cast<int>(cage.points.size()));
}

TEST(LimitMatrix, RejectsLevelsOutOfRange) {
  EXPECT_THROW(build_limit_matrix(test::quad_cube(), {7, 10}), UsageError);
  EXPECT_THROW(build_limit_matrix(test::quad_cube(), {-1, 10}), UsageError);
}

}  // namespace
