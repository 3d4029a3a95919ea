// Limit-surface deviation (fit/limit_deviation.h) on analytic cases: a flat cage with corner
// boundary interpolation has the flat square as its limit, so a reference plane at height h is
// h / diagonal away everywhere; a raised reference vertex is where the maximum lies; a surface
// against itself deviates by nothing. The pictures of it: `render --deviation` (PNG with a
// legend) and `export --deviation` (glTF COLOR_0).
#include "core/io.h"
#include "fit/limit_deviation.h"
#include "support/fixtures.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

using namespace qc;

namespace {

RawMesh flat_cage(int n) {
  RawMesh cage = test::quad_grid(n);
  cage.tags.boundary = BoundaryInterpolation::EdgeAndCorner;
  cage.tags.boundary_tagged = true;
  return cage;
}

TriMesh lifted_plane(int n, double h, double bump = 0) {
  TriMesh m = test::tri_grid(n);
  for (VertexHandle v : m.vertices()) m.set_point(v, m.point(v) + Vec3d(0, 0, h));
  if (bump != 0) {
    const VertexHandle c(static_cast<int>(m.n_vertices() / 2));
    m.set_point(c, m.point(c) + Vec3d(0, 0, bump));
  }
  return m;
}

TEST(LimitDeviation, ParallelPlaneIsItsOffset) {
  const int n = 4;
  const TriMesh ref = lifted_plane(n, 0.05);
  const SurfaceIndex index(ref);
  LimitDeviationOptions o;
  o.samples = 20000;
  const LimitDeviation d = limit_deviation(flat_cage(n), index, o);
  const double expected = 100.0 * 0.05 / (std::sqrt(2.0) * n);
  EXPECT_NEAR(d.hausdorff_pct, expected, 1e-9);
  EXPECT_NEAR(d.rms_pct, expected, 1e-9);
  EXPECT_NEAR(d.hausdorff_to_ref_pct, expected, 1e-9);
  EXPECT_NEAR(d.hausdorff_from_ref_pct, expected, 1e-9);
  EXPECT_EQ(d.flipped_pct, 0.0);
  EXPECT_EQ(d.levels, 2);
  EXPECT_EQ(d.limit_faces, 16 * n * n);
}

TEST(LimitDeviation, MaximumAtTheRaisedReferenceVertex) {
  const int n = 4;
  const TriMesh ref = lifted_plane(n, 0.0, 0.3);
  const SurfaceIndex index(ref);
  LimitDeviationOptions o;
  o.samples = 20000;
  const LimitDeviation d = limit_deviation(flat_cage(n), index, o);
  EXPECT_EQ(d.max_side, DeviationSide::Reference);
  const Vec3d top = ref.point(VertexHandle(static_cast<int>(ref.n_vertices() / 2)));
  EXPECT_NEAR((d.max_at - top).norm(), 0.0, 1e-12);
  const double diag = (index.bbox_max() - index.bbox_min()).norm();
  EXPECT_NEAR(d.hausdorff_pct, 100.0 * 0.3 / diag, 1e-9);
  EXPECT_LT(d.rms_pct, d.hausdorff_pct / 3);
}

TEST(LimitDeviation, LimitAgainstItselfIsZero) {
  const RawMesh cube = test::quad_cube();
  const SurfaceMesh s = limit_surface(cube, 3);
  RawMesh tri;
  tri.points = s.points;
  for (const auto& f : s.faces) {
    tri.faces.push_back({f[0], f[1], f[2]});
    tri.faces.push_back({f[0], f[2], f[3]});
  }
  const TriMesh ref = test::to_trimesh(tri);
  const SurfaceIndex index(ref);
  LimitDeviationOptions o;
  o.levels = 3;
  o.samples = 5000;
  const LimitDeviation d = limit_deviation(cube, index, o);
  EXPECT_LT(d.hausdorff_pct, 1e-9);
  const std::vector<double> dist = point_distances_pct(s.points, index);
  ASSERT_EQ(dist.size(), s.points.size());
  for (double x : dist) EXPECT_LT(x, 1e-9);
}

TEST(LimitDeviationCli, RenderAndExportColourTheLimit) {
  test::TempDir dir;
  const std::string cage = (dir / "cube.obj").string(), ref = (dir / "sphere.obj").string();
  write_mesh(cage, test::quad_cube());
  write_mesh(ref, test::icosphere(3, 0.8));
  auto r = test::run_cli({"render", cage, "--ref", ref, "--deviation", "-o", (dir / "d.png").string(), "--size", "200x150", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string png = test::read_text(dir / "d.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  r = test::run_cli({"export", cage, "-o", (dir / "d.glb").string(), "--deviation", ref, "--levels", "2", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(test::read_text(dir / "d.glb").find("COLOR_0"), std::string::npos);
  r = test::run_cli({"export", cage, "-o", (dir / "p.glb").string(), "--levels", "2", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_text(dir / "p.glb").find("COLOR_0"), std::string::npos);
  r = test::run_cli({"render", cage, "--deviation", "-o", (dir / "e.png").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;  // --deviation needs --ref
  EXPECT_FALSE(std::filesystem::exists(dir / "e.png"));
}

}  // namespace
