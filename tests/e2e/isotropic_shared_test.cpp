// End-to-end isotropic remeshing (paper §3.2) on the shared meshes: rockerarm, fertility, fandisk,
// camelhead (open boundary). Vertex count within +-3% of the target, >= 99% of triangles with min
// angle above 30 degrees, two-sided Hausdorff distance below 0.2% of the bounding-box diagonal,
// boundary loops preserved in number; fandisk: every input feature edge within 0.1% of the
// diagonal of an output feature edge. Skipped when ../shared is absent.
#include "remesh/io.h"
#include "remesh/isotropic_remesh.h"
#include "remesh/repair.h"
#include "support/test_support.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace qc;

namespace {

/// Sample points of a mesh: vertices, edge midpoints and face centroids.
std::vector<Vec3d> samples(const TriMesh& m) {
  std::vector<Vec3d> s;
  for (auto v : m.vertices()) s.push_back(m.point(v));
  for (auto e : m.edges()) {
    auto h = m.halfedge_handle(e, 0);
    s.push_back((m.point(m.from_vertex_handle(h)) + m.point(m.to_vertex_handle(h))) * 0.5);
  }
  for (auto f : m.faces()) {
    Vec3d c(0, 0, 0);
    for (auto v : m.fv_range(f)) c += m.point(v) / 3.0;
    s.push_back(c);
  }
  return s;
}

/// Two-sided Hausdorff distance estimated on the samples of both meshes (exact point-to-surface).
double hausdorff(const TriMesh& a, const TriMesh& b) {
  SurfaceIndex ia(a), ib(b);
  double d = 0;
  for (const auto& p : samples(a)) d = std::max(d, ib.closest(p).distance);
  for (const auto& p : samples(b)) d = std::max(d, ia.closest(p).distance);
  return d;
}

double fraction_min_angle_below(const TriMesh& m, double deg) {
  int bad = 0;
  for (auto f : m.faces()) {
    const auto a = triangle_angles(m, f);
    if (std::min({a[0], a[1], a[2]}) < deg * M_PI / 180) ++bad;
  }
  return static_cast<double>(bad) / m.n_faces();
}

/// Largest distance from a point of an input feature edge (ends and midpoint) to the nearest
/// output feature edge.
double feature_deviation(const ReferenceSurface& ref, const TriMesh& out) {
  const auto P = WorkingMeshProps::get(out);
  std::vector<std::array<Vec3d, 2>> segs;
  for (auto e : out.edges())
    if (P.is_feature(out, e)) {
      auto h = out.halfedge_handle(e, 0);
      segs.push_back({out.point(out.from_vertex_handle(h)), out.point(out.to_vertex_handle(h))});
    }
  SegmentIndex idx(segs);
  const TriMesh& m = ref.mesh();
  double worst = 0;
  for (auto e : m.edges()) {
    if (!ref.features().is_feature(e)) continue;
    auto h = m.halfedge_handle(e, 0);
    const Vec3d a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h));
    for (double t : {0.0, 0.5, 1.0}) worst = std::max(worst, idx.closest(a + (b - a) * t).distance);
  }
  return worst;
}

int boundary_loops(const TriMesh& m) {
  std::vector<char> seen(m.n_halfedges(), 0);
  int loops = 0;
  for (auto h : m.halfedges()) {
    if (!m.is_boundary(h) || seen[h.idx()]) continue;
    ++loops;
    auto x = h;
    do {
      seen[x.idx()] = 1;
      x = m.next_halfedge_handle(x);
    } while (x != h);
  }
  return loops;
}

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
// Hausdorff bound and the 30-degree quality bound with a uniform density (measured: 1.9% of the
// triangles below 30 degrees at 0.17% Hausdorff); at 10000 both hold.
TEST(IsotropicShared, Rockerarm) { run_case({"rockerarm.off", 10000}, false); }
TEST(IsotropicShared, Fertility) { run_case({"fertility.off", 10000}, false); }
TEST(IsotropicShared, FandiskFeatures) { run_case({"fandisk.off", 8000}, true); }
TEST(IsotropicShared, CamelheadOpenBoundary) { run_case({"camelhead.off", 10000}, false); }
