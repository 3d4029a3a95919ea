// The Khronos glTF-Validator (npm gltf-validator under Node.js, installed by scripts/setup.sh into
// .tools/node) on every kind of file the exporter writes: zero errors and zero warnings.
// Skipped with a message when node or the validator is absent.
#include "export/gltf_reader.h"
#include "export/gltf_writer.h"
#include "core/io.h"
#include "gltf_test_meshes.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <set>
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
  int errors = -1, warnings = -1, infos = -1, hints = -1;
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

/// Runs scripts/validate_gltf.js once on all files (one node start-up: ~1 s saved per file).
std::vector<Validation> validate_all(const std::vector<std::filesystem::path>& files) {
  const auto script = std::filesystem::path(QC_SOURCE_DIR) / "scripts/validate_gltf.js";
  const auto err_file = std::filesystem::temp_directory_path() /
                        ("qc-validator-stderr-" + std::to_string(::getpid()) + ".txt");
  std::string cmd = "node " + quote(script.string());
  for (const auto& f : files) cmd += " " + quote(f.string());
  cmd += " 2>" + quote(err_file.string());
  std::vector<Validation> out(files.size());
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[256];
  std::string text;
  while (std::fgets(buf, sizeof buf, p)) text += buf;
  ::pclose(p);
  const std::string err = test::read_text(err_file);
  std::filesystem::remove(err_file);
  std::istringstream is(text);
  for (auto& v : out) {
    is >> v.errors >> v.warnings >> v.infos >> v.hints;
    v.details = "validator stdout:\n" + text + "stderr:\n" + err;
  }
  return out;
}

Validation validate(const std::filesystem::path& file) { return validate_all({file}).front(); }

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

/// Validates all files in one run; every one must have zero errors and zero warnings.
void expect_all_clean(const std::vector<std::filesystem::path>& files) {
  const auto results = validate_all(files);
  for (size_t i = 0; i < files.size(); ++i) {
    EXPECT_EQ(results[i].errors, 0) << files[i] << "\n" << results[i].details;
    EXPECT_EQ(results[i].warnings, 0) << files[i] << "\n" << results[i].details;
  }
}

}  // namespace

TEST(GltfValidator, AllContainersWithAndWithoutCage) {
  QC_REQUIRE_VALIDATOR();
  test::TempDir dir;
  const TriSurface s = tessellate(test::cube_sphere(6)).mesh;
  const RawMesh cage = test::house_cage();
  std::vector<std::filesystem::path> files;
  for (bool with_cage : {false, true}) {
    const std::string tag = with_cage ? "_cage" : "";
    GltfOptions embed;
    embed.embed_buffers = true;
    files.push_back(dir / ("s" + tag + ".glb"));
    write_gltf(files.back(), s, {}, with_cage ? &cage : nullptr);
    files.push_back(dir / ("e" + tag + ".gltf"));
    write_gltf(files.back(), s, embed, with_cage ? &cage : nullptr);
    files.push_back(dir / ("side " + tag + ".gltf"));  // space: percent-encoded .bin URI
    write_gltf(files.back(), s, {}, with_cage ? &cage : nullptr);
  }
  expect_all_clean(files);
}

TEST(GltfValidator, Uint32IndicesScaleAndTVertexSurface) {
  QC_REQUIRE_VALIDATOR();
  test::TempDir dir;
  GltfOptions mm;
  mm.scale = 0.001;
  write_gltf(dir / "big.glb", tessellate(test::cube_sphere(105)).mesh, mm);
  const auto tbox = tessellate(test::t_vertex_box(true)).mesh;
  write_gltf(dir / "tbox.gltf", tbox);
  expect_all_clean({dir / "big.glb", dir / "tbox.gltf"});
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

// ---- `quadcage export` on the shared cages: levels 1-3, validator-clean, watertight (no
// boundary edge after welding by index: both cages are closed).
namespace {

struct SharedCase {
  const char* mesh;
  int levels;
};

void PrintTo(const SharedCase& c, std::ostream* os) { *os << c.mesh << " level " << c.levels; }

class SharedCageExport : public ::testing::TestWithParam<SharedCase> {};

std::array<int, 3> triangle(const std::vector<int>& f) { return {f[0], f[1], f[2]}; }

/// V - E + F of an indexed polygon mesh (edges counted once per vertex pair).
long euler_characteristic(const RawMesh& mesh) {
  std::set<std::pair<int, int>> edges;
  for (const auto& f : mesh.faces)
    for (size_t i = 0; i < f.size(); ++i)
      edges.insert({std::min(f[i], f[(i + 1) % f.size()]), std::max(f[i], f[(i + 1) % f.size()])});
  return static_cast<long>(mesh.points.size()) - static_cast<long>(edges.size()) +
         static_cast<long>(mesh.faces.size());
}

}  // namespace

TEST_P(SharedCageExport, ValidatorCleanAndWatertight) {
  const SharedCase c = GetParam();
  QC_REQUIRE_SHARED(cage_path, std::string("meshes/") + c.mesh);
  QC_REQUIRE_VALIDATOR();
  test::TempDir dir;
  const auto out = dir / "limit.glb";
  auto r = test::run_cli({"export", cage_path.string(), "-o", out.string(), "--levels", std::to_string(c.levels),
                          "--cage", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_VALIDATOR_CLEAN(out);
  const auto back = read_gltf(out);
  std::vector<std::array<int, 3>> tris;
  for (const auto& f : back.mesh.faces) tris.push_back(triangle(f));
  const EdgeCheck e = check_edges(tris);
  EXPECT_EQ(e.boundary_edges, 0);
  EXPECT_EQ(e.nonmanifold_edges, 0);
  EXPECT_EQ(e.inconsistent_edges, 0);
  // Euler characteristic of the closed limit surface equals the cage's (subdivision keeps topology).
  EXPECT_EQ(euler_characteristic(back.mesh), euler_characteristic(read_raw_mesh(cage_path)));
  // Unit normals survived the round trip.
  ASSERT_EQ(back.normals.size(), back.mesh.points.size());
  for (const auto& n : back.normals) ASSERT_NEAR(n.norm(), 1.0, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(SharedCages, SharedCageExport,
                         ::testing::Values(SharedCase{"fandisk_quads.off", 1}, SharedCase{"fandisk_quads.off", 2},
                                           SharedCase{"fandisk_quads.off", 3},
                                           SharedCase{"spot_control_mesh.obj", 1},
                                           SharedCase{"spot_control_mesh.obj", 2},
                                           SharedCase{"spot_control_mesh.obj", 3}),
                         [](const auto& info) {
                           std::string n = info.param.mesh;
                           n = n.substr(0, n.find('.'));
                           return n + "_level" + std::to_string(info.param.levels);
                         });

TEST(GltfValidator, CliGltfContainersOnSharedCage) {
  QC_REQUIRE_SHARED(cage_path, "meshes/spot_control_mesh.obj");
  QC_REQUIRE_VALIDATOR();
  test::TempDir dir;
  for (bool embed : {false, true}) {
    const auto out = dir / (embed ? "spot_embedded.gltf" : "spot.gltf");
    std::vector<std::string> args{"export", cage_path.string(), "-o", out.string(), "--levels", "2", "--cage",
                                  "--quiet", "--scale", "0.01"};
    if (embed) args.push_back("--embed");
    auto r = test::run_cli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(dir / "spot.bin"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "spot_embedded.bin"));
  expect_all_clean({dir / "spot.gltf", dir / "spot_embedded.gltf"});
}

// The same on a cage of our own: rockerarm.off remeshed (a closed genus-1 part with
// creases and T-vertices), its limit surface exported at levels 1-3. Validator-clean, watertight,
// same Euler characteristic as the cage, and `stats OUT.glb --ref IN` reports the Hausdorff
// distance of the limit surface to the input triangle mesh.
TEST(GltfValidator, RemeshedRockerarmLevels1To3) {
  QC_REQUIRE_SHARED(in, "meshes/rockerarm.off");
  QC_REQUIRE_VALIDATOR();
  test::TempDir dir;
  const auto cage = dir / "rockerarm_cage.obj";
  auto r = test::run_cli({"remesh", in.string(), "-o", cage.string(), "--target-faces", "1500", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const long chi_cage = euler_characteristic(read_raw_mesh(cage));
  std::vector<std::filesystem::path> files;
  for (int level = 1; level <= 3; ++level) {
    files.push_back(dir / ("rockerarm_l" + std::to_string(level) + ".glb"));
    r = test::run_cli({"export", cage.string(), "-o", files.back().string(), "--levels", std::to_string(level),
                       "--cage", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto back = read_gltf(files.back());
    std::vector<std::array<int, 3>> tris;
    for (const auto& f : back.mesh.faces) tris.push_back(triangle(f));
    const EdgeCheck e = check_edges(tris);
    EXPECT_EQ(e.boundary_edges, 0) << "level " << level;
    EXPECT_EQ(e.nonmanifold_edges, 0) << "level " << level;
    EXPECT_EQ(euler_characteristic(back.mesh), chi_cage) << "level " << level;
  }
  expect_all_clean(files);
  r = test::run_cli({"stats", files.back().string(), "--ref", in.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["hausdorff_pct"].is_number()) << r.out;
  const double h = j["hausdorff_pct"].get<double>();
  std::printf("[ measured ] rockerarm 1500-face cage, level-3 limit surface: Hausdorff %.3f%% of the diagonal\n", h);
  EXPECT_GT(h, 0.0);
  EXPECT_LT(h, 4.0);  // a 1500-face cage's limit surface (measured 2.76%) stays within 4% of the part
}
