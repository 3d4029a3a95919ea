// qc::gltf::export_limit_surface and `quadcage export`: cage -> limit surface -> glTF, on
// generated cages (closed => watertight, counts per level, limit on the sphere-like surface).
#include "export/export_limit_surface.h"
#include "export/gltf_reader.h"
#include "gltf_test_meshes.h"
#include "core/errors.h"
#include "core/io.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

using namespace qc;
using namespace qc::gltf;

TEST(ExportLimitSurface, CubeCageGivesAClosedSurfaceAtEveryLevel) {
  test::TempDir dir;
  const RawMesh cage = test::cube_cage();
  for (int levels = 1; levels <= 3; ++levels) {
    SCOPED_TRACE(levels);
    ExportOptions opt;
    opt.levels = levels;
    const auto out = dir / ("cube" + std::to_string(levels) + ".glb");
    const auto st = export_limit_surface(cage, out, opt);
    const long faces = 6L << (2 * levels);  // 6 * 4^K quads
    EXPECT_TRUE(st.cage_closed);
    EXPECT_EQ(st.gltf.vertices, faces + 2);  // V = F + 2 for a closed quad mesh of genus 0
    EXPECT_EQ(st.gltf.triangles, 2 * faces);
    EXPECT_EQ(st.edges.boundary_edges, 0);
    EXPECT_EQ(st.edges.nonmanifold_edges, 0);
    EXPECT_EQ(st.edges.inconsistent_edges, 0);
    const auto back = read_gltf(out);
    ASSERT_EQ(back.mesh.points.size(), static_cast<size_t>(faces + 2));
    // The limit of the unit cube lies strictly inside it and contains its centre's neighbourhood.
    for (const auto& p : back.mesh.points)
      for (int k = 0; k < 3; ++k) {
        EXPECT_GT(p[k], 0.0);
        EXPECT_LT(p[k], 1.0);
      }
    // Normals point away from the centre.
    for (size_t i = 0; i < back.normals.size(); ++i)
      EXPECT_GT(OpenMesh::dot(back.normals[i], back.mesh.points[i] - Vec3d(0.5, 0.5, 0.5)), 0.0);
  }
}

TEST(ExportLimitSurface, CageIsWrittenWhenAsked) {
  test::TempDir dir;
  const RawMesh cage = test::house_cage();
  ExportOptions opt;
  opt.levels = 2;
  opt.include_cage = true;
  opt.gltf.name = "house";
  const auto st = export_limit_surface(cage, dir / "h.gltf", opt);
  EXPECT_EQ(st.gltf.cage_vertices, 10);
  EXPECT_EQ(st.gltf.cage_edges, 15);
  EXPECT_EQ(st.edges.boundary_edges, 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "h.bin"));
}

TEST(ExportLimitSurface, BadLevelsAndPaths) {
  test::TempDir dir;
  ExportOptions opt;
  opt.levels = 11;
  EXPECT_THROW(export_limit_surface(test::cube_cage(), dir / "x.glb", opt), UsageError);
  opt.levels = 1;
  EXPECT_THROW(export_limit_surface(test::cube_cage(), dir / "no" / "x.glb", opt), UsageError);
  EXPECT_THROW(export_limit_surface(test::cube_cage(), dir / "x.stl", opt), UsageError);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(ExportCli, WritesGlbAndGltfAndReportsErrors) {
  test::TempDir dir;
  test::write_text(dir / "cube.obj",
                   "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                   "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
                   "t crease 2/1/0 0 1 10\n");
  auto r = test::run_cli({"export", (dir / "cube.obj").string(), "-o", (dir / "c.glb").string(), "--levels", "2",
                          "--cage"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("98 vertices, 192 triangles"), std::string::npos) << r.out;
  const auto back = read_gltf(dir / "c.glb");
  EXPECT_EQ(back.mesh.points.size(), 98u);
  r = test::run_cli({"export", (dir / "cube.obj").string(), "-o", (dir / "c.gltf").string(), "--levels", "1",
                     "--embed", "--scale", "0.5"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const auto& p : read_gltf_mesh(dir / "c.gltf").points) EXPECT_LT(p.norm(), 0.5 * std::sqrt(3.0));
  // Bad usage: exit 2, no output.
  EXPECT_EQ(test::run_cli({"export", (dir / "cube.obj").string(), "-o", (dir / "x.obj").string()}).exit_code, 2);
  EXPECT_EQ(test::run_cli({"export", (dir / "cube.obj").string(), "-o", (dir / "x.glb").string(), "--embed"}).exit_code, 2);
  EXPECT_EQ(test::run_cli({"export", (dir / "cube.obj").string(), "-o", (dir / "x.glb").string(), "--levels", "99"}).exit_code, 2);
  EXPECT_EQ(test::run_cli({"export", (dir / "cube.obj").string()}).exit_code, 2);
  // Bad input: exit 3, "error: FILE:LINE: ...", no output.
  test::write_text(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  r = test::run_cli({"export", (dir / "bad.obj").string(), "-o", (dir / "x.glb").string()});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.glb"));
}

TEST(ExportLimitSurface, TVertexCageStaysWatertight) {
  // The box whose top is split in two: front and back faces are pentagons holding a T-vertex
  // (paper §5). The limit surface must stay closed at every level.
  const SurfaceMesh box = test::t_vertex_box(true);
  RawMesh cage;
  cage.points = box.points;
  cage.faces = box.faces;
  cage.face_lines.assign(cage.faces.size(), 0);
  cage.source = "t_box";
  test::TempDir dir;
  for (int levels = 1; levels <= 3; ++levels) {
    SCOPED_TRACE(levels);
    ExportOptions opt;
    opt.levels = levels;
    const auto st = export_limit_surface(cage, dir / "t.glb", opt);
    EXPECT_TRUE(st.cage_closed);
    EXPECT_EQ(st.subdiv.t_vertices, 2);
    EXPECT_EQ(st.edges.boundary_edges, 0);
    EXPECT_EQ(st.edges.nonmanifold_edges, 0);
    EXPECT_EQ(st.edges.inconsistent_edges, 0);
    EXPECT_EQ(st.tessellate.bad_triangles, 0);
    EXPECT_GT(st.tessellate.t_vertex_faces, 0);  // T-vertex faces reach the tessellation
    const auto back = read_gltf(dir / "t.glb");
    std::vector<std::array<int, 3>> tris;
    for (const auto& f : back.mesh.faces) tris.push_back({f[0], f[1], f[2]});
    EXPECT_EQ(check_edges(tris).boundary_edges, 0);
  }
}
