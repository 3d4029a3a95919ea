// Cross field on the shared closed meshes: the singularity index sum equals 4χ exactly (paper
// §3.1 field, index in quarter turns). Skips when ../shared is absent.
#include "remesh/cross_field.h"
#include "core/load.h"
#include "core/repair.h"

#include "support/test_support.h"

#include <cstdio>

namespace {

int euler(const qc::TriMesh& m) { return int(m.n_vertices()) - int(m.n_edges()) + int(m.n_faces()); }
int boundary_edges(const qc::TriMesh& m) {
  int b = 0;
  for (auto e : m.edges()) b += m.is_boundary(e) ? 1 : 0;
  return b;
}

struct Case {
  const char* file;
  int chi;  // from ../shared/meshes/MANIFEST.md (genus g: χ = 2 − 2g)
};

class SharedClosed : public ::testing::TestWithParam<Case> {};

TEST_P(SharedClosed, IndexSumIsFourChi) {
  const Case c = GetParam();
  QC_REQUIRE_SHARED(path, std::string("meshes/") + c.file);
  qc::TriMesh M = qc::load_trimesh(path.string());
  ASSERT_EQ(boundary_edges(M), 0) << c.file;
  ASSERT_EQ(euler(M), c.chi) << c.file;
  qc::CrossFieldStats st;
  qc::CrossField cf = qc::compute_cross_field(M, qc::detect_features(M), {}, &st);
  std::printf("%s: %zu vertices, singularities %d, index sum %d (4χ = %d), curvature %.3fs smoothing %.3fs\n",
              c.file, M.n_vertices(), st.singularities, st.index_sum, 4 * c.chi, st.seconds_curvature,
              st.seconds_smoothing);
  EXPECT_EQ(st.index_sum, 4 * c.chi);
  EXPECT_EQ(cf.index_sum(), 4 * c.chi);
  int nonzero = 0;
  for (const auto& s : cf.singularities()) {
    nonzero += s.index != 0;
    EXPECT_TRUE(s.face.is_valid());
  }
  EXPECT_EQ(nonzero, st.singularities);
  // Singularities are few relative to the mesh size (a smooth field), and frames are unit.
  EXPECT_LT(st.singularities, int(M.n_faces()) / 50);
  for (auto v : M.vertices()) ASSERT_NEAR(cf.vertex_frame(v).x.norm(), 1.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Meshes, SharedClosed,
                         ::testing::Values(Case{"fertility.off", -6}, Case{"fandisk.off", 2}, Case{"kitten.obj", 0},
                                           Case{"rockerarm.off", 0}, Case{"block.off", -4}, Case{"spot.obj", 2},
                                           Case{"bunny.off", 2}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           std::string n = i.param.file;
                           for (auto& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(SharedField, FertilityCliReportsIndexSum) {
  QC_REQUIRE_SHARED(path, "meshes/fertility.off");
  qc::test::TempDir dir;
  auto r = qc::test::run_cli({"field", path.string(), "-o", (dir / "f.csv").string(), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("index sum -24"), std::string::npos) << r.out;
  std::string csv = qc::test::read_text(dir / "f.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4494 + 1);
}

}  // namespace
