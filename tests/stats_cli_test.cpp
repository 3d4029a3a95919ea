// `quadcage stats` through the CLI: table and JSON output on generated files, --ref, and the
// error contract (bad input: exit 3 with one "error: FILE..." line; bad usage: exit 2); --limit
// and the --max-hausdorff / --max-rms checks on either side of the measured value.
#include "core/io.h"
#include "export/gltf_writer.h"
#include "support/fixtures.h"
#include "support/test_support.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

namespace {

using qc::test::run_cli;
using qc::test::TempDir;
using qc::test::write_text;

const char* kCubeObj =
    "# unit cube of 6 quads\n"
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
    "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";

const std::vector<std::string> kIssueKeys = {
    "vertices", "faces", "quads", "quad_pct", "triangles", "ngons", "angle_dev_deg", "planarity_deg",
    "t_vertices", "irregular_vertices", "irregular_pct", "boundary_loops", "components", "genus",
    "nonmanifold_edges", "degenerate_faces", "edge_length_cv", "scaled_jacobian_min", "scaled_jacobian_mean"};

void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(StatsCli, TableOnGeneratedCube) {
  TempDir dir;
  write_text(dir / "cube.obj", kCubeObj);
  auto r = run_cli({"stats", (dir / "cube.obj").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("cube.obj"), std::string::npos);
  // aligned table: the value column starts at the same offset on every metric line
  std::istringstream in(r.out);
  std::string line;
  size_t col = std::string::npos;
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.rfind("mesh:", 0) == 0) continue;
    const size_t value = line.find_first_not_of(' ', line.find(' '));
    if (col == std::string::npos) col = value;
    EXPECT_EQ(value, col) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 18);
  for (const auto& k : kIssueKeys) {
    if (k == "quad_pct" || k == "irregular_pct") continue;  // shown next to quads / irregular_vertices
    EXPECT_NE(r.out.find(k + " "), std::string::npos) << k;
  }
  EXPECT_NE(r.out.find("angle_dev_deg         0.000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("quads                 6  (100.00 %)"), std::string::npos) << r.out;
}

TEST(StatsCli, JsonHasAllKeysAndValues) {
  TempDir dir;
  write_text(dir / "cube.obj", kCubeObj);
  auto r = run_cli({"stats", (dir / "cube.obj").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& k : kIssueKeys) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_FALSE(j.contains("hausdorff_pct"));
  EXPECT_EQ(j["vertices"], 8);
  EXPECT_EQ(j["faces"], 6);
  EXPECT_EQ(j["quads"], 6);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_EQ(j["components"], 1);
  EXPECT_EQ(j["boundary_loops"], 0);
  EXPECT_DOUBLE_EQ(j["angle_dev_deg"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["planarity_deg"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["scaled_jacobian_min"].get<double>(), 1.0);
}

TEST(StatsCli, ReferenceAgainstItselfAndScaled) {
  TempDir dir;
  write_text(dir / "cube.obj", kCubeObj);
  // the same cube, scaled by 2 about its centre (0.5,0.5,0.5), as a triangulated OFF
  std::string off = "OFF\n8 12 0\n";
  for (int i = 0; i < 8; ++i)
    off += std::to_string((i & 1) * 2 - 0.5) + " " + std::to_string(((i >> 1) & 1) * 2 - 0.5) + " " +
           std::to_string(((i >> 2) & 1) * 2 - 0.5) + "\n";
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto& q : quads) {
    off += "3 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + "\n";
    off += "3 " + std::to_string(q[0]) + " " + std::to_string(q[2]) + " " + std::to_string(q[3]) + "\n";
  }
  write_text(dir / "big.off", off);
  auto r = run_cli({"stats", (dir / "cube.obj").string(), "--ref", (dir / "cube.obj").string(), "--json",
                    "--samples", "5000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["hausdorff_pct"].get<double>(), 1e-12);
  EXPECT_LT(j["rms_pct"].get<double>(), 1e-12);
  EXPECT_EQ(j["flipped_pct"].get<double>(), 0.0);
  EXPECT_EQ(j["samples_mesh"], 5008);
  // cube (side 1) vs cube of side 2 with the same centre: the largest distance is from the big
  // cube's corners to the small cube's corners, sqrt(3) * 0.5, over the big diagonal 2 sqrt(3): 25 %
  r = run_cli({"stats", (dir / "cube.obj").string(), "--ref", (dir / "big.off").string(), "--json", "--samples",
               "20000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["hausdorff_pct"].get<double>(), 25.0, 1e-9);
  EXPECT_NEAR(j["hausdorff_from_ref_pct"].get<double>(), 25.0, 1e-9);
  // from the small cube every point is at least 0.5 (its faces are 0.5 inside the big faces) and
  // at most sqrt(3)/2 from the big cube... but each small-cube face is parallel to a big face at
  // distance 0.5: the one-sided maximum is exactly 0.5 / (2 sqrt 3) = 14.43 %
  EXPECT_NEAR(j["hausdorff_to_ref_pct"].get<double>(), 50.0 / (2 * std::sqrt(3.0)), 1e-9);
  EXPECT_EQ(j["flipped_pct"].get<double>(), 0.0);
  // the table shows the reference rows
  r = run_cli({"stats", (dir / "cube.obj").string(), "--ref", (dir / "big.off").string(), "--samples", "1000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("hausdorff_pct"), std::string::npos);
  EXPECT_NE(r.out.find("flipped_pct"), std::string::npos);
}

TEST(StatsCli, GltfInputGoesToTheGltfReader) {
  // the unit cube as 12 triangles with shared corners, written as .glb and .gltf
  TempDir dir;
  write_text(dir / "cube.obj", kCubeObj);
  qc::gltf::TriSurface s;
  for (int i = 0; i < 8; ++i) {
    s.points.push_back(qc::Vec3d(i & 1, (i >> 1) & 1, (i >> 2) & 1));
    s.normals.push_back((s.points.back() - qc::Vec3d(0.5, 0.5, 0.5)).normalized());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto& q : quads) {
    s.triangles.push_back({q[0], q[1], q[2]});
    s.triangles.push_back({q[0], q[2], q[3]});
  }
  for (const char* name : {"cube.glb", "cube.gltf"}) {
    SCOPED_TRACE(name);
    qc::gltf::write_gltf(dir / name, s);
    auto r = run_cli({"stats", (dir / name).string(), "--json", "--ref", (dir / "cube.obj").string(), "--samples",
                      "2000"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["vertices"], 8);
    EXPECT_EQ(j["faces"], 12);
    EXPECT_EQ(j["triangles"], 12);
    EXPECT_EQ(j["genus"], 0);
    EXPECT_EQ(j["boundary_loops"], 0);
    EXPECT_LT(j["hausdorff_pct"].get<double>(), 1e-5);  // glTF stores float coordinates
    EXPECT_EQ(j["flipped_pct"].get<double>(), 0.0);
  }
}

struct BadInput {
  std::string name;
  std::string bytes;
};

std::vector<BadInput> bad_inputs() {
  std::vector<BadInput> v;
  v.push_back({"empty.obj", ""});
  std::string garbage;
  for (int i = 0; i < 512; ++i) garbage.push_back(static_cast<char>((i * 37 + 11) % 256));
  v.push_back({"garbage.off", garbage});
  v.push_back({"garbage.ply", "ply\n" + garbage});
  v.push_back({"garbage.glb", garbage});
  v.push_back({"nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n"});
  v.push_back({"inf.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 inf 0\n3 0 1 2\n"});
  v.push_back({"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"});
  v.push_back({"range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"});
  // binary PLY declaring 3 vertices and 1 face, cut inside the vertex block
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::string body(reinterpret_cast<const char*>(xyz), sizeof xyz);
  v.push_back({"truncated.ply", ply + body.substr(0, 20)});
  // binary STL: 80-byte header, count 2, but only one triangle record
  std::string stl(80, ' ');
  std::uint32_t n = 2;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  float rec[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
  stl.append(reinterpret_cast<const char*>(rec), sizeof rec);
  stl.append(2, '\0');
  v.push_back({"truncated.stl", stl});
  return v;
}

void expect_input_error(const qc::test::CliResult& r, const std::string& file_name) {
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(file_name), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST(StatsCli, BadInputsExitThreeWithOneLine) {
  TempDir dir;
  write_text(dir / "cube.obj", kCubeObj);
  for (const auto& b : bad_inputs()) {
    SCOPED_TRACE(b.name);
    write_bytes(dir / b.name, b.bytes);
    expect_input_error(run_cli({"stats", (dir / b.name).string()}), b.name);
    expect_input_error(run_cli({"stats", (dir / b.name).string(), "--json"}), b.name);
    // as the reference of a good mesh
    expect_input_error(run_cli({"stats", (dir / "cube.obj").string(), "--ref", (dir / b.name).string()}), b.name);
  }
  // the glb garbage went to the glTF reader, not to the mesh readers' "not supported" message
  auto g = run_cli({"stats", (dir / "garbage.glb").string()});
  EXPECT_EQ(g.err.find("not read by the mesh readers"), std::string::npos) << g.err;
}

TEST(StatsCli, DirectoryAndMissingFile) {
  TempDir dir;
  std::filesystem::create_directories(dir / "adir.obj");
  expect_input_error(run_cli({"stats", (dir / "adir.obj").string()}), "adir.obj");
  expect_input_error(run_cli({"stats", (dir / "missing.obj").string()}), "missing.obj");
}

TEST(StatsCli, BadUsageExitsTwo) {
  TempDir dir;
  write_text(dir / "cube.obj", kCubeObj);
  auto r = run_cli({"stats", (dir / "cube.obj").string(), "--no-such-option"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u);
  EXPECT_EQ(r.out, "");
  r = run_cli({"stats"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u);
  r = run_cli({"stats", (dir / "cube.obj").string(), "--samples", "-3"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_cli({"stats", (dir / "cube.obj").string(), "--samples", "many"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_cli({"stats", (dir / "cube.obj").string(), "--ref"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_cli({"stats", (dir / "cube.obj").string(), (dir / "cube.obj").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(StatsCli, HelpListsStats) {
  auto r = run_cli({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("stats"), std::string::npos);
  r = run_cli({"stats", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--ref"), std::string::npos);
  EXPECT_NE(r.out.find("--samples"), std::string::npos);
}

/// The cube cage and a sphere reference around it; the limit's Hausdorff / RMS from --json.
struct LimitCase {
  TempDir dir;
  std::string cage, ref;
  double hausdorff = 0, rms = 0;
  LimitCase() {
    cage = (dir / "cube.obj").string();
    ref = (dir / "sphere.obj").string();
    write_text(cage, kCubeObj);
    qc::write_mesh(ref, qc::test::icosphere(3, 0.75));
    auto r = run_cli({"stats", cage, "--ref", ref, "--limit", "--json", "--samples", "20000"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    hausdorff = j["limit"]["hausdorff_pct"].get<double>();
    rms = j["limit"]["rms_pct"].get<double>();
    EXPECT_EQ(j["limit"]["levels"].get<int>(), 2);
    EXPECT_EQ(j["limit"]["max_at"].size(), 3u);
  }
  qc::test::CliResult check(const std::string& bound, double value) {
    return run_cli({"stats", cage, "--ref", ref, "--limit", "--samples", "20000", bound, std::to_string(value), "--quiet"});
  }
};

TEST(StatsCli, LimitMaxHausdorffExitsOneAboveAndZeroBelow) {
  LimitCase c;
  ASSERT_GT(c.hausdorff, 1.0);  // the cube's limit lies well inside / outside the sphere
  auto r = c.check("--max-hausdorff", c.hausdorff * 1.01);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("limit_hausdorff_pct"), std::string::npos);
  r = c.check("--max-hausdorff", c.hausdorff * 0.99);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.find("check failed: limit Hausdorff"), 0u) << r.err;
  EXPECT_NE(r.err.find("--max-hausdorff"), std::string::npos);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
}

TEST(StatsCli, LimitMaxRmsExitsOneAboveAndZeroBelow) {
  LimitCase c;
  auto r = c.check("--max-rms", c.rms * 1.01);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = c.check("--max-rms", c.rms * 0.99);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.find("check failed: limit RMS"), 0u) << r.err;
}

TEST(StatsCli, LimitOptionsNeedAReference) {
  TempDir dir;
  write_text(dir / "cube.obj", kCubeObj);
  auto r = run_cli({"stats", (dir / "cube.obj").string(), "--limit"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_cli({"stats", (dir / "cube.obj").string(), "--max-hausdorff", "1"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_cli({"stats", (dir / "cube.obj").string(), "--ref", (dir / "cube.obj").string(), "--max-rms", "x"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
