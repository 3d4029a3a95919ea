// Cross-check against OpenSubdiv's own regression shapes (../shared/osd-shapes, all catmark_*) and
// two cages of ../shared/meshes: our refinement at levels 1, 2, 3 must agree with Far to 1e-6 of
// the bounding-box diagonal at every refined vertex, our limit masks with PrimvarRefiner::Limit
// likewise, and limit normals within kNormalTolDeg. T-vertex handling is off (plain OpenSubdiv
// semantics). Normal tolerance: both sides evaluate the same tangent masks on refined points that
// agree to ~1e-16 relative, so normals agree to ~1e-10 deg; 1e-6 deg leaves room for
// ill-conditioned tangent pairs. Normals are not compared at valence-2, non-manifold and
// back-to-back-sheet vertices (undefined sign or direction; docs/subdivision.md).
#include "core/io.h"
#include "subdiv/osd_bridge.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

using namespace qc;

namespace {

constexpr double kTol = 1e-6;
constexpr double kNormalTolDeg = 1e-6;

// Shapes that use a feature we do not support, with the reason.
const std::map<std::string, std::string> kExcluded = {
    {"catmark_square_hedit0", "hierarchical edits (t vertexedit/edgeedit/faceedit) are OpenSubdiv 2 only, not in Far"},
    {"catmark_square_hedit1", "hierarchical edits (t vertexedit/edgeedit/faceedit) are OpenSubdiv 2 only, not in Far"},
    {"catmark_square_hedit2", "hierarchical edits (t vertexedit/edgeedit/faceedit) are OpenSubdiv 2 only, not in Far"},
    {"catmark_square_hedit3", "hierarchical edits (t vertexedit/edgeedit/faceedit) are OpenSubdiv 2 only, not in Far"},
    {"catmark_square_hedit4", "hierarchical edits (t vertexedit/edgeedit/faceedit) are OpenSubdiv 2 only, not in Far"},
};

void check(const std::filesystem::path& p, int level, int* normals_compared) {
  RawMesh m = read_raw_mesh(p);
  SubdivOptions o;
  o.levels = level;
  o.t_vertices = false;
  OsdComparison c = compare_with_opensubdiv(m, o);
  SCOPED_TRACE(p.filename().string() + " level " + std::to_string(level));
  EXPECT_EQ(c.unmapped, 0);
  EXPECT_GT(c.compared_points, static_cast<int>(m.points.size()));
  EXPECT_LE(c.max_refined_deviation, kTol) << "worst vertex " << c.worst_vertex << " at level " << c.worst_level;
  EXPECT_LE(c.max_limit_deviation, kTol);
  EXPECT_LE(c.max_normal_angle_deg, kNormalTolDeg);
  *normals_compared += c.compared_normals;
}

}  // namespace

TEST(OsdShapes, AllCatmarkShapesAgreeWithOpenSubdiv) {
  QC_REQUIRE_SHARED(dir, "osd-shapes");
  std::vector<std::filesystem::path> shapes;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::string name = e.path().stem().string();
    if (e.path().extension() == ".obj" && name.rfind("catmark_", 0) == 0) shapes.push_back(e.path());
  }
  std::sort(shapes.begin(), shapes.end());
  ASSERT_EQ(shapes.size(), 87u);
  int checked = 0, normals = 0;
  for (const auto& p : shapes) {
    auto ex = kExcluded.find(p.stem().string());
    if (ex != kExcluded.end()) {
      RawMesh m = read_raw_mesh(p);
      EXPECT_FALSE(m.tags.unsupported.empty()) << p.stem() << ": expected hierarchical-edit tags";
      std::printf("excluded %s: %s\n", p.stem().string().c_str(), ex->second.c_str());
      continue;
    }
    for (int level = 1; level <= 3; ++level) check(p, level, &normals);
    ++checked;
  }
  EXPECT_EQ(checked, 87 - static_cast<int>(kExcluded.size()));
  EXPECT_GT(normals, 100000);
}

TEST(OsdShapes, SpotAndFandiskCagesAgreeWithOpenSubdiv) {
  QC_REQUIRE_SHARED(spot, "meshes/spot_control_mesh.obj");
  QC_REQUIRE_SHARED(fandisk, "meshes/fandisk_quads.off");
  int normals = 0;
  for (int level = 1; level <= 3; ++level) {
    check(spot, level, &normals);
    check(fandisk, level, &normals);
  }
  EXPECT_GT(normals, 1000);
}
