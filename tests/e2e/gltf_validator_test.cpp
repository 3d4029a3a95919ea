// The Khronos glTF-Validator (npm gltf-validator under Node.js, installed by scripts/setup.sh into
// .tools/node) on every kind of file the exporter writes: zero errors and zero warnings.
// Skipped with a message when node or the validator is absent.
#include "export/gltf_writer.h"
#include "gltf_test_meshes.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>

using namespace qc;
using namespace qc::gltf;

namespace {

std::filesystem::path find_on_path(const std::string& exe) {
  const char* env = std::getenv("PATH");
  std::stringstream ss(env ? env : "");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    auto p = std::filesystem::path(dir) / exe;
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return p;
  }
  return {};
}

struct Validation {
  int errors = -1, warnings = -1;
  std::string details;
};

/// Empty string when the validator can run, else the reason to skip.
std::string validator_missing() {
  if (find_on_path("node").empty()) return "node not on PATH";
  const auto mod = std::filesystem::path(QC_SOURCE_DIR) / ".tools/node/node_modules/gltf-validator";
  if (!std::filesystem::exists(mod)) return "gltf-validator not installed in " + mod.string() + " (scripts/setup.sh)";
  return {};
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

Validation validate(const std::filesystem::path& file) {
  const auto script = std::filesystem::path(QC_SOURCE_DIR) / "scripts/validate_gltf.js";
  const auto err_file = std::filesystem::path(file.string() + ".validator-stderr");
  const std::string cmd = "node " + quote(script.string()) + " " + quote(file.string()) + " 2>" + quote(err_file.string());
  Validation v;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return v;
  char buf[256];
  std::string out;
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ::pclose(p);
  std::istringstream is(out);
  is >> v.errors >> v.warnings;
  v.details = out + test::read_text(err_file);
  std::filesystem::remove(err_file);
  return v;
}

#define QC_REQUIRE_VALIDATOR()                                  \
  do {                                                          \
    const std::string why = validator_missing();                \
    if (!why.empty()) GTEST_SKIP() << "glTF validator: " << why; \
  } while (0)

#define EXPECT_VALIDATOR_CLEAN(path)                                        \
  do {                                                                      \
    const Validation v_ = validate(path);                                   \
    EXPECT_EQ(v_.errors, 0) << (path) << "\n" << v_.details;                \
    EXPECT_EQ(v_.warnings, 0) << (path) << "\n" << v_.details;              \
  } while (0)

}  // namespace

TEST(GltfValidator, AllContainersWithAndWithoutCage) {
  QC_REQUIRE_VALIDATOR();
  test::TempDir dir;
  const TriSurface s = tessellate(test::cube_sphere(6)).mesh;
  const RawMesh cage = test::house_cage();
  for (bool with_cage : {false, true}) {
    const std::string tag = with_cage ? "_cage" : "";
    GltfOptions embed;
    embed.embed_buffers = true;
    write_gltf(dir / ("s" + tag + ".glb"), s, {}, with_cage ? &cage : nullptr);
    write_gltf(dir / ("e" + tag + ".gltf"), s, embed, with_cage ? &cage : nullptr);
    write_gltf(dir / ("side " + tag + ".gltf"), s, {}, with_cage ? &cage : nullptr);
    EXPECT_VALIDATOR_CLEAN(dir / ("s" + tag + ".glb"));
    EXPECT_VALIDATOR_CLEAN(dir / ("e" + tag + ".gltf"));
    EXPECT_VALIDATOR_CLEAN(dir / ("side " + tag + ".gltf"));
  }
}

TEST(GltfValidator, Uint32IndicesScaleAndTVertexSurface) {
  QC_REQUIRE_VALIDATOR();
  test::TempDir dir;
  GltfOptions mm;
  mm.scale = 0.001;
  write_gltf(dir / "big.glb", tessellate(test::cube_sphere(105)).mesh, mm);
  EXPECT_VALIDATOR_CLEAN(dir / "big.glb");
  const auto tbox = tessellate(test::t_vertex_box(true)).mesh;
  write_gltf(dir / "tbox.gltf", tbox);
  EXPECT_VALIDATOR_CLEAN(dir / "tbox.gltf");
}

TEST(GltfValidator, DetectsABrokenFile) {
  // The check itself can fail: a file with wrong accessor bounds is reported.
  QC_REQUIRE_VALIDATOR();
  test::TempDir dir;
  write_gltf(dir / "ok.gltf", tessellate(test::cube_sphere(2)).mesh, [] {
    GltfOptions o;
    o.embed_buffers = true;
    return o;
  }());
  std::string json = test::read_text(dir / "ok.gltf");
  const auto pos = json.find("\"max\"");
  ASSERT_NE(pos, std::string::npos);
  json.replace(pos, 5, "\"mux\"");  // POSITION without max: an error
  test::write_text(dir / "bad.gltf", json);
  const Validation v = validate(dir / "bad.gltf");
  EXPECT_GT(v.errors + v.warnings, 0) << v.details;
}
