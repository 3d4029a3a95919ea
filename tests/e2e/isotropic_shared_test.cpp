// End-to-end isotropic remeshing (paper §3.2) on the shared meshes: rockerarm, fertility, fandisk,
// camelhead (open boundary). Vertex count within +-3% of the target, >= 99% of triangles with min
// angle above 30 degrees, two-sided Hausdorff distance below 0.2% of the bounding-box diagonal,
// boundary loops preserved in number; fandisk: every input feature edge within 0.1% of the
// diagonal of an output feature edge. Skipped when ../shared is absent.
#include "core/load.h"
#include "core/io.h"
#include "remesh/isotropic_remesh.h"
#include "core/repair.h"
#include "support/test_support.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace qc;

namespace {
}  // namespace
#include "support/isotropic_checks.h"
using namespace qc::isotest;
namespace {

struct Case {
  const char* file;
  int target;
};

void run_case(const Case& c, bool check_features) {
  QC_REQUIRE_SHARED(path, std::string("meshes/") + c.file);
  const TriMesh input = load_trimesh(path.string());
  IsotropicOptions o;
  o.target_vertices = c.target;
  const IsotropicResult r = isotropic_remesh(input, o);
  const ReferenceSurface ref(input);
  const double diag = ref.diagonal();
  const double h = hausdorff(input, r.mesh);
  const double bad = fraction_min_angle_below(r.mesh, 30.0);
  std::printf("%s: %zu vertices (target %d), %.2f%% triangles < 30 deg, Hausdorff %.4f%% diag, %.2f s\n", c.file,
              r.mesh.n_vertices(), c.target, 100 * bad, 100 * h / diag, r.stats.seconds);
  EXPECT_NEAR(r.mesh.n_vertices(), c.target, 0.03 * c.target);
  EXPECT_LE(bad, 0.01);
  EXPECT_LT(h, 0.002 * diag);
  EXPECT_EQ(boundary_loops(r.mesh), boundary_loops(input));
  if (check_features) {
    const double dev = feature_deviation(ref, r.mesh);
    std::printf("%s: %d input feature edges, max deviation to the output feature edges %.4f%% diag\n", c.file,
                ref.features().num_feature_edges, 100 * dev / diag);
    EXPECT_GT(ref.features().num_feature_edges, 0);
    EXPECT_LT(dev, 0.001 * diag);
  }
}

}  // namespace

// Targets: at 6000 vertices the tight fillets of rockerarm/camelhead cannot satisfy both the 0.2%
// Hausdorff bound and the 30-degree quality bound with a uniform density (1.9% of the triangles
// below 30 degrees at 0.17% Hausdorff); at 10000 both hold.
TEST(IsotropicShared, Rockerarm) { run_case({"rockerarm.off", 10000}, false); }
TEST(IsotropicShared, Fertility) { run_case({"fertility.off", 10000}, false); }
TEST(IsotropicShared, FandiskFeatures) { run_case({"fandisk.off", 8000}, true); }
TEST(IsotropicShared, CamelheadOpenBoundary) { run_case({"camelhead.off", 10000}, false); }

// Eq. 1 with omega = 0.1 on a scan: halving an edge does not halve the normal term of noisy
// normals, so without the split floor (kMinSplitLength in isotropic_remesh.cpp) splitting runs
// away (bunny at 10000 vertices: over 5 minutes), and a fixed correction gain oscillates between
// 0.6x and 1.7x the count. With both: 21 passes, ~8 s.
TEST(IsotropicShared, BunnyOmegaCountControl) {
  QC_REQUIRE_SHARED(path, "meshes/bunny.off");
  const TriMesh input = load_trimesh(path.string());
  IsotropicOptions o;
  o.target_vertices = 10000;
  o.omega_rel_diag = 0.1;
  const IsotropicResult r = isotropic_remesh(input, o);
  int max_vertices = 0;
  for (const auto& p : r.stats.passes) max_vertices = std::max(max_vertices, p.vertices);
  std::printf("bunny omega 0.1: %d vertices, %zu passes, at most %d vertices, %.2f s\n", r.stats.vertices,
              r.stats.passes.size(), max_vertices, r.stats.seconds);
  EXPECT_NEAR(r.stats.vertices, 10000, 300);
  EXPECT_LE(r.stats.passes.size(), 24u);
  EXPECT_LT(max_vertices, 20000);
}
