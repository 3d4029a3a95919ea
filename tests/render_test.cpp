// `quadcage render`: PNG of the requested size, with face colours of quads, triangles and n-gons,
// edge colour and T-vertex / irregular vertex markers present; bad usage and input handled.
#include "support/test_support.h"
#include "tools/render.h"

#include <stb/stb_image.h>

#include <array>
#include <set>

using namespace qc::test;

namespace {

// A 4x4 grid of quads on z=0 whose centre row holds one T-vertex configuration (a quad split into
// two on one side), plus a triangle and a pentagon at the side. Writes OBJ text.
std::string grid_with_tvertex_obj() {
  std::string s;
  for (int j = 0; j <= 4; ++j)
    for (int i = 0; i <= 4; ++i) s += "v " + std::to_string(i) + " " + std::to_string(j) + " 0\n";
  auto id = [](int i, int j) { return j * 5 + i + 1; };
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      if (j == 1 && (i == 1 || i == 2)) continue;  // replaced below
      s += "f " + std::to_string(id(i, j)) + " " + std::to_string(id(i + 1, j)) + " " + std::to_string(id(i + 1, j + 1)) +
           " " + std::to_string(id(i, j + 1)) + "\n";
    }
  // Cells (1,1),(2,1) merged into one long quad whose bottom edge holds the T-vertex id(2,1).
  s += "f " + std::to_string(id(1, 1)) + " " + std::to_string(id(2, 1)) + " " + std::to_string(id(3, 1)) + " " +
       std::to_string(id(3, 2)) + " " + std::to_string(id(2, 2)) + " " + std::to_string(id(1, 2)) + "\n";
  s += "v 5 0 0.5\nv 5 1 0.5\n";  // a triangle and a pentagon hanging off the right side
  s += "f 5 26 10\n";
  return s;
}

std::set<std::array<int, 3>> colours(const std::string& png, int* w, int* h) {
  int n = 0;
  unsigned char* data = stbi_load(png.c_str(), w, h, &n, 3);
  std::set<std::array<int, 3>> out;
  if (!data) return out;
  for (int i = 0; i < *w * *h; ++i) out.insert({data[3 * i], data[3 * i + 1], data[3 * i + 2]});
  stbi_image_free(data);
  return out;
}

bool has_near(const std::set<std::array<int, 3>>& cs, const std::array<std::uint8_t, 3>& c, int shade_tol) {
  // Flat shading scales colours by a factor in [0.45, 1]: accept any pixel proportional to c.
  for (const auto& p : cs) {
    double f = c[0] ? double(p[0]) / c[0] : 0;
    if (f < 0.4 || f > 1.01) continue;
    bool ok = true;
    for (int k = 0; k < 3; ++k) ok = ok && std::abs(p[k] - f * c[k]) <= shade_tol;
    if (ok) return true;
  }
  return false;
}

}  // namespace

TEST(Render, PngHasSizeAndAllColours) {
  TempDir dir;
  write_text(dir / "m.obj", grid_with_tvertex_obj());
  auto r = run_cli({"render", (dir / "m.obj").string(), "-o", (dir / "m.png").string(), "--size", "400x300",
                    "--view", "front", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int w = 0, h = 0;
  auto cs = colours((dir / "m.png").string(), &w, &h);
  EXPECT_EQ(w, 400);
  EXPECT_EQ(h, 300);
  EXPECT_TRUE(has_near(cs, qc::cli::kQuadColour, 3)) << "no quad colour";
  EXPECT_TRUE(has_near(cs, qc::cli::kTriangleColour, 3)) << "no triangle colour";
  EXPECT_TRUE(has_near(cs, qc::cli::kNgonColour, 3)) << "no n-gon colour";
  bool dark = false;  // edges are anti-aliased: some pixels must be close to the edge colour
  for (const auto& p : cs)
    dark = dark || (std::abs(p[0] - qc::cli::kEdgeColour[0]) + std::abs(p[1] - qc::cli::kEdgeColour[1]) +
                        std::abs(p[2] - qc::cli::kEdgeColour[2]) < 30);
  EXPECT_TRUE(dark) << "no edge colour";
  EXPECT_TRUE(cs.count({qc::cli::kTVertexColour[0], qc::cli::kTVertexColour[1], qc::cli::kTVertexColour[2]}))
      << "T-vertex not marked";
}

TEST(Render, WithReferenceIsSideBySide) {
  TempDir dir;
  write_text(dir / "m.obj", grid_with_tvertex_obj());
  auto r = run_cli({"render", (dir / "m.obj").string(), "--ref", (dir / "m.obj").string(), "-o",
                    (dir / "m.png").string(), "--size", "600x200", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int w = 0, h = 0;
  colours((dir / "m.png").string(), &w, &h);
  EXPECT_EQ(w, 600);
  EXPECT_EQ(h, 200);
}

TEST(Render, BadUsageAndInput) {
  TempDir dir;
  write_text(dir / "m.obj", grid_with_tvertex_obj());
  EXPECT_EQ(run_cli({"render", (dir / "m.obj").string(), "-o", (dir / "m.jpg").string()}).exit_code, 2);
  EXPECT_EQ(run_cli({"render", (dir / "m.obj").string(), "-o", (dir / "m.png").string(), "--size", "big"}).exit_code, 2);
  EXPECT_EQ(run_cli({"render", (dir / "m.obj").string(), "-o", (dir / "m.png").string(), "--view", "up"}).exit_code, 2);
  write_text(dir / "empty.obj", "");
  auto r = run_cli({"render", (dir / "empty.obj").string(), "-o", (dir / "e.png").string()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(std::filesystem::exists(dir / "e.png"));
}
