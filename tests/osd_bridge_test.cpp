// OpenSubdiv bridge: options reach OpenSubdiv (boundary, crease method), errors become InputError,
// the hierarchy mapping compares the right vertices, and the `osd-check` command's exit codes.
#include "core/errors.h"
#include "core/io.h"
#include "testing/cage_builders.h"
#include "subdiv/osd_bridge.h"
#include "support/test_support.h"
#include "support/fixtures.h"

#include <gtest/gtest.h>

using namespace qc;

namespace {

using qc::test::quad_cube;

}  // namespace

TEST(OsdBridge, RefinesWithVertexChildrenFirst) {
  SchemeOptions s;
  OsdRefinement r = osd_refine(quad_cube(), s, 2, OsdLimit::Evaluate);
  ASSERT_EQ(r.points.size(), 3u);
  EXPECT_EQ(r.points[1].size(), 26u);
  EXPECT_EQ(r.points[2].size(), 98u);
  EXPECT_EQ(r.faces.size(), 96u);
  EXPECT_EQ(r.limit_positions.size(), 98u);
  // Our refinement uses the same vertex order on a manifold quad mesh.
  SubdivOptions o;
  o.levels = 2;
  SubdivResult ours = refine(quad_cube(), o);
  for (size_t v = 0; v < 98; ++v) EXPECT_LT((ours.levels[2].points[v] - r.points[2][v]).norm(), 1e-14);
}

TEST(OsdBridge, BoundaryOptionIsPassedExplicitly) {
  RawMesh g = make_t_grid(TGridSpec{});
  SchemeOptions corner, edge;
  corner.boundary = BoundaryInterpolation::EdgeAndCorner;
  edge.boundary = BoundaryInterpolation::EdgeOnly;
  auto a = osd_refine(g, corner, 1, OsdLimit::Skip);
  auto b = osd_refine(g, edge, 1, OsdLimit::Skip);
  EXPECT_LT((a.points[1][0] - g.points[0]).norm(), 1e-15);  // sharpened corner stays
  EXPECT_GT((b.points[1][0] - g.points[0]).norm(), 1e-3);   // edge-only rounds it
}

TEST(OsdBridge, CreaseMethodIsPassed) {
  RawMesh g = make_t_grid(TGridSpec{});
  for (int i = 0; i < 6; ++i) g.tags.creases.push_back({7 * 2 + i, 7 * 2 + i + 1, 0.3 + 0.6 * i});
  SchemeOptions u, c;
  c.crease_method = CreaseMethod::Chaikin;
  auto a = osd_refine(g, u, 3, OsdLimit::Skip), b = osd_refine(g, c, 3, OsdLimit::Skip);
  double d = 0;
  for (size_t v = 0; v < a.points[3].size(); ++v) d = std::max(d, (a.points[3][v] - b.points[3][v]).norm());
  EXPECT_GT(d, 1e-4);
}

TEST(OsdBridge, InvalidCageIsInputErrorNotACrash) {
  RawMesh m = quad_cube();
  m.faces[2][1] = 99;
  EXPECT_THROW(osd_refine(m, SchemeOptions{}, 1, OsdLimit::Skip), InputError);
  m = quad_cube();
  m.faces[2] = {0, 1};
  EXPECT_THROW(osd_refine(m, SchemeOptions{}, 1, OsdLimit::Skip), InputError);
  EXPECT_THROW(osd_refine(quad_cube(), SchemeOptions{}, 11, OsdLimit::Skip), UsageError);
}

TEST(OsdBridge, ComparisonCoversEveryVertexWithoutTVertices) {
  RawMesh m = quad_cube();
  m.tags.creases = {{0, 1, 2.2}, {1, 3, 0.7}};
  m.tags.corners = {{6, 1.5}};
  SubdivOptions o;
  o.levels = 3;
  OsdComparison c = compare_with_opensubdiv(m, o);
  EXPECT_EQ(c.compared_points, 8 + 26 + 98 + 386);
  EXPECT_EQ(c.excluded_points, 0);
  EXPECT_EQ(c.compared_limit, 386);
  EXPECT_TRUE(c.passes(1e-12, 1e-8));
  EXPECT_LT(c.max_refined_deviation, 1e-14);
}

TEST(OsdBridge, NormalsLeftToRoundOffAreSkippedNotCompared) {
  // Cut from an all-quad cage of a scan with pinched holes: vertices 0, 4, 1, 7, 2 lie on one
  // line, a boundary slit (vertex 5 is 4e-7 from vertex 1 across it), so the one-face corner at
  // vertex 1 has collinear edges and its limit normal is round-off on both sides (145 degrees
  // apart under a bound on the tangents' sine alone); the other normals are compared.
  RawMesh m;
  m.points = {
      {-5.7867088790408836, 2.5178065658819317, -11.094497846855321},
      {-5.7863466966183248, 2.5177630994914186, -11.094122661148639},
      {-5.7859852208930631, 2.5177197179133621, -11.093748207511513},
      {-5.5908285724059317, 2.2984441488950358, -10.77535419791656},
      {-5.7865277878296038, 2.517784832686675, -11.094310254001979},
      {-5.7863470499669747, 2.5177631418976469, -11.094123027183418},
      {-5.7679398819582097, 2.9441994704048979, -11.32844586051143},
      {-5.7861659587556939, 2.5177414087023906, -11.093935434330076},
      {-5.4818905925440102, 2.319889016767501, -10.730408304377436},
      {-5.5256986444144678, 2.5805985268603253, -10.877028984290243},
      {-6.8268869481495731, 1.6775597674441833, -11.439317267448663},
      {-7.0978418767964406, 2.5762433185339697, -11.505346662816326},
      {-5.3959008967391862, 2.2443977742541725, -10.680287861978391},
      {-5.5175197008172159, 2.9723938206874378, -11.123863314555285},
      {-5.5032448952783772, 2.3935384140242975, -10.759380644649415},
      {-6.1947836551736915, 1.1870572008816707, -10.968835136250881}};
  m.faces = {{6, 0, 10, 11}, {3, 0, 4, 12}, {4, 1, 7, 12}, {7, 2, 8, 12}, {9, 2, 5, 13}, {5, 0, 6, 13}, {8, 2, 9, 14}, {10, 0, 3, 15}};
  SubdivOptions o;
  o.levels = 2;
  OsdComparison c = compare_with_opensubdiv(m, o);
  EXPECT_EQ(c.compared_limit, 160);
  EXPECT_GE(c.compared_normals, 158);
  EXPECT_LE(c.skipped_normals, 2);
  EXPECT_LT(c.max_normal_angle_deg, 1e-8);
  EXPECT_LT(c.max_limit_deviation, 1e-13);
}

TEST(OsdBridge, OsdCheckCommandExitCodes) {
  test::TempDir dir;
  write_mesh(dir / "cube.obj", quad_cube());
  auto r = test::run_cli({"osd-check", (dir / "cube.obj").string(), "--levels", "2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"pass\": true"), std::string::npos);
  auto t = test::run_cli({"osd-check", (dir / "cube.obj").string()});
  EXPECT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("AGREE"), std::string::npos);
  EXPECT_EQ(test::run_cli({"osd-check", (dir / "missing.obj").string()}).exit_code, 3);
  EXPECT_EQ(test::run_cli({"osd-check", (dir / "cube.obj").string(), "--levels", "x"}).exit_code, 2);
}
