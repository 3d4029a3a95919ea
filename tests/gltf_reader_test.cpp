// qc::gltf::read_gltf: round trip of the writer's files (counts, bounds, positions, normals),
// node transforms, welding by index per primitive, cage skipping, and errors on bad files.
#include "export/gltf_reader.h"
#include "export/gltf_writer.h"
#include "gltf_test_meshes.h"
#include "core/errors.h"
#include "support/test_support.h"

#include <tiny_gltf.h>

#include <gtest/gtest.h>

#include <cstring>
#include <random>

using namespace qc;
using namespace qc::gltf;

namespace {

/// A tinygltf model with one triangle primitive (positions as given, indices optional).
tinygltf::Model one_triangle_model(const std::vector<float>& xyz, const std::vector<std::uint16_t>& idx) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.buffers.resize(1);
  auto& d = m.buffers[0].data;
  d.resize(xyz.size() * 4);
  std::memcpy(d.data(), xyz.data(), d.size());
  tinygltf::BufferView pv;
  pv.buffer = 0;
  pv.byteOffset = 0;
  pv.byteLength = d.size();
  m.bufferViews.push_back(pv);
  tinygltf::Accessor pa;
  pa.bufferView = 0;
  pa.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  pa.type = TINYGLTF_TYPE_VEC3;
  pa.count = xyz.size() / 3;
  m.accessors.push_back(pa);
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = 0;
  if (!idx.empty()) {
    const size_t off = d.size();
    d.resize(off + idx.size() * 2 + (idx.size() % 2) * 2);
    std::memcpy(d.data() + off, idx.data(), idx.size() * 2);
    tinygltf::BufferView iv;
    iv.buffer = 0;
    iv.byteOffset = off;
    iv.byteLength = idx.size() * 2;
    m.bufferViews.push_back(iv);
    tinygltf::Accessor ia;
    ia.bufferView = 1;
    ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    ia.type = TINYGLTF_TYPE_SCALAR;
    ia.count = idx.size();
    m.accessors.push_back(ia);
    prim.indices = 1;
  }
  tinygltf::Mesh mesh;
  mesh.name = "tri";
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);
  return m;
}

void save(const tinygltf::Model& m, const std::filesystem::path& p) {
  tinygltf::TinyGLTF t;
  ASSERT_TRUE(t.WriteGltfSceneToFile(&m, p.string(), false, true, true, p.extension() == ".glb"));
}

}  // namespace

TEST(GltfReader, RoundTripOfEveryContainer) {
  test::TempDir dir;
  const SurfaceMesh sm = test::cube_sphere(7, 3.0);
  const TriSurface s = tessellate(sm).mesh;
  GltfOptions embed;
  embed.embed_buffers = true;
  write_gltf(dir / "a.glb", s);
  write_gltf(dir / "b.gltf", s, embed);
  write_gltf(dir / "c.gltf", s);
  for (const char* name : {"a.glb", "b.gltf", "c.gltf"}) {
    SCOPED_TRACE(name);
    const auto r = read_gltf(dir / name);
    EXPECT_EQ(r.primitives, 1);
    EXPECT_EQ(r.mesh_instances, 1);
    ASSERT_EQ(r.mesh.points.size(), s.points.size());
    ASSERT_EQ(r.mesh.faces.size(), s.triangles.size());
    ASSERT_EQ(r.normals.size(), s.points.size());
    // Bounds.
    Vec3d lo(1e9, 1e9, 1e9), hi = -lo, elo = lo, ehi = hi;
    for (const auto& p : r.mesh.points) lo.minimize(p), hi.maximize(p);
    for (const auto& p : s.points) elo.minimize(p), ehi.maximize(p);
    EXPECT_LT((lo - elo).norm(), 1e-6);
    EXPECT_LT((hi - ehi).norm(), 1e-6);
    EXPECT_GT(hi[2], 2.9);  // odd n: no vertex at the pole, 3 cos(atan(sqrt(2)/7))
    // Sampled positions and normals (seeded), and all faces.
    std::mt19937 rng(7);
    std::uniform_int_distribution<size_t> pick(0, s.points.size() - 1);
    for (int k = 0; k < 200; ++k) {
      const size_t i = pick(rng);
      EXPECT_LT((r.mesh.points[i] - s.points[i]).norm(), 1e-6);
      EXPECT_LT((r.normals[i] - s.normals[i]).norm(), 1e-6);
    }
    for (size_t t = 0; t < s.triangles.size(); ++t)
      EXPECT_EQ(r.mesh.faces[t], std::vector<int>(s.triangles[t].begin(), s.triangles[t].end()));
    EXPECT_EQ(read_gltf_mesh(dir / name).faces.size(), s.triangles.size());
  }
}

TEST(GltfReader, CageIsSkippedUnlessAsked) {
  test::TempDir dir;
  const TriSurface s = tessellate(test::cube_sphere(2)).mesh;
  const RawMesh cage = test::house_cage();
  write_gltf(dir / "c.glb", s, {}, &cage);
  const auto r = read_gltf(dir / "c.glb");
  EXPECT_EQ(r.mesh.faces.size(), s.triangles.size());
  EXPECT_EQ(r.skipped_primitives, 2);
  GltfReadOptions all;
  all.include_cage = true;
  const auto rc = read_gltf(dir / "c.glb", all);
  EXPECT_EQ(rc.mesh.faces.size(), s.triangles.size() + 16);  // + the ngon triangles, LINES ignored
  EXPECT_EQ(rc.mesh.points.size(), s.points.size() + cage.points.size());
  EXPECT_EQ(rc.skipped_primitives, 1);
  EXPECT_TRUE(rc.normals.empty());  // the cage has no NORMAL
}

TEST(GltfReader, NodeTransformsAreComposedAndMirrorsKeepOrientation) {
  test::TempDir dir;
  auto m = one_triangle_model({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2});
  tinygltf::Node parent, child, mirror;
  parent.name = "parent";
  parent.translation = {10, 0, 0};
  parent.children = {1, 2};
  child.name = "child";
  child.mesh = 0;
  child.rotation = {0, 0, std::sin(M_PI / 4), std::cos(M_PI / 4)};  // 90 degrees about z
  child.scale = {2, 2, 2};
  mirror.name = "mirror";
  mirror.mesh = 0;
  mirror.matrix = {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  m.nodes = {parent, child, mirror};
  tinygltf::Scene scene;
  scene.name = "s";
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  save(m, dir / "t.gltf");
  const auto r = read_gltf(dir / "t.gltf");
  EXPECT_EQ(r.mesh_instances, 2);
  ASSERT_EQ(r.mesh.points.size(), 6u);  // welded per primitive instance, not across instances
  // child: x -> (0, 2, 0) after R*S, then + (10, 0, 0).
  EXPECT_LT((r.mesh.points[0] - Vec3d(10, 0, 0)).norm(), 1e-9);
  EXPECT_LT((r.mesh.points[1] - Vec3d(10, 2, 0)).norm(), 1e-9);
  EXPECT_LT((r.mesh.points[2] - Vec3d(8, 0, 0)).norm(), 1e-9);
  // mirror: x -> -x, + parent (10, 0, 0); winding reversed so the normal stays +z.
  EXPECT_LT((r.mesh.points[4] - Vec3d(9, 0, 0)).norm(), 1e-9);
  const auto& f = r.mesh.faces[1];
  const Vec3d n = OpenMesh::cross(r.mesh.points[f[1]] - r.mesh.points[f[0]], r.mesh.points[f[2]] - r.mesh.points[f[0]]);
  EXPECT_GT(n[2], 0.0);
}

TEST(GltfReader, NonIndexedAndSceneLessFiles) {
  test::TempDir dir;
  auto m = one_triangle_model({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1}, {});
  save(m, dir / "n.glb");  // no nodes, no scene: the mesh is read untransformed
  const auto r = read_gltf(dir / "n.glb");
  EXPECT_EQ(r.mesh.points.size(), 6u);
  EXPECT_EQ(r.mesh.faces.size(), 2u);
  EXPECT_EQ(r.mesh.faces[1], (std::vector<int>{3, 4, 5}));
}

TEST(GltfReader, BadFilesAreInputErrors) {
  test::TempDir dir;
  EXPECT_THROW(read_gltf(dir / "missing.glb"), InputError);
  test::write_text(dir / "empty.glb", "");
  EXPECT_THROW(read_gltf(dir / "empty.glb"), InputError);
  test::write_text(dir / "junk.gltf", "{ this is not json");
  EXPECT_THROW(read_gltf(dir / "junk.gltf"), InputError);
  // Truncated GLB.
  write_gltf(dir / "ok.glb", tessellate(test::cube_sphere(2)).mesh);
  std::string bytes = test::read_text(dir / "ok.glb");
  test::write_text(dir / "cut.glb", bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(read_gltf(dir / "cut.glb"), InputError);
  // Index out of range.
  save(one_triangle_model({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 3}), dir / "idx.gltf");
  try {
    read_gltf(dir / "idx.gltf");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("idx.gltf: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("index 3"), std::string::npos) << e.what();
  }
  // Missing side-car .bin.
  write_gltf(dir / "side.gltf", tessellate(test::cube_sphere(2)).mesh);
  std::filesystem::remove(dir / "side.bin");
  EXPECT_THROW(read_gltf(dir / "side.gltf"), InputError);
  // Only lines: no triangles.
  auto lines = one_triangle_model({0, 0, 0, 1, 0, 0}, {});
  lines.meshes[0].primitives[0].mode = TINYGLTF_MODE_LINE;
  save(lines, dir / "lines.gltf");
  EXPECT_THROW(read_gltf(dir / "lines.gltf"), InputError);
  // Accessor count beyond its bufferView.
  auto over = one_triangle_model({0, 0, 0, 1, 0, 0, 0, 1, 0}, {});
  over.accessors[0].count = 4;
  save(over, dir / "over.gltf");
  EXPECT_THROW(read_gltf(dir / "over.gltf"), InputError);
}

TEST(GltfReader, PercentEncodedSidecarNameIsFound) {
  test::TempDir dir;
  const TriSurface s = tessellate(test::cube_sphere(2)).mesh;
  write_gltf(dir / "with space.gltf", s);
  const auto r = read_gltf(dir / "with space.gltf");
  EXPECT_EQ(r.mesh.faces.size(), s.triangles.size());
}

TEST(GltfReader, CorruptedFilesNeverCrash) {
  // Seeded byte flips and truncations of valid files: the reader either succeeds or raises
  // InputError (ASan-checked by hand with 3000 iterations per container).
  test::TempDir dir;
  const TriSurface s = tessellate(test::cube_sphere(1)).mesh;
  GltfOptions embed;
  embed.embed_buffers = true;
  for (const char* name : {"f.glb", "f.gltf"}) {
    write_gltf(dir / name, s, embed);
    const std::string bytes = test::read_text(dir / name);
    std::mt19937 rng(42);
    int ok = 0, errors = 0;
    for (int it = 0; it < 300; ++it) {
      std::string b = bytes;
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips; ++k) b[rng() % b.size()] = static_cast<char>(rng());
      if (rng() % 5 == 0) b.resize(rng() % b.size());
      test::write_text(dir / ("x_" + std::string(name)), b);
      try {
        const auto r = read_gltf(dir / ("x_" + std::string(name)));
        for (const auto& f : r.mesh.faces)
          for (int v : f) ASSERT_LT(static_cast<size_t>(v), r.mesh.points.size());
        ++ok;
      } catch (const InputError&) {
        ++errors;
      }
    }
    EXPECT_EQ(ok + errors, 300);
    EXPECT_GT(errors, 0);
  }
}
