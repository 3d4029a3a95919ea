// qc::gltf::write_gltf: containers, accessors (bounds, unit normals, index width), alignment,
// material/names/generator, the cage (LINES + FB_ngon_encoding + extras), scale, atomicity.
#include "export/gltf_writer.h"
#include "gltf_test_meshes.h"
#include "core/errors.h"
#include "support/test_support.h"

#include <tiny_gltf.h>

#include <gtest/gtest.h>

#include <cstring>
#include <set>

using namespace qc;
using namespace qc::gltf;

namespace {

tinygltf::Model load(const std::filesystem::path& p) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = p.extension() == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, p.string())
                                          : loader.LoadASCIIFromFile(&model, &err, &warn, p.string());
  EXPECT_TRUE(ok) << err;
  return model;
}

/// Floats of a tightly packed VEC3 float accessor.
std::vector<float> floats(const tinygltf::Model& m, int acc_index) {
  const auto& acc = m.accessors.at(acc_index);
  const auto& view = m.bufferViews.at(acc.bufferView);
  const auto& buf = m.buffers.at(view.buffer).data;
  EXPECT_EQ(acc.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  std::vector<float> out(acc.count * 3);
  std::memcpy(out.data(), buf.data() + view.byteOffset + acc.byteOffset, out.size() * 4);
  return out;
}

std::vector<std::uint32_t> indices(const tinygltf::Model& m, int acc_index) {
  const auto& acc = m.accessors.at(acc_index);
  const auto& view = m.bufferViews.at(acc.bufferView);
  const unsigned char* p = m.buffers.at(view.buffer).data.data() + view.byteOffset + acc.byteOffset;
  std::vector<std::uint32_t> out(acc.count);
  for (size_t i = 0; i < acc.count; ++i) {
    if (acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      std::uint16_t v;
      std::memcpy(&v, p + 2 * i, 2);
      out[i] = v;
    } else {
      EXPECT_EQ(acc.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
      std::memcpy(&out[i], p + 4 * i, 4);
    }
  }
  return out;
}

void expect_valid_structure(const tinygltf::Model& m, const TriSurface& s, double scale) {
  EXPECT_EQ(m.asset.version, "2.0");
  EXPECT_EQ(m.asset.generator, std::string("quadcage ") + QC_VERSION);
  ASSERT_GE(m.meshes.size(), 1u);
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_DOUBLE_EQ(m.materials[0].pbrMetallicRoughness.metallicFactor, 0.0);
  EXPECT_DOUBLE_EQ(m.materials[0].pbrMetallicRoughness.roughnessFactor, 0.5);
  for (const auto& v : m.bufferViews) EXPECT_EQ(v.byteOffset % 4, 0u);
  EXPECT_EQ(m.buffers.at(0).data.size() % 4, 0u);
  const auto& prim = m.meshes[0].primitives.at(0);
  EXPECT_EQ(prim.mode, TINYGLTF_MODE_TRIANGLES);
  EXPECT_EQ(prim.material, 0);
  const int pa = prim.attributes.at("POSITION"), na = prim.attributes.at("NORMAL");
  ASSERT_EQ(m.accessors[pa].count, s.points.size());
  ASSERT_EQ(m.accessors[na].count, s.points.size());
  ASSERT_EQ(m.accessors[prim.indices].count, 3 * s.triangles.size());
  const auto P = floats(m, pa), N = floats(m, na);
  // min/max equal the extremes of the stored floats.
  for (int k = 0; k < 3; ++k) {
    float lo = P[k], hi = P[k];
    for (size_t i = 0; i < s.points.size(); ++i) lo = std::min(lo, P[3 * i + k]), hi = std::max(hi, P[3 * i + k]);
    EXPECT_EQ(m.accessors[pa].minValues.at(k), lo);
    EXPECT_EQ(m.accessors[pa].maxValues.at(k), hi);
  }
  for (size_t i = 0; i < s.points.size(); ++i) {
    const double len = std::sqrt(double(N[3 * i]) * N[3 * i] + double(N[3 * i + 1]) * N[3 * i + 1] +
                                 double(N[3 * i + 2]) * N[3 * i + 2]);
    EXPECT_NEAR(len, 1.0, 1e-6);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(P[3 * i + k], s.points[i][k] * scale, 1e-6 * std::max(1.0, std::fabs(s.points[i][k] * scale)));
      EXPECT_NEAR(N[3 * i + k], s.normals[i][k], 1e-6);
    }
  }
  const auto I = indices(m, prim.indices);
  for (size_t t = 0; t < s.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(I[3 * t + k], static_cast<std::uint32_t>(s.triangles[t][k]));
}

std::set<std::string> dir_entries(const std::filesystem::path& d) {
  std::set<std::string> s;
  for (const auto& e : std::filesystem::directory_iterator(d)) s.insert(e.path().filename().string());
  return s;
}

TriSurface sphere(int n) { return tessellate(test::cube_sphere(n)).mesh; }

}  // namespace

TEST(GltfWriter, GlbHasBoundsUnitNormalsAndNamedObjects) {
  test::TempDir dir;
  const TriSurface s = sphere(4);
  auto st = write_gltf(dir / "ball.glb", s);
  EXPECT_EQ(st.index_bits, 16);
  EXPECT_EQ(st.vertices, static_cast<std::int64_t>(s.points.size()));
  auto m = load(dir / "ball.glb");
  expect_valid_structure(m, s, 1.0);
  EXPECT_EQ(m.meshes[0].name, "ball");
  ASSERT_EQ(m.nodes.size(), 1u);
  EXPECT_EQ(m.nodes[0].name, "ball");
  EXPECT_EQ(m.nodes[0].mesh, 0);
  ASSERT_EQ(m.scenes.size(), 1u);
  EXPECT_EQ(m.scenes[0].nodes, std::vector<int>{0});
  EXPECT_EQ(m.accessors[m.meshes[0].primitives[0].indices].componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  EXPECT_TRUE(m.extensionsUsed.empty());
  EXPECT_EQ(dir_entries(dir.path()), std::set<std::string>{"ball.glb"});
  // GLB header: magic, version 2, total length = file size.
  const std::string bytes = test::read_text(dir / "ball.glb");
  ASSERT_GE(bytes.size(), 12u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  std::uint32_t version, length;
  std::memcpy(&version, bytes.data() + 4, 4);
  std::memcpy(&length, bytes.data() + 8, 4);
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(length, bytes.size());
}

TEST(GltfWriter, EmbeddedGltfUsesADataUri) {
  test::TempDir dir;
  const TriSurface s = sphere(3);
  GltfOptions opt;
  opt.embed_buffers = true;
  opt.name = "embedded ball";
  write_gltf(dir / "e.gltf", s, opt);
  EXPECT_EQ(dir_entries(dir.path()), std::set<std::string>{"e.gltf"});
  auto m = load(dir / "e.gltf");
  expect_valid_structure(m, s, 1.0);
  EXPECT_EQ(m.buffers[0].uri.rfind("data:application/octet-stream;base64,", 0), 0u);
  EXPECT_EQ(m.meshes[0].name, "embedded ball");
}

TEST(GltfWriter, SidecarBinIsNamedAfterTheFinalFile) {
  test::TempDir dir;
  const TriSurface s = sphere(3);
  auto st = write_gltf(dir / "side car.gltf", s);
  EXPECT_EQ(st.bin_path, dir / "side car.bin");
  EXPECT_EQ(dir_entries(dir.path()), (std::set<std::string>{"side car.gltf", "side car.bin"}));
  const std::string json = test::read_text(dir / "side car.gltf");
  EXPECT_NE(json.find("\"uri\": \"side%20car.bin\""), std::string::npos) << json.substr(0, 400);
  EXPECT_EQ(std::filesystem::file_size(dir / "side car.bin"), static_cast<std::uintmax_t>(st.buffer_bytes));
  // tinygltf 2.7 does not percent-decode; the plain name loads directly.
  write_gltf(dir / "plain.gltf", s);
  EXPECT_NE(test::read_text(dir / "plain.gltf").find("\"uri\": \"plain.bin\""), std::string::npos);
  auto m = load(dir / "plain.gltf");
  expect_valid_structure(m, s, 1.0);
}

TEST(GltfWriter, Uint32IndicesWhenVerticesExceed65535) {
  test::TempDir dir;
  const TriSurface s = sphere(105);  // 6 * 105^2 + 2 = 66152 vertices
  ASSERT_GT(s.points.size(), 65535u);
  auto st = write_gltf(dir / "big.glb", s);
  EXPECT_EQ(st.index_bits, 32);
  auto m = load(dir / "big.glb");
  EXPECT_EQ(m.accessors[m.meshes[0].primitives[0].indices].componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  const auto I = indices(m, m.meshes[0].primitives[0].indices);
  EXPECT_EQ(*std::max_element(I.begin(), I.end()), s.points.size() - 1);
}

TEST(GltfWriter, ScaleMultipliesCoordinates) {
  test::TempDir dir;
  const TriSurface s = sphere(4);  // even: the face centres (+-1, 0, 0)... are vertices
  GltfOptions opt;
  opt.scale = 0.001;  // millimetres -> metres
  write_gltf(dir / "mm.glb", s, opt);
  auto m = load(dir / "mm.glb");
  expect_valid_structure(m, s, 0.001);
  const auto& acc = m.accessors[m.meshes[0].primitives[0].attributes.at("POSITION")];
  EXPECT_NEAR(acc.maxValues[0], 0.001, 1e-9);
  EXPECT_NEAR(acc.minValues[2], -0.001, 1e-9);
}

TEST(GltfWriter, CageIsLinesPlusNgonEncodedTrianglesWithCreaseExtras) {
  test::TempDir dir;
  const TriSurface s = sphere(2);
  const RawMesh cage = test::house_cage();
  auto st = write_gltf(dir / "house.glb", s, {}, &cage);
  EXPECT_EQ(st.cage_vertices, 10);
  EXPECT_EQ(st.cage_edges, 15);  // V - E + F = 2: 10 - 15 + 7
  EXPECT_EQ(st.cage_polygons, 7);
  EXPECT_EQ(st.cage_triangles, 5 * 2 + 2 * 3);
  auto m = load(dir / "house.glb");
  EXPECT_EQ(m.extensionsUsed, std::vector<std::string>{"FB_ngon_encoding"});
  EXPECT_TRUE(m.extensionsRequired.empty());
  ASSERT_EQ(m.meshes.size(), 2u);
  ASSERT_EQ(m.nodes.size(), 2u);
  EXPECT_EQ(m.scenes[0].nodes, (std::vector<int>{0, 1}));
  const auto& cm = m.meshes[1];
  EXPECT_EQ(cm.name, "house_cage");
  ASSERT_EQ(cm.primitives.size(), 2u);
  EXPECT_EQ(cm.primitives[0].mode, TINYGLTF_MODE_LINE);
  EXPECT_EQ(cm.primitives[1].mode, TINYGLTF_MODE_TRIANGLES);
  EXPECT_EQ(cm.primitives[0].attributes.at("POSITION"), cm.primitives[1].attributes.at("POSITION"));
  const auto P = floats(m, cm.primitives[0].attributes.at("POSITION"));
  for (size_t i = 0; i < cage.points.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(P[3 * i + k], static_cast<float>(cage.points[i][k]));
  // Lines: every cage edge once.
  const auto L = indices(m, cm.primitives[0].indices);
  ASSERT_EQ(L.size(), 30u);
  std::set<std::pair<int, int>> edges;
  for (size_t i = 0; i < L.size(); i += 2) edges.insert({std::min(L[i], L[i + 1]), std::max(L[i], L[i + 1])});
  EXPECT_EQ(edges.size(), 15u);
  // FB_ngon_encoding: decode the polygons back from runs of equal first index.
  const auto T = indices(m, cm.primitives[1].indices);
  std::vector<std::set<int>> decoded;
  std::uint32_t prev = ~0u;
  for (size_t t = 0; t < T.size(); t += 3) {
    if (T[t] != prev) decoded.emplace_back();
    prev = T[t];
    decoded.back().insert({int(T[t]), int(T[t + 1]), int(T[t + 2])});
  }
  ASSERT_EQ(decoded.size(), cage.faces.size());
  for (size_t f = 0; f < cage.faces.size(); ++f)
    EXPECT_EQ(decoded[f], std::set<int>(cage.faces[f].begin(), cage.faces[f].end()));
  // Extras: crease edges with sharpness, corners.
  ASSERT_TRUE(cm.extras.IsObject());
  EXPECT_EQ(cm.extras.Get("quadcage_role").Get<std::string>(), "control_cage");
  const auto& ce = cm.extras.Get("crease_edges");
  ASSERT_EQ(ce.ArrayLen(), 2u);
  EXPECT_EQ(ce.Get(0).Get(0).GetNumberAsInt(), 8);
  EXPECT_EQ(ce.Get(0).Get(1).GetNumberAsInt(), 9);
  EXPECT_DOUBLE_EQ(cm.extras.Get("crease_sharpness").Get(1).GetNumberAsDouble(), 2.5);
  EXPECT_EQ(cm.extras.Get("corner_vertices").Get(0).GetNumberAsInt(), 0);
}

TEST(GltfWriter, BadOptionsAndPathsLeaveNoFile) {
  test::TempDir dir;
  const TriSurface s = sphere(2);
  EXPECT_THROW(write_gltf(dir / "x.obj", s), UsageError);
  EXPECT_THROW(write_gltf(dir / "missing" / "x.glb", s), UsageError);
  GltfOptions bad;
  bad.scale = 0;
  EXPECT_THROW(write_gltf(dir / "x.glb", s, bad), UsageError);
  bad.scale = 1;
  bad.roughness = 2;
  EXPECT_THROW(write_gltf(dir / "x.glb", s, bad), UsageError);
  TriSurface broken = s;
  broken.triangles[0][1] = static_cast<int>(s.points.size());
  EXPECT_THROW(write_gltf(dir / "x.glb", broken), std::invalid_argument);
  broken = s;
  broken.normals.pop_back();
  EXPECT_THROW(write_gltf(dir / "x.gltf", broken), std::invalid_argument);
  EXPECT_TRUE(dir_entries(dir.path()).empty());
}

TEST(GltfWriter, OverwritesAtomicallyAndDeterministically) {
  test::TempDir dir;
  const TriSurface s = sphere(3);
  write_gltf(dir / "a.glb", s);
  const std::string first = test::read_text(dir / "a.glb");
  write_gltf(dir / "a.glb", s);
  EXPECT_EQ(test::read_text(dir / "a.glb"), first);
  write_gltf(dir / "b.gltf", s);
  const std::string j1 = test::read_text(dir / "b.gltf"), b1 = test::read_text(dir / "b.bin");
  write_gltf(dir / "b.gltf", s);
  EXPECT_EQ(test::read_text(dir / "b.gltf"), j1);
  EXPECT_EQ(test::read_text(dir / "b.bin"), b1);
  EXPECT_EQ(dir_entries(dir.path()), (std::set<std::string>{"a.glb", "b.gltf", "b.bin"}));
}
