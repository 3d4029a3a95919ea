// e2e: `quadcage stats --json` on every mesh of ../shared/meshes reproduces the MANIFEST.md
// statistics (V, F, cc, loops, genus, nm E; genus per component for broken.off). The table below
// is copied from MANIFEST.md (data about the shared files). Skips when the shared data is absent.
#include "support/test_support.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace {

struct ManifestRow {
  const char* file;
  long v, f, cc, loops;
  double genus;
  bool nonmanifold;  // the MANIFEST marks the genus with a dagger
  long nm_edges;
  double diag;       // bounding-box diagonal, as printed (4 significant digits)
};

const ManifestRow kManifest[] = {
    {"elephant.off", 20007, 40022, 1, 0, 3, false, 0, 1.372},
    {"fertility.off", 4494, 9000, 1, 0, 4, false, 0, 256.7},
    {"tweety.off", 192, 380, 1, 0, 0, false, 0, 1.503},
    {"rockerarm.off", 10044, 20088, 1, 0, 1, false, 0, 1.165},
    {"rockerarm_800.off", 800, 1600, 1, 0, 1, false, 0, 2.18},
    {"hand.obj", 7993, 15982, 1, 0, 0, false, 0, 1.215},
    {"hand_scan.off", 50085, 99999, 1, 1, 1, false, 0, 240.7},
    {"kitten.obj", 9275, 18550, 1, 0, 1, false, 0, 0.9999},
    {"kitten_2500.off", 2500, 5000, 1, 0, 1, false, 0, 122.8},
    {"fandisk.off", 6475, 12946, 1, 0, 0, false, 0, 2.904},
    {"casting.off", 5096, 10224, 1, 0, 9, false, 0, 1.308},
    {"block.off", 2132, 4272, 1, 0, 3, false, 0, 47.37},
    {"crank.off", 49986, 100028, 1, 0, 3, true, 24, 2.517},
    {"wingnut.obj", 3047, 6090, 1, 0, 0, false, 0, 8.903},
    {"sword.obj", 22293, 44582, 1, 0, 0, false, 0, 0.9456},
    {"bunny.off", 34835, 69666, 1, 0, 0, false, 0, 0.2502},
    {"spot.obj", 2930, 5856, 1, 0, 0, false, 0, 2.588},
    {"cow.obj", 2903, 5804, 1, 0, 0.5, true, 0, 12.71},
    {"armadillo.obj", 14587, 29170, 1, 0, 0, false, 0, 1.505},
    {"nefertiti.obj", 35002, 70000, 1, 0, 0, false, 0, 658.1},
    {"camelhead.off", 11381, 22704, 1, 1, 0, false, 0, 1.248},
    {"demosthenes.obj", 8394, 16719, 1, 1, 0, false, 0, 3.561},
    {"plane_holes.obj", 8519, 16747, 1, 27, 0, false, 0, 20.28},
    {"lionstatue.obj", 31825, 63338, 1, 1, 3, false, 0, 3.485},
    {"stanford-bunny.obj", 35947, 69451, 1, 5, 0, false, 0, 0.2502},
    {"kitten_messy.off", 25619, 50377, 1, 131, 22.5, true, 0, 84.35},
    {"broken.off", 7579, 10220, 87, 83, 3, true, 8, 2226},  // genus {0 x82, 1 x4, -1 x1}
    {"igea.ply", 134345, 268686, 1, 0, 0, false, 0, 0.1564},
    {"fandisk_quads.off", 766, 764, 1, 0, 0, false, 0, 7.616},
    {"sword_quad.obj", 22293, 22465, 1, 0, 0, false, 0, 0.9456},
    {"spot_control_mesh.obj", 188, 180, 1, 0, 0, false, 0, 2.749},
};

class StatsManifest : public ::testing::TestWithParam<ManifestRow> {};

TEST_P(StatsManifest, ReproducesManifest) {
  const ManifestRow& row = GetParam();
  QC_REQUIRE_SHARED(path, std::string("meshes/") + row.file);
  auto r = qc::test::run_cli({"stats", path.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["vertices"].get<long>(), row.v);
  EXPECT_EQ(j["faces"].get<long>(), row.f);
  EXPECT_EQ(j["components"].get<long>(), row.cc);
  EXPECT_EQ(j["boundary_loops"].get<long>(), row.loops);
  EXPECT_EQ(j["nonmanifold_edges"].get<long>(), row.nm_edges);
  // the genus is the same formula as mesh_stats.py, so it must match for non-manifold files too
  EXPECT_DOUBLE_EQ(j["genus"].get<double>(), row.genus) << (row.nonmanifold ? "(non-manifold file)" : "");
  EXPECT_EQ(static_cast<long>(j["genus_per_component"].size()), row.cc);
  // the diagonal as printed in the MANIFEST (4 significant digits)
  const double diag = j["bbox_diagonal"].get<double>();
  EXPECT_NEAR(diag, row.diag, 0.0006 * row.diag);
  // counts add up
  EXPECT_EQ(j["triangles"].get<long>() + j["quads"].get<long>() + j["ngons"].get<long>(), row.f);
}

INSTANTIATE_TEST_SUITE_P(AllMeshes, StatsManifest, ::testing::ValuesIn(kManifest),
                         [](const ::testing::TestParamInfo<ManifestRow>& info) {
                           std::string n = info.param.file;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(StatsManifestDetails, BrokenGenusPerComponent) {
  QC_REQUIRE_SHARED(path, "meshes/broken.off");
  auto r = qc::test::run_cli({"stats", path.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto g = nlohmann::json::parse(r.out)["genus_per_component"];
  int zeros = 0, ones = 0, minus = 0;
  for (const auto& x : g) {
    const double v = x.get<double>();
    zeros += v == 0;
    ones += v == 1;
    minus += v == -1;
  }
  EXPECT_EQ(zeros, 82);
  EXPECT_EQ(ones, 4);
  EXPECT_EQ(minus, 1);
}

TEST(StatsManifestDetails, FaceSizesOfPolygonMeshes) {
  // MANIFEST notes: fandisk_quads 4-gon x764; sword_quad 3-gon x348, 4-gon x22117;
  // spot_control_mesh 3-gon x4, 4-gon x160, 5-gon x16
  struct Sizes { const char* file; long tri, quad, ngon; };
  for (const Sizes s : {Sizes{"fandisk_quads.off", 0, 764, 0}, Sizes{"sword_quad.obj", 348, 22117, 0},
                        Sizes{"spot_control_mesh.obj", 4, 160, 16}}) {
    auto p = qc::test::shared_file(std::string("meshes/") + s.file);
    if (!p) GTEST_SKIP() << "shared data not found: " << s.file;
    auto r = qc::test::run_cli({"stats", p->string(), "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["triangles"].get<long>(), s.tri) << s.file;
    EXPECT_EQ(j["quads"].get<long>(), s.quad) << s.file;
    EXPECT_EQ(j["ngons"].get<long>(), s.ngon) << s.file;
    EXPECT_GE(j["scaled_jacobian_min"].get<double>(), -1.0);
    EXPECT_LE(j["scaled_jacobian_mean"].get<double>(), 1.0);
  }
}

TEST(StatsManifestDetails, BunnyAgainstStanfordBunny) {
  // the same Stanford bunny, two reconstructions: close but not identical (holes, resolution)
  QC_REQUIRE_SHARED(a, "meshes/bunny.off");
  QC_REQUIRE_SHARED(b, "meshes/stanford-bunny.obj");
  auto r = qc::test::run_cli({"stats", a.string(), "--ref", b.string(), "--json", "--samples", "50000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["hausdorff_pct"].get<double>(), 0.0);
  EXPECT_LT(j["rms_pct"].get<double>(), 1.0);
  EXPECT_LT(j["flipped_pct"].get<double>(), 5.0);
}

}  // namespace
