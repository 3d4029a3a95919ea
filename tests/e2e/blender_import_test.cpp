// Blender (headless) imports the exporter's .glb/.gltf files: vertex and triangle counts match,
// the cage's subdivision tags arrive as custom properties. Runs when `blender` is on PATH
// (scripts/setup.sh installs Debian's package; QC_NO_BLENDER=1 skips it), GTEST_SKIP otherwise.
// Recipe and pitfalls (NumPy 1.24 `np.bool`, exit code): docs/gltf.md, Validation.
#include "export/gltf_reader.h"
#include "export/gltf_writer.h"
#include "gltf_test_meshes.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

using namespace qc;
using namespace qc::gltf;

namespace {

bool on_path(const std::string& exe) {
  const char* env = std::getenv("PATH");
  std::stringstream ss(env ? env : "");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    auto p = std::filesystem::path(dir) / exe;
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return true;
  }
  return false;
}

struct ImportedMesh {
  long vertices = -1, polygons = -1, triangles = -1, edges = -1;
  std::string role;
};

struct BlenderRun {
  int exit_code = -1;
  std::string output;
  std::map<std::string, ImportedMesh> meshes;  // by object name
};

/// Imports `file` in a factory-startup Blender and reports every mesh object.
BlenderRun blender_import(const std::filesystem::path& file, const std::filesystem::path& tmp) {
  const auto script = tmp / "import.py";
  test::write_text(script,
                   "import sys\n"
                   "try:\n"
                   "    import numpy\n"
                   "    numpy.__dict__.setdefault('bool', bool)\n"  // Blender 3.4 importer vs NumPy 1.24
                   "except ImportError:\n"
                   "    pass\n"
                   "import bpy\n"
                   "bpy.ops.import_scene.gltf(filepath=sys.argv[sys.argv.index('--') + 1])\n"
                   "for o in sorted(bpy.data.objects, key=lambda o: o.name):\n"
                   "    if o.type != 'MESH':\n"
                   "        continue\n"
                   "    m = o.data\n"
                   "    tris = sum(len(p.vertices) - 2 for p in m.polygons)\n"
                   "    role = m.get('quadcage_role', o.get('quadcage_role', '-'))\n"
                   "    print('RESULT', o.name, len(m.vertices), len(m.polygons), tris, len(m.edges), role)\n");
  const std::string cmd = "blender -b --factory-startup --python-exit-code 1 --python '" + script.string() +
                          "' -- '" + file.string() + "' 2>&1";
  BlenderRun run;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return run;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) run.output += buf;
  const int status = ::pclose(p);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream is(run.output);
  std::string line;
  while (std::getline(is, line)) {
    if (line.rfind("RESULT ", 0) != 0) continue;
    std::istringstream ls(line.substr(7));
    std::string name;
    ImportedMesh m;
    ls >> name >> m.vertices >> m.polygons >> m.triangles >> m.edges >> m.role;
    run.meshes[name] = m;
  }
  return run;
}

#define QC_REQUIRE_BLENDER() \
  if (!on_path("blender")) GTEST_SKIP() << "blender not on PATH (apt-get install blender to run this test)"

}  // namespace

TEST(BlenderImport, GlbSurfaceCountsMatch) {
  QC_REQUIRE_BLENDER();
  test::TempDir dir;
  const TriSurface s = tessellate(test::cube_sphere(5)).mesh;
  write_gltf(dir / "ball.glb", s);
  const BlenderRun run = blender_import(dir / "ball.glb", dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ASSERT_EQ(run.meshes.count("ball"), 1u) << run.output;
  const ImportedMesh& m = run.meshes.at("ball");
  EXPECT_EQ(m.vertices, static_cast<long>(s.points.size()));
  EXPECT_EQ(m.polygons, static_cast<long>(s.triangles.size()));
  EXPECT_EQ(m.triangles, static_cast<long>(s.triangles.size()));
  EXPECT_EQ(m.edges, static_cast<long>(3 * s.triangles.size() / 2));  // closed: E = 3T/2
}

TEST(BlenderImport, GltfWithSidecarAndCage) {
  QC_REQUIRE_BLENDER();
  test::TempDir dir;
  const TriSurface s = tessellate(test::t_vertex_box(true)).mesh;
  const RawMesh cage = test::house_cage();
  write_gltf(dir / "house.gltf", s, {}, &cage);
  const BlenderRun run = blender_import(dir / "house.gltf", dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ASSERT_EQ(run.meshes.count("house"), 1u) << run.output;
  ASSERT_EQ(run.meshes.count("house_cage"), 1u) << run.output;
  EXPECT_EQ(run.meshes.at("house").vertices, static_cast<long>(s.points.size()));
  EXPECT_EQ(run.meshes.at("house").triangles, static_cast<long>(s.triangles.size()));
  const ImportedMesh& c = run.meshes.at("house_cage");
  // Blender keeps the vertices of each primitive apart (LINES and TRIANGLES share one accessor):
  EXPECT_EQ(c.vertices, 2 * static_cast<long>(cage.points.size()));
  EXPECT_EQ(c.triangles, 16);  // 5 quads + 2 pentagons, as triangles (n-gons decoded or not)
  EXPECT_GE(c.edges, 15);      // every cage edge (LINES) is an edge of the imported mesh
  EXPECT_EQ(c.role, "control_cage") << run.output;
}

TEST(BlenderImport, SharedCageLimitSurfaceFromTheCli) {
  QC_REQUIRE_BLENDER();
  QC_REQUIRE_SHARED(cage_path, "meshes/spot_control_mesh.obj");
  test::TempDir dir;
  const auto out = dir / "spot.glb";
  auto r = test::run_cli({"export", cage_path.string(), "-o", out.string(), "--levels", "2", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const GltfReadResult back = read_gltf(out);
  const BlenderRun run = blender_import(out, dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ASSERT_EQ(run.meshes.count("spot_control_mesh"), 1u) << run.output;
  const ImportedMesh& m = run.meshes.at("spot_control_mesh");
  EXPECT_EQ(m.vertices, static_cast<long>(back.mesh.points.size()));
  EXPECT_EQ(m.triangles, static_cast<long>(back.mesh.faces.size()));
  EXPECT_EQ(m.edges, static_cast<long>(3 * back.mesh.faces.size() / 2));  // closed surface
}
